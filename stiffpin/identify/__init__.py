"""Identification: spring compliances from measured deflections (elastostatic calibration).

A laser tracker measures targets on the end effector under known wrenches; the springs'
compliances are fitted to those displacements by weighted least squares, with standard errors,
95 % intervals, chi2, and the combinations the measurements cannot separate (docs/identify.md).

- :mod:`~stiffpin.identify.measurements`: the measurement table (CSV or columns), checked;
- :mod:`~stiffpin.identify.parameters`: which compliance entries are estimated;
- :mod:`~stiffpin.identify.observation`: the displacements as functions of them, and derivatives;
- :mod:`~stiffpin.identify.loaded`: the same from loaded equilibria;
- :mod:`~stiffpin.identify.fit`: the least squares, the rank and the null-space combinations;
- :mod:`~stiffpin.identify.result`: :class:`IdentificationResult`;
- :mod:`~stiffpin.identify.annotation`: the annotation file with the identified values;
- :mod:`~stiffpin.identify.report`: the text table of ``stiffpin identify``;
- :mod:`~stiffpin.identify.design`: choosing the measurement configurations.
"""

from __future__ import annotations

import numpy as np

from stiffpin.identify.design import Design, design_experiment
from stiffpin.identify.fit import combinations, solve
from stiffpin.identify.measurements import Measurements, read_measurements
from stiffpin.identify.observation import Observation
from stiffpin.identify.parameters import model_values, parameters_of, scales
from stiffpin.identify.result import Combination, EstimatedParameter, IdentificationResult, interval
from stiffpin.spatial import readonly

__all__ = ["Combination", "Design", "EstimatedParameter", "IdentificationResult", "Measurements", "design_experiment", "identify", "read_measurements"]


def identify(robot, measurements, parameters=None, *, loaded: bool = False, gravity=False) -> IdentificationResult:
    """Estimate spring compliances of ``robot`` from measured displacements.

    Parameters
    ----------
    robot: a :class:`~stiffpin.model.Robot` (a chain without passive joints) or a
        :class:`~stiffpin.parallel.ParallelRobot`; its values are the start and what is kept of
        everything not estimated.
    measurements: a CSV file's path or a mapping {column: values}
        (:mod:`stiffpin.identify.measurements`).
    parameters: names of springs or entries (:mod:`stiffpin.identify.parameters`); default every
        spring, link springs by their diagonal.
    loaded: model each displacement by the loaded equilibrium (:mod:`stiffpin.identify.loaded`)
        instead of the unloaded compliance: for loads that change the geometry.
    gravity: with ``loaded``, the robot's own weight on both readings (False, True or a factor).

    Returns
    -------
    :class:`IdentificationResult`.

    Raises
    ------
    MeasurementError: a malformed table. NameNotFound, ConfigurationError: a bad parameter.
    SingularityError: a serial chain with passive joints (it has no compliance).
    """
    _ = robot.stiffness_frame  # a robot without an endpoint is refused here, with the fix
    table = read_measurements(measurements, robot)
    params = parameters_of(robot, parameters)
    Q = table.configurations(robot)
    if loaded:
        from stiffpin.identify.loaded import LoadedObservation

        observation = LoadedObservation(robot, Q, params, table.wrenches, table.offsets, gravity)
        method = "Levenberg-Marquardt on loaded equilibria"
    else:
        if gravity:
            from stiffpin.exceptions import ConfigurationError

            raise ConfigurationError("gravity= (--gravity) needs loaded=True (--loaded): the unloaded model has no weight")
        observation = Observation(robot, Q, params, table.wrenches, table.offsets)
        method = "linear least squares" if observation.linear else "Levenberg-Marquardt"
    start, scale = model_values(robot, params), scales(robot, params)
    fit = solve(observation, table.displacements, table.sigmas, start, scale)
    return assemble(robot, params, fit, scale, table, method)


def _coefficient_text(names, coefficients) -> str:
    parts = []
    for name, a in zip(names, coefficients):
        if a == 0:
            continue
        sign = "-" if a < 0 else "+"
        magnitude = "" if abs(abs(a) - 1) < 1e-9 else f"{abs(a):.6g} "
        parts.append(f"{sign} {magnitude}c_{name}")
    text = " ".join(parts)
    return text[2:] if text.startswith("+ ") else text


