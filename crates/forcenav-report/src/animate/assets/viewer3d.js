// forcenav-report animate_run3: the 3-D viewer. Reads the JSON blob #forcenav-data (see
// animate/space.rs). Whenever the camera moves it draws, into a background canvas, a floor
// grid, the obstacles' faces that turn toward the eye far to near (painter's algorithm,
// Lambert shaded), the whole path faint and the markers; each frame then the path so far
// coloured by mode (pale and dashed where an obstacle hides it: a ray from the eye,
// sphere-traced through the solids' signed distance), the robot and the force arrow.
// Drag to orbit, wheel or pinch to zoom, double-click to reset; window.forcenavAnimate.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("forcenav-data").textContent);
  function col(a) {
    var o = new Float64Array(a.length);
    for (var i = 0; i < a.length; i++) o[i] = (a[i] === null ? NaN : a[i]);
    return o;
  }
  var fr = D.frames;
  var T = col(fr.t), X = col(fr.x), Y = col(fr.y), Z = col(fr.z);
  var FX = col(fr.fx), FY = col(fr.fy), FZ = col(fr.fz), PHI = col(fr.phi);
  var M = Uint8Array.from(fr.mode);
  var N = T.length, T0 = T[0], T1 = T[N - 1];
  var C = {
    free: "rgb(31,119,180)", contact: "rgb(214,39,40)", freePale: "rgb(150,190,218)",
    contactPale: "rgb(235,152,153)", ghost: "rgb(196,196,196)", force: "rgb(255,127,14)",
    goal: "rgb(44,160,44)", hit: "rgb(255,127,14)", exit: "rgb(148,103,189)",
    floor: "rgb(224,224,224)", triad: "rgb(90,90,90)", text: "rgb(60,60,60)"
  };
  var FACE_DARK = [112, 112, 122], FACE_LIGHT = [226, 226, 236];
  var FONT = '12px system-ui, "DejaVu Sans", "Liberation Sans", Arial, sans-serif';
  var DEG = Math.PI / 180, MAX_ARROW = 200;
  function niceUp(v) {
    if (!(v > 0) || !isFinite(v)) return 1;
    var e = Math.pow(10, Math.floor(Math.log10(v))), m = v / e;
    var n = m <= 1 + 1e-9 ? 1 : m <= 2 + 1e-9 ? 2 : m <= 5 + 1e-9 ? 5 : 10;
    return n * e;
  }
  function fmtNum(v, p) {
    if (!isFinite(v)) return "—";
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(p - 1);
    return Number(v.toPrecision(p)).toString();
  }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { return Math.sqrt(dot(a, a)); }
  function unit(a) { var n = norm(a); return n > 0 ? [a[0] / n, a[1] / n, a[2] / n] : [0, 0, 0]; }
  var N_PER_PX = niceUp(D.force_ref / 60);

  // --- the scene: bounds, solids (for occlusion), faces (for drawing), the path --------
  var LO = D.bounds.lo, HI = D.bounds.hi;
  var TARGET = [(LO[0] + HI[0]) / 2, (LO[1] + HI[1]) / 2, (LO[2] + HI[2]) / 2];
  var HALF = Math.max(1e-6, norm(sub(HI, LO)) / 2), SPAN = 2 * HALF, MARGIN = 0.01 * SPAN;
  function wrap(az) { return (((az % 360) + 540) % 360) - 180; }
  var HOME = { az: wrap(D.camera.azimuth), el: D.camera.elevation, dist: D.camera.distance_factor * HALF };
  var SOL = D.solids;
  var FACES = [];
  D.mesh.forEach(function (m) {
    for (var k = 0; k + 15 <= m.length; k += 15) FACES.push(m.slice(k, k + 15));
  });
  // The path drawn: at most 4000 frames, every switch and the last kept.
  var PATH = (function () {
    var stride = Math.max(1, Math.ceil(N / 4000)), out = [];
    for (var i = 0; i < N; i++) {
      var sw = (i > 0 && M[i] !== M[i - 1]) || (i + 1 < N && M[i] !== M[i + 1]);
      if (i % stride === 0 || sw || i === N - 1) out.push(i);
    }
    return out;
  })();
  function sdf(p) {
    var best = Infinity;
    for (var s = 0; s < SOL.length; s++) {
      var o = SOL[s], c = o.center, r = o.rotation, h = o.half;
      var dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
      var qx = Math.abs(r[0] * dx + r[3] * dy + r[6] * dz) - h[0];
      var qy = Math.abs(r[1] * dx + r[4] * dy + r[7] * dz) - h[1];
      var qz = Math.abs(r[2] * dx + r[5] * dy + r[8] * dz) - h[2];
      var ox = Math.max(qx, 0), oy = Math.max(qy, 0), oz = Math.max(qz, 0);
      var d = Math.sqrt(ox * ox + oy * oy + oz * oz) + Math.min(Math.max(qx, qy, qz), 0) - o.radius;
      if (d < best) best = d;
    }
    return best;
  }

  // --- the camera ----------------------------------------------------------------------
  var cam = { az: HOME.az, el: HOME.el, dist: HOME.dist }, E, R, U, F, L;
  function basis() {
    var ce = Math.cos(cam.el * DEG), se = Math.sin(cam.el * DEG);
    var ca = Math.cos(cam.az * DEG), sa = Math.sin(cam.az * DEG);
    E = [TARGET[0] + cam.dist * ce * ca, TARGET[1] + cam.dist * ce * sa, TARGET[2] + cam.dist * se];
    F = unit(sub(TARGET, E));
    R = cross(F, [0, 0, 1]);
    R = norm(R) > 1e-12 ? unit(R) : [1, 0, 0];
    U = cross(R, F);
    L = unit([-F[0] + 0.6 * U[0] - 0.4 * R[0], -F[1] + 0.6 * U[1] - 0.4 * R[1], -F[2] + 0.6 * U[2] - 0.4 * R[2]]);
  }
  function hidden(p) {
    var d = sub(p, E), len = norm(d);
    if (!(len > MARGIN)) return false;
    var dir = [d[0] / len, d[1] / len, d[2] / len], end = len - MARGIN, eps = 1e-6 * len, t = 0;
    for (var k = 0; k < 256; k++) {
      var s = sdf([E[0] + t * dir[0], E[1] + t * dir[1], E[2] + t * dir[2]]);
      if (s < eps) return t < end;
      t += s;
      if (t >= end) return false;
    }
    return false;
  }

  var stage = document.getElementById("stage");
  var canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  var bg = document.createElement("canvas"), bctx = bg.getContext("2d");
  var slider = document.getElementById("slider"), playBtn = document.getElementById("play");
  var speedSel = document.getElementById("speed"), readout = document.getElementById("readout");
  slider.min = String(T0); slider.max = String(T1);
  var W = 1, H = 1, DPR = 1, K = 1, CX = 0, CY = 0;
  // Image of a world point: [x px, y px, depth], null at or behind the eye.
  function proj(p) {
    var d = sub(p, E), depth = dot(d, F);
    if (!(depth > 1e-9 * cam.dist)) return null;
    return [CX + K * dot(d, R) / depth, CY - K * dot(d, U) / depth, depth];
  }
  function layout() {
    var r = stage.getBoundingClientRect();
    DPR = window.devicePixelRatio || 1;
    W = Math.max(60, Math.round(r.width)); H = Math.max(60, Math.round(r.height));
    [canvas, bg].forEach(function (c) { c.width = Math.round(W * DPR); c.height = Math.round(H * DPR); });
    // The scene's bounding ball fills 80 % of the shorter side from the home distance (the
    // floor's margin and the triad round it).
    var tanR = HALF / Math.sqrt(Math.max(1e-12, HOME.dist * HOME.dist - HALF * HALF));
    K = 0.4 * Math.min(W, H) / tanR;
    CX = W / 2; CY = H / 2;
    dirty = true;
  }

  // --- the background: floor, faces, whole path, markers, legend -------------------------
  var dirty = true, HID = new Uint8Array(PATH.length);
  function segs(c, idx, pick, style) {
    // Polylines through the frames idx, split where pick(i) changes; style(key) sets it.
    var key = null, pen = false;
    for (var n = 0; n < idx.length; n++) {
      var i = idx[n], q = proj([X[i], Y[i], Z[i]]), k = pick(n);
      if (!q) { pen = false; continue; }
      if (k !== key) {
        if (pen) { c.lineTo(q[0], q[1]); c.stroke(); }
        key = k; style(k); c.beginPath(); c.moveTo(q[0], q[1]); pen = true;
      } else if (pen) c.lineTo(q[0], q[1]);
      else { c.beginPath(); c.moveTo(q[0], q[1]); pen = true; }
    }
    if (pen) c.stroke();
    c.setLineDash([]);
  }
  function drawFloor(c) {
    var pad = 0.08 * SPAN, x0 = LO[0] - pad, x1 = HI[0] + pad, y0 = LO[1] - pad, y1 = HI[1] + pad, z0 = LO[2];
    var step = niceUp(Math.max(x1 - x0, y1 - y0) / 8), v;
    c.strokeStyle = C.floor; c.lineWidth = 1;
    function line(a, b) {
      var p = proj(a), q = proj(b);
      if (p && q) { c.beginPath(); c.moveTo(p[0], p[1]); c.lineTo(q[0], q[1]); c.stroke(); }
    }
    for (v = Math.ceil(x0 / step) * step; v <= x1; v += step) line([v, y0, z0], [v, y1, z0]);
    for (v = Math.ceil(y0 / step) * step; v <= y1; v += step) line([x0, v, z0], [x1, v, z0]);
    var edges = [[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]];
    for (var k = 0; k + 1 < edges.length; k++) line([edges[k][0], edges[k][1], z0], [edges[k + 1][0], edges[k + 1][1], z0]);
    // The triad at the floor's corner nearest the eye, x and y into the floor, z up.
    var best = null;
    [[x0, y0], [x1, y0], [x0, y1], [x1, y1]].forEach(function (q) {
      var d = norm(sub([q[0], q[1], z0], E));
      if (!best || d < best.d) best = { d: d, p: [q[0], q[1], z0] };
    });
    var o = best.p, len = 0.12 * SPAN;
    var sx = o[0] <= (x0 + x1) / 2 ? 1 : -1, sy = o[1] <= (y0 + y1) / 2 ? 1 : -1;
    [[[sx, 0, 0], (sx > 0 ? "+" : "\u2212") + "x"], [[0, sy, 0], (sy > 0 ? "+" : "\u2212") + "y"], [[0, 0, 1], "+z"]].forEach(function (a) {
      var p = proj(o), q = proj([o[0] + len * a[0][0], o[1] + len * a[0][1], o[2] + len * a[0][2]]);
      if (!p || !q) return;
      c.strokeStyle = C.triad; c.lineWidth = 2;
      c.beginPath(); c.moveTo(p[0], p[1]); c.lineTo(q[0], q[1]); c.stroke();
      // The label just beyond the axis's end, along it.
      var ux = q[0] - p[0], uy = q[1] - p[1], ul = Math.hypot(ux, uy) || 1;
      c.fillStyle = C.triad; c.font = FONT; c.textBaseline = "middle"; c.textAlign = "center";
      c.fillText(a[1], q[0] + 12 * ux / ul, q[1] + 12 * uy / ul);
      c.textAlign = "left";
    });
  }
  function drawFaces(c) {
    var list = [];
    for (var k = 0; k < FACES.length; k++) {
      var f = FACES[k];
      var m = [(f[0] + f[3] + f[6] + f[9]) / 4, (f[1] + f[4] + f[7] + f[10]) / 4, (f[2] + f[5] + f[8] + f[11]) / 4];
      var n = [f[12], f[13], f[14]];
      if (dot(n, sub(E, m)) <= 0) continue;
      var pts = [proj([f[0], f[1], f[2]]), proj([f[3], f[4], f[5]]), proj([f[6], f[7], f[8]]), proj([f[9], f[10], f[11]])];
      if (!pts[0] || !pts[1] || !pts[2] || !pts[3]) continue;
      var s = Math.max(0, dot(n, L));
      var rgb = FACE_DARK.map(function (a, j) { return Math.round(a + s * (FACE_LIGHT[j] - a)); });
      list.push({ d: dot(sub(m, E), F), pts: pts, color: "rgb(" + rgb.join(",") + ")" });
    }
    list.sort(function (a, b) { return b.d - a.d; });
    c.lineWidth = 1; c.lineJoin = "round";
    list.forEach(function (f) {
      c.beginPath();
      c.moveTo(f.pts[0][0], f.pts[0][1]);
      for (var j = 1; j < 4; j++) c.lineTo(f.pts[j][0], f.pts[j][1]);
      c.closePath();
      c.fillStyle = f.color; c.fill();
      c.strokeStyle = f.color; c.stroke();
    });
  }
  function drawMarker(c, kind, q, color) {
    if (!q) return;
    var x = q[0], y = q[1];
    c.save();
    c.lineWidth = 2; c.strokeStyle = color; c.fillStyle = color;
    if (kind === "start") { c.beginPath(); c.arc(x, y, 5, 0, 2 * Math.PI); c.fill(); }
    else if (kind === "goal") {
      c.beginPath(); c.arc(x, y, 7, 0, 2 * Math.PI); c.stroke();
      c.beginPath(); c.moveTo(x - 10, y); c.lineTo(x + 10, y); c.moveTo(x, y - 10); c.lineTo(x, y + 10); c.stroke();
    } else if (kind === "hit") {
      c.beginPath(); c.moveTo(x, y - 6); c.lineTo(x + 6, y + 4); c.lineTo(x - 6, y + 4); c.closePath(); c.fill();
    } else if (kind === "exit") { c.beginPath(); c.arc(x, y, 5, 0, 2 * Math.PI); c.stroke(); }
    c.restore();
  }
  function legendItems() {
    var items = [
      ["line", C.free, "free motion (law 6)"],
      ["line", C.contact, "contact, sliding (law 10)"],
      ["dash", C.freePale, "hidden by an obstacle"],
      ["line", C.ghost, "whole path"]
    ];
    if (FACES.length) items.push(["fill", "rgb(170,170,180)", "obstacle (true geometry)"]);
    if (D.events.length) items.push(["hit", C.hit, "hit x_h"], ["exit", C.exit, "exit x_e"]);
    items.push(["start", "#000", "start"], ["goal", C.goal, "goal x_D"]);
    items.push(["force", C.force, "force: 50 px = " + fmtNum(50 * N_PER_PX, 3) + " N across the view"]);
    return items;
  }
  function drawLegend(c) {
    var items = legendItems();
    c.font = FONT;
    var w = 0;
    items.forEach(function (it) { w = Math.max(w, c.measureText(it[2]).width); });
    var bx = 10, by = 10, bw = w + 44, bh = items.length * 17 + 10;
    c.fillStyle = "rgba(255,255,255,0.88)"; c.strokeStyle = "rgb(200,200,200)"; c.lineWidth = 1;
    c.fillRect(bx, by, bw, bh); c.strokeRect(bx + 0.5, by + 0.5, bw - 1, bh - 1);
    c.textAlign = "left"; c.textBaseline = "middle";
    items.forEach(function (it, k) {
      var y = by + 13 + 17 * k, x = bx + 8;
      c.strokeStyle = it[1]; c.fillStyle = it[1]; c.lineWidth = 2.5;
      if (it[0] === "line" || it[0] === "dash") {
        if (it[0] === "dash") c.setLineDash([5, 3]);
        c.beginPath(); c.moveTo(x, y); c.lineTo(x + 24, y); c.stroke(); c.setLineDash([]);
      } else if (it[0] === "fill") c.fillRect(x + 2, y - 6, 20, 12);
      else if (it[0] === "force") drawArrow(c, x, y, 24, 0, false);
      else drawMarker(c, it[0], [x + 12, y], it[1]);
      c.fillStyle = C.text;
      c.fillText(it[2], x + 32, y);
    });
    c.fillStyle = C.text; c.textBaseline = "bottom";
    c.fillText("drag: orbit \u00b7 wheel or pinch: zoom \u00b7 double-click: reset", 10, H - 8);
  }
  function drawStatic() {
    var c = bctx;
    c.setTransform(DPR, 0, 0, DPR, 0, 0);
    c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
    drawFloor(c);
    drawFaces(c);
    for (var n = 0; n < PATH.length; n++) { var i = PATH[n]; HID[n] = hidden([X[i], Y[i], Z[i]]) ? 1 : 0; }
    c.lineWidth = 1.2; c.lineJoin = "round";
    segs(c, PATH, function (n) { return HID[n]; }, function (h) {
      c.strokeStyle = C.ghost; c.setLineDash(h ? [3, 3] : []);
    });
    D.events.forEach(function (e) {
      drawMarker(c, "hit", proj(e.hit), C.hit);
      if (e.exit) drawMarker(c, "exit", proj(e.exit), C.exit);
    });
    drawMarker(c, "start", proj(D.start), "#000");
    drawMarker(c, "goal", proj(D.goal), C.goal);
    drawLegend(c);
    dirty = false;
  }
  function drawArrow(c, x, y, dx, dy, dashed) {
    var len = Math.hypot(dx, dy);
    if (!(len >= 1)) return;
    var ux = dx / len, uy = dy / len, h = Math.min(9, 0.45 * len + 3);
    c.save();
    c.strokeStyle = C.force; c.fillStyle = C.force; c.lineWidth = 2.5; c.lineCap = "round";
    if (dashed) c.setLineDash([6, 4]);
    c.beginPath(); c.moveTo(x, y); c.lineTo(x + dx - ux * h * 0.8, y + dy - uy * h * 0.8); c.stroke();
    c.setLineDash([]);
    c.beginPath();
    c.moveTo(x + dx, y + dy);
    c.lineTo(x + dx - ux * h - uy * h * 0.5, y + dy - uy * h + ux * h * 0.5);
    c.lineTo(x + dx - ux * h + uy * h * 0.5, y + dy - uy * h - ux * h * 0.5);
    c.closePath(); c.fill();
    c.restore();
  }

  // --- one frame -------------------------------------------------------------------------
  function frameAt(t) {
    if (!(t > T0)) return 0;
    var lo = 0, hi = N - 1;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (T[mid] <= t) lo = mid; else hi = mid; }
    return lo;
  }
  var cur = T0, playing = false, speed = 1, lastTs = null, dragging = false;
  function draw() {
    if (dirty) drawStatic();
    var k = frameAt(cur), a = 0;
    if (k + 1 < N && T[k + 1] > T[k]) a = Math.min(1, Math.max(0, (cur - T[k]) / (T[k + 1] - T[k])));
    function lerp(A) { return a > 0 ? A[k] + a * (A[k + 1] - A[k]) : A[k]; }
    var p = [lerp(X), lerp(Y), lerp(Z)], mode = M[k];
    var c = ctx;
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.drawImage(bg, 0, 0);
    c.setTransform(DPR, 0, 0, DPR, 0, 0);
    // The path so far: the drawn frames up to k, by mode and visibility, then to the robot.
    var upto = 0;
    while (upto < PATH.length && PATH[upto] <= k) upto++;
    c.lineWidth = 2.4; c.lineJoin = "round"; c.lineCap = "round";
    var idx = PATH.slice(0, upto);
    segs(c, idx, function (n) { return 2 * M[idx[n]] + HID[n]; }, function (key) {
      var contact = key >= 2, hid = key % 2 === 1;
      c.strokeStyle = hid ? (contact ? C.contactPale : C.freePale) : (contact ? C.contact : C.free);
      c.setLineDash(hid ? [5, 4] : []);
    });
    var robotHidden = hidden(p), q = proj(p);
    if (upto > 0 && q) {
      var last = PATH[upto - 1], lq = proj([X[last], Y[last], Z[last]]);
      if (lq) {
        c.strokeStyle = mode ? C.contact : C.free; c.setLineDash(robotHidden ? [5, 4] : []);
        c.beginPath(); c.moveTo(lq[0], lq[1]); c.lineTo(q[0], q[1]); c.stroke(); c.setLineDash([]);
      }
    }
    // The measured force from the robot, foreshortened, on a fixed px scale.
    var f = [FX[k], FY[k], FZ[k]], fn = norm(f);
    if (q && isFinite(fn) && fn > 0) {
      var eps = 0.01 * SPAN, u = unit(f), q2 = proj([p[0] + eps * u[0], p[1] + eps * u[1], p[2] + eps * u[2]]);
      if (q2) {
        var full = K * eps / q[2], dx = q2[0] - q[0], dy = q2[1] - q[1], l2 = Math.hypot(dx, dy);
        var len = (fn / N_PER_PX) * Math.min(1, l2 / full), clipped = len > MAX_ARROW;
        if (l2 > 0) drawArrow(c, q[0], q[1], dx / l2 * Math.min(len, MAX_ARROW), dy / l2 * Math.min(len, MAX_ARROW), clipped);
      }
    }
    if (q) {
      c.globalAlpha = robotHidden ? 0.45 : 1;
      c.fillStyle = mode ? C.contact : C.free; c.strokeStyle = "#fff"; c.lineWidth = 2;
      c.beginPath(); c.arc(q[0], q[1], 7, 0, 2 * Math.PI); c.fill(); c.stroke();
      c.globalAlpha = 1;
    }
    var m = mode ? "contact" : "free";
    readout.innerHTML = "";
    readout.appendChild(document.createTextNode("t = " + cur.toFixed(3).padStart(9) + " s   mode: "));
    var sp = document.createElement("span"); sp.className = "mode-" + m; sp.textContent = m.padEnd(7);
    readout.appendChild(sp);
    readout.appendChild(document.createTextNode("   \u2016f\u2016 = " + fmtNum(fn, 4) + " N   \u03c6 = " + fmtNum(PHI[k], 4) +
      "   frame " + (k + 1) + "/" + N + (N < D.rows ? " (of " + D.rows + " rows)" : "") +
      "   view: azimuth " + cam.az.toFixed(0) + "\u00b0, elevation " + cam.el.toFixed(0) + "\u00b0" +
      (robotHidden ? "   (robot hidden by an obstacle)" : "")));
    if (!dragging) slider.value = String(cur);
    document.body.setAttribute("data-t", String(cur));
    document.body.setAttribute("data-view", cam.az.toFixed(3) + " " + cam.el.toFixed(3) + " " + cam.dist.toPrecision(6));
  }

  // --- time --------------------------------------------------------------------------------
  function setPlaying(p) {
    playing = p;
    playBtn.textContent = p ? "Pause" : "Play";
    document.body.setAttribute("data-playing", String(p));
  }
  function tick(ts) {
    if (!playing) { lastTs = null; return; }
    if (lastTs !== null) {
      var dt = Math.min(0.25, Math.max(0, (ts - lastTs) / 1000));
      cur = Math.min(T1, cur + dt * speed);
    }
    lastTs = ts;
    draw();
    if (cur >= T1) { setPlaying(false); lastTs = null; return; }
    window.requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    if (cur >= T1) cur = T0;
    setPlaying(true); lastTs = null;
    window.requestAnimationFrame(tick);
  }
  function pause() { setPlaying(false); lastTs = null; draw(); }
  function seek(t) {
    t = Number(t);
    cur = isFinite(t) ? Math.min(T1, Math.max(T0, t)) : T0;
    draw();
    return cur;
  }
  function setSpeed(x) {
    x = Number(x);
    if (isFinite(x) && x > 0) {
      speed = x;
      var opt = Array.prototype.find.call(speedSel.options, function (o) { return Number(o.value) === x; });
      if (opt) speedSel.value = opt.value;
    }
    return speed;
  }

  // --- the view: orbit, zoom, presets --------------------------------------------------------
  var PRESETS = { "3d": [HOME.az, HOME.el], top: [-90, 89.9], front: [-90, 0], side: [0, 0] };
  function view() { return { azimuth: cam.az, elevation: cam.el, distance: cam.dist }; }
  function setView(az, el, dist) {
    if (isFinite(Number(az))) cam.az = wrap(Number(az));
    if (isFinite(Number(el))) cam.el = Math.max(-89.9, Math.min(89.9, Number(el)));
    if (isFinite(Number(dist))) cam.dist = Math.max(1.2 * HALF, Math.min(30 * HALF, Number(dist)));
    basis(); dirty = true; draw();
    Object.keys(PRESETS).forEach(function (k) {
      var b = document.getElementById("view-" + k);
      if (b) b.className = Math.abs(PRESETS[k][0] - cam.az) < 1e-9 && Math.abs(PRESETS[k][1] - cam.el) < 1e-9 ? "on" : "";
    });
    return view();
  }
  Object.keys(PRESETS).forEach(function (k) {
    document.getElementById("view-" + k).addEventListener("click", function () {
      setView(PRESETS[k][0], PRESETS[k][1], HOME.dist);
    });
  });
  var pointers = {};
  function spread() {
    var ids = Object.keys(pointers);
    if (ids.length < 2) return 0;
    var a = pointers[ids[0]], b = pointers[ids[1]];
    return Math.hypot(a.x - b.x, a.y - b.y);
  }
  canvas.addEventListener("pointerdown", function (e) {
    if (e.pointerType === "mouse" && e.button !== 0) return;
    pointers[e.pointerId] = { x: e.clientX, y: e.clientY };
    try { canvas.setPointerCapture(e.pointerId); } catch (err) { /* a synthetic pointer */ }
    canvas.classList.add("dragging");
    e.preventDefault();
  });
  canvas.addEventListener("pointermove", function (e) {
    var p = pointers[e.pointerId];
    if (!p) return;
    var n = Object.keys(pointers).length;
    if (n === 1) {
      var dx = e.clientX - p.x, dy = e.clientY - p.y;
      p.x = e.clientX; p.y = e.clientY;
      if (dx || dy) setView(cam.az - 0.4 * dx, cam.el + 0.4 * dy, cam.dist);
    } else {
      var before = spread();
      p.x = e.clientX; p.y = e.clientY;
      var after = spread();
      if (before > 0 && after > 0) setView(cam.az, cam.el, cam.dist * before / after);
    }
    e.preventDefault();
  });
  function release(e) {
    delete pointers[e.pointerId];
    if (!Object.keys(pointers).length) canvas.classList.remove("dragging");
  }
  canvas.addEventListener("pointerup", release);
  canvas.addEventListener("pointercancel", release);
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    var unitPx = e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1;
    setView(cam.az, cam.el, cam.dist * Math.exp(0.0015 * e.deltaY * unitPx));
  }, { passive: false });
  canvas.addEventListener("dblclick", function () { setView(HOME.az, HOME.el, HOME.dist); });

  playBtn.addEventListener("click", function () { if (playing) pause(); else play(); });
  speedSel.addEventListener("change", function () { setSpeed(speedSel.value); });
  slider.addEventListener("input", function () { dragging = true; seek(slider.value); dragging = false; });
  document.addEventListener("keydown", function (e) {
    if (e.key === " " && e.target === document.body) { e.preventDefault(); if (playing) pause(); else play(); }
  });
  window.addEventListener("resize", function () { layout(); draw(); });

  basis();
  layout();
  setSpeed(speedSel.value);
  // URL hash: #autoplay (at 50x), speed=<x>, t=<s>, view=top|front|side|3d, az=, el= (degrees).
  var auto = false, hashView = null;
  location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
    var p = kv.split("="), key = decodeURIComponent(p[0] || ""), val = decodeURIComponent(p[1] || "");
    if (key === "autoplay") { auto = true; setSpeed(50); }
    else if (key === "speed") setSpeed(val);
    else if (key === "t") cur = Math.min(T1, Math.max(T0, Number(val) || T0));
    else if (key === "view" && PRESETS[val]) hashView = PRESETS[val];
    else if (key === "az") hashView = [Number(val), (hashView || [0, cam.el])[1]];
    else if (key === "el") hashView = [(hashView || [cam.az, 0])[0], Number(val)];
  });
  if (hashView) setView(hashView[0], hashView[1], HOME.dist); else setView(HOME.az, HOME.el, HOME.dist);
  window.forcenavAnimate = {
    play: play, pause: pause, seek: seek, frames: N, ready: true,
    t0: T0, t1: T1,
    time: function () { return cur; },
    playing: function () { return playing; },
    speed: setSpeed,
    dim: 3, view: view, setView: setView
  };
  document.body.setAttribute("data-frames", String(N));
  document.body.setAttribute("data-ready", "true");
  console.log("forcenav-animate ready");
  if (auto) play();
})();
