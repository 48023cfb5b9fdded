"""OpenSim 4.6's static optimisation of the gait2392 walk with a tightened
convergence criterion, then OpenSim's JointReaction on those forces: the
reference for Sinew's SO -> JointReaction chain (tests/it/analyses_golden.rs).

    /work/osimvenv/bin/python tools/opensim_ref/jr_tight_so_ref.py [CRITERION] [MAX_ITERATIONS]

Defaults 1e-5 and 1000. Inputs are the repository's copies: the SO setup
tests/data/so/gait2392/setup_SO.xml (model, residuals, external loads,
1 kHz kinematics) and the JointReaction setup
tests/data/analyses/gait2392/jointreaction/setup.xml (19 reactions). Both
run over 0.7-0.9 s; SO records every 10th row (the 21 rows the
JointReaction records), with `optimizer_convergence_criterion` CRITERION
and `optimizer_max_iterations` MAX_ITERATIONS. Everything else is as in
the setups.

Writes tests/data/analyses/gait2392/jointreaction/so_tol_<CRITERION>/:
  subject01_StaticOptimization_force.sto  OpenSim's SO forces (21 rows)
  subject01_JointReaction_ReactionLoads.sto  OpenSim's JointReaction on them
  so_status.csv  per frame: time, converged (OpenSim's "could not find a
                 solution" warning absent), performance and constraint
                 violation as OpenSim logs them, the IPOPT message.

OpenSim runs in a temporary folder (no opensim.log in the repository).
Measured with OpenSim 4.6: 1e-5 converges at 19 of 21 frames (restoration
failure at 0.70 and 0.72 s); 1e-6 and 1e-8 fail (restoration failure) at
nearly every frame, so 1e-5 is the tightest usable criterion.
"""
import os
import re
import shutil
import sys
import tempfile

import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SO = os.path.join(ROOT, "tests/data/so/gait2392")
JR = os.path.join(ROOT, "tests/data/analyses/gait2392/jointreaction")

crit = sys.argv[1] if len(sys.argv) > 1 else "1e-5"
iters = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
out = os.path.join(JR, f"so_tol_{crit}")
os.makedirs(out, exist_ok=True)
tmp = tempfile.mkdtemp()
os.chdir(tmp)
osim.Logger.removeFileSink()
log_path = os.path.join(tmp, "log.txt")
osim.Logger.addFileSink(log_path)
osim.Logger.setLevelString("info")


def sub(text, old, new):
    if old not in text:
        raise SystemExit(f"setup text '{old}' not found")
    return text.replace(old, new)


# 1. Static optimisation.
t = open(os.path.join(SO, "setup_SO.xml")).read()
t = sub(t, "../../models/gait2392_so/", os.path.join(ROOT, "tests/data/models/gait2392_so") + "/")
for f in ["gait2392_SO_weak_Residual_Actuators.xml", "foot_floor_loads.xml", "subject01_walk1_Kinematics.sto"]:
    t = sub(t, f"> {f} <", f"> {os.path.join(SO, f)} <")
t = sub(t, "<results_directory> out </results_directory>", f"<results_directory> {tmp} </results_directory>")
t = sub(t, "<initial_time> 0.5 </initial_time>", "<initial_time> 0.7 </initial_time>")
t = sub(t, "<final_time> 1.9990000000000001 </final_time>", "<final_time> 0.9 </final_time>")
t = sub(t, "<step_interval>1</step_interval>", "<step_interval>10</step_interval>")
t = sub(
    t,
    "<optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>",
    f"<optimizer_convergence_criterion>{crit}</optimizer_convergence_criterion><optimizer_max_iterations>{iters}</optimizer_max_iterations>",
)
open(os.path.join(tmp, "so_setup.xml"), "w").write(t)
osim.AnalyzeTool(os.path.join(tmp, "so_setup.xml")).run()
forces = os.path.join(tmp, "subject01_StaticOptimization_force.sto")
shutil.copy(forces, os.path.join(out, "subject01_StaticOptimization_force.sto"))

# Per-frame status from OpenSim's log.
status = {}
pending = None
for line in open(log_path):
    m = re.search(r"Optimizer failed: (.*)$", line)
    if m:
        pending = m.group(1).strip()
    m = re.search(r"could not find a solution at time = ([0-9]+(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?)", line)
    if m:
        status[float(m.group(1))] = pending or "failed"
        pending = None
rows = []
for line in open(log_path):
    m = re.search(r"time = ([0-9.eE+-]+) Performance = ([0-9.eE+-]+) Constraint violation = ([0-9.eE+-]+)", line)
    if m:
        tt = float(m.group(1))
        rows.append((tt, tt not in status, m.group(2), m.group(3), status.get(tt, "converged")))
with open(os.path.join(out, "so_status.csv"), "w") as f:
    f.write(f"# OpenSim 4.6 StaticOptimization, optimizer_convergence_criterion {crit}, optimizer_max_iterations {iters}\n")
    f.write("time_s,converged,performance,constraint_violation,message\n")
    for r in rows:
        f.write(f"{r[0]},{str(r[1]).lower()},{r[2]},{r[3]},{r[4]}\n")

# 2. JointReaction on those forces.
j = open(os.path.join(JR, "setup.xml")).read()
j = sub(j, "../../../models/gait2392_so/", os.path.join(ROOT, "tests/data/models/gait2392_so") + "/")
j = sub(j, "../../../so/gait2392/", SO + "/")  # residuals, loads, kinematics
j = sub(j, f"<forces_file>{SO}/subject01_StaticOptimization_force.sto</forces_file>", f"<forces_file>{forces}</forces_file>")
j = sub(j, "<results_directory>.</results_directory>", f"<results_directory>{tmp}</results_directory>")
open(os.path.join(tmp, "jr_setup.xml"), "w").write(j)
osim.AnalyzeTool(os.path.join(tmp, "jr_setup.xml")).run()
shutil.copy(os.path.join(tmp, "subject01_JointReaction_ReactionLoads.sto"), os.path.join(out, "subject01_JointReaction_ReactionLoads.sto"))
conv = sum(1 for r in rows if r[1])
print(f"criterion {crit}: SO converged at {conv} of {len(rows)} frames; outputs in {os.path.relpath(out, ROOT)}")
os.chdir(ROOT)
shutil.rmtree(tmp, ignore_errors=True)
