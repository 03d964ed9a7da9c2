"""Writing files atomically: a reader never sees a half-written file, and an interrupted run
leaves the previous file (or none) in place.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path


def atomic_write(path: str | Path, data: bytes | str | None = None, *, writer: Callable[[str], None] | None = None) -> Path:
    """Write ``data`` (or let ``writer(tmp_path)`` write) to a temporary file beside ``path``,
    then rename it over ``path``.

    Parameters
    ----------
    path: the destination.
    data: the bytes or text to write.
    writer: a function that writes the file at the path it is given (for libraries that want a
        file name, such as matplotlib or numpy). The temporary name keeps the suffix of ``path``.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=directory)
    try:
        if writer is None:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data.encode() if isinstance(data, str) else data)
                fh.flush()
                os.fsync(fh.fileno())
        else:
            os.close(fd)
            writer(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path
