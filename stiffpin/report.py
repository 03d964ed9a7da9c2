"""Readable text for the command line: the stiffness table and the file summary."""

from __future__ import annotations

import numpy as np

from stiffpin.exceptions import SingularityError

AXIS_NAMES = ("x", "y", "z", "rx", "ry", "rz")
UNITS = "rows: fx fy fz [N], mx my mz [N·m]; columns: dx dy dz [m], drx dry drz [rad]"


def format_matrix(K: np.ndarray, labels=AXIS_NAMES, width: int = 11) -> str:
    """A 6x6 matrix as aligned text with row and column labels."""
    head = " " * 4 + "".join(f"{lab:>{width}}" for lab in labels)
    rows = [head]
    for lab, row in zip(labels, np.asarray(K)):
        rows.append(f"{lab:<4}" + "".join(f"{v:>{width}.4g}" for v in _zeros(row, np.max(np.abs(K)))))
    return "\n".join(rows)


def _zeros(row, scale):
    """Entries that are round-off of the largest (below 1e-12 of it) as 0; only for matrices and
    unit vectors, never for a physical value on its own (a small stiffness prints small).
    """
    return [0.0 if abs(v) < 1e-12 * scale else v for v in row]


def _vec(v) -> str:
    # Round-off relative to the vector's own largest component only: a small deflection prints small.
    return "(" + ", ".join(f"{x:.4g}" for x in _zeros(v, np.max(np.abs(v)))) + ")"


#: Conditions above this are noted as nearly singular: the softest direction's stiffness then
#: carries about condition x 1e-16 relative error.
NOTED_CONDITION = 1e8


def _percent(share: float) -> str:
    """A share as a percentage: one decimal, or two significant digits when that would read 0.0
    (a spring the wrench does not load has a share of exactly 0:
    :meth:`~stiffpin.analysis.StiffnessResult.spring_deflections` drops round-off loads).
    """
    p = 100 * share
    return f"{p:.1f}%" if abs(p) >= 0.05 or p == 0 else f"{p:.2g}%"


def configuration_line(result, robot) -> str | None:
    """``joint values q: shoulder=0.3 elbow=-0.5 [rad, m]``, as computed (a revolute angle given a
    turn away is shown within its limits); None without a robot or a configuration, or for a
    parallel robot (its legs' values are listed with the legs).
    """
    if robot is None or result.configuration is None or result.legs:
        return None
    model, q = robot.model, np.asarray(result.configuration, float)
    parts = []
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        values = q[joint.idx_q : joint.idx_q + joint.nq]
        parts.append(f"{model.names[jid]}={values[0]:.6g}" if joint.nq == 1 else f"{model.names[jid]}=({', '.join(f'{v:.6g}' for v in values)})")
    return f"joint values q: {' '.join(parts)} [rad, m]" if parts else None


def tool_offset_line(tcp) -> str:
    """The line that states a tool point's offset (x, y, z, roll, pitch, yaw) in its frame."""
    return f"tool offset in the frame: xyz {_vec(tcp[:3])} m, rpy {_vec(tcp[3:])} rad"


