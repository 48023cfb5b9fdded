#!/usr/bin/env python3
"""Sinew against OpenSim 4.6, whole processes, side by side in one run on this machine.

    cargo build --release
    python3 tools/bench/run.py                      # everything, writes tools/bench/RESULTS.md
    python3 tools/bench/run.py --only ik,id --repeats 3 --out /tmp/r.md

OpenSim comes from the Python given by OSIM_PY (or --osim-py; default
/work/osimvenv/bin/python when it exists); without one only Sinew is measured.
The Sinew binary is $SINEW_BIN, else $CARGO_TARGET_DIR/release/sinew, else
target/release/sinew.

What is measured, each repeat a fresh process, Sinew and OpenSim interleaved:

- start:      `sinew --version`, `python -c pass`, `python -c "import opensim"` (process start alone);
- model:      `sinew model info` on gait10dof18musc and gait2392 vs `opensim.Model(path)` + `initSystem()`;
- ik, id, so: `sinew ik|id|so --setup` on the gait10dof18musc walk and the gait2392 walk vs OpenSim's
              InverseKinematicsTool / InverseDynamicsTool / AnalyzeTool (StaticOptimization) `run()` on the
              same setup file (tools/opensim_ref/bench_setup_opensim.py, one fresh Python process a repeat);
- brunnstrom: `sinew run studies/brunnstrom.toml` (1 and 2 threads, worker processes and --in-process) vs
              tools/opensim_ref/bench_brunnstrom_opensim.py;
- load:       in-process reading of the gait2392 .osim and a 200 KB .trc (best of 50, the
              sinew-io example `bench_load`; built with
              `cargo build --release -p sinew-io --example bench_load`, skipped when absent);
- batch:      N copies of the gait10dof18musc walk through IK -> ID -> SO with `sinew run` (1 and 2 threads,
              worker processes and --in-process) vs tools/opensim_ref/bench_pipeline_opensim.py.

"OpenSim tool.run" is the time of the tools' run() calls inside Python (model loading included for IK and ID,
whose run() loads it; AnalyzeTool loads it in its constructor, ~0.05 s, not counted); "OpenSim process" is the
whole Python process (start, import opensim, load, run, write, exit). Sinew's time is always its whole process
as a user runs it. Peak memory is GNU time's %M (the largest single process of the run, /usr/bin/time) and,
for `sinew run`, the peak of the summed resident memory of the process tree (sampled every 10 ms).
Medians and minima over the repeats; the tables mark each of the speed targets met or missed.
"""
import argparse
import datetime
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
GNU_TIME = "/usr/bin/time"
OSIM_SETUP = os.path.join(ROOT, "tools/opensim_ref/bench_setup_opensim.py")


def rel(p):
    return os.path.join(ROOT, p)


# ---------------------------------------------------------------------------------------------------------------
# Processes


class TreeSampler(threading.Thread):
    """Peak of the summed VmRSS of a process and all its descendants, polled every `period_s`."""

    def __init__(self, pid, skip_root=False, period_s=0.01):
        super().__init__(daemon=True)
        self.pid, self.skip_root, self.period_s = pid, skip_root, period_s
        self.peak_kb = 0
        self.max_procs = 0
        self._halt = threading.Event()

    @staticmethod
    def children(pid):
        out = []
        try:
            for tid in os.listdir(f"/proc/{pid}/task"):
                with open(f"/proc/{pid}/task/{tid}/children") as f:
                    out.extend(int(x) for x in f.read().split())
        except OSError:
            pass
        return out

    @staticmethod
    def rss_kb(pid):
        try:
            with open(f"/proc/{pid}/status") as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        return int(line.split()[1])
        except OSError:
            pass
        return 0

    def run(self):
        while not self._halt.is_set():
            todo, seen = [self.pid], []
            while todo:
                p = todo.pop()
                seen.append(p)
                todo.extend(self.children(p))
            if self.skip_root:
                seen = seen[1:]
            total = sum(self.rss_kb(p) for p in seen)
            self.peak_kb = max(self.peak_kb, total)
            self.max_procs = max(self.max_procs, len(seen))
            self._halt.wait(self.period_s)

    def stop(self):
        self._halt.set()
        self.join()


