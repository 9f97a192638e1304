// vlmppi operator console: telemetry over WebSocket, FPV as MJPEG, control over REST.
// Messages are those of shared/api.schema.json; tests/test_messages.py checks every field read here (and in
// panels.js) against it, by these names: s, last: Telemetry; sel: SelectorStatus; m, mode: ModeInfo;
// c: Candidate; d: Decision; rp: ReplayState; cfg: ConsoleConfig; data: Ack or ErrorOut; v: VehicleStatusOut;
// cam: CameraOut; sf: SafetyOut; lastEv: SafetyEventOut; ev: ConsoleEvent; sm: MissionSummary; mt: ModeTime.
//
// The page shows what the server says and nothing it guesses: the menu, the locks and the parameters are
// re-read from /api/modes whenever the telemetry's modes_rev changes (a Reset, an untick, a tune from any client).
"use strict";
const $ = (id) => document.getElementById(id);
let modes = [];
let last = null;
let cfg = null;
let replay = null;  // set when the console replays a record: {reason}
let scrubbing = false;
let modesRev = null;
let token = localStorage.getItem("vlmppi-token") || "";
const history = JSON.parse(localStorage.getItem("vlmppi-history") || "[]");
const ENDED = ["idle", "goal", "collision", "timeout", "landed", "link_lost", "odometry_lost", "emergency_stop", "fault"];

// --- toasts: the answer to a click appears next to what was clicked ------------------------------------------

function toast(anchor, text, ok = true) {
  const el = document.createElement("div");
  el.className = "toast";
  el.dataset.kind = ok ? "ok" : "error";
  el.setAttribute("role", ok ? "status" : "alert");
  el.textContent = text;
  $("toasts").append(el);
  const a = (anchor && anchor.getBoundingClientRect) ? anchor.getBoundingClientRect()
    : { left: innerWidth / 2 - 120, right: innerWidth / 2 + 120, top: 60, bottom: 60 };
  const w = el.offsetWidth, h = el.offsetHeight;
  let top = a.bottom + 6;
  if (top + h > innerHeight - 4) top = a.top - h - 6;  // no room below: above the control
  const left = Math.max(4, Math.min(innerWidth - w - 4, a.left + (a.right - a.left) / 2 - w / 2));
  el.style.left = left + "px";
  el.style.top = Math.max(4, top) + "px";
  setTimeout(() => el.classList.add("fading"), ok ? 2600 : 6000);
  setTimeout(() => el.remove(), ok ? 3100 : 6500);
  const all = document.querySelectorAll(".toast");
  if (all.length > 6) all[0].remove();
  return el;
}

async function control(method, path, body, anchor, okText) {
  const opts = { method, headers: { "Content-Type": "application/json", "X-Operator": "console" } };
  if (token) opts.headers["Authorization"] = "Bearer " + token;
  if (body !== undefined) opts.body = JSON.stringify(body);
  let r;
  try { r = await fetch(path, opts); } catch (e) { toast(anchor, "server unreachable: " + e, false); return null; }
  if (r.status === 401 || r.status === 403) {
    const data = await r.json().catch(() => ({}));
    if (r.status === 401) {
      const t = window.prompt("This console needs an operator token for control:");
      if (t) { token = t; localStorage.setItem("vlmppi-token", t); return control(method, path, body, anchor, okText); }
    }
    toast(anchor, data.detail || "control refused", false);
    return null;
  }
  const data = await r.json().catch(() => ({}));
  if (!r.ok) { toast(anchor, data.detail || ("error " + r.status), false); return null; }
  toast(anchor, data.message || okText || "ok", true);
  refreshEvents();
  return data;
}

// --- confirmations: Reset, Land, Take off and the emergency stop ask first -----------------------------------

let pending = null;  // the guarded action waiting for Confirm

