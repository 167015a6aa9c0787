// The charts of gaitlab's pages (the live page and `gaitlab view`), compiled into both
// (cmake/embed_text.cmake puts this file where a page says so). One chart function: a title,
// axis titles, a legend, nice ticks, lines broken at null, optional log y, and the values under
// the pointer.
"use strict";
// Okabe-Ito, as the figures: J1 hip, J2 knee, J3 ankle first.
const palette = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"];

function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}
function fmt(v, step) {
  const d = Math.max(0, Math.min(6, -Math.floor(Math.log10(step) + 1e-9)));
  return v.toFixed(d);
}
// A value under the pointer: five significant digits, as plain as it gets.
function fmtValue(v) {
  if (v == null || !isFinite(v)) return "–";
  return String(Number(Number(v).toPrecision(5)));
}

// Moving mean over the last n values (the live page's completion and return windows).
function moving(rows, key, n) {
  const out = []; let sum = 0;
  for (let i = 0; i < rows.length; ++i) {
    sum += Number(rows[i][key]);
    if (i >= n) sum -= Number(rows[i - n][key]);
    out.push(sum / Math.min(i + 1, n));
  }
  return out;
}
// TensorBoard's smoothing: an exponential moving average with weight w (0: none), debiased so
// the first values are not pulled towards 0; null stays null and does not enter the mean.
function smooth(values, w) {
  if (!(w > 0)) return values;
  const out = []; let last = 0, weight = 0;
  for (const v of values) {
    if (v == null || !isFinite(v)) { out.push(null); continue; }
    last = last * w + (1 - w) * v; weight = weight * w + (1 - w);
    out.push(last / weight);
  }
  return out;
}

// Margins of the plot inside its canvas: title and legend above, tick labels and the x axis's
// title below, tick labels and the y axis's title (turned) on the left.
const kChartL = 60, kChartR = 10, kChartT = 36, kChartB = 34;

