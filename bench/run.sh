#!/usr/bin/env bash
# Runs meshfilter and its peers (trimesh, Open3D, PyMeshLab) on the same
# generated meshes in one run and prints medians and ratios.
#   bench/run.sh [io|smooth|denoise|shuffled|scan|all]
#   bench/run.sh spectrum      (bench/spectrum.py: against scipy's eigsh)
#   bench/run.sh distance      (bench/distance.py: compare against Open3D)
#   bench/run.sh studio        (bench/studio_latency.py: a parameter change
#                              to the screen in headless Chromium)
#   bench/scaling.sh [MAX_VERTICES]   (smooth and denoise time and peak
#                              memory from 10^4 to 10^7 vertices)
#   bench/gmnf.sh GUIDEDDENOISING_CHECKOUT   (guided and bilateral filtering
#                              against the reference C++ of Zhang et al.)
#   bench/fan.sh [N ...]       (cad on fans of N triangles around one vertex)
#   bench/tiles.sh [RESOLUTION] [TILES ...]   (denoise in tiles against
#                              the run in one piece: time, peak, same bytes)
#   target/release/examples/profile_scan bench/data/scan2m.ply OUT [REPEATS]
#                              (the scan job split into its parts, in process;
#                              bench/data/scan2m.ply is made by `scan`)
#   python3 bench/first_touch.py [MB]   (how fast the machine hands out
#                              fresh memory: on a virtual machine the first
#                              touch can cost as much as a job's arithmetic)
#   bench/default_at_scale.sh [RUNS]   (the default against --preset organic
#                              on a 2M-face noisy torus and a 1.1M-face scan-
#                              order bunny, whole process, each stage)
# Not part of CI: it installs Python packages and takes minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x bench/.venv/bin/python ]; then
  python3 -m venv bench/.venv
  bench/.venv/bin/pip install -q numpy scipy trimesh open3d pymeshlab pillow networkx
fi
cargo build --release -q -p meshfilter-cli -p meshfilter-io -p meshfilter -p meshfilter-testkit --examples --bins
mkdir -p bench/data
# Open3D needs libusb at import time on Debian (apt-get install libusb-1.0-0).
case "${1:-}" in
  spectrum) exec bench/.venv/bin/python bench/spectrum.py ;;
  distance) exec bench/.venv/bin/python bench/distance.py ;;
  studio) bench/.venv/bin/pip install -q selenium
          exec bench/.venv/bin/python bench/studio_latency.py "${@:2}" ;;
esac
exec bench/.venv/bin/python bench/compare.py "$@"
