#!/usr/bin/env python3
"""What `auto` measures against what it should have chosen (docs/quality.md,
"The noise sweep": "Why auto misses under heavy noise").

    python3 scripts/auto_choice_sweep.py [MESHFILTER_BINARY]

The models of scripts/noise_sweep.py, Gaussian and impulsive noise of
sigma in {0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0} mean edge lengths (seed 3).
Per case, from `denoise -v`: the noise estimate (sigma, normal spread),
what auto judged by (on a mesh judged whole, how well each preset
restored the two noisy proxies: the summed mean angle errors; on a large
mesh judged on a sample, each result's mean turn of the input's normals;
and cad's figure over organic's), the preset it
kept; from `compare`: the default's, cad's and organic's angle errors
against the truth, and which preset was better. The last lines: how
often the worse preset was kept, and the geometric mean of the default's
error over the better preset's.
Uses only the meshfilter binary and the standard library.
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
BIN = os.path.join(TARGET, "release", "meshfilter")
DATA = os.path.join(ROOT, "tests", "data", "meshes")
CAD = ["denoising/Fandisk0.3/Original.obj", "denoising/Block0.4/Original.obj",
       "denoising/SharpSphere0.3/Original.obj", "denoising/Twelve0.5Impulsive/Original.obj",
       "models/cylinder.obj"]
ORGANIC = ["models/stanford-bunny.obj", "models/face.obj", "models/camelhead.off", "models/spot.obj",
           "models/lilium.obj", "models/bumpy.off", "models/cow.obj"]
SIGMAS = [0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
KINDS = {"gaussian": [], "impulsive": ["--impulsive", "0.2"]}


def mf(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True)


def angle(result, truth):
    return json.loads(mf("-q", "compare", result, truth, "--json").stdout)["mean_angle_deg"]


def main():
    global BIN
    if len(sys.argv) > 1:
        BIN = sys.argv[1]
    tmp = tempfile.mkdtemp()
    noisy, out = os.path.join(tmp, "noisy.ply"), os.path.join(tmp, "out.ply")
    print(f"{'model':20} {'noise':9} {'sigma':>5} {'est.':>5} {'spread':>6} {'cad':>8} {'organic':>8}"
          f" {'ratio':>6} {'rule':7} {'kept':7} {'default':>7} {'cad':>6} {'organic':>7}  better")
    wrong, logs, worst = 0, [], 1.0
    for path in CAD + ORGANIC:
        truth = os.path.join(DATA, path)
        name = os.path.basename(os.path.dirname(path)) if path.startswith("denoising") else os.path.basename(path)
        for kind, extra in KINDS.items():
            for sigma in SIGMAS:
                mf("-q", "noise", truth, "-o", noisy, "--sigma", str(sigma), "--seed", "3", "--force", *extra)
                log = mf("-v", "denoise", noisy, "-o", out, "--force").stderr
                est = re.search(r"noise \(estimated\): ([\d.]+) mean edge.*spread ([\d.]+)°", log)
                # A mesh judged whole: the bootstrap's errors; on a sample:
                # the turns of the input's normals (sharp, smooth).
                judged = (re.search(r"cad restored the two by ([\d.]+)° of mean normal error in all, "
                                    r"organic by ([\d.]+)°", log)
                          or re.search(r"turns the input's normals by ([\d.]+)° on average, the smooth one by "
                                       r"([\d.]+)°", log))
                rule = "restore" if "restored" in judged.group(0) else "turn"
                sharp_rest, smooth_rest = float(judged.group(1)), float(judged.group(2))
                kept = "cad" if "auto chose cad" in log else "organic"
                default = angle(out, truth)
                errors = {}
                for preset in ("cad", "organic"):
                    mf("-q", "denoise", noisy, "-o", out, "--force", "--preset", preset)
                    errors[preset] = angle(out, truth)
                better = min(errors, key=errors.get)
                q = default / errors[better]
                logs.append(math.log(q))
                worst = max(worst, q)
                miss = ""
                if better != kept:
                    wrong += 1
                    miss = f"  <- missed, {errors[kept] / errors[better]:.2f}x"
                print(f"{name:20} {kind:9} {sigma:5} {float(est.group(1)):5.3f} {float(est.group(2)):6.1f}"
                      f" {sharp_rest:8.2f} {smooth_rest:8.2f} {sharp_rest / smooth_rest:6.3f} {rule:7}"
                      f" {kept:7} {default:7.2f} {errors['cad']:6.2f} {errors['organic']:7.2f}  {better}{miss}",
                      flush=True)
    print(f"\nauto kept the worse preset on {wrong} of {len(logs)} cases; the default's error over the better"
          f" preset's: geometric mean {math.exp(sum(logs) / len(logs)):.3f}, worst {worst:.2f}")


if __name__ == "__main__":
    main()
