#!/usr/bin/env bash
# The main job on built-in defaults: installs what is missing, builds, and runs `granmix demo`: the
# shipped reference closure predicts red/blue mixing at I = 0.05, C = 2 with the continuum model,
# a direct 40x40 DEM run checks it, and results/report.html shows the comparison (a few minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
bash scripts/build.sh granmix
./build/apps/granmix demo --out results
