"""Benchmark: how long stiffpin takes to read, or to refuse, large URDFs (docs/guarantees.md).

Prints, for wide URDFs of N fixed joints (one root link, N leaf links):

- ``tree``: :meth:`stiffpin.annotations.UrdfTree.from_xml` alone on the parsed file, with the
  joint-count limit switched off, so its cost in N shows (the link-name check was a list lookup,
  quadratic: 4.6 s at 10,000 links and 55 s at 40,000 before issue 17);
- ``refuse``: :func:`stiffpin.load` from the file to its one-line refusal (the joint limit).

With ``--dof``, for chains of N sprung revolute joints (the degree-of-freedom limit off): the time
of one Pinocchio ``Data`` and the memory it takes, and, in a fresh process each, the time of
:func:`stiffpin.load` and of a first stiffness with the process's peak memory (where
:data:`stiffpin.annotations.MAX_DOF` is set from).

    python scripts/bench_limits.py             # N = 10,000 and 40,000
    python scripts/bench_limits.py 1000 60000  # other sizes
    python scripts/bench_limits.py --dof 128 256 320
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lxml import etree

import stiffpin
from stiffpin import annotations


def wide_urdf(n: int) -> str:
    """A URDF of one root link and ``n`` fixed joints to leaf links."""
    parts = ['<robot name="wide">', '<link name="r"/>']
    parts += [f'<link name="k{i}"/><joint name="f{i}" type="fixed"><parent link="r"/><child link="k{i}"/></joint>' for i in range(n)]
    return "\n".join([*parts, "</robot>"])


def time_tree(text: str) -> float:
    """Seconds of ``UrdfTree.from_xml`` on ``text``, the size limits off."""
    tree = etree.ElementTree(etree.fromstring(text.encode()))
    limits = annotations.MAX_JOINTS, annotations.MAX_LINKS
    annotations.MAX_JOINTS = annotations.MAX_LINKS = len(text)
    try:
        start = time.perf_counter()
        annotations.UrdfTree.from_xml(tree, "wide.urdf")
        return time.perf_counter() - start
    finally:
        annotations.MAX_JOINTS, annotations.MAX_LINKS = limits


def time_refusal(text: str) -> tuple[float, str]:
    """Seconds from :func:`stiffpin.load` to its error, and the error line."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "wide.urdf"
        with open(path, "w") as fh:  # scratch: a private temporary directory
            fh.write(text)
        start = time.perf_counter()
        try:
            stiffpin.load(path)
        except stiffpin.StiffpinError as exc:
            return time.perf_counter() - start, str(exc)
    raise SystemExit("the file was not refused")


def sprung_chain(n: int) -> str:
    """A chain of ``n`` revolute joints (about x, y, z in turn, 1 cm apart), each sprung."""
    parts = ['<robot name="chain">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(f'<link name="l{i}"/><joint name="j{i}" type="revolute"><origin xyz="0.01 0 0" rpy="0.3 0.2 0.1"/>'
                     f'<axis xyz="{("1 0 0", "0 1 0", "0 0 1")[i % 3]}"/><limit effort="1" velocity="1" lower="-1" upper="1"/>'
                     f'<parent link="l{i - 1}"/><child link="l{i}"/></joint>')
    springs = "".join(f'<joint name="j{i}" stiffness="1e3"/>' for i in range(1, n + 1))
    return "\n".join([*parts, f'<stiffpin>{springs}<endpoint frame="l{n}"/></stiffpin></robot>'])


DOF_CHILD = """
import resource, sys, time
import pinocchio as pin
import stiffpin
from stiffpin import annotations
annotations.MAX_DOF = 10**6
text = sys.stdin.read()
model = pin.buildModelFromXML(text[: text.index("<stiffpin>")] + "</robot>")
def rss():
    return next(int(l.split()[1]) / 1024 for l in open("/proc/self/status") if l.startswith("VmRSS"))
before, start = rss(), time.perf_counter()
data = model.createData()
made, grown = time.perf_counter() - start, rss() - before
del data
start = time.perf_counter()
robot = stiffpin.load(text)
loaded = time.perf_counter() - start
start = time.perf_counter()
robot.stiffness({"j1": 0.2})
first = time.perf_counter() - start
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"one Data {made:.2f} s, {grown:.0f} MB; load {loaded:.2f} s, first stiffness {first:.2f} s, peak {peak / 1024:.2f} GB")
"""


def time_dof(n: int) -> str:
    """The line of ``--dof`` for a chain of ``n`` joints, measured in a fresh process."""
    done = subprocess.run([sys.executable, "-c", DOF_CHILD], input=sprung_chain(n), capture_output=True, text=True, check=True)
    return done.stdout.strip()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int, default=[10_000, 40_000], help="numbers of joints")
    parser.add_argument("--dof", nargs="+", type=int, metavar="N", help="time and memory of chains of N degrees of freedom instead")
    args = parser.parse_args(argv)
    for n in args.dof or ():
        print(f"dof = {n:>4}: {time_dof(n)}")
    if args.dof:
        return 0
    for n in args.sizes:
        text = wide_urdf(n)
        refuse, message = time_refusal(text)
        print(f"N = {n:>6} ({len(text) / 1e6:.1f} MB): tree {time_tree(text):.2f} s, refuse {refuse:.2f} s: {message[:90]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
