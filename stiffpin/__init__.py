"""stiffpin: Cartesian stiffness of robots with passive joints, compliant actuators and
flexible links (Klimchik, Pashkevich, Caro, Chablat 2012).

Library use::

    import stiffpin
    robot = stiffpin.load("models/planar_arm.urdf")
    K = robot.stiffness({"shoulder": 0.3, "elbow": -0.6})   # (6, 6) ndarray, SI units
    result = robot.analyze({"shoulder": 0.3})               # rank, free motions, deflection ...

The top level holds :func:`load`, the two robot kinds, the result and screw types, and every
error and warning stiffpin raises (all defined in :mod:`stiffpin.exceptions`); the rest is in
the modules (README, "Layout").
"""

from stiffpin.analysis import StiffnessResult
from stiffpin.exceptions import (
    AnnotationError,
    ConfigurationError,
    EquilibriumError,
    KinematicsError,
    LikelySlipWarning,
    LimitError,
    MeasurementError,
    MethodError,
    NameNotFound,
    OutputError,
    RequestError,
    RobotNotFound,
    SingularityError,
    SingularReferenceError,
    SkippedMeshWarning,
    StiffpinError,
    ViewerError,
)
from stiffpin.model import Robot
from stiffpin.parallel import ParallelRobot
from stiffpin.screws import Screw
from stiffpin.sources import USUAL_REACH

__version__ = "0.1.0"

__all__ = [
    "USUAL_REACH",
    "AnnotationError",
    "ConfigurationError",
    "EquilibriumError",
    "KinematicsError",
    "LikelySlipWarning",
    "LimitError",
    "MeasurementError",
    "MethodError",
    "NameNotFound",
    "OutputError",
    "ParallelRobot",
    "RequestError",
    "Robot",
    "RobotNotFound",
    "Screw",
    "SingularReferenceError",
    "SingularityError",
    "SkippedMeshWarning",
    "StiffnessResult",
    "StiffpinError",
    "ViewerError",
    "load",
]


def load(path, annotations=None, *, characteristic_length: float | None = None, backend: str | None = None) -> Robot:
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
    from stiffpin import sources

    path = sources.robot_source(path)
    if sources.is_xml_text(path):
        label = f"<URDF string {sources.robot_name(path)!r}>"
        tree, ann = sources.read_robot(label, annotations, text=path)
    else:
        source = sources.locate(path, annotations)
        label = source.label
        tree, ann = sources.read_robot(source.urdf, source.annotations)
    robot = (ParallelRobot if ann.platform is not None else Robot)(label, tree, ann, characteristic_length, backend=backend)
    if characteristic_length is None:
        sources.warn_if_unusual_size(label, robot.characteristic_length)
    return robot
