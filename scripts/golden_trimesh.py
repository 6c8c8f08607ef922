#!/usr/bin/env python3
"""Golden results of trimesh's Laplacian and Taubin smoothing.

For closed, consistently oriented meshes, trimesh's equal-weight operator is
the paper's uniform Laplacian, so meshfilter must agree to 1e-9. Writes raw
little-endian float64 positions (V x 3) to crates/meshfilter-testkit/tests/golden/
as trimesh_<mesh>_<filter>.f64, read by crates/meshfilter-testkit/tests/real_meshes/smoothing.rs.

Meshes are read by trimesh from tests/data/meshes (these three have no
texture coordinates, so trimesh keeps the file's vertex order).

Usage: bench/.venv/bin/python scripts/golden_trimesh.py [MESH_DIR]
"""
import os
import sys

import numpy as np
import trimesh
from trimesh import smoothing

LAMBDA, MU, STEPS = 0.6307, -0.6732, 10
MESHES = ["fandisk", "cow", "spot"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    meshes = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "tests", "data", "meshes")
    out = os.path.join(here, "..", "crates", "meshfilter-testkit", "tests", "golden")
    for name in MESHES:
        path = os.path.join(meshes, "models", name + ".obj")
        for filt in ["laplacian", "taubin"]:
            # Strip texture coordinates so trimesh keeps one vertex per `v`.
            with open(path) as f:
                lines = [l for l in f if l.startswith("v ") or l.startswith("f ")]
            v = np.array([[float(x) for x in l.split()[1:4]] for l in lines if l.startswith("v ")])
            faces = np.array([[int(c.split("/")[0]) - 1 for c in l.split()[1:]] for l in lines if l.startswith("f ")])
            m = trimesh.Trimesh(v, faces, process=False)
            assert m.is_watertight and m.is_winding_consistent, name
            op = smoothing.laplacian_calculation(m, equal_weight=True)
            if filt == "laplacian":
                smoothing.filter_laplacian(m, lamb=LAMBDA, iterations=STEPS, implicit_time_integration=False,
                                           volume_constraint=False, laplacian_operator=op)
            else:
                smoothing.filter_taubin(m, lamb=LAMBDA, nu=-MU, iterations=STEPS, laplacian_operator=op)
            np.asarray(m.vertices, dtype="<f8").tofile(os.path.join(out, f"trimesh_{name}_{filt}.f64"))
            print(name, filt, len(m.vertices))


if __name__ == "__main__":
    main()
