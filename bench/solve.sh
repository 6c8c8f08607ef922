#!/usr/bin/env bash
# The exact integration (`integrate --integrate solve`): sparse Cholesky
# against the Jacobi-preconditioned CG it replaced, on tori of 10^4, 10^5
# and 10^6 vertices (10 fixed): fidelity 0 (the design case) with and
# without the rigidity term, and fidelity 0.3 (the default). Prints one
# block of `key value` lines per run.
#   bench/solve.sh [VERTICES...]        (default: 10000 100000 1000000)
# Not part of CI: the 10^6 runs take over an hour (CG is given 10x the
# direct solver's time) and 10 GB of memory.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p meshfilter --example time_solve
tool="${CARGO_TARGET_DIR:-target}/release/examples/time_solve"
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(10000 100000 1000000)
for n in "${sizes[@]}"; do
  # fidelity rigidity: the design case as the CLI runs it, the same system
  # without the rigidity term (the one CG solved before), the default.
  for case in "0 0.01" "0 0" "0.3 0"; do
    set -- $case
    echo "== torus ~$n vertices, fidelity $1, rigidity $2"
    "$tool" "$n" "$1" "$2"
  done
done
