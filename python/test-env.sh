#!/usr/bin/env bash
# Makes the Python environment of the bindings' tests (the pinned packages of
# python/requirements-test.txt: maturin, pytest, numpy, meshio, scikit-fem, matplotlib) and
# prints its python:
#   PY=$(bash python/test-env.sh [VENV])
# VENV defaults to ${XDG_CACHE_HOME:-~/.cache}/bubblemesh-python-venv. A venv made from other
# pins is made again.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
req="$here/requirements-test.txt"
venv=${1:-${XDG_CACHE_HOME:-$HOME/.cache}/bubblemesh-python-venv}
py="$venv/bin/python"
if [ ! -x "$py" ] || ! cmp -s "$req" "$venv/requirements.txt"; then
  rm -rf "$venv"
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$req" >&2
  cp "$req" "$venv/requirements.txt"
fi
"$py" -c 'import maturin, pytest, numpy, meshio, skfem, matplotlib' >&2
echo "$py"
