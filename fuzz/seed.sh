#!/usr/bin/env bash
# Seeds each target's corpus (fuzz/corpus/<target>/) from the test meshes:
# the small ones as they are, and every mesh written in each format by the
# CLI (binary and ascii PLY, ascii and binary STL, glTF and GLB), so that every reader
# path starts covered.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/target/release/meshfilter}"
meshes="$root/tests/data/meshes/models"
for t in obj ply off stl gltf glb; do mkdir -p "$root/fuzz/corpus/$t"; done
for m in cube.off 2triangles.off bumpy.off decimated-knight.off cylinder.obj suzanne.obj; do
    name="${m%.*}"
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/obj/$name.obj" --force
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/off/$name.off" --force
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/ply/$name-bin.ply" --binary --force
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/ply/$name-ascii.ply" --ascii --force
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/stl/$name-bin.stl" --binary --force
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/stl/$name-ascii.stl" --ascii --force
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/gltf/$name.gltf" --force
    "$bin" -q convert "$meshes/$m" "$root/fuzz/corpus/glb/$name.glb" --force
done
echo "seeded fuzz/corpus/{obj,ply,off,stl,gltf,glb}"
