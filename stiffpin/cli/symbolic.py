"""``stiffpin symbolic``: the stiffness matrix as a formula (SymPy), as text and LaTeX.

The command-line text (``--q NAME=EXPR``, ``--symbol NUMBER=EXPR``) becomes SymPy expressions
here; :mod:`stiffpin.symbolic` takes expressions and numbers.
"""

from __future__ import annotations

import re

from stiffpin.cli.common import add_robot_arguments, load_robot
from stiffpin.exceptions import ConfigurationError

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_EXPRESSION = re.compile(r"^[A-Za-z0-9_.+\-*/() ]+$")


def parse_expression(text: str, what: str):
    """A number, a symbol name or a simple arithmetic expression of them (``l_2/2``), as SymPy.

    Names become real symbols and decimals exact rationals.

    Raises
    ------
    ConfigurationError: anything else.
    """
    import sympy as sp  # here: the other subcommands do without SymPy

    text = text.strip()
    if not text or not _EXPRESSION.match(text) or "__" in text:
        raise ConfigurationError(
            f"{what}: {text!r} is not a number, a symbol name or an arithmetic expression of them (+ - * / and parentheses)"
        )
    names = {n: sp.Symbol(n, real=True) for n in re.findall(_NAME, text)}
    try:
        return sp.sympify(text, locals=names, rational=True)
    except (sp.SympifyError, SyntaxError, TypeError) as exc:
        raise ConfigurationError(f"{what}: cannot read {text!r} ({exc})") from None


def parse_joint_values(pairs) -> dict:
    """``--q NAME=EXPR ...`` as {joint name: SymPy expression}."""
    q = {}
    for pair in pairs or ():
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise ConfigurationError(f"--q takes NAME=VALUE, got {pair!r}")
        q[name] = parse_expression(value, f"--q {name}")
    return q


def parse_symbols(pairs) -> dict:
    """``--symbol NUMBER=EXPR ...`` as {number: SymPy expression}."""
    symbols = {}
    for pair in pairs or ():
        number, _, expr = pair.partition("=")
        try:
            value = float(number)
        except ValueError:
            raise ConfigurationError(f"--symbol takes NUMBER=NAME, got {pair!r}") from None
        symbols[value] = parse_expression(expr, f"--symbol {number}")
    return symbols


#: Moving joints in a serial chain beyond which SymPy's simplification takes minutes (a 6-joint
#: UR5 took over 3 minutes on the machine of docs/guarantees.md): a note on stderr says so first.
SLOW_SYMBOLIC_JOINTS = 4


def slow_note(robot, frame: str | None, gough: str | None) -> str | None:
    """The note printed on stderr before a symbolic computation that takes minutes, or None."""
    if gough is not None or robot.legs:  # a platform's legs are short chains
        return None
    joints = len(robot.chain(frame).moving_joints)
    if joints <= SLOW_SYMBOLIC_JOINTS:
        return None
    return (f"stiffpin: simplifying the stiffness formula of a {joints}-joint chain takes minutes "
            f"(above {SLOW_SYMBOLIC_JOINTS} joints); Ctrl-C stops it")


def cmd_symbolic(args) -> int:
    """The stiffness matrix as a formula (SymPy): simplified, as text and LaTeX."""
    import sys

    from stiffpin.symbolic import symbolic_report

    robot = load_robot(args)
    q, symbols = parse_joint_values(args.q), parse_symbols(args.symbol)
    note = slow_note(robot, args.frame, args.gough)
    if note:
        print(note, file=sys.stderr, flush=True)
    print(symbolic_report(robot, q=q, gough=args.gough, symbols=symbols, frame=args.frame, axes=args.axes,
                          latex=args.format in ("both", "latex"), text=args.format in ("both", "text")))
    return 0


def add_parser(sub) -> None:
    """Register ``symbolic``."""
    p = sub.add_parser("symbolic", help="the stiffness matrix as a formula (text and LaTeX)", description=cmd_symbolic.__doc__)
    add_robot_arguments(p)
    p.add_argument("--q", nargs="+", metavar="NAME=VALUE", help="joint values: numbers [rad or m] or symbols (elbow=theta_2); joints not named are at zero")
    p.add_argument("--symbol", nargs="+", action="extend", metavar="NUMBER=NAME", help="replace every length and stiffness equal to NUMBER by a symbol or an expression (0.5=l_1 0.2=l_2/2)")
    p.add_argument("--gough", choices=("A", "B"), help="a scripts/make_gough.py file: write it in R, r, h, L, the actuator and leg-spring stiffnesses")
    p.add_argument("--frame", metavar="LINK", help="the frame whose stiffness is computed (default: the <endpoint>)")
    p.add_argument("--axes", choices=("world", "local"), default="world", help="world-aligned axes at the frame's origin (default) or the frame's own axes")
    p.add_argument("--format", choices=("both", "text", "latex"), default="both", help="print the matrix as text, LaTeX or both (default)")
    p.set_defaults(func=cmd_symbolic)
