#!/usr/bin/env python3
"""How close the noise estimate comes to the noise added (issue 36, item 1:
within 20 % of the truth from sigma = 0.05 to 1 mean edge length, Gaussian
and impulsive, CAD and organic shapes).

    python3 scripts/noise_estimate_sweep.py [MESHFILTER_BINARY]

The models of scripts/auto_choice_sweep.py, noise of sigma in {0.05, 0.1,
0.2, 0.3, 0.5, 0.7, 1.0} mean edge lengths along the normals (seed 3), on
every vertex or on 20 % of them (`noise --impulsive 0.2`). Per model and
kind, the clean mesh's own reading, then the estimate over the truth at
each sigma (`info --json`: sigma_mean_edges; for impulsive noise the
deviation of the thrown-off vertices), a star where it is more than 20 %
off. Then the same on a flat grid and a fine sphere, where a mesh has no
roughness of its own, with 5 % impulsive noise beside the 20 %. The last
line counts the model cases more than 20 % off.
Uses only the meshfilter binary and the standard library; about 10 s.
"""
import json
import os
import subprocess
import sys
import tempfile

# The models, the levels and the binary of auto_choice_sweep.py, beside
# this script.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from auto_choice_sweep import BIN, CAD, DATA, ORGANIC, SIGMAS  # noqa: E402


def mf(*args):
    return subprocess.run([BIN, *args], check=True, capture_output=True, text=True).stdout


def estimate(path):
    return json.loads(mf("info", path, "--json"))["noise"]


def row(label, clean, noisy, kinds):
    """Prints one line per kind; returns how many of its cases are off."""
    off = 0
    for kind, extra in kinds.items():
        cells = []
        for sigma in SIGMAS:
            mf("-q", "noise", clean, "-o", noisy, "--sigma", str(sigma), "--seed", "3", "--force", *extra)
            ratio = estimate(noisy)["sigma_mean_edges"] / sigma
            bad = not 0.8 <= ratio <= 1.2
            off += bad
            cells.append(f"{ratio:5.2f}{'*' if bad else ' '}")
        own = estimate(clean)["sigma_mean_edges"]
        print(f"{label:20} {kind:14} {own:6.3f} " + " ".join(cells), flush=True)
    return off


def main():
    global BIN
    if len(sys.argv) > 1:
        BIN = sys.argv[1]
    tmp = tempfile.mkdtemp()
    noisy = os.path.join(tmp, "noisy.ply")
    header = " ".join(f"{s:>6}" for s in SIGMAS)
    print(f"{'model':20} {'noise':14} {'clean':>6} {header}   (estimate / truth)")
    kinds = {"gaussian": [], "impulsive 20 %": ["--impulsive", "0.2"]}
    off = 0
    for path in CAD + ORGANIC:
        name = os.path.basename(os.path.dirname(path)) if path.startswith("denoising") else os.path.basename(path)
        off += row(name, os.path.join(DATA, path), noisy, kinds)
    cases = len(CAD + ORGANIC) * len(kinds) * len(SIGMAS)
    print("without a roughness of their own:")
    shapes = {"grid 150": ["grid", "--resolution", "150"], "icosphere 6": ["icosphere", "--resolution", "6"]}
    for label, args in shapes.items():
        clean = os.path.join(tmp, "shape.ply")
        mf("-q", "generate", *args, "-o", clean, "--force")
        row(label, clean, noisy, {**kinds, "impulsive 5 %": ["--impulsive", "0.05"]})
    print(f"model cases more than 20 % off: {off} of {cases}")


if __name__ == "__main__":
    main()