def run_once(cmd, cwd=None, gnu_time=False, tree=False):
    """Run `cmd` to completion; wall time (perf_counter around fork to reap), CPU time, exit code, output,
    and with `gnu_time` GNU time's peak RSS, with `tree` the peak summed RSS of the process tree."""
    out = tempfile.TemporaryFile()
    tfile = None
    if gnu_time:
        fd, tfile = tempfile.mkstemp(prefix="gnutime_")
        os.close(fd)
        cmd = [GNU_TIME, "-f", "%M %e %U %S", "-o", tfile] + list(cmd)
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.PIPE)
    # Standard error line by line, each stamped with its arrival (seconds since the start).
    stamped = []

    def read_err():
        for line in p.stderr:
            stamped.append((time.perf_counter() - t0, line.decode("utf-8", "replace")))

    reader = threading.Thread(target=read_err, daemon=True)
    reader.start()
    sampler = None
    if tree:
        sampler = TreeSampler(p.pid, skip_root=gnu_time)
        sampler.start()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if sampler:
        sampler.stop()
    reader.join()
    p.stderr.close()
    out.seek(0)
    r = {
        "wall_s": wall,
        "cpu_s": ru.ru_utime + ru.ru_stime,
        "maxrss_kb": ru.ru_maxrss,
        "rc": p.returncode,
        "stdout": out.read().decode("utf-8", "replace"),
        "stderr": "".join(l for _, l in stamped),
        "stamped": stamped,
    }
    if tfile:
        with open(tfile) as f:
            last = f.read().strip().splitlines()
        os.remove(tfile)
        fields = last[-1].split() if last else []
        if len(fields) == 4:
            r["gnu_maxrss_kb"] = int(fields[0])
    if sampler:
        r["tree_peak_kb"] = sampler.peak_kb
        r["tree_max_procs"] = sampler.max_procs
    if r["rc"] != 0:
        raise RuntimeError(f"command failed ({r['rc']}): {' '.join(cmd)}\n{r['stdout'][-1500:]}\n{r['stderr'][-3000:]}")
    return r


# ---------------------------------------------------------------------------------------------------------------
# Parsers of what the programs print


def num(pattern, text, cast=float, default=None):
    m = re.search(pattern, text)
    return cast(m.group(1)) if m else default


def parse_sinew_ik(r, tmp):
    m = re.search(r"IK: (\d+) frames[^,]*, .*?solved in ([0-9.eE+-]+) s \(.*?, ([0-9.]+) iterations/frame\); total ([0-9.]+) s", r["stderr"])
    if not m:
        raise RuntimeError("no IK summary line in:\n" + r["stderr"][-2000:])
    return {"frames": int(m.group(1)), "stage_s": float(m.group(2)), "stage_what": "IK solve loop",
            "iterations_per_frame": float(m.group(3)), "inprocess_s": float(m.group(4))}


def parse_sinew_id(r, tmp):
    m = re.search(r"inverse dynamics: (\d+) frames, (\d+) coordinates in ([0-9.]+) s", r["stderr"])
    if not m:
        raise RuntimeError("no ID summary line in:\n" + r["stderr"][-2000:])
    return {"frames": int(m.group(1)), "stage_s": float(m.group(3)), "stage_what": "ID in-process (load, prepare, solve)"}


def parse_sinew_so(r, tmp):
    m = re.search(r"static optimisation: (\d+) frames, (\d+) actuators in ([0-9.]+) s", r["stderr"])
    if not m:
        raise RuntimeError("no SO summary line in:\n" + r["stderr"][-2000:])
    return {"frames": int(m.group(1)), "stage_s": float(m.group(3)), "stage_what": "SO run (prepare, solve)"}


def parse_sinew_run(r, tmp):
    """Stage seconds and frames summed over the jobs' manifests; job timeline from the progress lines."""
    stages, frames, jobs, job_s = {}, {}, 0, {}
    for dirpath, _, files in os.walk(tmp):
        if "manifest.json" in files:
            with open(os.path.join(dirpath, "manifest.json")) as f:
                man = json.load(f)
            jobs += 1
            job_s[man["job"]] = man["total_seconds"]
            for s in man.get("stages", []):
                stages[s["stage"]] = stages.get(s["stage"], 0.0) + s["seconds"]
                frames[s["stage"]] = frames.get(s["stage"], 0) + s["frames"]
    text = r["stdout"] + r["stderr"]
    total = num(r"job\(s\) ok, \d+ failed in ([0-9.]+) s", text)
    res = {"frames": frames.get("so", frames.get("id", 0)), "stages": stages, "stage_frames": frames, "jobs": jobs,
           "stage_s": sum(stages.values()), "stage_what": "sum over jobs of the manifests' stage times",
           "inprocess_s": total}
    # Each progress line ("[k/N] JOB ok in ...") arrives when its job ends; with the job's own time from its
    # manifest that gives the job phase: the first job's start and the last job's end since the process
    # started. Before it: study loading, pre-flight, the first worker's start; after it: summary, study
    # report, plots, exit. Both run on one thread.
    ends = []
    for t, line in r["stamped"]:
        m = re.match(r"\[\d+/\d+\] (\S+) ok in ", line)
        if m and m.group(1) in job_s:
            ends.append((t, job_s[m.group(1)]))
    if ends and len(ends) == jobs:
        res["before_jobs_s"] = max(0.0, min(t - d for t, d in ends))
        res["after_jobs_s"] = r["wall_s"] - max(t for t, _ in ends)
        res["job_sum_s"] = sum(d for _, d in ends)
    return res


