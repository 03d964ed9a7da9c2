"""Output files fail cleanly (issue 17, items 2 and 3).

``--out nodir/x.npz``, ``--out <a directory>`` and a full disk (EFBIG under ``ulimit -f``) were
tracebacks with exit 1; ``--out`` naming a device or a symlink renamed over it; every output was
mode 0644; SIGTERM during an ``.npz`` write left a 23 MB temporary file. What
:func:`stiffpin.io.atomic_write` does instead is in its module docstring.
"""

from __future__ import annotations

import errno
import os
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from cli_helpers import one_line_status_2

from stiffpin.exceptions import OutputError
from stiffpin.io import atomic_file, atomic_write

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")
MAP = ["map", ARM, "--grid", "shoulder=-1:1:3", "--quiet"]




def test_out_in_a_missing_folder_isone_line_status_2(tmp_path, capsys):
    one_line_status_2(capsys, [*MAP, "--out", str(tmp_path / "nodir" / "x.npz")], "does not exist")
    assert not (tmp_path / "nodir").exists()


def test_out_naming_a_directory_isone_line_status_2(tmp_path, capsys):
    (tmp_path / "d").mkdir()
    one_line_status_2(capsys, [*MAP, "--out", str(tmp_path / "d")], "is a directory")
    assert list((tmp_path / "d").iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["d"]


@pytest.mark.parametrize("option", ["--out", "--csv", "--plot"])
def test_every_output_of_map_refuses_a_fifo_and_leaves_it_a_fifo(tmp_path, capsys, option):
    fifo = tmp_path / ("pipe.png" if option == "--plot" else "pipe")
    os.mkfifo(fifo)
    one_line_status_2(capsys, [*MAP, option, str(fifo)], "not a regular file")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == [fifo.name]


def test_a_character_device_is_refused_without_touching_it(tmp_path):
    # /dev/null itself: refused before any temporary file is made next to it (as root, the old
    # code would have renamed a regular file over the device).
    before = os.stat("/dev/null")
    with pytest.raises(OutputError, match="not a regular file"):
        atomic_write("/dev/null", "text")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_ino == before.st_ino


def test_a_symlink_is_written_through_to_its_target_and_stays_a_link(tmp_path):
    target = tmp_path / "data" / "real.csv"
    target.parent.mkdir()
    target.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    atomic_write(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == "new"
    assert sorted(p.name for p in target.parent.iterdir()) == ["real.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data", "link.csv"]


def test_a_symlink_to_a_directory_is_refused(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "d")
    with pytest.raises(OutputError, match="is a directory"):
        atomic_write(tmp_path / "link", "x")
    assert (tmp_path / "link").is_symlink() and list((tmp_path / "d").iterdir()) == []


def test_a_replaced_file_keeps_its_mode(tmp_path):
    target = tmp_path / "K.json"
    target.write_text("{}")
    os.chmod(target, 0o600)
    atomic_write(target, "[1]")
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o600 and target.read_text() == "[1]"
    os.chmod(target, 0o664)
    atomic_write(target, "[2]", writer=None)
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o664


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077])
def test_a_new_file_honours_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        atomic_write(tmp_path / "new.txt", "x")
        atomic_write(tmp_path / "new.npz", writer=lambda tmp: Path(tmp).write_bytes(b"y"))
    finally:
        os.umask(old)
    for name in ("new.txt", "new.npz"):
        assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o666 & ~umask


@pytest.mark.parametrize("compress", [False, True], ids=["stored", "compressed"])
def test_a_full_disk_is_one_line_and_leaves_nothing(tmp_path, monkeypatch, capsys, compress):
    import numpy as np

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(np, "savez_compressed", full)
    monkeypatch.setattr(os, "pwrite", full)  # the stored file's writes
    one_line_status_2(capsys, [*MAP, "--out", str(tmp_path / "x.npz"), *(["--compress"] if compress else [])], "x.npz", "the disk is full")
    assert list(tmp_path.iterdir()) == []


