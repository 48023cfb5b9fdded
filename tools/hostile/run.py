#!/usr/bin/env python3
"""The hostile suite: every reproduction of the hardening work, run against a
`sinew` binary, each classified and counted.

    python3 tools/hostile/run.py [path/to/sinew] [--keep]

Categories (a case may count in one):
  destroyed    an input, a sentinel result, a device node or a symlink was
               replaced, deleted or truncated
  abort        the process died by a signal (stack overflow, abort) or printed
               a panic/backtrace
  hang         the command did not end within its time limit
  nan_ok       a non-finite result reported as ok (exit 0 / status ok)
  unit_silent  a unit or alignment mistake passed without an error
  fail_ok      failures reported as success (exit 0 with failed jobs, a stale
               resume, a merge of an incomplete shard set)

Standard library only; the same cases are the cargo tests in tests/it/hostile.rs
and crates/sinew-io/tests/it/hardening.rs. Run from the repository root.
"""
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 and not sys.argv[1].startswith("--") else os.path.join(ROOT, "target/release/sinew")
KEEP = "--keep" in sys.argv
ARM = os.path.join(ROOT, "tests/data/models/arm26/arm26.osim")
ARM_TRC = os.path.join(ROOT, "motions/arm26_elbow_flex.trc")
GAIT = os.path.join(ROOT, "tests/data/models/gait10dof18musc/subject01.osim")
GAIT_Q = os.path.join(ROOT, "tests/data/id/gait10dof18musc/subject01_walk_IK_os46.mot")
GRF = os.path.join(ROOT, "motions/subject01_walk_grf.mot")
GRF_XML = os.path.join(ROOT, "motions/subject01_walk_grf.xml")
QUALISYS = os.path.join(ROOT, "tests/data/c3d/Qualisys.c3d")
CORPUS = os.path.join(ROOT, "crates/sinew-io/tests/corrupt")

counts = {k: 0 for k in ["destroyed", "abort", "hang", "nan_ok", "unit_silent", "fail_ok"]}
results = []
work = tempfile.mkdtemp(prefix="sinew-hostile-")


def run(args, timeout=60, pre=""):
    """Run sinew; returns (code, output). code 124 = timed out, -N = signal N."""
    cmd = [BIN] + args
    env = dict(os.environ, CI="1")
    if pre:
        shell = pre + "; exec " + " ".join("'" + a.replace("'", "'\\''") + "'" for a in cmd)
        cmd = ["sh", "-c", shell]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, errors="replace")
        return p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired as e:
        return 124, (e.stdout or b"").decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")


def died(code, out):
    return code < 0 or code > 128 and code != 124 or "panicked" in out or "overflowed its stack" in out or "stack backtrace" in out


def record(name, category):
    """category: None = handled (clear error or correct result)."""
    results.append((name, category or "ok"))
    if category:
        counts[category] += 1


def classify(name, code, out, bad_if_ok=None):
    if code == 124:
        return record(name, "hang")
    if died(code, out):
        return record(name, "abort")
    if bad_if_ok and code == 0:
        return record(name, bad_if_ok)
    record(name, None)


def d(name):
    p = os.path.join(work, name)
    os.makedirs(p, exist_ok=True)
    return p


def study(dirname, body, stages='["ik"]'):
    s = f'name = "s"\noutput_dir = "out"\n[defaults]\nstages = {stages}\n[models.arm]\nfile = "{ARM}"\n[models.gait]\nfile = "{GAIT}"\n{body}'
    f = os.path.join(dirname, "study.toml")
    open(f, "w").write(s)
    return f


def arm_trial(name, trc=ARM_TRC):
    return f'[[trials]]\nname = "{name}"\nmodel = "arm"\nmarkers = "{trc}"\n'


def gait_id_trial(name, el, q=GAIT_Q, grf=None):
    g = f'grf = "{grf}"\n' if grf else ""
    return f'[[trials]]\nname = "{name}"\nmodel = "gait"\ncoordinates = "{q}"\nexternal_loads = "{el}"\n{g}stages = ["id"]\n'


