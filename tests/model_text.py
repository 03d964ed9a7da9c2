"""Compare two model files as models, not as bytes.

A generator's numbers come from libm's trigonometry and BLAS, whose last digit differs between
processors (an Intel Xeon writes ``0.9539392014169457`` where an AMD EPYC writes
``0.9539392014169458``). A committed model and what its generator writes on this machine are the
same model when their XML trees have the same elements, attributes, names and comments, and every
number in them agrees to ``RTOL`` relative to the largest number of its attribute (a vector's or
a matrix's entries share a scale: round-off of 3e-12 beside 4e7 is zero) or ``ATOL`` absolute,
for attributes that are zero altogether.
"""

from __future__ import annotations

import re

from lxml import etree

RTOL = 1e-12  # relative: 4 orders above the last digit of a double, far below any model's meaning
ATOL = 1e-15  # absolute [m, rad, or the value's own unit]: for values that should be zero


NUMBER = re.compile(r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)")


def _same_tokens(a: str | None, b: str | None, rtol: float, atol: float) -> bool:
    """The same words and the same numbers: text between numbers equal (whitespace runs alike),
    numbers to ``atol + rtol * scale``, the scale the largest magnitude among the numbers of
    this attribute or text (a matrix's round-off beside its 4e7 entries is zero)."""
    pa, pb = NUMBER.split(" ".join((a or "").split())), NUMBER.split(" ".join((b or "").split()))
    if len(pa) != len(pb):
        return False
    if any(x != y for x, y in zip(pa[0::2], pb[0::2])):  # the text between numbers
        return False
    na, nb = [float(x) for x in pa[1::2]], [float(y) for y in pb[1::2]]
    scale = max(map(abs, na + nb), default=0.0)
    return all(abs(x - y) <= atol + rtol * scale for x, y in zip(na, nb))


def _differences(a, b, where: str, rtol: float, atol: float):
    here = f"{where}/{a.tag if isinstance(a.tag, str) else 'comment()'}"
    if a.tag != b.tag:
        yield f"{where}: <{a.tag}> against <{b.tag}>"
        return
    if not _same_tokens(a.text, b.text, rtol, atol):
        yield f"{here}: text {a.text!r} against {b.text!r}"
    if sorted(a.attrib) != sorted(b.attrib):
        yield f"{here}: attributes {sorted(a.attrib)} against {sorted(b.attrib)}"
    for key in a.attrib:
        if key in b.attrib and not _same_tokens(a.attrib[key], b.attrib[key], rtol, atol):
            yield f"{here}@{key}: {a.attrib[key]!r} against {b.attrib[key]!r}"
    ca, cb = list(a), list(b)
    if len(ca) != len(cb):
        yield f"{here}: {len(ca)} children against {len(cb)}"
        return
    for x, y in zip(ca, cb):
        yield from _differences(x, y, here, rtol, atol)
        if not _same_tokens(x.tail, y.tail, rtol, atol):
            yield f"{here}: text after a child, {x.tail!r} against {y.tail!r}"


def model_differences(committed: str | bytes, generated: str | bytes, rtol: float = RTOL, atol: float = ATOL) -> list[str]:
    """Where two URDF texts differ as models: tags, attribute names, words, and numbers beyond
    ``atol + rtol * scale`` (see :func:`_same_tokens`); an empty list when they are the same model."""
    parser = etree.XMLParser(remove_blank_text=True, resolve_entities=False, no_network=True)

    def tree(text):
        return etree.fromstring(text.encode() if isinstance(text, str) else text, parser)

    return list(_differences(tree(committed), tree(generated), "", rtol, atol))


def assert_same_model(committed: str | bytes, generated: str | bytes, hint: str = "", rtol: float = RTOL, atol: float = ATOL):
    """Raise AssertionError listing the first differences when the two texts are not the same model."""
    found = model_differences(committed, generated, rtol, atol)
    assert not found, "\n".join(found[:10] + ([hint] if hint else []))
