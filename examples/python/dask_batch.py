"""A folder of trials on Dask: one task per trial, results identical to the
serial run.

    python examples/python/dask_batch.py [FOLDER] [--workers 2] [--csv OUT] [--check-serial]

FOLDER holds the trials' .trc files (default: windows of the bundled walk,
walk_trials.py, --trials N). Each task loads the model and runs IK -> ID ->
SO with `sinew`'s calls (batch.py's one_trial; the GIL is released inside
them, so threaded workers run in parallel too). The same code runs on a
cluster by swapping the `Client`:

* Slurm: ``from dask_jobqueue import SLURMCluster;
  cluster = SLURMCluster(cores=2, memory="4GB"); cluster.scale(jobs=16)``
* Kubernetes: ``from dask_kubernetes.operator import KubeCluster;
  cluster = KubeCluster(name="sinew", image=...); cluster.scale(16)``

with the package installed in the workers' image or environment
(``pip install ./crates/sinew-py``) and the data on a shared file system.
For Slurm without Dask, ``sinew run --shard K/N`` remains the array-job way.
"""

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

import sinew
from walk_trials import MODEL, make_trials


def trial_row(model_file: str, trc: str) -> dict:
    """IK -> ID -> SO of one trial in a worker: peak |moment| per coordinate, RMS force per muscle."""
    from batch import one_trial

    return one_trial(sinew.Model.load(model_file), trc)


def run_on_dask(trials: list, client) -> list:
    futures = client.map(lambda trc: trial_row(str(MODEL), str(trc)), trials, pure=False)
    return client.gather(futures)


def main():
    from dask.distributed import Client, LocalCluster

    ap = argparse.ArgumentParser()
    ap.add_argument("folder", nargs="?", help="folder of .trc trials (default: windows of the bundled walk)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--trials", type=int, default=4, help="windows of the walk when no folder is given")
    ap.add_argument("--csv", help="write the table here")
    ap.add_argument("--check-serial", action="store_true", help="also run the trials serially and compare")
    a = ap.parse_args()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = a.folder or (make_trials(tmp, a.trials) and tmp)
        trials = sorted(Path(folder).glob("*.trc"))
        here = str(Path(__file__).resolve().parent)
        with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True) as cluster, Client(cluster) as client:
            client.run(lambda: __import__("sys").path.insert(0, here))  # batch.py, walk_trials.py in the workers
            rows = run_on_dask(trials, client)
        if a.check_serial:
            serial = [trial_row(str(MODEL), str(t)) for t in trials]
            assert rows == serial, "Dask results differ from the serial run"
    df = pd.DataFrame(rows).set_index("trial")
    if a.csv:
        df.to_csv(a.csv)
    print(df.iloc[:, :6].to_string())
    print(f"{len(df)} trials in {time.perf_counter() - t0:.2f} s on {a.workers} Dask workers")


if __name__ == "__main__":
    main()