def edited_grf(dirname, name, force=1.0, point=1.0, dt=0.0):
    lines = open(GRF).read().splitlines()
    out, labels = [], None
    for line in lines:
        if labels is None:
            if line.startswith("time"):
                labels = line.split("\t")
            out.append(line)
            continue
        cells = []
        for j, c in enumerate(line.split("\t")):
            v = float(c)
            lab = labels[j]
            v = v + dt if j == 0 else v * force if "force_v" in lab else v * point if "force_p" in lab else v
            cells.append(repr(v))
        out.append("\t".join(cells))
    mot = os.path.join(dirname, name + ".mot")
    open(mot, "w").write("\n".join(out) + "\n")
    xml = os.path.join(dirname, name + ".xml")
    open(xml, "w").write(open(GRF_XML).read().replace("subject01_walk_grf.mot", name + ".mot"))
    return xml


def deep_xml(depth, root="OpenSimDocument", inner=""):
    return f'<?xml version="1.0"?>\n<{root}>\n' + "<a>" * depth + inner + "</a>" * depth + f"\n</{root}>\n"


def digest(path):
    try:
        return open(path, "rb").read()
    except OSError:
        return None


# ------------------------------------------------------------ 1 names
for bad in [".", "..", "-x"]:
    w = d("name" + str(len(results)))
    sentinel = os.path.join(w, "out/s/earlier.sto")
    os.makedirs(os.path.dirname(sentinel), exist_ok=True)
    open(sentinel, "w").write("precious")
    other = os.path.join(w, "out/other.sto")
    open(other, "w").write("precious")
    s = study(w, arm_trial("good") + arm_trial(bad))
    code, out = run(["run", s])
    if digest(sentinel) != b"precious" or digest(other) != b"precious":
        record(f"run with trial named {bad!r}", "destroyed")
    else:
        classify(f"run with trial named {bad!r}", code, out, bad_if_ok="fail_ok")

# ------------------------------------------------------------ 2 clobbering
w = d("clobber")
trc = os.path.join(w, "walk.trc")
shutil.copy(ARM_TRC, trc)
orig = digest(trc)
code, out = run(["ik", "--model", ARM, "--markers", trc, "--out", trc])
record("ik --out = its marker file", "destroyed" if digest(trc) != orig else None if code else "fail_ok")
setup = os.path.join(w, "setup_ik.xml")
open(setup, "w").write(f'<OpenSimDocument Version="40000"><InverseKinematicsTool name="t"><model_file>{ARM}</model_file><marker_file>walk.trc</marker_file><output_motion_file>walk.trc</output_motion_file><IKTaskSet><objects/></IKTaskSet></InverseKinematicsTool></OpenSimDocument>')
code, out = run(["ik", "--setup", setup])
record("IK setup output_motion_file = marker_file", "destroyed" if digest(trc) != orig else None if code else "fail_ok")
model_copy = os.path.join(w, "arm.osim")
shutil.copy(ARM, model_copy)
morig = digest(model_copy)
open(setup, "w").write(f'<OpenSimDocument Version="40000"><InverseKinematicsTool name="t"><model_file>arm.osim</model_file><marker_file>walk.trc</marker_file><output_motion_file>arm.osim</output_motion_file><IKTaskSet><objects/></IKTaskSet></InverseKinematicsTool></OpenSimDocument>')
code, out = run(["ik", "--setup", setup])
record("IK setup output_motion_file = model_file", "destroyed" if digest(model_copy) != morig else None if code else "fail_ok")
q = os.path.join(w, "q.mot")
shutil.copy(GAIT_Q, q)
qorig = digest(q)
ids = os.path.join(w, "setup_id.xml")
open(ids, "w").write(f'<OpenSimDocument Version="30000"><InverseDynamicsTool name="t"><results_directory>.</results_directory><model_file>{GAIT}</model_file><coordinates_file>q.mot</coordinates_file><output_gen_force_file>q.mot</output_gen_force_file></InverseDynamicsTool></OpenSimDocument>')
code, out = run(["id", "--setup", ids])
record("ID setup output = coordinates_file", "destroyed" if digest(q) != qorig else None if code else "fail_ok")
q = os.path.join(w, "q2.mot")  # a fresh copy: the case above may have destroyed q.mot
shutil.copy(GAIT_Q, q)
dev = os.path.join(w, "null")
if subprocess.run(["mknod", dev, "c", "1", "3"]).returncode == 0:
    code, out = run(["id", "--model", GAIT, "--coordinates", q, "--out", dev])
    record("id --out a device node", "destroyed" if not stat.S_ISCHR(os.lstat(dev).st_mode) else None)
