"""The interactive page: the Meshcat scene in a frame and the control panel beside it, one HTML text.

The page is package data, ``stiffpin/viz/page/``: ``panel.html`` (the markup, with ``{{name}}``
slots), ``panel.css`` and ``panel.js``. :func:`page` fills the slots: everything the panel needs is
inline in the page it serves (no CDN, no other request): its CSS, its script, and the controls'
description as JSON. The scene is Meshcat's own page, served by Meshcat's server.
The script builds the controls (native range inputs with labels, a number entry beside each, in
document order for the keyboard), sends the controls' state to ``set`` as JSON when one moves
(one request at a time: while one is in flight only the latest state waits, so a drag coalesces),
shows the readout the answer carries, and long-polls ``state?since=VERSION`` for changes made
from Python (``handle.set``; the answer's ``pushed`` is the last such version). ``document.body.dataset.version`` is the version shown and
``dataset.busy`` whether a request is in flight.
"""

from __future__ import annotations

import functools
import html
import json
import re
from importlib import resources

#: A slot of ``panel.html``: ``{{name}}``.
_SLOT = re.compile(r"\{\{(\w+)\}\}")


@functools.cache
def _text(name: str) -> str:
    """The text of the page's file ``name`` (in ``stiffpin/viz/page/``), read once."""
    return resources.files("stiffpin.viz").joinpath("page", name).read_text(encoding="utf-8")


def _fieldset(mode: str, legend: str) -> str:
    return f'<fieldset id="sliders-{mode}"><legend>{html.escape(legend)}</legend></fieldset>'


def page(spec: dict) -> str:
    """The page for a description of the controls.

    Parameters
    ----------
    spec: {"title", "meshcat_url" (the scene's page), "sliders" ({mode: [Slider.as_dict()]}),
        "groups" (scene groups), "group_labels" ({group: label}), "pose_coordinates", "state" (ViewState.as_dict()),
        "readout" (:func:`stiffpin.viz.controls.readout`), "pushed" (the last version made from
        Python)}.
    """
    modes = spec["sliders"]
    parts = []
    if "pose" in modes:
        parts.append(
            '<fieldset id="modes"><legend>Move the platform by</legend>'
            '<label><input type="radio" name="mode" value="pose"> its pose (inverse kinematics)</label><br>'
            '<label><input type="radio" name="mode" value="actuators"> its actuators (direct kinematics)</label></fieldset>'
        )
    legends = {"q": "Joints", "pose": "Platform pose (ranges about the home pose)", "actuators": "Actuators"}
    parts += [_fieldset(m, legends[m]) for m in modes]
    # In a script element "</" would end it and "<!--" swallow the page's script (issue 27): the
    # JSON writes <, > and & as \u escapes, which it reads back as the same characters.
    data = json.dumps(spec, allow_nan=False).replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    title = html.escape(spec["title"])
    values = {"title": title, "version": str(int(spec["state"]["version"])), "meshcat_url": html.escape(spec["meshcat_url"]),
              "controls": "".join(parts), "spec": data, "style": _text("panel.css"), "script": _text("panel.js")}
    # one pass: a value (a robot's name in the title, say) is never read as a slot
    return _SLOT.sub(lambda match: values[match.group(1)], _text("panel.html"))
