#!/usr/bin/env bash
# The full test suite on a fresh machine: installs the validators (scripts/setup.sh),
# builds snakec and its Python wheel, and runs every test, including those that drive
# the real tools (avr-gcc, simavr, check_urdf, admesh, MuJoCo, PyBullet, trimesh,
# manifold3d, the Khronos glTF-Validator, headless Chromium), then the Python package's
# pytest suites (API, errors, Gymnasium environments, Ray).
# It also checks the format (cargo fmt) and lints (clippy, warnings as errors). Under
# CI=true a missing validator fails the run instead of skipping its tests.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

scripts/setup.sh
export SNAKEC_VALIDATOR_PYTHON="$PWD/.venv-validators/bin/python"

# One format and no lint warnings, across the workspace.
if ! cargo fmt --version >/dev/null 2>&1 || ! cargo clippy --version >/dev/null 2>&1; then
    rustup component add rustfmt clippy
fi
cargo fmt --all --check
cargo clippy --release --locked --workspace --all-targets -- -D warnings

cargo build --release --locked --workspace
# The browser checkers themselves: they pass on good pages and fail on broken ones, and
# the committed viewer bundle is what its source builds to.
tests/browser/selftest.sh
cargo test --release --locked --workspace -- --test-threads 2

# The Python package (installed into the venv by setup.sh) against the binary built
# above; every test dependency is pinned and installed, so none is skipped.
SNAKEC_BIN="$PWD/target/release/snakec" .venv-validators/bin/python -m pytest \
    crates/snakec-py/tests -q -p no:cacheprovider --timeout 600
