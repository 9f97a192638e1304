// vlmppi operator console: telemetry over WebSocket, FPV as MJPEG, control over REST.
// Messages are those of shared/api.schema.json; tests/test_messages.py checks every field read here against
// it, by these names: s, last: Telemetry; sel: SelectorStatus; m, mode: ModeInfo; c: Candidate;
// d: Decision; rp: ReplayState; cfg: ConsoleConfig; data: Ack or ErrorOut; v: VehicleStatusOut;
// cam: CameraOut; sf: SafetyOut; lastEv: SafetyEventOut.
"use strict";
const $ = (id) => document.getElementById(id);
let modes = [];
let last = null;
let replay = null;  // set when the console replays a record: {reason}
let scrubbing = false;
let token = localStorage.getItem("vlmppi-token") || "";
const history = JSON.parse(localStorage.getItem("vlmppi-history") || "[]");

function say(text, ok = false) {
  const el = $("message");
  el.textContent = text;
  el.className = "message" + (ok ? " ok" : "");
}

async function control(method, path, body) {
  const opts = { method, headers: { "Content-Type": "application/json" } };
  if (token) opts.headers["Authorization"] = "Bearer " + token;
  if (body !== undefined) opts.body = JSON.stringify(body);
  let r;
  try { r = await fetch(path, opts); } catch (e) { say("server unreachable: " + e); return null; }
  if (r.status === 401 || r.status === 403) {
    const data = await r.json().catch(() => ({}));
    if (r.status === 401) {
      const t = window.prompt("This console needs an operator token for control:");
      if (t) { token = t; localStorage.setItem("vlmppi-token", t); return control(method, path, body); }
    }
    say(data.detail || "control refused");
    return null;
  }
  const data = await r.json().catch(() => ({}));
  if (!r.ok) { say(data.detail || ("error " + r.status)); return null; }
  say(data.message || "ok", true);
  return data;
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
    b.onclick = () => control("POST", "/api/mode", { mode: m.key });
    const lab = document.createElement("label");
    const cb = document.createElement("input");
    cb.type = "checkbox"; cb.checked = m.enabled; cb.dataset.enable = m.key;
    cb.onchange = async () => {
      const r = await control("PATCH", "/api/modes/" + m.key, { enabled: cb.checked });
      if (!r) cb.checked = !cb.checked; else m.enabled = r.enabled;
    };
    lab.append(cb, document.createTextNode("on the menu"));
    cell.append(b, lab);
    box.append(cell);
  }
}

function fmt(x, unit, d = 2) { return (x === null || x === undefined) ? "—" : Number(x).toFixed(d) + " " + unit; }

function update(s) {
  last = s;
  $("scene-name").textContent = s.scene;
  const fs = $("flight-state");
  fs.textContent = s.flight_state + (s.hold_reason ? " · " + s.hold_reason : "");
  fs.dataset.state = s.flight_state;
  $("t-mission").textContent = "t = " + s.t.toFixed(1) + " s";
  const mode = modes.find((m) => m.key === s.mode);
  const badge = $("mode");
  badge.textContent = mode ? mode.name : s.mode;
  badge.dataset.mode = s.mode;
  badge.style.borderLeftColor = mode ? mode.colour : "#555";
  $("mode-source").textContent = "(" + s.mode_source + ")";
  $("hud-alt").textContent = fmt(s.altitude_m, "m");
  $("hud-speed").textContent = fmt(s.speed_mps, "m/s");
  $("hud-clearance").textContent = fmt(s.clearance_m, "m");
  const sel = s.selector;
  const lat = sel.last_decision && sel.last_decision.latency_s != null ? sel.last_decision.latency_s.toFixed(2) + " s" : "—";
  $("hud-selector").textContent = `${sel.name} · ${sel.status} · ${lat}`;
  $("hud-reason").textContent = sel.last_decision ? sel.last_decision.reason : "—";
  $("instruction-current").textContent = s.instruction ? "current instruction: “" + s.instruction + "”"
    : "no instruction yet: the drone flies the default mode";
  for (const b of document.querySelectorAll(".mode-btn")) {
    b.classList.toggle("active", b.dataset.mode === s.mode);
    b.classList.toggle("locked", b.dataset.mode === s.mode && s.mode_source === "lock");
    const c = s.candidates.find((c) => c.key === b.dataset.mode);
    b.classList.toggle("disabled-mode", !!c && !c.enabled);
    b.classList.toggle("stalled-mode", !!c && !!c.stalled);  // like infeasible: not offered to the selector
    const fb = s.route_fallbacks && s.route_fallbacks[b.dataset.mode];
    if (!replay) b.title = c && c.stalled ? "stalled: no progress, recovering" : (fb ? "route fallback: " + fb : "");
  }
  $("auto").classList.toggle("active", s.mode_source !== "lock");
  updateVehicle(s);
  if (replay) { updateReplay(s.replay); return; }
  const flying = !["idle", "goal", "collision", "timeout", "landed", "link_lost", "odometry_lost", "emergency_stop"].includes(s.flight_state);
  $("start").disabled = flying;
  $("resume").disabled = s.flight_state !== "holding";
  $("land").disabled = !flying;
  $("hold").disabled = !flying;
}

