"""The source papers' tables from Python, as DataFrames: what the command
line reproduces, through the same library calls.

    python examples/python/papers.py [--out outputs/papers] [--skip-exo]

* Han, Feng & Zhu (rehabilitation mechanisms): the Brunnstrom study
  (studies/brunnstrom.toml: IK -> ID -> SO -> mechanism of the six passive
  movements on das3_simplified), its Table 8 (muscle-group RMS force per
  movement, ranked by upper-arm engagement, beside the paper's row), the
  exoskeleton vs end-effector table, the paper's claims beside the study,
  and the paper's own tables recomputed (`sinew metrics han-feng-zhu-report`).
* The upper-limb DH arm paper: its printed algebra checked against the
  products of its rotations (`sinew dh paper-check`).
* Zhu et al. (lower-limb exoskeleton, load carriage): the study of
  studies/exo_load_carriage.toml (`sinew exo study`); about a minute.
"""

import argparse
import sys
import tomllib
from pathlib import Path

import pandas as pd

import sinew

ROOT = Path(__file__).resolve().parents[2]
STUDIES = ROOT / "studies"
# The paper's Table 8 RMS row (N): upper arm, forearm.
PAPER_TABLE8 = {
    "elbow_flexion": (12.40, 19.20),
    "horizontal_abduction_adduction": (45.997, 15.848),
    "vertical_abduction_adduction": (42.840, 0.691),
    "flexion_extension": (42.727, 10.010),
}


def brunnstrom(out: Path, trials=None) -> dict:
    """Run the Brunnstrom study into ``out`` (only the named ``trials`` if given); its tables."""
    study = tomllib.loads((STUDIES / "brunnstrom.toml").read_text())
    study["output_dir"] = str(out)
    if trials is not None:
        study["trials"] = [t for t in study["trials"] if t["name"] in trials]
    r = sinew.run_study(study, base_dir=STUDIES)
    summary = r.to_pandas().set_index("job")
    groups = {c[len("so_group_rms_force_n_"):]: c for c in summary.columns if c.startswith("so_group_rms_force_n_")}
    table8 = pd.DataFrame({f"{g} RMS (N)": summary[c] for g, c in sorted(groups.items())})
    table8["paper upper arm (N)"] = [PAPER_TABLE8.get(j, (None, None))[0] for j in table8.index]
    table8["paper forearm (N)"] = [PAPER_TABLE8.get(j, (None, None))[1] for j in table8.index]
    table8 = table8.sort_values("upper arm RMS (N)", ascending=False)
    tables = r.tables()
    md = r.markdown()
    return {
        "summary": summary,
        "table8": table8,
        "group_rms": tables.get("group_rms"),
        "mechanisms": tables.get("mechanisms"),
        "claims": md.get("han_feng_zhu_vs_study", {}),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "outputs" / "papers"))
    ap.add_argument("--skip-exo", action="store_true")
    a = ap.parse_args()
    out = Path(a.out)
    pd.set_option("display.width", 200)
    pd.set_option("display.max_columns", 12)

    b = brunnstrom(out)
    print("== Han, Feng & Zhu, Table 8 (Sinew, das3_simplified) ==")
    print(b["table8"].round(3).to_string())
    print("\n== Exoskeleton vs end-effector ==")
    print(b["mechanisms"].round(3).to_string())
    paper = sinew.han_feng_zhu_tables()
    claims = next(iter(paper.values()))
    verdicts = claims["Verdict"].str.contains("agrees").sum()
    print(f"\n== The paper's own tables recomputed: {len(claims)} comparisons, {verdicts} agree ==")
    print(claims[["#", "Where", "Paper", "Recomputed (Sinew)", "Verdict"]].head(12).to_string(index=False))
    fits = sinew.han_feng_zhu_results()["fits"]
    print("\n== Trajectory fits at full precision (Tables 6, 7) ==")
    print(fits[["table", "mechanism", "r2_pooled", "r2_x", "r2_y", "frechet_m", "rmse_m"]].to_string(index=False))

    dh = sinew.upper_limb_arm_check_table()
    print("\n== Upper-limb arm paper: printed algebra vs composed rotations ==")
    print(dh.attrs["summary"].to_string(index=False))

    if not a.skip_exo:
        exo = sinew.exo_study(STUDIES / "exo_load_carriage.toml", out / "exo")
        print("\n== Zhu et al., load carriage: peak joint torques ==")
        print(exo.csv["load_carriage_peaks"].round(2).to_string(index=False))
        print(exo)
    return 0


if __name__ == "__main__":
    sys.exit(main())
