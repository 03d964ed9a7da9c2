"""What a map measures, and one chunk of grid points measured.

A chunk is one kinematic pass per point (a pose's inverse kinematics, or a configuration's
chain Jacobians) whose Jacobians give the stiffness, the resisted wrenches and the metrics of
:mod:`stiffpin.metrics`, the ones :class:`stiffpin.analysis.StiffnessResult` uses at a single
point: the geometric rank, the condition number, the principal stiffnesses and the deflection
under a wrench. Points of rank 6 take the compiled kernels of :mod:`stiffpin.kernels.metrics`
where they are enabled; the NumPy code here and in :mod:`stiffpin.metrics` is the reference. With ``loaded=True`` each point's nonlinear equilibrium under the
wrench (and gravity) is solved too (``robot.equilibrium``, :mod:`stiffpin.loaded`): the
``loaded_*`` metrics and a per-point :data:`LOADED_STATUS`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from stiffpin import methods, metrics
from stiffpin import stiffness as sm
from stiffpin.exceptions import SingularityError, StiffpinError
from stiffpin.request import ToolPoint
from stiffpin.spatial import pose_matrices

#: Status codes of a grid point.
OK, SINGULAR, UNREACHABLE = 0, 1, 2
#: Status codes of a grid point's loaded equilibrium (``loaded_status``, maps with ``loaded=True``):
#: a stable (or neutral) equilibrium; an unstable one (buckled: the loading path loses stability
#: at a bifurcation below the load; the loaded metrics are NaN, ``loaded_stable`` 0); none found
#: (a limit point below the load, or Newton failed: NaN); not solved (the point is unreachable: NaN).
LOADED_OK, LOADED_UNSTABLE, NO_EQUILIBRIUM, NOT_SOLVED = 0, 1, 2, 3
LOADED_STATUS = MappingProxyType({LOADED_OK: "ok", LOADED_UNSTABLE: "unstable", NO_EQUILIBRIUM: "no equilibrium", NOT_SOLVED: "not solved"})


@dataclass(frozen=True)
class Metric:
    """A scalar read from the stiffness at each point.

    name: the key in :attr:`StiffnessMap.metrics`, the ``.npz`` and the CSV.
    unit: its unit, e.g. ``"N/m"``; ``"1"`` for dimensionless.
    description: what it is.
    at_singular: whether it is meaningful (and so shown, not masked) at singular points.
    needs_wrench: whether it needs a wrench.
    loaded: whether it needs the loaded equilibrium (maps with ``loaded=True``).
    """

    name: str
    unit: str
    description: str
    at_singular: bool = False
    needs_wrench: bool = False
    loaded: bool = False

    @property
    def label(self) -> str:
        """``"name [unit]"`` for axes and colour bars."""
        return f"{self.name.replace('_', ' ')} [{self.unit}]"


METRICS: Mapping[str, Metric] = MappingProxyType(
    {
        m.name: m
        for m in (
            Metric(
                "min_translational",
                "N/m",
                "smallest principal translational stiffness, rotations free (Schur complement K_tt - K_tr K_rr^+ K_rt, from the factored compliance)",
            ),
            Metric("max_translational", "N/m", "largest principal translational stiffness, rotations free"),
            Metric("min_rotational", "N·m/rad", "smallest principal rotational stiffness, translations free (K_rr - K_rt K_tt^+ K_tr)"),
            Metric("max_rotational", "N·m/rad", "largest principal rotational stiffness, translations free"),
            Metric(
                "deflection",
                "m",
                "magnitude of the translational deflection under the wrench (inf: the wrench pushes along a free motion)",
                needs_wrench=True,
            ),
            Metric("rotation", "rad", "magnitude of the rotational deflection under the wrench", needs_wrench=True),
            Metric(
                "condition",
                "1",
                "condition number of D K D on the wrenches the robot resists, D = diag(l, l, l, 1, 1, 1)",
                at_singular=True,
            ),
            Metric(
                "rank", "1", "number of independent wrenches the robot resists (6: not singular), judged geometrically", at_singular=True
            ),
        )
    }
)


#: The loaded equilibrium's metrics (maps with ``loaded=True``, which need a wrench).
LOADED_METRICS: Mapping[str, Metric] = MappingProxyType(
    {
        m.name: m
        for m in (
            Metric("loaded_deflection", "m", "magnitude of the translational part of the endpoint's deflection twist at the nonlinear "
                   "equilibrium under the wrench (and gravity, if asked); NaN where loaded_status is not ok", at_singular=True,
                   needs_wrench=True, loaded=True),
            Metric("loaded_rotation", "rad", "magnitude of the rotational part of that deflection twist", at_singular=True, needs_wrench=True,
                   loaded=True),
            Metric("loaded_stable", "1", "1 where the loaded equilibrium is stable (or neutral), 0 where it is unstable, NaN where none was found",
                   at_singular=True, needs_wrench=True, loaded=True),
        )
    }
)
#: Every metric a map can hold: :data:`METRICS` then :data:`LOADED_METRICS`.
ALL_METRICS: Mapping[str, Metric] = MappingProxyType({**METRICS, **LOADED_METRICS})


def metric_names(wrench, loaded: bool = False) -> list[str]:
    """The metrics a map holds: those of :data:`METRICS` without a wrench, the wrench's with one,
    and :data:`LOADED_METRICS` with ``loaded``.
    """
    return [name for name, m in ALL_METRICS.items() if (wrench is not None or not m.needs_wrench) and (loaded or not m.loaded)]


def resisted_wrenches(robot, Q: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Per point, wrenches spanning what the robot resists: shape (n, 6, 6 * chains) [N, N·m].

    A chain resists null(J_q^T); a parallel robot the span of its legs' (section III). Unused
    columns are zero. ``Q``: the user's configurations, shape (n, nq).
    """
    chains = list(robot.chains.values()) or [robot.chain()]  # the legs', or the endpoint's (chain() names a missing endpoint)
    return wrench_bases([chain.jacobians(Q)[1] for chain in chains], scale)