function guarded(text, action, yes = "Confirm") {
  pending = action;
  $("confirm-text").textContent = text;
  $("confirm-yes").textContent = yes;
  $("confirm").hidden = false;
  $("confirm-no").focus();  // Enter on a reflex does not fly anything
  clearTimeout(guarded.timer);
  guarded.timer = setTimeout(cancelConfirm, 15000);  // an unanswered question goes away
}

function cancelConfirm() { pending = null; $("confirm").hidden = true; }

// --- modes: the server's menu --------------------------------------------------------------------------------

async function loadModes() {
  try {
    const r = await fetch("/api/modes");
    if (!r.ok) return;
    modes = await r.json();
  } catch (e) { return; }
  renderModes();
  if (typeof tuningModesChanged === "function") tuningModesChanged();
}

function renderModes() {
  const box = $("modes");
  box.innerHTML = "";
  for (const m of modes) {
    const cell = document.createElement("div");
    cell.className = "mode-cell";
    const b = document.createElement("button");
    b.className = "mode-btn";
    b.dataset.mode = m.key;
    b.style.borderLeftColor = m.colour;
    b.title = m.description;
    b.innerHTML = `<span>${m.index} · ${m.name}</span>`;
    b.onclick = () => control("POST", "/api/mode", { mode: m.key }, b);
    const lab = document.createElement("label");
    const cb = document.createElement("input");
    cb.type = "checkbox"; cb.checked = m.enabled; cb.dataset.enable = m.key;
    cb.onchange = async () => {
      const want = cb.checked;
      cb.checked = !want;  // shown as the server has it until it answers
      const r = await control("PATCH", "/api/modes/" + m.key, { enabled: want }, cb);
      if (r) { m.enabled = r.enabled; cb.checked = r.enabled; }
    };
    lab.append(cb, document.createTextNode("on the menu"));
    cell.append(b, lab);
    box.append(cell);
    if (replay) { b.disabled = true; cb.disabled = true; b.title = cb.title = replay.reason; }
  }
}

function fmt(x, unit, d = 2) { return (x === null || x === undefined) ? "—" : Number(x).toFixed(d) + " " + unit; }

// --- telemetry -----------------------------------------------------------------------------------------------

function update(s) {
  last = s;
  $("scene-name").textContent = s.scene;
  const fs = $("flight-state");
  const why = s.flight_state === "fault" ? s.fault_reason : s.hold_reason;
  fs.textContent = s.flight_state + (why ? " · " + why : "");
  fs.title = fs.textContent;
  fs.dataset.state = s.flight_state;
  $("t-mission").textContent = "t = " + s.t.toFixed(1) + " s";
  updateRtf(s);
  const mode = modes.find((m) => m.key === s.mode);
  const badge = $("mode");
  badge.textContent = mode ? mode.name : s.mode;
  badge.dataset.mode = s.mode;
  badge.style.borderLeftColor = mode ? mode.colour : "#555";
  $("mode-source").textContent = "(" + s.mode_source + ")";
  $("hud-alt").textContent = fmt(s.altitude_m, "m");
  $("hud-speed").textContent = fmt(s.speed_mps, "m/s");
  const clr = $("hud-clearance");
  clr.textContent = fmt(s.clearance_m, "m");
  const warn = cfg ? cfg.clearance_warn_m : 0.15, danger = cfg ? cfg.clearance_danger_m : 0.05;
  clr.dataset.level = s.clearance_m < danger ? "danger" : (s.clearance_m < warn ? "warn" : "ok");
  clr.title = `amber below ${warn} m (the nominal margin), red below ${danger} m`;
  const sel = s.selector;
  const lat = sel.last_decision && sel.last_decision.latency_s != null ? sel.last_decision.latency_s.toFixed(2) + " s" : "—";
  $("hud-selector").textContent = `${sel.name} · ${sel.status} · ${lat}`;
  $("hud-selector").title = $("hud-selector").textContent;
  $("hud-reason").textContent = s.mode_reason || "—";  // the reason of the mode shown, saying who chose it
  $("instruction-current").textContent = s.instruction ? "current instruction: “" + s.instruction + "”"
    : "no instruction yet: the drone flies the default mode";
  for (const b of document.querySelectorAll(".mode-btn")) {
    b.classList.toggle("active", b.dataset.mode === s.mode);
    b.classList.toggle("locked", b.dataset.mode === s.mode && s.mode_source === "lock");
    const c = s.candidates.find((c) => c.key === b.dataset.mode);
    b.classList.toggle("disabled-mode", !!c && !c.enabled);
    b.classList.toggle("stalled-mode", !!c && !!c.stalled);  // like infeasible: not offered to the selector
    const fb = s.route_fallbacks && s.route_fallbacks[b.dataset.mode];
    const m = modes.find((m) => m.key === b.dataset.mode);
    if (!replay) b.title = c && c.stalled ? "stalled: no progress, recovering" : (fb ? "route fallback: " + fb : (m ? m.description : ""));
  }
  $("auto").classList.toggle("active", s.mode_source !== "lock");
  $("fault-banner").hidden = s.flight_state !== "fault";
  $("fault-text").textContent = s.fault_reason || "";
  if (modesRev !== null && s.modes_rev !== modesRev) loadModes();  // the menu or a parameter changed
  modesRev = s.modes_rev;
  if (s.events_seq > eventsSeq) refreshEvents();
  showSummary(s.summary);
  updateVehicle(s);
  if (replay) { updateReplay(s.replay, true); return; }
  const flying = !ENDED.includes(s.flight_state);
  $("start").disabled = flying;
  $("resume").disabled = s.flight_state !== "holding";
  $("land").disabled = !flying;
  $("hold").disabled = !flying;
}