def test_atomic_file_has_no_name_while_written_and_replaces_the_target(tmp_path):
    (tmp_path / "out.npz").write_bytes(b"previous")
    os.chmod(tmp_path / "out.npz", 0o640)
    with atomic_file(tmp_path / "out.npz") as fh:
        fh.write(b"new")
        assert [p.name for p in tmp_path.iterdir()] == ["out.npz"]  # no temporary name beside it
        assert (tmp_path / "out.npz").read_bytes() == b"previous"
    assert [p.name for p in tmp_path.iterdir()] == ["out.npz"] and (tmp_path / "out.npz").read_bytes() == b"new"
    assert stat.S_IMODE(os.stat(tmp_path / "out.npz").st_mode) == 0o640


@pytest.mark.parametrize("unnamed", [True, False], ids=["o_tmpfile", "named"])
def test_atomic_file_removes_its_file_on_an_exception(tmp_path, monkeypatch, unnamed):
    import stiffpin.io

    if not unnamed:  # a system or file system without O_TMPFILE: a named temporary file
        monkeypatch.setattr(stiffpin.io, "_unnamed_file", lambda folder: None)
    (tmp_path / "out.npz").write_bytes(b"previous")
    with pytest.raises(ValueError, match="halfway"), atomic_file(tmp_path / "out.npz") as fh:
        fh.write(b"half")
        assert len(list(tmp_path.iterdir())) == (1 if unnamed else 2)
        raise ValueError("halfway")
    assert [p.name for p in tmp_path.iterdir()] == ["out.npz"] and (tmp_path / "out.npz").read_bytes() == b"previous"
    with atomic_file(tmp_path / "out.npz") as fh:
        fh.write(b"whole")
    assert [p.name for p in tmp_path.iterdir()] == ["out.npz"] and (tmp_path / "out.npz").read_bytes() == b"whole"


def _run_child(code: str, tmp_path: Path, **kwargs) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120, **kwargs)


@pytest.mark.slow
def test_efbig_under_a_file_size_limit_isone_line_status_2(tmp_path):
    code = f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))  # ulimit -f 4 (KiB)
        from stiffpin.cli import main
        sys.exit(main(["map", {ARM!r}, "--grid", "shoulder=-2:2:200", "--grid", "elbow=-2:2:50", "--quiet", "--out", "big.npz"]))
    """
    done = _run_child(code, tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "larger than this process may write" in done.stderr
    assert list(tmp_path.iterdir()) == []


WRITER = """
    import os, signal, sys, time
    from stiffpin.io import atomic_file, atomic_write

    def slow(tmp):
        with open(tmp, "wb") as fh:
            fh.write(b"x" * 1_000_000)
            fh.flush()
            print("writing", flush=True)
            time.sleep(60)

    {prelude}
    atomic_write("out.npz", writer=slow)
