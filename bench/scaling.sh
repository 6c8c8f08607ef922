#!/usr/bin/env bash
# Wall time and peak memory (maximum resident set size, from GNU time) of
# `meshfilter smooth` and `meshfilter denoise --preset organic` (the
# linear defaults; the default preset, auto, judges a mesh of more than
# 60,000 faces on a sample first and then runs organic on these tori), whole
# process: read, filter, durable write, on generated tori from 10^4 to
# 10^7 vertices: the README's scaling table. Medians of REPEATS runs
# (default 3; one run at 10^7).
#
# usage: bench/scaling.sh [MAX_VERTICES]   (default 10000000)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${CARGO_TARGET_DIR:-target}/release/meshfilter
cargo build --release -q -p meshfilter-cli
command -v /usr/bin/time >/dev/null || { echo "needs GNU time (apt install time)" >&2; exit 1; }
max=${1:-10000000}
repeats=${REPEATS:-3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf '%-10s %-8s %10s %10s %10s %12s\n' vertices command "median s" "range s" "peak MiB" "B/vertex"
# torus --resolution R has R*R/2 vertices and R*R triangles.
for r in 141 447 1414 2828 4472; do
  v=$(( r * r / 2 ))
  [ "$v" -le "$max" ] || break
  "$bin" -q generate torus --resolution "$r" -o "$dir/clean.ply"
  "$bin" -q noise "$dir/clean.ply" -o "$dir/torus.ply" --sigma 0.2
  rm "$dir/clean.ply"
  n=$repeats
  [ "$v" -lt 5000000 ] || n=1
  for job in smooth denoise; do
    runs=()
    for _ in $(seq "$n"); do
      extra=()
      [ "$job" = smooth ] || extra=(--preset organic --normal-steps 10)
      runs+=("$( { /usr/bin/time -f '%e %M' "$bin" -q "$job" "$dir/torus.ply" -o "$dir/out.ply" --force "${extra[@]}" >/dev/null; } 2>&1 | tail -1)")
    done
    printf '%s\n' "${runs[@]}" | sort -n | awk -v v="$v" -v job="$job" '
      { t[NR] = $1; if ($2 > m) m = $2 }
      END { printf "%-10s %-8s %10.3f %10s %10.0f %12.0f\n", v, job, t[int((NR + 1) / 2)],
            sprintf("%.2f-%.2f", t[1], t[NR]), m / 1024, m * 1024 / v }'
  done
  rm -f "$dir/torus.ply" "$dir/out.ply"
done
