"""One plan for every front end: `meshfilter denoise IN --plan`,
`meshfilter.plan(...)` and the studio's `POST /api/plan` return the same
JSON for the same choices, an impossible combination is the same error in
all three (each spelling the knobs its own way), and the CLI and Python
write bit-identical vertices for each choice."""

import json
import pathlib
import urllib.error
import urllib.request

import numpy as np
import pytest

import meshfilter
from conftest import MESHES, cli_binary
from studio_browser import studio

MESH = MESHES / "denoising" / "Fandisk0.3" / "Noisy.obj"

# (Python knobs, CLI flags, the studio's parameters)
CHOICES = [
    ({}, [], {}),
    ({"preset": "cad"}, ["--preset", "cad"], {"preset": "cad"}),
    ({"preset": "organic", "normal_steps": 7}, ["--preset", "organic", "--normal-steps", "7"],
     {"preset": "organic", "normal-steps": 7}),
    ({"normal_weights": "guided", "range_sigma": 0.3}, ["--normal-weights", "guided", "--range-sigma", "0.3"],
     {"normal-weights": "guided", "range-sigma": 0.3}),
]


@pytest.fixture(scope="module")
def studio_url(tmp_path_factory):
    with studio(cli_binary(), str(MESH), "--save-dir", str(tmp_path_factory.mktemp("saves"))) as url:
        yield url


def post(url: str, body: dict):
    request = urllib.request.Request(url, data=json.dumps(body).encode(), method="POST",
                                     headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=120) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


@pytest.mark.parametrize("knobs,flags,params", CHOICES, ids=["default", "cad", "organic-7", "guided-range"])
def test_the_three_front_ends_resolve_the_same_plan(cli, tmp_path, studio_url, knobs, flags, params):
    r = cli("denoise", MESH, "--plan", *flags)
    assert r.returncode == 0, r.stderr
    from_cli = json.loads(r.stdout)
    v, f = meshfilter.read(MESH)
    from_python = meshfilter.plan(v, f, **knobs)
    status, from_studio = post(studio_url.rstrip("/") + "/api/plan", {"command": "denoise", "params": params})
    assert status == 200, from_studio
    assert from_cli == from_python == from_studio
    # And the same bits from the CLI and from Python.
    out = tmp_path / "out.obj"
    r = cli("denoise", MESH, "-o", out, *flags)
    assert r.returncode == 0, r.stderr
    written, _ = meshfilter.read(out)
    assert np.array_equal(written, meshfilter.denoise(v, f, **knobs))


def test_an_impossible_combination_is_the_same_error_everywhere(cli, studio_url):
    r = cli("denoise", MESH, "--plan", "--normal-mu", "-0.5")
    assert r.returncode == 2
    assert "--normal-mu applies to --normal-filter taubin only" in r.stderr
    v, f = meshfilter.read(MESH)
    with pytest.raises(ValueError, match="^normal_mu applies to normal_filter taubin only$"):
        meshfilter.plan(v, f, normal_mu=-0.5)
    status, body = post(studio_url.rstrip("/") + "/api/plan", {"command": "denoise", "params": {"normal-mu": -0.5}})
    assert status == 400
    assert "--normal-mu applies to --normal-filter taubin only" in body["error"]


def test_a_plan_is_concrete_and_writes_nothing(cli, tmp_path):
    out = tmp_path / "never.obj"
    r = cli("denoise", MESH, "--plan", "--preset", "cad", "-o", out)
    assert r.returncode == 0, r.stderr
    assert not out.exists()
    plan = json.loads(r.stdout)
    (run,) = plan["runs"]
    assert run["preset"] == "cad"
    assert run["rounds"] == 20 and run["normal_filter"]["steps"] == 1
    assert run["normal_weights"] == {"mode": "guided", "spatial_sigma": 1.0, "range_sigma": 0.35,
                                     "neighbours": "radius", "radius": 2.0}
    assert run["phase2"]["vertex_update"] == "sun" and run["choose_scale"]
    # With no choice auto keeps both candidates on a small mesh and chooses
    # while it runs.
    default = meshfilter.plan(*meshfilter.read(MESH))
    assert default["preset"] == "auto"
    assert [r["preset"] for r in default["runs"]] == ["organic", "cad"]


def noisy_box():
    """A noisy subdivided cube (auto keeps cad on it)."""
    v, f = meshfilter.read(str(MESHES / "models" / "cube.off"))
    v, f = meshfilter.subdivide(v, f, levels=3)
    return meshfilter.noise(v, f, sigma=0.2, seed=3), f


def test_every_knob_set_to_the_presets_own_value_changes_nothing():
    """Issue 38: for every knob of ``knobs()`` and every preset, the
    preset's own value (``defaults``, False for switches included) gives
    the same bits as leaving the knob out; under auto, the value of the
    preset it kept (``report=True`` says which)."""
    v, f = noisy_box()
    _, said = meshfilter.denoise(v, f, report=True)
    assert said["preset"] == "auto" and said["ran"] == "cad" and said["forced_by"] is None
    assert "cad" in said["auto"]["reason"]
    checked = 0
    for preset, own in [("fig1", "fig1"), ("organic", "organic"), ("cad", "cad"), ("auto", said["ran"])]:
        base = meshfilter.denoise(v, f, preset=preset)
        for k in meshfilter.knobs():
            if own not in k["defaults"]:
                continue
            got = meshfilter.denoise(v, f, preset=preset, **{k["name"]: k["defaults"][own]})
            assert np.array_equal(got, base), (preset, k["name"], k["defaults"][own])
            checked += 1
    assert checked >= 56, checked


def test_the_help_lists_each_presets_default(cli):
    steps = next(k for k in meshfilter.knobs() if k["name"] == "normal_steps")
    # Organic chooses its count from the noise: no fixed default to list.
    assert steps["defaults"] == {"fig1": 4, "cad": 1}
    assert "[fig1: 4; organic: chosen from the noise; cad: 1]" in steps["help"]
    r = cli("denoise", "--help")
    assert "[fig1: 4; organic: chosen from the noise; cad: 1]" in " ".join(r.stdout.split())


def test_a_knob_of_one_preset_forces_it_and_the_report_says_so():
    v, f = noisy_box()
    _, said = meshfilter.denoise(v, f, range_sigma=0.3, report=True)
    assert said["ran"] == "cad" and said["forced_by"] == "range_sigma"
    assert meshfilter.plan(v, f, range_sigma=0.3)["forced"] == {"preset": "cad", "knob": "range_sigma"}
    with pytest.raises(TypeError, match="now fix"):
        meshfilter.denoise(v, f, fixed=[0])
