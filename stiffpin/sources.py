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
from stiffpin.exceptions import AnnotationError, NameNotFound

ERD_PREFIX = "erd:"


class RobotNotFound(NameNotFound):
    """``erd:NAME`` names no robot of example-robot-data; ``available`` lists the valid names."""

    def __init__(self, name: str, available):
        super().__init__("example-robot-data robot", name, available)
        self.args = (
            f"unknown example-robot-data robot {name!r} ({ERD_PREFIX}{name}); available as {ERD_PREFIX}NAME: {', '.join(self.available)}",
        )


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
        raise RobotNotFound(name, urdfs)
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
