#!/usr/bin/env bash
# A tiny end-to-end demo (144 grains, 4 strains): DEM, two continuum runs, comparison, figures and
# report.html, and the modulated panel (a --modulation DEM run compared with the closure as a local law)
# — every file the report promises is produced.
set -euo pipefail
granmix=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$granmix" demo --grains 12x12 -I 0.2 -C 2 --strain 4 --transient-strain 0.5 --out "$work/demo" >"$work/log" 2>&1 || {
  cat "$work/log"; exit 1; }
missing=0
for f in summary.json report.html figures/profiles.png figures/sigma2.png figures/grains.png figures/profile_error.png \
         dem/summary.json dem/run.h5 continuum/fields.h5 continuum/summary.json continuum-bagnold/fields.h5 \
         local/dem/summary.json local/heterogeneous.json local/heterogeneous.png local/report.html; do
  [[ -s $work/demo/$f ]] || { echo "missing: $f"; missing=1; }
done
grep -q "report at" "$work/log" || { echo "demo did not say where the report is"; missing=1; }
/usr/bin/python3 - "$work/demo/summary.json" <<'PY' || missing=1
import json, math, sys
s = json.load(open(sys.argv[1]))
for key in ("D_mix_dem", "D_mix_continuum", "relative_error", "bagnold_relative_error", "fickian_from_strain"):
    assert math.isfinite(s[key]), key
assert s["D_mix_dem"] > 0 and s["D_mix_continuum"] > 0
local = json.load(open(sys.argv[1].replace("summary.json", "local/heterogeneous.json")))
assert local["modulation"] == 0.085 and set(local["laws"]) >= {"closure", "bagnold", "constant"}
for name, law in local["laws"].items():
    assert len(law["diffusivity_propagator"]) == len(local["y"]) and all(d > 0 for d in law["diffusivity_propagator"]), name
print("demo summary: D_mix DEM %.3f, continuum %.3f, relative error %+.0f%%" %
      (s["D_mix_dem"], s["D_mix_continuum"], 100 * s["relative_error"]))
PY
# The report reads cleanly: no Python bytes reprs (b'...', from fixed-length HDF5 strings), no
# 17-digit echoes of numbers (0.050000000000000003), and every figure it links exists.
/usr/bin/python3 - "$work/demo" "$work/log" <<'PY' || missing=1
import os, re, sys
directory, log = sys.argv[1], sys.argv[2]
html = open(os.path.join(directory, "report.html")).read()
problems = []
if re.search(r"\bb'[^']*'", html) or re.search(r'\bb"[^"]*"', html):
    problems.append("a Python bytes repr b'...' in report.html")
for text, name in ((html, "report.html"), (open(log).read(), "the demo's output")):
    long = re.findall(r"\d\.\d{15,}", text)
    if long:
        problems.append(f"17-digit numbers in {name}: {long[:3]}")
links = re.findall(r'(?:src|href)="([^"#:]+)"', html)
if not any(link.endswith(".png") for link in links):
    problems.append("report.html links no figure")
if not any(link.startswith("local/") for link in links):
    problems.append("report.html has no modulated (local-law) panel")
for link in links:
    if not os.path.isfile(os.path.join(directory, link)):
        problems.append(f"report.html links {link}, which does not exist")
for p in problems:
    print("report:", p)
sys.exit(1 if problems else 0)
PY
exit $missing
