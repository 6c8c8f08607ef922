#!/usr/bin/env python3
"""An experiment for organic under heavy noise (docs/quality.md, "Taubin
steps before organic"): does smoothing the positions a little before the
paper's algorithm help, the normals then computed from less noisy faces?

    python3 scripts/presmooth_experiment.py [MESHFILTER_BINARY]

Cases: 9 repository models (7 organic shapes, Fandisk and SharpSphere) x
Gaussian noise of sigma in {0.1, 0.2, 0.3, 0.5, 0.7, 1.0} mean edge
lengths along the normals (seed 3): 54 cases. Per case, organic's own
choice of normal and vertex steps on the noisy input (from `denoise -v`),
then the same counts run on the input and on copies first smoothed by
`smooth --filter laplacian -n K` (K = 1, 2, 4) or `smooth --filter taubin
-n 2K` (Taubin's lambda|mu pairs); mean face-normal angle error and E_v
against the truth (`compare`). Prints each variant's geometric means
against the plain run, over all cases and per sigma. Uses only the
meshfilter binary and the standard library; two cases at a time, one
thread each (the same bytes on any thread count). Not part of CI: about
ten minutes.
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"), "release", "meshfilter")
DATA = os.path.join(ROOT, "tests", "data", "meshes")
MODELS = ["models/stanford-bunny.obj", "models/face.obj", "models/camelhead.off", "models/spot.obj",
          "models/lilium.obj", "models/bumpy.off", "models/cow.obj",
          "denoising/Fandisk0.3/Original.obj", "denoising/SharpSphere0.3/Original.obj"]
SIGMAS = [0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
VARIANTS = [("laplacian", 1), ("laplacian", 2), ("laplacian", 4), ("taubin", 1), ("taubin", 2), ("taubin", 4)]
ENV = dict(os.environ, RAYON_NUM_THREADS="1")


def mf(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True, env=ENV)


def errors(result, truth):
    j = json.loads(mf("-q", "compare", result, truth, "--json").stdout)
    return [j["mean_angle_deg"], j["ev_rel"]]


def case(model_sigma):
    model, sigma = model_sigma
    tmp = tempfile.mkdtemp()
    truth = os.path.join(DATA, model)
    noisy, pre, out = (os.path.join(tmp, n) for n in ("noisy.ply", "pre.ply", "out.ply"))
    mf("-q", "noise", truth, "-o", noisy, "--sigma", str(sigma), "--seed", "3", "--force")
    log = mf("-v", "denoise", noisy, "--preset", "organic", "-o", out, "--force").stderr
    steps = re.search(r"organic: (\d+) normal steps and (\d+) vertex steps", log)
    counts = ["--normal-steps", steps.group(1), "--vertex-steps", steps.group(2)]
    row = {"model": model, "sigma": sigma, "plain": errors(out, truth)}
    for kind, k in VARIANTS:
        n = k if kind == "laplacian" else 2 * k
        mf("-q", "smooth", noisy, "-n", str(n), "--filter", kind, "-o", pre, "--force")
        mf("-q", "denoise", pre, "--preset", "organic", *counts, "-o", out, "--force")
        row[f"{kind} {n}"] = errors(out, truth)
    subprocess.run(["rm", "-rf", tmp], check=True)
    return row


def geometric_mean(values):
    return math.exp(sum(map(math.log, values)) / len(values))


def main():
    global BIN
    if len(sys.argv) > 1:
        BIN = sys.argv[1]
    cases = [(m, s) for m in MODELS for s in SIGMAS]
    with ThreadPoolExecutor(2) as pool:
        rows = list(pool.map(case, cases))
    names = [f"{kind} {k if kind == 'laplacian' else 2 * k}" for kind, k in VARIANTS]
    print("angle error / E_v against organic at the same counts without the smoothing first (geometric means)")
    for scope, sel in [("all", rows)] + [(f"sigma {s}", [r for r in rows if r["sigma"] == s]) for s in SIGMAS]:
        cells = []
        for name in names:
            a = geometric_mean([r[name][0] / r["plain"][0] for r in sel])
            e = geometric_mean([r[name][1] / r["plain"][1] for r in sel])
            cells.append(f"{name}: {a:.3f}/{e:.3f}")
        print(f"{scope:10} ({len(sel)}) " + "  ".join(cells))


if __name__ == "__main__":
    main()
