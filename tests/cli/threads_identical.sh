#!/usr/bin/env bash
# granmix shear on 1, 2 and 3 threads gives the same run bit for bit: the same summary (but for the
# thread count it records and the wall-clock block) and the same datasets in run.h5. The forces and
# virial are sums of terms rounded to a fixed quantum (dem/exact_sum.hpp), exact in any order, so the
# grain blocks the threads own, which move to balance them (dem/thread_balance.hpp), change nothing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
granmix=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(-I 0.1 -C 2 --grains 20x20 --strain 3 --transient-strain 1 --preparation-time 10 --quiet)
for threads in 1 2 3; do
  "$granmix" shear "${args[@]}" --threads "$threads" --out "$work/t$threads" >/dev/null
  /usr/bin/python3 - "$work/t$threads/summary.json" <<'PY'
import json, sys
path = sys.argv[1]
summary = json.load(open(path))
summary["inputs"]["parameters"].pop("threads")
json.dump(summary, open(path, "w"))
PY
done
for threads in 2 3; do
  /usr/bin/python3 "$here/../tools/same_summary.py" "$work/t1/summary.json" "$work/t$threads/summary.json" \
    "summary on $threads threads identical to 1 thread"
  /usr/bin/python3 - "$work/t1/run.h5" "$work/t$threads/run.h5" <<'PY'
import sys
import h5py
import numpy as np
datasets = []
with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
    a.visititems(lambda name, obj: datasets.append(name) if isinstance(obj, h5py.Dataset) else None)
    def same(x, y):  # NaN (a lag without data) equals NaN
        return np.array_equal(x, y, equal_nan=np.asarray(x).dtype.kind == "f")
    differ = [name for name in datasets if name not in b or not same(a[name][()], b[name][()])]
if len(datasets) < 10 or differ:
    print(f"run.h5: {len(datasets)} datasets, differ: {differ[:10]}")
    sys.exit(1)
print(f"run.h5: all {len(datasets)} datasets identical")
PY
done
