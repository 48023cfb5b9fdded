#!/usr/bin/env bash
# Analyses benchmark: `sinew analyze --setup` against OpenSim 4.6's
# AnalyzeTool on the same setups, in the same run: the gait2392 JointReaction
# (19 reactions, 21 frames of a 1500-row trial) and the gait2392 analyses
# (Kinematics, MuscleAnalysis of 92 muscles, BodyKinematics, 2 ×
# PointKinematics, 13 frames).
#
#   cargo build --release
#   OSIM_PY=/work/osimvenv/bin/python bash tools/bench/analyses.sh [REPEATS]
#
# Prints per setup Sinew's in-process analysis time (the run after loading,
# as OpenSim's tool.run()) and whole-process wall time, OpenSim's, and the
# ratios.
set -euo pipefail
cd "$(dirname "$0")/../.."
R="${1:-5}"
BIN="${CARGO_TARGET_DIR:-target}/release/sinew"
D="$(mktemp -d)"
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
for setup in tests/data/analyses/gait2392/jointreaction/setup.xml tests/data/analyses/gait2392/analyses/setup.xml; do
  : > "$D/run.txt"; : > "$D/proc.txt"
  for i in $(seq 1 "$R"); do
    s=$(date +%s.%N)
    "$BIN" analyze --setup "$setup" --out-dir "$D/out" > "$D/log.txt" 2>&1 || { cat "$D/log.txt"; exit 1; }
    e=$(date +%s.%N)
    echo "$e - $s" | bc -l >> "$D/proc.txt"
    grep -oE "frames in [0-9.]+ s" "$D/log.txt" | grep -oE "[0-9.]+" >> "$D/run.txt"
    frames=$(grep -oE "on [0-9]+ frames" "$D/log.txt" | grep -oE "[0-9]+")
  done
  srun=$(median < "$D/run.txt"); sproc=$(median < "$D/proc.txt")
  printf 'Sinew %s: analysis %s s, process %s s (medians of %s), %s frames (%.0f frames/s)\n' "$setup" "$srun" "$sproc" "$R" "$frames" "$(echo "$frames / $srun" | bc -l)"
  if [ -n "${OSIM_PY:-}" ]; then
    out=$("$OSIM_PY" tools/opensim_ref/bench_setup_opensim.py "$setup" 3)
    echo "$out" | grep -v '^JSON'
    orun=$(echo "$out" | grep '^JSON' | sed 's/^JSON //' | python3 -c 'import json,sys; print(json.load(sys.stdin)["median_run_s"])')
    oproc=$(echo "$out" | grep '^JSON' | sed 's/^JSON //' | python3 -c 'import json,sys; print(json.load(sys.stdin)["median_process_s"])')
    printf 'ratio (OpenSim / Sinew): tool.run %.0f×, whole process %.0f×\n' "$(echo "$orun / $srun" | bc -l)" "$(echo "$oproc / $sproc" | bc -l)"
  fi
done
rm -rf "$D"
