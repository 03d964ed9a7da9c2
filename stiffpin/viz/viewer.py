"""The viewer: a robot and its stiffness drawn in Meshcat, shown, streamed, animated and saved.

:class:`Viewer` ties the pieces: a :class:`~stiffpin.viz.server.Server`, the robot's geometry
(:mod:`stiffpin.viz.meshes`) sent through Pinocchio's visualizer, and the stiffness nodes placed
as :func:`stiffpin.viz.scene.drawing` says. (:func:`stiffpin.viz.show` makes one, or the interactive one, and draws a configuration.)
"""

from __future__ import annotations

import contextlib
import math
import os
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from stiffpin.exceptions import ConfigurationError, SkippedMeshWarning, ViewerError
from stiffpin.request import ToolPoint
from stiffpin.viz.meshes import allowed_meshes, geometry_models, parts_visualizer_class
from stiffpin.viz.scene import (
    COLORS,
    ROOT,
    SLOTS,
    Drawing,
    EllipsoidScale,
    auto_scale,
    camera_placement,
    drawing,
    legend_placements,
    scale_with_sizes,
    skeleton,
    split_transform,
)
from stiffpin.viz.server import SERVER_TIMEOUT, Server, import_meshcat


class Viewer:
    """A robot and its stiffness in a Meshcat viewer. Make one with :func:`show`.

    Parameters
    ----------
    robot: a :class:`stiffpin.model.Robot` or :class:`stiffpin.parallel.ParallelRobot`.
    host: the address the web server listens on (default 127.0.0.1: this machine only).
    port: the web server's port (default: the first free one from 7000).
    force, torque: the ellipsoid scales F [N] and M [N·m] (default: automatic, see
        :func:`~stiffpin.viz.scene.auto_scale`).
    legs: draw each leg's contribution (parallel robots).
    visual_model, collision_model: Pinocchio geometry models of ``robot.model`` (default: built
        from the robot's URDF by :func:`~stiffpin.viz.meshes.geometry_models`).
    ellipsoid_opacity: of the translational ellipsoid (default 1: opaque, so that its unlit
        colour is exact on screen).
    mesh_dirs: folders besides the URDF's package tree that mesh files may be read from
        (:func:`~stiffpin.viz.meshes.allowed_meshes`).

    Attributes
    ----------
    url: the page to open in a browser.
    result: the :class:`~stiffpin.analysis.StiffnessResult` drawn last.
    scale: the :class:`~stiffpin.viz.scene.EllipsoidScale` of the ellipsoids.
    meshcat: the ``meshcat.Visualizer`` (root ``/meshcat``); stiffpin's nodes are below
        ``/meshcat/stiffpin``, the robot's below ``/meshcat/pinocchio``.
    visualizer: Pinocchio's ``MeshcatVisualizer`` that draws the robot: its ``model``, ``data``,
        ``visual_model`` and ``visual_data`` hold the robot's kinematics and geometry placements
        as last displayed.
    server: the :class:`~stiffpin.viz.server.Server` (``server.process`` is the server process).
    leg_tips: the legs whose contributions are drawn.
    skeleton: True when the URDF has no visual geometry and the robot is drawn as a skeleton
        (:func:`add_skeleton`).
    camera_target: array, shape (3,) [m], world: the point the camera orbits (the endpoint or
        platform at the first configuration shown); ``camera_distance`` [m] its distance.
    legend: the lines of text drawn in the scene (what each colour means, with F and M).
    tool: the tool point whose stiffness is drawn (``tcp=``, as ``robot.analyze`` takes it), or None.
    skipped_meshes: the mesh files of the URDF that are not drawn, as (file name as written,
        reason) pairs (:func:`~stiffpin.viz.meshes.allowed_meshes`); when there are any the
        viewer also warns once (:class:`~stiffpin.exceptions.SkippedMeshWarning`). Empty where
        ``visual_model`` is given.
    """

    def __init__(
        self,
        robot,
        *,
        host: str = "127.0.0.1",
        port: int | None = None,
        force: float | None = None,
        torque: float | None = None,
        legs: bool = True,
        visual_model=None,
        collision_model=None,
        ellipsoid_opacity: float = 1.0,
        mesh_dirs=(),
        tcp=None,
    ):
        self.robot = robot
        #: The tool point whose stiffness is drawn (:class:`~stiffpin.request.ToolPoint`), or None: the frame's origin.
        self.tool = ToolPoint.of(tcp)
        self._fixed_scale = (force, torque)
        for name, value in (("force", force), ("torque", torque)):
            if value is not None and not (value > 0 and math.isfinite(value)):
                raise ConfigurationError(f"the ellipsoid {name} scale must be a positive number, got {value!r}")
        self.skipped_meshes: list[tuple[str, str]] = []
        if visual_model is None:
            _, self.skipped_meshes = allowed_meshes(robot, mesh_dirs)
            visual_model, collision_model = geometry_models(robot, mesh_dirs)
            if self.skipped_meshes:
                name, reason = self.skipped_meshes[0]
                more = f" and {len(self.skipped_meshes) - 1} more" if len(self.skipped_meshes) > 1 else ""
                warnings.warn(SkippedMeshWarning(f"{robot.path}: mesh {name!r} is not drawn: {reason}{more} (Viewer.skipped_meshes lists "
                                                 "them; pass mesh_dirs=[FOLDER] to allow a folder)"), stacklevel=2)
        #: Whether the robot is drawn as a skeleton (its URDF has no visual geometry).
        self.skeleton = len(visual_model.geometryObjects) == 0
        if self.skeleton:
            add_skeleton(robot, visual_model)
        self.server = Server(host, port)
        try:
            self.meshcat = self.server.connect()
            self.url = self.server.web_url
            self.visualizer = parts_visualizer_class()(robot.model, collision_model, visual_model)
            self._guard(self.visualizer.initViewer, viewer=self.meshcat)
            self._guard(self.visualizer.loadViewerModel, rootNodeName="pinocchio")
            self.leg_tips = tuple(leg.tip for leg in robot.legs) if legs else ()
            self._built = False
            self.result = None
            self.scale = None
            self.camera_target, self.camera_distance, self.legend = None, None, []
            self._opacity = float(ellipsoid_opacity)
            self._deflected = None  # show_loaded's DeflectedRobot
        except BaseException:
            self.server.stop()
            raise

    # -- plumbing

    def _guard(self, fn, *args, **kwargs):
        import zmq

        try:
            return fn(*args, **kwargs)
        except zmq.Again:
            raise ViewerError(f"the Meshcat server at {self.server.zmq_url} did not answer within {SERVER_TIMEOUT:g} s") from None

    def _node(self, path: str):
        return self.meshcat[f"{ROOT}/{path}"]

    # -- configurations

    def analyze(self, q=None, *, pose=None, actuators=None, reference=None):
        """The robot's analysis at a configuration, a pose or (parallel robots) actuator values, at
        the viewer's tool point (``reference``: the poses' reference configuration, default the robot's).
        """
        return self.robot.analyze(q, pose=pose, actuators=actuators, reference=reference, tcp=self.tool)

    def _build(self, scale: EllipsoidScale):
        """Send every static object once: ellipsoid shapes, arrows, bars, scale labels."""
        mg = import_meshcat().geometry

        self.scale = scale
        self._node("ellipsoid").delete()
        self._sent = {}  # path -> (transform, visible) last sent, so updates send only changes
        l = self.robot.characteristic_length
        # Translational: a solid unlit surface; rotational: unlit lines, so it hides neither.
        self._node("ellipsoid/translational/shape")["surface"].set_object(
            mg.Sphere(1.0), mg.MeshBasicMaterial(color=COLORS["translational"], opacity=self._opacity)
        )
        self._node("ellipsoid/rotational/shape")["surface"].set_object(
            mg.Sphere(1.0), mg.MeshBasicMaterial(color=COLORS["rotational"], wireframe=True)
        )
        for block, label in scale.labels().items():
            self._node(f"ellipsoid/{block}/{label}").set_object(mg.Sphere(1e-6), mg.MeshBasicMaterial(color=COLORS[block]))
        radius = 0.006 * l
        for i in range(SLOTS):
            bar = self._node(f"free_motions/rotations/{i}")
            bar["axis"].set_object(mg.Cylinder(1.0, radius), mg.MeshBasicMaterial(color=COLORS["rotation_axis"]))
            arrow = self._node(f"free_motions/translations/{i}")
            arrow["shaft"].set_object(mg.Cylinder(1.0, radius), mg.MeshBasicMaterial(color=COLORS["translation_arrow"]))
            head = np.eye(4)
            head[1, 3] = 0.5
            arrow["head"].set_object(
                mg.Cylinder(0.15, 0.0, radiusTop=0.0, radiusBottom=3 * radius), mg.MeshBasicMaterial(color=COLORS["translation_arrow"])
            )
            arrow["head"].set_transform(head)
        for tip in self.leg_tips:
            for i in range(SLOTS):
                self._node(f"legs/{tip}/{i}")["bar"].set_object(mg.Cylinder(1.0, 0.6 * radius), mg.MeshBasicMaterial(color=COLORS["leg"]))
        self._built = True

    def _scale_for(self, results) -> EllipsoidScale:
        l = self.robot.characteristic_length
        auto = auto_scale(results, l)
        force, torque = self._fixed_scale
        return scale_with_sizes(EllipsoidScale(force or auto.force, torque or auto.torque), results[0], l)

    def _joint_origins(self, result) -> np.ndarray:
        """The world positions [m] of every joint's origin and of the base at a result's configuration."""
        import pinocchio as pin

        model = self.robot.model
        data = model.createData()
        pin.forwardKinematics(model, data, np.asarray(result.configuration))
        return np.array([np.zeros(3), *(data.oMi[j].translation for j in range(1, model.njoints))])

    def _draw_legend(self, result):
        """The legend as text planes above the robot, facing the camera: what each colour means."""
        mg = import_meshcat().geometry

        self._node("legend").delete()
        target = np.asarray(result.placement)[:3, 3]
        distance = self.camera_distance or camera_placement(target, self._joint_origins(result))[1]
        self.legend = self.scale.legend(singular=result.singular, legs=bool(self.leg_tips))
        # One font size for every line: the longest fits the 256-pixel canvas (meshcat's).
        font = int(min(48, 256 / (0.52 * max(len(t) for t in self.legend))))
        for i, (text, T) in enumerate(zip(self.legend, legend_placements(target, distance, len(self.legend)))):
            texture = mg.GenericTexture({"type": "_text", "text": text, "font_size": font, "font_face": "sans-serif"})
            material = mg.MeshBasicMaterial(map=texture, transparent=True, depthWrite=False)
            node = self._node(f"legend/{i}")
            node.set_object(_plane(), material)
            node.set_transform(T)

    def _frame_camera(self, result):
        """Aim the camera at the endpoint (platform) from the front right, above, at a distance
        that frames every joint (:func:`~stiffpin.viz.scene.camera_placement`).

        meshcat 0.3.2's orbit controls always look at the three.js origin and cannot be retargeted
        through its commands; so the scene (root node ``/``, whose transform also turns meshcat's
        z-up world into three.js's y-up) is translated by -target, and the camera subtree
        (``/Cameras``) by +target, which leaves the camera where it was: the orbit centre is then
        the target. The camera's position is set on ``/Cameras/default/rotated/<object>`` in
        three.js y-up axes (Pinocchio's camera helpers fail with this version).
        """
        target = np.asarray(result.placement)[:3, 3].astype(float)
        position, distance = camera_placement(target, self._joint_origins(result))
        z_up_to_y_up = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]])
        shift = np.eye(4)
        shift[:3, 3] = -target
        self.meshcat["/"].set_transform(z_up_to_y_up @ shift)
        shift[:3, 3] = target
        self.meshcat["/Cameras"].set_transform(shift)
        self.meshcat["/Cameras/default"].set_transform(np.eye(4))
        offset = position - target
        # The camera's own position is in three.js y-up axes: world (x, y, z) -> (x, z, -y).
        self.meshcat["/Cameras/default/rotated/<object>"].set_property("position", [float(offset[0]), float(offset[2]), float(-offset[1])])
        self.camera_target, self.camera_distance = target, float(distance)

    def _apply(self, draw: Drawing):
        """Send the transforms and visibilities that changed since the last call."""
        for path, (T, visible) in draw.nodes.items():
            node = self._node(path)
            last_T, last_visible = self._sent.get(path, (None, None))
            if T is not None and (last_T is None or not np.array_equal(T, last_T)):
                node.set_transform(T)
                last_T = T
            if visible != last_visible:
                node.set_property("visible", bool(visible))
            self._sent[path] = (last_T, visible)

    def _display_robot(self, q: np.ndarray):
        self._guard(self.visualizer.display, q)

    def show(self, q=None, *, pose=None, actuators=None, reference=None, frame_camera: bool = True):
        """Draw the robot and its stiffness at a configuration (the first call sends the meshes)."""
        result = self.analyze(q, pose=pose, actuators=actuators, reference=reference)
        self.draw(result, frame_camera=frame_camera)
        return result

    def _draw(self, result):
        self._display_robot(np.asarray(result.configuration))
        self._guard(self._apply, drawing(result, self.scale, self.robot.characteristic_length, self.leg_tips))
        self.result = result
        if self._deflected is not None:
            self._deflected.follow(result)

    def draw(self, result, *, frame_camera: bool = True) -> None:
        """Draw a result computed elsewhere (e.g. ``robot.analyze(..., reference=...)``) at the
        ellipsoid scale in use; the first call sends the meshes, the camera and the legend.
        """
        if not self._built:
            self._guard(self._build, self._scale_for([result]))
            if frame_camera:
                self._guard(self._frame_camera, result)
            self._guard(self._draw_legend, result)
        self._draw(result)

    def show_loaded(self, loaded, *, exaggerate: float):
        """Draw the robot and its stiffness at a loaded equilibrium's commands (``loaded``, from
        ``robot.equilibrium``) and beside it the deflected robot magnified ``exaggerate`` = N times
        (group ``"loaded"``; :class:`~stiffpin.viz.deflected.DeflectedRobot`). Later configurations
        redraw it at their own equilibrium under the same load. Returns the
        :class:`~stiffpin.viz.deflected.Exaggeration` drawn.

        Raises
        ------
        ConfigurationError: before anything is drawn, where the springs leave twists rigid at the
            commands (``loaded.unloaded`` a compliance, or None): the viewer draws a stiffness
            (:func:`~stiffpin.viz.deflected.checked_drawable`); or a bad ``exaggerate``.
        """
        from stiffpin.viz.deflected import checked_drawable, checked_factor

        unloaded = checked_drawable(loaded)
        checked_factor(exaggerate)
        self.deflected_robot().load(loaded, exaggerate)
        self.draw(unloaded)
        return self.exaggeration

    def deflected_robot(self):
        """The :class:`~stiffpin.viz.deflected.DeflectedRobot` of this scene (its nodes sent at the first call)."""
        from stiffpin.viz.deflected import DeflectedRobot

        if self._deflected is None:
            self._deflected = DeflectedRobot(self, self._guard)
        return self._deflected

    @property
    def exaggeration(self):
        """The :class:`~stiffpin.viz.deflected.Exaggeration` drawn last (None: none)."""
        return None if self._deflected is None else self._deflected.exaggeration

    def set_scale(self, force: float | None = None, torque: float | None = None) -> EllipsoidScale:
        """Redraw the ellipsoids at new scales F [N] and M [N·m] (None keeps one); returns the scale.

        The ellipsoid nodes are sent anew, so their groups are visible again.
        """
        for name, value in (("force", force), ("torque", torque)):
            if value is not None and not (value > 0 and math.isfinite(value)):
                raise ConfigurationError(f"the ellipsoid {name} scale must be a positive number, got {value!r}")
        if self.result is None:
            raise ConfigurationError("show a configuration before setting the ellipsoid scales")
        scale = EllipsoidScale(float(force or self.scale.force), float(torque or self.scale.torque))
        self._fixed_scale = (scale.force, scale.torque)
        self._guard(self._build, scale)
        self._guard(self._draw_legend, self.result)  # it names F and M
        self._draw(self.result)
        return scale

    def update(self, q=None, *, pose=None, actuators=None, reference=None):
        """Stream a new configuration: moves the robot, ellipsoids and arrows; sends no mesh.

        Parameters
        ----------
        q: joint values (a mapping or an array in Pinocchio's order); for a parallel robot a
            closed configuration, or a platform pose given as ``pose=`` (x, y, z, roll, pitch,
            yaw) [m, rad] or a 4x4 matrix, or ``actuators=``.
        reference: a pose's reference configuration (a mapping or a q; default the robot's).

        Returns
        -------
        the :class:`~stiffpin.analysis.StiffnessResult` drawn. The ellipsoid scale stays the one
        of the first configuration shown.
        """
        if not self._built:
            return self.show(q, pose=pose, actuators=actuators, reference=reference)
        result = self.analyze(q, pose=pose, actuators=actuators, reference=reference)
        self._draw(result)
        return result

    def set_visible(self, group: str, visible: bool) -> None:
        """Show or hide a group: ``"ellipsoid/translational"``, ``"ellipsoid/rotational"``,
        ``"free_motions"``, ``"legs"``, ``"legs/<tip>"``, ``"legend"``, ``"robot"`` or ``"loaded"``
        (the deflected robot of :meth:`show_loaded`; hide ``"robot"`` to see it alone).
        """
        node = self.meshcat["pinocchio"] if group == "robot" else self._node(group)
        self._guard(node.set_property, "visible", bool(visible))

    def animate(self, configurations: Sequence, *, kind: str = "q", times: Sequence[float] | None = None, fps: int = 30, play: bool = True):
        """Turn a sequence of configurations into a Meshcat animation, scrubbed with the time slider.

        Parameters
        ----------
        configurations: joint configurations (``kind="q"``: mappings or arrays), platform poses
            (``kind="pose"``: (x, y, z, roll, pitch, yaw) or 4x4), or actuator mappings
            (``kind="actuators"``).
        times: the time [s] of each configuration (increasing); default 0.1 s apart.
        fps: the animation's frame rate [1/s].
        play: play once at once, then hold the last frame (meshcat 0.3.2's time slider moves the
            scene only once the animation has been played).

        Returns
        -------
        list of the :class:`~stiffpin.analysis.StiffnessResult` at each configuration.
        """
        import pinocchio as pin

        meshcat = import_meshcat()
        if kind not in ("q", "pose", "actuators"):
            raise ConfigurationError(f"kind={kind!r}; choose 'q', 'pose' or 'actuators'")
        configurations = list(configurations)
        if not configurations:
            raise ConfigurationError("an animation needs at least one configuration")
        if times is None:
            times = [0.1 * i for i in range(len(configurations))]
        times = [float(t) for t in times]
        if len(times) != len(configurations) or any(b <= a for a, b in zip(times, times[1:])):
            raise ConfigurationError("animation times must be increasing, one per configuration")
        results = []
        for c in configurations:
            results.append(self.analyze(**{kind: c}))
        if not self._built:
            self._guard(self._build, self._scale_for(results))
            self._guard(self._frame_camera, results[0])
            self._guard(self._draw_legend, results[0])
        animation = meshcat.animation.Animation(default_framerate=fps)
        vis = self.visualizer
        model, data, gmodel, gdata = vis.model, vis.data, vis.visual_model, vis.visual_data
        l = self.robot.characteristic_length
        for t, result in zip(times, results):
            frame = int(round((t - times[0]) * fps))
            with animation.at_frame(self.meshcat, frame) as f:
                pin.forwardKinematics(model, data, np.asarray(result.configuration))
                pin.updateGeometryPlacements(model, data, gmodel, gdata)
                for g, geometry in enumerate(gmodel.geometryObjects):
                    name = vis.getViewerNodeName(geometry, pin.GeometryType.VISUAL)
                    f[name].set_transform(gdata.oMg[g].homogeneous)
                for path, (T, visible) in sorted(drawing(result, self.scale, l, self.leg_tips).nodes.items()):
                    node = f[f"{ROOT}/{path}"]
                    if T is not None:
                        _set_animated_transform(node, T)
                    node.set_property("visible", "boolean", bool(visible))
        self._sent = {}  # the animation's keys now drive these nodes: send everything next time
        self._draw(results[0])
        self._guard(self.meshcat.set_animation, animation, play=play)
        return results

    def static_html(self) -> str:
        """The scene as one self-contained HTML page (Meshcat's static export), opens offline."""
        return self._guard(self.meshcat.static_html)

    def save_html(self, path: str | os.PathLike) -> Path:
        """Write :meth:`static_html` to ``path`` atomically."""
        from stiffpin.io import atomic_write

        return atomic_write(path, self.static_html())

    def close(self) -> None:
        """Stop the server (idempotent). ``meshcat.Visualizer.close`` is broken in 0.3.2."""
        with contextlib.suppress(Exception):
            self.meshcat.window.zmq_socket.close(linger=0)
        self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _plane():
    """three.js's PlaneGeometry, 1 x 1 in its local x, y (meshcat 0.3.2 has no plane class)."""
    mg = import_meshcat().geometry

    class Plane(mg.Geometry):
        def lower(self, object_data):
            return {"uuid": self.uuid, "type": "PlaneGeometry", "width": 1.0, "height": 1.0}

    return Plane()


