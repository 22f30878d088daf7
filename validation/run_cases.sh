#!/usr/bin/env bash
# Runs the granmix shear cases listed in a plan file (one case a line: NAME ARGS...) into
# validation/runs/NAME, one after another, skipping cases that already finished (summary.json).
# Usage: validation/run_cases.sh validation/plans/dem.txt [granmix binary]
set -uo pipefail
plan=${1:?plan file}
granmix=${2:-build/apps/granmix}
mkdir -p validation/runs
while read -r name args; do
  [[ -z $name || $name == \#* ]] && continue
  out=validation/runs/$name
  mkdir -p "$(dirname "$out")"
  if [[ -f $out/summary.json ]]; then echo "skip $name (done)"; continue; fi
  echo "run  $name: granmix shear $args"
  start=$SECONDS
  # shellcheck disable=SC2086
  if [[ -f $out/checkpoint.h5 ]]; then "$granmix" shear --resume "$out" --quiet >"$out.log" 2>&1
  else "$granmix" shear $args --out "$out" --force --quiet >"$out.log" 2>&1; fi
  echo "     $name exit $? in $((SECONDS - start)) s"
done <"$plan"
