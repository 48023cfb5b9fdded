"""Files: .trc, .mot/.sto, .c3d readers and writers, pandas/polars conversion."""

import numpy as np
import pytest

import sinew


def test_trc_reads_the_file_in_metres(data):
    m = sinew.read_trc(data / "formats" / "subject01_walk.trc")
    assert m.values.shape == (len(m.times), len(m.labels), 3)
    assert m.values.dtype == np.float64
    # First data row of the file (mm): the first marker's first coordinate.
    text = (data / "formats" / "subject01_walk.trc").read_text().splitlines()
    header = text[2].split()
    assert header[4] == "mm"
    first = text[6].split("\t")
    assert m.times[0] == float(first[1])
    assert m.values[0, 0, 0] == pytest.approx(float(first[2]) / 1000.0, rel=0, abs=1e-15)


def test_trc_round_trip_in_metres_is_exact(data, tmp_path):
    m = sinew.read_trc(data / "formats" / "subject01_walk.trc")
    out = tmp_path / "walk_m.trc"
    m.write(out, units="m")
    back = sinew.read_trc(out)
    assert back.labels == m.labels
    np.testing.assert_array_equal(back.times, m.times)
    np.testing.assert_array_equal(back.values, m.values)


def test_storage_round_trip_is_exact(data, tmp_path):
    t = sinew.read_storage(data / "id" / "gait10dof18musc" / "subject01_walk_IK_reference.mot")
    assert t.in_degrees is True
    out = tmp_path / "q.mot"
    t.write(out)
    back = sinew.read_storage(out)
    assert back.labels == t.labels and back.in_degrees is True
    np.testing.assert_array_equal(back.times, t.times)
    np.testing.assert_array_equal(back.values, t.values)


def test_to_pandas_round_trip(data):
    pytest.importorskip("pandas")
    t = sinew.read_storage(data / "id" / "gait10dof18musc" / "subject01_walk_grf.mot")
    df = t.to_pandas()
    assert list(df.columns) == t.labels and df.index.name == "time"
    back = sinew.Table.from_pandas(df)
    np.testing.assert_array_equal(back.values, t.values)
    np.testing.assert_array_equal(back.times, t.times)
    m = sinew.read_trc(data / "formats" / "subject01_walk.trc")
    mdf = m.to_pandas()
    assert mdf.shape == (len(m.times), 3 * len(m.labels))
    mback = sinew.Markers.from_pandas(mdf)
    assert mback.labels == m.labels
    np.testing.assert_array_equal(mback.values, m.values)


def test_from_arrays_checks_shape_and_dtype():
    with pytest.raises(ValueError, match="shape"):
        sinew.Markers.from_arrays([0.0, 0.01], ["a", "b"], np.zeros((2, 3, 3)))
    with pytest.raises(ValueError, match="float64"):
        sinew.Table.from_arrays([0.0], ["a"], [["x"]])
    with pytest.raises(ValueError, match="2-D"):
        sinew.Table.from_arrays([0.0], ["a"], [1.0])
    with pytest.raises(ValueError, match="unique"):
        sinew.Table.from_arrays([0.0], ["a", "a"], [[1.0, 2.0]])
    m = sinew.Markers.from_arrays(np.arange(5) * 0.01, ["a"], np.ones((5, 1, 3), dtype=np.float32))
    assert m.values.dtype == np.float64 and m.rate_hz == pytest.approx(100.0)


def test_c3d_markers_and_forces(data):
    files = sorted((data / "c3d").glob("*.c3d"))
    assert files, "bundled C3D files"
    c = sinew.read_c3d(files[0])
    assert c.markers.values.shape[1:] == (len(c.markers.labels), 3)
    assert len(c.forces.labels) == 9 * c.n_plates
    assert c.forces.values.shape == (len(c.forces.times), 9 * c.n_plates)
