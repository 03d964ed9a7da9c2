"""Shared pieces of the zoo's parallel-robot generators (not an entry: its name starts with ``_``)."""

from __future__ import annotations

import numpy as np

from models.zoo.urdf import rpy_of


def rot_z(angle: float) -> np.ndarray:
    """Rotation about z by ``angle`` [rad], shape (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def transform(R=None, p=(0.0, 0.0, 0.0)) -> np.ndarray:
    """A 4x4 transform from a rotation (default identity) and a translation [m]."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def planar_two_link(base, target, l1: float, l2: float, elbow: int = 1):
    """Closed-form IK of a planar 2R arm in z = 0 from ``base`` to ``target``.

    Returns (absolute angle of link 1, relative elbow angle) [rad]; ``elbow`` (+1 or -1) is the
    sign of the elbow angle.
    """
    d = np.asarray(target, float)[:2] - np.asarray(base, float)[:2]
    r2 = float(d @ d)
    c = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    beta = elbow * float(np.arccos(np.clip(c, -1.0, 1.0)))
    alpha = float(np.arctan2(d[1], d[0]) - np.arctan2(l2 * np.sin(beta), l1 + l2 * np.cos(beta)))
    return alpha, beta


def planar_samples(rng, n: int, radius: float, angle: float) -> np.ndarray:
    """Planar platform poses (x, y, 0, 0, 0, yaw): uniform in a disc of ``radius`` [m] and ``±angle`` [rad]."""
    r = radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    t = rng.uniform(0.0, 2 * np.pi, n)
    poses = np.zeros((n, 6))
    poses[:, 0], poses[:, 1] = r * np.cos(t), r * np.sin(t)
    poses[:, 5] = rng.uniform(-angle, angle, n)
    return poses


def leg_frame(direction, tangent=None) -> np.ndarray:
    """A rotation whose z axis is ``direction`` and, when given, whose x axis is ``tangent``."""
    z = np.asarray(direction, float)
    z = z / np.linalg.norm(z)
    if tangent is None:
        tangent = np.cross([0.0, 0.0, 1.0], z) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.asarray(tangent, float) - (np.asarray(tangent, float) @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def spherical(u, prefix: str, parent: str, child: str, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), axes=("x", "y", "z"), limits=None) -> list[str]:
    """Consecutive passive revolutes about the given axes of one point (a universal joint for
    two, a spherical joint for three), from ``parent`` to ``child``; returns their names.
    """
    vectors = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
    names, link = [], parent
    for i, axis in enumerate(axes):
        name = f"{prefix}{i + 1}"
        nxt = child if i == len(axes) - 1 else f"{prefix}{i + 1}_link"
        u.joint(name, "revolute", link, nxt, xyz=xyz if i == 0 else (0, 0, 0), rpy=rpy if i == 0 else (0, 0, 0), axis=vectors[axis], limits=limits)
        u.passive(name)
        names.append(name)
        link = nxt
    return names


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def strut_base(u, prefix: str, joint: str, base, plat, axes=("x", "y", "z")):
    """The base joint of a strut from ``base`` to ``plat`` (world points [m]): a spherical (or, with
    two ``axes``, universal) joint named ``prefix_joint`` in the leg frame (z along the strut),
    carrying link ``prefix_cylinder``. Returns the leg frame R and the strut's length [m].
    """
    R = leg_frame(plat - base)
    spherical(u, f"{prefix}_{joint}", "base", f"{prefix}_cylinder", xyz=base, rpy=rpy_of(R), axes=axes)
    return R, float(np.linalg.norm(plat - base))


def strut_to_platform(u, prefix: str, below: str, length: float, R, centre, plat, actuator_stiffness: float, ball: str = "s") -> str:
    """An actuated prismatic along z of ``below`` (limits ±0.3 m, an axial spring), a spherical
    joint ``length`` further on, and the tip link fixed to the platform ``centre`` in world axes
    (the leg frame ``R`` at zero, the platform joint at ``plat``); returns the tip's name.
    """
    u.joint(f"{prefix}_act", "prismatic", below, f"{prefix}_rod", axis=(0, 0, 1), limits=(-0.3, 0.3))
    u.spring(f"{prefix}_act", actuator_stiffness)
    spherical(u, f"{prefix}_{ball}", f"{prefix}_rod", f"{prefix}_ball", xyz=(0, 0, length))
    u.joint(f"{prefix}_fix", "fixed", f"{prefix}_ball", f"{prefix}_tip", xyz=R.T @ (np.asarray(centre) - plat), rpy=rpy_of(R.T))
    return f"{prefix}_tip"


def polar_point(angle_deg: float, radius: float, z: float = 0.0) -> np.ndarray:
    """The point at ``angle_deg`` [deg] and ``radius`` [m] about the z-axis, at height ``z`` [m]."""
    a = np.deg2rad(angle_deg)
    return np.array([radius * np.cos(a), radius * np.sin(a), z])


def ups_platform(u, base, platform, height: float, actuator_stiffness: float, spin_legs=()) -> None:
    """UPS legs into ``u`` (a Urdf holding its "base" link) from polar points (degrees, radius)
    ``base`` at z = 0 to ``platform`` at ``height``, then the platform: universal joints (x, y)
    at the base, spherical ones at the platform, an axial spring on each leg; a leg numbered in
    ``spin_legs`` (from 1) has a passive revolute about its own axis above its cylinder.
    """
    centre = np.array([0.0, 0.0, height])
    tips = []
    for k, (b, t) in enumerate(zip(base, platform), start=1):
        p = f"leg{k}"
        start, plat = polar_point(*b), polar_point(*t, height)
        R, length = strut_base(u, p, "u", start, plat, axes=("x", "y"))
        below = f"{p}_cylinder"
        if k in spin_legs:
            u.joint(f"{p}_spin", "revolute", below, f"{p}_sleeve", axis=(0, 0, 1))
            u.passive(f"{p}_spin")
            below = f"{p}_sleeve"
        tips.append(strut_to_platform(u, p, below, length, R, centre, plat, actuator_stiffness, ball="s"))
    u.platform(tips)


def spatial_samples(rng, n: int, height: float) -> dict:
    """Poses within ±0.05 m and ±0.1 rad of the level pose at ``height`` [m]."""
    poses = np.zeros((n, 6))
    poses[:, :3] = np.array([0.0, 0.0, height]) + rng.uniform(-0.05, 0.05, (n, 3))
    poses[:, 3:] = rng.uniform(-0.1, 0.1, (n, 3))
    return {"poses": poses}
