#!/usr/bin/env python3
"""The noise sweep (issue 36, item 6; docs/quality.md, "The noise sweep"):
the default `denoise` against its two presets, the reference C++ of
GuidedDenoising (GMNF and Zheng et al.'s bilateral filter, when built) and
the best setting of a grid of peer filters, chosen against the truth.

    bench/.venv/bin/python scripts/noise_sweep.py [--quick] [--models A,B] [--out ROWS.jsonl]
    bench/.venv/bin/python scripts/noise_sweep.py --markdown ROWS.jsonl

Cases: 12 repository models (5 CAD parts, 7 organic shapes) x sigma in
{0.1, 0.2, 0.3, 0.5, 0.7} mean edge lengths x Gaussian noise along the
normals and impulsive noise (a fifth of the vertices, `noise --impulsive
0.2`), seed 3. Per case: mean face-normal angle error (degrees), E_v (mean
edge lengths) and faces flipped against the truth (`meshfilter compare`)
of the noisy input, the default (and the preset it chose), cad, organic,
GMNF, Zheng, and the oracle peer: the best of every setting of the grid
below (trimesh, Open3D, PyMeshLab, VTK's windowed sinc), each judged
against the truth, which no user has.

The peers come from bench/.venv (`bench/run.sh` makes it; VTK: `pip install
vtk`); a peer library that does not import is left out and named. The
reference C++ is used when `bench/gmnf.sh` has built it into
target/gmnf/driver. `--quick` runs three models at two levels (a check of
the script); `--models` only the models whose paths contain one of the
names. Not part of CI: it takes about half an hour.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

# The models and the noise, shared with scripts/auto_choice_sweep.py (which
# needs only the standard library).
from auto_choice_sweep import CAD, DATA, KINDS, ORGANIC, TARGET  # noqa: E402

BIN = os.path.join(TARGET, "release", "meshfilter")
DRIVER = os.path.join(TARGET, "gmnf", "driver")

SIGMAS = [0.1, 0.2, 0.3, 0.5, 0.7]
SEED = "3"


def mf(*args, stderr=False):
    done = subprocess.run([BIN, *args], check=True, capture_output=True, text=True)
    return done.stderr if stderr else done.stdout


def write_ply(path, v, faces):
    """Binary little-endian PLY, float64 positions, in the given order."""
    with open(path, "wb") as out:
        out.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\n"
                   "property double x\nproperty double y\nproperty double z\n"
                   f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n").encode())
        out.write(np.ascontiguousarray(v, dtype="<f8").tobytes())
        out.write(b"".join(bytes([len(f)]) + np.asarray(f, dtype="<i4").tobytes() for f in faces))


def write_obj(path, v, f):
    with open(path, "w") as out:
        out.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in np.asarray(v).tolist())
        out.writelines("f " + " ".join(str(i + 1) for i in face) + "\n" for face in f)


def read_ply(path):
    """Positions and faces (lists of any length) of a binary PLY as
    `meshfilter` writes it: double x, y, z, then uchar-counted int lists."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().split("\n")
    count = {l.split()[1]: int(l.split()[2]) for l in header if l.startswith("element")}
    if "property double x" not in header or "property list uchar int vertex_indices" not in header:
        raise ValueError(f"{path}: not the PLY layout this script reads")
    nv = count["vertex"]
    v = np.frombuffer(data, dtype="<f8", count=3 * nv, offset=end).reshape(nv, 3).copy()
    at, faces = end + 24 * nv, []
    for _ in range(count["face"]):
        k = data[at]
        faces.append(np.frombuffer(data, dtype="<i4", count=k, offset=at + 1).tolist())
        at += 1 + 4 * k
    return v, faces


def triangles(faces):
    """Each face as a fan of triangles (the peers take triangles only)."""
    return np.array([[f[0], f[i], f[i + 1]] for f in faces for i in range(1, len(f) - 1)], dtype=np.int64)


def measure(result, truth):
    """(angle, E_v, flipped) of `result` against `truth`, or None when
    `compare` refuses the file (NaN coordinates, say)."""
    try:
        m = json.loads(mf("-q", "compare", result, truth, "--json"))
    except subprocess.CalledProcessError:
        return None
    return m["mean_angle_deg"], m["ev_rel"], m["flipped_faces"]


