"""Running a map: the grid cut into chunks, computed in this process (``jobs=1``), over local
processes (``jobs=N``) or on a Dask cluster (``client=``), then merged into a
:class:`~stiffpin.maps.result.StiffnessMap`.

Every chunk starts from the same reference configuration, so the three ways give the same arrays.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from stiffpin.exceptions import ConfigurationError, LimitError
from stiffpin.io import atomic_file, check_destination
from stiffpin.limits import wrap_to_limits
from stiffpin.loaded.solve import checked_gravity
from stiffpin.maps.chunk import ALL_METRICS, compute_chunk
from stiffpin.maps.grid import GridAxis, grid_inputs
from stiffpin.maps.result import StiffnessMap, file_member
from stiffpin.metrics import checked_wrench
from stiffpin.request import ToolPoint, refuse
from stiffpin.spatial import readonly

#: Grid points per chunk: the unit of work sent to a process or a Dask worker (large enough for
#: the inverse kinematics' warm start along the chunk to pay).
DEFAULT_CHUNK_SIZE = 1024
#: The default chunk of a pose grid (not loaded): the batched inverse kinematics runs its lanes
#: side by side, and below about 8192 poses its per-step Python cost shows (Gough B: 51 µs a
#: point at 1024, 37 at 8192, on the README's machine).
POSE_CHUNK_SIZE = 8192
#: Most points in one map: its results take 288 bytes a point for the 6x6 matrix (none with
#: ``matrices=False``), 8 per joint coordinate for the configuration (288 for a 36-joint Gough
#: platform) and 8 per metric, so 0.3 to 0.7 GB at this limit. Checked before any array is made.
MAX_GRID_POINTS = 1_000_000


def cpu_count() -> int:
    """The CPUs this process may run on (its affinity mask where the system has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def check_grid_points(sizes) -> int:
    """The number of points of a grid whose axes have ``sizes`` values, refused beyond
    :data:`MAX_GRID_POINTS` (exact integer arithmetic: no overflow however many axes).
    """
    sizes = [int(n) for n in sizes]
    total = math.prod(sizes)
    if total > MAX_GRID_POINTS:
        shown = " x ".join(str(n) for n in sizes)
        count = f"{total:,}" if total < 10**18 else f"about 10^{len(str(total)) - 1}"
        raise LimitError(f"the grid has {shown} = {count} points; a map has at most {MAX_GRID_POINTS:,} (use fewer steps or split it)",
                         "grid points", total, MAX_GRID_POINTS)
    return total


def check_jobs(jobs, oversubscribe: bool = False) -> int:
    """``jobs`` as a number of processes: a positive integer, at most :func:`cpu_count` unless
    ``oversubscribe``.
    """
    if isinstance(jobs, bool) or int(jobs) != jobs or jobs < 1:
        raise ConfigurationError(f"jobs must be a positive integer, got {jobs!r}")
    cpus = cpu_count()
    if jobs > cpus and not oversubscribe:
        raise LimitError(f"--jobs {int(jobs)} is more processes than the {cpus} CPUs this process may use; give at most {cpus} "
                         "(or pass --oversubscribe, oversubscribe=True, to run more)", "jobs", int(jobs), cpus)
    return int(jobs)


def _axis_sizes(grid) -> list[int]:
    items = list(grid.values()) if isinstance(grid, Mapping) else [a.values if isinstance(a, GridAxis) else tuple(a)[1] for a in grid]
    return [int(np.size(v)) for v in items]


@dataclass(frozen=True, eq=False)
class RobotSource:
    """The robot itself, as a worker rebuilds it: never a path to resolve again.

    A worker in another process (``jobs > 1``) or on a Dask cluster may have another working
    directory, another ``models/`` folder or no example-robot-data; so it receives the URDF's
    text and the parsed annotations as this process read them, and builds the same robot from
    them without opening a file.

    robot_class: :class:`~stiffpin.model.Robot` or :class:`~stiffpin.parallel.ParallelRobot`.
    label: what the user called the robot (``robot.path``), for messages.
    urdf: the URDF's XML text (bytes), as parsed (with its inline ``<stiffpin>`` block, if any).
    annotations: the parsed :class:`~stiffpin.annotations.Annotations`.
    characteristic_length: as given to :func:`stiffpin.load` [m], or None.
    digest: SHA-256 of all of the above; a worker keeps one robot per digest.
    """

    robot_class: type
    label: str
    urdf: bytes
    annotations: object
    characteristic_length: float | None
    digest: str
    #: ((leg tip, mode), ...): the working modes chosen on the robot (docs/parallel.md).
    working_modes: tuple = ()
    #: The robot's backend's name (:mod:`stiffpin.backends`).
    backend: str | None = None

    @classmethod
    def of(cls, robot) -> RobotSource:
        """What a worker needs to rebuild ``robot``."""
        import hashlib
        import pickle

        from lxml import etree

        urdf = etree.tostring(robot.urdf_tree.getroot())
        length = robot.given_characteristic_length
        modes = tuple(sorted(robot.working_modes.items()))
        digest = hashlib.sha256()
        backend = robot.backend.name
        for part in (type(robot).__qualname__.encode(), urdf, pickle.dumps(robot.annotations), repr(length).encode(), repr(modes).encode(), backend.encode()):
            digest.update(len(part).to_bytes(8, "little") + part)
        return cls(type(robot), robot.path, urdf, robot.annotations, length, digest.hexdigest(), modes, backend)

    def __eq__(self, other) -> bool:
        return isinstance(other, RobotSource) and other.digest == self.digest

    def __hash__(self) -> int:
        return hash(self.digest)

    def load(self):
        """The robot, built from the texts (no file is opened)."""
        from stiffpin.annotations import parse_xml

        tree = parse_xml(text=self.urdf)
        robot = self.robot_class(self.label, tree, self.annotations, self.characteristic_length, backend=self.backend)
        if self.working_modes:
            robot.working_modes = dict(self.working_modes)
        return robot


_worker = threading.local()


def run_chunk(source: RobotSource, kind: str, inputs: np.ndarray, wrench=None, loaded: bool = False, gravity: float = 0.0, tcp=None,
              reference=None, matrices: bool = True) -> dict:
    """:func:`~stiffpin.maps.chunk.compute_chunk` in a worker: the robot is loaded once per
    worker (thread). Without ``matrices`` the 6x6 matrices are dropped before they are sent
    back.
    """
    robots = getattr(_worker, "robots", None)
    if robots is None:
        robots = _worker.robots = {}
    if source not in robots:
        robots[source] = source.load()
    result = compute_chunk(robots[source], kind, inputs, wrench, loaded, gravity, tcp, reference)
    if not matrices:
        del result["stiffness"]
    return result


class _Gathered:
    """The chunks' results written into the map's arrays as they come (no chunk kept after).

    n: the grid's points; the arrays are made on the first result, with its keys, dtypes and
    trailing shapes. Without ``matrices`` the 6x6 matrices are dropped as they come.
    """

    def __init__(self, n: int, matrices: bool):
        self.n = n
        self.matrices = matrices
        self.arrays: dict | None = None
        self.elapsed = 0.0  # [s] the chunks' wall time, set once they are all in

    def add(self, start: int, result: dict) -> None:
        if not self.matrices:
            result.pop("stiffness", None)
        self._put(start, result)

    def _put(self, start: int, result: dict) -> None:
        if self.arrays is None:
            self.arrays = {k: np.empty((self.n, *np.shape(v)[1:]), np.asarray(v).dtype) for k, v in result.items()}
        for k, v in result.items():
            self.arrays[k][start : start + len(v)] = v


class _Streamed(_Gathered):
    """The chunks' results written into the map's ``.npz`` as they come, in grid order: a chunk
    done before the ones ahead of it waits in memory until they are written. The map's arrays are
    then the file's members, memory-mapped (:meth:`~stiffpin.maps.npz.NpzWriter.view`).

    shape: the grid's shape; writer: the :class:`~stiffpin.maps.npz.NpzWriter` of the open file fh.
    """

    def __init__(self, n: int, matrices: bool, shape: tuple, writer, fh):
        super().__init__(n, matrices)
        self.shape, self.writer, self.fh = shape, writer, fh
        self.waiting: dict[int, dict] = {}
        self.written = 0  # grid points written, in order
        self.keys: list | None = None

    def _put(self, start: int, result: dict) -> None:
        if self.keys is None:  # the file's members laid out at their full size
            self.keys = list(result)
            for k, v in result.items():
                self.writer.reserve(file_member(k), (*self.shape, *np.shape(v)[1:]), np.asarray(v).dtype)
        self.waiting[start] = result
        while self.written in self.waiting:
            chunk = self.waiting.pop(self.written)
            for k in self.keys:
                self.writer.append(file_member(k), chunk[k])
            self.written += len(chunk["status"])
        if self.written == self.n:
            self.arrays = {k: self.writer.view(self.fh, file_member(k)) for k in self.keys}


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only in place: the map's arrays are this run's own, so unlike
    :func:`~stiffpin.spatial.readonly` no copy (a 10^6-point map's matrices are 288 MB).
    """
    a.setflags(write=False)
    return a


#: Chunks in flight per process: enough to keep every process busy, few enough that the inputs
#: and results waiting in the queues stay a few chunks whatever the grid's size.
IN_FLIGHT_PER_JOB = 2


def _progress_bar(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, disable=not enabled, unit="pt", desc="stiffness map", leave=False, dynamic_ncols=True)


def _run_serial(robot, kind, chunks, load, bar, gathered):
    for start, chunk in chunks:
        gathered.add(start, compute_chunk(robot, kind, chunk, *load))
        bar.update(chunk.shape[0])


#: [s] how often a ``--jobs`` worker checks that its parent is alive.
PARENT_POLL = 0.5


def _end_with_parent(parent: int) -> None:
    """A worker's initializer: a thread that ends the worker once its parent is gone (killed by
    SIGTERM or SIGKILL, no chance to stop it), so no worker outlives the map it computes for; the
    resource tracker, whose pipe the workers hold, then ends too (issue 27).
    """
    if os.getpid() == parent:  # not a child process (a thread pool standing in for one)
        return

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL)
        os._exit(1)

    threading.Thread(target=watch, name="stiffpin-parent-watch", daemon=True).start()


def _kill_workers(pool) -> None:
    """Send SIGTERM to a pool's worker processes (a signal is ending the map)."""
    for pid in list(getattr(pool, "_processes", None) or {}):
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGTERM)


