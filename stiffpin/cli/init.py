"""``stiffpin init``: a first annotation file for a URDF, to fill and check."""

from __future__ import annotations

import sys
from pathlib import Path

from stiffpin.exceptions import ConfigurationError


def _stiffness_arguments(values) -> float | dict | None:
    """``--joint-stiffness 3e5`` (every joint on the chain) or ``NAME=K`` pairs."""
    if not values:
        return None
    if len(values) == 1 and "=" not in values[0]:
        try:
            return float(values[0])
        except ValueError:
            raise ConfigurationError(f"--joint-stiffness takes K or NAME=K [N·m/rad or N/m], got {values[0]!r}") from None
    from stiffpin.cli.common import assignments

    return assignments(values, "--joint-stiffness")


def cmd_init(args) -> int:
    """Write an annotation file naming its robot, with every movable joint listed (a stiffness
    where one is given, else a commented line to fill) and the endpoint guessed from the tree.
    """
    from stiffpin.inspect import annotation_template, inspect_urdf
    from stiffpin.io import atomic_write

    summary = inspect_urdf(args.file)
    if summary.annotated:
        raise ConfigurationError(f"{args.file} is already annotated ({summary.annotations}); see 'stiffpin check {args.file}'")
    out = Path(args.output) if args.output else None
    if out is not None and out.exists() and not args.force:
        raise ConfigurationError(f"{out} exists; pass --force to replace it")
    from stiffpin.cli.common import assignments

    reference = assignments(args.q, "--q") if args.q else None
    template = annotation_template(summary, joint_stiffness=_stiffness_arguments(args.joint_stiffness), passive=args.passive or (),
                                   endpoint=args.endpoint, out=out, reference=reference)
    notes = [f"endpoint {template.endpoint_note}" if template.endpoint else f"no endpoint: {template.endpoint_note}"]
    notes.append(f"reference configuration {', '.join(f'{k}={v:.6g}' for k, v in template.reference.items()) or 'at zero'}: {template.reference_note}")
    if template.to_fill:
        notes.append(f"{len(template.to_fill)} joint(s) to fill: {', '.join(template.to_fill)}")
    if out is None:
        print(template.text, end="")
        for note in notes:
            print(f"stiffpin init: {note}", file=sys.stderr)
        return 0
    atomic_write(out, template.text)
    print(f"wrote {out}")
    for note in notes:
        print(f"  {note}")
    print(f"next: fill the values, then 'stiffpin check {out}'")
    return 0


def add_parser(sub) -> None:
    """Register ``init``."""
    p = sub.add_parser("init", help="write a first annotation file for a URDF", description=cmd_init.__doc__)
    p.add_argument("file", help="a URDF without a <stiffpin> block, or erd:NAME for a stock robot of example-robot-data")
    p.add_argument("--joint-stiffness", nargs="+", metavar="K|NAME=K",
                   help="a stiffness [N·m/rad revolute, N/m prismatic] for every movable joint on the endpoint's chain, or NAME=K pairs")
    p.add_argument("--passive", nargs="+", metavar="NAME", help="passive joints")
    p.add_argument("--endpoint", metavar="FRAME", help="the frame whose stiffness is computed (default: guessed from the tree's leaves)")
    p.add_argument("--q", nargs="+", metavar="NAME=VALUE", help="the <reference> configuration written [rad or m] (joints not named at zero; "
                   "default a generic configuration inside the limits): where poses' working modes are read")
    p.add_argument("-o", "--output", metavar="OUT", help="the annotation file to write (default: stdout)")
    p.add_argument("--force", action="store_true", help="replace OUT if it exists")
    p.set_defaults(func=cmd_init)
