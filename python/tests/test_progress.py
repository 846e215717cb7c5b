"""Progress, Ctrl-C and the adaptive loop: long calls release the GIL and can be stopped."""

import os
import signal
import subprocess
import sys
import threading
import time

import bubblemesh
import pytest

SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


def test_progress_hears_the_stages():
    stages = []
    bubblemesh.mesh(SQUARE, h=0.05, progress=stages.append)
    assert stages[0] == "seeding bubbles" and "triangulating" in stages


def test_an_exception_in_progress_stops_the_run():
    def stop(stage):
        if stage.startswith("relaxation"):
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        bubblemesh.mesh(SQUARE, h=0.01, progress=stop)


def test_a_progress_callback_may_mesh_again():
    # the callback runs on the pool's thread; a call from there runs on that thread, as
    # waiting for a job of a pool of one thread would wait for ever (the run has a timeout)
    code = (
        "import bubblemesh\n"
        "sq = [[0, 0], [1, 0], [1, 1], [0, 1]]\n"
        "inner = []\n"
        "def again(stage):\n"
        "    if not inner:\n"
        "        inner.append(len(bubblemesh.mesh(sq, h=0.2).cells))\n"
        "outer = bubblemesh.mesh(sq, h=0.1, progress=again)\n"
        "print(inner[0], len(outer.cells))\n"
    )
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    inner, outer = map(int, out.stdout.split())
    assert 40 < inner < outer


def test_ctrl_c_stops_a_long_run():
    # SIGINT 0.3 s into a run of several seconds: KeyboardInterrupt at the next stage, and
    # the library's state is dropped cleanly (the next call works). Python's own handler is
    # set for the test, as an interactive session has it: a process started in the background
    # by a shell without job control inherits SIGINT ignored, and Python then installs none
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        stages = []
        timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            bubblemesh.mesh(SQUARE, h=0.002, progress=stages.append)
        timer.join()
    finally:
        signal.signal(signal.SIGINT, previous)
    assert "triangulating" not in stages
    assert len(bubblemesh.mesh(SQUARE, h=0.1).cells) > 100


def test_the_gil_is_released():
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.01)

    th = threading.Thread(target=tick)
    t = time.perf_counter()
    th.start()
    try:
        bubblemesh.mesh(SQUARE, h=0.003)
    finally:
        done.set()
        th.join()
    elapsed = time.perf_counter() - t
    # the other thread ran all along: no gap near the whole run's length
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    assert elapsed > 0.3 and len(ticks) > 10
    assert max(gaps) < 0.5 * elapsed


def test_adapt_returns_the_steps(tmp_path):
    p = tmp_path / "l.toml"
    p.write_text(
        """dimension = 2
[geometry]
outer = [[0,0],[1,0],[1,0.5],[0.5,0.5],[0.5,1],[0,1]]
[size]
h = 0.1
[[bc]]
marker = 1
kind = "fixed"
[[bc]]
marker = 5
kind = "traction"
value = [0.0, 1.0]
"""
    )
    steps = bubblemesh.load_problem(p).adapt(target=0.05, max_steps=3)
    assert 1 <= len(steps) <= 3
    for s in steps:
        assert s["mesh"].cells.shape == (s["elements"], 3)
        assert s["solution"].eta == pytest.approx(s["eta"])
    assert steps[-1]["eta"] < steps[0]["eta"]
    assert steps[-1]["converged"] == (steps[-1]["eta"] <= 0.05)
    with pytest.raises(ValueError, match="max_steps=0"):
        bubblemesh.load_problem(p).adapt(max_steps=0)
