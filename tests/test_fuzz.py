"""Bad files never give a wrong number or a traceback.

Property-based fuzzing of the file formats: valid annotated URDFs (models/planar_arm.urdf,
models/gough_b.urdf, and the arm with its ``<stiffpin>`` block in a separate file) are mutated by
dropping, duplicating and renaming elements and attributes, by replacing numbers with negative,
zero, huge, NaN, infinite or textual values, and by breaking the XML. Each mutant must either

- load, and then compute a symmetric positive semidefinite stiffness equal to eq. (2) evaluated
  in 50-digit arithmetic from the same Jacobians, or refuse at compute time with a
  :class:`StiffpinError`; or
- be refused at load time with a :class:`StiffpinError` whose one-line message names the file
  and the element (or, for XML syntax, the line);

never any other exception. The command line must agree: exit status 0 when the library
computes, else 2 with exactly one line on stderr (checked at the file-descriptor level, so text
printed by native libraries such as urdfdom counts too).

The module also checks that files are written atomically (:func:`stiffpin.io.atomic_write`).
"""

from __future__ import annotations

import ast
import copy
import importlib.util
import re
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from lxml import etree
from mp_reference import eq2_mpmath, scaled_error  # eq. (2) at 50 digits, the reference

import stiffpin
from stiffpin.cli import main
from stiffpin.exceptions import AnnotationError, NameNotFound, StiffpinError
from stiffpin.io import atomic_write
from stiffpin.parallel import ParallelRobot

ROOT = Path(__file__).resolve().parent.parent
ARM = ROOT / "models" / "planar_arm.urdf"
GOUGH = ROOT / "models" / "gough_b.urdf"

#: One fixed profile: the same examples on every run, no time limit per example (loading a
#: Gough platform and solving its kinematics takes a few ms, more on a loaded machine).
FUZZ = settings(
    derandomize=True,
    deadline=None,
    max_examples=300,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large],
)

#: What a number may become.
BAD_NUMBERS = [
    "-1",
    "0",
    "-0",
    "-2.5e4",
    "1e308",
    "1e400",
    "-1e400",
    "1e-320",
    "1e-300",
    "1e300",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "abc",
    "",
    " ",
    "1 2",
    "0x10",
    "1,,2",
    "true",
    "1e5e5",
]
#: What a name may become.
BAD_NAMES = [
    "ghost",
    "",
    "base",
    "tool0",
    "forearm",
    "shoulder",
    "elbow",
    "tool_joint",
    "leg1_tip",
    "leg2_tip",
    "leg1_act",
    "leg1_u1",
    "universe",
    "stiffpin__x",
    "a b",
]
TAGS = [
    "joint",
    "link",
    "spring",
    "stiffness",
    "compliance",
    "origin",
    "endpoint",
    "platform",
    "leg",
    "robot",
    "stiffpin",
    "parent",
    "child",
    "axis",
    "limit",
    "visual",
    "bogus",
]
ATTRIBUTES = [
    "name",
    "link",
    "frame",
    "tip",
    "xyz",
    "rpy",
    "diagonal",
    "matrix",
    "stiffness",
    "passive",
    "version",
    "type",
    "lower",
    "upper",
    "effort",
    "velocity",
    "bogus",
]
JUNK = ["<", "&", '"', "</x>", "<!--", "]]>", "\x00", "<joint", "/>"]

#: A configuration for each robot: the arm bent, the platform a little off its home pose.
ARM_Q = {"shoulder": 0.4, "elbow": -0.8}
GOUGH_POSE = [0.02, -0.01, 0.81, 0.02, -0.01, 0.05]


# -- mutations -------------------------------------------------------------------------------


def _elements(root) -> list:
    return [e for e in root.iter() if isinstance(e.tag, str)]


def _pick(data, root, in_block_bias: bool):
    """An element, half of the time from inside the <stiffpin> block."""
    everything = _elements(root)
    block = root if root.tag == "stiffpin" else root.find("stiffpin")
    if in_block_bias and block is not None and data.draw(st.booleans(), label="in block"):
        everything = _elements(block)
    return everything[data.draw(st.integers(0, len(everything) - 1), label="element")]


