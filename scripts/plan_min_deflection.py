"""Pick, along a machining path, the arm configuration that deflects least under the tool wrench.

A tool pointing down follows a straight line in a horizontal plane while the process pushes on
it with a constant wrench (world-aligned axes at the tool frame's origin). At every path point
the arm can reach the pose in several ways (the IK branches of a 6-axis arm: shoulder left or
right, elbow up or down, wrist flipped or not; or a redundant arm's self-motion). This script
finds those configurations by numerical inverse kinematics from many seeds (Pinocchio), asks
stiffpin for the stiffness of each (``robot.stiffness_many``) and keeps, per point, the one whose
tool point moves least, ``|C_tt f|`` with C = K^-1. It prints that deflection next to a naive
choice, the solution a stiffness-blind IK returns from a fixed home seed.

    python scripts/plan_min_deflection.py                      # UR5, 12 points, 32 seeds
    python scripts/plan_min_deflection.py --quick              # 4 points, 16 seeds (a few seconds)
    python scripts/plan_min_deflection.py --robot models/panda.stiffpin.xml --plot gain.png

Each point is first chosen on its own; a real planner also wants the branch to stay the same
between consecutive points (a branch change needs a repositioning move), so the script then
picks, with :func:`continuous_choice`, the path through the candidates whose joints move at most
``--max-joint-step`` between points and whose worst deflection is least.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

import stiffpin

DEFAULT_ROBOT = Path(__file__).resolve().parent.parent / "models" / "ur5.stiffpin.xml"
#: Tool wrench [N, N·m] in world axes at the tool: 20 N of feed resistance against +y motion and
#: 50 N pushing the tool back up along its axis (a drilling or face-milling thrust).
DEFAULT_WRENCH = (0.0, -20.0, 50.0, 0.0, 0.0, 0.0)
#: The tool points down: its z axis along -z of the world (a half turn about x).
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class PointPlan:
    """The candidates at one path point and the choices made.

    target: array, shape (3,), the tool position [m] in the world.
    configurations: array, shape (n, nq), the distinct IK solutions found (Pinocchio q order).
    deflections: array, shape (n,), each one's tool translation under the wrench [m].
    best: index of the least-deflecting configuration.
    naive: index of the configuration a stiffness-blind IK from the home seed returns.
    """

    target: np.ndarray
    configurations: np.ndarray
    deflections: np.ndarray
    best: int
    naive: int

    @property
    def gain(self) -> float:
        """How many times smaller the chosen deflection is than the naive one (>= 1)."""
        return float(self.deflections[self.naive] / self.deflections[self.best])


def tool_path(n: int, z: float = 0.25) -> np.ndarray:
    """``n`` points [m] on a straight line along y at height ``z``, 0.45 m in front of the base."""
    return np.column_stack([np.full(n, 0.45), np.linspace(-0.2, 0.2, n), np.full(n, z)])


def inverse_kinematics(model: pin.Model, frame_id: int, target: pin.SE3, q0: np.ndarray, iterations: int = 300, tolerance: float = 1e-9):
    """Damped least-squares IK of a frame's full pose, from ``q0``; None when it does not converge.

    The error is the frame's pose error as a twist in its local frame (``pin.log6``); joint limits
    are enforced by clipping after each step.
    """
    data = model.createData()
    q = q0.copy()
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    for _ in range(iterations):
        pin.framesForwardKinematics(model, data, q)
        error = pin.log6(data.oMf[frame_id].actInv(target)).vector
        if error @ error < tolerance:
            return q
        J = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL)
        J = -pin.Jlog6(data.oMf[frame_id].actInv(target)) @ J
        step = -J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(6), error)
        q = np.clip(pin.integrate(model, q, 0.5 * step), lower, upper)
    return None


def _wrapped(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Revolute angles brought into [-pi, pi] where the joint limits allow it."""
    out = np.where(np.abs(q) > np.pi, np.mod(q + np.pi, 2 * np.pi) - np.pi, q)
    inside = (out >= model.lowerPositionLimit) & (out <= model.upperPositionLimit)
    return np.where(inside, out, q)


