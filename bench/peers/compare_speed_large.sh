#!/usr/bin/env bash
# granmix against LAMMPS at 10⁶ grains, in one run of one script (issue 14, "no loss at 10⁵–10⁶
# grains"): the steady 100x100 cell at I = 0.1 copied 10 x 10 times, one core each, at
# granmix's time step t_c/25; and the same two codes on the 10⁴-grain cell in the same rounds, so each
# code's own cost per grain-step at 10⁶ against 10⁴ comes out beside the ratio between them.
#
#   bench/peers/compare_speed_large.sh [ROUNDS=3] [WORKDIR=/tmp/granmix-speed-large] [GRANMIX_BUILD=build]
#
# Environment: LAMMPS_SKIN_LARGE=S skips the sweep and runs LAMMPS at S d on the copied cell;
# WHOLE_RUN=1 adds to each round the whole `granmix shear` run on a 1000x1000 cell (preparation 30 t_i,
# 0.5 + 1 strains, every observer and file; about 22 minutes on this project's machine).
#
# 1. LAMMPS tuned as its experts would at that size: the Verlet skin swept over 0.5–3.0 d (`neighbor
#    SKIN bin`, `neigh_modify delay 0 every 1 check yes`, one MPI rank, OMP_NUM_THREADS=1), and the
#    fastest kept. (Its list check counts each grain's lab-frame displacement, streaming included, and
#    the box corners' motion, which fix deform's tilt makes γ̇ L_y dt a step: on a 1000-grain-high box
#    ~0.07 d, so small skins rebuild every few steps.)
#    The 10⁴ cell runs at LAMMPS_SKIN_10K (0.5 d, the fastest of compare_speed.sh's sweep).
# 2. ROUNDS rounds, each running in turn: LAMMPS on the copied cell at the fastest skin (settle steps,
#    then LARGE_STEPS timed steps), LAMMPS on the 10⁴ cell (20000 timed steps), and the granmix engine
#    on both (bench_dem's BM_CostRatioTo10k/1000000: the same copied steady cell, timed alternately
#    with the 10⁴ one in one process).
# LAMMPS copies its cell with `replicate` after 0.2 strain of shear (shear2d.in's `replicate`), granmix
# after 1 strain (bench_dem's replicated_cell); both then settle before they are timed.
# Prints the medians and ratios; writes WORKDIR/speed-large.md and WORKDIR/speed-large.json.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rounds=${1:-3}
work=${2:-/tmp/granmix-speed-large}
build=${3:-$root/build}
copies=10  # 10⁶ grains: the size bench_dem's BM_CostRatioTo10k is registered for
bench=$build/bench/bench_dem
[[ -x $bench ]] || { echo "compare_speed_large: $bench missing (bash scripts/build.sh)" >&2; exit 2; }
if ! command -v lmp >/dev/null; then
  echo "compare_speed_large: installing the Debian lammps package"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends lammps >/dev/null
fi
source "$here/speed_helpers.sh"
mkdir -p "$work"
side=100; grains=$((side * side * copies * copies))
sweep_steps=300; large_steps=500; settle=100; small_steps=20000; small_skin=${LAMMPS_SKIN_10K:-0.5}
skins="0.5 1.0 1.5 2.0 3.0"

lammps_version=$(lmp -h | sed -n 's/.*Simulator - //p' | head -1)
best_skin=${LAMMPS_SKIN_LARGE:-}; best_rate=0; skin_note="fastest of the sweep"
declare -A sweep
if [[ -n $best_skin ]]; then skins=""; skin_note="given, no sweep"; fi
[[ -n $skins ]] && echo "== LAMMPS skin sweep on $grains grains (LAMMPS $lammps_version, $sweep_steps timed steps each) =="
for skin in $skins; do
  answer=$(lammps_timed_run "$work/lammps-skin$skin" $side $side "$skin" $sweep_steps \
    -var replicate "$copies" -var settle $settle)
  read -r rate per_step <<<"$answer"
  sweep[$skin]="$rate ($per_step builds a step)"
  echo "skin $skin d: $rate particle-steps/s, $per_step list builds a step"
  if awk -v a="$rate" -v b="$best_rate" 'BEGIN {exit !(a > b)}'; then best_rate=$rate; best_skin=$skin; fi
done
[[ -n $skins ]] && echo "fastest LAMMPS skin at $grains grains: $best_skin d"
whole_run=${WHOLE_RUN:-0}
granmix=$build/apps/granmix
[[ $whole_run == 0 || -x $granmix ]] || { echo "compare_speed_large: $granmix missing" >&2; exit 2; }

