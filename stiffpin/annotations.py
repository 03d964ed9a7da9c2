"""The ``<stiffpin>`` annotation format, version 1: parsing and validation.

A URDF's ``<robot>`` may hold a ``<stiffpin>`` block, or the same block may stand alone as the
root of a separate file applied to a URDF that has none::

    <stiffpin version="1">
      <joint name="shoulder" stiffness="3.0e5"/>   <!-- 1-D spring [N·m/rad] or [N/m] -->
      <joint name="wrist_a" passive="true"/>       <!-- passive joint, zero stiffness -->
      <spring name="forearm_flex" link="forearm">  <!-- 6-D virtual spring in a link -->
        <origin xyz="0 0 0.25" rpy="0 0 0"/>       <!-- spring frame in the link frame -->
        <stiffness matrix="36 values"/>            <!-- or diagonal=, <compliance .../>, <beam .../> -->
      </spring>
      <endpoint frame="tool0"/>
      <platform name="platform"> <leg tip="leg1_tip"/> ... </platform>
      <reference> <joint name="elbow" value="1.2"/> ... </reference>  <!-- poses' reference configuration -->
    </stiffpin>

Every joint not named is rigid. Errors are :class:`~stiffpin.exceptions.AnnotationError` naming
the file, the line and the element.

The module is longer than most (about 570 lines) because every check of the format, including
its size limits (:data:`MAX_FILE_BYTES`, :data:`MAX_JOINTS`, :data:`MAX_DOF`), sits here beside
the element it checks, so that the format is read in one place.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from lxml import etree

from stiffpin.beam import beam_source
from stiffpin.exceptions import AnnotationError, LimitError
from stiffpin.io import MAX_FILE_BYTES, read_limited  # noqa: F401 (MAX_FILE_BYTES: the format's limits are read here)
from stiffpin.spatial import MAX_LENGTH, transform_from_xyz_rpy

FORMAT_VERSION = "1"
MOVING_JOINT_TYPES = ("revolute", "continuous", "prismatic")
#: Stiffness and compliance values stiffpin accepts [SI], checked on what reaches the engine (a
#: joint's value; a 6-D spring's eigenvalues after conversion from a beam or a compliance): within
#: it a spring's inverse and the products of eq. (2) stay far from float64 overflow and underflow,
#: and every result is computed from the factored compliance J_theta L, whose accuracy does not
#: depend on the springs' spread (measured accuracy at its ends: docs/guarantees.md).
STIFFNESS_RANGE = (1e-100, 1e100)
#: Shortest joint axis accepted (its length in ``<axis xyz=>``): stiffpin normalises axes itself
#: before Pinocchio reads them, and refuses shorter ones, whose direction is round-off.
MIN_AXIS_NORM = 1e-6
#: Largest ratio of a 6-D spring's extreme eigenvalues: beyond it its inverse loses every digit.
MAX_SPRING_CONDITION = 1e14
#: Most ``<joint>`` elements in a URDF (example-robot-data's largest, tiago_dual, has under 220).
#: Pinocchio 4.1's URDF loader recurses once per joint along a chain and overflows its stack (a
#: segfault, no message) between 3600 and 3800 joints on an 8 MiB stack, and between 700 and 1000
#: in a thread with a 2 MiB stack; 500 loads in both (tests/test_size_limits.py).
MAX_JOINTS = 500
#: Most ``<link>`` elements in a URDF (a tree of MAX_JOINTS joints has one link more).
MAX_LINKS = MAX_JOINTS + 1
#: Most degrees of freedom of the compliant model: moving joints (1 each; floating 6, planar 3)
#: plus 6 per link spring. Pinocchio 4.1's ``Data`` holds tensors of nv x nv x nv (second-order
#: derivatives), made once per thread for the compliant model and for each chain: measured on a
#: chain of nv revolute joints (scripts/bench_limits.py), one Data takes 75 MB at nv = 128, 545 MB
#: at 256, 1 GB at 320; loading and a first stiffness peak at 0.40 GB and 0.5 s at 128, 1.18 GB
#: and 1.3 s at 256, 2.16 GB and 2.8 s at 320. 256 lets ordinary compliant models load (a Gough
#: platform with beam legs has 144 to 147) and keeps a process near 1 GB.
MAX_DOF = 256
#: Degrees of freedom of each URDF joint type.
JOINT_DOF = {"revolute": 1, "continuous": 1, "prismatic": 1, "fixed": 0, "floating": 6, "planar": 3}


@dataclass(frozen=True)
class JointSpring:
    """A 1-D spring along an actuated joint's axis.

    stiffness: [N·m/rad] for a revolute joint, [N/m] for a prismatic one.
    """

    name: str
    stiffness: float
    line: int | None = None


@dataclass(frozen=True)
class PassiveJoint:
    """A joint with zero stiffness."""

    name: str
    line: int | None = None


@dataclass(frozen=True)
class LinkSpring:
    """A 6-D virtual spring located in a link.

    origin: array, shape (4, 4), the spring frame in the link frame [m].
    stiffness: array, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad], in the spring frame's axes,
        order (tx, ty, tz, rx, ry, rz), symmetric positive definite.
    """

    name: str
    link: str
    origin: np.ndarray
    stiffness: np.ndarray
    line: int | None = None


@dataclass(frozen=True)
class Platform:
    """The closure of a parallel robot: the tip links of its legs meet at the platform frame."""

    name: str
    legs: tuple[str, ...]
    line: int | None = None
    #: ((tip, mode), ...): the working modes ``<leg mode="...">`` asks for (docs/parallel.md).
    modes: tuple = ()


@dataclass(frozen=True)
class Reference:
    """The reference configuration of poses (``<reference>``): where the working modes are read.

    values: ((joint name, value [rad or m]), ...); joints not named are at zero.
    """

    values: tuple = ()
    line: int | None = None


@dataclass(frozen=True)
class Annotations:
    """A parsed and validated ``<stiffpin>`` block."""

    source: str
    joint_springs: tuple[JointSpring, ...] = ()
    passive_joints: tuple[PassiveJoint, ...] = ()
    link_springs: tuple[LinkSpring, ...] = ()
    endpoint: str | None = None
    platform: Platform | None = None
    robot: str | None = None
    reference: Reference | None = None
    lines: dict = field(default_factory=dict, compare=False, repr=False)


def _describe(element) -> str:
    """``<joint name="elbow">``: a short rendering of an element for messages."""
    attrs = "".join(f' {k}="{v}"' for k, v in element.attrib.items() if k in ("name", "link", "frame", "tip"))
    return f"<{element.tag}{attrs}>"


class _Context:
    """Where the annotations come from, for error messages."""

    def __init__(self, path: str):
        self.path = path

    def error(self, element, problem: str) -> AnnotationError:
        if element is None:
            return AnnotationError(self.path, None, None, problem)
        return AnnotationError(self.path, _describe(element), element.sourceline, problem)


def _read_limited(path: str) -> bytes:
    """The bytes of ``path``, refused beyond :data:`MAX_FILE_BYTES` before they are read."""
    try:
        return read_limited(path)
    except OSError as exc:
        raise AnnotationError(path, None, None, f"cannot read the file ({exc.strerror or exc}); check the path") from None


def parse_xml(path: str | Path | None = None, text: str | bytes | None = None) -> etree._ElementTree:
    """Parse an XML file or string with line numbers, turning syntax errors into AnnotationError.

    A file is read whole first (at most :data:`MAX_FILE_BYTES`), so that an encoding error names
    its line like any syntax error.
    """
    source = str(path) if path is not None else "<string>"
    parser = etree.XMLParser(remove_comments=True, resolve_entities=False, no_network=True)
    try:
        if text is not None:
            data = text.encode() if isinstance(text, str) else text
            tree = etree.ElementTree(etree.fromstring(data, parser))
        else:
            tree = etree.ElementTree(etree.fromstring(_read_limited(source), parser, base_url=source))
    except etree.XMLSyntaxError as exc:
        line = exc.lineno if exc.lineno else None
        reason = " ".join(str(exc.msg).split())  # libxml2 messages may hold newlines
        raise AnnotationError(source, None, line, f"malformed XML: {reason}; fix the XML syntax") from None
    return as_urdfdom_reads(tree, source)


def urdfdom_name(element) -> str | None:
    """The element's name as urdfdom (TinyXML, which knows no namespaces) reads it: ``joint`` for
    ``<joint xmlns="urn:x">``, None for a prefixed ``<x:joint>`` (named "x:joint", never a URDF
    element) and for comments and processing instructions.
    """
    if not isinstance(element.tag, str):
        return None
    if element.prefix is not None:
        return None
    return etree.QName(element).localname


def as_urdfdom_reads(tree: etree._ElementTree, source: str) -> etree._ElementTree:
    """``tree`` with every element named as urdfdom reads it, so that every check sees what
    Pinocchio will read (issue 27): a default namespace (``xmlns="urn:x"``) is dropped from the
    element it names, since TinyXML reads ``<axis xmlns="urn:x">`` as an ``<axis>``; prefixed
    elements keep their namespace (TinyXML names them "x:axis", no URDF element, and so do the
    checks). Entity declarations are refused: urdfdom expands none, stiffpin's parser neither.
    """
    dtd = tree.docinfo.internalDTD
    entities = list(dtd.iterentities()) if dtd is not None else []
    if entities:
        raise AnnotationError(source, f"<!ENTITY {entities[0].name}>", None,
                              "entity declarations are not read (urdfdom does not expand them); write the values out")
    renamed = False
    for element in tree.getroot().iter():
        if isinstance(element.tag, str) and element.tag.startswith("{") and element.prefix is None:
            element.tag = etree.QName(element).localname
            renamed = True
    if renamed:
        etree.cleanup_namespaces(tree)
    return tree


#: A number as urdfdom reads it (a C++ stream in the classic locale, the whole text consumed): no
#: ``inf``, ``nan``, ``_``, hexadecimal or other digits than 0-9, all of which Python's ``float`` takes.
_URDFDOM_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


def _urdfdom_numbers(raw: str, count: int | None) -> list[float] | None:
    """``raw`` read as urdfdom reads it, or None where urdfdom refuses it: a vector (``count`` 3)
    is split at single spaces (a tab or comma is part of a number), a single value may have
    leading blanks but no trailing ones; a number that overflows is refused.
    """
    pieces = [p for p in raw.split(" ") if p] if count != 1 else [raw.lstrip(" \t\n\r\f\v")]
    if not all(_URDFDOM_NUMBER.fullmatch(p) for p in pieces):
        return None
    values = [float(p) for p in pieces]
    return values if all(math.isfinite(v) for v in values) else None


def _floats(ctx: _Context, element, attr: str, count: int | None = None, urdf: bool = False) -> list[float]:
    """The numbers of ``element``'s ``attr``; ``urdf``: of a URDF element, read as urdfdom reads
    them (:func:`_urdfdom_numbers`), so that the checks see the values Pinocchio will build.
    """
    raw = element.get(attr)
    if raw is None:
        raise ctx.error(element, f"missing attribute {attr!r}")
    if urdf:
        values = _urdfdom_numbers(raw, count)
        if values is None:
            raise ctx.error(element, f"{attr}={raw!r} is not {'a number' if count == 1 else 'numbers separated by spaces'} as urdfdom reads them "
                                     "(digits, '.', an exponent; no inf, nan, '_', ',' or tab)")
    else:
        try:
            values = [float(x) for x in raw.replace(",", " ").split()]
        except ValueError:
            raise ctx.error(element, f"{attr}={raw!r} is not a list of numbers") from None
    if count is not None and len(values) != count:
        raise ctx.error(element, f"{attr} has {len(values)} values, expected {count}")
    if not all(math.isfinite(v) for v in values):
        raise ctx.error(element, f"{attr}={raw!r} holds a non-finite value; give finite numbers")
    return values


def origin_matrix(ctx: _Context, element, urdf: bool = False) -> np.ndarray:
    """The 4x4 transform of a URDF ``<origin xyz= rpy=>`` (rpy: fixed-axis roll, pitch, yaw);
    ``urdf``: numbers read as urdfdom reads them (:func:`_floats`).
    """
    if element is None:
        return np.eye(4)
    xyz = _floats(ctx, element, "xyz", 3, urdf) if element.get("xyz") is not None else [0.0] * 3
    rpy = _floats(ctx, element, "rpy", 3, urdf) if element.get("rpy") is not None else [0.0] * 3
    if max(abs(v) for v in xyz) > MAX_LENGTH:
        raise ctx.error(element, f"xyz={element.get('xyz')!r} is beyond {MAX_LENGTH:g} m; give the offset in metres")
    return transform_from_xyz_rpy(xyz, rpy)


def _positive(ctx: _Context, element, attr: str) -> float:
    (value,) = _floats(ctx, element, attr, 1)
    if value <= 0:
        raise ctx.error(element, f"{attr}={element.get(attr)!r} must be positive (a zero stiffness is a passive joint: passive=\"true\")")
    _check_range(ctx, element, attr, value)
    return value


def _check_range(ctx: _Context, element, what: str, value: float) -> None:
    """Refuse a stiffness or compliance value outside :data:`STIFFNESS_RANGE` (float64 overflow)."""
    low, high = STIFFNESS_RANGE
    if not low <= abs(value) <= high:
        raise ctx.error(element, f"{what} value {value:g} is outside [{low:g}, {high:g}] (SI); stiffpin cannot invert it in float64: "
                                 "use a passive joint for a zero stiffness, leave the joint unannotated (rigid) for an infinite one")


def _symmetric_positive_definite(ctx: _Context, element, matrix: np.ndarray, what: str) -> np.ndarray:
    scale = np.max(np.abs(matrix))
    if not np.allclose(matrix, matrix.T, rtol=1e-9, atol=1e-12 * scale):
        i, j = np.unravel_index(np.argmax(np.abs(matrix - matrix.T)), matrix.shape)
        raise ctx.error(element, f"the {what} matrix is not symmetric (entry ({i + 1},{j + 1}) = {matrix[i, j]:g} but ({j + 1},{i + 1}) = {matrix[j, i]:g})")
    matrix = 0.5 * (matrix + matrix.T)
    eig = np.linalg.eigvalsh(matrix)
    if eig[0] <= 0 or eig[-1] <= 0:
        raise ctx.error(element, f"the {what} matrix is not positive definite (smallest eigenvalue {eig[0]:g}); a spring must resist every deflection")
    if eig[0] <= MAX_SPRING_CONDITION**-1 * eig[-1]:
        raise ctx.error(element, f"the {what} matrix is too ill-conditioned to invert in float64 (eigenvalues {eig[0]:g} to {eig[-1]:g}, "
                                 f"ratio above {MAX_SPRING_CONDITION:g}); model the soft direction with a passive joint or stiffen it")
    _check_range(ctx, element, f"the {what} matrix's eigenvalue", eig[0])
    _check_range(ctx, element, f"the {what} matrix's eigenvalue", eig[-1])
    return matrix


def _matrix_values(ctx: _Context, element, what: str) -> np.ndarray:
    has_matrix, has_diag = element.get("matrix") is not None, element.get("diagonal") is not None
    if has_matrix == has_diag:
        raise ctx.error(element, "give exactly one of matrix=\"36 values\" or diagonal=\"6 values\"")
    if has_diag:
        diag = _floats(ctx, element, "diagonal", 6)
        if min(diag) <= 0:
            raise ctx.error(element, f"diagonal {what} values must all be positive")
        for value in diag:
            _check_range(ctx, element, f"diagonal {what}", value)
        return np.diag(diag)
    values = _floats(ctx, element, "matrix", 36)
    if max(abs(v) for v in values) > STIFFNESS_RANGE[1]:
        raise ctx.error(element, f"a {what} matrix entry exceeds {STIFFNESS_RANGE[1]:g} (SI); stiffpin cannot invert it in float64")
    return np.array(values).reshape(6, 6)


def spring_stiffness(ctx: _Context, spring) -> np.ndarray:
    """The 6x6 stiffness of a ``<spring>`` from its ``<stiffness>`` or ``<compliance>`` child."""
    children = [c for c in spring if c.tag in SPRING_SOURCES]
    if len(children) != 1:
        raise ctx.error(spring, f"needs exactly one of {', '.join('<' + t + '>' for t in SPRING_SOURCES)}, found {len(children)}")
    child = children[0]
    K = SPRING_SOURCES[child.tag](ctx, child)
    # What reaches the engine is the stiffness after conversion (a beam, an inverted compliance):
    # its eigenvalues must lie in the range too.
    eig = np.linalg.eigvalsh(K) if np.all(np.isfinite(K)) else np.array([np.inf])
    for value in (eig[0], eig[-1]):
        _check_range(ctx, child, f"the <{child.tag}>'s stiffness eigenvalue (after conversion)", value)
    return K


def _stiffness_source(ctx: _Context, element) -> np.ndarray:
    return _symmetric_positive_definite(ctx, element, _matrix_values(ctx, element, "stiffness"), "stiffness")


def _compliance_source(ctx: _Context, element) -> np.ndarray:
    compliance = _symmetric_positive_definite(ctx, element, _matrix_values(ctx, element, "compliance"), "compliance")
    return 0.5 * (np.linalg.inv(compliance) + np.linalg.inv(compliance).T)


#: How a ``<spring>``'s 6x6 stiffness may be given: child tag -> parser(ctx, element).
SPRING_SOURCES = {"stiffness": _stiffness_source, "compliance": _compliance_source, "beam": beam_source}


URDF_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def _check_urdf_joint(ctx: _Context, joint) -> None:
    """What urdfdom would reject in a ``<joint>``, reported here with the element and its line."""
    try:
        _check_urdf_joint_parts(ctx, joint)
    except AnnotationError as exc:
        if exc.element == _describe(joint):
            raise
        raise AnnotationError(ctx.path, _describe(joint), exc.line, f"{exc.element} {exc.problem}") from None


def _check_urdf_joint_parts(ctx: _Context, joint) -> None:
    jtype = joint.get("type")
    if jtype not in URDF_JOINT_TYPES:
        raise ctx.error(joint, f"type={jtype!r}; a URDF joint is one of {', '.join(URDF_JOINT_TYPES)}")
    for origin in joint.findall("origin"):
        origin_matrix(ctx, origin, urdf=True)
    axis = joint.find("axis")
    if jtype in MOVING_JOINT_TYPES and axis is not None and axis.get("xyz") is not None:
        norm = math.hypot(*_floats(ctx, axis, "xyz", 3, urdf=True))  # hypot: no underflow of tiny components
        if not MIN_AXIS_NORM <= norm <= MAX_LENGTH:
            raise ctx.error(axis, f"the axis xyz={axis.get('xyz')!r} has length {norm:.3g}, outside [{MIN_AXIS_NORM:g}, {MAX_LENGTH:g}]; "
                                  "give a direction such as \"0 0 1\" (stiffpin normalises it)")
    limit = joint.find("limit")
    if jtype in ("revolute", "prismatic") and limit is None:
        raise ctx.error(joint, f"a {jtype} joint needs <limit effort=... velocity=... lower=... upper=...>")
    if limit is not None:
        for attr in ("effort", "velocity", "lower", "upper"):
            if limit.get(attr) is not None:
                _floats(ctx, limit, attr, 1, urdf=True)
        for attr in ("effort", "velocity"):
            if jtype in ("revolute", "prismatic") and limit.get(attr) is None:
                raise ctx.error(limit, f"missing attribute {attr!r} (urdfdom requires it)")
            if limit.get(attr) is not None and _floats(ctx, limit, attr, 1, urdf=True)[0] < 0:
                raise ctx.error(limit, f"{attr}={limit.get(attr)!r} must not be negative")
        if limit.get("lower") is not None and limit.get("upper") is not None and jtype in ("revolute", "prismatic"):
            if _floats(ctx, limit, "lower", 1, urdf=True)[0] > _floats(ctx, limit, "upper", 1, urdf=True)[0]:
                raise ctx.error(limit, f"lower={limit.get('lower')!r} is above upper={limit.get('upper')!r}")


def _check_counts(path: str, root, joints: int, links: int) -> None:
    """Refuse a URDF with more joints or links than :data:`MAX_JOINTS`, :data:`MAX_LINKS`."""
    for what, count, limit in (("joints", joints, MAX_JOINTS), ("links", links, MAX_LINKS)):
        if count > limit:
            raise LimitError(f"{path}:{root.sourceline}: <robot> has {count} {what}; stiffpin loads robots of at most {limit} {what} "
                             "(Pinocchio's URDF loader overflows its stack on long chains)", what, count, limit)


@dataclass(frozen=True)
class UrdfTree:
    """What the annotations are checked against: the URDF's joints and links."""

    path: str
    joint_types: dict
    joint_parent: dict
    joint_child: dict
    links: tuple
    lines: dict
    #: {joint: the joint it follows} for ``<mimic joint=...>`` joints.
    mimics: dict = field(default_factory=dict)

    @classmethod
    def from_xml(cls, tree: etree._ElementTree, path: str) -> UrdfTree:
        root = tree.getroot()
        ctx = _Context(path)
        if root.tag != "robot":
            raise AnnotationError(path, f"<{root.tag}>", root.sourceline, "the root element must be <robot> for a URDF")
        if not root.get("name"):
            raise ctx.error(root, "a <robot> needs name=")
        joints, link_elements = root.findall("joint"), root.findall("link")
        _check_counts(path, root, len(joints), len(link_elements))
        joint_types, parent, child, lines, mimics = {}, {}, {}, {}, {}
        for j in joints:
            name = j.get("name")
            if name is None:
                raise ctx.error(j, "a <joint> without name")
            if name in joint_types:
                raise ctx.error(j, f"duplicate joint name {name!r}")
            joint_types[name] = j.get("type")
            _check_urdf_joint(ctx, j)
            p, c = j.find("parent"), j.find("child")
            if p is None or c is None or p.get("link") is None or c.get("link") is None:
                raise ctx.error(j, "a joint needs <parent link=...> and <child link=...>")
            parent[name], child[name] = p.get("link"), c.get("link")
            lines[("joint", name)] = j.sourceline
            mimic = j.find("mimic")
            if mimic is not None and mimic.get("joint"):
                mimics[name] = mimic.get("joint")
        links, seen_links = [], set()  # a set: membership in the list made loading quadratic
        for link in link_elements:
            if link.get("name") is None:
                raise ctx.error(link, "a <link> without name")
            if link.get("name") in seen_links:
                raise ctx.error(link, f"duplicate link name {link.get('name')!r} (first at line {lines[('link', link.get('name'))]})")
            links.append(link.get("name"))
            seen_links.add(link.get("name"))
            lines[("link", link.get("name"))] = link.sourceline
        for name in joint_types:
            for end in (parent[name], child[name]):
                if end not in seen_links:
                    raise AnnotationError(path, f'<joint name="{name}">', lines[("joint", name)], f"refers to link {end!r}, which is not defined")
        return cls(path, joint_types, parent, child, tuple(links), lines, mimics)

    def moving_joints_to(self, link: str) -> list[str]:
        """The revolute, continuous and prismatic joints on the path from the root to ``link``."""
        by_child = {child: name for name, child in self.joint_child.items()}
        found, seen = [], set()
        while link in by_child and link not in seen:
            seen.add(link)
            joint = by_child[link]
            if self.joint_types[joint] in MOVING_JOINT_TYPES:
                found.append(joint)
            link = self.joint_parent[joint]
        return found[::-1]


