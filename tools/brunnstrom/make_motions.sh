#!/usr/bin/env bash
# Brunnstrom movements of Han, Feng & Zhu on models/das3_simplified.osim:
# ROM spec CSV -> .mot (`sinew motion`, 5 s, linear profile of the paper's
# Tables 4-5, 100 Hz) -> markers .trc (`sinew fk`, mm).
# Usage: tools/brunnstrom/make_motions.sh [path/to/sinew]
set -euo pipefail
cd "$(dirname "$0")/../.."
SINEW=${1:-target/debug/sinew}
for spec in motions/brunnstrom/*.csv; do
  base=${spec%.csv}
  "$SINEW" motion --model models/das3_simplified.osim --rom "$spec" --duration 5 --rate 100 --profile linear --out "$base.mot"
  "$SINEW" fk --model models/das3_simplified.osim --coordinates "$base.mot" --out "$base.trc" --units mm
done
