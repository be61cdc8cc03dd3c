# Source this file: the environment every process of this project runs in.
# - the venv (ROS from PyPI wheels) and the colcon workspace overlay;
# - AMENT_PREFIX_PATH = workspace install + venv prefix (the message
#   packages' share/ lives in the venv; install/setup.bash drops it);
# - DDS discovery restricted to this host (never multicast off-machine);
# - ROS_DOMAIN_ID is left as it is (sernn-experiment run uses it when set,
#   a free private domain otherwise).
_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$_root/.venv/bin/activate"
if [ -f "$_root/ros_ws/install/setup.bash" ]; then
    # colcon's scripts read unset variables; relax nounset while sourcing.
    _had_u=0; case $- in *u*) _had_u=1; set +u;; esac
    source "$_root/ros_ws/install/setup.bash"
    [ $_had_u = 1 ] && set -u
fi
# The packages' executables (ros2 run's lib/<pkg>/ folders) on PATH: sernn-experiment, ...
for _lib in "$_root"/ros_ws/install/*/lib/*/; do
    case ":$PATH:" in *":${_lib%/}:"*) ;; *) PATH="$PATH:${_lib%/}";; esac
done
export PATH
export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:+$AMENT_PREFIX_PATH:}$VIRTUAL_ENV"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
export PYTHONUNBUFFERED=1
export SERNN_ROS_ROOT="$_root"
unset _root _had_u _lib
