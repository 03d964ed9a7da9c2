"""Link springs from beam theory: the 6x6 stiffness of a cantilever's free end.

A flexible link is modelled as a straight prismatic Euler-Bernoulli beam (shear deformation
neglected, so it suits slender links, length over section height above about 10), clamped at
one end and loaded at the other. Conventions:

- **Axis**: the beam lies along the spring frame's **x** axis, from x = -length (the clamped
  end) to x = 0 (the free end). The section's principal axes are the spring frame's y and z.
  Bending "about y" deflects the tip along z and uses Iy = ∫ z² dA; bending "about z" deflects
  it along y and uses Iz = ∫ y² dA.
- **Frame**: the stiffness is that of the free end, at the spring frame's origin, in the spring
  frame's axes, order (tx, ty, tz, rx, ry, rz), units [N/m, N/rad, N·m/m, N·m/rad]. This is
  what a ``<spring>`` means in stiffpin: place the spring's ``<origin>`` at the link's distal
  end (e.g. the next joint) with its x axis pointing from the proximal end to the distal end.

The compliance of the free end is the textbook cantilever's (e.g. Gere & Timoshenko, Mechanics
of Materials, tables of beam deflections)::

    C[tx, tx] = l / (E A)            axial
    C[rx, rx] = l / (G J)            torsion
    C[ty, ty] = l³ / (3 E Iz)        C[rz, rz] = l / (E Iz)     C[ty, rz] = +l² / (2 E Iz)
    C[tz, tz] = l³ / (3 E Iy)        C[ry, ry] = l / (E Iy)     C[tz, ry] = -l² / (2 E Iy)

(a tip force along +y turns the tip about +z; along +z, about -y). Its inverse, the stiffness,
is given in closed form by :func:`cantilever_stiffness`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stiffpin.exceptions import ConfigurationError

#: Largest ratio of a beam stiffness's extreme eigenvalues (SI) that stays invertible in float64.
MAX_CONDITION = 1e14

#: The ``section=`` values of a ``<beam>`` and the attributes each one needs [m].
SECTION_ATTRIBUTES = {
    "circle": ("diameter",),
    "hollow_circle": ("outer_diameter", "inner_diameter"),
    "rectangle": ("width", "height"),
    "explicit": ("A", "Iy", "Iz", "J"),
}


@dataclass(frozen=True)
class Section:
    """Properties of a beam's cross-section, in the spring frame's y-z plane.

    Attributes
    ----------
    area: A [m²].
    Iy: second moment of area about the y axis, ∫ z² dA [m⁴] (bending that moves the tip along z).
    Iz: second moment of area about the z axis, ∫ y² dA [m⁴] (bending that moves the tip along y).
    J: torsion constant [m⁴] (the polar moment for circular sections).
    """

    area: float
    Iy: float
    Iz: float
    J: float

    def __post_init__(self):
        for name in ("area", "Iy", "Iz", "J"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ConfigurationError(f"section {name}={value!r} must be a positive finite number [m², m⁴]")

    @classmethod
    def circle(cls, diameter: float) -> Section:
        """A solid circle of ``diameter`` [m]: A = π d²/4, Iy = Iz = π d⁴/64, J = π d⁴/32."""
        _positive(diameter=diameter)
        i = math.pi * diameter**4 / 64
        return cls(math.pi * diameter**2 / 4, i, i, 2 * i)

    @classmethod
    def hollow_circle(cls, outer_diameter: float, inner_diameter: float) -> Section:
        """A tube [m]: A = π (D² - d²)/4, Iy = Iz = π (D⁴ - d⁴)/64, J = 2 Iy."""
        _positive(outer_diameter=outer_diameter)
        if not (math.isfinite(inner_diameter) and 0 <= inner_diameter < outer_diameter):
            raise ConfigurationError(f"inner_diameter={inner_diameter!r} must be in [0, outer_diameter={outer_diameter!r}) [m]")
        i = math.pi * (outer_diameter**4 - inner_diameter**4) / 64
        return cls(math.pi * (outer_diameter**2 - inner_diameter**2) / 4, i, i, 2 * i)

    @classmethod
    def rectangle(cls, width: float, height: float) -> Section:
        """A solid rectangle, ``width`` b along y and ``height`` h along z [m].

        A = b h, Iy = b h³/12, Iz = h b³/12; the torsion constant is Roark's approximation
        J = a c³ (1/3 - 0.21 (c/a)(1 - c⁴/(12 a⁴))) with a = max(b, h), c = min(b, h) (Roark's
        Formulas for Stress and Strain, torsion of a solid rectangle; within about 0.5 %).
        """
        _positive(width=width, height=height)
        a, c = max(width, height), min(width, height)
        J = a * c**3 * (1 / 3 - 0.21 * (c / a) * (1 - c**4 / (12 * a**4)))
        return cls(width * height, width * height**3 / 12, height * width**3 / 12, J)


def _positive(**values: float) -> None:
    for name, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ConfigurationError(f"{name}={value!r} must be a positive finite number")


def cantilever_compliance(length: float, E: float, G: float, section: Section) -> np.ndarray:
    """The compliance of a cantilever's free end (see the module docstring for the axes).

    Parameters
    ----------
    length: l [m], along the spring frame's x axis.
    E: Young's modulus [Pa].
    G: shear modulus [Pa].
    section: the cross-section.

    Returns
    -------
    array, shape (6, 6) [m/N, rad/N, m/(N·m), rad/(N·m)]: the free end's twist (tx, ty, tz, rx,
    ry, rz) per unit wrench (fx, fy, fz, mx, my, mz) at the free end, in the spring frame.
    """
    _positive(length=length, E=E, G=G)
    l, s = length, section
    C = np.zeros((6, 6))
    C[0, 0] = l / (E * s.area)
    C[3, 3] = l / (G * s.J)
    C[1, 1], C[5, 5], C[1, 5] = l**3 / (3 * E * s.Iz), l / (E * s.Iz), l**2 / (2 * E * s.Iz)
    C[2, 2], C[4, 4], C[2, 4] = l**3 / (3 * E * s.Iy), l / (E * s.Iy), -(l**2) / (2 * E * s.Iy)
    C[5, 1], C[4, 2] = C[1, 5], C[2, 4]
    return C


def cantilever_stiffness(length: float, E: float, G: float, section: Section) -> np.ndarray:
    """The stiffness of a cantilever's free end, the inverse of :func:`cantilever_compliance`.

    Closed form (Euler-Bernoulli)::

        K[tx, tx] = E A / l          K[rx, rx] = G J / l
        K[ty, ty] = 12 E Iz / l³     K[rz, rz] = 4 E Iz / l     K[ty, rz] = -6 E Iz / l²
        K[tz, tz] = 12 E Iy / l³     K[ry, ry] = 4 E Iy / l     K[tz, ry] = +6 E Iy / l²

    Returns
    -------
    array, shape (6, 6) [N/m, N/rad, N·m/m, N·m/rad], symmetric positive definite, in the
    spring frame at the free end, order (tx, ty, tz, rx, ry, rz).
    """
    _positive(length=length, E=E, G=G)
    l, s = length, section
    K = np.zeros((6, 6))
    K[0, 0] = E * s.area / l
    K[3, 3] = G * s.J / l
    K[1, 1], K[5, 5], K[1, 5] = 12 * E * s.Iz / l**3, 4 * E * s.Iz / l, -6 * E * s.Iz / l**2
    K[2, 2], K[4, 4], K[2, 4] = 12 * E * s.Iy / l**3, 4 * E * s.Iy / l, 6 * E * s.Iy / l**2
    K[5, 1], K[4, 2] = K[1, 5], K[2, 4]
    return K


# -- the <beam> element ------------------------------------------------------------------------


def _number(ctx, element, attr: str) -> float:
    raw = element.get(attr)
    if raw is None:
        raise ctx.error(element, f"missing attribute {attr}=")
    try:
        value = float(raw)
    except ValueError:
        raise ctx.error(element, f"{attr}={raw!r} is not a number") from None
    if not math.isfinite(value) or value <= 0:
        raise ctx.error(element, f"{attr}={raw!r} must be a positive finite number (SI units: m, Pa, m², m⁴)")
    return value


def beam_source(ctx, element) -> np.ndarray:
    """Parse ``<beam length= E= G=|poisson= section= .../>`` into a 6x6 stiffness.

    Attributes (SI units): ``length`` [m]; ``E`` Young's modulus [Pa]; ``G`` shear modulus [Pa]
    or ``poisson`` ν (then G = E / (2 (1 + ν))); ``section`` one of :data:`SECTION_ATTRIBUTES`
    with its dimensions [m] (``explicit``: ``A`` [m²], ``Iy``, ``Iz``, ``J`` [m⁴]).

    Returns
    -------
    array, shape (6, 6): :func:`cantilever_stiffness`, in the spring frame (beam along x, free
    end at the spring frame's origin).
    """
    kind = element.get("section")
    if kind not in SECTION_ATTRIBUTES:
        choices = ", ".join(f'section="{k}" ({" ".join(a + "=" for a in v)})' for k, v in SECTION_ATTRIBUTES.items())
        given = "missing section=" if kind is None else f"section={kind!r} is unknown"
        raise ctx.error(element, f"{given}; choose {choices}")
    known = {"length", "E", "G", "poisson", "section", *SECTION_ATTRIBUTES[kind]}
    extra = sorted(set(element.attrib) - known)
    if extra:
        raise ctx.error(
            element, f'unexpected attribute(s) {", ".join(extra)} for section="{kind}"; it takes {", ".join(SECTION_ATTRIBUTES[kind])}'
        )
    length, E = _number(ctx, element, "length"), _number(ctx, element, "E")
    has_G, has_nu = element.get("G") is not None, element.get("poisson") is not None
    if has_G == has_nu:
        raise ctx.error(element, 'give exactly one of G="shear modulus [Pa]" or poisson="Poisson\'s ratio"')
    if has_G:
        G = _number(ctx, element, "G")
    else:
        nu = _number(ctx, element, "poisson")
        if nu >= 0.5:
            raise ctx.error(element, f"poisson={element.get('poisson')!r} must be below 0.5")
        G = E / (2 * (1 + nu))
    dims = {a: _number(ctx, element, a) for a in SECTION_ATTRIBUTES[kind]}
    try:
        if kind == "circle":
            section = Section.circle(dims["diameter"])
        elif kind == "hollow_circle":
            section = Section.hollow_circle(dims["outer_diameter"], dims["inner_diameter"])
        elif kind == "rectangle":
            section = Section.rectangle(dims["width"], dims["height"])
        else:
            section = Section(dims["A"], dims["Iy"], dims["Iz"], dims["J"])
    except ConfigurationError as exc:
        raise ctx.error(element, str(exc)) from None
    K = cantilever_stiffness(length, E, G, section)
    eig = np.linalg.eigvalsh(K)
    if not (np.all(np.isfinite(eig)) and eig[0] > MAX_CONDITION**-1 * eig[-1]):
        raise ctx.error(
            element,
            f"this beam's stiffness cannot be inverted in float64 (eigenvalues {eig[0]:g} to {eig[-1]:g}); check the units (m, Pa, m², m⁴)",
        )
    return K
