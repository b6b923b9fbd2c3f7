// TeleFMG live view: draws what the server's snapshots say, sends the controls' commands back.
"use strict";
const $ = (id) => document.getElementById(id);
let state = null;
let ws = null;
// the last 10 s (strip chart, angle plots; a second more held) and the last 5 minutes (link), grown from each update's new points
const strip = { t: [], values: [], pred: [], glove: [] };
const link = { t: [], rate: [], lost: [], dropped: [], reconnects: [] };
const TOKEN = new URLSearchParams(location.search).get("token") || "";  // from the URL telefmg view printed
// the page's own state, for hand3d.js and for tests that read what the page holds
window.telefmgView = { state: null, strip, link, token: TOKEN, fps: null };

// appends the columns' points newer than those held (a new tab's first update may repeat some), keeps `span` s
function grow(hist, cols, t, span) {
  const newest = hist.t.length ? hist.t[hist.t.length - 1] : -Infinity;
  t.forEach((ti, i) => {
    if (ti <= newest) return;
    hist.t.push(ti);
    for (const [k, v] of Object.entries(cols)) hist[k].push(v[i]);
  });
  const keys = ["t", ...Object.keys(cols)];
  let drop = 0;
  while (drop < hist.t.length && hist.t[drop] < hist.t[hist.t.length - 1] - span) drop++;
  if (drop) for (const k of keys) hist[k].splice(0, drop);
}

// DOM writes only when the text changes: each write makes the browser lay the page out again
function writeText(el, value) { if (el && el.textContent !== String(value)) el.textContent = value; }
function setText(id, value) { writeText($(id), value); }

function buildHeatmap(rows, cols) {
  const grid = $("heatmap");
  grid.innerHTML = "";
  for (let r = 0; r < rows; r++) {
    for (let c = 0; c < cols; c++) {
      const cell = document.createElement("div");
      cell.className = "cell" + (r === 1 ? " gap" : "");
      cell.dataset.ch = r * cols + c;
      grid.appendChild(cell);
    }
  }
}

function color(v, lo, hi) {  // blue (low) -> white -> red (high)
  const x = Math.max(-1, Math.min(1, (2 * (v - lo)) / Math.max(hi - lo, 1) - 1));
  const a = Math.round(255 * (1 - Math.abs(x)));
  return x > 0 ? `rgb(255,${a},${a})` : `rgb(${a},${a},255)`;
}

function drawHeatmap(s) {
  if (!s.frame) return;
  // before a baseline the calibrated values are raw counts: drawn as raw, scaled to what they show
  const raw = $("mode-raw").checked || !s.device.baseline_valid;
  const values = raw ? s.frame.raw : s.frame.calibrated;
  const [lo, hi] = raw ? [Math.min(...values), Math.max(...values)] : [-400, 400];
  if ($("heatmap").children.length !== values.length) buildHeatmap(s.grid[0], s.grid[1]);
  for (const cell of $("heatmap").children) {
    const ch = Number(cell.dataset.ch);
    const v = values[ch], shown = String(Math.round(v)), bg = color(v, lo, hi);
    cell.dataset.v = v;
    if (cell.textContent !== shown) cell.textContent = shown;
    if (cell.dataset.bg !== bg) { cell.dataset.bg = bg; cell.style.background = bg; }
    if (cell.classList.contains("saturated") !== s.frame.saturated[ch]) cell.classList.toggle("saturated");
    // the last self-test's verdict: a cell it distrusted is crossed out, its findings in the tooltip
    const distrusted = !!(s.selftest && s.selftest.distrusted.includes(ch));
    if (cell.classList.contains("distrusted") !== distrusted) {
      cell.classList.toggle("distrusted");
      cell.title = distrusted ? `self-test ${s.selftest.when}: ${s.selftest.findings.join("; ")}` : "";
    }
  }
}