def format_result(result, robot=None) -> str:
    """The analysis of one configuration as a text report."""
    lines = []
    where = "world-aligned axes at its origin" if result.axes == "world" else "its own axes"
    lines.append(f"stiffness of frame {result.frame!r} ({where}), method {result.method}")
    if "tcp" in result.extra:
        tcp = result.extra["tcp"]
        lines[-1] = lines[-1].replace(f"frame {result.frame!r}", f"the tool point of frame {result.frame!r}")
        lines.append(tool_offset_line(tcp))
        lines.append(f"tool point {_vec(result.placement[:3, 3])} m")
    elif "reference_point" in result.extra:
        lines[-1] = lines[-1].replace(f"of frame {result.frame!r}", f"of frame {result.frame!r} re-expressed at a point")
        lines.append(f"reference point {_vec(result.placement[:3, 3])} m")
    else:
        lines.append(f"frame origin {_vec(result.placement[:3, 3])} m")
    if "pose" in result.extra:
        p = result.extra["pose"]
        lines.append(f"platform pose x y z = {_vec(p[:3])} m, roll pitch yaw = {_vec(p[3:])} rad")
    q_line = configuration_line(result, robot)
    if q_line:
        lines.append(q_line)
    lines.append("")
    lines.append(format_matrix(result.stiffness))
    lines.append(f"  {UNITS}")
    lines.append("")
    rank_note = "non-singular" if not result.singular else f"singular: {6 - result.rank} free motion(s)"
    cond = f"{result.condition:.3g}" if np.isfinite(result.condition) else "inf"
    if not result.singular and not np.isfinite(result.condition):
        rank_note = "numerically singular"
    elif not result.singular and result.condition > NOTED_CONDITION:
        rank_note = f"non-singular, but near a singularity: condition above {NOTED_CONDITION:g}, the softest stiffness known to about {result.condition * 1e-16:.0e} relative"
    lines.append(f"rank {result.rank} ({rank_note}); condition {cond} (scaled by l = {result.characteristic_length:.4g} m)")
    for screw in result.free_screws():
        lines.append(f"  {screw.describe()}")
    tv, tdir = result.translational_stiffness()
    rv, rdir = result.rotational_stiffness()
    lines.append("principal translational stiffness [N/m] (rotations free):")
    for v, d in zip(tv, tdir.T):
        lines.append(f"  {v:>12.4g}  along {_vec(d)}")
    lines.append("principal rotational stiffness [N·m/rad] (translations free):")
    for v, d in zip(rv, rdir.T):
        lines.append(f"  {v:>12.4g}  about {_vec(d)}")
    if result.legs:
        lines.append("legs:")
        for leg in result.legs:
            mode = f", mode {leg.mode}" if getattr(leg, "mode", "") else ""
            lines.append(f"  {leg.tip}: rank {leg.rank}{mode}, " + ", ".join(f"{k}={v:.4g}" for k, v in leg.q.items()))
    if result.wrench is not None:
        lines.append("")
        lines.append(f"under wrench {_vec(result.wrench)} [N, N·m]:")
        try:
            t = result.deflection()
            lines.append(f"  deflection {_vec(t[:3])} m, {_vec(t[3:])} rad  (|d| = {np.linalg.norm(t[:3]):.4g} m)")
            if result.J_theta is not None:
                shares = result.spring_energy_shares()
                lines.append("  springs by share of stored energy: " + ", ".join(f"{k} {_percent(v)}" for k, v in shares[:8]))
                moved = result.spring_translation_shares()
                lines.append("  springs by share of the translation |d|: " + ", ".join(f"{k} {_percent(v)}" for k, v in moved[:8]))
        except SingularityError as exc:
            lines.append(f"  no finite deflection: {exc}")
    return "\n".join(lines)


def format_compliance(result) -> str:
    """A :class:`~stiffpin.analysis.ComplianceResult` as a text report."""
    point = "the tool point" if result.tcp is not None else "its origin"
    where = f"world-aligned axes at {point}" if result.axes == "world" else ("the tool frame's axes" if result.tcp is not None else "its own axes")
    lines = [f"compliance of frame {result.frame!r} ({where})"]
    if result.tcp is not None:
        lines.append(f"tool point {_vec(result.tcp[:3])} m in the frame, at {_vec(result.placement[:3, 3])} m")
    else:
        lines.append(f"frame origin {_vec(result.placement[:3, 3])} m")
    lines += ["", format_matrix(result.compliance)]
    lines.append("  rows: dx dy dz [m], drx dry drz [rad]; columns: fx fy fz [N], mx my mz [N·m]")
    lines.append("")
    if result.wrench is not None:
        t = result.wrench_deflection
        lines.append(f"under the wrench {_vec(result.wrench[:3])} N, {_vec(result.wrench[3:])} N·m:")
        lines.append(f"  deflection {_vec(t[:3])} m, {_vec(t[3:])} rad  (|d| = {np.linalg.norm(t[:3]):.4g} m)")
        lines.append("")
    if result.rank == 6:
        lines.append(f"rank 6: no rigid twist (scaled by l = {result.characteristic_length:.4g} m)")
    else:
        lines.append(f"rank {result.rank}: {6 - result.rank} rigid twist(s), the stiffness is infinite there (scaled by l = {result.characteristic_length:.4g} m)")
    for screw in result.rigid_screws():
        lines.append(f"  {screw.describe('rigid')}")
    return "\n".join(lines)


