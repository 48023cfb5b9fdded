"""OpenSim 4.6 doing the IK -> ID -> SO work of `sinew run studies/brunnstrom.toml`
from Python, as a user's batch script would (one process, the six movements one
after another), for comparison with `sinew run` on the same data.

    /work/osimvenv/bin/python tools/opensim_ref/bench_brunnstrom_opensim.py [--keep DIR]

Uses the repository's copies: models/das3_simplified.osim, the reserves
models/das3_simplified_reserves.xml (appended to the model's force set) and the
marker files motions/brunnstrom/<movement>.trc. Setups with absolute paths are
written into a temporary folder per movement (nothing is written into the
repository): IK with every model marker at weight 1 over the whole time range
of the .trc, ID and SO (activation exponent 2, muscle physiology on) on the IK
coordinates low-pass filtered at 6 Hz, no external loads, as in
tests/data/das3/setup_{ID,SO}.xml. Each stage is timed around the tool's
construction from its setup and run(). Prints per-stage wall time and the
number of frames written per stage for each movement, then per-stage and
total wall time over the six (the total also counts writing the setups) and
frames per second (SO frames / total), and a last line `JSON {...}` with the
same numbers for tools/bench/run.py. `sinew run` also does the mechanism
stage, plots and reports, which this script does not.
"""
import argparse, json, os, re, shutil, tempfile, time
import opensim as osim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
MOVEMENTS = ["elbow_flexion", "horizontal_abduction_adduction", "vertical_abduction_adduction",
             "flexion_extension", "shoulder_rotation", "elbow_rotation"]


def trc_time_range(path):
    """First and last time of a .trc (data rows start after the 5 header lines)."""
    times = []
    with open(path) as f:
        for i, line in enumerate(f):
            if i < 5:
                continue
            cols = line.split("\t")
            if len(cols) > 1 and cols[1].strip():
                times.append(float(cols[1]))
    return times[0], times[-1]


def data_rows(path):
    """Number of data rows of a .mot/.sto (lines after `endheader` and the column labels)."""
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    return sum(1 for l in lines[k + 2:] if l.strip())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--keep", help="write each movement's results under DIR/<movement> and keep them")
    a = ap.parse_args()
    osim.Logger.setLevelString("error")
    try:
        osim.Logger.removeFileSink()
    except Exception:
        pass
    model = os.path.join(ROOT, "models/das3_simplified.osim")
    reserves = os.path.join(ROOT, "models/das3_simplified_reserves.xml")
    # Marker names for the IK task set (read once, outside the timing).
    m = osim.Model(model)
    markers = [m.getMarkerSet().get(i).getName() for i in range(m.getMarkerSet().getSize())]
    del m
    tasks = "".join(f'<IKMarkerTask name="{n}"><apply>true</apply><weight>1</weight></IKMarkerTask>'
                    for n in markers)
    totals = {"ik": 0.0, "id": 0.0, "so": 0.0}
    nframes = {"ik": 0, "id": 0, "so": 0}
    t_all = time.perf_counter()
    for name in MOVEMENTS:
        trc = os.path.join(ROOT, f"motions/brunnstrom/{name}.trc")
        t0, t1 = trc_time_range(trc)
        if a.keep:
            d = os.path.abspath(os.path.join(a.keep, name))
            os.makedirs(d, exist_ok=True)
        else:
            d = tempfile.mkdtemp(prefix="osim_brunnstrom_")
        open(f"{d}/ik.xml", "w").write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><InverseKinematicsTool name="{name}">
<model_file>{model}</model_file><constraint_weight>Inf</constraint_weight><accuracy>1e-05</accuracy>
<IKTaskSet><objects>{tasks}</objects></IKTaskSet>
<marker_file>{trc}</marker_file><coordinate_file>Unassigned</coordinate_file><time_range>{t0!r} {t1!r}</time_range>
<results_directory>{d}</results_directory><report_errors>true</report_errors>
<output_motion_file>{d}/{name}_ik.mot</output_motion_file><report_marker_locations>false</report_marker_locations>
</InverseKinematicsTool></OpenSimDocument>""")
        open(f"{d}/id.xml", "w").write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><InverseDynamicsTool name="{name}">
<model_file>{model}</model_file><results_directory>{d}</results_directory><time_range>{t0!r} {t1!r}</time_range>
<forces_to_exclude>Muscles</forces_to_exclude><external_loads_file></external_loads_file>
<coordinates_file>{d}/{name}_ik.mot</coordinates_file><coordinates_in_degrees>true</coordinates_in_degrees>
<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
<output_gen_force_file>{name}_id.sto</output_gen_force_file></InverseDynamicsTool></OpenSimDocument>""")
        open(f"{d}/so.xml", "w").write(f"""<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000"><AnalyzeTool name="{name}">
<model_file>{model}</model_file><replace_force_set>false</replace_force_set><force_set_files>{reserves}</force_set_files>
<results_directory>{d}</results_directory><initial_time>{t0!r}</initial_time><final_time>{t1!r}</final_time>
<AnalysisSet><objects><StaticOptimization name="StaticOptimization"><start_time>{t0!r}</start_time><end_time>{t1!r}</end_time>
<step_interval>1</step_interval><use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
<use_muscle_physiology>true</use_muscle_physiology><optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
<optimizer_max_iterations>100</optimizer_max_iterations></StaticOptimization></objects></AnalysisSet>
<external_loads_file></external_loads_file><coordinates_file>{d}/{name}_ik.mot</coordinates_file>
<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates></AnalyzeTool></OpenSimDocument>""")
        st = {}
        t = time.perf_counter(); osim.InverseKinematicsTool(f"{d}/ik.xml").run(); st["ik"] = time.perf_counter() - t
        t = time.perf_counter(); osim.InverseDynamicsTool(f"{d}/id.xml").run(); st["id"] = time.perf_counter() - t
        t = time.perf_counter(); osim.AnalyzeTool(f"{d}/so.xml").run(); st["so"] = time.perf_counter() - t
        outs = {"ik": f"{d}/{name}_ik.mot", "id": f"{d}/{name}_id.sto",
                "so": f"{d}/{name}_StaticOptimization_force.sto"}
        for k, p in outs.items():
            assert os.path.exists(p), (p, os.listdir(d))
        fr = {k: data_rows(p) for k, p in outs.items()}
        for k in totals:
            totals[k] += st[k]
            nframes[k] += fr[k]
        if not a.keep:
            shutil.rmtree(d, ignore_errors=True)
        print(f"{name}: IK {st['ik']:.2f} s ({fr['ik']} frames), ID {st['id']:.2f} s ({fr['id']} frames), "
              f"SO {st['so']:.2f} s ({fr['so']} frames); {time.perf_counter()-t_all:.1f} s so far", flush=True)
    total = time.perf_counter() - t_all
    print(f"OpenSim {osim.GetVersion()}, {len(MOVEMENTS)} Brunnstrom movements IK->ID->SO: total {total:.2f} s "
          f"(IK {totals['ik']:.2f} s, ID {totals['id']:.2f} s, SO {totals['so']:.2f} s); "
          f"frames IK {nframes['ik']}, ID {nframes['id']}, SO {nframes['so']}; "
          f"{nframes['so']/total:.1f} frames/s")
    print("JSON " + json.dumps({"movements": len(MOVEMENTS), "total_s": total, "stage_s": totals, "frames": nframes,
                                "opensim_version": osim.GetVersion()}))


if __name__ == "__main__":
    main()
