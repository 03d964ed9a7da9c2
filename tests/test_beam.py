"""The <beam> link spring: textbook cantilever compliance and the annotation element."""

import math

import numpy as np
import pytest

import stiffpin
from stiffpin.annotations import parse_annotations, parse_xml
from stiffpin.beam import Section, cantilever_compliance, cantilever_stiffness

E, G = 70e9, 26e9
SECTIONS = {
    "circle": Section.circle(0.04),
    "hollow_circle": Section.hollow_circle(0.08, 0.07),
    "rectangle": Section.rectangle(0.03, 0.05),
    "explicit": Section(1.2e-3, 3.0e-7, 8.0e-7, 2.5e-7),
}


@pytest.mark.parametrize("name", SECTIONS)
@pytest.mark.parametrize("length", [0.1, 0.45])
def test_tip_compliance_matches_the_textbook_cantilever(name, length):
    # Gere & Timoshenko, cantilever with a tip load: delta = P l^3/(3EI), slope P l^2/(2EI);
    # tip moment: slope M l/(EI), delta M l^2/(2EI); axial l/(EA); torsion l/(GJ).
    s, l = SECTIONS[name], length
    K = cantilever_stiffness(l, E, G, s)
    C = np.linalg.inv(K)

    def twist(wrench):
        return C @ np.asarray(wrench, float)

    rtol = 1e-10
    # axial force, torsion moment
    np.testing.assert_allclose(twist([1, 0, 0, 0, 0, 0])[0], l / (E * s.area), rtol=rtol)
    np.testing.assert_allclose(twist([0, 0, 0, 1, 0, 0])[3], l / (G * s.J), rtol=rtol)
    # bending in the x-y plane (about z, uses Iz): force along y, moment about z
    t = twist([0, 1, 0, 0, 0, 0])
    np.testing.assert_allclose([t[1], t[5]], [l**3 / (3 * E * s.Iz), l**2 / (2 * E * s.Iz)], rtol=rtol)
    t = twist([0, 0, 0, 0, 0, 1])
    np.testing.assert_allclose([t[5], t[1]], [l / (E * s.Iz), l**2 / (2 * E * s.Iz)], rtol=rtol)
    # bending in the x-z plane (about y, uses Iy): a +z force turns the tip about -y
    t = twist([0, 0, 1, 0, 0, 0])
    np.testing.assert_allclose([t[2], t[4]], [l**3 / (3 * E * s.Iy), -(l**2) / (2 * E * s.Iy)], rtol=rtol)
    t = twist([0, 0, 0, 0, 1, 0])
    np.testing.assert_allclose([t[4], t[2]], [l / (E * s.Iy), -(l**2) / (2 * E * s.Iy)], rtol=rtol)
    # and nothing else couples
    mask = np.ones((6, 6), bool)
    for i, j in [(0, 0), (3, 3), (1, 1), (5, 5), (1, 5), (5, 1), (2, 2), (4, 4), (2, 4), (4, 2)]:
        mask[i, j] = False
    assert np.all(np.abs(C[mask]) <= 1e-12 * np.abs(C).max())


@pytest.mark.parametrize("name", SECTIONS)
def test_closed_form_stiffness_is_the_inverse_of_the_compliance_and_spd(name):
    K = cantilever_stiffness(0.3, E, G, SECTIONS[name])
    C = cantilever_compliance(0.3, E, G, SECTIONS[name])
    np.testing.assert_allclose(K @ C, np.eye(6), atol=1e-9)
    np.testing.assert_array_equal(K, K.T)
    assert np.linalg.eigvalsh(K).min() > 0


def test_a_tip_force_along_the_beam_plane_moves_the_tip_like_a_cantilever_in_a_robot():
    # A one-link arm: a fixed base, a link holding a <beam> spring whose free end is the tool.
    l, d = 0.5, 0.03
    urdf = f"""<robot name="cantilever">
      <link name="base"/><link name="arm"/><link name="tool"/>
      <joint name="clamp" type="fixed"><parent link="base"/><child link="arm"/></joint>
      <joint name="tip" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="0 0 {l}"/></joint>
      <stiffpin>
        <spring name="arm_beam" link="arm">
          <origin xyz="0 0 {l}" rpy="0 {-math.pi / 2!r} 0"/>
          <beam length="{l}" E="{E}" G="{G}" section="circle" diameter="{d}"/>
        </spring>
        <endpoint frame="tool"/>
      </stiffpin></robot>"""
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cantilever.urdf"
        path.write_text(urdf)
        robot = stiffpin.load(path)
    I = math.pi * d**4 / 64
    result = robot.analyze(wrench=[10.0, 0, 0, 0, 0, 0])
    t = result.deflection()
    # the beam runs along world z; a force along x bends it: delta = F l^3 / (3 E I), slope F l^2/(2EI) about +y
    np.testing.assert_allclose(t[0], 10.0 * l**3 / (3 * E * I), rtol=1e-9)
    np.testing.assert_allclose(t[4], 10.0 * l**2 / (2 * E * I), rtol=1e-9)
    t = result.deflection([0, 0, 100.0, 0, 0, 0])
    np.testing.assert_allclose(t[2], 100.0 * l / (E * math.pi * d**2 / 4), rtol=1e-9)


