"""Batch runs on Dask: a bad file gives one error row and the others go
on; a worker killed mid-batch still leaves every file processed or
reported, none half-written."""

import os
import shutil
import time

import numpy as np
import pytest

import meshfilter
from conftest import MESHES

distributed = pytest.importorskip("distributed")
from meshfilter.dask import map_files  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def kill_one_worker_after(client, seconds, done):
    """A started thread that kills one of ``client``'s workers after
    ``seconds`` (``os._exit`` on the worker) and appends True to ``done``."""
    import threading
    import time

    def kill_one(dask_worker):  # runs on a worker
        os._exit(1)

    def killer():
        time.sleep(seconds)
        workers = list(client.scheduler_info()["workers"])
        try:
            client.run(kill_one, workers=workers[:1], wait=False)
        except Exception:
            pass
        done.append(True)

    t = threading.Thread(target=killer)
    t.start()
    return t


def make_inputs(folder, count=20, bad=(7,)):
    src = [MESHES / "models" / n for n in ["bumpy.off", "cube.off", "cylinder.obj", "decimated-knight.off"]]
    paths = []
    for k in range(count):
        if k in bad:
            p = folder / f"m{k:02d}.obj"
            p.write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")  # index 3 of 2 vertices
        else:
            s = src[k % len(src)]
            p = folder / f"m{k:02d}{s.suffix}"
            shutil.copy(s, p)
        paths.append(str(p))
    return paths


def rows_of(table):
    return table.to_dict("records") if hasattr(table, "to_dict") else table


def test_bad_file_gives_one_error_row_and_nineteen_results(client, tmp_path):
    inputs = make_inputs(tmp_path / "in" if (tmp_path / "in").mkdir() is None else tmp_path)
    rows = rows_of(map_files(inputs, tmp_path / "out", operation="denoise", client=client))
    assert [r["input"] for r in rows] == inputs
    errors = [r for r in rows if r["error"]]
    assert len(errors) == 1 and "m07.obj" in errors[0]["input"] and "out of range" in errors[0]["error"]
    for r in rows:
        if r["error"] is None:
            v, f = meshfilter.read(r["input"])
            got, _ = meshfilter.read(r["output"])
            assert np.array_equal(got, meshfilter.denoise(v, f))
            assert r["vertices"] == len(v) and r["seconds"] >= 0


def test_options_reach_the_filter(client, tmp_path):
    (tmp_path / "in").mkdir()
    inputs = make_inputs(tmp_path / "in", count=3, bad=())
    rows = rows_of(map_files(inputs, tmp_path / "out", operation="smooth", client=client, steps=4, lam=0.5))
    for r in rows:
        v, f = meshfilter.read(r["input"])
        got, _ = meshfilter.read(r["output"])
        assert np.array_equal(got, meshfilter.smooth(v, f, steps=4, lam=0.5))


def test_killing_a_worker_mid_batch_loses_nothing(client, tmp_path):
    (tmp_path / "in").mkdir()
    inputs = make_inputs(tmp_path / "in", count=20, bad=())
    # Heavier work per file, so that the kill lands while tasks run.
    futures_done = []
    t = kill_one_worker_after(client, 0.5, futures_done)
    rows = rows_of(map_files(inputs, tmp_path / "out", operation="denoise", client=client,
                             normal_steps=200, vertex_steps=50))
    t.join()
    assert futures_done
    assert len(rows) == 20
    for r in rows:
        assert r["error"] is None, r
        assert os.path.exists(r["output"])
        meshfilter.read(r["output"])  # complete, readable files only
    leftovers = [n for n in os.listdir(tmp_path / "out") if not n.startswith("m")]
    assert leftovers == []  # no temporary files left behind


