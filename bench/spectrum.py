#!/usr/bin/env python3
"""`meshfilter spectrum --modes 20` (the 20 lowest frequencies of the uniform
isotropic Laplacian K = I - D^-1/2 C D^-1/2) against scipy's shift-invert
`eigsh` on the same matrix, in one run.

    bench/run.sh spectrum        (or: PYTHON bench/spectrum.py, with numpy, scipy, trimesh)

Meshes: the Stanford bunny (35,947 vertices) and spot after two levels of
`meshfilter subdivide` (46,786 vertices). meshfilter is timed as
a whole process (load, matrix, factorisation, Lanczos, JSON out); scipy
from the sparse matrix built in Python (building it is not timed), with the
same shift sigma = -1e-3 (K is singular: sigma = 0 cannot be factorised).
The eigenvalues are compared to show that it is the same matrix.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
import trimesh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
CLI = os.path.join(TARGET, "release", "meshfilter")
REPEATS = int(os.environ.get("REPEATS", "5"))
MODELS = os.path.join(ROOT, "tests", "data", "meshes", "models")


def median(fn):
    times = []
    out = None
    for _ in range(REPEATS):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), min(times), max(times), out


def laplacian(path):
    mesh = trimesh.load(path, process=False, force="mesh")
    edges = mesh.edges_unique
    n = len(mesh.vertices)
    c = sp.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    c = (c + c.T).tocsr()
    d = np.asarray(c.sum(axis=1)).ravel()
    s = sp.diags(1.0 / np.sqrt(d))
    return (sp.identity(n) - s @ c @ s).tocsc()


def main():
    if not os.path.exists(CLI):
        sys.exit(f"{CLI} not found: cargo build --release")
    work = tempfile.mkdtemp()
    spot = os.path.join(work, "spot2.ply")
    subprocess.run([CLI, "subdivide", os.path.join(MODELS, "spot.obj"), "-o", spot, "--levels", "2", "-q"], check=True)
    print(f"{'mesh':<16} {'vertices':>8} {'meshfilter (s)':>20} {'scipy eigsh (s)':>20} {'ratio':>6} {'max |dk|':>9} converged")
    for name, path in [("bunny", os.path.join(MODELS, "stanford-bunny.obj")), ("spot x2", spot)]:
        def ours():
            out = subprocess.run([CLI, "spectrum", path, "--modes", "20", "--json"], check=True, capture_output=True, text=True)
            return json.loads(out.stdout)
        t_ours, lo_ours, hi_ours, result = median(ours)
        k = laplacian(path)
        t_scipy, lo_scipy, hi_scipy, values = median(lambda: sla.eigsh(k, k=20, sigma=-1e-3, which="LM", return_eigenvectors=False))
        ref = np.sort(values)
        mine = np.array(result["eigenvalues"])
        diff = np.abs(mine - ref).max()
        print(f"{name:<16} {k.shape[0]:>8} {t_ours:>8.2f} ({lo_ours:.2f}-{hi_ours:.2f}) {t_scipy:>8.2f} ({lo_scipy:.2f}-{hi_scipy:.2f}) {t_scipy / t_ours:>5.1f}x {diff:>9.1e} {result.get('converged')}")


if __name__ == "__main__":
    main()
