#!/usr/bin/env bash
# The trained table on the CR-6: driver + learner, no exploration, no learning. The
# default table is the one trained for the CR-6 as built (params/q_table_shapes.yaml).
#   bash ros2_ws/run_robot.sh [--port /dev/ttyUSB0] [--table PATH] [--record DIR]
#                             [-- extra learner args]
# --record DIR: every topic into a rosbag2 bag (needs the extras: setup.sh --extras).
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--port]=/dev/ttyUSB0 [--table]=$root/params/q_table_shapes.yaml [--record]=)
parse_options "$@"
table=$(realpath -m "${opts[--table]}")
[[ -f $table ]] || { echo "$script: no table at $table" >&2; exit 2; }
check_workspace

echo "driving the CR-6 on ${opts[--port]} with $table (ROS_DOMAIN_ID=$ROS_DOMAIN_ID); Ctrl-C stops"
[[ -n ${opts[--record]} ]] && start_recorder "${opts[--record]}"
# On the robot the sonars sit on its body: the memory places their echoes there.
start_robot "${opts[--port]}" "$table" -p "$(mounts_arg)" "${extra[@]}"
wait_any