def assemble(robot, params, fit, scale, table, method: str) -> IdentificationResult:
    """The :class:`IdentificationResult` of a :class:`~stiffpin.identify.fit.Fit`."""
    groups = combinations(fit.null_basis, scale)
    involved = {int(i) for indices, _ in groups for i in indices}
    models = model_values(robot, params)
    estimates = []
    for j, p in enumerate(params):
        value = float(fit.values[j])
        if j in involved:
            estimates.append(EstimatedParameter(p.name, p.spring, p.unit, None, None, None, float(models[j]), value))
        else:
            std = float(np.sqrt(max(fit.covariance[j, j], 0.0)))
            estimates.append(EstimatedParameter(p.name, p.spring, p.unit, value, std, interval(value, std), float(models[j]), value))
    unidentifiable, no_effect = [], {}
    for indices, functionals in groups:
        names = [params[i].name for i in indices]
        if not len(functionals):
            for i in indices:
                no_effect.setdefault(params[i].spring, []).append(params[i].name)
            continue
        combos = []
        for a in functionals:
            full = np.zeros(len(params))
            full[indices] = a
            estimate = float(full @ fit.values)
            std = float(np.sqrt(max(full @ fit.covariance @ full, 0.0)))
            combos.append({"coefficients": {n: float(c) for n, c in zip(names, a) if c != 0}, "text": _coefficient_text(names, a),
                           "compliance": estimate, "std": std, "ci95": list(interval(estimate, std))})
        listed = " and ".join(names) if len(names) == 2 else ", ".join(names)
        if len(combos) == 1 and all(abs(c - 1) < 1e-9 for c in combos[0]["coefficients"].values()) and len(combos[0]["coefficients"]) == len(names):
            note = f"{listed} act in series here: only {combos[0]['text']} is identifiable"
        else:
            note = f"these measurements cannot separate {listed}: only {'; '.join(c['text'] for c in combos)} {'is' if len(combos) == 1 else 'are'} identifiable"
        unidentifiable.append(Combination(tuple(names), tuple(combos), note))
    for names in no_effect.values():
        listed = " and ".join(names) if len(names) == 2 else ", ".join(names)
        verb = "has" if len(names) == 1 else "have"
        note = f"{listed} {verb} no effect on these measurements (unloaded in every experiment, or taken up by passive joints): not identifiable from them"
        unidentifiable.append(Combination(tuple(names), (), note))
    return IdentificationResult(
        notes=_unwritable(robot, params, fit.values) + (() if fit.converged else (
            f"{method} stopped after {fit.iterations} iterations without converging: the estimates are the last iterate's",)),
        parameters=tuple(estimates), rank=fit.rank, unidentifiable=tuple(unidentifiable), chi2=fit.chi2, dof=fit.rows - fit.rank,
        covariance=readonly(fit.covariance), method=method, source=table.source, n_experiments=table.n_experiments, n_targets=table.n_targets,
        iterations=fit.iterations, robot=robot, singular_values=readonly(fit.singular_values), specs=tuple(params),
    )



def _unwritable(robot, params, values) -> tuple:
    """What the estimates cannot be written as: a joint compliance that is not positive, a link
    spring's compliance block that is not positive definite (then projected when written).
    """
    from stiffpin.identify.parameters import compliance_blocks

    notes = []
    blocks = compliance_blocks(robot, params, values)
    chains = list(robot.chains.values())
    for spring in dict.fromkeys(p.spring for p in params):
        p0 = next(p for p in params if p.spring == spring)
        cols = [i for i, c in enumerate(chains[p0.chain].coordinates) if c.spring == spring]
        block = blocks[p0.chain][np.ix_(cols, cols)]
        smallest = float(np.linalg.eigvalsh(0.5 * (block + block.T))[0])
        if smallest <= 0:
            what = "compliance" if p0.kind == "joint" else "compliance block's smallest eigenvalue"
            notes.append(f"{spring}: the estimated {what} is {smallest:.3g}, not positive: the annotation file keeps the model's value"
                         if p0.kind == "joint" else f"{spring}: the estimated {what} is {smallest:.3g}: the annotation file projects it onto "
                         "the positive definite matrices")
    return tuple(notes)
