#!/usr/bin/env bash
# meshfilter's guided (at the reference's scale, and as the cad preset,
# which also runs a wide scale and keeps one) and bilateral normal filtering
# against the reference C++ of GuidedDenoising (Zhang et al. 2015; it also
# holds Zheng et al. 2011's bilateral filter), default parameters, single
# thread, side by side
# in one run, filter time against filter time: the reference's denoise()
# alone against meshfilter's `filter` line of `-v` (in process: the filter
# and every choice it makes, without reading and writing the file), with
# meshfilter's whole process beside it, and the errors of both (`compare`:
# mean normal angle, E_v / mean edge length, faces flipped against the
# truth). The meshes: the four pairs of tests/data/meshes/denoising and a
# 278k-face noisy scan made on the fly (the Stanford bunny subdivided once,
# noise of 0.3 mean edges along the normals, seed 1; its truth the
# subdivided bunny).
#   bench/gmnf.sh PATH/TO/GuidedDenoising [RUNS]
# PATH is a checkout of github.com/bldeng/GuidedDenoising (not part of this
# repository). Its sources compile unmodified with g++ against the Qt
# stand-ins of bench/gmnf/qt, into ${CARGO_TARGET_DIR:-target}/gmnf. Prints
# medians of RUNS (default 5) runs, alternating the two tools.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 1 ] || [ ! -d "$1/src/OpenMesh" ]; then
  echo "usage: bench/gmnf.sh PATH/TO/GuidedDenoising [RUNS]" >&2
  exit 2
fi
src="$(realpath "$1")/src"
runs="${2:-5}"
build="$(realpath -m "${CARGO_TARGET_DIR:-target}")/gmnf"
mkdir -p "$build"
flags=(-O2 -std=c++14 -DNDEBUG -D_USE_MATH_DEFINES -w -I"$src")
if [ ! -x "$build/driver" ]; then
  echo "building the reference into $build" >&2
  objects=()
  for f in $(find "$src/OpenMesh/Core" -name '*.cc' ! -name '*T.cc'); do
    o="$build/$(echo "${f#"$src"/}" | tr / _).o"
    objects+=("$o")
    [ -f "$o" ] || g++ "${flags[@]}" -c "$f" -o "$o" &
    # two compilers at a time
    [ "$(jobs -r | wc -l)" -lt 2 ] || wait -n
  done
  wait
  d="$src/Denoising"
  g++ "${flags[@]}" -Ibench/gmnf/qt -I"$d" -I"$d/Algorithms" \
    "$d/parameterset.cpp" "$d/datamanager.cpp" "$d/Algorithms/MeshDenoisingBase.cpp" \
    "$d/Algorithms/GuidedMeshNormalFiltering.cpp" \
    "$d/Algorithms/BilateralNormalFilteringForMeshDenoising.cpp" \
    bench/gmnf/driver.cpp "${objects[@]}" -o "$build/driver"
fi
cargo build --release -q -p meshfilter-cli
mf="$(realpath -m "${CARGO_TARGET_DIR:-target}")/release/meshfilter"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
now() { date +%s.%N; }
big="$tmp/Bunny278k0.3"
mkdir -p "$big"
"$mf" -q subdivide tests/data/meshes/models/stanford-bunny.obj -o "$big/Original.obj"
"$mf" -q noise "$big/Original.obj" --sigma 0.3 --seed 1 -o "$big/Noisy.obj"
printf '| mesh | method | reference denoise() | meshfilter filter | ratio | meshfilter whole process | reference error | meshfilter error |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for pair in Fandisk0.3 Block0.4 SharpSphere0.3 Twelve0.5Impulsive "$big"; do
  dir="tests/data/meshes/denoising/$pair"
  [ -d "$pair" ] && dir="$pair"
  noisy="$dir/Noisy.obj"
  truth="$dir/Original.obj"
  for method in guided cad bilateral; do
    reference=$method
    if [ "$method" = guided ]; then
      # The same filter as the reference: its parameters and schedule.
      ours=(--preset cad --spatial-sigma 1)
    elif [ "$method" = cad ]; then
      # The cad preset: guided filtering at the reference's scale and at
      # the wide one, one of them kept; against the reference's guided.
      ours=(--preset cad)
      reference=guided
    else
      # Zheng et al.'s schedule (README): 20 normal steps of lambda 1 over
      # vertex neighbours, 10 vertex steps.
      ours=(--normal-weights bilateral --normal-lambda 1 --neighbours vertex --normal-steps 20 --vertex-steps 10)
    fi
    : > "$tmp/ref"; : > "$tmp/ours"; : > "$tmp/whole"
    for _ in $(seq "$runs"); do
      "$build/driver" "$reference" "$noisy" "$tmp/ref.obj" | awk '/denoise_s/ {print $2}' >> "$tmp/ref"
      start=$(now)
      "$mf" -v denoise "$noisy" -o "$tmp/ours.obj" --force "${ours[@]}" 2> "$tmp/log" > /dev/null
      echo "$(now) - $start" | bc -l >> "$tmp/whole"
      awk '$1 == "filter" {print $2 / 1000}' "$tmp/log" >> "$tmp/ours"
    done
    r=$(median < "$tmp/ref"); o=$(median < "$tmp/ours"); w=$(median < "$tmp/whole")
    error() {
      # A result compare cannot read (the reference writes NaN coordinates
      # on some meshes) is named, not measured.
      if "$mf" -q compare "$1" "$truth" --json > "$tmp/compare" 2> "$tmp/compare.err"; then
        python3 -c 'import json,sys; d = json.load(sys.stdin); print("%.2f°, E_v %.4f, %d flipped" % (d["mean_angle_deg"], d["ev_rel"], d["flipped_faces"]))' < "$tmp/compare"
      elif grep -qi nan "$tmp/compare.err"; then
        echo "NaN coordinates"
      else
        echo "unreadable: $(head -c 120 "$tmp/compare.err")"
      fi
    }
    printf '| %s | %s | %.3f s | %.3f s | %.1f× | %.3f s | %s | %s |\n' "$(basename "$pair")" "$method" "$r" "$o" \
      "$(echo "$r / $o" | bc -l)" "$w" "$(error "$tmp/ref.obj")" "$(error "$tmp/ours.obj")"
  done
done
