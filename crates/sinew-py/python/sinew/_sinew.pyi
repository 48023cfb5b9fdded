"""Type stubs of the native module (the public API is re-exported by ``sinew``)."""

from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_F64 = npt.NDArray[np.float64]
_TableArgs = Tuple[str, _F64, list[str], _F64, Optional[bool], list[str]]

__version__: str

class SinewError(Exception):
    file: Optional[str]
    line: Optional[int]
    element: Optional[str]
    message: str

class FileError(SinewError): ...
class FormatError(FileError): ...
class UnsupportedError(SinewError): ...
class SettingError(SinewError): ...
class ModelError(SinewError): ...
class IkError(SinewError): ...
class IdError(SinewError): ...
class SoError(SinewError): ...
class ScaleError(SinewError): ...
class StudyError(SinewError): ...

class Model:
    """A musculoskeletal model (OpenSim ``.osim``), immutable once loaded.

    Poses ``q`` are ``(frames, coordinates)`` float64 arrays in rad and m,
    model coordinate order; every pose method evaluates frames in parallel
    with the GIL released.
    """

    @staticmethod
    def load(path: _Path, allow_unsupported: bool = False) -> "Model": ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> Optional[str]: ...
    @property
    def coordinate_names(self) -> list[str]: ...
    @property
    def coordinate_ranges(self) -> _F64:
        """``(coordinates, 2)``, rad or m."""
    @property
    def motion_types(self) -> list[str]:
        """``rotational``, ``translational`` or ``coupled`` per coordinate."""
    @property
    def default_pose(self) -> _F64: ...
    @property
    def body_names(self) -> list[str]: ...
    @property
    def marker_names(self) -> list[str]: ...
    @property
    def path_names(self) -> list[str]:
        """Force elements with a path (muscles, path actuators, ligaments), force-set order."""
    @property
    def total_mass_kg(self) -> float: ...
    @property
    def dropped(self) -> list[str]: ...
    def info(self) -> dict[str, Any]: ...
    def coordinate_index(self, name: str) -> Optional[int]: ...
    def body_index(self, name: str) -> Optional[int]: ...
    def marker_index(self, name: str) -> Optional[int]: ...
    # Poses ``q``: any array-like of real numbers ``(frames, coordinates)``; other dtypes and shapes
    # raise ValueError.
    def marker_positions(self, q: _F64) -> _F64:
        """``(frames, markers, 3)`` m in ground."""
    def body_transforms(self, q: _F64) -> _F64:
        """``(frames, bodies, 4, 4)`` homogeneous transforms body → ground."""
    def path_lengths(self, q: _F64) -> _F64:
        """``(frames, paths)`` m."""
    def moment_arms(self, q: _F64, coordinate: Optional[str] = None) -> _F64:
        """``(frames, paths, coordinates)``, or ``(frames, paths)`` about one coordinate."""
    def scaled(self, factors: Union[Mapping[str, Sequence[float]], Sequence[Tuple[str, Sequence[float]]]],
               mass_kg: Optional[float] = None,
               preserve_mass_distribution: bool = False, name: Optional[str] = None) -> "Model": ...

def read_trc(path: _Path, allow_ragged: bool = False) -> dict[str, Any]: ...
def write_trc(path: _Path, times: _F64, labels: list[str], values: _F64, rate_hz: float, units: str = "mm") -> None: ...
def read_storage(path: _Path) -> dict[str, Any]: ...
def write_storage(path: _Path, times: _F64, labels: list[str], values: _F64, name: str = "",
                  in_degrees: Optional[bool] = None, header: list[str] = ...) -> None: ...
def read_c3d(path: _Path, min_vertical_force_n: float = 10.0) -> dict[str, Any]:
    """``markers``, ``forces`` (GRF layout), ``rate_hz``, ``n_plates``, ``plate_corners (plates, 4, 3)`` m."""
