"""stiffpin: Cartesian stiffness of robots with passive joints, compliant actuators and
flexible links (Klimchik, Pashkevich, Caro, Chablat 2012).

Library use::

    import stiffpin
    robot = stiffpin.load("models/planar_arm.urdf")
    K = robot.stiffness({"shoulder": 0.3, "elbow": -0.6})   # (6, 6) ndarray, SI units
    result = robot.analyze({"shoulder": 0.3})               # rank, free motions, deflection ...
"""

from __future__ import annotations

from pathlib import Path

from stiffpin.analysis import StiffnessResult
from stiffpin.exceptions import (
    AnnotationError,
    ConfigurationError,
    KinematicsError,
    MethodError,
    NameNotFound,
    SingularityError,
    SingularReferenceError,
    StiffpinError,
)
from stiffpin.model import Robot
from stiffpin.screws import Screw
from stiffpin.sources import read_robot

__version__ = "0.1.0"

__all__ = [
    "AnnotationError",
    "ConfigurationError",
    "KinematicsError",
    "MethodError",
    "NameNotFound",
    "Robot",
    "Screw",
    "SingularityError",
    "SingularReferenceError",
    "StiffnessResult",
    "StiffpinError",
    "load",
]


def load(path, annotations: str | Path | None = None, *, characteristic_length: float | None = None, backend: str | None = None) -> Robot:
    """Read an annotated URDF.

    Parameters
    ----------
    path: what Pinocchio users hold: a URDF file holding a ``<stiffpin>`` block, or a plain URDF
        with ``annotations``; the URDF's XML as a string; ``erd:NAME`` for a stock robot of
        example-robot-data (``erd:ur5``); a ``pinocchio.RobotWrapper`` such as
        ``example_robot_data.load("ur5")`` (its URDF file is read, fixed base; annotations
        separately); or a stand-alone annotation file whose root ``<stiffpin robot="...">``
        names its robot.
    annotations: a separate file (or XML string) whose root element is ``<stiffpin>``.
    characteristic_length: the length l [m] that scales rotations against translations for
        rank decisions; default: the robot's reach at its neutral configuration.
    backend: who computes the batches, ``"numpy"`` (the reference) or ``"numba"`` (compiled);
        default None: numba where it is installed (:func:`stiffpin.backends.default_name`).

    Returns
    -------
    :class:`stiffpin.model.Robot`, or :class:`stiffpin.parallel.ParallelRobot` when the
    annotations declare a ``<platform>``.

    Raises
    ------
    ConfigurationError: for anything else as ``path`` (an int, a Pinocchio model alone, a
        RobotWrapper whose URDF cannot be found).
    AnnotationError, NameNotFound: for a bad file or an unknown robot.
    """
    from stiffpin.sources import is_xml_text

    path = _robot_source(path)
    if is_xml_text(path):
        text = path
        label = f"<URDF string {_robot_name(text)!r}>"
        tree, ann = read_robot(label, annotations, text=text)
    else:
        from stiffpin.sources import locate

        source = locate(path, annotations)
        label = source.label
        tree, ann = read_robot(source.urdf, source.annotations)
    if ann.platform is not None:
        from stiffpin.parallel import ParallelRobot

        robot = ParallelRobot(label, tree, ann, characteristic_length, backend=backend)
    else:
        robot = Robot(label, tree, ann, characteristic_length, backend=backend)
    if characteristic_length is None:
        _warn_if_unusual_size(label, robot.characteristic_length)
    return robot


#: The robot sizes [m] (its reach at the neutral configuration) beyond which :func:`load` warns
#: that the URDF's lengths are likely not in metres (a URDF in millimetres reaches "950 m").
USUAL_REACH = (0.01, 20.0)


def _warn_if_unusual_size(label: str, reach: float) -> None:
    """A :class:`~stiffpin.exceptions.LikelySlipWarning` for a reach outside :data:`USUAL_REACH`."""
    import warnings

    from stiffpin.exceptions import LikelySlipWarning

    low, high = USUAL_REACH
    if reach > high:
        warnings.warn(f"{label}: the robot reaches {reach:.4g} m; URDF lengths are in metres (millimetres would give {reach / 1e3:.4g} m)",
                      LikelySlipWarning, stacklevel=3)
    elif reach < low:
        warnings.warn(f"{label}: the robot reaches {reach:.3g} m; URDF lengths are in metres (check the file's units)", LikelySlipWarning,
                      stacklevel=3)


def _robot_name(text) -> str:
    import re

    found = re.search(r"<robot[^>]*\bname=[\"']([^\"']*)", text if isinstance(text, str) else text.decode(errors="replace"))
    return found.group(1) if found else "?"


def _robot_source(obj):
    """A path, ``erd:NAME`` or XML text for what :func:`load` was given."""
    import os

    if isinstance(obj, (str, bytes, os.PathLike)):
        return obj
    model = getattr(obj, "model", None)
    if model is not None and type(model).__name__ == "Model" and hasattr(model, "njoints"):
        from stiffpin.sources import available_robots, example_robot_data_urdf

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
