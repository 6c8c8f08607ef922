#!/usr/bin/env bash
# Times `meshfilter denoise --preset cad` (guided weights, the preset whose
# neighbourhoods follow the faces sharing a vertex) on fans of N triangles
# around one vertex, the fan-triangulated cap of a CAD cylinder at its
# extreme (valence N); wall time and peak memory from GNU time, one run
# each. docs/performance.md ("High valence") quotes it.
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
  printf '%8d faces   cad %6.2f s   peak %5d MiB\n' "$size" "$seconds" $((kib / 1024))
done
