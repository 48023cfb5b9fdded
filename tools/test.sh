#!/usr/bin/env bash
# Every test of the project: the Rust workspace (cargo test), then the Python
# package (built into a virtual environment and run with pytest).
#
#   tools/test.sh            # from the repository root, on a fresh machine too
#   SINEW_UPDATE_GOLDEN=1 tools/test.sh   # and rewrite the reference files
#
# Needs the Rust toolchain and python3 with its venv module (Debian:
# python3-venv). The virtual environment lives in the build folder
# ($CARGO_TARGET_DIR, default target/) and is reused; SINEW_VENV overrides.
# The package is built in the dev profile so that it reuses what cargo test
# just compiled, and the Python tests compare with the same build of the
# command line (SINEW_BIN).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-$PWD/target}"
venv="${SINEW_VENV:-$target/pyvenv}"

# SINEW_UPDATE_GOLDEN=1 regenerates the committed reference files
# (tools/update_golden.sh); insta reads it as INSTA_UPDATE=always.
if [ "${SINEW_UPDATE_GOLDEN:-}" = 1 ]; then
    export INSTA_UPDATE=always
fi
cargo test --workspace --locked

t0=$(date +%s)
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check "maturin>=1.5,<2" numpy pytest pandas polars "dask[distributed]"
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" \
    maturin develop --quiet --locked --profile dev -m crates/sinew-py/Cargo.toml
echo "Python package built and installed in $(( $(date +%s) - t0 )) s"
SINEW_BIN="$target/debug/sinew" "$venv/bin/python" -m pytest crates/sinew-py/tests -q -p no:cacheprovider
