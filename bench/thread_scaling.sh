#!/usr/bin/env bash
# How well 2 threads scale against what this machine's 2 cores can give at the time (issue 14). The
# granmix engine (bench_dem: the 100x100 cell at I = 0.1 in steady shear), each round, in turn:
#   - 1 thread alone (pinned to core 0, then to core 1),
#   - two independent 1-thread processes at once, one per core: the machine's 2-core capacity right
#     then (a cloud machine's two vCPUs may share a physical core or a busy host, and then each runs
#     slower while the other is busy, whatever the program does),
#   - 1 process on 2 threads.
# ROUNDS rounds interleaved, medians. Prints the 2-thread speed-up over 1 thread, the machine's own
# 2-process speed-up, and the engine's parallel efficiency = 2-thread rate / (sum of the two processes);
# and, each round, what a team of two pays to synchronise right then (BM_OpenMPBarrier, BM_OpenMPForkJoin,
# BM_CacheLineTransfer: one cache line moved from one core to the other):
# this project's host has a fast and a slow mode for a thread team, which two processes do not see
# (~1.1 µs a barrier and 50–84 ns a line between the cores in the fast one, ~1.3 µs and 170–223 ns in the
# slow one; docs/dem-validation.md, 2026-12-22 and 2026-12-25).
#
#   bench/thread_scaling.sh [ROUNDS=5] [BUILD=build]
set -euo pipefail
rounds=${1:-5}
build=${2:-build}
bench=$build/bench/bench_dem
[[ -x $bench ]] || { echo "thread_scaling: $bench missing (bash scripts/build.sh)" >&2; exit 2; }
cores=$(nproc)
(( cores >= 2 )) || { echo "thread_scaling: needs 2 cores, this machine has $cores" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The default skin's benchmark (registered first for each thread count).
default_skin=$("$bench" --benchmark_list_tests | grep -m1 -o 'SteadyShear100x100/threads:1/skin_centi_d:[0-9]*' | sed 's/.*://')
rate() {  # rate THREADS CPU_LIST
  taskset -c "$2" "$bench" --benchmark_filter="SteadyShear100x100/threads:$1/skin_centi_d:$default_skin/" \
    --benchmark_min_time=2 2>&1 |
    grep -o 'particle_steps_per_second=[0-9.]*M' | tail -1 | tr -dc '0-9.' | awk '{printf "%.4g", $1*1e6}'
}
sync_cost() {  # "barrier X µs, fork+join Y µs, line transfer Z ns" on cores 0 and 1
  taskset -c 0,1 "$bench" --benchmark_filter='OpenMP|CacheLineTransfer' 2>&1 |
    awk '/seconds_per_barrier=/ {sub(/.*seconds_per_barrier=/, ""); b = $1}
         /seconds_per_region=/ {sub(/.*seconds_per_region=/, ""); r = $1}
         /seconds_per_transfer=/ {sub(/.*seconds_per_transfer=/, ""); l = $1}
         END {printf "barrier %s, fork+join %s, line transfer %s", b, r, l}'
}
median() { tr ' ' '\n' | grep . | sort -g | awk '{a[NR]=$1} END {printf "%.4g", (NR%2 ? a[(NR+1)/2] : 0.5*(a[NR/2]+a[NR/2+1]))}'; }
one=""; pair_sum=""; two=""
for r in $(seq 1 "$rounds"); do
  a=$(rate 1 0); b=$(rate 1 1)
  rate 1 0 >"$work/p0" & rate 1 1 >"$work/p1"; wait
  p0=$(cat "$work/p0"); p1=$(cat "$work/p1")
  c=$(rate 2 0,1)
  sync=$(sync_cost)
  best=$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.4g", (a > b ? a : b)}')
  sum=$(awk -v a="$p0" -v b="$p1" 'BEGIN {printf "%.4g", a + b}')
  echo "round $r: 1 thread on core 0 $a, on core 1 $b; two processes at once $p0 + $p1 = $sum; 2 threads $c particle-steps/s; $sync"
  one="$one $best"; pair_sum="$pair_sum $sum"; two="$two $c"
done
m1=$(echo "$one" | median); ms=$(echo "$pair_sum" | median); m2=$(echo "$two" | median)
awk -v one="$m1" -v sum="$ms" -v two="$m2" 'BEGIN {
  printf "medians: 1 thread (faster core) %.4g, two processes together %.4g, 2 threads %.4g particle-steps/s\n", one, sum, two;
  printf "2 threads / 1 thread %.2fx; the machine: two processes / one %.2fx; parallel efficiency 2 threads / two processes %.2f\n",
         two / one, sum / one, two / sum }'
