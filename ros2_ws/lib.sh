# Shared by the start scripts: options, set-up, isolation, children that never
# outlive us, and an exit status that says which child failed.
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$ws/.." && pwd)
script=$(basename "$0")
declare -A opts=() flags=() names=()
children=()
recorder=
timer=
extra=()

usage() { sed -n '2,/^set -/{/^#/s/^# \{0,1\}//p}' "$0"; }
die_usage() {
  echo "$script: $*" >&2
  usage >&2
  exit 2
}

need_count() {  # need_count OPTION: its value is a whole number (0 or more), or exit 2
  [[ ${opts[$1]} =~ ^[0-9]+$ ]] || die_usage "$1 must be a whole number, got '${opts[$1]}'"
}

need_seconds() {  # need_seconds OPTION: its value is a number of seconds (0 or more)
  [[ ${opts[$1]} =~ ^[0-9]+([.][0-9]+)?$ ]] ||
    die_usage "$1 must be a number of seconds (0 or more), got '${opts[$1]}'"
}

# parse_options "$@": --NAME VALUE for every key of opts, --NAME for every key of
# flags (set to 1), -h/--help, and everything after -- into extra.
parse_options() {
  while (($#)); do
    case $1 in
      --) shift; extra=("$@"); return ;;
      -h|--help) usage; exit 0 ;;
      *)
        if [[ -v "opts[$1]" ]]; then
          (($# >= 2)) && [[ $2 != --* ]] || die_usage "$1 needs a value"
          opts[$1]=$2
          shift 2
        elif [[ -v "flags[$1]" ]]; then
          flags[$1]=1
          shift
        else
          die_usage "unknown option $1"
        fi ;;
    esac
  done
}

setup_workspace() {  # the sim scripts set themselves up; setup_workspace [--extras]
  "$ws/setup.sh" "$@" >/dev/null || { echo "$script: set-up failed: run $ws/setup.sh" >&2; exit 1; }
  enter_env
}

check_workspace() {  # on the robot: use the install as it is, never rebuild it
  [[ -x $ws/.venv/bin/python && -f $ws/install/setup.bash ]] ||
    { echo "$script: no workspace install: run bash $ws/setup.sh once" >&2; exit 1; }
  enter_env
}

enter_env() {
  # shellcheck disable=SC1091
  source "$ws/env.sh"
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-37}
}

start() {  # start NAME CMD...: a child in the background, its output prefixed
  local name=$1; shift
  # A session of its own: a terminal Ctrl-C reaches only us, and we forward it once.
  setsid "$@" > >(sed -u "s/^/[$name] /") 2>&1 &
  children+=($!)
  names[$!]=$name
}

wait_for_child() {  # wait_for_child PID: until it ends; a failure, or another child
  local pid rc=0      # ending first (the learner would wait for it forever), exits naming it
  wait -n -p pid "${children[@]}" || rc=$?
  if [[ $pid != "$1" ]]; then
    echo "$script: ${names[$pid]} exited (status $rc) before ${names[$1]} was done" >&2
    exit $((rc == 0 ? 1 : rc))
  fi
  if ((rc != 0)); then
    echo "$script: ${names[$1]} failed (exit status $rc)" >&2
    exit "$rc"
  fi
}

wait_any() {  # for nodes that should run until Ctrl-C: any exit is a failure
  local pid rc=0
  wait -n -p pid "${children[@]}" || rc=$?
  echo "$script: ${names[$pid]} exited (status $rc) while the others ran" >&2
  exit $((rc == 0 ? 1 : rc))
}

run_for() {  # run_for SECONDS: the children run that long; one that ends sooner failed
  local pid rc=0
  sleep "$1" &
  timer=$!
  wait -n -p pid "${children[@]}" "$timer" || rc=$?
  [[ $pid == "$timer" ]] && return
  echo "$script: ${names[$pid]} exited (status $rc) before $1 s" >&2
  exit $((rc == 0 ? 1 : rc))
}

stop_children() {
  # The recorder stops last, so that the bag holds everything the nodes sent.
  local pid others=()
  for pid in "${children[@]}"; do [[ $pid == "$recorder" ]] || others+=("$pid"); done
  stop_pids "${others[@]}"
  [[ -n $recorder ]] && stop_pids "$recorder"
  # run_for's timer too: a signal to this script alone must not wait out its sleep.
  [[ -n $timer ]] && kill "$timer" 2>/dev/null || true
  wait 2>/dev/null || true
  children=()
}

stop_pids() {
  local pid
  # SIGTERM, which the nodes take as Ctrl-C: a child started with & ignores SIGINT until
  # its node sets a handler, and one that comes sooner was lost (10 s, then a kill).
  # Sent again each 2 s: one that lands while a node is still starting can be lost
  # (seen about once in seven stops at once), and the next one finds its handler.
  local i
  for pid in "$@"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "$@"; do
    for i in $(seq 100); do
      kill -0 "$pid" 2>/dev/null || break
      ((i % 20)) || kill -TERM "$pid" 2>/dev/null || true
      sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
      echo "$script: ${names[$pid]} ignored SIGTERM for 10 s: killing it" >&2
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
}
trap stop_children EXIT
trap 'echo "stopping (Ctrl-C)"; exit 130' INT TERM

exe() {  # exe PKG NAME: where `ros2 run PKG NAME` finds it
  echo "$ws/install/$1/lib/$1/$2"
}

start_recorder() {  # start_recorder DIR: every topic into a rosbag2 bag (mcap) at DIR
  [[ -e $1 ]] && { echo "$script: $1 exists: a recording never overwrites one" >&2; exit 2; }
  start recorder ros2 bag record -a -o "$1"
  recorder=${children[-1]}
}

mounts_arg() {  # the learner's memory_mounts_m: where the calibration's sonars sit
  python -c 'import sys; from cr6_driver.kinematics import load_calibration
mounts = load_calibration(sys.argv[1]).sonar_mounts
print("memory_mounts_m:=[" + ",".join(f"{v:.4f}" for m in mounts for v in m[:2]) + "]")' \
    "$root/params/cr6_calibration.yaml"
}

start_robot() {  # start_robot PORT TABLE [learner args...]: driver + learner on the robot
  local port=$1 table=$2; shift 2
  start driver "$(exe cr6_driver driver)" --ros-args --params-file "$root/params/cr6.yaml" \
    -p "port:=$port" -p "calibration_path:=$root/params/cr6_calibration.yaml"
  # The filter is the table's recipe's (python -m fql_policy.recipe), and the sonar memory
  # and committed turns its run map's. The three readings of a scan are stamped when they
  # arrive.
  local filter=() arg args
  mapfile -t args < <(python -m fql_policy.recipe "$table")
  for arg in "${args[@]}"; do filter+=(-p "$arg"); done
  start learner "$(exe fql_policy learner)" --ros-args \
    --params-file "$root/params/learner.yaml" --params-file "$table" \
    -p learning:=false -p "reset_service:=''" -p stamp_tolerance:=0.01 "${filter[@]}" "$@"
}
