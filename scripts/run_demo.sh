#!/usr/bin/env bash
# The main job: the thesis 7.4.2 closed-loop experiment on the simulated arm,
# over DDS (three node processes + recorder, lockstep), recorded as an MCAP
# bag, with metrics, plots and a report.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/ros_env.sh
out="${DEMO_OUT:-results/demo_thesis_7_4_2}"
echo "[demo] sernn-experiment run thesis_7_4_2 --out $out"
sernn-experiment run thesis_7_4_2 --out "$out" --force
echo "[demo] done. Open $out/report.md; replay the bag with: sernn-experiment replay $out/bag"
