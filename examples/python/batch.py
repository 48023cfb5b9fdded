"""IK -> ID -> SO for every trial of a folder, peak joint moments and RMS
muscle forces collected into one DataFrame: the loop labs write around
OpenSim's Python API, with Sinew.

    python examples/python/batch.py [--threads N]

Runs the bundled gait10dof18musc walk (unloaded and with its payload
condition repeated as separate trials) from the repository root.
"""

import argparse
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

import sinew

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"


def one_trial(model, trc, grf_xml, tasks, actuators):
    ik = sinew.ik(model, trc, tasks=tasks)
    tau = sinew.inverse_dynamics(model, ik, external_loads=grf_xml, lowpass_hz=6.0)
    so = sinew.static_optimization(model, ik, external_loads=grf_xml, actuators=[actuators], lowpass_hz=6.0, threads=1)
    row = {"trial": Path(trc).stem, "ik_rms_mm": 1e3 * float(np.mean(ik.marker_error_rms))}
    row.update({f"peak_{l}": float(np.max(np.abs(tau.values[:, k]))) for k, l in enumerate(tau.labels)})
    muscles = [k for k, n in enumerate(so.labels) if not n.startswith(("FX", "FY", "FZ", "MX", "MY", "MZ")) and "reserve" not in n]
    row.update({f"rms_{so.labels[k]}": float(np.sqrt(np.mean(so.forces[:, k] ** 2))) for k in muscles})
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2, help="trials at once (each call releases the GIL)")
    ap.add_argument("--trials", type=int, default=4)
    a = ap.parse_args()
    model = sinew.Model.load(DATA / "models" / "gait10dof18musc" / "subject01.osim")
    trc = DATA / "formats" / "subject01_walk.trc"
    grf = DATA / "id" / "gait10dof18musc" / "subject01_walk_grf.xml"
    tasks = DATA / "ik" / "gait10dof18musc" / "walk_Setup_IK.xml"
    act = DATA / "so" / "gait10dof18musc" / "gait10dof_Reserve_Actuators.xml"
    t0 = time.perf_counter()
    with ThreadPoolExecutor(a.threads) as pool:
        rows = list(pool.map(lambda _: one_trial(model, trc, grf, tasks, act), range(a.trials)))
    df = pd.DataFrame(rows)
    print(df.iloc[:, :8].to_string())
    print(f"{a.trials} trials in {time.perf_counter() - t0:.2f} s on {a.threads} threads")


if __name__ == "__main__":
    main()
