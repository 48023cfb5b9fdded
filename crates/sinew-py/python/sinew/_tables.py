"""Time-series tables: marker trajectories and storage (.mot/.sto) tables."""

from __future__ import annotations

import os
from typing import Any, Optional, Sequence

import numpy as np

from . import _sinew

PathLike = "str | os.PathLike[str]"


def _float_array(values: Any, ndim: int, what: str) -> np.ndarray:
    """``values`` as a C-contiguous float64 array of ``ndim`` dimensions (no copy when it is one already).

    Real numbers of any integer or floating dtype convert; strings, objects, complex numbers and booleans
    are a ``ValueError`` naming ``what``, as is a wrong number of dimensions.
    """
    try:
        a = np.asarray(values)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what}: expected numbers convertible to float64 ({e})") from None
    if a.dtype.kind not in "iuf":
        raise ValueError(f"{what}: expected real numbers convertible to float64, got an array of dtype {a.dtype}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.ndim != ndim:
        raise ValueError(f"{what}: expected a {ndim}-D array, got shape {a.shape}")
    return a


def _times(times: Any, strictly: bool) -> np.ndarray:
    t = _float_array(times, 1, "times")
    if not np.all(np.isfinite(t)):
        raise ValueError("times: expected finite numbers (s), got NaN or infinity")
    d = np.diff(t)
    if np.any(d <= 0) if strictly else np.any(d < 0):
        k = int(np.argmax(d <= 0 if strictly else d < 0))
        raise ValueError(f"times: expected {'increasing' if strictly else 'non-decreasing'} times, "
                         f"but row {k + 1} ({t[k + 1]!r} s) follows {t[k]!r} s")
    return t


def _labels(labels: Sequence[str], what: str) -> list:
    out = [str(x) for x in labels]
    if len(set(out)) != len(out):
        raise ValueError(f"{what}: labels must be unique")
    return out


class Markers:
    """Marker trajectories: ``values[frame, marker, xyz]`` in metres.

    Attributes
    ----------
    times : numpy.ndarray, shape (n,)
        Seconds.
    labels : list[str]
        Marker names.
    values : numpy.ndarray, shape (n, m, 3)
        Positions in metres; NaN marks a gap.
    rate_hz : float
        Data rate.
    """

    def __init__(self, times: np.ndarray, labels: list, values: np.ndarray, rate_hz: float = 0.0,
                 warnings: Optional[list] = None):
        self.times = times
        self.labels = labels
        self.values = values
        self.rate_hz = float(rate_hz)
        self.warnings = list(warnings or [])

    @classmethod
    def from_arrays(cls, times: Any, labels: Sequence[str], values: Any, rate_hz: Optional[float] = None) -> "Markers":
        """Marker data from arrays: ``times (n,)`` s, ``values (n, m, 3)`` m (NaN = gap).

        ``rate_hz`` defaults to the mean sample rate of ``times``. Times must increase; any
        real dtype converts to float64; wrong shapes or dtypes raise ``ValueError``.
        """
        t = _times(times, strictly=True)
        v = _float_array(values, 3, "values")
        names = _labels(labels, "markers")
        if v.shape != (t.shape[0], len(names), 3):
            raise ValueError(f"values: expected shape (frames, markers, 3) = ({t.shape[0]}, {len(names)}, 3), got {v.shape}")
        if rate_hz is None:
            rate_hz = (len(t) - 1) / (t[-1] - t[0]) if len(t) > 1 and t[-1] > t[0] else 1.0
        return cls(t, names, v, rate_hz)

    @classmethod
    def read(cls, path: "str | os.PathLike[str]", allow_ragged: bool = False) -> "Markers":
        """Read a ``.trc`` file (positions converted to metres)."""
        d = _sinew.read_trc(os.fspath(path), allow_ragged)
        return cls(d["times"], d["labels"], d["values"], d["rate_hz"], d["warnings"])

    def write(self, path: "str | os.PathLike[str]", units: str = "mm") -> None:
        """Write a ``.trc`` file (atomically) in ``units`` (``mm``, ``cm`` or ``m``)."""
        v = _float_array(self.values, 3, "values")
        _sinew.write_trc(os.fspath(path), _float_array(self.times, 1, "times"), list(self.labels), v, self.rate_hz, units)

    @property
    def n_frames(self) -> int:
        return int(self.values.shape[0])

    def column_labels(self) -> list:
        """``<marker>_x``, ``_y``, ``_z`` for each marker (the flat layout of ``to_pandas``)."""
        return [f"{m}_{c}" for m in self.labels for c in "xyz"]

    def to_pandas(self):
        """A ``pandas.DataFrame`` indexed by time, columns ``<marker>_x/_y/_z`` (m)."""
        import pandas as pd

        df = pd.DataFrame(self.values.reshape(self.n_frames, -1), columns=self.column_labels())
        df.index = pd.Index(self.times, name="time")
        return df

    def to_polars(self):
        """A ``polars.DataFrame`` with a ``time`` column and ``<marker>_x/_y/_z`` (m)."""
        import polars as pl

        cols = {"time": self.times}
        flat = self.values.reshape(self.n_frames, -1)
        for i, name in enumerate(self.column_labels()):
            cols[name] = flat[:, i]
        return pl.DataFrame(cols)

    @classmethod
    def from_pandas(cls, df) -> "Markers":
        """The inverse of :meth:`to_pandas`."""
        cols = list(df.columns)
        if len(cols) % 3 or any(not c.endswith(("_x", "_y", "_z")) for c in cols):
            raise ValueError("columns must be <marker>_x, <marker>_y, <marker>_z triples")
        names = [c[:-2] for c in cols[::3]]
        v = df.to_numpy(dtype=np.float64).reshape(len(df), len(names), 3)
        return cls.from_arrays(df.index.to_numpy(dtype=np.float64), names, v)

    def __repr__(self) -> str:
        return f"Markers({self.n_frames} frames, {len(self.labels)} markers, {self.rate_hz:g} Hz)"


class Table:
    """A time-series table (OpenSim ``.mot``/``.sto``): ``values[row, column]``.

    Attributes
    ----------
    times : numpy.ndarray, shape (n,)
    labels : list[str]
    values : numpy.ndarray, shape (n, k)
    name : str
        The table's name line.
    in_degrees : bool or None
        For coordinate tables: rotational columns are in degrees. ``None``:
        not declared (the file extension decides, as in OpenSim).
    """

    def __init__(self, times: np.ndarray, labels: list, values: np.ndarray, name: str = "",
                 in_degrees: Optional[bool] = None, header: Optional[list] = None):
        self.times = times
        self.labels = labels
        self.values = values
        self.name = name
        self.in_degrees = in_degrees
        self.header = list(header or [])

    @classmethod
    def from_arrays(cls, times: Any, labels: Sequence[str], values: Any, name: str = "",
                    in_degrees: Optional[bool] = None) -> "Table":
        """A table from arrays: ``times (n,)`` (non-decreasing), ``values (n, len(labels))``; any real
        dtype converts to float64, wrong shapes or dtypes raise ``ValueError``."""
        t = _times(times, strictly=False)
        v = _float_array(values, 2, "values")
        names = _labels(labels, "columns")
        if v.shape != (t.shape[0], len(names)):
            raise ValueError(f"values: expected shape (rows, columns) = ({t.shape[0]}, {len(names)}), got {v.shape}")
        return cls(t, names, v, name, in_degrees)

    @classmethod
    def read(cls, path: "str | os.PathLike[str]") -> "Table":
        """Read a ``.mot``/``.sto`` file as written (no unit conversion)."""
        d = _sinew.read_storage(os.fspath(path))
        return cls(d["times"], d["labels"], d["values"], d["name"], d["in_degrees"], d["header"])

    def write(self, path: "str | os.PathLike[str]") -> None:
        """Write a ``.mot``/``.sto`` file (atomically)."""
        _sinew.write_storage(os.fspath(path), *self._args()[1:4], self.name, self.in_degrees, list(self.header))

    def _args(self) -> tuple:
        t = _float_array(self.times, 1, "times")
        v = _float_array(self.values, 2, "values")
        if v.shape != (t.shape[0], len(self.labels)):
            raise ValueError(f"values: expected shape ({t.shape[0]}, {len(self.labels)}), got {v.shape}")
        return (self.name, t, list(self.labels), v, self.in_degrees, list(self.header))

    def column(self, label: str) -> np.ndarray:
        """The values of one column."""
        try:
            return self.values[:, self.labels.index(label)]
        except ValueError:
            raise KeyError(label) from None

    def to_pandas(self):
        """A ``pandas.DataFrame`` indexed by time."""
        import pandas as pd

        df = pd.DataFrame(self.values, columns=list(self.labels))
        df.index = pd.Index(self.times, name="time")
        return df

    def to_polars(self):
        """A ``polars.DataFrame`` with a ``time`` column first."""
        import polars as pl

        cols = {"time": self.times}
        for i, name in enumerate(self.labels):
            cols[name] = self.values[:, i]
        return pl.DataFrame(cols)

    @classmethod
    def from_pandas(cls, df, name: str = "", in_degrees: Optional[bool] = None) -> "Table":
        """The inverse of :meth:`to_pandas` (index = time)."""
        return cls.from_arrays(df.index.to_numpy(dtype=np.float64), [str(c) for c in df.columns],
                               df.to_numpy(dtype=np.float64), name, in_degrees)

    def __repr__(self) -> str:
        return f"Table('{self.name}', {len(self.times)} rows, {len(self.labels)} columns)"


class C3d:
    """A C3D trial: ``markers`` (:class:`Markers`, m) and ``forces`` (:class:`Table`, the
    force plates' ground reactions in OpenSim's GRF layout, lab frame, N, m, N·m, at the analog rate),
    ``plate_corners`` ``(plates, 4, 3)`` m (lab frame, the file's ``FORCE_PLATFORM:CORNERS``).
    ``times``, ``labels`` and ``values`` are the markers'."""

    def __init__(self, markers: Markers, forces: Table, n_plates: int, plate_corners: Optional[np.ndarray] = None):
        self.markers = markers
        self.forces = forces
        self.n_plates = n_plates
        self.plate_corners = np.zeros((n_plates, 4, 3)) if plate_corners is None else plate_corners

    @property
    def times(self) -> np.ndarray:
        return self.markers.times

    @property
    def labels(self) -> list:
        return self.markers.labels

    @property
    def values(self) -> np.ndarray:
        return self.markers.values

    @property
    def rate_hz(self) -> float:
        return self.markers.rate_hz

    @classmethod
    def read(cls, path: "str | os.PathLike[str]", min_vertical_force_n: float = 10.0) -> "C3d":
        """Read a ``.c3d`` file: markers in metres, force plates (types 1, 2 and 4) as ground reactions
        (a plate below ``min_vertical_force_n`` is unloaded: centre of pressure at its centre, no
        free moment)."""
        d = _sinew.read_c3d(os.fspath(path), min_vertical_force_n)
        m, f = d["markers"], d["forces"]
        return cls(Markers(m["times"], m["labels"], m["values"], m["rate_hz"], m["warnings"]),
                   Table(f["times"], f["labels"], f["values"], f["name"], f["in_degrees"], f["header"]),
                   d["n_plates"], d["plate_corners"])

    @classmethod
    def from_arrays(cls, times: Any, labels: Sequence[str], values: Any, rate_hz: Optional[float] = None,
                    forces: Any = None, plate_corners: Any = None) -> "C3d":
        """A trial from arrays: markers as :meth:`Markers.from_arrays` (``times (n,)`` s at a constant
        ``rate_hz``, ``values (n, m, 3)`` m), and optionally force plates: ``plate_corners
        (plates, 4, 3)`` m (lab frame, numbered as in the C3D format: ``x̂ ∥ c1 − c2``, the surface
        normal ``∥ (c1 − c2) × (c1 − c4)``) with ``forces``, a :class:`Table` or an array
        ``(n * k, 9 * plates)`` at ``k`` analog samples per frame, per plate ``<n>_ground_force_v{x,y,z}``
        N, ``<n>_ground_force_p{x,y,z}`` m (on the plate surface), ``<n>_ground_torque_{x,y,z}`` N·m."""
        m = Markers.from_arrays(times, labels, values, rate_hz)
        if (forces is None) != (plate_corners is None):
            raise ValueError("forces and plate_corners: give both, or neither")
        if forces is None:
            return cls(m, Table(m.times[:0], [], np.zeros((0, 0)), "", False), 0)
        c = _float_array(plate_corners, 3, "plate_corners")
        if c.shape[1:] != (4, 3):
            raise ValueError(f"plate_corners: expected shape (plates, 4, 3), got {c.shape}")
        n_plates = c.shape[0]
        if isinstance(forces, Table):
            ft = Table.from_arrays(forces.times, forces.labels, forces.values, forces.name, False)
        else:
            fv = _float_array(forces, 2, "forces")
            k = fv.shape[0] // max(len(m.times), 1)
            dt = 1.0 / (m.rate_hz * max(k, 1))
            ft = Table.from_arrays(m.times[0] + dt * np.arange(fv.shape[0]) if len(m.times) else np.zeros(0),
                                   [lab for p in range(1, n_plates + 1) for lab in _grf_labels(p)], fv, "", False)
        if ft.values.shape[1] != 9 * n_plates:
            raise ValueError(f"forces: expected 9 columns per plate ({9 * n_plates}), got {ft.values.shape[1]}")
        return cls(m, ft, n_plates, c)

    def _analog_per_frame(self) -> int:
        n, rows = len(self.markers.times), len(self.forces.times)
        if self.n_plates == 0:
            return 1
        if n == 0 or rows % n or rows == 0:
            raise ValueError(f"forces: {rows} rows are not a whole number of samples per frame for {n} frames")
        return rows // n

    def write(self, path: "str | os.PathLike[str]", units: str = "mm") -> None:
        """Write a ``.c3d`` file (atomically): points in ``units`` (``mm``, ``cm`` or ``m``; NaN = a gap,
        written as an invalid point), single-precision floats, the force plates as type 1 plates
        (force, centre of pressure on the plate, free moment about its normal), so that
        :func:`read_c3d` gives the same markers and forces to single precision. Times are frame
        numbers at ``rate_hz`` (first frame ``round(times[0] * rate_hz) + 1``)."""
        m = self.markers
        t = _float_array(m.times, 1, "times")
        v = _float_array(m.values, 3, "values")
        rate = float(m.rate_hz)
        if not rate > 0:
            raise ValueError(f"rate_hz {rate}: expected a positive frame rate")
        first = int(round(t[0] * rate)) + 1 if len(t) else 1
        if first < 1:
            raise ValueError(f"times start at {t[0]} s: C3D frames are numbered from 1 (time 0)")
        if len(t) and np.max(np.abs(t - (first - 1 + np.arange(len(t))) / rate)) > 1e-3 / rate:
            raise ValueError(f"times: C3D frames are evenly spaced at rate_hz ({rate:g} Hz) from a whole frame")
        corners = forces = None
        k = self._analog_per_frame()
        if self.n_plates:
            corners = _float_array(self.plate_corners, 3, "plate_corners")
            forces = _float_array(self.forces.values, 2, "forces")
        _sinew.write_c3d(os.fspath(path), list(m.labels), v, rate, first, units, corners, forces, k)

    def __repr__(self) -> str:
        return f"C3d({self.markers!r}, {self.n_plates} plates)"


def _grf_labels(n: int) -> list:
    return [f"{n}_ground_{q}" for q in ("force_vx", "force_vy", "force_vz", "force_px", "force_py", "force_pz",
                                         "torque_x", "torque_y", "torque_z")]


def read_trc(path, allow_ragged: bool = False) -> Markers:
    """Read a ``.trc`` file; see :meth:`Markers.read`."""
    return Markers.read(path, allow_ragged)


def read_storage(path) -> Table:
    """Read a ``.mot``/``.sto`` file; see :meth:`Table.read`."""
    return Table.read(path)


def read_c3d(path, min_vertical_force_n: float = 10.0) -> C3d:
    """Read a ``.c3d`` file; see :meth:`C3d.read`."""
    return C3d.read(path, min_vertical_force_n)


def write_c3d(path, c3d: C3d, units: str = "mm") -> None:
    """Write a ``.c3d`` file; see :meth:`C3d.write`."""
    c3d.write(path, units)
