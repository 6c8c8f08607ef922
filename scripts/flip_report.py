#!/usr/bin/env python3
"""Flipped faces of `denoise --preset organic` (the linear defaults), with
and without the repair.

    python3 scripts/flip_report.py [MESHFILTER_BINARY] [SIGMA]

For each model in tests/data/meshes/models with noise from `meshfilter
noise --sigma SIGMA` (default 0.3, the default seed): `denoise --preset
organic`, then the same with `--allow-flips` (the faces it turns over left as they
are). Columns: faces the run turned over by its own summary (against the
noisy input and its neighbours), the mean face-normal angle error against
the clean model in degrees and the faces flipped against the clean model
(`meshfilter compare`). Uses only the meshfilter binary and the standard
library (README, "Flipped faces").
"""
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
BIN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(TARGET, "release", "meshfilter")
SIGMA = sys.argv[2] if len(sys.argv) > 2 else "0.3"
MODELS = os.path.join(ROOT, "tests", "data", "meshes", "models")
NAMES = ["beetle.obj", "camelhead.off", "cow.obj", "face.obj", "spot.obj", "stanford-bunny.obj", "suzanne.obj", "teapot.obj"]


def mf(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True)


def main():
    tmp = tempfile.mkdtemp()
    noisy, out = os.path.join(tmp, "noisy.ply"), os.path.join(tmp, "out.ply")
    print(f"noise sigma {SIGMA}; per run: turned over (summary) / mean angle error / flipped against the truth")
    print(f"{'model':<20}{'default (repaired)':>28}{'--allow-flips':>28}")
    for name in NAMES:
        clean = os.path.join(MODELS, name)
        mf("-q", "noise", clean, "-o", noisy, "--sigma", SIGMA, "--force")
        cells = []
        for extra in ([], ["--allow-flips"]):
            summary = mf("denoise", noisy, "-o", out, "--force", "--preset", "organic", *extra).stdout
            turned = int(re.search(r"(\d+) faces flipped", summary).group(1))
            m = json.loads(mf("-q", "compare", out, clean, "--json").stdout)
            cells.append(f"{turned:>6} {m['mean_angle_deg']:>8.2f}° {m['flipped_faces']:>6}")
        print(f"{name:<20}{cells[0]:>28}{cells[1]:>28}")


if __name__ == "__main__":
    main()
