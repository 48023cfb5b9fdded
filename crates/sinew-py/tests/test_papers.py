"""The source papers' tables from Python equal the command line's: the Han,
Feng & Zhu recomputation, the DH arm paper's algebra check, and the
Brunnstrom study's tables (one movement, to stay quick) run through
`sinew.run_study` and through `sinew run`."""

import re

import pandas as pd

import sinew
from conftest import ROOT


def test_paper001_tables_equal_the_cli(sinew_cli):
    cli = sinew_cli("metrics", "paper001-report").stdout
    assert sinew.paper001_report() == cli
    py, ref = sinew.paper001_tables(), sinew.markdown_tables(cli)
    assert list(py) == list(ref) and len(py) >= 5
    for k in ref:
        pd.testing.assert_frame_equal(py[k], ref[k])
    claims = next(iter(py.values()))
    # Table 8's RMS of the elbow-flexion upper-arm group: eq. 3 over the
    # paper's 21 samples rounds to its printed 12.40 N.
    row = claims[claims["Where"].eq("Table 8") & claims["Quantity"].str.contains("elbow flexion, upper arm")]
    assert row["Recomputed (Sinew)"].item() == "12.400 N" and row["Verdict"].item() == "agrees"
    assert claims["Verdict"].isin(["agrees", "**DISAGREES**"]).all()


def test_dh_paper_check_equals_the_cli(sinew_cli):
    cli = sinew_cli("dh", "paper-check").stdout
    assert sinew.dh_paper_check() == cli
    t = sinew.dh_paper_check_table()
    s = t.attrs["summary"]
    assert list(s["check"]) == list(range(1, len(s) + 1)) and len(s) >= 8
    # [1] the closed form of eq. 7 agrees with eq. 7 as printed; [2] not with eq. 5's rotation.
    assert tuple(s.loc[0, ["agree", "entries"]]) == (9, 9)
    assert tuple(s.loc[1, ["agree", "entries"]]) == (2, 9)
    # Every disagreeing entry is listed: entries − agree rows per check.
    per = t.groupby("check").size()
    for _, r in s.iterrows():
        assert per.get(r["check"], 0) == r["entries"] - r["agree"]
    assert (t["max_abs_diff"] > 1e-12).all()


def test_markdown_tables_reads_cells_and_headings():
    text = "# A\n\n| x | y |\n|---|---|\n| 1 | a |\n| 2.5 | b |\n\n## B\n| k |\n|:--:|\n| 3 |\n\n| k |\n|---|\n| 4 |\n"
    t = sinew.markdown_tables(text)
    assert list(t) == ["A", "B", "B (2)"]
    assert t["A"]["x"].tolist() == [1.0, 2.5] and t["A"]["y"].tolist() == ["a", "b"]
    assert t["B (2)"]["k"].tolist() == [4.0]


def one_movement_study(out, movement="elbow_flexion"):
    """The Brunnstrom study file cut to one movement, its paths absolute, writing into ``out``."""
    head, *trials = (ROOT / "studies" / "brunnstrom.toml").read_text().split("[[trials]]")
    keep = [t for t in trials if f'name = "{movement}"' in t]
    assert len(keep) == 1, movement
    text = (head + "[[trials]]" + keep[0]).replace('"../', f'"{ROOT}/')
    text = re.sub(r'(?m)^output_dir = .*$', f'output_dir = "{out}"', text)
    path = out.parent / f"{out.name}.toml"
    path.write_text(text)
    return path


def test_brunnstrom_tables_equal_the_cli(tmp_path, sinew_cli):
    py = sinew.run_study(one_movement_study(tmp_path / "py"), threads=1)
    sinew_cli("run", one_movement_study(tmp_path / "cli"), "--threads", "1")
    cli_dir = tmp_path / "cli" / py.name
    assert py.summary[0]["status"] == "ok" and py.summary[0]["job"] == "elbow_flexion"
    tables = py.tables()
    assert {"group_rms", "mechanisms"} <= set(tables)
    for name in ("group_rms", "mechanisms"):
        pd.testing.assert_frame_equal(tables[name], pd.read_csv(cli_dir / f"{name}.csv"))
    summary = pd.read_csv(cli_dir / "summary.csv")
    groups = [c for c in summary.columns if c.startswith("so_group_rms_force_n_")]
    assert groups, "the study reports muscle-group RMS forces (the paper's Table 8)"
    for c in groups:
        assert py.summary[0][c] == summary[c].item()
    md = py.markdown()
    ref = sinew.markdown_tables((cli_dir / "mechanisms.md").read_text())
    assert ref
    for k in ref:
        pd.testing.assert_frame_equal(md["mechanisms"][k], ref[k])