function updateRtf(s) {
  // amber when the sim falls behind the pace asked for (--time-scale; 0 = as fast as the CPU allows)
  const el = $("rtf");
  const f = s.real_time_factor;
  if (f === null || f === undefined) { el.textContent = "— ×"; el.dataset.level = ""; return; }
  const asked = s.time_scale;
  el.textContent = f.toFixed(2) + "×" + (asked > 0 && asked !== 1 ? ` / ${asked}×` : "");
  el.dataset.level = asked > 0 && f < 0.9 * asked ? "slow" : "ok";
  el.title = `real-time factor: sim time over wall time in the last 3 s${asked > 0 ? `; asked ${asked}×` : ""}` +
    (el.dataset.level === "slow" ? " — the sim runs slower than asked (a busy CPU): the drone's view lags" : "");
}

// --- the link: a banner and every live value greyed when telemetry stops --------------------------------------

let lastMessage = 0;
let lostSince = null;

function alive() {
  lastMessage = Date.now();
  if (lostSince !== null) { lostSince = null; document.body.classList.remove("stale"); $("link-lost").hidden = true; }
}

function linkLost(why) {
  if (lostSince === null) lostSince = new Date();
  document.body.classList.add("stale");
  $("link-lost").hidden = false;
  $("link-lost-text").textContent = `since ${lostSince.toLocaleTimeString()} (${why}): the values shown are the last ` +
    "received, not live; reconnecting…";
}

setInterval(() => {
  if (lastMessage && Date.now() - lastMessage > 3000) linkLost("no telemetry for 3 s");
}, 1000);

// --- the vehicle panel: link, arming, autopilot, battery; Arm, Take off and Emergency stop (the last two confirm)

function age(x) { return x === null || x === undefined ? "—" : Number(x).toFixed(2) + " s"; }

