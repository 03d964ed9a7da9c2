"""Symbolic output a reader can read: short decimals, generator files recognised, wide matrices
entry by entry. Only the display changes: the shown numbers are checked against the exact ones."""

from __future__ import annotations

from pathlib import Path

import pytest
import sympy as sp

import stiffpin
from stiffpin import symbolic as S
from stiffpin.cli import main
from stiffpin.symbolic.presentation import MAX_WIDTH, recognised_gough_case, short_numbers

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
x, theta = sp.symbols("x theta", real=True)


def test_long_numbers_become_short_decimals_and_short_ones_stay_exact():
    long = sp.Rational(5734161139222659, 18014398509481984)
    shown = short_numbers(3 * x * sp.sin(long) + long * x**2 + sp.Rational(105000, 431) + sp.cos(theta) / 7)
    floats = sorted(shown.atoms(sp.Float), key=float)
    assert len(floats) == 2
    for f, exact in zip(floats, sorted([long, 3 * sp.sin(long)], key=float)):
        assert abs(float(f) - float(exact)) <= 1e-6 * abs(float(exact))  # six significant digits
        assert len(str(f).lstrip("-").replace(".", "").lstrip("0")) <= 6
    assert sp.Rational(105000, 431) in shown.atoms(sp.Rational) and sp.cos(theta) / 7 in shown.args
    assert short_numbers(sp.Integer(2) * x) == 2 * x and short_numbers(sp.pi * x) == sp.pi * x


def test_generator_files_are_recognised_and_others_are_not(tmp_path):
    assert recognised_gough_case(stiffpin.load(MODELS / "gough_a.urdf")) == "A"
    assert recognised_gough_case(stiffpin.load(MODELS / "gough_b.urdf")) == "B"
    assert recognised_gough_case(stiffpin.load(MODELS / "planar_3rpr.urdf")) is None
    assert recognised_gough_case(stiffpin.load(MODELS / "planar_arm.urdf")) is None
    text = (MODELS / "gough_a.urdf").read_text()
    changed = tmp_path / "a_changed.urdf"
    first = text.index('<joint name="leg2_act" stiffness="')
    end = text.index('"', first + len('<joint name="leg2_act" stiffness="'))
    changed.write_text(text[: first + len('<joint name="leg2_act" stiffness="')] + "1.5e6" + text[end:])
    assert recognised_gough_case(stiffpin.load(changed)) is None  # legs with different stiffnesses


@pytest.mark.slow
def test_symbolic_without_gough_on_a_generator_file_prints_eq_10(capsys):
    assert main(["symbolic", str(MODELS / "gough_a.urdf"), "--format", "text"]) == 0
    plain = capsys.readouterr().out
    assert plain.startswith("(recognised as a scripts/make_gough.py case A file: --gough A implied)\n")
    assert main(["symbolic", str(MODELS / "gough_a.urdf"), "--gough", "A", "--format", "text"]) == 0
    assert plain.split("\n", 1)[1] == capsys.readouterr().out
    assert "K_C = 3*k_a*k_tz/(L**2*(k_a + k_tz)) *" in plain and max(map(len, plain.splitlines()[2:])) <= MAX_WIDTH


@pytest.mark.slow
def test_a_wide_matrix_is_printed_entry_by_entry_within_the_width(capsys):
    argv = ["symbolic", str(MODELS / "planar_arm.urdf"), "--q", "elbow=theta_2", "--symbol", "0.5=l_1", "0.4=l_2", "0.2=l_2/2", "--format", "text"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert max(len(line) for line in lines[:-1]) <= MAX_WIDTH, max(len(line) for line in lines)
    assert "(entry by entry, symmetric: upper triangle; entries not listed are 0)" in out
    # The entries shown are the matrix's nonzero upper triangle, in order.
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    l1, l2 = sp.symbols("l_1 l_2", real=True)
    model = S.symbolic_model(robot, {0.5: l1, 0.4: l2, 0.2: l2 / 2})
    K = S.stiffness(model, {"elbow": sp.Symbol("theta_2", real=True)})
    labels = ("x", "y", "z", "rx", "ry", "rz")
    expected = [f"K[{labels[i]},{labels[j]}]" for i in range(6) for j in range(i, 6) if sp.simplify(K[i, j]) != 0]
    shown = [line.split(" =", 1)[0] for line in lines if line.startswith("K[")]
    assert shown == expected


def test_a_narrow_matrix_stays_a_grid():
    robot = stiffpin.load(MODELS / "planar_arm.urdf")
    model = S.symbolic_model(robot)
    text = S.format_symbolic(S.stiffness(model), model, latex=False)
    assert "entry by entry" not in text and "⎡" in text
