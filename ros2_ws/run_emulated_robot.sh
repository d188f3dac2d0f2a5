#!/usr/bin/env bash
# run_robot.sh against the emulator on a pty: the whole serial stack, no robot needed.
#   bash ros2_ws/run_emulated_robot.sh [--seconds N] [--table PATH] [--record DIR]
#                                      [--map-family F] [--log-every N]
#                                      [-- extra emulator flags]
# --map-family F: the emulated room (blobs, rooms, corridors, pillars, furniture,
# slanted, indoor); the emulator's --help has its other flags.
# --record DIR: every topic into a rosbag2 bag (installs the extras it needs).
# --log-every N: the learner's progress line every N episodes (default 10).
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--seconds]=30 [--table]=$root/params/q_table.yaml [--record]= [--map-family]=blobs [--log-every]=10)
parse_options "$@"
need_seconds --seconds
need_count --log-every
table=$(realpath -m "${opts[--table]}")
[[ -f $table ]] || { echo "$script: no table at $table" >&2; exit 2; }
if [[ -n ${opts[--record]} ]]; then
  setup_workspace --extras
  start_recorder "${opts[--record]}"
else
  setup_workspace
fi

link=$(mktemp -u /tmp/cr6-emulator.XXXXXX)
start emulator "$(exe fql_sim emulator)" --link "$link" \
  --map-family "${opts[--map-family]}" "${extra[@]}"
for _ in $(seq 50); do [[ -e $link ]] && break; sleep 0.1; done
[[ -e $link ]] || { echo "$script: the emulator made no pty" >&2; exit 1; }
learner=(-p "log_every:=${opts[--log-every]}")
# The shape world casts from the sonars' mounts: the memory places their echoes there too.
[[ " ${extra[*]} " == *" --world shapes "* || " ${extra[*]} " == *" --world=shapes "* ]] &&
  learner+=(-p "$(mounts_arg)")
start_robot "$link" "$table" "${learner[@]}"
run_for "${opts[--seconds]}"
echo "stopping after ${opts[--seconds]} s"
