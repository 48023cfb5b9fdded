"""Sinew: musculoskeletal analysis on OpenSim models, numpy in and out.

Files (``read_trc``, ``read_storage``, ``read_c3d``; :class:`Markers`,
:class:`Table`, :class:`C3d`), models (:class:`Model`), the stages
(:func:`ik`, :func:`inverse_dynamics`, :func:`static_optimization`) and
studies (:func:`run_study`). Every computation runs in Rust with the GIL
released. Errors are :class:`SinewError` subclasses carrying ``file``,
``line``, ``element`` and ``message``.

Units are SI (m, kg, s, rad, N, N·m) everywhere except in coordinate tables
that declare ``in_degrees`` (as OpenSim's ``.mot`` files do).
"""

from . import _sinew
from ._sinew import (
    FileError,
    FormatError,
    IdError,
    IkError,
    Model,
    ModelError,
    ScaleError,
    SettingError,
    SinewError,
    SoError,
    StudyError,
    UnsupportedError,
)
from ._stages import IdResult, IkResult, SoResult, ik, inverse_dynamics, static_optimization
from ._study import StudyResult, check_study, run_study
from ._tables import C3d, Markers, Table, read_c3d, read_storage, read_trc

__version__ = _sinew.__version__

__all__ = [
    "C3d",
    "FileError",
    "FormatError",
    "IdError",
    "IdResult",
    "IkError",
    "IkResult",
    "Markers",
    "Model",
    "ModelError",
    "ScaleError",
    "SettingError",
    "SinewError",
    "SoError",
    "SoResult",
    "StudyError",
    "StudyResult",
    "Table",
    "UnsupportedError",
    "check_study",
    "ik",
    "inverse_dynamics",
    "read_c3d",
    "read_storage",
    "read_trc",
    "run_study",
    "static_optimization",
]
