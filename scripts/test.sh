#!/usr/bin/env bash
# Installs what is missing, builds everything (library, CLI, tests, benchmarks, examples) and runs the
# unit suite with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
bash scripts/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
ctest --test-dir build --output-on-failure -j2
