"""Error lines a terminal can show, joint values checked one way, stiffpin's frames hidden
(issue 17, items 5 and 7).

A 5 MB attribute value was echoed whole; right-to-left overrides were printed raw; invalid UTF-8
said "check the path" with no line; ``--frame stiffpin_spring__forearm_flex`` was an IndexError;
``analyze --q shoulder=1e308`` was accepted for a ±2.8 rad joint that ``map`` marks unreachable.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from cli_helpers import one_line_status_2

import stiffpin
from stiffpin import maps
from stiffpin.exceptions import MAX_MESSAGE, ConfigurationError, NameNotFound, StiffpinError, printable
from stiffpin.spatial import MAX_WRAPPED_ANGLE, wrap_angle

ROOT = Path(__file__).resolve().parent.parent
ARM = str(ROOT / "models" / "planar_arm.urdf")
ARM_TEXT = Path(ARM).read_text()
BIDI = "\u202e"  # RIGHT-TO-LEFT OVERRIDE




# -- printable lines ---------------------------------------------------------------------------


def test_a_5_mb_attribute_value_is_cut_in_the_error_line(tmp_path, capsys):
    path = tmp_path / "arm.urdf"
    path.write_text(ARM_TEXT.replace('<origin xyz="0.5 0 0"/>', '<origin xyz="' + "a" * 5_000_000 + '"/>'))
    err = one_line_status_2(capsys, ["check", str(path)])
    assert len(err) < 400 and "(5000000 characters)" in err and f"{path}:" in err


@pytest.mark.parametrize("char", [BIDI, "\u2066", "\x9b", "\u200f", "\x85"])  # characters XML allows
def test_control_and_bidi_characters_are_escaped_in_the_error_line(tmp_path, capsys, char):
    path = tmp_path / "arm.urdf"
    path.write_text(ARM_TEXT.replace('<joint name="elbow" stiffness="1.0e4"/>', f'<joint name="el{char}bow" stiffness="1.0e4"/>'))
    err = one_line_status_2(capsys, ["check", str(path)])
    code = ord(char)
    escape = f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"
    assert char not in err and f"el{escape}bow" in err


@pytest.mark.parametrize("char, escape", [("\x1b", "\\x1b"), ("\x07", "\\x07"), ("\x00", "\\x00"), ("\u2067", "\\u2067"), ("\U000e0001", "\\U000e0001")])
def test_printable_escapes_what_a_terminal_would_act_on(char, escape):
    assert printable(f"name {char}[31m") == f"name {escape}[31m"


def test_printable_leaves_ordinary_text_alone():
    text = "arm.urdf:12: <joint name=\"élbow\">: stiffness='-3' must be positive (N·m/rad, ±2.8 rad)"
    assert printable(text) == text
    assert printable("two\nlines\t here") == "two lines here"


def test_apostrophes_inside_words_quote_nothing():
    """A long sentence between "leg 'a'" and "frame's" is prose, not a quoted value: kept whole."""
    text = "chain to 'tool0': the springs leave " + "a twist rigid " * 12 + "at the frame's origin"
    assert printable(text) == text
    long_value = "x" * 300
    assert printable(f"name '{long_value}' is unknown") == f"name '{'x' * 60}'... (300 characters) is unknown"


def test_a_long_message_keeps_its_start_and_end():
    message = printable("start " + "word " * 2000 + "end")
    assert len(message) < MAX_MESSAGE + 60 and message.startswith("start word") and message.endswith("word end")


def test_the_raw_message_stays_in_args():
    error = StiffpinError("x" + BIDI)
    assert error.args == ("x" + BIDI,) and str(error) == "x\\u202e"


def test_invalid_utf8_names_the_line(tmp_path, capsys):
    path = tmp_path / "arm.urdf"
    data = ARM_TEXT.encode().replace(b'<link name="forearm">', b'<link name="fore\xff\xfearm">')
    path.write_bytes(data)
    line = data[: data.index(b"\xff")].count(b"\n") + 1
    err = one_line_status_2(capsys, ["check", str(path)])
    assert f"{path}:{line}:" in err and "character encoding" in err and "check the path" not in err


# -- joint values against the limits -----------------------------------------------------------


@pytest.mark.parametrize("value", ["1e308", "3.0", "-2.81", "-1e308"])
def test_analyze_refuses_a_joint_value_beyond_its_limits(capsys, value):
    err = one_line_status_2(capsys, ["analyze", ARM, "--q", f"shoulder={value}"])
    assert "outside its limits [-2.8, 2.8]" in err


@pytest.mark.parametrize("value", [3.0, -2.81, 1e308])
def test_map_marks_unreachable_what_analyze_refuses(value):
    robot = stiffpin.load(ARM)
    with pytest.raises(ConfigurationError, match="outside its limits"):
        robot.configuration({"shoulder": value})
    result = maps.stiffness_map(robot, {"shoulder": [0.1, value]})
    assert list(result.status) == [maps.OK, maps.UNREACHABLE]


def test_a_value_at_the_limit_within_the_tolerance_is_accepted_by_both():
    from stiffpin.metrics import JOINT_LIMIT_TOLERANCE

    robot = stiffpin.load(ARM)
    edge = 2.8 + 0.5 * JOINT_LIMIT_TOLERANCE
    robot.configuration({"shoulder": edge})
    assert list(maps.stiffness_map(robot, {"shoulder": [edge]}).status) == [maps.OK]


def test_a_revolute_angle_a_turn_away_is_the_same_configuration_for_analyze_and_map():
    robot = stiffpin.load(ARM)
    turned = 0.3 + 2 * math.pi
    with pytest.warns(stiffpin.exceptions.LikelySlipWarning, match="beyond a turn"):  # issue 27: degrees are the likely slip
        np.testing.assert_allclose(robot.configuration({"shoulder": turned}), robot.configuration({"shoulder": 0.3}), rtol=0, atol=1e-15)
    K = robot.stiffness({"shoulder": 0.3})
    with pytest.warns(stiffpin.exceptions.LikelySlipWarning):
        np.testing.assert_allclose(robot.stiffness({"shoulder": turned}), K, rtol=0, atol=1e-12 * np.abs(K).max())
    result = maps.stiffness_map(robot, {"shoulder": [0.3, turned, -turned]})
    assert list(result.status) == [maps.OK, maps.OK, maps.OK]
    np.testing.assert_allclose(result.stiffness[1], result.stiffness[0], rtol=0, atol=1e-12 * np.abs(K).max())
    np.testing.assert_allclose(result.configurations[2, 0], -0.3, atol=1e-12)


def test_wrap_angle_agrees_with_a_search_over_whole_turns():
    rng = np.random.default_rng(17)
    lower = rng.uniform(-4, 1, 400)
    upper = lower + rng.uniform(0.1, 7, 400)
    angle = rng.uniform(-40, 40, 400)
    wrapped = wrap_angle(angle, lower, upper)
    for a, lo, hi, w in zip(angle, lower, upper, wrapped, strict=True):
        turns = [a + 2 * math.pi * k for k in range(-10, 11) if lo <= a + 2 * math.pi * k <= hi]
        if lo <= a <= hi or not turns:
            assert w == a
        else:
            assert min(abs(w - t) for t in turns) < 1e-12 and lo <= w <= hi


def test_wrap_angle_leaves_angles_without_a_turn_count_alone():
    assert wrap_angle(1e308, -2.8, 2.8) == 1e308
    assert wrap_angle(MAX_WRAPPED_ANGLE * 1.01, -2.8, 2.8) == MAX_WRAPPED_ANGLE * 1.01


def test_prismatic_values_are_not_wrapped(tmp_path):
    text = ARM_TEXT.replace('<joint name="elbow" type="revolute">', '<joint name="elbow" type="prismatic">')
    (tmp_path / "p.urdf").write_text(text)
    robot = stiffpin.load(tmp_path / "p.urdf")
    with pytest.raises(ConfigurationError, match="outside its limits"):
        robot.configuration({"elbow": 0.2 + 2 * math.pi})


# -- stiffpin's own frames ---------------------------------------------------------------------

SPRING_FRAMES = ["stiffpin_spring__forearm_flex", "stiffpin_spring__forearm_flex__frame"]  # the joint and the link it moves


@pytest.mark.parametrize("frame", SPRING_FRAMES)
def test_an_internal_frame_is_not_found_in_the_library(frame):
    robot = stiffpin.load(ARM)
    assert robot.compliant_model.existFrame(frame)
    assert frame not in robot.frame_names
    for call in (lambda: robot.analyze(frame=frame), lambda: robot.stiffness(frame=frame), lambda: robot.stiffness_many(robot.neutral()[None], frame=frame)):
        with pytest.raises(NameNotFound) as info:
            call()
        assert info.value.name == frame and "tool0" in info.value.available
        assert not any(n.startswith("stiffpin_spring__") for n in info.value.available)


def test_an_internal_frame_is_one_line_in_the_cli(capsys):
    err = one_line_status_2(capsys, ["analyze", ARM, "--frame", "stiffpin_spring__forearm_flex"])
    assert "unknown frame 'stiffpin_spring__forearm_flex'" in err and "tool0" in err


def test_the_user_frames_still_work():
    robot = stiffpin.load(ARM)
    assert {"base", "upper_arm", "forearm", "tool0", "shoulder", "elbow"} <= set(robot.frame_names)
    assert robot.analyze(frame="tool0").frame == "tool0"


# -- symbolic ----------------------------------------------------------------------------------


def test_symbolic_on_a_long_chain_says_first_that_it_takes_minutes():
    from stiffpin.cli.symbolic import slow_note

    note = slow_note(stiffpin.load("erd:ur5", annotations=ROOT / "models" / "ur5.stiffpin.xml"), None, None)
    assert note is not None and "6-joint chain takes minutes" in note
    assert slow_note(stiffpin.load(ARM), None, None) is None