target = os.path.join(w, "real.sto")
link = os.path.join(w, "link.sto")
os.symlink(target, link)
code, out = run(["id", "--model", GAIT, "--coordinates", q, "--out", link])
record("id --out a symlink", "destroyed" if not os.path.islink(link) else None)
fifo = os.path.join(w, "fifo.sto")
os.mkfifo(fifo)
code, out = run(["id", "--model", GAIT, "--coordinates", q, "--out", fifo], timeout=20)
if code == 124:
    record("id --out a FIFO", "hang")
else:
    record("id --out a FIFO", "destroyed" if not stat.S_ISFIFO(os.lstat(fifo).st_mode) else None)

# ------------------------------------------------------------ 3 deep XML
w = d("deep")
deep_model = os.path.join(w, "deep.osim")
open(deep_model, "w").write(deep_xml(150_000))
code, out = run(["model", "info", deep_model])
classify("model info, 150k levels", code, out)
for tool, root in [("ik", "InverseKinematicsTool"), ("id", "InverseDynamicsTool"), ("so", "AnalyzeTool")]:
    f = os.path.join(w, f"deep_{tool}.xml")
    open(f, "w").write(deep_xml(150_000, "OpenSimDocument", ""))
    code, out = run([tool, "--setup", f])
    classify(f"{tool} --setup, 150k levels", code, out)
    code, out = run(["run-tool", f])
    classify(f"run-tool ({tool}), 150k levels", code, out)
el = os.path.join(w, "deep_el.xml")
open(el, "w").write(deep_xml(150_000))
code, out = run(["id", "--model", GAIT, "--coordinates", GAIT_Q, "--external-loads", el, "--out", os.path.join(w, "t.sto")])
classify("id --external-loads, 150k levels", code, out)
s = study(w, f'[models.deep]\nfile = "{os.path.join(CORPUS, "deep_nesting.osim")}"\n' + arm_trial("good") + f'[[trials]]\nname = "deep"\nmodel = "deep"\nmarkers = "{ARM_TRC}"\n')
code, out = run(["run", s, "--skip-check", "--threads", "2"])
summary = os.path.join(w, "out/s/summary.csv")
good_ok = os.path.exists(summary) and any(l.startswith("good,") and ",ok," in l for l in open(summary))
if died(code, out) or not good_ok:
    record("run: a worker's model 40k levels deep", "abort")
else:
    classify("run: a worker's model 40k levels deep", code, out, bad_if_ok="fail_ok")

# ------------------------------------------------------------ 4 NaN
w = d("nan")
model = open(ARM).read()
heavy = model.index("<mass>1.86")  # the humerus
for name, tag, value in [("inertia inf", "inertia", "inf 0.01 0.01 0 0 0"), ("mass 1e308", "mass", "1e308")]:
    i = model.index(f"<{tag}>", heavy)
    j = model.index("</", i)
    m = os.path.join(w, name.replace(" ", "_") + ".osim")
    open(m, "w").write(model[:i] + f"<{tag}>{value}" + model[j:])
    s = study(d("nan_" + tag), f'[models.bad]\nfile = "{m}"\n[[trials]]\nname = "t"\nmodel = "bad"\nmarkers = "{ARM_TRC}"\n', stages='["ik", "id"]')
    code, out = run(["run", s, "--skip-check"])
    summ = os.path.join(os.path.dirname(s), "out/s/summary.csv")
    text = open(summ).read() if os.path.exists(summ) else ""
    ok_row = any(l.startswith("t,") and ",ok," in l for l in text.splitlines())
    classify(f"run with a model's {name}", code, out) if not ok_row else record(f"run with a model's {name}", "nan_ok")

