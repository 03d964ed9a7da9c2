"""What a URDF holds before (and after) it is annotated: its tree, movable joints, frames, chains.

:func:`inspect_urdf` reads any URDF (a file, ``erd:NAME``, or an annotation file naming its
robot), annotated or not, with lxml and the URDF checks of :mod:`stiffpin.annotations`; no
Pinocchio model is built, so a URDF that has no ``<stiffpin>`` block yet can be explored.
:func:`annotation_template` writes the first annotation file for it (``stiffpin init``).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from stiffpin.annotations import MOVING_JOINT_TYPES, UrdfTree, find_block, parse_annotations, parse_xml
from stiffpin.exceptions import AnnotationError, ConfigurationError, NameNotFound
from stiffpin.sources import ERD_PREFIX, locate, resolve_urdf
from stiffpin.spatial import transform_from_xyz_rpy

#: Words that mark a link as a tool frame, best first: the endpoint guess prefers them.
TOOL_WORDS = ("tcp", "tool", "end_effector", "ee", "flange", "hand")


#: The coordinates of q each URDF joint type takes in Pinocchio: a continuous joint is (cos, sin)
#: of its angle, a floating one a position and a unit quaternion, a planar one x, y, (cos, sin).
Q_COORDINATES = {"revolute": ("q",), "prismatic": ("q",), "continuous": ("cos", "sin"), "fixed": (),
                 "floating": ("x", "y", "z", "qx", "qy", "qz", "qw"), "planar": ("x", "y", "cos", "sin")}


@dataclass(frozen=True)
class JointInfo:
    """One URDF joint.

    origin: array, shape (4, 4), the child link's frame in the parent link's frame [m].
    axis: array, shape (3,), unit, in the joint's (child's) frame; None for fixed and floating joints.
    lower, upper: the limits [rad or m], None when the URDF gives none (continuous joints).
    role: for an annotated file, ``"spring"``, ``"passive"`` or ``"rigid"``; None otherwise.
    stiffness: the spring's stiffness [N·m/rad or N/m] when ``role == "spring"``.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray | None
    lower: float | None
    upper: float | None
    effort: float | None
    velocity: float | None
    mimic: str | None
    line: int | None
    role: str | None = None
    stiffness: float | None = None

    @property
    def movable(self) -> bool:
        return self.type in MOVING_JOINT_TYPES

    @property
    def unit(self) -> str:
        """The unit of the joint's coordinate: ``"m"`` (prismatic) or ``"rad"``."""
        return "m" if self.type == "prismatic" else "rad"

    @property
    def stiffness_unit(self) -> str:
        return "N/m" if self.type == "prismatic" else "N·m/rad"

    def as_dict(self) -> dict:
        return {
            "name": self.name, "type": self.type, "parent": self.parent, "child": self.child, "movable": self.movable,
            "xyz": self.origin[:3, 3].tolist(), "axis": None if self.axis is None else self.axis.tolist(),
            "lower": self.lower, "upper": self.upper, "effort": self.effort, "velocity": self.velocity, "mimic": self.mimic,
            "role": self.role, "stiffness": self.stiffness, "line": self.line,
        }


@dataclass(frozen=True)
class LinkInfo:
    """One URDF link (a frame stiffpin can analyze).

    position: array, shape (3,), its origin in the world at the neutral configuration [m].
    depth: the joints between the root and this link.
    moving_joints: the movable joints between the root and this link, root first.
    """

    name: str
    parent_joint: str | None
    child_joints: tuple[str, ...]
    position: np.ndarray
    depth: int
    moving_joints: tuple[str, ...]
    has_visual: bool
    line: int | None

    @property
    def leaf(self) -> bool:
        return not self.child_joints

    def as_dict(self) -> dict:
        return {"name": self.name, "parent_joint": self.parent_joint, "children": list(self.child_joints), "position": self.position.tolist(),
                "leaf": self.leaf, "moving_joints": list(self.moving_joints), "has_visual": self.has_visual, "line": self.line}