def reference_text(values) -> str:
    """A reference configuration ({joint: value} or pairs; None: none given) as one line."""
    if values is None:
        return "the URDF's zero (none given: add <reference> to the annotations, where poses' working modes are read)"
    shown = [f"{name}={value:.6g}" for name, value in dict(values).items() if value != 0.0]
    return ", ".join(shown) + " (joints not named at zero)" if shown else "every joint at zero"


def format_description(d: dict) -> str:
    """What ``stiffpin check`` prints."""
    lines = [f"{d['file']}: valid (annotations from {d['annotations']})"]
    lines.append(f"joint springs ({len(d['joint_springs'])}):")
    for s in d["joint_springs"]:
        unit = "N/m" if s["type"] == "prismatic" else "N·m/rad"
        lines.append(f"  {s['joint']:<24} {s['stiffness']:.4g} {unit}")
    lines.append(f"link springs ({len(d['link_springs'])}):")
    for s in d["link_springs"]:
        lines.append(f"  {s['name']:<24} in link {s['link']}, diagonal {' '.join(f'{v:.3g}' for v in s['diagonal'])}{' (coupled)' if s['coupled'] else ''}")
    lines.append(f"passive joints ({len(d['passive_joints'])}): {', '.join(d['passive_joints']) or 'none'}")
    lines.append(f"endpoint: {d['endpoint'] or 'none (pass --frame)'}")
    lines.append(f"reference configuration: {reference_text(d['reference'])}")
    if "platform" in d:
        p = d["platform"]
        lines.append(f"platform {p['name']!r}, reference frame {p['reference_frame']!r}, {len(p['legs'])} legs")
    lines.append("chains:")
    for c in d["chains"]:
        lines.append(f"  to {c['frame']}: springs {', '.join(c['springs']) or 'none'}; passive {', '.join(c['passive']) or 'none'}; "
                     f"{c['spring_coordinates']} spring coordinates; l = {c['characteristic_length']:.4g} m")
    return "\n".join(lines)


def _limits(j) -> str:
    if j.type == "continuous":
        return "unlimited"
    if j.lower is None or j.upper is None:
        return "no limits"
    return f"{j.lower:.4g} to {j.upper:.4g} {j.unit}"


def _joint_line(j) -> str:
    parts = [j.type]
    if j.axis is not None:
        parts.append(f"axis {_vec(j.axis)}")
    if j.movable:
        parts.append(_limits(j))
    if j.mimic:
        parts.append(f"mimics {j.mimic}")
    if j.role == "spring":
        parts.append(f"SPRING {j.stiffness:.4g} {j.stiffness_unit}")
    elif j.role == "passive":
        parts.append("PASSIVE")
    elif j.role == "rigid" and j.movable:
        parts.append("rigid (not annotated)")
    return f"{j.name} ({', '.join(parts)})"


