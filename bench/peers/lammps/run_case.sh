#!/bin/sh
# Run one shear2d.in case on one core and analyse it.
#   bench/peers/lammps/run_case.sh RUNDIR I SEED TRANSIENT STRAIN [nx ny]
# Writes RUNDIR/{log.lammps,ts_*.txt,grains.lammpstrj (large),analysis.json,curves_*.csv}.
set -e
here=$(cd "$(dirname "$0")" && pwd)
dir=$1; I=$2; seed=$3; transient=$4; strain=$5; nx=${6:-40}; ny=${7:-40}
mkdir -p "$dir"
OMP_NUM_THREADS=1 lmp -in "$here/shear2d.in" -log "$dir/log.lammps" -screen none \
  -var nx "$nx" -var ny "$ny" -var I "$I" -var seed "$seed" \
  -var transient "$transient" -var strain "$strain" -var out "$dir"
/usr/bin/python3 "$here/analyse.py" "$dir" --json "$dir/analysis.json" --curves "$dir/curves" > /dev/null
