"""Scaling from Python equals `sinew scale`: the shipped gait2392 ScaleTool
setup (measurements, manual scales, marker placer) writes the same files,
byte for byte; the scale factors are OpenSim 4.6's (its log, full
precision) within 1e-9 and the static pose and placed markers its converged
MarkerPlacer's (as `tests/it/scale_golden.rs`); the generic path (model, static
trial, mass) likewise equals the command line. The scaled model runs IK, ID
and SO on the walk within the bounds `tests/it/study_subjects.rs` asserts
against OpenSim 4.6's tools on OpenSim's scaled model."""

import json
import re
import shutil

import numpy as np
import pytest

import sinew
from conftest import DATA, ROOT

CASE = DATA / "scale" / "gait2392"
OS = CASE / "opensim-4.6"
# Measurement → bodies carrying its factor, and the setup's manual scales.
MEASURED = {"torso": ["torso"], "pelvis": ["pelvis"], "shank": ["talus_r", "talus_l"],
            "foot": ["calcn_r", "calcn_l", "toes_r", "toes_l"]}
MANUAL = {"femur_r": 1.14724, "femur_l": 1.14724, "tibia_r": 0.988523, "tibia_l": 0.988523}


def log_factors():
    """Measurement factors from OpenSim's log (`overall scale factor = …`)."""
    out, name = {}, None
    for line in (OS / "log.txt").read_text().splitlines():
        m = re.search(r"Measurement '([^']*)'", line)
        if m:
            name = m.group(1)
        m = re.search(r"overall scale factor = (\S+)", line)
        if m:
            out[name] = float(m.group(1))
    return out


def scratch(dir):
    """Inputs at the top, the setup in run/ (its paths are ../...)."""
    (dir / "run").mkdir(parents=True)
    for p in CASE.iterdir():
        if p.is_file():
            shutil.copy(p, dir / p.name)
    shutil.copy(CASE / "opensim-4.6" / "setup.xml", dir / "run" / "setup.xml")
    return dir


def test_scale_setup_writes_what_the_cli_writes(tmp_path, sinew_cli):
    cli, py = scratch(tmp_path / "cli"), scratch(tmp_path / "py")
    sinew_cli("scale", "--setup", "run/setup.xml", "--lenient", cwd=cli)
    r = sinew.scale(setup=py / "run" / "setup.xml", lenient=True, write=True)
    names = sorted(p.name for p in (cli / "run").iterdir())
    assert sorted(p.name for p in (py / "run").iterdir()) == names
    assert {"subject01_scaledOnly.osim", "subject01_simbody.osim", "subject01_scaleSet_applied.xml",
            "subject01_static_output.mot"} <= set(names)
    for n in names:
        assert (py / "run" / n).read_bytes() == (cli / "run" / n).read_bytes(), n
    assert len(r.written) == len(names) - 1  # all but the setup
    # The returned models are the written ones.
    written = sinew.Model.load(py / "run" / "subject01_simbody.osim")
    assert r.model.total_mass_kg == pytest.approx(written.total_mass_kg, rel=1e-12)
    assert r.model.marker_names == written.marker_names
    # Against OpenSim 4.6's scaled model: the subject's mass, the same factors.
    theirs = sinew.Model.load(CASE / "opensim-4.6" / "subject01_scaledOnly.osim")
    assert r.scaled.total_mass_kg == pytest.approx(theirs.total_mass_kg, rel=1e-9)
    assert r.scaled.total_mass_kg == pytest.approx(72.6, rel=1e-9)
    q = np.zeros((1, len(theirs.coordinate_names)))
    ours_m = r.scaled.marker_positions(q)
    theirs_m = theirs.marker_positions(q)
    assert np.max(np.abs(ours_m - theirs_m)) < 1e-6, "scaled markers at the default pose (m)"
    # OpenSim's lenient behaviour is reported, not silent.
    assert any("patella" in w for w in r.warnings)
    assert r.static_pose is not None and r.static_pose.shape == (len(r.model.coordinate_names),)


@pytest.fixture(scope="module")
def scaled(tmp_path_factory):
    """The gait2392 setup scaled from Python (nothing written)."""
    return sinew.scale(setup=scratch(tmp_path_factory.mktemp("scale")) / "run" / "setup.xml", lenient=True)


def test_scale_factors_are_opensims(scaled):
    log = log_factors()
    assert set(MEASURED) <= set(log)
    f = scaled.factor_table()
    worst = 0.0
    for m, bodies in MEASURED.items():
        for b in bodies:
            worst = max(worst, float(np.max(np.abs(f.loc[b].to_numpy() - log[m]))))
    for b, want in MANUAL.items():
        worst = max(worst, float(np.max(np.abs(f.loc[b].to_numpy() - want))))
    assert worst < 1e-9, f"scale factors differ from OpenSim 4.6's by {worst:e}"
    # Each applied measurement's factor is OpenSim's.
    ours = {name: factor for name, factor, _ in scaled.measurements if factor is not None}
    for name, want in log.items():
        assert ours[name] == pytest.approx(want, abs=1e-9), name
    # OpenSim's scale set file prints 6 significant digits.
    ref = {}
    text = (OS / "subject01_scaleSet_applied.xml").read_text()
    for scales, seg in re.findall(r"<scales>([^<]*)</scales>\s*<segment>([^<]*)</segment>", text):
        ref[seg] = [float(x) for x in scales.split()]
    assert set(f.index) <= set(ref)
    for b in f.index:
        np.testing.assert_allclose(f.loc[b].to_numpy(), ref[b], rtol=5e-6, err_msg=b)


