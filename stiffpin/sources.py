"""Where a robot's URDF comes from: a file, a stock robot by name, or an annotation file's robot=.

- ``erd:NAME`` names a robot of `example-robot-data`_ (``erd:ur5``, ``erd:panda``, ...): its URDF
  is found in the installed package, offline. Only the kinematic model is read; meshes named by
  ``package://`` URIs are never opened, so a URDF whose meshes are missing still loads.
- A stand-alone annotation file (root ``<stiffpin robot="...">``) may be given where a URDF is
  expected: its ``robot=`` names the URDF (``erd:NAME``, or a path relative to the annotation
  file), and the file's block annotates it.

:func:`read_robot` locates the sources and parses them: the URDF's XML tree and its annotations.

.. _example-robot-data: https://github.com/Gepetto/example-robot-data
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

from lxml import etree

from stiffpin.annotations import UrdfTree, find_block, parse_annotations, parse_xml, urdfdom_name
from stiffpin.exceptions import AnnotationError, ConfigurationError, RobotNotFound

ERD_PREFIX = "erd:"


@dataclass(frozen=True)
class RobotSource:
    """A resolved robot: the URDF file, the separate annotation file (or None), a display name.

    label: what the user called the robot (``erd:ur5``, or the URDF path as given).
    """

    urdf: Path
    annotations: Path | None
    label: str


@functools.lru_cache(maxsize=1)
def _erd_urdfs() -> dict:
    """{name: URDF path} for every example-robot-data robot whose URDF is installed."""
    try:
        from example_robot_data.robots_loader import ROBOTS
        from example_robot_data.utils import getModelPath
    except ImportError:  # pragma: no cover - a declared dependency
        return {}
    robots = dict(ROBOTS)
    if getattr(robots.get("ur3"), "urdf_filename", "ur3_robot.urdf") != "ur3_robot.urdf":
        # example-robot-data 5.0 maps "ur3" to the UR5's loader; erd:ur3 means the UR3.
        from example_robot_data import robots_loader

        robots["ur3"] = getattr(robots_loader, "UR3Loader", robots["ur3"])
    found = {}
    for name, loader in robots.items():
        filename = getattr(loader, "urdf_filename", "")
        if not filename:
            continue  # SDF-only robots (e.g. cassie)
        relative = Path(loader.path) / loader.urdf_subpath / filename
        try:
            root = getModelPath(str(relative))
        except OSError:
            continue
        path = (Path(root) / relative).resolve()
        if path.is_file():
            found[name] = path
    return found


def available_robots() -> tuple[str, ...]:
    """Names NAME usable as ``erd:NAME``, sorted."""
    return tuple(sorted(_erd_urdfs()))


def example_robot_data_urdf(name: str) -> Path:
    """The installed URDF of example-robot-data's robot ``name`` (e.g. ``"ur5"``).

    Raises
    ------
    RobotNotFound: (a NameNotFound) when ``name`` is unknown; its message lists the valid names.
    """
    urdfs = _erd_urdfs()
    if name not in urdfs:
        raise RobotNotFound(name, urdfs, ERD_PREFIX)
    return urdfs[name]


def resolve_urdf(source: str | Path, relative_to: Path | None = None) -> Path:
    """A URDF file from ``erd:NAME`` or a path (relative to ``relative_to`` when given)."""
    text = str(source)
    if text.startswith(ERD_PREFIX):
        return example_robot_data_urdf(text[len(ERD_PREFIX) :])
    path = Path(text)
    if relative_to is not None and not path.is_absolute():
        path = relative_to / path
    return path


def _root_tag(path: Path):
    """The root element's tag and its ``robot=`` and line, or None if the file cannot be read."""
    try:
        with open(path, "rb") as stream:
            for _, element in etree.iterparse(stream, events=("start",), remove_comments=True, resolve_entities=False, no_network=True):
                return urdfdom_name(element), element.get("robot"), element.sourceline
    except (OSError, etree.XMLSyntaxError):
        return None  # read_robot reports it with the file and line
    return None


def _shipped_annotations(robot: str) -> list[str]:
    """The annotation files of this checkout's models/ that name ``robot`` (e.g. ``erd:ur5``)."""
    models = Path(__file__).resolve().parent.parent / "models"
    if not models.is_dir():
        return []
    found = [p for p in sorted(models.glob("*.xml")) if (head := _root_tag(p)) and head[0] == "stiffpin" and head[1] == robot]
    cwd = Path.cwd()
    return [str(p.relative_to(cwd)) if p.is_relative_to(cwd) else str(p) for p in found]


def locate(path: str | Path, annotations: str | Path | None = None) -> RobotSource:
    """Resolve what the user passed as the robot (and as ``--annotations``).

    Parameters
    ----------
    path: a URDF file, ``erd:NAME``, or a stand-alone annotation file with ``robot=``.
    annotations: a separate annotation file, or None.

    Raises
    ------
    RobotNotFound: for an unknown ``erd:NAME``.
    AnnotationError: for an annotation file given alone that does not name its robot.
    """
    text = str(path)
    ann = None if annotations is None else Path(annotations)
    if text.startswith(ERD_PREFIX):
        urdf = resolve_urdf(text)
        if ann is None:
            shipped = _shipped_annotations(text)
            hint = f" (shipped: {', '.join(shipped)})" if shipped else ""
            raise AnnotationError(
                text, None, None, f"a stock URDF has no <stiffpin> block: pass an annotation file with --annotations{hint}"
            )
        return RobotSource(urdf, ann, text)
    file = Path(text)
    head = _root_tag(file) if ann is None else None
    if head is not None and head[0] == "stiffpin":
        _, robot, line = head
        if not robot:
            raise AnnotationError(
                text,
                "<stiffpin>",
                line,
                'this is an annotation file: name its robot with <stiffpin robot="erd:NAME"> (or robot="path/to.urdf"), '
                "or pass the URDF first and this file as --annotations",
            )
        return RobotSource(resolve_urdf(robot, relative_to=file.parent), file, robot)
    return RobotSource(file, ann, text)


