#!/usr/bin/env bash
# Times the README's two commands on a fresh clone, as a new user runs them
# (the figures in the README's development section and docs/development.md):
#   scripts/fresh_clone_times.sh [SCRATCH_DIR]
# Clones this repository's HEAD into SCRATCH_DIR (default: a new temporary
# folder), runs the test command, then the first command, each under
# /usr/bin/time, and prints the wall times. The crates registry and pip's
# wheel cache are whatever this machine has (warm after one run). Takes
# about 15 minutes on 2 cores; run it on a quiet machine.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
scratch=${1:-$(mktemp -d)}
clone="$scratch/meshfilter"
rm -rf "$clone"
git clone -q "$repo" "$clone"
cd "$clone"
seconds() { /usr/bin/time -f "%e" -o "$scratch/time.txt" "$@" >"$scratch/log.txt" 2>&1 || {
    tail -20 "$scratch/log.txt"
    exit 1
}; cat "$scratch/time.txt"; }
test_time=$(seconds bash -c 'cargo test --workspace && scripts/test-python.sh')
build_line=$(grep -m1 'Finished `test` profile' "$scratch/log.txt" || true)
demo_time=$(seconds cargo run --release -- demo -o demo)
echo "fresh clone of $(git rev-parse --short HEAD) in $clone"
echo "  cargo test --workspace && scripts/test-python.sh   ${test_time} s   (${build_line# *})"
echo "  cargo run --release -- demo -o demo               ${demo_time} s"
