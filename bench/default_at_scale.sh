#!/usr/bin/env bash
# The default `denoise` (`--preset auto`) against `--preset organic` on the
# two big meshes of issue 34, whole process as a user runs it, each stage
# of `-v` listed, with the mean normal angle error of both against the
# truth:
#   - a 2M-face torus (`generate torus --resolution 1414`) with noise of
#     0.3 mean edges along the normals (`noise --sigma 0.3 --seed 1`);
#   - a 1.1M-face scan-order bunny: the Stanford bunny subdivided twice,
#     jittered by 0.2 mean edges (`noise --sigma 0.2 --seed 1`) and stored
#     in random vertex and face order (`time_io shuffle`), binary PLY.
# Both are made on the fly in bench/data (never committed).
#   bench/default_at_scale.sh [RUNS]      (default 3; runs alternate)
# Not part of CI: about 3 minutes a run on the 2-core reference machine.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-3}"
cargo build --release -q -p meshfilter-cli -p meshfilter-io --examples --bins
release="$(realpath -m "${CARGO_TARGET_DIR:-target}")/release"
mf="$release/meshfilter"
data=bench/data
mkdir -p "$data"
if [ ! -f "$data/torus2m_noisy.ply" ]; then
  "$mf" -q generate torus --resolution 1414 -o "$data/torus2m.ply"
  "$mf" -q noise "$data/torus2m.ply" --sigma 0.3 --seed 1 -o "$data/torus2m_noisy.ply"
fi
if [ ! -f "$data/bunny1m_scan.ply" ]; then
  "$mf" -q subdivide tests/data/meshes/models/stanford-bunny.obj --levels 2 -o "$data/bunny1m.ply"
  "$mf" -q noise "$data/bunny1m.ply" --sigma 0.2 --seed 1 -o "$data/bunny1m_jittered.ply"
  # The same seed on the same counts: the same permutation, so the
  # shuffled clean copy is the truth in the scan's order.
  "$release/examples/time_io" shuffle "$data/bunny1m_jittered.ply" "$data/bunny1m_scan.ply" 5
  "$release/examples/time_io" shuffle "$data/bunny1m.ply" "$data/bunny1m_truth.ply" 5
  rm "$data/bunny1m_jittered.ply"
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }

# One run: whole-process seconds, then each `-v` stage in seconds.
run() {
  local input=$1 out=$2
  shift 2
  local start
  start=$(now)
  "$mf" -v denoise "$input" -o "$out" --force "$@" 2> "$tmp/log" > /dev/null
  echo "whole_process $(echo "$(now) - $start" | bc -l)"
  awk '$NF == "ms" && $1 != "total" {name = $1; for (i = 2; i < NF - 1; i++) name = name "_" $i; print name, $(NF - 1) / 1000}' "$tmp/log"
}

for mesh in torus2m bunny1m; do
  if [ "$mesh" = torus2m ]; then
    input="$data/torus2m_noisy.ply"; truth="$data/torus2m.ply"
  else
    input="$data/bunny1m_scan.ply"; truth="$data/bunny1m_truth.ply"
  fi
  : > "$tmp/default"; : > "$tmp/organic"
  for _ in $(seq "$runs"); do
    run "$input" "$tmp/default.ply" >> "$tmp/default"
    run "$input" "$tmp/organic.ply" --preset organic >> "$tmp/organic"
  done
  "$mf" -v denoise "$input" -o "$tmp/default.ply" --force 2>&1 >/dev/null | grep -o 'preset auto chose [a-z]*' > "$tmp/chose" || true
  error() {
    "$mf" -q compare "$1" "$truth" --json | python3 -c 'import json,sys; print("%.2f°" % json.load(sys.stdin)["mean_angle_deg"])'
  }
  python3 - "$mesh" "$tmp/default" "$tmp/organic" "$(cat "$tmp/chose")" "$(error "$tmp/default.ply")" "$(error "$tmp/organic.ply")" <<'EOF'
import statistics, sys
mesh, default_file, organic_file, chose, e_default, e_organic = sys.argv[1:7]
def stages(path):
    out = {}
    for line in open(path):
        name, value = line.split()
        out.setdefault(name, []).append(float(value))
    return out
d, o = stages(default_file), stages(organic_file)
print(f"{mesh}: default ({chose or 'auto'}) against --preset organic, medians of {len(d['whole_process'])} runs")
print(f"| stage | default | organic |")
print(f"|---|---|---|")
names = [n for n in d if n != "whole_process"] + [n for n in o if n not in d and n != "whole_process"]
for n in names + ["whole_process"]:
    fmt = lambda s: f"{statistics.median(s[n]):.3f} s" if n in s else "—"
    print(f"| {n.replace('_', ' ')} | {fmt(d)} | {fmt(o)} |")
ratio = statistics.median(d["whole_process"]) / statistics.median(o["whole_process"])
print(f"| ratio (whole process) | {ratio:.2f}× | 1 |")
print(f"| mean normal angle error | {e_default} | {e_organic} |")
print()
EOF
done
