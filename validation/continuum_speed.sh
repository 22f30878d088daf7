#!/usr/bin/env bash
# Continuum speed (issue 4): wall time and steps of granmix mix for the 1D 256-cell problem to strain 50
# per integrator, and 2D grids of growing size (Bagnold D, I = 0.1, upwind advection, to strain 1).
set -uo pipefail
granmix=${1:-build/apps/granmix}
out=${2:-/tmp/continuum-speed}
rm -rf "$out"; mkdir -p "$out"
report() { /usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); p=s['performance']; print(sys.argv[2], 'wall %.2f s, steps %d, rhs %d' % (p['wall_seconds'], p['steps'], p['rhs_evaluations']))" "$1/summary.json" "$2"; }
for integrator in petsc cvode arkode; do
  "$granmix" mix --bagnold 0.042 -I 0.1 --strain 50 --grid 1x256 --integrator $integrator --record-every 50 --out "$out/1d_$integrator" >/dev/null 2>&1 \
    && report "$out/1d_$integrator" "1D 256, strain 50, $integrator:"
done
for n in 64 128 256 512; do
  timeout 300 "$granmix" mix --bagnold 0.042 -I 0.1 --strain 1 --grid ${n}x${n} --integrator petsc --scheme upwind --record-every 1 --out "$out/2d_$n" >/dev/null 2>&1 \
    && report "$out/2d_$n" "2D ${n}x${n}, strain 1, petsc arkimex, upwind:" || echo "2D ${n}x${n}: not finished within 300 s"
done