def test_two_inputs_of_one_name_or_an_existing_output_lose_nothing(client, tmp_path):
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
    a = tmp_path / "a" / "x.off"
    b = tmp_path / "b" / "x.off"
    shutil.copy(MESHES / "models" / "cube.off", a)
    shutil.copy(MESHES / "models" / "bumpy.off", b)
    out = tmp_path / "out"
    with pytest.raises(ValueError, match="keep_tree"):
        map_files([a, b], out, operation="smooth", client=client)
    assert not (out / "x.off").exists()
    rows = rows_of(map_files([a, b], out, operation="smooth", client=client, keep_tree=True))
    assert [r["error"] for r in rows] == [None, None]
    assert len(meshfilter.read(out / "a" / "x.off")[0]) == len(meshfilter.read(a)[0])
    assert len(meshfilter.read(out / "b" / "x.off")[0]) == len(meshfilter.read(b)[0])
    with pytest.raises(FileExistsError, match="force"):
        map_files([a, b], out, operation="smooth", client=client, keep_tree=True)
    rows = rows_of(map_files([a, b], out, operation="smooth", client=client, keep_tree=True, force=True))
    assert [r["error"] for r in rows] == [None, None]


def test_one_mesh_in_tiles_is_the_run_in_one_piece_bit_for_bit(client, cli, tmp_path):
    from meshfilter.dask import denoise_tiled

    src = MESHES / "denoising" / "Fandisk0.3" / "Noisy.obj"
    out = tmp_path / "tiled.obj"
    assert denoise_tiled(src, out, client=client, tiles=5, preset="organic") == str(out)
    v, f = meshfilter.read(src)
    whole = meshfilter.denoise(v, f, preset="organic")
    got, _ = meshfilter.read(out)
    assert np.array_equal(got, whole)
    # Guided filtering (the tiles exchange their positions after every
    # round, the scale chosen on the client) and auto (both presets run):
    # the CLI's bytes in one piece.
    for preset in ("cad", "auto"):
        tiled = tmp_path / f"{preset}.obj"
        denoise_tiled(src, tiled, client=client, tiles=3, preset=preset)
        whole = tmp_path / f"{preset}-whole.obj"
        r = cli("denoise", src, "-o", whole, "--preset", preset)
        assert r.returncode == 0, r.stderr
        assert np.array_equal(meshfilter.read(tiled)[0], meshfilter.read(whole)[0]), preset
    # What does not run in tiles, and an output that exists, are refused.
    with pytest.raises(ValueError, match="exact solve"):
        denoise_tiled(src, tmp_path / "solve.obj", client=client, tiles=3, preset="organic",
                      integrate="solve")
    with pytest.raises(FileExistsError):
        denoise_tiled(src, out, client=client, tiles=3, preset="organic")
    assert not (tmp_path / "solve.obj").exists()


def test_killing_a_worker_during_a_tiled_run_changes_nothing(client, tmp_path):
    from meshfilter.dask import denoise_tiled

    src = MESHES / "models" / "face.obj"
    knobs = dict(preset="organic", normal_steps=120)
    out = tmp_path / "tiled.obj"
    t = kill_one_worker_after(client, 1.0, [])
    denoise_tiled(src, out, client=client, tiles=6, **knobs)
    t.join()
    v, f = meshfilter.read(src)
    got, _ = meshfilter.read(out)
    assert np.array_equal(got, meshfilter.denoise(v, f, **knobs))
    assert sorted(os.listdir(tmp_path)) == ["tiled.obj"]  # no temporary file left


def test_killing_a_worker_between_rounds_of_guided_filtering_changes_nothing(client, cli, tmp_path):
    """cad's tiles run once per round; a worker lost in the middle (its
    cached preparation with it) is replaced, and its tasks are retried."""
    from meshfilter.dask import denoise_tiled

    src = MESHES / "models" / "face.obj"
    out = tmp_path / "tiled.obj"
    killed = []
    t = kill_one_worker_after(client, 1.0, killed)
    start = time.perf_counter()
    denoise_tiled(src, out, client=client, tiles=3, preset="cad", rounds=8)
    seconds = time.perf_counter() - start
    t.join()
    assert killed and seconds > 1.0, seconds  # the worker died during the run
    whole = tmp_path / "whole.obj"
    r = cli("denoise", src, "-o", whole, "--preset", "cad", "--rounds", "8")
    assert r.returncode == 0, r.stderr
    assert np.array_equal(meshfilter.read(out)[0], meshfilter.read(whole)[0])