def test_rectangle_second_moments_follow_width_along_y_and_height_along_z():
    s = Section.rectangle(0.02, 0.06)
    assert s.Iy == pytest.approx(0.02 * 0.06**3 / 12, rel=1e-12)
    assert s.Iz == pytest.approx(0.06 * 0.02**3 / 12, rel=1e-12)
    # Roark's torsion constant of a square: 0.1406 a^4 (table value 0.141 a^4)
    assert Section.rectangle(0.05, 0.05).J == pytest.approx(0.1406 * 0.05**4, rel=2e-3)


def _parse_beam(attrs: str):
    block = parse_xml(text=f'<stiffpin><spring name="s" link="l"><beam {attrs}/></spring></stiffpin>').getroot()
    return parse_annotations(block, "ann.xml", None).link_springs[0].stiffness


def test_beam_element_gives_the_library_matrix_and_accepts_poisson():
    K = _parse_beam('length="0.4" E="70e9" G="26e9" section="hollow_circle" outer_diameter="0.08" inner_diameter="0.07"')
    np.testing.assert_allclose(K, cantilever_stiffness(0.4, 70e9, 26e9, Section.hollow_circle(0.08, 0.07)), rtol=1e-12)
    K = _parse_beam('length="0.4" E="200e9" poisson="0.3" section="rectangle" width="0.02" height="0.03"')
    np.testing.assert_allclose(K, cantilever_stiffness(0.4, 200e9, 200e9 / 2.6, Section.rectangle(0.02, 0.03)), rtol=1e-12)
    K = _parse_beam('length="1" E="1e9" G="4e8" section="explicit" A="1e-3" Iy="2e-7" Iz="3e-7" J="4e-7"')
    np.testing.assert_allclose(K, cantilever_stiffness(1.0, 1e9, 4e8, Section(1e-3, 2e-7, 3e-7, 4e-7)), rtol=1e-12)


@pytest.mark.parametrize(
    "attrs, message",
    [
        ('length="0.4" E="70e9" G="26e9" section="triangle" side="1"', "section='triangle' is unknown"),
        ('length="0.4" E="70e9" G="26e9"', "missing section="),
        ('E="70e9" G="26e9" section="circle" diameter="0.02"', "missing attribute length="),
        ('length="-1" E="70e9" G="26e9" section="circle" diameter="0.02"', "must be a positive"),
        ('length="0.4" E="70e9" section="circle" diameter="0.02"', "exactly one of G="),
        ('length="0.4" E="70e9" G="26e9" poisson="0.3" section="circle" diameter="0.02"', "exactly one of G="),
        ('length="0.4" E="70e9" G="26e9" section="circle" diameter="0.02" width="3"', "unexpected attribute(s) width"),
        ('length="0.4" E="70e9" G="26e9" section="hollow_circle" outer_diameter="0.02" inner_diameter="0.03"', "inner_diameter"),
        ('length="0.4" E="abc" G="26e9" section="circle" diameter="0.02"', "is not a number"),
        ('length="400" E="70e9" G="26e9" section="circle" diameter="2e-6"', "check the units"),
    ],
)
def test_bad_beam_attributes_give_an_annotation_error_naming_the_element(attrs, message):
    with pytest.raises(stiffpin.AnnotationError) as info:
        _parse_beam(attrs)
    assert message in str(info.value)
    assert "<beam>" in str(info.value) and "ann.xml" in str(info.value)


def test_a_spring_with_both_beam_and_stiffness_is_refused():
    block = parse_xml(
        text='<stiffpin><spring name="s" link="l"><stiffness diagonal="1 1 1 1 1 1"/>'
        '<beam length="1" E="1" G="1" section="circle" diameter="1"/></spring></stiffpin>'
    ).getroot()
    with pytest.raises(stiffpin.AnnotationError, match="needs exactly one of .*<beam>"):
        parse_annotations(block, "ann.xml", None)
