"""Simulated laser-tracker measurements for a measurement plan (docs/identify.md).

Reads a plan (the table ``stiffpin design -o`` writes: joints or pose, wrench, targets, sK; the d
columns empty), computes each target's displacement with the engine's compliance of a "true"
robot (the given one with some joint stiffnesses changed), adds Gaussian noise of each row's sK and
writes the filled table atomically:

    python scripts/simulate_tracker.py models/ur5.stiffpin.xml plan.csv -o tracker.csv --stiffness elbow_joint=2.4e4 --seed 1
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
import tempfile
from pathlib import Path

import numpy as np


def true_robot(path: str, stiffness: dict):
    """The robot of ``path`` with the joint stiffnesses of ``stiffness`` [N·m/rad or N/m] written into a copy of its annotations."""
    from lxml import etree

    import stiffpin

    robot = stiffpin.load(path)
    if not stiffness:
        return robot
    source = Path(robot.annotations.source)
    tree = etree.parse(str(source))
    block = tree.getroot() if tree.getroot().tag == "stiffpin" else next(tree.getroot().iter("stiffpin"))
    for name, value in stiffness.items():
        joint = next((j for j in block.iter("joint") if j.get("name") == name and j.get("stiffness")), None)
        if joint is None:
            raise SystemExit(f"simulate_tracker: {path} has no joint spring {name!r}")
        joint.set("stiffness", repr(float(value)))
    with tempfile.NamedTemporaryFile("wb", suffix=source.suffix, dir=source.parent, delete=False) as fh:
        fh.write(etree.tostring(tree))
    try:
        return stiffpin.load(fh.name)
    finally:
        Path(fh.name).unlink()


def simulate(robot, plan: str, seed: int = 0) -> str:
    """The plan's table with every dK column filled: the engine's displacement plus N(0, sK^2) noise."""
    from stiffpin.identify.measurements import read_measurements
    from stiffpin.spatial import skew

    with open(plan, newline="") as fh:
        rows = [row for row in csv.reader(fh) if row]
    header, body = rows[0], rows[1:]
    filled = [[c if c.strip() else "0" for c in row] for row in body]  # the empty d cells, for reading the rest
    table = read_measurements({name.strip(): np.array([float(row[i]) for row in filled]) for i, name in enumerate(header)}, robot)
    Q = table.configurations(robot)
    C = robot.compliance_many(Q)
    twist = np.einsum("nij,nj->ni", C, table.wrenches)
    R = robot.frame_placements(Q)[:, :3, :3]
    r = np.einsum("nij,ntj->nti", R, table.offsets)
    d = twist[:, None, :3] - np.einsum("ntij,nj->nti", skew(r), twist[:, 3:])
    rng = np.random.default_rng(seed)
    d = d + rng.normal(size=d.shape) * table.sigmas[..., None]
    for i, row in enumerate(filled):
        for k in range(table.n_targets):
            for a, axis in enumerate("xyz"):
                row[header.index(f"d{k + 1}_{axis}")] = f"{d[i, k, a]:.9e}"
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows([header, *filled])
    return out.getvalue()


def main(argv=None) -> int:
    from stiffpin.cli.common import assignments
    from stiffpin.io import atomic_write

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("robot", help="the robot (as stiffpin load takes it)")
    parser.add_argument("plan", help="the plan: stiffpin design -o PLAN.csv")
    parser.add_argument("-o", "--output", required=True, help="the filled measurement table")
    parser.add_argument("--stiffness", nargs="+", metavar="JOINT=K", help="the true robot's joint stiffnesses [N·m/rad or N/m] that differ")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    robot = true_robot(args.robot, assignments(args.stiffness, "--stiffness"))
    atomic_write(args.output, simulate(robot, args.plan, args.seed))
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