def mutate_tree(data, root) -> str:
    """Apply one structural or value mutation to the tree; returns a description.

    A third of the time the mutation is a plausible one (a number of the <stiffpin> block
    rescaled), so that many mutants load and their matrices get checked.
    """
    block = root if root.tag == "stiffpin" else root.find("stiffpin")
    numeric = []
    for e in _elements(block) if block is not None else []:
        for key in ("stiffness", "diagonal", "matrix", "xyz", "rpy"):
            try:
                numeric.append((e, key, [float(x) for x in e.get(key, "").split()] or None))
            except ValueError:
                pass  # an earlier mutation made it text
    numeric = [(e, key, values) for e, key, values in numeric if values]
    if numeric and data.draw(st.integers(0, 2), label="plausible?") == 0:
        e, key, values = numeric[data.draw(st.integers(0, len(numeric) - 1), label="element")]
        i = data.draw(st.integers(0, len(values) - 1), label="entry")
        factor = data.draw(st.sampled_from([1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, 1e6]), label="factor")
        values[i] = values[i] * factor + (0.05 if key in ("xyz", "rpy") else 0.0)
        if key == "matrix" and len(values) == 36:  # keep it symmetric: the mirrored entry too
            r, c = divmod(i, 6)
            values[6 * c + r] = values[i]
        e.set(key, " ".join(repr(v) for v in values))
        return f"rescale {key}[{i}] of <{e.tag}> {dict(e.attrib)}"
    e = _pick(data, root, in_block_bias=True)
    op = data.draw(
        st.sampled_from(
            [
                "drop",
                "duplicate",
                "rename",
                "drop attribute",
                "rename attribute",
                "number",
                "number",
                "list entry",
                "name",
                "rescale",
                "rescale",
            ]
        ),
        label="op",
    )
    parent = e.getparent()
    if op == "drop" and parent is not None:
        parent.remove(e)
    elif op == "duplicate" and parent is not None:
        e.addnext(copy.deepcopy(e))
    elif op == "rename":
        e.tag = data.draw(st.sampled_from(TAGS), label="tag")
    elif e.attrib:
        key = data.draw(st.sampled_from(sorted(e.attrib)), label="attribute")
        if op == "drop attribute":
            del e.attrib[key]
        elif op == "rename attribute":
            value = e.attrib.pop(key)
            e.set(data.draw(st.sampled_from(ATTRIBUTES), label="new attribute"), value)
        elif op == "name":
            e.set(key, data.draw(st.sampled_from(BAD_NAMES), label="name"))
        elif op == "rescale":
            # A plausible file with other numbers: it must still compute the right matrix.
            parts = e.get(key).split()
            try:
                values = [float(x) for x in parts]
            except ValueError:
                values = []
            if values:
                i = data.draw(st.integers(0, len(values) - 1), label="entry")
                values[i] *= data.draw(st.sampled_from([1e-3, 0.1, 0.5, 2.0, 10.0, 1e3, 1e6, -1.0]), label="factor")
                e.set(key, " ".join(repr(v) for v in values))
        elif op == "list entry":
            parts = e.get(key).split()
            if parts:
                parts[data.draw(st.integers(0, len(parts) - 1), label="entry")] = data.draw(st.sampled_from(BAD_NUMBERS), label="number")
                e.set(key, " ".join(parts))
        else:
            e.set(key, data.draw(st.sampled_from(BAD_NUMBERS), label="number"))
    return f"{op} on <{e.tag}> {dict(e.attrib)}"


