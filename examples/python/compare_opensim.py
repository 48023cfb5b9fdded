"""batch.py (Sinew) beside opensim_batch.py (OpenSim 4.6's Python API) on the
same trials in the same run: whole-process wall time, lines of code, and how
closely the two tables agree. Writes a Markdown table.

    python examples/python/compare_opensim.py [--trials 32] [--opensim-trials 4] [--md OUT.md]
        [--opensim-python /work/osimvenv/bin/python]

The trials are windows of the bundled gait10dof18musc walk (walk_trials.py:
trial k = frames k..k+90, 1.5 s). Sinew runs all of them three ways: on one
thread, on a pool of threads (batch.py --threads 2) and on a Dask
LocalCluster of 2 worker processes (dask_batch.py). OpenSim runs the first
--opensim-trials of them serially (as its users run it; its tools are not
thread-safe in one process); with fewer trials than Sinew its time for all
of them is scaled from its time per trial, and the table says so.
A benchmark, not a test: it asserts nothing about speed.
"""

import argparse
import ast
import io
import os
import sys
import tempfile
import tokenize
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from walk_trials import machine, make_trials, wall  # noqa: E402


def code_lines(path: Path) -> int:
    """Lines holding code: no blank lines, comments or docstrings."""
    src = path.read_text()
    doc = set()
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef)) and ast.get_docstring(node) is not None:
            d = node.body[0]
            doc.update(range(d.lineno, d.end_lineno + 1))
    lines = set()
    for tok in tokenize.generate_tokens(io.StringIO(src).readline):
        if tok.type in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT, tokenize.ENDMARKER):
            continue
        lines.update(range(tok.start[0], tok.end[0] + 1))
    return len(lines - doc)


def agreement(a: pd.DataFrame, b: pd.DataFrame, prefix: str):
    """Largest |a − b| and largest |a − b| / max|b| over the common trials and columns of a kind."""
    cols = [c for c in b.columns if c.startswith(prefix) and c in a.columns]
    rows = [r for r in b.index if r in a.index]
    x, y = a.loc[rows, cols].to_numpy(), b.loc[rows, cols].to_numpy()
    d = np.abs(x - y)
    return float(d.max()), float((d / np.abs(y).max(axis=0)).max()), len(cols)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=32)
    ap.add_argument("--opensim-trials", type=int, default=4)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--opensim-python", default="/work/osimvenv/bin/python")
    ap.add_argument("--md", help="write the Markdown table here")
    a = ap.parse_args()
    import sinew

    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        trials = make_trials(tmp / "trials", a.trials)
        n_os = min(a.opensim_trials, a.trials)
        (tmp / "os_trials").mkdir()
        for t in trials[:n_os]:
            os.link(t, tmp / "os_trials" / t.name)
        t_serial = wall([py, HERE / "batch.py", tmp / "trials", "--threads", 1, "--csv", tmp / "serial.csv"], tmp)
        t_threads = wall([py, HERE / "batch.py", tmp / "trials", "--threads", a.threads, "--csv", tmp / "threads.csv"], tmp)
        t_dask = wall([py, HERE / "dask_batch.py", tmp / "trials", "--workers", 2, "--csv", tmp / "dask.csv"], tmp)
        t_small = wall([py, HERE / "batch.py", tmp / "os_trials", "--threads", 1, "--csv", tmp / "small.csv"], tmp)
        t_os = wall([a.opensim_python, HERE / "opensim_batch.py", tmp / "os_trials", "--csv", tmp / "opensim.csv"], tmp)
        s = pd.read_csv(tmp / "serial.csv", index_col=0)
        th = pd.read_csv(tmp / "threads.csv", index_col=0)
        dk = pd.read_csv(tmp / "dask.csv", index_col=0)
        o = pd.read_csv(tmp / "opensim.csv", index_col=0)
    same = s.equals(th) and s.equals(dk)
    pk = agreement(s, o, "peak_")
    rms = agreement(s, o, "rms_")
    os_all = t_os * a.trials / n_os
    scaled = n_os < a.trials
    loc_s, loc_o, loc_d = (code_lines(HERE / f) for f in ("batch.py", "opensim_batch.py", "dask_batch.py"))
    n = a.trials
    lines = [
        f"| {n} trials (gait10dof18musc walk windows, 91 frames each), IK → ID → SO | lines of code | wall time (s) | vs OpenSim |",
        "|---|---|---|---|",
        f"| OpenSim 4.6 Python API, serial (`opensim_batch.py`) | {loc_o} | "
        + (f"{os_all:.1f} (measured {t_os:.1f} s for {n_os} trials, scaled to {n})" if scaled else f"{t_os:.1f}")
        + " | 1× |",
        f"| Sinew Python, 1 thread (`batch.py --threads 1`) | {loc_s} | {t_serial:.2f} | {os_all / t_serial:.0f}× |",
        f"| Sinew Python, {a.threads} threads (`batch.py`) | {loc_s} | {t_threads:.2f} | {os_all / t_threads:.0f}× |",
        f"| Sinew Python, Dask LocalCluster, 2 workers (`dask_batch.py`) | {loc_d} (+ batch.py's `one_trial`) | {t_dask:.2f} | {os_all / t_dask:.0f}× |",
        f"| same {n_os} trials as OpenSim: Sinew 1 thread vs OpenSim | | {t_small:.2f} vs {t_os:.1f} | {t_os / t_small:.0f}× |",
        "",
        f"Agreement with OpenSim over the {n_os} common trials: peak joint moments ({pk[2]} columns) within "
        f"{pk[0]:.3g} N·m ({100 * pk[1]:.2g} % of the column's largest); RMS muscle forces ({rms[2]} muscles) within "
        f"{rms[0]:.3g} N ({100 * rms[1]:.2g} % of the column's largest). Sinew's tables on 1 thread, threads and "
        f"Dask are {'identical' if same else 'NOT identical'}.",
        "",
        f"Whole processes (interpreter start, imports, model loading, files) timed in one run of "
        f"`examples/python/compare_opensim.py --trials {n} --opensim-trials {n_os}`; {machine()}; "
        f"sinew {sinew.__version__}. Lines of code: lines holding code (no blank lines, comments or docstrings) of "
        f"the script; all share walk_trials.py (the inputs).",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if a.md:
        Path(a.md).write_text(text)
    if not same:
        sys.exit("Sinew's tables differ between serial, threads and Dask")


if __name__ == "__main__":
    main()
