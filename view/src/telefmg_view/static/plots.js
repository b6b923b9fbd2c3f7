// TeleFMG live view: the plots over time, drawn from the histories app.js keeps (no state of their own;
// its writeText and setText write the DOM only on change).
"use strict";
const FINGER_NAMES = ["thumb", "index", "middle", "ring", "little"];
const ANGLE_S = 10;  // seconds of the angle plots
const LINK_S = 300;  // seconds of the sparklines

function fingerPlots() {  // one canvas per finger, made once
  const box = document.getElementById("finger-plots");
  if (box.children.length) return;
  for (const name of FINGER_NAMES) {
    box.insertAdjacentHTML("beforeend", `<div class="finger-plot" data-finger="${name}"><div class="fp-head">` +
      `<b>${name}</b> <span class="mae"></span></div><canvas width="520" height="64"></canvas></div>`);
  }
}

function plotLine(ctx, t, series, joint, t0, span, yOf, color, dashed) {
  ctx.strokeStyle = color; ctx.setLineDash(dashed ? [4, 3] : []); ctx.beginPath();
  let open = false;
  for (let i = 0; i < t.length; i++) {
    const row = series[i];
    if (!row) { open = false; continue; }  // no angles then (no model, no glove): a gap, not a line to 0
    const x = ((t[i] - t0) / span) * ctx.canvas.width, y = yOf(row[joint]);
    open ? ctx.lineTo(x, y) : ctx.moveTo(x, y);
    open = true;
  }
  ctx.stroke(); ctx.setLineDash([]);
}

// hist: {t, pred, glove}, rows of 10 angles (or null); tracking: {mae: [10] | null, lag_ms}
function drawFingerPlots(hist, tracking) {
  fingerPlots();
  const now = hist.t.length ? hist.t[hist.t.length - 1] : 0, t0 = now - ANGLE_S;
  document.querySelectorAll(".finger-plot").forEach((row, f) => {
    const cv = row.querySelector("canvas"), ctx = cv.getContext("2d"), h = cv.height;
    ctx.clearRect(0, 0, cv.width, h);
    const yOf = (deg) => h - 2 - (Math.max(-10, Math.min(110, deg)) + 10) / 120 * (h - 4);
    ctx.strokeStyle = "#eceff1"; ctx.beginPath();
    for (const g of [0, 45, 90]) { ctx.moveTo(0, yOf(g)); ctx.lineTo(cv.width, yOf(g)); }
    ctx.stroke();
    plotLine(ctx, hist.t, hist.glove, f, t0, ANGLE_S, yOf, "#ef6c00", false);
    plotLine(ctx, hist.t, hist.glove, 5 + f, t0, ANGLE_S, yOf, "#ef6c00", true);
    plotLine(ctx, hist.t, hist.pred, f, t0, ANGLE_S, yOf, "#1565c0", false);
    plotLine(ctx, hist.t, hist.pred, 5 + f, t0, ANGLE_S, yOf, "#1565c0", true);
    const mae = tracking && tracking.mae;
    writeText(row.querySelector(".mae"),
      mae ? `mean abs error over 10 s: MCP ${mae[f].toFixed(1)} deg, PIP ${mae[5 + f].toFixed(1)} deg` : "");
  });
}

// link: {t, rate, lost, dropped, reconnects}, a point a second; each loss marked where it happened
function drawSparklines(link, now) {
  const t0 = now - LINK_S;
  const xOf = (t, w) => ((t - t0) / LINK_S) * w;
  for (const key of ["rate", "lost", "dropped", "reconnects"]) {
    const cv = document.getElementById(`spark-${key}`), ctx = cv.getContext("2d"), w = cv.width, h = cv.height;
    ctx.clearRect(0, 0, w, h);
    const v = link[key];
    const hi = Math.max(1, ...v);
    ctx.fillStyle = "#c62828";  // the markers: a red bar at each second with a loss (or a reconnect)
    link.t.forEach((t, i) => {
      if (link.lost[i] + link.dropped[i] + link.reconnects[i] > 0) ctx.fillRect(xOf(t, w) - 1, 0, 2, h);
    });
    ctx.strokeStyle = key === "rate" ? "#1565c0" : "#37474f"; ctx.beginPath();
    link.t.forEach((t, i) => {
      const x = xOf(t, w), y = h - 2 - (v[i] / hi) * (h - 4);
      i ? ctx.lineTo(x, y) : ctx.moveTo(x, y);
    });
    ctx.stroke();
    const total = v.reduce((a, b) => a + b, 0);
    setText(`spark-${key}-v`, key === "rate" ? (v.length ? `${Math.round(v[v.length - 1])} Hz` : "") : `${total} in 5 min`);
  }
  let last = -1;
  link.t.forEach((t, i) => { if (link.lost[i] + link.dropped[i] > 0) last = i; });
  setText("last-loss", last < 0 ? "(no frame lost or dropped)" :
    `(last loss ${Math.round(now - link.t[last])} s ago: ${link.lost[last] + link.dropped[last]} frames)`);
}
