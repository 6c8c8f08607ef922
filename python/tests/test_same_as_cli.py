"""The Python functions return exactly the CLI's result (the same bits) for
the same mesh and parameters, on every model the CLI tests use."""

import numpy as np
import pytest

import meshfilter
from conftest import MESHES, model_paths

MODELS = model_paths()
PAIRS = [MESHES / "denoising" / "Fandisk0.3" / "Noisy.obj"]


def ids(paths):
    return [p.name for p in paths]


def cli_positions(cli, tmp_path, *args):
    out = tmp_path / "out.ply"
    # The bits compared, whatever the shape does (a cube of 8 vertices
    # collapses under smoothing).
    r = cli(*args, "-o", out, "--binary", "--allow-collapse")
    assert r.returncode == 0, r.stderr
    v, _ = meshfilter.read(out)
    return v


@pytest.mark.parametrize("path", MODELS + PAIRS, ids=ids(MODELS + PAIRS))
def test_smooth_and_denoise_defaults(cli, tmp_path, path):
    v, f = meshfilter.read(path)
    assert np.array_equal(meshfilter.smooth(v, f), cli_positions(cli, tmp_path, "smooth", path))
    assert np.array_equal(meshfilter.denoise(v, f), cli_positions(cli, tmp_path, "denoise", path))


@pytest.mark.parametrize("path", MODELS, ids=ids(MODELS))
def test_normals_default(cli, tmp_path, path):
    v, f = meshfilter.read(path)
    out = tmp_path / "n.ply"
    r = cli("normals", path, "-o", out)
    assert r.returncode == 0, r.stderr
    _, _, _, n = meshfilter._core.read(str(out))
    assert n is not None
    assert np.array_equal(meshfilter.normals(v, f), n)


@pytest.mark.parametrize("path", MODELS, ids=ids(MODELS))
def test_normals_in_tiles(cli, tmp_path, path):
    # Tile by tile: the bits of the run in one piece, and of the CLI's run
    # in tiles, for the linear default and guided weights.
    v, f = meshfilter.read(path)
    for knobs, flags in [({}, []), ({"normal_weights": "guided", "normal_steps": 2},
                                    ["--normal-weights", "guided", "--normal-steps", "2"])]:
        whole = meshfilter.normals(v, f, **knobs)
        tiled = meshfilter.normals(v, f, tiles=5, **knobs)
        assert np.array_equal(tiled, whole), knobs
        out = tmp_path / "n.ply"
        r = cli("normals", path, "-o", out, "--tiles", "5", *flags)
        assert r.returncode == 0, r.stderr
        assert np.array_equal(meshfilter._core.read(str(out))[3], tiled), knobs
    with pytest.raises(ValueError, match="tiles"):
        meshfilter.normals(v, f, tiles=0)


@pytest.mark.parametrize("path", MODELS, ids=ids(MODELS))
def test_integrate_filtered_normals(cli, tmp_path, path):
    v, f = meshfilter.read(path)
    normals_file = tmp_path / "n.ply"
    assert cli("normals", path, "-o", normals_file).returncode == 0
    _, _, _, n = meshfilter._core.read(str(normals_file))
    expected = cli_positions(cli, tmp_path, "integrate", path, "--normals", normals_file)
    assert np.array_equal(meshfilter.integrate(v, f, n), expected)


CASES = [
    (dict(filter="laplacian", lam=0.5, steps=7, weights="fujiwara", boundary="fixed"),
     ["--filter", "laplacian", "--lambda", "0.5", "--steps", "7", "--weights", "fujiwara", "--boundary", "fixed"]),
    (dict(weights="cotan", nonlinear=True, crease_angle=40.0),
     ["--weights", "cotan", "--nonlinear", "--crease-angle", "40"]),
    (dict(filter="sinc", steps=8, boundary="project"), ["--filter", "sinc", "--steps", "8", "--boundary", "project"]),
    (dict(filter="taubin", pass_band=0.05, boundary="curve"), ["--pass-band", "0.05", "--boundary", "curve"]),
]


@pytest.mark.parametrize("kwargs,flags", CASES)
@pytest.mark.parametrize("name", ["face.obj", "horse_quad.obj", "camelhead.off"])
def test_smooth_with_flags(cli, tmp_path, name, kwargs, flags):
    path = MESHES / "models" / name
    v, f = meshfilter.read(path)
    assert np.array_equal(meshfilter.smooth(v, f, **kwargs), cli_positions(cli, tmp_path, "smooth", path, *flags))


