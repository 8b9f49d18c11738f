// The fm pair viewer: two meshes side by side in WebGL 1, cameras in sync,
// colourings carried along the map, picking, landmarks. Plain JavaScript,
// no framework, no network; `fm_viz::viewer` embeds this file and the data.
//
// Data (the JSON of <script id="fm-data">, arrays base64 little-endian):
//   meshes[0] = source S1, meshes[1] = target S2: positions (float32, #V x 3),
//   faces (uint32, #F x 3), name; colors_src (uint8, n1 x 3: the position
//   colouring of `fm render`); p2p_12 (uint32, n1: the S2 vertex of each S1
//   vertex) and/or p2p_21 (uint32, n2: the S1 vertex of each S2 vertex);
//   errors (float32, n1, NaN = no ground truth) with error_max; viridis
//   (uint8, 256 x 3); landmarks [[s1, s2], ...]; unmatched (grey); mode
//   (the colouring to open with); title.
//
// Camera (both sides share it): each mesh is centred on its bounding-box
// centre c and scaled by s = 2 / (bounding-box diagonal), q = s (p - c).
// The view frame is that of `fm_viz::View` at (azimuth, elevation):
// toward = (sin a cos e, sin e, cos a cos e), right = (cos a, 0, -sin a),
// up = toward x right. Orthographic projection into each half of the canvas
// (w x h CSS pixels, k = 0 source on the left, 1 target on the right):
//   clip_x = zoom * m/w * (q . right + pan_x), clip_y = zoom * m/h * (q . up + pan_y),
//   m = min(w, h); pixel = (k w + (clip_x + 1) w / 2, (1 - clip_y) h / 2).
// Reset: azimuth 0, elevation 0 (the front view), zoom 0.95, no pan.
//
// URL hash (read on load and on change): pick=src:ID or pick=tgt:ID
// (0-based vertex ids of the files), view=AZ:EL (degrees), mode=position|
// pattern|error, frames=N (time N orbiting frames: status.frame_ms and the
// line at the bottom), e.g.
// pair.html#pick=src:123&mode=pattern.
//
// The page reports its state as JSON in <pre id="fm-status"> (ready,
// errors, canvas rectangle, markers with their page coordinates, the
// fraction of drawn pixels in each half read back from WebGL) so a
// headless browser can check it.
(function () {
  "use strict";

  var status = { ready: false, errors: [], markers: [], pick: null };
  window.addEventListener("error", function (e) {
    status.errors.push(String(e.message || e));
    publish();
  });
  var consoleError = console.error;
  console.error = function () {
    status.errors.push(Array.prototype.join.call(arguments, " "));
    publish();
    return consoleError.apply(console, arguments);
  };

  var MARKER_PICK = [255, 0, 255]; // the picked point and its image
  var MARKER_PRE = [0, 170, 255]; // pre-images under the other map
  var MARKER_LANDMARK = [255, 140, 0];
  var MARKER_RADIUS = 6; // CSS pixels
  var PATTERN_CELLS = 8; // checkerboard squares along each bounding-box side
  var SIDE_NAMES = ["src", "tgt"];

  function $(id) { return document.getElementById(id); }

  function publish() {
    var el = $("fm-status");
    if (el) el.textContent = JSON.stringify(status);
  }

  function fail(message) {
    status.errors.push(message);
    var box = $("message");
    box.textContent = message;
    box.style.display = "block";
    publish();
    console.log("fm-status " + JSON.stringify(status));
  }

  // ---------------------------------------------------------------- data

  function bytes(b64) {
    var bin = atob(b64);
    var n = bin.length;
    var out = new Uint8Array(n);
    for (var i = 0; i < n; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  function f32(b64) { return new Float32Array(bytes(b64).buffer); }
  function u32(b64) { return new Uint32Array(bytes(b64).buffer); }

  var data = JSON.parse($("fm-data").textContent);
  var viridis = bytes(data.viridis);
  var grey = data.unmatched;

  // A mesh: positions normalized to the unit ball (see the camera above),
  // faces, area-weighted vertex normals.
  function prepareMesh(m) {
    var p = f32(m.positions);
    var faces = u32(m.faces);
    var n = p.length / 3;
    var lo = [Infinity, Infinity, Infinity];
    var hi = [-Infinity, -Infinity, -Infinity];
    for (var i = 0; i < n; i++) {
      for (var d = 0; d < 3; d++) {
        var x = p[3 * i + d];
        if (x < lo[d]) lo[d] = x;
        if (x > hi[d]) hi[d] = x;
      }
    }
    var c = [0, 0, 0];
    var diag = 0;
    for (d = 0; d < 3; d++) {
      c[d] = n > 0 ? (lo[d] + hi[d]) / 2 : 0;
      diag += n > 0 ? (hi[d] - lo[d]) * (hi[d] - lo[d]) : 0;
    }
    diag = Math.sqrt(diag);
    var s = diag > 0 ? 2 / diag : 1;
    var q = new Float32Array(3 * n);
    for (i = 0; i < n; i++) {
      for (d = 0; d < 3; d++) q[3 * i + d] = (p[3 * i + d] - c[d]) * s;
    }
    var normals = new Float32Array(3 * n);
    for (var f = 0; f < faces.length; f += 3) {
      var a = 3 * faces[f], b = 3 * faces[f + 1], e = 3 * faces[f + 2];
      var ux = q[b] - q[a], uy = q[b + 1] - q[a + 1], uz = q[b + 2] - q[a + 2];
      var vx = q[e] - q[a], vy = q[e + 1] - q[a + 1], vz = q[e + 2] - q[a + 2];
      var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      for (var k = 0; k < 3; k++) {
        var v = 3 * faces[f + k];
        normals[v] += nx; normals[v + 1] += ny; normals[v + 2] += nz;
      }
    }
    for (i = 0; i < 3 * n; i += 3) {
      var len = Math.hypot(normals[i], normals[i + 1], normals[i + 2]) || 1;
      normals[i] /= len; normals[i + 1] /= len; normals[i + 2] /= len;
    }
    return { name: m.name, n: n, q: q, faces: faces, normals: normals };
  }

  var meshes = data.meshes.map(prepareMesh);
  var n1 = meshes[0].n, n2 = meshes[1].n;
  var p2p12 = data.p2p_12 ? u32(data.p2p_12) : null;
  var p2p21 = data.p2p_21 ? u32(data.p2p_21) : null;
  var errors = data.errors ? f32(data.errors) : null;
  var landmarks = data.landmarks || [];

  // ------------------------------------------------------------ colourings

  // RGBA bytes, 4 per vertex; alpha 255 = has a value, 0 = unmatched grey.
  function sourcePosition() {
    var src = bytes(data.colors_src);
    var out = new Uint8Array(4 * n1);
    for (var i = 0; i < n1; i++) {
      out[4 * i] = src[3 * i]; out[4 * i + 1] = src[3 * i + 1]; out[4 * i + 2] = src[3 * i + 2];
      out[4 * i + 3] = 255;
    }
    return out;
  }

  // Carry source RGBA to the target: pull along p2p_21 when given (every
  // target vertex gets the colour of its source vertex), else push along
  // p2p_12 (the mean of the source vertices sent to it, grey if none).
  function carry(src) {
    var out = new Uint8Array(4 * n2);
    var j, c;
    if (p2p21) {
      for (j = 0; j < n2; j++) {
        var i = p2p21[j];
        for (c = 0; c < 4; c++) out[4 * j + c] = src[4 * i + c];
      }
      return out;
    }
    var sum = new Float64Array(3 * n2);
    var count = new Uint32Array(n2);
    for (var s = 0; s < n1; s++) {
      if (src[4 * s + 3] === 0) continue;
      j = p2p12[s];
      for (c = 0; c < 3; c++) sum[3 * j + c] += src[4 * s + c];
      count[j]++;
    }
    for (j = 0; j < n2; j++) {
      if (count[j] > 0) {
        for (c = 0; c < 3; c++) out[4 * j + c] = Math.round(sum[3 * j + c] / count[j]);
        out[4 * j + 3] = 255;
      } else {
        for (c = 0; c < 3; c++) out[4 * j + c] = grey[c];
      }
    }
    return out;
  }

  function viridisInto(out, k, t) {
    var x = Math.round(Math.min(Math.max(t, 0), 1) * 255);
    out[4 * k] = viridis[3 * x]; out[4 * k + 1] = viridis[3 * x + 1]; out[4 * k + 2] = viridis[3 * x + 2];
    out[4 * k + 3] = 255;
  }

  // Errors live on the source (the error of x is d(T12(x), gt(x))); the
  // target shows the mean error of the source vertices p2p_12 sends to it.
  function errorColors() {
    var src = new Uint8Array(4 * n1);
    var tgt = new Uint8Array(4 * n2);
    var sum = new Float64Array(n2), count = new Uint32Array(n2);
    for (var i = 0; i < n1; i++) {
      var e = errors[i];
      if (isNaN(e)) {
        src[4 * i] = grey[0]; src[4 * i + 1] = grey[1]; src[4 * i + 2] = grey[2];
        continue;
      }
      viridisInto(src, i, e / data.error_max);
      if (p2p12) { sum[p2p12[i]] += e; count[p2p12[i]]++; }
    }
    for (var j = 0; j < n2; j++) {
      if (count[j] > 0) viridisInto(tgt, j, sum[j] / count[j] / data.error_max);
      else { tgt[4 * j] = grey[0]; tgt[4 * j + 1] = grey[1]; tgt[4 * j + 2] = grey[2]; }
    }
    return [src, tgt];
  }

  var positionColors = (function () {
    var src = sourcePosition();
    return [src, carry(src)];
  })();

  // --------------------------------------------------------------- WebGL

  var canvas = $("gl");
  var gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true }) ||
    canvas.getContext("experimental-webgl", { preserveDrawingBuffer: true });
  if (!gl) {
    fail("This browser cannot draw WebGL: enable hardware acceleration or try another browser.");
    return;
  }
  var uintIndices = !!gl.getExtension("OES_element_index_uint");
  var info = gl.getExtension("WEBGL_debug_renderer_info");
  status.webgl = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));

  function compile(vs, fs) {
    function shader(type, src) {
      var s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    }
    var p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER, vs));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER, fs));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  }

  // Gouraud-shaded two-sided Lambert light from the camera, as `fm render`:
  // colour * (ambient + diffuse |n . toward|). The pattern darkens every
  // other cell of a checkerboard over the position colour (so over the
  // source's normalized coordinates), which the map carries to the target.
  var meshProgram = compile(
    "attribute vec3 a_pos; attribute vec3 a_normal; attribute vec4 a_color;\n" +
    "uniform mat4 u_mvp; uniform vec3 u_toward;\n" +
    "varying vec4 v_color; varying float v_light;\n" +
    "void main() {\n" +
    "  gl_Position = u_mvp * vec4(a_pos, 1.0);\n" +
    "  v_color = a_color;\n" +
    "  v_light = 0.35 + 0.65 * abs(dot(a_normal, u_toward));\n" +
    "}\n",
    "precision mediump float;\n" +
    "uniform float u_pattern; uniform float u_cells;\n" +
    "varying vec4 v_color; varying float v_light;\n" +
    "void main() {\n" +
    "  vec3 c = v_color.rgb;\n" +
    "  if (u_pattern > 0.5 && v_color.a > 0.5) {\n" +
    "    vec3 k = floor(clamp((c - 0.06) / 0.88, 0.0, 0.999) * u_cells);\n" +
    "    if (mod(k.x + k.y + k.z, 2.0) > 0.5) c *= 0.45;\n" +
    "  }\n" +
    "  gl_FragColor = vec4(c * v_light, 1.0);\n" +
    "}\n");
  // Markers: flat discs of a fixed size in pixels, over the meshes.
  var markerProgram = compile(
    "attribute vec2 a_unit; uniform vec2 u_center; uniform vec2 u_radius;\n" +
    "void main() { gl_Position = vec4(u_center + a_unit * u_radius, 0.0, 1.0); }\n",
    "precision mediump float; uniform vec3 u_color;\n" +
    "void main() { gl_FragColor = vec4(u_color, 1.0); }\n");

  function buffer(target, array) {
    var b = gl.createBuffer();
    gl.bindBuffer(target, b);
    gl.bufferData(target, array, gl.STATIC_DRAW);
    return b;
  }

  var gpu = meshes.map(function (m) {
    var indices = m.faces;
    if (!uintIndices) {
      if (m.n > 65536) {
        fail("This browser's WebGL lacks 32-bit indices (OES_element_index_uint), needed for " +
          m.n + " vertices.");
        return null;
      }
      indices = new Uint16Array(m.faces);
    }
    return {
      pos: buffer(gl.ARRAY_BUFFER, m.q),
      normal: buffer(gl.ARRAY_BUFFER, m.normals),
      color: gl.createBuffer(),
      index: buffer(gl.ELEMENT_ARRAY_BUFFER, indices),
      count: m.faces.length,
      type: uintIndices ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT
    };
  });
  if (gpu[0] === null || gpu[1] === null) return;
  var disc = (function () {
    var pts = [0, 0];
    for (var i = 0; i <= 24; i++) {
      var t = (i / 24) * 2 * Math.PI;
      pts.push(Math.cos(t), Math.sin(t));
    }
    return buffer(gl.ARRAY_BUFFER, new Float32Array(pts));
  })();

  // ------------------------------------------------------------ state

  var camera;
  function resetCamera() { camera = { az: 0, el: 0, zoom: 0.95, panX: 0, panY: 0 }; }
  resetCamera();
  var mode = data.mode || "position";
  var pick = null; // { side: 0 | 1, vertex }
  var frames = 0; // #frames=N: time N orbiting frames after loading

  function frame() {
    var a = camera.az * Math.PI / 180, e = camera.el * Math.PI / 180;
    var toward = [Math.sin(a) * Math.cos(e), Math.sin(e), Math.cos(a) * Math.cos(e)];
    var right = [Math.cos(a), 0, -Math.sin(a)];
    var up = [
      toward[1] * right[2] - toward[2] * right[1],
      toward[2] * right[0] - toward[0] * right[2],
      toward[0] * right[1] - toward[1] * right[0]
    ];
    return { toward: toward, right: right, up: up };
  }

  // Canvas size in CSS pixels, and the scale factors of one half.
  function halves() {
    var w = canvas.clientWidth / 2, h = canvas.clientHeight;
    var m = Math.min(w, h);
    return { w: w, h: h, sx: camera.zoom * m / w, sy: camera.zoom * m / h };
  }

  function mvp(f, v) {
    // Column-major 4 x 4: clip = M [q, 1].
    return new Float32Array([
      v.sx * f.right[0], v.sy * f.up[0], -0.5 * f.toward[0], 0,
      v.sx * f.right[1], v.sy * f.up[1], -0.5 * f.toward[1], 0,
      v.sx * f.right[2], v.sy * f.up[2], -0.5 * f.toward[2], 0,
      v.sx * camera.panX, v.sy * camera.panY, 0, 1
    ]);
  }

  // Page coordinates (CSS pixels) of vertex `vertex` of side `side`.
  function project(side, vertex, f, v) {
    var q = meshes[side].q, i = 3 * vertex;
    var x = q[i] * f.right[0] + q[i + 1] * f.right[1] + q[i + 2] * f.right[2];
    var y = q[i] * f.up[0] + q[i + 1] * f.up[1] + q[i + 2] * f.up[2];
    var cx = v.sx * (x + camera.panX), cy = v.sy * (y + camera.panY);
    var rect = canvas.getBoundingClientRect();
    return [rect.left + side * v.w + (cx + 1) * v.w / 2, rect.top + (1 - cy) * v.h / 2];
  }

  function currentColors() {
    if (mode === "error" && errors) return errorColors();
    return positionColors;
  }

  function uploadColors() {
    var colors = currentColors();
    for (var k = 0; k < 2; k++) {
      gl.bindBuffer(gl.ARRAY_BUFFER, gpu[k].color);
      gl.bufferData(gl.ARRAY_BUFFER, colors[k], gl.STATIC_DRAW);
    }
    $("legend").style.display = mode === "error" && errors ? "flex" : "none";
  }

  // The markers to draw: the pick, its image under the map of its side and
  // its pre-images under the other map; then the landmarks.
  function markerList() {
    var list = [];
    if (pick) {
      var s = pick.side, o = 1 - s, v = pick.vertex;
      var forward = s === 0 ? p2p12 : p2p21; // from side s to side o
      var backward = s === 0 ? p2p21 : p2p12; // from side o to side s
      list.push({ side: s, vertex: v, kind: "pick", color: MARKER_PICK });
      if (forward) list.push({ side: o, vertex: forward[v], kind: "image", color: MARKER_PICK });
      if (backward) {
        var found = 0;
        for (var j = 0; j < backward.length && found < 32; j++) {
          if (backward[j] === v) {
            list.push({ side: o, vertex: j, kind: "preimage", color: MARKER_PRE });
            found++;
          }
        }
      }
    }
    if ($("show-landmarks").checked) {
      landmarks.forEach(function (pair, k) {
        list.push({ side: 0, vertex: pair[0], kind: "landmark", label: k + 1, color: MARKER_LANDMARK });
        list.push({ side: 1, vertex: pair[1], kind: "landmark", label: k + 1, color: MARKER_LANDMARK });
      });
    }
    return list;
  }

  function describePick(list) {
    if (!pick) return "Click a point on either shape to see where the map sends it.";
    var names = ["source", "target"];
    var s = pick.side, o = 1 - s;
    var text = names[s] + " vertex " + pick.vertex;
    var image = list.filter(function (m) { return m.kind === "image"; });
    var pre = list.filter(function (m) { return m.kind === "preimage"; });
    text += image.length ? " \u2192 " + names[o] + " vertex " + image[0].vertex + " (" +
      (s === 0 ? "p2p_12" : "p2p_21") + ", magenta)" : " (no " + (s === 0 ? "p2p_12" : "p2p_21") + " given)";
    if (s === 0 ? p2p21 : p2p12) {
      text += pre.length ? "; sent back to it by " + (s === 0 ? "p2p_21" : "p2p_12") + ": " + names[o] +
        " " + pre.map(function (m) { return m.vertex; }).join(", ") + (pre.length === 32 ? ", ..." : "") +
        " (blue)" : "; no " + names[o] + " vertex is sent back to it";
    }
    return text;
  }

  function attrib(name, buf, size, type, normalized) {
    var loc = gl.getAttribLocation(meshProgram, name);
    gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, size, type, normalized, 0, 0);
    return loc;
  }

  // The fraction of non-background pixels of each half of the canvas, as
  // WebGL drew them (a check that needs no screenshot: headless Firefox's
  // screenshots leave WebGL canvases out).
  function drawnFractions() {
    var w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var drawn = [0, 0], half = w / 2;
    for (var i = 0; i < w * h; i++) {
      if (px[4 * i] < 255 || px[4 * i + 1] < 255 || px[4 * i + 2] < 255) {
        drawn[(i % w) < half ? 0 : 1]++;
      }
    }
    return drawn.map(function (n) { return n / (half * h); });
  }

  function draw() {
    var dpr = window.devicePixelRatio || 1;
    var W = Math.max(1, Math.round(canvas.clientWidth * dpr));
    var H = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== W || canvas.height !== H) { canvas.width = W; canvas.height = H; }
    var f = frame(), v = halves(), M = mvp(f, v);
    var half = Math.floor(W / 2);
    gl.enable(gl.SCISSOR_TEST);
    gl.clearColor(1, 1, 1, 1);
    for (var k = 0; k < 2; k++) {
      var x0 = k * half, w = k === 0 ? half : W - half;
      gl.viewport(x0, 0, w, H);
      gl.scissor(x0, 0, w, H);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      gl.useProgram(meshProgram);
      gl.uniformMatrix4fv(gl.getUniformLocation(meshProgram, "u_mvp"), false, M);
      gl.uniform3fv(gl.getUniformLocation(meshProgram, "u_toward"), f.toward);
      gl.uniform1f(gl.getUniformLocation(meshProgram, "u_pattern"), mode === "pattern" ? 1 : 0);
      gl.uniform1f(gl.getUniformLocation(meshProgram, "u_cells"), PATTERN_CELLS);
      var locs = [
        attrib("a_pos", gpu[k].pos, 3, gl.FLOAT, false),
        attrib("a_normal", gpu[k].normal, 3, gl.FLOAT, false),
        attrib("a_color", gpu[k].color, 4, gl.UNSIGNED_BYTE, true)
      ];
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gpu[k].index);
      gl.drawElements(gl.TRIANGLES, gpu[k].count, gpu[k].type, 0);
      locs.forEach(function (loc) { gl.disableVertexAttribArray(loc); });
    }
    // Markers over both halves (no depth test: a marker on the far side
    // still shows), a dark ring under each disc.
    var list = markerList();
    var rect = canvas.getBoundingClientRect();
    gl.disable(gl.DEPTH_TEST);
    gl.useProgram(markerProgram);
    var loc = gl.getAttribLocation(markerProgram, "a_unit");
    gl.bindBuffer(gl.ARRAY_BUFFER, disc);
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, 2, gl.FLOAT, false, 0, 0);
    var labels = $("labels");
    labels.textContent = "";
    status.markers = [];
    list.forEach(function (m) {
      var p = project(m.side, m.vertex, f, v);
      var px = (p[0] - rect.left) * dpr, py = (p[1] - rect.top) * dpr;
      var x0 = m.side * half, w = m.side === 0 ? half : W - half;
      gl.viewport(x0, 0, w, H);
      gl.scissor(x0, 0, w, H);
      var cx = 2 * (px - x0) / w - 1, cy = 1 - 2 * py / H;
      [[MARKER_RADIUS + 2, [0.1, 0.1, 0.1]], [MARKER_RADIUS, m.color.map(function (c) { return c / 255; })]]
        .forEach(function (ring) {
          gl.uniform2f(gl.getUniformLocation(markerProgram, "u_center"), cx, cy);
          gl.uniform2f(gl.getUniformLocation(markerProgram, "u_radius"),
            2 * ring[0] * dpr / w, 2 * ring[0] * dpr / H);
          gl.uniform3fv(gl.getUniformLocation(markerProgram, "u_color"), ring[1]);
          gl.drawArrays(gl.TRIANGLE_FAN, 0, 26);
        });
      status.markers.push({ side: SIDE_NAMES[m.side], vertex: m.vertex, kind: m.kind, x: p[0], y: p[1] });
      if (m.label !== undefined) {
        var el = document.createElement("div");
        el.className = "label";
        el.textContent = String(m.label);
        el.style.left = p[0] + "px";
        el.style.top = p[1] + "px";
        labels.appendChild(el);
      }
    });
    gl.disableVertexAttribArray(loc);
    gl.disable(gl.SCISSOR_TEST);
    $("info").textContent = describePick(list);
    status.canvas = { left: rect.left, top: rect.top, width: rect.width, height: rect.height };
    status.camera = camera;
    status.mode = mode;
    status.pick = pick ? { side: SIDE_NAMES[pick.side], vertex: pick.vertex } : null;
    publish();
    if (status.ready) logStatus();
  }

  // The status on the console, where a headless browser's log shows it,
  // whenever the layout, the pick or the colouring changed (not on every
  // frame of a drag): a screenshot run resizes the window after loading.
  var lastLogged = "";
  function logStatus() {
    var key = JSON.stringify([status.canvas, status.pick, status.mode, status.errors.length]);
    if (key === lastLogged) return;
    lastLogged = key;
    console.log("fm-status " + JSON.stringify(status));
  }

  var pending = false;
  function redraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(function () { pending = false; draw(); });
  }

  // ------------------------------------------------------------ picking

  // The vertex under page point (x, y): the nearest corner of the first
  // triangle the view ray hits, or null.
  function pickAt(x, y) {
    var rect = canvas.getBoundingClientRect();
    var v = halves(), f = frame();
    var lx = x - rect.left, ly = y - rect.top;
    var side = lx < v.w ? 0 : 1;
    var cx = 2 * (lx - side * v.w) / v.w - 1, cy = 1 - 2 * ly / v.h;
    var a = cx / v.sx - camera.panX, b = cy / v.sy - camera.panY;
    var o = [0, 1, 2].map(function (d) { return a * f.right[d] + b * f.up[d] + 2 * f.toward[d]; });
    var dir = [-f.toward[0], -f.toward[1], -f.toward[2]];
    var m = meshes[side], q = m.q, faces = m.faces;
    var best = Infinity, bestFace = -1, bu = 0, bv = 0;
    for (var t = 0; t < faces.length; t += 3) {
      var i0 = 3 * faces[t], i1 = 3 * faces[t + 1], i2 = 3 * faces[t + 2];
      var e1x = q[i1] - q[i0], e1y = q[i1 + 1] - q[i0 + 1], e1z = q[i1 + 2] - q[i0 + 2];
      var e2x = q[i2] - q[i0], e2y = q[i2 + 1] - q[i0 + 1], e2z = q[i2 + 2] - q[i0 + 2];
      var px = dir[1] * e2z - dir[2] * e2y, py = dir[2] * e2x - dir[0] * e2z, pz = dir[0] * e2y - dir[1] * e2x;
      var det = e1x * px + e1y * py + e1z * pz;
      if (Math.abs(det) < 1e-12) continue;
      var inv = 1 / det;
      var sx = o[0] - q[i0], sy = o[1] - q[i0 + 1], sz = o[2] - q[i0 + 2];
      var u = (sx * px + sy * py + sz * pz) * inv;
      if (u < 0 || u > 1) continue;
      var qx = sy * e1z - sz * e1y, qy = sz * e1x - sx * e1z, qz = sx * e1y - sy * e1x;
      var w = (dir[0] * qx + dir[1] * qy + dir[2] * qz) * inv;
      if (w < 0 || u + w > 1) continue;
      var dist = (e2x * qx + e2y * qy + e2z * qz) * inv;
      if (dist > 0 && dist < best) { best = dist; bestFace = t; bu = u; bv = w; }
    }
    if (bestFace < 0) return null;
    var weights = [1 - bu - bv, bu, bv];
    var corner = weights.indexOf(Math.max.apply(null, weights));
    return { side: side, vertex: faces[bestFace + corner] };
  }

  // ------------------------------------------------------------ input

  var drag = null;
  canvas.addEventListener("contextmenu", function (e) { e.preventDefault(); });
  canvas.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY,
      pan: e.button === 2 || e.shiftKey, moved: false };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", function (e) {
    if (!drag) return;
    var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (Math.abs(e.clientX - drag.x0) + Math.abs(e.clientY - drag.y0) > 4) drag.moved = true;
    if (drag.pan) {
      var v = halves();
      camera.panX += 2 * dx / (v.w * v.sx);
      camera.panY -= 2 * dy / (v.h * v.sy);
    } else {
      camera.az -= dx * 0.5;
      camera.el = Math.max(-90, Math.min(90, camera.el + dy * 0.5));
    }
    redraw();
  });
  canvas.addEventListener("pointerup", function (e) {
    if (drag && !drag.moved) {
      var hit = pickAt(e.clientX, e.clientY);
      if (hit) { pick = hit; redraw(); }
    }
    drag = null;
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    camera.zoom = Math.max(0.05, Math.min(50, camera.zoom * Math.exp(-e.deltaY * 0.0015)));
    redraw();
  }, { passive: false });
  $("reset").addEventListener("click", function () { resetCamera(); redraw(); });
  $("mode").addEventListener("change", function () { mode = $("mode").value; uploadColors(); redraw(); });
  $("show-landmarks").addEventListener("change", redraw);
  window.addEventListener("keydown", function (e) {
    if (e.key === "r" || e.key === "R") { resetCamera(); redraw(); }
  });
  window.addEventListener("resize", redraw);

  function readHash() {
    var hash = decodeURIComponent(location.hash.replace(/^#/, ""));
    hash.split("&").forEach(function (part) {
      var kv = part.split("=");
      var key = kv[0], value = kv.slice(1).join("=");
      if (key === "pick") {
        var m = /^(src|tgt):(\d+)$/.exec(value);
        var side = m ? SIDE_NAMES.indexOf(m[1]) : -1;
        var vertex = m ? Number(m[2]) : -1;
        if (m && vertex < meshes[side].n) pick = { side: side, vertex: vertex };
        else fail("#pick=" + value + ": give src:ID or tgt:ID with a vertex id below " +
          n1 + " (source) or " + n2 + " (target)");
      } else if (key === "view") {
        var ae = value.split(":").map(Number);
        if (ae.length === 2 && isFinite(ae[0]) && isFinite(ae[1])) {
          camera.az = ae[0]; camera.el = Math.max(-90, Math.min(90, ae[1]));
        } else fail("#view=" + value + ": give AZIMUTH:ELEVATION in degrees, e.g. 30:10");
      } else if (key === "frames") {
        frames = Math.max(0, Math.min(1000, Number(value) || 0));
      } else if (key === "mode") {
        if (value === "position" || value === "pattern" || (value === "error" && errors)) mode = value;
        else fail("#mode=" + value + ": give position, pattern" + (errors ? " or error" : ""));
      }
    });
    $("mode").value = mode;
  }
  window.addEventListener("hashchange", function () { readHash(); uploadColors(); redraw(); });

  // ------------------------------------------------------------ start

  document.title = data.title;
  $("title").textContent = data.title;
  $("name-src").textContent = meshes[0].name + " (source, " + n1 + " vertices)";
  $("name-tgt").textContent = meshes[1].name + " (target, " + n2 + " vertices)";
  if (!errors) {
    var opt = $("mode").querySelector("option[value=error]");
    opt.disabled = true;
    opt.textContent = "error (no GT)";
  }
  $("legend-max").textContent = String(data.error_max);
  (function legend() {
    var c = $("legend-bar").getContext("2d");
    var img = c.createImageData(160, 1);
    for (var x = 0; x < 160; x++) {
      var i = Math.round(x / 159 * 255);
      img.data.set([viridis[3 * i], viridis[3 * i + 1], viridis[3 * i + 2], 255], 4 * x);
    }
    c.putImageData(img, 0, 0);
  })();
  readHash();
  uploadColors();
  draw();
  status.drawn = drawnFractions();
  status.ready = true;
  // Milliseconds since the navigation started (parsing included).
  status.load_ms = performance.now();
  if (frames > 0) {
    // Each frame turns the camera by 3 degrees and waits for the GPU
    // (readPixels), so the time is that of whole frames.
    var probe = new Uint8Array(4);
    var t = performance.now();
    for (var k = 0; k < frames; k++) {
      camera.az += 3;
      draw();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, probe);
    }
    status.frame_ms = (performance.now() - t) / frames;
    camera.az -= 3 * frames;
    lastLogged = "";
    draw();
    // Shown to the user too: #frames=60 is how a desktop browser's frame
    // rate is measured (docs/cli.md).
    $("info").textContent += "  |  " + frames + " orbiting frames: " +
      status.frame_ms.toFixed(1) + " ms each (" + (1000 / status.frame_ms).toFixed(0) + " fps)";
  }
  status.meshes = meshes.map(function (m) { return { name: m.name, n_vertices: m.n, n_faces: m.faces.length / 3 }; });
  publish();
  logStatus();
})();
