"""The compliant model: an annotated URDF turned into Pinocchio models.

Each 6-D link spring becomes a Pinocchio free-flyer joint inserted where the spring sits, so a
single frame Jacobian from Pinocchio gives every column of J_theta (joint springs and link
springs) and of J_q (passive joints) at once. A free-flyer's velocity is (linear, angular) in
its own frame, which is exactly a spring deflection in the spring frame's axes. The inserted
joint splits the spring's link at the spring frame: the link's own frame stays upstream, its
children (joints, fixed frames, the subtree) move with the spring; at zero deflection the
geometry is the URDF's own.

Two Pinocchio models are kept by a robot: ``model``, the URDF as written (the user's
configuration vector q is in its order), and ``compliant_model``, with the spring joints
inserted. :mod:`stiffpin.spaces` maps configurations between them.
"""

from __future__ import annotations

import copy
import math
import threading

import numpy as np
import pinocchio as pin
from lxml import etree

from stiffpin.annotations import Annotations
from stiffpin.exceptions import AnnotationError
from stiffpin.process import native_stderr_captured
from stiffpin.spatial import matrix_to_rpy, transform_from_xyz_rpy

#: Names of the joints (and links) stiffpin inserts; never a user's frame.
SPRING_JOINT_PREFIX = "stiffpin_spring__"


def _fmt(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def compliant_urdf(tree: etree._ElementTree, annotations: Annotations) -> bytes:
    """The URDF with a floating joint inserted at every link spring (and no ``<stiffpin>``).

    A spring on link L at origin S (in L's frame) splits L at the spring frame: L's own frame
    stays upstream (it moves with L's parent joint); a floating joint at S, child of L, carries a
    new massless link, and every joint whose parent is L (moving joints, fixed joints and so the
    fixed frames, the whole subtree) now hangs from that link, its origin re-expressed as
    S^-1 T. So a frame and a joint at one point have one stiffness, and at zero deflection every
    frame keeps its place. Axes are normalised (:func:`normalise_axes`).
    """
    root = copy.deepcopy(tree.getroot())
    for block in root.findall("stiffpin"):
        root.remove(block)
    normalise_axes(root)
    for spring in annotations.link_springs:
        link = spring.link
        mid = f"{SPRING_JOINT_PREFIX}{spring.name}__frame"
        S = spring.origin
        S_inv = np.linalg.inv(S)
        for joint in root.findall("joint"):
            parent = joint.find("parent")
            if parent is None or parent.get("link") != link:
                continue
            parent.set("link", mid)
            origin = joint.find("origin")
            if origin is None:
                origin = etree.SubElement(joint, "origin")
            T = S_inv @ _origin(origin)
            origin.set("xyz", _fmt(T[:3, 3]))
            origin.set("rpy", _fmt(matrix_to_rpy(T[:3, :3])))
            if joint.find("axis") is None and joint.get("type") in ("revolute", "continuous", "prismatic"):
                etree.SubElement(joint, "axis", xyz="1 0 0")  # URDF's default axis, kept explicit
        etree.SubElement(root, "link", name=mid)
        floating = etree.SubElement(root, "joint", name=f"{SPRING_JOINT_PREFIX}{spring.name}", type="floating")
        etree.SubElement(floating, "parent", link=link)
        etree.SubElement(floating, "child", link=mid)
        etree.SubElement(floating, "origin", xyz=_fmt(S[:3, 3]), rpy=_fmt(matrix_to_rpy(S[:3, :3])))
    return etree.tostring(root)


def plain_urdf(tree: etree._ElementTree) -> bytes:
    """The URDF as written, axes normalised (:func:`normalise_axes`): the user's model."""
    root = copy.deepcopy(tree.getroot())
    normalise_axes(root)
    return etree.tostring(root)


def normalise_axes(root) -> None:
    """Every joint ``<axis xyz=>`` scaled to unit length, in place, by its length computed
    without underflow (the load checks refuse lengths below
    :data:`stiffpin.annotations.MIN_AXIS_NORM`): Pinocchio then never normalises a tiny vector.
    """
    for axis in root.iter("axis"):
        raw = axis.get("xyz")
        if raw is None:
            continue
        try:
            xyz = [float(v) for v in raw.split()]
        except ValueError:
            continue  # the load checks report it
        norm = math.hypot(*xyz) if len(xyz) == 3 else 0.0
        if norm > 0 and math.isfinite(norm):
            axis.set("xyz", _fmt([v / norm for v in xyz]))


def _origin(origin) -> np.ndarray:
    """The 4x4 transform of a URDF ``<origin>`` already checked at load."""
    xyz = [float(v) for v in (origin.get("xyz") or "0 0 0").split()]
    rpy = [float(v) for v in (origin.get("rpy") or "0 0 0").split()]
    return transform_from_xyz_rpy(xyz, rpy)


def frame_id(model: pin.Model, name: str) -> int:
    """The id of frame ``name``, preferring the link (BODY) frame where a joint shares the name."""
    if model.existFrame(name, pin.BODY):
        return model.getFrameId(name, pin.BODY)
    return model.getFrameId(name)


def reduced_model(model: pin.Model, keep: set) -> pin.Model:
    """``model`` with every joint not in ``keep`` locked at zero (or ``model`` itself).

    Pinocchio looks the locked joints' frames up by name while reducing and refuses a model
    where a joint and a link share a name (legal URDF); the joints and their frames are
    renamed uniquely for the reduction and their names restored after, so such a file reduces
    like any other.
    """
    lock = [j for j in range(1, model.njoints) if j not in keep]
    if not lock:
        return model
    work = pin.Model(model)
    for j in range(1, work.njoints):
        work.names[j] = _REDUCTION_TAG + work.names[j]
    for i, frame in enumerate(work.frames):
        if frame.type == pin.FrameType.JOINT:
            frame.name = _REDUCTION_TAG + frame.name
            work.frames[i] = frame
    try:
        reduced = pin.buildReducedModel(work, lock, pin.neutral(work))
    except (RuntimeError, ValueError) as exc:
        raise AnnotationError("<model>", "<robot>", None, f"Pinocchio cannot lock the joints off a chain: {str(exc).strip()}") from None
    for j in range(1, reduced.njoints):
        reduced.names[j] = _untagged(reduced.names[j])
    for i, frame in enumerate(reduced.frames):
        if frame.name.startswith(_REDUCTION_TAG):
            frame.name = _untagged(frame.name)
            reduced.frames[i] = frame
    return reduced


_REDUCTION_TAG = "stiffpin_reduce__"


def _untagged(name: str) -> str:
    return name[len(_REDUCTION_TAG):] if name.startswith(_REDUCTION_TAG) else name


def build_model(xml: bytes, path: str) -> pin.Model:
    """A Pinocchio model from URDF text; urdfdom's own reasons in the error naming ``path``."""
    with native_stderr_captured() as parser_messages:  # urdfdom prints its reasons on fd 2
        try:
            return pin.buildModelFromXML(xml.decode())
        except (RuntimeError, ValueError) as exc:
            failure = exc
    message = "; ".join(parser_messages) or str(failure).strip().split("\n")[0] or type(failure).__name__
    raise AnnotationError(path, "<robot>", None, f"Pinocchio cannot build the model: {message}")


def thread_data(store: threading.local, model: pin.Model) -> pin.Data:
    """Pinocchio data for ``model``, one per thread, kept in ``store`` (Pinocchio data is not thread safe)."""
    data = getattr(store, "data", None)
    if data is None:
        data = store.data = model.createData()
    return data