def wrench_bases(J_q, scale: np.ndarray) -> np.ndarray:
    """:func:`resisted_wrenches` from the chains' passive columns ``J_q`` (a sequence of arrays
    (n, 6, n_q), world-aligned axes at the common reference point): shape (n, 6, 6 * chains).
    """
    return np.concatenate([sm.wrench_basis(J, scale) for J in J_q], axis=2)  # (n, 6, 6) each, unused columns zero


def point_metrics(K: np.ndarray, U: np.ndarray, rank: np.ndarray, scale: np.ndarray, wrench=None, factor=None) -> dict:
    """The metrics of a batch of stiffness matrices (n, 6, 6) with known wrench spaces.

    ``U``, ``rank``: from :func:`stiffpin.metrics.wrench_spaces`; ``factor``: the compliance
    factors (n, 6, p) the analysis uses (a serial chain's J_theta L; default from K).
    Returns {name: array (n,)}.
    """
    n = K.shape[0]
    out = {name: np.full(n, np.nan) for name in metric_names(wrench)}
    out["rank"] = rank.astype(float)
    if n == 0:
        return out
    if factor is None:
        factor = metrics.compliance_factor(K, U, rank, scale)
    tv, _ = metrics.schur_principal(K, "translational", scale, U, rank, factor)
    rv, _ = metrics.schur_principal(K, "rotational", scale, U, rank, factor)
    out["min_translational"], out["max_translational"] = tv[:, 0], tv[:, -1]
    out["min_rotational"], out["max_rotational"] = rv[:, 0], rv[:, -1]
    out["condition"] = metrics.factor_condition(factor, U, rank, scale)
    if wrench is not None:
        _, free = metrics.bases(U, rank, scale)
        t, _ = metrics.deflection(K, rank, free, wrench, scale, factor)  # inf where unbounded
        out["deflection"] = np.linalg.norm(t[:, :3], axis=1)
        out["rotation"] = np.linalg.norm(t[:, 3:], axis=1)
    return out