function drawStrip(s) {
  const cv = $("strip"), ctx = cv.getContext("2d");
  ctx.clearRect(0, 0, cv.width, cv.height);
  const t = strip.t, vals = strip.values;
  if (t.length < 2) return;
  const chans = $("strip-channels").value.split(",").map(Number).filter((c) => c >= 0 && c < vals[0].length);
  const t0 = t[t.length - 1] - 10;
  let lo = Infinity, hi = -Infinity;
  for (const row of vals) for (const c of chans) { lo = Math.min(lo, row[c]); hi = Math.max(hi, row[c]); }
  if (hi - lo < 20) { hi += 10; lo -= 10; }
  const hues = [210, 10, 130, 280, 40, 330];
  chans.forEach((c, k) => {
    ctx.strokeStyle = `hsl(${hues[k % hues.length]},70%,45%)`;
    ctx.beginPath();
    t.forEach((ti, i) => {
      const x = ((ti - t0) / 10) * cv.width, y = cv.height - ((vals[i][c] - lo) / (hi - lo)) * cv.height;
      i ? ctx.lineTo(x, y) : ctx.moveTo(x, y);
    });
    ctx.stroke();
  });
}

function drawLink(s) {
  const L = s.link, D = s.device;
  setText("rate-measured", Math.round(L.rate_measured));
  setText("rate-requested", L.rate_requested);
  setText("frames", L.frames);
  setText("frames-lost", L.frames_lost);
  setText("device-dropped", L.device_dropped);
  setText("crc-errors", L.crc_errors);
  setText("reconnects", L.reconnects);
  setText("dev-kind", D.kind); setText("dev-firmware", D.firmware); setText("dev-link", D.link);
  setText("baseline-id", D.baseline_valid ? D.baseline_id : `${D.baseline_id} (none captured)`);
  setText("baseline-age", D.baseline_age_s);
  const pill = $("connected");
  pill.textContent = L.connected ? "connected" : "reconnecting";
  pill.className = "pill " + (L.connected ? "ok" : "bad");
  setText("rec-status", s.recording ? `recording ${s.recording.path}: ${s.recording.frames} frames` :
    ($("rec-status").dataset.last || "not recording"));
  if (s.error) setText("message", s.error);
}

function drawAngles(s) {
  const box = $("angles");
  if (box.children.length !== s.joints.length) {
    box.innerHTML = "";
    for (const j of s.joints) {
      box.insertAdjacentHTML("beforeend", `<div class="angle" data-joint="${j}"><span>${j}</span>` +
        `<div class="bar"><div class="pred"></div><div class="glove"></div></div>` +
        `<span class="pred-v">-</span><span class="glove-v"></span></div>`);
    }
  }
  const noBaseline = !s.device.baseline_valid;
  setText("warming", s.angles === null ? "(no model)" : noBaseline ?
    "(no baseline yet: the model reads baseline-subtracted pressure, so these mean nothing until one is captured)" :
    s.warming_up ? "(warming up: history not full yet)" : s.adaptation ? `(${s.adaptation})` :
    s.on_device ? "(the band's own model)" : "");
  box.classList.toggle("stale", noBaseline);
  setText("model-note", s.model_note || "");
  [...box.children].forEach((row, i) => {
    const a = s.angles ? s.angles[i] : null, g = s.glove_angles ? s.glove_angles[i] : null;
    row.querySelector(".pred").style.width = a === null ? "0" : `${Math.max(0, Math.min(100, a)) }%`;
    row.querySelector(".glove").style.width = g === null ? "0" : `${Math.max(0, Math.min(100, g))}%`;
    writeText(row.querySelector(".pred-v"), a === null ? "-" : a.toFixed(1));
    writeText(row.querySelector(".glove-v"), g === null ? "" : `glove ${g.toFixed(1)}`);
  });
}

function drawRecordings(s) {
  const body = $("recordings").querySelector("tbody");
  const key = JSON.stringify(s.recordings);
  if (body.dataset.key === key) return;  // redrawn only when the list changes
  body.dataset.key = key;
  body.innerHTML = "";
  for (const r of s.recordings) {
    const tr = document.createElement("tr");
    for (const v of [r.name, `${r.duration_s} s`, r.frames, r.lost]) {
      const td = document.createElement("td"); td.textContent = v; tr.appendChild(td);
    }
    const a = document.createElement("a");
    a.href = `/recordings/${encodeURIComponent(r.name)}?token=${encodeURIComponent(TOKEN)}`;
    a.download = r.name; a.textContent = "download .h5"; a.className = "download";
    const td = document.createElement("td"); td.appendChild(a); tr.appendChild(td);
    body.appendChild(tr);
  }
}

