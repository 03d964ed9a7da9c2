"""Signals leave nothing behind (issue 27, item 4).

SIGTERM to ``stiffpin map --jobs 2`` ended the parent and left both workers and multiprocessing's
resource tracker running (still there 30 s later); SIGHUP during a write left the temporary file.
Now every worker watches its parent and ends with it, and SIGHUP during a write is handled as
SIGTERM is: the temporary file removed, then the signal's own handling.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")

pytestmark = pytest.mark.slow


def _alive(pids) -> list[int]:
    out = []
    for pid in pids:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                out.append(pid)
        except psutil.NoSuchProcess:
            continue  # gone: not alive
    return out


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["sigterm", "sigkill"])
def test_no_map_worker_outlives_its_parent(tmp_path, sig):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    argv = [sys.executable, "-c", "import sys; from stiffpin.cli import main; sys.exit(main(sys.argv[1:]))", "map", ARM, "--grid", "shoulder=-2:2:4000", "--grid", "elbow=-2:2:200", "--jobs", "2",
            "--oversubscribe", "--quiet", "--out", str(tmp_path / "m.npz")]
    parent = subprocess.Popen(argv, env=env, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        children = []
        while time.monotonic() < deadline:
            children = psutil.Process(parent.pid).children(recursive=True)
            # two workers and the resource tracker, the workers computing
            if len(children) >= 3 and sum(c.cpu_times().user > 1.0 for c in children) >= 2:
                break
            time.sleep(0.2)
        assert len(children) >= 3, children
        pids = [c.pid for c in children]
        parent.send_signal(sig)
        parent.wait(timeout=30)
        deadline = time.monotonic() + 15
        while _alive(pids) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert _alive(pids) == [], [psutil.Process(p).cmdline() for p in _alive(pids)]
    finally:
        for child in psutil.Process(parent.pid).children(recursive=True) if parent.poll() is None else []:
            child.kill()
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        parent.stderr.close()
    assert [p.name for p in tmp_path.iterdir()] == []


def test_a_map_run_under_nohup_survives_the_terminal_closing(tmp_path):
    """``nohup stiffpin map ...`` ignores SIGHUP; the map's workers and its output file took the
    signal over regardless, so a closed terminal ended the map. Now an ignored signal stays
    ignored: the map finishes and writes its file."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    code = "import signal, sys; signal.signal(signal.SIGHUP, signal.SIG_IGN); from stiffpin.cli import main; sys.exit(main(sys.argv[1:]))"
    argv = [sys.executable, "-c", code, "map", ARM, "--grid", "shoulder=-2:2:3000", "--grid", "elbow=-2:2:100", "--jobs", "2", "--oversubscribe",
            "--quiet", "--out", str(tmp_path / "m.npz")]
    parent = subprocess.Popen(argv, env=env, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        children = []
        while time.monotonic() < deadline and parent.poll() is None:
            children = psutil.Process(parent.pid).children(recursive=True)
            if len(children) >= 3 and sum(c.cpu_times().user > 1.0 for c in children) >= 2:
                break
            time.sleep(0.2)
        assert parent.poll() is None, "the map ended before the signal could be sent: give it more points"
        parent.send_signal(signal.SIGHUP)
        _, err = parent.communicate(timeout=300)
    finally:
        if parent.poll() is None:
            for child in psutil.Process(parent.pid).children(recursive=True):
                child.kill()
            parent.kill()
            parent.wait()
    assert parent.returncode == 0, err
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"]
    with np.load(tmp_path / "m.npz") as data:
        assert data["min_translational"].shape == (3000, 100)
