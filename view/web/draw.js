// Canvas drawing of the live view: tactile heatmaps with contacts, camera images with
// marker and patch overlays, the force plot with phase bands, and the stats tables.
// Knows nothing of the connection: app.js hands it decoded messages.
"use strict";

(function (global) {
  // A perceptual colour map (inferno, 8 stops); luminance rises monotonically, so the
  // hottest taxel is also the brightest.
  const STOPS = [[0, 0, 4], [40, 11, 84], [101, 21, 110], [159, 42, 99], [212, 72, 66],
                 [245, 125, 21], [250, 193, 39], [252, 255, 164]];
  function colour(t) {
    t = Math.min(1, Math.max(0, t)) * (STOPS.length - 1);
    const i = Math.min(STOPS.length - 2, Math.floor(t)), f = t - i;
    const a = STOPS[i], b = STOPS[i + 1];
    return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f];
  }

  function el(tag, attrs, parent) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) {
      if (k === "text") e.textContent = attrs[k]; else e.setAttribute(k, attrs[k]);
    }
    if (parent) parent.appendChild(e);
    return e;
  }

  function panel(container, title) {
    const empty = container.querySelector(".empty");
    if (empty) empty.remove();
    const p = el("div", { class: "panel" }, container);
    const t = el("div", { class: "title", text: title }, p);
    return [p, t];
  }

  const OVERLAY = "#00e5ff";

  // One tactile array: a canvas of rows x cols cells of cellPx each.
  class Heatmap {
    constructor(container, sensorId) {
      [this.panel, this.title] = panel(container, `sensor ${sensorId}`);
      this.canvas = el("canvas", { class: "heatmap" }, this.panel);
      this.caption = el("div", { class: "title" }, this.panel);
      this.sensorId = sensorId;
      this.canvas.dataset.sensorId = String(sensorId);
      this.scaleMax = 0;  // decaying maximum of the colour scale (pressure)
      this.rows = this.cols = -1;
    }

    // frame: a decoded vtp.v1.TactileFrame; contacts: a ContactSet (or null).
    draw(frame, contacts, topic) {
      const rows = frame.rows, cols = frame.cols, v = frame.values;
      if (rows <= 0 || cols <= 0 || v.length !== rows * cols) return;
      const cell = Math.max(4, Math.floor(256 / Math.max(rows, cols)));
      const c = this.canvas;
      if (rows !== this.rows || cols !== this.cols) {
        c.width = cols * cell;
        c.height = rows * cell;
        this.rows = rows;
        this.cols = cols;
        this.image = new ImageData(cols, rows);
        this.small = document.createElement("canvas");
        this.small.width = cols;
        this.small.height = rows;
      }
      const pressure = frame.unit === 1;
      let lo = Infinity, hi = -Infinity;
      for (const x of v) { if (x < lo) lo = x; if (x > hi) hi = x; }
      if (pressure) {  // 0 Pa is black; the top follows the peak, falling slowly
        lo = 0;
        this.scaleMax = Math.max(hi, this.scaleMax * 0.98, 500);
        hi = this.scaleMax;
      } else if (hi - lo < 1) {
        hi = lo + 1;
      }
      const px = this.image.data;
      for (let i = 0; i < v.length; i++) {
        const [r, g, b] = colour((v[i] - lo) / (hi - lo));
        px[4 * i] = r; px[4 * i + 1] = g; px[4 * i + 2] = b; px[4 * i + 3] = 255;
      }
      this.small.getContext("2d").putImageData(this.image, 0, 0);
      const ctx = c.getContext("2d");
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(this.small, 0, 0, c.width, c.height);
      const n = contacts ? this.drawContacts(ctx, contacts, frame.pitch_m, cell) : 0;

      const d = c.dataset;
      d.rows = String(rows);
      d.cols = String(cols);
      d.cellPx = String(cell);
      d.pitchM = String(frame.pitch_m);
      d.unit = pressure ? "pressure" : "raw";
      d.stampNs = String(frame.header ? frame.header.stamp_ns : 0);
      d.contacts = String(n);
      d.topic = topic;
      this.title.textContent = `sensor ${this.sensorId} · ${rows}×${cols} · ${topic}`;
      this.caption.textContent = pressure
        ? `pressure, 0 … ${Math.round(hi)} Pa (peak ${Math.round(Math.max(0, frame.values.reduce((a, b) => Math.max(a, b), 0)))} Pa)`
        : `raw counts, ${Math.round(lo)} … ${Math.round(hi)}`;
    }

    // Each contact: a circle at its centroid (area-sized), its major axis as a line
    // outside the circle, its force as text. Returns how many were drawn.
    drawContacts(ctx, set, pitch, cell) {
      if (!(pitch > 0)) return 0;
      ctx.save();
      ctx.lineWidth = 2;
      ctx.strokeStyle = OVERLAY;
      ctx.fillStyle = OVERLAY;
      ctx.font = "12px ui-monospace, monospace";
      ctx.shadowColor = "#000";
      ctx.shadowBlur = 3;
      for (const k of set.contacts) {
        const x = (k.x_m / pitch + 0.5) * cell, y = (k.y_m / pitch + 0.5) * cell;
        const r = Math.max(0.45 * cell, Math.min(2.5 * cell, Math.sqrt(k.area_m2 / Math.PI) / pitch * cell));
        ctx.beginPath();
        ctx.arc(x, y, r, 0, 2 * Math.PI);
        ctx.stroke();
        const ux = Math.cos(k.orientation_rad), uy = Math.sin(k.orientation_rad), l = r + Math.max(cell, 12);
        ctx.beginPath();
        ctx.moveTo(x + ux * r, y + uy * r); ctx.lineTo(x + ux * l, y + uy * l);
        ctx.moveTo(x - ux * r, y - uy * r); ctx.lineTo(x - ux * l, y - uy * l);
        ctx.stroke();
        // The force beside the circle, kept inside the canvas.
        const label = `${k.force_n.toFixed(2)} N`, w = ctx.measureText(label).width;
        const lx = x + r + 3 + w <= ctx.canvas.width ? x + r + 3 : Math.max(2, x - r - 3 - w);
        ctx.fillText(label, lx, Math.min(ctx.canvas.height - 4, Math.max(12, y - r - 3)));
      }
      ctx.restore();
      return set.contacts.length;
    }
  }

  // One camera: the latest image (an HTMLImageElement or ImageBitmap) with overlays.
  class CameraView {
    constructor(container, title) {
      [this.panel, this.title] = panel(container, title);
      this.canvas = el("canvas", { class: "camera", width: 400, height: 300 }, this.panel);
      this.image = null;
      this.imageSize = [640, 480];
    }

    setImage(img) {
      this.image = img;
      this.imageSize = [img.naturalWidth || img.width, img.naturalHeight || img.height];
    }

    // markers: a MarkerPose (or null); patches: a TrackedPatches (or null).
    draw(markers, patches) {
      const c = this.canvas, [w, h] = this.imageSize;
      const s = c.width / w;
      const height = Math.round(h * s);
      if (c.height !== height) c.height = height;
      const ctx = c.getContext("2d");
      if (this.image) ctx.drawImage(this.image, 0, 0, c.width, c.height);
      else { ctx.fillStyle = "#000"; ctx.fillRect(0, 0, c.width, c.height); }
      ctx.save();
      ctx.lineWidth = 2;
      ctx.font = "12px ui-monospace, monospace";
      // Pixel centres are integers: (0, 0) is the centre of the top-left pixel.
      const P = (p) => [(p.x + 0.5) * s, (p.y + 0.5) * s];
      if (markers) {
        ctx.strokeStyle = ctx.fillStyle = markers.valid ? "#5cd65c" : "#ffcc66";
        for (const m of markers.markers) {
          if (m.corners_px.length < 4) continue;
          ctx.beginPath();
          m.corners_px.forEach((p, i) => { const [x, y] = P(p); if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
          ctx.closePath();
          ctx.stroke();
          const [x0, y0] = P(m.corners_px[0]);
          ctx.fillRect(x0 - 3, y0 - 3, 6, 6);  // the first corner (top-left as printed)
          ctx.fillText(`id ${m.id}`, x0 + 5, y0 - 5);
        }
        ctx.fillText(`${markers.object || "object"}${markers.valid ? "" : " (not seen)"}` +
                     `${markers.tracking ? " · tracking" : ""}`, 6, c.height - 8);
      }
      if (patches) {
        for (const p of patches.patches) {
          if (!p.center_px) continue;
          const [x, y] = P(p.center_px);
          ctx.strokeStyle = ctx.fillStyle = p.converged ? OVERLAY : "#ff5c5c";
          ctx.beginPath();
          ctx.moveTo(x - 8, y); ctx.lineTo(x + 8, y); ctx.moveTo(x, y - 8); ctx.lineTo(x, y + 8);
          ctx.stroke();
          ctx.strokeRect(x - 12, y - 12, 24, 24);
          ctx.fillText(p.name, x + 14, y - 14);
        }
      }
      ctx.restore();
    }
  }

  const PHASE_COLOURS = ["#444", "#3b6ea5", "#7a5195", "#bc5090", "#ef5675", "#ff764a",
                         "#2f9e44", "#1c7ed6", "#e8a317", "#868e96", "#495057"];
  const phaseColour = (p) => PHASE_COLOURS[((p % PHASE_COLOURS.length) + PHASE_COLOURS.length) % PHASE_COLOURS.length];

  // The force plot. series: [{ name, colour, dashed, points: [[t_s, value], ...] }];
  // phases: [{ t, phase, name }] in time order; tNow the right edge, s.
  function drawForcePlot(canvas, series, phases, tNow, windowS) {
    const dpr = global.devicePixelRatio || 1;
    const cssW = canvas.clientWidth || canvas.width, cssH = canvas.clientHeight || canvas.height;
    if (canvas.width !== Math.round(cssW * dpr)) canvas.width = Math.round(cssW * dpr);
    if (canvas.height !== Math.round(cssH * dpr)) canvas.height = Math.round(cssH * dpr);
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#111";
    ctx.fillRect(0, 0, cssW, cssH);
    const L = 48, R = 10, T = 18, B = 22, W = cssW - L - R, H = cssH - T - B;
    canvas.dataset.plotArea = [L, T, W, H].join(",");
    const t0 = tNow - windowS;
    canvas.dataset.series = JSON.stringify(series.map((s) => ({
      name: s.name, colour: s.colour, points: s.points.length,
      spanS: s.points.length ? Math.min(windowS, s.points[s.points.length - 1][0] - Math.max(t0, s.points[0][0])) : 0,
    })));
    let top = 0.5;
    for (const s of series) for (const p of s.points) if (p[0] >= t0 && p[1] > top) top = p[1];
    top *= 1.15;
    const X = (t) => L + ((t - t0) / windowS) * W, Y = (v) => T + H - (v / top) * H;

    ctx.font = "11px system-ui, sans-serif";
    for (let i = 0; i < phases.length; i++) {  // phase bands
      const a = Math.max(phases[i].t, t0), b = i + 1 < phases.length ? phases[i + 1].t : tNow;
      if (b <= t0 || b <= a) continue;
      ctx.globalAlpha = 0.28;
      ctx.fillStyle = phaseColour(phases[i].phase);
      ctx.fillRect(X(a), T, X(b) - X(a), H);
      ctx.globalAlpha = 1;
      ctx.fillStyle = "#bbb";
      if (X(b) - X(a) > ctx.measureText(phases[i].name).width + 6) ctx.fillText(phases[i].name, X(a) + 3, T - 5);
    }
    ctx.strokeStyle = "#333";
    ctx.fillStyle = "#999";
    ctx.lineWidth = 1;
    const step = top > 8 ? 2 : top > 4 ? 1 : top > 2 ? 0.5 : 0.25;
    for (let v = 0; v <= top; v += step) {
      ctx.beginPath(); ctx.moveTo(L, Y(v) + 0.5); ctx.lineTo(L + W, Y(v) + 0.5); ctx.stroke();
      ctx.fillText(`${v.toFixed(2)} N`, 2, Y(v) + 4);
    }
    for (let k = 0; k <= windowS; k++) {  // seconds before the newest sample
      const label = k ? `−${k} s` : "now";
      ctx.fillText(label, X(tNow - k) - ctx.measureText(label).width / 2, T + H + 15);
    }
    ctx.save();
    ctx.beginPath(); ctx.rect(L, T, W, H); ctx.clip();
    for (const s of series) {
      ctx.strokeStyle = s.colour;
      ctx.lineWidth = 2;
      ctx.setLineDash(s.dashed ? [6, 4] : []);
      ctx.beginPath();
      let started = false;
      for (const [t, v] of s.points) {
        if (t < t0 - 1) continue;
        if (started) ctx.lineTo(X(t), Y(v)); else { ctx.moveTo(X(t), Y(v)); started = true; }
      }
      ctx.stroke();
    }
    ctx.restore();
    ctx.strokeStyle = "#666";
    ctx.strokeRect(L + 0.5, T + 0.5, W, H);
  }

  function formatNs(ns) {
    ns = Number(ns);
    if (!(ns > 0)) return "–";
    if (ns < 1e3) return `${ns} ns`;
    if (ns < 1e6) return `${(ns / 1e3).toFixed(1)} µs`;
    if (ns < 1e9) return `${(ns / 1e6).toFixed(2)} ms`;
    return `${(ns / 1e9).toFixed(2)} s`;
  }

  function fillTable(table, head, rows) {
    table.replaceChildren();
    const tr = el("tr", null, el("thead", null, table));
    for (const h of head) el("th", { text: h }, tr);
    const body = el("tbody", null, table);
    for (const row of rows) {
      const r = el("tr", null, body);
      for (const cellValue of row) {
        const warn = typeof cellValue === "object" && cellValue !== null;
        const td = el("td", { text: warn ? cellValue.text : String(cellValue) }, r);
        if (warn && cellValue.warn) td.className = "warn";
      }
    }
  }

  // A decoded vtp.v1.Stats into the two tables.
  function drawStats(stagesTable, edgesTable, st) {
    const lat = (l) => formatNs(l ? l.p99_ns : 0);
    const count = (n) => ({ text: String(n), warn: Number(n) > 0 });
    fillTable(stagesTable, ["stage", "kind", "rate Hz", "processed", "p99 latency", "p99 process", "bad inputs", "late"],
      st.stages.map((s) => [s.name, s.kind, s.rate_hz.toFixed(1), String(s.processed), lat(s.latency_ns),
                            lat(s.process_ns), count(s.bad_inputs), count(s.late_frames)]));
    fillTable(edgesTable, ["edge", "overflow", "rate Hz", "depth / cap", "high water", "p99 latency", "dropped oldest", "dropped newest"],
      st.edges.map((e) => [e.name, e.overflow, e.rate_hz.toFixed(1), `${e.depth} / ${e.capacity}`,
                           String(e.depth_high_water), lat(e.latency_ns), count(e.dropped_oldest), count(e.dropped_newest)]));
  }

  global.VtpDraw = { Heatmap, CameraView, drawForcePlot, drawStats, phaseColour, colour, formatNs };
})(window);
