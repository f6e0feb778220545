#!/usr/bin/env bash
# Install granrust into .venv and run the default scene (a vibrated cone-based cylinder
# with the vane tracer, examples/vane.toml), then analyse it: RUN.h5 and plots in demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || python3 -m venv .venv
. .venv/bin/activate
python -m pip install --quiet --upgrade pip
python -m pip install --quiet .
granrust demo --out demo
