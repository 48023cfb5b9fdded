"""The source papers' tables from Python: the Han, Feng & Zhu recomputation
and the upper-limb arm paper's algebra check equal the command line's
reports and carry the numbers the Rust tests assert (NumPy references, the
known disagreements); the exoskeleton study's tables; the Brunnstrom study's
tables (one movement, to stay quick) through `sinew.run_study` equal
`sinew run`'s."""

import re

import numpy as np
import pandas as pd
import pytest

import sinew
from conftest import ROOT


def test_han_feng_zhu_tables_equal_the_cli(sinew_cli):
    cli = sinew_cli("metrics", "han-feng-zhu-report").stdout
    assert sinew.han_feng_zhu_report() == cli
    py, ref = sinew.han_feng_zhu_tables(), sinew.markdown_tables(cli)
    assert list(py) == list(ref) and len(py) >= 5
    for k in ref:
        pd.testing.assert_frame_equal(py[k], ref[k])
    claims = next(iter(py.values()))
    # Table 8's RMS of the elbow-flexion upper-arm group: eq. 3 over the
    # paper's 21 samples rounds to its printed 12.40 N.
    row = claims[claims["Where"].eq("Table 8") & claims["Quantity"].str.contains("elbow flexion, upper arm")]
    assert row["Recomputed (Sinew)"].item() == "12.400 N" and row["Verdict"].item() == "agrees"
    assert claims["Verdict"].isin(["agrees", "**DISAGREES**"]).all()


def test_han_feng_zhu_results_match_numpy():
    """The numbers `crates/sinew-rehab/tests/it/han_feng_zhu_report.rs` checks
    against an independent NumPy computation on the same transcribed tables."""
    r = sinew.han_feng_zhu_results()
    fits = r["fits"].set_index(["table", "mechanism"])
    assert list(fits["samples"]) == [21] * 4
    # (pooled R², flattened R², R²x, R²y, Pearson r²x, Fréchet m)
    numpy = {
        ("Table 6", "exoskeleton"): (0.9977839065953304, 0.9979285901549122, 0.9981596, 0.99605802, 0.9983038677468141, 0.03420073098634005),
        ("Table 6", "end-effector"): (0.9906718467120207, 0.9912808600411452, 0.9942619, 0.97417946, 0.9950943928826851, 0.05198663289731313),
        ("Table 7", "exoskeleton"): (0.9975414590470625, 0.9987982933560537, 0.99818188, 0.99598232, 0.9984610564567382, 0.03904151636399388),
        ("Table 7", "end-effector"): (0.9888366269282376, 0.9945434711701024, 0.99570952, 0.97210416, 0.9976167766524513, 0.04973620411732284),
    }
    for key, (pooled, flat, rx, ry, px, fr) in numpy.items():
        f = fits.loc[key]
        assert f["r2_pooled"] == pytest.approx(pooled, rel=1e-12)
        assert f["r2_flattened"] == pytest.approx(flat, rel=1e-12)
        assert f["r2_x"] == pytest.approx(rx, rel=1e-7)  # NumPy printed to 8 digits
        assert f["r2_y"] == pytest.approx(ry, rel=1e-7)
        assert f["pearson_r2_x"] == pytest.approx(px, rel=1e-12)
        assert f["frechet_m"] == pytest.approx(fr, rel=1e-12)
        assert f["frechet_m"] == f["frechet_linear_memory_m"]
        # The endpoint bound alone is ≥ 17 mm, far above the 1–5 mm printed.
        assert f["endpoint_bound_m"] > 0.017
    # 2-D RMSE of Table 7's end-effector (NumPy, as `tests/it/cli_metrics.rs`).
    assert fits.loc[("Table 7", "end-effector"), "rmse_m"] == pytest.approx(0.04012811625638206, abs=1e-14)
    # Table 8: eq. 3 over the 21 samples (NumPy).
    t8 = r["table8_rms"]
    numpy_rms = [12.40005991, 19.63032336, 48.37417773, 16.35325364, 45.00844365, 0.69139955, 45.11151263, 10.00009714]
    np.testing.assert_allclose(t8["recomputed"], numpy_rms, rtol=1e-8)
    assert t8["printed"].tolist()[:2] == [12.40, 19.20]
    # Table 9: eq. 1 gives the printed F = 2 for the exoskeleton, 3 (not 2) for the end-effector.
    t9 = r["table9"].set_index("mechanism")
    assert tuple(t9.loc["exoskeleton", ["recomputed_f", "printed_f"]]) == (2, 2)
    assert tuple(t9.loc["end-effector", ["recomputed_f", "printed_f"]]) == (3, 2)
    # Table 7's human hand as a shoulder swing (NumPy atan2 of the first and last points).
    sw = r["table7_swing"].iloc[0]
    assert sw["start_deg"] == pytest.approx(-120.60287114364989, rel=1e-12)
    assert sw["end_deg"] == pytest.approx(-0.9269004763130627, rel=1e-12)
    assert sw["progress_1s"] == pytest.approx(0.1054452979652273, rel=1e-10)
    assert sw["progress_3s"] == pytest.approx(0.7009697423756334, rel=1e-10)
    assert 0.5498 < sw["radius_min_m"] and sw["radius_max_m"] < 0.5503
    # Table 6 by a two-link arm: L1 ≈ 0.302 m, progress 0.105 / 0.701 (NumPy grid search).
    tl = r["table6_two_link"].iloc[0]
    assert abs(tl["upper_arm_m"] - 0.302) < 0.005 and tl["max_residual_m"] < 0.01
    assert abs(tl["progress_1s"] - 0.105) < 0.01 and abs(tl["progress_3s"] - 0.701) < 0.01
    # The claims that disagree are the expected ones.
    c = r["comparisons"]

    def disagree(prefix):
        return (~c[c["quantity"].str.startswith(prefix)]["agrees"]).tolist()

    assert disagree("discrete Fréchet distance") == [True] * 4
    assert disagree("mobility") == [False, True]
    assert disagree("shoulder angle, vertical") == [True]
    assert disagree("shoulder angle, horizontal") == [False]
    # The same rows as the report's claims table.
    claims = next(iter(sinew.han_feng_zhu_tables().values()))
    assert len(claims) == len(c)
    assert (claims["Verdict"].eq("agrees") == c["agrees"]).all()


