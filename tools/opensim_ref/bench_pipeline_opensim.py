"""OpenSim 4.6 doing N copies of the gait10dof18musc walking trial through
IK -> ID -> SO from Python, as a user's batch script would (one process,
trials one after another), for comparison with `sinew run` on the same data
(tools/bench/pipeline.sh).

    /work/osimvenv/bin/python tools/opensim_ref/bench_pipeline_opensim.py --trials 32

Uses the repository's copies: models/, motions/ and the setups under
tests/data/{ik,id,so}/gait10dof18musc/ (paths rewritten into a temporary
folder per trial). Prints per-stage and total wall time, the frames each
stage wrote, and a last line `JSON {...}` with the same numbers for
tools/bench/run.py.
"""
import argparse, json, os, re, shutil, tempfile, time
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

def data_rows(path):
    """Number of data rows of a .mot/.sto (lines after `endheader` and the column labels)."""
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    return sum(1 for l in lines[k + 2:] if l.strip())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=32)
    a = ap.parse_args()
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    model = os.path.join(ROOT, "models/gait10dof18musc_subject01.osim")
    trc = os.path.join(ROOT, "motions/subject01_walk.trc")
    grf_xml = os.path.join(ROOT, "motions/subject01_walk_grf.xml")
    reserves = os.path.join(ROOT, "models/gait10dof18musc_reserves.xml")
    ik_setup = os.path.join(ROOT, "motions/subject01_walk_Setup_IK.xml")
    ik_text = open(ik_setup).read()
    totals = {"ik": 0.0, "id": 0.0, "so": 0.0}
    nframes = {"ik": 0, "id": 0, "so": 0}
    t_all = time.perf_counter()
    for k in range(a.trials):
        d = tempfile.mkdtemp(prefix="osim_bench_")
        # Setups with absolute paths into this trial's folder.
        t_ik = re.sub(r"<model_file>.*?</model_file>", f"<model_file>{model}</model_file>", ik_text)
        t_ik = re.sub(r"<marker_file>.*?</marker_file>", f"<marker_file>{trc}</marker_file>", t_ik)
        t_ik = re.sub(r"<results_directory>.*?</results_directory>", f"<results_directory>{d}</results_directory>", t_ik)
        t_ik = re.sub(r"<output_motion_file>.*?</output_motion_file>", f"<output_motion_file>{d}/ik.mot</output_motion_file>", t_ik)
        open(f"{d}/ik.xml", "w").write(t_ik)
        open(f"{d}/id.xml", "w").write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="30000"><InverseDynamicsTool name="walk">
<model_file>{model}</model_file><results_directory>{d}</results_directory><time_range>0 2.5</time_range>
<forces_to_exclude>Muscles</forces_to_exclude><external_loads_file>{grf_xml}</external_loads_file>
<coordinates_file>{d}/ik.mot</coordinates_file><lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
<output_gen_force_file>id.sto</output_gen_force_file></InverseDynamicsTool></OpenSimDocument>""")
        open(f"{d}/so.xml", "w").write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="30000"><AnalyzeTool name="walk">
<model_file>{model}</model_file><replace_force_set>false</replace_force_set><force_set_files>{reserves}</force_set_files>
<results_directory>{d}</results_directory><initial_time>0</initial_time><final_time>2.5</final_time>
<AnalysisSet><objects><StaticOptimization name="StaticOptimization"><start_time>0</start_time><end_time>2.5</end_time>
<step_interval>1</step_interval><use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
<use_muscle_physiology>true</use_muscle_physiology><optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
<optimizer_max_iterations>100</optimizer_max_iterations></StaticOptimization></objects></AnalysisSet>
<external_loads_file>{grf_xml}</external_loads_file><coordinates_file>{d}/ik.mot</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates></AnalyzeTool></OpenSimDocument>""")
        t = time.perf_counter(); osim.InverseKinematicsTool(f"{d}/ik.xml").run(); totals["ik"] += time.perf_counter() - t
        t = time.perf_counter(); osim.InverseDynamicsTool(f"{d}/id.xml").run(); totals["id"] += time.perf_counter() - t
        t = time.perf_counter(); osim.AnalyzeTool(f"{d}/so.xml").run(); totals["so"] += time.perf_counter() - t
        outs = {"ik": f"{d}/ik.mot", "id": f"{d}/id.sto", "so": f"{d}/walk_StaticOptimization_force.sto"}
        for st, p in outs.items():
            assert os.path.exists(p), (p, os.listdir(d))
            nframes[st] += data_rows(p)
        shutil.rmtree(d, ignore_errors=True)
        print(f"trial {k+1}/{a.trials} done, {time.perf_counter()-t_all:.1f} s", flush=True)
    total = time.perf_counter() - t_all
    print(f"OpenSim 4.6, {a.trials} trials IK->ID->SO: total {total:.2f} s "
          f"(IK {totals['ik']:.2f} s, ID {totals['id']:.2f} s, SO {totals['so']:.2f} s); "
          f"{total/a.trials:.3f} s per trial; frames IK {nframes['ik']}, ID {nframes['id']}, SO {nframes['so']}")
    print("JSON " + json.dumps({"trials": a.trials, "total_s": total, "stage_s": totals, "frames": nframes,
                                "opensim_version": osim.GetVersion()}))

if __name__ == "__main__":
    main()
