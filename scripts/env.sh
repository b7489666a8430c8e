# Source me (bash): makes our interfaces and code importable and keeps DDS on loopback.
#   source scripts/env.sh
# ROS_AUTOMATIC_DISCOVERY_RANGE defaults to LOCALHOST (DDS must not leave the machine); set it
# yourself before sourcing to override it on purpose (e.g. SUBNET on a real lab network).
_octavia_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# ROS/colcon setup files read unset variables: relax `set -u` while sourcing, restore after.
case $- in *u*) _octavia_nounset=1; set +u ;; *) _octavia_nounset= ;; esac
export OCTAVIA_HIL_ROOT="$_octavia_root"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
if [ ! -x "$_octavia_root/.venv/bin/python" ] || [ ! -f "$_octavia_root/ros_ws/install/setup.bash" ]; then
  echo "env.sh: the project is not set up yet: run scripts/setup.sh first" >&2
  [ -n "$_octavia_nounset" ] && set -u
  return 1 2>/dev/null || exit 1
fi
if [ -f /opt/ros/jazzy/setup.bash ] && [ -z "${OCTAVIA_HIL_USE_WHEELS:-}" ]; then
  # shellcheck disable=SC1091
  source /opt/ros/jazzy/setup.bash
fi
# shellcheck disable=SC1091
source "$_octavia_root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
# shellcheck disable=SC1091
source "$_octavia_root/ros_ws/install/setup.bash"
# The source tree wins over any installed copy, so edits take effect without a rebuild.
export PYTHONPATH="$_octavia_root${PYTHONPATH:+:$PYTHONPATH}"
export MPLBACKEND="${MPLBACKEND:-Agg}"
unset _octavia_root
[ -n "$_octavia_nounset" ] && set -u
unset _octavia_nounset
