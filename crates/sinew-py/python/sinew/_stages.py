"""The stages (IK, ID, SO) and their results."""

from __future__ import annotations

import os
from typing import Any, Iterable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _sinew
from ._tables import Markers, Table, _float_array

Model = _sinew.Model


def _model(model: Union["Model", str, os.PathLike]) -> "Model":
    if isinstance(model, Model):
        return model
    return Model.load(os.fspath(model))


def _markers(markers: Union[Markers, str, os.PathLike]) -> Markers:
    if isinstance(markers, Markers):
        return markers
    if not isinstance(markers, (str, os.PathLike)):
        raise ValueError(f"markers: expected Markers (Markers.from_arrays(times, labels, values)) or a .trc path, "
                         f"not {type(markers).__name__}")
    return Markers.read(markers)


def _table(t: Any, what: str = "coordinates") -> Table:
    if isinstance(t, Table):
        return t
    if isinstance(t, IkResult):
        return t.coordinates()
    if not isinstance(t, (str, os.PathLike)):
        raise ValueError(f"{what}: expected a Table (Table.from_arrays(times, labels, values, in_degrees=...)), an "
                         f"IkResult or a .mot/.sto path, not {type(t).__name__}")
    return Table.read(t)


def _range(time_range: Optional[Sequence[float]]) -> Optional[Tuple[float, float]]:
    if time_range is None:
        return None
    a, b = time_range
    return (float(a), float(b))


def _path(p: Any) -> Optional[str]:
    return None if p is None else os.fspath(p)


class _Result:
    """Common conversions of a result with ``times``, ``labels`` and ``values``."""

    times: np.ndarray
    labels: list
    values: np.ndarray

    def table(self) -> Table:
        return Table(self.times, list(self.labels), self.values, getattr(self, "_name", ""), False)

    def to_pandas(self):
        return self.table().to_pandas()

    def to_polars(self):
        return self.table().to_polars()


class IkResult(_Result):
    """Inverse kinematics of a trial.

    ``q`` (alias ``values``) is ``(frames, coordinates)`` in rad and m, every
    model coordinate in model order. Per-frame reports are arrays of length
    ``frames``: ``marker_error_rms``, ``marker_error_max`` (m),
    ``total_squared_error`` (m²), ``iterations``, ``converged``,
    ``underdetermined``, ``no_data``, ``cold_start``, ``markers_observed``,
    ``objective``, ``constraint_violation_m``; ``worst_marker`` names the marker
    with the largest error per frame. ``marker_locations`` ``(frames, markers,
    3)`` m when asked for (markers in ``marker_names`` order). ``solve_s``: the
    library's time inside the call (the task set read, tasks, problem and
    solve; the Python side's argument and result conversion excluded).
    """

    def __init__(self, model: "Model", d: dict):
        self.model = model
        self.times = d["times"]
        self.q = d["q"]
        self.values = self.q
        self.labels = model.coordinate_names
        self.marker_names = d["marker_names"]
        self.warnings = d["warnings"]
        for k in ("total_squared_error", "marker_error_rms", "marker_error_max", "worst_marker", "iterations",
                  "converged", "underdetermined", "no_data", "cold_start", "markers_observed", "objective",
                  "constraint_violation_m"):
            setattr(self, k, d[k])
        self.marker_locations = d.get("marker_locations")
        self.solve_s = d["solve_s"]
        self._name = "Coordinates"

    @property
    def flagged(self) -> np.ndarray:
        """Frames that did not converge, were underdetermined or had no data."""
        return ~self.converged | self.underdetermined | self.no_data

    def coordinates(self) -> Table:
        """The coordinates as OpenSim's IK writes them: rotational in degrees
        (``in_degrees=True``), translational in m. ID and SO take this table."""
        deg = np.array([m == "rotational" for m in self.model.motion_types])
        v = np.where(deg[None, :], np.degrees(self.q), self.q)
        return Table(self.times, list(self.labels), v, "Coordinates", True)

    def table(self) -> Table:
        return Table(self.times, list(self.labels), self.q, "Coordinates", False)

    def marker_errors(self) -> Table:
        """``total_squared_error`` (m²), ``marker_error_RMS``, ``marker_error_max`` (m), as OpenSim's
        ``_ik_marker_errors.sto``."""
        v = np.column_stack([self.total_squared_error, self.marker_error_rms, self.marker_error_max])
        return Table(self.times, ["total_squared_error", "marker_error_RMS", "marker_error_max"], v,
                     "Model Marker Errors from IK", False)

    def report(self) -> Table:
        """The per-frame solver report (Sinew's ``_ik_solver_report.sto`` columns)."""
        cols = ["iterations", "converged", "underdetermined", "no_data", "cold_start", "markers_observed",
                "objective", "constraint_violation_m"]
        v = np.column_stack([np.asarray(getattr(self, c), dtype=np.float64) for c in cols])
        return Table(self.times, cols, v, "Sinew IK solver report", False)

    def __repr__(self) -> str:
        return (f"IkResult({len(self.times)} frames, {len(self.labels)} coordinates, "
                f"marker RMS mean {1e3 * float(np.mean(self.marker_error_rms)):.2f} mm, "
                f"{int(np.sum(self.flagged))} flagged)")


