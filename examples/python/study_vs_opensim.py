"""A 32-trial IK -> ID -> SO batch three ways, timed in one run: through
``sinew.run_study`` (study_batch.py), through ``sinew run`` (the command
line on the same study file), and through OpenSim 4.6's Python API in a
loop (opensim_batch.py). Writes a Markdown table.

    python examples/python/study_vs_opensim.py [--trials 32] [--threads 2] [--repeats 3]
        [--sinew target/release/sinew] [--opensim-python /work/osimvenv/bin/python] [--md OUT.md]

The trials are windows of the bundled gait10dof18musc walk (walk_trials.py:
trial k = frames k..k+90, 1.5 s at 60 Hz), every one different. Measured:

* whole process: interpreter (or binary) start, imports, model loading,
  every file read and written;
* solve only: the time inside the stages, summed over the trials: Sinew's
  per-stage seconds from each job's manifest (the stage's files read and
  written included), OpenSim's time inside each tool's ``run()``;
* the Python overhead of Sinew: the ``run_study`` call against the
  library's run inside it (``StudyResult.run_s``) and against ``sinew run
  --in-process --skip-check`` (the same work: jobs on threads of one
  process, no pre-flight) as a whole process, on the same study and thread
  count; and per stage call, the call's wall time against the library's
  time inside it (``solve_s``, in-memory inputs, medians of 30 calls). Plain ``sinew
  run`` (each job in a worker process, pre-flight checks) is timed too.

Sinew runs --repeats times per setting, the settings taking turns (the
best of each is reported); OpenSim runs once (its loop takes minutes). A benchmark, not a test: it asserts nothing
about speed.
"""

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))
import sinew  # noqa: E402
from study_batch import write_toml  # noqa: E402
from walk_trials import ACTUATORS, GRF_XML, IK_TASKS, MODEL, machine, make_trials, wall  # noqa: E402


def stage_seconds(study_root: Path) -> dict:
    """Per-stage seconds summed over the jobs' manifests."""
    out = {}
    for m in study_root.glob("*/manifest.json"):
        for s in json.loads(m.read_text())["stages"]:
            out[s["stage"]] = out.get(s["stage"], 0.0) + s["seconds"]
    return out


def call_overhead(trc: Path, calls_per_stage: int = 30) -> dict:
    """Per stage, over ``calls_per_stage`` calls on in-memory inputs: the median
    wall time of the call, the median library time inside it (``solve_s``)
    and the median of their difference (the Python side's time)."""
    model = sinew.Model.load(MODEL)
    markers = sinew.read_trc(trc)
    q = sinew.ik(model, markers, tasks=IK_TASKS).coordinates()
    calls = {
        "ik": lambda: sinew.ik(model, markers, tasks=IK_TASKS),
        "id": lambda: sinew.inverse_dynamics(model, q, external_loads=GRF_XML, lowpass_hz=6.0),
        "so": lambda: sinew.static_optimization(model, q, external_loads=GRF_XML, actuators=[ACTUATORS],
                                                lowpass_hz=6.0, threads=1),
    }
    out = {}
    for stage, f in calls.items():
        walls, libs = [], []
        for _ in range(calls_per_stage):
            t0 = time.perf_counter()
            r = f()
            walls.append(time.perf_counter() - t0)
            libs.append(r.solve_s)
        w, s = np.array(walls), np.array(libs)
        out[stage] = (float(np.median(w)), float(np.median(s)), float(np.median(w - s)))
    return out


