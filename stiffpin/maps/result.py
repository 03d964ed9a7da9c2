"""The result of a map, :class:`StiffnessMap`: the grid, the matrices and the metrics at every
point, with masks, a summary, and its files (``.npz``, stored or compressed, read back by
:func:`load_map`; CSV).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from stiffpin.exceptions import NameNotFound, StiffpinError
from stiffpin.maps.chunk import ALL_METRICS, LOADED_STATUS, OK, SINGULAR, UNREACHABLE
from stiffpin.maps.grid import GridAxis
from stiffpin.spatial import readonly

#: The ``.npz`` member of a chunk's result (:func:`~stiffpin.maps.chunk.compute_chunk`'s keys)
#: where it is not the key itself (the metrics, ``stiffness``, ``status``, ``loaded_status``).
_MEMBERS = MappingProxyType({"q": "configurations"})


def file_member(key: str) -> str:
    """The map file's member that holds a chunk's result ``key`` (``q``: ``configurations``)."""
    return _MEMBERS.get(key, key)


@dataclass(frozen=True, eq=False)  # arrays inside: compare .arrays() with numpy, not ==
class StiffnessMap:
    """A stiffness map: the grid, the matrices and the metrics at every point.

    Attributes
    ----------
    robot: the robot's file.
    kind: ``"joints"`` (a serial robot's joint grid) or ``"pose"`` (a platform pose grid).
    axes: the grid axes; arrays below have shape ``shape = (len(axes[0].values), ...)``.
    base: the configuration (nq,) or pose (6,) of the coordinates off the grid.
    fixed: the coordinates fixed by the caller.
    frame: the frame whose stiffness is mapped (world-aligned axes at its origin).
    characteristic_length: l [m] scaling rotations against translations for rank and condition.
    wrench: array, shape (6,) [N, N·m], or None.
    stiffness: array, shape (*shape, 6, 6) [N/m, N/rad, N·m/m, N·m/rad]; NaN where unreachable;
        None in a map computed without its matrices (``matrices=False``, ``--no-matrices``).
    configurations: array, shape (*shape, nq), the joint configuration at each point (from the
        inverse kinematics for a parallel robot); NaN where unreachable.
    poses: array, shape (*shape, 6), the platform pose at each point (parallel), else None.
    metrics: {name: array, shape ``shape``}, see :data:`ALL_METRICS` for names and units; NaN where
        unreachable.
    status: array of int8, shape ``shape``: 0 ok, 1 singular (rank < 6, or no stiffness
        exists), 2 unreachable (inverse kinematics failed, or outside joint limits).
    elapsed: wall time of the computation [s].
    gravity: the factor on the model's gravity in a loaded map (0.0: none), None when the map is
        not loaded.
    loaded_status: array of int8, shape ``shape``, in a loaded map (else None): each point's
        equilibrium, :data:`~stiffpin.maps.chunk.LOADED_STATUS` (0 ok, 1 unstable, 2 no
        equilibrium found, 3 not solved: unreachable). It masks no other metric.
    """

    robot: str
    kind: str
    axes: tuple
    base: np.ndarray
    fixed: dict
    frame: str
    characteristic_length: float
    wrench: np.ndarray | None
    stiffness: np.ndarray | None
    configurations: np.ndarray
    poses: np.ndarray | None
    metrics: Mapping[str, np.ndarray]
    status: np.ndarray
    elapsed: float = field(default=0.0, compare=False)
    gravity: float | None = None
    loaded_status: np.ndarray | None = None
    #: The tool point (x, y, z, roll, pitch, yaw) [m, rad] in ``frame`` where the stiffness and
    #: the metrics are taken (world-aligned axes there), or None: the frame's origin.
    tcp: tuple | None = None

    @property
    def loaded(self) -> bool:
        """Whether the map holds the loaded equilibrium's metrics."""
        return self.loaded_status is not None

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.values.size for a in self.axes)

    @property
    def unreachable(self) -> np.ndarray:
        return self.status == UNREACHABLE

    @property
    def singular(self) -> np.ndarray:
        return self.status == SINGULAR

    @property
    def mask(self) -> np.ndarray:
        """Points that are unreachable or singular."""
        return self.status != OK

    @property
    def n_unreachable(self) -> int:
        return int(self.unreachable.sum())

    @property
    def n_singular(self) -> int:
        return int(self.singular.sum())

    def metric(self, name: str) -> np.ndarray:
        """The metric's array, shape ``shape``."""
        if name not in self.metrics:
            hint = ""
            if name in ALL_METRICS:
                hint = " (a loaded map, with a wrench, holds it)" if ALL_METRICS[name].loaded else " (give a wrench for deflection and rotation)"
            raise NameNotFound("metric", name, self.metrics, where=f"stiffness map{hint}")
        return self.metrics[name]

    def masked(self, name: str) -> np.ma.MaskedArray:
        """The metric with unreachable points masked, and singular ones too unless the metric
        describes the singularity (rank, condition).
        """
        hide = self.unreachable if ALL_METRICS[name].at_singular else self.mask
        values = self.metric(name)
        return np.ma.masked_array(values, mask=hide | np.isnan(values))

    def _tool_text(self) -> str:
        if self.tcp is None:
            return ""
        xyz, rpy = ", ".join(f"{v:.4g}" for v in self.tcp[:3]), self.tcp[3:]
        turned = f", turned ({', '.join(f'{v:.4g}' for v in rpy)}) rad" if any(rpy) else ""
        return f" at the tool point ({xyz}) m{turned}"

    def summary(self, metric: str = "min_translational") -> str:
        """A few lines for the command line."""
        grid = " x ".join(f"{a.name} {a.values[0]:.4g}..{a.values[-1]:.4g} ({a.values.size})" for a in self.axes)
        m = self.masked(metric)
        lines = [
            f"stiffness map of {self.robot}, frame {self.frame!r}{self._tool_text()}: {grid} = {m.size} points in {self.elapsed:.2f} s",
            f"  {self.n_unreachable} unreachable, {self.n_singular} singular",
        ]
        if self.loaded:
            counts = {name: int(np.sum(self.loaded_status == code)) for code, name in LOADED_STATUS.items()}
            lines.append("  loaded equilibrium" + (f" with gravity x{self.gravity:g}" if self.gravity else "") + ": "
                         + ", ".join(f"{n} {name}" for name, n in counts.items()))
        if m.count():
            lines.append(f"  {ALL_METRICS[metric].label}: min {m.min():.6g}, max {m.max():.6g} over {m.count()} points")
        else:
            lines.append(f"  {ALL_METRICS[metric].label}: no point where it is defined")
        return "\n".join(lines)

    def arrays(self) -> dict:
        """Everything as named arrays (the ``.npz`` content; no Python objects)."""
        out = {
            "robot": np.array(self.robot),
            "kind": np.array(self.kind),
            "frame": np.array(self.frame),
            **({} if self.tcp is None else {"tcp": np.asarray(self.tcp, float)}),
            "axis_names": np.array([a.name for a in self.axes]),
            "axis_units": np.array([a.unit for a in self.axes]),
            "base": np.asarray(self.base),
            "fixed_names": np.array(list(self.fixed), dtype=str),
            "fixed_values": np.array(list(self.fixed.values()), dtype=float),
            "characteristic_length": np.array(self.characteristic_length),
            "wrench": np.full(6, np.nan) if self.wrench is None else np.asarray(self.wrench),
            "configurations": np.asarray(self.configurations),
            "status": np.asarray(self.status),
            "mask": self.mask,
            "unreachable": self.unreachable,
            "singular": self.singular,
            "metric_names": np.array(list(self.metrics)),
            "metric_units": np.array([ALL_METRICS[k].unit for k in self.metrics]),
            "elapsed": np.array(self.elapsed),
        }
        if self.stiffness is not None:  # a map without its matrices: no "stiffness" key
            out["stiffness"] = np.asarray(self.stiffness)
        for a in self.axes:
            out[f"axis_{a.name}"] = np.asarray(a.values)
        if self.poses is not None:
            out["poses"] = np.asarray(self.poses)
        for k, v in self.metrics.items():
            out[k] = np.asarray(v)
        if self.loaded:  # only then: an unloaded map's file keeps its keys
            out["loaded_status"] = np.asarray(self.loaded_status)
            out["gravity"] = np.array(float(self.gravity))
        return out

    def save_npz(self, path, compress: bool = False) -> None:
        """Write :meth:`arrays` to an ``.npz`` atomically (read it with ``numpy.load(path)`` or
        :func:`load_map`): stored members (:class:`~stiffpin.maps.npz.NpzWriter`) by default,
        zlib-compressed ones (``numpy.savez_compressed``) with ``compress``, a third
        smaller for a platform's map and several times slower to write.
        """
        from stiffpin.io import atomic_file, output_error
        from stiffpin.maps.npz import NpzWriter

        with atomic_file(path) as fh:
            if compress:
                try:
                    np.savez_compressed(fh, **self.arrays())
                except OSError as exc:
                    raise output_error(path, exc) from None
            else:
                self.finish_npz(NpzWriter(fh, str(path)))

    def finish_npz(self, writer) -> None:
        """Add the members of :meth:`arrays` that ``writer`` (a
        :class:`~stiffpin.maps.npz.NpzWriter`) does not hold yet, and close its file's directory.
        """
        for name, array in self.arrays().items():
            if name not in writer:
                writer.add(name, array)
        writer.close()

    def csv_text(self) -> str:
        """One row per point: grid coordinates, status, metrics (header with units)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        loaded = ["loaded status"] if self.loaded else []
        writer.writerow([a.label for a in self.axes] + ["status"] + loaded + [ALL_METRICS[k].label for k in self.metrics])
        mesh = np.meshgrid(*[a.values for a in self.axes], indexing="ij")
        names = {OK: "ok", SINGULAR: "singular", UNREACHABLE: "unreachable"}
        flat = {k: np.asarray(v).reshape(-1) for k, v in self.metrics.items()}
        status = self.status.reshape(-1)
        for i in range(status.size):
            row = [repr(float(m.reshape(-1)[i])) for m in mesh] + [names[int(status[i])]]
            if self.loaded:
                row.append(LOADED_STATUS[int(self.loaded_status.reshape(-1)[i])])
            row += ["" if np.isnan(flat[k][i]) else repr(float(flat[k][i])) for k in self.metrics]
            writer.writerow(row)
        return buf.getvalue()

    def save_csv(self, path) -> None:
        """Write :meth:`csv_text` atomically."""
        from stiffpin.io import atomic_write

        atomic_write(path, self.csv_text())


def load_map(path) -> StiffnessMap:
    """Read a map written by :meth:`StiffnessMap.save_npz` or ``stiffness_map(out=...)``,
    stored or compressed (the files of earlier releases were compressed).
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError) as exc:
        raise StiffpinError(f"{path}: not a stiffness map .npz ({exc})") from None
    shape = tuple(d[f"axis_{n}"].size for n in d["axis_names"])
    wrench = d["wrench"]
    return StiffnessMap(
        robot=str(d["robot"]),
        kind=str(d["kind"]),
        axes=tuple(GridAxis(str(n), readonly(d[f"axis_{n}"]), str(u)) for n, u in zip(d["axis_names"], d["axis_units"])),
        base=readonly(d["base"]),
        fixed={str(k): float(v) for k, v in zip(d["fixed_names"], d["fixed_values"])},
        frame=str(d["frame"]),
        characteristic_length=float(d["characteristic_length"]),
        wrench=None if np.isnan(wrench).all() else readonly(wrench),
        stiffness=readonly(d["stiffness"]) if "stiffness" in d else None,
        configurations=readonly(d["configurations"]),
        poses=readonly(d["poses"]) if "poses" in d else None,
        metrics=MappingProxyType({str(k): readonly(d[str(k)]).reshape(shape) for k in d["metric_names"]}),
        status=readonly(d["status"], np.int8),
        elapsed=float(d["elapsed"]),
        gravity=float(d["gravity"]) if "gravity" in d else None,
        loaded_status=readonly(d["loaded_status"], np.int8) if "loaded_status" in d else None,
        tcp=tuple(float(v) for v in d["tcp"]) if "tcp" in d else None,
    )
