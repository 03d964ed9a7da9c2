"""Writing files atomically: a reader never sees a half-written file, and an interrupted run
leaves the previous file (or none) in place.

What :func:`atomic_write` promises (docs/guarantees.md, tests/test_output_files.py):

- The destination must be a regular file or not exist. A symlink is written through: the file it
  points to is replaced (as ``open(path, "w")`` would write into it) and the link is kept. A
  directory, device, FIFO or socket is refused, so ``--out /dev/null`` never replaces the device.
- A replaced file keeps its permission bits; a new file gets ``0o666`` less the umask, as
  ``open()`` would give it.
- Every failure (no such folder, not writable, disk full, file too large under ``ulimit -f``) is
  an :class:`~stiffpin.exceptions.OutputError`, one line naming the file, and the temporary file
  is removed. So it is on SIGINT (``KeyboardInterrupt``) and, in the main thread, on SIGTERM and
  SIGHUP (a closed terminal): the temporary file is removed, then the signal's previous handling
  runs (by default the process ends by that signal).

:func:`atomic_file` gives the open temporary file itself, for a file written piece by piece while
it is computed (a map's ``.npz``). Where the system allows (Linux, ``O_TMPFILE``) that file has no
name until it is complete, so even SIGKILL, which nothing can catch, leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import stat
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path

from stiffpin.exceptions import LimitError, OutputError

#: Largest input file read [bytes] (a URDF, an annotation file, a CSV of configurations or
#: targets): 40 times the largest URDF of example-robot-data (tiago_dual, 206 KiB). Checked on
#: the open file before it is read, and while reading (a FIFO or a device has no size).
MAX_FILE_BYTES = 8 * 1024 * 1024


def read_limited(path: str | Path) -> bytes:
    """The bytes of ``path``, refused beyond :data:`MAX_FILE_BYTES` before they are parsed.

    Raises
    ------
    LimitError: the file (or what a device or FIFO gives) is larger, one line naming it.
    OSError: it cannot be opened or read (the caller names what the file was for).
    """
    with open(path, "rb") as stream:
        size = os.fstat(stream.fileno()).st_size
        if size > MAX_FILE_BYTES:
            raise LimitError(f"{path}: the file is {size / 2**20:.1f} MiB; stiffpin reads files of at most {MAX_FILE_BYTES / 2**20:g} MiB",
                             "file bytes", size, MAX_FILE_BYTES)
        data = stream.read(MAX_FILE_BYTES + 1)  # a FIFO or device has no size: read no more
    if len(data) > MAX_FILE_BYTES:
        raise LimitError(f"{path}: the file is larger than {MAX_FILE_BYTES / 2**20:g} MiB, the most stiffpin reads", "file bytes", len(data), MAX_FILE_BYTES)
    return data

_REASONS = {
    errno.ENOSPC: "the disk is full",
    errno.EDQUOT: "the disk quota is exceeded",
    errno.EFBIG: "the file is larger than this process may write (ulimit -f)",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.EROFS: "the file system is read-only",
}


def _umask() -> int:
    """The process's umask, read without changing it where /proc allows."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)  # no other way to read it: set and restore at once
    os.umask(mask)
    return mask


def _destination(path: Path) -> tuple[Path, int]:
    """The file to replace (a symlink's target) and the mode the new file gets."""
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(str(path), f"the folder {str(folder)!r} does not exist; create it first or choose another path")
    try:
        info = os.stat(target)
    except FileNotFoundError:
        return target, 0o666 & ~_umask()
    except OSError as exc:
        raise OutputError(str(path), f"cannot write here ({exc.strerror})") from None
    if stat.S_ISDIR(info.st_mode):
        raise OutputError(str(path), "is a directory; give a file name")
    if not stat.S_ISREG(info.st_mode):
        raise OutputError(str(path), "is not a regular file (a device, FIFO or socket); stiffpin replaces only regular files")
    return target, stat.S_IMODE(info.st_mode)


def check_destination(path: str | Path) -> None:
    """Refuse, before any work, a ``path`` that :func:`atomic_write` would refuse (no such folder,
    a directory, a device, FIFO or socket): an :class:`~stiffpin.exceptions.OutputError`.
    """
    _destination(Path(path))


