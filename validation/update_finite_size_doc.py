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


def find_line(lines, test, what, start=0):
    """Index of the first line from `start` on for which test(line) holds; exits naming `what` if none."""
    index = next((i for i in range(start, len(lines)) if test(lines[i])), None)
    if index is None:
        sys.exit(f"update_finite_size_doc: no {what}")
    return index


def between(lines, start_prefix, stop_prefix, what):
    """Index range [start, stop) of the lines from the first starting with start_prefix to the next
    one starting with stop_prefix."""
    start = find_line(lines, lambda l: l.startswith(start_prefix), f"{what} ('{start_prefix}')")
    stop = find_line(lines, lambda l: l.startswith(stop_prefix), f"end of {what} ('{stop_prefix}')", start + 1)
    return start, stop


def run_of_lines(lines, start, prefix):
    """End of the run of lines from `start` that all begin with prefix."""
    stop = start
    while stop < len(lines) and lines[stop].startswith(prefix):
        stop += 1
    return stop


def table_at(lines, header_prefix, what):
    """Index range of the markdown table whose header line starts with header_prefix."""
    start = find_line(lines, lambda l: l.startswith(header_prefix), what)
    return start, run_of_lines(lines, start, "|")


def listed_after(study, heading_prefix, item_prefix):
    """The indented items under a heading of the study output, as markdown list lines."""
    start = find_line(study, lambda l: l.startswith(heading_prefix), f"'{heading_prefix}' in the study output")
    stop = run_of_lines(study, start + 1, item_prefix)
    return ["- " + l.strip() for l in study[start + 1:stop]]


def list_range(doc, anchor, what):
    """Index range of the markdown list that follows the paragraph containing anchor."""
    paragraph = find_line(doc, lambda l: anchor in l, f"page {what}: paragraph with '{anchor}'")
    start = find_line(doc, lambda l: l.startswith("- "), f"page {what}: list after '{anchor}'", paragraph)
    return start, run_of_lines(doc, start, "- ")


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
        first = find_line(result, lambda l: l.strip().startswith(CELL_LINES_FROM),
                          f"'{CELL_LINES_FROM}' line in the output of '{stripped[2:]}'")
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

    is_scatter = lambda l: l.startswith("Seed scatter of D_E")
    doc[find_line(doc, is_scatter, "seed-scatter line on the page")] = \
        study[find_line(study, is_scatter, "seed-scatter line in the study output")]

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
