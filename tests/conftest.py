"""Shared test helpers: random annotated serial chains and small matrix factories.

Other test modules may import these directly (``from conftest import random_chain``); every
factory takes a seeded ``numpy.random.Generator`` so a failing case can be replayed. Also the
fixtures every test file may ask for: ``load_urdf`` and the browser tests' ``browser`` and ``page``.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from pathlib import Path

import browser_scene
import numpy as np
import pytest

import stiffpin

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))  # the mechanism zoo: ``import models.zoo``

JOINT_TYPES = ("revolute", "prismatic")


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix, shape (3, 3)."""
    Q, R = np.linalg.qr(rng.standard_normal((3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def random_spd(rng: np.random.Generator, n: int, low: float = 1.0, high: float = 1e3, coupled: bool = True) -> np.ndarray:
    """A random symmetric positive definite matrix, shape (n, n), eigenvalues log-uniform in [low, high].

    With ``coupled=False`` the matrix is diagonal.
    """
    eig = np.exp(rng.uniform(np.log(low), np.log(high), n))
    if not coupled:
        return np.diag(eig)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    K = (Q * eig) @ Q.T
    return 0.5 * (K + K.T)


def random_block_compliance(rng: np.random.Generator, sizes) -> np.ndarray:
    """A block-diagonal SPD compliance, like C_theta: one random SPD block per size."""
    m = sum(sizes)
    C = np.zeros((m, m))
    at = 0
    for k in sizes:
        C[at : at + k, at : at + k] = np.linalg.inv(random_spd(rng, k))
        at += k
    return 0.5 * (C + C.T)


def rpy_from_matrix(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll) (away from pitch = +-pi/2)."""
    pitch = float(np.arcsin(-np.clip(R[2, 0], -1.0, 1.0)))
    roll = float(np.arctan2(R[2, 1], R[2, 2]))
    yaw = float(np.arctan2(R[1, 0], R[0, 0]))
    return roll, pitch, yaw


def fmt(values) -> str:
    """Numbers as a URDF attribute, full precision."""
    return " ".join(repr(float(v)) for v in np.ravel(values))


@dataclass(frozen=True)
class LinkSpringSpec:
    """A 6-D spring of a random chain: where it sits and its stiffness in the spring frame."""

    name: str
    link: str
    xyz: np.ndarray
    rpy: np.ndarray
    stiffness: np.ndarray


@dataclass(frozen=True)
class RandomChain:
    """A random annotated serial chain and what was put in it.

    Joints ``j1..jn`` connect links ``base, link1..linkn``; a fixed joint carries ``tool``.
    """

    urdf: str
    joint_types: tuple[str, ...]
    passive: tuple[str, ...]
    joint_springs: dict
    link_springs: tuple[LinkSpringSpec, ...]
    endpoint: str = "tool"

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(f"j{i + 1}" for i in range(len(self.joint_types)))

    def write(self, directory: Path, name: str = "chain.urdf") -> Path:
        path = Path(directory) / name
        path.write_text(self.urdf)
        return path


def random_chain(
    rng: np.random.Generator,
    n_passive: int | None = None,
    n_sprung: int | None = None,
    n_link_springs: int | None = None,
    coupled: bool = True,
    annotate: bool = True,
) -> RandomChain:
    """A random serial chain with random joint types, axes and origins, and its annotations.

    Parameters
    ----------
    n_passive: passive joints (default random 0..5); at most three of them prismatic, so that
        with random axes and origins they are independent (rank J_q = n_q).
    n_sprung: joints with a 1-D spring (default random 0..3); the remaining joints are rigid
        (default random 0..2 of them).
    n_link_springs: 6-D link springs at random origins (default random 1..2). With at least one,
        rank J_theta = 6, so K_C^0 exists.
    coupled: random coupled SPD link-spring matrices (else diagonal).
    annotate: include the ``<stiffpin>`` block.

    Stiffness magnitudes are SI-like and mixed on purpose: joint springs 1e3..1e5 [N·m/rad or
    N/m], link-spring eigenvalues 1e4..1e7.
    """
    n_passive = int(rng.integers(0, 6)) if n_passive is None else n_passive
    n_sprung = int(rng.integers(0, 4)) if n_sprung is None else n_sprung
    n_rigid = int(rng.integers(0, 3))
    n_link_springs = int(rng.integers(1, 3)) if n_link_springs is None else n_link_springs
    n = n_passive + n_sprung + n_rigid
    roles = np.array(["passive"] * n_passive + ["sprung"] * n_sprung + ["rigid"] * n_rigid)
    rng.shuffle(roles)
    types = [str(t) for t in rng.choice(JOINT_TYPES, size=n)]
    # More than three passive prismatic joints are redundant (they span only translations).
    for i in np.flatnonzero((roles == "passive") & (np.array(types) == "prismatic"))[3:]:
        types[i] = "revolute"
    types = tuple(types)
    lines = ['<?xml version="1.0"?>', '<robot name="random_chain">', '  <link name="base"/>']
    parent = "base"
    for i in range(n):
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        xyz = rng.uniform(-0.4, 0.4, 3)
        rpy = rng.uniform(-np.pi, np.pi, 3) * np.array([1.0, 0.45, 1.0])
        child = f"link{i + 1}"
        lines += [
            f'  <link name="{child}"/>',
            f'  <joint name="j{i + 1}" type="{types[i]}">',
            f'    <parent link="{parent}"/><child link="{child}"/>',
            f'    <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/><axis xyz="{fmt(axis)}"/>',
            '    <limit lower="-3" upper="3" effort="100" velocity="1"/>',
            "  </joint>",
        ]
        parent = child
    lines += [
        '  <link name="tool"/>',
        '  <joint name="tool_joint" type="fixed">',
        f'    <parent link="{parent}"/><child link="tool"/>',
        f'    <origin xyz="{fmt(rng.uniform(-0.3, 0.3, 3))}" rpy="{fmt(rng.uniform(-1, 1, 3))}"/>',
        "  </joint>",
    ]
    passive = tuple(f"j{i + 1}" for i in range(n) if roles[i] == "passive")
    joint_springs = {f"j{i + 1}": float(np.exp(rng.uniform(np.log(1e3), np.log(1e5)))) for i in range(n) if roles[i] == "sprung"}
    # A link spring splits its link at the spring frame: the link's own frame stays upstream, its
    # children move. So a spring on the leaf "tool" would move nothing; springs go on the links
    # that carry the rest of the chain (the base included).
    links = ["base"] + [f"link{i + 1}" for i in range(n)]
    springs = []
    for s in range(n_link_springs):
        springs.append(
            LinkSpringSpec(
                name=f"flex{s + 1}",
                link=str(rng.choice(links)),
                xyz=rng.uniform(-0.3, 0.3, 3),
                rpy=rng.uniform(-1.2, 1.2, 3),
                stiffness=random_spd(rng, 6, 1e4, 1e7, coupled=coupled),
            )
        )
    if annotate:
        lines.append('  <stiffpin version="1">')
        for name in passive:
            lines.append(f'    <joint name="{name}" passive="true"/>')
        for name, k in joint_springs.items():
            lines.append(f'    <joint name="{name}" stiffness="{k!r}"/>')
        for sp in springs:
            lines += [
                f'    <spring name="{sp.name}" link="{sp.link}">',
                f'      <origin xyz="{fmt(sp.xyz)}" rpy="{fmt(sp.rpy)}"/>',
                f'      <stiffness matrix="{fmt(sp.stiffness)}"/>',
                "    </spring>",
            ]
        lines += ['    <endpoint frame="tool"/>', "  </stiffpin>"]
    lines.append("</robot>")
    return RandomChain("\n".join(lines) + "\n", types, passive, joint_springs, tuple(springs))


def random_configuration(rng: np.random.Generator, chain: RandomChain) -> dict:
    """Joint values [rad or m] for every joint of a random chain."""
    return {
        name: float(rng.uniform(-1.5, 1.5) if t == "revolute" else rng.uniform(-0.2, 0.2))
        for name, t in zip(chain.joint_names, chain.joint_types)
    }


def relative_error(A: np.ndarray, B: np.ndarray) -> float:
    """||A - B|| / ||B|| (Frobenius), the agreement measure of the exact methods."""
    return float(np.linalg.norm(np.asarray(A) - np.asarray(B)) / np.linalg.norm(B))


def subspace_distance(A: np.ndarray, B: np.ndarray) -> float:
    """Largest principal-angle sine between span(A) and span(B) (columns); 0 when equal."""
    Qa = np.linalg.qr(A)[0] if A.shape[1] else A
    Qb = np.linalg.qr(B)[0] if B.shape[1] else B
    if Qa.shape[1] != Qb.shape[1]:
        return 1.0
    if not Qa.shape[1]:
        return 0.0
    return float(np.linalg.norm(Qa - Qb @ (Qb.T @ Qa), 2))


@pytest.fixture
def load_urdf(tmp_path):
    """Write URDF text to a file in the test's temporary directory and ``stiffpin.load`` it."""
    counter = iter(range(10**6))

    def _load(text: str, annotations: str | None = None, **kwargs):
        path = tmp_path / f"robot{next(counter)}.urdf"
        path.write_text(text)
        ann = None
        if annotations is not None:
            ann = tmp_path / f"annotations{next(counter)}.xml"
            ann.write_text(annotations)
        return stiffpin.load(path, annotations=ann, **kwargs)

    return _load


def wide_tripteron_grid(tmp_path: Path, side: int):
    """Issue 14's tripteron with revolute limits of ±20 rad (about half of this grid is outside
    the default mode's reach) and a side^3 grid of platform positions over [0.12, 0.58] m."""
    from models.zoo import tripteron

    f = tmp_path / "tripteron_wide.urdf"
    f.write_text(tripteron.build(revolute_limit=20.0))
    g = np.linspace(0.12, 0.58, side)
    poses = np.zeros((g.size**3, 6))
    poses[:, :3] = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    return stiffpin.load(f), poses


# -- the browser tests' Chromium (tests/browser_scene.py) -------------------------------------------


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium for the browser tests of one module, closed after them."""
    from playwright.sync_api import sync_playwright

    assert os.path.exists(browser_scene.CHROMIUM), "the browser tests need Debian's chromium (apt-get install chromium; .ci/run installs it)"
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=browser_scene.CHROMIUM, args=browser_scene.CHROMIUM_FLAGS, headless=True)
        try:
            yield chromium
        finally:
            chromium.close()


@pytest.fixture
def page(browser):
    """A fresh page (its own context) of :func:`browser`."""
    context = browser.new_context(viewport=browser_scene.VIEWPORT)
    page = context.new_page()
    yield page
    context.close()
