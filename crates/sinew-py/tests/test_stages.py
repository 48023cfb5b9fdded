"""IK, ID and SO from Python: equal to the command line's outputs on the same
bundled data (bit for bit: the same library code runs, and the .mot/.sto
writer prints the shortest text that reads back to the same double), and to
OpenSim 4.6's committed outputs within the Rust golden tests' tolerances."""

import threading

import numpy as np
import pytest

import sinew

WALK_TRC = "formats/subject01_walk.trc"
SUBJECT01 = "models/gait10dof18musc/subject01.osim"


def rms_by_column(a, b):
    return np.sqrt(np.mean((a - b) ** 2, axis=0))


@pytest.fixture(scope="module")
def walk_ik(data):
    setup = data / "ik" / "gait10dof18musc" / "walk_Setup_IK.xml"
    model = sinew.Model.load(data / SUBJECT01)
    return model, sinew.ik(model, data / WALK_TRC, tasks=setup, time_range=(0, 2.5), accuracy=1e-5)


def test_ik_equals_cli(data, walk_ik, sinew_cli, tmp_path):
    model, r = walk_ik
    setup = data / "ik" / "gait10dof18musc" / "walk_Setup_IK.xml"
    sinew_cli("ik", "--setup", setup, "--out", tmp_path / "walk.mot", "--results-dir", tmp_path, "--quiet")
    cli = sinew.read_storage(tmp_path / "walk.mot")
    ours = r.coordinates()
    assert cli.labels == ours.labels
    np.testing.assert_array_equal(cli.times, ours.times)
    np.testing.assert_array_equal(cli.values, ours.values)
    # The setup names no trial, so the reports are "_ik_...".
    err = sinew.read_storage(tmp_path / "_ik_marker_errors.sto")
    np.testing.assert_array_equal(err.values, r.marker_errors().values)
    rep = sinew.read_storage(tmp_path / "_ik_solver_report.sto")
    np.testing.assert_array_equal(rep.values, r.report().values)


def test_ik_is_the_same_on_any_thread_count(data, walk_ik):
    """The 151-frame walk runs in two segments; one thread or two give the
    same bits (the segments depend on the trial only)."""
    model, r = walk_ik
    tasks = data / "ik" / "gait10dof18musc" / "walk_Setup_IK.xml"
    markers = sinew.read_trc(data / WALK_TRC)
    one = sinew.ik(model, markers, tasks=tasks, time_range=(0, 2.5), threads=1)
    two = sinew.ik(model, markers, tasks=tasks, time_range=(0, 2.5), threads=2)
    np.testing.assert_array_equal(one.q, r.q)
    np.testing.assert_array_equal(two.q, r.q)
    assert one.report().column("cold_start")[[0, 75]].tolist() == [1.0, 1.0]


def test_ik_matches_opensim(data, walk_ik):
    """Within 0.05° RMS per rotational coordinate and 0.1 mm RMS per
    translational one of OpenSim 4.6's IK (the Rust IK golden test's bounds)."""
    model, r = walk_ik
    ref = sinew.read_storage(data / "ik" / "gait10dof18musc" / "opensim-4.6" / "subject01_walk_IK.mot")
    assert ref.in_degrees and len(ref.times) == len(r.times) == 151
    ours = r.coordinates()
    for k, (name, mt) in enumerate(zip(model.coordinate_names, model.motion_types)):
        rms = float(np.sqrt(np.mean((ours.values[:, k] - ref.column(name)) ** 2)))
        if mt == "rotational":
            assert rms <= 0.05, f"{name}: {rms:.4f} deg RMS"
        else:
            assert rms <= 1e-4, f"{name}: {rms * 1e3:.4f} mm RMS"
    assert r.converged.all() and not r.flagged.any()
    assert r.marker_error_rms.shape == (151,) and np.all(r.marker_error_rms <= r.marker_error_max)


def test_ik_from_arrays_equals_ik_from_file(data, walk_ik):
    """Data from elsewhere (arrays) goes through the same solve."""
    model, r = walk_ik
    m = sinew.read_trc(data / WALK_TRC)
    again = sinew.Markers.from_arrays(m.times, m.labels, m.values.copy())
    r2 = sinew.ik(model, again, tasks=data / "ik" / "gait10dof18musc" / "walk_Setup_IK.xml", time_range=(0, 2.5))
    np.testing.assert_array_equal(r2.q, r.q)


@pytest.fixture(scope="module")
def walk_id(data):
    d = data / "id" / "gait10dof18musc"
    return sinew.inverse_dynamics(data / SUBJECT01, d / "subject01_walk_IK_reference.mot",
                                  external_loads=d / "subject01_walk_grf.xml", lowpass_hz=6.0, time_range=(0, 2.5))


