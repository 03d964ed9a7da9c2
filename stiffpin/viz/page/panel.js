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
