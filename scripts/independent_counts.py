#!/usr/bin/env python3
"""Independent topology counts for every mesh in tests/data/meshes.

Writes crates/meshfilter-cli/tests/golden/info_counts.json, which the CLI
test `info_matches_independent_counts` compares with `meshfilter info --json`.

Independence: positions and face lists are read here by a separate minimal
parser (trimesh's OBJ loader re-indexes vertices by texture coordinate and
drops unreferenced ones, so it cannot be used for index-exact counts); the
counts are then computed by trimesh (triangle meshes: edges_unique,
group_rows, graph.connected_components) or, for polygon meshes, which trimesh
would triangulate, by numpy on the polygon edge list.

Usage: bench/.venv/bin/python scripts/independent_counts.py [MESH_DIR]
"""
import json
import os
import sys

import numpy as np
import trimesh


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append([float(x) for x in t[1:4]])
            elif t[0] == "f":
                idx = []
                for c in t[1:]:
                    i = int(c.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                faces.append(idx)
    return np.array(verts, dtype=float), faces


def read_off(path):
    lines = []
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if line:
                lines.append(line)
    head = lines[0].split()
    rest = lines[1:]
    if len(head) > 1:
        counts = head[1:]
    else:
        counts, rest = rest[0].split(), rest[1:]
    nv, nf = int(counts[0]), int(counts[1])
    verts = np.array([[float(x) for x in l.split()[:3]] for l in rest[:nv]])
    faces = []
    for l in rest[nv : nv + nf]:
        t = [int(x) for x in l.split()]
        faces.append(t[1 : 1 + t[0]])
    return verts, faces


def counts(verts, faces):
    tri = all(len(f) == 3 for f in faces)
    referenced = np.unique(np.concatenate([np.array(f) for f in faces]))
    if tri:
        m = trimesh.Trimesh(verts, np.array(faces), process=False, validate=False)
        edges_sorted = m.edges_sorted
        unique = m.edges_unique
        _, edge_count = np.unique(edges_sorted, axis=0, return_counts=True)
        boundary = len(trimesh.grouping.group_rows(edges_sorted, require_count=1))
        comps = trimesh.graph.connected_components(unique, nodes=referenced, min_len=1)
    else:
        e = np.array([[f[k], f[(k + 1) % len(f)]] for f in faces for k in range(len(f))])
        e.sort(axis=1)
        unique, edge_count = np.unique(e, axis=0, return_counts=True)
        boundary = int((edge_count == 1).sum())
        comps = trimesh.graph.connected_components(unique, nodes=referenced, min_len=1)
    return {
        "vertices": int(len(verts)),
        "faces": len(faces),
        "edges": int(len(unique)),
        "boundary_edges": int(boundary),
        "singular_edges": int((edge_count >= 3).sum()),
        "components": len(comps),
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    meshes = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "tests", "data", "meshes")
    result = {}
    for root, _, files in sorted(os.walk(meshes)):
        for name in sorted(files):
            path = os.path.join(root, name)
            rel = os.path.relpath(path, meshes)
            if name.endswith(".obj"):
                v, f = read_obj(path)
            elif name.endswith(".off"):
                v, f = read_off(path)
            else:
                continue
            result[rel] = counts(v, f)
            print(rel, result[rel])
    out = os.path.join(here, "..", "crates", "meshfilter-cli", "tests", "golden", "info_counts.json")
    with open(out, "w") as f:
        json.dump(result, f, indent=1, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main()