def peer_grid():
    """(name, function(v, f) -> new positions) for every setting of the grid."""
    grid, missing = [], []
    try:
        import trimesh
        import trimesh.smoothing as ts

        def tm(fn, **kw):
            return lambda v, f: np.asarray(fn(trimesh.Trimesh(v.copy(), f, process=False), **kw).vertices)
        grid += [(f"trimesh laplacian x{k}", tm(ts.filter_laplacian, lamb=0.5, iterations=k)) for k in (1, 2, 3, 5, 8, 12, 20)]
        grid += [(f"trimesh taubin x{k}", tm(ts.filter_taubin, lamb=0.5, nu=0.53, iterations=k)) for k in (5, 10, 20, 40, 80)]
        grid += [(f"trimesh humphrey x{k}", tm(ts.filter_humphrey, alpha=0.1, beta=0.5, iterations=k)) for k in (5, 10, 20, 40)]
    except ImportError:
        missing.append("trimesh")
    try:
        import open3d as o3d

        def o3(method, **kw):
            def run(v, f):
                m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(f.astype(np.int32)))
                return np.asarray(getattr(m, method)(**kw).vertices)
            return run
        grid += [(f"Open3D taubin x{k}", o3("filter_smooth_taubin", number_of_iterations=k)) for k in (5, 10, 20, 50, 100)]
        grid += [(f"Open3D laplacian x{k}", o3("filter_smooth_laplacian", number_of_iterations=k, lambda_filter=0.5)) for k in (1, 2, 5, 10)]
    except ImportError:
        missing.append("open3d")
    try:
        import pymeshlab

        def ml(name, **kw):
            def run(v, f):
                ms = pymeshlab.MeshSet()
                ms.add_mesh(pymeshlab.Mesh(v, f.astype(np.int32)))
                getattr(ms, name)(**kw)
                return np.asarray(ms.current_mesh().vertex_matrix())
            return run
        grid += [(f"PyMeshLab two-step {s}/{n}", ml("apply_coord_two_steps_smoothing", stepsmoothnum=s, stepnormalnum=n))
                 for s in (1, 3, 6) for n in (5, 20, 60)]
        grid += [(f"PyMeshLab taubin x{k}", ml("apply_coord_taubin_smoothing", stepsmoothnum=k)) for k in (10, 30, 100)]
    except ImportError:
        missing.append("pymeshlab")
    try:
        import vtk
        from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy

        def sinc(passband):
            def run(v, f):
                points = vtk.vtkPoints()
                points.SetData(numpy_to_vtk(np.ascontiguousarray(v), deep=True))
                cells = vtk.vtkCellArray()
                conn = np.hstack([np.full((len(f), 1), 3), f]).astype(np.int64).ravel()
                cells.ImportLegacyFormat(numpy_to_vtkIdTypeArray(conn, deep=True))
                poly = vtk.vtkPolyData()
                poly.SetPoints(points)
                poly.SetPolys(cells)
                w = vtk.vtkWindowedSincPolyDataFilter()
                w.SetInputData(poly)
                w.SetNumberOfIterations(20)
                w.SetPassBand(passband)
                w.NormalizeCoordinatesOn()
                w.BoundarySmoothingOff()
                w.FeatureEdgeSmoothingOff()
                w.NonManifoldSmoothingOn()
                w.Update()
                return vtk_to_numpy(w.GetOutput().GetPoints().GetData()).astype(np.float64)
            return run
        grid += [(f"VTK windowed sinc {p}", sinc(p)) for p in (0.001, 0.003, 0.01, 0.03, 0.1)]
    except ImportError:
        missing.append("vtk")
    return grid, missing


def oracle(grid, v, f, truth, tmp):
    """The best setting of the grid by angle error, against the truth."""
    best = None
    out = os.path.join(tmp, "peer.ply")
    tris = triangles(f)
    for name, run in grid:
        try:
            x = run(v, tris)
        except Exception:  # a peer that fails on a mesh is skipped there
            continue
        if x.shape != v.shape or not np.all(np.isfinite(x)):
            continue
        write_ply(out, x, f)
        e = measure(out, truth)
        if e is not None and (best is None or e[0] < best[1][0]):
            best = (name, e)
    return best


def fmt(e):
    return "      —       " if e is None else f"{e[0]:6.2f} {e[1]:.4f} {e[2]:3d}"


