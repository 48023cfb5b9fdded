"""The trials the batch examples run: windows of the bundled gait10dof18musc
walk (subject01_walk.trc, 151 frames at 60 Hz), written as a folder of
``.trc`` files, and the inputs they share (model, IK task set, ground
reactions, reserve actuators); and the comparison scripts' shared helpers
(timing a command, naming the machine).

Trial ``k`` is frames ``k .. k + 90`` of the walk (1.5 s, 91 frames): every
trial differs from the others, and all lie inside the ground-reaction data.
"""

import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
MODEL = DATA / "models/gait10dof18musc/subject01.osim"
WALK = DATA / "formats/subject01_walk.trc"
IK_TASKS = DATA / "ik/gait10dof18musc/walk_Setup_IK.xml"
GRF_XML = DATA / "id/gait10dof18musc/subject01_walk_grf.xml"
ACTUATORS = DATA / "so/gait10dof18musc/gait10dof_Reserve_Actuators.xml"
WINDOW_FRAMES = 91
MAX_TRIALS = 151 - WINDOW_FRAMES + 1


def make_trials(folder, n: int) -> list:
    """Write ``n`` windows of the walk into ``folder`` as ``trial_KK.trc``; returns their paths."""
    import sinew

    if not 1 <= n <= MAX_TRIALS:
        raise ValueError(f"trials: 1 to {MAX_TRIALS} windows of {WINDOW_FRAMES} frames fit in the walk, not {n}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    walk = sinew.read_trc(WALK)
    out = []
    for k in range(n):
        s = slice(k, k + WINDOW_FRAMES)
        w = sinew.Markers.from_arrays(walk.times[s], walk.labels, np.ascontiguousarray(walk.values[s]), walk.rate_hz)
        p = folder / f"trial_{k:02d}.trc"
        w.write(p)
        out.append(p)
    return out


def wall(cmd, cwd=None) -> float:
    """Wall seconds of running ``cmd`` to completion; a failure raises with its output's tail."""
    t0 = time.perf_counter()
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed:\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}")
    return time.perf_counter() - t0


def machine() -> str:
    """Cores, CPU model, system, load average and Python, for a benchmark's footer."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"{os.cpu_count()} cores ({cpu}), {platform.system()}, load average {load:.1f} at the end, "
            f"Python {platform.python_version()}")
