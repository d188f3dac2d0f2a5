# Source this file (bash): venv, the colcon workspace, and DDS kept on this host.
_fql_ws=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [[ ! -f $_fql_ws/install/setup.bash ]]; then
  echo "env.sh: run $_fql_ws/setup.sh first" >&2
  return 1
fi
# colcon's setup.bash reads unset variables: lift `set -u` while it runs.
case $- in *u*) _fql_u=1; set +u ;; *) _fql_u= ;; esac
# shellcheck disable=SC1091
source "$_fql_ws/.venv/bin/activate"
# shellcheck disable=SC1091
source "$_fql_ws/install/setup.bash"
[[ -n $_fql_u ]] && set -u
# `ros2` subset (run, topic, param dump) only where no real ros2cli is installed.
command -v ros2 >/dev/null || export PATH=$_fql_ws/bin:$PATH
export COLCON_DEFAULTS_FILE=$_fql_ws/colcon_defaults.yaml
# DDS on this host only: discovery, and every socket that listens on 127.0.0.1.
# FQL_DDS_NETWORK=1 lets the graph span machines (the robot's computer and a laptop).
if [[ ${FQL_DDS_NETWORK:-0} == 1 ]]; then
  export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
  unset FASTRTPS_DEFAULT_PROFILES_FILE
else
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  export FASTRTPS_DEFAULT_PROFILES_FILE=$_fql_ws/fastdds_loopback.xml
fi
# numpy's AVX-512 kernels (sin, cos, exp, ...) round some results in the last bit unlike
# its AVX2 ones, and the main job's table follows: kept off, so a table trained on an
# AVX-512 machine is the one trained on any other x86-64-v3 one, the shipped one.
export NPY_DISABLE_CPU_FEATURES=${NPY_DISABLE_CPU_FEATURES-X86_V4 AVX512_ICL AVX512_SPR}
# The start scripts use the same default, so a second terminal sees their topics.
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-37}
unset _fql_ws _fql_u
