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
# The same floating-point kernels on every x86-64 host: numpy and OpenBLAS pick their
# kernels by CPU at run time (AVX-512 where there is one), and the last bits then differ
# from an AVX2 host's, which breaks the bit-for-bit tests (recorded identifier steps,
# batched = serial runs) and repeatability across machines. Pinned to the AVX2 ones
# where the CPU has AVX2; a value already in the environment wins.
if [ "$(uname -m)" = x86_64 ] && grep -qw avx2 /proc/cpuinfo 2>/dev/null; then
    export NPY_DISABLE_CPU_FEATURES="${NPY_DISABLE_CPU_FEATURES-X86_V4}"
    export OPENBLAS_CORETYPE="${OPENBLAS_CORETYPE-Haswell}"
fi
unset _root _had_u _lib