def break_text(data, text: str) -> str:
    """Break the XML syntax: junk inserted, a span deleted, a duplicated attribute, a truncation."""
    how = data.draw(st.sampled_from(["insert", "delete", "duplicate attribute", "truncate"]), label="break")
    at = data.draw(st.integers(0, len(text) - 1), label="position")
    if how == "insert":
        return text[:at] + data.draw(st.sampled_from(JUNK), label="junk") + text[at:]
    if how == "delete":
        return text[:at] + text[at + data.draw(st.integers(1, 40), label="length") :]
    if how == "duplicate attribute":
        matches = list(re.finditer(r' (\w+)="[^"]*"', text))
        m = matches[at % len(matches)]
        return text[: m.end()] + m.group(0) + text[m.end() :]
    return text[:at]


def _coupled_compliance() -> np.ndarray:
    """A fully coupled 6x6 compliance [m/N, rad/(N·m)] near the arm's forearm spring (seeded)."""
    rng = np.random.default_rng(5)
    Q, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    d = np.sqrt(1 / np.array([1.3e8, 1.5e6, 1.5e6, 3.8e3, 5.0e3, 5.0e3]))
    C = d[:, None] * (Q @ np.diag(rng.uniform(0.5, 2.0, 6)) @ Q.T) * d[None, :]
    return 0.5 * (C + C.T)


def _coupled_arm():
    """The arm with its forearm spring given as a coupled <compliance matrix=...>."""
    values = " ".join(repr(float(v)) for v in _coupled_compliance().ravel())
    text = ARM.read_text().replace('<stiffness diagonal="1.3e8 1.5e6 1.5e6 3.8e3 5.0e3 5.0e3"/>', f'<compliance matrix="{values}"/>')
    return etree.ElementTree(etree.fromstring(text.encode()))


def write_case(data, directory: Path) -> tuple[Path, Path | None, str, str]:
    """A mutated robot on disk: (urdf, annotations or None, kind, description)."""
    kind = data.draw(st.sampled_from(["arm", "gough", "separate", "coupled"]), label="kind")
    tree = _coupled_arm() if kind == "coupled" else etree.parse(str(GOUGH if kind == "gough" else ARM))
    root = tree.getroot()
    urdf, annotations = directory / "robot.urdf", None
    target = root
    if kind == "separate":
        block = root.find("stiffpin")
        root.remove(block)
        annotations = directory / "robot.stiffpin.xml"
        target = block if data.draw(st.integers(0, 3), label="which file") else root
    described = [mutate_tree(data, target) for _ in range(data.draw(st.integers(1, 2), label="mutations"))]
    urdf.write_bytes(etree.tostring(root, xml_declaration=True, encoding="utf-8"))
    if annotations is not None:
        annotations.write_bytes(etree.tostring(block, xml_declaration=True, encoding="utf-8"))
    if data.draw(st.integers(0, 7), label="break xml?") == 0:
        victim = annotations if annotations is not None and data.draw(st.booleans(), label="break which") else urdf
        victim.write_bytes(break_text(data, victim.read_text(encoding="utf-8")).encode("utf-8", errors="surrogateescape"))
        described.append(f"broken XML in {victim.name}")
    return urdf, annotations, kind, "; ".join(described)


# -- what an outcome must look like ----------------------------------------------------------


def assert_refusal_names_the_problem(exc: StiffpinError, files: list[Path]) -> None:
    message = str(exc)
    assert "\n" not in message, f"a multi-line message: {message!r}"
    assert message.strip(), "an empty message"
    if isinstance(exc, AnnotationError):
        assert any(str(f) in message for f in files), f"the message does not name the file: {message}"
        if exc.problem.startswith("malformed XML"):
            assert exc.line is not None and f"{exc.path}:{exc.line}:" in message, f"an XML syntax error without its line: {message}"
        else:
            assert exc.element, f"the message does not name the element: {message}"
            assert exc.element in message
            if exc.line is None:
                # Only what urdfdom refuses inside Pinocchio lacks a line; its own reason names the element.
                assert re.search(r"\[[^\]]*\]|<\w+", exc.problem), f"the message names no element: {message}"
    elif isinstance(exc, NameNotFound):
        assert repr(exc.name) in message and exc.kind in message, message


