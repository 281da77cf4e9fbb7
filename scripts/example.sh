#!/usr/bin/env bash
# Installs floes and runs short examples: a bonded ice sample pulled apart, from its case file with
# the floes command line (output in out/tension.h5), and two floes colliding.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
"$PY" -m pip install -q .
mkdir -p out
"$PY" -m floes.cli run examples/tension.toml -o out/tension.h5
"$PY" -m floes.cli info out/tension.h5
"$PY" examples/collision.py
