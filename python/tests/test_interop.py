"""Converters to and from trimesh (Open3D and PyVista when installed)."""

import numpy as np
import pytest

import meshfilter
from conftest import MESHES


def test_trimesh_round_trip_and_taubin_matches_trimesh():
    trimesh = pytest.importorskip("trimesh")
    v0, f0 = meshfilter.read(MESHES / "models" / "spot.obj")
    m = trimesh.Trimesh(vertices=v0, faces=f0, process=False)
    v, f = meshfilter.from_trimesh(m)
    assert v.shape == m.vertices.shape and np.array_equal(f, m.faces)
    back = meshfilter.to_trimesh(meshfilter.smooth(v, f), f)
    assert isinstance(back, trimesh.Trimesh) and np.array_equal(back.faces, m.faces)
    # Same job as trimesh's Taubin filter (uniform weights, lambda|mu).
    ours = meshfilter.smooth(v, f, lam=0.5, mu=-0.53, steps=10)
    theirs = m.copy()
    trimesh.smoothing.filter_taubin(theirs, lamb=0.5, nu=0.53, iterations=10)
    assert np.allclose(ours, theirs.vertices, atol=1e-9)


def test_quads_are_fanned_for_trimesh():
    trimesh = pytest.importorskip("trimesh")
    v, f = meshfilter.read(MESHES / "models" / "horse_quad.obj")
    t = meshfilter.to_trimesh(v, f)
    assert len(t.faces) == 2 * len(f)


def test_open3d_and_pyvista_when_installed():
    for name, to, frm in [("open3d", meshfilter.to_open3d, meshfilter.from_open3d),
                          ("pyvista", meshfilter.to_pyvista, meshfilter.from_pyvista)]:
        try:
            __import__(name)
        except ImportError:
            continue
        v, f = meshfilter.read(MESHES / "models" / "cube.off")
        v2, f2 = frm(to(v, f))
        assert np.array_equal(v, v2)
