#!/usr/bin/env bash
# Builds and tests the elude Python package from this checkout: a fresh virtual environment in a
# temporary folder (removed at exit), maturin, numpy, pytest, mujoco and matplotlib from the package
# index (no pip cache), the package built by maturin and installed, then the whole pytest suite,
# the slow MuJoCo tests included. Also builds the `elude` CLI the tests compare against.
#
#   bash python/run_tests.sh [pytest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
export PIP_NO_CACHE_DIR=1 PIP_DISABLE_PIP_VERSION_CHECK=1
"$PYTHON" -m venv "$TMP/venv"
export PATH="$TMP/venv/bin:$PATH"
PY="$TMP/venv/bin/python"
"$PY" -m pip install --quiet "maturin>=1.9.4,<2" numpy pytest mujoco matplotlib
cargo build --release --bin elude
export ELUDE_CLI="$PWD/target/release/elude"
# maturin is already in the environment: build without a second, isolated download of it.
"$PY" -m pip install --quiet --no-build-isolation ./python
# Run from the tests' folder's parent through the pytest script (not `python -m pytest`), so the
# installed package is imported, not the source folder python/elude.
"$TMP/venv/bin/pytest" -q -p no:cacheprovider python/tests "$@"
