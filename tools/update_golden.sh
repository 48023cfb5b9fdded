#!/usr/bin/env bash
# Regenerate the committed reference files the tests compare with: insta
# snapshots and the files the tests rewrite themselves when
# SINEW_UPDATE_GOLDEN=1. Arguments go to `cargo test` (default: the whole
# workspace), e.g.
#
#   tools/update_golden.sh                     # every crate
#   tools/update_golden.sh -p sinew-dh         # one crate
#
# Without SINEW_UPDATE_GOLDEN=1 no test writes into the repository
# (.config/insta.yaml turns off insta's own `.snap.new` files). Review the
# result with `git diff` before committing it.
set -euo pipefail
cd "$(dirname "$0")/.."
export SINEW_UPDATE_GOLDEN=1
# insta reads INSTA_UPDATE, not SINEW_UPDATE_GOLDEN.
export INSTA_UPDATE=always
if [ $# -eq 0 ]; then
    set -- --workspace
fi
cargo test "$@"