def _moving_joint(ctx, el, seen: dict, urdf, what: str, again: str, only: str) -> str:
    """The name of the moving joint ``el`` names, once among ``seen`` (name -> line), known to the
    URDF and revolute, continuous or prismatic; each refusal names the element and its line.
    ``what``, ``again`` (with ``{line}``) and ``only`` word the messages for the element's place.
    """
    name = el.get("name")
    if not name:
        raise ctx.error(el, f"{what} needs name=")
    if name in seen:
        raise ctx.error(el, f"joint {name!r} " + again.format(line=seen[name]))
    seen[name] = el.sourceline
    if urdf is not None:
        if name not in urdf.joint_types:
            moving = [n for n, t in urdf.joint_types.items() if t in MOVING_JOINT_TYPES]
            raise ctx.error(el, f"unknown joint {name!r}; moving joints of {urdf.path}: {', '.join(moving) or 'none'}")
        if urdf.joint_types[name] not in MOVING_JOINT_TYPES:
            raise ctx.error(el, f"joint {name!r} is of type {urdf.joint_types[name]!r}; {only}")
    return name


def _known_attributes(ctx: _Context, element, known: tuple[str, ...]) -> None:
    """Refuse an attribute the format does not define, suggesting the closest known one (a typo)."""
    for attr in element.attrib:
        if attr not in known:
            close = difflib.get_close_matches(str(attr), known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f"; <{element.tag}> takes {', '.join(known) or 'no attributes'}"
            raise ctx.error(element, f"unknown attribute {attr!r}{hint}")


def find_block(tree: etree._ElementTree):
    """The ``<stiffpin>`` element of a URDF or of a stand-alone annotation file, or None."""
    root = tree.getroot()
    if root.tag == "stiffpin":
        return root
    blocks = root.findall("stiffpin")
    if len(blocks) > 1:
        raise AnnotationError(str(tree.docinfo.URL), "<stiffpin>", blocks[1].sourceline, "more than one <stiffpin> block; merge them into one")
    return blocks[0] if blocks else None


def _note_mimics_of_annotated(urdf: UrdfTree, annotated: set) -> None:
    """A :class:`~stiffpin.exceptions.LikelySlipWarning` for a mimic joint whose leader is sprung
    or passive: stiffpin takes the follower as rigid (Pinocchio 4.1 reads it as a joint of its
    own), so the coupling does not carry the leader's deflection.
    """
    followers = sorted(f for f, leader in urdf.mimics.items() if leader in annotated)
    if followers:
        import warnings

        from stiffpin.exceptions import LikelySlipWarning

        pairs = ", ".join(f"{f!r} mimics {urdf.mimics[f]!r}" for f in followers)
        warnings.warn(f"{urdf.path}: {pairs}; stiffpin takes a mimic joint as rigid, so it does not follow its leader's deflection",
                      LikelySlipWarning, stacklevel=4)


def parse_annotations(block, path: str, urdf: UrdfTree | None) -> Annotations:
    """Parse and validate a ``<stiffpin>`` element.

    Parameters
    ----------
    block: the ``<stiffpin>`` lxml element.
    path: the file it came from, for messages.
    urdf: the robot it annotates; names are checked against it when given.
    """
    ctx = _Context(path)
    version = block.get("version", FORMAT_VERSION)
    if version != FORMAT_VERSION:
        raise ctx.error(block, f"version {version!r} is not supported; this stiffpin reads version {FORMAT_VERSION}")
    joint_springs, passive, link_springs, seen = [], [], [], {}
    endpoint, platform, reference = None, None, None
    for el in block:
        if not isinstance(el.tag, str):
            continue
        if el.tag == "joint":
            _known_attributes(ctx, el, ("name", "stiffness", "passive"))
            name = _moving_joint(ctx, el, seen, urdf, "a <joint>", "is already annotated at line {line}; a joint is either passive or sprung, once",
                                 "only revolute, continuous and prismatic joints can be sprung or passive")
            if urdf is not None:
                if name in urdf.mimics:
                    raise ctx.error(el, f"joint {name!r} mimics {urdf.mimics[name]!r} in the URDF; stiffpin takes a mimic joint as rigid "
                                        f"(Pinocchio reads it as a joint of its own, its coupling is not modelled): annotate {urdf.mimics[name]!r}")
            has_stiffness, is_passive = el.get("stiffness") is not None, el.get("passive") is not None
            if is_passive and el.get("passive") not in ("true", "false", "1", "0"):
                raise ctx.error(el, f"passive={el.get('passive')!r}; write passive=\"true\"")
            if is_passive and el.get("passive") in ("true", "1"):
                if has_stiffness:
                    raise ctx.error(el, "a joint cannot be both passive and sprung; drop stiffness= or passive=")
                passive.append(PassiveJoint(name, el.sourceline))
            elif has_stiffness:
                joint_springs.append(JointSpring(name, _positive(ctx, el, "stiffness"), el.sourceline))
            else:
                raise ctx.error(el, "give stiffness=\"value\" or passive=\"true\" (a joint not named is rigid)")
        elif el.tag == "spring":
            _known_attributes(ctx, el, ("name", "link"))
            name, link = el.get("name"), el.get("link")
            if not name or not link:
                raise ctx.error(el, "a <spring> needs name= and link=")
            if any(s.name == name for s in link_springs):
                raise ctx.error(el, f"duplicate spring name {name!r}")
            if urdf is not None and link not in urdf.links:
                raise ctx.error(el, f"unknown link {link!r}; links of {urdf.path}: {', '.join(urdf.links)}")
            if urdf is not None and link not in urdf.joint_parent.values():
                carrier = next((urdf.joint_parent[j] for j, c in urdf.joint_child.items() if c == link), None)
                raise ctx.error(el, f"link {link!r} has no child joint, so this spring moves nothing (a link spring splits its link at the "
                                    "spring frame and moves the link's children, not its own frame)"
                                    + (f"; put it on {carrier!r}, the link that carries {link!r}, at the same point" if carrier else ""))
            origins = el.findall("origin")
            if len(origins) > 1:
                raise ctx.error(origins[1], "a <spring> has at most one <origin>")
            origin = origin_matrix(ctx, origins[0] if origins else None)
            link_springs.append(LinkSpring(name, link, origin, spring_stiffness(ctx, el), el.sourceline))
        elif el.tag == "endpoint":
            _known_attributes(ctx, el, ("frame",))
            if endpoint is not None:
                raise ctx.error(el, "more than one <endpoint>")
            endpoint = el.get("frame")
            if not endpoint:
                raise ctx.error(el, "an <endpoint> needs frame=")
        elif el.tag == "platform":
            if platform is not None:
                raise ctx.error(el, "more than one <platform>")
            legs, modes = [], []
            for leg in el:
                if not isinstance(leg.tag, str):
                    continue
                if leg.tag != "leg" or not leg.get("tip"):
                    raise ctx.error(leg, "a <platform> holds only <leg tip=\"link\"/> elements")
                if urdf is not None and leg.get("tip") not in urdf.links:
                    raise ctx.error(leg, f"unknown link {leg.get('tip')!r}; links of {urdf.path}: {', '.join(urdf.links)}")
                if urdf is not None and not urdf.moving_joints_to(leg.get("tip")):
                    raise ctx.error(leg, f"no moving joint between the base and link {leg.get('tip')!r}; a leg's tip is the last link of its own chain of joints")
                if leg.get("tip") in legs:
                    raise ctx.error(leg, f"leg tip {leg.get('tip')!r} is listed twice")
                legs.append(leg.get("tip"))
                mode = leg.get("mode")
                if mode is not None:
                    if not (mode == "reference" or (mode and set(mode) <= {"+", "-"})):
                        raise ctx.error(leg, f"mode={mode!r}; write '+' or '-' per mode function (docs/parallel.md), e.g. mode=\"-\", or mode=\"reference\"")
                    modes.append((leg.get("tip"), mode))
            if len(legs) < 2:
                raise ctx.error(el, "a <platform> needs at least two <leg tip=...> elements")
            platform = Platform(el.get("name", "platform"), tuple(legs), el.sourceline, tuple(modes))
        elif el.tag == "reference":
            if reference is not None:
                raise ctx.error(el, "more than one <reference>")
            reference = _reference(ctx, el, urdf)
        else:
            raise ctx.error(el, "unknown element in <stiffpin>; expected <joint>, <spring>, <endpoint>, <platform> or <reference>")
    if urdf is not None:
        _note_mimics_of_annotated(urdf, {j.name for j in joint_springs} | {p.name for p in passive})
    if not joint_springs and not link_springs and not passive:  # a passive-only mechanism is one the loaded mode computes
        raise ctx.error(block, "the block gives no spring and no passive joint (no stiffness=, passive= or <spring>): every joint is rigid "
                               "and the stiffness infinite; give joints a stiffness (stiffpin init writes their lines commented, to fill)")
    if urdf is not None:
        dof = sum(JOINT_DOF.get(t, 0) for t in urdf.joint_types.values()) + 6 * len(link_springs)
        if dof > MAX_DOF:
            raise LimitError(f"{path}: the robot has {dof} degrees of freedom (moving joints, and 6 per link spring); stiffpin computes robots of at "
                             f"most {MAX_DOF} (Pinocchio's data grows as their cube: {dof ** 3 * 64 / 1e9:.2g} GB for this one)", "degrees of freedom", dof, MAX_DOF)
    return Annotations(
        source=path,
        joint_springs=tuple(joint_springs),
        passive_joints=tuple(passive),
        link_springs=tuple(link_springs),
        endpoint=endpoint,
        platform=platform,
        robot=block.get("robot"),
        reference=reference,
    )


def _reference(ctx: _Context, element, urdf: UrdfTree | None) -> Reference:
    """A ``<reference>``: ``<joint name=".." value=".."/>`` per joint not at zero [rad or m].

    Names are checked here; values against the joints' limits when the robot is built.
    """
    _known_attributes(ctx, element, ())
    values, seen = [], {}
    for joint in element:
        if not isinstance(joint.tag, str):
            continue
        if joint.tag != "joint":
            raise ctx.error(joint, 'a <reference> holds only <joint name="..." value="..."/> elements')
        _known_attributes(ctx, joint, ("name", "value"))
        name = _moving_joint(ctx, joint, seen, urdf, "a <reference> <joint>", "is already in the <reference> at line {line}; give each joint once",
                             "a reference gives values of revolute, continuous and prismatic joints")
        (value,) = _floats(ctx, joint, "value", 1)
        values.append((name, value))
    return Reference(tuple(values), element.sourceline)
