#!/bin/sh
# LAMMPS speed reference for the granmix shear cell, one MPI rank, one OpenMP thread.
#   bench/peers/lammps/bench.sh NX NY [REPEATS=3] [STEPS=20000] [WORKDIR=/tmp/granmix-lammps-bench]
# Each repeat: compression 10 t_i at γ̇ = 0, 0.2 strain of shear at I = 0.1, then STEPS timed steps
# (no particle dump). Prints particle-steps per second = N·STEPS / (LAMMPS "Loop time" of the timed
# run) for each repeat and their median, and the same per CPU second (Loop time × LAMMPS's "% CPU
# use"), which discounts time lost to other processes on a shared machine.
# Extra LAMMPS variables may be given in $LMPVARS, e.g. LMPVARS="-var series 0" (no time series).
set -e
here=$(cd "$(dirname "$0")" && pwd)
nx=$1; ny=$2; reps=${3:-3}; steps=${4:-20000}; work=${5:-/tmp/granmix-lammps-bench}
mkdir -p "$work"
rates=""; crates=""
for r in $(seq 1 "$reps"); do
  d="$work/${nx}x${ny}_r$r"; mkdir -p "$d"
  OMP_NUM_THREADS=1 lmp -in "$here/shear2d.in" -log "$d/log.lammps" -screen none \
    -var nx "$nx" -var ny "$ny" -var I 0.1 -var seed "$r" -var prep 10 \
    -var transient 0.2 -var chunk 0.2 -var steps "$steps" -var dumpstrain 0 -var out "$d" $LMPVARS
  line=$(grep "^Loop time" "$d/log.lammps" | tail -1)
  cpu=$(grep "CPU use with" "$d/log.lammps" | tail -1 | awk '{print $1}' | tr -d '%')
  rate=$(echo "$line" | awk '{printf "%.4g", $12*$9/$4}')
  crate=$(echo "$line $cpu" | awk '{printf "%.4g", $12*$9/($4*$14/100)}')
  echo "run $r: $line, ${cpu}% CPU -> $rate particle-steps/s (wall), $crate per CPU second"
  rates="$rates $rate"; crates="$crates $crate"
done
med() { tr ' ' '\n' | grep . | sort -g | awk '{a[NR]=$1} END {printf "%.4g", (NR%2 ? a[(NR+1)/2] : 0.5*(a[NR/2]+a[NR/2+1]))}'; }
echo "median over $reps runs: $(echo "$rates" | med) particle-steps/s (wall), $(echo "$crates" | med) per CPU second"
