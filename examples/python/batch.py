"""IK -> ID -> SO for every trial of a folder, peak joint moments and RMS
muscle forces collected into one DataFrame: the loop labs write around
OpenSim's Python API (see opensim_batch.py for that version), with Sinew.

    python examples/python/batch.py [FOLDER] [--threads N] [--csv OUT]

FOLDER holds the trials' .trc files (all of the gait10dof18musc subject,
sharing its ground reactions); without it, the windows of the bundled walk
made by walk_trials.py are written to a temporary folder (--trials N).
"""

import argparse
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

import sinew
from walk_trials import ACTUATORS, GRF_XML, IK_TASKS, MODEL, make_trials


def one_trial(model, trc):
    ik = sinew.ik(model, trc, tasks=IK_TASKS)
    tau = sinew.inverse_dynamics(model, ik, external_loads=GRF_XML, lowpass_hz=6.0)
    so = sinew.static_optimization(model, ik, external_loads=GRF_XML, actuators=[ACTUATORS], lowpass_hz=6.0, threads=1)
    row = {"trial": Path(trc).stem}
    row.update({f"peak_{l}": float(np.max(np.abs(tau.values[:, k]))) for k, l in enumerate(tau.labels)})
    muscles = set(model.path_names)
    row.update({f"rms_{l}": float(np.sqrt(np.mean(so.forces[:, k] ** 2))) for k, l in enumerate(so.labels) if l in muscles})
    return row


def run_folder(folder, threads: int = 2) -> pd.DataFrame:
    """Every ``.trc`` of ``folder``, ``threads`` trials at once (each call releases the GIL)."""
    model = sinew.Model.load(MODEL)
    trials = sorted(Path(folder).glob("*.trc"))
    with ThreadPoolExecutor(threads) as pool:
        rows = list(pool.map(lambda trc: one_trial(model, trc), trials))
    return pd.DataFrame(rows).set_index("trial")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", nargs="?", help="folder of .trc trials (default: windows of the bundled walk)")
    ap.add_argument("--threads", type=int, default=2, help="trials at once")
    ap.add_argument("--trials", type=int, default=4, help="windows of the walk when no folder is given")
    ap.add_argument("--csv", help="write the table here")
    a = ap.parse_args()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = a.folder or (make_trials(tmp, a.trials) and tmp)
        df = run_folder(folder, a.threads)
    if a.csv:
        df.to_csv(a.csv)
    print(df.iloc[:, :6].to_string())
    print(f"{len(df)} trials in {time.perf_counter() - t0:.2f} s on {a.threads} threads")


if __name__ == "__main__":
    main()
