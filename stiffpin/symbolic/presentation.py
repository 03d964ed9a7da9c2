"""What ``stiffpin symbolic`` shows: the matrix with its common factor outside, as text and
LaTeX, and how closely it matches the numeric engine at the file's numbers.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from stiffpin.exceptions import ConfigurationError, StiffpinError
from stiffpin.symbolic.gough import gough_model
from stiffpin.symbolic.model import SymbolicModel, symbolic_model
from stiffpin.symbolic.recursion import stiffness


def common_factor(K: sp.Matrix) -> tuple[sp.Expr, sp.Matrix]:
    """K = factor * M with ``factor`` = gcd(numerators) / gcd(denominators) of the nonzero entries."""
    entries = [sp.factor(e) for e in K if e != 0]
    if not entries:
        return sp.Integer(1), K
    num, den = zip(*(sp.fraction(e) for e in entries))
    g, common_den = num[0], den[0]
    for n in num[1:]:
        g = sp.gcd(g, n)
    for d in den[1:]:
        common_den = sp.gcd(common_den, d)
    factor = sp.factor(g / common_den)
    return factor, K.applyfunc(lambda e: sp.factor(sp.cancel(e / factor)))


def present(K: sp.Matrix, radicals: Mapping | None = None) -> sp.Matrix:
    """K with each radical's square written back as the radical squared (e.g. L**2 for
    (R - r)**2 + h**2), for reading.
    """
    back = {sp.expand(v): s**2 for s, v in (radicals or {}).items()}
    return K.applyfunc(lambda e: sp.factor(e).subs(back) if back else e)


#: Significant digits of the numbers a formula shows as decimals (see :func:`short_numbers`).
DIGITS = 6
#: Widest text matrix [characters]; a wider one is printed entry by entry.
MAX_WIDTH = 100
#: Rationals at most this many digits long (numerator and denominator together) stay exact.
SHORT_RATIONAL_DIGITS = 9
AXIS_LABELS = ("x", "y", "z", "rx", "ry", "rz")


def _is_short(number) -> bool:
    if isinstance(number, sp.Integer):
        return len(str(abs(number.p))) <= SHORT_RATIONAL_DIGITS
    if isinstance(number, sp.Rational):
        return len(str(abs(number.p))) + len(str(number.q)) <= SHORT_RATIONAL_DIGITS
    return number.is_Atom  # pi, E, ... stay as they are


def short_numbers(expr, digits: int = DIGITS):
    """``expr`` with every long number shown as a short decimal, for reading.

    Numbers of the file that were not named are exact rationals of their shortest decimal in
    the computation; after it, a long rational (5734161139222659/18014398509481984) or a
    function of numbers only (sin of one) is shown with ``digits`` significant digits. Short
    rationals (105000/431) and integers stay exact. Only the display changes.
    """
    def long_number(e) -> bool:
        return bool(getattr(e, "is_number", False)) and not e.free_symbols and not _is_short(e) and e.is_real is not False

    return sp.sympify(expr).replace(long_number, lambda e: sp.Float(sp.N(e, digits + 2), digits))


def _entrywise(M: sp.Matrix, width: int) -> list[str]:
    """A matrix too wide to read as a grid: each nonzero entry on its own (upper triangle when
    symmetric), labelled by row and column (x, y, z, rx, ry, rz).
    """
    symmetric = M.is_square and all(sp.expand(M[i, j] - M[j, i]) == 0 for i in range(M.rows) for j in range(i + 1, M.cols))
    labels = AXIS_LABELS if M.shape == (6, 6) else tuple(str(i + 1) for i in range(max(M.shape)))
    lines = [f"(entry by entry{', symmetric: upper triangle' if symmetric else ''}; entries not listed are 0)"]
    for i in range(M.rows):
        for j in range(i if symmetric else 0, M.cols):
            if M[i, j] == 0:
                continue
            head = f"K[{labels[i]},{labels[j]}] = "
            body = sp.pretty(M[i, j], use_unicode=True, num_columns=max(width - len(head), 40)).split("\n")
            pad = " " * len(head)
            mid = len(body) // 2  # the head on the fraction bar's line
            lines.extend(((head if k == mid else pad) + line).rstrip() for k, line in enumerate(body))
    return lines


def format_symbolic(K: sp.Matrix, model: SymbolicModel, *, latex: bool = True, text: bool = True, width: int = MAX_WIDTH) -> str:
    """The matrix as text (SymPy's pretty printer) and LaTeX, with its common factor outside.

    Long numbers are shown as short decimals (:func:`short_numbers`); a text matrix wider than
    ``width`` characters is printed entry by entry.
    """
    factor, M = common_factor(K)
    factor, M = present(sp.Matrix([[factor]]), model.radicals)[0, 0], present(M, model.radicals)
    factor, M = short_numbers(factor), M.applyfunc(short_numbers)
    lines = []
    if model.description:
        lines.append(model.description)
    for s, v in model.radicals.items():
        lines.append(f"{s} = sqrt({sp.sstr(sp.factor(v))})")
    if text:
        lines.append("K_C =" if factor == 1 else f"K_C = {sp.sstr(factor)} *")
        grid = sp.pretty(M, use_unicode=True, wrap_line=False)
        if max(len(line) for line in grid.split("\n")) <= width:
            lines.append(grid)
        else:
            lines.extend(_entrywise(M, width))
    if latex:
        lines.append("LaTeX:")
        lines.append(("" if factor == 1 else sp.latex(factor) + " ") + sp.latex(M))
    return "\n".join(lines)


def recognised_gough_case(robot) -> str | None:
    """``"A"`` or ``"B"`` when the file is a ``scripts/make_gough.py`` platform of that case
    (:func:`~stiffpin.symbolic.gough_model` accepts it), else None.
    """
    if len(robot.legs) != 6:
        return None
    for case in ("A", "B"):
        try:
            gough_model(robot, case)
        except StiffpinError:
            continue
        return case
    return None


def model_for_file(robot, *, gough: str | None = None, symbols: Mapping | None = None) -> SymbolicModel:
    """The model ``stiffpin symbolic`` uses: :func:`~stiffpin.symbolic.gough_model` with ``gough``
    (or, without ``symbols``, for a file :func:`recognised_gough_case` recognises), else
    :func:`~stiffpin.symbolic.symbolic_model` with ``symbols`` ({number: expression}) replacing
    numbers.
    """
    if gough is not None:
        if symbols:
            raise ConfigurationError("--gough writes every number of the platform itself; drop --symbol")
        return gough_model(robot, gough)
    if not symbols:
        known = recognised_gough_case(robot)
        if known is not None:
            return gough_model(robot, known)
    described = ", ".join(f"{number:g} -> {expr}" for number, expr in (symbols or {}).items())
    return symbolic_model(robot, symbols, description=f"{robot.path}" + (f" with {described}" if described else ""))


def symbolic_report(
    robot,
    *,
    q: Mapping | None = None,
    gough: str | None = None,
    symbols: Mapping | None = None,
    frame: str | None = None,
    axes: str = "world",
    latex: bool = True,
    text: bool = True,
) -> str:
    """What ``stiffpin symbolic`` prints: the matrix (text and LaTeX) and, where every symbol has
    the file's value, how closely the formula there matches the numeric engine.

    Parameters
    ----------
    robot: from :func:`stiffpin.load`.
    q: {joint name: number or SymPy expression}; joints not named are at zero.
    gough: ``"A"`` or ``"B"``: the file is a ``scripts/make_gough.py`` platform of that case.
    symbols: {number: SymPy expression}, numbers of the file to write as expressions.
    frame, axes: as :func:`~stiffpin.symbolic.stiffness`.
    latex, text: which forms of the matrix to print.
    """
    recognised = recognised_gough_case(robot) if gough is None and not symbols else None
    model = model_for_file(robot, gough=gough or recognised, symbols=symbols)
    K = stiffness(model, q, frame=frame, axes=axes)
    out = [f"(recognised as a scripts/make_gough.py case {recognised} file: --gough {recognised} implied)"] if recognised else []
    out.append(format_symbolic(K, model, latex=latex, text=text))
    free = K.free_symbols - set(model.numeric_values())
    at_its_frame = frame is None or frame == robot.stiffness_frame
    if not free and axes == "world" and at_its_frame:
        numeric_q = None if not q else {k: float(v) for k, v in q.items()}
        out.append(f"check: at the file's numbers the formula matches the numeric engine to {model.check(K, numeric_q):.1e} (relative)")
    return "\n".join(out)
