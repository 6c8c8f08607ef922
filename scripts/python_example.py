#!/usr/bin/env python3
"""The README's Python example: a noisy CAD part loaded with trimesh,
denoised with meshfilter, rendered side by side (faces coloured by normal
error against the clean part) into docs/python.png.

  target/pyenv/bin/python scripts/python_example.py   # after scripts/test-python.sh
"""

import os
import struct
import zlib

import numpy as np
import trimesh

import meshfilter

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
pair = os.path.join(ROOT, "tests", "data", "meshes", "denoising", "Fandisk0.3")

noisy = trimesh.load(os.path.join(pair, "Noisy.obj"), process=False)
clean = trimesh.load(os.path.join(pair, "Original.obj"), process=False)
v, f = meshfilter.from_trimesh(noisy)

paper = meshfilter.denoise(v, f)                                  # the paper's defaults
bilateral = meshfilter.denoise(v, f, normal_weights="bilateral",  # sharp edges kept
                               normal_steps=20, normal_lambda=1.0, neighbours="vertex")
for name, x in [("noisy", v), ("denoise()", paper), ("bilateral", bilateral)]:
    c = meshfilter.compare(x, f, clean.vertices)
    print(f"{name:10s} normal error {c['mean_angle_deg']:6.2f} deg   E_v/edge {c['ev_rel']:.4f}")

image = meshfilter.render([(v, f), (paper, f), (bilateral, f)], size=(360, 360),
                          titles=["noisy", "denoise()", "bilateral"], truth=clean.vertices,
                          azimuth=-30, elevation=25)


def png(rgb: np.ndarray) -> bytes:
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


out = os.path.join(ROOT, "docs", "python.png")
with open(out, "wb") as fh:
    fh.write(png(image))
print("wrote", out)
