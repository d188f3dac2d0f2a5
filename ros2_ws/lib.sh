# Shared by the start scripts: set-up, isolation, children that never outlive us.
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$ws/.." && pwd)
"$ws/setup.sh" >/dev/null || { echo "set-up failed: run $ws/setup.sh" >&2; exit 1; }
# shellcheck disable=SC1091
source "$ws/env.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-37}
children=()

start() {  # start NAME CMD...: a child in the background, its output prefixed
  local name=$1; shift
  # A session of its own: a terminal Ctrl-C reaches only us, and we forward it once.
  setsid "$@" > >(sed -u "s/^/[$name] /") 2>&1 &
  children+=($!)
}

stop_children() {
  local pid
  for pid in "${children[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "${children[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  wait 2>/dev/null || true
}
trap stop_children EXIT
trap 'echo "stopping (Ctrl-C)"; exit 130' INT TERM

exe() {  # exe PKG NAME: where `ros2 run PKG NAME` finds it
  echo "$ws/install/$1/lib/$1/$2"
}

start_robot() {  # start_robot PORT TABLE [learner args...]: driver + learner on the robot
  local port=$1 table=$2; shift 2
  start driver "$(exe cr6_driver driver)" --ros-args --params-file "$root/params/cr6.yaml" \
    -p "port:=$port" -p "calibration_path:=$root/params/cr6_calibration.yaml"
  # On the robot the three readings of a scan are stamped when they arrive.
  start learner "$(exe fql_policy learner)" --ros-args \
    --params-file "$root/params/learner.yaml" --params-file "$table" \
    -p learning:=false -p reset_service:=/none -p stamp_tolerance:=0.01 "$@"
}
