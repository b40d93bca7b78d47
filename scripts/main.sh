#!/usr/bin/env bash
# Quick-start command 1: set-up, build (which generates the shipped policy's inference source),
# and the main job: Table II on all four datasets for the shipped policy, the policy under the
# supervisor with the APF fallback, the Ceres-fitted APF of each dataset and the scripted servo,
# next to the paper's numbers. Short protocol by default (2 seeds x 100 episodes per dataset and
# controller); FULL=1 runs the full one (10 seeds x 100 episodes, the numbers in docs/results.md).
# Reports (JSON per run, table2.md) go to build/main_job/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
SEEDS=2
if [[ "${FULL:-0}" == 1 ]]; then SEEDS=10; fi
/usr/bin/python3 scripts/table2.py --seeds "$SEEDS" --episodes 100 --out build/main_job
