#!/usr/bin/env python3
"""Analyses benchmark: `sinew analyze --setup` against OpenSim 4.6's
AnalyzeTool on the same setups, in the same run: the gait2392 JointReaction
(19 reactions on SO forces) and the gait2392 analyses (Kinematics,
MuscleAnalysis of 92 muscles, BodyKinematics, 2 × PointKinematics), each on
the window of OpenSim's reference run (0.7-0.9 s: 21 and 13 frames) and over
the whole trial (tools/bench/setups/*_trial.xml: 150 and 211 frames).

    cargo build --release
    OSIM_PY=/work/osimvenv/bin/python python3 tools/bench/analyses.py [REPEATS] [OSIM_REPEATS]

(`tools/bench/analyses.sh` runs this.) Per setup, Sinew runs REPEATS
processes (default 31) and OpenSim OSIM_REPEATS fresh Python processes
(default 5; tools/opensim_ref/bench_setup_opensim.py), interleaved: the
Sinew runs are split into OSIM_REPEATS rounds, each followed by one OpenSim
run, so that both tools sample the same stretches of a machine whose speed
drifts over minutes (on the 2-core VM the same Sinew process took 22 ms in
one stretch and 30 ms in another). Both are timed the same way:
  * solve: the analyses alone (Sinew's in-process time of the run after
    loading, which includes the coordinate splines, read from the same
    processes; OpenSim's tool.run() with the model already loaded);
  * whole process: wall time (median and best) and CPU time (user +
    system, all threads, getrusage of the child), each run writing into a
    new folder (as each OpenSim run does);
and the ratios OpenSim / Sinew. The load average is printed before and
after.
"""
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SETUPS = [
    "tests/data/analyses/gait2392/jointreaction/setup.xml",
    "tests/data/analyses/gait2392/analyses/setup.xml",
    "tools/bench/setups/gait2392_jointreaction_trial.xml",
    "tools/bench/setups/gait2392_analyses_trial.xml",
]


def load_average():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def sinew_once(binary, setup, out):
    """One `sinew analyze` process: wall and CPU seconds, frames and the in-process solve seconds."""
    shutil.rmtree(out, ignore_errors=True)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run([binary, "analyze", "--setup", setup, "--out-dir", out], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit(f"sinew analyze --setup {setup}: exit status {p.returncode}\n{p.stderr}")
    m = re.search(r"on (\d+) frames in ([0-9.]+) s", p.stderr)
    if not m:
        raise SystemExit(f"sinew analyze --setup {setup}: no 'on N frames in T s' line\n{p.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "frames": int(m.group(1)), "solve_s": float(m.group(2))}


def opensim_once(python, setup):
    """One fresh OpenSim process (tools/opensim_ref/bench_setup_opensim.py with one repeat)."""
    script = os.path.join(ROOT, "tools", "opensim_ref", "bench_setup_opensim.py")
    p = subprocess.run([python, script, setup, "1"], capture_output=True, text=True, cwd=ROOT)
    line = [l for l in p.stdout.splitlines() if l.startswith("JSON ")]
    if p.returncode != 0 or not line:
        raise SystemExit(f"OpenSim on {setup}: exit status {p.returncode}\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    return json.loads(line[-1][5:])["runs"][0]


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 31
    osim_repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    binary = os.path.join(target, "release", "sinew")
    python = os.environ.get("OSIM_PY")
    rounds = max(1, osim_repeats) if python else 1
    print(f"load average: {load_average()}")
    tmp = tempfile.mkdtemp(prefix="sinew_analyses_bench_")
    try:
        for setup in SETUPS:
            path = os.path.join(ROOT, setup)
            sinew, osim = [], []
            for k in range(rounds):
                # Spread REPEATS over the rounds (the first rounds take the remainder).
                n = repeats // rounds + (1 if k < repeats % rounds else 0)
                sinew.extend(sinew_once(binary, path, os.path.join(tmp, "out")) for _ in range(n))
                if python:
                    osim.append(opensim_once(python, path))
            med = lambda key: statistics.median(r[key] for r in sinew)
            best = lambda key: min(r[key] for r in sinew)
            s_solve, s_solve_min = med("solve_s"), best("solve_s")
            s_wall, s_wall_min, s_cpu = med("wall_s"), best("wall_s"), med("cpu_s")
            print(f"Sinew {setup}: {sinew[0]['frames']} frames; solve median {s_solve:.5f} s (best {s_solve_min:.5f}); "
                  f"process wall median {s_wall:.4f} s (best {s_wall_min:.4f}), CPU median {s_cpu:.4f} s; {len(sinew)} runs")
            if not osim:
                continue
            o_run = statistics.median(r["run_s"] for r in osim)
            o_run_min = min(r["run_s"] for r in osim)
            o_wall = statistics.median(r["process_s"] for r in osim)
            o_wall_min = min(r["process_s"] for r in osim)
            o_cpu = statistics.median(r["process_cpu_s"] for r in osim)
            runs_s = ", ".join("%.3f" % r["run_s"] for r in osim)
            procs_s = ", ".join("%.3f" % r["process_s"] for r in osim)
            rows = osim[0].get("frames", 0)
            print(f"OpenSim 4.6 AnalyzeTool.run {setup}: {runs_s} s (median {o_run:.3f}), process {procs_s} s "
                  f"(median {o_wall:.3f}, CPU {o_cpu:.3f}); {rows} rows in {osim[0].get('file')} ({rows / o_run:.1f} frames/s)")
            print(f"ratio (OpenSim / Sinew): solve {o_run / s_solve:.0f}× (medians; {o_run_min / s_solve_min:.0f}× best/best); "
                  f"whole process wall {o_wall / s_wall:.0f}× (medians; {o_wall_min / s_wall_min:.0f}× best/best), CPU {o_cpu / s_cpu:.0f}×")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"load average: {load_average()}")


if __name__ == "__main__":
    main()
