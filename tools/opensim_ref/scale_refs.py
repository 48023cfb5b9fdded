#!/usr/bin/env python3
"""OpenSim 4.6 ScaleTool references for Sinew's scaling tests.

Run from the repository root:

    /work/osimvenv/bin/python tools/opensim_ref/scale_refs.py [--shared ../shared/data/opensim]

Two cases, each in tests/data/scale/<case>/:

* gait2392 -- opensim-models' Gait2392_Simbody subject01 pipeline: the generic model, marker set, static
  trial and Setup_Scale copied verbatim from the shared data set (gait2392_pipeline/, see
  tests/data/SOURCES.md). `opensim-4.6/setup.xml` is the shipped setup with only the three input paths
  changed to `../` (as the shared case's README describes); OpenSim 4.6 runs it with cwd = its folder
  and writes subject01_scaledOnly.osim, subject01_scaleSet_applied.xml, subject01_simbody.osim and
  subject01_static_output.mot there.
* arm26 -- opensim-models' arm26 (tests/data/models/arm26/arm26.osim) with the first 13 frames of
  tests/data/formats/arm26_elbow_flex.trc (0-0.1 s) as the "static" trial; the setup (written here) has a
  measurement scaling r_humerus X Y Z and one scaling only Y of r_ulna_radius_hand (non-uniform), then
  manual non-uniform scales of base and r_humerus that override, preserve_mass_distribution false,
  subject mass 2.9 kg, and a MarkerPlacer (all markers weight 1). It exercises non-uniform inertia
  scaling (OpenSim's cylinder rule), wrap cylinders and ellipsoids, MultiplierFunctions of joint
  translations, and mass scaling with volume.

For each case the script also writes into `opensim-4.6/`:

* `accuracy_1e-9/`: MarkerPlacer's static-pose IK redone with the API exactly as MarkerPlacer does it
  (the averaged TRC row in [t0, t1] as marker targets, the IKTaskSet's weights, coordinate tasks as
  Constant references at their default/manual values, constraint weight Inf) but with
  `InverseKinematicsSolver.setAccuracy(1e-9)`, then the non-fixed markers moved onto the averaged
  positions (`MarkerData.averageFrames`). OpenSim's own MarkerPlacer never sets an accuracy, so its
  AssemblySolver stops at 1e-4 (not converged on gait2392). The same redo at the default accuracy is
  checked against OpenSim's own output (`redo_check` in the json). Files: `subject01_simbody.osim`
  (or `arm26_placed.osim`) and `static_pose.json` (q by coordinate, rad/m; marker errors; placed
  marker locations).
* `fk.json`: for OpenSim's scaled model and for the 1e-9 placed model, at the default pose and 24 seeded
  random poses (numpy default_rng(seed), each coordinate uniform in its range clipped to [-pi, pi]):
  every body's transform in ground ([px py pz r00 .. r22]), every marker in ground, and every muscle's
  length (`getLength`). Coordinates are set with `setValue(s, q, False)`; locked coordinates unlocked in
  memory.

Floats are written with repr (round-trip exact).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(ROOT, "tests/data/scale")
NPOSES = 24


def run_scale_tool(setup_dir, setup_name):
    """ScaleTool(setup).run() in a fresh process with cwd = the setup folder (bare file name, as the
    shared README prescribes: 4.6's MarkerPlacer prefixes the folder again otherwise)."""
    code = ("import opensim as o; o.Logger.removeFileSink(); o.Logger.setLevelString('info'); "
            f"ok = o.ScaleTool({setup_name!r}).run(); raise SystemExit(0 if ok else 1)")
    r = subprocess.run([sys.executable, "-c", code], cwd=setup_dir, check=True, capture_output=True, text=True)
    # The log (measurement factors at full precision), without the missing-geometry warnings.
    log = [l.replace(ROOT + "/", "") for l in (r.stdout + r.stderr).splitlines() if "Couldn't find file" not in l]
    with open(os.path.join(setup_dir, "log.txt"), "w") as f:
        f.write("\n".join(log) + "\n")


def redo_marker_placer(model_path, setup_path, accuracy):
    """MarkerPlacer::processModel's IK and marker moving, with a chosen accuracy."""
    tool = osim.ScaleTool(setup_path)
    mp = tool.getMarkerPlacer()
    setup_dir = os.path.dirname(os.path.abspath(setup_path))
    trc = os.path.normpath(os.path.join(setup_dir, mp.getStaticPoseFileName()))
    model = osim.Model(model_path)
    table = osim.TimeSeriesTableVec3(trc)
    times = table.getIndependentColumn()
    t0, t1 = mp.getTimeRange().get(0), mp.getTimeRange().get(1)
    t0, t1 = max(t0, times[0]), min(t1, times[-1])
    avg = table.averageRow(t0, t1)
    for r in range(table.getNumRows() - 1, -1, -1):
        table.removeRowAtIndex(r)
    table.appendRow(t0, avg)
    units = osim.Units(table.getTableMetaDataAsString("Units"))
    k = units.convertTo(model.getLengthUnits())
    if abs(k - 1) > 1e-16:
        row = table.updRowAtIndex(0)
        for i in range(row.size()):
            v = row[i]
            row[i] = osim.Vec3(v[0] * k, v[1] * k, v[2] * k)
        table.removeTableMetaDataKey("Units")
        table.addTableMetaDataString("Units", "m")
    md = osim.MarkerData(trc)
    md.averageFrames(-1.0, t0, t1)
    md.convertToUnits(model.getLengthUnits())
    names = [md.getMarkerNames().get(i) for i in range(md.getMarkerNames().getSize())]
    kept = osim.ArrayStr()
    for n in names:
        kept.append(n)
    model.deleteUnusedMarkers(kept)
    s = model.initSystem()
    s.setTime(t0)
    tasks = mp.getIKTaskSet()
    weights = osim.SetMarkerWeights()
    coord_refs = osim.SimTKArrayCoordinateReference()
    for i in range(tasks.getSize()):
        t = tasks.get(i)
        if not t.getApply():
            continue
        if t.getConcreteClassName() == "IKMarkerTask":
            weights.cloneAndAppend(osim.MarkerWeight(t.getName(), t.getWeight()))
        else:
            ct = osim.IKCoordinateTask.safeDownCast(t)
            if ct.getValueType() == osim.IKCoordinateTask.ManualValue:
                value = ct.getValue()
            elif ct.getValueType() == osim.IKCoordinateTask.DefaultValue:
                value = model.getCoordinateSet().get(t.getName()).getValue(s)
            else:
                raise SystemExit("from_file coordinate tasks are not used by these cases")
            ref = osim.CoordinateReference(t.getName(), osim.Constant(value))
            ref.setWeight(ct.getWeight())
            coord_refs.push_back(ref)
    mref = osim.MarkersReference(table, weights)
    ik = osim.InverseKinematicsSolver(model, mref, coord_refs, float("inf"))
    if accuracy is not None:
        ik.setAccuracy(accuracy)
    ik.assemble(s)
    model.realizePosition(s)
    nm = ik.getNumMarkersInUse()
    errs = osim.SimTKArrayDouble(nm, 0.0)
    ik.computeCurrentSquaredMarkerErrors(errs)
    marker_errors = {ik.getMarkerNameForIndex(j): float(np.sqrt(errs.getElt(j))) for j in range(nm)}
    q = {c.getName(): c.getValue(s) for c in model.getCoordinateSet()}
    frame = md.getFrame(0)
    placed = {}
    ms = model.updMarkerSet()
    for i in range(ms.getSize()):
        mk = ms.get(i)
        if mk.get_fixed():
            continue
        j = md.getMarkerIndex(mk.getName())
        if j < 0:
            continue
        g = frame.getMarker(j)
        loc = model.getGround().findStationLocationInAnotherFrame(s, g, mk.getParentFrame())
        mk.set_location(loc)
        placed[mk.getName()] = [loc[0], loc[1], loc[2]]
    return model, {"time_s": t0, "accuracy": accuracy, "q": q, "marker_errors_m": marker_errors,
                   "placed_markers_m": placed}


def fk_samples(model_path, seed):
    model = osim.Model(model_path)
    for c in model.getCoordinateSet():
        c.set_locked(False)
    s = model.initSystem()
    cs = model.getCoordinateSet()
    rng = np.random.default_rng(seed)
    names = [c.getName() for c in cs]
    lo = np.array([max(c.getRangeMin(), -np.pi) for c in cs])
    hi = np.array([min(c.getRangeMax(), np.pi) for c in cs])
    poses = [np.array([c.getDefaultValue() for c in cs])]
    for _ in range(NPOSES):
        poses.append(lo + rng.random(len(names)) * (hi - lo))
    muscles = [m.getName() for m in model.getMuscles()]
    out = {"model": os.path.relpath(model_path, ROOT), "opensim_version": osim.GetVersion(), "seed": seed,
           "coordinates": names, "bodies": [b.getName() for b in model.getBodySet()],
           "markers": [m.getName() for m in model.getMarkerSet()], "muscles": muscles, "samples": []}
    for q in poses:
        for c, v in zip(cs, q):
            c.setValue(s, float(v), False)
        model.realizeVelocity(s)
        bodies = []
        for b in model.getBodySet():
            x = b.getTransformInGround(s)
            p, r = x.p(), x.R()
            bodies.append([p[0], p[1], p[2]] + [r.get(i, j) for i in range(3) for j in range(3)])
        markers = []
        for m in model.getMarkerSet():
            g = m.getLocationInGround(s)
            markers.append([g[0], g[1], g[2]])
        lengths = [model.getMuscles().get(n).getLength(s) for n in muscles]
        out["samples"].append({"q": [float(v) for v in q], "bodies": bodies, "markers": markers,
                               "muscle_lengths_m": lengths})
    return out


def dump(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")


ARM26_SETUP = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ScaleTool name="arm26_scaled">
    <mass>2.9</mass>
    <GenericModelMaker>
      <model_file>../arm26.osim</model_file>
    </GenericModelMaker>
    <ModelScaler>
      <apply>true</apply>
      <scaling_order> measurements manualScale</scaling_order>
      <MeasurementSet>
        <objects>
          <Measurement name="humerus">
            <apply>true</apply>
            <MarkerPairSet><objects>
              <MarkerPair><markers> r_acromion r_humerus_epicondyle</markers></MarkerPair>
            </objects></MarkerPairSet>
            <BodyScaleSet><objects>
              <BodyScale name="r_humerus"><axes> X Y Z</axes></BodyScale>
            </objects></BodyScaleSet>
          </Measurement>
          <Measurement name="forearm">
            <apply>true</apply>
            <MarkerPairSet><objects>
              <MarkerPair><markers> r_humerus_epicondyle r_radius_styloid</markers></MarkerPair>
            </objects></MarkerPairSet>
            <BodyScaleSet><objects>
              <BodyScale name="r_ulna_radius_hand"><axes> Y</axes></BodyScale>
            </objects></BodyScaleSet>
          </Measurement>
        </objects>
      </MeasurementSet>
      <ScaleSet>
        <objects>
          <Scale><scales> 0.9 1.1 1.0</scales><segment>base</segment><apply>true</apply></Scale>
          <Scale><scales> 1.05 1.15 0.95</scales><segment>r_humerus</segment><apply>true</apply></Scale>
        </objects>
      </ScaleSet>
      <marker_file>../arm26_static.trc</marker_file>
      <time_range> 0 0.1</time_range>
      <preserve_mass_distribution>false</preserve_mass_distribution>
      <output_model_file>arm26_scaledOnly.osim</output_model_file>
      <output_scale_file>arm26_scaleSet_applied.xml</output_scale_file>
    </ModelScaler>
    <MarkerPlacer>
      <apply>true</apply>
      <IKTaskSet>
        <objects>
          <IKMarkerTask name="r_acromion"><apply>true</apply><weight>1</weight></IKMarkerTask>
          <IKMarkerTask name="r_humerus_epicondyle"><apply>true</apply><weight>1</weight></IKMarkerTask>
          <IKMarkerTask name="r_radius_styloid"><apply>true</apply><weight>1</weight></IKMarkerTask>
        </objects>
      </IKTaskSet>
      <marker_file>../arm26_static.trc</marker_file>
      <time_range> 0 0.1</time_range>
      <output_motion_file>arm26_static_output.mot</output_motion_file>
      <output_model_file>arm26_placed.osim</output_model_file>
      <max_marker_movement>-1</max_marker_movement>
    </MarkerPlacer>
  </ScaleTool>
</OpenSimDocument>
"""


def case_gait2392(shared):
    src = os.path.join(shared, "gait2392_pipeline")
    case = os.path.join(OUT, "gait2392")
    os46 = os.path.join(case, "opensim-4.6")
    os.makedirs(os46, exist_ok=True)
    for f in ["gait2392_thelen2003muscle.osim", "gait2392_Scale_MarkerSet.xml", "subject01_static.trc",
              "subject01_Setup_Scale.xml"]:
        shutil.copyfile(os.path.join(src, f), os.path.join(case, f))
    with open(os.path.join(case, "subject01_Setup_Scale.xml")) as f:
        setup = f.read()
    for old, new in [("<model_file> gait2392_simbody.osim </model_file>",
                      "<model_file> ../gait2392_thelen2003muscle.osim </model_file>"),
                     ("<marker_set_file> gait2392_Scale_MarkerSet.xml </marker_set_file>",
                      "<marker_set_file> ../gait2392_Scale_MarkerSet.xml </marker_set_file>")]:
        assert old in setup, old
        setup = setup.replace(old, new)
    assert setup.count("<marker_file> subject01_static.trc </marker_file>") == 2
    setup = setup.replace("<marker_file> subject01_static.trc </marker_file>",
                          "<marker_file> ../subject01_static.trc </marker_file>")
    with open(os.path.join(os46, "setup.xml"), "w") as f:
        f.write(setup)
    run_scale_tool(os46, "setup.xml")
    # The shared case ran the same setup (paths ../../): the ModelScaler's outputs are the same bytes.
    for f in ["subject01_scaledOnly.osim", "subject01_scaleSet_applied.xml"]:
        with open(os.path.join(os46, f)) as a, open(os.path.join(src, "opensim-4.6/scale", f)) as b:
            assert a.read() == b.read(), f"{f} differs from the shared case's OpenSim output"
    # The MarkerPlacer's unconverged (accuracy 1e-4) static pose is not: on this machine OpenSim 4.6
    # reproduces its own output run after run, but not the shared case's bytes (same version, same
    # inputs; a different CPU takes the solver elsewhere before it stops). Record by how much.
    ours = osim.Model(os.path.join(os46, "subject01_simbody.osim"))
    theirs = osim.Model(os.path.join(src, "opensim-4.6/scale/subject01_simbody.osim"))
    worst = max(float(np.linalg.norm(ours.getMarkerSet().get(i).get_location().to_numpy() -
                                     theirs.getMarkerSet().get(ours.getMarkerSet().get(i).getName())
                                     .get_location().to_numpy()))
                for i in range(ours.getMarkerSet().getSize()))
    finish(case, os46, "subject01_scaledOnly.osim", "subject01_simbody.osim", 2392,
           {"placed_markers_max_diff_vs_shared_case_run_m": worst})


def case_arm26():
    case = os.path.join(OUT, "arm26")
    os46 = os.path.join(case, "opensim-4.6")
    os.makedirs(os46, exist_ok=True)
    shutil.copyfile(os.path.join(ROOT, "tests/data/models/arm26/arm26.osim"), os.path.join(case, "arm26.osim"))
    with open(os.path.join(ROOT, "tests/data/formats/arm26_elbow_flex.trc")) as f:
        lines = f.read().splitlines()
    header, data = lines[:6], [l for l in lines[6:] if l.strip()]
    data = data[:13]
    fields = header[2].split("\t")
    fields[2] = fields[7] = str(len(data))
    header[2] = "\t".join(fields)
    header[0] = header[0].replace("arm26_elbow_flex_translated.trc", "arm26_static.trc")
    with open(os.path.join(case, "arm26_static.trc"), "w") as f:
        f.write("\n".join(header + data) + "\n")
    with open(os.path.join(os46, "setup.xml"), "w") as f:
        f.write(ARM26_SETUP)
    run_scale_tool(os46, "setup.xml")
    finish(case, os46, "arm26_scaledOnly.osim", "arm26_placed.osim", 26, {})


def finish(case, os46, scaled, placed, seed, extra):
    setup = os.path.join(os46, "setup.xml")
    acc = os.path.join(os46, "accuracy_1e-9")
    os.makedirs(acc, exist_ok=True)
    # The redo at OpenSim's own accuracy reproduces OpenSim's placed model.
    m4, r4 = redo_marker_placer(os.path.join(os46, scaled), setup, None)
    own = osim.Model(os.path.join(os46, placed))
    worst = 0.0
    for i in range(own.getMarkerSet().getSize()):
        a = own.getMarkerSet().get(i)
        b = m4.getMarkerSet().get(a.getName())
        worst = max(worst, float(np.linalg.norm(np.array(a.get_location().to_numpy()) -
                                                np.array(b.get_location().to_numpy()))))
    m9, r9 = redo_marker_placer(os.path.join(os46, scaled), setup, 1e-9)
    m9.printToXML(os.path.join(acc, placed))
    r9["redo_check"] = {"accuracy": "default (1e-4)", "max_marker_location_diff_vs_opensim_m": worst, **extra}
    r9["static_pose_diff_vs_default_accuracy_deg_max"] = max(
        abs(r9["q"][k] - r4["q"][k]) * 180 / np.pi for k in r9["q"])
    dump(os.path.join(acc, "static_pose.json"), r9)
    dump(os.path.join(os46, "fk.json"), {"scaled": fk_samples(os.path.join(os46, scaled), seed),
                                         "placed_1e-9": fk_samples(os.path.join(acc, placed), seed + 1)})
    print(f"{case}: redo at 1e-4 vs OpenSim placed markers {worst:.2e} m; 1e-9 vs 1e-4 pose "
          f"{r9['static_pose_diff_vs_default_accuracy_deg_max']:.3f} deg")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shared", default=os.path.join(ROOT, "..", "shared", "data", "opensim"))
    a = ap.parse_args()
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("warn")
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)  # any stray opensim.log lands here
        case_gait2392(os.path.abspath(os.path.join(cwd, a.shared)) if not os.path.isabs(a.shared) else a.shared)
        case_arm26()
        os.chdir(cwd)


if __name__ == "__main__":
    main()
