"""Studies: a TOML file or the same tables as a dict."""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Mapping, Optional, Union

from . import _sinew


class StudyResult:
    """A finished study run: ``summary`` (one row per job: status, errors,
    peak moments, RMS muscle forces, ... as ``sinew run`` writes
    ``summary.csv``) as a list of dicts, ``to_pandas()`` / ``to_polars()``,
    and the output folder."""

    def __init__(self, name: str, output_root: str, summary: list, columns: list):
        self.name = name
        self.output_root = output_root
        self.summary = summary
        self.columns = columns

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.summary, columns=self.columns)

    def to_polars(self):
        import polars as pl

        return pl.DataFrame(self.summary)

    def __repr__(self) -> str:
        return f"StudyResult('{self.name}', {len(self.summary)} jobs -> {self.output_root})"


def _load_args(study: Union[str, os.PathLike, Mapping[str, Any]], base_dir=None) -> tuple:
    if isinstance(study, Mapping):
        return (None, json.dumps(study), os.fspath(base_dir) if base_dir is not None else os.getcwd())
    return (os.fspath(study), None, None)


def check_study(study: Union[str, os.PathLike, Mapping[str, Any]], base_dir=None) -> dict:
    """Read and check a study (a ``.toml`` file, or its tables as a dict whose
    relative paths resolve against ``base_dir``, default the current folder).

    Returns ``{"name", "file", "output_root", "jobs"}``, each job a dict with
    every input path resolved. Raises :class:`StudyError` naming the file.
    """
    d = _sinew.check_study(*_load_args(study, base_dir))
    d["jobs"] = json.loads(d.pop("jobs_json"))
    return d


def run_study(study: Union[str, os.PathLike, Mapping[str, Any]], threads: Optional[int] = None,
              resume: bool = False, progress: Optional[Callable[[int, int, str, str], Any]] = None,
              base_dir=None) -> StudyResult:
    """Run every job of a study (IK → ID → SO and the other stages it names)
    and write its outputs, as ``sinew run`` does.

    Parameters
    ----------
    study : path or dict
    threads : int, optional
        Jobs run at once (default: one per core).
    resume : bool
        Skip jobs whose outputs are up to date.
    progress : callable, optional
        Called after each job as ``progress(done, total, job_name, status)``
        (``status`` is ``"ok"``, ``"skipped"`` or ``"failed: <reason>"``); a
        ``tqdm`` bar's update fits: ``progress=lambda d, n, j, s: bar.update(1)``.
    base_dir : path, optional
        For a dict study: the folder its relative paths resolve against.
    """
    path, text, base = _load_args(study, base_dir)
    d = _sinew.run_study(path, text, base, threads, resume, progress)
    return StudyResult(d["name"], d["output_root"], d["summary"], d["columns"])
