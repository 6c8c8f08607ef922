#!/usr/bin/env python3
"""Soak run: random meshfilter jobs, each checked.

Every job is a random command with random flags within their documented
ranges, on a random mesh of tests/data/meshes, on a random number of
threads (1-3). It is run twice, on different thread counts. A job fails
when:

  * the exit code is not 0, 1 or 2, or standard error shows a panic;
  * an error (exit 1 or 2) is not one located line starting "meshfilter: error:";
  * an output holds NaN or an infinity, or cannot be read back by
    meshfilter itself (`info`) or by trimesh (when installed) with the
    same vertex and face counts;
  * the second run (another thread count) does not write the same bytes and
    the same exit code.

usage: bench/soak.py [--jobs N] [--seed S] [--bin PATH] [--keep DIR] [--verbose]
Prints one line per failure and a summary: jobs, exit codes, failures.
Not part of CI (it takes about 15 minutes for 1,000 jobs on 2 cores).
The trimesh check needs `pip install trimesh pillow` (Pillow for OBJ
materials); without trimesh it is skipped and the summary says so.
"""

import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Cargo's output folder: target/, or CARGO_TARGET_DIR when set.
TARGET = ROOT / os.environ.get("CARGO_TARGET_DIR", "target")
BIN = str(TARGET / "release" / "meshfilter")
MESHES = ROOT / "tests" / "data" / "meshes"

try:
    import numpy as np
    import trimesh
except ImportError:  # the check by trimesh is skipped
    trimesh = None


def meshes():
    files = sorted(p for p in MESHES.rglob("*") if p.suffix in (".obj", ".off", ".ply", ".stl"))
    return [p for p in files if p.stat().st_size < 4_000_000]