def reference_stiffness(robot, result, urdf: Path, kind: str, directory: Path):
    """Eq. (2) at 50 digits from the Jacobians stiffpin used (eq. (5) over the legs of a
    platform); None where the bordered matrix is singular (redundant passive joints)."""
    try:
        if not isinstance(robot, ParallelRobot):
            return eq2_mpmath(np.asarray(result.J_theta), np.asarray(result.K_theta), np.asarray(result.J_q))
        root = etree.parse(str(urdf)).getroot()
        block = root.find("stiffpin")
        block.remove(block.find("platform"))
        legs = directory / "legs.urdf"
        legs.write_bytes(etree.tostring(root))
        serial = stiffpin.load(legs)
        q = np.asarray(result.configuration)
        total = np.zeros((6, 6))
        for leg in robot.legs:
            r = serial.analyze(q, frame=leg.tip)
            total += eq2_mpmath(np.asarray(r.J_theta), np.asarray(r.K_theta), np.asarray(r.J_q))
        return total
    except ZeroDivisionError:
        return None


def assert_correct_stiffness(robot, K: np.ndarray, K_ref) -> None:
    assert K.shape == (6, 6) and np.all(np.isfinite(K)), K
    scale = np.max(np.abs(K))
    assert scale > 0
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-10 * scale)
    D = stiffpin.stiffness.scaling(robot.characteristic_length)
    Ks = D[:, None] * K * D[None, :]
    eig = np.linalg.eigvalsh(Ks)
    assert eig[0] >= -1e-9 * eig[-1], f"not positive semidefinite: {eig}"
    if K_ref is not None:
        # The matrix is eq. (2)'s, to 1e-7 of its largest scaled entry (the worst case of the
        # fast path at its switch-over; usually 1e-13).
        assert scaled_error(K, K_ref, robot.characteristic_length) < 1e-7


def configuration(kind: str, robot) -> dict:
    """What to compute at: the platform pose for a parallel robot, the arm bent for an arm, and
    the neutral configuration for a platform whose <platform> a mutation removed."""
    if isinstance(robot, ParallelRobot):
        return {"pose": GOUGH_POSE}
    return {} if kind == "gough" else {"q": ARM_Q}


def cli_argv(urdf: Path, annotations: Path | None, config: dict) -> list[str]:
    argv = ["analyze", str(urdf)]
    if annotations is not None:
        argv += ["--annotations", str(annotations)]
    if "pose" in config:
        argv += ["--pose", *map(str, config["pose"])]
    elif "q" in config:
        argv += ["--q", *(f"{k}={v}" for k, v in config["q"].items())]
    return argv


@pytest.mark.parametrize("kind", ["arm", "gough", "separate"])
def test_the_unmutated_files_compute(tmp_path, kind):
    # The fuzzing below means something only if its starting points load and compute.
    if kind == "separate":
        tree = etree.parse(str(ARM))
        block = tree.getroot().find("stiffpin")
        tree.getroot().remove(block)
        urdf, annotations = tmp_path / "arm.urdf", tmp_path / "arm.stiffpin.xml"
        urdf.write_bytes(etree.tostring(tree.getroot()))
        annotations.write_bytes(etree.tostring(block))
        robot = stiffpin.load(urdf, annotations=annotations)
    else:
        robot = stiffpin.load(GOUGH if kind == "gough" else ARM)
    result = robot.analyze(**configuration(kind, robot))
    assert result.rank == 6
    K_ref = reference_stiffness(robot, result, GOUGH if kind == "gough" else ARM, kind, tmp_path)
    assert K_ref is not None
    assert_correct_stiffness(robot, np.asarray(result.stiffness), K_ref)


