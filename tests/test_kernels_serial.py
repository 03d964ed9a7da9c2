"""The compiled serial kernel (stiffpin.kernels.serial) against the NumPy reference and against
independent computations.

The reference is the same robot on the NumPy backend (``robot.backend = "numpy"``); the
zoo-wide comparison of the two backends is tests/test_backends.py. The independent oracle is eq. (2)'s bordered inverse solved here with ``np.linalg.lstsq`` on the
chain's own Pinocchio Jacobians, and for the screen an SVD of the scaled unit columns.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from pathlib import Path

import mpmath
import numpy as np
import pinocchio as pin
import pytest
from conftest import random_chain, random_configuration

import stiffpin
from models import zoo
from models.zoo import erd_arms
from scripts.bench import long_chain_urdf, plain_eq2
from stiffpin import backends, kernels
from stiffpin import stiffness as sm
from stiffpin.exceptions import ConfigurationError, SingularityError
from stiffpin.kernels import serial

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba is a dependency; this guards a broken install only")

AGREE = 1e-12  # compiled vs the NumPy reference, relative to the largest entry of K
ORACLE = 1e-8  # compiled vs eq. (2) solved here (the bordered system's own round-off)


def _relative(A, B):
    scale = np.abs(B).max(axis=(-1, -2))
    return float((np.abs(A - B).max(axis=(-1, -2)) / scale).max())


@contextlib.contextmanager
def numpy_backend(robot):
    """Within the block ``robot`` computes on the NumPy reference."""
    before = robot.backend
    robot.backend = "numpy"
    try:
        yield
    finally:
        robot.backend = before


def _reference(robot, function):
    with numpy_backend(robot):
        return function()


def _eq2(J_theta, C_theta, J_q):
    """Eq. (2): the bordered inverse, least squares where passive joints are redundant (the
    benchmark's plain implementation, which shares nothing with the engine)."""
    return plain_eq2(J_theta, C_theta, J_q, redundant=True)


@pytest.fixture(scope="module")
def random_chains(tmp_path_factory):
    directory = tmp_path_factory.mktemp("kchains")
    out = []
    for seed in range(40):
        rng = np.random.default_rng(1000 + seed)
        spec = random_chain(rng)
        robot = stiffpin.load(spec.write(directory, f"c{seed}.urdf"))
        Q = np.stack([robot.configuration(random_configuration(rng, spec)) for _ in range(80)])
        out.append((seed, robot, Q))
    return out


def test_compiled_batches_equal_the_numpy_reference_and_single_calls_on_random_chains(random_chains):
    compared = 0
    for seed, robot, Q in random_chains:
        try:
            ref = _reference(robot, lambda robot=robot, Q=Q: robot.stiffness_many(Q))
        except SingularityError as error:
            # The same refusal, naming the same configuration, from the compiled path.
            with pytest.raises(SingularityError) as compiled:
                robot.stiffness_many(Q)
            assert str(compiled.value) == str(error), seed
            assert compiled.value.index == error.index
            continue
        K = robot.stiffness_many(Q)
        assert _relative(K, ref) < AGREE, seed
        for i in (0, 37, 79):
            assert _relative(robot.stiffness(Q[i])[None], K[i : i + 1]) < AGREE, (seed, i)
        compared += 1
    assert compared >= 25  # most random chains have a stiffness everywhere


def test_compiled_kernel_matches_eq2_solved_independently(random_chains):
    checked = 0
    for seed, robot, Q in random_chains[:15]:
        chain = robot.chain()
        # The Jacobians straight from Pinocchio, not through the kernel's gather.
        J = np.stack([pin.computeFrameJacobian(chain.model, chain.model.createData(), q, chain.frame_id, pin.LOCAL_WORLD_ALIGNED)
                      for q in chain.space.from_user(Q)])
        J_theta, J_q = J[:, :, chain.theta_cols], J[:, :, chain.q_cols]
        try:
            K = robot.stiffness_many(Q)
        except SingularityError:
            continue
        for i in range(0, Q.shape[0], 8):
            ref = _eq2(J_theta[i], chain.C_theta, J_q[i])
            assert np.abs(K[i] - ref).max() <= ORACLE * np.abs(ref).max(), (seed, i)
            checked += 1
    assert checked > 50


def test_lanes_and_one_at_a_time_agree_across_batch_sizes_and_order(random_chains):
    # Batches below serial.LANES fill part of one block of lanes, larger ones several; any
    # batch, any order, the same matrix for a configuration.
    _, robot, Q = next((s, r, q) for s, r, q in random_chains if _has_stiffness(r, q))
    full = robot.stiffness_many(Q)
    rng = np.random.default_rng(3)
    for size in (1, serial.LANES - 1, serial.LANES, serial.LANES + 1, Q.shape[0]):
        order = rng.permutation(Q.shape[0])[:size]
        assert _relative(robot.stiffness_many(Q[order]), full[order]) < 1e-13


def _has_stiffness(robot, Q):
    try:
        robot.stiffness_many(Q)
    except SingularityError:
        return False
    return True


@pytest.mark.parametrize("name", ["ur5", "panda", "kinova"])
def test_erd_arms_compiled_equal_the_reference_including_refusals(name, tmp_path):
    path = tmp_path / f"{name}.stiffpin.xml"
    path.write_text(erd_arms.annotation(name))
    robot = stiffpin.load(path)
    rng = np.random.default_rng(11)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    Q = rng.uniform(np.maximum(lo, -3.0), np.minimum(hi, 3.0), (200, robot.nq))
    K = robot.stiffness_many(Q)
    R = _reference(robot, lambda: robot.stiffness_many(Q))
    # Random configurations come close to these arms' singularities, where C0's condition
    # reaches 1e6: there any two correct evaluations (the reference's own batched and LAPACK
    # paths among them) differ by about eps * cond. Each configuration's bound says so, and
    # the worst ones are checked against 50-digit arithmetic.
    chain = robot.chain()
    J_theta, _ = chain.jacobians(Q)
    cond = np.linalg.cond(sm.spring_compliance(J_theta, chain.C_theta))
    err = np.abs(K - R).max(axis=(1, 2)) / np.abs(R).max(axis=(1, 2))
    assert np.all(err <= AGREE + 1e-16 * cond), float((err / (AGREE + 1e-16 * cond)).max())
    assert np.median(err) < AGREE
    mpmath.mp.dps = 50
    for i in np.argsort(-err)[:3]:
        C0 = mpmath.matrix(J_theta[i].tolist()) * mpmath.matrix(chain.C_theta.tolist()) * mpmath.matrix(J_theta[i].T.tolist())
        exact = np.array((C0**-1).tolist(), dtype=float)
        assert np.abs(K[i] - exact).max() <= (1e-13 + 1e-16 * cond[i]) * np.abs(exact).max()
    # At q = 0 these arms are singular (wrist or elbow): both paths refuse with one message.
    Q[123] = 0.0
    with pytest.raises(SingularityError) as compiled:
        robot.stiffness_many(Q)
    with pytest.raises(SingularityError) as reference:
        _reference(robot, lambda: robot.stiffness_many(Q))
    assert str(compiled.value) == str(reference.value)
    assert compiled.value.index == reference.value.index == 123


def test_ill_conditioned_springs_and_near_redundant_passive_joints_are_handed_back(load_urdf):
    """Springs over twelve decades make K_C^0 inaccurate and a passive pair close to parallel
    is ill-conditioned: the kernel hands those rows back and 'nullspace' decides them, as the
    reference does."""
    rng = np.random.default_rng(8)
    spec = random_chain(rng, n_passive=2, n_sprung=6, n_link_springs=0)
    robot = load_urdf(spec.urdf)
    chain = robot.chain()
    Q = np.stack([robot.configuration(random_configuration(rng, spec)) for _ in range(100)])
    J_theta, J_q = chain.jacobians(Q)
    J_theta = J_theta.copy()
    J_theta[:50] *= np.array([1e-6, 1, 1, 1, 1, 1e6])[: J_theta.shape[2]]  # C0's pivots spread
    J_q = J_q.copy()
    J_q[50:, :, 1] = J_q[50:, :, 0] + 3e-6 * J_q[50:, :, 1]  # two passive twists nearly parallel
    K, status = chain.kernel.from_split(J_theta, J_q)
    assert status[:50].all() and status[50:].all()
    got, used = chain.stiffness_from_jacobians(J_theta, J_q)
    ref, ref_used = _reference(robot, lambda: chain.stiffness_from_jacobians(J_theta, J_q))
    assert (used == ref_used).all() and set(used) == {"nullspace"}
    assert _relative(got, ref) < AGREE


def test_long_chains_with_more_than_six_passive_joints_take_the_lanes_and_agree(load_urdf):
    for n_q in (8, 20):
        robot = load_urdf(long_chain_urdf(n_q))
        Q = np.random.default_rng(n_q).uniform(-1.0, 1.0, (100, robot.nq))
        K = robot.stiffness_many(Q)
        assert _relative(K, _reference(robot, lambda robot=robot, Q=Q: robot.stiffness_many(Q))) < AGREE
        chain = robot.chain()
        J_theta, J_q = chain.jacobians(Q[:5])
        for i in range(5):
            ref = _eq2(J_theta[i], chain.C_theta, J_q[i])
            assert np.abs(K[i] - ref).max() <= ORACLE * np.abs(ref).max()


def test_the_screen_never_passes_a_span_an_svd_calls_rigid():
    """The lanes' determinant bound (serial._screen_lanes) is sufficient: where it passes, the
    scaled unit columns' singular values are above RIGID_RTOL of the largest (decided here by
    LAPACK's SVD)."""
    rng = np.random.default_rng(4)
    inv_scale = 1.0 / sm.scaling(0.7)
    passed = refused = 0
    for trial in range(3000):
        k = int(rng.integers(6, 12))
        J = rng.normal(size=(6, k))
        # Push the span towards rank 5 at every scale, so both outcomes are exercised.
        J[:, -1] = J[:, 0] * (1 + 10.0 ** rng.uniform(-12, 0) * rng.normal())
        if trial % 2:
            u = rng.normal(size=6)
            J -= np.outer(u, u @ J) / (u @ u) * (1 - 10.0 ** rng.uniform(-9, -3))
        A = J * inv_scale[:, None]
        A = A / np.linalg.norm(A, axis=0)
        G = np.ascontiguousarray((A @ A.T)[:, :, None])
        ok = np.ones(1, dtype=bool)
        serial._screen_lanes(G, np.empty((6, 6, 1)), np.empty(1), np.empty((3, 1)), ok, 1, k, False)  # noqa: SLF001
        sv = np.linalg.svd(A, compute_uv=False)
        if ok[0]:
            passed += 1
            assert sv[5] > 1e-6 * sv[0]
        else:
            refused += 1
    assert passed > 100 and refused > 100


def test_the_backend_is_a_robot_setting_with_an_environment_default(tmp_path):
    robot = stiffpin.load(zoo.path("beam_arm"))
    assert robot.backend.name == "numba" and robot.chain().backend is robot.backend
    robot.backend = "numpy"
    assert robot.backend.name == "numpy"
    assert stiffpin.load(zoo.path("beam_arm"), backend="numpy").backend.name == "numpy"
    with pytest.raises(ConfigurationError, match="backend 'fortran': choose one of numpy, numba"):
        robot.backend = "fortran"
    code = "from stiffpin import backends; print(backends.default_name())"
    for value, want in (("numpy", "numpy"), ("0", "numpy"), ("", "numba")):
        env = dict(os.environ, STIFFPIN_KERNELS=value)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout.split()
        assert out == [want], value
    assert backends.default_name() == "numba"


def test_a_kernel_compiled_once_is_loaded_from_the_cache_by_the_next_process(tmp_path):
    # A fresh cache directory: not cached before, cached after, and a second process loads the
    # kernels (no new index file). The chain kernels only: the whole set is the CLI test's.
    code = ("import stiffpin.kernels as k; from stiffpin.kernels import serial; before = k.is_cached(); serial.warm_up(); "
            "print(before, k.is_cached(), len(k.cache_files()))")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    first = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout.split()
    assert first[:2] == ["False", "True"] and int(first[2]) > 0
    second = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout.split()
    assert second == ["True", "True", first[2]]


@pytest.mark.slow
def test_stiffpin_compile_fills_the_cache_and_the_cli_announces_only_a_cold_one(tmp_path):
    """A fresh cache: ``stiffpin analyze`` announces the compilation on stderr (its JSON on
    stdout unchanged); then ``stiffpin compile`` only loads, and a second analysis is silent."""
    urdf = str(zoo.path("beam_arm"))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    cli = [sys.executable, "-c", "import sys; from stiffpin.cli import main; sys.exit(main(sys.argv[1:]))"]
    first = subprocess.run([*cli, "analyze", urdf, "--json"], capture_output=True, text=True, env=env)
    assert first.returncode == 0, first.stderr
    assert "compiling the numeric kernels, once for this installation" in first.stderr
    compiled = subprocess.run([*cli, "compile"], capture_output=True, text=True, env=env)
    assert compiled.returncode == 0 and "kernels loaded in" in compiled.stdout and "compiling" not in compiled.stderr
    assert compiled.stdout.count(str(tmp_path / "cache")) == 2  # both kernel folders' caches (stiffpin/kernels, stiffpin/ik)
    second = subprocess.run([*cli, "analyze", urdf, "--json"], capture_output=True, text=True, env=env)
    assert second.returncode == 0 and "compiling" not in second.stderr
    assert second.stdout == first.stdout


def test_the_lanes_screen_decides_as_the_loop_when_a_link_spring_alone_does_not_span(random_chains):
    """The lanes try a link spring's six columns first; where those do not prove the span (here
    scaled to nothing on half the rows, or on one row of each lane) every column decides, as
    a batch of one configuration decides."""
    for seed, robot, Q in random_chains:
        chain = robot.chain()
        if sum(c.kind == "link" for c in chain.coordinates) < 6:
            continue
        Qs = np.concatenate([Q, Q])[: 2 * serial.LANES]
        J_theta, J_q = chain.jacobians(Qs)
        J_theta = J_theta.copy()
        link = [k for k, c in enumerate(chain.coordinates) if c.kind == "link"][:6]
        J_theta[::2, :, link] *= 1e-12  # half the rows: the link spring's columns negligible
        J_theta[5, :, link] = 0.0
        K, status = chain.kernel.from_split(J_theta, J_q)
        for i in range(J_theta.shape[0]):
            Ki, si = chain.kernel.from_split(J_theta[i : i + 1], J_q[i : i + 1])
            assert si[0] == status[i], (seed, i)
            if not si[0]:
                assert np.abs(Ki[0] - K[i]).max() <= 1e-13 * np.abs(K[i]).max(), (seed, i)
        return
    pytest.fail("no random chain with a link spring")


def test_the_cache_is_looked_for_where_numba_writes_it(tmp_path, monkeypatch):
    # numba's own locators name the directories; kernels.cache_places must list the ones it uses,
    # for each folder that holds kernels (stiffpin/kernels/ and stiffpin/ik/).
    from numba.core.caching import UserProvidedCacheLocator, UserWideCacheLocator

    from stiffpin.ik import kernels as ik_kernels

    modules = {"kernels": serial, "ik": ik_kernels}
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    import numba.core.config

    monkeypatch.setattr(numba.core.config, "CACHE_DIR", str(tmp_path))
    by_folder = kernels.cache_places_by_folder()
    assert list(by_folder) == list(modules)
    for folder, module in modules.items():
        assert by_folder[folder] == [Path(UserProvidedCacheLocator(module.warm_up, module.__file__).get_cache_path())]
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    by_folder = kernels.cache_places_by_folder()
    for folder, module in modules.items():
        assert by_folder[folder][0] == Path(module.__file__).resolve().parent / "__pycache__"
        assert by_folder[folder][1] == Path(UserWideCacheLocator(module.warm_up, module.__file__).get_cache_path())
    assert kernels.cache_places() == [place for places in by_folder.values() for place in places]


def test_the_probes_world_jacobians_give_the_frames_position_and_the_same_stiffness(random_chains):
    """A chain's probe (a spherical joint at its frame): from WORLD joint Jacobians the kernel
    reads the frame's position (probe_point) as Pinocchio's frame placement, and its batches
    from them (Chain.stiffness_at) equal its batches from frame Jacobians; a configuration
    whose continuous joint is not a unit (cos, sin) pair is handed back, not misread."""
    from stiffpin import methods

    for _, robot, Q in random_chains[:8]:
        chain = robot.chain()
        Qm = chain.space.from_user(Q)
        W = chain.world_jacobians(Qm)
        p = np.empty(3)
        for i in range(0, len(Qm), 7):
            assert serial.probe_point(W[i], chain.probe[2], p)
            pin.framesForwardKinematics(chain.model, chain.data, Qm[i])
            assert np.abs(p - chain.data.oMf[chain.frame_id].translation).max() < 1e-14 * max(1.0, np.abs(p).max())
        K_frame = methods.compute_full("auto", chain, chain.frame_jacobians(Qm)[0])[0]
        assert _relative(chain.stiffness_at(Qm), K_frame) < AGREE


def test_a_probe_off_a_rotation_is_handed_back_to_the_frame_jacobian(tmp_path):
    """Kinova's continuous joints at (cos, sin) pairs that are not unit (Pinocchio takes them as
    given): its frame is then not at a rotation; those configurations take the frame Jacobian."""
    path = tmp_path / "kinova.stiffpin.xml"
    path.write_text(erd_arms.annotation("kinova"))
    robot = stiffpin.load(path)
    chain = robot.chain()
    rng = np.random.default_rng(5)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    Q = rng.uniform(np.maximum(lo, -3.0), np.minimum(hi, 3.0), (serial.LANES, robot.nq))
    Qm = chain.space.from_user(Q)
    W = chain.world_jacobians(Qm)
    assert not any(serial.probe_point(W[i], chain.probe[2], np.empty(3)) for i in range(len(Qm)))
    _, status = chain.kernel.stiffness(W, chain.probe[2])
    assert (status == serial.HANDED_BACK).all()
    want = _reference(robot, lambda: robot.stiffness_many(Q))
    assert _relative(robot.stiffness_many(Q), want) < 1e-10


SERIAL_KERNELS = ("_batch",)


def test_warm_up_compiles_what_the_serial_paths_call(random_chains, load_urdf):
    """After warm_up (what `stiffpin compile` runs), batches of any size, from the probe's
    Jacobians or cut J_theta and J_q, and a chain of 20 passive joints compile nothing more: no
    first call of a user compiles unannounced; the one path has one signature."""
    serial.warm_up()
    before = {name: set(getattr(serial, name).signatures) for name in SERIAL_KERNELS}
    assert all(len(signatures) == 1 for signatures in before.values())
    _, robot, Q = random_chains[0]
    robot.stiffness_many(Q)  # lanes, from the probe
    robot.stiffness_many(Q[:5])  # part of one block of lanes, from the probe
    chain = robot.chain()
    J_theta, J_q = chain.jacobians(Q)
    chain.stiffness_from_jacobians(J_theta, J_q)
    chain.stiffness_from_jacobians(np.ascontiguousarray(J_theta), np.ascontiguousarray(J_q))
    robot.stiffness(Q[0])
    long = load_urdf(long_chain_urdf(20))
    long.stiffness_many(np.random.default_rng(3).uniform(-1.0, 1.0, (70, long.nq)))
    assert {name: set(getattr(serial, name).signatures) for name in SERIAL_KERNELS} == before
