#!/usr/bin/env bash
# Corrupted files are bad input, refused with a clear one-line error and exit code 2 (as malformed JSON
# or a bad flag), never a crash: `granmix shear --resume` of an interrupted run whose checkpoint.h5 is
# truncated (0 bytes, 10%, 50%, all but the last byte) or whose inputs.json is truncated or lacks its
# parameters must exit 2, print one line on stderr naming the file, and write no summary.json. Random
# single-byte flips of checkpoint.h5 must either be refused the same way (datasets carry Fletcher-32
# checksums and the metadata the 1.8-format checksums) or, when they hit bytes nothing reads, give a
# run identical to resuming the undamaged checkpoint (summary.json equal but for timings), never a
# crash or a silently different result; see docs/robustness.md.
#   bash corrupted_files.sh GRANMIX
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
granmix=$(realpath "$1")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
failures=0
flips=${GRANMIX_FLIPS:-12}
args=(-I 0.2 --grains 12x12 --strain 1 --transient-strain 0.2 --preparation-time 5 --seed 3 --checkpoint-every 0.05 --quiet)

# An interrupted run to corrupt: stopped by SIGINT once it has a checkpoint.
"$granmix" shear "${args[@]}" --out "$work/base" >/dev/null 2>&1 &
pid=$!
until [[ -f $work/base/checkpoint.h5 ]] || ! kill -0 "$pid" 2>/dev/null; do sleep 0.005; done
kill -INT "$pid"; wait "$pid"
[[ -f $work/base/summary.json ]] && { echo "FAIL: the base run finished; make it longer"; exit 1; }
size=$(stat -c %s "$work/base/checkpoint.h5")

# expect_refusal NAME FILE-IT-NAMES: resume $work/NAME; must fail cleanly naming the file.
expect_refusal() {
  local name=$1 names=$2
  timeout 60 "$granmix" shear --resume "$work/$name" --quiet >/dev/null 2>"$work/$name.err"
  local rc=$?
  local lines
  lines=$(wc -l <"$work/$name.err")
  if ((rc != 2)) || ((lines != 1)) || ! grep -q "$names" "$work/$name.err" || [[ -f $work/$name/summary.json ]]; then
    fail "$name: exit $rc, $lines lines: $(head -c 300 "$work/$name.err")"
  else
    echo "refused ($name): exit $rc: $(sed "s|$work|...|g" "$work/$name.err")"
  fi
}
variant() { rm -rf "$work/$1"; cp -r "$work/base" "$work/$1"; }

for keep in 0 $((size / 10)) $((size / 2)) $((size - 1)); do
  variant "truncated_$keep"
  truncate -s "$keep" "$work/truncated_$keep/checkpoint.h5"
  expect_refusal "truncated_$keep" checkpoint.h5
done
variant inputs_truncated
truncate -s 100 "$work/inputs_truncated/inputs.json"
expect_refusal inputs_truncated inputs.json
variant inputs_no_parameters
echo '{"seed": 1}' >"$work/inputs_no_parameters/inputs.json"
expect_refusal inputs_no_parameters parameters
variant inputs_bad_value
/usr/bin/python3 - "$work/inputs_bad_value/inputs.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d["parameters"]["grains_x"] = "twelve"; json.dump(d, open(sys.argv[1], "w"))
PY
expect_refusal inputs_bad_value grains_x

# The reference for flips that nothing reads: the undamaged checkpoint resumed.
variant reference
timeout 120 "$granmix" shear --resume "$work/reference" --quiet >/dev/null 2>"$work/reference.err" ||
  { echo "FAIL: resuming the undamaged run failed: $(head -c 300 "$work/reference.err")"; exit 1; }
# same_result DIR: DIR/summary.json equals the reference's, but for wall-clock timings and file names.
same_result() { /usr/bin/python3 "$here/../tools/same_summary.py" "$work/reference/summary.json" "$1/summary.json" >/dev/null; }

# Random single-byte flips (seeded, so a failure replays).
RANDOM=${GRANMIX_FLIP_SEED:-5}
detected=0 undetected=0 crashes=0
for k in $(seq 1 "$flips"); do
  variant flip
  offset=$(( (RANDOM * 32768 + RANDOM) % size ))
  /usr/bin/python3 - "$work/flip/checkpoint.h5" "$offset" "$((1 << (RANDOM % 8)))" <<'PY'
import sys
path, offset, mask = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
with open(path, "r+b") as f:
    f.seek(offset); b = f.read(1)[0]; f.seek(offset); f.write(bytes([b ^ mask]))
PY
  timeout 120 "$granmix" shear --resume "$work/flip" --quiet >/dev/null 2>"$work/flip.err"
  rc=$?
  if ((rc > 3)); then
    crashes=$((crashes + 1))
    fail "bit flip at byte $offset: exit $rc (crash or hang): $(head -c 300 "$work/flip.err")"
    [[ -n ${GRANMIX_KEEP_CRASH:-} ]] && cp -r "$work/flip" "$GRANMIX_KEEP_CRASH"
  elif ((rc == 0)); then
    undetected=$((undetected + 1))
    same_result "$work/flip" || fail "bit flip at byte $offset: resumed without noticing, but the result differs from the undamaged run's"
  elif ((rc != 2)) || (($(wc -l <"$work/flip.err") != 1)); then
    fail "bit flip at byte $offset: exit $rc (a damaged file is bad input: 2) with $(wc -l <"$work/flip.err") lines on stderr: $(head -c 300 "$work/flip.err")"
  else
    detected=$((detected + 1))
  fi
done
echo "$flips single-byte flips of a ${size}-byte checkpoint.h5: $detected refused (exit 2, one line)," \
     "$undetected resumed without noticing (each with the undamaged run's result), $crashes crashed"
if ((failures)); then echo "$failures corrupted-file cases failed"; exit 1; fi
echo "all corrupted files refused or survived without a crash"