@pytest.mark.slow
@FUZZ
@given(data=st.data())
def test_mutated_files_compute_correctly_or_are_refused_with_a_named_element(data, capfd):
    with tempfile.TemporaryDirectory() as tmp:
        urdf, annotations, kind, described = write_case(data, Path(tmp))
        note = f"mutation: {described}"
        files = [urdf] + ([annotations] if annotations else [])
        capfd.readouterr()
        computed = False
        config = {"pose": GOUGH_POSE} if kind == "gough" else {"q": ARM_Q}  # for the CLI, when loading fails
        try:
            robot = stiffpin.load(urdf, annotations=annotations)
        except StiffpinError as exc:
            assert_refusal_names_the_problem(exc, files)
            event(f"refused at load: {type(exc).__name__}")
        else:
            config = configuration(kind, robot)
            try:
                result = robot.analyze(**config)
            except StiffpinError as exc:
                assert "\n" not in str(exc) and str(exc).strip(), note
                event(f"refused at compute: {type(exc).__name__}")
            else:
                K_ref = reference_stiffness(robot, result, urdf, kind, Path(tmp))
                assert_correct_stiffness(robot, np.asarray(result.stiffness), K_ref)
                assert 0 <= result.rank <= 6 and result.free_motions.shape == (6, 6 - result.rank)
                assert result.condition >= 1.0 - 1e-9, result.condition
                computed = True
                event(f"computed ({kind})")
        library_stderr = capfd.readouterr().err
        assert library_stderr == "", f"{note}: the library printed on stderr: {library_stderr!r}"
        status = main(cli_argv(urdf, annotations, config))
        out, err = capfd.readouterr()
        # a rescaled mutant may reach 1e5 m: the CLI's one-line warning of a likely slip (issue 27)
        err = "".join(line for line in err.splitlines(keepends=True) if not line.startswith("stiffpin: warning: "))
        if computed:
            assert status == 0 and err == "", f"{note}: status {status}, stderr {err!r}"
        else:
            assert status == 2, note
            lines = err.splitlines()
            assert len(lines) == 1 and lines[0].startswith("stiffpin: error: "), f"{note}: stderr {err!r}"


@pytest.mark.parametrize(
    "value, fragment",
    [
        ("1e-320", "outside"),
        ("1e-200", "outside"),
        ("1e200", "outside"),
        ("-5", "positive"),
        ("0", "positive"),
        ("nan", "non-finite"),
        ("inf", "non-finite"),
        ("stiff", "not a list of numbers"),
    ],
)
def test_a_joint_stiffness_float64_cannot_invert_is_refused_at_load(tmp_path, value, fragment):
    text = ARM.read_text().replace('<joint name="shoulder" stiffness="2.0e4"/>', f'<joint name="shoulder" stiffness="{value}"/>')
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(AnnotationError, match=fragment) as info:
        stiffpin.load(path)
    assert '<joint name="shoulder">' in str(info.value) and info.value.line is not None


@pytest.mark.parametrize(
    "diagonal, fragment",
    [
        ("1.3e8 1.5e6 1e-320 3.8e3 5.0e3 5.0e3", "outside"),
        ("1.3e8 1.5e6 1e308 3.8e3 5.0e3 5.0e3", "outside"),
        ("1e20 1.5e6 1.5e6 3.8e3 5.0e3 1e-2", "ill-conditioned"),
        ("1.3e8 1.5e6 0 3.8e3 5.0e3 5.0e3", "positive"),
    ],
)
def test_a_spring_float64_cannot_invert_is_refused_at_load(tmp_path, diagonal, fragment):
    text = ARM.read_text().replace('diagonal="1.3e8 1.5e6 1.5e6 3.8e3 5.0e3 5.0e3"', f'diagonal="{diagonal}"')
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(AnnotationError, match=fragment) as info:
        stiffpin.load(path)
    assert "<stiffness>" in str(info.value)


def test_a_huge_matrix_entry_is_refused_without_overflow(tmp_path):
    entries = np.diag([1.3e8, 1.5e6, 1.5e6, 3.8e3, 5.0e3, 5.0e3]).ravel().tolist()
    entries[0] = 1.7e308
    text = ARM.read_text().replace('diagonal="1.3e8 1.5e6 1.5e6 3.8e3 5.0e3 5.0e3"', 'matrix="' + " ".join(map(repr, entries)) + '"')
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with pytest.raises(AnnotationError, match="exceeds"):
        stiffpin.load(path)


