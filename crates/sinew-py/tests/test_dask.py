"""Trials as Dask tasks on a LocalCluster with 2 workers: results identical
to the serial run (examples/python/dask_batch.py is the documented version)."""

import numpy as np
import pytest

import sinew

distributed = pytest.importorskip("dask.distributed")


def arm_trial(model_file, trc, scale):
    """IK -> ID -> SO of arm26 with markers scaled about the origin."""
    model = sinew.Model.load(model_file)
    m = sinew.read_trc(trc)
    m = sinew.Markers.from_arrays(m.times, m.labels, m.values * scale)
    ik = sinew.ik(model, m)
    tau = sinew.inverse_dynamics(model, ik, lowpass_hz=6.0)
    so = sinew.static_optimization(model, ik, lowpass_hz=6.0, auto_reserves=10.0)
    return ik.q, tau.values, so.forces


def test_dask_local_cluster_equals_serial(data):
    args = [(str(data / "models/arm26/arm26.osim"), str(data / "formats/arm26_elbow_flex.trc"), s)
            for s in (1.0, 1.01, 0.99, 1.02)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        futures = client.map(lambda a: arm_trial(*a), args, pure=False)
        on_dask = client.gather(futures)
    serial = [arm_trial(*a) for a in args]
    for got, want in zip(on_dask, serial):
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)
