"""Workspace stiffness maps: values against the single-point analysis, the same arrays however
the chunks run (here, local processes, a Dask cluster), masks, files and the command line."""

import struct
import zipfile
from pathlib import Path

import numpy as np
import pytest

import stiffpin
from stiffpin.cli import main
from stiffpin.cli.common import parse_grid_spec
from stiffpin.exceptions import KinematicsError, SingularityError
from stiffpin.maps import METRICS, load_map, stiffness_map
from stiffpin.plots import plot_map

MODELS = Path(__file__).resolve().parent.parent / "models"

GOUGH_A = str(MODELS / "gough_a.urdf")
GOUGH_B = str(MODELS / "gough_b.urdf")
ARM = str(MODELS / "planar_arm.urdf")
WRENCH = np.array([30.0, -20.0, -100.0, 2.0, -1.0, 0.5])


@pytest.fixture(scope="module")
def gough_b():
    return stiffpin.load(GOUGH_B)


@pytest.fixture(scope="module")
def gough_a():
    return stiffpin.load(GOUGH_A)


def _assert_point_matches_analysis(result, m, index):
    """Every metric of map ``m`` at ``index`` equals the analysis ``result`` of that point."""
    K = np.asarray(result.stiffness)
    scale = np.abs(K).max()
    np.testing.assert_allclose(m.stiffness[index], K, rtol=0, atol=1e-9 * scale)
    assert m.metrics["rank"][index] == result.rank
    tv, _ = result.translational_stiffness()
    rv, _ = result.rotational_stiffness()
    np.testing.assert_allclose(
        [m.metrics["min_translational"][index], m.metrics["max_translational"][index]], [tv[0], tv[-1]], rtol=1e-8, atol=1e-9 * scale
    )
    np.testing.assert_allclose(
        [m.metrics["min_rotational"][index], m.metrics["max_rotational"][index]], [rv[0], rv[-1]], rtol=1e-8, atol=1e-9 * scale
    )
    np.testing.assert_allclose(m.metrics["condition"][index], result.condition, rtol=1e-7)
    if m.wrench is not None:
        try:
            t = result.deflection(m.wrench)
        except SingularityError:
            assert np.isinf(m.metrics["deflection"][index])
        else:
            np.testing.assert_allclose(m.metrics["deflection"][index], np.linalg.norm(t[:3]), rtol=1e-7)
            np.testing.assert_allclose(
                m.metrics["rotation"][index],
                np.linalg.norm(t[3:]),
                rtol=1e-7,
                atol=1e-9 * (np.linalg.norm(t[:3]) / m.characteristic_length + np.linalg.norm(t[3:])),
            )


def test_pose_map_values_equal_the_single_point_analysis_at_sampled_points(gough_b):
    m = stiffness_map(
        gough_b, {"x": np.linspace(-0.1, 0.1, 9), "yaw": np.linspace(-0.2, 0.2, 7)}, fixed={"z": 0.82, "roll": 0.05}, wrench=WRENCH
    )
    assert m.stiffness.shape == (9, 7, 6, 6) and m.metrics["min_translational"].shape == (9, 7)
    rng = np.random.default_rng(6)
    for flat in rng.choice(m.metrics["rank"].size, size=8, replace=False):
        index = np.unravel_index(flat, m.shape)
        pose = m.poses[index]
        assert pose[0] == m.axes[0].values[index[0]] and pose[5] == m.axes[1].values[index[1]]
        assert pose[2] == 0.82 and pose[3] == 0.05 and pose[4] == 0.0
        _assert_point_matches_analysis(gough_b.analyze(pose=pose), m, index)


def test_joint_map_values_equal_the_single_point_analysis_at_sampled_points():
    arm = stiffpin.load(ARM)
    m = stiffness_map(arm, [("shoulder", np.linspace(-1, 1, 6)), ("elbow", np.linspace(-2, 2, 9))], wrench=WRENCH)
    rng = np.random.default_rng(7)
    for flat in rng.choice(m.metrics["rank"].size, size=8, replace=False):
        i, j = np.unravel_index(flat, m.shape)
        q = {"shoulder": m.axes[0].values[i], "elbow": m.axes[1].values[j]}
        np.testing.assert_array_equal(m.configurations[i, j], arm.configuration(q))
        _assert_point_matches_analysis(arm.analyze(q), m, (i, j))