def csv_rows(path: str | Path, what: str) -> list[list[str]]:
    """The rows of a CSV file read with :func:`read_limited` (so bounded before any row is parsed),
    blank rows dropped.

    what: what the file holds, for messages ("path file", "targets").

    Raises
    ------
    LimitError: beyond :data:`MAX_FILE_BYTES`. ConfigurationError: unreadable, or not UTF-8 text.
    """
    import csv
    import io

    from stiffpin.exceptions import ConfigurationError

    try:
        data = read_limited(path)
    except OSError as exc:
        raise ConfigurationError(f"{path}: cannot read the {what} ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ConfigurationError(f"{path}:{line}: the {what} is not UTF-8 text") from None
    return [row for row in csv.reader(io.StringIO(text, newline="")) if row and any(c.strip() for c in row)]


#: The signals that end a process by default and that stiffpin cleans up after: SIGTERM, and
#: SIGHUP (the terminal closed). SIGINT is Python's KeyboardInterrupt already.
ENDING_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


def handled_ending_signals() -> dict:
    """The ending signals (:data:`ENDING_SIGNALS`) this process does not ignore, each with its
    handling now: the ones a block may take over and must give back. An ignored one stays
    ignored (``nohup`` ignores SIGHUP: a closed terminal must not end the command).
    """
    current = {sig: signal.getsignal(sig) for sig in ENDING_SIGNALS}
    return {sig: handling for sig, handling in current.items() if handling != signal.SIG_IGN}


class Terminated(BaseException):
    """An ending signal (:data:`ENDING_SIGNALS`) arrived inside :func:`ending_signals_raise`.

    signum: the signal; previous: its handling before the block (see :func:`deliver`).
    """

    def __init__(self, signum: int, previous):
        super().__init__(signum)
        self.signum, self.previous = signum, previous


@contextlib.contextmanager
def ending_signals_raise():
    """In the main thread, turn SIGTERM and SIGHUP into :class:`Terminated` for the block's
    duration, so that it can clean up; then :func:`deliver` lets the signal do what it would have.
    A signal the process ignores stays ignored (:func:`handled_ending_signals`). Elsewhere (another thread, an embedded interpreter) the block runs
    unchanged.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}

    def terminated(signum, frame):
        raise Terminated(signum, previous[signum])

    try:
        for sig, handling in handled_ending_signals().items():
            previous[sig] = handling
            signal.signal(sig, terminated)
    except (ValueError, OSError):  # not allowed here (e.g. an embedded interpreter)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        yield
        return
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def deliver(terminated: Terminated) -> None:
    """After cleaning up, let the signal do what it would have done: call the handler that was
    installed, or end the process by the signal (its default; an ignored signal never gets here,
    see :func:`ending_signals_raise`).
    """
    previous = terminated.previous
    if callable(previous):
        previous(terminated.signum, None)
    else:
        signal.signal(terminated.signum, signal.SIG_DFL)
        os.kill(os.getpid(), terminated.signum)
        signal.pause()  # pragma: no cover - the signal ends the process


def output_error(path: str | Path, exc: OSError) -> OutputError:
    """The one-line :class:`~stiffpin.exceptions.OutputError` for an ``OSError`` met writing ``path``."""
    reason = _REASONS.get(exc.errno) or exc.strerror or str(exc) or type(exc).__name__
    return OutputError(str(path), f"cannot write the file: {reason}")


def _unnamed_file(folder: Path) -> int | None:
    """A file descriptor of a new file in ``folder`` with no name (Linux ``O_TMPFILE``), or None
    where the system or the file system cannot make one, or ``/proc/self/fd`` (needed to give it
    a name) is missing.
    """
    flag = getattr(os, "O_TMPFILE", None)
    if flag is None or not os.path.isdir("/proc/self/fd"):
        return None
    try:
        return os.open(folder, flag | os.O_RDWR, 0o600)
    except OSError as exc:
        if exc.errno in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOENT):
            return None  # no O_TMPFILE here: a named temporary file instead
        raise


def _link_unnamed(fd: int, target: Path) -> None:
    """Give the unnamed file ``fd`` the name ``target``, replacing it (link to a fresh name beside
    it, then rename: ``link`` never replaces a file). A folder descriptor makes ``os.link`` call
    ``linkat`` with ``AT_SYMLINK_FOLLOW``, which links the file behind ``/proc/self/fd/N``.
    """
    folder = os.open(target.parent if str(target.parent) else ".", os.O_RDONLY | os.O_DIRECTORY)
    try:
        for _ in range(100):
            name = f".{target.name}.{os.urandom(6).hex()}"
            try:
                os.link(f"/proc/self/fd/{fd}", name, dst_dir_fd=folder, follow_symlinks=True)
            except FileExistsError:
                continue
            try:
                os.replace(target.parent / name, target)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.unlink(target.parent / name)
                raise
            return
        raise FileExistsError(errno.EEXIST, "no free temporary name", str(target.parent))  # pragma: no cover
    finally:
        os.close(folder)


@contextlib.contextmanager
def atomic_file(path: str | Path):
    """An open temporary file (binary, read and write, seekable) that replaces ``path`` when the
    block ends without an exception; on an exception or an ending signal it is removed and
    ``path`` is left as it was (see the module's docstring for what is refused and kept).

    The file has no name while it is written where the system allows (Linux ``O_TMPFILE``), so
    nothing of it outlives a process ended by SIGKILL; elsewhere it is ``.NAME.XXXX`` beside
    ``path``. The destination is checked before the block runs, so a wrong path is refused before
    any work is done. ``OSError`` raised by the open, the rename and the permission bits become
    :class:`~stiffpin.exceptions.OutputError`; a writer turns its own with :func:`output_error`.

    Yields
    ------
    The file object; closed by the block's end (a memory map of it stays valid).
    """
    path = Path(path)
    target, mode = _destination(path)
    folder = target.parent if str(target.parent) else Path(".")
    with ending_signals_raise():
        try:
            named = None
            try:
                fd = _unnamed_file(folder)
                if fd is None:
                    fd, named = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=folder)
            except OSError as exc:
                raise output_error(path, exc) from None
            try:
                with os.fdopen(fd, "w+b") as fh:
                    yield fh
                    fh.flush()
                    try:
                        os.fchmod(fh.fileno(), mode)
                        if named is None:
                            _link_unnamed(fh.fileno(), target)
                        else:
                            os.replace(named, target)
                            named = None
                    except OSError as exc:
                        raise output_error(path, exc) from None
            finally:
                if named is not None:
                    with contextlib.suppress(OSError):
                        os.unlink(named)
        except Terminated as signalled:
            deliver(signalled)
            raise KeyboardInterrupt from None


def atomic_write(path: str | Path, data: bytes | str | None = None, *, writer: Callable[[str], None] | None = None) -> Path:
    """Write ``data`` (or let ``writer(tmp_path)`` write) to a temporary file beside ``path``,
    then rename it over ``path`` (see the module's docstring for what is refused and kept).

    Parameters
    ----------
    path: the destination: a regular file, a symlink to one (written through), or a new name.
    data: the bytes or text to write (through :func:`atomic_file`, flushed to the disk).
    writer: a function that writes the file at the path it is given (for libraries that want a
        file name, such as matplotlib). The temporary name keeps the suffix of ``path``.

    Returns
    -------
    ``path`` as a :class:`~pathlib.Path`.

    Raises
    ------
    OutputError: the file cannot be written; nothing is left behind.
    """
    path = Path(path)
    if writer is None:
        with atomic_file(path) as fh:
            try:
                fh.write(data.encode() if isinstance(data, str) else data)
                fh.flush()
                os.fsync(fh.fileno())
            except OSError as exc:
                raise output_error(path, exc) from None
        return path
    target, mode = _destination(path)
    tmp = None
    with ending_signals_raise():
        try:
            try:
                fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent if str(target.parent) else ".")
                os.close(fd)
                writer(tmp)
                os.chmod(tmp, mode)
                os.replace(tmp, target)
                tmp = None
            except OSError as exc:
                raise output_error(path, exc) from None
            finally:
                if tmp is not None:
                    with contextlib.suppress(OSError):
                        os.unlink(tmp)
        except Terminated as signalled:
            deliver(signalled)
            raise KeyboardInterrupt from None
    return path
