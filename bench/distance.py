#!/usr/bin/env python3
"""`meshfilter compare` on the 10^6-vertex torus against Open3D's
`RaycastingScene.compute_distance` on the same points, in one run.

    bench/run.sh distance     (or: PYTHON bench/distance.py, with numpy, open3d)

meshfilter is timed as a whole process (read both meshes, normal error,
vertex-to-surface distances both ways, E_v, Hausdorff, drift, volume, JSON
out) and its peak memory read from /usr/bin/time when available; Open3D only
builds its scene from the truth and computes the distance of every result
vertex to it (the forward half of meshfilter's distances; loading not
timed). The mean distances are compared to show it is the same job.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
CLI = os.path.join(TARGET, "release", "meshfilter")
REPEATS = int(os.environ.get("REPEATS", "5"))


def main():
    import open3d as o3d

    work = tempfile.mkdtemp()
    truth, noisy = os.path.join(work, "torus.ply"), os.path.join(work, "noisy.ply")
    subprocess.run([CLI, "generate", "torus", "--resolution", "1414", "-o", truth, "-q"], check=True)
    subprocess.run([CLI, "noise", truth, "-o", noisy, "--sigma", "0.2", "-q"], check=True)
    times, peak, result = [], None, None
    for _ in range(REPEATS):
        cmd = [CLI, "compare", noisy, truth, "--json"]
        if os.path.exists("/usr/bin/time"):
            cmd = ["/usr/bin/time", "-f", "%M"] + cmd
        t = time.perf_counter()
        out = subprocess.run(cmd, check=True, capture_output=True, text=True)
        times.append(time.perf_counter() - t)
        result = json.loads(out.stdout)
        if out.stderr.strip():
            peak = int(out.stderr.strip().splitlines()[-1]) / 1024
    t_truth = o3d.io.read_triangle_mesh(truth)
    points = np.asarray(o3d.io.read_triangle_mesh(noisy).vertices, dtype=np.float32)
    o3d_times, mean = [], None
    for _ in range(REPEATS):
        t = time.perf_counter()
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(t_truth))
        d = scene.compute_distance(o3d.core.Tensor(points)).numpy()
        o3d_times.append(time.perf_counter() - t)
        mean = float(d.mean())
    ours, theirs = statistics.median(times), statistics.median(o3d_times)
    print(f"meshfilter compare (whole process, both directions): {ours:.2f} s "
          f"({min(times):.2f}-{max(times):.2f}), peak {peak:.0f} MiB" if peak else f"meshfilter compare: {ours:.2f} s")
    print(f"Open3D scene + compute_distance (forward only):       {theirs:.2f} s ({min(o3d_times):.2f}-{max(o3d_times):.2f})")
    print(f"ratio Open3D / meshfilter: {theirs / ours:.2f}x; mean distance {result['mean_dist']:.6e} vs Open3D {mean:.6e} (float32)")


if __name__ == "__main__":
    main()
