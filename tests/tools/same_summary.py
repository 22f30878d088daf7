#!/usr/bin/python3
"""Shared by the shell tests: exits 0 when two `granmix shear` summary.json files are equal but for what
may differ between identical runs (the wall-clock `performance` block and the `files` list), else
prints the top-level keys that differ and exits 1.

Usage: /usr/bin/python3 tests/tools/same_summary.py A/summary.json B/summary.json [MESSAGE]
"""
import json
import sys

a, b = (json.load(open(path)) for path in sys.argv[1:3])
for summary in (a, b):
    summary.pop("performance", None)
    summary.pop("files", None)
if a != b:
    for key in sorted(set(a) | set(b)):
        if a.get(key) != b.get(key):
            print("differs:", key)
    sys.exit(1)
if len(sys.argv) > 3:
    print(sys.argv[3])