def loaded_metrics(robot, Q: np.ndarray, reachable: np.ndarray, wrench: np.ndarray, gravity: float, tcp=None) -> dict:
    """The ``loaded_*`` metrics and ``loaded_status`` (:data:`LOADED_STATUS`) at configurations Q.

    Each reachable row is the commanded configuration of ``robot.equilibrium(q, wrench=,
    gravity=, tcp=)`` (``tcp``: the tool point the wrench acts at and the deflection is of) (a parallel robot's closed configuration): one point whose equilibrium is not
    found or not stable is NaN with its status, never an exception. The rows start in the
    loading path's first trial, taken whole for every row at once (a serial robot's in the
    compiled lanes, :func:`stiffpin.loaded.serial.lane_deflections`; a parallel robot's in
    lock-step, :func:`stiffpin.loaded.parallel.trial_deflections`); the rows it hands back take
    ``robot.equilibrium``.
    """
    from stiffpin.loaded import EquilibriumError

    n = Q.shape[0]
    out = {name: np.full(n, np.nan) for name in LOADED_METRICS}
    status = np.full(n, NOT_SOLVED, dtype=np.int8)
    todo = np.nonzero(reachable)[0]
    # the loading path's first trial of every point at once, taken whole: a serial robot's in the
    # compiled lanes, a parallel robot's in lock-step (as equilibrium_many)
    if robot.is_parallel:
        from stiffpin.loaded.parallel import trial_deflections as first_trials
    else:
        from stiffpin.loaded.serial import lane_deflections as first_trials
    done, twists = first_trials(robot, Q[todo], wrench, gravity, tcp)
    rows = todo[done]
    status[rows], out["loaded_stable"][rows] = LOADED_OK, 1.0
    out["loaded_deflection"][rows] = np.linalg.norm(twists[done, :3], axis=1)
    out["loaded_rotation"][rows] = np.linalg.norm(twists[done, 3:], axis=1)
    todo = todo[~done]
    for i in todo:
        try:
            with np.errstate(all="ignore"):  # a diverging Newton is reported by its status
                result = robot.equilibrium(Q[i], wrench=wrench, gravity=gravity, tcp=tcp)
        except EquilibriumError as error:  # the loading path stopped below the load: buckled, or no equilibrium beyond a limit point
            buckled = error.critical is not None and error.critical.kind == "bifurcation"
            status[i] = LOADED_UNSTABLE if buckled else NO_EQUILIBRIUM
            out["loaded_stable"][i] = 0.0 if buckled else np.nan
            continue
        except (StiffpinError, np.linalg.LinAlgError, FloatingPointError):
            status[i] = NO_EQUILIBRIUM
            continue
        twist = np.asarray(result.deflection)
        if not np.all(np.isfinite(twist)):
            status[i] = NO_EQUILIBRIUM
        elif not result.stable:
            status[i], out["loaded_stable"][i] = LOADED_UNSTABLE, 0.0
        else:
            status[i], out["loaded_stable"][i] = LOADED_OK, 1.0
            out["loaded_deflection"][i] = np.linalg.norm(twist[:3])
            out["loaded_rotation"][i] = np.linalg.norm(twist[3:])
    out["loaded_status"] = status
    return out