// opt: title, xlabel, ylabel, log, ymin/ymax/xmin/xmax (bounds to include), legend (false: none),
// empty (what to say when there is nothing to draw).
// series: x, y, color, label (named in the legend and under the pointer), dash, width, dots.
// The chart keeps what it drew (canvas.chart), for the values under the pointer and for tests.
function drawChart(canvas, opt, series) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== w * dpr || canvas.height !== h * dpr) { canvas.width = w * dpr; canvas.height = h * dpr; }
  const g = canvas.getContext("2d");
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  g.font = "11px 'DejaVu Sans', sans-serif";
  g.fillStyle = "#222";
  g.textBaseline = "top";
  g.textAlign = "left";
  g.fillText(opt.title, 8, 5);
  const L = kChartL, R = kChartR, T = kChartT, B = kChartB;
  const tr = opt.log ? (v) => (v > 0 ? Math.log10(v) : null) : (v) => v;
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const s of series) {
    for (let i = 0; i < s.x.length; ++i) {
      const y = s.y[i] == null ? null : tr(s.y[i]);
      if (y == null || !isFinite(y) || s.x[i] == null) continue;
      x0 = Math.min(x0, s.x[i]); x1 = Math.max(x1, s.x[i]);
      y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
  }
  if (opt.ymin != null) y0 = Math.min(y0, tr(opt.ymin));
  if (opt.ymax != null) y1 = Math.max(y1, tr(opt.ymax));
  if (opt.xmin != null) x0 = opt.xmin;
  if (opt.xmax != null) x1 = opt.xmax;
  // Legend, in a row under the title.
  let lx = 8;
  for (const s of series) {
    if (!s.label || opt.legend === false) continue;
    g.strokeStyle = s.color; g.lineWidth = 2; g.setLineDash(s.dash ? [4, 3] : []);
    g.beginPath(); g.moveTo(lx, 25); g.lineTo(lx + 14, 25); g.stroke();
    g.setLineDash([]);
    g.fillStyle = "#444"; g.fillText(s.label, lx + 17, 19);
    lx += 22 + g.measureText(s.label).width;
  }
  // Axis titles: x centred under the tick labels, y turned along the left edge.
  g.fillStyle = "#333";
  if (opt.xlabel) { g.textAlign = "center"; g.fillText(opt.xlabel, L + (w - L - R) / 2, h - 14); }
  if (opt.ylabel) {
    g.save(); g.translate(5, T + (h - T - B) / 2); g.rotate(-Math.PI / 2);
    g.textAlign = "center"; g.fillText(opt.ylabel + (opt.log ? " (log)" : ""), 0, 0); g.restore();
  }
  g.textAlign = "left";
  g.strokeStyle = "#bbb"; g.lineWidth = 1;
  g.strokeRect(L + 0.5, T + 0.5, w - L - R - 1, h - T - B - 1);
  canvas.chart = null;
  canvas.chartOpt = opt;  // what it shows, drawn or not (tests read the axis titles)
  if (!(x0 <= x1) || !(y0 <= y1)) {
    g.fillStyle = "#999"; g.fillText(opt.empty || "no data yet", L + 10, T + 10);
    return;
  }
  if (x0 === x1) { x0 -= 0.5; x1 += 0.5; }
  if (y0 === y1) { y0 -= opt.log ? 0.5 : Math.max(1e-3, Math.abs(y0) * 0.1); y1 += opt.log ? 0.5 : Math.max(1e-3, Math.abs(y1) * 0.1); }
  // A margin on both sides, fixed bounds included: a curve at its bound (a completion of 0) stays off the frame.
  const pad = (y1 - y0) * (opt.ymin == null && opt.ymax == null ? 0.05 : 0.04); y0 -= pad; y1 += pad;
  const px = (x) => L + (x - x0) / (x1 - x0) * (w - L - R);
  const py = (y) => h - B - (y - y0) / (y1 - y0) * (h - T - B);
  // Grid and tick labels.
  g.fillStyle = "#555"; g.strokeStyle = "#eee";
  const yTicks = [];  // [position in the plotted (maybe log) units, label]
  if (opt.log) {
    // Decades; with 2 and 5 between them when the range spans less than two.
    const mult = y1 - y0 < 2 ? [1, 2, 5] : [1];
    for (let k = Math.floor(y0); k <= Math.ceil(y1); ++k) {
      for (const m of mult) {
        const v = k + Math.log10(m);
        if (v >= y0 - 1e-9 && v <= y1 + 1e-9) yTicks.push([v, Number((m * Math.pow(10, k)).toPrecision(1)).toString()]);
      }
    }
  } else {
    const ys = niceStep((y1 - y0) / 4);
    for (let v = Math.ceil(y0 / ys) * ys; v <= y1 + 1e-9; v += ys) yTicks.push([v, fmt(v, ys)]);
  }
  g.textBaseline = "middle"; g.textAlign = "right";
  for (const [v, label] of yTicks) {
    g.beginPath(); g.moveTo(L + 1, py(v) + 0.5); g.lineTo(w - R - 1, py(v) + 0.5); g.stroke();
    g.fillText(label, L - 4, py(v));
  }
  const xs = niceStep((x1 - x0) / 4);
  g.textBaseline = "top";
  for (let v = Math.ceil(x0 / xs) * xs; v <= x1 + 1e-9; v += xs) {
    g.beginPath(); g.moveTo(px(v) + 0.5, T + 1); g.lineTo(px(v) + 0.5, h - B - 1); g.stroke();
    // A label at the right edge is right-aligned, so it is not cut.
    const label = fmt(v, xs), half = g.measureText(label).width / 2;
    g.textAlign = px(v) + half > w - 2 ? "right" : "center";
    g.fillText(label, g.textAlign === "right" ? w - 2 : px(v), h - B + 3);
  }
  g.textAlign = "left";
  // Data, clipped to the plot.
  g.save(); g.beginPath(); g.rect(L, T, w - L - R, h - T - B); g.clip();
  for (const s of series) {
    // Two pixels: wherever a curve falls between pixel rows, one row carries its full colour.
    g.strokeStyle = s.color; g.fillStyle = s.color; g.lineWidth = s.width || 2;
    g.setLineDash(s.dash ? [4, 3] : []);
    const stride = Math.max(1, Math.floor(s.x.length / (2 * (w - L - R))));
    if (s.dots) {
      for (let i = 0; i < s.x.length; i += 1) {
        const y = s.y[i] == null ? null : tr(s.y[i]);
        if (y == null || !isFinite(y)) continue;
        g.beginPath(); g.arc(px(s.x[i]), py(y), 3, 0, 2 * Math.PI); g.fill();
      }
      continue;
    }
    g.beginPath();
    let pen = false;
    for (let i = 0; i < s.x.length; i += stride) {
      const y = s.y[i] == null ? null : tr(s.y[i]);
      if (y == null || !isFinite(y)) { pen = false; continue; }
      if (pen) g.lineTo(px(s.x[i]), py(y)); else g.moveTo(px(s.x[i]), py(y));
      pen = true;
    }
    g.stroke();
  }
  // The pointer's place: a line at its x and a ring on each named series' nearest point.
  const hover = canvas.hoverX != null ? chartValuesAt(series, canvas.hoverX, tr) : null;
  if (hover) {
    g.setLineDash([]); g.strokeStyle = "#888"; g.lineWidth = 1;
    g.beginPath(); g.moveTo(px(hover.x) + 0.5, T); g.lineTo(px(hover.x) + 0.5, h - B); g.stroke();
    for (const p of hover.points) {
      g.strokeStyle = p.color; g.lineWidth = 2;
      g.beginPath(); g.arc(px(p.x), py(tr(p.y)), 4, 0, 2 * Math.PI); g.stroke();
    }
  }
  g.restore();
  g.setLineDash([]);
  canvas.chart = { opt, series, x0, x1, y0, y1, w, h, hover,
                   px, py, x: (cx) => x0 + (cx - L) / (w - L - R) * (x1 - x0) };
}