def test_case_a_map_shows_its_singular_rotation_as_the_rank(gough_a):
    """Case A (similar hexagons): every leg line meets one point at the home pose, so the
    platform turns freely about it (rank 3); tilting the platform breaks that."""
    m = stiffness_map(gough_a, {"roll": np.linspace(-0.1, 0.1, 5), "pitch": np.linspace(-0.1, 0.1, 5)}, fixed={"z": 0.8})
    rank = m.metrics["rank"]
    assert rank[2, 2] == 3  # (0, 0, 0.8, 0, 0, 0)
    off_home = np.ones(m.shape, bool)
    off_home[2, 2] = False
    assert np.all(rank[off_home] > 3)
    for i, j in np.ndindex(*m.shape):
        assert rank[i, j] == gough_a.analyze(pose=m.poses[i, j]).rank
    assert m.n_singular == np.count_nonzero(rank < 6) and m.n_unreachable == 0


def test_deflection_at_a_singular_point_is_finite_unless_the_wrench_drives_a_free_motion(gough_a):
    """At case A's home pose the free rotations are about (0, 0, 1.6): a vertical force on the
    axis is resisted, a sideways force turns the platform without bound."""
    for wrench, bounded in (([0, 0, -100.0, 0, 0, 0], True), ([50.0, 0, 0, 0, 0, 0], False)):
        m = stiffness_map(gough_a, {"z": np.linspace(0.75, 0.85, 3)}, wrench=wrench)
        assert np.all(m.metrics["rank"] == 3)
        for i in range(3):
            _assert_point_matches_analysis(gough_a.analyze(pose=m.poses[i]), m, (i,))
        assert np.all(np.isfinite(m.metrics["deflection"])) == bounded
        assert np.all(np.isinf(m.metrics["deflection"])) == (not bounded)


def test_masked_points_are_the_unreachable_poses(gough_b):
    m = stiffness_map(gough_b, {"x": np.linspace(-0.4, 0.4, 5), "z": np.linspace(0.5, 2.0, 6)})
    expected = np.zeros(m.shape, bool)
    for index in np.ndindex(*m.shape):
        try:
            gough_b.inverse_kinematics(m.poses[index], reference=gough_b.neutral())
        except KinematicsError:
            expected[index] = True
    assert 0 < expected.sum() < expected.size
    np.testing.assert_array_equal(m.unreachable, expected)
    assert m.n_unreachable == expected.sum()
    assert np.all(np.isnan(m.stiffness[expected])) and np.all(np.isfinite(m.stiffness[~expected]))
    for name, values in m.metrics.items():
        assert np.all(np.isnan(values[expected])), name
    assert np.all(m.masked("min_translational").mask == m.mask)


def test_joint_values_outside_the_limits_are_masked_as_unreachable():
    arm = stiffpin.load(ARM)
    lower, upper = arm.model.lowerPositionLimit[0], arm.model.upperPositionLimit[0]
    m = stiffness_map(arm, {"shoulder": np.linspace(-3.0, 3.0, 13)})
    values = m.axes[0].values
    np.testing.assert_array_equal(m.unreachable, (values < lower) | (values > upper))
    assert m.n_unreachable == 2 and m.n_singular == 0


def test_jobs_2_gives_the_same_arrays_as_jobs_1(tmp_path):
    # 21 x 21 points in chunks of 128: four chunks, so both processes work.
    args = [
        "map",
        GOUGH_B,
        "--grid",
        "x=-0.1:0.1:21",
        "--grid",
        "y=-0.1:0.1:21",
        "--fixed",
        "z=0.8",
        "yaw=0.1",
        "--wrench",
        *map(str, WRENCH),
        "--chunk-size",
        "128",
        "--quiet",
    ]
    assert main([*args, "--out", str(tmp_path / "one.npz")]) == 0
    assert main([*args, "--jobs", "2", "--out", str(tmp_path / "two.npz")]) == 0
    _assert_same_npz(tmp_path / "one.npz", tmp_path / "two.npz")


def _assert_same_npz(a, b):
    with np.load(a) as x, np.load(b) as y:
        assert sorted(x.files) == sorted(y.files)
        for key in x.files:
            if key != "elapsed":
                np.testing.assert_array_equal(x[key], y[key], err_msg=key)