def parse_osim_child(r, tmp):
    line = [l for l in r["stderr"].splitlines() if l.startswith("TIMING ")]
    if not line:
        raise RuntimeError("no TIMING line from OpenSim:\n" + r["stderr"][-2000:])
    t = json.loads(line[-1][7:])
    if t["kind"] == "model":
        t["run_s"] = t["construct_s"] + t["run_s"]
    return t


def parse_osim_script(r, tmp):
    line = [l for l in r["stdout"].splitlines() if l.startswith("JSON ")]
    if not line:
        raise RuntimeError("no JSON line from the OpenSim script:\n" + r["stdout"][-2000:] + r["stderr"][-2000:])
    j = json.loads(line[-1][5:])
    return {"run_s": sum(j["stage_s"].values()), "stages": j["stage_s"], "frames": j["frames"]["so"],
            "script_total_s": j["total_s"]}


def parse_none(r, tmp):
    return {}


# ---------------------------------------------------------------------------------------------------------------
# What to measure


def study_copy(tmp, threads_note=""):
    """studies/brunnstrom.toml with absolute paths and its output in tmp."""
    with open(rel("studies/brunnstrom.toml")) as f:
        text = f.read()
    text = re.sub(r'(?m)^output_dir = ".*"$', f'output_dir = "{tmp}/out"', text)
    text = text.replace('"../', f'"{ROOT}/')
    p = os.path.join(tmp, "brunnstrom.toml")
    with open(p, "w") as f:
        f.write(text)
    return p


def batch_study(tmp, n):
    """N copies of the gait10dof18musc walk, IK -> ID -> SO (as tools/bench/pipeline.sh always did)."""
    lines = [f'name = "bench{n}"', f'output_dir = "{tmp}/out"', "[defaults]", 'stages = ["ik", "id", "so"]',
             "lowpass_hz = 6.0", "[models.gait]", f'file = "{rel("models/gait10dof18musc_subject01.osim")}"',
             f'ik_tasks = "{rel("motions/subject01_walk_Setup_IK.xml")}"',
             f'actuators = "{rel("models/gait10dof18musc_reserves.xml")}"']
    for i in range(1, n + 1):
        lines += ["[[trials]]", f'name = "walk{i}"', 'model = "gait"', f'markers = "{rel("motions/subject01_walk.trc")}"',
                  f'grf = "{rel("motions/subject01_walk_grf.mot")}"', f'external_loads = "{rel("motions/subject01_walk_grf.xml")}"']
    p = os.path.join(tmp, "study.toml")
    with open(p, "w") as f:
        f.write("\n".join(lines) + "\n")
    return p


