#!/usr/bin/env bash
# Times `meshfilter denoise --preset cad` (guided weights, the preset whose
# neighbourhoods follow the faces sharing a vertex) on fans of N triangles
# around one vertex, the fan-triangulated cap of a CAD cylinder at its
# extreme (valence N); wall time and peak memory from GNU time, one run
# each; then closed cylinders with such caps. docs/performance.md ("High
# valence") quotes it.
#   bench/fan.sh [N ...]        (default: 2000 10000 100000)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p meshfilter-cli
bin="${CARGO_TARGET_DIR:-target}/release/meshfilter"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(2000 10000 100000)
for size in "${sizes[@]}"; do
  python3 - "$size" "$work/fan.obj" <<'PY'
import math, sys
n, path = int(sys.argv[1]), sys.argv[2]
with open(path, "w") as f:
    f.write("v 0 0 0\n")
    for k in range(n):
        t = 2 * math.pi * k / n
        f.write(f"v {math.cos(t)} {math.sin(t)} {0.001 * ((k * 7919) % 13) / 13}\n")
    for k in range(n):
        f.write(f"f 1 {2 + k} {2 + (k + 1) % n}\n")
PY
  /usr/bin/time -f "%e %M" -o "$work/time" "$bin" -q denoise "$work/fan.obj" -o "$work/out.obj" --preset cad
  read -r seconds kib <"$work/time"
  printf '%8d faces   fan        cad %6.2f s   peak %5d MiB\n' "$size" "$seconds" $((kib / 1024))
done
# A closed cylinder of N segments whose caps are such fans (4N faces: the
# walls' long slivers beside the caps' thin ones), clean; cad should leave
# it as it is (the mean angle error against itself, from `compare`).
for size in "${sizes[@]}"; do
  [ "$size" -le 10000 ] || continue
  python3 - "$size" "$work/cylinder.obj" <<'PY'
import math, sys
n, path = int(sys.argv[1]), sys.argv[2]
ring = lambda z: [(math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n), z) for k in range(n)]
points = [(0, 0, 0)] + ring(0) + ring(-1) + [(0, 0, -1)]
up, low, top, bottom = (lambda k: 1 + k % n), (lambda k: 1 + n + k % n), 0, 2 * n + 1
with open(path, "w") as f:
    for p in points:
        f.write("v %r %r %r\n" % p)
    for k in range(n):
        for t in [(top, up(k), up(k + 1)), (up(k), low(k), low(k + 1)),
                  (up(k), low(k + 1), up(k + 1)), (bottom, low(k + 1), low(k))]:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in t))
PY
  /usr/bin/time -f "%e %M" -o "$work/time" "$bin" -q --allow-collapse denoise "$work/cylinder.obj" -o "$work/out.obj" --preset cad
  read -r seconds kib <"$work/time"
  error=$("$bin" compare "$work/cylinder.obj" "$work/out.obj" | sed -n 's/^mean normal angle error *//p')
  printf '%8d faces   cylinder   cad %6.2f s   peak %5d MiB   mean angle error %s\n' $((4 * size)) "$seconds" $((kib / 1024)) "$error"
done
