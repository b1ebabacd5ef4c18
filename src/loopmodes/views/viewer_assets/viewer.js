/* loopmodes offline viewer: a software z-buffer renderer on a 2D canvas (no WebGL, no
 * network), driven by the configurations embedded by loopmodes.viewer. */
(function () {
  "use strict";

  const DATA = JSON.parse(document.getElementById("loopmodes-data").textContent);
  const SS = 2; // supersampling per axis

  function bytes(b64) {
    const bin = atob(b64);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out.buffer;
  }

  // ----- the solid model, triangles in their body frames ------------------------------
  const parts = DATA.mesh.parts;
  let total = 0;
  for (const p of parts) {
    p.tri = new Uint32Array(bytes(p.faces));
    total += p.tri.length / 3;
  }
  const triBody = new Int32Array(total);
  const triPart = new Int32Array(total);
  const triLocal = new Float64Array(total * 9);
  const triNormal = new Float64Array(total * 3);
  const triColor = new Float64Array(total * 3);
  (function build() {
    let t = 0;
    parts.forEach(function (p, k) {
      const v = new Float32Array(bytes(p.vertices));
      for (let f = 0; f < p.tri.length; f += 3, t++) {
        triBody[t] = p.body;
        triPart[t] = k;
        for (let j = 0; j < 3; j++) {
          const i = p.tri[f + j];
          triLocal[9 * t + 3 * j] = v[3 * i];
          triLocal[9 * t + 3 * j + 1] = v[3 * i + 1];
          triLocal[9 * t + 3 * j + 2] = v[3 * i + 2];
        }
        const o = 9 * t;
        const ux = triLocal[o + 3] - triLocal[o], uy = triLocal[o + 4] - triLocal[o + 1];
        const uz = triLocal[o + 5] - triLocal[o + 2];
        const wx = triLocal[o + 6] - triLocal[o], wy = triLocal[o + 7] - triLocal[o + 1];
        const wz = triLocal[o + 8] - triLocal[o + 2];
        let nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx;
        const len = Math.hypot(nx, ny, nz) || 1;
        triNormal[3 * t] = nx / len;
        triNormal[3 * t + 1] = ny / len;
        triNormal[3 * t + 2] = nz / len;
        triColor[3 * t] = p.color[0];
        triColor[3 * t + 1] = p.color[1];
        triColor[3 * t + 2] = p.color[2];
      }
    });
  })();

  // ----- kinematics (standard D-H: Rz(theta) Tz(d) Tx(a) Rx(alpha)) ---------------------
  // Revolute joint i: theta_i = q_i; prismatic joint i: d_i = q_i, theta_i fixed.
  const dh = DATA.mechanism.dh;
  const joints = DATA.mechanism.joints;
  const closure = DATA.mechanism.closure;
  const nJoints = dh.a.length;
  function bodyPoses(q) {
    // poses[k] = [r00 r01 r02 r10 r11 r12 r20 r21 r22 tx ty tz] of frame k in frame 0
    const poses = [[1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]];
    for (let i = 0; i < nJoints; i++) {
      const rev = joints.revolute[i];
      const c = rev ? Math.cos(q[i]) : dh.cos_theta[i];
      const s = rev ? Math.sin(q[i]) : dh.sin_theta[i];
      const d = rev ? dh.d[i] : q[i];
      const p = dh.cos_alpha[i], r = dh.sin_alpha[i];
      const L = [c, -s * p, s * r, s, c * p, -c * r, 0, r, p, dh.a[i] * c, dh.a[i] * s, d];
      const P = poses[i];
      const R = [];
      for (let row = 0; row < 3; row++)
        for (let col = 0; col < 3; col++)
          R.push(P[3 * row] * L[col] + P[3 * row + 1] * L[3 + col] + P[3 * row + 2] * L[6 + col]);
      const tx = P[0] * L[9] + P[1] * L[10] + P[2] * L[11] + P[9];
      const ty = P[3] * L[9] + P[4] * L[10] + P[5] * L[11] + P[10];
      const tz = P[6] * L[9] + P[7] * L[10] + P[8] * L[11] + P[11];
      poses.push(R.concat([tx, ty, tz]));
    }
    return poses;
  }
  function loopResidual(q) {
    // spherical: |O_n - S|; rigid: the pose error of frame n against the base frame
    const P = bodyPoses(q)[nJoints];
    if (closure.type === "spherical") {
      const S = closure.center;
      return Math.hypot(P[9] - S[0], P[10] - S[1], P[11] - S[2]);
    }
    const L = DATA.mechanism.length_scale;
    let sum = P[9] * P[9] + P[10] * P[10] + P[11] * P[11];
    for (let k = 0; k < 9; k++) {
      const e = (P[k] - (k % 4 === 0 ? 1 : 0)) * L;
      sum += e * e;
    }
    return Math.sqrt(sum);
  }

  // ----- camera ---------------------------------------------------------------------------
  const view = { elev: DATA.view.elev, azim: DATA.view.azim, zoom: 1.0 };
  function basis() {
    const e = (view.elev * Math.PI) / 180, a = (view.azim * Math.PI) / 180;
    const toward = [Math.cos(e) * Math.cos(a), Math.cos(e) * Math.sin(a), Math.sin(e)];
    const right = [-Math.sin(a), Math.cos(a), 0];
    const up = [
      toward[1] * right[2] - toward[2] * right[1],
      toward[2] * right[0] - toward[0] * right[2],
      toward[0] * right[1] - toward[1] * right[0],
    ];
    return { right: right, up: up, toward: toward };
  }

  // ----- rendering ------------------------------------------------------------------------
  const canvas = document.getElementById("model");
  const ctx = canvas.getContext("2d");
  const W = canvas.width * SS, H = canvas.height * SS;
  const off = document.createElement("canvas");
  off.width = W;
  off.height = H;
  const offCtx = off.getContext("2d");
  const image = offCtx.createImageData(W, H);
  const depth = new Float64Array(W * H);
  const owner = new Int32Array(W * H);
  const shade = new Uint8ClampedArray(total * 3);
  const px = new Float64Array(3), py = new Float64Array(3), pz = new Float64Array(3);
  let renders = 0;

  function render(theta) {
    const B = basis();
    const poses = bodyPoses(theta);
    const fit = entries[state.path].view;
    const scale = fit.pixels_per_unit * view.zoom * SS;
    const T = fit.target;
    const cx = W / 2, cy = H / 2;
    const key = [
      B.toward[0] + 0.9 * B.up[0] - 0.6 * B.right[0],
      B.toward[1] + 0.9 * B.up[1] - 0.6 * B.right[1],
      B.toward[2] + 0.9 * B.up[2] - 0.6 * B.right[2],
    ];
    const kl = Math.hypot(key[0], key[1], key[2]);
    depth.fill(-Infinity);
    owner.fill(-1);
    for (let t = 0; t < total; t++) {
      const P = poses[triBody[t]];
      const n0 = triNormal[3 * t], n1 = triNormal[3 * t + 1], n2 = triNormal[3 * t + 2];
      const nx = P[0] * n0 + P[1] * n1 + P[2] * n2;
      const ny = P[3] * n0 + P[4] * n1 + P[5] * n2;
      const nz = P[6] * n0 + P[7] * n1 + P[8] * n2;
      const facing = nx * B.toward[0] + ny * B.toward[1] + nz * B.toward[2];
      if (facing <= 1e-9) continue;
      for (let j = 0; j < 3; j++) {
        const o = 9 * t + 3 * j;
        const x = triLocal[o], y = triLocal[o + 1], z = triLocal[o + 2];
        const wx = P[0] * x + P[1] * y + P[2] * z + P[9] - T[0];
        const wy = P[3] * x + P[4] * y + P[5] * z + P[10] - T[1];
        const wz = P[6] * x + P[7] * y + P[8] * z + P[11] - T[2];
        px[j] = cx + scale * (wx * B.right[0] + wy * B.right[1] + wz * B.right[2]);
        py[j] = cy - scale * (wx * B.up[0] + wy * B.up[1] + wz * B.up[2]);
        pz[j] = wx * B.toward[0] + wy * B.toward[1] + wz * B.toward[2];
      }
      const diffuse = Math.max(0, (nx * key[0] + ny * key[1] + nz * key[2]) / kl);
      const light = Math.min(1, 0.34 + 0.52 * diffuse + 0.22 * facing);
      shade[3 * t] = 255 * triColor[3 * t] * light;
      shade[3 * t + 1] = 255 * triColor[3 * t + 1] * light;
      shade[3 * t + 2] = 255 * triColor[3 * t + 2] * light;
      rasterize(t);
    }
    compose();
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    ctx.imageSmoothingEnabled = true;
    ctx.imageSmoothingQuality = "high";
    ctx.drawImage(off, 0, 0, canvas.width, canvas.height);
    drawOverlay(poses, B, scale / SS, T);
    renders++;
  }

  // joint numbers where the joints are drawn (and S), an axes triad of the base frame
  const overlay = { labels: [], triad: [] };
  function drawOverlay(poses, B, scale, T) {
    const cx = canvas.width / 2, cy = canvas.height / 2;
    function project(p) {
      const wx = p[0] - T[0], wy = p[1] - T[1], wz = p[2] - T[2];
      return [
        cx + scale * (wx * B.right[0] + wy * B.right[1] + wz * B.right[2]),
        cy - scale * (wx * B.up[0] + wy * B.up[1] + wz * B.up[2]),
      ];
    }
    const marks = [];
    const A = DATA.mechanism.joint_anchor || 0; // joint i drawn at O_{i-1} + A Z_{i-1}
    for (let i = 0; i < nJoints; i++) {
      const P = poses[i];
      marks.push({ label: String(i + 1), p: [P[9] + A * P[2], P[10] + A * P[5], P[11] + A * P[8]] });
    }
    if (closure.type === "spherical") marks.push({ label: "S", p: closure.center });
    const tol = 1e-6 * DATA.mechanism.length_scale;
    const groups = [];
    for (const m of marks) {
      const g = groups.find(function (x) {
        return Math.hypot(x.p[0] - m.p[0], x.p[1] - m.p[1], x.p[2] - m.p[2]) < tol;
      });
      if (g) g.label += "," + m.label;
      else groups.push({ label: m.label, p: m.p });
    }
    ctx.font = "bold 12px sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    overlay.labels = [];
    overlay.triad = [];
    for (const g of groups) {
      const xy = project(g.p);
      const tx = xy[0] + 15, ty = xy[1] - 16;
      ctx.strokeStyle = "#555";
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(xy[0], xy[1]);
      ctx.lineTo(tx, ty);
      ctx.stroke();
      const w = ctx.measureText(g.label).width + 8;
      ctx.fillStyle = "#fff";
      ctx.fillRect(tx - w / 2, ty - 8, w, 16);
      ctx.strokeRect(tx - w / 2, ty - 8, w, 16);
      ctx.fillStyle = "#111";
      ctx.fillText(g.label, tx, ty);
      overlay.labels.push({ text: g.label, x: tx, y: ty, joint: xy });
    }
    const origin = [42, canvas.height - 42];
    const colors = ["#d91a1a", "#1ab21a", "#1a33e6"];
    ["X", "Y", "Z"].forEach(function (name, k) {
      const e = [0, 0, 0];
      e[k] = 1;
      const dx = 28 * (e[0] * B.right[0] + e[1] * B.right[1] + e[2] * B.right[2]);
      const dy = -28 * (e[0] * B.up[0] + e[1] * B.up[1] + e[2] * B.up[2]);
      ctx.strokeStyle = colors[k];
      ctx.lineWidth = 3;
      ctx.beginPath();
      ctx.moveTo(origin[0], origin[1]);
      ctx.lineTo(origin[0] + dx, origin[1] + dy);
      ctx.stroke();
      const n = Math.hypot(dx, dy) || 1;
      overlay.triad.push({ axis: name, from: origin.slice(), to: [origin[0] + dx, origin[1] + dy] });
      ctx.fillStyle = colors[k];
      ctx.fillText(name, origin[0] + dx + (9 * dx) / n, origin[1] + dy + (9 * dy) / n);
    });
  }

  function rasterize(t) {
    const e1x = px[1] - px[0], e1y = py[1] - py[0], e1z = pz[1] - pz[0];
    const e2x = px[2] - px[0], e2y = py[2] - py[0], e2z = pz[2] - pz[0];
    const det = e1x * e2y - e2x * e1y;
    if (Math.abs(det) < 1e-12) return;
    const a = (e1z * e2y - e2z * e1y) / det;
    const b = (e2z * e1x - e1z * e2x) / det;
    const c = pz[0] - a * px[0] - b * py[0];
    const ymin = Math.min(py[0], py[1], py[2]), ymax = Math.max(py[0], py[1], py[2]);
    const r0 = Math.max(0, Math.ceil(ymin - 0.5)), r1 = Math.min(H, Math.ceil(ymax - 0.5));
    for (let r = r0; r < r1; r++) {
      const yc = r + 0.5;
      let lo = Infinity, hi = -Infinity;
      for (let i = 0; i < 3; i++) {
        const j = (i + 1) % 3;
        const ya = py[i], yb = py[j];
        if (ya === yb) continue;
        if (yc < Math.min(ya, yb) || yc > Math.max(ya, yb)) continue;
        const xs = px[i] + ((yc - ya) * (px[j] - px[i])) / (yb - ya);
        if (xs < lo) lo = xs;
        if (xs > hi) hi = xs;
      }
      if (!(lo <= hi)) continue;
      const c0 = Math.max(0, Math.ceil(lo - 0.5)), c1 = Math.min(W, Math.ceil(hi - 0.5));
      let z = a * (c0 + 0.5) + b * yc + c;
      for (let col = c0, k = r * W + c0; col < c1; col++, k++, z += a) {
        if (z > depth[k]) {
          depth[k] = z;
          owner[k] = t;
        }
      }
    }
  }

  function compose() {
    const d = image.data;
    for (let k = 0, q = 0; k < W * H; k++, q += 4) {
      const t = owner[k];
      if (t < 0) {
        d[q] = 255;
        d[q + 1] = 255;
        d[q + 2] = 255;
      } else {
        d[q] = shade[3 * t];
        d[q + 1] = shade[3 * t + 1];
        d[q + 2] = shade[3 * t + 2];
      }
      d[q + 3] = 255;
    }
    // outlines where the part changes
    for (let r = 0; r < H; r++) {
      for (let col = 0; col < W; col++) {
        const k = r * W + col;
        const me = owner[k] < 0 ? -1 : triPart[owner[k]];
        let edge = false;
        for (let s = 1; s <= SS && !edge; s++) {
          if (col + s < W) edge = (owner[k + s] < 0 ? -1 : triPart[owner[k + s]]) !== me;
          if (!edge && r + s < H)
            edge = (owner[k + s * W] < 0 ? -1 : triPart[owner[k + s * W]]) !== me;
        }
        if (edge) {
          const q = 4 * k;
          d[q] = 0.55 * d[q] + 14;
          d[q + 1] = 0.55 * d[q + 1] + 14;
          d[q + 2] = 0.55 * d[q + 2] + 16;
        }
      }
    }
    offCtx.putImageData(image, 0, 0);
  }

  // ----- the plot: joint 2 against joint 1 ----------------------------------------------
  const plot = document.getElementById("plot");
  const pctx = plot.getContext("2d");
  const margin = { left: 44, right: 10, top: 10, bottom: 32 };
  const PL = DATA.plot;
  function toPlot(u, v) {
    const w = plot.width - margin.left - margin.right;
    const h = plot.height - margin.top - margin.bottom;
    const fx = (u - PL.limits[0][0]) / (PL.limits[0][1] - PL.limits[0][0]);
    const fy = (v - PL.limits[1][0]) / (PL.limits[1][1] - PL.limits[1][0]);
    return [margin.left + fx * w, margin.top + (1 - fy) * h];
  }
  function wrapDeg(rad) {
    let d = ((rad * 180) / Math.PI) % 360;
    if (d > 180) d -= 360;
    if (d <= -180) d += 360;
    return d;
  }
  function shownValue(q, k) {
    return PL.revolute[k] ? wrapDeg(q) : q;
  }
  function strokeCurve(points, color, width) {
    pctx.strokeStyle = color;
    pctx.fillStyle = color;
    pctx.lineWidth = width;
    pctx.beginPath();
    let prev = null;
    const span = [PL.limits[0][1] - PL.limits[0][0], PL.limits[1][1] - PL.limits[1][0]];
    for (const p of points) {
      const q = toPlot(p[0], p[1]);
      if (prev === null || Math.abs(p[0] - prev[0]) > span[0] / 2 || Math.abs(p[1] - prev[1]) > span[1] / 2)
        pctx.moveTo(q[0], q[1]);
      else pctx.lineTo(q[0], q[1]);
      prev = p;
    }
    pctx.stroke();
    if (points.length === 1 || points.every(function (p) {
      return Math.abs(p[0] - points[0][0]) + Math.abs(p[1] - points[0][1]) < 1e-6;
    })) {
      const q = toPlot(points[0][0], points[0][1]);
      pctx.beginPath();
      pctx.arc(q[0], q[1], width + 2, 0, 2 * Math.PI);
      pctx.fill();
    }
  }
  // a curve held at +-180 deg in a revolute coordinate, drawn on the other edge too
  function seamCopies(points) {
    const out = [];
    for (let axis = 0; axis < 2; axis++) {
      if (!PL.revolute[axis] || !points.length) continue;
      if (points.every(function (p) { return Math.abs(Math.abs(p[axis]) - 180) < 1e-6; })) {
        out.push(points.map(function (p) {
          const q = p.slice();
          q[axis] = -q[axis];
          return q;
        }));
      }
    }
    return out;
  }
  function drawPlot(points, k) {
    pctx.clearRect(0, 0, plot.width, plot.height);
    pctx.fillStyle = "#fff";
    pctx.fillRect(0, 0, plot.width, plot.height);
    pctx.font = "11px sans-serif";
    pctx.lineWidth = 1;
    for (let axis = 0; axis < 2; axis++) {
      const lim = PL.limits[axis];
      const ticks = [];
      if (PL.revolute[axis]) for (let v = -180; v <= 180; v += 90) ticks.push(v);
      else for (let t = 0; t <= 4; t++) ticks.push(lim[0] + (t * (lim[1] - lim[0])) / 4);
      for (const v of ticks) {
        pctx.strokeStyle = "#e4e4e4";
        pctx.fillStyle = "#444";
        const text = PL.revolute[axis] ? String(v) : v.toPrecision(2);
        let a, b;
        if (axis === 0) {
          a = toPlot(v, PL.limits[1][0]);
          b = toPlot(v, PL.limits[1][1]);
          pctx.textAlign = "center";
          pctx.fillText(text, a[0], a[1] + 14);
        } else {
          a = toPlot(PL.limits[0][0], v);
          b = toPlot(PL.limits[0][1], v);
          pctx.textAlign = "right";
          pctx.fillText(text, a[0] - 4, a[1] + 4);
        }
        pctx.beginPath();
        pctx.moveTo(a[0], a[1]);
        pctx.lineTo(b[0], b[1]);
        pctx.stroke();
      }
    }
    pctx.fillStyle = "#444";
    pctx.textAlign = "center";
    pctx.fillText(PL.axes[0] + (PL.revolute[0] ? " (deg)" : ""), plot.width / 2, plot.height - 3);
    pctx.save();
    pctx.translate(11, plot.height / 2);
    pctx.rotate(-Math.PI / 2);
    pctx.fillText(PL.axes[1] + (PL.revolute[1] ? " (deg)" : ""), 0, 0);
    pctx.restore();
    for (const v of PL.vanishing) {
      const a = toPlot(v, PL.limits[1][0]), b = toPlot(v, PL.limits[1][1]);
      pctx.strokeStyle = "rgba(240,180,0,0.55)";
      pctx.lineWidth = 4;
      pctx.beginPath();
      pctx.moveTo(a[0], a[1]);
      pctx.lineTo(b[0], b[1]);
      pctx.stroke();
    }
    PL.modes.forEach(function (m) {
      strokeCurve(m.points, m.color, 2);
      for (const copy of seamCopies(m.points)) strokeCurve(copy, m.color, 2);
    });
    pctx.font = "bold 10px sans-serif";
    // transitions at one place share a marker ("1,3"); numbers stay inside the plot
    const marks = new Map();
    for (const t of PL.transitions) {
      const key = t.x.toFixed(4) + "," + t.y.toFixed(4);
      if (!marks.has(key)) marks.set(key, { x: t.x, y: t.y, ids: [] });
      marks.get(key).ids.push(t.id);
    }
    for (const mark of marks.values()) {
      const q = toPlot(mark.x, mark.y);
      pctx.strokeStyle = "#111";
      pctx.lineWidth = 1.3;
      pctx.beginPath();
      pctx.arc(q[0], q[1], 5, 0, 2 * Math.PI);
      pctx.stroke();
      pctx.fillStyle = "#111";
      const right = q[0] > plot.width - margin.right - 24;
      const top = q[1] < margin.top + 14;
      pctx.textAlign = right ? "right" : "left";
      pctx.fillText(mark.ids.join(","), q[0] + (right ? -7 : 6), q[1] + (top ? 15 : -6));
    }
    for (const c of PL.singular || []) {
      const q = toPlot(c.x, c.y);
      pctx.strokeStyle = "#111";
      pctx.lineWidth = 1.3;
      pctx.beginPath();
      pctx.moveTo(q[0], q[1] - 5);
      pctx.lineTo(q[0] + 5, q[1]);
      pctx.lineTo(q[0], q[1] + 5);
      pctx.lineTo(q[0] - 5, q[1]);
      pctx.closePath();
      pctx.stroke();
      pctx.fillStyle = "#111";
      pctx.textAlign = "left";
      pctx.fillText("s" + String(c.id), q[0] + 6, q[1] + 12);
    }
    if (points.length) strokeCurve(points, "rgba(20,20,20,0.85)", 3);
    const m = toPlot(k[0], k[1]);
    pctx.fillStyle = "#fff";
    pctx.strokeStyle = "#111";
    pctx.lineWidth = 2.5;
    pctx.beginPath();
    pctx.arc(m[0], m[1], 6, 0, 2 * Math.PI);
    pctx.fill();
    pctx.stroke();
  }

  // ----- user interface ---------------------------------------------------------------------
  const select = document.getElementById("path");
  const sliders = document.getElementById("sliders");
  const play = document.getElementById("play");
  const speed = document.getElementById("speed");
  const angles = document.getElementById("angles");
  const label = document.getElementById("label");
  const residualBox = document.getElementById("residual");
  const entries = DATA.paths;
  const groups = {};
  entries.forEach(function (p, i) {
    if (!groups[p.group]) {
      groups[p.group] = document.createElement("optgroup");
      groups[p.group].label = p.group;
      select.appendChild(groups[p.group]);
    }
    const opt = document.createElement("option");
    opt.value = String(i);
    opt.textContent = p.title;
    groups[p.group].appendChild(opt);
  });
  const legend = document.getElementById("legend");
  DATA.legend.forEach(function (e) {
    const item = document.createElement("span");
    const sw = document.createElement("span");
    sw.className = "swatch";
    sw.style.background = e.color;
    item.appendChild(sw);
    item.appendChild(document.createTextNode(e.label));
    legend.appendChild(item);
  });
  const state = { path: 0, frame: 0, cell: [0, 0], playing: false, last: 0, carry: 0, dir: 1, theta: null };
  let inputs = [];

  function valueText(k, q) {
    return joints.revolute[k] ? wrapDeg(q).toFixed(1) + "°" : q.toPrecision(4);
  }
  function segmentAt(path, k) {
    for (const s of path.segments) if (k >= s.start && k < s.stop) return s;
    return path.segments[path.segments.length - 1];
  }
  function buildSliders(entry) {
    sliders.innerHTML = "";
    inputs = [];
    const specs = [];
    if (entry.kind === "grid") {
      entry.drive.forEach(function (j, axis) {
        specs.push({ text: joints.symbols[j], max: entry.values[axis].length - 1, axis: axis });
      });
    } else {
      const drive = entry.drive.length ? joints.symbols[entry.drive[0]] + " driving" : "position";
      specs.push({ text: drive, max: entry.theta.length - 1, axis: -1 });
    }
    specs.forEach(function (spec, k) {
      const row = document.createElement("div");
      row.className = "slider-row";
      const lab = document.createElement("label");
      lab.id = "slider-label-" + k;
      lab.textContent = spec.text;
      const input = document.createElement("input");
      input.type = "range";
      input.min = "0";
      input.max = String(spec.max);
      input.step = "1";
      input.value = "0";
      input.id = k === 0 ? "slider" : "slider" + (k + 1);
      input.setAttribute("aria-label", spec.text);
      input.addEventListener("input", function () {
        if (entry.kind === "grid") {
          const cell = state.cell.slice();
          cell[k] = Number(input.value);
          setSliders(cell[0], cell[1]);
        } else setFrame(Number(input.value));
      });
      lab.htmlFor = input.id;
      row.appendChild(lab);
      row.appendChild(input);
      sliders.appendChild(row);
      inputs.push({ input: input, label: lab, spec: spec });
    });
  }
  function show() {
    const entry = entries[state.path];
    let theta, text, kind, points, index;
    if (entry.kind === "grid") {
      const cell = entry.theta[state.cell[0]][state.cell[1]];
      theta = cell || state.theta;
      const names = entry.drive.map(function (j, axis) {
        return joints.symbols[j] + " = " + valueText(j, entry.values[axis][state.cell[axis]]);
      });
      text = cell ? entry.title + ": " + names.join(", ") : "no closing configuration at " + names.join(", ");
      kind = cell ? "mode" : "missing";
      points = [];
      index = state.cell[0] * 1000 + state.cell[1];
      inputs.forEach(function (s, axis) {
        s.label.textContent = joints.symbols[entry.drive[axis]] + " " + valueText(entry.drive[axis], entry.values[axis][state.cell[axis]]);
      });
    } else {
      theta = entry.theta[state.frame];
      const seg = segmentAt(entry, state.frame);
      text = seg.label;
      kind = seg.kind;
      points = entry.theta.map(function (t) {
        return [shownValue(t[0], 0), shownValue(t[1], 1)];
      });
      index = state.frame;
      if (inputs.length && entry.drive.length) {
        const j = entry.drive[0];
        inputs[0].label.textContent = joints.symbols[j] + " " + valueText(j, theta[j]);
      }
    }
    state.theta = theta;
    render(theta);
    drawPlot(points, [shownValue(theta[0], 0), shownValue(theta[1], 1)]);
    angles.innerHTML = theta
      .map(function (v, i) {
        return joints.symbols[i] + " = " + valueText(i, v);
      })
      .join("<br>");
    label.textContent = text;
    label.className = "label " + kind;
    const res = loopResidual(theta);
    const where = entry.kind === "grid" ? "grid node" : "configuration " + (state.frame + 1) + "/" + entry.theta.length;
    residualBox.textContent =
      where + " · loop residual " + res.toExponential(1) + " (tolerance " +
      DATA.mechanism.tolerance.toExponential(0) + " × " + DATA.mechanism.length_scale.toPrecision(3) + ")";
    api.frame = index;
    api.cell = state.cell.slice();
    api.path = entry.name;
    api.kind = entry.kind;
    api.sliders = inputs.length;
    api.theta = theta.slice();
    api.residual = res;
    api.renders = renders;
    api.overlay = JSON.parse(JSON.stringify(overlay));
  }
  function firstCell(entry) {
    // the node nearest the middle that has a configuration
    const u = entry.values[0].length, v = entry.values[1].length;
    let best = null;
    for (let i = 0; i < u; i++)
      for (let j = 0; j < v; j++)
        if (entry.theta[i][j]) {
          const d = Math.abs(i - (u - 1) / 2) + Math.abs(j - (v - 1) / 2);
          if (best === null || d < best[0]) best = [d, i, j];
        }
    return best ? [best[1], best[2]] : [0, 0];
  }
  function selectPath(i) {
    state.path = i;
    state.frame = 0;
    state.dir = 1;
    select.value = String(i);
    const entry = entries[i];
    buildSliders(entry);
    if (entry.kind === "grid") {
      state.cell = firstCell(entry);
      state.theta = entry.theta[state.cell[0]][state.cell[1]];
      inputs.forEach(function (s, axis) {
        s.input.value = String(state.cell[axis]);
      });
    }
    show();
  }
  function setFrame(k) {
    const entry = entries[state.path];
    if (entry.kind === "grid") return setSliders(k, state.cell[1]);
    const n = entry.theta.length;
    state.frame = Math.max(0, Math.min(n - 1, k));
    inputs[0].input.value = String(state.frame);
    show();
  }
  function setSliders(i, j) {
    const entry = entries[state.path];
    if (entry.kind !== "grid") return setFrame(i);
    const u = entry.values[0].length, v = entry.values[1].length;
    state.cell = [Math.max(0, Math.min(u - 1, i)), Math.max(0, Math.min(v - 1, j))];
    inputs[0].input.value = String(state.cell[0]);
    inputs[1].input.value = String(state.cell[1]);
    show();
  }
  select.addEventListener("change", function () {
    selectPath(Number(select.value));
  });
  function advance(steps) {
    const entry = entries[state.path];
    if (entry.kind === "grid") {
      const u = entry.values[0].length;
      return setSliders((state.cell[0] + steps) % u, state.cell[1]);
    }
    const n = entry.theta.length;
    if (entry.closed) return setFrame((state.frame + steps) % (n - 1));
    // an open path goes forth and back
    let k = state.frame;
    for (let s = 0; s < steps; s++) {
      if (k + state.dir < 0 || k + state.dir > n - 1) state.dir = -state.dir;
      k += state.dir;
    }
    setFrame(k);
  }
  function tick(now) {
    if (!state.playing) return;
    const fps = 25 * Number(speed.value);
    state.carry += ((now - state.last) / 1000) * fps;
    state.last = now;
    const steps = Math.floor(state.carry);
    if (steps > 0) {
      state.carry -= steps;
      advance(steps);
    }
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    state.playing = on;
    play.textContent = on ? "❚❚ Pause" : "▶ Play";
    api.playing = on;
    if (on) {
      state.last = performance.now();
      state.carry = 0;
      requestAnimationFrame(tick);
    }
  }
  play.addEventListener("click", function () {
    setPlaying(!state.playing);
  });

  // orbit with the mouse, zoom with the wheel
  let drag = null;
  canvas.addEventListener("pointerdown", function (ev) {
    drag = { x: ev.clientX, y: ev.clientY, elev: view.elev, azim: view.azim };
    canvas.setPointerCapture(ev.pointerId);
  });
  canvas.addEventListener("pointermove", function (ev) {
    if (!drag) return;
    view.azim = drag.azim - (ev.clientX - drag.x) * 0.4;
    view.elev = Math.max(-89, Math.min(89, drag.elev + (ev.clientY - drag.y) * 0.4));
    show();
  });
  canvas.addEventListener("pointerup", function () {
    drag = null;
  });
  canvas.addEventListener(
    "wheel",
    function (ev) {
      ev.preventDefault();
      view.zoom = Math.max(0.3, Math.min(4, view.zoom * Math.exp(-ev.deltaY * 0.001)));
      show();
    },
    { passive: false }
  );
  document.getElementById("reset").addEventListener("click", function () {
    view.elev = DATA.view.elev;
    view.azim = DATA.view.azim;
    view.zoom = 1.0;
    show();
  });

  const api = {
    ready: false,
    frame: 0,
    path: "",
    residual: NaN,
    renders: 0,
    playing: false,
    paths: entries.map(function (p) {
      return p.name;
    }),
    kinds: entries.map(function (p) {
      return p.kind;
    }),
    setFrame: setFrame,
    setSliders: setSliders,
    selectPath: selectPath,
    setPlaying: setPlaying,
    loopResidual: loopResidual,
  };
  window.loopmodesViewer = api;
  selectPath(0);
  api.ready = true;
})();
