#!/usr/bin/env python3
"""The organic preset's choice of normal steps against fixed counts
(docs/quality.md, "Strength from the noise").

    python3 scripts/organic_strength_sweep.py [--impulsive FRACTION] [--against OLD_BINARY] [MESHFILTER_BINARY]

For 12 repository models and Gaussian noise along the normals of
sigma in {0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0} mean edge lengths (seed 3):
`denoise --preset organic` with each fixed count of normal steps of a grid
and with the count it chooses from the noise; the mean face-normal angle
error and E_v (`compare`) against the clean model. Prints one line per
case and the geometric means of default / best of the grid and default /
10 steps. With --impulsive FRACTION the noise moves only that fraction of
the vertices (`noise --impulsive`). With --against OLD_BINARY the grid is
skipped and each case compares the preset's own choice of this build with
that of OLD_BINARY (another build), the way docs/quality.md compares the
strength rules. Uses only the meshfilter binary and the standard library.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
ARGS = sys.argv[1:]
IMPULSIVE = []
if ARGS[:1] == ["--impulsive"]:
    IMPULSIVE, ARGS = ["--impulsive", ARGS[1]], ARGS[2:]
AGAINST = None
if ARGS[:1] == ["--against"]:
    AGAINST, ARGS = ARGS[1], ARGS[2:]
BIN = ARGS[0] if ARGS else os.path.join(TARGET, "release", "meshfilter")
MODELS = os.path.join(ROOT, "tests", "data", "meshes", "models")
MESHES = ["stanford-bunny.obj", "spot.obj", "lilium.obj", "camelhead.off", "face.obj", "cow.obj",
          "beetle.obj", "fandisk.obj", "suzanne.obj", "teapot.obj", "bumpy.off", "cylinder.obj"]
SIGMAS = [0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0]
GRID = [1, 2, 3, 4, 6, 8, 10, 16, 23, 32, 45, 64, 90]


def mf(*args):
    return subprocess.run([BIN, "-q", *args], check=True, capture_output=True, text=True).stdout


def errors(result, truth):
    m = json.loads(mf("compare", result, truth, "--json"))
    return m["mean_angle_deg"], m["ev_rel"]


def gmean(xs):
    return math.exp(sum(math.log(x) for x in xs) / len(xs))


def against(old):
    """This build's choice against `old`'s on every case."""
    tmp = tempfile.mkdtemp()
    noisy, out = os.path.join(tmp, "noisy.obj"), os.path.join(tmp, "out.obj")
    angle, ev, worse, ev_worse, better, ev_better = [], [], 0, 0, 0, 0
    print(f"{'mesh':20} {'sigma':>5} {'old':>7} {'new':>7} {'old E_v':>8} {'new E_v':>8}")
    for name in MESHES:
        truth = os.path.join(MODELS, name)
        for sigma in SIGMAS:
            mf("noise", truth, "-o", noisy, "--sigma", str(sigma), "--seed", "3", "--force", *IMPULSIVE)
            got = []
            for binary in (old, BIN):
                subprocess.run([binary, "-q", "denoise", noisy, "-o", out, "--force", "--preset",
                                "organic"], check=True, capture_output=True)
                got.append(errors(out, truth))
            (a0, e0), (a1, e1) = got
            angle.append(a1 / a0)
            ev.append(e1 / e0)
            worse += a1 > 1.02 * a0
            better += a1 < 0.98 * a0
            ev_worse += e1 > 1.02 * e0
            ev_better += e1 < 0.98 * e0
            print(f"{name:20} {sigma:5} {a0:7.2f} {a1:7.2f} {e0:8.4f} {e1:8.4f}", flush=True)
    print(f"\n{len(angle)} cases: angle error / old {gmean(angle):.3f} (geometric mean, worst "
          f"{max(angle):.2f}), more than 2 % better on {better}, worse on {worse}; E_v / old "
          f"{gmean(ev):.3f} (worst {max(ev):.2f}), more than 2 % better on {ev_better}, worse on "
          f"{ev_worse}")


def main():
    if AGAINST:
        return against(AGAINST)
    tmp = tempfile.mkdtemp()
    noisy, out = os.path.join(tmp, "noisy.obj"), os.path.join(tmp, "out.obj")
    to_best, to_ten, ev_to_ten, ten_to_best, worse, ev_worse = [], [], [], [], 0, 0
    print(f"{'mesh':20} {'sigma':>5} {'steps':>5} {'angle':>7} {'best':>7} {'@best':>5} {'10 st.':>7}"
          f" {'E_v':>7} {'E_v 10':>7}")
    for name in MESHES:
        truth = os.path.join(MODELS, name)
        for sigma in SIGMAS:
            mf("noise", truth, "-o", noisy, "--sigma", str(sigma), "--seed", "3", "--force", *IMPULSIVE)
            grid = {}
            for k in GRID:
                mf("denoise", noisy, "-o", out, "--force", "--preset", "organic",
                   "--normal-steps", str(k))
                grid[k] = errors(out, truth)
            said = subprocess.run([BIN, "denoise", noisy, "-o", out, "--force", "--preset", "organic",
                                   "-v"], check=True, capture_output=True, text=True).stderr
            steps = next((line.split("organic: ")[1].split()[0] for line in said.splitlines()
                          if "organic: " in line and "normal steps" in line), "?")
            angle, ev = errors(out, truth)
            k_best = min(GRID, key=lambda k: grid[k][0])
            to_best.append(angle / grid[k_best][0])
            to_ten.append(angle / grid[10][0])
            ten_to_best.append(grid[10][0] / grid[k_best][0])
            ev_to_ten.append(ev / grid[10][1])
            worse += angle > 1.02 * grid[10][0]
            ev_worse += ev > 1.02 * grid[10][1]
            print(f"{name:20} {sigma:5} {steps:>5} {angle:7.2f} {grid[k_best][0]:7.2f} {k_best:5}"
                  f" {grid[10][0]:7.2f} {ev:7.4f} {grid[10][1]:7.4f}", flush=True)
    n = len(to_best)
    print(f"\n{n} cases: angle error / best fixed count {gmean(to_best):.3f} (geometric mean, worst "
          f"{max(to_best):.2f}); / 10 steps {gmean(to_ten):.3f}, more than 2 % worse on {worse}; "
          f"E_v / 10 steps {gmean(ev_to_ten):.3f}, more than 2 % worse on {ev_worse}; 10 steps / best "
          f"{gmean(ten_to_best):.3f}")


if __name__ == "__main__":
    main()
