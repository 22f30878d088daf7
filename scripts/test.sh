#!/usr/bin/env bash
# Installs what is missing, builds everything (library, CLI, tests, benchmarks), builds the examples
# against the installed library as an outside project and runs them, then runs the unit suite (CTest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-deps.sh
bash scripts/build.sh
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

echo "== examples against the installed granmix (find_package) =="
rm -rf build/install
cmake --install build --prefix build/install >build/install.log
cmake -S examples -B build/examples -G Ninja -DCMAKE_PREFIX_PATH="$PWD/build/install" >build/examples-configure.log
ninja -C build/examples
./build/examples/04_embed_closure/04_embed_closure data/closure_reference.json
./build/examples/02_continuum_mixing data/closure_reference.json 0.05 2 | tail -n 3

echo "== unit suite =="
ctest --test-dir build --output-on-failure -j2
