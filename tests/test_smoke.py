"""End-to-end checks of the first analysis in the README."""

import json
from pathlib import Path

import numpy as np

from stiffpin.cli import main

MODELS = Path(__file__).resolve().parent.parent / "models"


def test_readme_first_analysis_reports_rank_3_and_the_centre(capsys):
    assert main(["analyze", str(MODELS / "gough_a.urdf"), "--pose", "0", "0", "0.8", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert "rank 3" in out
    assert out.count("through (0, 0, 1.6)") == 3


def test_analyze_json_has_the_documented_keys(capsys):
    assert main(["analyze", str(MODELS / "planar_arm.urdf"), "--q", "shoulder=0.4", "elbow=-0.8", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    K = np.array(data["stiffness"])
    assert K.shape == (6, 6)
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-9 * np.abs(K).max())
    assert data["rank"] == 6 and data["frame"] == "tool0" and data["method"] == "recursive"
