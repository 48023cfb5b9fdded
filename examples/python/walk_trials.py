"""The trials the batch examples run: windows of the bundled gait10dof18musc
walk (subject01_walk.trc, 151 frames at 60 Hz), written as a folder of
``.trc`` files, and the inputs they share (model, IK task set, ground
reactions, reserve actuators).

Trial ``k`` is frames ``k .. k + 90`` of the walk (1.5 s, 91 frames): every
trial differs from the others, and all lie inside the ground-reaction data.
"""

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
