#!/usr/bin/env bash
# granmix shear killed with SIGKILL after a checkpoint and resumed ends with the same summary as an
# uninterrupted run (bit for bit with one thread; the performance block differs by nature).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
granmix=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(-I 0.2 --grains 16x16 --strain 8 --transient-strain 1 --preparation-time 10 --checkpoint-every 0.5 --quiet)
"$granmix" shear "${args[@]}" --out "$work/straight" >/dev/null

"$granmix" shear "${args[@]}" --out "$work/killed" >/dev/null &
pid=$!
# Wait for a checkpoint taken while shearing (the first comes after 0.5 strain), then kill hard.
for _ in $(seq 1 600); do
  if [[ -f $work/killed/checkpoint.h5 ]] && /usr/bin/python3 - "$work/killed/checkpoint.h5" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    sys.exit(0 if f.attrs["phase"] >= 2 else 1)
PY
  then break; fi
  sleep 0.05
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [[ -f $work/killed/summary.json ]]; then echo "run finished before it could be killed; make it longer"; exit 1; fi
"$granmix" shear --resume "$work/killed" --quiet >/dev/null
/usr/bin/python3 "$here/../tools/same_summary.py" "$work/straight/summary.json" "$work/killed/summary.json" \
  "resumed summary identical to the uninterrupted one"