// The index of the x nearest to `x` in an ascending array (null entries skipped).
function nearestIndex(xs, x, ys) {
  let lo = 0, hi = xs.length - 1;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (xs[mid] < x) lo = mid + 1; else hi = mid; }
  let best = -1, bestD = Infinity;
  // The neighbours of the insertion point, the nearest with a value among them.
  for (let i = Math.max(0, lo - 8); i <= Math.min(xs.length - 1, lo + 8); ++i) {
    if (ys[i] == null || !isFinite(ys[i])) continue;
    const d = Math.abs(xs[i] - x);
    if (d < bestD) { best = i; bestD = d; }
  }
  return best;
}
// What the named series hold nearest the x of the pointer: the x of the nearest point of any
// series, then each series' value there (its own nearest point).
function chartValuesAt(series, x, tr) {
  const named = series.filter((s) => s.label && s.x.length);
  let bestX = null, bestD = Infinity;
  for (const s of named) {
    const i = nearestIndex(s.x, x, s.y);
    if (i >= 0 && Math.abs(s.x[i] - x) < bestD) { bestD = Math.abs(s.x[i] - x); bestX = s.x[i]; }
  }
  if (bestX == null) return null;
  const points = [];
  for (const s of named) {
    const i = nearestIndex(s.x, bestX, s.y);
    if (i < 0 || tr(s.y[i]) == null) continue;
    points.push({ label: s.label, color: s.color, x: s.x[i], y: s.y[i], raw: s.raw ? s.raw[i] : null });
  }
  return points.length ? { x: bestX, points } : null;
}

// The values under the pointer, in one tooltip for the page; `redraw(canvas)` draws the chart
// again (with canvas.hoverX set or cleared).
let chartTip = null;
function attachHover(canvas, redraw) {
  if (!chartTip) {
    chartTip = document.createElement("div");
    chartTip.id = "chart-tip";
    Object.assign(chartTip.style, { position: "fixed", display: "none", pointerEvents: "none", zIndex: 10,
      background: "rgba(255,255,255,0.95)", border: "1px solid #999", borderRadius: "3px",
      padding: "3px 6px", font: "11px/1.4 'DejaVu Sans', sans-serif", whiteSpace: "pre", color: "#222" });
    document.body.appendChild(chartTip);
  }
  canvas.addEventListener("mousemove", (e) => {
    const c = canvas.chart, r = canvas.getBoundingClientRect();
    if (!c) return;
    const cx = e.clientX - r.left;
    canvas.hoverX = Math.min(c.x1, Math.max(c.x0, c.x(cx)));
    redraw(canvas);
    const hover = canvas.chart && canvas.chart.hover;
    if (!hover) { chartTip.style.display = "none"; return; }
    const lines = [(c.opt.xlabel || "x") + ": " + fmtValue(hover.x)];
    for (const p of hover.points) {
      lines.push(p.label + ": " + fmtValue(p.y) + (p.raw != null && p.raw !== p.y ? " (raw " + fmtValue(p.raw) + ")" : ""));
    }
    chartTip.textContent = lines.join("\n");
    chartTip.style.display = "block";
    // Right of and below the pointer, or left of it where the page ends (scroll bar excluded).
    const right = e.clientX + 14, width = chartTip.offsetWidth;
    const fits = right + width <= document.documentElement.clientWidth - 4;
    chartTip.style.left = (fits ? right : Math.max(4, e.clientX - 14 - width)) + "px";
    chartTip.style.top = (e.clientY + 14) + "px";
  });
  canvas.addEventListener("mouseleave", () => {
    canvas.hoverX = null;
    chartTip.style.display = "none";
    redraw(canvas);
  });
}
