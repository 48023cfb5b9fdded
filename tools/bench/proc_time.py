#!/usr/bin/env python3
"""Time a command as a whole process, REPEATS times: wall time around
`subprocess.run` and the child's CPU time (user + system, all threads, from
getrusage), the same way tools/opensim_ref/bench_setup_opensim.py times
OpenSim's processes.

    python3 tools/bench/proc_time.py REPEATS [--fresh DIR] CMD [ARG...]

With `--fresh DIR`, DIR is removed before each run (outside the timed
part), so every run writes its outputs into a new folder, as OpenSim's runs
do (tools/opensim_ref/bench_setup_opensim.py writes each into a new
temporary folder).

The command's output goes to LOG (stdout and stderr) in a temporary file;
the last run's text is printed to stderr with a LOG: prefix per line (for
scripts that read the command's own timing). Prints one line
`JSON {"wall_s": [...], "cpu_s": [...], "median_wall_s", "min_wall_s", "median_cpu_s"}`.
"""
import json
import resource
import shutil
import statistics
import subprocess
import sys
import time


def main():
    repeats = int(sys.argv[1])
    cmd = sys.argv[2:]
    fresh = None
    if cmd[:1] == ["--fresh"]:
        fresh, cmd = cmd[1], cmd[2:]
    wall, cpu = [], []
    text = ""
    for _ in range(repeats):
        if fresh:
            shutil.rmtree(fresh, ignore_errors=True)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        t1 = time.perf_counter()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            sys.stderr.write(p.stdout)
            raise SystemExit(f"{' '.join(cmd)}: exit status {p.returncode}")
        wall.append(t1 - t0)
        cpu.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
        text = p.stdout
    for line in text.splitlines():
        sys.stderr.write("LOG: " + line + "\n")
    print("JSON " + json.dumps({
        "wall_s": wall, "cpu_s": cpu,
        "median_wall_s": statistics.median(wall), "min_wall_s": min(wall), "median_cpu_s": statistics.median(cpu),
    }))


if __name__ == "__main__":
    main()