def test_a_malformed_joint_origin_is_named_with_the_joint_and_its_line(tmp_path, capfd):
    path = tmp_path / "arm.urdf"
    path.write_text(ARM.read_text().replace('<origin xyz="0.5 0 0"/>', '<origin xyz="0.5 0"/>'))
    capfd.readouterr()
    assert main(["check", str(path)]) == 2
    err = capfd.readouterr().err
    assert len(err.splitlines()) == 1, err
    assert '<joint name="elbow">: <origin> xyz has 2 values' in err and f"{path}:" in err


def test_what_urdfdom_refuses_reaches_the_user_as_one_line_naming_the_joint(tmp_path, capfd):
    # stiffpin does not check <dynamics> itself; urdfdom's own reasons (printed on fd 2) become the message.
    path = tmp_path / "arm.urdf"
    limit = '<limit lower="-2.8" upper="2.8" effort="100" velocity="2"/>'
    path.write_text(ARM.read_text().replace(limit, limit + '<dynamics damping="wet"/>'))
    capfd.readouterr()
    assert main(["check", str(path)]) == 2
    err = capfd.readouterr().err
    assert len(err.splitlines()) == 1, err
    assert "joint [elbow]" in err and "damping value (wet)" in err and str(path) in err


def test_what_urdfdom_complains_about_but_pinocchio_builds_stays_off_stderr(tmp_path, capfd):
    path = tmp_path / "arm.urdf"
    path.write_text(ARM.read_text().replace('<cylinder radius="0.03" length="0.5"/>', '<cylinder radius="0.03"/>'))
    capfd.readouterr()
    assert main(["check", str(path)]) == 0
    assert capfd.readouterr().err == ""


def test_native_stderr_captures_nest_and_restore_the_terminal(capfd):
    import os

    from stiffpin.process import native_stderr_captured

    capfd.readouterr()
    with native_stderr_captured() as outer:
        os.write(2, b"Error:   outer one\n         at line 1 in x.cpp\n")
        with native_stderr_captured() as inner:
            os.write(2, b"Error:   inner one\n")
        os.write(2, b"Error:   outer two\n")
    os.write(2, b"after\n")
    assert outer == ["outer one", "outer two"] and inner == ["inner one"]
    assert capfd.readouterr().err == "after\n"


def test_an_endpoint_on_a_one_dof_chain_computes_or_refuses_cleanly(tmp_path):
    # A frame right after the shoulder: its chain has one joint (a 1-column Jacobian) and one spring.
    path = tmp_path / "arm.urdf"
    path.write_text(ARM.read_text().replace('<endpoint frame="tool0"/>', '<endpoint frame="upper_arm"/>'))
    robot = stiffpin.load(path)
    with pytest.raises(stiffpin.SingularityError):
        robot.stiffness(ARM_Q)  # one spring cannot hold six directions: the stiffness is infinite in five


@pytest.mark.parametrize(
    "argv",
    [
        ["--characteristic-length", "0"],
        ["--characteristic-length", "-1"],
        ["--characteristic-length", "nan"],
        ["--characteristic-length", "inf"],
        ["--characteristic-length", "1e-300"],
        ["--q", "shoulder=nan"],
        ["--q", "shoulder=inf"],
        ["--q", "shoulder=abc"],
        ["--q", "ghost=1"],
        ["--q", "shoulder"],
        ["--wrench", "nan", "0", "0", "0", "0", "0"],
        ["--wrench", "1e308", "1e308", "0", "0", "0", "0"],
        ["--frame", "ghost"],
        ["--frame", "base"],
        ["--pose", "0", "0", "0.8", "0", "0", "0"],
    ],
)
def test_bad_values_on_the_command_line_are_one_line_and_status_2(argv, capfd):
    capfd.readouterr()
    assert main(["analyze", str(ARM), *argv]) == 2
    err = capfd.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("stiffpin: error: "), err


