"""Every file stiffpin reads is bounded before it is parsed (issue 27, item 5).

``view --path /dev/zero`` reached 9.4 GB in 30 s, ``compensate`` 6.9 GB, a 100 MB CSV 1.7 GB
before its error, while the docs promise files of at most 8 MiB. A CSV is now read like a URDF:
at most :data:`stiffpin.io.MAX_FILE_BYTES` and one byte, refused beyond in one line, before any
row is parsed.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from cli_helpers import one_line_status_2

from stiffpin.io import MAX_FILE_BYTES, read_limited

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")


@pytest.fixture
def big_csv(tmp_path):
    path = tmp_path / "big.csv"
    with open(path, "w") as fh:  # scratch: a test input in pytest's temporary folder
        fh.write("shoulder,elbow\n")
        line = "0.1,0.2\n"
        fh.write(line * (MAX_FILE_BYTES // len(line) + 1))
    return path


def test_read_limited_refuses_a_device_without_reading_it_all():
    from stiffpin.exceptions import LimitError

    with pytest.raises(LimitError, match="MiB"):
        read_limited("/dev/zero")


def test_view_path_of_a_big_csv_is_one_line(big_csv, capsys):
    one_line_status_2(capsys, ["view", ARM, "--path", str(big_csv), "--html", str(big_csv.with_suffix(".html"))], "big.csv", "MiB")
    assert not big_csv.with_suffix(".html").exists()


def test_compensate_of_a_big_csv_is_one_line(big_csv, capsys):
    one_line_status_2(capsys, ["compensate", ARM, str(big_csv), "--out", str(big_csv.with_suffix(".out.csv"))], "big.csv", "MiB")


@pytest.mark.slow
@pytest.mark.parametrize("command", ["view", "compensate"])
def test_dev_zero_as_a_csv_is_refused_within_a_memory_bound(tmp_path, command):
    """Under a 1.5 GiB address-space limit (the interpreter, numpy and Pinocchio take about 1 GiB)."""
    argv = (["view", ARM, "--path", "/dev/zero", "--html", "x.html"] if command == "view"
            else ["compensate", ARM, "/dev/zero", "--out", "x.csv"])
    code = textwrap.dedent(f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (1536 * 2**20, 1536 * 2**20))
        from stiffpin.cli import main
        sys.exit(main({argv!r}))
    """)
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg"})
    assert done.returncode == 2, done.stderr[-2000:]
    assert done.stderr.count("\n") == 1 and "/dev/zero" in done.stderr and "MiB" in done.stderr