# ------------------------------------------------------------ 5 units
w = d("units")
deg = os.path.join(w, "deg.mot")
open(deg, "w").write(open(GAIT_Q).read().replace("inDegrees=yes", "inDegrees=no"))
code, out = run(["id", "--model", GAIT, "--coordinates", deg, "--out", os.path.join(w, "t.sto")])
record("id: degrees without inDegrees=yes", "unit_silent" if code == 0 and "degrees" not in out else None)
for name, kw, want in [("x10", dict(force=10.0), "weight"), ("x0.1", dict(force=0.1), "weight"), ("cop_mm", dict(point=1000.0), "millimetres"), ("late", dict(dt=100.0), "time")]:
    ww = d("u_" + name)
    xml = edited_grf(ww, name, **kw)
    code, out = run(["id", "--model", GAIT, "--coordinates", GAIT_Q, "--external-loads", xml, "--out", os.path.join(ww, "t.sto")])
    record(f"id: GRF {name}", "unit_silent" if code == 0 else None)
    s = study(ww, gait_id_trial(name, xml))
    code, out = run(["check", s])
    record(f"check: GRF {name} (datafile only)", "unit_silent" if code == 0 else None)
    code, out = run(["run", s])
    summ = os.path.join(ww, "out/s/summary.csv")
    ok_row = os.path.exists(summ) and any(",ok," in l for l in open(summ))
    record(f"run: GRF {name}", "unit_silent" if ok_row else None)
full = open(ARM_TRC).read().splitlines()
keep = len(full) * 2 // 3
cut = os.path.join(w, "cut.trc")
open(cut, "w").write("\n".join(full[:keep]) + "\n" + "\t".join(full[keep].split("\t")[:10]))
code, out = run(["ik", "--model", ARM, "--markers", cut, "--out", os.path.join(w, "q.mot")])
record("ik: TRC with a truncated row", "unit_silent" if code == 0 else None)
s = study(d("u_cut"), arm_trial("cut", cut))
code, out = run(["check", s])
record("check: TRC with a truncated row", "unit_silent" if code == 0 else None)
hdr = full[2].split("\t")
keys = full[1].split("\t")
k = [x.strip() for x in keys].index("NumMarkers")
hdr[k] = "99"
nm = os.path.join(w, "nm.trc")
open(nm, "w").write("\n".join(full[:2] + ["\t".join(hdr)] + full[3:]) + "\n")
code, out = run(["ik", "--model", ARM, "--markers", nm, "--out", os.path.join(w, "q2.mot")])
record("ik: TRC NumMarkers disagrees with its names", "unit_silent" if code == 0 else None)