def agreement(sinew_summary: pd.DataFrame, opensim: pd.DataFrame):
    """Largest |Sinew − OpenSim| of the peak joint moments and RMS muscle forces
    over the common trials, absolute and relative to the column's largest."""
    s = sinew_summary.set_index("job")
    rows = [r for r in opensim.index if r in s.index]
    out = {}
    for ours, theirs in (("id_peak_abs_", "peak_"), ("so_rms_force_n_", "rms_")):
        cols = [c for c in opensim.columns if c.startswith(theirs) and ours + c[len(theirs):] in s.columns]
        x = s.loc[rows, [ours + c[len(theirs):] for c in cols]].to_numpy(float)
        y = opensim.loc[rows, cols].to_numpy(float)
        d = np.abs(x - y)
        out[theirs] = (float(d.max()), float((d / np.abs(y).max(axis=0)).max()), len(cols))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=32)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sinew", default=os.environ.get("SINEW_BIN", str(ROOT / "target/release/sinew")))
    ap.add_argument("--opensim-python", default="/work/osimvenv/bin/python")
    ap.add_argument("--skip-opensim", action="store_true")
    ap.add_argument("--md", help="write the Markdown table here")
    ap.add_argument("--tmp", help="folder for the trials and outputs (e.g. /dev/shm: no disk in the timings)")
    a = ap.parse_args()
    a.sinew = os.path.abspath(a.sinew)
    a.opensim_python = os.path.abspath(a.opensim_python)  # not resolved: a venv's python is a symlink
    py = sys.executable
    n = a.trials
    with tempfile.TemporaryDirectory(dir=a.tmp) as tmp:
        tmp = Path(tmp)
        trials = make_trials(tmp / "trials", n)
        out = tmp / "out"
        toml = write_toml(tmp / "trials", out, tmp / "walk_batch.toml")
        root = out / "walk_batch"
        res = {}
        configs = [(who, threads) for threads in sorted({1, a.threads}) for who in ("python", "cli", "cli-in-process")]
        # The settings take turns, so that the machine's load falls on all alike.
        for _ in range(a.repeats):
            for who, threads in configs:
                shutil.rmtree(out, ignore_errors=True)
                if who == "python":
                    tj = tmp / "timing.json"
                    w = wall([py, HERE / "study_batch.py", "--study", toml, "--threads", threads, "--timing-json", tj],
                             cwd=HERE)
                    t = json.loads(tj.read_text())
                else:
                    extra = ["--in-process", "--skip-check"] if who == "cli-in-process" else []
                    w = wall([a.sinew, "run", toml, "--threads", threads, *extra], cwd=tmp)
                    t = {}
                best = res.get((who, threads))
                if best is None or w < best["wall"]:
                    res[(who, threads)] = {"wall": w, **t, "stages": stage_seconds(root),
                                           "summary": pd.read_csv(root / "summary.csv")}
        overhead = call_overhead(trials[0])
        osim = None
        if not a.skip_opensim and Path(a.opensim_python).exists():
            w = wall([a.opensim_python, HERE / "opensim_batch.py", tmp / "trials", "--csv", tmp / "opensim.csv"], cwd=HERE)
            o = pd.read_csv(tmp / "opensim.csv", index_col=0)
            osim = {"wall": w, "stages": {s: float(o[f"seconds_{s}"].sum()) for s in ("ik", "id", "so")}, "table": o}
    one, many = res[("python", 1)], res[("python", a.threads)]
    solve = lambda r: sum(r["stages"].values())  # noqa: E731
    lines = [f"| {n} trials (gait10dof18musc walk windows, 91 frames), IK → ID → SO | whole process (s) | "
             f"solve only (s): IK + ID + SO | vs OpenSim, whole | vs OpenSim, solve |", "|---|---|---|---|---|"]
    if osim:
        st = osim["stages"]
        lines.append(f"| OpenSim 4.6 Python API, loop (`opensim_batch.py`) | {osim['wall']:.1f} | "
                     f"{solve(osim):.1f}: {st['ik']:.1f} + {st['id']:.1f} + {st['so']:.1f} | 1× | 1× |")
    order = {"python": 0, "cli": 1, "cli-in-process": 2}
    for (who, threads), r in sorted(res.items(), key=lambda kv: (kv[0][1], order[kv[0][0]])):
        st = r["stages"]
        th = f"{threads} thread{'s' if threads > 1 else ''}"
        label = {"python": f"`sinew.run_study`, {th} (`study_batch.py`)",
                 "cli": f"`sinew run`, {th} (a worker process per job, pre-flight checks)",
                 "cli-in-process": f"`sinew run --in-process --skip-check`, {th}"}[who]
        vs = (f"{osim['wall'] / r['wall']:.0f}× | {solve(osim) / solve(r):.0f}×" if osim else "- | -")
        lines.append(f"| {label} | {r['wall']:.2f} | {solve(r):.2f}: {st['ik']:.2f} + {st['id']:.2f} + "
                     f"{st['so']:.2f} | {vs} |")
    lines.append("")
    lines.append("Python overhead of Sinew, the same study (the same work: jobs on threads of one process, no "
                 "pre-flight): the `run_study` call against the library's run inside it (`StudyResult.run_s`) and "
                 "against `sinew run --in-process --skip-check` as a whole process:")
    lines.append("")
    lines.append("| threads | `run_study` call (s) | library run inside it (s) | call overhead | "
                 "`sinew run --in-process --skip-check` process (s) | call vs CLI process | `import sinew` (s) |")
    lines.append("|---|---|---|---|---|---|---|")
    for threads in sorted({1, a.threads}):
        p, c = res[("python", threads)], res[("cli-in-process", threads)]
        lines.append(f"| {threads} | {p['run_study_s']:.3f} | {p['run_s']:.3f} | "
                     f"{100 * (p['run_study_s'] / p['run_s'] - 1):+.1f} % | {c['wall']:.3f} | "
                     f"{100 * (p['run_study_s'] / c['wall'] - 1):+.1f} % | {p['import_s']:.3f} |")
    lines.append("")
    lines.append("Per call (one trial, inputs in memory, medians of 30 calls): wall time of the call, the library's "
                 "time inside it (`solve_s`) and the difference (argument and result conversion, the Python wrappers):")
    lines.append("")
    lines.append("| call | wall (ms) | library (ms) | Python side (ms) | overhead |")
    lines.append("|---|---|---|---|---|")
    for stage, (w, s, d) in overhead.items():
        name = {"ik": "`sinew.ik`", "id": "`sinew.inverse_dynamics`", "so": "`sinew.static_optimization`"}[stage]
        lines.append(f"| {name} | {1e3 * w:.2f} | {1e3 * s:.2f} | {1e3 * d:.3f} | {100 * d / s:+.2f} % |")
    if osim:
        ag = agreement(one["summary"], osim["table"])
        pk, rms = ag["peak_"], ag["rms_"]
        lines += ["", f"Agreement with OpenSim over the {n} trials: peak joint moments ({pk[2]} columns) within "
                  f"{pk[0]:.3g} N·m ({100 * pk[1]:.2g} % of the column's largest); RMS muscle forces ({rms[2]} "
                  f"muscles) within {rms[0]:.3g} N ({100 * rms[1]:.2g} % of the column's largest)."]
    same = all(res[k]["summary"].drop(columns=["seconds"]).equals(one["summary"].drop(columns=["seconds"])) for k in res)
    tmp_note = f" --tmp {a.tmp}" if a.tmp else ""
    lines += ["", f"Sinew's summaries (Python and CLI, 1 and {a.threads} threads) are "
              f"{'identical' if same else 'NOT identical'} apart from the timing column.", "",
              f"`examples/python/study_vs_opensim.py --trials {n} --threads {a.threads} --repeats {a.repeats}{tmp_note}`; "
              f"{machine()}; sinew {sinew.__version__}."]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        Path(a.md).write_text(text)
    if not same:
        sys.exit("Sinew's summaries differ between runs")


if __name__ == "__main__":
    main()
