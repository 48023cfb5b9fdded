"""Scaling from Python equals `sinew scale`: the shipped gait2392 ScaleTool
setup (measurements, manual scales, marker placer) writes the same files,
byte for byte, and the scaled model matches OpenSim 4.6's; the generic
path (model, static trial, mass) likewise."""

import shutil

import numpy as np
import pytest

import sinew
from conftest import DATA

CASE = DATA / "scale" / "gait2392"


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
    with pytest.raises(sinew.ScaleError, match="mass_kg"):
        sinew.scale(model=model, static=static, marker_set=markers, mass_kg=-1)
