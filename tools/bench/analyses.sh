#!/usr/bin/env bash
# Analyses benchmark: `sinew analyze --setup` against OpenSim 4.6's
# AnalyzeTool on the same setups, in the same run, Sinew's and OpenSim's
# processes interleaved (see tools/bench/analyses.py, which this runs).
#
#   cargo build --release
#   OSIM_PY=/work/osimvenv/bin/python bash tools/bench/analyses.sh [REPEATS] [OSIM_REPEATS]
set -euo pipefail
cd "$(dirname "$0")/../.."
exec python3 tools/bench/analyses.py "$@"
