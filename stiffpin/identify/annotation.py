"""The annotation file of an identification: the robot's own ``<stiffpin>`` block with the
identified values written in, a comment before each giving its interval, standing alone
(``<stiffpin robot=...>``; a robot whose URDF holds its block gets a copy of that URDF with the
block replaced), checked by loading it before it is written atomically.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

import numpy as np
from lxml import etree

from stiffpin.exceptions import ConfigurationError
from stiffpin.identify.parameters import AXES, compliance_blocks
from stiffpin.sources import ERD_PREFIX

#: A full link-spring estimate is projected onto the positive semidefinite matrices, its
#: eigenvalues raised to at least this fraction of the largest (the format's springs must be
#: positive definite, eigenvalue ratio within 1e14).
EIGENVALUE_FLOOR = 1e-12
_SOURCES = ("stiffness", "compliance", "beam")


def _comment(text: str) -> etree._Comment:
    return etree.Comment(" " + text.replace("--", "- -") + " ")


def _block_and_robot(robot, out: Path):
    """The robot's ``<stiffpin>`` element (comments kept, a copy) and, for a block inline in a URDF,
    that URDF's root (a copy holding the block); else what ``robot=`` must say from ``out``.
    """
    from stiffpin.annotations import as_urdfdom_reads
    from stiffpin.io import read_limited

    source = robot.annotations.source
    if not Path(source).is_file():
        raise ConfigurationError(f"{robot.path}: the annotations came from {source}, not a file; load the robot from a file to write its identified annotations")
    parser = etree.XMLParser(remove_comments=False, resolve_entities=False, no_network=True)
    tree = as_urdfdom_reads(etree.ElementTree(etree.fromstring(read_limited(source), parser)), source)
    root = copy.deepcopy(tree.getroot())
    if root.tag != "stiffpin":  # the block is inline: the output is the URDF with its block replaced
        _refuse_moved_meshes(root, Path(source), out)
        return next(root.iter("stiffpin")), root, None
    named = root.get("robot")
    if named and named.startswith(ERD_PREFIX):
        target = named
    elif named:
        target = str((Path(source).parent / named).resolve())
    else:
        target = robot.path if robot.path.startswith(ERD_PREFIX) else str(Path(robot.path).resolve())
    said = target if target.startswith(ERD_PREFIX) else os.path.relpath(target, out.resolve().parent)
    return root, None, said


def _refuse_moved_meshes(root, source: Path, out: Path) -> None:
    """A URDF written elsewhere than its source must not carry mesh paths relative to the source's folder."""
    if out.resolve().parent == source.resolve().parent:
        return
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            raise ConfigurationError(f"{out}: {source} holds its own <stiffpin> block, so the identified file is a copy of the URDF, and its mesh "
                                     f"{name!r} is relative to {source.parent}; write OUT in that folder")


def _find(block, tag: str, name: str):
    for el in block.iter(tag):
        if el.get("name") == name:
            return el
    raise ConfigurationError(f"{block.base or 'the annotations'}: no <{tag} name={name!r}> to write the identified value into")


def _interval_text(p) -> str:
    if p.identifiable:
        return f"{p.name}: c = {p.compliance:.6g} {p.unit}, std {p.std:.3g}, 95 %: [{p.ci95[0]:.6g}, {p.ci95[1]:.6g}]"
    return f"{p.name}: not identifiable alone, written {p.value:.6g} {p.unit} (the data's split nearest the model's {p.model:.6g})"


def write_identified(result, path, *, data: str | None = None) -> list[str]:
    """Write ``result``'s values into a copy of its robot's annotations at ``path``; see
    :meth:`stiffpin.identify.result.IdentificationResult.write_annotations`.
    """
    from stiffpin.io import atomic_write

    robot = result.robot
    out = Path(path)
    block, urdf_root, said = _block_and_robot(robot, out)
    if said is not None:
        block.set("robot", said)
    params = result.specs
    blocks = compliance_blocks(robot, params, result.values)
    chains = list(robot.chains.values())
    changes: list[str] = []
    by_spring: dict[str, list] = {}
    for p, est in zip(params, result.parameters):
        by_spring.setdefault(p.spring, []).append((p, est))
    for spring, items in by_spring.items():
        p0 = items[0][0]
        notes = [_interval_text(est) for _, est in items]
        if p0.kind == "joint":
            est = items[0][1]
            el = _find(block, "joint", spring)
            c = est.value
            if not c > 0:
                c = est.model
                change = f"{spring}: the estimate {est.value:.4g} {est.unit} is not positive (the data cannot tell it from rigid): the model's value kept"
                changes.append(change)
                notes.append(change)
            el.set("stiffness", f"{1.0 / c:.10g}")
            notes.append(f"stiffness {1.0 / c:.6g} {'N/m' if est.unit == 'm/N' else 'N·m/rad'}")
        else:
            el = _find(block, "spring", spring)
            cols = [i for i, coord in enumerate(chains[p0.chain].coordinates) if coord.spring == spring]
            C = blocks[p0.chain][np.ix_(cols, cols)]
            w, V = np.linalg.eigh(0.5 * (C + C.T))
            floor = EIGENVALUE_FLOOR * max(w.max(), 0.0)
            if w.max() <= 0:
                C = chains[p0.chain].C_theta[np.ix_(cols, cols)]
                change = f"{spring}: the estimate has no positive eigenvalue: the model's compliance kept"
                changes.append(change)
                notes.append(change)
            elif w.min() < floor:
                C = (V * np.maximum(w, floor)) @ V.T
                change = (f"{spring}: the estimate had eigenvalue(s) down to {w.min():.3g}; projected onto the positive semidefinite matrices "
                          f"(eigenvalues raised to {floor:.3g})")
                changes.append(change)
                notes.append(change)
            for child in [c for c in el if c.tag in _SOURCES]:
                el.remove(child)
            compliance = etree.SubElement(el, "compliance")
            compliance.set("matrix", " ".join(f"{v:.12g}" for v in C.reshape(-1)))
            notes.append(f"compliance written in the spring frame's axes ({' '.join(AXES)})")
        previous = el.getprevious()
        before = (previous.tail if previous is not None else el.getparent().text) or "\n"
        comment = _comment("identified by stiffpin identify. " + "; ".join(notes))
        el.addprevious(comment)
        comment.tail = "\n" + before.rpartition("\n")[2]  # the element keeps its line and indent
    head = [f"identified by stiffpin identify from {data or result.source}: {len(result.parameters)} parameters, "
            f"{result.n_experiments} experiments, rank {result.rank}, chi2 {result.chi2:.4g} on {result.dof} dof ({result.method})"]
    head += [g.note for g in result.unidentifiable]
    text = '<?xml version="1.0"?>\n' + "\n".join(f"<!-- {line.replace('--', '- -')} -->" for line in head) + "\n"
    text += etree.tostring(block if urdf_root is None else urdf_root, encoding="unicode") + "\n"
    _check(robot, text, str(out), urdf_root is not None)  # the file is valid before it is written
    atomic_write(out, text)
    return changes



def _check(robot, text: str, out: str, urdf: bool) -> None:
    """Parse ``text``'s block as the format does and build the robot on it (raises what a reader would)."""
    from stiffpin.annotations import UrdfTree, parse_annotations, parse_xml

    if urdf:
        from stiffpin import load

        load(text)
        return

    block = parse_xml(text=text).getroot()
    annotations = parse_annotations(block, out, UrdfTree.from_xml(robot.urdf_tree, robot.path))
    type(robot)(robot.path, robot.urdf_tree, annotations, robot.given_characteristic_length)
