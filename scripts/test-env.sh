#!/usr/bin/env bash
# Makes the Python environment of the interoperability tests (the pinned packages of
# scripts/test-requirements.txt) and prints its python, for BUBBLEMESH_PYTHON:
#   export BUBBLEMESH_PYTHON=$(scripts/test-env.sh [VENV])
# VENV defaults to ${XDG_CACHE_HOME:-~/.cache}/bubblemesh-test-venv, where the tests also look
# for it when BUBBLEMESH_PYTHON is not set. A venv made from other pins is made again.
# python/test-env.sh makes the bindings' venv with it: BUBBLEMESH_REQUIREMENTS names other pins,
# BUBBLEMESH_IMPORTS the modules that must then import.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
req=${BUBBLEMESH_REQUIREMENTS:-$here/test-requirements.txt}
venv=${1:-${XDG_CACHE_HOME:-$HOME/.cache}/bubblemesh-test-venv}
py="$venv/bin/python"
if [ ! -x "$py" ] || ! cmp -s "$req" "$venv/requirements.txt"; then
  rm -rf "$venv"
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$req" >&2
  cp "$req" "$venv/requirements.txt"
fi
# A venv that cannot import its packages (a broken wheel, a missing system library) is an
# error here, not a skipped test later.
"$py" -c "import ${BUBBLEMESH_IMPORTS:-numpy, meshio, gmsh}" >&2
echo "$py"
