#!/usr/bin/env bash
# Two bench_dem binaries (e.g. before and after a change) on the same benchmarks, interleaved round by
# round on one core so both see the same machine, medians per benchmark and the ratio new/old of the
# benchmark's counter (ns_per_grain_step for BM_CostPerStep and cost_ratio_to_10k for BM_CostRatioTo10k:
# lower is better; particle_steps_per_second for BM_SteadyShear100x100: higher is better). Issue 14:
# what a DEM change does to the engine's speed.
#
#   bench/ab_compare.sh OLD_BENCH NEW_BENCH ROUNDS FILTER [FILTER ...]
#   e.g. bench/ab_compare.sh /tmp/bench_dem_old build/bench/bench_dem 3 'CostPerStep/10000/' 'CostPerStep/1000000/'
set -euo pipefail
old=${1:?old bench_dem} new=${2:?new bench_dem} rounds=${3:?rounds}
shift 3
(( $# > 0 )) || { echo "ab_compare: give at least one benchmark filter" >&2; exit 2; }
for b in "$old" "$new"; do [[ -x $b ]] || { echo "ab_compare: $b is not an executable" >&2; exit 2; }; done
counter() {  # counter BENCH FILTER -> the benchmark's headline counter
  taskset -c 0 "$1" --benchmark_filter="$2" 2>&1 |
    grep -oE '(cost_ratio_to_10k|ns_per_grain_step|particle_steps_per_second)=[0-9.]+[kMG]?(ns)?' | head -1 |
    sed -E 's/.*=//; s/ns$//' | awk '{v=$1; if (v ~ /k$/) v*=1e3; else if (v ~ /M$/) v*=1e6; else if (v ~ /G$/) v*=1e9; printf "%.4g", v}'
}
median() { tr ' ' '\n' | grep . | sort -g | awk '{a[NR]=$1} END {printf "%.4g", (NR%2 ? a[(NR+1)/2] : 0.5*(a[NR/2]+a[NR/2+1]))}'; }
for filter in "$@"; do
  olds="" news=""
  for r in $(seq 1 "$rounds"); do
    o=$(counter "$old" "$filter"); n=$(counter "$new" "$filter")
    echo "$filter round $r: old $o, new $n"
    olds="$olds $o"; news="$news $n"
  done
  mo=$(echo "$olds" | median); mn=$(echo "$news" | median)
  awk -v f="$filter" -v o="$mo" -v n="$mn" 'BEGIN {printf "%s: median old %s, new %s, new/old %.3f\n", f, o, n, n / o}'
done
