"""A 6-UPS (Gough-Stewart) platform of irregular geometry whose first leg has a spin joint: a
passive revolute about the leg's own line between its universal joint and its actuator.

Source: the general Gough-Stewart platform (Merlet, *Parallel Robots*, 2006, §2 and §4: an
irregular one has up to 40 assembly modes); the spin joint of leg 1 is how some real legs are
built (a rod free to turn in its cylinder), the case of issue 14. Geometry here: base joints at
angles 0°, 50°, 115°, 170°, 250°, 300° and radii 0.50–0.60 m, platform joints at 25°, 85°,
145°, 200°, 265°, 330° and radii 0.25–0.30 m, the platform at height 0.7 m at the URDF's zero.

Assumptions: universal joints (axes x, y) at the base, spherical joints (x, y, z) at the
platform, all passive; actuators axial springs of 1e6 N/m; no link springs.

Known: leg 1 has a self-motion (its spin joint against its spherical joint), which the inverse
kinematics holds at its reference value (docs/parallel.md); every leg's stiffness is k u uᵀ
along its line, whatever the spin; each leg has several inverse-kinematics solutions (the two
of its universal joint, the two of its spherical joint); the platform's stiffness has rank 6
away from singular poses.
"""

from __future__ import annotations

from models.zoo._legs import spatial_samples, ups_platform
from models.zoo.urdf import Urdf

NAME = "ups6_spin"
KIND = "parallel"
HEIGHT = 0.7
BASE = ((0.0, 0.55), (50.0, 0.6), (115.0, 0.5), (170.0, 0.58), (250.0, 0.52), (300.0, 0.6))
PLATFORM = ((25.0, 0.3), (85.0, 0.25), (145.0, 0.28), (200.0, 0.3), (265.0, 0.26), (330.0, 0.27))
KNOWN = {"rank": 6, "height": HEIGHT, "spin_leg": 1}


def build(actuator_stiffness: float = 1e6) -> str:
    u = Urdf(NAME, __doc__)
    u.link("base")
    ups_platform(u, BASE, PLATFORM, HEIGHT, actuator_stiffness, spin_legs=(1,))
    return u.text()


def samples(rng, n: int) -> dict:
    """Poses within ±0.05 m and ±0.1 rad of the home pose."""
    return spatial_samples(rng, n, HEIGHT)
