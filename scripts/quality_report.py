#!/usr/bin/env python3
"""Quality report on tests/data/meshes/denoising (README table).

    python3 scripts/quality_report.py [MESHFILTER_BINARY]

For every noisy / ground-truth pair: the noisy input, the best of a small
grid of Laplacian (lambda 0.5) and Taubin (paper's lambda|mu) smoothing, the
paper's algorithm on a grid of normal x vertex steps (uniform weights), its
defaults, Fig. 1, and bilateral normal weights with Zheng et al.'s schedule
(bilateral weights, lambda = 1, faces sharing a vertex, 20 normal steps,
10 vertex steps), guided normal filtering at the reference code's scale
(`--preset cad --spatial-sigma 1`: Zhang et al. 2015 with its reference code's
parameters and schedule), `--preset cad` (guided filtering choosing its
spatial scale, with the scale it kept) with its whole-process time (load,
filter, write; median of 3 runs), and `--preset auto` with the preset it
kept. Metric: mean face-normal angle error in degrees (`meshfilter
compare`); E_v relative to the mean edge length in brackets; then the
flipped faces of five columns. Uses only the meshfilter binary and the
standard library.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Cargo's output folder: target/, or CARGO_TARGET_DIR when set.
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
BIN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(TARGET, "release", "meshfilter")
DATA = os.environ.get("MESHFILTER_MESHES", os.path.join(ROOT, "tests", "data", "meshes"))
PAIRS = ["Fandisk0.3", "Block0.4", "SharpSphere0.3", "Twelve0.5Impulsive"]


def mf(*args):
    return subprocess.run([BIN, "-q", *args], check=True, capture_output=True, text=True).stdout


def metrics(result, truth):
    return json.loads(mf("compare", result, truth, "--json"))


def best(noisy, truth, out, runs):
    results = []
    for label, args in runs:
        mf(*args[0:1], noisy, "-o", out, "--force", *args[1:])
        m = metrics(out, truth)
        results.append((m["mean_angle_deg"], m["ev_rel"], label, m["flipped_faces"]))
    return min(results)


def main():
    tmp = tempfile.mkdtemp()
    out = os.path.join(tmp, "out.obj")
    rows = []
    for pair in PAIRS:
        noisy = os.path.join(DATA, "denoising", pair, "Noisy.obj")
        truth = os.path.join(DATA, "denoising", pair, "Original.obj")
        m = metrics(noisy, truth)
        row = {"pair": pair, "noisy": (m["mean_angle_deg"], m["ev_rel"], "", m["flipped_faces"])}
        steps = [2, 5, 10, 20]
        row["laplacian"] = best(noisy, truth, out, [(f"{s} steps", ["smooth", "--filter", "laplacian", "--lambda", "0.5", "--steps", str(s)]) for s in steps])
        row["taubin"] = best(noisy, truth, out, [(f"{s} steps", ["smooth", "--steps", str(s)]) for s in steps])
        grid = [(f"{ns}+{vs}", ["denoise", "--preset", "organic", "--normal-steps", str(ns), "--vertex-steps", str(vs)]) for ns in [4, 10, 20, 40] for vs in [10, 20]]
        row["paper_grid"] = best(noisy, truth, out, grid)
        row["defaults"] = best(noisy, truth, out, [("", ["denoise", "--preset", "organic"])])
        row["fig1"] = best(noisy, truth, out, [("", ["denoise", "--preset", "fig1"])])
        row["guided"] = best(noisy, truth, out, [("", ["denoise", "--preset", "cad", "--spatial-sigma", "1"])])
        said = subprocess.run([BIN, "-v", "denoise", noisy, "-o", out, "--force", "--preset", "cad"],
                              check=True, capture_output=True, text=True).stderr
        m = metrics(out, truth)
        scale = "wide" if "kept the wide spatial scale" in said else "standard"
        row["cad"] = (m["mean_angle_deg"], m["ev_rel"], scale, m["flipped_faces"])
        ran = subprocess.run([BIN, "denoise", noisy, "-o", out, "--force", "--preset", "auto"],
                             check=True, capture_output=True, text=True)
        # The summary line (stdout) names the preset auto kept.
        chose = ran.stdout + ran.stderr
        m = metrics(out, truth)
        label = "cad" if "auto chose cad" in chose else "organic"
        row["auto"] = (m["mean_angle_deg"], m["ev_rel"], label, m["flipped_faces"])
        times = []
        for _ in range(3):
            start = time.perf_counter()
            mf("denoise", noisy, "-o", out, "--force", "--preset", "cad")
            times.append(time.perf_counter() - start)
        row["cad_time"] = statistics.median(times)
        row["bilateral"] = best(noisy, truth, out, [("", ["denoise", "--normal-weights", "bilateral", "--normal-lambda", "1", "--neighbours", "vertex", "--normal-steps", "20", "--vertex-steps", "10"])])
        rows.append(row)
        print(pair, "done", file=sys.stderr)
    cols = ["noisy", "laplacian", "taubin", "paper_grid", "defaults", "fig1", "bilateral", "guided", "cad", "auto"]
    heads = ["noisy input", "best Laplacian", "best Taubin", "paper, best of grid", "paper, defaults", "paper, Fig. 1", "bilateral (Zheng schedule)", "guided, reference scale", "`--preset cad` [scale]", "`--preset auto` [kept]"]
    print("| pair | " + " | ".join(heads) + " | `--preset cad` time |")
    print("|---" * (len(cols) + 2) + "|")
    for row in rows:
        cells = []
        for c in cols:
            angle, ev, label, _ = row[c]
            cells.append(f"{angle:.2f}° ({ev:.3f})" + (f" [{label}]" if label else ""))
        print(f"| {row['pair']} | " + " | ".join(cells) + f" | {row['cad_time']:.2f} s |")
    print()
    flips = ["noisy", "defaults", "bilateral", "guided", "cad"]
    print("Faces whose normal is more than 90° from the truth's (`compare`'s flipped faces):")
    print()
    print("| pair | " + " | ".join(heads[cols.index(c)] for c in flips) + " |")
    print("|---" * (len(flips) + 1) + "|")
    for row in rows:
        print(f"| {row['pair']} | " + " | ".join(str(row[c][3]) for c in flips) + " |")


if __name__ == "__main__":
    main()
