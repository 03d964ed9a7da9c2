"""What the process shares with native libraries: its file descriptors.

urdfdom (inside Pinocchio) prints why it rejects a URDF on file descriptor 2, past Python's
``sys.stderr``; :func:`native_stderr_captured` takes those lines so that they become part of one
error line (:class:`~stiffpin.exceptions.AnnotationError`) instead of reaching the terminal.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import threading

_NATIVE_STDERR_LOCK = threading.RLock()  # re-entrant: a capture may nest inside another


@contextlib.contextmanager
def native_stderr_captured():
    """Capture what native libraries (urdfdom, inside Pinocchio) print on file descriptor 2.

    urdfdom reports why it rejects a URDF by printing several lines on the process's stderr;
    captured, they become part of one :class:`~stiffpin.exceptions.AnnotationError` instead of reaching the user's
    terminal. Yields a list that receives the ``Error:`` messages, one string each, when the
    block ends. A lock serializes captures between threads; anything another thread writes to
    fd 2 meanwhile is captured too (and dropped).
    """
    messages: list[str] = []
    with _NATIVE_STDERR_LOCK, tempfile.TemporaryFile() as sink:
        try:
            saved = os.dup(2)
        except OSError:  # no fd 2 to capture
            yield messages
            return
        os.dup2(sink.fileno(), 2)
        try:
            yield messages
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            for line in sink.read().decode(errors="replace").splitlines():
                line = line.strip()
                if line.startswith("Error:"):
                    line = line[len("Error:") :].strip()
                    if line and line not in messages:
                        messages.append(line)
