"""The interactive page: the Meshcat scene in a frame and the control panel beside it, one HTML text.

Everything the panel needs is inline (no CDN, no file): its CSS, its script, and the controls'
description as JSON (:func:`page`). The scene is Meshcat's own page, served by Meshcat's server.
The script builds the controls (native range inputs with labels, a number entry beside each, in
document order for the keyboard), sends the controls' state to ``set`` as JSON when one moves
(one request at a time: while one is in flight only the latest state waits, so a drag coalesces),
shows the readout the answer carries, and long-polls ``state?since=VERSION`` for changes made
from Python (``handle.set``; the answer's ``pushed`` is the last such version). ``document.body.dataset.version`` is the version shown and
``dataset.busy`` whether a request is in flight.
"""

from __future__ import annotations

import html
import json

STYLE = """
* { box-sizing: border-box; }
body { margin: 0; font: 13px/1.35 system-ui, sans-serif; color: #222; background: #f4f4f4; }
main { display: flex; height: 100vh; }
#scene { flex: 1 1 auto; border: 0; min-width: 0; height: 100%; }
#panel { flex: 0 0 24rem; overflow-y: auto; overflow-x: hidden; padding: 0.5rem 0.75rem; background: #fff; border-left: 1px solid #ccc; }
h1 { font-size: 1.05rem; margin: 0.2rem 0 0.4rem; } h2 { font-size: 0.95rem; margin: 0.6rem 0 0.2rem; }
fieldset { border: 1px solid #ccc; margin: 0 0 0.5rem; padding: 0.3rem 0.5rem; min-width: 0; }
input { min-width: 0; }
legend { font-weight: 600; padding: 0 0.2rem; }
.row { display: grid; grid-template-columns: 7rem minmax(0, 1fr) 6.5rem; gap: 0.3rem; align-items: center; margin: 0.15rem 0; }
.row input[type=number] { width: 100%; }
.grid6 { display: grid; grid-template-columns: repeat(3, minmax(0, 1fr)); gap: 0.2rem 0.4rem; }
.grid6 label, .scales label { display: flex; flex-direction: column; font-size: 0.85rem; }
.scales { display: grid; grid-template-columns: repeat(2, minmax(0, 1fr)); gap: 0.6rem; }
#message { background: #fde8e8; border: 1px solid #c33; color: #900; padding: 0.3rem 0.5rem; margin: 0 0 0.5rem; }
table { border-collapse: collapse; width: 100%; margin: 0.2rem 0; }
caption { text-align: left; font-weight: 600; }
th, td { text-align: left; padding: 0.05rem 0.3rem; border-bottom: 1px solid #eee; font-variant-numeric: tabular-nums; }
dl { display: grid; grid-template-columns: auto 1fr; gap: 0 0.6rem; margin: 0.2rem 0; } dd { margin: 0; }
ul { margin: 0.1rem 0; padding-left: 1.1rem; }
:focus-visible { outline: 2px solid #1565c0; outline-offset: 1px; }
"""

