#!/usr/bin/env bash
# A granmix calibrate sweep killed with SIGKILL (calibrate and its running case, as a process group)
# and rerun completes exactly the missing cases: the finished ones are skipped, every other case is
# run once, and the fit covers all of them. The cases are run by a slowed-down stand-in for
# `granmix shear` (tests/closure/fake_shear.cpp behind a 0.3 s sleep) so that the kill lands mid-sweep.
#   bash calibrate_kill_rerun.sh GRANMIX FAKE_SHEAR
set -uo pipefail
granmix=$(realpath "$1")
fake=$(realpath "$2")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
printf '#!/usr/bin/env bash\nsleep 0.3\nexec %q "$@"\n' "$fake" >"$work/slow_shear"
chmod +x "$work/slow_shear"
sweep=(calibrate --inertial-numbers 0.02,0.05,0.1,0.2 --cohesion-numbers 0,5 --grains 12x12 --jobs 1
       --bootstrap 0 --no-figures --quiet --shear-executable "$work/slow_shear" --out "$work/sweep")
cases=8
done_cases() { compgen -G "$work/sweep/cases/*/summary.json" | wc -l; }

GRANMIX_FAKE_SHEAR_LOG=$work/first.log setsid "$granmix" "${sweep[@]}" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 1000); do (($(done_cases) >= 3)) && break; sleep 0.01; done
kill -9 -- "-$pid"   # calibrate and the case it is running
wait "$pid" 2>/dev/null
finished_before=$(done_cases)
((finished_before >= 3 && finished_before < cases)) || fail "killed with $finished_before of $cases cases done"
[[ -f $work/sweep/closure.json ]] && fail "closure.json exists after the kill"
complete=$(for f in "$work"/sweep/cases/*/summary.json; do basename "$(dirname "$f")"; done | sort)

GRANMIX_FAKE_SHEAR_LOG=$work/second.log "$granmix" "${sweep[@]}" >"$work/rerun.out" 2>&1 ||
  fail "rerun failed: $(tail -3 "$work/rerun.out")"
rerun=$(awk '{print $2}' "$work/second.log" | sort)
all=$(cd "$work/sweep/cases" && ls | sort)
expected=$(comm -23 <(echo "$all") <(echo "$complete"))
[[ $rerun == "$expected" ]] || fail "rerun ran [$(echo $rerun)], expected the missing [$(echo $expected)]"
(($(done_cases) == cases)) || fail "$(done_cases) of $cases cases complete after the rerun"
/usr/bin/python3 - "$work/sweep/closure.json" "$cases" <<'PY' || fail "closure.json does not fit every case"
import json, sys
doc = json.load(open(sys.argv[1]))
assert len(doc["cases"]) == int(sys.argv[2]) and doc["fit"]["missing_cases"] == [], doc["fit"]
PY
echo "killed with $finished_before of $cases cases done; the rerun ran only the $(echo "$expected" | wc -l) missing" \
     "($(echo $expected)) and fitted all $cases"
