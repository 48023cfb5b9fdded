"""Model: coordinates, forward kinematics against OpenSim 4.6, muscle paths
against OpenSim 4.6's MuscleAnalysis."""

import json

import numpy as np
import pytest

import sinew


@pytest.mark.parametrize("model_file,reference", [
    ("models/gait10dof18musc/gait10dof18musc.osim", "fk/gait10dof18musc.json"),
    ("models/arm26/arm26.osim", "fk/arm26.json"),
])
def test_fk_matches_opensim(data, model_file, reference):
    """Body poses and marker positions at OpenSim's 21 poses (default + 20
    random), within 1e-9 m and 1e-9 per rotation entry, as the Rust FK golden
    test (`tools/opensim_ref/fk_refs.py` made the references)."""
    ref = json.loads((data / reference).read_text())
    m = sinew.Model.load(data / model_file)
    assert m.coordinate_names == ref["coordinates"]
    assert m.motion_types == ref["coordinate_motion_types"]
    np.testing.assert_allclose(m.coordinate_ranges, np.array(ref["coordinate_ranges"]), rtol=0, atol=1e-8)
    q = np.array([s["q"] for s in ref["samples"]])
    idx = [m.body_index(b) for b in ref["bodies"]]
    x = m.body_transforms(q)[:, idx]
    want = np.array([s["bodies"] for s in ref["samples"]])  # (n, bodies, 12): p, R row-major
    np.testing.assert_allclose(x[:, :, :3, 3], want[:, :, :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(x[:, :, :3, :3], want[:, :, 3:].reshape(len(q), len(idx), 3, 3), rtol=0, atol=1e-9)
    if ref["markers"]:
        p = m.marker_positions(q)
        midx = [m.marker_index(k) for k in ref["markers"]]
        np.testing.assert_allclose(p[:, midx, :], np.array([s["markers"] for s in ref["samples"]]), rtol=0, atol=1e-9)


def test_path_lengths_and_moment_arms_match_opensim(data):
    """arm26 at the coordinates OpenSim's MuscleAnalysis reports (its
    Kinematics_q, printed to 20 digits): lengths and moment arms within
    1e-12 m, the Rust analyses golden test's tolerance."""
    d = data / "analyses" / "arm26" / "opensim-4.6"
    m = sinew.Model.load(data / "models" / "arm26" / "arm26.osim")
    kq = sinew.read_storage(d / "arm26_Kinematics_q.sto")
    assert kq.in_degrees
    q = np.column_stack([np.radians(kq.column(c)) for c in m.coordinate_names])
    lengths = sinew.read_storage(d / "arm26_MuscleAnalysis_Length.sto")
    got = m.path_lengths(q)
    cols = [m.path_names.index(n) for n in lengths.labels]
    np.testing.assert_allclose(got[:, cols], lengths.values, rtol=0, atol=1e-12)
    for c in m.coordinate_names:
        ref = sinew.read_storage(d / f"arm26_MuscleAnalysis_MomentArm_{c}.sto")
        r = m.moment_arms(q, coordinate=c)
        np.testing.assert_allclose(r[:, [m.path_names.index(n) for n in ref.labels]], ref.values, rtol=0, atol=1e-12)
        full = m.moment_arms(q)
        np.testing.assert_array_equal(full[:, :, m.coordinate_index(c)], r)


def test_model_info_and_shape_errors(data):
    m = sinew.Model.load(data / "models" / "gait10dof18musc" / "subject01.osim")
    info = m.info()
    assert info["coordinates"] == len(m.coordinate_names) == 10
    assert info["total_mass_kg"] == pytest.approx(m.total_mass_kg)
    with pytest.raises(ValueError, match="shape"):
        m.marker_positions(np.zeros((3, 9)))
    with pytest.raises(KeyError):
        m.moment_arms(np.zeros((1, 10)), coordinate="no_such_coordinate")


def test_scaled_model_scales_offsets_and_mass(data):
    """Factor s on every body: each marker's offset from the base body's origin
    (which hangs from the unscaled ground) scales by s at the zero pose;
    mass_kg sets the total mass."""
    m = sinew.Model.load(data / "models" / "arm26" / "arm26.osim")
    s = 1.1
    big = m.scaled([(b, (s, s, s)) for b in m.body_names if b != "ground"], mass_kg=80.0)
    q = np.zeros((1, len(m.coordinate_names)))
    base = m.body_index("base")
    rel = m.marker_positions(q)[0] - m.body_transforms(q)[0, base, :3, 3]
    rel_big = big.marker_positions(q)[0] - big.body_transforms(q)[0, base, :3, 3]
    np.testing.assert_allclose(rel_big, s * rel, rtol=0, atol=1e-12)
    assert big.total_mass_kg == pytest.approx(80.0, rel=1e-12)


def test_poses_of_wrong_dtype_or_shape_are_value_errors(data):
    """Poses of any real dtype convert; strings, complex numbers, objects, booleans and a wrong number of
    dimensions are a ValueError naming q, never a TypeError or a crash."""
    m = sinew.Model.load(data / "models" / "arm26" / "arm26.osim")
    q64 = np.zeros((2, 2))
    for f in (m.marker_positions, m.body_transforms, m.path_lengths, m.moment_arms):
        want = f(q64)
        np.testing.assert_array_equal(f(np.zeros((2, 2), dtype=np.int32)), want)
        np.testing.assert_array_equal(f(np.zeros((2, 2), dtype=np.float32)), want)
        np.testing.assert_array_equal(f([[0.0, 0.0], [0.0, 0.0]]), want)
        np.testing.assert_array_equal(f(np.zeros((2, 4))[:, ::2]), want)  # strided view
        for bad in (np.zeros((2, 2), dtype=complex), np.array([["0", "0"]]), np.zeros((2, 2), dtype=bool),
                    np.array([[None, 0.0]], dtype=object)):
            with pytest.raises(ValueError, match="dtype"):
                f(bad)
        for bad in (np.zeros(2), np.zeros((1, 2, 2)), 0.0):
            with pytest.raises(ValueError, match="2-D"):
                f(bad)
        with pytest.raises(ValueError, match="shape"):
            f(np.zeros((2, 3)))
        assert f(np.zeros((0, 2))).shape[0] == 0


def test_scaled_takes_a_dict_or_pairs_and_checks_them(data):
    m = sinew.Model.load(data / "models" / "arm26" / "arm26.osim")
    q = np.zeros((1, len(m.coordinate_names)))
    a = m.scaled({"r_humerus": (1.1, 1.0, 1.2)})
    b = m.scaled([("r_humerus", (1.1, 1.0, 1.2))])
    np.testing.assert_array_equal(a.marker_positions(q), b.marker_positions(q))
    assert not np.array_equal(a.marker_positions(q), m.marker_positions(q))
    for bad in ({"r_humerus": (1.1, 1.0)}, {"r_humerus": "big"}, 3.0):
        with pytest.raises(ValueError, match="factors"):
            m.scaled(bad)
    with pytest.raises(sinew.ScaleError, match="nobody"):
        m.scaled({"nobody": (1.0, 1.0, 1.0)})