def test_upper_limb_arm_check_equals_the_cli(sinew_cli):
    cli = sinew_cli("dh", "paper-check").stdout
    assert sinew.upper_limb_arm_check() == cli
    t = sinew.upper_limb_arm_check_table()
    s = t.attrs["summary"]
    assert list(s["check"]) == list(range(1, len(s) + 1)) and len(s) >= 8
    # As `crates/sinew-dh/src/paper.rs` checks: the printed ⁰R is eq. (7) as
    # printed ([1], 9/9) and not with eq. (5)'s +90° ([2], 7 entries off);
    # the printed ⁵R is eq. (13) ([4]); the printed ⁷R has exactly one wrong
    # entry, (3,1) ([6]): Sθ4·Sθ5 against −Sθ4·Sθ5, off by 2|Sθ4·Sθ5| ≤ 2.
    assert tuple(s.loc[0, ["agree", "entries"]]) == (9, 9)
    assert tuple(s.loc[1, ["agree", "entries"]]) == (2, 9)
    assert tuple(s.loc[3, ["agree", "entries"]]) == (9, 9)
    wrist = t[t["check"] == 6]
    assert list(zip(wrist["row"], wrist["col"])) == [(3, 1)]
    assert wrist["printed"].item() == "Sθ4·Sθ5" and wrist["composed"].item() == "−Sθ4·Sθ5"
    assert 1.0 < wrist["max_abs_diff"].item() <= 2.0
    # Every disagreeing entry is listed (entries − agree rows per check), each
    # as the report prints it.
    per = t.groupby("check").size()
    for _, r in s.iterrows():
        assert per.get(r["check"], 0) == r["entries"] - r["agree"]
        assert f"[{r['check']}] {r['comparison']}: {r['agree']}/{r['entries']} entries agree" in cli
    for _, r in t.iterrows():
        assert f"({r['row']},{r['col']})" in cli and f"max |diff| = {r['max_abs_diff']:.4f}" in cli
    assert (t["max_abs_diff"] >= 1e-12).all()


