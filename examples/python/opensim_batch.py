"""batch.py written against OpenSim 4.6's Python API: IK -> ID -> SO for
every trial of a folder, peak joint moments and RMS muscle forces in one
DataFrame, as an OpenSim user writes it (InverseKinematicsTool,
InverseDynamicsTool, AnalyzeTool with a StaticOptimization analysis, the
results read back from the .mot/.sto files the tools write). The time
inside each tool's ``run()`` is recorded per trial (``seconds_ik``,
``seconds_id``, ``seconds_so``).

    /path/to/opensim/python examples/python/opensim_batch.py FOLDER [--csv OUT]

Runs the trials one after another (OpenSim's tools are not thread-safe
within a process). Uses the same inputs as batch.py (walk_trials.py).
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import opensim as osim
import pandas as pd

from walk_trials import ACTUATORS, GRF_XML, IK_TASKS, MODEL


def read_sto(path):
    table = osim.TimeSeriesTable(str(path))
    labels = list(table.getColumnLabels())
    return labels, table.getMatrix().to_numpy()


def one_trial(trc, out):
    name = Path(trc).stem
    times = osim.TimeSeriesTableVec3(str(trc)).getIndependentColumn()
    t0, t1 = times[0], times[-1]

    model = osim.Model(str(MODEL))
    ik = osim.InverseKinematicsTool(str(IK_TASKS))
    ik.setModel(model)
    ik.setMarkerDataFileName(str(trc))
    ik.setStartTime(t0)
    ik.setEndTime(t1)
    ik.setResultsDir(str(out))
    ik.setOutputMotionFileName(str(out / f"{name}_ik.mot"))
    solve = {}
    t = time.perf_counter()
    ik.run()
    solve["ik"] = time.perf_counter() - t

    id_tool = osim.InverseDynamicsTool()
    id_tool.setModel(model)
    id_tool.setCoordinatesFileName(str(out / f"{name}_ik.mot"))
    id_tool.setExternalLoadsFileName(str(GRF_XML))
    id_tool.setLowpassCutoffFrequency(6.0)
    id_tool.setStartTime(t0)
    id_tool.setEndTime(t1)
    excluded = osim.ArrayStr()
    excluded.append("Muscles")
    id_tool.setExcludedForces(excluded)
    id_tool.setResultsDir(str(out))
    id_tool.setOutputGenForceFileName(f"{name}_id.sto")
    t = time.perf_counter()
    id_tool.run()
    solve["id"] = time.perf_counter() - t

    so = osim.StaticOptimization()
    so.setUseModelForceSet(True)
    so.setActivationExponent(2)
    so.setUseMusclePhysiology(True)
    so.setConvergenceCriterion(1e-4)
    so.setMaxIterations(100)
    analyze = osim.AnalyzeTool()
    analyze.setName(name)
    analyze.setModelFilename(str(MODEL))
    analyze.setReplaceForceSet(False)
    forces = osim.ArrayStr()
    forces.append(str(ACTUATORS))
    analyze.setForceSetFiles(forces)
    analyze.setCoordinatesFileName(str(out / f"{name}_ik.mot"))
    analyze.setExternalLoadsFileName(str(GRF_XML))
    analyze.setLowpassCutoffFrequency(6.0)
    analyze.setInitialTime(t0)
    analyze.setFinalTime(t1)
    analyze.getAnalysisSet().cloneAndAppend(so)
    analyze.setResultsDir(str(out))
    setup = out / f"{name}_setup_SO.xml"
    analyze.printToXML(str(setup))
    so_tool = osim.AnalyzeTool(str(setup))  # loads the model and its reserve actuators from the setup
    t = time.perf_counter()
    so_tool.run()
    solve["so"] = time.perf_counter() - t

    # The time inside the tools' run() calls (what Sinew's manifests record per stage).
    row = {"trial": name, **{f"seconds_{k}": v for k, v in solve.items()}}
    labels, tau = read_sto(out / f"{name}_id.sto")
    row.update({f"peak_{l}": float(np.max(np.abs(tau[:, k]))) for k, l in enumerate(labels)})
    muscles = {model.getMuscles().get(i).getName() for i in range(model.getMuscles().getSize())}
    labels, force = read_sto(out / f"{name}_StaticOptimization_force.sto")
    row.update({f"rms_{l}": float(np.sqrt(np.mean(force[:, k] ** 2))) for k, l in enumerate(labels) if l in muscles})
    return row


def run_folder(folder) -> pd.DataFrame:
    with tempfile.TemporaryDirectory() as tmp:
        rows = [one_trial(trc, Path(tmp)) for trc in sorted(Path(folder).glob("*.trc"))]
    return pd.DataFrame(rows).set_index("trial")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", help="folder of .trc trials")
    ap.add_argument("--csv", help="write the table here")
    a = ap.parse_args()
    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    t0 = time.perf_counter()
    df = run_folder(a.folder)
    if a.csv:
        df.to_csv(a.csv)
    print(df.iloc[:, :6].to_string())
    print(f"{len(df)} trials in {time.perf_counter() - t0:.2f} s")


if __name__ == "__main__":
    main()
