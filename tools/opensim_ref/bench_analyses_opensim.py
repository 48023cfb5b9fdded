#!/usr/bin/env python3
"""Time OpenSim 4.6's AnalyzeTool on a setup, for the speed comparison with
`sinew analyze --setup` on the same file (`tools/bench/analyses.sh`).

    /work/osimvenv/bin/python tools/opensim_ref/bench_analyses_opensim.py SETUP.xml [REPEATS]

Each repeat is a fresh Python process whose working directory is the
setup's folder (as OpenSim resolves the setup's paths), writing its results
into a temporary folder so nothing lands in the repository. Prints, per
repeat and as medians: `AnalyzeTool(setup).run()` time, whole-process wall
time (start to exit, `import opensim` included), and frames/s of the first
analysis's output.
"""
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

CHILD = r"""
import json, os, sys, time
import opensim as o
o.Logger.removeFileSink()
o.Logger.setLevelString("error")
t = time.perf_counter()
tool = o.AnalyzeTool(sys.argv[1])
t1 = time.perf_counter()
ok = tool.run()
t2 = time.perf_counter()
print("TIMING " + json.dumps({"ok": bool(ok), "construct_s": t1 - t, "run_s": t2 - t1}))
"""


def rows_of(folder):
    for name in sorted(os.listdir(folder)):
        if name.endswith(".sto"):
            text = open(os.path.join(folder, name)).read()
            m = re.search(r"nRows=(\d+)", text)
            if m:
                return name, int(m.group(1))
    return None, 0


def main():
    setup = os.path.abspath(sys.argv[1])
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    folder = os.path.dirname(setup)
    runs = []
    for _ in range(repeats):
        tmp = tempfile.mkdtemp()
        text = open(setup).read()
        text = re.sub(r"<results_directory>[^<]*</results_directory>", f"<results_directory>{tmp}</results_directory>", text)
        copy = os.path.join(folder, f".bench_{os.getpid()}.xml")
        with open(copy, "w") as f:
            f.write(text)
        try:
            start = time.perf_counter()
            p = subprocess.run([sys.executable, "-c", CHILD, os.path.basename(copy)], cwd=folder, capture_output=True, text=True)
            wall = time.perf_counter() - start
        finally:
            os.remove(copy)
        line = [l for l in p.stdout.splitlines() if l.startswith("TIMING ")]
        if p.returncode != 0 or not line:
            raise SystemExit(p.stderr[-2000:])
        t = json.loads(line[-1][7:])
        t["process_s"] = wall
        t["file"], t["rows"] = rows_of(tmp)
        shutil.rmtree(tmp, ignore_errors=True)
        runs.append(t)
    run = statistics.median(r["run_s"] for r in runs)
    proc = statistics.median(r["process_s"] for r in runs)
    rows = runs[0]["rows"]
    runs_s = ", ".join("%.3f" % r["run_s"] for r in runs)
    procs_s = ", ".join("%.3f" % r["process_s"] for r in runs)
    print(f"OpenSim 4.6 AnalyzeTool {os.path.relpath(setup)}: tool.run {runs_s} s (median {run:.3f}), "
          f"process {procs_s} s (median {proc:.3f}); {rows} rows in {runs[0]['file']} ({rows / run:.1f} frames/s)")
    print("JSON " + json.dumps({"setup": setup, "median_run_s": run, "median_process_s": proc, "rows": rows, "runs": runs}))


if __name__ == "__main__":
    main()