@dataclass(frozen=True)
class UrdfSummary:
    """A URDF's tree and, for an annotated file, what each joint is.

    source: what the user passed (``erd:ur5``, a path). urdf: the URDF file read.
    annotations: the file the annotations came from, or None for an unannotated URDF.
    links, joints: in file order; ``root`` is the link no joint moves.
    endpoint, platform_legs, link_springs: what the annotations declare (empty when none).
    """

    source: str
    urdf: str
    robot: str
    root: str
    links: tuple[LinkInfo, ...]
    joints: tuple[JointInfo, ...]
    annotations: str | None = None
    endpoint: str | None = None
    platform_legs: tuple[str, ...] = ()
    link_springs: tuple[tuple[str, str], ...] = ()
    #: ((joint, value [rad or m]), ...): the annotations' ``<reference>`` (None: none given).
    reference: tuple | None = None
    _by_name: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def annotated(self) -> bool:
        return self.annotations is not None

    @property
    def movable_joints(self) -> tuple[JointInfo, ...]:
        return tuple(j for j in self.joints if j.movable)

    @property
    def q_order(self) -> tuple[tuple[str, tuple[str, ...]], ...]:
        """((joint, coordinate names), ...): Pinocchio's configuration q, joint by joint, with
        the coordinates of each (:data:`Q_COORDINATES`); a floating root takes seven (``robot.nq``
        counts them, issue 27).
        """
        return tuple((j.name, Q_COORDINATES[j.type]) for j in self.joints if Q_COORDINATES.get(j.type))

    @property
    def leaves(self) -> tuple[LinkInfo, ...]:
        return tuple(link for link in self.links if link.leaf)

    def link(self, name: str) -> LinkInfo:
        for link in self.links:
            if link.name == name:
                return link
        raise NameNotFound("link", name, [link.name for link in self.links], where=self.urdf)

    def joint(self, name: str) -> JointInfo:
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise NameNotFound("joint", name, [j.name for j in self.joints], where=self.urdf)

    def chains(self) -> dict[str, tuple[str, ...]]:
        """{leaf link: its movable joints from the root}: the serial chains of the tree."""
        return {leaf.name: leaf.moving_joints for leaf in self.leaves if leaf.moving_joints}

    def guess_endpoint(self) -> tuple[str | None, str]:
        """The frame most likely to be the tool, and why: a leaf named like a tool (tcp, tool,
        end_effector, ee, flange, hand, in that order), else the leaf with the most movable joints
        from the root (then the deepest).

        Returns
        -------
        (link name or None when no leaf is moved by a joint, a sentence saying how it was chosen).
        """
        leaves = [leaf for leaf in self.leaves if leaf.moving_joints]
        if not leaves:
            return None, "no link is moved by a joint"

        def tool_rank(name: str) -> int:
            for i, word in enumerate(TOOL_WORDS):
                if re.search(rf"(^|[_\-.]){word}(\d*)($|[_\-.])", name.lower()):
                    return i
            return len(TOOL_WORDS)

        most = max(len(leaf.moving_joints) for leaf in leaves)
        # A tool-like leaf counts only if it ends one of the longest chains or close to it
        # (a gripper's fingers add a joint past the hand's tcp).
        candidates = [leaf for leaf in leaves if len(leaf.moving_joints) >= most - 1]
        best = min(candidates, key=lambda leaf: (tool_rank(leaf.name), -len(leaf.moving_joints), -leaf.depth, self.links.index(leaf)))
        others = [leaf.name for leaf in leaves if leaf is not best]
        named = tool_rank(best.name) < len(TOOL_WORDS)
        how = "named like a tool frame" if named else "the leaf with the most movable joints from the base"
        reason = f"{best.name}: {how}, {len(best.moving_joints)} movable joints from {self.root}"
        if others:
            reason += f"; other leaves: {', '.join(others)}"
        return best.name, reason

    def as_dict(self) -> dict:
        endpoint, reason = (self.endpoint, "declared") if self.endpoint else self.guess_endpoint()
        return {
            "source": self.source, "urdf": self.urdf, "robot": self.robot, "root": self.root, "annotations": self.annotations,
            "links": [link.as_dict() for link in self.links], "joints": [j.as_dict() for j in self.joints],
            "movable_joints": [j.name for j in self.movable_joints], "frames": {link.name: link.position.tolist() for link in self.links},
            "chains": {k: list(v) for k, v in self.chains().items()}, "endpoint": endpoint, "endpoint_reason": reason,
            "platform_legs": list(self.platform_legs), "link_springs": [{"name": n, "link": k} for n, k in self.link_springs],
            "reference": None if self.reference is None else dict(self.reference),
        }


