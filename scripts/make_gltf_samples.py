#!/usr/bin/env python3
"""Makes the glTF test files of tests/data/meshes/gltf from meshes of the
repository, with trimesh (an independent writer): a GLB with texture
coordinates, normals and a material (spot), and a .gltf with its buffer in a
separate .bin files (fandisk/, as trimesh names them).

usage: target/pyenv/bin/python scripts/make_gltf_samples.py
"""
import os

import trimesh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODELS = os.path.join(ROOT, "tests", "data", "meshes", "models")
OUT = os.path.join(ROOT, "tests", "data", "meshes", "gltf")


def main():
    os.makedirs(OUT, exist_ok=True)
    spot = trimesh.load(os.path.join(MODELS, "spot.obj"), process=False, force="mesh")
    spot.export(os.path.join(OUT, "spot.glb"))
    fandisk = trimesh.load(os.path.join(MODELS, "fandisk.obj"), process=False, force="mesh")
    files = trimesh.exchange.gltf.export_gltf(fandisk, include_normals=True)
    os.makedirs(os.path.join(OUT, "fandisk"), exist_ok=True)
    for name, data in files.items():
        name = "fandisk.gltf" if name == "model.gltf" else name
        with open(os.path.join(OUT, "fandisk", name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