def groups(a, sinew, osim_py):
    """The measured groups: Sinew variants and the OpenSim measurement they are compared with."""
    G = []

    def child(path):
        return {"cmd": lambda tmp: [osim_py, OSIM_SETUP, "--child", rel(path), tmp],
                "cwd": os.path.dirname(rel(path)), "parse": parse_osim_child}

    G.append({"key": "start", "title": "process start", "sinew": [
        {"name": "`sinew --version`", "cmd": lambda tmp: [sinew, "--version"], "parse": parse_none}],
        "osim": {"cmd": lambda tmp: [osim_py, "-c", "import opensim"], "parse": parse_none},
        "osim_extra": [{"name": "`python -c pass`", "cmd": lambda tmp: [osim_py, "-c", "pass"], "parse": parse_none}],
        "osim_what": "`python -c \"import opensim\"`"})
    for key, label, path in [("model", "gait10dof18musc (237 KB)", "models/gait10dof18musc_subject01.osim"),
                             ("model", "gait2392 (635 KB)", "tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim")]:
        G.append({"key": key, "title": f"model load {label}", "model": label,
                  "sinew": [{"name": "`sinew model info`", "cmd": (lambda p: lambda tmp: [sinew, "model", "info", rel(p)])(path),
                             "parse": parse_none}],
                  "osim": child(path), "osim_what": "`Model(path)` + `initSystem()`"})
    ik = [("gait10dof18musc walk", "tests/data/ik/gait10dof18musc/walk_Setup_IK.xml", 15e-6),
          ("gait2392 walk1", "tests/data/ik/gait2392/gait2392_Setup_IK.xml", 40e-6)]
    for label, path, us in ik:
        # As users run it (segments on every core: 2 threads here), and on one
        # thread, on which the per-frame target is judged (the solve's cost per
        # frame, not its share of two cores).
        variants = []
        for t in (1, 2):
            variants.append({"name": f"`sinew ik --setup --threads {t}`", "threads": t, "parse": parse_sinew_ik,
                             "cmd": (lambda p, t: lambda tmp: [sinew, "ik", "--setup", rel(p), "--out", f"{tmp}/ik.mot", "--results-dir", tmp,
                                                               "--threads", str(t)])(path, t)})
        G.append({"key": "ik", "title": f"IK {label}", "per_frame_target_s": us, "per_frame_threads": 1,
                  "sinew": variants, "osim": child(path), "osim_what": "InverseKinematicsTool.run()",
                  "targets": [("run", 40, 2), ("process", 100, 2)]})
    idc = [("gait10dof18musc walk (GRF, 6 Hz)", "tests/data/id/gait10dof18musc/setup_ID_refIK.xml"),
           ("gait2392 walk1 (GRF, 6 Hz)", "tools/bench/setups/gait2392_setup_ID.xml")]
    for label, path in idc:
        G.append({"key": "id", "title": f"ID {label}",
                  "sinew": [{"name": "`sinew id --setup`", "parse": parse_sinew_id,
                             "cmd": (lambda p: lambda tmp: [sinew, "id", "--setup", rel(p), "--out", f"{tmp}/id.sto"])(path)}],
                  "osim": child(path), "osim_what": "InverseDynamicsTool.run()",
                  "targets": [("run", 50), ("process", 100)]})
    soc = [("gait10dof18musc walk (28 actuators)", "tests/data/so/gait10dof18musc/setup_SO.xml", False),
           ("gait2392 walk1 (98 actuators)", "tests/data/so/gait2392/setup_SO.xml", True)]
    for label, path, slow in soc:
        variants = []
        for t in (1, 2):
            variants.append({"name": f"`sinew so --setup --threads {t}`", "threads": t, "parse": parse_sinew_so,
                             "cmd": (lambda p, t: lambda tmp: [sinew, "so", "--setup", rel(p), "--out-dir", tmp, "--threads", str(t)])(path, t)})
        o = child(path)
        o["slow"] = slow
        G.append({"key": "so", "title": f"SO {label}", "sinew": variants, "osim": o,
                  "osim_what": "AnalyzeTool.run() (StaticOptimization)",
                  "targets": [("run", 300, 1)] if slow else []})

    def run_variants(make_study):
        vs = []
        for iso in (True, False):
            for t in (1, 2):
                def cmd(tmp, t=t, iso=iso):
                    c = [sinew, "run", make_study(tmp), "--threads", str(t), "--skip-check"]
                    return c if iso else c + ["--in-process"]
                vs.append({"name": f"`sinew run --threads {t}`" + ("" if iso else " `--in-process`"), "threads": t,
                           "isolated": iso, "parse": parse_sinew_run, "cmd": cmd, "tree": True})
        return vs

    G.append({"key": "brunnstrom", "title": "Brunnstrom study: 6 × 501 frames IK → ID → SO (+ mechanisms, plots, report in Sinew)",
              "sinew": run_variants(study_copy),
              "osim": {"cmd": lambda tmp: [osim_py, rel("tools/opensim_ref/bench_brunnstrom_opensim.py")], "cwd": "TMP",
                       "parse": parse_osim_script, "slow": True},
              "osim_what": "tools/opensim_ref/bench_brunnstrom_opensim.py", "targets": [("run", 150, 2)], "jobs": 6})
    n = a.trials
    G.append({"key": "batch", "title": f"{n}-trial batch: gait10dof18musc walk IK → ID → SO", "jobs": n,
              "sinew": run_variants(lambda tmp: batch_study(tmp, n)),
              "osim": {"cmd": lambda tmp: [osim_py, rel("tools/opensim_ref/bench_pipeline_opensim.py"), "--trials", str(n)],
                       "cwd": "TMP", "parse": parse_osim_script, "slow": True},
              "osim_what": "tools/opensim_ref/bench_pipeline_opensim.py", "memory_target_mb": 64})
    keep = set(a.only.split(",")) if a.only else None
    return [g for g in G if keep is None or g["key"] in keep]


# ---------------------------------------------------------------------------------------------------------------
# Running


def measure_item(item, tmp_root, label, memory, log):
    tmp = tempfile.mkdtemp(dir=tmp_root)
    try:
        cwd = tmp if item.get("cwd") == "TMP" else item.get("cwd")
        r = run_once(item["cmd"](tmp), cwd=cwd, gnu_time=memory, tree=memory and item.get("tree", False))
        r.update(item["parse"](r, tmp))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    r.pop("stdout"), r.pop("stderr"), r.pop("stamped")
    log(f"  {label}: {r['wall_s']:.4f} s" + (f", {r['gnu_maxrss_kb'] / 1024:.1f} MB" if "gnu_maxrss_kb" in r else "")
        + (f" (tree {r['tree_peak_kb'] / 1024:.1f} MB)" if r.get("tree_peak_kb") else ""))
    return r


