"""docs/identify.md's worked example runs in order (in a temporary directory) and prints the numbers it quotes."""

from __future__ import annotations

import re
import shlex
import sys
from pathlib import Path

import pytest

from stiffpin.cli import main

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "identify.md").read_text()


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+\.\d+e[-+]\d+|-?\d+\.\d+", text)]


def _blocks(language: str) -> list[str]:
    """The doc's fenced blocks of one language ("" for output)."""
    blocks, current, open_as = [], [], None
    for line in DOC.splitlines():
        if line.startswith("```"):
            if open_as is None:
                open_as, current = line[3:].strip(), []
            else:
                if open_as == language:
                    blocks.append("\n".join(current))
                open_as = None
        elif open_as is not None:
            current.append(line)
    return blocks


def _quoted(first_words: str) -> str:
    """The doc's quoted output line that starts with ``first_words``."""
    return next(line for block in _blocks("") for line in block.splitlines() if line.strip().startswith(first_words))


def test_the_worked_example_runs_and_prints_what_the_doc_quotes(tmp_path, monkeypatch, capsys):
    for name in ("models", "scripts", "docs"):
        (tmp_path / name).symlink_to(ROOT / name)
    monkeypatch.chdir(tmp_path)
    sys.path.insert(0, str(ROOT / "scripts"))
    import simulate_tracker

    [block] = _blocks("sh")
    printed = {}
    for command in [line for line in block.splitlines() if line.strip()]:
        words = shlex.split(command)
        if words[0] == "python":
            assert words[1] == "scripts/simulate_tracker.py"
            assert simulate_tracker.main(words[2:]) == 0
        else:
            assert main(words[1:]) == 0, (command, capsys.readouterr().err)
        printed[command] = capsys.readouterr().out
    design, _, identify, joints, analyze = printed.values()
    for quoted_start in ("chosen design:", "expected RMS error"):
        line = next(x for x in design.splitlines() if x.startswith(quoted_start))
        assert _numbers(line) == pytest.approx(_numbers(_quoted(quoted_start)), rel=1e-3), line
    for quoted_start in ("rank ", "shoulder_pan_joint", "wrist_2_joint", "c_elbow_joint + c_upper_arm_tube.ry ="):
        line = next(x for x in identify.splitlines() if x.strip().startswith(quoted_start))
        assert _numbers(line) == pytest.approx(_numbers(_quoted(quoted_start)), rel=1e-3), line
    for quoted in ("elbow_joint and upper_arm_tube.ry act in series here", "wrist_3_joint has no effect"):
        assert quoted in identify
    import json

    elbow = next(p for p in json.loads(joints)["parameters"] if p["name"] == "elbow_joint")
    assert f"{elbow['compliance']:.3g}" == "4.15e-05" and "4.15e-5 ± 0.02e-5" in DOC and f"{elbow['std']:.1g}" == "2e-07"
    assert "rank 6" in analyze and (tmp_path / "design.png").stat().st_size > 5000
    [python] = _blocks("python")
    exec(compile(python, "docs/identify.md", "exec"), {})
