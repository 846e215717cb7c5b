"""The README's example runs and draws its picture."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "lshape.py"


def test_lshape_example(tmp_path):
    pytest.importorskip("skfem")
    pytest.importorskip("matplotlib")
    out = tmp_path / "lshape.png"
    p = subprocess.run([sys.executable, str(EXAMPLE), str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "<bubblemesh.Mesh 2D:" in p.stdout and "worst q" in p.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
