#!/usr/bin/env python3
"""Side-by-side timings of meshfilter and peer tools, in one run.

    bench/run.sh [io|smooth|denoise|shuffled|scan|all]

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


def cli_time(*args):
    """Median wall time of the whole `meshfilter` process (start-up, reading,
    the job, writing the result durably): what a user waits for, next to the
    in-process figure of the same job."""
    out = os.path.join(DATA, "cli_out.ply")
    cmd = [os.path.join(RELEASE, "meshfilter"), "-q", *args, "-o", out, "--force"]
    return median_time(lambda: run(cmd))


def trimesh_taubin_time(v, f):
    """Median time of trimesh's filter_taubin (10 steps, the paper's
    lambda|mu), each run on a fresh mesh object so that nothing is cached."""
    import trimesh

    return median_time(
        lambda: trimesh.smoothing.filter_taubin(trimesh.Trimesh(v.copy(), f, process=False), lamb=0.6307, nu=0.6732, iterations=10)
    )


def pymeshlab_two_step_time(path):
    """Median time of PyMeshLab's two-step smoothing (its defaults) on the
    mesh in `path`, loading not timed."""
    import pymeshlab

    def once():
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(path)
        t = time.perf_counter()
        ms.apply_coord_two_steps_smoothing()
        return time.perf_counter() - t

    times = sorted(once() for _ in range(REPEATS))
    return times[len(times) // 2]


def report(rows):
    print(f"{'job':<38}{'meshfilter':>12}{'CLI':>12}{'CLI/in':>8}{'peer':>12}{'ratio':>9}  peer tool")
    print(f"{'':<38}{'(in process)':>12}{'(process)':>12}")
    for job, ours, cli, peer, tool in rows:
        whole = f"{cli * 1e3:>10.1f}ms{cli / ours:>7.2f}x" if cli else f"{'-':>12}{'-':>8}"
        print(f"{job:<38}{ours * 1e3:>10.1f}ms{whole}{peer * 1e3:>10.1f}ms{peer / ours:>8.1f}x  {tool}")


def bench_io():
    import trimesh

    run([os.path.join(RELEASE, "examples", "time_io"), "generate", DATA])
    rows = []
    for name, label in [("torus1m.ply", "read binary PLY, 1M vertices"), ("torus1m.obj", "read OBJ, 1M vertices")]:
        path = os.path.join(DATA, name)
        ours = float(run([os.path.join(RELEASE, "examples", "time_io"), "read", path, str(REPEATS)]))
        peer = median_time(lambda: trimesh.load(path, process=False, force="mesh"))
        # (No command only reads: the CLI column is for the filter jobs.)
        rows.append((label, ours, None, peer, f"trimesh {trimesh.__version__}"))
    return rows


def bench_smooth():
    """Operator build + 10 Taubin steps (lambda 0.6307, mu -0.6732) on the 1M-vertex torus.

    trimesh's filter_taubin builds its equal-weight operator (meshfilter:
    uniform weights); Open3D's filter_smooth_taubin recomputes 1/edge-length
    weights before every step (meshfilter: --weights fujiwara --nonlinear);
    Open3D counts lambda|mu pairs, so 5 iterations = 10 steps. Each peer
    starts from a fresh mesh object so that nothing is cached, as meshfilter
    builds its topology inside the timed job. The results are compared with
    meshfilter's on a small mesh first, so that the jobs are the same.
    """
    import numpy as np
    import open3d as o3d
    import trimesh

    tool = os.path.join(RELEASE, "examples", "time_filters")
    cli = os.path.join(RELEASE, "meshfilter")
    run([os.path.join(RELEASE, "examples", "time_io"), "generate", DATA])
    path = os.path.join(DATA, "torus1m.ply")

    # Same job? Compare on a small noisy sphere.
    small = os.path.join(DATA, "sphere_small.ply")
    run([cli, "generate", "icosphere", "--resolution", "4", "-o", small, "--force"])
    noisy = trimesh.load(small, process=False, force="mesh")
    rng = np.random.default_rng(1)
    noisy.vertices = noisy.vertices + 0.01 * rng.standard_normal(noisy.vertices.shape)
    noisy_path = os.path.join(DATA, "sphere_noisy.ply")
    noisy.export(noisy_path)
    noisy = trimesh.load(noisy_path, process=False, force="mesh")  # as stored (float32)
    out = os.path.join(DATA, "sphere_out.ply")
    checks = []
    run([cli, "-q", "smooth", noisy_path, "-o", out, "--force"])
    ours = trimesh.load(out, process=False, force="mesh").vertices
    theirs = trimesh.smoothing.filter_taubin(noisy.copy(), lamb=0.6307, nu=0.6732, iterations=10).vertices
    checks.append(("trimesh", np.abs(ours - theirs).max()))
    run([cli, "-q", "smooth", noisy_path, "-o", out, "--force", "--weights", "fujiwara", "--nonlinear"])
    ours = trimesh.load(out, process=False, force="mesh").vertices
    om = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(noisy.vertices), o3d.utility.Vector3iVector(noisy.faces))
    theirs = np.asarray(om.filter_smooth_taubin(number_of_iterations=5, lambda_filter=0.6307, mu=-0.6732).vertices)
    checks.append(("Open3D", np.abs(ours - theirs).max()))
    for name, diff in checks:
        print(f"same job as {name}: max |difference| on a noisy icosphere = {diff:.2e}")

    mesh = trimesh.load(path, process=False, force="mesh")
    v, f = mesh.vertices.copy(), mesh.faces.copy()
    rows = []
    ours = float(run([tool, "taubin-uniform", path, str(REPEATS)]))
    peer = trimesh_taubin_time(v, f)
    rows.append(("Taubin x10, uniform, 1M vertices", ours, cli_time("smooth", path), peer, f"trimesh {trimesh.__version__}"))
    ours = float(run([tool, "taubin-fujiwara", path, str(REPEATS)]))
    vv, ff = o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(f.astype(np.int32))
    meshes = [o3d.geometry.TriangleMesh(vv, ff) for _ in range(REPEATS)]
    it = iter(meshes)
    peer = median_time(lambda: next(it).filter_smooth_taubin(number_of_iterations=5, lambda_filter=0.6307, mu=-0.6732))
    rows.append(("Taubin x10, 1/length recomputed, 1M v", ours,
                 cli_time("smooth", path, "--weights", "fujiwara", "--nonlinear"), peer, f"Open3D {o3d.__version__}"))
    return rows


def shuffled_torus():
    """The 1M-vertex torus with its vertices and faces in random order, as
    in many scanned meshes (written once)."""
    import numpy as np
    import trimesh

    run([os.path.join(RELEASE, "examples", "time_io"), "generate", DATA])
    path = os.path.join(DATA, "torus1m_shuffled.ply")
    if not os.path.exists(path):
        m = trimesh.load(os.path.join(DATA, "torus1m.ply"), process=False, force="mesh")
        rng = np.random.default_rng(0)
        order = rng.permutation(len(m.vertices))
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        faces = rank[m.faces][rng.permutation(len(m.faces))]
        trimesh.Trimesh(m.vertices[order], faces, process=False).export(path)
    return path


def bench_shuffled():
    """The uniform Taubin job and the default denoise on the torus in random
    order: meshfilter renumbers it for locality (timed) and puts the result
    back in the input order; the peers run on it as stored."""
    import trimesh

    tool = os.path.join(RELEASE, "examples", "time_filters")
    path = shuffled_torus()
    mesh = trimesh.load(path, process=False, force="mesh")
    v, f = mesh.vertices.copy(), mesh.faces.copy()
    rows = []
    ours = float(run([tool, "taubin-uniform-reordered", path, str(REPEATS)]))
    peer = trimesh_taubin_time(v, f)
    rows.append(("Taubin x10, uniform, random order", ours, cli_time("smooth", path), peer, f"trimesh {trimesh.__version__}"))
    noisy = os.path.join(DATA, "torus1m_shuffled_noisy.ply")
    run([os.path.join(RELEASE, "meshfilter"), "-q", "noise", path, "-o", noisy, "--sigma", "0.2", "--force"])
    ours = float(run([tool, "denoise-organic-reordered", noisy, str(REPEATS)]))
    rows.append(("denoise organic, random order", ours, cli_time("denoise", noisy, "--preset", "organic", "--normal-steps", "10"), pymeshlab_two_step_time(noisy), "PyMeshLab two-step"))
    return rows


def bench_scan():
    """The big-scan pipeline, whole process: a 2.2M-vertex torus stored in
    random vertex and face order (as scans often are), binary PLY: load, 20
    Taubin steps with equal weights, write. meshfilter is the CLI as a user
    runs it (renumbering, the summary line and the durable atomic write
    included), with its own stage times (-v); trimesh runs the same three
    calls in one Python process (its start-up not counted). Prints its own
    table; returns the row for the summary."""
    import trimesh

    run([os.path.join(RELEASE, "examples", "time_io"), "generate-scan", DATA])
    path = os.path.join(DATA, "scan2m.ply")
    out = os.path.join(DATA, "scan_out.ply")
    repeats = int(os.environ.get("SCAN_REPEATS", "3"))
    cmd = [os.path.join(RELEASE, "meshfilter"), "-v", "smooth", path, "-o", out, "-n", "20", "--force"]
    walls, stages = [], {}
    for _ in range(REPEATS):
        t = time.perf_counter()
        err = subprocess.run(cmd, check=True, capture_output=True, text=True).stderr
        walls.append(time.perf_counter() - t)
        for line in err.splitlines():
            parts = line.split()
            if len(parts) >= 3 and parts[-1] == "ms" and parts[0] != "total":
                stages.setdefault(" ".join(parts[:-2]), []).append(float(parts[-2]) / 1e3)
    ours = statistics.median(walls)

    def trimesh_job():
        m = trimesh.load(path, process=False, force="mesh")
        trimesh.smoothing.filter_taubin(m, lamb=0.6307, nu=0.6732, iterations=20)
        m.export(os.path.join(DATA, "scan_out_trimesh.ply"))

    peer = median_time(trimesh_job, repeats)
    print(f"2.2M-vertex scan-order PLY, load + 20 Taubin steps + write (medians of {REPEATS}; trimesh {repeats}):")
    for name, times in stages.items():
        print(f"  {name:<14}{statistics.median(times) * 1e3:>9.1f} ms  ({min(times) * 1e3:.0f}-{max(times) * 1e3:.0f})")
    print(f"  {'whole process':<14}{ours * 1e3:>9.1f} ms  ({min(walls) * 1e3:.0f}-{max(walls) * 1e3:.0f})")
    print(f"  trimesh {trimesh.__version__:<6}{peer * 1e3:>9.1f} ms  -> {peer / ours:.1f}x")
    return [("scan 2.2M: load + 20 Taubin + write", ours, ours, peer, f"trimesh {trimesh.__version__}")]


def bench_denoise():
    """`denoise --preset organic --normal-steps 10` (10 normal + 10 vertex
    steps, the linear filter at a fixed amount of work; the preset's own
    count is chosen from the noise, 64 on a σ = 0.3 torus) against PyMeshLab's two-step smoothing (normal smoothing +
    vertex fitting, its defaults), on the 1M-vertex torus with noise: the
    same kind of job. Then the default `denoise` (`--preset auto`) on the
    same mesh, against the same PyMeshLab time: on this torus `auto` keeps
    the guided (cad) result, which is better (mean normal error 0.80°
    against 4.74°) and takes about 10 times as long."""
    tool = os.path.join(RELEASE, "examples", "time_filters")
    cli = os.path.join(RELEASE, "meshfilter")
    run([os.path.join(RELEASE, "examples", "time_io"), "generate", DATA])
    noisy = os.path.join(DATA, "torus1m_noisy.ply")
    run([cli, "-q", "noise", os.path.join(DATA, "torus1m.ply"), "-o", noisy, "--sigma", "0.2", "--force"])
    peer = pymeshlab_two_step_time(noisy)
    organic = float(run([tool, "denoise-organic", noisy, str(REPEATS)]))
    auto = float(run([tool, "denoise", noisy, str(REPEATS)]))
    return [
        ("denoise organic, 1M vertices", organic, cli_time("denoise", noisy, "--preset", "organic", "--normal-steps", "10"), peer, "PyMeshLab two-step"),
        ("denoise default (auto), 1M vertices", auto, cli_time("denoise", noisy), peer, "PyMeshLab two-step"),
    ]


def main():
    jobs = sys.argv[1:] or ["all"]
    rows = []
    if "io" in jobs or "all" in jobs:
        rows += bench_io()
    if "smooth" in jobs or "all" in jobs:
        rows += bench_smooth()
    if "denoise" in jobs or "all" in jobs:
        rows += bench_denoise()
    if "shuffled" in jobs or "all" in jobs:
        rows += bench_shuffled()
    if "scan" in jobs or "all" in jobs:
        rows += bench_scan()
    report(rows)
    with open(os.path.join(DATA, "results.json"), "w") as f:
        json.dump([dict(job=j, meshfilter=o, cli=c, peer=p, tool=t) for j, o, c, p, t in rows], f, indent=1)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    main()
