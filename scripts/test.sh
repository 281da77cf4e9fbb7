#!/usr/bin/env bash
# Runs the whole test suite: builds and installs floes, then the C++ tests (ctest) and the Python
# tests (pytest). Installs what it needs: Debian's catch2 and libhdf5-dev (as root), the package
# with its test extras from PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-2}
PY=${PYTHON:-python3}

need=()
for pkg in catch2 libhdf5-dev; do dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg"); done
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"
  else
    echo "scripts/test.sh: please install ${need[*]} (Debian packages) first" >&2
    exit 1
  fi
fi

echo "== installing floes with its test extras"
"$PY" -m pip install -q ".[test]"

echo "== C++ tests (ctest)"
cmake -S . -B build/ctest -DFLOES_BUILD_TESTS=ON -DFLOES_BUILD_PYTHON=OFF \
  -DPython_EXECUTABLE="$(command -v "$PY")" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/ctest -j "$JOBS"
(cd build/ctest && ctest --output-on-failure -j "$JOBS")

echo "== Python tests (pytest)"
cd tests/python
"$PY" -m pytest -q -p no:cacheprovider .
