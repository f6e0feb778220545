#!/usr/bin/env bash
# Install granrust with its test dependencies (and LAMMPS, the peer code) into .venv,
# then run the Rust and Python test suites.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || python3 -m venv .venv
. .venv/bin/activate
python -m pip install --quiet --upgrade pip
python -m pip install --quiet '.[test,peer]'
# LAMMPS from PyPI finds the MPI library it ships through LD_LIBRARY_PATH (DESIGN.md).
export LD_LIBRARY_PATH="$VIRTUAL_ENV/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
cargo test --release -p dem-core
python -m pytest -q
