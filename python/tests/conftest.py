"""Shared fixtures: the command-line binary the bindings are compared with, and small problems."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _binary():
    """The `bubblemesh` binary built from the same sources: BUBBLEMESH_BIN, or the release
    build in CARGO_TARGET_DIR or target/."""
    if os.environ.get("BUBBLEMESH_BIN"):
        return Path(os.environ["BUBBLEMESH_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for b in (target / "release" / "bubblemesh", shutil.which("bubblemesh")):
        if b and Path(b).is_file():
            return Path(b)
    return None


@pytest.fixture(scope="session")
def cli():
    """Runs the command line; returns (exit code, stdout, stderr). Without a binary the test
    is skipped, or fails under CI."""
    b = _binary()
    if b is None:
        if os.environ.get("CI"):
            pytest.fail("no bubblemesh binary (set BUBBLEMESH_BIN)")
        pytest.skip("no bubblemesh binary (set BUBBLEMESH_BIN)")

    def run(*args, cwd=None):
        p = subprocess.run([str(b), "--quiet", *map(str, args)], capture_output=True, text=True, cwd=cwd)
        return p.returncode, p.stdout, p.stderr.strip()

    return run


LSHAPE = [[0, 0], [1, 0], [1, 0.5], [0.5, 0.5], [0.5, 1], [0, 1]]
LSHAPE_SIZE = "min(0.05, 0.01 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))"

CANTILEVER = """dimension = 2
[geometry]
outer = [[0, 0], [2, 0], [2, 1], [0, 1]]
[size]
h = 0.1
[material]
young = 1000.0
poisson = 0.3
[[bc]]
marker = 4
kind = "fixed"
[[bc]]
marker = 2
kind = "traction"
value = [0.0, -1.0]
"""


@pytest.fixture
def cantilever(tmp_path):
    p = tmp_path / "cantilever.toml"
    p.write_text(CANTILEVER)
    return p