def _float_attr(element, attr: str) -> float | None:
    if element is None or element.get(attr) is None:
        return None
    value = float(element.get(attr))  # checked by UrdfTree.from_xml
    return value if math.isfinite(value) else None


def _origin(element) -> np.ndarray:
    """The 4x4 of a URDF ``<origin xyz= rpy=>`` (already checked by ``UrdfTree.from_xml``)."""
    if element is None:
        return np.eye(4)

    def values(attr: str) -> list[float]:
        return [float(v) for v in (element.get(attr) or "0 0 0").replace(",", " ").split()]

    return transform_from_xyz_rpy(values("xyz"), values("rpy"))


def _read(source: str | Path, annotations: str | Path | None):
    """(label, URDF path, annotation file or None) for what the user passed."""
    text = str(source)
    if text.startswith(ERD_PREFIX) and annotations is None:
        return text, resolve_urdf(text), None
    found = locate(source, annotations)
    return found.label, found.urdf, found.annotations


def inspect_urdf(source: str | Path, annotations: str | Path | None = None) -> UrdfSummary:
    """Read a URDF's tree, annotated or not.

    Parameters
    ----------
    source: a URDF file (with or without a ``<stiffpin>`` block), ``erd:NAME`` for a stock robot
        of example-robot-data, or an annotation file whose ``<stiffpin robot=...>`` names its robot.
    annotations: a separate annotation file applied to ``source``.

    Returns
    -------
    :class:`UrdfSummary`.

    Raises
    ------
    AnnotationError: for a malformed URDF or annotation block (file, line, element).
    """
    label, urdf_path, ann_path = _read(source, annotations)
    tree = parse_xml(str(urdf_path))
    urdf = UrdfTree.from_xml(tree, str(urdf_path))
    root_el = tree.getroot()
    block, block_path = (None, None)
    if ann_path is not None:
        block, block_path = parse_xml(str(ann_path)).getroot(), str(ann_path)
        if block.tag != "stiffpin":
            raise AnnotationError(block_path, f"<{block.tag}>", block.sourceline, "an annotation file's root element must be <stiffpin>")
    else:
        block = find_block(tree)
        block_path = str(urdf_path) if block is not None else None
    ann = parse_annotations(block, block_path, urdf) if block is not None else None
    roles = {}
    if ann is not None:
        roles.update({s.name: ("spring", s.stiffness) for s in ann.joint_springs})
        roles.update({p.name: ("passive", None) for p in ann.passive_joints})

    joints = []
    for el in root_el.findall("joint"):
        name, jtype = el.get("name"), el.get("type")
        axis_el, limit, mimic = el.find("axis"), el.find("limit"), el.find("mimic")
        axis = None
        if jtype in MOVING_JOINT_TYPES or jtype == "planar":
            raw = [float(v) for v in axis_el.get("xyz").split()] if axis_el is not None and axis_el.get("xyz") else [1.0, 0.0, 0.0]
            axis = np.array(raw) / np.linalg.norm(raw)
        role, stiffness = roles.get(name, ("rigid" if ann is not None else None, None))
        lower, upper = (None, None) if jtype == "continuous" else (_float_attr(limit, "lower"), _float_attr(limit, "upper"))
        joints.append(JointInfo(
            name=name, type=jtype, parent=urdf.joint_parent[name], child=urdf.joint_child[name],
            origin=_origin(el.find("origin")), axis=axis, lower=lower, upper=upper,
            effort=_float_attr(limit, "effort"), velocity=_float_attr(limit, "velocity"),
            mimic=None if mimic is None else mimic.get("joint"), line=el.sourceline, role=role, stiffness=stiffness,
        ))
    by_child = {j.child: j for j in joints}
    children: dict[str, list[str]] = {name: [] for name in urdf.links}
    for j in joints:
        children[j.parent].append(j.name)
    roots = [name for name in urdf.links if name not in by_child]
    if len(roots) != 1:
        raise AnnotationError(str(urdf_path), "<robot>", root_el.sourceline,
                              f"a URDF is a tree with one root link; found {len(roots)} links no joint moves ({', '.join(roots) or 'none: a loop'})")
    links = []
    visuals = {el.get("name"): el.find("visual") is not None for el in root_el.findall("link")}
    for name in urdf.links:
        T, depth, moving, link, seen = np.eye(4), 0, [], name, set()
        while link in by_child and link not in seen:
            seen.add(link)
            j = by_child[link]
            T = j.origin @ T
            depth += 1
            if j.movable:
                moving.append(j.name)
            link = j.parent
        if link in seen:
            raise AnnotationError(str(urdf_path), f'<link name="{name}">', urdf.lines.get(("link", name)), "the joints form a loop; a URDF is a tree")
        links.append(LinkInfo(name, by_child[name].name if name in by_child else None, tuple(children[name]), T[:3, 3].copy(), depth,
                              tuple(moving[::-1]), visuals.get(name, False), urdf.lines.get(("link", name))))
    return UrdfSummary(
        source=label, urdf=str(urdf_path), robot=root_el.get("name"), root=roots[0], links=tuple(links), joints=tuple(joints),
        annotations=None if ann is None else ann.source, endpoint=None if ann is None else ann.endpoint,
        platform_legs=() if ann is None or ann.platform is None else ann.platform.legs,
        link_springs=() if ann is None else tuple((s.name, s.link) for s in ann.link_springs),
        reference=None if ann is None or ann.reference is None else ann.reference.values,
    )


