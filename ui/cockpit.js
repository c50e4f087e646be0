// The cockpit display: the takeoff's side profile (paper Fig. 8) drawn as SVG over the 3D
// view's area, left of the panel. Fed by three hidden elements of the panel that the server
// rewrites (ui/cockpit.py): #cockpit-static (runway, obstacle, units, V-speeds), #cockpit-trail
// (the flown path) and #cockpit-live (the frame: aircraft, markers, annunciator). Installed
// once per page; redraws when a feed changes, in the same task as the panel's update.
//
// Layout, top to bottom: the annunciator row (with the callout and the time), then the speed
// tape | the label band over the profile | the height tape, then the runway strip with its
// distance scale and a legend. Distances are to scale along the track (orthographic); heights
// have a stated vertical exaggeration. No label overlaps another or a line: marker labels sit
// beside their line in lanes chosen so that no other line passes through them.
(() => {
  if (window.__cockpit) return;
  const NS = "http://www.w3.org/2000/svg";
  const FONT = "DejaVu Sans, Liberation Sans, Arial, sans-serif";
  // draws: each drawing's time (performance.now, ms); updates: each new frame drawn (Date.now,
  // ms: the wall clock, for a benchmark's own time windows); drawMs: time spent drawing, ms
  const C = (window.__cockpit = { draws: [], updates: [], frames: 0, drawMs: 0, feeds: {}, data: {} });
  const PALETTE = {
    predicted: "#ffb300", reached: "#3ddc84", v1: "#4fa8ff", vr: "#d08cff",
    true: "#d0d4da", ok: "#3ddc84", stopped: "#4fa8ff", bad: "#ff4fd8", none: "#b0b4ba",
    obstacle: "#ff4a4a",
  };
  const root = document.createElement("div");
  root.id = "cockpit";
  root.setAttribute("role", "img");
  root.setAttribute("aria-label", "takeoff profile");
  root.style.cssText =
    "position:fixed;z-index:4;background:#0c1016;overflow:hidden;display:none;contain:strict;" +
    `font-family:${FONT};color:#e8eaed;user-select:none`;
  document.body.appendChild(root);
  const ruler = document.createElement("canvas").getContext("2d");
  const widths = new Map(); // text widths by font and text: the same labels come every frame
  const width = (text, size, weight) => {
    const key = `${weight || 400}|${size}|${text}`;
    let w = widths.get(key);
    if (w === undefined) {
      if (widths.size > 5000) widths.clear();
      ruler.font = `${weight || 400} ${size}px ${FONT}`;
      w = ruler.measureText(text).width;
      widths.set(key, w);
    }
    return w;
  };
  const esc = (s) =>
    String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  const fin = (v) => typeof v === "number" && isFinite(v);

  // --- where the display goes: the 3D view's area (the canvas), never under the panel -------
  let box = { left: 0, top: 0, width: 0, height: 0 };
  const place = () => {
    const cv = document.querySelector("canvas");
    if (!cv) return false;
    const r = cv.getBoundingClientRect();
    const b = { left: Math.round(r.left), top: Math.round(r.top), width: Math.round(r.width), height: Math.round(r.height) };
    if (b.left === box.left && b.top === box.top && b.width === box.width && b.height === box.height) return false;
    box = b;
    Object.assign(root.style, { left: `${b.left}px`, top: `${b.top}px`, width: `${b.width}px`, height: `${b.height}px` });
    return true;
  };

  // --- the feeds -----------------------------------------------------------------------------
  const read = () => {
    let changed = false;
    for (const name of ["static", "trail", "live"]) {
      const el = document.getElementById(`cockpit-${name}`);
      const raw = el ? el.getAttribute("data-json") : null;
      if (raw === null || raw === C.feeds[name]) continue;
      C.feeds[name] = raw;
      try { C.data[name] = JSON.parse(raw); } catch (e) { continue; }
      changed = true;
      if (name === "live") {
        C.frames += 1;
        C.updates.push(Date.now());
        if (C.updates.length > 20000) C.updates.splice(0, 10000);
      }
    }
    return changed;
  };

  // --- drawing helpers -------------------------------------------------------------------------
  const out = [];
  const line = (x1, y1, x2, y2, colour, w, kind, dash) =>
    out.push(`<line data-line="${kind}" x1="${x1.toFixed(1)}" y1="${y1.toFixed(1)}" x2="${x2.toFixed(1)}" ` +
      `y2="${y2.toFixed(1)}" stroke="${colour}" stroke-width="${w}"${dash ? ` stroke-dasharray="${dash}"` : ""}/>`);
  const rect = (x, y, w, h, fill, extra) =>
    out.push(`<rect x="${x.toFixed(1)}" y="${y.toFixed(1)}" width="${Math.max(w, 0).toFixed(1)}" ` +
      `height="${Math.max(h, 0).toFixed(1)}" fill="${fill}" ${extra || ""}/>`);
  // a text with its box: the box is what the overlap test reads (data-label)
  const label = (key, x, y, text, size, o) => {
    o = o || {};
    const attrs = o.attrs || "";
    const weight = o.weight || 600;
    const padX = o.padX === undefined ? size * 0.35 : o.padX;
    const w = width(text, size, weight) + 2 * padX;
    const h = size * 1.3;
    const left = o.anchor === "end" ? x - w : o.anchor === "middle" ? x - w / 2 : x;
    out.push(`<g data-label="${esc(key)}"${attrs}>`);
    rect(left, y - h / 2, w, h, o.bg || "#0c1016", o.border ? `stroke="${o.border}" stroke-width="1.5" rx="3"` : 'rx="3"');
    out.push(`<text x="${(left + padX).toFixed(1)}" y="${(y + size * 0.36).toFixed(1)}" font-size="${size}" ` +
      `font-weight="${weight}" fill="${o.colour || "#e8eaed"}">${esc(text)}</text></g>`);
    return { left, right: left + w, top: y - h / 2, bottom: y + h / 2 };
  };
  const niceStep = (span, most) => {
    const raw = span / Math.max(most, 1);
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
    return 10 * p;
  };

  // --- the marker labels: lanes over the profile, none crossed by a line -------------------------
  // items: {x (px, null: off the edge), w, edge ("left" | "right" | null)}; lane 0 is lowest.
  // A label sits beside its line (right or left of it) or at the edge; a line reaches up to
  // its label's lane. A depth-first search finds lanes and sides where no two labels of a lane
  // overlap and no line passes through a label, trying the lowest lanes first.
  const MAX_LANES = 8;
  const placeLabels = (items, L, R, gap) => {
    const order = items.slice().sort((a, b) => (b.x === null ? 1e9 : b.x) - (a.x === null ? 1e9 : a.x));
    const cands = order.map((it) => {
      const out = [];
      for (let lane = 0; lane < MAX_LANES; lane++) {
        const lefts = it.edge === "right" ? [R - it.w] : it.edge === "left" ? [L] : [it.x + gap, it.x - gap - it.w];
        for (const l of lefts) if (l >= L && l + it.w <= R) out.push({ lane, l, r: l + it.w });
      }
      return out;
    });
    const chosen = [];
    let budget = 50000;
    const ok = (i, c) => {
      const it = order[i];
      for (let j = 0; j < i; j++) {
        const p = chosen[j], q = order[j];
        if (p.lane === c.lane && c.l < p.r + gap && c.r > p.l - gap) return false; // box on box
        if (q.x !== null && p.lane >= c.lane && q.x > c.l - gap && q.x < c.r + gap) return false; // its line through this
        if (it.x !== null && c.lane >= p.lane && it.x > p.l - gap && it.x < p.r + gap) return false; // this line through it
      }
      return true;
    };
    const search = (i) => {
      if (i === order.length) return true;
      for (const c of cands[i]) {
        if (--budget < 0) return false;
        if (ok(i, c)) {
          chosen[i] = c;
          if (search(i + 1)) return true;
        }
      }
      return false;
    };
    C.labelsPlaced = search(0);
    C.lastItems = { L, R, gap, order: order.map((o) => ({ k: o.m.k, x: o.x, w: o.w, edge: o.edge })) };
    if (!C.labelsPlaced) {
      // no clean layout found: a lane each, in order (labels may then touch a line)
      order.forEach((it, i) => {
        const l = Math.min(Math.max(it.x === null ? R - it.w : it.x + gap, L), R - it.w);
        chosen[i] = { lane: Math.min(i, MAX_LANES - 1), l, r: l + it.w };
      });
    }
    return order.map((it, i) => ({ ...it, ...chosen[i] }));
  };

  // --- a tape: the value in the middle, bugs, the trend and the command ------------------------
  const tape = (o) => {
    const { x, y, w, h, value, span, step, title, bugs, cmd, trend, fs, side } = o;
    rect(x, y, w, h, "#1a212b", 'stroke="#55606e" stroke-width="1"');
    label(`${side}-title`, x + w / 2, y - fs * 0.9, title, fs * 0.85, { anchor: "middle", colour: "#aab3bf", weight: 500 });
    const k = h / span;
    const yOf = (v) => y + h / 2 - (v - value) * k;
    const readH = fs * 2.0;
    const readTop = y + h / 2 - readH / 2, readBottom = y + h / 2 + readH / 2;
    out.push(`<svg x="${x}" y="${y}" width="${w}" height="${h}" overflow="hidden">`);
    const v0 = Math.ceil((value - span / 2) / step) * step;
    for (let v = v0; v <= value + span / 2; v += step) {
      const yy = yOf(v) - y;
      const major = Math.round(v / step) % 2 === 0;
      line(side === "speed" ? w - fs * 0.6 : 0, yy, side === "speed" ? w : fs * 0.6, yy, "#c9d1d9", 1.5, "tape-tick");
      const inside = yy > fs * 0.6 && yy < h - fs * 0.6; // whole, never cut by the tape's ends
      if (major && v >= 0 && inside && (yy + y < readTop - fs * 0.8 || yy + y > readBottom + fs * 0.8)) {
        label(`${side}-tick-${v}`, side === "speed" ? w - fs * 0.8 : fs * 0.8, yy, `${Math.round(v)}`, fs * 0.85,
          { anchor: side === "speed" ? "end" : "start", weight: 500, padX: 1, bg: "#1a212b" });
      }
    }
    out.push("</svg>");
    // the bugs (V1, VR, V2; commanded height, obstacle top) beside the tape, never on top of each other
    const marks = [];
    for (const b of bugs) {
      if (!fin(b.v)) continue;
      const yy = Math.min(Math.max(yOf(b.v), y + fs * 0.7), y + h - fs * 0.7);
      marks.push({ ...b, y: yy, off: yOf(b.v) < y ? "▲" : yOf(b.v) > y + h ? "▼" : "" });
    }
    marks.sort((a, b) => a.y - b.y);
    const bx = side === "speed" ? x + w + 2 : x - 2;
    let lastBottom = -1e9;
    for (const m of marks) {
      const tri = side === "speed"
        ? `${x + w},${m.y} ${x + w + fs * 0.6},${m.y - fs * 0.4} ${x + w + fs * 0.6},${m.y + fs * 0.4}`
        : `${x},${m.y} ${x - fs * 0.6},${m.y - fs * 0.4} ${x - fs * 0.6},${m.y + fs * 0.4}`;
      out.push(`<polygon points="${tri}" fill="${m.colour}"/>`);
      const yy = Math.max(m.y, lastBottom + fs * 0.68);
      const b = label(`${side}-bug-${m.name}`, side === "speed" ? bx + fs * 0.6 : bx - fs * 0.6, yy, `${m.name}${m.off}`,
        fs * 0.8, { anchor: side === "speed" ? "start" : "end", colour: m.colour, padX: 2 });
      lastBottom = b.bottom;
    }
    // the trend vector: where the value will be in 10 s at the present rate
    if (fin(trend) && Math.abs(trend) * k > readH / 2 + 4) {
      const yb = Math.min(Math.max(yOf(value + trend), y), y + h);
      const ya = yb < y + h / 2 ? readTop : readBottom;
      const xt = side === "speed" ? x + fs * 0.9 : x + w - fs * 0.9; // clear of the tick labels
      out.push(`<line data-line="trend" x1="${xt}" y1="${ya}" x2="${xt}" y2="${yb}" stroke="#3ddc84" stroke-width="3"/>`);
      const d = yb < ya ? -1 : 1;
      out.push(`<polygon data-trend="${trend.toFixed(2)}" points="${xt - 5},${yb - 7 * d} ${xt + 5},${yb - 7 * d} ${xt},${yb}" fill="#3ddc84"/>`);
    }
    // the command: a hollow bug on the tape
    if (fin(cmd)) {
      const yy = Math.min(Math.max(yOf(cmd), y + 4), y + h - 4);
      const xc = side === "speed" ? x + 3 : x + w - 3;
      const s = side === "speed" ? 1 : -1;
      out.push(`<polygon data-cmd="${cmd.toFixed(2)}" points="${xc},${yy - fs * 0.5} ${xc + s * fs * 0.7},${yy} ${xc},${yy + fs * 0.5}" ` +
        `fill="none" stroke="#ff4fd8" stroke-width="2"/>`);
    }
    // the readout in the middle
    rect(x - 1, readTop, w + 2, readH, "#000", 'stroke="#e8eaed" stroke-width="1.5"');
    out.push(`<g data-label="${side}-value"><text id="cockpit-${side}" x="${x + w / 2}" y="${y + h / 2 + fs * 0.45}" ` +
      `font-size="${fs * 1.3}" font-weight="700" text-anchor="middle" fill="#fff">${Math.round(value)}</text></g>`);
    // the command in figures under the tape
    const cmdText = fin(cmd) ? `CMD ${Math.round(cmd)}` : "CMD —";
    label(`${side}-cmd`, x + w / 2, y + h + fs * 1.1, cmdText, fs * 0.8, { anchor: "middle", colour: "#ff4fd8", weight: 600 });
  };

  // --- one drawing ---------------------------------------------------------------------------------
  const draw = () => {
    const t0 = performance.now();
    drawNow();
    C.drawMs += performance.now() - t0;
  };
  const drawNow = () => {
    const S = C.data.static, V = C.data.live;
    if (!S) return;
    root.style.display = S.show ? "block" : "none";
    if (!S.show || box.width < 50 || box.height < 50) return;
    const W = box.width, H = box.height;
    const fs = Math.max(15, Math.min(22, Math.min(H / 46, W / 58))); // the smallest text 0.8 fs
    out.length = 0;
    out.push(`<svg id="cockpit-svg" xmlns="${NS}" width="${W}" height="${H}" font-family="${FONT}">`);
    const pad = fs * 0.6;
    const tw = Math.max(fs * 4.6, 64);
    const annH = fs * 3.1;
    const tapeTop = annH + fs * 2.2;
    const footer = fs * 4.6;
    const groundY = H - footer - fs * 1.2;
    const stripH = fs * 0.7;
    const PL = pad + tw + fs * 3.2, PR = W - pad - tw - fs * 3.2;
    const x = V ? V.x : 0, hNow = V ? Math.max(V.h, 0) : 0;
    // the view along the track: the whole takeoff, or a window that follows the aircraft
    const far = Math.max(S.x_obs, S.toda, S.asda) * 1.06 + 100;
    const near = -0.03 * far;
    let xa = near, xb = far;
    const following = S.follow && !(V && V.final) && far - near > S.follow_m;
    if (following) {
      xa = Math.max(near, x - 0.2 * S.follow_m);
      xb = xa + S.follow_m;
      if (xb > far) { xb = far; xa = far - S.follow_m; }
    }
    const kx = (PR - PL) / (xb - xa);
    const px = (xm) => PL + (xm - xa) * kx;
    // the markers, and the labels they need (their lanes set the band's height)
    const size = fs * 0.9;
    const items = [];
    const marks = (V ? V.markers : []).slice();
    marks.push({ k: "obstacle", x: S.x_obs, t: S.obs_text, tone: "obstacle", h: S.h_obs });
    for (const m of marks) {
      const inView = m.x !== null && m.x >= xa && m.x <= xb;
      const edge = inView ? null : m.x !== null && m.x < xa ? "left" : "right";
      const text = inView ? m.t : edge === "left" ? `◀ ${m.t}` : `${m.t} ▶`;
      items.push({ m, x: inView ? px(m.x) : null, edge, text, w: width(text, size, 600) + size * 0.7 });
    }
    const placed = placeLabels(items, PL, PR, fs * 0.35);
    const lanes = Math.max(4, 1 + Math.max(-1, ...placed.map((p) => p.lane)));
    const laneH = fs * 1.55;
    const bandTop = tapeTop;
    const plotTop = bandTop + lanes * laneH + fs * 0.4;
    // heights: from the runway to above the commanded height, the obstacle and the aircraft
    const hTop = Math.max(fin(S.h_cmd) ? S.h_cmd * 1.2 : 0, S.h_obs * 1.6, hNow * 1.1, 30);
    const ky = (groundY - plotTop) / hTop;
    const py = (hm) => groundY - Math.min(hm, hTop) * ky;
    C.exaggeration = ky / kx;
    // the ground, the runway strip: runway, stopway, clearway (to scale)
    rect(0, groundY, W, H - groundY, "#151b22");
    const clip = (a) => Math.min(Math.max(a, PL), PR);
    const seg = (a, b, yy, hh, fill, name) => {
      if (b <= xa || a >= xb) return;
      rect(clip(px(a)), yy, clip(px(b)) - clip(px(a)), hh, fill, `data-part="${name}"`);
    };
    seg(0, S.tora, groundY, stripH, "#5d6673", "runway");
    if (S.asda > S.tora + 1) seg(S.tora, S.asda, groundY, stripH, "#8f969e", "stopway");
    if (S.toda > S.tora + 1) seg(S.tora, S.toda, groundY + stripH, stripH * 0.5, "#3f8f5a", "clearway");
    line(PL, groundY, PR, groundY, "#8d96a0", 1.5, "ground");
    // the distance scale under the strip, in the display's unit, labels well apart
    const kL = S.k_len;
    const span = (xb - xa) * kL;
    const step = niceStep(span, Math.max(2, Math.floor((PR - PL) / (fs * 6.5))));
    const tickY = groundY + stripH * 1.6;
    for (let v = Math.ceil((xa * kL) / step) * step; v <= xb * kL; v += step) {
      const xx = px(v / kL);
      line(xx, tickY, xx, tickY + fs * 0.5, "#c9d1d9", 1.5, "scale-tick");
      label(`scale-${v}`, xx, tickY + fs * 1.25, `${Math.round(v)}`, fs * 0.8, { anchor: "middle", weight: 500, padX: 2, bg: "#151b22" });
    }
    const ex = C.exaggeration >= 1.5 ? `heights ×${C.exaggeration.toFixed(C.exaggeration < 10 ? 1 : 0)}` : "heights to scale";
    const legend = `distance from the brake release, ${S.len_u} · ${ex} · ${S.parts}${following ? " · following the aircraft" : ""}`;
    label("legend", (PL + PR) / 2, H - fs * 1.0, legend, fs * 0.8, { anchor: "middle", weight: 500, colour: "#aab3bf", bg: "#151b22" });
    // the commanded height, the obstacle, the trail, the aircraft
    if (fin(S.h_cmd)) line(PL, py(S.h_cmd), PR, py(S.h_cmd), "#ff4fd8", 1.5, "h-cmd", "10 7");
    if (S.x_obs >= xa && S.x_obs <= xb) {
      const wo = Math.max(6, 25 * kx);
      rect(px(S.x_obs) - wo / 2, py(S.h_obs), wo, groundY - py(S.h_obs), PALETTE.obstacle, 'data-part="obstacle"');
    }
    const T = C.data.trail;
    if (T && T.gen === (V ? V.gen : -1) && T.pts.length > 1) {
      const pts = T.pts.filter((p) => p[0] >= xa - 50 && p[0] <= xb + 50).map((p) => `${px(p[0]).toFixed(1)},${py(Math.max(p[1], 0)).toFixed(1)}`);
      if (V && V.x >= xa && V.x <= xb) pts.push(`${px(V.x).toFixed(1)},${py(hNow).toFixed(1)}`);
      if (pts.length > 1) out.push(`<polyline data-part="trail" points="${pts.join(" ")}" fill="none" stroke="#3ddc84" stroke-width="2.5"/>`);
    }
    // the marker lines and their labels
    for (const p of placed) {
      const m = p.m, colour = PALETTE[m.tone] || "#e8eaed";
      const yLabel = bandTop + (lanes - 1 - p.lane) * laneH + laneH / 2;
      if (p.x !== null && m.k !== "obstacle") {
        const yFoot = m.k === "end" ? py(m.h) : groundY;
        line(p.x, yFoot, p.x, yLabel, colour, m.k.startsWith("true") ? 2 : 3, `marker-${m.k}`, m.k.startsWith("true") ? "6 4" : null);
        if (m.k === "end") {
          const d = fs * 0.55;
          out.push(`<path data-part="end-cross" d="M${p.x - d},${yFoot - d}L${p.x + d},${yFoot + d}M${p.x - d},${yFoot + d}L${p.x + d},${yFoot - d}" stroke="${colour}" stroke-width="4"/>`);
        }
      } else if (p.x !== null) {
        line(p.x, py(m.h), p.x, yLabel, colour, 1.5, "marker-obstacle", "3 3");
      }
      const attrs = ` data-x="${m.x === null ? "" : m.x}" data-edge="${p.edge || ""}" data-tone="${m.tone}"`;
      label(`marker-${m.k}`, p.l, yLabel, p.text, size, { colour, border: colour, attrs });
    }
    // the aircraft: a side-view symbol (drawn larger than to scale), pitched by its true angle
    if (V) {
      const ax = Math.min(Math.max(px(V.x), PL), PR), ay = py(hNow);
      const L = fs * 3.4;
      const sym = `M${L * 0.5},0 L${L * 0.38},${-L * 0.09} L${-L * 0.36},${-L * 0.09} L${-L * 0.5},${-L * 0.34} ` +
        `L${-L * 0.58},${-L * 0.34} L${-L * 0.52},${-L * 0.04} L${-L * 0.3},${L * 0.04} L${L * 0.34},${L * 0.04} Z ` +
        `M${-L * 0.02},${-L * 0.02} L${-L * 0.2},${L * 0.12} L${-L * 0.1},${L * 0.12} L${L * 0.12},${-L * 0.02} Z`;
      out.push(`<g id="cockpit-aircraft" data-x="${V.x.toFixed(2)}" transform="translate(${ax.toFixed(1)},${(ay - L * 0.06).toFixed(1)}) rotate(${(-V.theta).toFixed(2)})">` +
        `<path d="${sym}" fill="#f5f7fa" stroke="#0c1016" stroke-width="1.2"/></g>`);
    }
    // the tapes: calibrated airspeed (left) and height above the runway (right), with commands
    const tapeH = groundY - tapeTop;
    const kS = S.k_spd;
    const sp = S.speeds || {};
    tape({
      x: pad + fs * 0.2, y: tapeTop, w: tw, h: tapeH, fs, side: "speed",
      value: V ? Math.max(V.cas, 0) * kS : 0, span: S.spd_span, step: S.spd_step,
      title: `CAS ${S.spd_u}`,
      bugs: [["V1", sp.v1, PALETTE.v1], ["VR", sp.vr, PALETTE.vr], ["V2", sp.v2, PALETTE.reached]].map(([n, v, c]) => ({ name: n, v: fin(v) ? v * kS : null, colour: c })),
      cmd: V && fin(V.v_cmd) ? V.v_cmd * kS : null,
      trend: V && fin(V.trend10) ? V.trend10 * kS : null,
    });
    tape({
      x: W - pad - tw - fs * 0.2, y: tapeTop, w: tw, h: tapeH, fs, side: "height",
      value: hNow * kL, span: S.h_span, step: S.h_step,
      title: `H ${S.len_u}`,
      bugs: [{ name: "OBST", v: S.h_obs * kL, colour: PALETTE.obstacle }],
      cmd: V && fin(V.h_cmd) ? V.h_cmd * kL : null,
      trend: V && fin(V.climb) ? V.climb * 10 * kL : null,
    });
    // the annunciator row: the callout, the advisory, the time
    const A = V ? V.ann : { head: S.idle, sym: "", bg: "#3a414b", second: "" };
    const callout = V && V.callout ? `▶ ${V.callout}` : "";
    const time = V ? `t ${V.t.toFixed(1)} s` : "";
    const sideW = Math.max(...S.callouts.map((c) => width(`▶ ${c}`, fs, 700)), width("t 000.0 s", fs, 600)) + fs;
    const annL = pad + sideW, annR = W - pad - sideW;
    let aSize = fs * 1.45;
    const headText = `${A.head}  ${A.sym}`.trim();
    while (aSize > fs * 0.8 && Math.max(width(headText, aSize, 700), width(A.second, aSize * 0.6, 500)) + aSize > annR - annL) aSize -= 1;
    const aw = Math.min(annR - annL, Math.max(width(headText, aSize, 700), width(A.second, aSize * 0.6, 500)) + aSize * 1.2);
    const ax0 = (W - aw) / 2;
    out.push(`<g data-label="annunciator" id="cockpit-annunciator" data-outcome="${esc(A.outcome || "")}">`);
    rect(ax0, pad * 0.6, aw, annH - pad * 0.4, A.bg, 'rx="5"');
    out.push(`<text id="cockpit-annunciator-head" x="${W / 2}" y="${pad * 0.6 + aSize * 1.15}" font-size="${aSize}" font-weight="700" text-anchor="middle" fill="#fff">${esc(headText)}</text>`);
    if (A.second) out.push(`<text id="cockpit-annunciator-second" x="${W / 2}" y="${pad * 0.6 + aSize * 1.15 + aSize * 0.95}" font-size="${aSize * 0.6}" font-weight="500" text-anchor="middle" fill="#fff">${esc(A.second)}</text>`);
    out.push("</g>");
    if (callout) label("callout", pad, annH / 2, callout, fs, { weight: 700, colour: "#ffe082" });
    if (time) label("time", W - pad, annH / 2, time, fs * 0.9, { anchor: "end", weight: 600, colour: "#aab3bf" });
    if (V && V.coasting) label("coasting", W / 2, annH + fs * 0.9, S.coasting_text, fs * 0.85, { anchor: "middle", bg: "#ffb300", colour: "#000", weight: 700 });
    out.push("</svg>");
    root.innerHTML = out.join("");
    C.draws.push(performance.now());
    if (C.draws.length > 4000) C.draws.splice(0, 2000);
  };

  // a feed's change is drawn in the same task as the panel's (a mutation observer runs before
  // the page paints or answers anything else): the display and the panel show one moment
  new MutationObserver(() => {
    if (read()) draw();
  }).observe(document.body, { subtree: true, childList: true, attributes: true, attributeFilter: ["data-json"] });
  const loop = () => {
    if (place()) draw();
    requestAnimationFrame(loop);
  };
  read();
  requestAnimationFrame(loop);
})();
