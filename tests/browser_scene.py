"""What the browser tests share: headless Chromium (Debian's ``chromium``) as Playwright drives
it, and reading the page's three.js scene back (a node by its path, its matrix in Meshcat's
world, the page's pixels). The ``browser`` and ``page`` fixtures are in tests/conftest.py.
"""

from __future__ import annotations

import io
import shutil

import numpy as np

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
#: The issue's flags for software WebGL in headless Chromium (Playwright adds --headless and a
#: fresh --user-data-dir).
CHROMIUM_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
VIEWPORT = {"width": 800, "height": 600}

NODE = """(path) => { let n = viewer.scene_tree; for (const p of path) { n = n.children[p]; if (!n) return null; } return n; }"""
#: The matrix of a node relative to meshcat's world (the three.js scene is z-up rotated to y-up).
MATRIX_IN_WORLD = f"""(path) => {{
    const find = {NODE};
    const node = find(path);
    if (!node) return null;
    viewer.scene.updateMatrixWorld(true);
    return {{node: Array.from(node.object.matrixWorld.elements), scene: Array.from(viewer.scene.matrixWorld.elements),
             visible: node.object.visible}};
}}"""
SHAPE = ["meshcat", "stiffpin", "ellipsoid", "translational", "shape"]


def wait_for_scene(page, visuals: int, ready=SHAPE):
    """Until the node ``ready`` (sent after the robot's meshes and transforms) has its transform
    and every visual of the robot its mesh; then two frames."""
    page.wait_for_function(
        f"""() => {{ const find = {NODE};
            const node = find({ready!r});
            const visuals = find(["meshcat", "pinocchio", "visuals"]);
            return node && !node.object.matrix.equals(new node.object.matrix.constructor())
                && visuals && Object.values(visuals.children).filter(v => v.children["<object>"]).length === {visuals}; }}""",
        timeout=30000,
    )
    two_frames(page)


def two_frames(page):
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")


def pixels(page) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)


def count_color(image: np.ndarray, color: np.ndarray, tolerance: int = 10) -> int:
    return int(np.sum(np.all(np.abs(image - color) <= tolerance, axis=-1)))


def world_matrix(page, path) -> tuple[np.ndarray, bool]:
    out = page.evaluate(MATRIX_IN_WORLD, path)
    assert out is not None, f"no node {'/'.join(path)} in the page"
    node = np.array(out["node"]).reshape(4, 4).T  # three.js stores column-major
    scene = np.array(out["scene"]).reshape(4, 4).T
    return np.linalg.solve(scene, node), out["visible"]
