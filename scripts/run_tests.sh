#!/usr/bin/env bash
# Run the whole test suite. As root, inside a private network namespace
# with only loopback up, so that no DDS packet can leave this machine.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ros_env.sh
args=("$@")
[ ${#args[@]} -eq 0 ] && args=(tests)
if [ "$(id -u)" = 0 ] && unshare --net true 2>/dev/null; then
    echo "[test] pytest ${args[*]} (private network namespace, loopback only)"
    exec unshare --net bash -c 'ip link set lo up && exec python -m pytest "$@"' pytest "${args[@]}"
else
    echo "[test] pytest ${args[*]} (no rights for a network namespace; LOCALHOST discovery only)"
    exec python -m pytest "${args[@]}"
fi
