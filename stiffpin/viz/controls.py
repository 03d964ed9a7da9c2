"""The control panel's model: which sliders a robot gets, the state they set, what the readout shows.

NumPy only, no server and no page: :func:`sliders` gives each mode's sliders (a serial robot's
joints; a parallel robot's six pose coordinates about its home pose, or its actuators),
:class:`ViewState` is what the controls hold, and :func:`readout` turns a stiffness result into
the numbers the panel shows (JSON-ready, full precision).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from stiffpin.exceptions import ConfigurationError, SingularityError
from stiffpin.spatial import POSE_COORDINATES

#: Default half-range of the pose sliders' translations, as a fraction of the characteristic length.
TRANSLATION_FRACTION = 0.1
#: Default half-range of the pose sliders' rotations [rad].
ROTATION_RANGE = 0.35
#: Steps of a slider over its range (the arrow keys move one step).
SLIDER_STEPS = 200
#: Joint limits beyond this [rad or m] are "no limit" (Pinocchio's default is the largest float).
NO_LIMIT = 1e6
#: How the panel names the scene groups (:meth:`stiffpin.viz.Viewer.set_visible` names).
GROUP_LABELS = {
    "robot": "robot",
    "ellipsoid/translational": "translational ellipsoid (magenta)",
    "ellipsoid/rotational": "rotational ellipsoid (yellow)",
    "free_motions": "free motions (red axes, green arrows)",
    "legs": "legs' contributions (teal)",
    "legend": "legend",
}


@dataclass(frozen=True)
class Slider:
    """One slider: ``name`` (a joint, pose coordinate or actuator), its label, unit, range and value.

    lower, upper, step: [rad or m]; value: its value at the current configuration [rad or m].
    """

    name: str
    label: str
    unit: str
    lower: float
    upper: float
    step: float
    value: float

    def as_dict(self) -> dict:
        return {"name": self.name, "label": self.label, "unit": self.unit, "lower": self.lower, "upper": self.upper,
                "step": self.step, "value": self.value}


def _slider(name: str, unit: str, lower: float, upper: float, value: float) -> Slider:
    lower, upper = min(lower, value), max(upper, value)  # a configuration outside the range widens it
    return Slider(name, f"{name} [{unit}]", unit, float(lower), float(upper), float((upper - lower) / SLIDER_STEPS), float(value))


def _joint(robot, name: str):
    return robot.model.joints[robot.model.getJointId(name)]


def slider_joints(robot) -> tuple[str, ...]:
    """The joints a serial robot's sliders move: those of one coordinate (revolute, prismatic,
    continuous); others stay where the configuration puts them.
    """
    return tuple(n for n in robot.joint_names if _joint(robot, n).nv == 1)


def joint_values(robot, q: np.ndarray, names) -> dict:
    """{joint: value [rad or m]} of 1-dof joints from a configuration in Pinocchio's order (a
    continuous joint's angle from its cos, sin).
    """
    out = {}
    for name in names:
        j = _joint(robot, name)
        out[name] = float(q[j.idx_q]) if j.nq == 1 else math.atan2(float(q[j.idx_q + 1]), float(q[j.idx_q]))
    return out


def _joint_range(robot, name: str) -> tuple[float, float, str]:
    j = _joint(robot, name)
    prismatic = j.shortname().replace("JointModel", "").startswith("P")
    unit = "m" if prismatic else "rad"
    if j.nq == 2:  # continuous
        return -math.pi, math.pi, unit
    lower, upper = float(robot.model.lowerPositionLimit[j.idx_q]), float(robot.model.upperPositionLimit[j.idx_q])
    if not (math.isfinite(lower) and math.isfinite(upper)) or upper - lower <= 0 or max(abs(lower), abs(upper)) > NO_LIMIT:
        half = robot.characteristic_length if prismatic else math.pi
        return -half, half, unit
    return lower, upper, unit


def joint_sliders(robot, names, values: dict) -> list[Slider]:
    """A slider per joint of ``names`` over its limits (continuous joints and unlimited revolutes
    ±π, unlimited prismatics ± the characteristic length), at ``values``.
    """
    out = []
    for name in names:
        lower, upper, unit = _joint_range(robot, name)
        out.append(_slider(name, unit, lower, upper, values[name]))
    return out


def pose_sliders(home, pose, translation_range: float, rotation_range: float) -> list[Slider]:
    """Six sliders x, y, z [m], roll, pitch, yaw [rad] over home ± the ranges, at ``pose``."""
    out = []
    for i, name in enumerate(POSE_COORDINATES):
        half, unit = (translation_range, "m") if i < 3 else (rotation_range, "rad")
        out.append(_slider(name, unit, float(home[i]) - half, float(home[i]) + half, float(pose[i])))
    return out


def pose_ranges(robot, translation_range: float | None, rotation_range: float | None) -> tuple[float, float]:
    """The pose sliders' half-ranges [m, rad], checked; defaults :data:`TRANSLATION_FRACTION` of
    the characteristic length and :data:`ROTATION_RANGE`.
    """
    t = TRANSLATION_FRACTION * robot.characteristic_length if translation_range is None else translation_range
    r = ROTATION_RANGE if rotation_range is None else rotation_range
    for name, value in (("translation range", t), ("rotation range", r)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ConfigurationError(f"the pose sliders' {name} must be a positive number, got {value!r}")
    return float(t), float(r)


@dataclass(frozen=True)
class ViewState:
    """What the controls hold: the configuration, the wrench, the scales, the visible groups.

    mode: ``"q"`` (joint sliders, serial robots), ``"pose"`` or ``"actuators"`` (parallel).
    q: array, shape (nq,), the configuration drawn (Pinocchio's order).
    joints: {joint: value [rad or m]} of the slider joints (serial robots).
    pose: (x, y, z, roll, pitch, yaw) [m, rad] of the platform (parallel robots), else None.
    actuators: {actuator: value [m or rad]} (parallel robots).
    wrench: array, shape (6,), (fx, fy, fz, mx, my, mz) [N, N·m] for the deflection.
    force, torque: the ellipsoid scales F [N], M [N·m].
    visible: {scene group: shown}.
    loaded: whether the deflected robot is drawn at the equilibrium under ``wrench`` (and gravity).
    exaggerate: its magnification N (None: not chosen yet).
    gravity: the factor on the model's gravity in that load (0: none, 1: the URDF's weight).
    message: why the last request was refused (e.g. an unreachable pose), else None.
    version: counts the changes, so a page can ask for those after the one it has.

    ``q`` is a read-only array and the mappings are read-only views: the state changes only
    through the handle (:meth:`stiffpin.viz.InteractiveViewer.set`).
    """

    mode: str
    q: np.ndarray = field(compare=False)  # the configuration is compared through joints / pose / actuators
    joints: dict = field(default_factory=dict)
    pose: tuple | None = None
    actuators: dict = field(default_factory=dict)
    wrench: tuple = (0.0,) * 6
    force: float = 1.0
    torque: float = 1.0
    visible: dict = field(default_factory=dict)
    loaded: bool = False
    exaggerate: float | None = None
    gravity: float = 0.0
    message: str | None = None
    version: int = 0

    def __post_init__(self):
        # Read-only views: the handle's state changes only through set().
        q = np.array(self.q, dtype=float)
        q.setflags(write=False)
        object.__setattr__(self, "q", q)
        for name in ("joints", "actuators", "visible"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    def values(self, mode: str | None = None) -> dict:
        """The sliders' values of a mode (default: the current one): {name: value}."""
        mode = mode or self.mode
        if mode == "q":
            return dict(self.joints)
        if mode == "pose":
            return dict(zip(POSE_COORDINATES, self.pose or ()))
        return dict(self.actuators)

    def as_dict(self) -> dict:
        return {"mode": self.mode, "q": [float(x) for x in self.q], "joints": dict(self.joints), "pose": None if self.pose is None else list(self.pose),
                "actuators": dict(self.actuators), "wrench": list(self.wrench), "force": self.force, "torque": self.torque,
                "visible": dict(self.visible), "loaded": self.loaded, "exaggerate": self.exaggerate, "gravity": self.gravity,
                "message": self.message, "version": self.version}


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _screws(screws) -> list[str]:
    return [s.describe() for s in screws]


