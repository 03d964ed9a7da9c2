"""The deflected robot, magnified: a loaded equilibrium drawn beside the unloaded robot.

The loaded joint values differ from the commanded ones by the joint springs' deflections and the
passive joints' motions, δq = q_loaded ⊖ q_commanded; the robot drawn at ``q_commanded ⊕ N δq``
shows them N times larger (``⊕``, ``⊖``: Pinocchio's ``integrate`` and ``difference``, plain sums
for revolute and prismatic joints). The visual model is ``robot.model``'s, which has no
coordinate for a link spring (a 6-D spring inside a link): so the link springs' part of the
deflection is not in the drawn geometry, and the endpoint's whole deflection twist (p - p0,
log3(R R0^T)) times N is drawn as a marker at ``p0 + N (p - p0)``, rotated by ``exp(N log3(R
R0^T))``, with an arrow from the unloaded endpoint. With joint springs and passive joints only,
the marker and the drawn robot's endpoint agree to first order in N δq.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stiffpin.exceptions import ConfigurationError, StiffpinError
from stiffpin.viz.scene import ROOT

#: Scene path (below /meshcat) of the deflected robot's group: its geometry under ``robot``, the
#: endpoint marker under ``endpoint`` and the arrow under ``arrow``.
LOADED_ROOT = f"{ROOT}/loaded"
#: Colour (RGBA) of the deflected robot and its marker: orange, half transparent.
LOADED_COLOR = (1.0, 0.5, 0.0, 0.5)
#: The endpoint's deflection drawn by the automatic magnification, at most this fraction of the
#: robot's size (the characteristic length).
AUTOMATIC_SIZE = 0.1


def checked_factor(exaggerate) -> float:
    """``exaggerate`` as a positive finite float (the magnification N)."""
    try:
        factor = float(exaggerate)
    except (TypeError, ValueError):
        factor = math.nan
    if not (math.isfinite(factor) and factor > 0):
        raise ConfigurationError(f"the exaggeration must be a positive number (e.g. 100), got {exaggerate!r}")
    return factor


def exaggerated_configuration(model, commands: np.ndarray, configuration: np.ndarray, factor: float) -> np.ndarray:
    """``commands ⊕ factor (configuration ⊖ commands)``: shape (nq,), the user q of ``model``."""
    import pinocchio as pin

    commands = np.asarray(commands, float)
    return pin.integrate(model, commands, factor * pin.difference(model, commands, np.asarray(configuration, float)))


def exaggerated_placement(unloaded_placement: np.ndarray, deflection: np.ndarray, factor: float) -> np.ndarray:
    """The endpoint moved by ``factor`` times its deflection twist: array, shape (4, 4), world.

    ``deflection``: (p - p0, log3(R R0^T)) [m, rad], world-aligned axes
    (:attr:`~stiffpin.loaded.LoadedResult.deflection`).
    """
    import pinocchio as pin

    T0 = np.asarray(unloaded_placement, float)
    d = factor * np.asarray(deflection, float)
    T = np.eye(4)
    T[:3, :3] = pin.exp3(d[3:]) @ T0[:3, :3]
    T[:3, 3] = T0[:3, 3] + d[:3]
    return T


@dataclass(frozen=True)
class Exaggeration:
    """A loaded equilibrium as drawn: the magnified configuration and endpoint.

    factor: N, the magnification.
    loaded: the :class:`~stiffpin.loaded.LoadedResult`.
    configuration: array, shape (nq,), ``commands ⊕ N δq`` (user q), the deflected robot drawn.
    endpoint: array, shape (4, 4), world: the marker, the endpoint moved by N times its deflection.
    link_springs: whether the robot has link springs, whose part of the deflection only the
        marker shows.
    """

    factor: float
    loaded: object
    configuration: np.ndarray
    endpoint: np.ndarray
    link_springs: bool

    def describe(self) -> str:
        """One line for the command line: the scale and what carries it."""
        size = 1e3 * self.loaded.translation
        text = (f"deflected robot (orange): joint-spring deflections and passive-joint motions x {self.factor:g}; endpoint marker: "
                f"its deflection twist x {self.factor:g} (|d| = {size:.4g} mm, drawn as {self.factor * size:.4g} mm)")
        if self.link_springs:
            text += "; the link springs' part is in the marker only (the geometry cannot follow a link spring)"
        if self.loaded.stability == "unstable":
            text += "; WARNING: the loaded equilibrium is unstable"
        return text


def exaggeration(robot, loaded, factor: float) -> Exaggeration:
    """What :class:`DeflectedRobot` draws for ``loaded`` (from ``robot.equilibrium``) magnified ``factor`` times."""
    factor = checked_factor(factor)
    q = exaggerated_configuration(robot.model, loaded.commands, loaded.configuration, factor)
    T = exaggerated_placement(loaded.unloaded_placement, loaded.deflection, factor)
    return Exaggeration(factor, loaded, q, T, bool(robot.annotations.link_springs))


def automatic_factor(loaded, characteristic_length: float) -> float:
    """A round magnification (1, 2 or 5 x 10^n) that draws the endpoint's deflection at most
    :data:`AUTOMATIC_SIZE` of the robot's size ``characteristic_length`` [m]; 1 where the
    deflection is that large already, or none.
    """
    from stiffpin.viz.scene import nice_floor

    size = float(loaded.translation)
    return max(1.0, nice_floor(AUTOMATIC_SIZE * characteristic_length / size)) if size > 0 else 1.0


def checked_drawable(loaded):
    """``loaded.unloaded``, the stiffness the viewer draws at the commands, or one line on why
    there is none: the springs leave twists rigid there (a
    :class:`~stiffpin.analysis.ComplianceResult`), or leave twists rigid and motions free at once
    (None); the viewer draws a stiffness, as ``stiffpin view`` without a load.

    Raises
    ------
    ConfigurationError: no stiffness to draw.
    """
    unloaded = loaded.unloaded
    if unloaded is not None and getattr(unloaded, "stiffness", None) is not None:
        return unloaded
    if unloaded is None:
        why = "its springs leave twists rigid and motions free at once (neither a stiffness nor a compliance)"
    else:
        why = f"its springs leave {6 - int(unloaded.rank)} twist(s) rigid (a compliance, no stiffness to draw)"
    raise ConfigurationError(f"the viewer draws the unloaded stiffness at the commands beside the deflected robot, and at these commands {why}; "
                             "`stiffpin analyze --loaded` reports this equilibrium")


class DeflectedRobot:
    """The deflected robot's nodes in a viewer's scene: a second copy of the robot's geometry
    (Pinocchio's visualizer, root :data:`LOADED_ROOT` ``/robot``, in :data:`LOADED_COLOR`) and the
    endpoint marker with its arrow, and the load they are drawn under.

    viewer: the :class:`~stiffpin.viz.viewer.Viewer` whose scene, robot and geometry it uses.
    guard: calls a function, turning a Meshcat server that does not answer into a ViewerError.

    Attributes
    ----------
    active: whether the deflected robot is drawn (off: hidden, nothing solved).
    wrench: array, shape (6,) [N, N·m], the dead load at the endpoint (platform), world axes.
    gravity: the factor on the model's gravity (0: none).
    factor: the magnification N (None: chosen at the first equilibrium, :func:`automatic_factor`).
    loaded: the :class:`~stiffpin.loaded.LoadedResult` drawn, None where none was found.
    exaggeration: the :class:`Exaggeration` drawn, None while hidden.
    error: why no equilibrium was found at the configuration drawn (one line), else None.
    """

    def __init__(self, viewer, guard):
        from stiffpin.viz.meshes import parts_visualizer_class
        from stiffpin.viz.server import import_meshcat

        mg = import_meshcat().geometry
        self.viewer, self.guard = viewer, guard
        base = viewer.visualizer
        self.visualizer = parts_visualizer_class()(viewer.robot.model, base.collision_model, base.visual_model)
        guard(self.visualizer.initViewer, viewer=viewer.meshcat)
        guard(self.visualizer.loadViewerModel, rootNodeName=f"{LOADED_ROOT}/robot", visual_color=list(LOADED_COLOR))
        l = viewer.robot.characteristic_length
        color = int(255 * LOADED_COLOR[0]) << 16 | int(255 * LOADED_COLOR[1]) << 8 | int(255 * LOADED_COLOR[2])
        material = mg.MeshBasicMaterial(color=color)
        self.nodes = {name: viewer.meshcat[f"{LOADED_ROOT}/{name}"] for name in ("endpoint", "arrow")}
        self.nodes["endpoint"]["ball"].set_object(mg.Sphere(0.015 * l), material)
        self.nodes["arrow"]["shaft"].set_object(mg.Cylinder(1.0, 0.004 * l), material)
        self.exaggeration: Exaggeration | None = None
        self.factor, self.loaded, self.error = None, None, None
        self.active, self.wrench, self.gravity = False, np.zeros(6), 0.0
        self._shown = None  # what was last sent: the group's visibility

    def load(self, loaded, exaggerate) -> None:
        """Draw ``loaded`` magnified ``exaggerate`` times at the next :meth:`follow` of its
        commands, and later configurations under its wrench and gravity.
        """
        checked_drawable(loaded)
        self.factor, self.loaded, self.error = checked_factor(exaggerate), loaded, None
        self.active, self.wrench, self.gravity = True, np.array(loaded.wrench, float), float(loaded.gravity)

    def set_load(self, *, active: bool, wrench, gravity: float, exaggerate=None) -> None:
        """Draw (``active``) or hide the deflected robot under ``wrench`` [N, N·m] and ``gravity``
        (a factor), magnified ``exaggerate`` times (None: the factor in use, or one chosen at the
        first equilibrium), from the next :meth:`follow` on.
        """
        factor = None if exaggerate is None else checked_factor(exaggerate)
        wrench = np.array(wrench, float)
        if not (np.array_equal(wrench, self.wrench) and float(gravity) == self.gravity):
            self.loaded = None  # solved anew at the next follow
        self.active, self.wrench, self.gravity = bool(active), wrench, float(gravity)
        self.factor = factor or self.factor

    def follow(self, result) -> None:
        """Draw the deflected robot for the configuration of ``result`` (a StiffnessResult just
        drawn): the loaded equilibrium given, or the equilibrium there under the wrench and
        gravity (at the viewer's tool point); hidden where none is found (never a stale one, ``error`` says why) or while not
        :attr:`active`.
        """
        if not self.active:
            self.exaggeration, self.error = None, None
            self.set_visible(False)
            return
        q = np.asarray(result.configuration)
        if self.loaded is None or not np.array_equal(np.asarray(self.loaded.commands), q):
            try:
                self.loaded = self.viewer.robot.equilibrium(q, wrench=self.wrench, gravity=self.gravity, tcp=self.viewer.tool)
            except StiffpinError as exc:  # past a limit point or a bifurcation (EquilibriumError), or no convergence
                self.loaded, self.exaggeration, self.error = None, None, str(exc)
                self.set_visible(False)
                return
        if self.factor is None:
            self.factor = automatic_factor(self.loaded, self.viewer.robot.characteristic_length)
        self.error = None
        self.draw(exaggeration(self.viewer.robot, self.loaded, self.factor))

    def draw(self, drawn: Exaggeration) -> None:
        """Move the deflected robot to ``drawn.configuration``, the marker to ``drawn.endpoint``."""
        from stiffpin.viz.scene import arrow_transform

        self.guard(self.visualizer.display, np.asarray(drawn.configuration))
        start = np.asarray(drawn.loaded.unloaded_placement)[:3, 3]
        self.guard(self.nodes["endpoint"].set_transform, drawn.endpoint)
        self.guard(self.nodes["arrow"].set_transform, arrow_transform(start, drawn.endpoint[:3, 3]))
        self.set_visible(True)
        self.exaggeration = drawn

    def set_visible(self, visible: bool) -> None:
        """Show or hide the deflected robot and its marker (sent only when it changes)."""
        if self._shown is not bool(visible):
            self.guard(self.viewer.meshcat[LOADED_ROOT].set_property, "visible", bool(visible))
            self._shown = bool(visible)
