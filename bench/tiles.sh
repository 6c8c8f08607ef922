#!/usr/bin/env bash
# Denoising in tiles against the run in one piece (`meshfilter denoise
# --tiles N`): wall time and peak memory from GNU time, and whether the
# outputs are the same bytes, on a generated noisy torus (made on the fly,
# never committed), for the presets that run in tiles. docs/performance.md
# ("Tiles") quotes it.
#   bench/tiles.sh [RESOLUTION] [TILES ...]   (default: 1414, a 2M-face
#                                             torus; 8 and 32 tiles)
#   PRESETS="cad auto" bench/tiles.sh ...     (default: organic fig1 cad;
#                                             auto is the default preset)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p meshfilter-cli
bin="${CARGO_TARGET_DIR:-target}/release/meshfilter"
resolution="${1:-1414}"
shift || true
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(8 32)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" -q generate torus --resolution "$resolution" -o "$work/torus.ply"
"$bin" -q noise "$work/torus.ply" -o "$work/noisy.ply" --sigma 0.3
faces=$("$bin" info "$work/noisy.ply" | awk '$1 == "faces" {print $2}')
printf '%s-face noisy torus (sigma 0.3 mean edges)\n' "$faces"
printf '| preset | run | wall | peak | bytes |\n|---|---|---|---|---|\n'
run() {  # preset, label, extra flags...
  local preset=$1 label=$2
  shift 2
  /usr/bin/time -f "%e %M" -o "$work/time" "$bin" -q denoise "$work/noisy.ply" \
    -o "$work/$label.ply" --preset "$preset" --force "$@"
  read -r seconds kib <"$work/time"
  local same="-"
  if [ "$label" != whole ]; then
    cmp -s "$work/whole.ply" "$work/$label.ply" && same="same" || same="DIFFER"
  fi
  printf '| %s | %s | %.2f s | %d MiB | %s |\n' "$preset" "$label" "$seconds" $((kib / 1024)) "$same"
}
read -r -a presets <<<"${PRESETS:-organic fig1 cad}"
for preset in "${presets[@]}"; do
  run "$preset" whole
  for n in "${counts[@]}"; do
    run "$preset" "tiles-$n" --tiles "$n"
  done
done
