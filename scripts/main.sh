#!/usr/bin/env bash
# The main job on built-in defaults: installs what is missing, builds, and runs `granmix demo`: the
# shipped reference closure predicts red/blue mixing at I = 0.05, C = 2 with the continuum model,
# a direct 40x40 DEM run checks it, a modulated cell tests it as a local law (through the Python
# package, built here too), and results/report.html shows the comparison (about a minute).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
bash scripts/build.sh granmix granmix_python
./build/apps/granmix demo --out results
