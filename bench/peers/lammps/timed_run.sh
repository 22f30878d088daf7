# Sourced by bench/peers/compare_speed*.sh: one LAMMPS speed run of bench/peers/lammps/shear2d.in.
#
#   lammps_timed_run DIR NX NY SKIN STEPS [more -var pairs for shear2d.in]
#
# One MPI rank, OMP_NUM_THREADS=1; compression 10 t_i at γ̇ = 0, 0.2 strain of shear at I = 0.1, then
# STEPS timed steps of steady shear without time series, dump or final state. Prints two words:
# particle-steps per second of the timed loop (atoms · steps / "Loop time", wall) and its
# neighbour-list builds per step.
lammps_here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
lammps_timed_run() {
  local dir=$1 nx=$2 ny=$3 skin=$4 steps=$5
  shift 5
  mkdir -p "$dir"
  OMP_NUM_THREADS=1 lmp -in "$lammps_here/shear2d.in" -log "$dir/log.lammps" -screen none \
    -var nx "$nx" -var ny "$ny" -var I 0.1 -var seed 1 -var prep 10 -var transient 0.2 -var chunk 0.2 \
    -var steps "$steps" -var dumpstrain 0 -var series 0 -var final 0 -var skin "$skin" -var out "$dir" "$@"
  local builds
  builds=$(grep "^Neighbor list builds" "$dir/log.lammps" | tail -1 | awk '{print $NF}')
  # "Loop time of T on 1 procs for S steps with N atoms"
  grep "^Loop time" "$dir/log.lammps" | tail -1 |
    awk -v b="$builds" '{printf "%.4g %.3g\n", $12 * $9 / $4, b / $9}'
}
