"""Exceptions raised by stiffpin.

Every error derives from :class:`StiffpinError`. Each subclass carries the data a user needs to
fix the input (the file, the element, the line, the valid names), and its message is one line
that names them. The command line turns any of them into that line and exit status 2.

Messages are made safe to print where they are formed, in :meth:`StiffpinError.__str__`
(:func:`printable`): control and bidirectional-override characters are escaped, quoted values
longer than :data:`MAX_QUOTED_VALUE` characters are cut, and the line is at most
:data:`MAX_MESSAGE` characters. Every error pickles (``--jobs`` and Dask send them back from
their workers): :meth:`StiffpinError.__reduce__` rebuilds it with its attributes, whatever its
``__init__`` takes.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable

#: Longest quoted value (``'...'`` or ``"..."``) shown whole in a message; longer ones are cut.
MAX_QUOTED_VALUE = 120
#: Longest message [characters]; a longer one keeps its start and end.
MAX_MESSAGE = 2000

#: Unicode categories escaped in messages: controls, format characters (bidirectional overrides
#: and isolates, zero-width and tag characters: they reorder or hide what a terminal shows),
#: surrogates, private-use and unassigned code points, line and paragraph separators.
_ESCAPED_CATEGORIES = frozenset({"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"})
# A quoted value starts and ends at a word boundary: the apostrophe of "frame's" quotes nothing.
_QUOTED = re.compile(f"(?<!\\w)'[^']{{{MAX_QUOTED_VALUE + 1},}}'(?!\\w)|(?<!\\w)\"[^\"]{{{MAX_QUOTED_VALUE + 1},}}\"(?!\\w)")


def _escape(ch: str) -> str:
    if unicodedata.category(ch) in _ESCAPED_CATEGORIES:
        code = ord(ch)
        return f"\\x{code:02x}" if code < 0x100 else (f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}")
    return ch


def _cut(match: re.Match) -> str:
    text = match.group(0)
    quote, inner = text[0], text[1:-1]
    keep = MAX_QUOTED_VALUE // 2
    return f"{quote}{inner[:keep]}{quote}... ({len(inner)} characters)"


def printable(message: str) -> str:
    r"""``message`` as one line that is safe to print on a terminal.

    Whitespace runs become one space; other control characters (C0, C1), format characters
    (bidirectional overrides and isolates, zero-width and tag characters), unassigned, private-use
    and surrogate code points become ``\xNN``/``\uNNNN``/``\UNNNNNNNN`` escapes;
    quoted values longer than :data:`MAX_QUOTED_VALUE` characters keep their first half of that and
    say how long they were; the whole is cut to :data:`MAX_MESSAGE` characters.
    """
    text = " ".join(str(message).split())
    text = "".join(_escape(ch) for ch in text)
    text = _QUOTED.sub(_cut, text)
    if len(text) > MAX_MESSAGE:
        half = MAX_MESSAGE // 2
        text = f"{text[:half]} ... ({len(text) - 2 * half} characters cut) ... {text[-half:]}"
    return text


def _rebuild(cls, args, state):
    """Unpickle a :class:`StiffpinError` without calling its ``__init__``."""
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class StiffpinError(Exception):
    """Root of every error stiffpin raises on purpose.

    ``str(error)`` is one printable line (:func:`printable`); ``error.args[0]`` keeps the raw text.
    """

    def __str__(self) -> str:
        return printable(super().__str__())

    def __reduce__(self):
        # Exception's own pickling calls cls(*args), which fails for subclasses whose __init__
        # takes other arguments (AnnotationError(path, element, line, problem)).
        return _rebuild, (type(self), self.args, dict(self.__dict__))


class AnnotationError(StiffpinError):
    """A URDF or a ``<stiffpin>`` annotation is malformed or inconsistent.

    Attributes
    ----------
    path: the file that holds the problem, or ``"<string>"``.
    element: a short rendering of the offending element, e.g. ``<joint name="elbow">``.
    line: the line number in ``path``, or None when unknown.
    problem: what is wrong and how to fix it.
    """

    def __init__(self, path: str, element: str | None, line: int | None, problem: str):
        self.path = str(path)
        self.element = element
        self.line = line
        self.problem = problem
        where = self.path if line is None else f"{self.path}:{line}"
        what = f" {element}:" if element else ""
        super().__init__(f"{where}:{what} {problem}")


class NameNotFound(StiffpinError):
    """A joint, link or frame name does not exist in the robot.

    Attributes
    ----------
    kind: ``"joint"``, ``"link"`` or ``"frame"``.
    name: the name asked for.
    available: the valid names.
    """

    def __init__(self, kind: str, name: str, available: Iterable[str], where: str = ""):
        self.kind = kind
        self.name = name
        self.available = sorted(available)
        shown = ", ".join(self.available[:30]) + (", ..." if len(self.available) > 30 else "")
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}unknown {kind} {name!r}; available: {shown}")


class RobotNotFound(NameNotFound):
    """``erd:NAME`` names no robot of example-robot-data; ``available`` lists the valid names
    (``prefix``: how such a name is written, :data:`stiffpin.sources.ERD_PREFIX`).
    """

    def __init__(self, name: str, available, prefix: str):
        super().__init__("example-robot-data robot", name, available)
        self.args = (
            f"unknown example-robot-data robot {name!r} ({prefix}{name}); available as {prefix}NAME: {', '.join(self.available)}",
        )


class ConfigurationError(StiffpinError):
    """A configuration, pose or wrench given by the caller is not usable."""


class SingularReferenceError(ConfigurationError):
    """The reference configuration is a singularity of a leg or an arm: its working modes are undefined.

    Attributes
    ----------
    chain: the leg's tip (or the arm's frame); rank, generic_rank: its Jacobian's rank at the
    reference and away from singularities (equal for a spherical joint's gimbal lock).
    """

    def __init__(self, message: str, chain: str | None = None, rank: int | None = None, generic_rank: int | None = None):
        self.chain, self.rank, self.generic_rank = chain, rank, generic_rank
        super().__init__(message)


class RequestError(ConfigurationError):
    """A request to the viewer's page server is malformed: not the shape of what its page sends
    (a field of the wrong type, an unknown field); the server answers 400 with this message.
    """


class MethodError(StiffpinError):
    """A stiffness method cannot be applied to this chain (e.g. ``naive`` off its domain)."""


class SingularityError(StiffpinError):
    """The stiffness matrix does not exist at this configuration.

    Raised when the springs and passive joints together do not span every twist (some direction
    is infinitely stiff, so only the compliance exists) or when a requested inverse is singular.
    """


class KinematicsError(StiffpinError):
    """Inverse or direct kinematics did not converge or the target is out of reach.

    Attributes
    ----------
    leg: the tip link of the leg that failed, when one leg is to blame.
    residual: the final residual norm [m and rad mixed by the characteristic length].
    """

    def __init__(self, message: str, leg: str | None = None, residual: float | None = None):
        self.leg = leg
        self.residual = residual
        super().__init__(message)


class OutputError(StiffpinError):
    """An output file cannot be written (no such folder, not a regular file, disk full ...).

    Attributes
    ----------
    path: the destination as given.
    problem: what is wrong and how to fix it.
    """

    def __init__(self, path: str, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


class LimitError(StiffpinError):
    """An input is larger than stiffpin's documented limits (docs/guarantees.md).

    Attributes
    ----------
    what: what is too large (``"joints"``, ``"grid points"`` ...).
    size: its size.
    limit: the largest size accepted.
    """

    def __init__(self, message: str, what: str = "", size: float | None = None, limit: float | None = None):
        self.what = what
        self.size = size
        self.limit = limit
        super().__init__(message)


class ViewerError(StiffpinError):
    """The Meshcat server could not be started or did not answer, or the robot's geometry could
    not be loaded for it.
    """


class EquilibriumError(StiffpinError):
    """No equilibrium on the loading path: a limit point or a bifurcation below the load, or Newton failed.

    Attributes
    ----------
    critical: the :class:`~stiffpin.loaded.stability.CriticalLoad` where the path stopped, when
        it did (None otherwise).
    """

    def __init__(self, message: str, critical=None):
        super().__init__(message)
        self.critical = critical


class MeasurementError(StiffpinError):
    """A measurement table (``stiffpin identify DATA``, ``robot.identify(measurements)``) is malformed.

    Attributes
    ----------
    path: the file, or ``"<measurements>"`` for a mapping of columns.
    line: the file's line (a mapping's row, counted from 1), or None for the whole table.
    column: the column's name, or None.
    problem: what is wrong and how to fix it.
    """

    def __init__(self, path: str, line: int | None, column: str | None, problem: str):
        self.path, self.line, self.column, self.problem = str(path), line, column, problem
        where = self.path if line is None else f"{self.path}:{line}"
        what = "" if column is None else f" column {column!r}:"
        super().__init__(f"{where}:{what} {problem}")


class SkippedMeshWarning(UserWarning):
    """Mesh files of a robot's URDF that the viewer does not read (outside the URDF's package
    tree, or not found there): :attr:`stiffpin.viz.Viewer.skipped_meshes` lists them, and
    ``mesh_dirs=`` (``--mesh-dir``) allows a folder.
    """


class LikelySlipWarning(UserWarning):
    """A valid input that is probably a slip, named with its likely cause: an angle beyond a turn
    (degrees for radians), a robot whose reach is above 20 m or below 1 cm (millimetres for
    metres), a tool offset longer than the robot's reach. The CLI prints it as one line,
    ``stiffpin: warning: ...``.
    """
