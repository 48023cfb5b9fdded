"""Shared fixtures: the repository's bundled data and the `sinew` command line."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT / "tests" / "data"


def _cli() -> Path:
    env = os.environ.get("SINEW_BIN")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("release", "debug"):
        p = target / profile / "sinew"
        if p.is_file():
            return p
    found = shutil.which("sinew")
    if found:
        return Path(found)
    pytest.fail("no sinew binary: build it (cargo build) or set SINEW_BIN")


@pytest.fixture(scope="session")
def data() -> Path:
    return DATA


@pytest.fixture(scope="session")
def sinew_cli():
    """Run the `sinew` command line; fails the test on a non-zero exit."""
    exe = _cli()

    def run(*args, cwd=None):
        r = subprocess.run([str(exe), *map(str, args)], cwd=cwd, capture_output=True, text=True)
        assert r.returncode == 0, f"sinew {' '.join(map(str, args))} failed:\n{r.stderr}"
        return r

    return run