def test_id_equals_cli(data, walk_id, sinew_cli, tmp_path):
    d = data / "id" / "gait10dof18musc"
    out = tmp_path / "tau.sto"
    sinew_cli("id", "--model", data / SUBJECT01, "--coordinates", d / "subject01_walk_IK_reference.mot",
              "--external-loads", "subject01_walk_grf.xml", "--lowpass-hz", 6, "--time", 0, 2.5, "--out", out, cwd=d)
    cli = sinew.read_storage(out)
    assert cli.labels == walk_id.labels
    np.testing.assert_array_equal(cli.times, walk_id.times)
    np.testing.assert_array_equal(cli.values, walk_id.values)


def test_id_matches_opensim(data, walk_id):
    """OpenSim 4.6's ID of the same setup: max |error| per column within
    1e-6 N·m/N and 0.5 % of the column's peak (the Rust ID golden test)."""
    ref = sinew.read_storage(data / "id" / "gait10dof18musc" / "opensim46_ID_refIK_6Hz.sto")
    assert ref.labels == walk_id.labels
    np.testing.assert_allclose(walk_id.times, ref.times, rtol=0, atol=1e-8)
    err = np.max(np.abs(walk_id.values - ref.values), axis=0)
    peak = np.max(np.abs(ref.values), axis=0)
    assert np.all(err <= 1e-6), dict(zip(ref.labels, err))
    assert np.all(err <= 0.005 * peak)


@pytest.fixture(scope="module")
def so_inputs(data):
    d = data / "so" / "gait10dof18musc"
    ids = data / "id" / "gait10dof18musc"
    return dict(model=data / SUBJECT01, coordinates=ids / "subject01_walk_IK_os46.mot",
                external_loads=ids / "subject01_walk_grf.xml", actuators=[d / "gait10dof_Reserve_Actuators.xml"],
                lowpass_hz=6.0, time_range=(0.0, 2.5))


@pytest.fixture(scope="module")
def walk_so(so_inputs):
    return sinew.static_optimization(**so_inputs)


def test_so_equals_cli(walk_so, so_inputs, sinew_cli, tmp_path):
    i = so_inputs
    sinew_cli("so", "--model", i["model"], "--coordinates", i["coordinates"], "--external-loads", i["external_loads"],
              "--actuators", i["actuators"][0], "--lowpass-hz", 6, "--time", 0, 2.5, "--out-dir", tmp_path,
              "--name", "walk")
    act = sinew.read_storage(tmp_path / "walk_StaticOptimization_activation.sto")
    force = sinew.read_storage(tmp_path / "walk_StaticOptimization_force.sto")
    assert act.labels == walk_so.labels
    np.testing.assert_array_equal(act.times, walk_so.times)
    np.testing.assert_array_equal(act.values, walk_so.activations)
    np.testing.assert_array_equal(force.values, walk_so.forces)


def test_so_matches_opensim(data, walk_so):
    """OpenSim 4.6's SO of the same setup: column RMS ≤ 0.025 (activations)
    and ≤ 2.5 N (forces), the Rust SO golden test's (OpenSim's own regression)
    tolerances; per-frame reports present."""
    d = data / "so" / "gait10dof18musc"
    for which, got, tol in (("activation", walk_so.activations, 0.025), ("force", walk_so.forces, 2.5)):
        ref = sinew.read_storage(d / f"subject01_walk_StaticOptimization_{which}.sto")
        rows = [int(np.argmin(np.abs(walk_so.times - t))) for t in ref.times]
        assert np.max(np.abs(walk_so.times[rows] - ref.times)) < 1e-6
        # OpenSim's force file also reports forces that are not SO's actuators;
        # every actuator of ours is in it.
        assert set(walk_so.labels) <= set(ref.labels)
        shared = [n for n in ref.labels if n in walk_so.labels]
        ours = got[np.ix_(rows, [walk_so.labels.index(n) for n in shared])]
        theirs = ref.values[:, [ref.labels.index(n) for n in shared]]
        rms = rms_by_column(ours, theirs)
        assert np.all(rms <= tol), dict(zip(shared, rms))
    assert walk_so.iterations.shape == walk_so.times.shape
    assert walk_so.unmet.shape == (len(walk_so.times), len(walk_so.unmet_labels))
    assert not walk_so.troubled.any()