#: Colours (RGBA) of a skeleton's link segments and joint axes.
SKELETON_COLORS = {"link": (0.35, 0.35, 0.4, 1.0), "axis": (0.95, 0.55, 0.1, 1.0)}


def add_skeleton(robot, visual_model) -> None:
    """Draw a robot without visual geometry: add to ``visual_model`` a cylinder from each joint's
    origin to each child joint's (grey) and one along each joint's axis (orange), fixed to the
    joints so that they move with the configuration (:func:`~stiffpin.viz.scene.skeleton`).
    """
    import coal
    import pinocchio as pin

    model = robot.model
    axes = [None] + [_motion_axis(model, j) if model.joints[j].nv == 1 else None for j in range(1, model.njoints)]
    # Links' frames not at a joint's origin (a tool frame past the last joint), joined to their joint.
    childless = set(range(1, model.njoints)) - set(model.parents[1:])
    ends, seen = [], set()
    for frame in model.frames:
        offset = frame.placement.translation
        key = (int(frame.parentJoint), *np.round(offset, 9))
        if frame.type == pin.FrameType.BODY and (frame.parentJoint in childless or frame.parentJoint == 0) and key not in seen:
            seen.add(key)
            ends.append((int(frame.parentJoint), offset.copy(), frame.name))
    segments = skeleton([p.homogeneous for p in model.jointPlacements], list(model.parents), axes, list(model.names),
                        robot.characteristic_length, ends)
    for seg in segments:
        geometry = pin.GeometryObject(seg.name, seg.joint, pin.SE3(seg.placement), coal.Cylinder(seg.radius, seg.length))
        geometry.meshColor = np.array(SKELETON_COLORS[seg.kind])
        geometry.overrideMaterial = True
        visual_model.addGeometryObject(geometry)


def _motion_axis(model, j: int) -> np.ndarray:
    """The axis (3,) of a one-degree-of-freedom joint in its own frame, from its motion subspace:
    the angular part for a revolute joint, the linear part for a prismatic one.
    """
    import pinocchio as pin

    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    # (6, nv); Pinocchio hands a (6,) array when nv = 1 (a one-joint robot)
    J = np.reshape(pin.getJointJacobian(model, data, j, pin.LOCAL), (6, model.nv))[:, model.joints[j].idx_v]
    return J[3:] if np.linalg.norm(J[3:]) > 1e-12 else J[:3]


def _set_animated_transform(node, T: np.ndarray) -> None:
    """Animation keys for a transform R diag(s) + p: position, quaternion and scale tracks."""
    js_quaternion = import_meshcat().animation.js_quaternion

    position, R, s = split_transform(T)
    M = np.eye(4)
    M[:3, :3] = R
    node.set_property("position", "vector3", [float(x) for x in position])
    node.set_property("quaternion", "quaternion", [float(x) for x in js_quaternion(M)])
    node.set_property("scale", "vector3", [float(x) for x in s])
