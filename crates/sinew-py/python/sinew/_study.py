"""Studies: a TOML file or the same tables as a dict."""

from __future__ import annotations

import csv
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Tuple, Union

from . import _sinew


class StudyResult:
    """A finished study run: ``summary`` (one row per job: status, errors,
    peak moments, RMS muscle forces, ... as ``sinew run`` writes
    ``summary.csv``) as a list of dicts, ``to_pandas()`` / ``to_polars()``,
    the reports' tables (``tables()``, ``markdown()``), the study's output
    folder (``folder``: where ``summary.csv`` is) and ``run_s``, the time of
    the run in the library (the GIL released; reading the study and the
    summary excluded)."""

    def __init__(self, name: str, output_root: str, summary: list, columns: list, folder: Optional[str] = None,
                 run_s: Optional[float] = None):
        self.name = name
        self.run_s = run_s
        self.output_root = output_root
        self.summary = summary
        self.columns = columns
        self.folder = folder if folder is not None else output_root

    def tables(self) -> dict:
        """The study-level tables its reports wrote beside the summary
        (``group_rms``, ``mechanisms``, ... from their ``.csv`` files), as
        pandas DataFrames keyed by file stem."""
        import pandas as pd

        return {p.stem: pd.read_csv(p) for p in sorted(Path(self.folder).glob("*.csv")) if p.stem != "summary"}

    def markdown(self) -> dict:
        """The study's Markdown reports (``mechanisms.md``, ``han_feng_zhu_vs_study.md``, ...):
        ``{stem: {heading: DataFrame}}``, every pipe table read by :func:`markdown_tables`."""
        from ._papers import markdown_tables

        return {p.stem: markdown_tables(p.read_text()) for p in sorted(Path(self.folder).glob("*.md"))}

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
              base_dir=None, shard: Optional[Tuple[int, int]] = None) -> StudyResult:
    """Run every job of a study (IK → ID → SO and the other stages it names)
    and write its outputs, summary and report, as ``sinew run`` does.

    The study runs in this process through the library (the jobs on a pool
    of threads, the GIL released); a job that fails, or panics, is a failed
    row of the summary and never ends the caller's process.

    Parameters
    ----------
    study : path or dict
        A study file, or its tables as a dict (relative paths resolve against
        ``base_dir``, default the current folder).
    threads : int, optional
        Jobs run at once (default: one per core).
    resume : bool
        Skip jobs whose outputs are up to date.
    progress : callable, optional
        Called after each job as ``progress(done, total, job_name, status)``
        (``status`` as the command line prints it: ``ok in 1.23 s``,
        ``up to date (resumed)`` or ``FAILED: <reason>``). A ``tqdm`` bar fits:
        ``progress=lambda done, total, job, status: bar.update(1)``.
    shard : (K, N), optional
        Run only shard K of N (1 ≤ K ≤ N: the jobs ``K-1, K-1+N, ...`` of the study's job order), as
        ``sinew run --shard K/N``: the summary is ``summary_shard_K_of_N.csv``. The shards of a study
        run at once in separate processes or machines (Slurm array tasks, Dask workers); their rows
        together are the whole run's (``sinew merge`` joins the files and rebuilds the report).

    Returns
    -------
    StudyResult
        The summary table (``summary.csv``) as rows, with ``to_pandas()``.
        Jobs that failed are rows with their reason, not an exception; a study
        that cannot run at all raises :class:`StudyError`.
    """
    if isinstance(study, Mapping):
        base = os.fspath(base_dir) if base_dir is not None else os.getcwd()
        text = _sinew.study_toml(json.dumps(study), base)
        fd, path = tempfile.mkstemp(prefix=f".{study.get('name', 'study')}-", suffix=".toml", dir=base)
        with os.fdopen(fd, "w") as f:
            f.write(text)
        try:
            return run_study(path, threads=threads, resume=resume, progress=progress, shard=shard)
        finally:
            os.unlink(path)
    info = check_study(study)
    if shard is not None:
        k, n = shard
        shard = (int(k), int(n))
    r = _sinew.run_study_in_process(path=os.fspath(study), threads=threads, resume=resume, progress=progress,
                                    shard=shard)
    summary, run_s = Path(r["summary_csv"]), r["run_s"]
    if not summary.is_file():
        err = _sinew.StudyError(f"{info['file']}: the study wrote no summary")
        err.file = info["file"]
        raise err
    with open(summary, newline="") as f:
        rows = list(csv.DictReader(f))
        columns = list(rows[0].keys()) if rows else []
    for r in rows:
        for k, v in r.items():
            try:
                r[k] = float(v) if v not in ("", None) else None
            except ValueError:
                pass
    return StudyResult(info["name"], info["output_root"], rows, columns, str(summary.parent), run_s)