def write_c3d(path: _Path, labels: list[str], values: _F64, rate_hz: float, first_frame: int = 1, units: str = "mm",
              corners: Optional[_F64] = None, forces: Optional[_F64] = None, analog_per_frame: int = 1) -> None:
    """Markers ``(n, m, 3)`` m and type 1 force plates (``corners (p, 4, 3)`` m, ``forces (n * k, 9 p)``)."""
def ik(model: Model, times: _F64, labels: list[str], values: _F64, tasks: Optional[str] = None,
       marker_weights: Optional[list[Tuple[str, float]]] = None, coordinates: Optional[_TableArgs] = None,
       time_range: Optional[Tuple[float, float]] = None, accuracy: Optional[float] = None,
       constraint_weight: Optional[float] = None, marker_locations: bool = False,
       threads: Optional[int] = None) -> dict[str, Any]: ...
def inverse_dynamics(model: Model, coordinates: _TableArgs, external_loads: Optional[str] = None,
                     lowpass_hz: Optional[float] = None, time_range: Optional[Tuple[float, float]] = None,
                     exclude: Optional[list[str]] = None, payloads: list[str] = ..., estimate_loaded_grf: bool = False,
                     body_forces: list[Tuple[str, Sequence[float], Sequence[float]]] = ...,
                     joints_to_report_body_forces: list[str] = ..., opensim_ball_joint_rates: bool = False) -> dict[str, Any]: ...
def static_optimization(model: Model, coordinates: _TableArgs, external_loads: Optional[str] = None,
                        actuators: list[str] = ..., auto_reserves: Optional[float] = None,
                        lowpass_hz: Optional[float] = None, time_range: Optional[Tuple[float, float]] = None,
                        exponent: float = 2.0, deprecated_thelen: bool = False, include_passive: bool = False,
                        volume_weighted: bool = False, moment_matching: Optional[float] = None,
                        threads: Optional[int] = None) -> dict[str, Any]: ...
def check_study(path: Optional[str] = None, json: Optional[str] = None, base_dir: Optional[str] = None) -> dict[str, Any]: ...
def run_study_in_process(path: Optional[str] = None, json: Optional[str] = None, base_dir: Optional[str] = None,
                         threads: Optional[int] = None, resume: bool = False,
                         progress: Optional[Callable[[int, int, str, str], Any]] = None,
                         shard: Optional[Tuple[int, int]] = None) -> dict[str, Any]: ...
def scale(setup: Optional[str] = None, model: Optional[str] = None, static_trial: Optional[str] = None,
          mass_kg: Optional[float] = None, measurements: Optional[str] = None, marker_set: Optional[str] = None,
          time_range: Optional[Tuple[float, float]] = None, preserve_mass_distribution: bool = True,
          place_markers: bool = True, lenient: bool = False, write: bool = False,
          out: Optional[str] = None) -> dict[str, Any]:
    """OpenSim's ScaleTool (``sinew.scale`` documents it): ``model``, ``scaled``, ``factors``,
    ``measurements``, ``static_pose``, ``static_time_s``, ``marker_errors_m``, ``warnings``, ``notes``, ``written``."""
def han_feng_zhu_report() -> str:
    """Han, Feng & Zhu's tables recomputed (``sinew metrics han-feng-zhu-report``), Markdown."""
def han_feng_zhu_data() -> dict[str, Any]:
    """Han, Feng & Zhu's recomputed numbers at full precision (``sinew.han_feng_zhu_results`` documents them)."""
def upper_limb_arm_check() -> str:
    """The upper-limb arm paper's algebra check (``sinew dh paper-check``)."""
def upper_limb_arm_algebra() -> list[Tuple[str, int, list[Tuple[int, int, str, str, float]]]]:
    """The algebra check per printed matrix: (title, entries, disagreeing (row, col, printed, composed, max |diff|))."""
def exo_study(config: str, out: str, height_cm: Optional[float] = None, mass_kg: Optional[float] = None,
              load_kg: Optional[float] = None, kp: Optional[float] = None, sweep_kp: Optional[list[float]] = None,
              bisection_steps: Optional[int] = None, plot_kp: Optional[list[float]] = None) -> str:
    """Run the exoskeleton study (``sinew exo study``) into ``out``; the report's path."""
