"""Starting a viewer: :func:`show` picks the kind (with the control panel or without), starts it and
draws a configuration. Here, not in :mod:`stiffpin.viz.viewer`, so that the base class does not
know its subclass (:class:`~stiffpin.viz.interactive.InteractiveViewer` builds on
:class:`~stiffpin.viz.viewer.Viewer`, and this module on both).
"""

from __future__ import annotations

from stiffpin.viz.interactive import InteractiveViewer
from stiffpin.viz.viewer import Viewer


def show(robot, q=None, *, pose=None, actuators=None, reference=None, **options) -> Viewer:
    """Start a Meshcat server and show ``robot`` at a configuration with its stiffness.

    Parameters
    ----------
    robot: a :class:`stiffpin.model.Robot` or :class:`stiffpin.parallel.ParallelRobot`.
    q, pose, actuators, reference: the configuration, as for ``robot.analyze``.
    options: the keyword arguments of :class:`Viewer`: ``host`` (default 127.0.0.1: this machine
        only), ``port`` (default: the first free one from 7000), ``force`` and ``torque`` (the
        ellipsoid scales F [N] and M [N·m]; default automatic), ``legs`` (draw each leg's
        contribution; default True), ``visual_model`` and ``collision_model`` (Pinocchio geometry
        models; default built from the robot's URDF), ``ellipsoid_opacity``, ``tcp`` (a tool point
        fixed in the frame, as ``robot.analyze`` takes it: the ellipsoids drawn there); ``controls``
        (default True: also serve the control panel, see
        :class:`~stiffpin.viz.interactive.InteractiveViewer` for its options ``page_port``,
        ``translation_range``, ``rotation_range``, ``wrench``).

    Returns
    -------
    :class:`~stiffpin.viz.interactive.InteractiveViewer` (a :class:`Viewer` with the control
    panel at ``page_url``, ``state`` and ``set``), or a :class:`Viewer` with ``controls=False``;
    call ``close()`` (or use it in a ``with`` block) to stop the servers.
    """
    kind = InteractiveViewer if options.pop("controls", True) else Viewer
    viewer = kind(robot, **options)
    try:
        viewer.show(q, pose=pose, actuators=actuators, reference=reference)
    except BaseException:
        viewer.close()
        raise
    return viewer
