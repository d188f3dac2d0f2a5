#!/usr/bin/env bash
# The main job: train the learner against the sim over ROS, save the table, print figures.
#   bash ros2_ws/train_sim.sh [--episodes N] [--out PATH] [-- extra learner --ros-args]
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

episodes=300
out=$root/params/q_table.yaml
extra=()
while (($#)); do
  case $1 in
    --episodes) episodes=$2; shift 2 ;;
    --out) out=$(realpath -m "$2"); shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) echo "train_sim.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

echo "training $episodes episodes in the sim (ROS_DOMAIN_ID=$ROS_DOMAIN_ID), table: $out"
start sim "$(exe fql_sim sim)" --ros-args --params-file "$root/params/sim.yaml"
start learner "$(exe fql_policy learner)" --ros-args --params-file "$root/params/learner.yaml" \
  -p "max_episodes:=$episodes" -p "save_path:=$out" "${extra[@]}"
learner=${children[1]}
wait "$learner" || { echo "the learner failed" >&2; exit 1; }
stop_children
children=()
echo "evaluating $out on 200 unseen maps (500 steps each):"
"$(exe fql_policy evaluate)" --table "$out"
