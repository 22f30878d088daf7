#!/usr/bin/env python3
"""Refresh the generated parts of docs/finite-size.md from a run of validation/finite_size.py.

The finite-size page mixes prose (written by hand: what the data say) with blocks that are pure output
of the study: the per-series tables and fits, the seed-scatter line, the cell-size law list, the
D_inf table, the law-against-calibration-sweeps table and the transcript of `granmix closure eval`.
Copying those by hand after every finished case is where numbers go stale, so this script rewrites
them, and only them, in place (the prose is left for a person to revise).

Usage: validation/finite_size.py > fs.txt
       validation/update_finite_size_doc.py fs.txt [docs/finite-size.md] [build/apps/granmix]
"""
import pathlib
import shlex
import subprocess
import sys

# Where the cell-size part of `granmix closure eval` output begins.
CELL_LINES_FROM = "calibrated in a"

def between(lines, start_prefix, stop_prefix, what):
    """Index range [start, stop) of the lines from the first starting with start_prefix to the next
    one starting with stop_prefix."""
    try:
        start = next(i for i, l in enumerate(lines) if l.startswith(start_prefix))
        stop = next(i for i in range(start + 1, len(lines)) if lines[i].startswith(stop_prefix))
    except StopIteration:
        sys.exit(f"update_finite_size_doc: {what}: no block from '{start_prefix}' to '{stop_prefix}'")
    return start, stop


def table_at(lines, header_prefix, what):
    """Index range of the markdown table whose header line starts with header_prefix."""
    start, _ = between(lines, header_prefix, "|", what)
    stop = start
    while stop < len(lines) and lines[stop].startswith("|"):
        stop += 1
    return start, stop


def listed_after(study, heading_prefix, item_prefix):
    """The indented items under a heading of the study output, as markdown list lines."""
    start = next((i for i, l in enumerate(study) if l.startswith(heading_prefix)), None)
    if start is None:
        sys.exit(f"update_finite_size_doc: no '{heading_prefix}' in the study output")
    items = []
    for l in study[start + 1:]:
        if not l.startswith(item_prefix):
            break
        items.append("- " + l.strip())
    return items


def list_range(doc, anchor, what):
    """Index range of the markdown list that follows the paragraph containing anchor."""
    i = next((i for i, l in enumerate(doc) if anchor in l), None)
    if i is None:
        sys.exit(f"update_finite_size_doc: page {what}: no paragraph with '{anchor}'")
    while i < len(doc) and not doc[i].startswith("- "):
        i += 1
    stop = i
    while stop < len(doc) and doc[stop].startswith("- "):
        stop += 1
    return i, stop


def replace(doc, doc_range, new_lines):
    start, stop = doc_range
    doc[start:stop] = new_lines


def closure_eval_transcript(doc, granmix):
    """Re-run every `$ granmix closure eval ...` line of the page and put its output below it."""
    out = []
    i = 0
    while i < len(doc):
        line = doc[i]
        out.append(line)
        i += 1
        stripped = line.strip()
        if not stripped.startswith("$ granmix closure eval"):
            continue
        indent = line[: len(line) - len(line.lstrip())]
        args = shlex.split(stripped[len("$ granmix "):])
        run = subprocess.run([granmix, *args], capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"update_finite_size_doc: '{stripped[2:]}' failed (exit {run.returncode}): "
                     f"{run.stderr.strip()}")
        # Warnings go to stderr before the result, as a terminal shows them; of the result only the
        # cell-size part is kept (the page says so), the closure's own values are in docs/closure.md.
        result = run.stdout.splitlines()
        first = next((k for k, l in enumerate(result) if l.strip().startswith(CELL_LINES_FROM)), None)
        if first is None:
            sys.exit(f"update_finite_size_doc: '{stripped[2:]}' printed no '{CELL_LINES_FROM}' line")
        shown = [l for l in run.stderr.splitlines() if l] + [l for l in result[first:] if l]
        out.extend(indent + l for l in shown)
        while i < len(doc) and doc[i].startswith(indent) and doc[i].strip() and \
                not doc[i].strip().startswith("$"):
            i += 1  # the old transcript
    return out


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    study = pathlib.Path(sys.argv[1]).read_text().splitlines()
    page = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "docs/finite-size.md")
    granmix = sys.argv[3] if len(sys.argv) > 3 else "build/apps/granmix"
    doc = page.read_text().splitlines()

    s, e = between(study, "### I = ", "The cell-size law (per series", "per-series results")
    results = study[s:e]
    while results and not results[-1].strip():
        results.pop()
    d, f = between(doc, "### I = ", "![quantities against L]", "page results")
    replace(doc, (d, f), results + [""])

    scatter = next((l for l in study if l.startswith("Seed scatter of D_E")), None)
    if scatter is None:
        sys.exit("update_finite_size_doc: no seed-scatter line in the study output")
    i = next(i for i, l in enumerate(doc) if l.startswith("Seed scatter of D_E"))
    doc[i] = scatter

    left_out = listed_after(study, "Left out, shear not homogeneous", "  I = ")
    replace(doc, list_range(doc, "are left out of the series", "left-out list"), left_out)
    law = listed_after(study, "The cell-size law (per series", "  I = ")
    replace(doc, list_range(doc, "covered. The law as", "law list"), law)

    for header in ("| I | C | form | D_∞/(γ̇d²)", "| I | C | measured D_E(100)/D_E(40)"):
        s, e = table_at(study, header, "study table " + header)
        replace(doc, table_at(doc, header, "page table " + header), study[s:e])

    doc = closure_eval_transcript(doc, granmix)
    tmp = page.with_suffix(".md.tmp")
    tmp.write_text("\n".join(doc) + "\n")
    tmp.replace(page)  # nothing half-written if any step above failed
    print(f"updated {page}: left-out cases ({len(left_out)}), results, seed scatter, law ({len(law)} series), "
          "two tables, closure eval")


if __name__ == "__main__":
    main()
