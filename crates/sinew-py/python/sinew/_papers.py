"""The source papers' tables as DataFrames: the reports the command line
writes (Markdown from the library) read into pandas, and the studies'
table files (CSV) as they are."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Dict, List, Optional

from . import _sinew


def _cell(s: str):
    s = s.strip()
    try:
        return float(s)
    except ValueError:
        return s


def markdown_tables(text: str) -> Dict[str, "object"]:
    """Every pipe table of a Markdown text as a pandas DataFrame, keyed by the
    heading above it (``"<heading> (2)"`` for a second table under the same
    heading; ``""`` before any heading). Cells that are numbers become floats,
    the others stay text (``"2.95 (elbow_flexion)"``, ``"**DISAGREES**"``)."""
    import pandas as pd

    out: Dict[str, pd.DataFrame] = {}
    heading = ""
    lines = text.splitlines()
    k = 0
    while k < len(lines):
        line = lines[k].strip()
        if line.startswith("#"):
            heading = line.lstrip("#").strip()
        if line.startswith("|") and k + 1 < len(lines) and re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", lines[k + 1].strip()):
            header = [c.strip() for c in line.strip("|").split("|")]
            rows = []
            k += 2
            while k < len(lines) and lines[k].strip().startswith("|"):
                cells = [_cell(c) for c in lines[k].strip().strip("|").split("|")]
                rows.append(cells + [""] * (len(header) - len(cells)))
                k += 1
            key, n = heading, 2
            while key in out:
                key, n = f"{heading} ({n})", n + 1
            out[key] = pd.DataFrame(rows, columns=header)
            continue
        k += 1
    return out


def paper001_report() -> str:
    """Han, Feng & Zhu's Tables 1, 2, 4–9 recomputed from the paper's own
    numbers beside the printed values, as ``sinew metrics paper001-report``
    prints it (Markdown)."""
    return _sinew.paper001_report()


def paper001_tables() -> Dict[str, "object"]:
    """:func:`paper001_report`'s tables as DataFrames, keyed by section."""
    return markdown_tables(paper001_report())


def dh_paper_check() -> str:
    """The upper-limb DH arm paper's printed algebra (eqs. 7–21) checked against
    the products of its elementary rotations, as ``sinew dh paper-check`` prints it."""
    return _sinew.dh_paper_check()


def dh_paper_check_table():
    """:func:`dh_paper_check` as a DataFrame: one row per printed matrix
    entry that disagrees with the composed product (``check``, ``comparison``,
    ``entry``, ``printed``, ``composed``, ``max_abs_diff``), and the count of
    agreeing entries per comparison in ``.attrs["summary"]`` (a DataFrame:
    ``check``, ``comparison``, ``agree``, ``entries``)."""
    import pandas as pd

    summary: List[dict] = []
    rows: List[dict] = []
    check, title = None, ""
    for line in dh_paper_check().splitlines():
        m = re.match(r"\[(\d+)\]\s+(.*):\s+(\d+)/(\d+) entries agree", line)
        if m:
            check, title = int(m.group(1)), m.group(2).strip()
            summary.append({"check": check, "comparison": title, "agree": int(m.group(3)), "entries": int(m.group(4))})
            continue
        m = re.match(r"\s+\((\d+),(\d+)\)\s+(?:printed (.*?)\s{3}composed (.*?)\s{3})?max \|diff\| = ([0-9.eE+-]+)", line)
        if m and check is not None:
            rows.append({"check": check, "comparison": title, "entry": f"({m.group(1)},{m.group(2)})",
                         "printed": m.group(3) or "", "composed": m.group(4) or "", "max_abs_diff": float(m.group(5))})
    df = pd.DataFrame(rows, columns=["check", "comparison", "entry", "printed", "composed", "max_abs_diff"])
    df.attrs["summary"] = pd.DataFrame(summary, columns=["check", "comparison", "agree", "entries"])
    return df


class ExoStudy:
    """A finished exoskeleton study (``sinew exo study``): ``report`` (the
    Markdown text), ``tables`` (its tables as DataFrames, by section),
    ``csv`` (every CSV the study wrote, by file stem: ``load_carriage_peaks``,
    ``cosim_sweep``, ``stability``, ``segments``, ...) and the output folder."""

    def __init__(self, out: Path, report_path: Path):
        import pandas as pd

        self.output_dir = out
        self.report = report_path.read_text()
        self.tables = markdown_tables(self.report)
        self.csv = {p.stem: pd.read_csv(p) for p in sorted(out.glob("*.csv"))}

    def __repr__(self) -> str:
        return f"ExoStudy({len(self.tables)} report tables, {len(self.csv)} CSV tables -> {self.output_dir})"


def exo_study(config, out, height_cm: Optional[float] = None, mass_kg: Optional[float] = None,
              load_kg: Optional[float] = None, kp: Optional[float] = None) -> ExoStudy:
    """Run the lower-limb exoskeleton load-carriage study of ``config`` (e.g.
    ``studies/exo_load_carriage.toml``) into the folder ``out``, as
    ``sinew exo study --config CONFIG --out OUT`` (the keyword arguments
    override the file's subject stature and mass, load mass and controller
    gain, as the flags do). Runs with the GIL released."""
    r = _sinew.exo_study(os.fspath(config), os.fspath(out), height_cm, mass_kg, load_kg, kp)
    return ExoStudy(Path(out), Path(r))