def run_group(g, a, tmp_root, have_osim, log):
    """Memory runs first (they also warm the caches), then the timed repeats, Sinew and OpenSim interleaved."""
    g["load_start"] = os.getloadavg()
    log(f"{g['title']}  (load average {g['load_start'][0]:.2f})")
    items = [("sinew", v) for v in g["sinew"]]
    if have_osim and g.get("osim"):
        items.append(("osim", g["osim"]))
        items += [("osim", x) for x in g.get("osim_extra", [])]
    for kind, it in items:
        it["runs"] = []
        slow = it.get("slow", False)
        it["repeats"] = a.slow_repeats if slow else a.repeats
        if not slow:
            it["memory"] = measure_item(it, tmp_root, f"{kind} {it.get('name', g.get('osim_what'))} (memory, warm-up)", True, log)
    for k in range(max(it["repeats"] for _, it in items)):
        for kind, it in items:
            if k < it["repeats"]:
                mem = it.get("slow", False) and k == 0
                r = measure_item(it, tmp_root, f"{kind} {it.get('name', g.get('osim_what'))} #{k + 1}", mem, log)
                it["runs"].append(r)
                if mem:
                    it["memory"] = r
    g["load_end"] = os.getloadavg()


# ---------------------------------------------------------------------------------------------------------------
# Report


def med(it, key="wall_s"):
    v = [r[key] for r in it.get("runs", []) if r.get(key) is not None]
    return statistics.median(v) if v else None


def mn(it, key="wall_s"):
    v = [r[key] for r in it.get("runs", []) if r.get(key) is not None]
    return min(v) if v else None


def fs(x, digits=None):
    """Seconds, to ~3 significant figures."""
    if x is None:
        return "—"
    if digits is None:
        digits = 4 if x < 0.01 else 3 if x < 0.1 else 2 if x < 100 else 1 if x < 1000 else 0
    return f"{x:.{digits}f}"


def mm(x, y):
    return f"{fs(x)} ({fs(y)})" if x is not None else "—"


def ratio_cell(r, target):
    if r is None:
        return "—"
    s = f"{r:.0f}×" if r >= 10 else f"{r:.1f}×"
    if target is not None:
        s += f" (target ≥ {target}×: {'**met**' if r >= target else '**missed**'})"
    return s


def mb(kb):
    return f"{kb / 1024:.0f}" if kb else "—"


def machine_info(sinew, osim_py):
    cpu = "?"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    mem = "?"
    try:
        with open("/proc/meminfo") as f:
            mem = f"{int(next(l for l in f if l.startswith('MemTotal')).split()[1]) / 1048576:.1f} GiB"
    except (OSError, StopIteration):
        pass

    def sh(cmd):
        try:
            return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True).stdout.strip()
        except OSError:
            return "?"

    commit = sh(["git", "rev-parse", "--short=12", "HEAD"])
    # The files a run writes itself (this report, the README's copy of it)
    # do not make the measured code uncommitted.
    own = ("tools/bench/RESULTS.md", "README.md", "tools/bench/README_NOTE.md")
    dirty = [l for l in sh(["git", "status", "--porcelain", "--untracked-files=no"]).splitlines() if l[3:].strip() not in own]
    osim_v = sh([osim_py, "-c", "import opensim; print(opensim.GetVersion())"]) if osim_py else "not measured"
    return {"cpu": cpu, "cores": os.cpu_count(), "memory": mem, "kernel": platform.release(),
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "commit": commit + (" (with uncommitted changes)" if dirty else ""), "branch": sh(["git", "rev-parse", "--abbrev-ref", "HEAD"]),
            "sinew": f"{sh([sinew, '--version'])} ({os.path.relpath(sinew, ROOT)}, built {datetime.datetime.fromtimestamp(os.path.getmtime(sinew)).strftime('%Y-%m-%d %H:%M')})",
            "opensim": osim_v, "python": sh([osim_py, "--version"]) if osim_py else "—"}


BENCH_LOAD_FILES = ["tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim",
                    "tests/data/models/gait10dof18musc/subject01.osim",
                    "tests/data/formats/subject01_walk.trc"]


