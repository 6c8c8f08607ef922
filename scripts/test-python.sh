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
# In release, in a target folder of its own. (Built in the dev profile on top
# of `cargo test`'s build it compiles in about 20 s instead of 3.5 minutes,
# but in fresh clones the Ctrl-C test then failed now and then: one run in
# four, also with the call in a child process sent a real SIGINT. The cause
# is not found; the test prints the child's stacks when it happens.)
VIRTUAL_ENV="$PWD/$venv" CARGO_TARGET_DIR="$target_dir/python" \
    "$venv/bin/maturin" develop --release -q -m python/Cargo.toml
# On all threads: results do not depend on the thread count, so the
# comparisons with the CLI are bit-exact anyway.
MESHFILTER_BIN="$target_dir/debug/meshfilter" \
    "$venv/bin/python" -m pytest python/tests -q
