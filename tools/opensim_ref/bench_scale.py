#!/usr/bin/env python3
"""Benchmark `sinew scale` against OpenSim 4.6's ScaleTool on the same setup, in the same run.

    cargo build --release --bin sinew
    /work/osimvenv/bin/python tools/opensim_ref/bench_scale.py [--case gait2392] [--repeats 5]

The case is a scale case of tests/data/scale/ (its inputs and `opensim-4.6/setup.xml`), copied to a
temporary folder. Two setups: as given (ModelScaler + MarkerPlacer) and without the `<MarkerPlacer>`
element (ModelScaler only; OpenSim then skips the placer). Each is run `--repeats` times in fresh
processes, alternating OpenSim and Sinew:

* OpenSim: `python -c "import opensim; ...; ScaleTool('setup.xml').run()"` with cwd = the setup's
  folder; `tool.run()` is timed inside the process (it loads the generic model and marker set, reads
  the static trial, scales, places the markers and writes every output), and the whole process from
  start to exit (Python start and `import opensim` included).
* Sinew: `target/release/sinew scale --setup setup.xml --timing` (plus `--lenient` when the setup
  names bodies the model lacks, which OpenSim ignores); the in-process time is the `total` of
  `--timing` (loading, scaling, placing, writing: what `run()` covers), the whole process likewise.

Prints medians (and minima) and the ratios OpenSim / Sinew. The machine is shared: run when it is quiet, or
with more repeats.
"""

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

OPENSIM = ("import time, opensim as o; o.Logger.removeFileSink(); o.Logger.setLevelString('error'); "
           "t = o.ScaleTool('setup.xml'); t0 = time.perf_counter(); t.run(); "
           "print('RUN_S', time.perf_counter() - t0)")


def prepare(tmp, case, placer):
    d = os.path.join(tmp, ("with" if placer else "without") + "_placer")
    os.makedirs(os.path.join(d, "run"))
    src = os.path.join(ROOT, "tests/data/scale", case)
    for f in os.listdir(src):
        if os.path.isfile(os.path.join(src, f)):
            shutil.copy(os.path.join(src, f), d)
    with open(os.path.join(src, "opensim-4.6/setup.xml")) as f:
        setup = f.read()
    if not placer:
        setup = re.sub(r"<MarkerPlacer.*?</MarkerPlacer>", "", setup, flags=re.S)
    with open(os.path.join(d, "run/setup.xml"), "w") as f:
        f.write(setup)
    return os.path.join(d, "run")


def timed(cmd, cwd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{cmd} failed:\n{r.stdout}{r.stderr}")
    return wall, r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="gait2392")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--sinew", default=os.path.join(ROOT, "target/release/sinew"))
    a = ap.parse_args()
    lenient = ["--lenient"] if a.case == "gait2392" else []
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for placer in (True, False):
            run_dir = prepare(tmp, a.case, placer)
            o_run, o_wall, s_run, s_wall = [], [], [], []
            for _ in range(a.repeats):
                wall, out = timed([sys.executable, "-c", OPENSIM], run_dir)
                o_wall.append(wall)
                o_run.append(float(re.search(r"RUN_S (\S+)", out).group(1)))
                wall, out = timed([a.sinew, "scale", "--setup", "setup.xml", "--timing"] + lenient, run_dir)
                s_wall.append(wall)
                s_run.append(float(re.search(r"total (\S+) ms", out).group(1)) / 1e3)
            m = statistics.median
            rows.append((placer, m(o_run), m(s_run), m(o_wall), m(s_wall), min(o_run), min(s_run), min(o_wall), min(s_wall)))
    print(f"case {a.case}, {a.repeats} fresh processes each, medians")
    print("| marker placer | OpenSim tool.run() | Sinew in-process | ratio | OpenSim process | Sinew process | ratio |")
    print("|---|---|---|---|---|---|---|")
    for placer, orun, srun, owall, swall, *mins in rows:
        print(f"| {'yes' if placer else 'no'} | {orun:.3f} s | {srun * 1e3:.1f} ms | {orun / srun:.0f}x | "
              f"{owall:.3f} s | {swall * 1e3:.1f} ms | {owall / swall:.0f}x |")
    print("minima:")
    for placer, *_, orun, srun, owall, swall in rows:
        print(f"| {'yes' if placer else 'no'} | {orun:.3f} s | {srun * 1e3:.1f} ms | {orun / srun:.0f}x | "
              f"{owall:.3f} s | {swall * 1e3:.1f} ms | {owall / swall:.0f}x |")


if __name__ == "__main__":
    main()
