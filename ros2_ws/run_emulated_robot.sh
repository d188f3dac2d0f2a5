#!/usr/bin/env bash
# run_robot.sh against the emulator on a pty: the whole serial stack, no robot needed.
#   bash ros2_ws/run_emulated_robot.sh [--seconds N] [-- extra emulator flags]
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

seconds=30
emu_flags=()
while (($#)); do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --) shift; emu_flags=("$@"); break ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) echo "run_emulated_robot.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

link=$(mktemp -u /tmp/cr6-emulator.XXXXXX)
start emulator "$(exe cr6_driver emulator)" --link "$link" "${emu_flags[@]}"
for _ in $(seq 50); do [[ -e $link ]] && break; sleep 0.1; done
start_robot "$link" "$root/params/q_table.yaml"
sleep "$seconds"
echo "stopping after $seconds s"
