#!/usr/bin/env bash
# Installs floes and runs a short example: two ice floes colliding, with the measured restitution.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
"$PY" -m pip install -q .
"$PY" examples/collision.py
