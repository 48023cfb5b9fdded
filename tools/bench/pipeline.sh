#!/usr/bin/env bash
# Pipeline benchmark: N copies of the gait10dof18musc walking trial (models/,
# motions/) through IK -> ID -> SO with `sinew run` on 1 and 2 threads (worker
# processes and --in-process), wall time and peak memory (GNU time and the
# process tree), beside OpenSim 4.6 from Python
# (tools/opensim_ref/bench_pipeline_opensim.py) when OSIM_PY names a venv
# with `opensim`. The batch part of tools/bench/run.py, printed as Markdown.
#
#   cargo build --release
#   OSIM_PY=/work/osimvenv/bin/python bash tools/bench/pipeline.sh 32 [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/../.."
N="${1:-32}"
R="${2:-1}"
osim=(--no-opensim)
[ -n "${OSIM_PY:-}" ] && osim=(--osim-py "$OSIM_PY")
exec python3 tools/bench/run.py --only batch --trials "$N" --repeats "$R" --slow-repeats 1 "${osim[@]}" --out -