@contextlib.contextmanager
def _workers_end_first(pool, received: list):
    """In the main thread, SIGTERM and SIGHUP (:data:`stiffpin.io.ENDING_SIGNALS`, where not ignored) end the pool's
    workers first, then do what they did before: by default end this process by the signal; in
    :func:`stiffpin.io.atomic_file` raise, so that the file being written is removed, then end
    it. Each signal is appended to ``received``: the pool must then not be waited for (a worker
    ended while it sent a chunk's result leaves the pool's reader waiting for the rest forever).
    """
    from stiffpin.io import handled_ending_signals

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}

    def ending(signum, frame):
        _kill_workers(pool)
        received.append(signum)
        signal.signal(signum, previous[signum])
        if callable(previous[signum]):
            previous[signum](signum, frame)
        else:
            os.kill(os.getpid(), signum)

    try:
        for sig, handling in handled_ending_signals().items():  # an ignored one stays ignored (nohup)
            previous[sig] = handling
            signal.signal(sig, ending)
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _run_processes(source, kind, chunks, load, jobs, bar, gathered):
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    # 'spawn': a fresh interpreter, no copy of this process's Pinocchio state or threads.
    ctx = multiprocessing.get_context("spawn")
    todo = iter(chunks)
    pending = {}
    signalled = []
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_end_with_parent, initargs=(os.getpid(),))

    def submit_next():
        item = next(todo, None)
        if item is not None:
            pending[pool.submit(run_chunk, source, kind, item[1], *load, matrices=gathered.matrices)] = item

    try:
        with _workers_end_first(pool, signalled):
            for _ in range(IN_FLIGHT_PER_JOB * jobs):
                submit_next()
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    start, chunk = pending.pop(future)
                    gathered.add(start, future.result())
                    bar.update(chunk.shape[0])
                    submit_next()
    except KeyboardInterrupt:
        _kill_workers(pool)  # running chunks are dropped, not waited for
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    except BaseException:
        pool.shutdown(wait=not signalled, cancel_futures=True)  # after a signal: the workers are gone, wait for nothing
        raise
    pool.shutdown(wait=True)


