#!/usr/bin/env bash
# The main job: train the learner against the sim over ROS, save the table, print figures.
#   bash ros2_ws/train_sim.sh [--episodes N] [--out PATH] [-- extra learner --ros-args]
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--episodes]=300 [--out]=$root/params/q_table.yaml)
parse_options "$@"
out=$(realpath -m "${opts[--out]}")
setup_workspace

echo "training ${opts[--episodes]} episodes in the sim (ROS_DOMAIN_ID=$ROS_DOMAIN_ID), table: $out"
start sim "$(exe fql_sim sim)" --ros-args --params-file "$root/params/sim.yaml"
start learner "$(exe fql_policy learner)" --ros-args --params-file "$root/params/learner.yaml" \
  -p "max_episodes:=${opts[--episodes]}" -p "save_path:=$out" "${extra[@]}"
wait_child "${children[1]}"
stop_children
echo "evaluating $out on 200 unseen maps (500 steps each):"
"$(exe fql_policy evaluate)" --table "$out"