// --- the vehicle panel: link, arming, autopilot, battery; Arm, Take off and Emergency stop (the last two confirm)

function age(x) { return x === null || x === undefined ? "—" : Number(x).toFixed(2) + " s"; }

function updateVehicle(s) {
  const v = s.vehicle;
  const real = !!v && v.kind !== "sim";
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
  const flying = !["idle", "goal", "collision", "timeout", "landed", "link_lost", "odometry_lost", "emergency_stop"].includes(s.flight_state);
  $("arm").disabled = !real || (v && v.armed);
  $("takeoff").disabled = !real || !(v && v.armed) || flying;
  $("estop").disabled = !real || !(v && v.armed);
}

let pending = null;  // the guarded action waiting for Confirm

function guarded(text, action) {
  pending = action;
  $("confirm-text").textContent = text;
  $("confirm").hidden = false;
  clearTimeout(guarded.timer);
  guarded.timer = setTimeout(cancelConfirm, 8000);  // an unanswered question goes away
}

function cancelConfirm() { pending = null; $("confirm").hidden = true; }

// --- replay: a timeline instead of the controls ---------------------------------------------------------

const CONTROLS = ["hold", "start", "resume", "land", "reset", "auto", "instruction", "arm", "takeoff", "estop"];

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
  } catch (e) { say("server unreachable: " + e); return null; }
  const data = await r.json().catch(() => ({}));
  if (!r.ok) { say(data.detail || ("error " + r.status)); return null; }
  updateReplay(data);
  return data;
}

function updateReplay(rp) {
  if (!rp) return;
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
  ws.onmessage = (e) => update(JSON.parse(e.data));
  ws.onclose = () => {
    conn.dataset.connected = "false";
    conn.querySelector("b").textContent = "server gone — reconnecting…";
    setTimeout(connect, 1000);
  };
}

const openPrompts = new Set();  // decisions (by t_query) whose prompt is shown under their row

async function refreshDecisions() {
  try {
    const r = await fetch("/api/decisions");
    if (!r.ok) return;
    const rows = (await r.json()).slice(-40).reverse();
    const body = $("decisions").querySelector("tbody");
    body.innerHTML = "";
    for (const d of rows) {
      const tr = document.createElement("tr");
      const ok = d.outcome === "ok";
      const cells = [d.t_query.toFixed(1), d.instruction, d.key || "—",
        d.latency_s != null ? d.latency_s.toFixed(2) + " s" : "…", d.outcome, d.reason];
      cells.forEach((c, i) => {
        const td = document.createElement("td");
        td.textContent = c;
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
  for (const h of history.slice(0, 8)) {
    const li = document.createElement("li");
    li.textContent = h;
    li.onclick = () => { $("instruction").value = h; $("instruction").focus(); };
    ul.append(li);
  }
}

async function init() {
  const cfg = await (await fetch("/api/console-config")).json();
  if (cfg.viser_url) $("view3d").src = cfg.viser_url; else { $("view3d").hidden = true; $("view3d-off").hidden = false; }
  modes = await (await fetch("/api/modes")).json();
  renderModes();
  renderHistory();
  if (cfg.replay) {
    const rp = await (await fetch("/api/replay")).json();
    enterReplay(rp.file.split("/").slice(-2).join("/"));
    $("replay-speed").value = String(rp.speed);
    updateReplay(rp);
  }
  $("instruction-form").onsubmit = async (e) => {
    e.preventDefault();
    const text = $("instruction").value;
    const r = await control("POST", "/api/command", { text });
    if (r) {
      history.splice(history.indexOf(text) >= 0 ? history.indexOf(text) : history.length, 1);
      history.unshift(text);
      localStorage.setItem("vlmppi-history", JSON.stringify(history.slice(0, 20)));
      renderHistory();
      $("instruction").value = "";
    }
  };
  $("hold").onclick = () => control("POST", "/api/mission/hold");
  $("resume").onclick = () => control("POST", "/api/mission/resume");
  $("start").onclick = () => control("POST", "/api/mission/start", {});
  $("reset").onclick = () => control("POST", "/api/mission/reset");
  $("land").onclick = () => control("POST", "/api/mission/land");
  $("auto").onclick = () => control("POST", "/api/mode", { mode: null });
  $("arm").onclick = () => control("POST", "/api/vehicle/arm");
  $("takeoff").onclick = () => {
    const z = last && last.goal ? last.goal[2] : null;
    guarded(`Take off and climb to ${z !== null ? z.toFixed(2) + " m" : "the goal's altitude"}?`,
      () => control("POST", "/api/vehicle/takeoff", { confirm: true }));
  };
  $("estop").onclick = () => guarded("EMERGENCY STOP: the motors stop now and the drone falls. Stop them?",
    () => control("POST", "/api/vehicle/emergency-stop", { confirm: true }));
  $("confirm-yes").onclick = () => { const a = pending; cancelConfirm(); if (a) a(); };
  $("confirm-no").onclick = cancelConfirm;
  $("fpv").onerror = () => setTimeout(() => { $("fpv").src = "/stream/fpv?" + Date.now(); }, 1000);
  connect();
  setInterval(refreshDecisions, 1500);
}
init();