def _run_dask(client, source, kind, chunks, load, bar, gathered):
    from distributed import as_completed

    todo = iter(chunks)
    inflight = {}  # key: (future, (start, chunk))

    def submit_next():
        item = next(todo, None)
        if item is None:
            return None
        future = client.submit(run_chunk, source, kind, item[1], *load, matrices=gathered.matrices, pure=False)
        inflight[future.key] = (future, item)
        return future

    workers = max(1, sum(client.nthreads().values()))
    queue = as_completed([f for f in (submit_next() for _ in range(IN_FLIGHT_PER_JOB * workers)) if f is not None])
    try:
        for future in queue:
            _, (start, chunk) = inflight.pop(future.key)
            gathered.add(start, future.result())
            bar.update(chunk.shape[0])
            following = submit_next()
            if following is not None:
                queue.add(following)
    except BaseException:
        client.cancel([f for f, _ in inflight.values()])
        raise


def stiffness_map(
    robot,
    grid,
    *,
    fixed: Mapping[str, float] | None = None,
    wrench=None,
    loaded: bool = False,
    gravity=False,
    reference=None,
    jobs: int = 1,
    client=None,
    chunk_size: int | None = None,
    progress: bool = False,
    oversubscribe: bool = False,
    matrices: bool = True,
    tcp=None,
    out=None,
    compress: bool = False,
) -> StiffnessMap:
    """The stiffness and its metrics at every point of a grid.

    Parameters
    ----------
    robot: from :func:`stiffpin.load`. For ``jobs > 1`` and ``client`` the workers receive the
        robot itself (:class:`RobotSource`: its URDF text and parsed annotations), so they
        compute the same robot whatever their working directory or files.
    grid: {name: values} or a sequence of (name, values) or :class:`GridAxis`, in axis order.
        Names are joint names (serial robot; values [rad] or [m]) or pose coordinates ``x y z``
        [m], ``roll pitch yaw`` [rad] (parallel robot).
    fixed: {name: value} for coordinates held off the grid; the others are at zero (joints) or
        at the home pose (poses: the pose at the reference configuration, :func:`home_pose`).
    wrench: array, shape (6,), (fx, fy, fz, mx, my, mz) [N, N·m] at the endpoint (the platform's
        reference point), world-aligned axes: adds the ``deflection`` and ``rotation`` metrics.
        Checked as the analysis checks it (:func:`stiffpin.metrics.checked_wrench`).
    loaded: also solve the nonlinear equilibrium under ``wrench`` at every point
        (``robot.equilibrium``, docs/loaded.md): adds the ``loaded_deflection`` [m],
        ``loaded_rotation`` [rad] and ``loaded_stable`` metrics and
        :attr:`StiffnessMap.loaded_status`. Needs ``wrench`` (all zeros for gravity alone).
    gravity: with ``loaded``: False, True or a factor on the model's gravity (the URDF's
        inertials) added to the load.
    reference: a grid of poses' reference configuration, a mapping {joint name: value} or a q
        (default the robot's :attr:`~stiffpin.model.Robot.reference`): where the working modes
        are read (docs/parallel.md).
    jobs: number of local processes; 1 computes in this process. At most the CPUs this process
        may use (:func:`cpu_count`) unless ``oversubscribe``; never more than there are chunks.
    client: a ``distributed.Client``: the chunks run on its cluster (``jobs`` is then ignored).
    chunk_size: grid points per chunk (default :data:`POSE_CHUNK_SIZE` for a grid of poses
        without ``loaded``, else :data:`DEFAULT_CHUNK_SIZE`). The chunks, not ``jobs`` or
        ``client``, decide the result: with the same ``chunk_size`` every way of running gives
        the same arrays.
    progress: show a progress bar (tqdm, on stderr).
    oversubscribe: allow more ``jobs`` than CPUs.
    matrices: keep the 6x6 matrices (:attr:`StiffnessMap.stiffness`, 288 bytes a point, most of
        a map's memory); False: ``stiffness`` is None, the metrics are the same.
    tcp: a tool point fixed in the mapped frame, (x, y, z) [m] or (x, y, z, roll, pitch, yaw)
        [m, rad] in the frame's axes, or 4x4 (as :meth:`stiffpin.model.Robot.stiffness` takes
        it): the stiffness and every metric are the tool point's, and ``wrench`` acts there.
        Pose grids stay poses of the frame.
    out: a file to write the map to (``.npz``, what :meth:`StiffnessMap.save_npz` writes),
        atomically: checked before the map starts, unnamed while it is computed, in place once
        complete. Uncompressed, its members are written as the chunks come and the returned
        map's arrays are read-only memory maps of the file, so this process never holds the
        matrices and configurations (576 MB for 10^6 Gough poses). A file replaced later (as
        stiffpin replaces files) leaves them valid; one truncated in place while the map is in
        use does not.
    compress: with ``out``: zlib-compressed members (``numpy.savez_compressed``), written once
        the map is complete (compression needs each array whole): a third smaller for Gough
        B, some 22 s more for 10^6 poses (docs/maps.md).

    Returns
    -------
    :class:`StiffnessMap`.
    """
    jobs = check_jobs(jobs, oversubscribe)
    check_grid_points(_axis_sizes(grid))
    axes, inputs, base, kind = grid_inputs(robot, grid, fixed, reference)
    if kind == "joints" and reference is not None:
        refuse("reference= (--reference)", "a map over joint values", "the reference is where a grid of poses is solved from")
    if chunk_size is None:
        chunk_size = POSE_CHUNK_SIZE if kind == "pose" and not loaded else DEFAULT_CHUNK_SIZE
    if int(chunk_size) != chunk_size or chunk_size < 1:
        raise ConfigurationError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    if wrench is not None:
        wrench = checked_wrench(wrench)
    gravity = checked_gravity(gravity)
    if loaded and wrench is None:
        raise ConfigurationError("a loaded map needs a wrench (give zeros, (0, 0, 0, 0, 0, 0), for gravity alone)")
    if gravity and not loaded:
        raise ConfigurationError("gravity acts in a loaded map only: pass loaded=True (--loaded) with it")
    tool = ToolPoint.of(tcp)
    load = (wrench, bool(loaded), gravity, tool, robot.reference_configuration(reference))
    if kind == "joints":  # revolute angles by whole turns into their limits, as Robot.configuration
        inputs, _ = wrap_to_limits(robot.model, inputs)
    shape = tuple(a.values.size for a in axes)
    n = inputs.shape[0]
    chunks = [(i, inputs[i : i + int(chunk_size)]) for i in range(0, n, int(chunk_size))]  # views, not copies
    run = (robot, kind, chunks, load, client, jobs, progress)
    fields = {"robot": robot.path, "kind": kind, "axes": axes, "base": readonly(base), "fixed": dict(fixed or {}), "frame": robot.stiffness_frame,
              "characteristic_length": float(robot.characteristic_length), "wrench": None if wrench is None else readonly(wrench),
              "poses": _frozen(inputs.reshape(*shape, 6)) if kind == "pose" else None, "gravity": gravity if loaded else None,
              "tcp": None if tool is None else tuple(tool.coordinates())}
    if out is None or compress:  # compressed: zlib needs each array whole, so the file is written last
        if out is not None:
            check_destination(out)  # before the work, not after it
        result = _merged(_computed(*run, _Gathered(n, bool(matrices))), shape, loaded, fields)
        if out is not None:
            result.save_npz(out, compress=True)
        return result
    from stiffpin.maps.npz import NpzWriter

    with atomic_file(out) as fh:
        writer = NpzWriter(fh, str(out))
        result = _merged(_computed(*run, _Streamed(n, bool(matrices), shape, writer, fh)), shape, loaded, fields)
        result.finish_npz(writer)
    return result