def test_static_pose_and_placed_markers_are_opensims(scaled):
    """Against OpenSim 4.6's MarkerPlacer converged (accuracy 1e-9): the
    static pose within 0.05° / 1e-5 m, the placed markers within 1e-5 m."""
    sp = json.loads((OS / "accuracy_1e-9" / "static_pose.json").read_text())
    m = scaled.model
    assert scaled.static_time_s == pytest.approx(sp["time_s"])
    worst_deg = worst_m = 0.0
    for k, (name, mt) in enumerate(zip(m.coordinate_names, m.motion_types)):
        d = abs(scaled.static_pose[k] - sp["q"][name])
        if mt == "rotational":
            worst_deg = max(worst_deg, np.degrees(d))
        else:
            worst_m = max(worst_m, d)
    assert worst_deg < 0.05 and worst_m < 1e-5, (worst_deg, worst_m)
    theirs = sinew.Model.load(OS / "accuracy_1e-9" / "subject01_simbody.osim")
    assert m.marker_names == theirs.marker_names
    assert m.total_mass_kg == pytest.approx(theirs.total_mass_kg, rel=1e-9)
    # Markers in ground at the default and the static pose: the bodies agree
    # to 1e-9, so these differ by the placed markers' offsets alone.
    q = np.vstack([np.zeros(len(m.coordinate_names)), scaled.static_pose])
    worst = float(np.max(np.linalg.norm(m.marker_positions(q) - theirs.marker_positions(q), axis=2)))
    assert worst < 1e-5, f"placed markers {worst:e} m from OpenSim's"


def test_scaled_model_runs_ik_id_so_like_opensim(scaled):
    """IK, ID and SO of the walk (0.5–2 s, 6 Hz, the Gait2392 pipeline's IK
    tasks and residual actuators) on the Python-scaled model, against OpenSim
    4.6's tools on OpenSim's scaled model: within 1e-3°, 5e-3 N·m (N) and
    2e-4 activation."""
    walk = OS / "walk"
    study = ROOT / "studies" / "gait2392_subject01"
    grf = ROOT / "motions" / "subject01_walk_grf.xml"
    ik = sinew.ik(scaled.model, ROOT / "motions" / "subject01_walk.trc", tasks=study / "subject01_Setup_IK.xml",
                  time_range=(0.5, 2.0), accuracy=1e-8)
    ref = sinew.read_storage(walk / "subject01_walk_ik.mot")
    ours = ik.coordinates()
    np.testing.assert_allclose(ours.times, ref.times, atol=1e-9)
    worst = max(float(np.max(np.abs(ours.column(c) - ref.column(c)))) for c in scaled.model.coordinate_names)
    assert worst < 1e-3, f"IK {worst} deg"

    def worst_of(got, want):
        w = 0.0
        for k, label in enumerate(want.labels):
            if label in got.labels:
                w = max(w, float(np.max(np.abs(got.column(label) - want.values[:, k]))))
        return w

    id_ = sinew.inverse_dynamics(scaled.model, ik, external_loads=grf, lowpass_hz=6.0, time_range=(0.5, 2.0))
    id_ref = sinew.read_storage(walk / "subject01_walk_id.sto")
    assert len(id_.times) == len(id_ref.times)
    assert worst_of(id_.table(), id_ref) < 5e-3
    so = sinew.static_optimization(scaled.model, ik, external_loads=grf, lowpass_hz=6.0, time_range=(0.5, 2.0),
                                   actuators=[study / "gait2392_SO_Residual_Actuators.xml"])
    so_ref = sinew.read_storage(walk / "subject01_walk_StaticOptimization_activation.sto")
    assert len(so.times) == len(so_ref.times) and not so.troubled.any()
    assert worst_of(so.activation_table(), so_ref) < 2e-4


def test_scale_setup_without_lenient_names_the_element(tmp_path):
    py = scratch(tmp_path / "py")
    with pytest.raises(sinew.ScaleError, match="patella_r"):
        sinew.scale(setup=py / "run" / "setup.xml")
    assert sorted(p.name for p in (py / "run").iterdir()) == ["setup.xml"], "nothing written on error"


def test_scale_generic_equals_the_cli(tmp_path, sinew_cli):
    # Automatic measurements (one per body from its markers), the marker set of the case.
    model, static = CASE / "gait2392_thelen2003muscle.osim", CASE / "subject01_static.trc"
    markers = CASE / "gait2392_Scale_MarkerSet.xml"
    sinew_cli("scale", "--model", model, "--static", static, "--marker-set", markers, "--mass-kg", "72.6",
              "--time", "1", "2", "--out", tmp_path / "cli.osim")
    r = sinew.scale(model=model, static=static, marker_set=markers, mass_kg=72.6, time_range=(1, 2),
                    out=tmp_path / "py.osim")
    assert (tmp_path / "py.osim").read_bytes() == (tmp_path / "cli.osim").read_bytes()
    assert r.model.total_mass_kg == pytest.approx(72.6, rel=1e-12)
    f = r.factor_table()
    assert (f.to_numpy() > 0).all() and not np.allclose(f.to_numpy(), 1.0)
    with pytest.raises(sinew.ScaleError, match="subject mass -1 kg") as e:
        sinew.scale(model=model, static=static, marker_set=markers, mass_kg=-1)
    assert e.value.file == str(model)
    with pytest.raises(sinew.SettingError, match="mass_kg"):
        sinew.scale(model=model, static=static)