SCRIPT = r"""
"use strict";
const spec = JSON.parse(document.getElementById("spec").textContent);
const WRENCH = ["fx [N]", "fy [N]", "fz [N]", "mx [N·m]", "my [N·m]", "mz [N·m]"];
const sliders = {};          // mode -> [{name, range, number}]
let mode = spec.state.mode, seen = spec.state.version, pushed = spec.pushed, inFlight = false, dirty = false;
const $ = (id) => document.getElementById(id);
const el = (tag, attrs = {}, text) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
};
const fmt = (x, digits = 5) => (x === null || x === undefined) ? "—" : (x === 0 ? "0" : Number(x).toPrecision(digits));
const sig = (v, m = Math.max(...v.map(Math.abs))) => {  // 4 digits; round-off below 1e-9 m shown as 0
  return "(" + v.map((x) => (Math.abs(x) <= 1e-9 * m ? "0" : Number(x).toPrecision(4))).join(", ") + ")";
};
const vec = (v) => "(" + v.map((x) => (Math.abs(x) < 5e-4 ? 0 : x).toFixed(3)).join(", ") + ")";

function buildSliders(m, list, box) {
  sliders[m] = [];
  list.forEach((s, i) => {
    const row = el("div", {class: "row"});
    const range = el("input", {type: "range", id: `s-${m}-${i}`, min: s.lower, max: s.upper, step: s.step, "data-name": s.name});
    const number = el("input", {type: "number", id: `n-${m}-${i}`, step: "any", "aria-label": `${s.label} value`, "data-name": s.name});
    row.append(el("label", {for: range.id}, s.label), range, number);
    box.append(row);
    range.value = s.value; number.value = String(s.value);
    range.addEventListener("input", () => { number.value = range.value; changed(); });
    const commit = () => { if (number.value !== "") range.value = number.value; changed(); };
    number.addEventListener("change", commit);
    number.addEventListener("keydown", (e) => { if (e.key === "Enter") { e.preventDefault(); commit(); } });
    sliders[m].push({name: s.name, range, number});
  });
}

function setValues(m, values) {
  if (!values || !sliders[m]) return;
  for (const c of sliders[m]) {
    if (values[c.name] === undefined) continue;
    c.number.value = String(values[c.name]); c.range.value = values[c.name];
  }
}

function stateValues(s, m) {
  if (m === "q") return s.joints;
  if (m === "pose") return s.pose ? Object.fromEntries(spec.pose_coordinates.map((c, i) => [c, s.pose[i]])) : null;
  return s.actuators;
}

function showMode() {
  for (const m of Object.keys(sliders)) $(`sliders-${m}`).hidden = (m !== mode);
  for (const r of document.querySelectorAll("input[name=mode]")) r.checked = (r.value === mode);
}

function request() {
  const values = {};
  for (const c of sliders[mode]) values[c.name] = c.number.value === "" ? null : Number(c.number.value);
  return {
    mode, values,
    wrench: WRENCH.map((_, i) => Number($(`w-${i}`).value)),
    force: Number($("force").value), torque: Number($("torque").value),
    visible: Object.fromEntries(spec.groups.map((g, i) => [g, $(`g-${i}`).checked])),
    loaded: $("loaded-on").checked, gravity: $("gravity").checked,
    exaggerate: $("exaggerate").value === "" ? null : Number($("exaggerate").value),
  };
}

function changed() {
  dirty = true;
  document.body.dataset.busy = "true";
  if (!inFlight) send();
}

async function send() {
  inFlight = true;
  while (dirty) {
    dirty = false;
    try {
      const response = await fetch("set", {method: "POST", headers: {"Content-Type": "application/json"}, body: JSON.stringify(request())});
      applyAnswer(await response.json(), false);
    } catch (err) {
      showMessage(`the stiffpin server did not answer (${err})`);
    }
  }
  inFlight = false;
  document.body.dataset.busy = "false";
}

function showMessage(text) {
  const box = $("message");
  box.hidden = !text;
  box.textContent = text || "";
}

function applyAnswer(out, pushed) {
  const s = out.state;
  showMessage(s.message);
  renderReadout(out.readout);
  // Own answers too, once nothing newer is pending: an angle typed a turn away shows as computed.
  for (const m of Object.keys(sliders)) if (pushed || m !== mode || !dirty) setValues(m, stateValues(s, m));
  if (pushed) {
    if (sliders[s.mode]) mode = s.mode;
    showMode();
    s.wrench.forEach((w, i) => { $(`w-${i}`).value = String(w); });
    spec.groups.forEach((g, i) => { $(`g-${i}`).checked = s.visible[g] !== false; });
    $("loaded-on").checked = s.loaded; $("gravity").checked = s.gravity > 0;
  }
  for (const id of ["force", "torque", "exaggerate"]) {  // not under the typist
    if (document.activeElement !== $(id)) $(id).value = s[id] === null ? "" : String(s[id]);
  }
  seen = Math.max(seen, s.version);
  document.body.dataset.version = String(seen);
}

function cell(tag, value, text) {
  const c = el(tag, value === undefined ? {} : {"data-value": String(value)}, text);
  return c;
}

function principal(id, block, key) {
  const body = $(id).tBodies[0];
  body.replaceChildren();
  block.values.forEach((v, i) => {
    const row = el("tr");
    row.append(cell("td", v, fmt(v)), cell("td", JSON.stringify(block[key][i]), vec(block[key][i])));
    body.append(row);
  });
}

function list(id, items) {
  const box = $(id);
  box.replaceChildren(...(items.length ? items.map((t) => el("li", {}, t)) : [el("li", {}, "none")]));
}

function renderReadout(r) {
  if (!r) return;
  $("rank").textContent = String(r.rank); $("rank").dataset.value = String(r.rank);
  $("condition").textContent = fmt(r.condition); $("condition").dataset.value = String(r.condition);
  principal("translational", r.translational, "directions");
  principal("rotational", r.rotational, "axes");
  const d = $("deflection");
  d.dataset.value = JSON.stringify(r.deflection);
  const dm = r.deflection ? 1e3 * Math.max(...r.deflection.map(Math.abs)) : 0;
  d.textContent = r.deflection ? `translation ${sig(r.deflection.slice(0, 3).map((x) => x * 1e3), dm)} mm, rotation ${sig(r.deflection.slice(3).map((x) => x * 1e3), dm)} mrad`
                               : r.deflection_error;
  list("free-motions", r.free_motions);
  list("rigid-motions", r.rigid_motions);
  $("rigid").hidden = r.rigid_motions.length === 0;
  const legs = $("legs");
  legs.hidden = r.legs.length === 0;
  legs.tBodies[0].replaceChildren(...r.legs.map((l) => {
    const row = el("tr");
    row.append(el("td", {}, l.tip), cell("td", l.rank, String(l.rank)), el("td", {}, l.mode === null ? "—" : String(l.mode)));
    return row;
  }));
  const loaded = $("loaded");
  loaded.hidden = !r.loaded;
  if (r.loaded && r.loaded.error) {  // no equilibrium here: said in one line, the unloaded robot stays drawn
    $("loaded-deflection").dataset.value = "null";
    $("loaded-deflection").textContent = r.loaded.error;
    $("loaded-description").textContent = "";
  } else if (r.loaded) {
    const ld = r.loaded.deflection, lm = 1e3 * Math.max(...ld.map(Math.abs));
    $("loaded-deflection").dataset.value = JSON.stringify(ld);
    $("loaded-deflection").textContent = `translation ${sig(ld.slice(0, 3).map((x) => x * 1e3), lm)} mm, rotation ${sig(ld.slice(3).map((x) => x * 1e3), lm)} mrad (${r.loaded.stability})`;
    $("loaded-description").textContent = r.loaded.description;
  }
  if (r.loaded) $("loaded-deflection").dataset.error = r.loaded.error ? "true" : "false";
  $("pose").textContent = r.pose ? `pose ${vec(r.pose.slice(0, 3))} m, rpy ${vec(r.pose.slice(3))} rad` : `endpoint at ${vec(r.position)} m`;
}

async function poll() {
  for (;;) {
    try {
      const out = await (await fetch(`state?since=${pushed}`)).json();
      if (out.pushed > pushed) {
        if (!inFlight && !dirty) { applyAnswer(out, true); pushed = out.pushed; }
        else await new Promise((r) => setTimeout(r, 100));  // the page's own request first
      }
    } catch (err) {
      showMessage("the stiffpin viewer does not answer: stopped? (start it again and reload)");
      await new Promise((r) => setTimeout(r, 1000));
    }
  }
}

function build() {
  for (const [m, list] of Object.entries(spec.sliders)) buildSliders(m, list, $(`sliders-${m}`));
  for (const r of document.querySelectorAll("input[name=mode]")) r.addEventListener("change", () => { mode = r.value; showMode(); changed(); });
  const wrench = $("wrench-values");
  WRENCH.forEach((label, i) => {
    const l = el("label", {}, label);
    const input = el("input", {type: "number", id: `w-${i}`, step: "any"});
    input.value = String(spec.state.wrench[i]);
    input.addEventListener("change", changed);
    l.append(input); wrench.append(l);
  });
  $("force").value = String(spec.state.force); $("torque").value = String(spec.state.torque);
  $("loaded-on").checked = spec.state.loaded; $("gravity").checked = spec.state.gravity > 0;
  for (const id of ["force", "torque", "loaded-on", "gravity", "exaggerate"]) $(id).addEventListener("change", changed);
  const groups = $("groups");
  spec.groups.forEach((g, i) => {
    const l = el("label", {});
    const box = el("input", {type: "checkbox", id: `g-${i}`});
    box.checked = spec.state.visible[g] !== false;
    box.addEventListener("change", changed);
    l.append(box, " " + (spec.group_labels[g] || g)); groups.append(l, el("br"));
  });
  showMode();
  applyAnswer({state: spec.state, readout: spec.readout}, false);
  document.body.dataset.busy = "false";
  poll();
}
build();
"""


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
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>stiffpin: {title}</title><style>{STYLE}</style></head>
<body data-version="{int(spec["state"]["version"])}" data-busy="true">
<main>
<iframe id="scene" title="3-D scene: the robot and its stiffness (Meshcat)" src="{html.escape(spec["meshcat_url"])}"></iframe>
<aside id="panel" aria-label="Controls and readout">
<h1>{title}</h1>
<p id="message" role="alert" hidden></p>
{"".join(parts)}
<fieldset id="wrench"><legend>Wrench at the reference point (world axes)</legend><div class="grid6" id="wrench-values"></div></fieldset>
<fieldset id="load"><legend>Under load (the wrench above as a dead load)</legend>
<label><input type="checkbox" id="loaded-on"> deflected robot (orange) at the loaded equilibrium</label><br>
<label><input type="checkbox" id="gravity"> and the robot's weight</label>
<div class="scales"><label>exaggeration N<input type="number" id="exaggerate" step="any" min="0" placeholder="automatic"></label></div></fieldset>
<fieldset><legend>Ellipsoid scales</legend><div class="scales">
<label>force F [N]<input type="number" id="force" step="any" min="0"></label>
<label>torque M [N·m]<input type="number" id="torque" step="any" min="0"></label></div></fieldset>
<fieldset><legend>Show</legend><div id="groups"></div></fieldset>
<section id="readout" aria-live="polite" aria-label="Readout">
<h2>Readout</h2>
<p id="pose"></p>
<dl><dt>rank</dt><dd id="rank"></dd><dt>condition</dt><dd id="condition"></dd></dl>
<table id="translational"><caption>Principal translational stiffnesses [N/m]</caption>
<thead><tr><th>k</th><th>direction</th></tr></thead><tbody></tbody></table>
<table id="rotational"><caption>Principal rotational stiffnesses [N·m/rad]</caption>
<thead><tr><th>k</th><th>axis</th></tr></thead><tbody></tbody></table>
<h2>Deflection under the wrench</h2><p id="deflection"></p>
<div id="loaded" hidden><h2>Loaded equilibrium under the wrench</h2><p id="loaded-deflection"></p>
<p id="loaded-description"></p></div>
<h2>Free motions</h2><ul id="free-motions"></ul>
<div id="rigid" hidden><h2>Rigid motions</h2><ul id="rigid-motions"></ul></div>
<table id="legs" hidden><caption>Legs</caption><thead><tr><th>leg</th><th>rank</th><th>working mode</th></tr></thead><tbody></tbody></table>
</section>
</aside>
</main>
<script type="application/json" id="spec">{data}</script>
<script>{SCRIPT}</script>
</body></html>
"""
