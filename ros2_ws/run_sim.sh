#!/usr/bin/env bash
# Run a trained table in the sim over ROS: no exploration, no learning.
#   bash ros2_ws/run_sim.sh [--table PATH] [--episodes N] [--realtime] [-- extra learner args]
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--table]=$root/params/q_table.yaml [--episodes]=10)
flags=([--realtime]=)
parse_options "$@"
need_count --episodes
table=$(realpath -m "${opts[--table]}")
[[ -f $table ]] || { echo "$script: no table at $table (train one: ros2_ws/train_sim.sh)" >&2; exit 2; }
setup_workspace
sim_args=()
[[ -n ${flags[--realtime]} ]] && sim_args=(-p mode:=realtime)

echo "running $table for ${opts[--episodes]} episodes of 500 steps (ROS_DOMAIN_ID=$ROS_DOMAIN_ID)"
start sim "$(exe fql_sim sim)" --ros-args --params-file "$root/params/sim.yaml" \
  -p seed:=1 "${sim_args[@]}"
start learner "$(exe fql_policy learner)" --ros-args --params-file "$root/params/learner.yaml" \
  --params-file "$table" -p learning:=false -p steps_per_episode:=500 \
  -p "max_episodes:=${opts[--episodes]}" -p log_every:=1 "${extra[@]}"
wait_child "${children[1]}"