function updateVehicle(s) {
  const v = s.vehicle;
  const real = !!v && v.kind !== "sim";
  $("vehicle-panel").hidden = !real;  // the sim has no autopilot: nothing to arm, no link to watch
  $("veh-kind").textContent = v ? v.kind : "—";
  $("veh-firmware").textContent = v && v.firmware ? v.firmware : "";
  const link = $("veh-link");
  if (!v || v.heartbeat_age_s === null) { link.textContent = real ? "—" : "in process"; link.dataset.ok = "true"; }
  else {
    link.textContent = (v.link_ok ? "ok" : "LOST") + " · hb " + age(v.heartbeat_age_s) + " · " + (v.message_rate_hz || 0).toFixed(0) + " msg/s";
    link.dataset.ok = String(v.link_ok);
  }
  $("veh-armed").textContent = v ? (v.armed ? "ARMED" : "disarmed") : "—";
  $("veh-mode").textContent = v && v.autopilot_mode ? v.autopilot_mode + (v.flags.length ? " · " + v.flags.join(", ") : "") : "—";
  $("veh-battery").textContent = v && v.battery_v !== null ? v.battery_v.toFixed(2) + " V" + (v.battery_pct !== null ? " · " + v.battery_pct.toFixed(0) + " %" : "") : "—";
  $("veh-odom").textContent = v ? age(v.odometry_age_s) : "—";
  const cam = s.camera;
  $("veh-camera").textContent = cam ? cam.status + " · " + age(cam.age_s) + " · " + cam.fps.toFixed(0) + " fps" : (real ? "none" : "rendered");
  const sf = s.safety;
  const el = $("veh-safety");
  el.dataset.state = sf ? sf.state : "ok";
  const lastEv = sf && sf.events.length ? sf.events[sf.events.length - 1] : null;
  el.textContent = !sf ? "—" : (sf.state === "ok" ? "ok" : sf.state + ": " + sf.reason) + (lastEv && sf.state === "ok" ? " · last: " + lastEv.reason : "");
  if (replay) return;
  const flying = !ENDED.includes(s.flight_state);
  $("arm").disabled = !real || (v && v.armed);
  $("takeoff").disabled = !real || !(v && v.armed) || flying;
  $("estop").disabled = !real || !(v && v.armed);
}

// --- replay: a timeline instead of the controls ---------------------------------------------------------

const CONTROLS = ["hold", "start", "resume", "land", "reset", "auto", "instruction", "send", "arm", "takeoff", "estop",
  "tuning-apply"];

function enterReplay(file) {
  replay = { reason: `Replay of ${file}: controls are disabled — this is a recorded flight (run vlmppi serve to fly)` };
  $("replay-bar").hidden = false;
  $("replay-note").textContent = replay.reason;
  const all = CONTROLS.map($).concat([...document.querySelectorAll(".mode-btn, [data-enable]")]);
  for (const el of all) { el.disabled = true; el.title = replay.reason; }
  $("instruction").placeholder = "replay: no instructions to a recorded flight";
  $("replay-play").onclick = () => replayControl({ action: last && last.replay && last.replay.playing ? "pause" : "play" });
  const scrub = $("replay-scrub");
  scrub.oninput = () => { scrubbing = true; $("replay-time").textContent = timeText(Number(scrub.value), Number(scrub.max)); };
  scrub.onchange = async () => { await replayControl({ action: "seek", t: Number(scrub.value) }); scrubbing = false; };
  $("replay-speed").onchange = () => replayControl({ action: last && last.replay && last.replay.playing ? "play" : "pause",
    speed: Number($("replay-speed").value) });
}

function timeText(t, duration) { return `${t.toFixed(1)} / ${duration.toFixed(1)} s`; }

