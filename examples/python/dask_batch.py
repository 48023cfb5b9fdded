"""A study's jobs on Dask: one task per trial, results identical to the
serial run.

    python examples/python/dask_batch.py            # LocalCluster, 2 workers

Each task loads the model and runs IK -> ID -> SO with `sinew`'s calls
(the GIL is released inside them, so threaded workers run in parallel too).
The same code runs on a cluster by swapping the `Client`:

* Slurm: ``from dask_jobqueue import SLURMCluster;
  cluster = SLURMCluster(cores=2, memory="4GB"); cluster.scale(jobs=16)``
* Kubernetes: ``from dask_kubernetes.operator import KubeCluster;
  cluster = KubeCluster(name="sinew", image=...); cluster.scale(16)``

with the package installed in the workers' image or environment
(``pip install ./crates/sinew-py``) and the data on a shared file system.
For Slurm without Dask, ``sinew run --shard K/N`` remains the array-job way.
"""

from pathlib import Path

import numpy as np

import sinew

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"


def trial_peaks(model_file: str, trc: str, tasks: str, grf_xml: str, actuators: str) -> dict:
    """IK -> ID -> SO of one trial: peak |moment| per coordinate and RMS force per actuator."""
    model = sinew.Model.load(model_file)
    ik = sinew.ik(model, trc, tasks=tasks)
    tau = sinew.inverse_dynamics(model, ik, external_loads=grf_xml, lowpass_hz=6.0)
    so = sinew.static_optimization(model, ik, external_loads=grf_xml, actuators=[actuators], lowpass_hz=6.0)
    out = {"trial": Path(trc).stem}
    out.update({f"peak_{l}": float(np.max(np.abs(tau.values[:, k]))) for k, l in enumerate(tau.labels)})
    out.update({f"rms_{l}": float(np.sqrt(np.mean(so.forces[:, k] ** 2))) for k, l in enumerate(so.labels)})
    return out


def walk_trials(n: int) -> list:
    args = (str(DATA / "models/gait10dof18musc/subject01.osim"), str(DATA / "formats/subject01_walk.trc"),
            str(DATA / "ik/gait10dof18musc/walk_Setup_IK.xml"), str(DATA / "id/gait10dof18musc/subject01_walk_grf.xml"),
            str(DATA / "so/gait10dof18musc/gait10dof_Reserve_Actuators.xml"))
    return [args] * n


def run_on_dask(trials: list, client) -> list:
    futures = client.map(lambda a: trial_peaks(*a), trials, pure=False)
    return client.gather(futures)


def main():
    from dask.distributed import Client, LocalCluster

    trials = walk_trials(4)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster, Client(cluster) as client:
        rows = run_on_dask(trials, client)
    serial = [trial_peaks(*a) for a in trials]
    assert rows == serial, "Dask results differ from the serial run"
    import pandas as pd

    print(pd.DataFrame(rows).iloc[:, :6].to_string())


if __name__ == "__main__":
    main()
