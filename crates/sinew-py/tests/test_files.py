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


def test_to_polars_matches_to_pandas(data):
    pl = pytest.importorskip("polars")
    t = sinew.read_storage(data / "id" / "gait10dof18musc" / "subject01_walk_grf.mot")
    df = t.to_polars()
    assert isinstance(df, pl.DataFrame)
    assert df.columns == ["time", *t.labels] and df.height == len(t.times)
    np.testing.assert_array_equal(df["time"].to_numpy(), t.times)
    np.testing.assert_array_equal(df.select(t.labels).to_numpy(), t.values)
    m = sinew.read_trc(data / "formats" / "subject01_walk.trc")
    mdf = m.to_polars()
    assert mdf.columns == ["time", *m.column_labels()]
    np.testing.assert_array_equal(mdf.select(m.column_labels()).to_numpy(), m.values.reshape(len(m.times), -1))


def test_from_arrays_rejects_wrong_dtypes_and_times():
    for bad, dtype in ((np.array([[1 + 2j]]), "complex"), (np.array([["1.0"]]), "<U3"), (np.array([[True]]), "bool"),
                       (np.array([[object()]]), "object")):
        with pytest.raises(ValueError, match="dtype"):
            sinew.Table.from_arrays([0.0], ["a"], bad)
    with pytest.raises(ValueError, match="increasing"):
        sinew.Markers.from_arrays([0.0, 0.02, 0.01], ["a"], np.zeros((3, 1, 3)))
    with pytest.raises(ValueError, match="finite"):
        sinew.Markers.from_arrays([0.0, np.nan], ["a"], np.zeros((2, 1, 3)))
    with pytest.raises(ValueError, match="1-D"):
        sinew.Markers.from_arrays([[0.0]], ["a"], np.zeros((1, 1, 3)))
    # Integer data converts; a float64 C-contiguous array is taken as it is (no copy).
    t = sinew.Table.from_arrays(np.arange(3), ["a"], np.arange(3).reshape(3, 1))
    assert t.values.dtype == np.float64 and t.times.dtype == np.float64
    v = np.zeros((3, 1))
    assert sinew.Table.from_arrays([0.0, 1.0, 2.0], ["a"], v).values is v


def test_c3d_write_read_round_trip(data, tmp_path):
    """read -> write -> read: the markers (gaps kept) and the force plates' ground reactions come back to
    single precision (the file's samples are 32-bit floats), the plate geometry exactly as written."""
    c = sinew.read_c3d(data / "c3d" / "Qualisys.c3d")
    assert c.n_plates == 2 and c.plate_corners.shape == (2, 4, 3)
    assert c.times is c.markers.times and c.values is c.markers.values and c.labels == c.markers.labels
    out = tmp_path / "copy.c3d"
    c.write(out)
    back = sinew.read_c3d(out)
    assert back.labels == c.labels and back.rate_hz == c.rate_hz
    np.testing.assert_array_equal(back.times, c.times)
    np.testing.assert_array_equal(np.isnan(back.values), np.isnan(c.values))
    ok = ~np.isnan(c.values)
    # mm as float32: within one part in 1e7 of the largest coordinate.
    tol = 1e-7 * np.nanmax(np.abs(c.values)) * 2
    assert np.max(np.abs(back.values[ok] - c.values[ok])) <= tol
    assert back.forces.labels == c.forces.labels and back.n_plates == 2
    np.testing.assert_allclose(back.plate_corners, c.plate_corners, rtol=1e-7, atol=1e-9)
    np.testing.assert_array_equal(back.forces.times, c.forces.times)
    f, g = c.forces.values, back.forces.values
    # Per column within a few float32 steps of its largest value (1e-12 where the column is ~0).
    tol = 1e-6 * np.max(np.abs(f), axis=0) + 1e-12
    assert np.all(np.abs(g - f) <= tol), np.max(np.abs(g - f) / tol)
    # from_arrays with the same content writes the same bytes.
    again = sinew.C3d.from_arrays(c.times, c.labels, c.values, c.rate_hz, forces=c.forces, plate_corners=c.plate_corners)
    out2 = tmp_path / "again.c3d"
    again.write(out2)
    assert out2.read_bytes() == out.read_bytes()


def test_c3d_from_arrays_markers_only_and_checks(tmp_path):
    t = np.arange(4) / 100.0 + 0.5
    v = np.arange(4 * 2 * 3, dtype=float).reshape(4, 2, 3) / 10.0
    v[2, 1] = np.nan
    c = sinew.C3d.from_arrays(t, ["A", "B"], v, 100.0)
    p = tmp_path / "m.c3d"
    c.write(p, units="m")
    back = sinew.read_c3d(p)
    assert back.n_plates == 0 and back.labels == ["A", "B"] and back.rate_hz == 100.0
    np.testing.assert_allclose(back.times, t, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(back.values, v.astype(np.float32).astype(np.float64))
    with pytest.raises(ValueError, match="both"):
        sinew.C3d.from_arrays(t, ["A", "B"], v, 100.0, forces=np.zeros((4, 9)))
    with pytest.raises(ValueError, match=r"\(plates, 4, 3\)"):
        sinew.C3d.from_arrays(t, ["A", "B"], v, 100.0, forces=np.zeros((4, 9)), plate_corners=np.zeros((1, 3, 3)))
    with pytest.raises(ValueError, match="evenly spaced"):
        sinew.C3d.from_arrays([0.0, 0.011, 0.02, 0.03], ["A", "B"], v, 100.0).write(tmp_path / "x.c3d")
    # Degenerate plate corners: a clear error naming the file, nothing written.
    bad = sinew.C3d.from_arrays(t, ["A", "B"], v, 100.0, forces=np.zeros((4, 9)), plate_corners=np.zeros((1, 4, 3)))
    with pytest.raises(sinew.FormatError, match="corners") as e:
        bad.write(tmp_path / "bad.c3d")
    assert e.value.file == str(tmp_path / "bad.c3d") and not (tmp_path / "bad.c3d").exists()
