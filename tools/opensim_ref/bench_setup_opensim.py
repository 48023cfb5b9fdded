#!/usr/bin/env python3
"""Time OpenSim 4.6 on one tool setup or one model, each repeat in a fresh
Python process, for the side-by-side comparison with Sinew
(`tools/bench/run.py`, `tools/bench/analyses.sh`).

    /work/osimvenv/bin/python tools/opensim_ref/bench_setup_opensim.py SETUP.xml|MODEL.osim [REPEATS]

The setup's root element picks the tool: InverseKinematicsTool,
InverseDynamicsTool or AnalyzeTool (static optimisation and the other
analyses). A `.osim` times `Model(path)` and `initSystem()`.

Each repeat is a fresh Python process (`--child`, below) whose working
directory is the setup's folder (OpenSim 4.6 resolves an IK setup's
model_file against the working directory), writing its results into a
temporary folder so nothing lands in the repository. The child times the
tool's construction from the setup (AnalyzeTool loads the model there;
the IK and ID tools load it in run()) and `run()` (what OpenSim users call
"the tool's time"); the parent times the whole process (Python start,
`import opensim`, construction, run, writing, exit). For IK the child also
keeps OpenSim's own timing of its frame loop ("InverseKinematicsTool
completed N frames in T"). Prints per repeat and as medians, then one line
`JSON {...}` for scripts.

    bench_setup_opensim.py --child SETUP.xml|MODEL.osim OUT_DIR

runs once and prints `TIMING {...}` (construct_s, run_s, import_s, frames,
loop_s for IK); `tools/bench/run.py` calls this form under its own process
timer.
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

TOOLS = ("InverseKinematicsTool", "InverseDynamicsTool", "AnalyzeTool")


def tool_kind(path):
    """'model' for a .osim, else the setup's tool element name."""
    if path.lower().endswith(".osim"):
        return "model"
    head = open(path, encoding="utf-8", errors="replace").read(20000)
    for t in TOOLS:
        if re.search(r"<%s[\s>]" % t, head):
            return t
    raise SystemExit(f"{path}: no {', '.join(TOOLS)} element")


def rows_of(path):
    """Data rows of a .mot/.sto (nRows= when given, else lines after endheader and the labels)."""
    with open(path) as f:
        text = f.read()
    m = re.search(r"nRows=(\d+)", text)
    if m:
        return int(m.group(1))
    lines = text.splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    return sum(1 for l in lines[k + 2:] if l.strip())


def first_table(folder, prefer=""):
    """(name, rows) of the first .sto/.mot in folder, preferring names containing `prefer`."""
    names = sorted(n for n in os.listdir(folder) if n.endswith((".sto", ".mot")))
    names.sort(key=lambda n: prefer not in n)
    for n in names:
        try:
            return n, rows_of(os.path.join(folder, n))
        except (StopIteration, OSError):
            continue
    return None, 0


def seconds_of(text):
    """'123.4 millisecond(s)' / '2.5 second(s)' / '1 minute(s) 3 second(s) ...' -> seconds."""
    units = {"millisecond": 1e-3, "second": 1.0, "minute": 60.0, "hour": 3600.0}
    total = 0.0
    for v, u in re.findall(r"([0-9.]+)\s*(millisecond|second|minute|hour)", text):
        total += float(v) * units[u]
    return total


def child(path, out):
    t_import = time.perf_counter()
    import opensim as o

    import_s = time.perf_counter() - t_import
    o.Logger.removeFileSink()
    kind = tool_kind(path)
    sink = None
    if kind == "InverseKinematicsTool":
        # OpenSim logs its frame-loop time at info level; keep it, silence the console.
        sink = o.StringLogSink()
        o.Logger.addSink(sink)
        o.Logger.setLevelString("info")
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
    else:
        o.Logger.setLevelString("error")
    res = {"kind": kind, "import_s": import_s}
    t0 = time.perf_counter()
    if kind == "model":
        m = o.Model(path)
        t1 = time.perf_counter()
        m.initSystem()
        ok = True
    elif kind == "InverseKinematicsTool":
        tool = o.InverseKinematicsTool(path)
        tool.setResultsDir(out)
        tool.setOutputMotionFileName(os.path.join(out, "ik.mot"))
        t1 = time.perf_counter()
        ok = tool.run()
    elif kind == "InverseDynamicsTool":
        tool = o.InverseDynamicsTool(path)
        tool.setResultsDir(out)
        t1 = time.perf_counter()
        ok = tool.run()
    else:
        tool = o.AnalyzeTool(path)
        tool.setResultsDir(out)
        t1 = time.perf_counter()
        ok = tool.run()
    t2 = time.perf_counter()
    res.update({"ok": bool(ok), "construct_s": t1 - t0, "run_s": t2 - t1})
    if sink is not None:
        m = re.search(r"completed (\d+) frames in (.+?)\.?$", sink.getString(), re.M)
        if m:
            res["loop_s"] = seconds_of(m.group(2))
    if kind != "model":
        prefer = {"InverseKinematicsTool": "ik.mot", "AnalyzeTool": "activation"}.get(kind, "")
        res["file"], res["frames"] = first_table(out, prefer)
    sys.stderr.write("TIMING " + json.dumps(res) + "\n")


def one_process(path, python=sys.executable):
    """Run the child in a fresh process; its TIMING plus process_s."""
    tmp = tempfile.mkdtemp(prefix="osim_bench_")
    try:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        p = subprocess.run([python, os.path.abspath(__file__), "--child", path, tmp], cwd=os.path.dirname(path),
                           capture_output=True, text=True)
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    line = [l for l in p.stderr.splitlines() if l.startswith("TIMING ")]
    if p.returncode != 0 or not line:
        raise SystemExit(p.stderr[-2000:])
    t = json.loads(line[-1][7:])
    t["process_s"] = wall
    # CPU time (user + system) of the child process, all its threads.
    t["process_cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return t


def main():
    if len(sys.argv) >= 2 and sys.argv[1] == "--child":
        child(os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3]))
        return
    path = os.path.abspath(sys.argv[1])
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    runs = [one_process(path) for _ in range(repeats)]
    if runs[0]["kind"] == "model":
        for r in runs:
            r["run_s"] += r["construct_s"]
    run = statistics.median(r["run_s"] for r in runs)
    proc = statistics.median(r["process_s"] for r in runs)
    proc_min = min(r["process_s"] for r in runs)
    cpu = statistics.median(r["process_cpu_s"] for r in runs)
    rows = runs[0].get("frames", 0)
    runs_s = ", ".join("%.3f" % r["run_s"] for r in runs)
    procs_s = ", ".join("%.3f" % r["process_s"] for r in runs)
    what = "Model()+initSystem" if runs[0]["kind"] == "model" else f"{runs[0]['kind']}.run"
    rate = f"; {rows} rows in {runs[0].get('file')} ({rows / run:.1f} frames/s)" if rows else ""
    print(f"OpenSim 4.6 {what} {os.path.relpath(path)}: {runs_s} s (median {run:.3f}), "
          f"process {procs_s} s (median {proc:.3f}, CPU {cpu:.3f}){rate}")
    print("JSON " + json.dumps({"setup": path, "median_run_s": run, "min_run_s": min(r["run_s"] for r in runs), "median_process_s": proc,
                                "min_process_s": proc_min, "median_process_cpu_s": cpu, "rows": rows, "runs": runs}))


if __name__ == "__main__":
    main()