class IdResult(_Result):
    """Inverse dynamics: ``values`` ``(frames, coordinates)`` N·m / N with labels
    ``<coordinate>_moment`` / ``_force`` in multibody tree order, as OpenSim's ID.
    ``solve_s``: the library's time inside the call (the external loads read,
    then the tool: filtering, splines, dynamics)."""

    def __init__(self, d: dict):
        self.times = d["times"]
        self.labels = d["labels"]
        self.values = d["values"]
        self.notes = d["notes"]
        self.warnings = d["warnings"]
        self.body_force_labels = d["body_force_labels"]
        self.body_forces = d["body_forces"]
        self.solve_s = d["solve_s"]
        self._name = "Inverse Dynamics"

    def __repr__(self) -> str:
        return f"IdResult({len(self.times)} frames, {len(self.labels)} generalised forces)"


class SoResult(_Result):
    """Static optimisation: ``activations`` and ``forces`` ``(frames, actuators)``
    (forces N or N·m), labels in OpenSim's column order. ``values`` is ``forces``.

    Per-frame reports: ``iterations``, ``failed`` (None or the solver's message),
    ``unmet`` ``(frames, len(unmet_labels))``: demand not met per coordinate
    (τ − A x, N·m or N; 0 where met). ``solve_s``: the library's time inside the
    call (the actuator and external-load files read, then the tool).
    """

    def __init__(self, d: dict):
        self.times = d["times"]
        self.labels = d["labels"]
        self.activations = d["activations"]
        self.forces = d["forces"]
        self.values = self.forces
        self.iterations = d["iterations"]
        self.failed = d["failed"]
        self.unmet_labels = d["unmet_labels"]
        self.unmet = d["unmet"]
        self.notes = d["notes"]
        self.solve_s = d["solve_s"]
        self._name = "Static Optimization"

    def activation_table(self) -> Table:
        return Table(self.times, list(self.labels), self.activations, "Static Optimization", False)

    def force_table(self) -> Table:
        return Table(self.times, list(self.labels), self.forces, "Static Optimization", False)

    @property
    def troubled(self) -> np.ndarray:
        """Frames whose demand was not met or whose solve failed."""
        failed = np.array([f is not None for f in self.failed], dtype=bool)
        unmet = np.any(self.unmet != 0.0, axis=1) if self.unmet.size else np.zeros(len(self.times), dtype=bool)
        return failed | unmet

    def __repr__(self) -> str:
        return f"SoResult({len(self.times)} frames, {len(self.labels)} actuators, {int(np.sum(self.troubled))} troubled)"


def ik(model, markers, tasks=None, marker_weights: Optional[Mapping[str, float]] = None, coordinates=None,
       time_range: Optional[Sequence[float]] = None, accuracy: Optional[float] = None,
       constraint_weight: Optional[float] = None, marker_locations: bool = False,
       threads: Optional[int] = None) -> IkResult:
    """Inverse kinematics (OpenSim's weighted least squares per frame), as ``sinew ik``.

    A trial of 128 frames or more is solved in segments on ``threads`` workers
    (default one per core); the segments depend on the trial only, so the
    numbers are the same for any thread count.

    Parameters
    ----------
    model : Model or path
    markers : Markers or path to a ``.trc``
    tasks : path, optional
        An IKTaskSet file, or an IK setup whose task set is used. Without it
        (and without ``marker_weights``) every marker of the data that the model
        has is tracked with weight 1.
    marker_weights : dict, optional
        ``{marker: weight}`` instead of a task-set file.
    coordinates : Table or path, optional
        Coordinate data for ``from_file`` coordinate tasks.
    time_range : (t0, t1), optional
        Seconds; default the whole trial.
    accuracy : float, optional
        Convergence tolerance (default 1e-5).
    constraint_weight : float, optional
        Weight of constraint violations (default infinity: exact).
    marker_locations : bool
        Also return the model's marker positions per frame.
    threads : int, optional
        Worker threads over the segments (default one per core).
    """
    m = _model(model)
    mk = _markers(markers)
    v = _float_array(mk.values, 3, "markers.values")
    if v.shape[1:] != (len(mk.labels), 3) or v.shape[0] != len(mk.times):
        raise ValueError(f"markers.values: expected shape ({len(mk.times)}, {len(mk.labels)}, 3), got {v.shape}")
    t = _float_array(mk.times, 1, "markers.times")
    weights = None if marker_weights is None else [(str(k), float(w)) for k, w in marker_weights.items()]
    coords = None if coordinates is None else _table(coordinates)._args()
    d = _sinew.ik(m, t, list(mk.labels), v, _path(tasks), weights, coords, _range(time_range), accuracy,
                  constraint_weight, marker_locations, threads)
    return IkResult(m, d)


