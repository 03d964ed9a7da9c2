"""Visualization in Meshcat: the robot, its stiffness ellipsoids and free motions, in a browser.

What is drawn (every group toggles in Meshcat's scene tree, under ``/meshcat/stiffpin``):

- ``ellipsoid/translational``: the **deflection ellipsoid under a force** of magnitude F [N]:
  the set of endpoint translations C_tt f [m] over all forces |f| = F, drawn at true size, where
  C_tt [m/N] is the translational block of the compliance (rotations free: the inverse of
  ``result.translational_stiffness()``). Its semi-axes are F / k_i along the principal
  directions, k_i [N/m] the principal translational stiffnesses. Equivalently: a drawn length
  per unit compliance, the *scale* F in m per (m/N), which is a force in newtons. Unlit magenta.
- ``ellipsoid/rotational``: the **rotation ellipsoid under a torque** of magnitude M [N·m]: the
  rotation vectors (axis times angle) C_rr m over all torques |m| = M, with 1 rad drawn as 1 m;
  semi-axes M / k_i [rad] along the principal axes of ``result.rotational_stiffness()``. Unlit
  yellow.
- ``free_motions/rotations/<i>``, ``free_motions/translations/<i>``: where the stiffness is
  singular the ellipsoid would be infinite; it is hidden and the free motions of
  ``result.free_screws()`` are drawn instead: a free rotation (or screw) as a red axis through
  its point, a free translation as a green arrow from the endpoint.
- ``legs/<tip>/<i>``: for parallel robots, each leg's contribution K_C^(i) to eq. (5): the lines
  of action of its principal wrenches (the eigenvectors of its stiffness in scaled units), each a
  teal bar along the line, centred on the point nearest the platform's reference point, whose
  length is proportional to that wrench's stiffness (the stiffest bar of the scene is half the
  characteristic length l).

F and M are chosen, unless given, as round numbers (1, 2 or 5 times a power of ten) that make the
largest semi-axis at most a quarter (translational) or a sixth (rotational) of the robot's
characteristic length; an animation keeps one scale for all its frames. The scales are in
:attr:`Viewer.scale` and in the scene tree, as the names of the ``scale`` nodes.

The server listens on 127.0.0.1 unless ``host`` says otherwise; its ZeroMQ command socket is
always on 127.0.0.1. It runs in a child process that stops with :meth:`Viewer.close`, at the
interpreter's exit, and by itself when its parent dies.

Here, in ``stiffpin.viz``, are what a user calls (:func:`show`, the viewers, :func:`drawing`, the
animations' :func:`sweep` and :func:`path_configurations`, the panel's :class:`ViewState` and
:func:`readout`); the other names stay in their modules, one idea each:

- :mod:`stiffpin.viz.scene`: the drawn geometry, NumPy only: ellipsoid matrices and scales, the
  free-motion axes and arrows, the legs' lines, colours (:func:`drawing` gives every transform);
- :mod:`stiffpin.viz.meshes`: the robot's geometry models and mesh files, and the Pinocchio
  visualizer that sends them part by part;
- :mod:`stiffpin.viz.server`: the Meshcat server process (host, port, start, stop, URLs);
- :mod:`stiffpin.viz.viewer`: :class:`Viewer`, which ties them together;
- :mod:`stiffpin.viz.launch`: :func:`show`, which starts a viewer (the interactive one by default);
- :mod:`stiffpin.viz.deflected`: the deflected robot magnified beside the unloaded one (:meth:`Viewer.show_loaded`);
- :mod:`stiffpin.viz.paths`: the configurations of a sweep or a table, for :meth:`Viewer.animate`;
- :mod:`stiffpin.viz.controls`: the control panel's sliders, state and readout, NumPy only;
- :mod:`stiffpin.viz.panel`: the interactive page, built from the package's ``page/panel.html``,
  ``panel.css`` and ``panel.js``;
- :mod:`stiffpin.viz.interactive`: :class:`InteractiveViewer` (what :func:`show` returns), the
  handle the page's controls call back into;
- :mod:`stiffpin.viz.pageserver`: the page's HTTP server, a thread of this process;
- :mod:`stiffpin.viz.hosts`: the Host and Origin checks of every request (DNS rebinding);
- :mod:`stiffpin.viz.pipelining`: an update's Meshcat commands sent back to back, then their replies.

Library use::

    import stiffpin, stiffpin.viz
    robot = stiffpin.load("models/planar_arm.urdf")
    viewer = stiffpin.viz.show(robot, {"shoulder": 0.4, "elbow": -0.8})
    print(viewer.url)                        # open it in a browser
    viewer.update({"shoulder": 0.5})         # moves robot and ellipsoids, no mesh re-sent
    print(viewer.page_url)                   # the scene with its controls
    viewer.set(q={"elbow": -0.6})            # what a slider does; the page follows
    print(viewer.state.joints, viewer.readout["rank"])
    viewer.close()
"""


from stiffpin.exceptions import ViewerError
from stiffpin.viz.controls import ViewState, readout
from stiffpin.viz.interactive import InteractiveViewer
from stiffpin.viz.launch import show
from stiffpin.viz.paths import path_configurations, sweep
from stiffpin.viz.scene import Drawing, EllipsoidScale, drawing
from stiffpin.viz.server import Server
from stiffpin.viz.viewer import Viewer

__all__ = [
    "Drawing",
    "EllipsoidScale",
    "InteractiveViewer",
    "Server",
    "ViewState",
    "Viewer",
    "ViewerError",
    "drawing",
    "path_configurations",
    "readout",
    "show",
    "sweep",
]
