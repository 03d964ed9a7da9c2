"""The benchmark must not rot: its quick mode runs in the suite and produces every row.

Timings are not asserted here (targets are met in the benchmark, not in unit tests); the
benchmark itself fails if the batched results drift from the one-at-a-time API or from eq. (2).
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_bench_quick_mode_produces_every_row():
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--quick", "--json"], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)["rows"]
    cases = [r["case"] for r in rows]
    assert any(c.startswith("serial arm") for c in cases)
    assert any(c.startswith("Gough case B") for c in cases)
    assert [c for c in cases if c.startswith("long chain")] == [f"long chain, {n} passive joints" for n in (5, 20, 50)]
    for r in rows:
        for key in ("plain_us", "one_us", "batched_us", "floor_us", "batched_over_floor", "plain_over_batched", "one_over_batched"):
            assert r[key] > 0, (r["case"], key)


def test_bench_memory_row_runs_in_a_fresh_process():
    sys.path.insert(0, str(ROOT))
    from scripts.bench import memory_row

    row = memory_row(200)
    assert row["n"] == 200
    assert row["peak_mib"] >= row["before_mib"] > 0
    assert row["result_mib"] > 0


@pytest.mark.parametrize("compress", [False, True], ids=["stored", "compressed"])
def test_bench_map_row_runs_the_map_with_its_out_file(compress):
    sys.path.insert(0, str(ROOT))
    from scripts.bench import map_row

    row = map_row(6, jobs=2, compress=compress)  # 36 poses: one chunk, one process
    assert row["points"] == 36 and row["compress"] is compress and row["met"] is None
    assert row["file_mb"] > 0.01 and row["map_s"] is not None and row["peak_rss_mib"] > 0
    stored = 36 * 8 * (36 + 36)  # the matrices and configurations alone
    assert (row["file_mb"] * 1e6 < stored) is compress  # only zlib makes the file smaller than its floats


@pytest.mark.slow
def test_bench_random_quick_json_gives_every_target_finite():
    """--quick --random 7 --json: the random rows are produced and checked, and the targets list
    holds every target of issue 19 with finite values, min <= median <= max."""
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--quick", "--random", "7", "--json"],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    cases = [r["case"] for r in result["rows"]]
    assert any(c.startswith("random chain (seed 7") for c in cases)
    assert any(c.startswith("random Gough (seed 7") for c in cases)
    targets = {t["name"]: t for t in result["targets"]}
    expected = {f"serial batched / floor: {m}" for m in ("serial arm", "random chain")}
    expected |= {f"parallel batched (IK included) / floor: {m}" for m in ("Gough B", "random Gough")}
    expected |= {f"one call / plain eq. (2): {m}" for m in ("serial arm", "random chain")}
    assert expected <= set(targets)
    assert sum(name.startswith("long chains 5->50") for name in targets) == 2
    assert len(targets) == len(expected) + 2
    for t in result["targets"]:
        assert math.isfinite(t["value_min"]) and math.isfinite(t["value_max"]), t
        if t["unit"] == "":  # a ratio of times; an added cost per joint may be noise below 0 at quick sizes
            assert t["value_min"] > 0, t
        assert t["value_min"] <= t["value_median"] <= t["value_max"], t
        assert t["met"] == (t["value_median"] <= t["target"]), t
        assert t["met_every_run"] == (t["value_max"] <= t["target"]), t
    assert result["runs"] == 1 and result["seed"] == 7


def test_random_mechanisms_are_a_function_of_the_seed():
    """The same seed draws the same URDF texts (twice in one process, and unlike another seed),
    and the drawn mechanisms are what the benchmark says: a 6-joint chain with 2 passive joints,
    4 joint springs and 2 coupled link springs; a six-legged platform whose legs each have a
    sprung actuator and a link spring."""
    import numpy as np

    import stiffpin

    sys.path.insert(0, str(ROOT))
    from scripts.bench_mechanisms import random_mechanisms, random_spring_matrix

    first, again, other = random_mechanisms(7), random_mechanisms(7), random_mechanisms(8)
    assert (first["chain"], first["gough"]) == (again["chain"], again["gough"])
    assert first["chain"] != other["chain"] and first["gough"] != other["gough"]
    ann = stiffpin.load(first["chain"]).annotations
    assert len(ann.passive_joints) == 2 and len(ann.joint_springs) == 4 and len(ann.link_springs) == 2
    gough = stiffpin.load(first["gough"])
    assert len(gough.legs) == 6
    assert len(gough.annotations.link_springs) == 6 and len(gough.annotations.joint_springs) == 6
    assert len(gough.annotations.passive_joints) == 30  # a universal and a spherical joint per leg
    K = random_spring_matrix(np.random.default_rng(3))
    np.testing.assert_array_equal(K, K.T)
    w = np.linalg.eigvalsh(K)
    assert w[0] > 0 and w[-1] / w[0] < 1e8
    assert np.abs(K - np.diag(np.diag(K))).max() > 1e-3 * np.abs(K).max()  # coupled, not diagonal
