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
echo "== Python example against the installed package =="
PYTHONPATH="$PWD/build/install/lib/python3/dist-packages" /usr/bin/python3 examples/05_python/closure_and_mixing.py \
  --granmix build/install/bin/granmix --out build/examples/closure_and_mixing.png

echo "== DEM, common, compare and closure unit tests under AddressSanitizer + UndefinedBehaviorSanitizer =="
# (The continuum tests are left out: PETSc/OpenMPI are not built with the sanitizers and report
# their own allocations as leaks.) Built with clang: gcc's sanitized -O2 -g build of the same targets
# took 668 s on 2 cores (CI, 2026-12-21), clang's about a quarter of that. A build of its own, not the
# fuzz build's objects: libFuzzer's comparison tracing would run test_dem 2.6x slower.
if [[ ! -f build-asan-clang/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-asan-clang -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DGRANMIX_SANITIZE=ON -DGRANMIX_BUILD_BENCH=OFF >build/asan-configure.log
fi
ninja -C build-asan-clang test_dem test_common test_compare test_closure
for t in dem/test_dem common/test_common compare/test_compare closure/test_closure; do
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 "build-asan-clang/tests/$t" --gtest_brief=1
done

echo "== fuzzing the config and closure-file parsers (libFuzzer, 20 s each) =="
bash scripts/fuzz.sh 20

echo "== unit suite =="
ctest --test-dir build --output-on-failure -j2