def rigid_motions(result) -> list[str]:
    """The twists the result says the robot cannot follow, as phrases (results without them: [])."""
    screws = getattr(result, "rigid_screws", None)
    return _screws(screws()) if callable(screws) else []


def leg_modes(result) -> list[dict]:
    """Each leg's tip, rank and working mode (None where the result does not carry one)."""
    return [{"tip": leg.tip, "rank": int(leg.rank), "mode": getattr(leg, "mode", None)} for leg in result.legs]


def readout(result, wrench) -> dict:
    """The panel's readout of a result, JSON-ready, in SI units and full precision.

    Returns
    -------
    {"rank", "condition" (None for infinite), "translational": {"values" [N/m], "directions"
    (rows)}, "rotational": {"values" [N·m/rad], "axes" (rows)}, "wrench", "deflection" (6
    numbers [m, rad] or None), "deflection_error", "free_motions", "rigid_motions" (phrases),
    "legs" (tip, rank, mode), "position" [m], "pose" (parallel robots)}.
    """
    tv, tdir = result.translational_stiffness()
    rv, rdir = result.rotational_stiffness()
    wrench = np.asarray(wrench, float)
    try:
        deflection, why = [float(x) for x in result.deflection(wrench)], None
    except SingularityError as exc:
        deflection, why = None, str(exc)
    out = {
        "rank": int(result.rank),
        "condition": _finite(result.condition),
        "translational": {"values": [float(x) for x in tv], "directions": np.asarray(tdir).T.tolist()},
        "rotational": {"values": [float(x) for x in rv], "axes": np.asarray(rdir).T.tolist()},
        "wrench": [float(x) for x in wrench],
        "deflection": deflection,
        "deflection_error": why,
        "free_motions": _screws(result.free_screws()) if result.singular else [],
        "rigid_motions": rigid_motions(result),
        "legs": leg_modes(result),
        "position": [float(x) for x in np.asarray(result.placement)[:3, 3]],
    }
    if "pose" in result.extra:
        out["pose"] = [float(x) for x in result.extra["pose"]]
    return out


def loaded_readout(drawn) -> dict:
    """The panel's readout of a loaded equilibrium as drawn (a
    :class:`~stiffpin.viz.deflected.Exaggeration`), JSON-ready, SI units.

    Returns
    -------
    {"error": None, "factor": N, "wrench" [N, N·m], "gravity", "deflection": the endpoint's twist
    (p - p0, log3(R R0^T)) [m, rad] in world-aligned axes, "stability", "description" (one line)}.
    """
    loaded = drawn.loaded
    return {"error": None, "factor": float(drawn.factor), "wrench": [float(x) for x in loaded.wrench], "gravity": float(loaded.gravity),
            "deflection": [float(x) for x in loaded.deflection], "stability": str(loaded.stability), "description": drawn.describe()}


def loaded_failure(wrench, gravity: float, error: str) -> dict:
    """The panel's readout where no loaded equilibrium was found: {"error": one line, "wrench",
    "gravity"} (the unloaded robot stays drawn).
    """
    return {"error": f"no loaded equilibrium here: {error}", "wrench": [float(x) for x in wrench], "gravity": float(gravity)}
