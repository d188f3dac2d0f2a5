#!/usr/bin/env bash
# run_robot.sh against the emulator on a pty: the whole serial stack, no robot needed.
#   bash ros2_ws/run_emulated_robot.sh [--seconds N] [--table PATH] [--record DIR]
#                                      [--map-family F | --map FILE] [--log-every N]
#                                      [--physics none|mujoco] [-- extra emulator flags]
# --map-family F: the emulated room (blobs, rooms, corridors, pillars, furniture,
# slanted, indoor); --map FILE: a room of your own (a ROS map's YAML, or 0/1 text).
# The emulated room is in the world the table's recipe names (the CR-6 as built for
# params/q_table_shapes.yaml, the default) unless the extra flags give --world.
# The emulator publishes the body's true pose on /true_pose (map -> base_link) beside
# the driver's /odom; its --help has its other flags.
# --record DIR: every topic into a rosbag2 bag (installs the extras it needs).
# --log-every N: the learner's progress line every N episodes (default 10).
# --physics mujoco: the legs walk in MuJoCo, in the shape world (installs the extras).
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--seconds]=30 [--table]=$root/params/q_table_shapes.yaml [--record]= [--map-family]= [--map]=
      [--log-every]=10 [--physics]=none)
parse_options "$@"
need_seconds --seconds
need_count --log-every
table=$(realpath -m "${opts[--table]}")
[[ -f $table ]] || { echo "$script: no table at $table" >&2; exit 2; }
room=(--map-family "${opts[--map-family]:-blobs}")
if [[ -n ${opts[--map]} ]]; then
  [[ -n ${opts[--map-family]} ]] && die_usage "give --map or --map-family, not both"
  room=(--map "$(realpath -m "${opts[--map]}")")
fi
physics=()
case ${opts[--physics]} in
  none) ;;
  mujoco) physics=(--physics mujoco) ;;
  *) die_usage "--physics must be none or mujoco, not ${opts[--physics]}" ;;
esac
if [[ -n ${opts[--record]} || -n ${physics[*]} ]]; then
  setup_workspace --extras
else
  setup_workspace
fi
[[ -n ${opts[--record]} ]] && start_recorder "${opts[--record]}"
world=$(python -m fql_policy.recipe --sim "$table" | sed -n 's/^world:=//p')
world=${world:-grid}  # a table without a recipe: the paper's
[[ -n ${physics[*]} ]] && world=shapes  # the physics walks in the shape world
for i in "${!extra[@]}"; do  # a --world among the extra flags wins
  [[ ${extra[i]} == --world ]] && world=${extra[i + 1]:-}
  [[ ${extra[i]} == --world=* ]] && world=${extra[i]#--world=}
done

echo "emulating the CR-6 in the $world world for ${opts[--seconds]} s with $table"
link=$(mktemp -u /tmp/cr6-emulator.XXXXXX)
# The calibration the driver and the memory read: the emulated CR-6 is built to it.
start emulator "$(exe fql_sim emulator)" --link "$link" --true-pose \
  --calibration "$root/params/cr6_calibration.yaml" \
  --world "$world" "${room[@]}" "${physics[@]}" "${extra[@]}"
# A first run compiles the world's kernels (half a minute): wait while the emulator lives.
emulator=${children[-1]}
for i in $(seq 1200); do
  [[ -e $link ]] || ! kill -0 "$emulator" 2>/dev/null && break
  ((i == 50)) && echo "waiting for the emulator's pty (a first run compiles its kernels)"
  sleep 0.1
done
[[ -e $link ]] || { echo "$script: the emulator made no pty" >&2; exit 1; }
learner=(-p "log_every:=${opts[--log-every]}")
# The shape world casts from the sonars' mounts: the memory places their echoes there too.
[[ $world == shapes ]] && learner+=(-p "$(mounts_arg)")
start_robot "$link" "$table" "${learner[@]}"
run_for "${opts[--seconds]}"
echo "stopping after ${opts[--seconds]} s"
