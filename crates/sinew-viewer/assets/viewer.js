// Sinew report viewer: a small WebGL renderer for the scenes embedded in
// this page (bodies, markers, muscles, ground reactions), the time-series
// charts beside it with a shared time cursor, links to frames
// (#view=<scene>&t=<seconds>) and sortable tables. No dependencies.
(function () {
  "use strict";
  var dataEl = document.getElementById("sw-data");
  var SCENES = dataEl ? JSON.parse(dataEl.textContent) : [];
  var api = { ready: false, drawn: 0 };
  window.sinew = api;

  // ---------------------------------------------------------------- decoding
  function bytes(b64) {
    var s = atob(b64 || ""), n = s.length, out = new Uint8Array(n);
    for (var i = 0; i < n; i++) out[i] = s.charCodeAt(i);
    return out;
  }
  function f32(b64) { var b = bytes(b64); return new Float32Array(b.buffer, 0, b.length >> 2); }
  function i16(b64) { var b = bytes(b64); return new Int16Array(b.buffer, 0, b.length >> 1); }
  function u16(b64) { var b = bytes(b64); return new Uint16Array(b.buffer, 0, b.length >> 1); }
  function u32(b64) { var b = bytes(b64); return new Uint32Array(b.buffer, 0, b.length >> 2); }
  // Quantised positions -> Float32Array (NaN where missing).
  function positions(b64, q) {
    var c = i16(b64), out = new Float32Array(c.length);
    for (var i = 0; i < c.length; i++) {
      var k = i % 3;
      out[i] = c[i] === -32768 ? NaN : q.lo[k] + q.step[k] * (c[i] + 32767);
    }
    return out;
  }
  function decodeScene(s) {
    if (s.decoded) return s;
    s.times = f32(s.t);
    s.bodies.forEach(function (b) {
      b.P = positions(b.pos, s.quant);
      var r = i16(b.rot); b.R = new Float32Array(r.length);
      for (var i = 0; i < r.length; i++) b.R[i] = r[i] / 32767;
    });
    s.markers.forEach(function (m) { m.P = positions(m.p, s.quant); m.k = m.names.length; });
    s.muscles.forEach(function (m) {
      m.N = bytes(m.n); m.P = positions(m.p, s.quant); m.A = bytes(m.a);
      m.off = new Uint32Array(m.N.length + 1);
      for (var i = 0; i < m.N.length; i++) m.off[i + 1] = m.off[i] + m.N[i];
    });
    s.forces.forEach(function (f) { f.F = f32(f.f); f.P = positions(f.p, s.quant); });
    s.curves.forEach(function (c) { c.series.forEach(function (x) { x.V = f32(x.v); }); });
    s.decoded = true;
    return s;
  }

  // ----------------------------------------------------------------- matrices
  function ident() { var m = new Float32Array(16); m[0] = m[5] = m[10] = m[15] = 1; return m; }
  function mul(a, b) {
    var o = new Float32Array(16);
    for (var c = 0; c < 4; c++) for (var r = 0; r < 4; r++) {
      o[c * 4 + r] = a[r] * b[c * 4] + a[4 + r] * b[c * 4 + 1] + a[8 + r] * b[c * 4 + 2] + a[12 + r] * b[c * 4 + 3];
    }
    return o;
  }
  function perspective(fovy, aspect, near, far) {
    var f = 1 / Math.tan(fovy / 2), m = new Float32Array(16);
    m[0] = f / aspect; m[5] = f; m[10] = (far + near) / (near - far); m[11] = -1; m[14] = 2 * far * near / (near - far);
    return m;
  }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { var l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function lookAt(eye, at, up) {
    var z = norm(sub(eye, at)), x = norm(cross(up, z)), y = cross(z, x), m = ident();
    m[0] = x[0]; m[4] = x[1]; m[8] = x[2];
    m[1] = y[0]; m[5] = y[1]; m[9] = y[2];
    m[2] = z[0]; m[6] = z[1]; m[10] = z[2];
    m[12] = -dot(x, eye); m[13] = -dot(y, eye); m[14] = -dot(z, eye);
    return m;
  }
  function poseMatrix(q, p) { // q = (x, y, z, w)
    var x = q[0], y = q[1], z = q[2], w = q[3], m = ident();
    m[0] = 1 - 2 * (y * y + z * z); m[1] = 2 * (x * y + z * w); m[2] = 2 * (x * z - y * w);
    m[4] = 2 * (x * y - z * w); m[5] = 1 - 2 * (x * x + z * z); m[6] = 2 * (y * z + x * w);
    m[8] = 2 * (x * z + y * w); m[9] = 2 * (y * z - x * w); m[10] = 1 - 2 * (x * x + y * y);
    m[12] = p[0]; m[13] = p[1]; m[14] = p[2];
    return m;
  }
  function sphereMatrix(c, r) { var m = ident(); m[0] = m[5] = m[10] = r; m[12] = c[0]; m[13] = c[1]; m[14] = c[2]; return m; }
  // Unit cylinder (z from 0 to 1, radius 1) onto the bar a -> b of radius r.
  function barMatrix(a, b, r) {
    var d = sub(b, a), len = Math.hypot(d[0], d[1], d[2]);
    if (!(len > 1e-9)) return null;
    var z = [d[0] / len, d[1] / len, d[2] / len];
    var t = Math.abs(z[1]) < 0.9 ? [0, 1, 0] : [1, 0, 0];
    var x = norm(cross(t, z)), y = cross(z, x), m = ident();
    m[0] = x[0] * r; m[1] = x[1] * r; m[2] = x[2] * r;
    m[4] = y[0] * r; m[5] = y[1] * r; m[6] = y[2] * r;
    m[8] = d[0]; m[9] = d[1]; m[10] = d[2];
    m[12] = a[0]; m[13] = a[1]; m[14] = a[2];
    return m;
  }

  // -------------------------------------------------------------------- WebGL
  var canvas = document.getElementById("sw-canvas");
  var gl = null, prog = null, loc = {}, prims = {}, elemUint = null;
  function initGL() {
    if (!canvas) return false;
    try { gl = canvas.getContext("webgl", { antialias: true }) || canvas.getContext("experimental-webgl"); } catch (e) { gl = null; }
    if (!gl) return false;
    elemUint = gl.getExtension("OES_element_index_uint");
    var vs = "attribute vec3 aPos; attribute vec3 aNor; uniform mat4 uM; uniform mat4 uVP;" +
      "varying vec3 vN; void main(){ vN = mat3(uM) * aNor; gl_Position = uVP * uM * vec4(aPos, 1.0); }";
    var fs = "precision mediump float; varying vec3 vN; uniform vec3 uCol; uniform float uLit;" +
      "void main(){ vec3 n = normalize(vN + vec3(1e-6)); float d = abs(dot(n, normalize(vec3(0.35, 0.8, 0.5))));" +
      "float e = abs(dot(n, normalize(vec3(-0.6, 0.2, -0.4)))); float l = mix(1.0, 0.32 + 0.58 * d + 0.18 * e, uLit);" +
      "gl_FragColor = vec4(uCol * l, 1.0); }";
    function sh(type, src) {
      var s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    }
    prog = gl.createProgram();
    gl.attachShader(prog, sh(gl.VERTEX_SHADER, vs)); gl.attachShader(prog, sh(gl.FRAGMENT_SHADER, fs));
    gl.linkProgram(prog); gl.useProgram(prog);
    ["aPos", "aNor"].forEach(function (a) { loc[a] = gl.getAttribLocation(prog, a); });
    ["uM", "uVP", "uCol", "uLit"].forEach(function (u) { loc[u] = gl.getUniformLocation(prog, u); });
    gl.enable(gl.DEPTH_TEST);
    prims.sphere = upload(sphereGeom(14, 10));
    prims.cyl = upload(cylGeom(14));
    prims.cone = upload(coneGeom(14));
    prims.lines = { pos: gl.createBuffer(), nor: gl.createBuffer() };
    return true;
  }
  function upload(g) {
    var o = { pos: gl.createBuffer(), nor: gl.createBuffer(), idx: gl.createBuffer(), count: g.idx.length };
    gl.bindBuffer(gl.ARRAY_BUFFER, o.pos); gl.bufferData(gl.ARRAY_BUFFER, g.pos, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, o.nor); gl.bufferData(gl.ARRAY_BUFFER, g.nor, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, o.idx); gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, g.idx, gl.STATIC_DRAW);
    o.type = g.idx instanceof Uint32Array ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT;
    return o;
  }
  function sphereGeom(nu, nv) {
    var pos = [], idx = [];
    for (var j = 0; j <= nv; j++) for (var i = 0; i <= nu; i++) {
      var th = Math.PI * j / nv, ph = 2 * Math.PI * i / nu;
      pos.push(Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph));
    }
    for (j = 0; j < nv; j++) for (i = 0; i < nu; i++) {
      var a = j * (nu + 1) + i, b = a + nu + 1;
      idx.push(a, b, a + 1, a + 1, b, b + 1);
    }
    var p = new Float32Array(pos);
    return { pos: p, nor: p, idx: new Uint16Array(idx) };
  }
  function cylGeom(n) {
    var pos = [], nor = [], idx = [];
    for (var i = 0; i <= n; i++) {
      var a = 2 * Math.PI * i / n, c = Math.cos(a), s = Math.sin(a);
      pos.push(c, s, 0, c, s, 1); nor.push(c, s, 0, c, s, 0);
    }
    for (i = 0; i < n; i++) { var k = 2 * i; idx.push(k, k + 1, k + 2, k + 2, k + 1, k + 3); }
    var base = pos.length / 3;
    for (var end = 0; end < 2; end++) {
      var ctr = pos.length / 3; pos.push(0, 0, end); nor.push(0, 0, end ? 1 : -1);
      for (i = 0; i <= n; i++) {
        a = 2 * Math.PI * i / n; pos.push(Math.cos(a), Math.sin(a), end); nor.push(0, 0, end ? 1 : -1);
        if (i < n) idx.push(ctr, ctr + 1 + i, ctr + 2 + i);
      }
    }
    void base;
    return { pos: new Float32Array(pos), nor: new Float32Array(nor), idx: new Uint16Array(idx) };
  }
  function coneGeom(n) {
    var pos = [0, 0, 1], nor = [0, 0, 1], idx = [];
    for (var i = 0; i <= n; i++) {
      var a = 2 * Math.PI * i / n, c = Math.cos(a), s = Math.sin(a);
      pos.push(c, s, 0); nor.push(c * 0.9, s * 0.9, 0.45);
      if (i < n) idx.push(0, i + 1, i + 2);
    }
    return { pos: new Float32Array(pos), nor: new Float32Array(nor), idx: new Uint16Array(idx) };
  }
  // Mesh with smooth vertex normals.
  function meshGeom(p, idx) {
    var nor = new Float32Array(p.length);
    for (var t = 0; t < idx.length; t += 3) {
      var a = idx[t] * 3, b = idx[t + 1] * 3, c = idx[t + 2] * 3;
      var n = cross([p[b] - p[a], p[b + 1] - p[a + 1], p[b + 2] - p[a + 2]], [p[c] - p[a], p[c + 1] - p[a + 1], p[c + 2] - p[a + 2]]);
      for (var k = 0; k < 3; k++) { nor[a + k] += n[k]; nor[b + k] += n[k]; nor[c + k] += n[k]; }
    }
    return { pos: p, nor: nor, idx: idx };
  }
  function bind(o) {
    gl.bindBuffer(gl.ARRAY_BUFFER, o.pos); gl.enableVertexAttribArray(loc.aPos); gl.vertexAttribPointer(loc.aPos, 3, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, o.nor); gl.enableVertexAttribArray(loc.aNor); gl.vertexAttribPointer(loc.aNor, 3, gl.FLOAT, false, 0, 0);
    if (o.idx) gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, o.idx);
  }
  var bound = null;
  function draw(o, m, col) {
    if (bound !== o) { bind(o); bound = o; }
    gl.uniformMatrix4fv(loc.uM, false, m); gl.uniform3fv(loc.uCol, col); gl.uniform1f(loc.uLit, 1);
    gl.drawElements(gl.TRIANGLES, o.count, o.type, 0);
  }
  function drawLines(arr, col) {
    if (!arr.length) return;
    var o = prims.lines, p = new Float32Array(arr);
    gl.bindBuffer(gl.ARRAY_BUFFER, o.pos); gl.bufferData(gl.ARRAY_BUFFER, p, gl.DYNAMIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, o.nor); gl.bufferData(gl.ARRAY_BUFFER, p, gl.DYNAMIC_DRAW);
    bind({ pos: o.pos, nor: o.nor }); bound = null;
    gl.uniformMatrix4fv(loc.uM, false, ident()); gl.uniform3fv(loc.uCol, col); gl.uniform1f(loc.uLit, 0);
    gl.drawArrays(gl.LINES, 0, p.length / 3);
  }

  // -------------------------------------------------------------------- state
  var st = { scene: null, frame: 0, playing: false, speed: 1, time: 0, last: null,
    yaw: 0.55, pitch: 0.18, dist: 3, target: [0, 0.9, 0], pan: [0, 0, 0], follow: true,
    show: { markers: true, muscles: true, forces: true, bones: true } };
  var $ = function (id) { return document.getElementById(id); };

  function prepareScene(s) {
    decodeScene(s);
    if (s.gpu || !gl) return;
    s.gpu = true;
    s.bodies.forEach(function (b) {
      b.shapesGL = b.shapes.map(function (sh) {
        if (sh.k === "sphere") return { prim: prims.sphere, local: sphereMatrix(sh.c, sh.r), col: sh.col };
        if (sh.k === "cyl") return { prim: prims.cyl, local: barMatrix(sh.a, sh.b, sh.r), col: sh.col };
        var idx = sh.wide ? u32(sh.i) : u16(sh.i);
        if (sh.wide && !elemUint) return null;
        return { prim: upload(meshGeom(f32(sh.p), idx)), local: ident(), col: sh.col };
      }).filter(function (x) { return x && x.local; });
    });
    // Root body (first with poses) for camera follow and framing.
    s.root = s.bodies.findIndex(function (b) { return b.P.length > 0; });
  }
  function bodyPos(s, b, f) { var P = s.bodies[b].P; return [P[3 * f], P[3 * f + 1], P[3 * f + 2]]; }
  // Fit the first frame's body origins and markers in view.
  function frameScene(s) {
    var lo = [1e9, 1e9, 1e9], hi = [-1e9, -1e9, -1e9];
    function add(P, o) {
      if (!isFinite(P[o])) return;
      for (var k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], P[o + k]); hi[k] = Math.max(hi[k], P[o + k]); }
    }
    s.bodies.forEach(function (b) { if (b.P.length) add(b.P, 0); });
    s.markers.forEach(function (m) { for (var k = 0; k < m.k; k++) add(m.P, 3 * k); });
    if (lo[0] > hi[0]) { lo = [-0.5, 0, -0.5]; hi = [0.5, 1.5, 0.5]; }
    var size = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 0.4);
    st.dist = Math.max(0.8, 1.7 * size);
    st.target = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
    st.pan = [0, 0, 0];
  }
  function cameraTarget() {
    var s = st.scene, t = st.target.slice();
    if (st.follow && s && s.root >= 0) {
      var p = bodyPos(s, s.root, st.frame);
      if (isFinite(p[0])) { t[0] = p[0]; t[2] = p[2]; }
    }
    return [t[0] + st.pan[0], t[1] + st.pan[1], t[2] + st.pan[2]];
  }
  function eyeFrom(t) {
    var c = Math.cos(st.pitch);
    return [t[0] + st.dist * c * Math.sin(st.yaw), t[1] + st.dist * Math.sin(st.pitch), t[2] + st.dist * c * Math.cos(st.yaw)];
  }
  function activationColour(a) {
    if (a === 255) return [0.6, 0.6, 0.6];
    var x = a / 254;
    return [0.18 + 0.8 * x, 0.22 * (1 - x) + 0.05, 0.75 * (1 - x) + 0.08];
  }

  function render() {
    var s = st.scene;
    if (!gl || !s || !s.n) return;
    var w = canvas.clientWidth, h = canvas.clientHeight, dpr = window.devicePixelRatio || 1;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) { canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr); }
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(0.97, 0.97, 0.96, 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    var t = cameraTarget(), eye = eyeFrom(t);
    var vp = mul(perspective(0.75, canvas.width / Math.max(1, canvas.height), 0.02, 200), lookAt(eye, t, [0, 1, 0]));
    gl.uniformMatrix4fv(loc.uVP, false, vp);
    bound = null;
    var f = st.frame;
    // Floor grid (y = 0), 0.5 m, around the target.
    var g = [], gx = Math.round(t[0] * 2) / 2, gz = Math.round(t[2] * 2) / 2;
    for (var i = -8; i <= 8; i++) {
      g.push(gx + i * 0.5, 0, gz - 4, gx + i * 0.5, 0, gz + 4, gx - 4, 0, gz + i * 0.5, gx + 4, 0, gz + i * 0.5);
    }
    drawLines(g, [0.8, 0.8, 0.78]);
    if (st.show.bones) {
      s.bodies.forEach(function (b) {
        var M;
        if (b.P.length) {
          M = poseMatrix([b.R[4 * f], b.R[4 * f + 1], b.R[4 * f + 2], b.R[4 * f + 3]], [b.P[3 * f], b.P[3 * f + 1], b.P[3 * f + 2]]);
          if (!isFinite(M[12])) return;
        } else M = ident();
        b.shapesGL.forEach(function (sh) { draw(sh.prim, mul(M, sh.local), sh.col); });
      });
    }
    if (st.show.markers) {
      var lines = [];
      s.markers.forEach(function (m) {
        for (var k = 0; k < m.k; k++) {
          var o = 3 * (f * m.k + k), p = [m.P[o], m.P[o + 1], m.P[o + 2]];
          if (isFinite(p[0])) draw(prims.sphere, sphereMatrix(p, m.r), m.col);
        }
      });
      if (s.errorLines && s.markers.length > 1) {
        var a = s.markers[0], b = s.markers[1];
        for (var k = 0; k < a.k; k++) {
          var o = 3 * (f * a.k + k);
          if (isFinite(a.P[o]) && isFinite(b.P[o])) lines.push(a.P[o], a.P[o + 1], a.P[o + 2], b.P[o], b.P[o + 1], b.P[o + 2]);
        }
      }
      drawLines(lines, [0.1, 0.1, 0.1]);
    }
    if (st.show.muscles) {
      s.muscles.forEach(function (m) {
        var col = activationColour(m.A[f]), a = m.off[f], n = m.N[f], P = m.P;
        for (var k = 0; k < n; k++) {
          var p = [P[3 * (a + k)], P[3 * (a + k) + 1], P[3 * (a + k) + 2]];
          if (!isFinite(p[0])) continue;
          draw(prims.sphere, sphereMatrix(p, 0.0075), col);
          if (k + 1 < n) {
            var q = [P[3 * (a + k + 1)], P[3 * (a + k + 1) + 1], P[3 * (a + k + 1) + 2]], M = barMatrix(p, q, 0.0075);
            if (M) draw(prims.cyl, M, col);
          }
        }
      });
    }
    if (st.show.forces) {
      s.forces.forEach(function (fo) {
        var F = [fo.F[3 * f], fo.F[3 * f + 1], fo.F[3 * f + 2]], p = [fo.P[3 * f], fo.P[3 * f + 1], fo.P[3 * f + 2]];
        var mag = Math.hypot(F[0], F[1], F[2]);
        if (!(mag > 10) || !isFinite(p[0])) return;
        var e = [p[0] + F[0] * s.forceScale, p[1] + F[1] * s.forceScale, p[2] + F[2] * s.forceScale];
        var d = norm(sub(e, p)), head = Math.min(0.08, 0.3 * mag * s.forceScale);
        var neck = [e[0] - d[0] * head, e[1] - d[1] * head, e[2] - d[2] * head];
        var M = barMatrix(p, neck, 0.009); if (M) draw(prims.cyl, M, [0.1, 0.65, 0.3]);
        M = barMatrix(neck, e, 0.025); if (M) draw(prims.cone, M, [0.1, 0.65, 0.3]);
      });
    }
    api.drawn++;
  }

  // ------------------------------------------------------------------ charts
  var PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"];
  var SVGNS = "http://www.w3.org/2000/svg";
  function el(tag, attrs, parent) {
    var e = document.createElementNS(SVGNS, tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function niceTicks(lo, hi, n) {
    var span = hi - lo || 1, step = Math.pow(10, Math.floor(Math.log10(span / n))), err = n / span * step;
    if (err <= 0.15) step *= 10; else if (err <= 0.35) step *= 5; else if (err <= 0.75) step *= 2;
    var out = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) out.push(Math.abs(v) < 1e-12 ? 0 : v);
    return out;
  }
  function fmt(v) { return Math.abs(v) >= 1000 ? v.toFixed(0) : +v.toPrecision(3) + ""; }
  var charts = [];
  function buildCharts(s) {
    var box = $("sw-curves");
    if (!box) return;
    box.innerHTML = "";
    charts = [];
    var W = 430, H = 150, L = 44, R = 8, T = 18, B = 20, t0 = s.times[0], t1 = s.times[s.n - 1] || t0 + 1;
    s.curves.forEach(function (c, ci) {
      var wrap = document.createElement("div"); wrap.className = "sw-chart"; box.appendChild(wrap);
      var svg = el("svg", { viewBox: "0 0 " + W + " " + H, "class": "sw-chart-svg", "data-chart": ci }, null);
      wrap.appendChild(svg);
      var lo = Infinity, hi = -Infinity;
      c.series.forEach(function (x) { for (var i = 0; i < x.V.length; i++) { var v = x.V[i]; if (isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; } } });
      if (!(lo < hi)) { lo = isFinite(lo) ? lo - 1 : 0; hi = isFinite(hi) ? hi + 1 : 1; }
      var pad = 0.05 * (hi - lo); lo -= pad; hi += pad;
      var X = function (t) { return L + (W - L - R) * (t - t0) / (t1 - t0); };
      var Y = function (v) { return T + (H - T - B) * (hi - v) / (hi - lo); };
      el("text", { x: L, y: 12, "class": "sw-chart-title" }, svg).textContent = c.title + (c.unit ? " (" + c.unit + ")" : "");
      niceTicks(lo, hi, 4).forEach(function (v) {
        el("line", { x1: L, x2: W - R, y1: Y(v), y2: Y(v), "class": "sw-grid" }, svg);
        el("text", { x: L - 4, y: Y(v) + 3, "class": "sw-tick", "text-anchor": "end" }, svg).textContent = fmt(v);
      });
      niceTicks(t0, t1, 6).forEach(function (v) {
        el("text", { x: X(v), y: H - 6, "class": "sw-tick", "text-anchor": "middle" }, svg).textContent = fmt(v);
      });
      var lines = c.series.map(function (x, k) {
        var d = "", pen = false;
        for (var i = 0; i < x.V.length; i++) {
          var v = x.V[i];
          if (!isFinite(v)) { pen = false; continue; }
          d += (pen ? "L" : "M") + X(s.times[i]).toFixed(1) + " " + Y(v).toFixed(1);
          pen = true;
        }
        return el("path", { d: d, fill: "none", stroke: PALETTE[k % PALETTE.length], "stroke-width": 1.3, "stroke-dasharray": k >= PALETTE.length ? "4 2" : "none", "class": "sw-series" }, svg);
      });
      var cursor = el("line", { x1: X(t0), x2: X(t0), y1: T, y2: H - B, "class": "sw-cursor" }, svg);
      var legend = document.createElement("div"); legend.className = "sw-legend"; wrap.appendChild(legend);
      c.series.forEach(function (x, k) {
        var sp = document.createElement("span"); sp.textContent = x.label; sp.style.borderColor = PALETTE[k % PALETTE.length];
        sp.title = "show or hide"; sp.onclick = function () { var off = sp.classList.toggle("off"); lines[k].style.display = off ? "none" : ""; };
        legend.appendChild(sp);
      });
      svg.addEventListener("click", function (ev) {
        var r = svg.getBoundingClientRect(), x = (ev.clientX - r.left) / r.width * W;
        seekTime(t0 + (x - L) / (W - L - R) * (t1 - t0));
      });
      charts.push({ cursor: cursor, X: X });
    });
  }
  function moveCursors() {
    var s = st.scene; if (!s) return;
    var t = s.times[st.frame];
    charts.forEach(function (c) { var x = c.X(t).toFixed(2); c.cursor.setAttribute("x1", x); c.cursor.setAttribute("x2", x); });
  }

  // ---------------------------------------------------------------- controls
  function frameAt(t) {
    var T = st.scene.times, lo = 0, hi = T.length - 1;
    if (t <= T[0]) return 0;
    if (t >= T[hi]) return hi;
    while (hi - lo > 1) { var m = (lo + hi) >> 1; if (T[m] <= t) lo = m; else hi = m; }
    return t - T[lo] < T[hi] - t ? lo : hi;
  }
  function setFrame(i) {
    var s = st.scene; if (!s || !s.n) return;
    st.frame = Math.max(0, Math.min(s.n - 1, i | 0));
    st.time = s.times[st.frame];
    var sl = $("sw-slider"); if (sl && +sl.value !== st.frame) sl.value = st.frame;
    var fc = $("sw-frame");
    if (fc) fc.textContent = "frame " + (st.frame + 1) + " / " + s.n + " · t = " + st.time.toFixed(3) + " s";
    moveCursors();
    requestDraw();
  }
  function seekTime(t) { setFrame(frameAt(t)); }
  function selectScene(id) {
    var s = SCENES.find(function (x) { return x.id === id; }) || SCENES[0];
    if (!s) return;
    prepareScene(s);
    st.scene = s;
    var sel = $("sw-scene"); if (sel) sel.value = s.id;
    var sl = $("sw-slider"); if (sl) { sl.max = s.n - 1; sl.value = 0; }
    var notes = $("sw-notes"); if (notes) notes.textContent = s.notes.join(" · ");
    frameScene(s);
    buildCharts(s);
    setFrame(0);
  }
  var pending = false;
  function requestDraw() { if (!pending) { pending = true; requestAnimationFrame(tick); } }
  function tick(now) {
    pending = false;
    if (st.playing && st.scene) {
      if (st.last !== null) {
        var s = st.scene, t = st.time + (now - st.last) / 1000 * st.speed, t0 = s.times[0], t1 = s.times[s.n - 1];
        if (t > t1) t = t0 + (t - t1) % Math.max(1e-6, t1 - t0);
        st.frame = frameAt(t); st.time = t;
        var sl = $("sw-slider"); if (sl) sl.value = st.frame;
        var fc = $("sw-frame"); if (fc) fc.textContent = "frame " + (st.frame + 1) + " / " + s.n + " · t = " + s.times[st.frame].toFixed(3) + " s";
        moveCursors();
      }
      st.last = now;
      requestDraw();
    }
    render();
  }
  function applyHash() {
    var h = location.hash.replace(/^#/, ""), m = {};
    h.split("&").forEach(function (kv) { var p = kv.split("="); if (p.length === 2) m[p[0]] = decodeURIComponent(p[1]); });
    if (!m.view) return;
    if (!st.scene || st.scene.id !== m.view) selectScene(m.view);
    if (m.t !== undefined && isFinite(+m.t)) seekTime(+m.t);
    var v = $("sw-viewer"); if (v && v.scrollIntoView) v.scrollIntoView();
  }
  function initControls() {
    var sel = $("sw-scene");
    if (sel) {
      SCENES.forEach(function (s) { var o = document.createElement("option"); o.value = s.id; o.textContent = s.title; sel.appendChild(o); });
      sel.onchange = function () { selectScene(sel.value); };
    }
    var play = $("sw-play");
    if (play) play.onclick = function () { st.playing = !st.playing; st.last = null; play.textContent = st.playing ? "❚❚ pause" : "▶ play"; requestDraw(); };
    var sl = $("sw-slider");
    if (sl) sl.addEventListener("input", function () { setFrame(+sl.value); });
    var sp = $("sw-speed");
    if (sp) sp.onchange = function () { st.speed = +sp.value; };
    ["markers", "muscles", "forces", "bones"].forEach(function (k) {
      var c = $("sw-show-" + k); if (c) c.onchange = function () { st.show[k] = c.checked; requestDraw(); };
    });
    var fo = $("sw-follow"); if (fo) fo.onchange = function () { st.follow = fo.checked; requestDraw(); };
    var reset = $("sw-reset"); if (reset) reset.onclick = function () { st.yaw = 0.55; st.pitch = 0.18; frameScene(st.scene); requestDraw(); };
    if (canvas) {
      var drag = null;
      canvas.addEventListener("contextmenu", function (e) { e.preventDefault(); });
      canvas.addEventListener("mousedown", function (e) { drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey }; e.preventDefault(); });
      window.addEventListener("mouseup", function () { drag = null; });
      window.addEventListener("mousemove", function (e) {
        if (!drag) return;
        var dx = e.clientX - drag.x, dy = e.clientY - drag.y; drag.x = e.clientX; drag.y = e.clientY;
        if (drag.pan) {
          var k = st.dist / canvas.clientHeight, c = Math.cos(st.yaw), s = Math.sin(st.yaw);
          st.pan[0] -= k * dx * c; st.pan[2] += k * dx * s; st.pan[1] += k * dy;
        } else {
          st.yaw -= dx * 0.008; st.pitch = Math.max(-1.45, Math.min(1.45, st.pitch + dy * 0.008));
        }
        requestDraw();
      });
      canvas.addEventListener("wheel", function (e) { st.dist = Math.max(0.2, Math.min(60, st.dist * Math.exp(e.deltaY * 0.0012))); e.preventDefault(); requestDraw(); }, { passive: false });
    }
    window.addEventListener("resize", requestDraw);
    window.addEventListener("hashchange", applyHash);
  }

  // ------------------------------------------------------------ sortable tables
  function initTables() {
    Array.prototype.forEach.call(document.querySelectorAll("table.sortable"), function (table) {
      var ths = table.querySelectorAll("thead th");
      Array.prototype.forEach.call(ths, function (th, col) {
        th.title = "sort";
        th.addEventListener("click", function () {
          var asc = !th.classList.contains("asc");
          Array.prototype.forEach.call(ths, function (x) { x.classList.remove("asc", "desc"); });
          th.classList.add(asc ? "asc" : "desc");
          var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
          var key = function (r) { var c = r.cells[col]; if (!c) return ""; var v = c.getAttribute("data-v"); return v !== null ? v : c.textContent.trim(); };
          var numeric = rows.every(function (r) { var k = key(r); return k === "" || isFinite(+k); });
          rows.sort(function (a, b) {
            var x = key(a), y = key(b);
            if (numeric) { if (x === "") return 1; if (y === "") return -1; return asc ? x - y : y - x; }
            return asc ? x.localeCompare(y) : y.localeCompare(x);
          });
          rows.forEach(function (r) { body.appendChild(r); });
        });
      });
    });
  }

  // ------------------------------------------------------------------- start
  initTables();
  var ok = initGL();
  if (!ok && canvas) {
    var msg = document.createElement("p"); msg.className = "sw-nogl";
    msg.textContent = "This browser cannot draw WebGL, so the 3D view is off; the charts and tables below still work.";
    canvas.parentNode.insertBefore(msg, canvas);
  }
  initControls();
  if (SCENES.length) selectScene(SCENES[0].id);
  applyHash();
  api.setFrame = function (i) { setFrame(i); render(); };
  api.frame = function () { return st.frame; };
  api.frameTime = function () { return st.scene ? st.scene.times[st.frame] : NaN; };
  api.nFrames = function () { return st.scene ? st.scene.n : 0; };
  api.scene = function () { return st.scene ? st.scene.id : null; };
  api.selectScene = function (id) { selectScene(id); render(); };
  api.webgl = ok;
  render();
  api.ready = true;
})();