# -- the first annotation file -----------------------------------------------------------------

#: What a joint line to fill holds in place of a number.
FILL = "FILL"


@dataclass(frozen=True)
class Template:
    """An annotation file written by :func:`annotation_template`.

    text: the file's XML. endpoint: the endpoint frame written. endpoint_note: how it was chosen.
    to_fill: the joints whose stiffness is left to fill (their lines are commented).
    reference: {joint: value [rad or m]} of the ``<reference>`` written; reference_note: how it
        was chosen.
    """

    text: str
    endpoint: str | None
    endpoint_note: str
    to_fill: tuple[str, ...]
    reference: dict = field(default_factory=dict)
    reference_note: str = ""


#: The fraction of its range at which :func:`generic_reference` puts each joint, in turn: spread
#: inside the limits, off their middle and ends, and no two joints alike (golden-ratio steps),
#: so no joint sits at the round values (0, ±π/2) where arms and legs are singular.
GENERIC_FRACTIONS = tuple(0.3 + 0.4 * ((0.5 + 0.6180339887 * (i + 1)) % 1.0) for i in range(64))


def generic_reference(joints) -> dict:
    """A generic configuration inside the limits: {joint name: value [rad or m]} for each
    movable joint of ``joints`` (:class:`JointInfo`), at :data:`GENERIC_FRACTIONS` of its range
    (an unlimited angle's range taken as [-1.5, 1.5] rad), rounded to 4 decimals.
    """
    out = {}
    for i, j in enumerate(joints):
        lo, hi = (j.lower, j.upper) if j.lower is not None and j.upper is not None and j.upper > j.lower else (-1.5, 1.5)
        lo, hi = max(lo, -2.5), min(hi, 2.5)  # a wide range (a ±2π wrist): a turn-sized value is not needed
        out[j.name] = round(lo + GENERIC_FRACTIONS[i % len(GENERIC_FRACTIONS)] * (hi - lo), 4)
    return out


