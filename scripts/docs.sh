#!/usr/bin/env bash
# Builds the documentation site into build/docs/html/ (Sphinx with MyST Markdown; the API reference
# from the docstrings of the importable floes, the command-line reference from its argument parser,
# the gallery from small runs of the examples). Every Sphinx warning is an error: the script exits
# non-zero if there is any.
#
#   bash scripts/docs.sh            then open build/docs/html/index.html
#
# It documents the floes that Python imports (an installed one, or PYTHONPATH=build/NAME/stage
# from scripts/dev-build.sh). If none can be imported it installs this checkout with its docs
# extra (pip install ".[docs]"); if only the Sphinx packages are missing it installs the docs
# extra's requirements from pyproject.toml. FLOES_DOCS_INSTALL=1 always installs the checkout
# first. FLOES_DOCS_REUSE_GALLERY=1 keeps gallery figures made by an earlier build.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}

if [ "${FLOES_DOCS_INSTALL:-0}" = 1 ] || ! "$PY" -c "import floes" 2>/dev/null; then
  echo "docs: installing this checkout with its docs extra (pip install .[docs])"
  "$PY" -m pip install -q ".[docs]"
fi
if ! "$PY" -c "import sphinx, myst_parser, furo, sphinxarg" 2>/dev/null; then
  echo "docs: installing the docs extra's requirements"
  mapfile -t reqs < <("$PY" - <<'EOF'
try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib
with open("pyproject.toml", "rb") as f:
    print("\n".join(tomllib.load(f)["project"]["optional-dependencies"]["docs"]))
EOF
  )
  "$PY" -m pip install -q "${reqs[@]}"
fi
"$PY" -c "import floes; print('docs: documenting floes', floes.__version__, 'from', floes.__file__)"

gallery_args=(--force)
[ "${FLOES_DOCS_REUSE_GALLERY:-0}" = 1 ] && gallery_args=()
"$PY" docs/gallery/make_gallery.py "${gallery_args[@]}"

rm -rf build/docs/html build/docs/doctrees
# -W: warnings are errors; --keep-going: report all of them; -E: read every page afresh
"$PY" -m sphinx -b html -W --keep-going -E -q -d build/docs/doctrees docs build/docs/html
echo "docs: built build/docs/html/index.html"