def test_exo_study_tables(tmp_path):
    """The exoskeleton study with the reduced gain sweep of
    `crates/sinew-exo/tests/it/experiment.rs`, and what that test asserts: the load
    carried by the human raises every joint's peak torque, carried by the
    exoskeleton it brings them back within 15 % of the unloaded walk; the two
    human models agree within 25 % on the unloaded peaks; gain 4 is stable,
    14 is past the critical gain."""
    s = sinew.exo_study(ROOT / "studies" / "exo_load_carriage.toml", tmp_path, sweep_kp=[0.0, 4.0, 14.0],
                        bisection_steps=1, plot_kp=[0.0, 4.0])
    assert "## 2. Load carriage" in s.report and "| hip | de Leva |" in s.report
    assert {"load_carriage_peaks", "cosim_sweep", "stability", "segments"} <= set(s.csv)
    peaks = s.csv["load_carriage_peaks"].set_index(["model", "case", "joint"])["torque_peak_abs_nm"]
    models = peaks.index.get_level_values("model").unique().tolist()
    cases = peaks.index.get_level_values("case").unique().tolist()
    assert len(models) == 2 and len(cases) == 3, (models, cases)
    deleva = next(m for m in models if "Leva" in m or "leva" in m)
    other = next(m for m in models if m != deleva)
    unloaded, on_human, on_exo = cases
    for j in ("hip", "knee", "ankle"):
        base = peaks[(deleva, unloaded, j)]
        assert peaks[(deleva, on_human, j)] > base, j
        assert abs(peaks[(deleva, on_exo, j)] - base) / base < 0.15, j
        assert abs(base - peaks[(other, unloaded, j)]) < 0.25 * peaks[(other, unloaded, j)], j
    sweep = s.csv["cosim_sweep"].set_index("kp")
    assert bool(sweep.loc[4.0, "stable"]) and not bool(sweep.loc[14.0, "stable"])
    st = s.csv["stability"].set_index("analysis")["critical_kp"]
    a, b = float(st["cosim_walking_last_stable"]), float(st["cosim_walking_first_unstable"])
    assert 4.0 <= a < b <= 14.0
    with pytest.raises(sinew.SettingError, match="sweep_kp"):
        sinew.exo_study(ROOT / "studies" / "exo_load_carriage.toml", tmp_path / "x", sweep_kp=[])


def test_markdown_tables_reads_cells_and_headings():
    text = "# A\n\n| x | y |\n|---|---|\n| 1 | a |\n| 2.5 | b |\n\n## B\n| k |\n|:--:|\n| 3 |\n\n| k |\n|---|\n| 4 |\n"
    t = sinew.markdown_tables(text)
    assert list(t) == ["A", "B", "B (2)"]
    assert t["A"]["x"].tolist() == [1.0, 2.5] and t["A"]["y"].tolist() == ["a", "b"]
    assert t["B (2)"]["k"].tolist() == [4.0]


def one_movement_study(out, movement="elbow_flexion"):
    """The Brunnstrom study file cut to one movement (every other table kept),
    its paths absolute, writing into ``out``."""
    sections, cur = [], []
    for line in (ROOT / "studies" / "brunnstrom.toml").read_text().splitlines(keepends=True):
        if line.startswith("["):
            sections.append(cur)
            cur = []
        cur.append(line)
    sections.append(cur)
    keep = [s for s in sections if not (s and s[0].startswith("[[trials]]")) or f'name = "{movement}"\n' in s]
    assert sum(1 for s in keep if s and s[0].startswith("[[trials]]")) == 1, movement
    text = "".join("".join(s) for s in keep).replace('"../', f'"{ROOT}/')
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
