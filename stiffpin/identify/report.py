"""The text table of ``stiffpin identify`` (and ``print(result)``)."""

from __future__ import annotations

from stiffpin.identify.fit import RANK_RTOL


def _g(value) -> str:
    return "-" if value is None else f"{value:.4g}"


def result_table(result) -> str:
    """The estimates, their standard errors and intervals, the rank, chi2 and the combinations not identifiable."""
    n = len(result.parameters)
    lines = [
        f"{n} parameter(s) from {result.n_experiments} experiment(s), {result.n_targets} target(s) each ({result.method})",
        f"rank {result.rank} of {n} (relative tolerance {RANK_RTOL:g} on the scaled observation matrix); "
        f"chi2 {result.chi2:.4g} on {result.dof} dof" + ("" if result.dof <= 0 else f" (P = {result.chi2_probability:.3g})"),
    ]
    if result.dof > 0 and result.chi2_probability < 1e-3:
        lines.append("  the residuals are larger than the given deviations sK allow: the model or the deviations are off")
    width = max(len("parameter"), *(len(p.name) for p in result.parameters))
    lines.append(f"{'parameter':<{width}}  {'compliance':>11}  {'std':>9}  {'95 % interval':>23}  {'model':>10}  unit")
    for p in result.parameters:
        if p.identifiable:
            ci = f"[{p.ci95[0]:.4g}, {p.ci95[1]:.4g}]"
            lines.append(f"{p.name:<{width}}  {_g(p.compliance):>11}  {_g(p.std):>9}  {ci:>23}  {_g(p.model):>10}  {p.unit}")
        else:
            lines.append(f"{p.name:<{width}}  {'(combined)':>11}  {'':>9}  {'':>23}  {_g(p.model):>10}  {p.unit}")
    if result.unidentifiable:
        lines.append("not identifiable alone:")
        for group in result.unidentifiable:
            lines.append(f"  {group.note}")
            for c in group.combinations:
                lines.append(f"    {c['text']} = {c['compliance']:.4g} (std {c['std']:.3g}, 95 %: [{c['ci95'][0]:.4g}, {c['ci95'][1]:.4g}])")
    for note in result.notes:
        lines.append(f"note: {note}")
    return "\n".join(lines)
