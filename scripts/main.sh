#!/usr/bin/env bash
# Quick-start command 1: set-up, build, and run the main job.
# For now the main job evaluates the scripted no-avoidance servo on all four datasets with a short
# protocol (2 seeds x 50 episodes); the shipped policy replaces it once trained (issue 8).
# FULL=1 runs the full protocol (10 seeds x 100 episodes).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
SEEDS=2 EPISODES=50
if [[ "${FULL:-0}" == 1 ]]; then SEEDS=10 EPISODES=100; fi
for dataset in 1d 2d 3d combined; do
  build/bin/evade eval --controller scripted --dataset "$dataset" --seeds "$SEEDS" --episodes "$EPISODES" --threads 2
done
