// forcenav-report animate_run: the player. Reads the JSON blob #forcenav-data (see
// animate/data.rs), draws the world once into a background canvas, then each frame the
// path so far, the robot or arm and the force arrow; exposes window.forcenavAnimate.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("forcenav-data").textContent);
  function col(a) {
    var o = new Float64Array(a.length);
    for (var i = 0; i < a.length; i++) o[i] = (a[i] === null ? NaN : a[i]);
    return o;
  }
  var fr = D.frames;
  var T = col(fr.t), X = col(fr.x), Y = col(fr.y), FX = col(fr.fx), FY = col(fr.fy), PHI = col(fr.phi);
  var M = Uint8Array.from(fr.mode);
  var N = T.length;
  var ARM = D.arm, Q = ARM ? fr.q.map(col) : null;
  var T0 = T[0], T1 = T[N - 1];
  var C = {
    free: "rgb(31,119,180)", contact: "rgb(214,39,40)", obstacle: "rgb(170,170,170)",
    edge: "rgb(80,80,80)", ghost: "rgb(200,200,200)", force: "rgb(255,127,14)",
    arm: "rgb(64,64,80)", goal: "rgb(44,160,44)", grid: "rgb(236,236,236)",
    axis: "rgb(205,205,205)", outside: "rgb(243,243,243)", text: "rgb(60,60,60)"
  };
  var FONT = '12px system-ui, "DejaVu Sans", "Liberation Sans", Arial, sans-serif';
  var MAX_ARROW = 200; // px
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
  var N_PER_PX = niceUp(D.force_ref / 60); // N per CSS px of a force arrow

  var stage = document.getElementById("stage");
  var canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  var bg = document.createElement("canvas"), bctx = bg.getContext("2d");
  var slider = document.getElementById("slider"), playBtn = document.getElementById("play");
  var speedSel = document.getElementById("speed"), readout = document.getElementById("readout");
  slider.min = String(T0); slider.max = String(T1);

  var W = 1, H = 1, DPR = 1, S = 1, OX = 0, OY = 0, PAD = { l: 56, r: 14, t: 10, b: 34 };
  var legendBox = null;
  function sx(x) { return OX + x * S; }
  function sy(y) { return OY - y * S; }

  function layout() {
    var r = stage.getBoundingClientRect();
    DPR = window.devicePixelRatio || 1;
    W = Math.max(60, Math.round(r.width)); H = Math.max(60, Math.round(r.height));
    [canvas, bg].forEach(function (c) { c.width = Math.round(W * DPR); c.height = Math.round(H * DPR); });
    var v = D.view, pw = W - PAD.l - PAD.r, ph = H - PAD.t - PAD.b;
    S = Math.max(1e-9, Math.min(pw / (v.x1 - v.x0), ph / (v.y1 - v.y0)));
    OX = PAD.l + pw / 2 - S * (v.x0 + v.x1) / 2;
    OY = PAD.t + ph / 2 + S * (v.y0 + v.y1) / 2;
    drawStatic();
  }

  function plotClip(c) {
    c.beginPath(); c.rect(PAD.l, PAD.t, W - PAD.l - PAD.r, H - PAD.t - PAD.b); c.clip();
  }

  function legendItems() {
    var items = [
      ["line", C.free, "free motion (law 6)"],
      ["line", C.contact, "contact, sliding (law 10)"],
      ["line", C.ghost, "whole path"]
    ];
    if (D.obstacles.length) items.push(["fill", C.obstacle, "obstacle (true geometry)"]);
    if (D.events.length) items.push(["hit", C.contact, "hit x_h / exit x_e"]);
    items.push(["start", C.text, "start"], ["goal", C.goal, "goal x_D"]);
    if (ARM) items.push(["arm", C.arm, "arm (" + ARM.links.map(function (l) { return fmtNum(l, 3); }).join(", ") + " m)"]);
    items.push(["force", C.force, "force: 50 px = " + fmtNum(50 * N_PER_PX, 3) + " N (" + fmtNum(N_PER_PX, 3) + " N/px; dashed: clipped)"]);
    return items;
  }

  // The plot corner where the legend covers the fewest drawn points.
  function placeLegend(c, items) {
    c.font = FONT;
    var w = 0;
    items.forEach(function (it) { w = Math.max(w, c.measureText(it[2]).width); });
    var bw = w + 44, bh = items.length * 17 + 10, m = 8;
    var L = PAD.l + m, R = W - PAD.r - m - bw, Tp = PAD.t + m, B = H - PAD.b - m - bh;
    var corners = [[L, Tp], [R, Tp], [L, B], [R, B]];
    var pts = [];
    var step = Math.max(1, Math.floor(N / 2000));
    for (var i = 0; i < N; i += step) pts.push([sx(X[i]), sy(Y[i])]);
    D.obstacles.forEach(function (ob) { ob.forEach(function (o) {
      var st = Math.max(2, 2 * Math.floor(o.length / 400));
      for (var k = 0; k + 1 < o.length; k += st) pts.push([sx(o[k]), sy(o[k + 1])]);
    }); });
    pts.push([sx(D.start[0]), sy(D.start[1])], [sx(D.goal[0]), sy(D.goal[1])]);
    var best = 0, bestN = Infinity;
    corners.forEach(function (cn, k) {
      var n = 0;
      pts.forEach(function (p) { if (p[0] >= cn[0] && p[0] <= cn[0] + bw && p[1] >= cn[1] && p[1] <= cn[1] + bh) n++; });
      if (n < bestN) { bestN = n; best = k; }
    });
    return { x: corners[best][0], y: corners[best][1], w: bw, h: bh };
  }

  function drawMarker(c, kind, x, y, color) {
    c.save();
    c.lineWidth = 1.5; c.strokeStyle = color; c.fillStyle = color;
    if (kind === "start") {
      c.fillStyle = "#fff"; c.strokeStyle = C.text; c.lineWidth = 2;
      c.beginPath(); c.rect(x - 5, y - 5, 10, 10); c.fill(); c.stroke();
    } else if (kind === "goal") {
      c.lineWidth = 2;
      c.beginPath(); c.arc(x, y, 7, 0, 2 * Math.PI); c.stroke();
      c.beginPath(); c.moveTo(x - 10, y); c.lineTo(x + 10, y); c.moveTo(x, y - 10); c.lineTo(x, y + 10); c.stroke();
    } else if (kind === "hit") {
      c.beginPath(); c.arc(x, y, 3.5, 0, 2 * Math.PI); c.stroke();
    } else if (kind === "exit") {
      c.strokeStyle = C.free;
      c.beginPath(); c.rect(x - 3, y - 3, 6, 6); c.stroke();
    }
    c.restore();
  }

  function drawArrow(c, x, y, dx, dy, color, dashed) {
    var len = Math.hypot(dx, dy);
    if (!(len >= 1)) return;
    var ux = dx / len, uy = dy / len, h = Math.min(9, 0.45 * len + 3);
    c.save();
    c.strokeStyle = color; c.fillStyle = color; c.lineWidth = 2.5; c.lineCap = "round";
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

  function drawStatic() {
    var c = bctx;
    c.setTransform(DPR, 0, 0, DPR, 0, 0);
    c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
    c.save();
    plotClip(c);
    var R = D.workspace_radius;
    c.fillStyle = C.outside; c.fillRect(0, 0, W, H);
    c.fillStyle = "#fff";
    c.beginPath(); c.arc(sx(0), sy(0), Math.min(R * S, 1e7), 0, 2 * Math.PI); c.fill();
    // Grid.
    var xa = (PAD.l - OX) / S, xb = (W - PAD.r - OX) / S, ya = (OY - (H - PAD.b)) / S, yb = (OY - PAD.t) / S;
    var step = niceUp(Math.max(xb - xa, yb - ya) / 10);
    var gx = [], gy = [], v;
    for (v = Math.ceil(xa / step) * step; v <= xb; v += step) gx.push(v);
    for (v = Math.ceil(ya / step) * step; v <= yb; v += step) gy.push(v);
    c.lineWidth = 1;
    gx.forEach(function (x) { c.strokeStyle = Math.abs(x) < step / 2 ? C.axis : C.grid; c.beginPath(); c.moveTo(Math.round(sx(x)) + 0.5, PAD.t); c.lineTo(Math.round(sx(x)) + 0.5, H - PAD.b); c.stroke(); });
    gy.forEach(function (y) { c.strokeStyle = Math.abs(y) < step / 2 ? C.axis : C.grid; c.beginPath(); c.moveTo(PAD.l, Math.round(sy(y)) + 0.5); c.lineTo(W - PAD.r, Math.round(sy(y)) + 0.5); c.stroke(); });
    // Workspace boundary.
    c.strokeStyle = "rgb(127,127,127)"; c.setLineDash([6, 4]);
    c.beginPath(); c.arc(sx(0), sy(0), Math.min(R * S, 1e7), 0, 2 * Math.PI); c.stroke();
    c.setLineDash([]);
    // Obstacles (even-odd: holes stay open).
    D.obstacles.forEach(function (ob) {
      c.beginPath();
      ob.forEach(function (o) {
        for (var k = 0; k + 1 < o.length; k += 2) {
          if (k === 0) c.moveTo(sx(o[k]), sy(o[k + 1])); else c.lineTo(sx(o[k]), sy(o[k + 1]));
        }
        c.closePath();
      });
      c.fillStyle = C.obstacle; c.fill("evenodd");
      c.strokeStyle = C.edge; c.lineWidth = 1; c.stroke();
    });
    // The whole path, faint.
    c.strokeStyle = C.ghost; c.lineWidth = 1.2; c.lineJoin = "round";
    c.beginPath();
    var pen = false;
    for (var i = 0; i < N; i++) {
      if (!isFinite(X[i]) || !isFinite(Y[i])) { pen = false; continue; }
      if (pen) c.lineTo(sx(X[i]), sy(Y[i])); else c.moveTo(sx(X[i]), sy(Y[i]));
      pen = true;
    }
    c.stroke();
    // Hits, exits, start and goal.
    D.events.forEach(function (e) {
      drawMarker(c, "hit", sx(e.hit[0]), sy(e.hit[1]), C.contact);
      if (e.exit) drawMarker(c, "exit", sx(e.exit[0]), sy(e.exit[1]), C.free);
    });
    drawMarker(c, "start", sx(D.start[0]), sy(D.start[1]));
    drawMarker(c, "goal", sx(D.goal[0]), sy(D.goal[1]), C.goal);
    c.font = FONT; c.fillStyle = C.text; c.textBaseline = "middle";
    c.fillText("start", sx(D.start[0]) + 9, sy(D.start[1]) + 12);
    c.fillStyle = C.goal;
    c.fillText("goal", sx(D.goal[0]) + 11, sy(D.goal[1]) - 11);
    c.restore();
    // Frame, ticks and labels.
    c.strokeStyle = "rgb(150,150,150)"; c.lineWidth = 1;
    c.strokeRect(PAD.l + 0.5, PAD.t + 0.5, W - PAD.l - PAD.r - 1, H - PAD.t - PAD.b - 1);
    c.font = FONT; c.fillStyle = C.text;
    var dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    c.textAlign = "center"; c.textBaseline = "top";
    gx.forEach(function (x) { c.fillText(x.toFixed(dec), sx(x), H - PAD.b + 4); });
    c.fillText("x (m)", PAD.l + (W - PAD.l - PAD.r) / 2, H - PAD.b + 18);
    c.textAlign = "right"; c.textBaseline = "middle";
    gy.forEach(function (y) { c.fillText(y.toFixed(dec), PAD.l - 5, sy(y)); });
    c.save();
    c.translate(13, PAD.t + (H - PAD.t - PAD.b) / 2); c.rotate(-Math.PI / 2);
    c.textAlign = "center"; c.fillText("y (m)", 0, 0);
    c.restore();
    // Legend.
    var items = legendItems();
    var b = legendBox = placeLegend(c, items);
    c.save();
    c.fillStyle = "rgba(255,255,255,0.9)"; c.strokeStyle = "rgb(190,190,190)";
    c.fillRect(b.x, b.y, b.w, b.h); c.strokeRect(b.x + 0.5, b.y + 0.5, b.w - 1, b.h - 1);
    c.font = FONT; c.textAlign = "left"; c.textBaseline = "middle";
    items.forEach(function (it, k) {
      var y = b.y + 13 + 17 * k, x = b.x + 8;
      c.strokeStyle = it[1]; c.fillStyle = it[1]; c.lineWidth = 2.5;
      if (it[0] === "line") { c.beginPath(); c.moveTo(x, y); c.lineTo(x + 24, y); c.stroke(); }
      else if (it[0] === "fill") { c.fillRect(x + 2, y - 6, 20, 12); c.strokeStyle = C.edge; c.lineWidth = 1; c.strokeRect(x + 2.5, y - 5.5, 19, 11); }
      else if (it[0] === "hit") { drawMarker(c, "hit", x + 6, y, C.contact); drawMarker(c, "exit", x + 18, y, C.free); }
      else if (it[0] === "start") drawMarker(c, "start", x + 12, y);
      else if (it[0] === "goal") { c.save(); c.translate(x + 12, y); c.scale(0.6, 0.6); drawMarker(c, "goal", 0, 0, C.goal); c.restore(); }
      else if (it[0] === "arm") { c.lineWidth = 5; c.lineCap = "round"; c.beginPath(); c.moveTo(x + 2, y); c.lineTo(x + 22, y); c.stroke(); }
      else if (it[0] === "force") drawArrow(c, x, y, 24, 0, C.force, false);
      c.fillStyle = C.text;
      c.fillText(it[2], x + 32, y);
    });
    c.restore();
  }

  // Last frame with T[k] <= t.
  function frameAt(t) {
    if (!(t > T0)) return 0;
    var lo = 0, hi = N - 1;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (T[mid] <= t) lo = mid; else hi = mid; }
    return lo;
  }

  var cur = T0, playing = false, speed = 1, lastTs = null, dragging = false;

  function draw() {
    var k = frameAt(cur);
    var a = 0;
    if (k + 1 < N && T[k + 1] > T[k]) a = Math.min(1, Math.max(0, (cur - T[k]) / (T[k + 1] - T[k])));
    function lerp(A) { return a > 0 ? A[k] + a * (A[k + 1] - A[k]) : A[k]; }
    var px = lerp(X), py = lerp(Y), mode = M[k];
    var c = ctx;
    c.setTransform(1, 0, 0, 1, 0, 0);
    c.drawImage(bg, 0, 0);
    c.setTransform(DPR, 0, 0, DPR, 0, 0);
    c.save();
    plotClip(c);
    // The path so far, by mode (segment i-1 -> i in the mode of row i-1).
    c.lineWidth = 2.2; c.lineJoin = "round"; c.lineCap = "round";
    var segMode = M[0], have = false;
    c.beginPath();
    for (var i = 0; i <= k; i++) {
      if (i > 0 && M[i - 1] !== segMode) {
        c.strokeStyle = segMode ? C.contact : C.free; c.stroke(); c.beginPath();
        segMode = M[i - 1];
        if (have) c.moveTo(sx(X[i - 1]), sy(Y[i - 1]));
      }
      if (!isFinite(X[i]) || !isFinite(Y[i])) { have = false; continue; }
      if (have) c.lineTo(sx(X[i]), sy(Y[i])); else c.moveTo(sx(X[i]), sy(Y[i]));
      have = true;
    }
    if (M[k] !== segMode) {
      c.strokeStyle = segMode ? C.contact : C.free; c.stroke(); c.beginPath();
      segMode = M[k];
      if (have) c.moveTo(sx(X[k]), sy(Y[k]));
    }
    if (have && isFinite(px) && isFinite(py)) c.lineTo(sx(px), sy(py));
    c.strokeStyle = segMode ? C.contact : C.free; c.stroke();
    // The arm.
    var tipX = px, tipY = py;
    if (ARM) {
      var phi = 0, ox = 0, oy = 0, pts = [[sx(0), sy(0)]];
      for (var j = 0; j < ARM.links.length; j++) {
        phi += lerp(Q[j]);
        ox += ARM.links[j] * Math.cos(phi); oy += ARM.links[j] * Math.sin(phi);
        pts.push([sx(ox), sy(oy)]);
      }
      if (isFinite(ox) && isFinite(oy)) {
        c.strokeStyle = C.arm; c.lineCap = "round";
        c.lineWidth = Math.max(4, 2 * ARM.link_radius * S);
        c.globalAlpha = 0.85;
        c.beginPath(); c.moveTo(pts[0][0], pts[0][1]);
        for (j = 1; j < pts.length; j++) c.lineTo(pts[j][0], pts[j][1]);
        c.stroke();
        c.globalAlpha = 1;
        c.fillStyle = C.arm; c.fillRect(pts[0][0] - 9, pts[0][1] - 9, 18, 18);
        c.fillStyle = "#fff"; c.strokeStyle = C.arm; c.lineWidth = 1.5;
        for (j = 1; j < pts.length - 1; j++) { c.beginPath(); c.arc(pts[j][0], pts[j][1], 3.5, 0, 2 * Math.PI); c.fill(); c.stroke(); }
      }
    }
    // The measured force from the robot (tip).
    var fx = FX[k], fy = FY[k], fn = Math.hypot(fx, fy);
    if (isFinite(fn) && fn > 0 && isFinite(tipX) && isFinite(tipY)) {
      var dx = fx / N_PER_PX, dy = -fy / N_PER_PX, len = Math.hypot(dx, dy), clipped = len > MAX_ARROW;
      if (clipped) { dx *= MAX_ARROW / len; dy *= MAX_ARROW / len; }
      drawArrow(c, sx(tipX), sy(tipY), dx, dy, C.force, clipped);
    }
    // The robot (tip) in the colour of its mode.
    if (isFinite(tipX) && isFinite(tipY)) {
      c.fillStyle = mode ? C.contact : C.free; c.strokeStyle = "#fff"; c.lineWidth = 2;
      c.beginPath(); c.arc(sx(tipX), sy(tipY), ARM ? 6 : 7, 0, 2 * Math.PI); c.fill(); c.stroke();
    }
    c.restore();
    // Readout and slider.
    var m = mode ? "contact" : "free";
    readout.innerHTML = "";
    readout.appendChild(document.createTextNode("t = " + cur.toFixed(3).padStart(9) + " s   mode: "));
    var sp = document.createElement("span"); sp.className = "mode-" + m; sp.textContent = m.padEnd(7);
    readout.appendChild(sp);
    readout.appendChild(document.createTextNode("   \u2016f\u2016 = " + fmtNum(fn, 4) + " N   \u03c6 = " + fmtNum(PHI[k], 4) +
      "   frame " + (k + 1) + "/" + N + (N < D.rows ? " (of " + D.rows + " rows)" : "")));
    if (!dragging) slider.value = String(cur);
    document.body.setAttribute("data-t", String(cur));
  }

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

  playBtn.addEventListener("click", function () { if (playing) pause(); else play(); });
  speedSel.addEventListener("change", function () { setSpeed(speedSel.value); });
  slider.addEventListener("input", function () { dragging = true; seek(slider.value); dragging = false; });
  document.addEventListener("keydown", function (e) {
    if (e.key === " " && e.target === document.body) { e.preventDefault(); if (playing) pause(); else play(); }
  });
  window.addEventListener("resize", function () { layout(); draw(); });

  layout();
  setSpeed(speedSel.value);
  // URL hash: #autoplay (at 50x), speed=<x>, t=<s>.
  var auto = false;
  location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
    var p = kv.split("="), key = decodeURIComponent(p[0] || ""), val = decodeURIComponent(p[1] || "");
    if (key === "autoplay") { auto = true; setSpeed(50); }
    else if (key === "speed") setSpeed(val);
    else if (key === "t") cur = Math.min(T1, Math.max(T0, Number(val) || T0));
  });
  draw();
  window.forcenavAnimate = {
    play: play, pause: pause, seek: seek, frames: N, ready: true,
    t0: T0, t1: T1,
    time: function () { return cur; },
    playing: function () { return playing; },
    speed: setSpeed
  };
  document.body.setAttribute("data-frames", String(N));
  document.body.setAttribute("data-ready", "true");
  console.log("forcenav-animate ready");
  if (auto) play();
})();
