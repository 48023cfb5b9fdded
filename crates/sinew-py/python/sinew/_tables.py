"""Time-series tables: marker trajectories and storage (.mot/.sto) tables."""

from __future__ import annotations

import os
from typing import Any, Optional, Sequence

import numpy as np

from . import _sinew

PathLike = "str | os.PathLike[str]"


def _float_array(values: Any, ndim: int, what: str) -> np.ndarray:
    try:
        a = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what}: expected numbers convertible to float64 ({e})") from None
    if a.ndim != ndim:
        raise ValueError(f"{what}: expected a {ndim}-D array, got shape {a.shape}")
    return a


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

        ``rate_hz`` defaults to the mean sample rate of ``times``.
        """
        t = _float_array(times, 1, "times")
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
        """A table from arrays: ``times (n,)``, ``values (n, len(labels))``."""
        t = _float_array(times, 1, "times")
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
    force plates' ground reactions in OpenSim's GRF layout, lab frame, N, m, N·m)."""

    def __init__(self, markers: Markers, forces: Table, n_plates: int):
        self.markers = markers
        self.forces = forces
        self.n_plates = n_plates

    @classmethod
    def read(cls, path: "str | os.PathLike[str]", min_vertical_force_n: float = 10.0) -> "C3d":
        d = _sinew.read_c3d(os.fspath(path), min_vertical_force_n)
        m, f = d["markers"], d["forces"]
        return cls(Markers(m["times"], m["labels"], m["values"], m["rate_hz"], m["warnings"]),
                   Table(f["times"], f["labels"], f["values"], f["name"], f["in_degrees"], f["header"]),
                   d["n_plates"])

    def __repr__(self) -> str:
        return f"C3d({self.markers!r}, {self.n_plates} plates)"


def read_trc(path, allow_ragged: bool = False) -> Markers:
    """Read a ``.trc`` file; see :meth:`Markers.read`."""
    return Markers.read(path, allow_ragged)


def read_storage(path) -> Table:
    """Read a ``.mot``/``.sto`` file; see :meth:`Table.read`."""
    return Table.read(path)


def read_c3d(path, min_vertical_force_n: float = 10.0) -> C3d:
    """Read a ``.c3d`` file; see :meth:`C3d.read`."""
    return C3d.read(path, min_vertical_force_n)
