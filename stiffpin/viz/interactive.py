"""The interactive viewer: a page whose controls move the robot, and the handle they call back into.

:class:`InteractiveViewer` is a :class:`~stiffpin.viz.viewer.Viewer` that also serves the page of
:mod:`stiffpin.viz.panel` (the Meshcat scene in a frame, the control panel beside it) from a
small HTTP server in a thread of this process. A change of a control is one request, answered by
one call of :meth:`InteractiveViewer.set`: one ``robot.analyze`` when the configuration moved
(from the configuration shown as reference, so a drag follows one branch of the kinematics), then
``Viewer.draw``, which sends Meshcat only the transforms that changed. Planning code calls the
same :meth:`~InteractiveViewer.set` and reads :attr:`~InteractiveViewer.state`; the page follows
(it long-polls for new versions of the state).

The page's server (:mod:`stiffpin.viz.pageserver`) listens on the viewer's ``host`` (127.0.0.1
by default) and answers only requests whose ``Host`` and ``Origin`` headers name it.
"""

from __future__ import annotations

import contextlib
import math
import threading
from dataclasses import replace
from pathlib import Path

import numpy as np

from stiffpin.exceptions import ConfigurationError, StiffpinError
from stiffpin.metrics import checked_wrench
from stiffpin.spatial import POSE_COORDINATES
from stiffpin.viz import controls
from stiffpin.viz.pageserver import PageServer, checked_port
from stiffpin.viz.pipelining import PipelinedSocket, burst
from stiffpin.viz.server import SERVER_TIMEOUT
from stiffpin.viz.viewer import Viewer

#: [s] a page's request for a newer state waits at most this long.
POLL_TIMEOUT = 20.0


