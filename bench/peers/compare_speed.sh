#!/usr/bin/env bash
# granmix against LAMMPS on the same model, in one run of one script (issue 14): the 100x100 cell at
# I = 0.1 in steady shear, one core each, at granmix's time step t_c/25.
#
#   bench/peers/compare_speed.sh [ROUNDS=3] [WORKDIR=/tmp/granmix-speed] [GRANMIX_BUILD=build]
#
# 1. LAMMPS tuned as its experts would: the Verlet skin swept over 0.2–1.0 d (`neighbor SKIN bin`,
#    `neigh_modify delay 0 every 1 check yes`, one MPI rank, OMP_NUM_THREADS=1), and the fastest kept.
# 2. ROUNDS rounds, each running in turn: LAMMPS at that skin (20000 timed steps of steady shear), the
#    whole `granmix shear` run (preparation 30 t_i, 1 + 4 strains, every observer, all output files;
#    timed from process start to exit) and the granmix engine alone (bench_dem, 1 and 2 threads).
# Prints the medians and the ratios, and writes WORKDIR/speed.md and WORKDIR/speed.json.
# LAMMPS is the Debian package (`apt-get install lammps`; installed here if missing).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rounds=${1:-3}
work=${2:-/tmp/granmix-speed}
build=${3:-$root/build}
granmix=$build/apps/granmix
bench=$build/bench/bench_dem
for f in "$granmix" "$bench"; do [[ -x $f ]] || { echo "compare_speed: $f missing (bash scripts/build.sh)" >&2; exit 2; }; done
if ! command -v lmp >/dev/null; then
  echo "compare_speed: installing the Debian lammps package"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends lammps >/dev/null
fi
mkdir -p "$work"
nx=100; ny=100; grains=$((nx * ny)); lammps_steps=20000  # I = 0.1: speed_helpers.sh

source "$here/speed_helpers.sh"
# LAMMPS particle-steps/s of the timed loop (the first word of lammps_timed_run's answer).
lammps_run() {  # lammps_run SKIN STEPS DIR
  local answer
  answer=$(lammps_timed_run "$3" $nx $ny "$1" "$2") || return 1
  echo "${answer%% *}"
}

lammps_version=$(lmp -h | sed -n 's/.*Simulator - //p' | head -1)  # e.g. "29 Sep 2021 - Update 2"
echo "== LAMMPS skin sweep (LAMMPS $lammps_version, 10000 timed steps each) =="
best_skin=""; best_rate=0
declare -A sweep
for skin in 0.2 0.3 0.4 0.5 0.6 0.8 1.0; do
  rate=$(lammps_run "$skin" 10000 "$work/lammps-skin$skin")
  sweep[$skin]=$rate
  echo "skin $skin d: $rate particle-steps/s"
  if awk -v a="$rate" -v b="$best_rate" 'BEGIN {exit !(a > b)}'; then best_rate=$rate; best_skin=$skin; fi
done
echo "fastest LAMMPS skin: $best_skin d"

lammps_rates=""; whole_rates=""; engine1=""; engine2=""
# Steps of the whole granmix run, from its own summary (preparation + transient + measurement).
for r in $(seq 1 "$rounds"); do
  echo "== round $r of $rounds =="
  rate=$(lammps_run "$best_skin" $lammps_steps "$work/lammps-r$r"); lammps_rates="$lammps_rates $rate"
  echo "LAMMPS (skin $best_skin): $rate"
  answer=$(granmix_whole_run "$granmix" "$work/granmix-r$r" $nx --transient-strain 1 --strain 4 --seed $r)
  read -r rate steps <<<"$answer"
  # Its own (default) skin, which the engine benchmark below runs too.
  skin=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['inputs']['parameters']['skin'])" "$work/granmix-r$r/summary.json")
  skin_centi=$(awk -v s="$skin" 'BEGIN {printf "%d", s * 100 + 0.5}')
  whole_rates="$whole_rates $rate"
  echo "granmix whole run ($steps steps, process wall time): $rate"
  for t in 1 2; do
    rate=$("$bench" --benchmark_filter="SteadyShear100x100/threads:$t/skin_centi_d:$skin_centi/" --benchmark_min_time=3 2>&1 |
      grep -o 'particle_steps_per_second=[0-9.]*M' | tail -1 | tr -dc '0-9.' | awk '{printf "%.4g", $1*1e6}')
    if [[ $t == 1 ]]; then engine1="$engine1 $rate"; else engine2="$engine2 $rate"; fi
    echo "granmix engine, $t thread(s): $rate"
  done
done

lm=$(echo "$lammps_rates" | median); wm=$(echo "$whole_rates" | median)
e1=$(echo "$engine1" | median); e2=$(echo "$engine2" | median)
{
  echo "| code | settings | particle-steps/s, median of $rounds | ratio to LAMMPS |"
  echo "|---|---|---|---|"
  echo "| LAMMPS ($lammps_version) | skin $best_skin d (fastest of the sweep), t_c/25, 1 rank, 1 thread, timed loop only | $lm | 1 |"
  echo "| granmix \`shear\`, whole run | skin $skin d (its default), t_c/25, 1 thread, preparation + 1 + 4 strains, every observer and file | $wm | $(ratio "$wm" "$lm") |"
  echo "| granmix engine (bench_dem) | 1 thread | $e1 | $(ratio "$e1" "$lm") |"
  echo "| granmix engine (bench_dem) | 2 threads ($(ratio "$e2" "$e1")x one) | $e2 | $(ratio "$e2" "$lm") |"
  echo
  top=$(echo "$best_rate $lammps_rates" | tr ' ' '\n' | grep . | sort -g | tail -1)
  echo "Against the highest LAMMPS rate of this run (sweep and rounds), $top, the whole granmix run is $(ratio "$wm" "$top")x (the conservative ratio)."
  echo "LAMMPS skin sweep (10000 steps each):$(for s in 0.2 0.3 0.4 0.5 0.6 0.8 1.0; do printf ' %s d: %s;' $s "${sweep[$s]}"; done)"
  echo "Per round: LAMMPS$lammps_rates; granmix whole run$whole_rates; engine 1 thread$engine1; engine 2 threads$engine2."
} | tee "$work/speed.md"
/usr/bin/python3 - "$work/speed.json" <<PY
import json, sys
json.dump({"lammps_version": "$lammps_version", "lammps_skin": $best_skin, "lammps": "$lm", "lammps_best_of_sweep": "$best_rate", "granmix_whole_run": "$wm", "granmix_engine_1_thread": "$e1",
           "granmix_engine_2_threads": "$e2", "rounds": $rounds}, open(sys.argv[1], "w"), indent=2)
PY
