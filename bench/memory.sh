#!/usr/bin/env bash
# Peak memory (maximum resident set size, from GNU time) of the filter
# commands on generated tori of about 1M and 4M vertices, in bytes per
# vertex: the figures of the README's "Resource limits" and the per-element
# costs of crates/meshfilter-cli/src/memory.rs.
#
# usage: bench/memory.sh [MESHFILTER_BINARY]   (default: a release build)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-${CARGO_TARGET_DIR:-target}/release/meshfilter}
if [ $# -eq 0 ]; then cargo build --release -q; fi
command -v /usr/bin/time >/dev/null || { echo "needs GNU time (apt install time)" >&2; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf '%-10s %-34s %10s %12s %8s\n' vertices command "peak MiB" "B/vertex" "B/elem"
# torus --resolution R has R*R/2 vertices and R*R triangles.
for r in 1415 2829; do
  "$bin" -q generate torus --resolution "$r" -o "$dir/torus.ply"
  v=$(( r * r / 2 ))
  elements=$(( v + 3 * r * r ))
  for job in "smooth" "smooth --weights cotan" "normals" "denoise" \
             "denoise --normal-weights bilateral" "denoise --integrate solve" "noise --sigma 0.1"; do
    out="$dir/out.ply"
    kb=$( { /usr/bin/time -f '%M' "$bin" -q $job "$dir/torus.ply" -o "$out" --force >/dev/null; } 2>&1 | tail -1)
    awk -v v="$v" -v e="$elements" -v kb="$kb" -v job="$job" \
      'BEGIN { printf "%-10s %-34s %10.0f %12.0f %8.0f\n", v, job, kb / 1024, kb * 1024 / v, kb * 1024 / e }'
  done
done
