"""Arrays in and out (no copies of C-contiguous float64 input, inputs never
modified, out=), both face forms, and errors as Python exceptions."""

import math

import numpy as np
import pytest

import meshfilter
from conftest import MESHES

TET_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
TET_F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])


def grid(n=8):
    v = np.array([[x, y, 0.1 * math.sin(x + 2 * y)] for y in range(n) for x in range(n)], float)
    quads = [[y * n + x, y * n + x + 1, (y + 1) * n + x + 1, (y + 1) * n + x] for y in range(n - 1) for x in range(n - 1)]
    return v, np.array(quads)


def test_c_contiguous_float64_is_read_in_place_and_never_modified():
    v, f = grid()
    assert meshfilter._vertices(v) is v  # no conversion copy
    before = v.copy()
    meshfilter.smooth(v, f)
    meshfilter.denoise(v, f)
    assert np.array_equal(v, before)


def test_other_dtypes_and_layouts_are_converted_once():
    v, f = grid()
    fortran = np.asfortranarray(v)
    f32 = v.astype(np.float32)
    strided = np.hstack([v, v])[:, :3]
    assert not strided.flags.c_contiguous
    assert np.array_equal(meshfilter.smooth(fortran, f), meshfilter.smooth(v, f))
    assert np.array_equal(meshfilter.smooth(strided, f), meshfilter.smooth(v, f))
    assert meshfilter.smooth(f32, f).dtype == np.float64
    assert np.array_equal(meshfilter.smooth(v, f.astype(np.uint16)), meshfilter.smooth(v, f))


def test_out_array_is_written_in_place():
    v, f = grid()
    out = np.empty_like(v)
    r = meshfilter.smooth(v, f, out=out)
    assert r is out
    assert np.array_equal(out, meshfilter.smooth(v, f))
    with pytest.raises(ValueError, match="out must"):
        meshfilter.smooth(v, f, out=np.empty((3, 3)))


def test_polygon_faces_as_offsets_and_indices():
    v, f = grid()
    offsets = np.arange(0, f.size + 1, 4)
    assert np.array_equal(meshfilter.smooth(v, (offsets, f.ravel())), meshfilter.smooth(v, f))
    # Mixed sizes: a quad split into two triangles next to quads.
    mixed_o = np.array([0, 3, 6, 10])
    mixed_i = np.array([0, 1, 9, 0, 9, 8, 1, 2, 10, 9])
    out = meshfilter.smooth(v, (mixed_o, mixed_i))
    assert out.shape == v.shape and np.all(np.isfinite(out))


def test_constant_signal_and_translation_equivariance():
    v, f = grid()
    t = np.array([10.0, -3.0, 2.5])
    a = meshfilter.smooth(v + t, f)
    b = meshfilter.smooth(v, f) + t
    assert np.allclose(a, b, atol=1e-12)
    n = meshfilter.normals(v, f)
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)


def test_an_unknown_knob_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="unexpected keyword argument 'sigma_r' \\(now range_sigma\\)"):
        meshfilter.denoise(TET_V, TET_F, sigma_r=0.3)
    with pytest.raises(TypeError, match="'vertex_steps'"):
        meshfilter.normals(TET_V, TET_F, vertex_steps=3)