DENOISE_CASES = [
    (dict(normal_weights="bilateral", normal_steps=20, vertex_steps=10),
     ["--normal-weights", "bilateral", "--normal-steps", "20", "--vertex-steps", "10"]),
    (dict(integrate="solve", crease_angle=50.0), ["--integrate", "solve", "--crease-angle", "50"]),
    (dict(preset="fig1"), ["--preset", "fig1"]),
    (dict(presmooth_boundary=2, presmooth_filter="taubin", boundary="fixed"),
     ["--presmooth-boundary", "2", "--presmooth-filter", "taubin"]),
    (dict(neighbours="vertex", normal_filter="taubin", normal_lambda=0.6),
     ["--neighbours", "vertex", "--normal-filter", "taubin", "--normal-lambda", "0.6"]),
    (dict(preset="cad", rounds=4), ["--preset", "cad", "--rounds", "4"]),
    # A scale option given: that scale, no choice, on both sides.
    (dict(preset="cad", rounds=2, radius=3.0), ["--preset", "cad", "--rounds", "2", "--radius", "3"]),
    (dict(normal_weights="guided", spatial_sigma=1.5, range_sigma=0.3, neighbours="vertex", rounds=3,
          vertex_update="anisotropic"),
     ["--normal-weights", "guided", "--spatial-sigma", "1.5", "--range-sigma", "0.3", "--neighbours", "vertex",
      "--rounds", "3", "--vertex-update", "anisotropic"]),
    (dict(preset="organic"), ["--preset", "organic"]),
    (dict(), []),
    (dict(preset="auto", rounds=5), ["--preset", "auto", "--rounds", "5"]),
]


@pytest.mark.parametrize("kwargs,flags", DENOISE_CASES)
@pytest.mark.parametrize("name", ["face.obj", "fandisk.obj"])
def test_denoise_with_flags(cli, tmp_path, name, kwargs, flags, monkeypatch):
    path = MESHES / "models" / name
    v, f = meshfilter.read(path)
    assert np.array_equal(meshfilter.denoise(v, f, **kwargs), cli_positions(cli, tmp_path, "denoise", path, *flags))


def test_fixed_vertices_as_mask_or_indices_match_fix_file(cli, tmp_path):
    path = MESHES / "models" / "bumpy.off"
    v, f = meshfilter.read(path)
    idx = np.arange(0, len(v), 7)
    fix = tmp_path / "fix.txt"
    fix.write_text("\n".join(map(str, idx)) + "\n")
    expected = cli_positions(cli, tmp_path, "smooth", path, "--fix", fix)
    mask = np.zeros(len(v), bool)
    mask[idx] = True
    assert np.array_equal(meshfilter.smooth(v, f, fix=idx), expected)
    assert np.array_equal(meshfilter.smooth(v, f, fix=mask), expected)
    assert np.array_equal(meshfilter.smooth(v, f, fix=idx)[idx], v[idx])


def test_noise_and_compare_match_the_cli(cli, tmp_path):
    import json

    path = MESHES / "models" / "spot.obj"
    v, f = meshfilter.read(path)
    noisy = meshfilter.noise(v, f, sigma=0.3, seed=5)
    assert np.array_equal(noisy, cli_positions(cli, tmp_path, "noise", path, "--sigma", "0.3", "--seed", "5"))
    noisy_file = tmp_path / "noisy.ply"
    meshfilter.write(noisy_file, noisy, f)
    r = cli("compare", "--json", noisy_file, path)
    assert r.returncode == 0, r.stderr
    assert meshfilter.compare(noisy, f, v) == json.loads(r.stdout)


@pytest.mark.parametrize("path", MODELS[:2], ids=ids(MODELS[:2]))
def test_integrate_design_options_match_the_cli(cli, tmp_path, path):
    v, f = meshfilter.read(path)
    normals_file = tmp_path / "n.ply"
    assert cli("normals", path, "-o", normals_file).returncode == 0
    _, _, _, n = meshfilter._core.read(str(normals_file))
    for flags, kwargs in [
        (["--fidelity", "0.001", "--solver", "cholesky"], dict(fidelity=0.001, solver="cholesky")),
        (["--fidelity", "0.3", "--solver", "cg", "--rigidity", "0.1"], dict(fidelity=0.3, solver="cg", rigidity=0.1)),
    ]:
        expected = cli_positions(cli, tmp_path, "integrate", path, "--normals", normals_file, *flags)
        assert np.array_equal(meshfilter.integrate(v, f, n, **kwargs), expected)
    # The two solvers reach the same minimiser.
    a = meshfilter.integrate(v, f, n, fidelity=0.01, solver="cholesky")
    b = meshfilter.integrate(v, f, n, fidelity=0.01, solver="cg")
    assert np.abs(a - b).max() < 1e-7 * np.ptp(v, axis=0).max()
    with pytest.raises(ValueError, match="unknown solver"):
        meshfilter.integrate(v, f, n, solver="lu")


