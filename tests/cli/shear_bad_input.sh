#!/usr/bin/env bash
# Bad input to granmix shear: exit code 2, one line on stderr naming the parameter, and the output
# directory left untouched.
set -uo pipefail
granmix=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
expect_bad() {
  local expect=$1; shift
  rm -rf "$work/out"
  "$granmix" shear "$@" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  local lines
  lines=$(wc -l <"$work/stderr")
  if [[ $rc -ne 2 ]] || ! grep -q -- "$expect" "$work/stderr" || [[ $lines -ne 1 ]] || [[ -e $work/out ]]; then
    echo "FAIL: granmix shear $* -> rc=$rc, stderr: $(cat "$work/stderr")"
    failures=$((failures + 1))
  fi
}
expect_bad "inertial_number" -I 0 --out "$work/out"
expect_bad "inertial_number" -I 1.5 --out "$work/out"
expect_bad "cohesion_number" -C -1 --out "$work/out"
expect_bad "grains" --grains 3x40 --out "$work/out"
expect_bad "grains" --grains 40by40 --out "$work/out"
expect_bad "measure_strain" --strain 0 --out "$work/out"
expect_bad "measure_strain" --strain -2 --out "$work/out"
expect_bad "threads" --threads 0 --out "$work/out"
expect_bad "friction_cap" --friction-cap sticky --out "$work/out"
expect_bad "--no-such-flag" --no-such-flag --out "$work/out"
expect_bad "--out" -I 0.1
expect_bad "inertial-number" -I abc --out "$work/out"
printf 'inertial_number = 0.1\nnot_a_key = 3\n' >"$work/unknown.toml"
expect_bad "not_a_key" --config "$work/unknown.toml" --out "$work/out"
printf 'inertial_number = = 0.1\n' >"$work/broken.toml"
expect_bad "broken.toml" --config "$work/broken.toml" --out "$work/out"
printf 'grains_x = "forty"\n' >"$work/type.toml"
expect_bad "grains_x" --config "$work/type.toml" --out "$work/out"
expect_bad "does not exist" --config "$work/missing.toml" --out "$work/out"
expect_bad "resume" --resume "$work/nothing-here"
expect_bad "GB of memory" --grains 20000x20000 --out "$work/out"
# An existing result is not overwritten without --force.
mkdir -p "$work/existing" && echo '{}' >"$work/existing/summary.json"
"$granmix" shear --out "$work/existing" >/dev/null 2>"$work/stderr"
if [[ $? -ne 2 ]] || [[ $(cat "$work/existing/summary.json") != '{}' ]]; then
  echo "FAIL: existing result overwritten or wrong exit code"; failures=$((failures + 1))
fi
if ((failures)); then echo "$failures bad-input cases failed"; exit 1; fi
echo "all bad-input cases refused with exit code 2 and nothing written"
