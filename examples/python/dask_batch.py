"""A study's jobs, or a folder of trials, on Dask: results identical to the
serial run.

    python examples/python/dask_batch.py --study studies/demo.toml [--shards N] [--workers 2] [--check-serial]
    python examples/python/dask_batch.py [FOLDER] [--workers 2] [--csv OUT] [--check-serial]

With --study, each Dask task runs one shard of the study in its worker
(``sinew.run_study(study, shard=(K, N))``: the jobs K-1, K-1+N, ... of the
study's job order, exactly what ``sinew run --shard K/N`` runs in a Slurm
array task), writing the jobs' outputs and ``summary_shard_K_of_N.csv``
into the study's output folder; the shards' summary rows together are the
serial run's summary (``run_study_on_dask``), and ``sinew merge
outputs/<study>/summary_shard_*_of_N.csv --out outputs/<study>/summary.csv``
rebuilds the study's report from them.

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
(Kubernetes: a persistent volume mounted at the same path in every pod).
For Slurm without Dask, ``sinew run --shard K/N`` remains the array-job way.
"""

import argparse
import tempfile
import time
from pathlib import Path

import pandas as pd

import sinew
from walk_trials import MODEL, make_trials


LEAD = ["job", "trial", "condition", "status", "seconds", "error"]  # summary.csv's first columns


def run_study_on_dask(study, client, shards=None) -> pd.DataFrame:
    """Every job of ``study`` (a .toml file on a file system the workers share) as ``shards`` Dask tasks
    (default: one per job); the summary table in the study's job order with ``summary.csv``'s columns
    (the leading ones, then the others sorted, as ``sinew run`` and ``sinew merge`` write them)."""
    study = str(Path(study).resolve())
    jobs = [j["name"] for j in sinew.check_study(study)["jobs"]]
    n = shards or len(jobs)
    # Shard K of N in a worker, on one thread (the workers are the parallelism): its summary rows. A
    # lambda travels to the workers by value, so this module need not be importable there.
    futures = [client.submit(lambda k: sinew.run_study(study, threads=1, shard=(k, n)).summary, k, pure=False)
               for k in range(1, n + 1)]
    rows = [r for part in client.gather(futures) for r in part]
    df = pd.DataFrame(rows)
    cols = [c for c in LEAD if c in df.columns] + sorted(c for c in df.columns if c not in LEAD)
    return df[cols].set_index("job").loc[jobs].reset_index()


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
    ap.add_argument("--study", help="a study file: its jobs as shards on the workers")
    ap.add_argument("--shards", type=int, help="with --study: shards (default one per job)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--trials", type=int, default=4, help="windows of the walk when no folder is given")
    ap.add_argument("--csv", help="write the table here")
    ap.add_argument("--check-serial", action="store_true", help="also run the trials serially and compare")
    a = ap.parse_args()
    t0 = time.perf_counter()
    if a.study:
        with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True) as cluster, Client(cluster) as client:
            df = run_study_on_dask(a.study, client, a.shards)
        wall = time.perf_counter() - t0
        if a.check_serial:
            serial = sinew.run_study(a.study).to_pandas()
            cols = [c for c in serial.columns if c != "seconds"]
            assert df[cols].equals(serial[cols]), "Dask results differ from the serial run"
        if a.csv:
            df.to_csv(a.csv, index=False)
        print(df.iloc[:, :8].to_string())
        print(f"{len(df)} jobs in {wall:.2f} s on {a.workers} Dask workers")
        return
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
