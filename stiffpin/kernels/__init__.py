"""Compiled kernels: the numba backend's per-configuration work (:mod:`stiffpin.backends`).

The NumPy code of :mod:`stiffpin.stiffness`, :mod:`stiffpin.methods`, :mod:`stiffpin.metrics`
and :mod:`stiffpin.ik.backends` is the reference: every kernel here computes what it computes,
configuration by configuration in compiled loops (NumPy's per-call cost on 6x6 matrices, about
a microsecond, is what the batched NumPy path loses to), with the thresholds of
:mod:`stiffpin.tolerances` (a kernel imports no NumPy module of the library), and hands back to
it whatever it does not decide itself (a rigid twist, an ill-conditioned K_C^0, a nearly
redundant passive joint), so every decision and every error stays where the reference makes it.
Tests compare the two to 1e-12 on the zoo (tests/test_backends.py).

Compilation: each kernel is compiled on its first call and cached on disk (numba's
``cache=True``: beside the module in ``__pycache__``, or in the user's cache directory where that
is not writable; ``NUMBA_CACHE_DIR`` moves it). The first call on a fresh install compiles (the
README says how long); later processes load the cache. :func:`warm_up` compiles every kernel at
once, e.g. in a build step; the CLI announces a cold cache on stderr before it compiles.

Which backend computes is the robot's setting (``Robot.backend``; its default is numba where it
is installed and ``STIFFPIN_KERNELS`` is not ``numpy`` or ``0``), for its stiffness and its
inverse kinematics alike (:mod:`stiffpin.backends`, :mod:`stiffpin.ik.backends`); there is no
process-wide switch.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import importlib.util
import os
from pathlib import Path

#: About how long [s] compiling every kernel takes on the 2-core machine of the README's figures
#: (what the CLI announces on a cold cache).
COMPILE_SECONDS = 35
#: The environment variable that selects the NumPy reference (value ``numpy``).
ENVIRONMENT = "STIFFPIN_KERNELS"
_said_bad_cache = False  # the one line about an unreadable cache, said once a process


@functools.cache
def available() -> bool:
    """Whether numba is installed (the kernels can run). Asked without importing it: numba is
    imported with the first kernel module, not with stiffpin (a tenth of a second of every
    command's start-up, ``stiffpin inspect`` included).
    """
    return importlib.util.find_spec("numba") is not None


def jit(function, **options):
    """Compile ``function`` with numba in nopython mode, cached on disk, releasing the GIL
    (``options``: more of numba's, e.g. ``inline="always"``).
    """
    if not available():  # pragma: no cover
        return function
    import numba

    refresh_stale_cache()
    return _recompiled_on_a_bad_cache(numba.njit(cache=True, nogil=True, error_model="numpy", **options)(function))


def helper(function):
    """:func:`jit` for a kernel that only other kernels call, never Python: numba then compiles no
    CPython wrapper for it (the unboxing of every argument, for some a tuple of 20 arrays, which
    such a kernel never runs: about a tenth of the loaded kernels' cold compile).
    """
    return jit(function, no_cpython_wrapper=True)


def _recompiled_on_a_bad_cache(dispatcher):
    """``dispatcher`` (a numba function), made to recompile where its cache cannot be loaded.

    numba loads a kernel's cache index and data with pickle and lets any failure through: a
    truncated ``.nbi`` or ``.nbc`` (a full disk, a killed compile) made every command die with a
    40-line UnpicklingError, ``stiffpin compile`` included (issue 27). Here such a failure removes
    the kernel's index and says so in one line on stderr; numba then compiles the kernel and
    writes a fresh cache (its data files are numbered anew, overwriting the old ones). A stale
    cache (another source or numba version) numba detects and recompiles by itself.
    """
    cache = getattr(dispatcher, "_cache", None)
    load = getattr(cache, "load_overload", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    if load is None or index is None:  # pragma: no cover - another numba's internals: its own behaviour
        return dispatcher

    def load_overload(signature, target_context):
        try:
            return load(signature, target_context)
        except Exception as exc:  # whatever a corrupt pickle raises; recompiling is always right
            global _said_bad_cache
            if not _said_bad_cache:
                import sys

                _said_bad_cache = True
                print(f"stiffpin: the compiled kernels' cache could not be read ({Path(index).name}: {type(exc).__name__}); "
                      "recompiling the kernels whose cache is unreadable", file=sys.stderr, flush=True)
            with contextlib.suppress(OSError):
                os.unlink(index)
            return None

    cache.load_overload = load_overload
    return dispatcher


class LazyModule:
    """A kernel module imported on first use (see :func:`available`): ``lazy("stiffpin.ik.kernels").check``."""

    def __init__(self, name: str):
        self.name = name

    def __getattr__(self, attribute: str):
        value = getattr(importlib.import_module(self.name), attribute)
        # Kept: the next read is a plain attribute (a batch reads kernels thousands of times).
        # A kernel replaced on the module after (a test's patch) is not seen: patch this object.
        setattr(self, attribute, value)
        return value


def lazy(name: str) -> LazyModule:
    """The kernel module ``name``, imported (with numba) when an attribute is first read."""
    return LazyModule(name)


#: The folders whose modules hold compiled kernels (numba caches each kernel beside its module).
KERNEL_FOLDERS = ("kernels", "ik")
#: What compiled code is made of, relative to the package: the kernels' modules and every module
#: they take code or constants from. numba checks only a kernel's own file against its cache, so
#: a change to an inlined helper (``kernels/dense.py``) or a threshold (``tolerances.py``) would
#: leave stale kernels; a stamp over these files in each cache folder removes the cache when any
#: of them changes (:func:`refresh_stale_cache`; tests/test_kernel_cache.py checks the list
#: against the kernels' imports).
COMPILED_SOURCES = ("kernels/serial.py", "kernels/metrics.py", "kernels/legs.py", "kernels/dense.py", "kernels/loaded.py", "ik/kernels.py", "ik/status.py",
                    "tolerances.py")
#: The stamp's file name in each cache folder.
STAMP = "stiffpin-sources.sha256"
_checked_stamp = False


def cache_places() -> list[Path]:
    """Where numba keeps the kernels' cache (:func:`cache_places_by_folder`, every folder's)."""
    return [place for places in cache_places_by_folder().values() for place in places]


def cache_places_by_folder() -> dict[str, list[Path]]:
    """Where numba keeps the cache of each folder of :data:`KERNEL_FOLDERS`, in the order it
    looks: under ``NUMBA_CACHE_DIR`` where that is set, else beside the kernels in
    ``__pycache__`` and, where the package is not writable (an installation owned by another
    user), the user's cache directory. The sub-directory is numba's own name for the folder.
    """
    package = Path(__file__).resolve().parent.parent
    try:
        from numba.core.caching import UserWideCacheLocator
        from numba.misc.appdirs import AppDirs

        def subpath(folder: Path):
            return UserWideCacheLocator.get_suitable_cache_subpath(str(folder / "__init__.py"))

        user = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)
    except (ImportError, AttributeError):  # pragma: no cover - an older or newer numba: the in-tree cache only
        subpath, user = None, None
    custom = os.environ.get("NUMBA_CACHE_DIR")
    places = {}
    for name in KERNEL_FOLDERS:
        folder = package / name
        if custom:
            places[name] = [Path(custom) / subpath(folder) if subpath else Path(custom)]
        else:
            places[name] = [folder / "__pycache__"] + ([user / subpath(folder)] if subpath else [])
    return places


def sources_stamp() -> str:
    """The SHA-256 of :data:`COMPILED_SOURCES` and numba's version: what the cached kernels were compiled from."""
    import hashlib

    import numba

    package = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256(numba.__version__.encode())
    for name in COMPILED_SOURCES:
        digest.update(name.encode() + b"\0" + (package / name).read_bytes())
    return digest.hexdigest()


def refresh_stale_cache() -> list[Path]:
    """Remove the cached kernels of every cache folder whose stamp is not :func:`sources_stamp`
    (compiled from other sources), then stamp the folders; once a process, before the first
    kernel is compiled or loaded. The first place of each kernel folder (where numba writes) is
    stamped even while empty; the others (the user's cache directory) only where they exist. A
    folder that cannot be written is left as numba finds it. Returns the folders emptied.
    """
    from stiffpin.exceptions import StiffpinError
    from stiffpin.io import atomic_write

    global _checked_stamp
    if _checked_stamp:
        return []
    _checked_stamp = True
    stamp = sources_stamp()
    emptied = []
    for places in cache_places_by_folder().values():
        for rank, place in enumerate(places):
            if rank and not place.is_dir():
                continue
            with contextlib.suppress(OSError):
                if (place / STAMP).read_text() == stamp:
                    continue
            with contextlib.suppress(OSError, StiffpinError):
                stale = [f for pattern in ("*.nbi", "*.nbc") for f in place.glob(pattern)]
                for f in stale:
                    f.unlink(missing_ok=True)
                if stale:
                    emptied.append(place)
                place.mkdir(parents=True, exist_ok=True)
                atomic_write(place / STAMP, stamp)
    return emptied


def cache_files() -> list[Path]:
    """The on-disk cache index files of stiffpin's kernels (see :func:`cache_places`)."""
    return sorted(f for place in cache_places() if place.is_dir() for f in place.glob("*.nbi"))


def is_cached() -> bool:
    """Whether compiled kernels are on disk already (the first call then only loads them)."""
    return bool(cache_files())


#: The kernel modules in two groups of about equal compile time (the chain kernels, the map
#: metrics that share their column basis, the IK's and dense's stacked solve; the loaded kernels
#: and the legs'), Python's collector paused: :func:`warm_up` compiles them side by side.
WARM_UP_GROUPS = (("stiffpin.kernels.serial", "stiffpin.kernels.metrics", "stiffpin.ik.kernels", "stiffpin.kernels.dense"),
                  ("stiffpin.kernels.loaded", "stiffpin.kernels.legs"))


def _warm_up_modules(names) -> None:
    """Warm up the modules ``names`` with Python's cyclic garbage collector paused: numba's
    compiler makes millions of small objects, and the collector's passes over them took about a
    fifth of a cold compile (the memory peaks some 150 MB higher, freed when it resumes).
    """
    import gc

    paused = gc.isenabled()
    gc.disable()
    try:
        for name in names:
            importlib.import_module(name).warm_up()
    finally:
        if paused:
            gc.enable()


def _warm_up_in_child(names, connection) -> None:
    """In a spawned process: warm up the modules ``names``, send back None or the failure, and
    leave without Python's teardown (freeing the compiler's millions of objects took most of a
    second, on the warm-up's critical path).
    """
    import sys

    try:
        _warm_up_modules(names)
        failure = None
    except BaseException as exc:  # handed to the parent, which raises it
        failure = exc
    try:
        connection.send(failure)
    except Exception:  # a failure that does not pickle: its text
        connection.send(RuntimeError(f"{type(failure).__name__}: {failure}"))
    connection.close()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def warm_up(jobs: int = 1) -> None:
    """Compile (or load from the cache) every kernel now, on small inputs; with ``jobs`` > 1 the
    groups of :data:`WARM_UP_GROUPS` compile side by side, the first in this process and up to
    ``jobs - 1`` others in a spawned process each (numba caches each module's kernels apart, so
    they do not meet), then this process loads the others' cache. A failure in another process
    is raised here.
    """
    if not available():
        return
    if jobs > 1:
        import multiprocessing

        refresh_stale_cache()  # once, before the processes: they find the stamps current
        context = multiprocessing.get_context("spawn")
        children = []
        for group in WARM_UP_GROUPS[1:jobs]:
            receiving, sending = context.Pipe(duplex=False)
            child = context.Process(target=_warm_up_in_child, args=(group, sending), daemon=True)  # daemon: ends with this one
            child.start()
            sending.close()
            children.append((group, child, receiving))
        _warm_up_modules(WARM_UP_GROUPS[0])
        for group, child, receiving in children:
            try:
                failure, died = receiving.recv(), False
            except EOFError:  # it ended without a word (killed, out of memory)
                failure, died = None, True
            receiving.close()
            child.join()
            if died:
                failure = RuntimeError(f"the process compiling {', '.join(group)} ended with exit status {child.exitcode}")
            if failure is not None:
                raise failure
    _warm_up_modules(name for group in WARM_UP_GROUPS for name in group)
