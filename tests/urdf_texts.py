"""URDF texts that several test files build robots from."""

from __future__ import annotations

from stiffpin.annotations import MAX_DOF

#: A three-joint spatial chain with a 6-D link spring ``flex`` on its base link: format it with the
#: joint springs' stiffness ``k`` and the link spring's ``s`` (tests/test_stiffness_edge_cases.py
#: spreads them over eighteen decades).
SPREAD_CHAIN = """<?xml version="1.0"?>
<robot name="spread">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.4 0.1 0.2" rpy="0.3 0.2 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 -0.2 0.1" rpy="-0.2 0.4 0.3"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="tj" type="fixed"><parent link="c"/><child link="tool"/><origin xyz="0.2 0.1 -0.1" rpy="0.1 0.2 0.3"/></joint>
  <stiffpin>
    <joint name="j1" stiffness="{k!r}"/><joint name="j2" stiffness="{k!r}"/><joint name="j3" stiffness="{k!r}"/>
    <spring name="flex" link="base"><origin xyz="0.1 0.05 0.02" rpy="0.2 0.1 0.4"/><stiffness diagonal="{s!r} {s!r} {s!r} {s!r} {s!r} {s!r}"/></spring>
    <endpoint frame="tool"/>
  </stiffpin>
</robot>
"""


def chain_urdf(n: int, links: int | None = None, moving: int | None = None) -> str:
    """A serial chain of ``n`` joints, the first ``moving`` of them revolute (about x, y, z in
    turn, every one sprung) and the rest fixed, each 1 cm on and turned a little (so the chain is
    not straight: a straight chain is rigid along itself); and ``links - n - 1`` loose links."""
    moving = min(n, MAX_DOF) if moving is None else moving
    parts = ['<robot name="chain">', '<link name="l0"/>']
    for i in range(1, n + 1):
        axis = ("1 0 0", "0 1 0", "0 0 1")[i % 3]
        origin = '<origin xyz="0.01 0 0" rpy="0.3 0.2 0.1"/>'
        if i <= moving:
            joint = f'<joint name="j{i}" type="revolute">{origin}<axis xyz="{axis}"/><limit effort="1" velocity="1" lower="-1" upper="1"/>'
        else:
            joint = f'<joint name="j{i}" type="fixed">{origin}'
        parts.append(f'<link name="l{i}"/>{joint}<parent link="l{i - 1}"/><child link="l{i}"/></joint>')
    parts += [f'<link name="extra{k}"/>' for k in range((links or n + 1) - n - 1)]
    springs = "".join(f'<joint name="j{i}" stiffness="1e3"/>' for i in range(1, moving + 1))
    parts.append(f'<stiffpin>{springs}<endpoint frame="l{n}"/></stiffpin></robot>')
    return "\n".join(parts)