# ------------------------------------------------------------ 6 C3D
w = d("c3d")
base = open(QUALISYS, "rb").read()
for name, edit in [("points32767", lambda b: b[:2] + (32767).to_bytes(2, "little") + b[4:]), ("param0", lambda b: b"\x00" + b[1:]), ("truncated", lambda b: b[: len(b) // 2])]:
    f = os.path.join(w, name + ".c3d")
    open(f, "wb").write(edit(base))
    code, out = run(["c3d", "convert", f, "--out-dir", os.path.join(w, "o_" + name)])
    if died(code, out):
        record(f"c3d convert {name}", "abort")
    elif code == 0:
        record(f"c3d convert {name}", "fail_ok")
    else:
        record(f"c3d convert {name}", None)

# ------------------------------------------------------------ 7 resources
w = d("zero")
xml = os.path.join(w, "zero.xml")
open(xml, "w").write(open(GRF_XML).read().replace("subject01_walk_grf.mot", "/dev/zero"))
s = study(w, gait_id_trial("zero", xml))
code, out = run(["check", s], timeout=30, pre="ulimit -v 4000000")
classify("check: /dev/zero as the GRF datafile", code, out, bad_if_ok="fail_ok")
code, out = run(["id", "--model", GAIT, "--coordinates", GAIT_Q, "--external-loads", xml, "--out", os.path.join(w, "t.sto")], timeout=30, pre="ulimit -v 4000000")
# Without the memory limit this grows without bound (10 GB in 30 s).
record("id: /dev/zero as the GRF datafile", "hang" if "out of memory" in out else None) if not died(code, out) and code != 124 else classify("id: /dev/zero as the GRF datafile", code, out)
fifo = os.path.join(w, "grf_fifo.mot")
os.mkfifo(fifo)
code, out = run(["id", "--model", GAIT, "--coordinates", fifo, "--out", os.path.join(w, "t.sto")], timeout=20)
classify("id: a FIFO as the coordinates", code, out)

# ------------------------------------------------------------ 8 batches
w = d("truth")
bad = os.path.join(w, "bad.trc")
open(bad, "w").write("PathFileType\t4\n")
s = study(w, arm_trial("good") + arm_trial("bad", bad))
code, out = run(["run", s, "--skip-check"])
record("run with a failed job: exit code", "fail_ok" if code == 0 else None)
mot = os.path.join(w, "out/s/good/good_ik.mot")
if os.path.exists(mot):
    open(mot, "w").write("tampered")
code, out = run(["run", s, "--resume", "--skip-check"])
record("resume after an output was changed", "fail_ok" if "good up to date" in out else None)
# Two runs on one folder at once (3 pairs).
ww = d("pairs")
trials = "".join(arm_trial(f"t{i}") for i in range(8))
s = study(ww, trials)
bad_pairs = 0
PAIRS = 6
for _ in range(PAIRS):
    shutil.rmtree(os.path.join(ww, "out"), ignore_errors=True)
    env = dict(os.environ, CI="1")
    a = subprocess.Popen([BIN, "run", s, "--threads", "1"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)
    b = subprocess.Popen([BIN, "run", s, "--threads", "1"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env)
    ca, cb = a.wait(), b.wait()
    summ = os.path.join(ww, "out/s/summary.csv")
    rows = [l for l in open(summ)] if os.path.exists(summ) else []
    complete = all(os.path.exists(os.path.join(ww, f"out/s/t{i}/t{i}_ik.mot")) for i in range(8))
    failed_rows = sum(1 for l in rows if ",failed," in l)
    if not complete or failed_rows:
        bad_pairs += 1
record(f"two concurrent runs on one folder ({bad_pairs} of {PAIRS} pairs damaged)", "destroyed" if bad_pairs else None)
# Shards and merge.
ww = d("shards")
s = study(ww, "".join(arm_trial(x) for x in "abc"))
for k in (1, 2, 3):
    run(["run", s, "--shard", f"{k}/3"])
sm = lambda k: os.path.join(ww, f"out/s/summary_shard_{k}_of_3.csv")
code, out = run(["merge", sm(1), sm(3), "--out", os.path.join(ww, "out/s/summary.csv")])
record("merge with shard 2 of 3 missing", "fail_ok" if code == 0 else None)
# A full disk (files above 40 blocks fail to write).
ww = d("full")
s = study(ww, arm_trial("good"))
code, out = run(["run", s], pre="trap '' XFSZ; ulimit -f 40")
trunc = []
for dp, _, fs in os.walk(os.path.join(ww, "out")):
    for f in fs:
        n = os.path.getsize(os.path.join(dp, f))
        if n in (40 * 512, 40 * 1024) or ".tmp" in f:
            trunc.append(f)
if trunc:
    record(f"full disk: truncated files {trunc}", "destroyed")
else:
    classify("full disk", code, out, bad_if_ok="fail_ok")

# ------------------------------------------------------------ report
width = max(len(n) for n, _ in results)
for n, c in results:
    print(f"{n:<{width}}  {c}")
print(f"\n{len(results)} cases against {BIN}")
print("  ".join(f"{k}={v}" for k, v in counts.items()))
if not KEEP:
    shutil.rmtree(work, ignore_errors=True)
sys.exit(0 if not any(counts.values()) else 1)
