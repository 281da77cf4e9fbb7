#!/usr/bin/env bash
# Developer build without installing: builds the core, the extension, floes-sim and the C++ tests
# into build/NAME, and stages an importable package at build/NAME/stage (symlinks to python/floes
# plus the fresh _core). Then:  PYTHONPATH=build/NAME/stage python -m pytest tests/python
# usage: bash scripts/dev-build.sh NAME [extra cmake args]
set -euo pipefail
cd "$(dirname "$0")/.."
name=${1:?usage: dev-build.sh NAME}
shift
b=build/$name
PY=${PYTHON:-python3}
if [ ! -f "$b/CMakeCache.txt" ]; then
  cmake -S . -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOES_BUILD_PYTHON=ON -DFLOES_BUILD_TESTS=ON \
    -DPython_EXECUTABLE="$(command -v "$PY")" -Dpybind11_DIR="$("$PY" -m pybind11 --cmakedir)" "$@" >/dev/null
fi
cmake --build "$b" -j "${JOBS:-2}"
stage=$b/stage/floes
rm -rf "$b/stage"
mkdir -p "$stage"
for f in python/floes/*; do ln -s "$(pwd)/$f" "$stage/$(basename "$f")"; done
cp "$b"/_core*.so "$stage/"
echo "staged: PYTHONPATH=$b/stage"