function drawHandState(s) {  // the 3-D hand draws itself (hand3d.js); here only whether it means something yet
  setText("hand-name", s.hand);
  $("hand3d").dataset.live = s.angles && !s.warming_up && s.device.baseline_valid ? "1" : "0";
  $("show-reached-box").style.display = s.hand_pose.reached ? "" : "none";
  const lag = s.tracking.lag_ms;
  setText("lag", s.glove_angles === null ? "(no glove: predictions only)" :
    lag === null ? "(pose lag: the glove has not moved enough to time it)" :
    lag >= 0 ? `(pose lag: the prediction runs ${Math.round(lag)} ms behind the glove)` :
    `(pose lag: the prediction runs ${Math.round(-lag)} ms ahead of the glove)`);
}

function drawRest(s) {
  const r = s.rest || { phase: "off" };
  $("rest").className = `calib rest ${r.phase}`;
  setText("rest-text", r.text || "");
  setText("rest-left", r.left_s === undefined ? "" : `${Math.ceil(r.left_s)} s`);
}

function drawCalibration(s) {
  const c = s.calibration || { phase: "idle" };
  $("calib").className = `calib ${c.phase}`;
  setText("calib-text", c.text || "");
  setText("calib-left", c.left_s === undefined ? "" : `${Math.ceil(c.left_s)} s`);
}

let sparksDrawn = 0;
function draw() {
  if (!state) return;
  drawHeatmap(state); drawStrip(state); drawLink(state); drawAngles(state); drawHandState(state); drawRest(state);
  drawCalibration(state); drawRecordings(state);
  drawFingerPlots(strip, state.tracking);
  if (state.t - sparksDrawn >= 1) { sparksDrawn = state.t; drawSparklines(link, state.t); }  // a point a second
}

function send(cmd) { if (ws && ws.readyState === 1) ws.send(JSON.stringify(cmd)); }

function connect() {
  ws = new WebSocket(`ws://${location.host}/ws?token=${encodeURIComponent(TOKEN)}`);
  ws.onmessage = (ev) => {
    const msg = JSON.parse(ev.data);
    if (msg.state) {
      state = window.telefmgView.state = msg.state;
      const S = state.strip, L = state.link_history;
      // 10 s drawn, 11 s held: the state's error figures name their window, made up to half a second before
      grow(strip, { values: S.values, pred: S.angles, glove: S.glove }, S.t, 11);
      grow(link, { rate: L.rate, lost: L.lost, dropped: L.dropped, reconnects: L.reconnects }, L.t, 300);
      requestAnimationFrame(draw);
    }
    if (msg.reply) {
      const r = msg.reply;
      setText("message", r.ok ? "" : r.error);
      if (msg.action === "record_stop" && r.ok) {
        $("rec-status").dataset.last = `recorded ${r.frames} frames to ${r.path}`;
      }
      if (msg.action === "baseline" && r.ok) {
        setText("message", `baseline ${r.id} captured`);
        setText("baseline-id", r.id);  // at once; the next state push says the same
      }
    }
  };
  ws.onclose = () => { setText("connected", "server gone (or refused: open the URL telefmg view printed)"); setTimeout(connect, 1000); };
}

$("btn-start").onclick = () => send({ action: "start", rate: Number($("rate-input").value) });
$("btn-stop").onclick = () => send({ action: "stop" });
$("btn-baseline").onclick = () => send({ action: "baseline" });
$("btn-rec-start").onclick = () => { $("rec-status").dataset.last = ""; send({ action: "record_start", name: $("rec-path").value }); };
$("btn-rec-stop").onclick = () => send({ action: "record_stop" });
$("btn-calibrate").onclick = () => send({ action: "calibrate", name: $("calib-out").value });
$("mode-raw").onchange = draw;
connect();
setTimeout(() => {  // hand3d.js is a module: when its libraries are missing it never runs to say so itself
  if (!window.telefmgHand3d && !$("hand3d-note").textContent) {
    setText("hand3d-note", "no 3-D hand: the page could not load three.js from this view's static files " +
      "(a source checkout: run make view-assets)");
  }
}, 8000);