@pytest.mark.parametrize(
    "argv",
    [
        ["--pose", "0", "0", "nan", "0", "0", "0"],
        ["--pose", "0", "0", "3.0", "0", "0", "0"],
        ["--pose", "0", "0", "1e308", "0", "0", "0"],
        ["--actuators", "leg1_act=0.1"],
        ["--actuators", "leg1_act=nan", "leg2_act=0", "leg3_act=0", "leg4_act=0", "leg5_act=0", "leg6_act=0"],
        ["--q", "leg1_act=0.1"],
    ],
)
def test_bad_platform_values_on_the_command_line_are_one_line_and_status_2(argv, capfd):
    capfd.readouterr()
    assert main(["analyze", str(GOUGH), *argv]) == 2
    err = capfd.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("stiffpin: error: "), err


def test_a_leg_whose_tip_no_joint_moves_is_refused_naming_the_leg(tmp_path):
    # Found by the fuzzer: <leg tip="base"> crashed the inverse kinematics with an IndexError.
    path = tmp_path / "gough.urdf"
    path.write_text(GOUGH.read_text().replace('<leg tip="leg3_tip"/>', '<leg tip="base"/>'))
    with pytest.raises(AnnotationError, match="no moving joint") as info:
        stiffpin.load(path)
    assert '<leg tip="base">' in str(info.value) and info.value.line is not None


# -- atomic writes ---------------------------------------------------------------------------


class HalfWrite(RuntimeError):
    """Raised by a writer halfway through a file."""


def _leftovers(directory: Path, name: str) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name != name)


def test_a_writer_that_fails_halfway_leaves_the_previous_file_and_no_temporary(tmp_path):
    target = tmp_path / "map.html"
    target.write_text("previous contents")

    def writer(tmp_name: str) -> None:
        with open(tmp_name, "w") as fh:
            fh.write("<html>half of the new")
            fh.flush()
        raise HalfWrite("disk full, say")

    with pytest.raises(HalfWrite):
        atomic_write(target, writer=writer)
    assert target.read_text() == "previous contents"
    assert _leftovers(tmp_path, "map.html") == []


def test_data_that_fails_to_encode_leaves_the_previous_file_and_no_temporary(tmp_path):
    target = tmp_path / "robot.urdf"
    target.write_bytes(b"<robot/>")
    with pytest.raises(UnicodeEncodeError):
        atomic_write(target, "bad \udcff surrogate")
    assert target.read_bytes() == b"<robot/>"
    assert _leftovers(tmp_path, "robot.urdf") == []


def test_a_failing_rename_leaves_the_previous_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "K.json"
    target.write_text("{}")
    import stiffpin.io as sio

    def refuse(src, dst):
        raise PermissionError("read-only destination")

    monkeypatch.setattr(sio.os, "replace", refuse)
    with pytest.raises(stiffpin.exceptions.OutputError, match="read-only destination"):
        atomic_write(target, "[1, 2, 3]")
    assert target.read_text() == "{}"
    assert _leftovers(tmp_path, "K.json") == []


def test_a_successful_write_replaces_the_file_whole(tmp_path):
    target = tmp_path / "out.urdf"
    target.write_text("old")
    atomic_write(target, "new contents")
    assert target.read_text() == "new contents"
    assert _leftovers(tmp_path, "out.urdf") == []


