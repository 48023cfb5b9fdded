#!/usr/bin/env bash
# Analyses benchmark: `sinew analyze --setup` against OpenSim 4.6's
# AnalyzeTool on the same setups, in the same run: the gait2392 JointReaction
# (19 reactions on SO forces) and the gait2392 analyses (Kinematics,
# MuscleAnalysis of 92 muscles, BodyKinematics, 2 × PointKinematics), each
# on the window of OpenSim's reference run (0.7-0.9 s: 21 and 13 frames) and
# over the whole trial (tools/bench/setups/*_trial.xml: 150 and 211 frames).
#
#   cargo build --release
#   OSIM_PY=/work/osimvenv/bin/python bash tools/bench/analyses.sh [REPEATS] [OSIM_REPEATS]
#
# Per setup, for Sinew (REPEATS processes, default 31; tools/bench/proc_time.py)
# and OpenSim (OSIM_REPEATS fresh Python processes, default 5;
# tools/opensim_ref/bench_setup_opensim.py), both timed the same way:
#   * solve: the analyses alone (Sinew's in-process time of the run after
#     loading, which includes the coordinate splines; OpenSim's tool.run()
#     with the model already loaded);
#   * whole process: wall time (median and best) and CPU time (user + system,
#     all threads, getrusage of the child), each run writing into a new
#     folder (as each OpenSim run does);
# and the ratios OpenSim / Sinew. On a machine shared with other work the
# wall-time medians move with the load (the load average is printed); the
# best times and the CPU times move less.
set -euo pipefail
cd "$(dirname "$0")/../.."
R="${1:-31}"
OR="${2:-5}"
BIN="${CARGO_TARGET_DIR:-target}/release/sinew"
D="$(mktemp -d)"
trap 'rm -rf "$D"' EXIT
json() { python3 -c "import json,sys; d=json.loads(sys.stdin.read()); print(d['$1'])"; }
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
for setup in tests/data/analyses/gait2392/jointreaction/setup.xml tests/data/analyses/gait2392/analyses/setup.xml \
             tools/bench/setups/gait2392_jointreaction_trial.xml tools/bench/setups/gait2392_analyses_trial.xml; do
  python3 tools/bench/proc_time.py "$R" --fresh "$D/out" "$BIN" analyze --setup "$setup" --out-dir "$D/out" > "$D/sinew.json" 2> "$D/log.txt"
  sed -i 's/^JSON //' "$D/sinew.json"
  frames=$(grep -oE "on [0-9]+ frames" "$D/log.txt" | grep -oE "[0-9]+")
  # Solve times of REPEATS in-process runs (the same work, timed by the CLI).
  : > "$D/runs.txt"
  for i in $(seq 1 "$R"); do
    "$BIN" analyze --setup "$setup" --out-dir "$D/out" 2>&1 | grep -oE "frames in [0-9.]+ s" | grep -oE "[0-9.]+" >> "$D/runs.txt"
  done
  srun=$(sort -g "$D/runs.txt" | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}')
  srun_min=$(sort -g "$D/runs.txt" | head -1)
  swall=$(json median_wall_s < "$D/sinew.json"); swall_min=$(json min_wall_s < "$D/sinew.json"); scpu=$(json median_cpu_s < "$D/sinew.json")
  printf 'Sinew %s: %s frames; solve median %.5f s (best %.5f); process wall median %.4f s (best %.4f), CPU median %.4f s; %s runs\n' \
    "$setup" "$frames" "$srun" "$srun_min" "$swall" "$swall_min" "$scpu" "$R"
  if [ -n "${OSIM_PY:-}" ]; then
    out=$("$OSIM_PY" tools/opensim_ref/bench_setup_opensim.py "$setup" "$OR")
    echo "$out" | grep -v '^JSON'
    echo "$out" | grep '^JSON' | sed 's/^JSON //' > "$D/osim.json"
    orun=$(json median_run_s < "$D/osim.json"); orun_min=$(json min_run_s < "$D/osim.json")
    owall=$(json median_process_s < "$D/osim.json"); owall_min=$(json min_process_s < "$D/osim.json"); ocpu=$(json median_process_cpu_s < "$D/osim.json")
    printf 'ratio (OpenSim / Sinew): solve %.0f× (medians; %.0f× best/best); whole process wall %.0f× (medians; %.0f× best/best), CPU %.0f×\n' \
      "$(echo "$orun / $srun" | bc -l)" "$(echo "$orun_min / $srun_min" | bc -l)" "$(echo "$owall / $swall" | bc -l)" "$(echo "$owall_min / $swall_min" | bc -l)" "$(echo "$ocpu / $scpu" | bc -l)"
  fi
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
