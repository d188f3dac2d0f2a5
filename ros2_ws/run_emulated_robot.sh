#!/usr/bin/env bash
# run_robot.sh against the emulator on a pty: the whole serial stack, no robot needed.
#   bash ros2_ws/run_emulated_robot.sh [--seconds N] [--table PATH] [-- extra emulator flags]
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--seconds]=30 [--table]=$root/params/q_table.yaml)
parse_options "$@"
table=$(realpath -m "${opts[--table]}")
[[ -f $table ]] || { echo "$script: no table at $table" >&2; exit 2; }
setup_workspace

link=$(mktemp -u /tmp/cr6-emulator.XXXXXX)
start emulator "$(exe cr6_driver emulator)" --link "$link" "${extra[@]}"
for _ in $(seq 50); do [[ -e $link ]] && break; sleep 0.1; done
[[ -e $link ]] || { echo "$script: the emulator made no pty" >&2; exit 1; }
start_robot "$link" "$table"
run_for "${opts[--seconds]}"
echo "stopping after ${opts[--seconds]} s"
