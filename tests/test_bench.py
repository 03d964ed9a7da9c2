"""The benchmark must not rot: its quick mode runs in the suite and produces every row.

Timings are not asserted here (targets are met in the benchmark, not in unit tests); the
benchmark itself fails if the batched results drift from the one-at-a-time API or from eq. (2).
"""

import json
import subprocess
import sys
from pathlib import Path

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
