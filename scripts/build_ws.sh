#!/usr/bin/env bash
# Build ros_ws with colcon from the venv (symlinked Python, so an edit in
# ros_ws/src is live without a rebuild; new entry points need a rebuild).
set -euo pipefail
cd "$(dirname "$0")/.."
source .venv/bin/activate
cd ros_ws
echo "[build] colcon build --symlink-install in ros_ws"
mkdir -p log && colcon --log-base log build --symlink-install --event-handlers console_cohesion- summary- \
    > log/last_build.txt 2>&1 || { mkdir -p log; cat log/last_build.txt; exit 1; }
colcon list
