#!/usr/bin/env bash
# Run a trained table in the sim over ROS: no exploration, no learning.
#   bash ros2_ws/run_sim.sh [--table PATH] [--episodes N] [--realtime] [-- extra learner args]
# The sim is the world the table's recipe names (python -m fql_policy.recipe --sim), at
# the nominal sonar: the CR-6 as built for params/q_table_shapes.yaml, the default.
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--table]=$root/params/q_table_shapes.yaml [--episodes]=10)
flags=([--realtime]=)
parse_options "$@"
need_count --episodes
table=$(realpath -m "${opts[--table]}")
[[ -f $table ]] || { echo "$script: no table at $table (train one: ros2_ws/train_sim.sh)" >&2; exit 2; }
setup_workspace
sim_args=() learner=()
[[ -n ${flags[--realtime]} ]] && sim_args=(-p mode:=realtime)
world=grid
mapfile -t recipe < <(python -m fql_policy.recipe --sim "$table")
for arg in "${recipe[@]}"; do sim_args+=(-p "$arg"); done
# The shape world casts from the sonars' mounts: the memory places their echoes there too.
[[ " ${recipe[*]} " == *" world:=shapes "* ]] && world=shapes learner=(-p "$(mounts_arg)")

echo "running $table for ${opts[--episodes]} episodes of 500 steps in the $world sim" \
  "(ROS_DOMAIN_ID=$ROS_DOMAIN_ID)"
start sim "$(exe fql_sim sim)" --ros-args --params-file "$root/params/sim.yaml" \
  -p seed:=1 "${sim_args[@]}"
start learner "$(exe fql_policy learner)" --ros-args --params-file "$root/params/learner.yaml" \
  --params-file "$table" -p learning:=false -p steps_per_episode:=500 \
  -p "max_episodes:=${opts[--episodes]}" -p log_every:=1 "${learner[@]}" "${extra[@]}"
wait_for_child "${children[1]}"
