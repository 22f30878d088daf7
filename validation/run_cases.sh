#!/usr/bin/env bash
# Runs the granmix shear cases listed in a plan file (one case a line: NAME ARGS...) into
# validation/runs/NAME, one after another, skipping cases that already finished (summary.json).
# A case whose summary is already kept as data (data/studies/STUDY/<case>.json, written by
# validation/archive_cases.py) is skipped too when STUDY is given, so a study whose run directories were
# lost with a session is not rerun. Two runners may share one plan: a case is locked (flock on
# validation/runs/NAME.lock, released when its runner exits, killed or not) while it runs, and the other
# runner moves on to the next case.
# Usage: validation/run_cases.sh validation/plans/dem.txt [granmix binary] [STUDY]
set -uo pipefail
plan=${1:?plan file}
granmix=${2:-build/apps/granmix}
archived=${3:+data/studies/$3}
mkdir -p validation/runs
while read -r name args; do
  [[ -z $name || $name == \#* ]] && continue
  out=validation/runs/$name
  mkdir -p "$(dirname "$out")"
  if [[ -f $out/summary.json ]]; then echo "skip $name (done)"; continue; fi
  if [[ -n $archived && -f $archived/$(basename "$name").json ]]; then echo "skip $name (archived in $archived)"; continue; fi
  exec {lock}>"$out.lock"
  if ! flock -n "$lock"; then echo "skip $name (running in another runner)"; exec {lock}>&-; continue; fi
  # Checked again under the lock: the other runner may have finished it since the test above.
  if [[ -f $out/summary.json ]]; then echo "skip $name (done)"; exec {lock}>&-; continue; fi
  echo "run  $name: granmix shear $args"
  start=$SECONDS
  # shellcheck disable=SC2086
  if [[ -f $out/checkpoint.h5 ]]; then "$granmix" shear --resume "$out" --quiet >"$out.log" 2>&1
  else "$granmix" shear $args --out "$out" --force --quiet >"$out.log" 2>&1; fi
  echo "     $name exit $? in $((SECONDS - start)) s"
  exec {lock}>&-
done <"$plan"
