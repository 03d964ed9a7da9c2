"""The measurement table and the command line: every malformed file is one line naming the file,
the line and the column (MeasurementError from the library, exit 2 from the CLI) and leaves no output."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from identify_oracle import displacements, table

import stiffpin
from stiffpin.cli import main
from stiffpin.exceptions import ConfigurationError, MeasurementError, NameNotFound, SingularityError

ROOT = Path(__file__).resolve().parent.parent
UR5 = ROOT / "models" / "ur5.stiffpin.xml"


@pytest.fixture(scope="module")
def ur5():
    return stiffpin.load(UR5)


@pytest.fixture(scope="module")
def columns(ur5):
    rng = np.random.default_rng(0)
    n = 12
    Q = rng.uniform(-2.5, 2.5, (n, ur5.nq))
    W = np.concatenate([rng.normal(0, 80, (n, 3)), rng.normal(0, 8, (n, 3))], axis=1)
    P = np.broadcast_to(np.array([[0.1, 0.0, 0.05]]), (n, 1, 3)).copy()
    d = displacements(ur5, Q, W, P) + rng.normal(0, 1e-5, (n, 1, 3))
    return table(ur5, Q, W, P, d, 1e-5)


def write_csv(path: Path, cols: dict, edit=None) -> Path:
    header = list(cols)
    rows = [[repr(float(v)) for v in values] for values in zip(*cols.values())]
    if edit:
        header, rows = edit(header, rows)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def test_csv_and_mapping_give_the_same_result(ur5, columns, tmp_path):
    path = write_csv(tmp_path / "data.csv", columns)
    a, b = ur5.identify(path, parameters=list(ur5.joint_names)), ur5.identify(columns, parameters=list(ur5.joint_names))
    np.testing.assert_allclose(a.values, b.values, rtol=1e-12)
    assert a.source == str(path)


def _drop(column):
    def edit(header, rows):
        j = header.index(column)
        return header[:j] + header[j + 1 :], [r[:j] + r[j + 1 :] for r in rows]
    return edit


def _cell(row, column, value):
    def edit(header, rows):
        rows = [list(r) for r in rows]
        rows[row][header.index(column)] = value
        return header, rows
    return edit


def _rename(old, new):
    def edit(header, rows):
        return [new if h == old else h for h in header], rows
    return edit


CASES = [
    ("missing column", _drop("fz"), r"data\.csv:1: column 'fz': missing: the wrench needs the columns fx fy fz mx my mz"),
    ("missing target field", _drop("s1"), r"data\.csv:1: column 's1': missing: target 1 needs p1_x p1_y p1_z d1_x d1_y d1_z s1"),
    ("non-numeric cell", _cell(2, "d1_y", "1.2mm"), r"data\.csv:4: column 'd1_y': '1\.2mm' is not a number"),
    ("unknown joint", _rename("elbow_joint", "elbow"), r"data\.csv:1: column 'elbow': unknown column: give joint names \(shoulder_pan_joint"),
    ("negative sigma", _cell(0, "s1", "-1e-5"), r"data\.csv:2: column 's1': -1e-05 is not a standard deviation; give a positive value \[m\]"),
    ("zero sigma", _cell(5, "s1", "0"), r"data\.csv:7: column 's1': 0 is not a standard deviation"),
    ("NaN", _cell(1, "fx", "nan"), r"data\.csv:3: column 'fx': 'nan' is not a finite number"),
    ("empty cell", _cell(3, "p1_x", ""), r"data\.csv:5: column 'p1_x': the cell is empty; give a number"),
    ("short row", lambda h, r: (h, [r[0][:-3], *r[1:]]), r"data\.csv:2: column '.*': the row has \d+ cells, the header \d+"),
    ("target gap", _rename("p1_x", "p3_x"), r"data\.csv:1: targets are numbered 1, 3: number them 1, 2, \.\.\. without a gap \(no target 2\)"),
    ("no rows", lambda h, r: (h, []), r"data\.csv: no experiment: give one row per experiment below the header"),
    ("joints and pose", _rename("wrist_3_joint", "x"), r"data\.csv:1: column 'x': give the configuration as joint columns or as x y z"),
]


@pytest.mark.parametrize(("case", "edit", "message"), CASES, ids=[c[0] for c in CASES])
def test_a_malformed_table_is_one_line_naming_the_cell(ur5, columns, tmp_path, case, edit, message):
    path = write_csv(tmp_path / "data.csv", columns, edit)
    with pytest.raises(MeasurementError, match=message) as info:
        ur5.identify(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)


def test_an_empty_file_and_a_missing_file(ur5, tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(MeasurementError, match=r"empty\.csv: the file is empty; give a header line"):
        ur5.identify(empty)
    with pytest.raises(MeasurementError, match=r"nothere\.csv: cannot read the measurements"):
        ur5.identify(tmp_path / "nothere.csv")


def test_a_mapping_names_its_row(ur5, columns):
    bad = dict(columns)
    bad["s1"] = np.array(columns["s1"]).copy()
    bad["s1"][4] = -1.0
    with pytest.raises(MeasurementError, match=r"<measurements>:5: column 's1': -1 is not a standard deviation"):
        ur5.identify(bad)
    short = dict(columns)
    short["fx"] = columns["fx"][:3]
    with pytest.raises(MeasurementError, match=r"the columns differ in length"):
        ur5.identify(short)


def test_bad_parameters_are_named(ur5, columns):
    with pytest.raises(NameNotFound, match=r"unknown spring 'elbow'.*available: .*elbow_joint"):
        ur5.identify(columns, parameters=["elbow"])
    with pytest.raises(ConfigurationError, match=r"asked twice"):
        ur5.identify(columns, parameters=["forearm_tube", "forearm_tube.tz"])
    with pytest.raises(ConfigurationError, match=r"the form 'upper' is unknown"):
        ur5.identify(columns, parameters=["forearm_tube:upper"])


def test_a_chain_with_passive_joints_is_refused(tmp_path):
    arm = stiffpin.load(ROOT / "models" / "zoo" / "beam_arm.urdf")
    cols = {"j1": [0.1], "j2": [0.2], "fx": [10.0], "fy": [0], "fz": [0], "mx": [0], "my": [0], "mz": [0],
            "p1_x": [0], "p1_y": [0], "p1_z": [0], "d1_x": [0], "d1_y": [0], "d1_z": [0], "s1": [1e-5]}
    with pytest.raises(SingularityError, match=r"passive joints \(j3\)"):
        arm.identify(cols)


def test_cli_table_json_and_annotation_file(columns, tmp_path, capsys):
    data = write_csv(tmp_path / "data.csv", columns)
    out = tmp_path / "identified.xml"
    assert main(["identify", str(UR5), str(data), "-o", str(out), "--parameters", *stiffpin.load(UR5).joint_names]) == 0
    printed = capsys.readouterr().out
    assert "rank 6 of 6" in printed and f"wrote {out}" in printed
    assert stiffpin.load(out).annotations.joint_springs[0].name == "shoulder_pan_joint"
    assert main(["identify", str(UR5), str(data), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["rank"] == 14 and {"parameters", "rank", "unidentifiable", "chi2", "dof"} <= set(result)
    assert any("act in series" in g["note"] for g in result["unidentifiable"])


@pytest.mark.parametrize(("case", "edit", "message"), CASES[:8], ids=[c[0] for c in CASES[:8]])
def test_cli_bad_table_exits_2_with_one_line_and_writes_nothing(columns, tmp_path, capsys, case, edit, message):
    data = write_csv(tmp_path / "data.csv", columns, edit)
    out = tmp_path / "out.xml"
    assert main(["identify", str(UR5), str(data), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("stiffpin: error: ") and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.csv"]


def test_cli_unwritable_output_exits_2(columns, tmp_path, capsys):
    data = write_csv(tmp_path / "data.csv", columns)
    assert main(["identify", str(UR5), str(data), "-o", str(tmp_path / "no" / "out.xml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_cli_empty_file_exits_2(tmp_path, capsys):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    assert main(["identify", str(UR5), str(empty), "-o", str(tmp_path / "out.xml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the file is empty" in err and not (tmp_path / "out.xml").exists()


def test_endpoint_poses_give_what_the_joints_give(ur5, columns):
    """The configuration as x y z roll pitch yaw of the endpoint, solved in its working mode from the
    robot's reference, is the joints' (the poses taken at the joints' configurations, reference there)."""
    from stiffpin.spatial import matrix_to_rpy

    Q = np.column_stack([columns[j] for j in ur5.joint_names])
    T = ur5.frame_placements(Q)
    poses = np.column_stack([T[:, :3, 3], [matrix_to_rpy(t[:3, :3]) for t in T]])
    joints = ur5.identify(columns, parameters=list(ur5.joint_names))
    for i in range(3):  # each pose solved from its own configuration as the reference: the same branch
        robot = stiffpin.load(UR5)
        robot.reference = Q[i]
        one = {k: v[i : i + 1] for k, v in columns.items() if k not in ur5.joint_names} | dict(zip(("x", "y", "z", "roll", "pitch", "yaw"), poses[i : i + 1].T))
        from stiffpin.identify import read_measurements

        assert np.allclose(read_measurements(one, robot).configurations(robot)[0], Q[i], atol=1e-8)
    assert joints.rank == 6


_CELLS = ["", "x", "nan", "inf", "-1", "0", "1e-5", "1e400", "0x10", " 3 ", "1,2", '"', "\u202e1", "-0", "1e-320"]


@settings(max_examples=120, deadline=None, database=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow], derandomize=True)
@given(data=st.data())
def test_fuzzed_tables_fail_only_as_one_line_stiffpin_errors(ur5, columns, tmp_path, data):
    """A valid table with random cells, header names and rows replaced: identify() returns or raises a
    StiffpinError whose message is one printable line (never another exception)."""
    from stiffpin.exceptions import StiffpinError

    header = list(columns)
    rows = [[repr(float(v)) for v in values] for values in zip(*columns.values())]
    for _ in range(data.draw(st.integers(1, 4))):
        what = data.draw(st.sampled_from(["cell", "name", "drop row", "extra cell", "text"]))
        if what == "cell":
            rows[data.draw(st.integers(0, len(rows) - 1))][data.draw(st.integers(0, len(header) - 1))] = data.draw(st.sampled_from(_CELLS))
        elif what == "name":
            header[data.draw(st.integers(0, len(header) - 1))] = data.draw(st.sampled_from(["", "fx", "p9_x", "s0", "x", "d1_w", "joint"]))
        elif what == "drop row" and len(rows) > 1:
            rows.pop(data.draw(st.integers(0, len(rows) - 1)))
        elif what == "extra cell":
            rows[0].append("1")
        else:
            rows[0][0] = data.draw(st.text(max_size=20))
    path = tmp_path / "fuzz.csv"
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows([header, *rows])
    try:
        ur5.identify(path, parameters=list(ur5.joint_names))
    except StiffpinError as exc:
        assert "\n" not in str(exc) and str(exc)
