// The console's side panels: the event list (#events), the mission summary (#summary), the tuning drawer
// (#tuning) and the 3D view's camera presets. app.js calls these; the names of the messages read here are those
// of app.js's header (ev: ConsoleEvent, sm: MissionSummary, mt: ModeTime, m: ModeInfo, data: Ack or ErrorOut).
"use strict";

// --- the event list: one list of everything that happened, newest on top, from GET /api/events ------------------

let eventsSeq = 0;
let eventsBusy = false;
const EVENTS_SHOWN = 300;

async function refreshEvents() {
  if (eventsBusy) return;
  eventsBusy = true;
  try {
    const r = await fetch(`/api/events?after=${eventsSeq}&limit=500`);
    if (!r.ok) return;
    const list = $("events");
    for (const ev of await r.json()) {
      if (ev.seq <= eventsSeq) continue;
      eventsSeq = ev.seq;
      list.prepend(eventItem(ev));
    }
    while (list.children.length > EVENTS_SHOWN) list.lastChild.remove();
  } catch (e) { /* the link banner says it */ }
  finally { eventsBusy = false; }
}

function eventItem(ev) {
  const li = document.createElement("li");
  li.dataset.source = ev.source;
  li.dataset.kind = ev.kind;
  li.dataset.level = ev.level;
  const clock = new Date(ev.wall_time * 1000).toLocaleTimeString([], { hour12: false });
  const when = document.createElement("span");
  when.className = "when";
  when.textContent = clock;
  when.title = ev.t === null ? "before any mission" : `mission time t = ${ev.t.toFixed(1)} s`;
  const tm = document.createElement("span");
  tm.className = "when";
  tm.textContent = ev.t === null ? "" : ev.t.toFixed(1) + " s";
  const src = document.createElement("span");
  src.className = "src";
  src.textContent = ev.source;
  const text = document.createElement("span");
  text.className = "text";
  text.textContent = ev.text;
  if (ev.who) {
    const who = document.createElement("span");
    who.className = "who";
    who.textContent = " — " + ev.who;
    text.append(who);
  }
  li.append(when, tm, src, text);
  return li;
}

// --- the mission summary: shown over the FPV when a mission ends, until the next start or reset ----------------

let summaryDismissed = null;

function showSummary(sm) {
  const box = $("summary");
  if (!sm) { box.hidden = true; summaryDismissed = null; return; }
  const id = JSON.stringify(sm);
  if (id === summaryDismissed) return;
  if (!box.hidden && box.dataset.id === id) return;
  box.dataset.id = id;
  box.dataset.outcome = sm.outcome;
  box.innerHTML = "";
  const h = document.createElement("h3");
  h.textContent = "Mission ended: " + sm.outcome.replace("_", " ") + (sm.reason ? " — " + sm.reason : "");
  const x = document.createElement("button");
  x.className = "secondary close";
  x.title = "Hide the summary";
  x.textContent = "×";
  x.onclick = () => { summaryDismissed = id; box.hidden = true; };
  h.append(x);
  const dl = document.createElement("dl");
  const clr = sm.min_clearance_m;
  for (const [k, val] of [["time", sm.time_s.toFixed(1) + " s"], ["path", sm.path_length_m.toFixed(2) + " m"],
    ["avg speed", sm.avg_speed_mps.toFixed(2) + " m/s"], ["min clearance", clr === null ? "—" : clr.toFixed(2) + " m"]]) {
    const dt = document.createElement("dt"); dt.textContent = k;
    const dd = document.createElement("dd"); dd.textContent = val;
    dl.append(dt, dd);
  }
  const flown = document.createElement("div");
  flown.className = "modes-flown";
  flown.textContent = "modes flown: ";
  for (const mt of sm.modes) {
    const m = modes.find((m) => m.key === mt.key);
    const span = document.createElement("span");
    span.style.borderLeftColor = m ? m.colour : "#555";
    span.textContent = `${mt.key} ${mt.time_s.toFixed(1)} s (${mt.sources.join(", ")})`;
    flown.append(span);
  }
  box.append(h, dl, flown);
  if (sm.record) {
    const rec = document.createElement("div");
    rec.className = "hint";
    rec.textContent = "record: " + sm.record;
    box.append(rec);
  }
  box.hidden = false;
}

// --- the tuning drawer: each mode's parameters from its schema, applied live with PATCH /api/modes/<key> ---------

let tuningKey = null;

function openTuning() {
  $("tuning").hidden = false;
  if (!tuningKey || !modes.find((m) => m.key === tuningKey)) tuningKey = last ? last.mode : (modes[0] && modes[0].key);
  renderTuning();
}

function closeTuning() { $("tuning").hidden = true; }

function tuningModesChanged() {
  // another client (or a Reset) changed the parameters: show the server's values unless an edit is pending here
  if (!$("tuning").hidden && !document.querySelector("#tuning-form .changed")) renderTuning();
}

function rangeText(p) {
  const lo = p.minimum !== undefined ? "[" + p.minimum : (p.exclusiveMinimum !== undefined ? "(" + p.exclusiveMinimum : "(−∞");
  const hi = p.maximum !== undefined ? p.maximum + "]" : (p.exclusiveMaximum !== undefined ? p.exclusiveMaximum + ")" : "∞)");
  return lo + ", " + hi;
}

function inRange(p, x) {
  return Number.isFinite(x) && !(p.minimum !== undefined && x < p.minimum) && !(p.maximum !== undefined && x > p.maximum) &&
    !(p.exclusiveMinimum !== undefined && x <= p.exclusiveMinimum) && !(p.exclusiveMaximum !== undefined && x >= p.exclusiveMaximum);
}

