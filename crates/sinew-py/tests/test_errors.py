"""Errors: the right SinewError subclass, carrying the file, the line or XML
element, and the message."""

import numpy as np
import pytest

import sinew


def test_missing_file_is_a_file_error(tmp_path):
    p = tmp_path / "none.trc"
    with pytest.raises(sinew.FileError) as e:
        sinew.read_trc(p)
    assert e.value.file == str(p) and e.value.line is None
    assert isinstance(e.value, sinew.SinewError)


def test_bad_number_in_a_storage_file_names_the_line(data, tmp_path):
    lines = (data / "id" / "gait10dof18musc" / "subject01_walk_IK_reference.mot").read_text().splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip() == "endheader") + 3  # second data row
    cells = lines[k].split("\t")
    cells[2] = "x1.5"
    lines[k] = "\t".join(cells)
    bad = tmp_path / "bad.mot"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(sinew.FormatError) as e:
        sinew.read_storage(bad)
    assert e.value.file == str(bad)
    assert e.value.line == k + 1
    assert "x1.5" in e.value.message or "number" in e.value.message


def test_truncated_trc_names_the_file(data, tmp_path):
    text = (data / "formats" / "subject01_walk.trc").read_text().splitlines()
    bad = tmp_path / "short.trc"
    bad.write_text("\n".join(text[:-20]) + "\n")
    with pytest.raises(sinew.FormatError) as e:
        sinew.read_trc(bad)
    assert e.value.file == str(bad)
    # Allowed explicitly, it reads with a warning.
    m = sinew.read_trc(bad, allow_ragged=True)
    assert m.warnings


def test_bad_model_xml_names_the_element(data, tmp_path):
    text = (data / "models" / "arm26" / "arm26.osim").read_text()
    bad = tmp_path / "arm26_bad.osim"
    bad.write_text(text.replace("<mass>", "<mass>heavy", 1))
    with pytest.raises(sinew.FormatError) as e:
        sinew.Model.load(bad)
    assert e.value.file == str(bad)
    assert e.value.element is not None and "mass" in e.value.element


def test_ik_setting_errors_are_ik_errors(data):
    m = sinew.Model.load(data / "models" / "gait10dof18musc" / "subject01.osim")
    markers = sinew.read_trc(data / "formats" / "subject01_walk.trc")
    with pytest.raises(sinew.IkError, match="accuracy"):
        sinew.ik(m, markers, accuracy=-1.0)
    with pytest.raises(sinew.IkError, match="time range"):
        sinew.ik(m, markers, time_range=(50.0, 60.0))
    with pytest.raises(ValueError, match="shape"):
        sinew.ik(m, sinew.Markers(markers.times, markers.labels, markers.values[:, :3, :]))


def test_study_errors_name_the_study_file(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("name = 'x'\n[models]\n")
    with pytest.raises(sinew.StudyError) as e:
        sinew.check_study(p)
    assert e.value.file == str(p)


def test_wrong_q_shape_is_a_value_error(data):
    m = sinew.Model.load(data / "models" / "arm26" / "arm26.osim")
    with pytest.raises(ValueError):
        m.path_lengths(np.zeros((2, 5)))


def test_every_error_has_the_four_fields():
    e = sinew.StudyError("made in Python")
    assert (e.file, e.line, e.element, e.message) == (None, None, None, "made in Python")
    assert issubclass(sinew.FormatError, sinew.FileError) and issubclass(sinew.FileError, sinew.SinewError)


def test_stage_inputs_of_wrong_dtype_are_value_errors(data):
    m = sinew.Model.load(data / "models" / "arm26" / "arm26.osim")
    markers = sinew.read_trc(data / "formats" / "arm26_elbow_flex.trc")
    with pytest.raises(ValueError, match="dtype"):
        sinew.ik(m, sinew.Markers(markers.times, markers.labels, markers.values.astype(complex)))
    q = sinew.ik(m, markers).coordinates()
    with pytest.raises(ValueError, match="dtype"):
        sinew.inverse_dynamics(m, sinew.Table(q.times, q.labels, q.values.astype(str), "q", True))
    with pytest.raises(ValueError, match="shape"):
        sinew.static_optimization(m, sinew.Table(q.times, q.labels, q.values[:, :1], "q", True))
    with pytest.raises(ValueError, match="shard"):
        sinew._sinew.run_study_in_process(path=str(data / "x.toml"), shard=(3, 2))


def test_bare_arrays_for_named_data_are_value_errors(data):
    m = sinew.Model.load(data / "models" / "arm26" / "arm26.osim")
    with pytest.raises(ValueError, match="Markers"):
        sinew.ik(m, np.zeros((3, 2, 3)))
    with pytest.raises(ValueError, match="Table"):
        sinew.inverse_dynamics(m, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="Table"):
        sinew.static_optimization(m, np.zeros((3, 2)))


def test_external_force_on_a_missing_body_names_the_file_and_line(data, tmp_path):
    d = data / "id" / "gait10dof18musc"
    text = (d / "subject01_walk_grf.xml").read_text()
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "calcn_l" in l)
    bad = tmp_path / "grf_bad.xml"
    bad.write_text(text.replace("calcn_l", "heel_l").replace("subject01_walk_grf.mot", str(d / "subject01_walk_grf.mot")))
    with pytest.raises(sinew.FormatError) as e:
        sinew.inverse_dynamics(data / "models" / "gait10dof18musc" / "subject01.osim", d / "subject01_walk_IK_reference.mot",
                               external_loads=bad, lowpass_hz=6.0)
    assert e.value.file == str(bad)
    # The line of the ExternalForce element (its applied_to_body is a child of it).
    assert e.value.line is not None and e.value.line < line
    assert "heel_l" in e.value.message and e.value.element.startswith("ExternalForce")
