#!/usr/bin/env python3
"""OpenSim 4.6 reference for the Rajagopal 2016 walking trial: IK -> ID -> SO.

Makes ``tests/data/rajagopal/`` (read by ``tests/it/rajagopal_golden.rs``) from a
snapshot of opensim-org/opensim-models, the way the pipeline's own scripts
(``Pipelines/Rajagopal/scripts/makeSimulation.m``) start:

1. **Scale.** ``Models/Rajagopal/Rajagopal2016.osim`` copied as
   ``generic_unscaled.osim``, then OpenSim's ``ScaleTool`` on
   ``Scale/scale_setup_walk_scaleOnly.xml`` and ``Scale/scale_setup_walk.xml``
   (marker placement) -> ``subject_scaled_walk.osim`` (committed: the model
   every stage uses).
2. **Trimmed inputs.** The pipeline's ``ExpData/motion_capture_walk.trc``
   keeping the rows of the window (``WINDOW``, 0.5-1.1 s: 61 frames at
   100 Hz), every other byte unchanged (its header ``PathFileType  4`` with
   blanks, values padded with blanks; only ``NumFrames`` is rewritten), and
   ``ExpData/grf_walk.mot`` keeping the rows within 0.1 s of the window
   (``nRows`` rewritten). ``ID/grf_walk.xml`` with its ``datafile`` pointing
   at the trimmed file and no ``external_loads_model_kinematics_file``.
3. **IK.** ``IK/ik_setup_walk.xml`` (its marker weights) on the trimmed
   markers over the window, run to convergence (``accuracy`` 1e-9) ->
   ``opensim46_ik.mot``.
4. **ID.** ``InverseDynamicsTool`` on ``opensim46_ik.mot`` with the ground
   reactions, 6 Hz low-pass, ``forces_to_exclude`` Muscles ->
   ``opensim46_id.sto``.
5. **SO.** ``AnalyzeTool`` + ``StaticOptimization`` on ``opensim46_ik.mot``
   with the ground reactions, 6 Hz, activation exponent 2, muscle physiology,
   the model's 17 coordinate actuators plus ``reserves.xml`` (a reserve on
   every other free coordinate: optimal force 1 N.m, and 1000 on the six
   pelvis coordinates, cheap residuals), convergence 1e-8 (OpenSim's
   default 1e-4 leaves several newtons) -> ``opensim46_so_{activation,force}.sto``.

Usage (from the repository root)::

    /work/osimvenv/bin/python tools/opensim_ref/rajagopal_refs.py OPENSIM_MODELS_GIT_DIR [--out tests/data/rajagopal]

Setups are written with paths relative to the output folder so the tests
read them from the repository. SO takes a while (~tens of minutes on two
cores); IK and ID seconds.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import model_matrix as mm  # noqa: E402
import opensim as osim  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
WINDOW = (0.5, 1.1)
GRF_MARGIN_S = 0.1


def git_show(repo, path):
    return subprocess.run(["git", "--git-dir", repo, "show", "HEAD:" + path], check=True, capture_output=True).stdout


def trim_trc(text, t0, t1):
    """Keep header lines and the data rows with t0 <= time <= t1; rewrite
    NumFrames (line 3, keeping its padding)."""
    lines = text.split("\n")
    out, rows = lines[:5], 0
    i = 5
    # Blank line(s) between the header and the data are kept.
    while i < len(lines) and not lines[i].strip():
        out.append(lines[i])
        i += 1
    for line in lines[i:]:
        if not line.strip():
            continue
        cells = line.split("\t")
        t = float(cells[1])
        if t0 - 1e-9 <= t <= t1 + 1e-9:
            out.append(line)
            rows += 1
    keys = [k.strip() for k in out[1].split("\t") if k.strip()]
    k = keys.index("NumFrames")
    cells = out[2].split("\t")
    nonempty = [j for j, c in enumerate(cells) if c.strip()]
    j = nonempty[k]
    cells[j] = re.sub(r"\d+", str(rows), cells[j])
    out[2] = "\t".join(cells)
    return "\n".join(out) + "\n", rows


def trim_mot(text, t0, t1):
    head, body = re.split(r"(?m)^endheader\s*$", text, maxsplit=1)
    lines = body.strip("\n").split("\n")
    keep = [lines[0]] + [l for l in lines[1:] if l.strip() and t0 - 1e-9 <= float(l.split()[0]) <= t1 + 1e-9]
    head = re.sub(r"(?m)^nRows=\d+", "nRows=%d" % (len(keep) - 1), head)
    return head + "endheader\n" + "\n".join(keep) + "\n", len(keep) - 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("repo", help="bare git directory of opensim-org/opensim-models")
    ap.add_argument("--out", default=os.path.join(ROOT, "tests/data/rajagopal"))
    ap.add_argument("--skip-so", action="store_true", help="IK and ID only")
    a = ap.parse_args()
    repo = os.path.abspath(a.repo)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="rajagopal_refs_")
    mm.quiet_opensim(work)
    commit = subprocess.run(["git", "--git-dir", repo, "rev-parse", "HEAD"], check=True, capture_output=True, text=True).stdout.strip()

    # 1. Scale, as the pipeline's scripts do.
    pipe = os.path.join(work, "Rajagopal")
    for sub in ("Scale", "ExpData", "IK", "ID"):
        os.makedirs(os.path.join(pipe, sub), exist_ok=True)
    with open(os.path.join(pipe, "generic_unscaled.osim"), "wb") as f:
        f.write(git_show(repo, "Models/Rajagopal/Rajagopal2016.osim"))
    for p in ("Scale/scale_setup_walk_scaleOnly.xml", "Scale/scale_setup_walk.xml", "Scale/markerset_walk_preScale.xml",
              "ExpData/static_walk_1.trc", "ExpData/static_walk_2.trc", "ExpData/motion_capture_walk.trc",
              "ExpData/grf_walk.mot", "ID/grf_walk.xml", "IK/ik_setup_walk.xml"):
        with open(os.path.join(pipe, p), "wb") as f:
            f.write(git_show(repo, "Pipelines/Rajagopal/" + p))
    os.chdir(os.path.join(pipe, "Scale"))
    for s in ("scale_setup_walk_scaleOnly.xml", "scale_setup_walk.xml"):
        osim.ScaleTool(s).run()
    os.chdir(work)
    shutil.copy(os.path.join(pipe, "Scale", "subject_scaled_walk.osim"), os.path.join(out, "subject_scaled_walk.osim"))

    # 2. Trimmed inputs.
    t0, t1 = WINDOW
    trc, n_frames = trim_trc(open(os.path.join(pipe, "ExpData/motion_capture_walk.trc")).read(), t0, t1)
    with open(os.path.join(out, "motion_capture_walk.trc"), "w") as f:
        f.write(trc)
    grf, n_grf = trim_mot(open(os.path.join(pipe, "ExpData/grf_walk.mot")).read(), t0 - GRF_MARGIN_S, t1 + GRF_MARGIN_S)
    with open(os.path.join(out, "grf_walk.mot"), "w") as f:
        f.write(grf)
    loads = open(os.path.join(pipe, "ID/grf_walk.xml")).read()
    loads = re.sub(r"<datafile>.*?</datafile>", "<datafile>grf_walk.mot</datafile>", loads, flags=re.S)
    loads = re.sub(r"<external_loads_model_kinematics_file>.*?</external_loads_model_kinematics_file>",
                   "<external_loads_model_kinematics_file />", loads, flags=re.S)
    with open(os.path.join(out, "grf_walk.xml"), "w") as f:
        f.write(loads)

    # 3. IK to convergence.
    ik = open(os.path.join(pipe, "IK/ik_setup_walk.xml")).read()
    for tag, value in (("model_file", "subject_scaled_walk.osim"), ("marker_file", "motion_capture_walk.trc"),
                       ("accuracy", "1e-9"), ("time_range", "%r %r" % (t0, t1)), ("results_directory", "."),
                       ("output_motion_file", "opensim46_ik.mot"), ("report_errors", "false")):
        ik = mm.rewrite(ik, tag, value)
    with open(os.path.join(out, "ik_setup_walk.xml"), "w") as f:
        f.write(ik)
    os.chdir(out)  # OpenSim resolves model_file against the working folder
    t = time.perf_counter()
    osim.InverseKinematicsTool("ik_setup_walk.xml").run()
    print("IK: %d frames in %.1f s" % (n_frames, time.perf_counter() - t), flush=True)

    # 4. ID on OpenSim's IK.
    mm.id_setup(os.path.join(out, "id_setup_walk.xml"), "subject_scaled_walk.osim", "opensim46_ik.mot", ".", "opensim46_id.sto",
                t0, t1, loads="grf_walk.xml", lowpass=6)
    t = time.perf_counter()
    osim.InverseDynamicsTool("id_setup_walk.xml").run()
    print("ID: %.1f s" % (time.perf_counter() - t), flush=True)

    # 5. SO on OpenSim's IK.
    n_res = mm.reserve_file(os.path.join(out, "reserves.xml"), os.path.join(out, "subject_scaled_walk.osim"), residual_force=1000)
    mm.so_setup(os.path.join(out, "so_setup_walk.xml"), "opensim46_so", "subject_scaled_walk.osim", "opensim46_ik.mot", ".",
                t0, t1, ["reserves.xml"], loads="grf_walk.xml", lowpass=6)
    if not a.skip_so:
        t = time.perf_counter()
        osim.AnalyzeTool("so_setup_walk.xml").run()
        print("SO: %d reserves, %.1f s" % (n_res, time.perf_counter() - t), flush=True)
        for extra in ("opensim46_so_StaticOptimization_controls.xml",):
            if os.path.exists(extra):
                os.remove(extra)
    for f in os.listdir(out):
        if f.endswith(".log"):
            os.remove(os.path.join(out, f))
    print("opensim-models commit", commit)
    print("wrote", out)
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
