"""The benchmark's random mechanisms (``scripts/bench.py --random SEED``), drawn with the zoo's
URDF writer and leg builders (``models/zoo/urdf.py``, ``models/zoo/_legs.py``).

- :func:`random_chain_urdf`: a serial chain of 6 revolute joints with random unit axes and
  offsets, 2 of them passive, 4 sprung, and 2 coupled 6-D link springs;
- :func:`random_gough_urdf`: a 6-U-P-S Stewart-Gough platform of random geometry whose every
  actuator spring is in series with a coupled 6-D spring on the leg's rod;
- :func:`random_mechanisms`: both, from one seed, redrawn until each is regular at its reference.

Kept apart from ``bench.py`` so that the timing script stays one idea; nothing here times.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import stiffpin  # noqa: E402
from models.zoo._legs import strut_base, strut_to_platform  # noqa: E402
from models.zoo.urdf import Urdf  # noqa: E402

#: Redraws allowed before a seed is given up (a regular draw is the rule: see the checks below).
MAX_DRAWS = 50
#: Largest condition number of a scaled stiffness (rotations times the characteristic length)
#: accepted at the reference; above it the draw is near a singularity and is redrawn.
MAX_REFERENCE_CONDITION = 1e8


def log_uniform(rng, low: float, high: float, size=None):
    """Log-uniform draws in [low, high]."""
    return np.exp(rng.uniform(math.log(low), math.log(high), size))


def random_spring_matrix(rng) -> np.ndarray:
    """A random coupled 6-D spring, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad], order (tx, ty, tz, rx, ry, rz).

    K = D^½ (R Λ Rᵀ) D^½: D the scales, translations log-uniform in 1e6–1e9 N/m and rotations in
    1e3–1e6 N·m/rad; R a random rotation of R⁶ (QR of a Gaussian matrix) and Λ eigenvalues in
    [0.3, 1.7], so the unit-scaled matrix couples every direction and its eigenvalues bound K's:
    SPD, condition below 1e9 × 1.7 / 0.3 / 1e3 ≈ 6e6 (the annotation check allows 1e14).
    """
    scales = np.concatenate([log_uniform(rng, 1e6, 1e9, 3), log_uniform(rng, 1e3, 1e6, 3)])
    R, upper = np.linalg.qr(rng.standard_normal((6, 6)))
    R = R * np.sign(np.diag(upper))
    coupling = (R * rng.uniform(0.3, 1.7, 6)) @ R.T
    root = np.sqrt(scales)
    K = root[:, None] * coupling * root[None, :]
    return 0.5 * (K + K.T)


def _unit(rng) -> np.ndarray:
    v = rng.standard_normal(3)
    return v / np.linalg.norm(v)


def random_chain_urdf(rng) -> str:
    """A random serial chain (one draw, unchecked): 6 revolute joints, random unit axes, each
    joint at a random direction 0.05–0.5 m from the previous one; 2 joints (chosen at random)
    passive, the other 4 with springs log-uniform in 1e4–1e6 N·m/rad; 2 coupled link springs
    (:func:`random_spring_matrix`) on 2 random distinct links, midway along the link; the
    endpoint 0.1 m along x of the last joint's frame.
    """
    u = Urdf("bench_random_chain", "scripts/bench_mechanisms.py: a random 6R chain, 2 passive joints, 2 coupled link springs")
    links = ["base"] + [f"link{i}" for i in range(1, 7)]
    offsets = [_unit(rng) * rng.uniform(0.05, 0.5) for _ in range(6)]
    for i in range(6):
        u.joint(f"j{i + 1}", "revolute", links[i], links[i + 1], xyz=offsets[i], axis=_unit(rng))
    passive = set(rng.choice(6, size=2, replace=False).tolist())
    stiffness = log_uniform(rng, 1e4, 1e6, 6)
    for i in range(6):
        if i in passive:
            u.passive(f"j{i + 1}")
        else:
            u.spring(f"j{i + 1}", stiffness[i])
    for k, link in enumerate(sorted(rng.choice(6, size=2, replace=False).tolist())):
        # midway to the next joint (the last link: midway to the endpoint)
        along = offsets[link + 1] / 2 if link + 1 < 6 else np.array([0.05, 0.0, 0.0])
        u.link_spring(f"flex{k + 1}", links[link + 1], matrix=random_spring_matrix(rng), xyz=along)
    u.joint("tool", "fixed", "link6", "tool0", xyz=(0.1, 0.0, 0.0))
    u.endpoint("tool0")
    return u.text()


def random_gough_urdf(rng) -> tuple[str, dict]:
    """A random 6-U-P-S Stewart-Gough platform (one draw, unchecked), and its geometry.

    Base anchors on a circle of radius 0.3–0.7 m in three pairs (centres 120° apart from a random
    start, each ±10°, half-spreads 5°–25°), platform anchors on a circle of 0.1–0.3 m in three
    pairs turned 60° from the base's (same draws), leg i from base anchor i to platform anchor
    i - 1 (the classic triangular pattern), the platform level at a height of 0.5–1.0 m at the
    URDF's zero. Each leg: a universal joint at the base, an actuated prismatic joint with a spring
    log-uniform in 1e6–1e7 N/m, a coupled 6-D spring (:func:`random_spring_matrix`) midway up the
    rod, a spherical joint at the platform (all joints but the actuator passive).

    Returns
    -------
    (urdf text, {"base_radius", "platform_radius", "height"} [m]).
    """
    base_radius, platform_radius, height = rng.uniform(0.3, 0.7), rng.uniform(0.1, 0.3), rng.uniform(0.5, 1.0)

    def anchors(start):
        centres = start + np.deg2rad(120.0 * np.arange(3) + rng.uniform(-10.0, 10.0, 3))
        spread = np.deg2rad(rng.uniform(5.0, 25.0, 3))
        return np.sort(np.concatenate([centres - spread, centres + spread]))

    start = rng.uniform(0.0, 2 * np.pi)
    base_angles, platform_angles = anchors(start), np.roll(anchors(start + np.pi / 3), 1)
    centre = np.array([0.0, 0.0, height])
    u = Urdf("bench_random_gough", "scripts/bench_mechanisms.py: a random 6-UPS platform, actuator springs in series with coupled leg springs")
    u.link("base")
    tips = []
    for k in range(6):
        p = f"leg{k + 1}"
        base = base_radius * np.array([np.cos(base_angles[k]), np.sin(base_angles[k]), 0.0])
        plat = centre + platform_radius * np.array([np.cos(platform_angles[k]), np.sin(platform_angles[k]), 0.0])
        R, length = strut_base(u, p, "u", base, plat, axes=("x", "y"))
        tips.append(strut_to_platform(u, p, f"{p}_cylinder", length, R, centre, plat, log_uniform(rng, 1e6, 1e7), ball="s"))
        u.link_spring(f"{p}_flex", f"{p}_rod", matrix=random_spring_matrix(rng), xyz=(0.0, 0.0, length / 2))
    u.platform(tips)
    return u.text(), {"base_radius": base_radius, "platform_radius": platform_radius, "height": height}


def _scaled_condition(K: np.ndarray, length: float) -> float:
    scale = np.array([1.0] * 3 + [1.0 / length] * 3)
    return float(np.linalg.cond(scale[:, None] * K * scale[None, :]))


def chain_is_regular(robot) -> bool:
    """The chain at q = 0 (its reference): the two passive joints' twists are independent and
    the stiffness has rank 4 with a scaled condition (on its range) below
    :data:`MAX_REFERENCE_CONDITION`. A draw failing this is singular at its reference (two
    passive axes nearly on one line): eq. (2)'s bordered matrix is singular there and near it,
    so neither the plain eq. (2) nor a ratio of times would mean anything.
    """
    chain = robot.chain()
    J_theta, J_q = chain.jacobians(np.zeros((1, robot.nq)))
    length = chain.characteristic_length
    scale = np.array([1.0] * 3 + [length] * 3)
    s = np.linalg.svd(scale[:, None] * J_q[0], compute_uv=False)
    if s[-1] < 1e-3 * s[0]:
        return False
    K = robot.stiffness(np.zeros(robot.nq))
    w = np.linalg.eigvalsh(np.diag(1 / scale) @ K @ np.diag(1 / scale))
    return bool(w[2] > 0 and w[-1] / w[2] < MAX_REFERENCE_CONDITION and abs(w[1]) < 1e-9 * w[-1])


def gough_is_regular(robot, height: float) -> bool:
    """The platform at its home pose (level at ``height``): its stiffness has full rank with a
    scaled condition below :data:`MAX_REFERENCE_CONDITION`. A draw failing this has legs nearly
    in a singular (Hunt / Fichter-like) arrangement: the poses around home would be nearly
    singular too, eq. (5)'s sum ill-conditioned, and its IK slow or failing.
    """
    K = robot.stiffness(pose=np.array([0.0, 0.0, height, 0.0, 0.0, 0.0]))
    return _scaled_condition(K, robot.characteristic_length) < MAX_REFERENCE_CONDITION


def random_mechanisms(seed: int) -> dict:
    """The benchmark's random mechanisms for ``seed``: the first regular draw of each, in order
    (chain first) from ``numpy.random.default_rng(seed)``; deterministic.

    Returns
    -------
    dict: ``chain`` and ``gough`` (URDF texts), ``gough_geometry`` (see :func:`random_gough_urdf`),
    ``redraws`` (how many draws of each were rejected).
    """
    rng = np.random.default_rng(seed)
    redraws = {"chain": 0, "gough": 0}
    for _ in range(MAX_DRAWS):
        chain = random_chain_urdf(rng)
        if chain_is_regular(stiffpin.load(chain)):
            break
        redraws["chain"] += 1
    else:
        raise SystemExit(f"--random {seed}: no regular chain in {MAX_DRAWS} draws")
    for _ in range(MAX_DRAWS):
        gough, geometry = random_gough_urdf(rng)
        try:
            regular = gough_is_regular(stiffpin.load(gough), geometry["height"])
        except stiffpin.StiffpinError:  # the home pose out of reach (a joint limit): redraw
            regular = False
        if regular:
            break
        redraws["gough"] += 1
    else:
        raise SystemExit(f"--random {seed}: no regular Gough platform in {MAX_DRAWS} draws")
    return {"chain": chain, "gough": gough, "gough_geometry": geometry, "redraws": redraws}