def in_process_loads(log):
    """Lines of the `bench_load` example (in-process file reading), or None when it is not built."""
    exe = os.path.join(os.environ.get("CARGO_TARGET_DIR") or rel("target"), "release", "examples", "bench_load")
    if not os.path.isfile(exe):
        log(f"{exe}: not built, in-process load times skipped")
        return None
    r = subprocess.run([exe] + [rel(f) for f in BENCH_LOAD_FILES], capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        log(f"bench_load failed: {r.stderr}")
        return None
    lines = [l.replace(ROOT + "/", "") for l in r.stdout.splitlines() if l.strip()]
    log("\n".join(lines))
    return lines


def report(G, m, a, load0, load1, t_total, inproc=None):
    L = []
    w = L.append
    w("# Sinew vs OpenSim 4.6: whole-process benchmark")
    w("")
    w(f"Generated by `{' '.join(['python3', 'tools/bench/run.py'] + sys.argv[1:])}` (see the docstring of "
      "`tools/bench/run.py`; rerun it to regenerate this file).")
    w("")
    w(f"- Machine: {m['cpu']}, {m['cores']} cores, {m['memory']}, Linux {m['kernel']}")
    w(f"- Date: {m['date']}; commit `{m['commit']}` on `{m['branch']}`; {m['sinew']}")
    w(f"- OpenSim {m['opensim']} from Python ({m['python']})")
    w(f"- Load average at start {load0[0]:.2f} / {load0[1]:.2f} / {load0[2]:.2f} (1/5/15 min), at end "
      f"{load1[0]:.2f} / {load1[1]:.2f} / {load1[2]:.2f}; the run took {t_total / 60:.1f} min")
    w(f"- Repeats: {a.repeats} (each Sinew measurement and the fast OpenSim ones, after one untimed memory/warm-up run), "
      f"{a.slow_repeats} for the slow OpenSim runs (SO gait2392, Brunnstrom, the batch)")
    if load0[0] > 0.5 * (m["cores"] or 1):
        w(f"- **Noisy:** the machine was shared while this ran (load average {load0[0]:.2f} on {m['cores']} cores at the start); "
          "times, and thread scaling most of all, are inflated by the other processes. Medians (minima) are given.")
    w("")
    w("Times in seconds, median (min). Ratios are OpenSim's median over Sinew's median whole process. "
      "\"Sinew stage\" is the time Sinew itself prints for its stage (IK: the solve loop; ID: load, prepare and "
      "solve in-process; SO: prepare and solve; `sinew run`: the sum over jobs of the manifests' stage times). "
      "Frames/s are frames over Sinew's whole process (and over its printed stage time) and over OpenSim's tool.run. "
      "Memory: GNU time's peak RSS of the largest single process, MB; for `sinew run` also the peak of the process "
      "tree's summed RSS (worker processes included).")
    w("")
    w("| what | frames | Sinew process | Sinew stage | OpenSim tool.run | OpenSim process | tool.run ÷ Sinew | process ÷ Sinew | "
      "frames/s Sinew process (stage) | frames/s OpenSim run | peak MB Sinew | peak MB OpenSim |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|")
    targets = []
    for g in G:
        o = g.get("osim") if g.get("osim", {}).get("runs") else None
        o_run, o_proc = (med(o, "run_s"), med(o)) if o else (None, None)
        o_frames = med(o, "frames") if o else None
        for v in g["sinew"]:
            s_proc, s_stage = med(v), med(v, "stage_s")
            frames = med(v, "frames")
            tg = {t[0]: t[1] for t in g.get("targets", []) if len(t) == 2 or t[2] == v.get("threads")}
            if g["key"] == "brunnstrom" and not v.get("isolated"):
                tg = {}
            r_run = o_run / s_proc if (o_run and s_proc and g["key"] != "start") else None
            r_proc = o_proc / s_proc if (o_proc and s_proc and g["key"] != "start") else None
            if g["key"] == "start":
                o_run = None
            fps = "—"
            if frames:
                fps = f"{frames / s_proc:,.0f}" + (f" ({frames / s_stage:,.0f})" if s_stage else "")
            ofps = f"{o_frames / o_run:,.0f}" if (o_frames and o_run) else "—"
            mem_s = mb(v.get("memory", {}).get("gnu_maxrss_kb"))
            if v.get("memory", {}).get("tree_peak_kb"):
                mem_s += f" (tree {mb(v['memory']['tree_peak_kb'])})"
            mem_o = mb(o.get("memory", {}).get("gnu_maxrss_kb")) if o else "—"
            stage = "—" if s_stage is None else mm(s_stage, mn(v, "stage_s"))
            w(f"| {g['title']}: {v['name']} | {int(frames) if frames else '—'} | {mm(s_proc, mn(v))} | {stage} | "
              f"{mm(o_run, mn(o, 'run_s')) if o_run else '—'} | {mm(o_proc, mn(o)) if o else '—'} | "
              f"{ratio_cell(r_run, tg.get('run'))} | {ratio_cell(r_proc, tg.get('process'))} | {fps} | {ofps} | {mem_s} | {mem_o} |")
            for kind, r in (("run", r_run), ("process", r_proc)):
                if kind in tg and r is not None:
                    what = "OpenSim tool.run()" if kind == "run" else "OpenSim's whole Python process"
                    extra = "" if g["key"] not in ("so", "brunnstrom", "ik") else f", {v['threads']} thread(s)"
                    targets.append((f"{g['title'].split(':')[0]}{extra}: Sinew whole process ≥ {tg[kind]}× {what}",
                                    f"{r:.1f}×", r >= tg[kind]))
            if g.get("per_frame_target_s") and s_stage and frames and v.get("threads") == g.get("per_frame_threads", v.get("threads")):
                us = s_stage / frames
                it = med(v, "iterations_per_frame")
                targets.append((f"{g['title']}: IK solve ≤ {g['per_frame_target_s'] * 1e6:.0f} µs/frame",
                                f"{us * 1e6:.1f} µs/frame ({it:.1f} iterations/frame)", us <= g["per_frame_target_s"]))
            if g["key"] == "model" and "gait2392" in g["title"] and s_proc:
                targets.append(("gait2392 .osim load ≤ 3 ms (judged on the whole `sinew model info` process, an upper bound)",
                                f"{s_proc * 1e3:.1f} ms", s_proc <= 3e-3))
            if g.get("memory_target_mb") and v.get("memory"):
                kb = max(v["memory"].get("tree_peak_kb", 0), v["memory"].get("gnu_maxrss_kb", 0))
                targets.append((f"{g['title'].split(':')[0]}, {v['name']}: peak memory ≤ {g['memory_target_mb']} MB "
                                "(process tree, worker processes summed)", f"{kb / 1024:.0f} MB", kb <= g["memory_target_mb"] * 1024))
        for x in g.get("osim_extra", []):
            if x.get("runs"):
                w(f"| {g['title']}: {x['name']} (OpenSim's Python) | — | — | — | — | {mm(med(x), mn(x))} | — | — | — | — | — | "
                  f"{mb(x.get('memory', {}).get('gnu_maxrss_kb'))} |")
        if g["key"] == "start" and o:
            w(f"| {g['title']}: {g['osim_what']} | — | — | — | — | {mm(o_proc, mn(o))} | — | — | — | — | — | {mb(o.get('memory', {}).get('gnu_maxrss_kb'))} |")
    if inproc:
        w("")
        w("## In-process file loading")
        w("")
        w("Best of 50 in one process (`target/release/examples/bench_load FILE...`, the sinew-io example): reading "
          "the file, the XML tree alone, the model from the text, and the whole load (read + parse + model).")
        w("")
        for l in inproc:
            w(f"- {l}")
        for l in inproc:
            if "gait2392" in l and ".osim" in l:
                v = num(r"whole load ([0-9.]+) ms", l)
                if v is not None:
                    targets.insert(0, ("gait2392 .osim load ≤ 3 ms (in-process: read, XML, model)", f"{v:.2f} ms", v <= 3.0))
            if l.split(" ")[0].endswith(".trc"):
                v = num(r"whole read ([0-9.]+) ms", l)
                kb = num(r"\(([0-9]+) KB\)", l)
                if v is not None:
                    targets.insert(1, (f"{kb:.0f} KB .trc read ≤ 1 ms (in-process)", f"{v:.2f} ms", v <= 1.0))
    # Thread scaling.
    sc = [g for g in G if g["key"] in ("brunnstrom", "batch", "so", "ik")]
    if sc:
        w("")
        w("## Thread scaling (1 → 2 threads, whole process)")
        w("")
        w("CPU = user + system seconds of the whole process tree; CPU ÷ wall near the thread count means both cores "
          "were kept busy (on a shared machine it also shows how much of the cores this run got). \"before jobs\" is the "
          "time from process start to the first job's start (study loading, pre-flight, worker start), \"job sum\" the "
          "jobs' own times added up, \"after jobs\" the time after the last job finished (summary, study report, plots): "
          "the parts before and after the jobs run on one thread.")
        w("")
        w("| what | mode | 1 thread s | 2 threads s | speed-up | target | CPU s (1 / 2) | CPU ÷ wall (1 / 2) | before jobs s (1 / 2) | job sum s (1 / 2) | after jobs s (1 / 2) |")
        w("|---|---|---|---|---|---|---|---|---|---|---|")
        for g in sc:
            for iso in ((True, False) if g["key"] not in ("so", "ik") else (None,)):
                vs = [v for v in g["sinew"] if v.get("isolated") == iso]
                v1 = next((v for v in vs if v["threads"] == 1), None)
                v2 = next((v for v in vs if v["threads"] == 2), None)
                if not (v1 and v2 and med(v1) and med(v2)):
                    continue
                sp = med(v1) / med(v2)
                jobs = g.get("jobs")
                if jobs is not None and jobs >= 8:
                    tgt = f"≥ 1.8×: {'**met**' if sp >= 1.8 else '**missed**'}"
                    targets.append((f"{g['title'].split(':')[0]} ({jobs} jobs, {'worker processes' if iso else 'in-process'}): "
                                    "1 → 2 threads ≥ 1.8×", f"{sp:.2f}×", sp >= 1.8))
                else:
                    tgt = "— (fewer than 8 jobs)" if jobs else "—"
                mode = ("worker processes" if iso else "in-process" if iso is False
                        else "segments over threads" if g["key"] == "ik" else "frames split over threads")
                def pair(k):
                    return f"{fs(med(v1, k))} / {fs(med(v2, k))}" if med(v1, k) is not None else "—"
                w(f"| {g['title'].split(':')[0]} | {mode} | {fs(med(v1))} | {fs(med(v2))} | {sp:.2f}× | {tgt} | "
                  f"{pair('cpu_s')} | {med(v1, 'cpu_s') / med(v1):.2f} / {med(v2, 'cpu_s') / med(v2):.2f} | "
                  f"{pair('before_jobs_s')} | {pair('job_sum_s')} | {pair('after_jobs_s')} |")
    if targets:
        w("")
        w("## Targets")
        w("")
        w("| target | measured | met? |")
        w("|---|---|---|")
        for t, v, ok in targets:
            w(f"| {t} | {v} | {'met' if ok else '**missed**'} |")
        w("")
        w(f"{sum(1 for t in targets if t[2])} of {len(targets)} targets met.")
    # Raw numbers.
    w("")
    w("## Every run")
    w("")
    w("Wall seconds of each timed repeat, in order (the memory/warm-up run not included), and the load average "
      "when the group started.")
    w("")
    for g in G:
        w(f"- **{g['title']}** (load {g['load_start'][0]:.2f} → {g['load_end'][0]:.2f})")
        items = list(g["sinew"]) + ([g["osim"]] if g.get("osim", {}).get("runs") else []) + [x for x in g.get("osim_extra", []) if x.get("runs")]
        for it in items:
            name = it.get("name") or g.get("osim_what")
            walls = ", ".join(fs(r["wall_s"]) for r in it["runs"])
            extra = ""
            if it.get("runs") and "run_s" in it["runs"][0]:
                extra = "; tool.run " + ", ".join(fs(r["run_s"]) for r in it["runs"])
                if it["runs"][0].get("loop_s") is not None:
                    extra += "; OpenSim's own frame-loop time " + ", ".join(fs(r["loop_s"]) for r in it["runs"])
                if it["runs"][0].get("import_s") is not None:
                    extra += "; import opensim " + ", ".join(fs(r["import_s"]) for r in it["runs"])
            if it.get("runs") and "stages" in it["runs"][0]:
                st = it["runs"][0]["stages"]
                keys = sorted(st)
                extra += "; stage medians " + ", ".join(f"{k} {fs(statistics.median(r['stages'].get(k, 0) for r in it['runs']))}" for k in keys)
            if it.get("runs") and it["runs"][0].get("after_jobs_s") is not None:
                extra += "; after the last job " + ", ".join(fs(r["after_jobs_s"]) for r in it["runs"])
            w(f"  - {name}: {walls}{extra}")
    w("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5, help="timed repeats of every Sinew and fast OpenSim measurement")
    ap.add_argument("--slow-repeats", type=int, default=3, help="timed repeats of the slow OpenSim runs (minutes each)")
    ap.add_argument("--only", help="comma-separated groups: start,load,model,ik,id,so,brunnstrom,batch")
    ap.add_argument("--trials", type=int, default=32, help="trials of the batch")
    ap.add_argument("--out", default=rel("tools/bench/RESULTS.md"), help="Markdown file to write (- for standard output)")
    ap.add_argument("--json", help="also write every measurement as JSON here")
    ap.add_argument("--osim-py", default=os.environ.get("OSIM_PY") or ("/work/osimvenv/bin/python" if os.path.exists("/work/osimvenv/bin/python") else None))
    ap.add_argument("--no-opensim", action="store_true", help="measure Sinew only")
    a = ap.parse_args()
    sinew = os.environ.get("SINEW_BIN") or os.path.join(os.environ.get("CARGO_TARGET_DIR") or rel("target"), "release", "sinew")
    if not os.path.isfile(sinew):
        raise SystemExit(f"{sinew}: no Sinew binary; run `cargo build --release` first (or set SINEW_BIN)")
    if not os.path.isfile(GNU_TIME):
        raise SystemExit(f"{GNU_TIME} missing: install GNU time (Debian: apt-get install time)")
    osim_py = None if a.no_opensim else a.osim_py
    if osim_py and subprocess.run([osim_py, "-c", "import opensim"], capture_output=True).returncode != 0:
        raise SystemExit(f"{osim_py}: cannot import opensim (set OSIM_PY, or --no-opensim)")
    log = lambda s: print(s, flush=True)
    m = machine_info(sinew, osim_py)
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    G = groups(a, sinew, osim_py or "python3")
    tmp_root = tempfile.mkdtemp(prefix="sinew_bench_")
    inproc = None
    try:
        if not a.only or "load" in a.only.split(","):
            inproc = in_process_loads(log)
        for g in G:
            run_group(g, a, tmp_root, osim_py is not None, log)
    finally:
        shutil.rmtree(tmp_root, ignore_errors=True)
    load1 = os.getloadavg()
    text = report(G, m, a, load0, load1, time.perf_counter() - t0, inproc)
    if a.out == "-":
        print(text)
    else:
        tmp = a.out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, a.out)
        log(f"wrote {a.out}")
    if a.json:
        def clean(x):
            return {k: v for k, v in x.items() if not callable(v)}
        data = {"machine": m, "load_start": load0, "load_end": load1,
                "groups": [{**clean(g), "sinew": [clean(v) for v in g["sinew"]],
                            "osim": clean(g["osim"]) if g.get("osim") else None,
                            "osim_extra": [clean(x) for x in g.get("osim_extra", [])]} for g in G]}
        with open(a.json, "w") as f:
            json.dump(data, f, indent=1, default=str)
        log(f"wrote {a.json}")


if __name__ == "__main__":
    main()