def compute_chunk(robot, kind: str, inputs: np.ndarray, wrench=None, loaded: bool = False, gravity: float = 0.0, tcp=None,
                  reference=None) -> dict:
    """Stiffness and metrics at a chunk of points.

    One kinematic pass per point: a pose's inverse kinematics returns the legs' Jacobians at the
    solution (:meth:`~stiffpin.parallel.ParallelRobot.stiffness_and_passive_jacobians`), a
    configuration's chain Jacobians are computed once; the stiffness, the resisted wrenches and
    (serial) the compliance factor J_theta L all come from them. Where the robot's backend is
    compiled (:attr:`stiffpin.backends.Backend.map_metrics`) the points of rank 6 take
    :mod:`stiffpin.kernels.metrics`; every other point (lower rank, too close to a threshold to
    call) takes the NumPy reference, :func:`stiffpin.metrics.wrench_spaces` and
    :func:`point_metrics`.

    Parameters
    ----------
    robot: a :class:`~stiffpin.model.Robot` or :class:`~stiffpin.parallel.ParallelRobot`.
    kind: ``"joints"`` (``inputs`` are configurations, shape (n, nq)) or ``"pose"`` (platform
        poses, shape (n, 6), x y z roll pitch yaw [m, rad]).
    wrench: array, shape (6,) [N, N·m], or None.
    loaded: also solve each point's loaded equilibrium (needs ``wrench``): :func:`loaded_metrics`.
    gravity: with ``loaded``, the factor on the model's gravity (0: none).
    tcp: a tool point fixed in the mapped frame (:class:`~stiffpin.request.ToolPoint` or what
        ``tcp=`` takes): the stiffness, the resisted wrenches and the compliance factor are moved
        there (eq. (6)) before any metric, so every metric and the wrench are the tool point's.
    reference: poses' reference configuration, a q, shape (nq,) (default the robot's
        :attr:`~stiffpin.model.Robot.reference`).

    Returns
    -------
    dict of arrays: ``stiffness`` (n, 6, 6), ``q`` (n, nq), ``status`` (n,) and every metric (n,);
    with ``loaded`` also ``loaded_status`` (n,).
    """
    inputs = np.asarray(inputs, float)
    wrench = None if wrench is None else metrics.checked_wrench(wrench)
    n = inputs.shape[0]
    D = sm.scaling(robot.characteristic_length)
    status = np.full(n, OK, dtype=np.int8)
    if kind == "pose" and robot.legs:  # the legs' IK hands their Jacobians on
        # An explicit reference: the chunk's result does not depend on what was solved before.
        Q, ok, K, J_q = robot.stiffness_and_passive_jacobians(inputs, reference=reference)
        sel = np.nonzero(ok)[0]
        if sel.size < n:
            J_q = [J[sel] for J in J_q]
        factor = None
        status[ok & ~np.isfinite(K).all(axis=(1, 2))] = SINGULAR  # a leg's stiffness does not exist there
    elif kind == "pose":  # a serial robot's endpoint poses: its inverse kinematics, then one Jacobian pass
        Q, ok, _ = robot.inverse_kinematics_many(inputs, reference=reference, on_failure="nan")
        sel = np.nonzero(ok)[0]
        K, J_q, factor = _serial_pass(robot, Q, sel, status)
    else:
        Q = inputs.copy()
        # As analyze checks them: revolute angles modulo 2π.
        ok = metrics.within_limits(Q, robot.model.lowerPositionLimit, robot.model.upperPositionLimit, robot.periodic_coordinates)
        sel = np.nonzero(ok)[0]
        K, J_q, factor = (_closed_pass if robot.legs else _serial_pass)(robot, Q, sel, status)
    status[~ok] = UNREACHABLE
    tool = ToolPoint.of(tcp)
    if tool is not None and sel.size:
        T = frame_placements(robot, kind, inputs[sel], Q[sel])
        K[sel] = tool.stiffness(K[sel], T)
        X = tool.twist_transfer(T)
        J_q = [X @ J for J in J_q]
        factor = None if factor is None else X @ factor
    Q = np.where(ok[:, None], Q, np.nan)
    out = {name: np.full(n, np.nan) for name in metric_names(wrench)}
    rank = np.zeros(n, dtype=int)
    has_K = ok & np.isfinite(K).all(axis=(1, 2))
    reference = np.ones(sel.size, dtype=bool)  # the selected points the NumPy reference decides
    if sel.size and robot.backend.map_metrics:
        reference = _kernel_points(K, J_q, factor, sel, has_K, D, wrench, rank, out)
    chosen = sel[reference]
    if chosen.size:
        U = np.zeros((n, 6, 6))
        U[chosen], rank[chosen] = metrics.wrench_spaces(wrench_bases([J[reference] for J in J_q], D), D)
        mine = has_K[chosen]
        at = chosen[mine]
        if at.size:
            part_factor = None if factor is None else factor[reference][mine]
            for name, values in point_metrics(K[at], U[at], rank[at], D, wrench, part_factor).items():
                out[name][at] = values
    out["rank"][sel] = rank[sel]
    status[(status == OK) & (rank < 6)] = SINGULAR
    out.update(stiffness=K, q=Q, status=status)
    if loaded:
        out.update(loaded_metrics(robot, Q, ok, wrench, float(gravity), tool))
    return out


