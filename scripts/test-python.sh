#!/usr/bin/env bash
# The Python half of the test command (README: `cargo test --workspace &&
# scripts/test-python.sh`; .ci/run runs exactly that): the Python package
# built into a local virtual environment (target/pyenv, from the registry)
# and its tests, which compare it with the CLI binary.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -p meshfilter-cli
venv=target/pyenv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q --disable-pip-version-check -r python/requirements-test.txt
VIRTUAL_ENV="$PWD/$venv" CARGO_TARGET_DIR="$PWD/target/python" \
    "$venv/bin/maturin" develop --release -q -m python/Cargo.toml
# One thread, as the CLI comparison needs bit-identical sums (bilateral
# weights and the exact solve sum in parallel).
RAYON_NUM_THREADS=1 MESHFILTER_BIN="$PWD/target/debug/meshfilter" \
    "$venv/bin/python" -m pytest python/tests -q