def test_so_results_do_not_depend_on_threads(so_inputs, walk_so):
    args = dict(so_inputs, time_range=(0.5, 0.8))
    one = sinew.static_optimization(**args, threads=1)
    two = sinew.static_optimization(**args, threads=2)
    np.testing.assert_array_equal(one.activations, two.activations)


def test_gil_is_released_during_a_call(so_inputs):
    """While SO runs in another thread, this thread keeps running Python at a
    good part of its solo rate; with the GIL held by the call it would only
    run in the call's few Python-level moments."""
    import time

    def spin(until):
        n = 0
        while not until():
            n += 1
        return n

    t0 = time.perf_counter()
    solo = spin(lambda: time.perf_counter() - t0 > 0.3) / (time.perf_counter() - t0)
    done = threading.Event()
    model = sinew.Model.load(so_inputs["model"])
    coords = sinew.read_storage(so_inputs["coordinates"])
    args = dict(so_inputs, model=model, coordinates=coords, threads=1)

    def work():
        sinew.static_optimization(**args)
        done.set()

    t = threading.Thread(target=work)
    t1 = time.perf_counter()
    t.start()
    during = spin(done.is_set) / (time.perf_counter() - t1)
    t.join()
    assert during > 0.2 * solo, (during, solo)


def test_solve_s_is_the_library_time_inside_the_call(data, walk_ik):
    """`solve_s` (the library's time in a call) lies within the call's wall time."""
    import time

    model, _ = walk_ik
    markers = sinew.read_trc(data / WALK_TRC)
    t0 = time.perf_counter()
    r = sinew.ik(model, markers, tasks=data / "ik" / "gait10dof18musc" / "walk_Setup_IK.xml")
    wall = time.perf_counter() - t0
    assert 0 < r.solve_s <= wall
    d = data / "id" / "gait10dof18musc"
    t0 = time.perf_counter()
    tau = sinew.inverse_dynamics(model, r, external_loads=d / "subject01_walk_grf.xml", lowpass_hz=6.0)
    wall = time.perf_counter() - t0
    assert 0 < tau.solve_s <= wall
    t0 = time.perf_counter()
    so = sinew.static_optimization(model, r, external_loads=d / "subject01_walk_grf.xml", lowpass_hz=6.0,
                                   actuators=[data / "so" / "gait10dof18musc" / "gait10dof_Reserve_Actuators.xml"])
    wall = time.perf_counter() - t0
    assert 0 < so.solve_s <= wall


def test_two_calls_on_two_threads_run_faster_than_one_after_the_other(so_inputs):
    """The GIL released: two threads each making SO calls (one worker each) finish in less time than the
    same calls made one after the other. Best of three rounds, the order alternating. The same is timed
    for hashlib's SHA-256 (C code that releases the GIL) as a control: when even that gains nothing, the
    machine has no free second core and the test says so; otherwise the SO calls must gain as it does."""
    import hashlib
    import os
    import time

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if cores < 2:
        pytest.skip("one core: two calls cannot overlap")
    model = sinew.Model.load(so_inputs["model"])
    coords = sinew.read_storage(so_inputs["coordinates"])
    args = dict(so_inputs, model=model, coordinates=coords, threads=1)
    want = sinew.static_optimization(**args).forces
    t0 = time.perf_counter()
    sinew.static_optimization(**args)
    calls = max(2, int(0.25 / (time.perf_counter() - t0)))  # about 0.25 s of work per thread
    blob = b"\0" * (1 << 24)
    t0 = time.perf_counter()
    hashlib.sha256(blob).digest()
    hashes = max(2, int(0.25 / (time.perf_counter() - t0)))

    def so():
        out = [sinew.static_optimization(**args) for _ in range(calls)]
        for r in out:
            np.testing.assert_array_equal(r.forces, want)

    def sha():
        for _ in range(hashes):
            hashlib.sha256(blob).digest()

    def ratio(work):
        best = {}
        for k in range(3):
            for name in (("serial", "concurrent") if k % 2 == 0 else ("concurrent", "serial")):
                t0 = time.perf_counter()
                if name == "serial":
                    work()
                    work()
                else:
                    ts = [threading.Thread(target=work) for _ in range(2)]
                    for t in ts:
                        t.start()
                    for t in ts:
                        t.join()
                best[name] = min(best.get(name, float("inf")), time.perf_counter() - t0)
        return best["concurrent"] / best["serial"]

    control = ratio(sha)
    ours = ratio(so)
    if control > 0.8:
        pytest.skip(f"no free second core now: two SHA-256 threads take {control:.2f} of serial (SO: {ours:.2f})")
    assert ours < max(0.85, control + 0.1), (ours, control)
