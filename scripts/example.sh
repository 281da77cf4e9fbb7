#!/usr/bin/env bash
# Installs floes and runs short examples: a bonded ice sample pulled apart, from its case file with
# the floes command line (output in out/tension.h5), and two floes colliding. Ends by drawing the
# broken sample (out/tension.png) and its stress curve (out/tension_stress.png).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
"$PY" -m pip install -q .
mkdir -p out
rm -f out/tension.h5 out/tension.ckpt.h5   # a fresh run each time
"$PY" -m floes.cli run examples/tension.toml -o out/tension.h5
"$PY" -m floes.cli info out/tension.h5
"$PY" examples/collision.py
"$PY" -m floes.cli plot out/tension.h5 --what snapshot -o out/tension.png
"$PY" -m floes.cli plot out/tension.h5 --what stress -o out/tension_stress.png
echo
echo "The broken sample: out/tension.png (grains coloured by the size of their floe, intact bonds"
echo "as lines); its stress curve: out/tension_stress.png (the stress drops when the sample fails)."