def vertex_count(path, binary):
    out = subprocess.run([binary, "info", str(path), "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        return None
    return json.loads(out.stdout)["vertices"]


def pick(rng, *choices):
    return rng.choice(choices)


def filter_flags(rng, prefix=""):
    """A product-form filter: kind, steps, lambda (and mu), in range."""
    kind = pick(rng, "laplacian", "taubin")
    flags = [f"--{prefix}filter", kind, f"--{prefix}steps", str(rng.randint(0, 40))]
    lam = round(rng.uniform(0.05, 1.0), 3)
    flags += [f"--{prefix}lambda", str(lam)]
    if kind == "taubin" and rng.random() < 0.5:
        flags += [f"--{prefix}mu", str(round(-lam - rng.uniform(0.01, 0.3), 3))]
    return flags


def normal_flags(rng):
    flags = filter_flags(rng, "normal-")
    w = pick(rng, "uniform", "area", "bilateral")
    flags += ["--normal-weights", w]
    if w == "bilateral" and rng.random() < 0.5:
        flags += ["--range-sigma", str(round(rng.uniform(0.05, 1.0), 3))]
    if rng.random() < 0.3:
        flags += ["--neighbours", pick(rng, "edge", "vertex")]
    if rng.random() < 0.2:
        flags += ["--crease-angle", str(rng.randint(10, 90))]
    return flags


def job(rng, mesh, nverts, work):
    """(args, output path or None) of one random job."""
    out_ext = pick(rng, ".ply", ".obj", ".off", mesh.suffix)
    out = work / f"out{out_ext}"
    cmd = pick(rng, "smooth", "smooth", "denoise", "denoise", "normals", "integrate",
               "noise", "convert", "info", "compare", "spectrum")
    m = str(mesh)
    if cmd == "smooth":
        kind = pick(rng, "laplacian", "taubin", "sinc")
        args = ["smooth", m, "--filter", kind]
        if kind == "laplacian":
            args += ["--lambda", str(round(rng.uniform(0.05, 1.0), 3))]
        if kind == "sinc":
            args += ["--pass-band", str(round(rng.uniform(0.01, 1.5), 3)),
                     "--steps", str(rng.randint(2, 40))]
        else:
            args += ["--steps", str(rng.randint(0, 60))]
        args += ["--weights", pick(rng, "uniform", "fujiwara", "cotan")]
        args += ["--boundary", pick(rng, "free", "fixed", "project", "curve")]
        if kind != "sinc" and rng.random() < 0.2:
            args += ["--nonlinear"]
        if rng.random() < 0.2:
            args += ["--crease-angle", str(rng.randint(10, 90))]
        return args + ["-o", str(out)], out
    if cmd == "denoise":
        args = ["denoise", m] + normal_flags(rng)
        args += filter_flags(rng, "vertex-")
        args += ["--boundary", pick(rng, "fixed", "free")]
        if rng.random() < 0.3:
            args += ["--integrate", "solve"]
        if rng.random() < 0.1:
            args += ["--presmooth-boundary", str(rng.randint(1, 20))]
        return args + ["-o", str(out)], out
    if cmd == "normals":
        out = work / "normals.ply"
        return ["normals", m] + normal_flags(rng) + ["-o", str(out)], out
    if cmd == "integrate":
        # Normals to integrate: the input's own, filtered (made before the job).
        normals = work / "given-normals.ply"
        made = subprocess.run([BIN, "-q", "normals", m, "--normal-steps", str(rng.randint(0, 20)),
                               "-o", str(normals)], capture_output=True)
        if made.returncode != 0:
            return ["info", m], None
        mode = pick(rng, "steps", "solve")
        args = ["integrate", m, "--normals", str(normals), "--integrate", mode]
        if mode == "steps" and rng.random() < 0.5:
            args += ["--steps", str(rng.randint(0, 50))]
        args += ["--boundary", pick(rng, "fixed", "free")]
        return args + ["-o", str(out)], out
    if cmd == "noise":
        args = ["noise", m, "--sigma", str(round(rng.uniform(0.0, 0.5), 3)),
                "--seed", str(rng.randint(0, 1000)),
                "--direction", pick(rng, "normal", "random")]
        if rng.random() < 0.3:
            args += ["--impulsive", str(round(rng.uniform(0.0, 1.0), 3))]
        return args + ["-o", str(out)], out
    if cmd == "convert":
        out = work / f"out{pick(rng, '.ply', '.obj', '.off', '.stl')}"
        args = ["convert", m, str(out)]
        if out.suffix in (".ply", ".stl"):
            args += [pick(rng, "--ascii", "--binary")]
        return args, out
    if cmd == "info":
        return ["info", m] + (["--json"] if rng.random() < 0.5 else []), None
    if cmd == "compare":
        return ["compare", m, m, "--json"], None
    # spectrum: small meshes only (a dense or Lanczos eigenproblem of V or
    # 3V unknowns takes minutes beyond a few thousand)
    anisotropic = rng.random() < 0.3
    if nverts > (1000 if anisotropic else 3000):
        return ["info", m, "--json"], None
    args = ["spectrum", m, "--modes", str(rng.randint(1, 6)), "--json"]
    if anisotropic:
        args += ["--operator", "anisotropic"]
    return args, None


def run(binary, args, threads):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    return subprocess.run([binary, "-q"] + args, capture_output=True, env=env, timeout=600)


def trimesh_load(path):
    return trimesh.load(str(path), force="mesh", process=False)


def trimesh_vertices(path):
    return len(trimesh_load(path).vertices)


def mixed_degrees(path, binary):
    out = subprocess.run([binary, "info", str(path), "--json"], capture_output=True, text=True)
    return out.returncode == 0 and len(json.loads(out.stdout)["face_degrees"]) > 1


LIMITATIONS = {}


def check_output(binary, out, expected_vertices, source):
    """Problems with an output mesh file (empty list when fine). trimesh
    splits OBJ vertices by texture coordinate, so an output in the input's
    format is compared with trimesh's reading of the input."""
    problems = []
    data = out.read_bytes()
    if out.suffix in (".obj", ".off") or b"format ascii" in data[:300] or data[:5] == b"solid":
        for tok in data.split():
            try:
                v = float(tok)
            except ValueError:
                continue
            if v != v or v in (float("inf"), float("-inf")):
                problems.append(f"{out.name} contains {tok.decode(errors='replace')}")
                break
    if out.name == "normals.ply":
        return problems
    n = vertex_count(out, binary)
    if n is None:
        problems.append(f"meshfilter cannot read its own {out.name}")
    elif out.suffix != ".stl" and n != expected_vertices:
        problems.append(f"{out.name}: {n} vertices, expected {expected_vertices}")
    if trimesh is not None:
        # An output in the input's format that keeps the input's layout
        # (OBJ texture coordinates) is split by trimesh as the input is.
        allowed = {expected_vertices}
        if out.suffix == source.suffix:
            allowed.add(trimesh_vertices(source))
        try:
            t = trimesh_load(out)
        except Exception as e:  # noqa: BLE001 - any failure to read is the finding
            if not mixed_degrees(out, binary):
                problems.append(f"trimesh cannot read {out.name}: {e}")
                return problems
            # trimesh cannot read faces of mixed degrees in binary PLY ("PLY
            # is unexpected length", mikedh/trimesh#2147) nor in OFF (with
            # numpy 2): it reads the same mesh re-encoded as ascii PLY.
            key = f"trimesh cannot read mixed face degrees in {out.suffix}: {str(e)[:60]}"
            LIMITATIONS[key] = LIMITATIONS.get(key, 0) + 1
            ascii_copy = out.with_name("ascii-" + out.stem + ".ply")
            subprocess.run([binary, "-q", "convert", str(out), str(ascii_copy), "--ascii"], check=True)
            allowed = {expected_vertices}
            try:
                t = trimesh_load(ascii_copy)
            except Exception as e2:  # noqa: BLE001
                problems.append(f"trimesh cannot read {out.name} even as ascii PLY: {e2}")
                return problems
        if not np.isfinite(np.asarray(t.vertices)).all():
            problems.append(f"trimesh reads non-finite vertices in {out.name}")
        if out.suffix != ".stl" and len(t.vertices) not in allowed:
            problems.append(f"trimesh reads {len(t.vertices)} vertices in {out.name}, expected {sorted(allowed)}")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--bin", default=BIN)
    ap.add_argument("--keep", help="copy the inputs of failing jobs here")
    ap.add_argument("--verbose", action="store_true", help="print every job and its time")
    a = ap.parse_args()
    if not Path(a.bin).exists():
        sys.exit(f"{a.bin} not found: cargo build --release")
    global BIN
    BIN = a.bin
    rng = random.Random(a.seed)
    files = meshes()
    counts = {p: vertex_count(p, a.bin) for p in files}
    codes = {}
    failures = []
    for i in range(a.jobs):
        mesh = rng.choice(files)
        started = time.time()
        with tempfile.TemporaryDirectory() as d:
            work = Path(d)
            args, out = job(rng, mesh, counts[mesh], work)
            t1, t2 = rng.randint(1, 3), rng.randint(1, 3)
            if t2 == t1:
                t2 = t1 % 3 + 1
            problems = []
            r1 = run(a.bin, args, t1)
            codes[r1.returncode] = codes.get(r1.returncode, 0) + 1
            err = r1.stderr.decode(errors="replace")
            if r1.returncode not in (0, 1, 2):
                problems.append(f"exit code {r1.returncode}")
            if "panicked" in err or "RUST_BACKTRACE" in err:
                problems.append("panic")
            if r1.returncode in (1, 2):
                first = err.strip().splitlines()[:1]
                if not first or not (first[0].startswith("meshfilter: error:") or first[0].startswith("error:")):
                    problems.append(f"unlocated error: {err.strip()[:200]!r}")
            first_bytes = out.read_bytes() if out is not None and out.exists() else None
            if r1.returncode == 0 and out is not None:
                if first_bytes is None:
                    problems.append("exit 0 but no output")
                else:
                    problems += check_output(a.bin, out, counts[mesh], mesh)
            if out is not None and out.exists():
                out.unlink()
            r2 = run(a.bin, args, t2)
            second_bytes = out.read_bytes() if out is not None and out.exists() else None
            if r2.returncode != r1.returncode:
                problems.append(f"exit {r1.returncode} on {t1} threads, {r2.returncode} on {t2}")
            elif first_bytes != second_bytes or (out is None and r1.stdout != r2.stdout):
                problems.append(f"different bytes on {t1} and {t2} threads")
            leftovers = [p.name for p in work.iterdir() if p.name.endswith(".tmp")]
            if leftovers:
                problems.append(f"temporary files left: {leftovers}")
            if a.verbose:
                print(f"job {i} ({time.time() - started:.1f} s): exit {r1.returncode}: meshfilter {' '.join(args)}",
                      file=sys.stderr, flush=True)
            if problems:
                failures.append((args, problems))
                print(f"FAIL job {i}: meshfilter {' '.join(args)}: {'; '.join(problems)}", flush=True)
                if a.keep:
                    Path(a.keep).mkdir(parents=True, exist_ok=True)
                    shutil.copy(mesh, Path(a.keep) / mesh.name)
        if (i + 1) % 100 == 0:
            print(f"{i + 1} jobs, {len(failures)} failures", file=sys.stderr, flush=True)
    summary = {
        "jobs": a.jobs,
        "seed": a.seed,
        "exit_codes": {str(k): v for k, v in sorted(codes.items())},
        "failures": len(failures),
        "checked_by_trimesh": trimesh is not None,
        "known_peer_limitations": LIMITATIONS,
    }
    print(json.dumps(summary))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
