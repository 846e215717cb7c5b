#!/usr/bin/env bash
# Makes the Python environment of the bindings' tests (the pinned packages of
# python/requirements-test.txt: maturin, pytest, numpy, meshio, scikit-fem, matplotlib) and
# prints its python, as scripts/test-env.sh does for the interoperability tests:
#   PY=$(bash python/test-env.sh [VENV])     # VENV: ~/.cache/bubblemesh-python-venv
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
BUBBLEMESH_REQUIREMENTS="$here/requirements-test.txt" \
  BUBBLEMESH_IMPORTS="maturin, pytest, numpy, meshio, skfem, matplotlib" \
  exec bash "$here/../scripts/test-env.sh" "${1:-${XDG_CACHE_HOME:-$HOME/.cache}/bubblemesh-python-venv}"
