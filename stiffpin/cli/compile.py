"""``stiffpin compile``: the numeric kernels compiled now, once per installation (a set-up step)."""

from __future__ import annotations

import sys
import time


def cmd_compile(args) -> int:
    """Compile stiffpin's numeric kernels (numba) into their on-disk cache now, so that no
    analysis pays for it later; a second run only loads them. Prints where the cache is.
    """
    from stiffpin import kernels

    if not kernels.enabled():
        print("stiffpin: the compiled kernels are off (numba missing or STIFFPIN_KERNELS=numpy): nothing to compile")
        return 0
    cached = kernels.is_cached()
    if not cached:
        print(f"stiffpin: compiling the numeric kernels, once for this installation (about {kernels.COMPILE_SECONDS} s)", file=sys.stderr, flush=True)
    start = time.perf_counter()
    kernels.warm_up()
    files = kernels.cache_files()
    where = files[0].parent if files else "(no cache directory)"
    verb = "loaded" if cached else "compiled"
    print(f"stiffpin: kernels {verb} in {time.perf_counter() - start:.1f} s; cache: {where} ({len(files)} index files)")
    return 0


def add_parser(sub) -> None:
    """Register ``compile``."""
    p = sub.add_parser("compile", help="compile the numeric kernels now (once per installation), not on the first analysis",
                       description=cmd_compile.__doc__)
    p.set_defaults(func=cmd_compile)