class InteractiveViewer(Viewer):
    """A :class:`Viewer` with a control panel page; :func:`stiffpin.viz.show` returns one.

    Parameters
    ----------
    robot, options: as for :class:`Viewer` (``host`` is also the page's address).
    page_port: the page's port (default: a free one the system picks).
    translation_range: half-range [m] of the pose sliders' x, y, z about the home pose (parallel
        robots; default :data:`~stiffpin.viz.controls.TRANSLATION_FRACTION` of the
        characteristic length).
    rotation_range: half-range [rad] of roll, pitch, yaw (default
        :data:`~stiffpin.viz.controls.ROTATION_RANGE`).
    wrench: (fx, fy, fz, mx, my, mz) [N, N·m] of the readout's deflection (default: the
        ellipsoid's force F along -z).

    Attributes
    ----------
    page_url: the page to open (the scene and its controls).
    url: Meshcat's own page (the scene alone), as for :class:`Viewer`.
    groups: the scene groups the panel toggles (:meth:`Viewer.set_visible` names).
    """

    def __init__(self, robot, *, page_port: int | None = None, translation_range: float | None = None, rotation_range: float | None = None,
                 wrench=None, **options):
        host = options.get("host", "127.0.0.1")
        # Checked before any server starts: a bad option is one line, nothing to stop.
        self._initial_wrench = None if wrench is None else tuple(float(x) for x in checked_wrench(wrench))
        if "pose" in robot.control_modes:  # pose sliders
            self.pose_ranges = controls.pose_ranges(robot, translation_range, rotation_range)
        page_port = checked_port(page_port)
        super().__init__(robot, **options)
        try:
            self._lock = threading.RLock()
            self._changed = threading.Condition(self._lock)
            self._state = None
            self._readout = None
            self._applying = False  # inside apply(): the page made this change and gets its answer
            self._pushed = 0  # the last version made from Python, which the pages are told of
            self.groups = ("robot", "ellipsoid/translational", "ellipsoid/rotational", "free_motions", *(("legs",) if self.leg_tips else ()),
                           "legend")
            if "pose" in robot.control_modes:
                from stiffpin.maps import home_pose

                self.home_pose = tuple(float(x) for x in home_pose(robot))
            self._pipe = PipelinedSocket(self.server.zmq_url, SERVER_TIMEOUT)  # each update's commands in one burst
            self.page_server = PageServer(self, host, page_port)
            self.page_url = self.page_server.url
        except BaseException:
            self.close()
            raise

    # -- the state --------------------------------------------------------------------------------

    @property
    def state(self) -> controls.ViewState | None:
        """The controls' state (:class:`~stiffpin.viz.controls.ViewState`); None before the first draw."""
        return self._state

    @property
    def readout(self) -> dict | None:
        """The panel's readout of the result drawn (:func:`stiffpin.viz.controls.readout`)."""
        return self._readout

    def _record(self, result, mode: str | None = None, *, wrench=None, visible=None, message=None, pose=None) -> None:
        """The state after drawing ``result``: a new version, and the pages told.

        ``pose``: the pose asked for (x, y, z, roll, pitch, yaw), kept as given (the solved one
        differs by the kinematics' round-off); default the result's.
        """
        robot, old = self.robot, self._state
        if old is None:
            mode = mode or robot.control_modes[0]
            wrench = wrench or self._initial_wrench or (0.0, 0.0, -self.scale.force, 0.0, 0.0, 0.0)
            visible = {g: True for g in self.groups} | (visible or {})
            old = controls.ViewState(mode=mode, q=result.configuration, wrench=wrench, visible=visible)
        q = np.asarray(result.configuration)
        fields = {"q": q, "force": self.scale.force, "torque": self.scale.torque, "message": message, "version": old.version + 1}
        if "q" not in robot.control_modes:  # a platform's pose and actuators
            fields["pose"] = tuple(float(x) for x in (result.extra["pose"] if pose is None else pose))
            fields["actuators"] = {a: float(q[robot.spaces.user_index(a)]) for a in robot.actuators}
        else:
            fields["joints"] = controls.joint_values(robot, q, controls.slider_joints(robot))
        if mode is not None:
            fields["mode"] = mode
        if wrench is not None:
            fields["wrench"] = tuple(float(x) for x in wrench)
        if visible is not None:
            fields["visible"] = {**old.visible, **visible}
        deflected = self._deflected
        if deflected is not None:  # the deflected robot owns its load's state
            fields.update(loaded=deflected.active, exaggerate=deflected.factor, gravity=deflected.gravity)
        with self._changed:
            self._state = replace(old, **fields)
            self._readout = controls.readout(result, self._state.wrench)
            if deflected is not None and deflected.active:
                self._readout["loaded"] = (controls.loaded_readout(deflected.exaggeration) if deflected.exaggeration is not None
                                           else controls.loaded_failure(deflected.wrench, deflected.gravity, deflected.error or "not solved"))
            self._notify()

    def _refused(self, message: str) -> None:
        with self._changed:
            self._state = replace(self._state, message=message, version=self._state.version + 1)
            self._notify()

    def _notify(self) -> None:
        """Tell the pages waiting for a change made from Python (the page's own come in its answers)."""
        if not self._applying:
            self._pushed = self._state.version
            self._changed.notify_all()

    # -- drawing (every path records the state) -------------------------------------------------------

    def analyze(self, q=None, *, pose=None, actuators=None, reference=None):
        """As :meth:`Viewer.analyze`; without ``reference`` a parallel robot's kinematics start
        from the configuration shown (a drag follows its branch).
        """
        if reference is None and self.robot.legs and self.result is not None and (pose is not None or actuators is not None):
            reference = self.result.configuration
        return super().analyze(q, pose=pose, actuators=actuators, reference=reference)

    @staticmethod
    def _mode_of(q, pose, actuators) -> str | None:
        return "pose" if pose is not None else "actuators" if actuators is not None else None

    @staticmethod
    def _pose_coordinates(pose):
        """A pose given as 6 coordinates, as a tuple; None for a matrix or no pose."""
        return tuple(float(x) for x in np.ravel(pose)) if pose is not None and np.size(pose) == 6 else None

    def show(self, q=None, *, pose=None, actuators=None, reference=None, frame_camera: bool = True):
        with self._lock:
            result = super().show(q, pose=pose, actuators=actuators, reference=reference, frame_camera=frame_camera)
            self._record(result, self._mode_of(q, pose, actuators), pose=self._pose_coordinates(pose))
            return result

    def show_loaded(self, loaded, *, exaggerate: float):
        """As :meth:`Viewer.show_loaded`, and the page's state set: its sliders at the commands, its
        wrench the load's, its readout the unloaded stiffness with the loaded equilibrium drawn
        (``readout["loaded"]``, :func:`~stiffpin.viz.controls.loaded_readout`), its loaded toggle
        on. A slider moved later redraws the deflected robot at its own equilibrium under the
        panel's wrench (the load's until changed).
        """
        with self._lock:
            drawn = super().show_loaded(loaded, exaggerate=exaggerate)
            self._record(loaded.unloaded, wrench=tuple(float(x) for x in loaded.wrench))
            return drawn

    def update(self, q=None, *, pose=None, actuators=None, reference=None):
        with self._lock:
            with burst(self.meshcat.window, self._pipe):
                result = super().update(q, pose=pose, actuators=actuators, reference=reference)
            self._record(result, self._mode_of(q, pose, actuators), pose=self._pose_coordinates(pose))
            return result

    def animate(self, configurations, **options):
        with self._lock:
            results = super().animate(configurations, **options)
            kind = options.get("kind", "q")
            self._record(results[0], None if kind == "q" else kind)
            return results

    def set_visible(self, group: str, visible: bool) -> None:
        with self._lock:
            super().set_visible(group, visible)
            if self._state is not None:
                self._record(self.result, visible={group: bool(visible)})

    def _merged(self, q, actuators) -> dict:
        """The configuration keywords with mappings merged into the state's values."""
        state = self._state
        if "q" not in self.robot.control_modes:
            if actuators is not None:
                return {"actuators": {**state.actuators, **actuators}}
            return {"q": q}
        if isinstance(q, dict):
            full = np.array(state.q, dtype=float)
            named = self.robot.configuration(q)  # checks the names and values
            for name in q:
                j = self.robot.model.joints[self.robot.model.getJointId(name)]
                full[j.idx_q : j.idx_q + j.nq] = named[j.idx_q : j.idx_q + j.nq]
            return {"q": full}
        return {"q": q}

    def set(self, q=None, *, pose=None, actuators=None, wrench=None, force=None, torque=None, visible=None, loaded=None, exaggerate=None,
            gravity=None):
        """Move the robot and change what the panel shows: the call the page's controls make.

        Parameters
        ----------
        q: joint values; a mapping {joint: value [rad or m]} changes only the joints it names
            (unlike :meth:`update`, where the others go to zero); an array is a whole
            configuration (Pinocchio's order).
        pose: the platform pose (x, y, z, roll, pitch, yaw) [m, rad] or a 4x4 matrix (parallel).
        actuators: {actuator: value}; those not named keep their values (parallel).
        wrench: (fx, fy, fz, mx, my, mz) [N, N·m] of the readout's deflection, and the dead load
            of the deflected robot.
        force, torque: the ellipsoid scales F [N], M [N·m].
        visible: {group: shown} for groups of :attr:`groups`.
        loaded: draw (True) or hide (False) the deflected robot: the equilibrium under the wrench
            (and gravity) at the configuration shown, magnified (``robot.equilibrium``; it is
            solved anew at each move and each new load). Where none is found (past a limit point
            or a bifurcation) the unloaded robot stays drawn and ``readout["loaded"]["error"]``
            says why in one line.
        exaggerate: the magnification N (> 0) of the deflected robot; by default a round number
            that draws the endpoint's deflection at most a tenth of the robot's size
            (:func:`~stiffpin.viz.deflected.automatic_factor`).
        gravity: whether the robot's weight is part of the load (True, False, or a factor >= 0
            on the model's gravity).

        Returns
        -------
        the :class:`~stiffpin.analysis.StiffnessResult` drawn.

        Raises
        ------
        StiffpinError: a configuration the robot cannot take (e.g. a :class:`KinematicsError`
            for an unreachable pose): the scene keeps the last valid one and ``state.message``
            says why.
        """
        with self._lock:
            if self._state is None:
                result = self.show(q, pose=pose, actuators=actuators)
                q = pose = actuators = None
            mode = self._mode_of(q, pose, actuators)
            try:
                if wrench is not None:
                    wrench = tuple(float(x) for x in checked_wrench(wrench))
                load = self._checked_load(loaded, exaggerate, gravity, wrench)
                unknown = set(visible or ()) - set(self.groups)
                if unknown:
                    raise ConfigurationError(f"no scene group {sorted(unknown)[0]!r}; the groups are {', '.join(self.groups)}")
                result = self.result
                if pose is not None:
                    result = self.analyze(pose=pose)
                elif q is not None or actuators is not None:
                    result = self.analyze(**self._merged(q, actuators))
                scale = (self.scale.force if force is None else force, self.scale.torque if torque is None else torque)
                if scale != (self.scale.force, self.scale.torque):
                    self.set_scale(*scale)  # checks them; sends the ellipsoids anew
                    visible = {**self._state.visible, **(visible or {})}
            except StiffpinError as exc:
                self._refused(str(exc))
                raise
            moved = result is not self.result
            with burst(self.meshcat.window, self._pipe):
                if load is not None:
                    self.deflected_robot().set_load(**load)
                if moved:
                    self.draw(result)  # the deflected robot follows
                elif load is not None:
                    self._deflected.follow(result)
                for group, shown in (visible or {}).items():
                    Viewer.set_visible(self, group, bool(shown))
            asked = self._pose_coordinates(pose) if moved else self._state.pose
            self._record(result, mode, wrench=wrench, visible=visible, pose=asked)
            return result

    def _checked_load(self, loaded, exaggerate, gravity, wrench) -> dict | None:
        """The deflected robot's load after a :meth:`set` (``DeflectedRobot.set_load`` keywords),
        checked; None where it does not change (no deflected robot, or a wrench alone while none).
        """
        if loaded is not None and not isinstance(loaded, bool | np.bool_):
            raise ConfigurationError(f"loaded: give True or False, got {loaded!r}")
        if gravity is not None:
            factor = float(gravity) if isinstance(gravity, bool | np.bool_ | int | float) else math.nan
            if not (math.isfinite(factor) and factor >= 0):
                raise ConfigurationError(f"gravity: give True, False or a factor >= 0 on the model's gravity, got {gravity!r}")
            gravity = factor
        if exaggerate is not None:
            from stiffpin.viz.deflected import checked_factor

            exaggerate = checked_factor(exaggerate)
        if self._deflected is None and loaded is None and exaggerate is None and gravity is None:
            return None
        d, state = self._deflected, self._state
        return {"active": bool(d is not None and d.active) if loaded is None else bool(loaded), "wrench": state.wrench if wrench is None else wrench,
                "gravity": (d.gravity if d is not None else state.gravity) if gravity is None else gravity, "exaggerate": exaggerate}

    # -- what the page asks ---------------------------------------------------------------------------

    def panel_spec(self, meshcat_url: str) -> dict:
        """The description of the controls the page is built from (:func:`stiffpin.viz.panel.page`)."""
        with self._lock:
            state, robot = self._state, self.robot
            make = {"pose": lambda: controls.pose_sliders(self.home_pose, state.pose, *self.pose_ranges),
                    "actuators": lambda: controls.joint_sliders(robot, robot.actuators, state.actuators),
                    "q": lambda: controls.joint_sliders(robot, controls.slider_joints(robot), state.joints)}
            sliders = {mode: make[mode]() for mode in robot.control_modes}
            return {"title": Path(str(robot.path)).name, "meshcat_url": meshcat_url,
                    "sliders": {m: [s.as_dict() for s in ss] for m, ss in sliders.items()}, "groups": list(self.groups),
                    "group_labels": {g: controls.GROUP_LABELS.get(g, g) for g in self.groups},
                    "pose_coordinates": list(POSE_COORDINATES), "state": state.as_dict(), "readout": self._readout,
                    "pushed": self._pushed}

    def answer(self) -> dict:
        """The page's view of the handle: ``{"state", "readout", "pushed"}``, ``pushed`` the last
        version made from Python (not by a page's request).
        """
        with self._lock:
            return {"state": self._state.as_dict(), "readout": self._readout, "pushed": self._pushed}

    def wait_for_change(self, since: int, timeout: float = POLL_TIMEOUT) -> dict:
        """:meth:`answer` once a change made from Python is past version ``since`` (or after
        ``timeout`` [s], or when the server stops).
        """
        with self._changed:
            self._changed.wait_for(lambda: self._pushed > since or not self.page_server.running, timeout)
            return self.answer()

    def apply(self, request: dict) -> dict:
        """Apply what the page's controls send and answer with the new state and readout.

        Parameters
        ----------
        request: {"mode": "q" | "pose" | "actuators", "values": {slider name: value}, "wrench":
            6 numbers, "force", "torque", "visible": {group: bool}, "loaded": bool, "exaggerate":
            a number or null, "gravity": bool}; each key optional. Only what differs from the state
            is applied: a configuration that moved is one analysis (and one equilibrium while
            ``loaded``).

        Returns
        -------
        {"ok": bool, "state", "readout"}: on a refused configuration ``ok`` is False, the state
        (and the scene) the last valid one, and ``state["message"]`` says why.
        """
        _check_request_shape(request)
        with self._lock:
            state = self._state
            kwargs = {}
            self._applying = True
            try:
                mode = request.get("mode", state.mode)
                allowed = self.robot.control_modes
                if mode not in allowed:
                    raise ConfigurationError(f"mode {mode!r}: this robot's sliders are {' or '.join(allowed)}")
                values = _numbers(request.get("values") or {}, "slider")
                if values and values != state.values(mode):
                    if mode == "pose":
                        missing = [c for c in POSE_COORDINATES if c not in values]
                        if missing:
                            raise ConfigurationError(f"the pose needs {', '.join(missing)}")
                        kwargs["pose"] = [values[c] for c in POSE_COORDINATES]
                    else:
                        kwargs[mode if mode == "actuators" else "q"] = values
                for key in ("force", "torque"):
                    if key in request and request[key] != getattr(state, key):
                        kwargs[key] = _numbers({key: request[key]}, "scale")[key]
                if "wrench" in request and tuple(request["wrench"] or ()) != state.wrench:
                    kwargs["wrench"] = list(_numbers(dict(enumerate(request["wrench"] or ())), "wrench").values())
                visible = {g: bool(v) for g, v in (request.get("visible") or {}).items() if state.visible.get(g) != bool(v)}
                if request.get("loaded") is not None and request["loaded"] != state.loaded:
                    kwargs["loaded"] = request["loaded"]
                if request.get("gravity") is not None and request["gravity"] != (state.gravity > 0):
                    kwargs["gravity"] = request["gravity"]
                if request.get("exaggerate") is not None and request["exaggerate"] != state.exaggerate:
                    kwargs["exaggerate"] = _numbers({"exaggeration": request["exaggerate"]}, "scale")["exaggeration"]
                if visible:
                    kwargs["visible"] = visible
                if kwargs:
                    self.set(**kwargs)
                note = self._slips_of(kwargs.get("q"))
                if mode != self._state.mode or self._state.message != note:  # a valid request clears the refusal
                    with self._changed:
                        self._state = replace(self._state, mode=mode, message=note, version=self._state.version + 1)
                ok = True
            except StiffpinError as exc:
                if self._state.message != str(exc):
                    self._refused(str(exc))
                ok = False
            finally:
                self._applying = False
            return {"ok": ok, **self.answer()}

    def _slips_of(self, values) -> str | None:
        """The panel's note on joint values a user likely typed in degrees (beyond a turn: the
        robot is drawn modulo 2π), :func:`stiffpin.limits.degrees_note`; None for none.
        """
        from stiffpin.limits import degrees_note

        if not isinstance(values, dict) or "q" not in self.robot.control_modes:
            return None
        notes = [degrees_note(name, value, self._state.joints.get(name, value)) for name, value in values.items()]
        return "; ".join(n for n in notes if n) or None

    def close(self) -> None:
        """Stop the page's server and Meshcat's (idempotent)."""
        server = getattr(self, "page_server", None)
        if server is not None:
            server.stop()
            with self._changed:
                self._changed.notify_all()
        with getattr(self, "_lock", None) or contextlib.nullcontext():  # after a request in progress
            pipe = getattr(self, "_pipe", None)
            if pipe is not None:
                pipe.close()
            super().close()

    def static_html(self) -> str:
        with self._lock:  # not between a page request's commands
            return super().static_html()