def _computed(robot, kind, chunks, load, client, jobs, progress, gathered):
    """Every chunk computed into ``gathered``; the elapsed time [s] is set on it."""
    start = time.perf_counter()
    with _progress_bar(gathered.n, progress) as bar:
        if client is not None:
            _run_dask(client, RobotSource.of(robot), kind, chunks, load, bar, gathered)
        elif jobs > 1 and len(chunks) > 1:
            _run_processes(RobotSource.of(robot), kind, chunks, load, min(jobs, len(chunks)), bar, gathered)
        else:
            _run_serial(robot, kind, chunks, load, bar, gathered)
    gathered.elapsed = time.perf_counter() - start
    return gathered


def _merged(gathered, shape: tuple, loaded: bool, fields: dict) -> StiffnessMap:
    """The :class:`StiffnessMap` of the gathered chunks' arrays, shaped as the grid."""
    merged = dict(gathered.arrays)
    status = merged.pop("status").reshape(shape)
    K = merged.pop("stiffness").reshape(*shape, 6, 6) if "stiffness" in merged else None
    Q = merged.pop("q").reshape(*shape, -1)
    loaded_status = merged.pop("loaded_status").reshape(shape) if loaded else None
    metrics = {name: merged[name].reshape(shape) for name in ALL_METRICS if name in merged}
    return StiffnessMap(
        **fields,
        stiffness=None if K is None else _frozen(K),
        configurations=_frozen(Q),
        metrics=MappingProxyType({k: _frozen(v) for k, v in metrics.items()}),
        status=_frozen(status),
        elapsed=gathered.elapsed,
        loaded_status=None if loaded_status is None else readonly(loaded_status, np.int8),
    )
