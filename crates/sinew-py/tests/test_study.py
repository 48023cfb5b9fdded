"""Studies from Python: the summary table equals what the stage calls give
for the same job (the study's IK, ID and SO of arm26's elbow flexion)."""

import math
import os

import numpy as np
import pytest

import sinew
from conftest import ROOT, _cli


@pytest.fixture()
def arm_study(tmp_path):
    return {
        "name": "arm_py",
        "output_dir": str(tmp_path / "out"),
        "defaults": {"stages": ["ik", "id", "so"], "lowpass_hz": 6.0},
        "models": {"arm": {"file": str(ROOT / "models" / "arm26.osim")}},
        "trials": [{"name": "elbow", "model": "arm", "markers": str(ROOT / "motions" / "arm26_elbow_flex.trc")}],
    }


def test_run_study_summary_equals_the_stage_calls(arm_study, tmp_path, monkeypatch):
    seen = []
    r = sinew.run_study(arm_study, threads=1, progress=lambda *a: seen.append(a), base_dir=tmp_path)
    assert len(seen) == 1 and seen[0][:3] == (1, 1, "elbow") and seen[0][3].startswith("ok")
    df = r.to_pandas() if _has_pandas() else None
    row = r.summary[0]
    assert row["status"] == "ok"
    # The library's run covers the job (its seconds, printed to 1 ms).
    assert r.run_s >= row["seconds"] - 5e-4 and row["seconds"] > 0
    model = sinew.Model.load(ROOT / "models" / "arm26.osim")
    ik = sinew.ik(model, ROOT / "motions" / "arm26_elbow_flex.trc")
    assert row["ik_mean_marker_rms_mm"] == 1e3 * (seq_sum(ik.marker_error_rms) / len(ik.times))
    assert row["ik_max_marker_error_mm"] == 1e3 * float(np.max(ik.marker_error_max))
    tau = sinew.inverse_dynamics(model, ik, lowpass_hz=6.0)
    for k, label in enumerate(tau.labels):
        assert row[f"id_peak_abs_{label}"] == float(np.max(np.abs(tau.values[:, k])))
    so = sinew.static_optimization(model, ik, lowpass_hz=6.0)
    for k, label in enumerate(so.labels):
        assert row[f"so_rms_force_n_{label}"] == math.sqrt(seq_sum(so.forces[:, k] ** 2) / len(so.times))
    if df is not None:
        assert list(df["job"]) == ["elbow"]
    try:
        import polars  # noqa: F401
    except ImportError:
        pass
    else:
        pf = r.to_polars()
        assert pf.columns == r.columns and pf.height == 1 and pf["job"].to_list() == ["elbow"]
    # Resumed: nothing to do, the same summary.
    again = sinew.run_study(arm_study, threads=1, resume=True, progress=lambda *a: seen.append(a), base_dir=tmp_path)
    assert seen[-1][3].startswith("up to date")
    assert again.summary[0]["id_peak_abs_r_elbow_flex_moment"] == row["id_peak_abs_r_elbow_flex_moment"]
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".toml")], "the dict's temporary study file is removed"


def test_check_study_resolves_jobs(arm_study, tmp_path):
    s = sinew.check_study(arm_study, base_dir=tmp_path)
    assert s["name"] == "arm_py" and [j["name"] for j in s["jobs"]] == ["elbow"]
    assert s["jobs"][0]["markers"] == str(ROOT / "motions" / "arm26_elbow_flex.trc")
    demo = sinew.check_study(ROOT / "studies" / "demo.toml")
    assert len(demo["jobs"]) == 3


def seq_sum(values):
    """Left-to-right sum, as the summary adds (numpy's pairwise sum differs in the last bit)."""
    total = 0.0
    for v in values:
        total += float(v)
    return total


def _has_pandas():
    try:
        import pandas  # noqa: F401
        return True
    except ImportError:
        return False