#: The fields of a page's request (:meth:`InteractiveViewer.apply`) and the JSON type of each.
REQUEST_FIELDS = {"mode": str, "values": dict, "wrench": list, "force": (int, float, type(None)), "torque": (int, float, type(None)),
                  "visible": dict, "loaded": bool, "exaggerate": (int, float, type(None)), "gravity": bool}


def _check_request_shape(request) -> None:
    """Refuse a request that is not the shape of what the page sends (:data:`REQUEST_FIELDS`):
    a :class:`~stiffpin.exceptions.RequestError`, which the page server answers with 400. Values
    of the right type but unusable (an empty entry, a zero scale) are refused by ``apply``, whose
    answer's message the panel shows.
    """
    from stiffpin.exceptions import RequestError

    if not isinstance(request, dict):
        raise RequestError("send a JSON object of control values")
    for key, value in request.items():
        if key not in REQUEST_FIELDS:
            raise RequestError(f"unknown field {str(key)[:40]!r}; a request holds {', '.join(REQUEST_FIELDS)}")
        expected = REQUEST_FIELDS[key]
        if value is not None and (isinstance(value, bool) != (expected is bool) or not isinstance(value, expected)):
            raise RequestError(f"{key}: expected {'true or false' if expected is bool else expected.__name__ if isinstance(expected, type) else 'a number'}, "
                               f"got {type(value).__name__}")
    if isinstance(request.get("wrench"), list) and len(request["wrench"]) != 6:
        raise RequestError(f"wrench: expected 6 numbers, got {len(request['wrench'])}")
    if any(not isinstance(v, bool) for v in (request.get("visible") or {}).values()):
        raise RequestError("visible: expected {group: true or false}")


def _numbers(values: dict, what: str) -> dict:
    """The request's values as floats, each a finite number (JSON's true/false and text refused)."""
    if not isinstance(values, dict):
        raise ConfigurationError(f"the {what} values must be an object of numbers")
    out = {}
    for name, value in values.items():
        number = math.nan
        if isinstance(value, int | float) and not isinstance(value, bool):
            try:
                number = float(value)
            except OverflowError:  # a JSON integer of hundreds of digits
                pass
        if not math.isfinite(number):
            raise ConfigurationError(f"{what} {str(name)[:40]}: give a finite number, got {str(value)[:40]}")
        out[name] = number
    return out
