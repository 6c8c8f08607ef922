#!/usr/bin/env python3
"""Shape design by editing normals, end to end with the meshfilter CLI.

    python3 scripts/design_example.py [OUT_DIR]     (default: target/design)

A flat 60 x 60 grid gets, on every face, the normal of a Gaussian bump
(the normals tilt outwards around the centre); the boundary is fixed and
`meshfilter integrate` finds the vertex positions whose faces follow the
edited normals (phase 2 of Taubin's algorithm, solved exactly with a small
fidelity term). The script writes flat.ply, normals.ply, edited.ply (the
edited normals), dome.ply and design.png (flat grid | integrated normals),
and prints the integration report.
Only the Python standard library is needed; meshfilter is taken from
target/release (build it with `cargo build --release`).
"""
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Cargo's output folder: target/, or CARGO_TARGET_DIR when set.
TARGET = os.path.join(ROOT, os.environ.get("CARGO_TARGET_DIR", "target"))
CLI = os.path.join(TARGET, "release", "meshfilter")


def run(*args):
    out = subprocess.run([CLI, *args], check=True, capture_output=True, text=True)
    return out.stdout


def main():
    if not os.path.exists(CLI):
        sys.exit(f"{CLI} not found: build it first with `cargo build --release`")
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(TARGET, "design")
    os.makedirs(out_dir, exist_ok=True)
    p = lambda name: os.path.join(out_dir, name)
    run("generate", "grid", "--resolution", "60", "-o", p("flat.ply"), "--ascii", "--force")
    run("normals", p("flat.ply"), "-o", p("normals.ply"), "--normal-steps", "0", "--ascii", "--force")
    lines = open(p("normals.ply")).read().split("\n")
    body = lines.index("end_header") + 1
    vertex_count = int(next(l.split()[2] for l in lines if l.startswith("element vertex")))
    vertices = [tuple(map(float, l.split())) for l in lines[body : body + vertex_count]]
    # A bump: the normals of the height field z = A exp(-r^2 / 2 s^2)
    # around the centre, (-dz/dx, -dz/dy, 1) normalised, on every face.
    cx, cy, amplitude, s = 0.5, 0.5, 0.15, 0.12
    edited = 0
    for k in range(body + vertex_count, len(lines)):
        t = lines[k].split()
        if not t:
            continue
        count = int(t[0])
        corners = [vertices[int(i)] for i in t[1 : 1 + count]]
        x = sum(c[0] for c in corners) / count
        y = sum(c[1] for c in corners) / count
        z = amplitude * math.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * s * s))
        n = (z * (x - cx) / (s * s), z * (y - cy) / (s * s), 1.0)
        length = math.sqrt(sum(c * c for c in n))
        lines[k] = " ".join(t[: 1 + count] + [repr(c / length) for c in n])
        edited += 1
    open(p("edited.ply"), "w").write("\n".join(lines))
    report = run(
        "integrate", p("flat.ply"), "--normals", p("edited.ply"), "-o", p("dome.ply"),
        "--fidelity", "0.01", "--force",
    )
    print(f"edited the normals of {edited} faces")
    print(report.strip())
    run(
        "render", p("flat.ply"), p("dome.ply"), "-o", p("design.png"), "--titles",
        "flat grid,integrated edited normals", "--azimuth", "30", "--elevation", "25",
        "--edges", "--force",
    )
    print(f"wrote {p('design.png')}")


if __name__ == "__main__":
    main()
