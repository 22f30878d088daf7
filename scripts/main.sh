#!/usr/bin/env bash
# The main job on built-in defaults: installs what is missing, builds, and runs a default
# `granmix shear` cell (40x40 grains, I = 0.1, C = 0, 5 + 20 strains), printing its headline numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
bash scripts/build.sh granmix
./build/apps/granmix shear --out results/shear-default --force