def test_a_local_dask_cluster_gives_the_same_arrays_as_jobs_1(tmp_path, gough_b):
    import distributed

    grid = {"x": np.linspace(-0.1, 0.1, 11), "y": np.linspace(-0.1, 0.1, 11)}
    local = stiffness_map(gough_b, grid, fixed={"z": 0.8}, wrench=WRENCH, chunk_size=32)
    args = [
        "map",
        GOUGH_B,
        "--grid",
        "x=-0.1:0.1:11",
        "--grid",
        "y=-0.1:0.1:11",
        "--fixed",
        "z=0.8",
        "--wrench",
        *map(str, WRENCH),
        "--quiet",
    ]
    assert main([*args, "--out", str(tmp_path / "local.npz")]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster:
        with distributed.Client(cluster) as client:
            remote = stiffness_map(gough_b, grid, fixed={"z": 0.8}, wrench=WRENCH, client=client, chunk_size=32)
        assert main([*args, "--dask", cluster.scheduler_address, "--out", str(tmp_path / "dask.npz")]) == 0
    assert cluster.status.name == "closed"
    np.testing.assert_array_equal(remote.stiffness, local.stiffness)
    np.testing.assert_array_equal(remote.status, local.status)
    for name in local.metrics:
        np.testing.assert_array_equal(remote.metrics[name], local.metrics[name], err_msg=name)
    _assert_same_npz(tmp_path / "local.npz", tmp_path / "dask.npz")


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


@pytest.mark.parametrize("grid, size", [(["x=-0.1:0.1:9", "y=-0.1:0.1:7"], (640, 480)), (["z=0.7:0.9:11"], (500, 300))])
def test_plot_is_a_png_of_the_requested_size(tmp_path, grid, size):
    png = tmp_path / "map.png"
    args = ["map", GOUGH_B, *[a for g in grid for a in ("--grid", g)], "--plot", str(png), "--size", f"{size[0]}x{size[1]}", "--quiet"]
    assert main(args) == 0
    assert _png_size(png) == size


def test_plot_of_case_a_rank_with_singular_points(tmp_path, gough_a):
    m = stiffness_map(gough_a, {"roll": np.linspace(-0.1, 0.1, 5), "pitch": np.linspace(-0.1, 0.1, 5)}, fixed={"z": 0.8})
    for metric in ("rank", "min_translational"):
        png = tmp_path / f"{metric}.png"
        fig = plot_map(m, png, metric=metric, size=(400, 300))
        assert _png_size(png) == (400, 300)
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert labels == ["unreachable (0)", "singular (25)"]
        assert fig.axes[0].get_xlabel() == "roll [rad]" and fig.axes[1].get_ylabel() == METRICS[metric].label


def test_npz_holds_axes_metrics_and_matrices_and_reads_back(tmp_path, gough_b):
    m = stiffness_map(gough_b, {"x": np.linspace(-0.05, 0.05, 3), "z": np.linspace(0.7, 2.0, 4)}, wrench=WRENCH)
    path = tmp_path / "m.npz"
    m.save_npz(path)
    with np.load(path, allow_pickle=False) as z:
        np.testing.assert_array_equal(z["axis_x"], m.axes[0].values)
        assert list(z["axis_names"]) == ["x", "z"] and list(z["axis_units"]) == ["m", "m"]
        assert z["stiffness"].shape == (3, 4, 6, 6)
        assert set(METRICS) <= set(z.files)
        np.testing.assert_array_equal(z["mask"], m.mask)
    back, original = load_map(path).arrays(), m.arrays()
    assert sorted(back) == sorted(original)
    for key in original:
        np.testing.assert_array_equal(back[key], original[key], err_msg=key)
    csv = tmp_path / "m.csv"
    m.save_csv(csv)
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("x [m],z [m],status,min translational [N/m]")
    assert len(lines) == 1 + 12 and sum(",unreachable," in line for line in lines) == m.n_unreachable > 0


def _assert_same_maps(a, b, *, elapsed: bool = True):
    """Two maps hold the same arrays (``elapsed`` aside unless asked), key for key and dtype for dtype."""
    x, y = a.arrays(), b.arrays()
    assert sorted(x) == sorted(y)
    for key in x:
        if key != "elapsed" or elapsed:
            assert x[key].dtype == y[key].dtype, key
            np.testing.assert_array_equal(x[key], y[key], err_msg=key)


def test_a_map_written_as_it_is_computed_holds_the_arrays_of_the_map_in_memory(tmp_path, gough_b):
    grid = {"x": np.linspace(-0.1, 0.1, 7), "y": np.linspace(-0.1, 0.1, 5)}
    kwargs = {"fixed": {"z": 0.8}, "wrench": WRENCH, "chunk_size": 8}  # five chunks, the last one short
    memory = stiffness_map(gough_b, grid, **kwargs)
    path = tmp_path / "m.npz"
    streamed = stiffness_map(gough_b, grid, out=path, **kwargs)
    _assert_same_maps(streamed, memory, elapsed=False)
    assert isinstance(streamed.stiffness, np.memmap) and not streamed.stiffness.flags.writeable  # the file's member, not a copy
    assert not isinstance(memory.stiffness, np.memmap)
    _assert_same_maps(load_map(path), streamed)
    with zipfile.ZipFile(path) as archive:
        assert archive.testzip() is None  # every member's CRC-32 right
        assert {i.compress_type for i in archive.infolist()} == {zipfile.ZIP_STORED}


def test_chunks_that_come_out_of_order_are_written_in_grid_order(tmp_path):
    from stiffpin.io import atomic_file
    from stiffpin.maps.npz import NpzWriter
    from stiffpin.maps.run import _Streamed

    rng = np.random.default_rng(28)
    n, size = 23, 4
    full = {"stiffness": rng.standard_normal((n, 6, 6)), "q": rng.standard_normal((n, 5)), "status": rng.integers(0, 3, n).astype(np.int8),
            "rank": rng.integers(0, 7, n).astype(float)}
    starts = list(range(0, n, size))
    with atomic_file(tmp_path / "m.npz") as fh:
        writer = NpzWriter(fh, "m.npz")
        sink = _Streamed(n, True, (n,), writer, fh)
        for start in rng.permutation(starts):
            sink.add(int(start), {k: v[start : start + size].copy() for k, v in full.items()})
            assert len(sink.waiting) <= len(starts)
        assert sink.waiting == {} and sink.written == n
        views = {k: np.array(v) for k, v in sink.arrays.items()}
        writer.close()
    for key, expected in full.items():
        np.testing.assert_array_equal(views[key], expected, err_msg=key)
    with np.load(tmp_path / "m.npz") as z:
        assert sorted(z.files) == ["configurations", "rank", "status", "stiffness"]
        np.testing.assert_array_equal(z["configurations"], full["q"])
        np.testing.assert_array_equal(z["stiffness"], full["stiffness"])


def test_stored_compressed_and_earlier_releases_files_read_back_as_the_same_map(tmp_path, gough_b):
    m = stiffness_map(gough_b, {"x": np.linspace(-0.05, 0.05, 3), "z": np.linspace(0.7, 2.0, 4)}, wrench=WRENCH)
    m.save_npz(tmp_path / "stored.npz")
    m.save_npz(tmp_path / "compressed.npz", compress=True)
    with open(tmp_path / "old.npz", "wb") as fh:  # scratch: a file as earlier releases wrote it, in pytest's folder
        np.savez_compressed(fh, **m.arrays())
    for name in ("stored", "compressed", "old"):
        _assert_same_maps(load_map(tmp_path / f"{name}.npz"), m)
    with zipfile.ZipFile(tmp_path / "compressed.npz") as archive:
        assert {i.compress_type for i in archive.infolist()} == {zipfile.ZIP_DEFLATED}
    with zipfile.ZipFile(tmp_path / "stored.npz") as archive:
        assert archive.testzip() is None and {i.compress_type for i in archive.infolist()} == {zipfile.ZIP_STORED}


def test_every_member_of_a_stored_file_starts_on_64_bytes(tmp_path, gough_b):
    m = stiffness_map(gough_b, {"x": np.linspace(-0.05, 0.05, 3)}, fixed={"z": 0.8})
    m.save_npz(tmp_path / "m.npz")
    data = (tmp_path / "m.npz").read_bytes()
    with zipfile.ZipFile(tmp_path / "m.npz") as archive:
        for info in archive.infolist():
            name_length, extra_length = struct.unpack("<2H", data[info.header_offset + 26 : info.header_offset + 30])
            start = info.header_offset + 30 + name_length + extra_length
            with archive.open(info) as member:
                version = np.lib.format.read_magic(member)
                {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}[version](member)
                header = member.tell()  # the .npy header's length: the array's data follows
            assert (start + header) % 64 == 0, info.filename


@pytest.mark.parametrize("compress", [False, True], ids=["stored", "compressed"])
def test_an_interrupted_write_leaves_the_previous_file(tmp_path, gough_b, monkeypatch, compress):
    from stiffpin.maps.npz import NpzWriter

    m = stiffness_map(gough_b, {"x": np.linspace(-0.05, 0.05, 3)})
    (tmp_path / "m.npz").write_bytes(b"previous")
    real = NpzWriter.append

    def half_compressed(fh, **arrays):
        fh.write(b"PK\x03\x04 half a zip")
        raise KeyboardInterrupt

    def half_stored(writer, name, rows):
        real(writer, name, rows)  # the first member's rows are in the file
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez_compressed", half_compressed)
    monkeypatch.setattr(NpzWriter, "append", half_stored)
    with pytest.raises(KeyboardInterrupt):
        m.save_npz(tmp_path / "m.npz", compress=compress)
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"] and (tmp_path / "m.npz").read_bytes() == b"previous"


def test_a_map_interrupted_while_its_file_is_written_leaves_the_previous_file(tmp_path, gough_b, monkeypatch):
    import stiffpin.maps.run as run

    (tmp_path / "m.npz").write_bytes(b"previous")
    real, calls = run.compute_chunk, []

    def second_fails(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(run, "compute_chunk", second_fails)
    with pytest.raises(KeyboardInterrupt):
        stiffness_map(gough_b, {"x": np.linspace(-0.05, 0.05, 9)}, fixed={"z": 0.8}, chunk_size=4, out=tmp_path / "m.npz")
    assert len(calls) == 2
    assert [p.name for p in tmp_path.iterdir()] == ["m.npz"] and (tmp_path / "m.npz").read_bytes() == b"previous"


@pytest.mark.parametrize("compress", [False, True], ids=["stored", "compressed"])
def test_a_bad_out_path_is_refused_before_the_map_is_computed(tmp_path, gough_b, monkeypatch, compress):
    import stiffpin.maps.run as run
    from stiffpin.exceptions import OutputError

    def never(*args, **kwargs):
        raise AssertionError("the map was computed before its file was checked")

    monkeypatch.setattr(run, "compute_chunk", never)
    with pytest.raises(OutputError, match="does not exist"):
        stiffness_map(gough_b, {"x": np.linspace(-0.05, 0.05, 3)}, out=tmp_path / "nodir" / "m.npz", compress=compress)


def test_compress_without_out_exits_2_with_one_line(capsys):
    assert main(["map", GOUGH_B, "--grid", "x=-0.1:0.1:3", "--compress", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--compress" in err and "--out" in err


@pytest.mark.parametrize(
    "argv",
    [
        ["--grid", "x=-0.1:0.1"],
        ["--grid", "x=a:0.1:5"],
        ["--grid", "x=0:0.1:0"],
        ["--grid", "x=0:0.1:1"],
        ["--grid", "x=0:0.1:2.5"],
        ["--grid", "shoulder=0:1:3"],
        ["--grid", "x=0:0.1:3", "--grid", "x=0:0.1:3"],
        ["--grid", "x=0:0.1:3", "--fixed", "x=0.2"],
        ["--grid", "x=0:0.1:3", "--fixed", "z"],
        ["--grid", "x=0:0.1:3", "--plot", "map.png", "--size", "big"],
        ["--grid", "x=0:0.1:3", "--metric", "deflection"],
        ["--grid", "x=0:0.1:3", "--jobs", "0"],
        ["--grid", "x=0:0.1:3", "--chunk-size", "0"],
    ],
)
def test_bad_map_arguments_exit_2_with_one_line(capsys, argv):
    assert main(["map", GOUGH_B, *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stiffpin: error:") and err.count("\n") == 1 and "Traceback" not in err


def test_progress_bar_shows_on_request_and_stays_quiet_off_a_terminal(capsys, gough_b):
    stiffness_map(gough_b, {"x": np.linspace(-0.05, 0.05, 3)}, progress=True)
    assert "stiffness map" in capsys.readouterr().err
    # pytest's captured stderr is not a terminal: the command shows no bar, only its summary.
    assert main(["map", GOUGH_B, "--grid", "x=-0.05:0.05:3"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and "0 unreachable, 0 singular" in captured.out


def test_grid_spec_is_a_linspace():
    name, values = parse_grid_spec("x=-0.1:0.1:41")
    assert name == "x"
    np.testing.assert_array_equal(values, np.linspace(-0.1, 0.1, 41))