lammps_large=""; lammps_small=""; builds_large=""; granmix_large=""; granmix_small=""; whole_rates=""; whole_small=""
for r in $(seq 1 "$rounds"); do
  echo "== round $r of $rounds =="
  answer=$(lammps_timed_run "$work/lammps-large-r$r" $side $side "$best_skin" $large_steps \
    -var replicate "$copies" -var settle $settle)
  read -r rate per_step <<<"$answer"
  lammps_large="$lammps_large $rate"; builds_large="$builds_large $per_step"
  echo "LAMMPS, $grains grains (skin $best_skin): $rate particle-steps/s, $per_step list builds a step"
  answer=$(lammps_timed_run "$work/lammps-small-r$r" $side $side "$small_skin" $small_steps)
  read -r rate per_step <<<"$answer"
  lammps_small="$lammps_small $rate"
  echo "LAMMPS, $((side * side)) grains (skin $small_skin): $rate particle-steps/s, $per_step list builds a step"
  out=$("$bench" --benchmark_filter="CostRatioTo10k/$grains" 2>&1)
  ns=$(echo "$out" | grep -o 'ns_per_grain_step=[0-9.]*' | head -1 | cut -d= -f2)
  ns_small=$(echo "$out" | grep -o 'ns_per_grain_step_10k=[0-9.]*' | head -1 | cut -d= -f2)
  [[ -n $ns && -n $ns_small ]] || { echo "compare_speed_large: no cost in bench_dem's output:" >&2; echo "$out" >&2; exit 1; }
  granmix_large="$granmix_large $(awk -v n="$ns" 'BEGIN {printf "%.4g", 1e9 / n}')"
  granmix_small="$granmix_small $(awk -v n="$ns_small" 'BEGIN {printf "%.4g", 1e9 / n}')"
  echo "granmix engine: $grains grains $ns ns per grain-step, 10⁴ grains $ns_small ns"
  if [[ $whole_run == 1 ]]; then
    # The same whole run on the 10⁴ cell and on the copied cell's size.
    for g in $side $((side * copies)); do
      answer=$(granmix_whole_run "$granmix" "$work/granmix-whole-${g}-r$r" $g --transient-strain 0.5 --strain 1 --seed $r)
      read -r rate steps <<<"$answer"
      if [[ $g == "$side" ]]; then whole_small="$whole_small $rate"; else whole_rates="$whole_rates $rate"; fi
      echo "granmix whole run, $((g * g)) grains ($steps steps, process wall time): $rate particle-steps/s"
      rm -f "$work/granmix-whole-${g}-r$r/checkpoint.h5"  # gigabytes at 10⁶; the summary and series are kept
    done
  fi
done

ll=$(echo "$lammps_large" | median); ls=$(echo "$lammps_small" | median)
gl=$(echo "$granmix_large" | median); gs=$(echo "$granmix_small" | median)
bl=$(echo "$builds_large" | median)
{
  echo "| code | settings | 10⁴ grains, particle-steps/s | $grains grains, particle-steps/s | cost per grain-step, $grains against 10⁴ |"
  echo "|---|---|---|---|---|"
  echo "| LAMMPS ($lammps_version) | skin $small_skin d at 10⁴, $best_skin d at $grains ($skin_note; $bl list builds a step), t_c/25, 1 rank, 1 thread, timed loop only | $ls | $ll | $(ratio "$ls" "$ll") |"
  echo "| granmix engine (bench_dem) | its default skin, 1 thread | $gs | $gl | $(ratio "$gs" "$gl") |"
  if [[ $whole_run == 1 ]]; then
    wl=$(echo "$whole_rates" | median); ws=$(echo "$whole_small" | median)
    echo "| granmix \`shear\`, whole run | its default skin, 1 thread, preparation + 0.5 + 1 strains, every observer and file | $ws | $wl | $(ratio "$ws" "$wl") |"
  fi
  echo "| granmix engine / LAMMPS | | $(ratio "$gs" "$ls") | $(ratio "$gl" "$ll") | |"
  [[ $whole_run == 1 ]] && echo "| granmix whole run / LAMMPS | | $(ratio "$ws" "$ls") | $(ratio "$wl" "$ll") | |"
  echo
  if [[ -n $skins ]]; then echo "Medians of $rounds rounds. LAMMPS skin sweep at $grains grains ($sweep_steps timed steps each):$(for s in $skins; do printf ' %s d: %s;' $s "${sweep[$s]}"; done)"
  else echo "Medians of $rounds rounds; LAMMPS at the skin given, $best_skin d (no sweep)."; fi
  echo "Per round: LAMMPS $grains$lammps_large; LAMMPS 10⁴$lammps_small; granmix $grains$granmix_large; granmix 10⁴$granmix_small${whole_rates:+; granmix whole run $grains$whole_rates, 10⁴$whole_small}."
} | tee "$work/speed-large.md"
/usr/bin/python3 - "$work/speed-large.json" <<PY
import json, sys
json.dump({"lammps_version": "$lammps_version", "grains": $grains, "lammps_skin_large": $best_skin, "lammps_skin_10k": $small_skin,
           "lammps_large": "$ll", "lammps_10k": "$ls", "lammps_builds_per_step_large": "$bl",
           "granmix_engine_large": "$gl", "granmix_engine_10k": "$gs", "granmix_whole_run_large": "${wl:-}", "granmix_whole_run_10k": "${ws:-}", "rounds": $rounds}, open(sys.argv[1], "w"), indent=2)
PY
