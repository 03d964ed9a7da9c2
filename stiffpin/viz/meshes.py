"""The robot's geometry for the viewer: Pinocchio geometry models from the URDF, mesh files read
with trimesh, and the Pinocchio visualizer that sends them to Meshcat part by part.

Vertices are in the mesh file's frame [its units, scaled by Pinocchio's ``meshScale``]; colours
are RGBA in [0, 1].
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from stiffpin.exceptions import ViewerError
from stiffpin.viz.server import import_meshcat

#: How far above the URDF's folder a ``package.xml`` marks the URDF's package (ROS layout
#: ``pkg/package.xml``, ``pkg/urdf/robot.urdf``, example-robot-data's ``robots/NAME/urdf/``).
PACKAGE_SEARCH_DEPTH = 4


def urdf_file(robot) -> Path | None:
    """The URDF file the robot was read from (also for ``erd:NAME``), or None (built from text)."""
    url = robot.urdf_tree.docinfo.URL
    if url and Path(url).is_file():
        return Path(url).resolve()
    path = Path(robot.path)
    return path.resolve() if path.is_file() else None


def package_root(robot) -> Path | None:
    """The URDF's package tree: the nearest folder at most :data:`PACKAGE_SEARCH_DEPTH` above the
    URDF's that holds a ``package.xml``, else the URDF's own folder; None without a file.
    """
    urdf = urdf_file(robot)
    if urdf is None:
        return None
    for folder in [urdf.parent, *urdf.parent.parents][: PACKAGE_SEARCH_DEPTH + 1]:
        if (folder / "package.xml").is_file():
            return folder
    return urdf.parent


def package_dirs(robot, mesh_dirs: Sequence[str | os.PathLike] = ()) -> list[str]:
    """The folders mesh files may be read from: the URDF's package tree (:func:`package_root`)
    and the folders the user allows explicitly (``--mesh-dir``), as resolved absolute paths.
    """
    root = package_root(robot)
    dirs = [] if root is None else [root]
    dirs += [Path(d).resolve() for d in mesh_dirs]
    return [str(d) for d in dict.fromkeys(dirs)]


def _candidates(name: str, base: Path | None, dirs: list[Path]) -> list[Path]:
    """Where a mesh ``filename`` may be, before the check that it lies in ``dirs``."""
    if name.startswith("package://"):
        package, _, rest = name[len("package://") :].partition("/")
        found = []
        for d in dirs:
            for folder in [d, *d.parents]:  # the package may be the allowed folder or hold it
                if folder.name == package:
                    found.append(folder / rest)
            found.append(d / package / rest)
        return found
    if name.startswith("file://"):
        return [Path(name[len("file://") :])]
    path = Path(name)
    if path.is_absolute() or base is None:
        return [path]
    return [base / path]


def _inside(path: Path, dirs: list[Path]) -> bool:
    return any(path == d or d in path.parents for d in dirs)


def allowed_meshes(robot, mesh_dirs: Sequence[str | os.PathLike] = ()):
    """The robot's URDF with each mesh file name replaced by the file it reads, and the meshes
    skipped (their ``<visual>`` or ``<collision>`` removed).

    A mesh is read only if its file, symlinks resolved, lies in :func:`package_dirs`: the URDF's
    package tree or a folder passed in ``mesh_dirs``. So a downloaded URDF cannot copy a mesh
    from elsewhere on the machine (``/home/...``, ``file://``, ``package://`` of another
    package, ``../../..``) into a scene or an HTML export.

    Returns
    -------
    (root, skipped): an lxml ``<robot>`` element (no ``<stiffpin>``), and a list of
    (filename as written, reason) pairs.
    """
    import copy

    root = copy.deepcopy(robot.urdf_tree.getroot())
    for block in root.findall("stiffpin"):
        root.remove(block)
    urdf = urdf_file(robot)
    base = None if urdf is None else urdf.parent
    dirs = [Path(d) for d in package_dirs(robot, mesh_dirs)]
    skipped = []
    for mesh in list(root.iter("mesh")):
        name = mesh.get("filename", "")
        reason = None
        found = [c.resolve() for c in _candidates(name, base, dirs) if name and c.is_file()]
        inside = [f for f in found if _inside(f, dirs)]
        if inside:
            mesh.set("filename", str(inside[0]))
            continue
        reason = "outside the URDF's package tree" if found else "not found in the URDF's package tree"
        skipped.append((name, reason))
        holder = mesh
        while holder is not None and holder.tag not in ("visual", "collision"):
            holder = holder.getparent()
        if holder is not None and holder.getparent() is not None:
            holder.getparent().remove(holder)
    return root, skipped


def geometry_models(robot, dirs: Sequence[str] | None = None):
    """The visual and collision geometry models of ``robot.model`` from its URDF.

    Mesh files are read only from the URDF's package tree and the folders ``dirs``
    (:func:`allowed_meshes`); the others are left out (:func:`allowed_meshes` says which).

    Parameters
    ----------
    robot: a :class:`stiffpin.model.Robot` or :class:`stiffpin.parallel.ParallelRobot`.
    dirs: more folders mesh files may be read from (``--mesh-dir``).

    Returns
    -------
    (visual, collision): two ``pinocchio.GeometryModel``.

    Raises
    ------
    ViewerError: when Pinocchio cannot build them (a mesh file it cannot parse, say).
    """
    import pinocchio as pin
    from lxml import etree

    root, _ = allowed_meshes(robot, dirs or ())
    xml = etree.tostring(root).decode()
    folders = package_dirs(robot, dirs or ())
    try:
        visual = pin.buildGeomFromUrdfString(robot.model, xml, pin.GeometryType.VISUAL, package_dirs=folders)
        collision = pin.buildGeomFromUrdfString(robot.model, xml, pin.GeometryType.COLLISION, package_dirs=folders)
    except (RuntimeError, ValueError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ViewerError(f"{robot.path}: Pinocchio cannot load the robot's geometry: {message}") from None
    return visual, collision


def _color_int(rgb) -> int:
    r, g, b = (int(round(float(np.clip(c, 0.0, 1.0)) * 255)) for c in rgb[:3])
    return (r << 16) + (g << 8) + b


def mesh_parts(mesh_path: str):
    """A mesh file's parts as (vertices (n, 3), faces (m, 3), rgba in [0, 1]), via trimesh.

    Collada files with several materials render with parts missing in meshcat 0.3.2; sent part by
    part as triangle meshes, they render whole.
    """
    import trimesh

    scene = trimesh.load(mesh_path, force="scene")
    parts = []
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph[node]
        geometry = scene.geometry[name]
        if not hasattr(geometry, "faces") or len(geometry.faces) == 0:
            continue
        vertices = trimesh.transform_points(geometry.vertices, transform)
        parts.append((vertices, np.asarray(geometry.faces), _part_rgba(geometry)))
    return parts


def _part_rgba(geometry) -> np.ndarray:
    visual = geometry.visual
    color = None
    material = getattr(visual, "material", None)
    if material is not None:
        color = getattr(material, "main_color", None)
    if color is None:
        color = getattr(visual, "main_color", None)
    if color is None:
        return np.array([0.8, 0.8, 0.8, 1.0])
    return np.asarray(color, float) / 255.0


def parts_visualizer_class():
    """Pinocchio's ``MeshcatVisualizer`` subclassed so that mesh files are sent part by part
    (see :func:`mesh_parts`), each with its own colour unless the geometry overrides it.

    A function, so that Pinocchio and meshcat are imported only when a viewer is made.
    """
    mg = import_meshcat().geometry
    import pinocchio.visualize
    from pinocchio.visualize.meshcat_visualizer import hasMeshFileInfo

    class PartsMeshcatVisualizer(pinocchio.visualize.MeshcatVisualizer):
        """Pinocchio's MeshcatVisualizer, with mesh files sent part by part (see :func:`mesh_parts`)."""

        def loadViewerGeometryObject(self, geometry_object, geometry_type, color=None):
            if not hasMeshFileInfo(geometry_object):
                return super().loadViewerGeometryObject(geometry_object, geometry_type, color)
            try:
                parts = mesh_parts(geometry_object.meshPath)
            except Exception as exc:  # noqa: BLE001 - trimesh raises many kinds on bad files
                raise ViewerError(f"cannot read mesh {geometry_object.meshPath}: {exc}") from None
            node = self.viewer[self.getViewerNodeName(geometry_object, geometry_type)]
            for i, (vertices, faces, rgba) in enumerate(parts):
                if color is not None:
                    rgba = np.asarray(color, float)
                elif geometry_object.overrideMaterial:
                    rgba = np.asarray(geometry_object.meshColor, float)
                material = mg.MeshPhongMaterial(color=_color_int(rgba), opacity=float(rgba[3]))
                node[f"part{i}"].set_object(mg.TriangularMeshGeometry(vertices, faces), material)

    return PartsMeshcatVisualizer
