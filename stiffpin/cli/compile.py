"""``stiffpin compile``: the numeric kernels compiled now, once per installation (a set-up step)."""

from __future__ import annotations

import os
import sys
import time


def cmd_compile(args) -> int:
    """Compile stiffpin's numeric kernels (numba) into their on-disk cache now, so that no
    analysis pays for it later; a second run only loads them. Prints where the cache is.
    """
    from stiffpin import backends, kernels

    if backends.default_name() != "numba":
        print("stiffpin: the compiled kernels are off (numba missing or STIFFPIN_KERNELS=numpy): nothing to compile")
        return 0
    cached = kernels.is_cached()
    if not cached:
        print(f"stiffpin: compiling the numeric kernels, once for this installation (about {kernels.COMPILE_SECONDS} s)", file=sys.stderr, flush=True)
    before = _stamps(kernels.cache_files())
    start = time.perf_counter()
    kernels.warm_up(jobs=args.jobs)
    files = kernels.cache_files()
    where = ", ".join(sorted({str(f.parent) for f in files})) if files else "(no cache directory)"
    verb = "loaded" if cached else "compiled"
    rewritten = sum(1 for path, stamp in _stamps(files).items() if before.get(path) != stamp)
    # numba recompiles a stale cache (another source or numba version) without a word: say it
    note = f", {rewritten} recompiled (their cache was stale or unreadable)" if cached and rewritten else ""
    print(f"stiffpin: kernels {verb} in {time.perf_counter() - start:.1f} s{note}; cache: {where} ({len(files)} index files)")
    return 0


def _stamps(files) -> dict:
    """{index file: its modification time [ns]} (a rewritten index is a recompiled kernel)."""
    out = {}
    for path in files:
        try:
            out[path] = path.stat().st_mtime_ns
        except OSError:
            pass
    return out


def add_parser(sub) -> None:
    """Register ``compile``."""
    p = sub.add_parser("compile", help="compile the numeric kernels now (once per installation), not on the first analysis",
                       description=cmd_compile.__doc__)
    p.add_argument("--jobs", type=_jobs, default=min(2, os.cpu_count() or 1), metavar="N",
                   help="processes that compile side by side (default: 2, or 1 on a single core)")
    p.set_defaults(func=cmd_compile)


def _jobs(text: str) -> int:
    """``--jobs``: a whole number of processes, at least 1."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of processes; give e.g. --jobs 2") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} processes: give at least 1")
    return value