def format_inspection(summary) -> str:
    """What ``stiffpin inspect`` prints for a :class:`stiffpin.inspect.UrdfSummary`."""
    movable = summary.movable_joints
    status = f"annotated by {summary.annotations}" if summary.annotated else "not annotated"
    lines = [f"robot {summary.robot!r} from {summary.urdf} ({status})",
             f"{len(summary.links)} links, {len(summary.joints)} joints, {len(movable)} movable", "", "tree (joint: type, axis in the joint frame, limits):"]
    joints = {j.name: j for j in summary.joints}
    links = {link.name: link for link in summary.links}

    def walk(link_name: str, indent: str) -> None:
        link = links[link_name]
        for jname in link.child_joints:
            j = joints[jname]
            lines.append(f"{indent}└ {_joint_line(j)} -> {j.child}")
            walk(j.child, indent + "  ")

    lines.append(summary.root)
    walk(summary.root, "  ")
    lines.append("")
    order = summary.q_order
    if all(coords == ("q",) for _, coords in order):
        lines.append(f"movable joints ({len(movable)}), q order: {', '.join(j.name for j in movable) or 'none'}")
    else:  # a floating, planar or continuous joint takes more than one coordinate
        shown = ", ".join(name if coords == ("q",) else f"{name} ({len(coords)}: {' '.join(coords)})" for name, coords in order)
        lines.append(f"movable joints ({len(movable)}), q order ({sum(len(c) for _, c in order)} coordinates, robot.nq): {shown}")
    lines.append("frames (link origins at the neutral configuration, world [m]):")
    width = max((len(link.name) for link in summary.links), default=0)
    for link in summary.links:
        tag = "  leaf" if link.leaf else ""
        lines.append(f"  {link.name:<{width}}  {_vec(link.position)}{tag}{'' if link.has_visual else '  (no visual)'}")
    lines.append("chains (root to each leaf, movable joints):")
    for leaf, chain in summary.chains().items():
        lines.append(f"  to {leaf}: {', '.join(chain)}")
    if summary.annotated:
        springs = [j.name for j in movable if j.role == "spring"]
        passive = [j.name for j in movable if j.role == "passive"]
        rigid = [j.name for j in movable if j.role == "rigid"]
        lines.append("annotations:")
        lines.append(f"  springs: {', '.join(springs) or 'none'}; passive: {', '.join(passive) or 'none'}; rigid: {', '.join(rigid) or 'none'}")
        if summary.link_springs:
            lines.append("  link springs: " + ", ".join(f"{n} in {k}" for n, k in summary.link_springs))
        if summary.platform_legs:
            lines.append(f"  platform legs (tips): {', '.join(summary.platform_legs)}")
        lines.append(f"  endpoint: {summary.endpoint or 'none (pass --frame)'}")
        lines.append(f"  reference configuration: {reference_text(summary.reference)}")
    else:
        frame, reason = summary.guess_endpoint()
        lines.append(f"endpoint guess: {reason}")
        lines.append(f"next: stiffpin init {summary.source} -o {summary.robot}.stiffpin.xml  (a template to fill)")
    return "\n".join(lines)


def format_html(result) -> str:
    """A :class:`~stiffpin.analysis.StiffnessResult` for notebooks: the report's first line, the
    stiffness as an HTML table with units, and the rest of the report as preformatted text.
    """
    import html

    text = format_result(result).split("\n")
    K = np.asarray(result.stiffness)
    scale = np.max(np.abs(K)) if K.size else 1.0
    head = "".join(f"<th>{lab}</th>" for lab in ("", *AXIS_NAMES))
    body = "".join(
        "<tr><th>" + lab + "</th>" + "".join(f"<td style='text-align:right'>{v:.4g}</td>" for v in _zeros(row, scale)) + "</tr>"
        for lab, row in zip(AXIS_NAMES, K)
    )
    rest = [line for line in text[1:] if line and not line.startswith(("    ", *(f"{lab:<4}" for lab in AXIS_NAMES))) and UNITS not in line]
    return (f"<div><p>{html.escape(text[0])}</p><table>{'<tr>' + head + '</tr>'}{body}</table>"
            f"<p><small>{html.escape(UNITS)}</small></p><pre>{html.escape(chr(10).join(rest))}</pre></div>")