@pytest.mark.parametrize(
    "call,pattern",
    [
        (lambda: meshfilter.smooth(np.zeros((4, 2)), TET_F), r"\(n, 3\)"),
        (lambda: meshfilter.smooth(TET_V, TET_F + 10), "out of range"),
        (lambda: meshfilter.smooth(TET_V, TET_F - 1), "between 0 and"),
        (lambda: meshfilter.smooth(np.where(TET_V == 1, np.nan, TET_V), TET_F), "finite"),
        (lambda: meshfilter.smooth(TET_V, TET_F, filter="laplacian", lam=0.0), "lambda"),
        (lambda: meshfilter.smooth(TET_V, TET_F, filter="box"), "unknown filter"),
        (lambda: meshfilter.smooth(TET_V, TET_F, mu=-0.7, pass_band=0.1), "either"),
        (lambda: meshfilter.smooth(TET_V, TET_F, fix=[7]), "out of range"),
        (lambda: meshfilter.denoise(TET_V, TET_F, integrate="solve", fidelity=-1.0), "fidelity"),
        (lambda: meshfilter.denoise(TET_V, TET_F, fidelity=0.3), "apply to integrate solve only"),
        (lambda: meshfilter.integrate(TET_V, TET_F, np.zeros((3, 3))), "faces"),
        (lambda: meshfilter.integrate(TET_V, TET_F, np.full((4, 3), np.inf)), "not finite"),
        (lambda: meshfilter.noise(TET_V, TET_F, sigma=-1.0), "sigma"),
        (lambda: meshfilter.denoise(TET_V, TET_F, preset="organic", range_sigma=0.3), "range_sigma applies"),
        (lambda: meshfilter.denoise(TET_V, TET_F, preset="organic", radius=3.0), "radius applies to neighbours radius only"),
        (lambda: meshfilter.denoise(TET_V, TET_F, integrate="solve", vertex_steps=5), "vertex_steps applies"),
        (lambda: meshfilter.smooth(TET_V, TET_F, filter="sinc", lam=0.5), "lam does not apply to filter sinc"),
        (lambda: meshfilter.smooth(TET_V, TET_F, window="hamming"), "window does not apply"),
        (lambda: meshfilter.smooth(TET_V, TET_F, refresh_every=3), "refresh_every applies"),
        (lambda: meshfilter.denoise(TET_V, TET_F, normal_lambda=float("nan")), "finite"),
        (lambda: meshfilter.denoise(TET_V, TET_F, vertex_steps=-1), "non-negative"),
        (lambda: meshfilter.denoise(TET_V, TET_F, preset="cad", rounds=0), "rounds"),
        (lambda: meshfilter.denoise(TET_V, TET_F, preset="cad", radius=-1.0), "radius"),
        (lambda: meshfilter.denoise(TET_V, TET_F, preset="sharp"), "unknown preset"),
        (lambda: meshfilter.denoise(TET_V, TET_F, vertex_update="sun", integrate="solve"), "vertex_update"),
        (lambda: meshfilter.normals(TET_V, TET_F, normal_weights="guided", neighbours="ring"), "neighbours"),
    ],
)
def test_bad_arrays_and_impossible_parameters_are_value_errors(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()


def test_parameter_messages_are_the_clis(cli, tmp_path):
    path = MESHES / "models" / "cube.off"
    v, f = meshfilter.read(path)
    r = cli("smooth", path, "-o", tmp_path / "x.ply", "--filter", "laplacian", "--lambda", "1.5")
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        meshfilter.smooth(v, f, filter="laplacian", lam=1.5)
    assert str(e.value) in r.stderr


def test_unreadable_files_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(meshfilter.MeshFormatError) as e:
        meshfilter.read(bad)
    assert "bad.obj" in str(e.value) and "line 4" in str(e.value)
    assert isinstance(e.value, ValueError)
    with pytest.raises(OSError):
        meshfilter.read(tmp_path / "missing.ply")


def test_read_write_round_trip_keeps_bits(tmp_path):
    v, f = meshfilter.read(MESHES / "models" / "horse_quad.obj")
    assert f.shape[1] == 4
    for name in ["a.ply", "b.obj", "c.off"]:
        meshfilter.write(tmp_path / name, v, f)
        v2, f2 = meshfilter.read(tmp_path / name)
        assert np.array_equal(v, v2) and np.array_equal(f, f2)
    n = meshfilter.normals(v, f)
    meshfilter.write(tmp_path / "n.ply", v, f, face_normals=n)
    _, _, _, n2 = meshfilter._core.read(str(tmp_path / "n.ply"))
    assert np.array_equal(n, n2)


def test_info_spectrum_transfer_render():
    i = meshfilter.info(TET_V, TET_F)
    assert (i["vertices"], i["faces"], i["edges"], i["euler_characteristic"], i["closed"]) == (4, 4, 6, 2, True)
    k = meshfilter.spectrum(TET_V, TET_F)
    # The complete graph K4 with uniform weights: K = I - W has eigenvalues 0 and 4/3 (three times).
    assert np.allclose(k, [0, 4 / 3, 4 / 3, 4 / 3], atol=1e-12)
    values, vectors = meshfilter.spectrum(TET_V, TET_F, vectors=True)
    assert vectors.shape == (4, 4)
    f = meshfilter.transfer([0.0, 0.1, 1.0, 2.0])
    lam, mu = 0.6307, -0.6732
    expected = ((1 - lam * np.array([0.0, 0.1, 1.0, 2.0])) * (1 - mu * np.array([0.0, 0.1, 1.0, 2.0]))) ** 5
    assert np.allclose(f, expected, atol=1e-12)
    v, faces = grid()
    img = meshfilter.render([(v, faces), (meshfilter.smooth(v, faces), faces)], size=(64, 64), truth=v)
    assert img.shape == (64, 128, 3) and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 4


def test_write_like_keeps_the_inputs_attributes_as_the_cli_does(cli, tmp_path):
    src = tmp_path / "tex.obj"
    src.write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 0.3\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\ng part\nusemtl red\n"
        "f 1/1 2/2 5/5\nf 2/2 3/3 5/5\nf 3/3 4/4 5/5\nf 4/4 1/1 5/5\n"
    )
    v, f = meshfilter.read(src)
    x = meshfilter.smooth(v, f, boundary="fixed")
    ours = tmp_path / "ours.obj"
    meshfilter.write(ours, x, f, like=src)
    theirs = tmp_path / "theirs.obj"
    assert cli("smooth", src, "-o", theirs, "--boundary", "fixed").returncode == 0
    assert ours.read_bytes() == theirs.read_bytes()
    assert b"vt 0.5 0.5" in ours.read_bytes() and b"usemtl red" in ours.read_bytes()
