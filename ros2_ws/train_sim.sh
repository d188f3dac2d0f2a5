#!/usr/bin/env bash
# The main job: train a table in the sim, save it, print how it does (and, for the
# shape world, draw it).
#   bash ros2_ws/train_sim.sh [--world shapes|robot|paper] [--episodes N] [--out PATH]
#                             [-- extra train_batch options, or learner --ros-args]
# --world shapes (default): the CR-6 as built (its footprint and sonar mounts among traced
#   walls and legs) across the sonar box, for params/q_table_shapes.yaml, the table the
#   robot scripts run. Headless, with train_robot.yaml's learner settings: eight agents at
#   once in the batched world (train_batch), the one whose worst family survives most of
#   190 validation maps (38 of each indoor family) while walking half its steps kept (on
#   64 maps of the mix the choice was within their noise and kept a table that survived
#   0.84 of rooms; walking 0.4, it kept timid tables for 3 seeds of 10, walking 0.45-0.56
#   of most families). One learner over ROS there learned a table that survived 0.60 by
#   turning (docs/results.md, "The CR-6 as built").
# --world robot: the learner against the grid sim over ROS, as the CR-6 hears and walks
#   (params/train_robot.yaml), for params/q_table.yaml: a 10 cm disc among cells, whose
#   table dies on the robot as built; paper: the paper's ideal sonar and 45 degree grid.
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

opts=([--world]=shapes [--episodes]= [--out]=)
parse_options "$@"
case ${opts[--world]} in
  robot) layer=(--params-file "$root/params/train_robot.yaml") episodes=200
    table=q_table.yaml ;;
  shapes) layer=() episodes=1000 table=q_table_shapes.yaml ;;
  paper) layer=() episodes=300 table=q_table_paper.yaml ;;
  *) die_usage "--world must be shapes, robot or paper, not ${opts[--world]}" ;;
esac
opts[--episodes]=${opts[--episodes]:-$episodes}
need_count --episodes
episodes=${opts[--episodes]}
out=$(realpath -m "${opts[--out]:-$root/params/$table}")
setup_workspace
if [[ ${opts[--world]} == shapes ]]; then
  # A child as the nodes are, not exec'd: a kill of this script alone stops it too
  # (stop_children), and the figure comes after it.
  start train_batch "$(exe fql_policy train_batch)" --world shapes --sonar-preset hc_sr04 \
    --motion continuous --map-family indoor --new-map-each-episode --sonar-box --agents 8 \
    --hold-scans 3 --contact-below 0.1 --collision-penalty -1000 --gamma 0.95 \
    --turn-cost 10 --new-cell-reward 10 --steps-per-episode 200 --episodes "$episodes" \
    --validate-episodes 192 --min-forward 0.5 \
    --out "$out" "${extra[@]}"
  wait_for_child "${children[-1]}"
  # What the new table does, to look at: 20 episodes a family as the robot runs it, the
  # median survivor drawn with the footprint and the beams (3 s).
  figure=$(mktemp -d /tmp/fql_main_job.XXXXXX)/shape_world.png
  python -m fql_policy.shape_figure "$figure" --table "$out"
  exit 0
fi

echo "training $episodes episodes in the ${opts[--world]} sim (ROS_DOMAIN_ID=$ROS_DOMAIN_ID)," \
  "table: $out"
start sim "$(exe fql_sim sim)" --ros-args --params-file "$root/params/sim.yaml" "${layer[@]}"
start learner "$(exe fql_policy learner)" --ros-args --params-file "$root/params/learner.yaml" \
  "${layer[@]}" -p "max_episodes:=$episodes" -p "save_path:=$out" "${extra[@]}"
wait_for_child "${children[1]}"
stop_children
# The table's recipe gives the world and the filter, and its run map how the robot runs it.
echo "evaluating $out on 200 unseen maps (500 steps each):"
"$(exe fql_policy evaluate)" --table "$out"
