"""OpenSim 4.6 inverse dynamics of tests/data/c3d/Qualisys.c3d (pyomeca/ezc3d,
MIT) on tests/data/c3d/qualisys_free_feet.osim, the reference of the C3D
study test (tests/it/study_c3d.rs).

Input: the folder of a study job that ran IK and ID on the C3D trial
(`c3d = "Qualisys.c3d"`, `lab_to_opensim = "x:-90"`, plate 1 on calcn_l,
plate 2 on calcn_r, `lowpass_hz = 6`), which holds the files its stages
read: `<trial>_ik.mot` (the coordinates), `<trial>_grf.mot` and
`<trial>_grf.xml` (the plates' ground reactions and the ExternalLoads
applying them; what `sinew c3d convert --rotate x:-90` writes, with the
bodies set).

Writes into tests/data/c3d/:

* `qualisys_free_feet_ik.mot`: the job's IK coordinates, copied (the input
  of the reference, so the test does not depend on IK);
* `opensim46_ID_qualisys_free_feet_6Hz.sto`: `InverseDynamicsTool.run()` on
  those coordinates with the job's ExternalLoads, coordinates low-passed at
  6 Hz, 17 significant digits.

Usage:

    sinew run STUDY.toml      # the job described above, e.g. trial "walk"
    /work/osimvenv/bin/python tools/opensim_ref/c3d_study_id_ref.py outputs/STUDY/walk walk
"""

import os
import shutil
import sys
import tempfile

import opensim as osim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MODEL = os.path.join(REPO, "tests/data/c3d/qualisys_free_feet.osim")
OUT = os.path.join(REPO, "tests/data/c3d")


def write_sto(path, table, name="Inverse Dynamics Generalized Forces"):
    labels = list(table.getColumnLabels())
    times = list(table.getIndependentColumn())
    data = table.getMatrix().to_numpy()
    with open(path, "w") as f:
        f.write(f"{name}\nversion=1\nnRows={len(times)}\nnColumns={len(labels) + 1}\ninDegrees=no\nendheader\n")
        f.write("\t".join(["time"] + labels) + "\n")
        for i, t in enumerate(times):
            f.write("\t".join(f"{v:.17g}" for v in [t] + list(data[i])) + "\n")


def main(job_dir, trial):
    osim.Logger.removeFileSink()
    coords = os.path.join(OUT, "qualisys_free_feet_ik.mot")
    shutil.copyfile(os.path.join(job_dir, f"{trial}_ik.mot"), coords)
    loads = os.path.abspath(os.path.join(job_dir, f"{trial}_grf.xml"))
    times = osim.TimeSeriesTable(coords).getIndependentColumn()
    with tempfile.TemporaryDirectory() as tmp:
        setup = os.path.join(tmp, "setup.xml")
        with open(setup, "w") as f:
            f.write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
  <InverseDynamicsTool name="ref">
    <model_file>{MODEL}</model_file>
    <results_directory>{tmp}</results_directory>
    <time_range>{times[0]} {times[-1]}</time_range>
    <forces_to_exclude>Muscles</forces_to_exclude>
    <external_loads_file>{loads}</external_loads_file>
    <coordinates_file>{coords}</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
    <output_gen_force_file>id.sto</output_gen_force_file>
  </InverseDynamicsTool>
</OpenSimDocument>
""")
        tool = osim.InverseDynamicsTool(setup)
        if not tool.run():
            raise RuntimeError("InverseDynamicsTool failed")
        table = osim.TimeSeriesTable(os.path.join(tmp, "id.sto"))
    write_sto(os.path.join(OUT, "opensim46_ID_qualisys_free_feet_6Hz.sto"), table)
    print(f"{table.getNumRows()} rows, {table.getNumColumns()} columns")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
