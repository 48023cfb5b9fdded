"""Timings of the gait10dof18musc walk (151 frames): Sinew from Python, the
`sinew` command line, and OpenSim 4.6's Python API, in the same run.

    python examples/python/benchmark.py [--sinew target/release/sinew] [--opensim-python /path/to/python]

Python calls are timed in-process, with the files read inside the call
(best of 3) and with inputs already read (best of 5): the latter against
the solve time the command line prints (best of 5) is the calling
overhead of the bindings. The command line and OpenSim are also timed as
whole processes (their start-up and file writing included). A benchmark,
not a test: it asserts nothing about speed.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import sinew

ROOT = Path(__file__).resolve().parents[2]
D = ROOT / "tests" / "data"
MODEL = D / "models/gait10dof18musc/subject01.osim"
TRC = D / "formats/subject01_walk.trc"
IK_SETUP = D / "ik/gait10dof18musc/walk_Setup_IK.xml"
GRF = D / "id/gait10dof18musc/subject01_walk_grf.xml"
Q = D / "id/gait10dof18musc/subject01_walk_IK_os46.mot"
ACT = D / "so/gait10dof18musc/gait10dof_Reserve_Actuators.xml"
SO_SETUP = D / "so/gait10dof18musc/setup_SO.xml"


def best(f, n=3):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def wall(cmd, cwd=None):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError(f"{cmd[0]} failed: {r.stderr[-2000:]}")
    return time.perf_counter() - t0, r.stderr


OPENSIM = r'''
import sys, time, opensim as osim
osim.Logger.removeFileSink(); osim.Logger.setLevelString("error")
stage, model, trc, ik_setup, grf, q, so_setup, out = sys.argv[1:]
t0 = time.perf_counter()
if stage == "ik":
    m = osim.Model(model)  # kept alive: the tool does not own it
    t = osim.InverseKinematicsTool(ik_setup); t.setModel(m); t.setMarkerDataFileName(trc)
    t.setOutputMotionFileName(out + "/q.mot"); t.setResultsDir(out); t.run()
elif stage == "id":
    m = osim.Model(model)
    t = osim.InverseDynamicsTool(); t.setModel(m); t.setCoordinatesFileName(q)
    t.setExternalLoadsFileName(grf); t.setLowpassCutoffFrequency(6); t.setStartTime(0); t.setEndTime(2.5)
    ex = osim.ArrayStr(); ex.append("Muscles"); t.setExcludedForces(ex)
    t.setResultsDir(out); t.setOutputGenForceFileName("tau.sto"); t.run()
else:
    # OpenSim's own SO setup of these inputs (paths relative to its folder).
    t = osim.AnalyzeTool(so_setup); t.setResultsDir(out); t.run()
print(time.perf_counter() - t0)
'''


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sinew", default=os.environ.get("SINEW_BIN", str(ROOT / "target/release/sinew")))
    ap.add_argument("--opensim-python", default="/work/osimvenv/bin/python")
    a = ap.parse_args()
    model = sinew.Model.load(MODEL)
    # In-memory inputs: the call alone (what the CLI's solve time measures).
    markers, q = sinew.read_trc(TRC), sinew.read_storage(Q)
    mem = {
        "ik": best(lambda: sinew.ik(model, markers, tasks=IK_SETUP, time_range=(0, 2.5)), 5),
        "id": best(lambda: sinew.inverse_dynamics(model, q, external_loads=GRF, lowpass_hz=6.0, time_range=(0, 2.5)), 5),
        "so": best(lambda: sinew.static_optimization(model, q, external_loads=GRF, actuators=[ACT], lowpass_hz=6.0,
                                                      time_range=(0, 2.5)), 5),
    }
    py = {
        "ik": best(lambda: sinew.ik(model, TRC, tasks=IK_SETUP, time_range=(0, 2.5))),
        "id": best(lambda: sinew.inverse_dynamics(model, Q, external_loads=GRF, lowpass_hz=6.0, time_range=(0, 2.5))),
        "so": best(lambda: sinew.static_optimization(model, Q, external_loads=GRF, actuators=[ACT], lowpass_hz=6.0,
                                                     time_range=(0, 2.5))),
    }
    cli, solve = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
      if Path(a.sinew).is_file():
        cli["ik"], err = wall([a.sinew, "ik", "--setup", IK_SETUP, "--out", f"{tmp}/q.mot", "--results-dir", tmp])
        solve["ik"] = min(float(re.search(r"solved in ([0-9.]+) s", wall([a.sinew, "ik", "--setup", IK_SETUP, "--out",
                          f"{tmp}/q.mot", "--results-dir", tmp])[1]).group(1)) for _ in range(5))
        cli["id"], _ = wall([a.sinew, "id", "--model", MODEL, "--coordinates", Q, "--external-loads", GRF.name,
                             "--lowpass-hz", "6", "--time", "0", "2.5", "--out", f"{tmp}/tau.sto"], cwd=GRF.parent)
        so_cmd = [a.sinew, "so", "--model", MODEL, "--coordinates", Q, "--external-loads", GRF, "--actuators", ACT,
                  "--lowpass-hz", "6", "--time", "0", "2.5", "--out-dir", tmp]
        cli["so"], err = wall(so_cmd)
        solve["so"] = min([float(re.search(r"actuators in ([0-9.]+) s", err).group(1))]
                          + [float(re.search(r"actuators in ([0-9.]+) s", wall(so_cmd)[1]).group(1)) for _ in range(4)])
        id_cmd = [a.sinew, "id", "--model", MODEL, "--coordinates", Q, "--external-loads", GRF.name, "--lowpass-hz", "6",
                  "--time", "0", "2.5", "--out", f"{tmp}/tau.sto"]
        solve["id"] = min(float(re.search(r"coordinates in ([0-9.]+) s", wall(id_cmd, cwd=GRF.parent)[1]).group(1))
                          for _ in range(5))
      osim = {}
      if Path(a.opensim_python).exists():
        for stage in ("ik", "id", "so"):
            with tempfile.TemporaryDirectory() as o:
                r = subprocess.run([a.opensim_python, "-c", OPENSIM, stage, MODEL, TRC, IK_SETUP, GRF, Q, SO_SETUP, o],
                                   cwd=o, capture_output=True, text=True)
                osim[stage] = float(r.stdout.strip().splitlines()[-1]) if r.returncode == 0 else float("nan")
                if r.returncode:
                    print(f"OpenSim {stage} failed: {r.stderr[-500:]}", file=sys.stderr)
    print(f"{'stage':6} {'python call':>12} {'in memory':>10} {'CLI solve':>10} {'overhead':>9} {'CLI process':>12} "
          f"{'OpenSim (Python API)':>21}")
    for s in ("ik", "id", "so"):
        sv = f"{solve[s]:10.4f}" if s in solve else f"{'-':>10}"
        ov = f"{100 * (mem[s] / solve[s] - 1):+8.1f}%" if s in solve else f"{'-':>9}"
        print(f"{s:6} {py[s]:12.4f} {mem[s]:10.4f} {sv} {ov} {cli.get(s, float('nan')):12.4f} "
              f"{osim.get(s, float('nan')):21.4f}")
    print(f"(seconds; python {sys.version.split()[0]}, sinew {sinew.__version__}; 'python call' reads the files inside "
          "the call, 'in memory' takes read inputs; 'CLI solve' is the time the CLI prints (IK: the solve; ID: model, "
          "files and solve; SO: the tool run), best of 5; overhead = in memory / CLI solve - 1)")


if __name__ == "__main__":
    main()