def _payload(p: Any) -> str:
    if isinstance(p, str):
        return p
    body = p["body"]
    com = ",".join(repr(float(x)) for x in p["com_m"])
    s = f"{body}:{float(p['mass_kg'])!r}:{com}"
    if p.get("inertia_kg_m2") is not None:
        s += ":" + ",".join(repr(float(x)) for x in p["inertia_kg_m2"])
    return s


def inverse_dynamics(model, coordinates, external_loads=None, lowpass_hz: Optional[float] = None,
                     time_range: Optional[Sequence[float]] = None, exclude: Optional[Iterable[str]] = None,
                     payloads: Iterable[Any] = (), estimate_loaded_grf: bool = False,
                     body_forces: Iterable[Tuple[str, Sequence[float], Sequence[float]]] = (),
                     joints_to_report_body_forces: Iterable[str] = (),
                     opensim_ball_joint_rates: bool = False) -> IdResult:
    """Inverse dynamics (OpenSim's InverseDynamicsTool), as ``sinew id``.

    Parameters
    ----------
    model : Model or path
    coordinates : Table, IkResult or path to a ``.mot``/``.sto``
        Degrees or radians as the table declares (``in_degrees``).
    external_loads : path, optional
        OpenSim ExternalLoads XML; its data file resolves against the XML's folder.
    lowpass_hz : float, optional
        Low-pass cut-off for the coordinates (OpenSim's padding and filter);
        default no filtering.
    time_range : (t0, t1), optional
    exclude : list of str, optional
        Forces to exclude (names, or ``All``, ``Actuators``, ``Muscles``);
        default ``["Muscles"]``.
    payloads : list
        Rigid loads welded to bodies: ``"BODY:MASS_KG:X,Y,Z[:IXX,IYY,IZZ]"`` or
        ``{"body":, "mass_kg":, "com_m": (x, y, z), "inertia_kg_m2": (ixx, iyy, izz)}``.
    estimate_loaded_grf : bool
        Add the payloads' weight and inertial force to the measured ground reactions (an estimate).
    body_forces : list of (body, force_N (ground axes), point_m (body frame))
        Constant external forces.
    joints_to_report_body_forces : list of str
        Joints whose equivalent body forces are returned (``body_forces``).
    opensim_ball_joint_rates : bool
        Reproduce OpenSim's treatment of moving ball-type joints.
    """
    m = _model(model)
    d = _sinew.inverse_dynamics(m, _table(coordinates)._args(), _path(external_loads), lowpass_hz, _range(time_range),
                                None if exclude is None else [str(x) for x in exclude],
                                [_payload(p) for p in payloads], estimate_loaded_grf,
                                [(str(b), [float(x) for x in f], [float(x) for x in p]) for b, f, p in body_forces],
                                [str(j) for j in joints_to_report_body_forces], opensim_ball_joint_rates)
    return IdResult(d)


def static_optimization(model, coordinates, external_loads=None, actuators: Iterable[Any] = (),
                        auto_reserves: Optional[float] = None, lowpass_hz: Optional[float] = None,
                        time_range: Optional[Sequence[float]] = None, exponent: float = 2.0,
                        deprecated_thelen: bool = False, include_passive: bool = False,
                        volume_weighted: bool = False, moment_matching: Optional[float] = None,
                        threads: Optional[int] = None) -> SoResult:
    """Static optimisation (OpenSim's StaticOptimization analysis), as ``sinew so``.

    Frames run in parallel on ``threads`` workers (default one per core);
    results are identical for any count.

    Parameters
    ----------
    model : Model or path
    coordinates : Table, IkResult or path
    external_loads : path, optional
        ExternalLoads XML (data file beside it).
    actuators : list of paths
        Reserve/residual actuator ForceSet files.
    auto_reserves : float, optional
        Add an unbounded reserve CoordinateActuator with this optimal force on
        every free coordinate that has none.
    lowpass_hz : float, optional
    time_range : (t0, t1), optional
    exponent : float
        Cost exponent p of Σ|a|^p (OpenSim's activation_exponent).
    deprecated_thelen : bool
        Read Thelen2003Muscle as Thelen2003Muscle_Deprecated.
    include_passive, volume_weighted, moment_matching
        Options not in OpenSim (results then differ from OpenSim's by design).
    threads : int, optional
    """
    m = _model(model)
    d = _sinew.static_optimization(m, _table(coordinates)._args(), _path(external_loads),
                                   [os.fspath(a) for a in actuators], auto_reserves, lowpass_hz, _range(time_range),
                                   float(exponent), deprecated_thelen, include_passive, volume_weighted,
                                   moment_matching, threads)
    return SoResult(d)
