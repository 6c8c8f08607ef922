#!/usr/bin/env python3
"""Python overhead and trimesh side by side, on a 10^6-vertex torus.

Times, in one run (REPEATS rounds, Rust and Python alternating; medians):
  * the Rust library: `time_filters taubin-uniform` (topology + uniform
    operator + 10 Taubin steps, in process, the file read not timed), and
    `taubin-uniform-arrays` (the same with `Mesh::new` from arrays timed);
  * `meshfilter.smooth(v, f)` with defaults (the same job, from numpy
    arrays: mesh construction included);
  * `trimesh.smoothing.filter_taubin` on the same arrays (10 single steps,
    the same lambda and mu);
and prints the ratios. Needs the package built in release into target/pyenv
(scripts/test-python.sh does; this script refuses to time a dev-profile
module) and a release build of the example:

  VIRTUAL_ENV=$PWD/target/pyenv target/pyenv/bin/maturin develop --release -m python/Cargo.toml
  cargo build --release -p meshfilter-testkit --example time_filters
  target/pyenv/bin/python bench/python_overhead.py [RESOLUTION] [REPEATS]
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import meshfilter

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Cargo's output folder: target/, or CARGO_TARGET_DIR when set.
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
if meshfilter._core_module.BUILD_PROFILE != "release":
    sys.exit(
        "bench/python_overhead.py: meshfilter was built in the dev profile; rebuild it with\n"
        "  VIRTUAL_ENV=$PWD/target/pyenv target/pyenv/bin/maturin develop --release -m python/Cargo.toml"
    )
resolution = sys.argv[1] if len(sys.argv) > 1 else "1415"
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5


def median_time(f, n):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "torus.ply")
    cli = os.path.join(TARGET, "release", "meshfilter")
    subprocess.run([cli, "-q", "generate", "torus", "--resolution", resolution, "-o", path], check=True)
    v, f = meshfilter.read(path)
    print(f"torus: {len(v)} vertices, {len(f)} faces")
    example = os.path.join(TARGET, "release", "examples", "time_filters")
    def rust_job(job):
        return float(subprocess.run([example, job, path, "3"], check=True,
                                    capture_output=True, text=True).stdout.split()[0])

    # The machine's speed drifts: Rust and Python alternate, three runs
    # each per round, and the ratio is taken round by round.
    rounds = []
    for _ in range(repeats):
        r = rust_job("taubin-uniform")
        ra = rust_job("taubin-uniform-arrays")
        p = median_time(lambda: meshfilter.smooth(v, f), 3)
        rounds.append((r, ra, p))
    rust = statistics.median(r for r, _, _ in rounds)
    rust_arrays = statistics.median(ra for _, ra, _ in rounds)
    py = statistics.median(p for _, _, p in rounds)
    ratio = statistics.median(p / r for r, _, p in rounds)
    ratio_arrays = statistics.median(p / ra for _, ra, p in rounds)
    ours = meshfilter.smooth(v, f)
    try:
        import trimesh

        def run_trimesh():
            m = trimesh.Trimesh(vertices=v, faces=f, process=False)
            trimesh.smoothing.filter_taubin(m, lamb=0.6307, nu=0.6732, iterations=10)
            return m.vertices

        theirs = run_trimesh()
        same = float(np.abs(np.asarray(theirs) - ours).max())
        tm = median_time(run_trimesh, max(1, min(repeats, 3)))
    except ImportError:
        tm, same = None, None

print(f"Rust library, from a Mesh (taubin-uniform):          {rust * 1e3:8.1f} ms")
print(f"Rust library, Mesh::new included (taubin-uniform-arrays): {rust_arrays * 1e3:8.1f} ms")
print(f"meshfilter.smooth(v, f) from Python:                 {py * 1e3:8.1f} ms"
      f"   Python/Rust = {ratio:.3f} (from a Mesh), {ratio_arrays:.3f} (Mesh::new included),"
      f" medians of {repeats} rounds")
if tm is not None:
    print(f"trimesh.smoothing.filter_taubin:                     {tm * 1e3:8.1f} ms   trimesh/meshfilter = {tm / py:.1f}x"
          f"   (max difference {same:.2e})")
