#!/usr/bin/env python3
"""OpenSim 4.6 static optimisation of the ankle-spring case run to convergence.

Writes ``tests/data/so/spring/opensim46_tol1e-8_StaticOptimization_{activation,force}.sto``
(run from the repository root)::

    /work/osimvenv/bin/python tools/opensim_ref/so_spring_ref.py

The committed setup ``tests/data/so/spring/setup_SO.xml`` (opensim-core's
``staticoptimization_spring_Setup.xml``: 0.5-1.3 s, GRF, weak actuators) with
``step_interval`` 10, as opensim-core's reference was made, and
``optimizer_convergence_criterion`` 1e-8 instead of 1e-4. opensim-core's
reference (tolerance 1e-4) lies 4.9 N RMS (tib_ant_l) from this run; the run
to 1e-6 lies 1.1 N from it. IPOPT reports "Restoration failed" at most frames
of the tight runs, so ``tests/it/so_golden.rs`` also checks that Sinew's cost is
never above OpenSim's. The outputs are OpenSim's files, copied verbatim.
"""
import os
import re
import shutil
import tempfile

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CASE = os.path.join(ROOT, "tests", "data", "so", "spring")
MODEL = os.path.join(ROOT, "tests", "data", "models", "gait10dof18musc_spring_so", "subject01_adjusted_spring.osim")
NAME = "walk_subject01_ankle_spring"


def main():
    osim.Logger.removeFileSink()
    with tempfile.TemporaryDirectory() as tmp:
        for f in ("externalForces.xml", "gait10dof_Actuators_weak.xml", "subject01_walk1_grf_0.3-1.5s.mot", "walk_subject01_Kinematics_q.sto"):
            shutil.copy(os.path.join(CASE, f), tmp)
        shutil.copy(MODEL, tmp)
        s = open(os.path.join(CASE, "setup_SO.xml")).read()
        s = re.sub(r"<model_file>[^<]*</model_file>", "<model_file>subject01_adjusted_spring.osim</model_file>", s)
        s = re.sub(r"<results_directory>[^<]*</results_directory>", "<results_directory>out</results_directory>", s)
        s = re.sub(r"<step_interval>[^<]*</step_interval>", "<step_interval>10</step_interval>", s)
        s = re.sub(r"<optimizer_convergence_criterion>[^<]*</optimizer_convergence_criterion>",
                   "<optimizer_convergence_criterion>1e-8</optimizer_convergence_criterion>", s)
        setup = os.path.join(tmp, "setup_SO_tol1e-8.xml")
        open(setup, "w").write(s)
        cwd = os.getcwd()
        os.chdir(tmp)
        try:
            osim.AnalyzeTool(setup).run()
        finally:
            os.chdir(cwd)
        for kind in ("activation", "force"):
            src = os.path.join(tmp, "out", f"{NAME}_StaticOptimization_{kind}.sto")
            dst = os.path.join(CASE, f"opensim46_tol1e-8_StaticOptimization_{kind}.sto")
            shutil.copy(src, dst)
            print("wrote", dst)


if __name__ == "__main__":
    main()
