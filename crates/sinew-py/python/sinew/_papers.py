"""The source papers' tables as DataFrames: the reports the command line
writes (Markdown from the library) read into pandas, and the studies'
table files (CSV) as they are."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Dict, List, Optional, Sequence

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


def han_feng_zhu_report() -> str:
    """Han, Feng & Zhu's Tables 1, 2, 4–9 recomputed from the paper's own
    numbers beside the printed values, as ``sinew metrics han-feng-zhu-report``
    prints it (Markdown)."""
    return _sinew.han_feng_zhu_report()


def han_feng_zhu_tables() -> Dict[str, "object"]:
    """:func:`han_feng_zhu_report`'s tables as DataFrames, keyed by section."""
    return markdown_tables(han_feng_zhu_report())


def upper_limb_arm_check() -> str:
    """The upper-limb DH arm paper's printed algebra (eqs. 7–21) checked against
    the products of its elementary rotations, as ``sinew dh paper-check`` prints it."""
    return _sinew.upper_limb_arm_check()


def han_feng_zhu_results() -> Dict[str, "object"]:
    """Han, Feng & Zhu's numbers recomputed from the paper's own tables, at
    full precision, as DataFrames:

    * ``fits``: per trajectory table (6, 7) and mechanism (exoskeleton,
      end-effector) against the human hand: ``r2_pooled`` (eq. 2 pooled over
      x, y), ``r2_flattened``, ``r2_x``, ``r2_y``, ``pearson_r2_x/_y``,
      ``rmse_m``, ``frechet_m`` (discrete Fréchet distance), its linear-memory
      value, ``endpoint_bound_m``, ``max_distance_m``, ``mean_distance_m``.
    * ``table8_rms``: per Table 8 column the printed RMS and eq. 3 over its
      21 samples (``recomputed``).
    * ``table9``: the mobility ``F = 3n − 2P_L − P_H`` beside the printed F.
    * ``table7_swing``, ``table6_two_link``: one-row frames (the human hand
      as a shoulder swing; Table 6 fitted by a planar two-link arm).
    * ``profiles``: Tables 4/5 against a uniform ramp through the Table 2
      range (``max_deviation_deg``).
    * ``comparisons``: every claim beside the recomputed value (the report's
      first table), ``agrees`` a bool.
    """
    import pandas as pd

    d = _sinew.han_feng_zhu_data()
    return {
        "fits": pd.DataFrame(d["fits"]),
        "table8_rms": pd.DataFrame(d["table8_rms"], columns=["column", "printed_text", "printed", "recomputed"]),
        "table9": pd.DataFrame(d["table9"], columns=["mechanism", "moving_links", "lower_pairs", "higher_pairs",
                                                      "printed_f", "recomputed_f"]),
        "table7_swing": pd.DataFrame([d["table7_swing"]]),
        "table6_two_link": pd.DataFrame([d["table6_two_link"]]),
        "profiles": pd.DataFrame(d["profiles"], columns=["table", "joint", "movement", "rom_start_deg", "rom_end_deg",
                                                          "max_deviation_deg"]),
        "comparisons": pd.DataFrame(d["comparisons"], columns=["source", "quantity", "paper", "sinew", "difference",
                                                                "agrees"]),
    }


def upper_limb_arm_check_table():
    """The upper-limb arm paper's algebra check (:func:`upper_limb_arm_check`)
    as a DataFrame at full precision: one row per printed matrix entry that
    disagrees with the composed product (``check`` (1-based, as the report
    numbers them), ``comparison``, ``row``, ``col``, ``printed``,
    ``composed``, ``max_abs_diff`` over the report's angle sets), and the
    count of agreeing entries per comparison in ``.attrs["summary"]`` (a
    DataFrame: ``check``, ``comparison``, ``agree``, ``entries``)."""
    import pandas as pd

    summary: List[dict] = []
    rows: List[dict] = []
    for k, (title, n, diffs) in enumerate(_sinew.upper_limb_arm_algebra(), start=1):
        summary.append({"check": k, "comparison": title, "agree": n - len(diffs), "entries": n})
        for r, c, printed, composed, diff in diffs:
            rows.append({"check": k, "comparison": title, "row": r, "col": c, "printed": printed,
                         "composed": composed, "max_abs_diff": diff})
    df = pd.DataFrame(rows, columns=["check", "comparison", "row", "col", "printed", "composed", "max_abs_diff"])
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
              load_kg: Optional[float] = None, kp: Optional[float] = None,
              sweep_kp: Optional[Sequence[float]] = None, bisection_steps: Optional[int] = None,
              plot_kp: Optional[Sequence[float]] = None) -> ExoStudy:
    """Run the lower-limb exoskeleton load-carriage study of ``config`` (e.g.
    ``studies/exo_load_carriage.toml``) into the folder ``out``, as
    ``sinew exo study --config CONFIG --out OUT``. The keyword arguments
    override the file's subject stature and mass, load mass and controller
    gain (as the flags do), and its ``[controller]`` gain sweep
    (``sweep_kp``, ``bisection_steps``, ``plot_kp``). Runs with the GIL
    released."""
    r = _sinew.exo_study(os.fspath(config), os.fspath(out), height_cm, mass_kg, load_kg, kp,
                         None if sweep_kp is None else [float(k) for k in sweep_kp], bisection_steps,
                         None if plot_kp is None else [float(k) for k in plot_kp])
    return ExoStudy(Path(out), Path(r))
