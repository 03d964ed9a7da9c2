"""The loading path: the equilibrium followed in the load factor, where it stops, the critical load.

The loaded equilibrium is the one reached from the unloaded state while the load grows: the
load factor lambda goes from 0 to 1 (or any target) along lambda * (wrench, gravity) by
continuation, one implementation for every robot (:class:`PathProblem`: a serial chain in
:mod:`stiffpin.loaded.solve`, a parallel robot's platform in :mod:`stiffpin.loaded.parallel`):

- predictor: the secant through the last two states on the path (the state itself after a
  start with free motions);
- corrector: Newton at the new factor, refused when its first step is large or its steps do
  not contract (it would leave the path for another branch), see the problems' ``correct``;
- a stability check at each accepted state: it must be stable or neutral (the start with
  passive joints is neutral); an unstable landing is refused;
- the step doubles after an easy step and halves after a refusal. When it falls below
  :data:`CRITICAL_RTOL` of the factor the path stops there: a **limit point** when no equilibrium
  was found beyond (snap-through), a **bifurcation** when one was but unstable (buckling);
  from a start with free motions that finds no equilibrium at any load, **unbalanced**. A
  limit point is singular: where the last state's Hessian is still regular (its smallest
  eigenvalue above :data:`FOLD_RTOL` of the path's largest) the corrector stalled at round-off
  (deflections far past the robot's size), and the stop is **unresolved**, not a limit point.

A start with free motions (passive joints at zero load) is followed by a settling corrector
(:data:`SETTLE` mode): the first loaded state is the stable one the free motions fall into, not
the nearest root.

The critical load factor is the same path followed on to :data:`MAX_LOAD_FACTOR`: the factor
where it stops, to :data:`CRITICAL_RTOL`, bracketed by the last accepted and the first refused
factor (:class:`CriticalLoad`), below the applied load as well as above it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from stiffpin.exceptions import EquilibriumError

#: Relative width of the bracket on the factor where the path stops (the critical load factor).
CRITICAL_RTOL = 1e-10
#: Below this factor the bracket's width is CRITICAL_RTOL times this (a path stopping at 0).
FACTOR_FLOOR = 1e-6
#: The search stops here: no loss of stability below this factor means ``inf``.
MAX_LOAD_FACTOR = 1024.0
#: Trials (accepted or refused steps) before the path gives up.
MAX_TRIALS = 4000
#: A corrector that converged in at most this many iterations lets the next step double.
EASY_ITERATIONS = 4
#: The corrector's modes: follow the path from a stable state, or settle from a neutral one.
FOLLOW, SETTLE = "follow", "settle"
#: At a limit point the Hessian is singular: the path's last state, within CRITICAL_RTOL of it,
#: has its smallest eigenvalue below this fraction of the largest smallest eigenvalue on the path
#: (about sqrt(CRITICAL_RTOL), 1e-5, at a fold). A stop with a regular Hessian is no limit point
#: but a corrector at the round-off floor: ``"unresolved"``.
FOLD_RTOL = 1e-3


@dataclass(frozen=True)
class CriticalLoad:
    """Where the loading path loses stability.

    Attributes
    ----------
    factor: the critical load factor (the bracket's middle), ``inf`` when the path stays
        stable up to :data:`MAX_LOAD_FACTOR`.
    bracket: (last accepted factor, first refused factor); (MAX_LOAD_FACTOR, inf) for ``inf``.
    kind: ``"limit point"`` (no equilibrium beyond: snap-through), ``"bifurcation"`` (the
        equilibrium beyond is unstable: buckling), ``"unbalanced"`` (from a start with free
        motions, no equilibrium at any load: the load drives a motion nothing resists),
        ``"unresolved"`` (stable up to ``bracket[0]``, the Hessian regular there, and beyond it
        Newton stalls at the round-off of the deflection: no critical load is resolved, ``factor``
        is NaN) or ``"none"``.
    method: how it was found.
    """

    factor: float
    bracket: tuple
    kind: str
    method: str = "continuation in the load factor (secant predictor, Newton corrector, stability at each step, step halving)"

    def describe(self) -> str:
        if self.kind == "none":
            return f"stable along the load up to {self.bracket[0]:g} times it"
        if self.kind == "unresolved":
            return (f"stable along the load up to {self.bracket[0]:.10g} times it; beyond, the deflection is past what double "
                    "precision resolves (no critical load found)")
        return f"{self.factor:.10g} times the load, a {self.kind} (bracket [{self.bracket[0]:.12g}, {self.bracket[1]:.12g}])"

    def as_dict(self) -> dict:
        return {"factor": self.factor if math.isfinite(self.factor) else None, "bracket": [float(x) if math.isfinite(x) else None for x in self.bracket],
                "kind": self.kind, "method": self.method}


@dataclass(frozen=True)
class PathPoint:
    """An accepted state on the path at load factor ``factor``, its stability and smallest eigenvalue."""

    factor: float
    state: object
    status: str
    indicator: float


@dataclass(frozen=True)
class PathEnd:
    """Where :func:`follow` ended: ``point`` (the last accepted), ``previous`` (the one before, for
    the secant), ``critical`` when the path stopped before the target, and the work done.
    """

    point: PathPoint
    previous: PathPoint | None
    critical: CriticalLoad | None
    steps: int
    iterations: int


class PathProblem(Protocol):
    """What :func:`follow` asks of a mechanism."""

    def correct(self, factor: float, predicted: object, mode: str) -> tuple[object | None, int]:
        """The equilibrium at ``factor`` from ``predicted`` (None where the corrector is refused), and its iterations."""

    def classify(self, factor: float, state: object) -> tuple[str, float]:
        """``"stable"``, ``"neutral"`` or ``"unstable"`` and the smallest eigenvalue [N·m, scaled]."""

    def extrapolate(self, before: object, last: object, ratio: float) -> object:
        """The secant predictor: ``last`` moved ``ratio`` times the way from ``before`` to ``last``."""


def follow(problem: PathProblem, start: PathPoint | PathEnd, to_factor: float, first_step: float | None = None) -> PathEnd:
    """Follow the equilibrium from ``start`` to ``to_factor`` (see the module's docstring).

    Parameters
    ----------
    start: a point on the path, or a :class:`PathEnd` to go on from (its secant kept).
    to_factor: the target load factor (above or below the start's).
    first_step: the first step's size (default: the whole way).

    Returns
    -------
    :class:`PathEnd`; its ``critical`` is set (and its point short of the target) when the path
    stopped at a limit point or a bifurcation.
    """
    if isinstance(start, PathEnd):
        point, previous = start.point, start.previous
    else:
        point, previous = start, None
    direction = 1.0 if to_factor >= point.factor else -1.0
    step = abs(to_factor - point.factor) if first_step is None else abs(first_step)
    grow = True
    steps = iterations = 0
    refused: tuple | None = None  # (factor, whether an equilibrium was found there)
    peak = point.indicator if math.isfinite(point.indicator) else 0.0  # the largest smallest eigenvalue on the path
    for _ in range(MAX_TRIALS):
        remaining = abs(to_factor - point.factor)
        if remaining == 0.0:
            return PathEnd(point, previous, None, steps, iterations)
        step = min(step, remaining)
        factor = to_factor if step == remaining else point.factor + direction * step
        settle = point.status == "neutral"
        if previous is None or settle or previous.status == "neutral" or previous.factor == point.factor:
            predicted = point.state
        else:
            predicted = problem.extrapolate(previous.state, point.state, (factor - point.factor) / (point.factor - previous.factor))
        state, its = problem.correct(factor, predicted, SETTLE if settle else FOLLOW)
        iterations += its
        status, indicator = problem.classify(factor, state) if state is not None else ("none", math.nan)
        if state is None or status == "unstable":
            refused = (factor, state is not None)
            if step <= CRITICAL_RTOL * max(abs(factor), FACTOR_FLOOR):
                lo, hi = sorted((point.factor, factor))
                kind = "bifurcation" if refused[1] else ("unbalanced" if settle and steps == 0 else "limit point")
                if kind == "limit point" and point.indicator > FOLD_RTOL * peak:
                    return PathEnd(point, previous, CriticalLoad(math.nan, (lo, hi), "unresolved"), steps, iterations)
                return PathEnd(point, previous, CriticalLoad(0.5 * (lo + hi), (lo, hi), kind), steps, iterations)
            step *= 0.5
            grow = False
            continue
        previous, point = point, PathPoint(factor, state, status, indicator)
        peak = max(peak, indicator)
        steps += 1
        if grow and its <= EASY_ITERATIONS:
            step *= 2.0
        grow = True
    raise EquilibriumError(f"the loading path took more than {MAX_TRIALS} steps between 0 and {to_factor:g} times the load "
                           f"(reached {point.factor:.6g}); the load is too large for the path to be followed")


def stop_message(critical: CriticalLoad, what: str = "equilibrium") -> str:
    """One line on why there is no equilibrium at the load: where the path stopped, and what it is."""
    lo = critical.bracket[0]
    if critical.kind == "unbalanced":
        return (f"no {what} under the load: it drives free motions (passive joints) that nothing balances, from the unloaded state "
                "on; change the load's direction (a moment about a free axis has no equilibrium) or add springs")
    if critical.kind == "unresolved":
        return (f"no {what} resolved at the load: the loading path is stable up to {lo:.10g} times it, and beyond, Newton's steps "
                "stall at the round-off of a deflection far past the chain's size (no limit point: the Hessian is regular there); "
                f"reduce the load below {lo:.6g} times it")
    if critical.kind == "limit point":
        why = "a limit point: no equilibrium exists beyond it near the path (snap-through)"
    else:
        why = "a bifurcation: the equilibrium beyond it is unstable (buckling)"
    return (f"no stable {what} on the loading path at the load: the path stops at {lo:.10g} times it, {why}; "
            f"reduce the load below {lo:.6g} times it (error.critical has the bracket)")


def critical_load(problem: PathProblem, start: PathPoint | PathEnd, max_factor: float = MAX_LOAD_FACTOR) -> CriticalLoad:
    """The critical load factor: the path followed from ``start`` to ``max_factor`` (see the module's docstring)."""
    end = follow(problem, start, max_factor)
    if end.critical is None:
        return CriticalLoad(math.inf, (max_factor, math.inf), "none")
    return end.critical
