"""The design of an identification experiment: which configurations to measure.

An experiment is one configuration measured under one wrench of a set (default: the force bound
F along x, y or z) at the given targets, with the tracker's deviation s; the candidate experiments
are every candidate configuration under every wrench of the set. Linearized at
the robot's values, its information is F_i = A_i^T A_i / s^2 in scaled parameters (A_i the rows
of the observation matrix, :class:`~stiffpin.identify.observation.Observation`); a design's is the
sum. The criteria, on the subspace the candidates can identify at all (what no configuration can
separate, e.g. two springs in series, is left out; predictions do not depend on it):

- ``"test-pose"`` (Klimchik, Pashkevich, Caro et al. 2012): the expected RMS error [m] of the
  deflection predicted at the user's test configurations and wrenches,
  sqrt(trace(G F^-1 G^T) / rows), G the test deflections' derivatives; smaller is better;
- ``"D"``: log det F (D-optimality); larger is better.

The design is chosen greedily (each step adds the candidate that improves the criterion most),
then improved by exchanges (a chosen configuration swapped for a candidate while that improves
it) until no exchange does. Candidates are drawn inside the joint limits (or the limits given) and
screened: a serial arm's configurations whose actuated-joint Jacobian (scaled by the
characteristic length) has a condition above ``max_condition`` are near a singularity, a
parallel robot's poses whose stiffness condition (:attr:`stiffpin.analysis.StiffnessResult.condition`)
is above it too, and unreachable poses are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError
from stiffpin.identify.observation import Observation
from stiffpin.identify.parameters import model_values, parameters_of, scales
from stiffpin.spatial import POSE_COORDINATES, readonly

CRITERIA = ("test-pose", "D")
#: Random designs of the same size whose criteria the chosen one is compared with.
RANDOM_DESIGNS = 200
#: Relative tolerance on the candidates' pooled information's eigenvalues: below it a direction
#: of the parameters is not identifiable from any candidate (left out of both criteria).
STRUCTURAL_RTOL = 1e-10
#: A design's information is singular along eigenvalues below this fraction of its largest; the
#: test-pose criterion is then finite only if no test deflection depends on those directions
#: (beyond :data:`NULL_LEAK` of the largest dependence): a design need not determine what no test
#: pose sees.
SINGULAR_RTOL = 1e-12
NULL_LEAK = 1e-8


@dataclass(frozen=True)
class Design:
    """A chosen set of measurement configurations.

    configurations: array, shape (n, nq), each experiment's configuration; poses: (n, 6) their
        stiffness frame's poses [m, rad] (a parallel robot's: as given or drawn).
    wrenches: array, shape (n, 6) [N, N·m], each experiment's wrench.
    indices: the chosen candidates: experiments (configuration index x number of wrenches + wrench
        index), or with ``all_wrenches`` configurations.
    offsets: array, shape (T, 3), the targets. sigma: the tracker's deviation [m].
    criterion: its name; value: the chosen design's; random: shape (RANDOM_DESIGNS,), random designs'.
    predicted_error: the expected RMS test-pose deflection error [m] (NaN without test poses).
    log_det: log det of the design's information (identifiable subspace).
    """

    configurations: np.ndarray
    poses: np.ndarray
    indices: np.ndarray
    wrenches: np.ndarray
    offsets: np.ndarray
    sigma: float
    criterion: str
    value: float
    random: np.ndarray = field(repr=False)
    predicted_error: float
    log_det: float
    parameters: tuple = ()
    joint_names: tuple = ()
    #: Each experiment's {joint: value [rad or m]} (a continuous joint's angle).
    joint_values: tuple = ()
    n_candidates: int = 0
    n_configurations: int = 0
    #: Each chosen configuration under every wrench of the set (``all_wrenches``).
    all_wrenches: bool = False

    @property
    def random_median(self) -> float:
        return float(np.median(self.random))

    @property
    def improvement(self) -> float:
        """How much better than the median random design: its RMS error over the chosen one's
        (test-pose), or exp((log det chosen - log det median) / P), the ratio of the geometric
        means of the information's eigenvalues (D).
        """
        if self.criterion == "test-pose":
            return self.random_median / self.value
        return float(np.exp((self.value - self.random_median) / max(len(self.parameters), 1)))

    def _improvement_words(self) -> str:
        """:attr:`improvement` said with what it compares."""
        if self.criterion == "test-pose":
            return f"{self.improvement:.3g}x better"
        return f"{self.improvement:.3g}x better per parameter: the geometric mean of the information's eigenvalues"

    def as_dict(self) -> dict:
        return {"criterion": self.criterion, "value": self.value, "random_median": self.random_median, "improvement": self.improvement,
                "predicted_error": None if np.isnan(self.predicted_error) else self.predicted_error, "log_det": self.log_det,
                "configurations": [dict(v) for v in self.joint_values],
                "poses": self.poses.tolist(), "wrenches": self.wrenches.tolist(), "offsets": self.offsets.tolist(), "sigma": self.sigma,
                "parameters": list(self.parameters), "candidates": self.n_candidates, "candidate_configurations": self.n_configurations,
                "all_wrenches": self.all_wrenches}

    def __str__(self) -> str:
        unit = "m RMS" if self.criterion == "test-pose" else "(log det)"
        if self.all_wrenches:
            k = len(np.unique(np.asarray(self.wrenches), axis=0))
            what = f"{len(self.configurations) // k} configurations (each under {k} wrenches) chosen from {self.n_candidates} candidate configurations"
        else:
            what = f"{len(self.configurations)} experiments chosen from {self.n_candidates} candidates (configurations x wrenches)"
        lines = [f"{what} by the {self.criterion} criterion, {len(self.offsets)} target(s) each, s = {self.sigma:g} m",
                 f"chosen design: {self.value:.4g} {unit}; median of {len(self.random)} random designs of the same size: {self.random_median:.4g} {unit} "
                 f"({self._improvement_words()})"]
        if not np.isnan(self.predicted_error):
            lines.append(f"expected RMS error of the test poses' predicted deflection: {self.predicted_error:.4g} m")
        return "\n".join(lines)

    def measurement_table(self) -> str:
        """The measurement table to fill: one row per experiment (joints, wrench, targets), the d columns empty."""
        import csv
        import io

        from stiffpin.identify.measurements import WRENCH_COLUMNS

        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        targets = range(1, len(self.offsets) + 1)
        w.writerow([*self.joint_names, *WRENCH_COLUMNS, *[f"{c}{k}_{a}" for k in targets for c in "pd" for a in "xyz"], *[f"s{k}" for k in targets]])
        for values, wrench in zip(self.joint_values, self.wrenches):
            row = [repr(float(values[name])) for name in self.joint_names] + [repr(float(v)) for v in wrench]
            for p in self.offsets:
                row += [repr(float(v)) for v in p] + ["", "", ""]
            w.writerow(row + [repr(self.sigma)] * len(self.offsets))
        return out.getvalue()

    def plot(self, path, *, size=(800, 500), dpi: int = 100):
        """The random designs' criteria as a histogram with the chosen design's marked; written atomically."""
        from pathlib import Path

        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from stiffpin.io import atomic_write
        from stiffpin.plots import FORMATS

        fmt = Path(path).suffix.lstrip(".").lower()
        if fmt not in FORMATS:
            raise ConfigurationError(f"{path}: the plot format comes from the suffix; use .png, .svg or .pdf")
        fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        values = self.random[np.isfinite(self.random)]
        scale = 1e6 if self.criterion == "test-pose" else 1.0
        ax.hist(values * scale, bins=30, color="0.7", label=f"{len(values)} random designs of {len(self.configurations)} configurations")
        ax.axvline(self.random_median * scale, color="0.3", linestyle="--", label=f"their median {self.random_median * scale:.4g}")
        ax.axvline(self.value * scale, color="tab:red", linewidth=2, label=f"chosen design {self.value * scale:.4g} ({self._improvement_words()})")
        ax.set_xlabel("expected RMS error of the test poses' deflection [µm]" if self.criterion == "test-pose" else "log det of the information")
        ax.set_ylabel("designs")
        ax.set_title(f"{self.criterion} criterion: chosen design against random ones", fontsize="medium")
        ax.legend(fontsize="small", frameon=False)
        atomic_write(path, writer=lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi))
        return fig


class _Information:
    """Each candidate's information (M, P, P) and the test deflections' derivatives, on the
    subspace the candidates identify (basis B, scaled parameters).
    """

    def __init__(self, per_candidate: np.ndarray, test_rows: np.ndarray | None):
        total = per_candidate.sum(axis=0)
        w, V = np.linalg.eigh(0.5 * (total + total.T))
        keep = w > STRUCTURAL_RTOL * w.max()
        self.B = V[:, keep]
        self.F = np.einsum("pi,mpq,qj->mij", self.B, per_candidate, self.B)
        self.G = None if test_rows is None else test_rows @ self.B
        self.rank = self.B.shape[1]

    def value(self, F: np.ndarray, criterion: str) -> float:
        """The criterion of a design whose information is ``F`` (identifiable subspace)."""
        w, V = np.linalg.eigh(F)
        good = w > SINGULAR_RTOL * max(w[-1], 0.0)
        if criterion == "D":
            return float(np.sum(np.log(w))) if good.all() and w[-1] > 0 else -np.inf
        return self.test_error(F, (w, V, good))

    def test_error(self, F: np.ndarray, eig=None) -> float:
        """sqrt(trace(G F^+ G^T) / rows): infinite where a test deflection depends on a direction the design leaves undetermined."""
        if self.G is None:
            return float("nan")
        w, V, good = eig if eig is not None else self._eig(F)
        GV = self.G @ V
        if np.any(np.abs(GV[:, ~good]) > NULL_LEAK * np.abs(GV).max()):
            return float("inf")
        return float(np.sqrt(np.sum(GV[:, good] ** 2 / w[good]) / self.G.shape[0]))

    @staticmethod
    def _eig(F):
        w, V = np.linalg.eigh(F)
        return w, V, w > SINGULAR_RTOL * max(w[-1], 0.0)


def _better(a: float, b: float, criterion: str) -> bool:
    return a < b if criterion == "test-pose" else a > b


def candidate_configurations(robot, limits=None, n=500, seed=0, max_condition=1e3):
    """``n`` random configurations inside the limits, screened for singularities (see the module).

    Parameters
    ----------
    limits: {joint: (low, high)} [rad or m] (others at zero), a parallel robot's {pose coordinate:
        (low, high)} (others at the reference pose's); default every joint on the chain within its
        limits (a revolute joint without limits in [-pi, pi]).

    Returns
    -------
    Q: array, shape (M, nq), M <= n; poses: array, shape (M, 6).
    """
    from stiffpin.spatial import matrix_to_rpy

    rng = np.random.default_rng(seed)
    if robot.is_parallel:
        reference = robot.frame_placements(robot.reference[None])[0]
        centre = np.concatenate([reference[:3, 3], matrix_to_rpy(reference[:3, :3])])
        if not limits:
            raise ConfigurationError("a parallel robot's candidates need limits of its pose: limits={'x': (lo, hi), ...} (--limits x=LO:HI ...)")
        P = np.tile(centre, (n, 1))
        for name, (lo, hi) in limits.items():
            if name not in POSE_COORDINATES:
                raise ConfigurationError(f"limits: {name!r} is not a pose coordinate of the platform ({' '.join(POSE_COORDINATES)})")
            P[:, POSE_COORDINATES.index(name)] = rng.uniform(lo, hi, n)
        Q, ok, _ = robot.inverse_kinematics_many(P, on_failure="nan")
        Q, P = Q[ok], P[ok]
        condition = np.array([robot.analyze(q).condition for q in Q])
        keep = condition <= max_condition
        return Q[keep], P[keep]
    chain = robot.chain()
    model = robot.model
    on_chain = set(chain.moving_joints)
    bounds = {}
    for name in robot.joint_names:
        j = model.joints[model.getJointId(name)]
        if name in on_chain and j.nv == 1:
            lo, hi = (model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]) if j.nq == 1 else (-np.pi, np.pi)
            if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
                lo, hi = -np.pi, np.pi
            bounds[name] = (max(lo, -np.pi), min(hi, np.pi))
    if limits:
        for name in limits:
            if name not in robot.joint_names:
                from stiffpin.exceptions import NameNotFound

                raise NameNotFound("joint", name, robot.joint_names, where="the design's limits")
        bounds = {name: tuple(map(float, limits[name])) for name in limits}
    names = list(bounds)
    samples = rng.uniform([bounds[k][0] for k in names], [bounds[k][1] for k in names], (n, len(names)))
    try:  # through the robot's own reading of joint values: continuous joints, limits
        Q = np.array([robot.check_within_limits(robot.configuration(dict(zip(names, row)))) for row in samples])
    except ConfigurationError as exc:
        raise ConfigurationError(f"the design's limits: {exc}") from None
    J = chain.jacobians(Q)[0]
    joint_cols = [i for i, c in enumerate(chain.coordinates) if c.kind == "joint"]
    D_inv = 1.0 / sm.scaling(chain.characteristic_length)
    s = np.linalg.svd(D_inv[None, :, None] * J[:, :, joint_cols], compute_uv=False)
    keep = s[:, -1] * max_condition >= s[:, 0]  # the joints' columns (at most 6 singular values) far from dependent
    Q = Q[keep]
    return Q, _poses(robot, Q)


def _poses(robot, Q) -> np.ndarray:
    from stiffpin.spatial import matrix_to_rpy

    T = robot.frame_placements(Q)
    return np.column_stack([T[:, :3, 3], np.array([matrix_to_rpy(t[:3, :3]) for t in T])])


def _test_configurations(robot, test_poses) -> np.ndarray:
    if test_poses is None:
        return None
    if isinstance(test_poses, dict) or (len(test_poses) and isinstance(test_poses[0], dict)):
        items = [test_poses] if isinstance(test_poses, dict) else list(test_poses)
        return np.array([robot.check_within_limits(robot.configuration(item)) for item in items])
    arr = np.atleast_2d(np.asarray(test_poses, float))
    if robot.is_parallel or arr.shape[1] != robot.nq:
        if arr.shape[1] != 6:
            raise ConfigurationError(f"test poses: give configurations (N, {robot.nq}) or poses (N, 6) x y z roll pitch yaw, got shape {arr.shape}")
        return robot.inverse_kinematics_many(arr)[0]
    return np.array([robot.check_within_limits(q) for q in arr])


def design_experiment(robot, candidates=None, n=None, *, limits=None, test_poses=None, test_wrenches=None, criterion: str = "test-pose",
                      parameters=None, wrenches=None, max_force: float = 100.0, offsets=((0.0, 0.0, 0.0),), sigma: float = 1e-5,
                      n_candidates: int = 500, seed: int = 0, max_condition: float = 1e3, all_wrenches: bool = False,
                      progress: bool = False) -> Design:
    """Choose ``n`` measurement configurations (see the module).

    Parameters
    ----------
    candidates: configurations to choose from, shape (M, nq) (a parallel robot: poses (M, 6));
        default ``n_candidates`` drawn within ``limits`` (:func:`candidate_configurations`).
    n: how many experiments (configuration and wrench; enough to identify what the candidates can).
    test_poses: where the predictions matter: configurations (N, nq) or mappings, or poses (N, 6);
        test_wrenches: (6,) or (N, 6) [N, N·m] there. Needed by ``criterion="test-pose"``.
    criterion: ``"test-pose"`` or ``"D"``.
    parameters: as for :func:`stiffpin.identify.identify`.
    wrenches: the wrenches an experiment may apply, (k, 6) [N, N·m], each force within
        ``max_force`` [N]; default ``max_force`` along x, y or z.
    offsets: the targets on the end effector, (T, 3) [m], stiffness frame's axes; sigma [m].
    all_wrenches: measure each chosen configuration under every wrench of the set: ``n`` then
        counts configurations (the design has ``n`` x k experiments).
    progress: a progress bar (tqdm, on stderr) over the greedy steps and exchange passes.

    Returns
    -------
    :class:`Design`.
    """
    from tqdm import tqdm

    if criterion not in CRITERIA:
        raise ConfigurationError(f"criterion {criterion!r}: choose one of {', '.join(CRITERIA)}")
    if not (np.isfinite(max_force) and max_force > 0):
        raise ConfigurationError(f"max_force {max_force!r}: give a positive force bound [N]")
    if not (np.isfinite(max_condition) and max_condition >= 1):
        raise ConfigurationError(f"max_condition {max_condition!r}: give a condition number of at least 1 (default 1e3)")
    if not (isinstance(n_candidates, (int, np.integer)) and 1 <= n_candidates <= 100_000):
        raise ConfigurationError(f"n_candidates {n_candidates!r}: give a number of candidates between 1 and 100000")
    if not (np.isfinite(sigma) and sigma > 0):
        raise ConfigurationError(f"sigma {sigma!r}: give the tracker's positive standard deviation [m]")
    if wrenches is None:
        wrenches = np.hstack([max_force * np.eye(3), np.zeros((3, 3))])
    wrenches = np.atleast_2d(np.asarray(wrenches, float))
    if wrenches.shape[1] != 6 or not np.all(np.isfinite(wrenches)):
        raise ConfigurationError(f"wrenches: give (k, 6) finite values fx fy fz mx my mz, got shape {wrenches.shape}")
    too_big = np.linalg.norm(wrenches[:, :3], axis=1) > max_force * (1 + 1e-12)
    if too_big.any():
        raise ConfigurationError(f"wrench {int(np.nonzero(too_big)[0][0]) + 1}: its force {np.linalg.norm(wrenches[too_big][0, :3]):.4g} N is above "
                                 f"the bound max_force = {max_force:g} N; scale it down or raise the bound")
    offsets = np.atleast_2d(np.asarray(offsets, float))
    if criterion == "test-pose" and test_poses is None:
        raise ConfigurationError("the test-pose criterion needs test poses (test_poses=, --test) and their wrenches (test_wrenches=)")
    _ = robot.stiffness_frame  # a robot without an endpoint is refused here, with the fix
    params = parameters_of(robot, parameters)
    values, scale = model_values(robot, params), scales(robot, params)
    if candidates is None:
        Q, poses = candidate_configurations(robot, limits, n_candidates, seed, max_condition)
    else:
        arr = np.atleast_2d(np.asarray(candidates, float))
        if robot.is_parallel or arr.shape[1] != robot.nq:
            if arr.shape[1] != 6:
                raise ConfigurationError(f"candidates: give configurations (M, {robot.nq}) or poses (M, 6), got shape {arr.shape}")
            Q, ok, _ = robot.inverse_kinematics_many(arr, on_failure="nan")
            Q, poses = Q[ok], arr[ok]
        else:
            Q = np.array([robot.check_within_limits(q) for q in arr])
            poses = _poses(robot, Q)
    m = len(Q)
    T = len(offsets)
    k = len(wrenches)
    per_candidate = np.empty((m, k, len(params), len(params)))  # one experiment: a configuration under one wrench
    for j, w in enumerate(wrenches):
        A = Observation(robot, Q, params, np.tile(w, (m, 1)), np.broadcast_to(offsets, (m, T, 3))).derivatives(values)
        A = A.reshape(m, -1, len(params)) * scale / sigma
        per_candidate[:, j] = np.einsum("mri,mrj->mij", A, A)
    per_candidate = per_candidate.sum(axis=1) if all_wrenches else per_candidate.reshape(m * k, len(params), len(params))
    G = None
    if test_poses is not None:
        Qt = _test_configurations(robot, test_poses)
        Wt = np.broadcast_to(np.asarray(test_wrenches if test_wrenches is not None else np.zeros(6), float), (len(Qt), 6))
        if not np.any(Wt):
            raise ConfigurationError("test_wrenches: give the wrenches [N, N·m] the test poses bear (fx fy fz mx my mz)")
        G = Observation(robot, Qt, params, Wt, np.zeros((len(Qt), 1, 3))).derivatives(values).reshape(-1, len(params)) * scale
    info = _Information(per_candidate, G)
    n_configurations, m = len(Q), len(per_candidate)
    if n is None or not 1 <= int(n) <= m:
        what = "candidate configurations" if all_wrenches else "candidate experiments (configurations x wrenches)"
        raise ConfigurationError(f"n = {n!r}: choose between 1 and the {m} {what}")
    n = int(n)
    chosen: list[int] = []
    current = np.zeros((info.rank, info.rank))
    ridge = 1e-9 * np.trace(info.F.sum(axis=0)) / max(info.rank, 1) * np.eye(info.rank)  # lets the first steps compare
    bar = tqdm(total=n, disable=not progress, desc="design", unit="step", leave=False, dynamic_ncols=True)
    for _ in range(n):
        best, best_value = None, None
        for i in range(m):
            if i in chosen:
                continue
            v = info.value(current + info.F[i] + ridge, criterion)
            if best is None or _better(v, best_value, criterion):
                best, best_value = i, v
        chosen.append(best)
        current = current + info.F[best]
        bar.update()
    bar.close()
    value = info.value(current, criterion)
    improved, passes = True, 0
    bar = tqdm(disable=not progress, desc="exchanges", unit="pass", leave=False, dynamic_ncols=True)
    while improved and passes < 20:
        improved, passes = False, passes + 1
        for slot in range(n):
            base = current - info.F[chosen[slot]]
            for i in range(m):
                if i in chosen:
                    continue
                v = info.value(base + info.F[i], criterion)
                if _better(v, value, criterion) and abs(v - value) > 1e-12 * abs(value):
                    chosen[slot], current, value, improved = i, base + info.F[i], v, True
                    base = current - info.F[i]
        bar.update()
    bar.close()
    rng = np.random.default_rng(seed + 1)
    random = np.array([info.value(info.F[rng.choice(m, n, replace=False)].sum(axis=0), criterion) for _ in range(RANDOM_DESIGNS)])
    indices = np.array(chosen)
    w = np.linalg.eigvalsh(current)
    log_det = float(np.sum(np.log(w))) if w[0] > 0 else -np.inf
    if all_wrenches:  # each chosen configuration under every wrench
        at, load = np.repeat(indices, k), np.tile(np.arange(k), len(indices))
    else:
        at, load = indices // k, indices % k
    return Design(configurations=readonly(Q[at]), poses=readonly(np.asarray(poses)[at]), indices=readonly(indices),
                  wrenches=readonly(wrenches[load]), offsets=readonly(offsets), sigma=float(sigma), criterion=criterion, value=float(value),
                  random=readonly(random), predicted_error=info.test_error(current) if G is not None else float("nan"), log_det=log_det,
                  parameters=tuple(p.name for p in params), joint_names=tuple(robot.joint_values(Q[0])), n_candidates=m,
                  joint_values=tuple(robot.joint_values(q) for q in Q[at]),
                  n_configurations=n_configurations, all_wrenches=bool(all_wrenches))