@pytest.mark.parametrize("path", MODELS[:3], ids=ids(MODELS[:3]))
def test_subdivide_matches_the_cli(cli, tmp_path, path):
    v, f = meshfilter.read(path)
    out = tmp_path / "fine.ply"
    assert cli("subdivide", path, "-o", out, "--levels", "2").returncode == 0
    ev, ef = meshfilter.read(out)
    sv, sf = meshfilter.subdivide(v, f, levels=2)
    assert np.array_equal(sv, ev)
    assert np.array_equal(np.asarray(sf), np.asarray(ef))
    assert np.array_equal(sv[: len(v)], v)
    with pytest.raises(ValueError, match="more than 8"):
        meshfilter.subdivide(v, f, levels=9)


def test_vertex_normals_and_dual_match_the_cli(cli, tmp_path):
    path = MESHES / "models" / "cube.off"
    v, f = meshfilter.read(path)
    out = tmp_path / "dual.ply"
    assert cli("dual", path, "-o", out).returncode == 0
    ev, ef = meshfilter.read(out)
    dv, df, primal = meshfilter.dual(v, f)
    assert np.array_equal(dv, ev) and np.array_equal(np.asarray(df), np.asarray(ef))
    assert sorted(primal.tolist()) == list(range(8))
    # The cube's own corner directions as vertex normals, written as a PLY.
    n = v - v.mean(axis=0)
    n /= np.linalg.norm(n, axis=1)[:, None]
    ply = tmp_path / "vn.ply"
    header = (
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty double x\nproperty double y\nproperty double z\n"
        "property double nx\nproperty double ny\nproperty double nz\n"
        f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    rows = [" ".join(repr(float(c)) for c in (*p, *q)) for p, q in zip(v, n)]
    faces = [" ".join(str(int(c)) for c in [len(face), *face]) for face in f]
    ply.write_text(header + "\n".join(rows + faces) + "\n")
    expected = cli_positions(cli, tmp_path, "integrate", path, "--vertex-normals", ply)
    assert np.array_equal(meshfilter.integrate(v, f, n, at="vertices"), expected)
    with pytest.raises(ValueError, match="unknown at"):
        meshfilter.integrate(v, f, n, at="edges")


def test_info_measures_the_noise_as_the_cli_does(cli):
    """``info()["noise"]``: the CLI's estimate, its keys and units."""
    import json
    path = PAIRS[0]
    got = meshfilter.info(*meshfilter.read(path))["noise"]
    want = json.loads(cli("info", "--json", path).stdout)["noise"]
    assert got == want
    assert 0.1 < got["sigma_mean_edges"] < 1.0


def test_a_scan_order_mesh_is_renumbered_as_the_cli_does(cli, tmp_path):
    """A large mesh in random order (as scans are stored) is renumbered for
    locality before it is filtered; Python takes the CLI's renumbering, so
    the bits are the CLI's (smooth, denoise, normals, integrate), with fixed
    vertices and creases given in the input's numbering, and the result
    comes back in the input's order."""
    grid = tmp_path / "grid.ply"
    assert cli("generate", "grid", "--resolution", "360", "-o", grid).returncode == 0
    v, f = meshfilter.read(grid)
    v = meshfilter.noise(v, f, sigma=0.3, seed=3)
    rng = np.random.default_rng(7)
    order = rng.permutation(len(v))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(v))
    v, f = v[order], rank[np.asarray(f)][rng.permutation(len(f))]
    scan = tmp_path / "scan.ply"
    meshfilter.write(scan, v, f)
    r = cli("-v", "smooth", scan, "-o", tmp_path / "said.ply")
    assert "no locality" in r.stderr, r.stderr
    idx = np.arange(0, len(v), 97)
    fix = tmp_path / "fix.txt"
    fix.write_text("\n".join(map(str, idx)) + "\n")
    smoothed = meshfilter.smooth(v, f, fix=idx)
    assert np.array_equal(smoothed, cli_positions(cli, tmp_path, "smooth", scan, "--fix", fix))
    assert np.array_equal(smoothed[idx], v[idx])
    creases = np.asarray(f)[:40, :2].astype(np.uint64)
    crease_file = tmp_path / "creases.txt"
    crease_file.write_text("".join(f"{a} {b}\n" for a, b in creases))
    got = meshfilter.denoise(v, f, preset="organic", fix=idx, creases=creases)
    expected = cli_positions(
        cli, tmp_path, "denoise", scan, "--preset", "organic", "--fix", fix, "--creases", crease_file
    )
    assert np.array_equal(got, expected)
    assert np.array_equal(got[idx], v[idx])
    # The sphere filter of the face normals and their integration too.
    normals_file = tmp_path / "n.ply"
    assert cli("normals", scan, "-o", normals_file).returncode == 0
    _, _, _, n = meshfilter._core.read(str(normals_file))
    assert np.array_equal(meshfilter.normals(v, f), n)
    expected = cli_positions(cli, tmp_path, "integrate", scan, "--normals", normals_file)
    assert np.array_equal(meshfilter.integrate(v, f, n), expected)
