"""Sinew: musculoskeletal analysis on OpenSim models, numpy in and out.

Files (``read_trc``, ``read_storage``, ``read_c3d``; :class:`Markers`,
:class:`Table`, :class:`C3d`), models (:class:`Model`), scaling
(:func:`scale`), the stages (:func:`ik`, :func:`inverse_dynamics`,
:func:`static_optimization`), studies (:func:`run_study`) and the source
papers' tables (:func:`han_feng_zhu_results`, :func:`han_feng_zhu_tables`,
:func:`upper_limb_arm_check_table`, :func:`exo_study`). Every computation runs in Rust with the GIL released.
Errors are :class:`SinewError` subclasses carrying ``file``, ``line``,
``element`` and ``message``.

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
from ._papers import (
    ExoStudy,
    upper_limb_arm_check,
    upper_limb_arm_check_table,
    exo_study,
    markdown_tables,
    han_feng_zhu_report,
    han_feng_zhu_results,
    han_feng_zhu_tables,
)
from ._scale import ScaleResult, scale
from ._stages import IdResult, IkResult, SoResult, ik, inverse_dynamics, static_optimization
from ._study import StudyResult, check_study, run_study
from ._tables import C3d, Markers, Table, read_c3d, read_storage, read_trc, write_c3d

__version__ = _sinew.__version__

# Every SinewError has the four fields, None where an error has none (also
# for one raised from Python code).
for _attr in ("file", "line", "element"):
    setattr(SinewError, _attr, None)
SinewError.message = property(lambda self: str(self.args[0]) if self.args else "")
del _attr

__all__ = [
    "C3d",
    "ExoStudy",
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
    "ScaleResult",
    "SettingError",
    "SinewError",
    "SoError",
    "SoResult",
    "StudyError",
    "StudyResult",
    "Table",
    "UnsupportedError",
    "check_study",
    "upper_limb_arm_check",
    "upper_limb_arm_check_table",
    "exo_study",
    "ik",
    "inverse_dynamics",
    "markdown_tables",
    "han_feng_zhu_report",
    "han_feng_zhu_results",
    "han_feng_zhu_tables",
    "read_c3d",
    "read_storage",
    "read_trc",
    "run_study",
    "scale",
    "static_optimization",
    "write_c3d",
]
