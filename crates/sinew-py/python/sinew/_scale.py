"""Scaling (OpenSim's ScaleTool) and its result."""

from __future__ import annotations

import os
from typing import Any, Optional, Sequence

import numpy as np

from . import _sinew


def _path(p: Any) -> Optional[str]:
    return None if p is None else os.fspath(p)


class ScaleResult:
    """A scaling run: ``model`` (the final model: markers placed, else
    scaled), ``scaled`` (the model before marker placement), ``factors``
    ``{body: (sx, sy, sz)}``, ``measurements`` ``[(name, factor or None,
    bodies)]``, ``static_pose`` (q of the static trial, rad/m, model
    coordinate order; ``None`` without marker placement) at
    ``static_time_s``, ``marker_errors_m`` ``{marker: error}`` at the static
    pose before the markers moved, ``warnings``, ``notes`` and ``written``
    (the files written)."""

    def __init__(self, d: dict):
        self.model = d["model"]
        self.scaled = d["scaled"]
        self.factors = {b: tuple(f) for b, f in d["factors"]}
        self.measurements = d["measurements"]
        self.static_pose = d["static_pose"]
        self.static_time_s = d["static_time_s"]
        self.marker_errors_m = dict(d["marker_errors_m"])
        self.warnings = d["warnings"]
        self.notes = d["notes"]
        self.written = d["written"]

    def factor_table(self):
        """The scale factors as a pandas DataFrame indexed by body (``x``, ``y``, ``z``)."""
        import pandas as pd

        return pd.DataFrame.from_dict(self.factors, orient="index", columns=["x", "y", "z"])

    def __repr__(self) -> str:
        worst = max(self.marker_errors_m.values()) if self.marker_errors_m else float("nan")
        return (f"ScaleResult('{self.model.name}', {self.model.total_mass_kg:.3f} kg, {len(self.factors)} bodies, "
                f"static-pose marker error max {1e3 * worst:.1f} mm, {len(self.written)} files written)")


def scale(model=None, static=None, mass_kg: Optional[float] = None, setup=None, measurements=None, marker_set=None,
          time_range: Optional[Sequence[float]] = None, preserve_mass_distribution: bool = True,
          place_markers: bool = True, lenient: bool = False, write: bool = False, out=None) -> ScaleResult:
    """A subject-specific model: OpenSim 4.6's ScaleTool (measurements, manual
    scales, marker placer), as ``sinew scale``.

    Either ``setup`` (a ScaleTool setup file; the paths inside resolve
    against its folder, ``mass_kg`` and ``time_range`` override its own), or
    ``model`` (a generic ``.osim``), ``static`` (the static trial, ``.trc`` or
    ``.c3d``) and ``mass_kg``.

    Parameters
    ----------
    model : path, optional
        Generic model, without ``setup``.
    static : path, optional
        Static trial (``.trc`` or ``.c3d``); with ``setup`` it replaces the
        ``marker_file`` of both steps.
    mass_kg : float, optional
        Subject mass (required without ``setup``).
    setup : path, optional
        ScaleTool setup (``SETUP_Scale.xml``).
    measurements : path, optional
        A MeasurementSet file (or a setup holding one), without ``setup``;
        default one automatic measurement per body from the markers on it.
    marker_set : path, optional
        Markers replacing or adding to the model's, without ``setup``.
    time_range : (t0, t1), optional
        Seconds of the static trial averaged (default the setup's, or the
        whole trial).
    preserve_mass_distribution : bool
        Keep the mass distribution, scaling the masses to ``mass_kg``
        (without ``setup``; a setup says it itself).
    place_markers : bool
        Run the marker placer (without ``setup``).
    lenient : bool
        Do as OpenSim when a measurement's marker is missing or has gaps, or a
        body scale names a body the model lacks: skip it with a warning
        (``warnings``) instead of raising.
    write : bool
        Write the files the setup names (scaled model, scale set, placed
        model, static pose, marker set; relative to its folder), as
        ``sinew scale --setup`` does.
    out : path, optional
        Also write the final model (``.osim``) here. Files are written whole or
        not at all, never over an input.

    Raises :class:`SettingError` for a wrong combination of arguments,
    :class:`ScaleError` (its ``file`` set where one is at fault) naming the
    setup element, measurement or marker, or the :class:`FileError` /
    :class:`FormatError` of an unreadable file.
    """
    if time_range is not None:
        a, b = time_range
        time_range = (float(a), float(b))
    d = _sinew.scale(_path(setup), _path(model), _path(static), None if mass_kg is None else float(mass_kg),
                     _path(measurements), _path(marker_set), time_range, preserve_mass_distribution, place_markers,
                     lenient, write, _path(out))
    return ScaleResult(d)
