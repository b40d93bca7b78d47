#!/usr/bin/env bash
# Quick-start command 1: set-up, build, and run the main job: the Table II block on all four
# datasets for the Ceres-fitted APF (models/apf_DATASET.json) and the scripted no-avoidance servo,
# with a short protocol (2 seeds x 50 episodes, about a minute on 2 cores).
# FULL=1 runs the full protocol (10 seeds x 100 episodes). The shipped policy joins once trained
# (issue 8; models/policy.safetensors is still a seeded random placeholder).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
SEEDS=2 EPISODES=50
if [[ "${FULL:-0}" == 1 ]]; then SEEDS=10 EPISODES=100; fi
for dataset in 1d 2d 3d combined; do
  build/bin/evade eval --controller "apf:models/apf_${dataset}.json" --dataset "$dataset" \
    --seeds "$SEEDS" --episodes "$EPISODES" --threads 2
  build/bin/evade eval --controller scripted --dataset "$dataset" --seeds "$SEEDS" --episodes "$EPISODES" --threads 2
done
