"""OpenSim 4.6 static optimisation of the gait10dof18musc walk carrying a
20 kg payload welded to the torso, given the loaded ground reactions Sinew's
study ID applied (measured plus the payload's estimated share):

    /work/osimvenv/bin/python tools/opensim_ref/loaded_so_ref.py

Inputs (all in the repository):
* ``tests/data/models/gait10dof18musc/subject01.osim`` plus a body
  ``payload`` (20 kg, centre of mass (-0.15, 0.25, 0) m in the torso frame,
  principal inertia (0.25, 0.15, 0.3) kg m^2) welded to ``torso``, as a
  study's ``payloads`` entry models it;
* ``tests/data/id/gait10dof18musc/subject01_walk_IK_os46.mot`` (coordinates,
  6 Hz low-pass, 0-2.5 s) and ``tests/data/so/gait10dof18musc/
  gait10dof_Reserve_Actuators.xml`` (reserves);
* ``tests/data/so/loaded/walk_loaded_grf.{mot,xml}``, written by the study
  run of ``tests/it/study_consistency.rs`` with ``SINEW_UPDATE_GOLDEN=1``.

Writes ``tests/data/so/loaded/opensim46_loaded_{activation,force}.sto``.
Runs in a temporary folder, so no opensim.log lands in the repository.
"""
import os, shutil, tempfile
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
D = os.path.join(ROOT, "tests", "data")
OUT = os.path.join(D, "so", "loaded")
PAYLOAD = {"body": "torso", "mass": 20.0, "com": [-0.15, 0.25, 0.0], "inertia": [0.25, 0.15, 0.3]}

osim.Logger.setLevelString("error")
try:
    osim.Logger.removeFileSink()
except Exception:
    pass
tmp = tempfile.mkdtemp()
os.chdir(tmp)

m = osim.Model(os.path.join(D, "models", "gait10dof18musc", "subject01.osim"))
torso = m.getBodySet().get(PAYLOAD["body"])
i = PAYLOAD["inertia"]
b = osim.Body("payload", PAYLOAD["mass"], osim.Vec3(*PAYLOAD["com"]), osim.Inertia(i[0], i[1], i[2]))
m.addBody(b)
m.addJoint(osim.WeldJoint("payload_weld", torso, osim.Vec3(0), osim.Vec3(0), b, osim.Vec3(0), osim.Vec3(0)))
m.finalizeConnections()
model_file = os.path.join(tmp, "subject01_payload.osim")
m.printToXML(model_file)

for f in ["walk_loaded_grf.mot", "walk_loaded_grf.xml"]:
    shutil.copy(os.path.join(OUT, f), os.path.join(tmp, f))
reserves = os.path.join(D, "so", "gait10dof18musc", "gait10dof_Reserve_Actuators.xml")
coords = os.path.join(D, "id", "gait10dof18musc", "subject01_walk_IK_os46.mot")
setup = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
	<AnalyzeTool name="walk_loaded">
		<model_file>{model_file}</model_file>
		<replace_force_set>false</replace_force_set>
		<force_set_files>{reserves}</force_set_files>
		<results_directory>{tmp}</results_directory>
		<output_precision>16</output_precision>
		<initial_time>0</initial_time>
		<final_time>2.5</final_time>
		<solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
		<AnalysisSet name="Analyses">
			<objects>
				<StaticOptimization name="StaticOptimization">
					<on>true</on>
					<step_interval>1</step_interval>
					<in_degrees>true</in_degrees>
					<use_model_force_set>true</use_model_force_set>
					<activation_exponent>2</activation_exponent>
					<use_muscle_physiology>true</use_muscle_physiology>
					<optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
					<optimizer_max_iterations>100</optimizer_max_iterations>
				</StaticOptimization>
			</objects>
			<groups />
		</AnalysisSet>
		<ControllerSet name="Controllers"><objects /><groups /></ControllerSet>
		<external_loads_file>{os.path.join(tmp, "walk_loaded_grf.xml")}</external_loads_file>
		<coordinates_file>{coords}</coordinates_file>
		<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
	</AnalyzeTool>
</OpenSimDocument>
"""
sp = os.path.join(tmp, "setup_SO_loaded.xml")
open(sp, "w").write(setup)
osim.AnalyzeTool(sp).run()
for kind in ["activation", "force"]:
    src = os.path.join(tmp, f"walk_loaded_StaticOptimization_{kind}.sto")
    shutil.copy(src, os.path.join(OUT, f"opensim46_loaded_{kind}.sto"))
    print("wrote", os.path.join(OUT, f"opensim46_loaded_{kind}.sto"))
os.chdir(ROOT)
shutil.rmtree(tmp, ignore_errors=True)
