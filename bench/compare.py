#!/usr/bin/env python3
"""Side-by-side timings of meshfilter and peer tools, in one run.

    bench/run.sh [io|smooth|all]

(run.sh creates bench/.venv with trimesh, Open3D and PyMeshLab from PyPI and
builds meshfilter in release mode, then calls this script.) Every job is run
REPEATS times per tool; medians and ratios (peer / meshfilter) are printed.
The machines are noisy: quote medians, not single runs.
"""
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "bench", "data")
RELEASE = os.path.join(ROOT, "target", "release")
REPEATS = int(os.environ.get("REPEATS", "5"))


def median_time(fn, repeats=REPEATS):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def report(rows):
    print(f"{'job':<38}{'meshfilter':>12}{'peer':>12}{'ratio':>9}  peer tool")
    for job, ours, peer, tool in rows:
        print(f"{job:<38}{ours * 1e3:>10.1f}ms{peer * 1e3:>10.1f}ms{peer / ours:>8.1f}x  {tool}")


def bench_io():
    import trimesh

    run([os.path.join(RELEASE, "examples", "time_io"), "generate", DATA])
    rows = []
    for name, label in [("torus1m.ply", "read binary PLY, 1M vertices"), ("torus1m.obj", "read OBJ, 1M vertices")]:
        path = os.path.join(DATA, name)
        ours = float(run([os.path.join(RELEASE, "examples", "time_io"), "read", path, str(REPEATS)]))
        peer = median_time(lambda: trimesh.load(path, process=False, force="mesh"))
        rows.append((label, ours, peer, f"trimesh {trimesh.__version__}"))
    return rows


def main():
    jobs = sys.argv[1:] or ["all"]
    rows = []
    if "io" in jobs or "all" in jobs:
        rows += bench_io()
    if "smooth" in jobs or "all" in jobs:
        try:
            from bench_smooth import bench_smooth
        except ImportError:
            bench_smooth = None
        if bench_smooth:
            rows += bench_smooth(RELEASE, DATA, median_time, run)
    report(rows)
    with open(os.path.join(DATA, "results.json"), "w") as f:
        json.dump([dict(job=j, meshfilter=o, peer=p, tool=t) for j, o, p, t in rows], f, indent=1)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    main()
