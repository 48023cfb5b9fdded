#!/usr/bin/env python3
"""Copy the latest benchmark run (tools/bench/RESULTS.md) into README.md's
"Benchmarks" section: the run's machine and date lines, the paragraph of
tools/bench/README_NOTE.md (what the run shows, written by hand for each run),
the main table with the whole-process columns, the thread-scaling table and
the targets.

    python3 tools/bench/update_readme.py

Replaces the README's lines from "- Machine:" through "N of M targets met.".
"""
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))


def section(lines, title):
    """The table lines under a `## title` heading."""
    i = next(k for k, l in enumerate(lines) if l.strip() == f"## {title}")
    out = []
    for l in lines[i + 1:]:
        if l.startswith("## "):
            break
        if l.startswith("|"):
            out.append(l)
        elif out:
            break
    return out


def cells(row):
    return [c.strip() for c in row.strip().strip("|").split("|")]


def main():
    res = open(os.path.join(ROOT, "tools/bench/RESULTS.md")).read().splitlines()
    note = open(os.path.join(ROOT, "tools/bench/README_NOTE.md")).read().strip()
    header = [l for l in res if re.match(r"- (Machine:|Date:|OpenSim |Load average )", l)]
    first = next(k for k, l in enumerate(res) if l.startswith("| what | frames |"))
    main_rows = []
    for l in res[first:]:
        if not l.startswith("|"):
            break
        main_rows.append(l)
    head = cells(main_rows[0])
    keep = [head.index(c) for c in ["what", "Sinew process", "OpenSim tool.run", "OpenSim process", "tool.run ÷ Sinew", "process ÷ Sinew"]]
    names = ["what", "Sinew whole process s", "OpenSim tool.run s", "OpenSim process s", "tool.run ÷ Sinew", "process ÷ Sinew"]
    table = ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]
    for r in main_rows[2:]:
        c = cells(r)
        table.append("| " + " | ".join(c[k] for k in keep) + " |")
    scaling = section(res, "Thread scaling (1 → 2 threads, whole process)")
    targets = section(res, "Targets")
    met = next(l for l in res if re.match(r"\d+ of \d+ targets met\.", l))
    block = header + ["", note, "", "Medians (minima) over the repeats, from that run:", ""] + table
    block += ["", "Thread scaling, 1 → 2 threads (whole process):", ""] + scaling
    block += ["", "Targets of that run:", ""] + targets + ["", met]
    readme_path = os.path.join(ROOT, "README.md")
    readme = open(readme_path).read().splitlines()
    a = next(k for k, l in enumerate(readme) if l.startswith("- Machine:"))
    b = next(k for k, l in enumerate(readme) if k > a and re.match(r"\d+ of \d+ targets met\.", l))
    readme[a:b + 1] = block
    open(readme_path, "w").write("\n".join(readme) + "\n")
    print(f"README.md: benchmark block replaced ({len(block)} lines)", file=sys.stderr)


if __name__ == "__main__":
    main()
