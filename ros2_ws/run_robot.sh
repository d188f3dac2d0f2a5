#!/usr/bin/env bash
# The trained table on the CR-6: driver + learner, no exploration, no learning.
#   bash ros2_ws/run_robot.sh [--port /dev/ttyUSB0] [--table PATH] [-- extra learner args]
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

port=/dev/ttyUSB0
table=$root/params/q_table.yaml
extra=()
while (($#)); do
  case $1 in
    --port) port=$2; shift 2 ;;
    --table) table=$(realpath -m "$2"); shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) echo "run_robot.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -f $table ]] || { echo "run_robot.sh: no table at $table" >&2; exit 2; }

echo "driving the CR-6 on $port with $table (ROS_DOMAIN_ID=$ROS_DOMAIN_ID); Ctrl-C stops"
start_robot "$port" "$table" "${extra[@]}"
wait -n "${children[@]}" || true
