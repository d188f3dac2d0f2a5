#!/usr/bin/env bash
# Run a trained table in the sim over ROS: no exploration, no learning.
#   bash ros2_ws/run_sim.sh [--table PATH] [--episodes N] [--realtime] [-- extra learner args]
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

table=$root/params/q_table.yaml
episodes=10
sim_args=()
extra=()
while (($#)); do
  case $1 in
    --table) table=$(realpath -m "$2"); shift 2 ;;
    --episodes) episodes=$2; shift 2 ;;
    --realtime) sim_args=(-p mode:=realtime); shift ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) echo "run_sim.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -f $table ]] || { echo "run_sim.sh: no table at $table (train one: ros2_ws/train_sim.sh)" >&2; exit 2; }

echo "running $table for $episodes episodes of 500 steps (ROS_DOMAIN_ID=$ROS_DOMAIN_ID)"
start sim "$(exe fql_sim sim)" --ros-args --params-file "$root/params/sim.yaml" \
  -p seed:=1 "${sim_args[@]}"
start learner "$(exe fql_policy learner)" --ros-args --params-file "$root/params/learner.yaml" \
  --params-file "$table" -p learning:=false -p steps_per_episode:=500 \
  -p "max_episodes:=$episodes" -p log_every:=1 "${extra[@]}"
wait "${children[1]}" || { echo "the learner failed" >&2; exit 1; }