def is_xml_text(value) -> bool:
    """Whether ``value`` is XML text (a URDF or annotation string) rather than a path."""
    if isinstance(value, bytes):
        value = value.decode(errors="replace")
    return isinstance(value, str) and value.lstrip().startswith("<")


def read_robot(path: str | Path, annotations: str | Path | None = None, *, text: str | bytes | None = None):
    """Parse a URDF (and an optional separate annotation file): the XML tree and Annotations.

    ``path`` may also be ``erd:NAME`` (a stock robot of example-robot-data) or a stand-alone
    annotation file naming its robot (``<stiffpin robot="erd:ur5">``), see :mod:`stiffpin.sources`.
    With ``text`` (the URDF's XML), ``path`` only names it in messages; ``annotations`` may then
    be a path or XML text too.
    """
    if text is not None:
        path, tree = str(path), parse_xml(text=text)
    else:
        source = locate(path, annotations)
        path, annotations = str(source.urdf), source.annotations
        tree = parse_xml(path)
    urdf = UrdfTree.from_xml(tree, path)
    inline = find_block(tree)
    if annotations is not None:
        ann_path = "<annotations string>" if is_xml_text(annotations) else str(annotations)
        ann_tree = parse_xml(text=annotations) if is_xml_text(annotations) else parse_xml(ann_path)
        block = ann_tree.getroot()
        if block.tag != "stiffpin":
            raise AnnotationError(ann_path, f"<{block.tag}>", block.sourceline, "an annotation file's root element must be <stiffpin>")
        if inline is not None:
            raise AnnotationError(ann_path, "<stiffpin>", block.sourceline, f"{path} already has a <stiffpin> block (line {inline.sourceline}); use one or the other")
        return tree, parse_annotations(block, ann_path, urdf)
    if inline is None:
        raise AnnotationError(path, "<robot>", tree.getroot().sourceline, "no <stiffpin> block; add one or pass an annotation file (--annotations)")
    return tree, parse_annotations(inline, path, urdf)


# -- what stiffpin.load was given -------------------------------------------------------------------

#: The robot sizes [m] (its reach at the neutral configuration) beyond which :func:`load` warns
#: that the URDF's lengths are likely not in metres (a URDF in millimetres reaches "950 m").
USUAL_REACH = (0.01, 20.0)


def warn_if_unusual_size(label: str, reach: float) -> None:
    """A :class:`~stiffpin.exceptions.LikelySlipWarning` for a reach [m] outside :data:`USUAL_REACH`
    (the warning points at the caller of :func:`stiffpin.load`, which calls this).
    """
    import warnings

    from stiffpin.exceptions import LikelySlipWarning

    low, high = USUAL_REACH
    if reach > high:
        warnings.warn(f"{label}: the robot reaches {reach:.4g} m; URDF lengths are in metres (millimetres would give {reach / 1e3:.4g} m)",
                      LikelySlipWarning, stacklevel=3)
    elif reach < low:
        warnings.warn(f"{label}: the robot reaches {reach:.3g} m; URDF lengths are in metres (check the file's units)", LikelySlipWarning,
                      stacklevel=3)


def robot_name(text) -> str:
    """The ``name=`` of a URDF text's ``<robot>`` element, or ``"?"``."""
    import re

    found = re.search(r"<robot[^>]*\bname=[\"']([^\"']*)", text if isinstance(text, str) else text.decode(errors="replace"))
    return found.group(1) if found else "?"


def robot_source(obj):
    """A path, ``erd:NAME`` or XML text for what :func:`stiffpin.load` was given (a path, a URDF
    string, ``erd:NAME`` or a Pinocchio ``RobotWrapper``).

    Raises
    ------
    ConfigurationError: for anything else.
    """
    import os

    if isinstance(obj, (str, bytes, os.PathLike)):
        return obj
    model = getattr(obj, "model", None)
    if model is not None and type(model).__name__ == "Model" and hasattr(model, "njoints"):
        urdf = getattr(obj, "urdf", None)  # example-robot-data's loader keeps its URDF path here
        if isinstance(urdf, str) and Path(urdf).is_file():
            for name in available_robots():
                if example_robot_data_urdf(name) == Path(urdf).resolve():
                    return f"erd:{name}"
            return urdf
        if model.name in available_robots():
            return f"erd:{model.name}"
        raise ConfigurationError(
            f"this RobotWrapper (model {model.name!r}) does not say which URDF it was built from; pass the URDF's path (or erd:NAME) to stiffpin.load"
        )
    if type(obj).__name__ == "Model" and hasattr(obj, "njoints"):
        raise ConfigurationError("stiffpin.load needs the URDF, not a pinocchio.Model: pass the URDF's path, its XML text, erd:NAME or the RobotWrapper")
    raise ConfigurationError(f"stiffpin.load takes a URDF path, a URDF string, erd:NAME or a pinocchio RobotWrapper; got {type(obj).__name__}")
