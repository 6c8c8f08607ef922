#!/usr/bin/env bash
# Runs a fixed set of CLI jobs on every test mesh and prints one line per
# output file or report: its name and SHA-256. Two builds agree bit for bit
# when the printed lists are equal:
#
#   scripts/cli_outputs.sh OLD/meshfilter > old.txt
#   scripts/cli_outputs.sh NEW/meshfilter > new.txt
#   diff old.txt new.txt
#
# Usage: scripts/cli_outputs.sh [BINARY] [MESH_DIR]
# (defaults: target/release/meshfilter and tests/data/meshes). One thread
# (RAYON_NUM_THREADS=1), so that the comparison does not depend on
# scheduling.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$(realpath "${1:-${CARGO_TARGET_DIR:-$root/target}/release/meshfilter}")"
meshes="$(realpath "${2:-$root/tests/data/meshes}")"
export RAYON_NUM_THREADS=1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
run() { # name, then the command's arguments; records stdout and exit code
    local name="$1"; shift
    local rc=0
    "$bin" -q "$@" >"$name.stdout" 2>/dev/null || rc=$?
    echo "$rc" >"$name.rc"
}
n=0
while IFS= read -r mesh; do
    n=$((n + 1))
    m="m$n"
    run "$m.info" info --json "$mesh"
    run "$m.smooth" smooth "$mesh" -o "$m.smooth.ply" --binary
    run "$m.smooth-fuj" smooth "$mesh" -o "$m.smooth-fuj.ply" --binary --weights fujiwara --steps 6 --boundary fixed
    run "$m.smooth-cot" smooth "$mesh" -o "$m.smooth-cot.ply" --binary --weights cotan --nonlinear --crease-angle 40
    run "$m.smooth-sinc" smooth "$mesh" -o "$m.smooth-sinc.ply" --binary --filter sinc --steps 8 --boundary project
    run "$m.normals" normals "$mesh" -o "$m.normals.ply"
    run "$m.normals-bil" normals "$mesh" -o "$m.normals-bil.ply" --normal-weights bilateral --crease-angle 50
    run "$m.denoise" denoise "$mesh" -o "$m.denoise.ply" --binary
    run "$m.denoise-fig1" denoise "$mesh" -o "$m.denoise-fig1.ply" --binary --preset fig1
    run "$m.denoise-solve" denoise "$mesh" -o "$m.denoise-solve.ply" --binary --integrate solve
    run "$m.integrate" integrate "$mesh" -o "$m.integrate.ply" --binary
    run "$m.noise" noise "$mesh" -o "$m.noise.ply" --binary --sigma 0.2 --seed 7
    run "$m.compare" compare --json "$m.smooth.ply" "$mesh"
    run "$m.spectrum" spectrum "$mesh" --modes 6 --json
    run "$m.render" render "$mesh" -o "$m.render.png" --size 200
done < <(find "$meshes" -type f \( -name '*.obj' -o -name '*.off' -o -name '*.ply' -o -name '*.stl' \) | sort)
run demo demo -o demo
for f in $(find . -type f | sort); do
    echo "$(sha256sum "$f" | cut -c1-16) $f"
done
