#!/usr/bin/env python3
"""Guided filtering's rounds against the noise level (docs/quality.md,
"The cad preset's rounds from the noise").

    python3 scripts/cad_rounds_sweep.py [MESHFILTER_BINARY]

For the clean models of the four benchmark pairs and the cylinder, with
Gaussian noise along the normals of sigma in {0.1, 0.2, 0.3, 0.5, 0.7, 1.0}
mean edge lengths (seed 3): the noise `info` measures, and `denoise
--preset cad --rounds R` for R in {3, 5, 10, 20, 30, 40, 60}, each with the
mean face-normal angle error and E_v (`compare`) against the clean model.
Uses only the meshfilter binary and the standard library.
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
BIN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(TARGET, "release", "meshfilter")
DATA = os.path.join(ROOT, "tests", "data", "meshes")
MESHES = ["denoising/Fandisk0.3/Original.obj", "denoising/Block0.4/Original.obj",
          "denoising/SharpSphere0.3/Original.obj", "denoising/Twelve0.5Impulsive/Original.obj",
          "models/cylinder.obj"]
SIGMAS = [0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
ROUNDS = [3, 5, 10, 20, 30, 40, 60]


def mf(*args):
    return subprocess.run([BIN, "-q", *args], check=True, capture_output=True, text=True).stdout


def main():
    tmp = tempfile.mkdtemp()
    noisy, out = os.path.join(tmp, "noisy.obj"), os.path.join(tmp, "out.obj")
    for rel in MESHES:
        truth = os.path.join(DATA, rel)
        for sigma in SIGMAS:
            mf("noise", truth, "-o", noisy, "--sigma", str(sigma), "--seed", "3", "--force")
            est = json.loads(mf("info", noisy, "--json"))["noise"]
            row = []
            for r in ROUNDS:
                mf("denoise", noisy, "-o", out, "--force", "--preset", "cad", "--rounds", str(r))
                m = json.loads(mf("compare", out, truth, "--json"))
                row.append(f"{r}: {m['mean_angle_deg']:.2f}° {m['ev_rel']:.4f}")
            print(f"{rel.split('/')[-2] if 'denoising' in rel else rel:22} sigma {sigma:4} "
                  f"measured {est['sigma_mean_edges']:.3f} | " + " | ".join(row), flush=True)


if __name__ == "__main__":
    main()
