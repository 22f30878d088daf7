#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz/ and runs each for a bounded time
# on its seed corpus (a copy, so the repository's corpus is not modified). Usage: scripts/fuzz.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
if [[ ! -f build-fuzz/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANMIX_FUZZ=ON \
    -DGRANMIX_BUILD_TESTS=OFF -DGRANMIX_BUILD_BENCH=OFF -DGRANMIX_NATIVE=OFF >build-fuzz-configure.log 2>&1 \
    || { cat build-fuzz-configure.log; exit 1; }
fi
ninja -C build-fuzz fuzz_shear_config fuzz_closure_file
for target in shear_config closure_file; do
  corpus=$(mktemp -d)
  cp -r "fuzz/corpus/$target/." "$corpus/"
  echo "fuzzing $target for ${seconds} s"
  "build-fuzz/fuzz/fuzz_$target" -max_total_time="$seconds" -print_final_stats=1 "$corpus" 2>&1 | tail -n 4
  rm -rf "$corpus"
done