def candidate_configurations(robot, target: pin.SE3, seeds: np.ndarray, home: np.ndarray):
    """Distinct IK solutions reaching ``target`` from ``home`` and every seed.

    Returns
    -------
    configurations: array, shape (n, nq); naive: the index of the solution found from ``home``
    (or 0 when the home seed fails).
    """
    model = robot.model
    fid = model.getFrameId(robot.endpoint)
    found: list[np.ndarray] = []
    naive = 0
    for k, seed in enumerate([home, *seeds]):
        q = inverse_kinematics(model, fid, target, seed)
        if q is None:
            continue
        q = _wrapped(model, q)
        match = next((i for i, other in enumerate(found) if np.linalg.norm(pin.difference(model, other, q)) < 1e-3), None)
        if match is None:
            found.append(q)
            match = len(found) - 1
        if k == 0:
            naive = match
    return np.array(found), naive


def tool_deflections(robot, Q: np.ndarray, wrench) -> np.ndarray:
    """The tool point's translation [m] under ``wrench`` at each configuration: |(K^-1 w)_xyz|."""
    K = robot.stiffness_many(Q)  # (n, 6, 6), world-aligned axes at the endpoint, SI
    twists = np.linalg.solve(K, np.broadcast_to(np.asarray(wrench, float), (len(Q), 6))[..., None])[..., 0]
    return np.linalg.norm(twists[:, :3], axis=1)


def plan(
    robot, points: np.ndarray, wrench=DEFAULT_WRENCH, n_seeds: int = 32, seed: int = 0, rotation: np.ndarray = TOOL_DOWN
) -> list[PointPlan]:
    """For each path point, every IK candidate, its deflection, the best and the naive choice."""
    rng = np.random.default_rng(seed)
    model = robot.model
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    seeds = rng.uniform(lower, upper, size=(n_seeds, model.nq))
    home = np.clip(np.zeros(model.nq), model.lowerPositionLimit, model.upperPositionLimit)
    if model.referenceConfigurations:
        home = next(iter(model.referenceConfigurations.values())).copy()
    out = []
    for p in points:
        Q, naive = candidate_configurations(robot, pin.SE3(rotation, np.asarray(p, float)), seeds, home)
        if len(Q) == 0:
            raise stiffpin.KinematicsError(f"no IK solution reaches {np.round(p, 3).tolist()} with the tool down; move the path")
        d = tool_deflections(robot, Q, wrench)
        out.append(PointPlan(np.asarray(p, float), Q, d, int(np.argmin(d)), naive))
    return out


def joint_step(model: pin.Model, a: np.ndarray, b: np.ndarray) -> float:
    """The largest joint motion [rad or m] from ``a`` to ``b``; joints free to turn a full turn
    either way (limits spanning 4 pi, as the UR5's) go to the nearest 2-pi twin of the angle.
    """
    delta = pin.difference(model, a, b)
    if model.nq == model.nv:
        full_turn = (model.upperPositionLimit - model.lowerPositionLimit) >= 4 * np.pi - 1e-9
        delta = np.where(full_turn, np.mod(delta + np.pi, 2 * np.pi) - np.pi, delta)
    return float(np.max(np.abs(delta)))


def tracked_choice(robot, plans: list[PointPlan], start: int) -> list[int]:
    """A stiffness-blind continuous path: from candidate ``start`` at the first point, the
    nearest candidate (smallest :func:`joint_step`) at every next point.
    """
    chosen = [start]
    for prev, cur in zip(plans, plans[1:]):
        q = prev.configurations[chosen[-1]]
        chosen.append(int(np.argmin([joint_step(robot.model, q, b) for b in cur.configurations])))
    return chosen


def continuous_choice(robot, plans: list[PointPlan], max_joint_step: float = 0.5):
    """One candidate per point, consecutive ones within ``max_joint_step`` [rad or m] of each
    other in every joint (no branch change on the way), minimizing the worst deflection along the
    path, then their sum (dynamic programming over the candidates).

    Returns
    -------
    list of int, one candidate index per point, or None when the candidates hold no such path.
    """
    model = robot.model
    cost = [(float(d), float(d)) for d in plans[0].deflections]  # (worst so far, sum so far)
    back: list[list[int]] = []
    for prev, cur in zip(plans, plans[1:]):
        step = np.array([[joint_step(model, a, b) for b in cur.configurations] for a in prev.configurations])
        new_cost, links = [], []
        for j, d in enumerate(cur.deflections):
            options = [
                (max(cost[k][0], d), cost[k][1] + d, k)
                for k in range(len(cost))
                if step[k, j] <= max_joint_step and np.isfinite(cost[k][0])
            ]
            best = min(options) if options else (np.inf, np.inf, -1)
            new_cost.append(best[:2])
            links.append(best[2])
        cost, back = new_cost, [*back, links]
    end = min(range(len(cost)), key=lambda j: cost[j])
    if not np.isfinite(cost[end][0]):
        return None
    chosen = [end]
    for links in reversed(back):
        chosen.append(links[chosen[-1]])
    return chosen[::-1]


