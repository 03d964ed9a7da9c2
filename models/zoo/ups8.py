"""An 8-UPS platform: a Gough-Stewart platform with two legs more than its six degrees of freedom
(redundantly actuated), its eight legs in four crossing pairs.

Source: redundantly actuated hexapods (Merlet, *Parallel Robots*, 2006, §2.4: more legs than
degrees of freedom, to stiffen the platform and remove singularities; the 8-leg "octapod"
layouts). Geometry here: base joints in pairs about 0°, 90°, 180°, 270° (±20°) at radius 0.6 m,
platform joints in pairs about 45°, 135°, 225°, 315° (±15°) at radius 0.3 m, the platform at
height 0.8 m at the URDF's zero; each base pair reaches the two nearest platform pairs, so
neighbouring legs cross.

Assumptions: universal joints (axes x, y) at the base, spherical joints (x, y, z) at the
platform, all passive; actuators axial springs of 1e6 N/m; no link springs.

Known: every leg's stiffness is k u uᵀ along its line, so the platform's is the sum of eight
such terms (rank 6 away from singular poses; the eight lines span every wrench); with more legs
than degrees of freedom, closing the chains is over-determined and every leg carries load.
"""

from __future__ import annotations

from models.zoo._legs import spatial_samples, ups_platform
from models.zoo.urdf import Urdf

NAME = "ups8"
KIND = "parallel"
HEIGHT = 0.8
BASE = tuple((a + s, 0.6) for a in (0.0, 90.0, 180.0, 270.0) for s in (-20.0, 20.0))
PLATFORM = tuple((a + s, 0.3) for a in (315.0, 45.0, 135.0, 225.0) for s in (15.0, -15.0))
KNOWN = {"rank": 6, "height": HEIGHT, "legs": 8}


def build(actuator_stiffness: float = 1e6) -> str:
    u = Urdf(NAME, __doc__)
    u.link("base")
    ups_platform(u, BASE, PLATFORM, HEIGHT, actuator_stiffness, spin_legs=())
    return u.text()


def samples(rng, n: int) -> dict:
    """Poses within ±0.05 m and ±0.1 rad of the home pose."""
    return spatial_samples(rng, n, HEIGHT)