def frame_placements(robot, kind: str, inputs: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The mapped frame's placements, shape (n, 4, 4), at points given as ``inputs`` (poses of
    the frame, or configurations) whose configurations are ``Q``.
    """
    if kind == "pose":
        return pose_matrices(inputs)
    return robot.frame_placements(Q)


def _closed_pass(robot, Q: np.ndarray, sel: np.ndarray, status: np.ndarray):
    """A parallel robot at closed configurations ``Q[sel]``: the stiffness
    (``robot.stiffness_many``, which checks the closure) and each leg's passive columns; no
    factor (it comes from K). Points whose stiffness does not exist are NaN, SINGULAR in ``status``.
    """
    K = np.full((Q.shape[0], 6, 6), np.nan)
    if sel.size:
        try:
            K[sel] = robot.stiffness_many(Q[sel])
        except SingularityError:
            # One point without a stiffness must not sink the chunk: redo it point by point.
            for i in sel:
                try:
                    K[i] = robot.stiffness_many(Q[i : i + 1])[0]
                except SingularityError:
                    status[i] = SINGULAR
    return K, [leg.chain.jacobians(Q[sel])[1] for leg in robot.legs], None


def _serial_pass(robot, Q: np.ndarray, sel: np.ndarray, status: np.ndarray):
    """A serial chain's one Jacobian pass at the configurations ``Q[sel]``: the stiffness (as
    ``robot.stiffness_many``), the passive columns and the compliance factor J_theta L, the
    analysis's own (so a map's point and analyze agree to round-off). Points whose stiffness does
    not exist are NaN and marked SINGULAR in ``status``.

    Returns
    -------
    K (n, 6, 6); J_q: [array (len(sel), 6, n_q)]; factor: array (len(sel), 6, m).
    """
    chain = robot.chain()
    K = np.full((Q.shape[0], 6, 6), np.nan)
    if not sel.size:
        return K, [np.zeros((0, 6, len(chain.passive_index)))], np.zeros((0, 6, len(chain.theta_index)))
    J_theta, J_q = chain.jacobians(Q[sel])
    try:
        K[sel] = chain.stiffness_from_jacobians(J_theta, J_q, "auto")[0]
    except SingularityError:
        # One point without a stiffness must not sink the chunk: redo it point by point.
        for k, i in enumerate(sel):
            try:
                K[i] = chain.stiffness_from_jacobians(J_theta[k : k + 1], J_q[k : k + 1], "auto")[0][0]
            except SingularityError:
                status[i] = SINGULAR
    return K, [J_q], methods.compliance_factor(chain, J_theta)


def _kernel_points(K, J_q, factor, sel, has_K, scale, wrench, rank, out) -> np.ndarray:
    """The compiled path (:mod:`stiffpin.kernels.metrics`) at the selected points whose rank is
    surely 6: their rank and metrics written into ``rank`` and ``out``.

    Returns
    -------
    array of bool, shape (len(sel),): the points left to the NumPy reference.
    """
    from stiffpin.kernels import metrics as kernel

    starts = np.cumsum([0] + [J.shape[2] for J in J_q])
    full = kernel.full_rank(np.concatenate(J_q, axis=2), starts, scale)
    measured = full & has_K[sel]
    at = sel[measured]
    if factor is None:
        H, fine = kernel.factor_from_stiffness(K[at], scale)
    else:
        H, fine = factor[measured], np.ones(at.size, dtype=bool)
    values = kernel.rank6_metrics(H[fine], scale, wrench)
    for name, v in values.items():
        out[name][at[fine]] = v
    measured[np.nonzero(measured)[0][~fine]] = False  # K's factor is the reference's to make
    decided = full & (measured | ~has_K[sel])
    rank[sel[decided]] = 6
    return ~decided