"""


@pytest.mark.slow
@pytest.mark.parametrize(
    "sig, prelude, status",
    [
        # each signal's handling set in the child: a shell may have left it ignored (nohup, a
        # background job's SIGINT), and an ignored signal stays ignored (the next test)
        (signal.SIGTERM, "signal.signal(signal.SIGTERM, signal.SIG_DFL)", -signal.SIGTERM),  # default handling: dies by the signal, after cleaning up
        (signal.SIGTERM, "signal.signal(signal.SIGTERM, lambda *a: sys.exit(3))", 3),  # the caller's own handler still runs
        # KeyboardInterrupt propagates: Python ends by SIGINT (the CLI prints "interrupted")
        (signal.SIGINT, "signal.signal(signal.SIGINT, signal.default_int_handler)", -signal.SIGINT),
        (signal.SIGHUP, "signal.signal(signal.SIGHUP, signal.SIG_DFL)", -signal.SIGHUP),  # a closed terminal (issue 27, item 4): cleaned up as SIGTERM is
    ],
    ids=["sigterm-default", "sigterm-handler", "sigint", "sighup"],
)
def test_a_signal_during_a_write_leaves_no_temporary_file(tmp_path, sig, prelude, status):
    (tmp_path / "out.npz").write_bytes(b"previous")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    code = textwrap.dedent(WRITER).replace("{prelude}", prelude)
    child = subprocess.Popen([sys.executable, "-c", code], cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
        assert len(list(tmp_path.iterdir())) == 2  # the temporary file exists now
        child.send_signal(sig)
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        child.stdout.close()
        child.stderr.close()
    assert child.returncode == status
    assert [p.name for p in tmp_path.iterdir()] == ["out.npz"]
    assert (tmp_path / "out.npz").read_bytes() == b"previous"


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGHUP, signal.SIGTERM], ids=["sighup", "sigterm"])
def test_an_ignored_signal_does_not_interrupt_a_write(tmp_path, sig):
    """``nohup stiffpin map ... --out FILE`` ignores SIGHUP: the terminal closing must not end
    the write (it ended it, and the command, by KeyboardInterrupt). The writer waits for a line
    on its stdin after the signal was sent, so a signal taken over would end it first."""
    (tmp_path / "out.npz").write_bytes(b"previous")
    code = f"""
        import signal, sys
        from stiffpin.io import atomic_write

        def slow(tmp):
            with open(tmp, "wb") as fh:
                fh.write(b"x" * 1_000_000)
                fh.flush()
                print("writing", flush=True)
                sys.stdin.readline()

        signal.signal({int(sig)}, signal.SIG_IGN)
        atomic_write("out.npz", writer=slow)
        print("written", flush=True)
    """
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    child = subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], cwd=tmp_path, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
        child.send_signal(sig)
        child.stdin.write("go\n")
        child.stdin.flush()
        out, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, err
    assert out.strip() == "written"
    assert [p.name for p in tmp_path.iterdir()] == ["out.npz"]
    assert (tmp_path / "out.npz").stat().st_size == 1_000_000


@pytest.mark.slow
def test_sigkill_while_a_file_is_written_leaves_the_previous_file_and_nothing_else(tmp_path):
    (tmp_path / "out.npz").write_bytes(b"previous")
    code = """
        import time
        from stiffpin.io import atomic_file

        with atomic_file("out.npz") as fh:
            fh.write(b"x" * 1_000_000)
            fh.flush()
            print("writing", flush=True)
            time.sleep(60)
    """
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    child = subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
        child.kill()
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        child.stdout.close()
        child.stderr.close()
    assert child.returncode == -signal.SIGKILL
    assert [p.name for p in tmp_path.iterdir()] == ["out.npz"] and (tmp_path / "out.npz").read_bytes() == b"previous"


#: A map's --out written slowly: the stored file's directory (after every row is in), or zlib's whole file.
_SLOW_WRITES = {
    "stored": """
        from stiffpin.maps.npz import NpzWriter
        real = NpzWriter.close

        def slow(writer):
            print("writing", flush=True)
            time.sleep(60)
            real(writer)

        NpzWriter.close = slow
    """,
    "compressed": """
        import numpy as np
        real = np.savez_compressed

        def slow(fh, **arrays):
            real(fh, **arrays)
            print("writing", flush=True)
            time.sleep(60)

        np.savez_compressed = slow
    """,
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(_SLOW_WRITES))
def test_sigint_during_a_cli_write_prints_interrupted_and_leaves_nothing(tmp_path, kind):
    argv = [*MAP[:-1], "--quiet", "--out", "x.npz", *(["--compress"] if kind == "compressed" else [])]
    code = "import sys, time\n" + textwrap.dedent(_SLOW_WRITES[kind]) + f"from stiffpin.cli import main\nsys.exit(main({argv!r}))\n"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    child = subprocess.Popen([sys.executable, "-c", code], cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
        time.sleep(0.1)
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 130 and err == "stiffpin: interrupted\n"
    assert list(tmp_path.iterdir()) == []