async function replayControl(body) {
  let r;
  try {
    r = await fetch("/api/replay", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  } catch (e) { toast($("replay-play"), "server unreachable: " + e, false); return null; }
  const data = await r.json().catch(() => ({}));
  if (!r.ok) { toast($("replay-play"), data.detail || ("error " + r.status), false); return null; }
  replayAnswered = Date.now();
  updateReplay(data);
  // then the server's state once more, after the guard below: a replay that ended meanwhile sends no new snapshot
  setTimeout(async () => {
    try { const rp = await (await fetch("/api/replay")).json(); if (rp && rp.file) updateReplay(rp); } catch (e) { /* banner */ }
  }, 1100);
  return data;
}

let replayAnswered = 0;

function updateReplay(rp, fromTelemetry = false) {
  if (!rp) return;
  // a snapshot sent before the server answered Play/Pause must not undo what the answer showed
  if (fromTelemetry && Date.now() - replayAnswered < 1000) return;
  $("replay-play").textContent = rp.playing ? "Pause" : "Play";
  const scrub = $("replay-scrub");
  scrub.max = rp.duration_s;
  if (!scrubbing) { scrub.value = rp.t; $("replay-time").textContent = timeText(rp.t, rp.duration_s); }
  $("replay-play").dataset.playing = String(rp.playing);
}

function connect() {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/ws/telemetry`);
  const conn = $("connection");
  ws.onopen = () => { conn.dataset.connected = "true"; conn.querySelector("b").textContent = "connected"; };
  // only the newest snapshot is drawn: a page on a busy CPU skips stale ones instead of falling behind
  let newest = null;
  ws.onmessage = (e) => {
    alive();  // on arrival: a snapshot drawn after the socket closed must not say the link is back
    if (newest === null) setTimeout(() => { const text = newest; newest = null; update(JSON.parse(text)); }, 0);
    newest = e.data;
  };
  ws.onclose = () => {
    conn.dataset.connected = "false";
    conn.querySelector("b").textContent = "server gone — reconnecting…";
    if (last) linkLost("the server closed the connection");
    setTimeout(connect, 1000);
  };
}

const openPrompts = new Set();  // decisions (by t_query) whose prompt is shown under their row
let decisionsKey = "";  // what the decision table shows now

async function refreshDecisions() {
  if ($("decisions-pane").hidden) return;
  try {
    const r = await fetch("/api/decisions");
    if (!r.ok) return;
    const rows = (await r.json()).slice(-40).reverse();
    // rebuilt only when something changed: a row that is replaced every refresh cannot be clicked
    const key = JSON.stringify(rows) + "|" + [...openPrompts].join(",");
    if (key === decisionsKey) return;
    decisionsKey = key;
    const body = $("decisions").querySelector("tbody");
    body.innerHTML = "";
    for (const d of rows) {
      const tr = document.createElement("tr");
      const ok = d.outcome === "ok";
      const cells = [d.t_query.toFixed(1), d.instruction, d.key || "—",
        d.latency_s != null ? d.latency_s.toFixed(2) + " s" : "…", d.outcome, d.reason];
      cells.forEach((x, i) => {
        const td = document.createElement("td");
        td.textContent = x;
        if (i === 4) td.className = ok ? "outcome-ok" : (d.outcome === "pending" ? "" : "outcome-bad");
        tr.append(td);
      });
      body.append(tr);
      if (d.prompt) {  // the decision's details: exactly what the selector was asked; click the row to show
        tr.classList.add("has-prompt");
        tr.title = "click: the prompt the selector was asked";
        tr.onclick = () => { openPrompts.has(d.t_query) ? openPrompts.delete(d.t_query) : openPrompts.add(d.t_query); refreshDecisions(); };
        if (openPrompts.has(d.t_query)) {
          const detail = document.createElement("tr");
          detail.className = "prompt-row";
          const td = document.createElement("td");
          td.colSpan = 6;
          const pre = document.createElement("pre");
          pre.className = "prompt";
          pre.textContent = d.prompt;
          td.append(pre);
          detail.append(td);
          body.append(detail);
        }
      }
    }
  } catch (e) { /* the connection indicator says it */ }
}

function renderHistory() {
  const ul = $("history");
  ul.innerHTML = "";
  for (const h of history.slice(0, 5)) {
    const li = document.createElement("li");
    li.textContent = h;
    li.title = "put this instruction back in the box";
    li.onclick = () => { $("instruction").value = h; $("instruction").focus(); };
    ul.append(li);
  }
}

function typing(e) {
  const t = e.target;
  return t && (t.isContentEditable || ["INPUT", "TEXTAREA", "SELECT"].includes(t.tagName));
}

async function init() {
  cfg = await (await fetch("/api/console-config")).json();
  if (cfg.viser_url) $("view3d").src = cfg.viser_url; else { $("view-wrap").hidden = true; $("view3d-off").hidden = false; }
  if (cfg.replay) {
    const rp = await (await fetch("/api/replay")).json();
    enterReplay(rp.file.split("/").slice(-2).join("/"));
    $("replay-speed").value = String(rp.speed);
    updateReplay(rp);
  }
  await loadModes();
  renderHistory();
  initPanels(cfg);
  $("instruction-form").onsubmit = async (e) => {
    e.preventDefault();
    const text = $("instruction").value;
    const r = await control("POST", "/api/command", { text }, $("instruction"));
    if (r) {
      history.splice(history.indexOf(text) >= 0 ? history.indexOf(text) : history.length, 1);
      history.unshift(text);
      localStorage.setItem("vlmppi-history", JSON.stringify(history.slice(0, 20)));
      renderHistory();
      $("instruction").value = "";
    }
  };
  const hold = () => control("POST", "/api/mission/hold", undefined, $("hold"));
  $("hold").onclick = hold;
  $("resume").onclick = () => control("POST", "/api/mission/resume", undefined, $("resume"));
  $("start").onclick = () => control("POST", "/api/mission/start", {}, $("start"));
  $("reset").onclick = () => {
    const flying = last && !ENDED.includes(last.flight_state);
    guarded((flying ? "The mission is flying: Reset puts the drone back at the start at once (it does not fly there). " : "") +
      "Reset to the start, idle, every mode on the menu, every parameter as configured, Auto selection?",
      () => control("POST", "/api/mission/reset", undefined, $("reset")), "Reset");
  };
  $("land").onclick = () => guarded("Land here? The drone descends onto the floor below (or the nearest free spot) and the mission ends.",
    () => control("POST", "/api/mission/land", undefined, $("land")), "Land");
  $("auto").onclick = () => control("POST", "/api/mode", { mode: null }, $("auto"));
  $("arm").onclick = () => control("POST", "/api/vehicle/arm", undefined, $("arm"));
  $("takeoff").onclick = () => {
    const z = last && last.goal ? last.goal[2] : null;
    guarded(`Take off and climb to ${z !== null ? z.toFixed(2) + " m" : "the goal's altitude"}?`,
      () => control("POST", "/api/vehicle/takeoff", { confirm: true }, $("takeoff")), "Take off");
  };
  $("estop").onclick = () => guarded("EMERGENCY STOP: the motors stop now and the drone falls. Stop them?",
    () => control("POST", "/api/vehicle/emergency-stop", { confirm: true }, $("estop")), "STOP MOTORS");
  $("confirm-yes").onclick = () => { const a = pending; cancelConfirm(); if (a) a(); };
  $("confirm-no").onclick = cancelConfirm;
  $("confirm").onclick = (e) => { if (e.target === $("confirm")) cancelConfirm(); };
  document.addEventListener("keydown", (e) => {
    if (!$("confirm").hidden) {
      if (e.key === "Escape") { e.preventDefault(); cancelConfirm(); }
      return;  // a question is open: keys answer it, nothing else
    }
    if (e.key === "Escape" && !$("tuning").hidden) { closeTuning(); return; }
    // H holds, from anywhere but a text field (where it is a letter); the HOLD button says so
    if ((e.key === "h" || e.key === "H") && !e.ctrlKey && !e.metaKey && !e.altKey && !typing(e) && !replay) {
      e.preventDefault();
      if ($("hold").disabled) { toast($("hold"), "H: nothing to hold — no mission is flying", false); return; }
      hold();
    }
  });
  for (const tab of document.querySelectorAll(".tab")) {
    tab.onclick = () => {
      for (const t of document.querySelectorAll(".tab")) { t.classList.toggle("active", t === tab); $(t.dataset.tab).hidden = t !== tab; }
      refreshDecisions();
    };
  }
  $("fpv").onerror = () => setTimeout(() => { $("fpv").src = "/stream/fpv?" + Date.now(); }, 1000);
  connect();
  setInterval(refreshDecisions, 1500);
}
init();