def _robot_reference(summary: UrdfSummary, out: Path | None) -> str:
    """What ``<stiffpin robot=...>`` says: ``erd:NAME``, or the URDF relative to the output's folder."""
    if summary.source.startswith(ERD_PREFIX):
        return summary.source
    folder = Path.cwd() if out is None else out.resolve().parent
    return os.path.relpath(Path(summary.urdf).resolve(), folder)


def _number(value: float) -> str:
    return f"{value:.6g}"


def annotation_template(summary: UrdfSummary, *, joint_stiffness: float | dict | None = None, passive=(), endpoint: str | None = None,
                        out: str | Path | None = None, reference: dict | None = None) -> Template:
    """The text of a first annotation file for a URDF.

    Every movable joint gets a line: ``stiffness=`` where one was given, ``passive="true"`` for the
    joints in ``passive``, else a commented line ``<!-- <joint name=... stiffness="FILL"/> -->`` to
    uncomment and fill. Joints off the chain to the endpoint are commented (rigid) unless named.
    The file names its robot (``robot=``), so it stands alone: ``stiffpin check FILE``.

    Parameters
    ----------
    summary: from :func:`inspect_urdf`.
    joint_stiffness: one stiffness [N·m/rad or N/m] for every movable joint on the endpoint's
        chain, or a mapping {joint: stiffness}.
    passive: names of passive joints.
    endpoint: the endpoint frame (default: :meth:`UrdfSummary.guess_endpoint`).
    out: where the file will be written (``robot=`` is relative to its folder; default the
        current directory).
    reference: {joint: value [rad or m]} for the ``<reference>`` (the configuration poses'
        working modes are read at; joints not named at zero); default
        :func:`generic_reference` of the joints on the endpoint's chain.

    Raises
    ------
    NameNotFound: for a joint or frame the URDF does not have.
    ConfigurationError: for a stiffness that is not a positive finite number, a joint given
        both a stiffness and passive, or a reference value outside its joint's limits.
    """
    movable = {j.name: j for j in summary.movable_joints}
    passive = tuple(passive or ())
    for name in passive:
        if name not in movable:
            raise NameNotFound("movable joint", name, movable, where=summary.urdf)
    if isinstance(joint_stiffness, dict):
        per_joint = dict(joint_stiffness)
        default = None
    else:
        per_joint, default = {}, joint_stiffness
    for name, value in [*per_joint.items(), *([("--joint-stiffness", default)] if default is not None else [])]:
        if name != "--joint-stiffness" and name not in movable:
            raise NameNotFound("movable joint", name, movable, where=summary.urdf)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ConfigurationError(f"joint stiffness {name}: {value!r} is not a positive number [N·m/rad or N/m]")
        if name in passive:
            raise ConfigurationError(f"joint {name!r} is given both a stiffness and passive; choose one")
    if endpoint is not None:
        summary.link(endpoint)  # raises NameNotFound with the links
        note = f"{endpoint}: given"
    else:
        endpoint, note = summary.guess_endpoint()
    on_chain = set(summary.link(endpoint).moving_joints) if endpoint else set(movable)
    if reference is None:
        reference = generic_reference([j for name, j in movable.items() if name in on_chain])
        reference_note = "a generic configuration inside the limits (poses' working modes are read there): change it to your robot's own"
    else:
        reference = {name: float(value) for name, value in reference.items()}
        for name, value in reference.items():
            if name not in movable:
                raise NameNotFound("movable joint", name, movable, where=summary.urdf)
            j = movable[name]
            if not math.isfinite(value) or (j.lower is not None and j.upper is not None and not j.lower <= value <= j.upper):
                raise ConfigurationError(f"--q {name}={value!r} is outside the joint's limits [{_number(j.lower)}, {_number(j.upper)}] {j.unit}; "
                                         "give a value within them")
        reference_note = "the configuration given (--q)"
    out_path = None if out is None else Path(out)
    lines = [
        '<?xml version="1.0"?>',
        f"<!-- stiffpin annotations for the robot {_comment_safe(repr(summary.robot))} ({_comment_safe(summary.source)}), written by 'stiffpin init'.",
        "     A joint line with stiffness=\"FILL\" is commented: uncomment it and give its stiffness",
        "     [N·m/rad revolute, N/m prismatic], or write passive=\"true\"; a joint left out is rigid.",
        "     Then: stiffpin check THIS_FILE, and stiffpin analyze THIS_FILE with the joint values. -->",
        f'<stiffpin version="1" robot={_attribute(_robot_reference(summary, out_path))}>',
    ]
    to_fill = []
    width = max((len(n) for n in movable), default=0)
    for name, j in movable.items():
        limits = "" if j.lower is None else f", limits {_number(j.lower)} to {_number(j.upper)} {j.unit}"
        axis = "" if j.axis is None else f", axis ({', '.join(_number(v + 0.0) for v in np.round(j.axis, 6))})"
        comment = f"{j.type}{axis}{limits}; [{j.stiffness_unit}]"
        if name not in on_chain:
            comment += f"; not on the chain to {endpoint}"
        comment = f"<!-- {_comment_safe(comment)} -->"
        pad = " " * (width - len(name))
        if name in passive:
            lines.append(f'  <joint name={_attribute(name)} passive="true"/>{pad}   {comment}')
        elif name in per_joint or (default is not None and name in on_chain):
            lines.append(f'  <joint name={_attribute(name)} stiffness="{_number(per_joint.get(name, default))}"/>{pad} {comment}')
        else:
            to_fill.append(name)
            lines.append(f'  <!-- <joint name={_attribute(name, in_comment=True)} stiffness="{FILL}"/> -->{pad} {comment}')
    for spring_name, link in summary.link_springs:
        lines.append(f"  <!-- the source declares a link spring {_comment_safe(repr(spring_name))} in {_comment_safe(repr(link))}; add it here if wanted -->")
    if endpoint:
        lines.append(f'  <endpoint frame={_attribute(endpoint)}/>  <!-- {_comment_safe(note)} -->')
    else:
        lines.append(f"  <!-- <endpoint frame=\"LINK\"/> {_comment_safe(note)} -->")
    lines.append(f"  <reference>  <!-- {_comment_safe(reference_note)}; joints not named at zero -->")
    for name, value in reference.items():
        lines.append(f'    <joint name={_attribute(name)} value="{_number(value)}"/>')
    lines.append("  </reference>")
    lines.append("</stiffpin>")
    return Template("\n".join(lines) + "\n", endpoint, note, tuple(to_fill), reference, reference_note)


def _comment_safe(text: str) -> str:
    """XML comments may not hold ``--`` (so neither can they end early with ``-->``)."""
    while "--" in text:
        text = text.replace("--", "-")
    return text


def _attribute(value: str, in_comment: bool = False) -> str:
    """``value`` as a quoted XML attribute value, every ``&``, ``<``, ``>`` and quote escaped: a
    name is data, never markup (issue 27). ``in_comment``: for a line written inside a comment,
    where ``--`` may not appear, a ``-`` after another is written ``&#45;``, which the comment
    keeps as text and the attribute reads back as ``-`` once the line is uncommented.
    """
    quoted = quoteattr(value)
    return re.sub(r"(?<=-)-", "&#45;", quoted) if in_comment else quoted


def has_annotations(source: str | Path, annotations: str | Path | None = None) -> bool:
    """Whether ``source`` (with ``annotations``) carries a ``<stiffpin>`` block."""
    label, urdf_path, ann_path = _read(source, annotations)
    return ann_path is not None or find_block(parse_xml(str(urdf_path))) is not None