function numberInput(id, p, value, name) {
  const inp = document.createElement("input");
  inp.type = "number";
  inp.id = id;
  inp.step = p.type === "integer" ? "1" : "any";
  if (p.minimum !== undefined) inp.min = p.minimum;
  if (p.maximum !== undefined) inp.max = p.maximum;
  inp.value = value;
  inp.dataset.initial = String(value);
  inp.title = name + " " + rangeText(p);
  inp.oninput = () => {
    inp.classList.toggle("changed", inp.value !== inp.dataset.initial);
    inp.setCustomValidity(inRange(p, Number(inp.value)) && inp.value !== "" ? "" : "outside " + rangeText(p));
  };
  return inp;
}

function renderTuning() {
  const tabs = $("tuning-modes");
  tabs.innerHTML = "";
  for (const m of modes) {
    const b = document.createElement("button");
    b.type = "button";
    b.dataset.tune = m.key;
    b.id = "tune-" + m.key;
    b.textContent = m.name;
    b.style.borderLeftColor = m.colour;
    b.classList.toggle("active", m.key === tuningKey);
    b.onclick = () => { tuningKey = m.key; renderTuning(); };
    tabs.append(b);
  }
  const form = $("tuning-form");
  form.innerHTML = "";
  const m = modes.find((m) => m.key === tuningKey);
  if (!m) return;
  const props = (m.params_schema && m.params_schema.properties) || {};
  for (const [name, p] of Object.entries(props)) {
    const value = m.params[name];
    const row = document.createElement("div");
    row.className = "param";
    const lab = document.createElement("label");
    const id = `param-${m.key}-${name}`;
    lab.htmlFor = id;
    const rng = document.createElement("span");
    rng.className = "range";
    lab.textContent = name;
    const desc = document.createElement("div");
    desc.className = "desc";
    desc.textContent = p.description || "";
    if (p.type === "boolean") {
      const cb = document.createElement("input");
      cb.type = "checkbox";
      cb.id = id;
      cb.checked = !!value;
      cb.dataset.initial = String(!!value);
      cb.onchange = () => cb.classList.toggle("changed", String(cb.checked) !== cb.dataset.initial);
      lab.prepend(cb);
      row.append(lab, desc);
    } else if (p.type === "array" && p.prefixItems) {
      rng.textContent = p.prefixItems.map(rangeText).join(" ");
      lab.append(rng);
      const vec = document.createElement("div");
      vec.className = "vec";
      p.prefixItems.forEach((item, i) => vec.append(numberInput(`${id}-${i}`, item, value[i], `${name}[${i}]`)));
      row.append(lab, desc, vec);
    } else {
      rng.textContent = rangeText(p);
      lab.append(rng);
      row.append(lab, desc, numberInput(id, p, value, name));
    }
    form.append(row);
  }
}

function tuningValues(m) {
  const out = {};
  const props = (m.params_schema && m.params_schema.properties) || {};
  for (const [name, p] of Object.entries(props)) {
    const id = `param-${m.key}-${name}`;
    let value;
    if (p.type === "boolean") value = $(id).checked;
    else if (p.type === "array" && p.prefixItems) value = p.prefixItems.map((_, i) => Number($(`${id}-${i}`).value));
    else value = Number($(id).value);
    if (JSON.stringify(value) !== JSON.stringify(m.params[name])) out[name] = value;
  }
  return out;
}

async function applyTuning(e) {
  e.preventDefault();
  const m = modes.find((m) => m.key === tuningKey);
  const btn = $("tuning-apply");
  if (!m) return;
  const bad = document.querySelector("#tuning-form input:invalid");
  if (bad) { toast(bad, bad.title + ": " + bad.validationMessage, false); bad.focus(); return; }
  const params = tuningValues(m);
  if (!Object.keys(params).length) { toast(btn, "nothing changed", true); return; }
  const what = Object.entries(params).map(([k, x]) => `${k} = ${JSON.stringify(x)}`).join(", ");
  const r = await control("PATCH", "/api/modes/" + m.key, { params }, btn, `${m.key}: ${what} — applied live`);
  if (!r) return;  // the server said why, next to Apply; the edits stay to be fixed
  const i = modes.findIndex((x) => x.key === r.key);
  if (i >= 0) modes[i] = r;
  renderTuning();
}

// --- the 3D view's camera: chase (behind the drone), top-down, free --------------------------------------------

async function setView(preset, anchor) {
  const r = await control("POST", "/api/view3d", { preset }, anchor);
  if (r) markView(preset);
}

function markView(preset) {
  for (const b of document.querySelectorAll(".presets button")) b.classList.toggle("active", b.dataset.preset === preset);
}

function fitView() {
  const wrap = $("view-wrap"), frame = $("view3d");
  const scale = Math.min(1, wrap.clientWidth / 600);
  frame.style.width = wrap.clientWidth / scale + "px";
  frame.style.height = wrap.clientHeight / scale + "px";
  frame.style.transform = scale < 1 ? `scale(${scale})` : "";
}

function initPanels(cfg) {
  if (window.ResizeObserver) new ResizeObserver(fitView).observe($("view-wrap"));
  fitView();
  $("tune").onclick = () => ($("tuning").hidden ? openTuning() : closeTuning());
  $("tuning-close").onclick = closeTuning;
  $("tuning-form").onsubmit = applyTuning;
  $("tuning-revert").onclick = renderTuning;
  for (const b of document.querySelectorAll(".presets button")) b.onclick = () => setView(b.dataset.preset, b);
  if (cfg.view_preset) markView(cfg.view_preset);
  else for (const b of document.querySelectorAll(".presets button")) b.disabled = true;
  refreshEvents();
}
