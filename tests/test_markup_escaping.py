"""Names from a URDF are data, never markup, in what stiffpin writes (issue 27, item 3).

``stiffpin init`` wrote joint names unescaped into XML comments and attributes: a joint named
``x" stiffness="FILL"/> --><joint name="shoulder" passive="true"/><!-- <joint name="y`` made
``check`` accept an injected passive joint; a name holding ``--`` made a malformed file. The
viewer's page embedded the names in a script element, where ``<!--`` swallowed the page's script
(a panel with no sliders, no message).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from lxml import etree

import stiffpin
from stiffpin.cli import main
from stiffpin.inspect import annotation_template, inspect_urdf
from stiffpin.viz.panel import page

INJECTION = 'x" stiffness="FILL"/> --><joint name="shoulder" passive="true"/><!-- <joint name="y'
NAMES = [INJECTION, "a<!--b", "c--d", "e-", "f&g'h", "shoulder"]


def urdf_with_joints(names) -> str:
    """A chain of revolute joints named ``names`` (each escaped as XML requires), about z then y."""
    parts = ['<robot name="evil --> robot"><link name="l0"/>']
    for i, name in enumerate(names, start=1):
        axis = "0 0 1" if i % 2 else "0 1 0"
        parts.append(f'<link name="l{i}"/><joint name={_attr(name)} type="revolute"><parent link="l{i - 1}"/>'
                     f'<child link="l{i}"/><origin xyz="0.3 0 0"/><axis xyz="{axis}"/>'
                     '<limit effort="1" velocity="1" lower="-2" upper="2"/></joint>')
    return "".join(parts) + "</robot>"


def _attr(value: str) -> str:
    from xml.sax.saxutils import quoteattr

    return quoteattr(value)


def uncommented(text: str) -> str:
    """The template with every ``<!-- <joint .../> -->`` line uncommented, as a user fills it."""
    return re.sub(r'<!-- (<joint name=.*? stiffness=)"FILL"(/>) -->', r'\1"1e3"\2', text)


def test_init_writes_names_as_data_whatever_they_hold(tmp_path):
    urdf = tmp_path / "evil.urdf"
    urdf.write_text(urdf_with_joints(NAMES))
    template = annotation_template(inspect_urdf(urdf), out=tmp_path / "evil.xml")
    root = etree.fromstring(template.text.encode())  # well formed, whatever the names
    assert root.findall("joint") == []  # every line to fill is commented: nothing injected
    assert set(root.attrib) == {"version", "robot"}
    assert template.to_fill == tuple(NAMES)
    filled = etree.fromstring(uncommented(template.text).encode())
    assert [(j.get("name"), j.get("stiffness"), j.get("passive")) for j in filled.findall("joint")] == [(n, "1e3", None) for n in NAMES]


def test_init_with_stiffness_writes_names_exactly_and_check_reads_them(tmp_path, capsys):
    urdf = tmp_path / "evil.urdf"
    urdf.write_text(urdf_with_joints(NAMES))
    out = tmp_path / "evil.xml"
    assert main(["init", str(urdf), "--joint-stiffness", "2e3", "--passive", "c--d", "-o", str(out)]) == 0
    capsys.readouterr()
    robot = stiffpin.load(out)
    assert {s.name: s.stiffness for s in robot.annotations.joint_springs} == {n: 2e3 for n in NAMES if n != "c--d"}
    assert [p.name for p in robot.annotations.passive_joints] == ["c--d"]


def test_the_panel_page_keeps_its_script_whatever_the_names_hold():
    spec = {"title": "t<!--", "meshcat_url": "http://127.0.0.1:7000/static/", "sliders": {"q": [{"name": n} for n in NAMES]},
            "groups": ["robot"], "group_labels": {"robot": "robot <!-- <script>"}, "pose_coordinates": [],
            "state": {"version": 1}, "readout": None, "pushed": 0}
    html = page(spec)
    start = html.index('<script type="application/json" id="spec">') + len('<script type="application/json" id="spec">')
    data = html[start : html.index("</script>", start)]
    assert "<" not in data and ">" not in data  # nothing the HTML parser reads as markup or an escape
    assert json.loads(data) == spec
    assert html.count("<script") == 2


def test_a_robot_whose_names_hold_comment_markup_loads(tmp_path):
    urdf = tmp_path / "evil.urdf"
    urdf.write_text(urdf_with_joints(NAMES))
    out = tmp_path / "evil.xml"
    assert main(["init", str(urdf), "--joint-stiffness", "2e3", "-o", str(out)]) == 0
    robot = stiffpin.load(out)
    assert Path(robot.path).name == "evil.urdf"
    assert [robot.model.names[j] for j in range(1, robot.model.njoints)] == NAMES


@pytest.mark.browser
@pytest.mark.slow
def test_the_panel_of_a_robot_whose_names_hold_comment_markup_has_its_sliders(browser):
    """Chromium: joint names holding ``<!--`` and ``<script>`` (the script element's escapes)
    swallowed the page's script; every slider is there, named as in the URDF."""
    from stiffpin import viz

    names = ["a<!--<script>", "b</script><!--"]
    text = urdf_with_joints(names).replace("</robot>", "<stiffpin>" + "".join(f"<joint name={_attr(n)} stiffness=\"1e3\"/>" for n in names)
                                           + '<spring name="s" link="l1"><stiffness diagonal="1e6 1e6 1e6 1e4 1e4 1e4"/></spring>'
                                           + '<endpoint frame="l2"/></stiffpin></robot>')
    robot = stiffpin.load(text)
    with viz.show(robot, {names[0]: 0.2, names[1]: -0.3}) as handle:
        context = browser.new_context()
        try:
            page = context.new_page()
            page.goto(handle.page_url)
            page.wait_for_function("() => document.body.dataset.busy === 'false' && document.getElementById('rank').textContent !== ''")
            assert page.locator("input[type=range]").count() == 2
            shown = [page.get_attribute(f"#s-q-{i}", "data-name") for i in range(2)]
            assert shown == names
        finally:
            context.close()
