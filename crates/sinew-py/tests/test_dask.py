"""Dask: a study's jobs as Dask tasks on a LocalCluster with 2 worker processes (one shard of the study
per task, as `sinew run --shard K/N` on a Slurm array), and trials as tasks; results identical to the
serial run (examples/python/dask_batch.py is the documented version)."""

import sys
from pathlib import Path

import numpy as np
import pytest

import sinew
from conftest import ROOT

distributed = pytest.importorskip("dask.distributed")
sys.path.insert(0, str(ROOT / "examples" / "python"))
from dask_batch import run_study_on_dask  # noqa: E402


def arm_trial(model_file, trc, scale):
    """IK -> ID -> SO of arm26 with markers scaled about the origin."""
    model = sinew.Model.load(model_file)
    m = sinew.read_trc(trc)
    m = sinew.Markers.from_arrays(m.times, m.labels, m.values * scale)
    ik = sinew.ik(model, m)
    tau = sinew.inverse_dynamics(model, ik, lowpass_hz=6.0)
    so = sinew.static_optimization(model, ik, lowpass_hz=6.0, auto_reserves=10.0)
    return ik.q, tau.values, so.forces


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


def test_dask_trials_equal_serial(data, client):
    args = [(str(data / "models/arm26/arm26.osim"), str(data / "formats/arm26_elbow_flex.trc"), s)
            for s in (1.0, 1.01, 0.99, 1.02)]
    futures = client.map(lambda a: arm_trial(*a), args, pure=False)
    on_dask = client.gather(futures)
    serial = [arm_trial(*a) for a in args]
    for got, want in zip(on_dask, serial):
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)


def test_dask_study_jobs_equal_the_serial_run(tmp_path, client):
    """The demo study (walk unloaded, walk with a backpack, arm26 elbow flexion) as 3 shards on the
    2 workers: every summary column but the job's seconds equals the serial run's, and every job's
    output files are the serial run's byte for byte."""
    text = (ROOT / "studies" / "demo.toml").read_text().replace('"../', f'"{ROOT}/')
    roots = {}
    for how in ("serial", "dask"):
        study = tmp_path / f"demo_{how}.toml"
        study.write_text(text.replace(f'output_dir = "{ROOT}/outputs"', f'output_dir = "{tmp_path / how}"'))
        roots[how] = Path(sinew.check_study(study)["output_root"])
        if how == "serial":
            serial = sinew.run_study(study, threads=1).to_pandas()
        else:
            on_dask = run_study_on_dask(study, client, shards=3)
    assert list(on_dask["job"]) == list(serial["job"]) == ["walk__unloaded", "walk__backpack20", "elbow_flex"]
    assert (serial["status"] == "ok").all()
    cols = [c for c in serial.columns if c != "seconds"]
    assert list(on_dask.columns) == list(serial.columns)
    assert on_dask[cols].equals(serial[cols])
    assert sorted(p.name for p in roots["dask"].glob("summary_shard_*_of_3.csv")) == [
        f"summary_shard_{k}_of_3.csv" for k in (1, 2, 3)]
    for job in serial["job"]:
        files = sorted(roots["serial"].joinpath(job).glob("*.sto")) + sorted(roots["serial"].joinpath(job).glob("*.mot"))
        assert files
        for f in files:
            g = roots["dask"] / job / f.name
            assert g.read_bytes() == f.read_bytes(), g
