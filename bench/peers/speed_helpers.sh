# Sourced by bench/peers/compare_speed.sh and compare_speed_large.sh: the pieces both comparisons time
# and print with.
#
#   lammps_timed_run DIR NX NY SKIN STEPS [more -var pairs for lammps/shear2d.in]
#     One MPI rank, OMP_NUM_THREADS=1; compression 10 t_i at γ̇ = 0, 0.2 strain of shear at I = 0.1, then
#     STEPS timed steps of steady shear without time series, dump or final state. Prints two words:
#     particle-steps per second of the timed loop (atoms · steps / "Loop time", wall) and its
#     neighbour-list builds per step.
#   granmix_whole_run GRANMIX DIR SIDE [more granmix shear options]
#     The whole `granmix shear -I 0.1 -C 0 --grains SIDExSIDE` run into DIR, timed from process start to
#     exit. Prints particle-steps per second (steps from its summary.json · grains / wall time) and steps.
#   median   the median of the numbers on stdin (words); ratio A B   A/B to two decimals.
# The two runs return non-zero when their program fails, so `x=$(lammps_timed_run ...)` stops a
# `set -e` script.
speed_helpers_here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
lammps_timed_run() {
  local dir=$1 nx=$2 ny=$3 skin=$4 steps=$5
  shift 5
  mkdir -p "$dir"
  OMP_NUM_THREADS=1 lmp -in "$speed_helpers_here/lammps/shear2d.in" -log "$dir/log.lammps" -screen none \
    -var nx "$nx" -var ny "$ny" -var I 0.1 -var seed 1 -var prep 10 -var transient 0.2 -var chunk 0.2 \
    -var steps "$steps" -var dumpstrain 0 -var series 0 -var final 0 -var skin "$skin" -var out "$dir" "$@" ||
    return 1
  local builds
  builds=$(grep "^Neighbor list builds" "$dir/log.lammps" | tail -1 | awk '{print $NF}')
  # "Loop time of T on 1 procs for S steps with N atoms"
  grep "^Loop time" "$dir/log.lammps" | tail -1 |
    awk -v b="$builds" '{printf "%.4g %.3g\n", $12 * $9 / $4, b / $9}'
}
granmix_whole_run() {
  local granmix=$1 dir=$2 side=$3
  shift 3
  local start end steps
  start=$(date +%s.%N)
  "$granmix" shear -I 0.1 -C 0 --grains "${side}x${side}" --out "$dir" --force --quiet "$@" >"$dir.log" || return 1
  end=$(date +%s.%N)
  steps=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['performance']['steps'])" "$dir/summary.json") ||
    return 1
  awk -v s="$steps" -v n=$((side * side)) -v a="$start" -v b="$end" 'BEGIN {printf "%.4g %d\n", s*n/(b-a), s}'
}
median() { tr ' ' '\n' | grep . | sort -g | awk '{a[NR]=$1} END {printf "%.4g", (NR%2 ? a[(NR+1)/2] : 0.5*(a[NR/2]+a[NR/2+1]))}'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a/b}'; }