def format_plan(plans: list[PointPlan], wrench) -> str:
    lines = [
        f"tool wrench {tuple(float(w) for w in wrench)} [N, N·m], world axes at the tool",
        "",
        f"{'point':>5} {'x':>7} {'y':>7} {'z':>7} {'solutions':>9} {'worst [mm]':>11} {'naive [mm]':>11} {'best [mm]':>10} {'gain':>6}",
    ]
    for i, p in enumerate(plans):
        lines.append(
            f"{i:>5} {p.target[0]:>7.3f} {p.target[1]:>7.3f} {p.target[2]:>7.3f} {len(p.configurations):>9} "
            f"{1e3 * p.deflections.max():>11.4f} {1e3 * p.deflections[p.naive]:>11.4f} {1e3 * p.deflections[p.best]:>10.4f} {p.gain:>5.2f}x"
        )
    gains = np.array([p.gain for p in plans])
    naive_max = max(p.deflections[p.naive] for p in plans)
    best_max = max(p.deflections[p.best] for p in plans)
    lines.append("")
    lines.append(f"worst deflection along the path: naive {1e3 * naive_max:.4f} mm, least-deflection choice {1e3 * best_max:.4f} mm")
    lines.append(f"gain per point: mean {gains.mean():.2f}x, max {gains.max():.2f}x")
    return "\n".join(lines)


def plot_plan(plans: list[PointPlan], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = np.array([p.target[1] for p in plans])
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for p in plans:
        ax.scatter(np.full(len(p.deflections), p.target[1]), 1e3 * p.deflections, color="0.7", s=12)
    ax.plot(s, [1e3 * p.deflections[p.naive] for p in plans], "o-", label="naive (IK from home)")
    ax.plot(s, [1e3 * p.deflections[p.best] for p in plans], "o-", label="least deflection")
    ax.set_xlabel("tool y [m]")
    ax.set_ylabel("tool deflection [mm]")
    ax.legend()
    fig.tight_layout()
    from stiffpin.io import atomic_write

    atomic_write(path, writer=lambda tmp: fig.savefig(tmp, dpi=120))  # a reader never sees half a plot
    plt.close(fig)


def get_argument_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robot", default=str(DEFAULT_ROBOT), help="annotated robot (annotation file with robot=, or URDF); default: the UR5")
    p.add_argument("--annotations", help="separate annotation file, when --robot is a URDF or erd:NAME")
    p.add_argument("--points", type=int, default=12, help="path points")
    p.add_argument("--seeds", type=int, default=32, help="random IK seeds per point")
    p.add_argument("--wrench", nargs=6, type=float, default=DEFAULT_WRENCH, metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"))
    p.add_argument(
        "--max-joint-step", type=float, default=0.5, help="largest joint change between consecutive points without a branch change [rad]"
    )
    p.add_argument("--quick", action="store_true", help="4 points, 16 seeds")
    p.add_argument("--plot", metavar="PNG", help="save a plot of the deflections along the path")
    return p


def main(argv=None) -> int:
    args = get_argument_parser().parse_args(argv)
    if args.quick:
        args.points, args.seeds = 4, 16
    try:
        robot = stiffpin.load(args.robot, annotations=args.annotations)
        plans = plan(robot, tool_path(args.points), args.wrench, n_seeds=args.seeds)
    except stiffpin.StiffpinError as exc:
        print(f"plan_min_deflection: error: {exc}", file=sys.stderr)
        return 2
    print(f"robot {robot.path}, endpoint {robot.endpoint}")
    print(format_plan(plans, args.wrench))
    chosen = continuous_choice(robot, plans, args.max_joint_step)
    if chosen is None:
        print(f"no path without a branch change (joint steps <= {args.max_joint_step} rad) among the candidates; add seeds or points")
    else:
        worst = max(p.deflections[j] for p, j in zip(plans, chosen))
        blind = tracked_choice(robot, plans, plans[0].naive)
        worst_blind = max(p.deflections[j] for p, j in zip(plans, blind))
        print(
            f"without branch changes (joint steps <= {args.max_joint_step} rad): least-deflection path {1e3 * worst:.4f} mm worst, "
            f"stiffness-blind tracking from the naive start {1e3 * worst_blind:.4f} mm worst ({worst_blind / worst:.2f}x)"
        )
    if args.plot:
        plot_plan(plans, args.plot)
        print(f"plot written to {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
