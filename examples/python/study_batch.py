"""The loop of batch.py as a Sinew study: IK -> ID -> SO for every trial of a
folder through ``sinew.run_study`` (jobs on a pool of threads with the GIL
released, each job's outputs and manifest, ``summary.csv`` with the peak
joint moments and RMS muscle forces), the same run as ``sinew run``.

    python examples/python/study_batch.py [FOLDER] [--threads N] [--out DIR] [--toml STUDY.toml]
    python examples/python/study_batch.py --study STUDY.toml [--threads N] [--timing-json OUT.json]

FOLDER holds the trials' .trc files (all of the gait10dof18musc subject,
sharing its ground reactions); without it, --trials windows of the bundled
walk (walk_trials.py) are written to a temporary folder. --toml writes the
study file instead of running it (``sinew run STUDY.toml`` runs the same
jobs); --study runs such a file. --timing-json records the time of
``import sinew``, of the ``run_study`` call and of the run in the library
inside it (``StudyResult.run_s``).
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

t_start = time.perf_counter()
import sinew  # noqa: E402

t_imported = time.perf_counter()

from walk_trials import ACTUATORS, GRF_XML, IK_TASKS, MODEL, make_trials  # noqa: E402


def study(folder, out, name: str = "walk_batch") -> dict:
    """The study of every ``.trc`` of ``folder`` (its tables as a dict), writing into ``out``."""
    return {
        "name": name,
        "output_dir": str(out),
        "defaults": {"stages": ["ik", "id", "so"], "lowpass_hz": 6.0},
        "models": {"subject01": {"file": str(MODEL), "ik_tasks": str(IK_TASKS), "actuators": str(ACTUATORS)}},
        "trials": [{"name": p.stem, "model": "subject01", "markers": str(p), "external_loads": str(GRF_XML)}
                   for p in sorted(Path(folder).glob("*.trc"))],
    }


def write_toml(folder, out, path) -> Path:
    """The study as a file ``sinew run`` takes (absolute paths)."""
    path = Path(path)
    path.write_text(sinew._sinew.study_toml(json.dumps(study(folder, out)), str(path.parent)))
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", nargs="?", help="folder of .trc trials (default: windows of the bundled walk)")
    ap.add_argument("--trials", type=int, default=4, help="windows of the walk when no folder is given")
    ap.add_argument("--threads", type=int, default=None, help="jobs at once (default one per core)")
    ap.add_argument("--out", default="outputs", help="output folder of the study")
    ap.add_argument("--toml", help="write the study file here and stop")
    ap.add_argument("--study", help="run this study file")
    ap.add_argument("--timing-json", help="write the import and run_study times here")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if a.study:
            target = a.study
        else:
            folder = a.folder or (make_trials(tmp, a.trials) and tmp)
            if a.toml:
                print(f"wrote {write_toml(folder, Path(a.out).resolve(), a.toml)}")
                return
            target = study(folder, Path(a.out).resolve())
        t0 = time.perf_counter()
        r = sinew.run_study(target, threads=a.threads)
        t1 = time.perf_counter()
    df = r.to_pandas().set_index("job")
    failed = df[df["status"] != "ok"]
    peaks = [c for c in df.columns if c.startswith("id_peak_abs_")][:3]
    print(df[["status", "seconds", *peaks]].to_string())
    print(f"{len(df)} jobs in {t1 - t0:.2f} s -> {r.folder}; {len(failed)} failed")
    if a.timing_json:
        Path(a.timing_json).write_text(json.dumps({"import_s": t_imported - t_start, "run_study_s": t1 - t0,
                                                   "run_s": r.run_s}))
    if len(failed):
        raise SystemExit(f"failed jobs: {', '.join(failed.index)}")


if __name__ == "__main__":
    main()