def _load_make_gough():
    spec = importlib.util.spec_from_file_location("make_gough_under_test", ROOT / "scripts" / "make_gough.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_make_gough_writes_its_urdf_atomically(tmp_path, monkeypatch, capsys):
    module = _load_make_gough()
    target = tmp_path / "gough.urdf"
    target.write_text("previous")
    calls = []

    def failing_atomic_write(path, data=None, **kwargs):
        calls.append(Path(path))

        def writer(tmp_name):
            with open(tmp_name, "wb") as fh:
                fh.write(data[: len(data) // 2])
            raise HalfWrite("interrupted")

        return atomic_write(path, writer=writer)

    monkeypatch.setattr(module, "atomic_write", failing_atomic_write)
    with pytest.raises(HalfWrite):
        module.main(["--case", "B", "-o", str(target)])
    assert calls == [target]
    assert target.read_text() == "previous"
    assert _leftovers(tmp_path, "gough.urdf") == []
    monkeypatch.setattr(module, "atomic_write", atomic_write)
    assert module.main(["--case", "B", "-o", str(target)]) == 0
    assert stiffpin.load(target).legs and _leftovers(tmp_path, "gough.urdf") == []


#: Calls that write a file; outside stiffpin/io.py every one must go through atomic_write.
_WRITING_CALLS = {"write_text", "write_bytes", "savefig", "save", "savez", "savez_compressed", "savetxt", "to_csv", "dump"}


def _direct_writes(path: Path) -> list[str]:
    """Calls that write a file directly; a line marked ``# scratch:`` (a file in a temporary
    directory that no reader shares) is exempt."""
    text = path.read_text()
    source_lines = text.splitlines()
    tree = ast.parse(text, filename=str(path))
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call) or "# scratch:" in source_lines[node.lineno - 1]:
            continue
        func = node.func
        name = func.attr if isinstance(func, ast.Attribute) else func.id if isinstance(func, ast.Name) else ""
        if name == "open":
            mode = node.args[1] if len(node.args) > 1 else next((k.value for k in node.keywords if k.arg == "mode"), None)
            if isinstance(mode, ast.Constant) and isinstance(mode.value, str) and set(mode.value) & set("wax"):
                found.append(f"{path.name}:{node.lineno} open(..., {mode.value!r})")
        elif name in _WRITING_CALLS or (name == "write" and isinstance(func, ast.Attribute) and not isinstance(func.value, ast.Name)):
            found.append(f"{path.name}:{node.lineno} {name}(...)")
    return found


def test_stiffpin_and_its_scripts_write_files_only_through_atomic_write():
    sources = [p for p in sorted((ROOT / "stiffpin").rglob("*.py")) if p.name != "io.py"] + sorted((ROOT / "scripts").glob("*.py"))
    offenders = [hit for p in sources for hit in _direct_writes(p)]
    # A writer function handed to atomic_write receives the temporary name and may open it; the
    # block of ``with atomic_file(...)`` writes into the temporary file it is given.
    allowed = _writers_passed_to_atomic_write(sources) | _writes_in_atomic_file_blocks(sources)
    offenders = [hit for hit in offenders if hit.split(" ")[0] not in allowed]
    assert offenders == [], f"files written outside stiffpin.io.atomic_write: {offenders}"


def _writers_passed_to_atomic_write(sources: list[Path]) -> set[str]:
    """file:line of writes inside functions passed as ``writer=`` to atomic_write."""
    allowed = set()
    for path in sources:
        tree = ast.parse(path.read_text())
        writers = [
            k.value
            for node in ast.walk(tree)
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", "")) == "atomic_write"
            for k in node.keywords
            if k.arg == "writer"
        ]
        names = {w.id for w in writers if isinstance(w, ast.Name)}
        bodies = [w for w in writers if isinstance(w, ast.Lambda)]
        bodies += [n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n.name in names]
        for body in bodies:
            allowed.update(f"{path.name}:{inner.lineno}" for inner in ast.walk(body) if isinstance(inner, ast.Call))
    return allowed


def _writes_in_atomic_file_blocks(sources: list[Path]) -> set[str]:
    """file:line of calls inside a ``with atomic_file(...)`` block."""
    allowed = set()
    for path in sources:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.With) and any(
                isinstance(item.context_expr, ast.Call) and getattr(item.context_expr.func, "id", getattr(item.context_expr.func, "attr", "")) == "atomic_file"
                for item in node.items
            ):
                allowed.update(f"{path.name}:{inner.lineno}" for stmt in node.body for inner in ast.walk(stmt) if isinstance(inner, ast.Call))
    return allowed
