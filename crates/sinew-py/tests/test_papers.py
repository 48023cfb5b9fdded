"""The source papers' tables from Python equal the command line's: the Han,
Feng & Zhu recomputation, the DH arm paper's algebra check, and the
Brunnstrom study's tables (one movement, to stay quick) run through
`sinew.run_study` and through `sinew run`."""

import tomllib

import pandas as pd
import pytest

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


@pytest.fixture(scope="module")
def brunnstrom_one(tmp_path_factory):
    """The Brunnstrom study cut to its elbow-flexion movement, with absolute paths."""
    tmp = tmp_path_factory.mktemp("brunnstrom")
    study = tomllib.loads((ROOT / "studies" / "brunnstrom.toml").read_text())
    study["trials"] = [t for t in study["trials"] if t["name"] == "elbow_flexion"]
    for m in study["models"].values():
        for k in ("file", "actuators"):
            m[k] = str((ROOT / "studies" / m[k]).resolve())
    for t in study["trials"]:
        t["markers"] = str((ROOT / "studies" / t["markers"]).resolve())
    return study, tmp


def test_brunnstrom_tables_equal_the_cli(brunnstrom_one, sinew_cli):
    study, tmp = brunnstrom_one
    py = sinew.run_study(dict(study, output_dir=str(tmp / "py")), threads=1, base_dir=tmp)
    cli_study = dict(study, output_dir=str(tmp / "cli"))
    toml = tmp / "cli.toml"
    toml.write_text(sinew._sinew.study_toml(__import__("json").dumps(cli_study), str(tmp)))
    sinew_cli("run", toml, "--threads", "1")
    cli_dir = tmp / "cli" / study["name"]
    assert py.summary[0]["status"] == "ok"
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
    for k in ref:
        pd.testing.assert_frame_equal(md["mechanisms"][k], ref[k])