def markdown(path):
    """The table of docs/quality.md from the rows `--out` wrote."""
    rows = [json.loads(line) for line in open(path)]

    def cell(e, bold=False):
        if e is None:
            return "—"
        text = f"{e[0]:.2f}° ({e[1]:.3f}, {e[2]})"
        return f"**{text}**" if bold else text
    print("| model | noise | σ | noisy | default [kept] | cad | organic | GMNF | Zheng | oracle peer [setting] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        best = min(r[k][0] for k in ("default", "gmnf", "zheng", "peer") if r[k] is not None)
        b = {k: r[k] is not None and r[k][0] == best for k in ("default", "gmnf", "zheng", "peer")}
        print(f"| {r['model']} | {r['noise']} | {r['sigma']} | {cell(r['noisy'])} | {cell(r['default'], b['default'])} [{r['pick']}] |"
              f" {cell(r['cad'])} | {cell(r['organic'])} | {cell(r['gmnf'], b['gmnf'])} | {cell(r['zheng'], b['zheng'])} |"
              f" {cell(r['peer'], b['peer'])} [{r['peer_setting']}] |")
    summarise(rows)


def main():
    args = sys.argv[1:]
    if "--markdown" in args:
        return markdown(args[args.index("--markdown") + 1])
    quick = "--quick" in args
    out_json = args[args.index("--out") + 1] if "--out" in args else None
    models = CAD[:2] + ORGANIC[:1] if quick else CAD + ORGANIC
    if "--models" in args:
        names = args[args.index("--models") + 1].split(",")
        models = [m for m in CAD + ORGANIC if any(n in m for n in names)]
    sigmas = [0.2, 0.5] if quick else SIGMAS
    grid, missing = peer_grid()
    if missing:
        print(f"left out (not importable): {', '.join(missing)}", file=sys.stderr)
    driver = os.access(DRIVER, os.X_OK)
    tmp = tempfile.mkdtemp()
    noisy, plain = os.path.join(tmp, "noisy.ply"), os.path.join(tmp, "noisy.obj")
    result = os.path.join(tmp, "out.ply")
    rows = []
    print("angle (degrees), E_v (mean edge lengths), flipped faces, against the truth")
    print(f"{'model':22} {'noise':9} {'sigma':>5} | {'noisy':^14} | {'default':^14} {'pick':7} | {'cad':^14} |"
          f" {'organic':^14} | {'GMNF':^14} | {'Zheng':^14} | {'oracle peer':^14} (setting)")
    for path in models:
        truth = os.path.join(DATA, path)
        name = os.path.basename(os.path.dirname(path)) if path.startswith("denoising") else os.path.basename(path)
        for kind, extra in KINDS.items():
            for sigma in sigmas:
                mf("-q", "noise", truth, "-o", noisy, "--sigma", str(sigma), "--seed", SEED, "--force", *extra)
                v, f = read_ply(noisy)
                row = {"model": name, "cad_part": path in CAD, "noise": kind, "sigma": sigma, "noisy": measure(noisy, truth)}
                log = mf("-v", "denoise", noisy, "-o", result, "--force", stderr=True)
                row["default"] = measure(result, truth)
                row["pick"] = "cad" if "auto chose cad" in log else "organic" if "auto chose organic" in log else "?"
                for preset in ("cad", "organic"):
                    mf("-q", "denoise", noisy, "-o", result, "--force", "--preset", preset)
                    row[preset] = measure(result, truth)
                for method, key in (("guided", "gmnf"), ("bilateral", "zheng")):
                    row[key] = None
                    if driver:
                        write_obj(plain, v, f)
                        ref = os.path.join(tmp, "ref.obj")
                        if os.path.exists(ref):
                            os.remove(ref)
                        done = subprocess.run([DRIVER, method, plain, ref], capture_output=True)
                        if done.returncode == 0 and os.path.exists(ref):
                            row[key] = measure(ref, truth)
                best = oracle(grid, v, f, truth, tmp)
                row["peer"], row["peer_setting"] = (best[1], best[0]) if best else (None, None)
                rows.append(row)
                if out_json:
                    with open(out_json, "a") as out:
                        out.write(json.dumps(row) + "\n")
                print(f"{name:22} {kind:9} {sigma:5} | {fmt(row['noisy'])} | {fmt(row['default'])} {row['pick']:7} |"
                      f" {fmt(row['cad'])} | {fmt(row['organic'])} | {fmt(row['gmnf'])} | {fmt(row['zheng'])} |"
                      f" {fmt(row['peer'])} ({row['peer_setting']})", flush=True)
    summarise(rows)


def summarise(rows):
    """Where the default wins and loses, as the issue's acceptance asks."""
    def others(r):
        return [r[k] for k in ("gmnf", "zheng", "peer") if r[k] is not None]
    wins = [r for r in rows if others(r) and r["default"][0] <= min(e[0] for e in others(r))]
    ev = [r for r in rows if r["gmnf"] is not None and r["default"][1] <= r["gmnf"][1]]
    flips = [r for r in rows if r["default"][2] > r["noisy"][2]]
    ratio = [r["default"][0] / min(e[0] for e in others(r)) for r in rows if others(r)]
    print(f"\ndefault's angle error <= the best other method (GMNF, Zheng, oracle peer): {len(wins)} of {len(rows)} cases;"
          f" geometric mean of default / best other {math.exp(sum(map(math.log, ratio)) / len(ratio)):.3f},"
          f" worst {max(ratio):.3f}")
    print(f"default's E_v <= GMNF's: {len(ev)} of {sum(r['gmnf'] is not None for r in rows)} cases")
    print(f"default flips more faces than the noisy input: {len(flips)} cases"
          + "".join(f"\n  {r['model']} {r['noise']} {r['sigma']}: {r['default'][2]} against {r['noisy'][2]}" for r in flips))
    for group, cad in (("CAD", True), ("organic", False)):
        sel = [r for r in rows if r["cad_part"] == cad and others(r)]
        if sel:
            g = math.exp(sum(math.log(r["default"][0] / min(e[0] for e in others(r))) for r in sel) / len(sel))
            picks = sum(r["pick"] == "cad" for r in sel)
            print(f"{group}: default / best other {g:.3f} (geometric mean of {len(sel)} cases); auto picked cad on {picks}")


if __name__ == "__main__":
    main()
