#!/usr/bin/env bash
# The Python half of the test command (README: `cargo test --workspace &&
# scripts/test-python.sh`; .ci/run runs exactly that): the Python package
# built into a local virtual environment (target/pyenv, from the registry)
# and its tests, which compare it with the CLI binary.
set -euo pipefail
cd "$(dirname "$0")/.."
# The CLI binary the tests compare with, as `cargo test --workspace` builds
# it (a no-op after it): `cargo build -p meshfilter-cli` would resolve other
# features (no dev-dependencies, no Python crate) and compile faer, clap and
# the workspace again.
cargo test --workspace --no-run -q
# Cargo's output folder: target/, or CARGO_TARGET_DIR when set.
target_dir=$(realpath -m "${CARGO_TARGET_DIR:-target}")
venv=target/pyenv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q --disable-pip-version-check -r python/requirements-test.txt
# In the dev profile, in the same target folder as `cargo test`: faer and
# meshfilter are already built there (the dependencies and the core at
# opt-level 3), so this compiles only pyo3, numpy and the glue crate (about
# 20 s, where a release build of the module takes about 3.5 minutes).
VIRTUAL_ENV="$PWD/$venv" "$venv/bin/maturin" develop -q -m python/Cargo.toml
# On all threads: results do not depend on the thread count, so the
# comparisons with the CLI are bit-exact anyway. Two pytest workers
# (pytest-xdist): many tests wait on a CLI child or the browser, and the
# suite took 68-76 s in one process against 53-55 s in two.
MESHFILTER_BIN="$target_dir/debug/meshfilter" \
    "$venv/bin/python" -m pytest python/tests -q -n 2
