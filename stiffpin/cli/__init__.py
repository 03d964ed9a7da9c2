"""The ``stiffpin`` command line.

Each subcommand lives in its own module of this package, parses its arguments (with the shared
parsing of :mod:`stiffpin.cli.common`) and calls one library function; :func:`main` turns every
:class:`~stiffpin.exceptions.StiffpinError` into one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import sys
import warnings

from stiffpin.cli import analyze, compensate, compile, identify, init, inspect, maps, symbolic, view
from stiffpin.cli.common import configuration_kwargs
from stiffpin.exceptions import StiffpinError

__all__ = ["configuration_kwargs", "get_argument_parser", "main"]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (with the subcommand) and exit 2, and
    which reads ``-1e6`` (and ``-inf``) as a value, not an option: argparse's own pattern of a
    negative number has no exponent, so ``--wrench -1e6 0 0 0 0 0`` was "expected 6 arguments".
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def get_argument_parser() -> argparse.ArgumentParser:
    """The parser of the ``stiffpin`` command and its subcommands."""
    parser = _Parser(prog="stiffpin", description="Cartesian stiffness of robots with passive joints, compliant actuators and flexible links.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)

    analyze.add_parsers(sub)
    inspect.add_parser(sub)
    init.add_parser(sub)
    maps.add_parser(sub)
    view.add_parser(sub)
    symbolic.add_parser(sub)
    compensate.add_parser(sub)
    identify.add_parser(sub)
    identify.add_design_parser(sub)
    compile.add_parser(sub)
    return parser


def _version() -> str:
    from stiffpin import __version__

    return __version__


#: The subcommands that run the compiled kernels (:mod:`stiffpin.kernels`).
COMPUTING = frozenset({"analyze", "map", "view", "compensate", "identify", "design"})


def announce_compilation() -> None:
    """Where the kernels are not cached yet, say so on stderr and compile them now (once per
    installation), so the cost is announced and not hidden in the first computation.
    """
    from stiffpin import backends, kernels

    if backends.default_name() == "numba" and not kernels.is_cached():
        print(f"stiffpin: compiling the numeric kernels, once for this installation (about {kernels.COMPILE_SECONDS} s); "
              "later runs load them from the cache", file=sys.stderr, flush=True)
        kernels.warm_up(jobs=min(2, os.cpu_count() or 1))


@contextlib.contextmanager
def _slips_as_one_line():
    """Within the block, each :class:`~stiffpin.exceptions.LikelySlipWarning` is shown (never
    raised, whatever the filters) as one line ``stiffpin: warning: ...`` on stderr.
    """
    from stiffpin.exceptions import LikelySlipWarning, printable

    with warnings.catch_warnings():
        warnings.simplefilter("default", LikelySlipWarning)
        shown = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            if issubclass(category, LikelySlipWarning):
                print(f"stiffpin: warning: {printable(str(message))}", file=sys.stderr)
            else:
                shown(message, category, filename, lineno, file, line)

        warnings.showwarning = show
        yield


def main(argv=None) -> int:
    """Run the command line; returns the exit status (0 ok, 2 bad input)."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    try:
        with _slips_as_one_line():
            if args.command in COMPUTING:
                announce_compilation()
            return args.func(args)
    except StiffpinError as exc:
        print(f"stiffpin: error: {exc}", file=sys.stderr)  # one printable line (StiffpinError.__str__)
        return 2
    except KeyboardInterrupt:
        print("stiffpin: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
