// formwork report: the 3-D view. WebGL 1, no libraries. Reads the JSON in
// #fw-data (shapes in the rig frame, z up, metres; colourings as fields),
// draws flat-shaded triangles lit from the eye, seams as lines, and orbits
// and zooms with mouse, wheel and touch. The URL hash picks the colouring and
// the shapes: #colour=KEY&show=target,predicted.
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('fw-data').textContent);
  var canvas = document.getElementById('fw-canvas');
  var gl = canvas.getContext('webgl', { antialias: true }) ||
    canvas.getContext('experimental-webgl');
  if (!gl) {
    document.body.setAttribute('data-viewer', 'no-webgl');
    return;
  }
  document.getElementById('fw-viewer').hidden = false;

  function bytes(b64) {
    var s = atob(b64), u = new Uint8Array(s.length);
    for (var i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
    return u.buffer;
  }
  function hex(h) {
    return [1, 3, 5].map(function (k) { return parseInt(h.substr(k, 2), 16) / 255; });
  }
  var ramp = data.ramp.map(hex), cats = data.panelColours.map(hex);
  function rampAt(t) {
    t = Math.min(1, Math.max(0, isFinite(t) ? t : 1));
    var x = t * (ramp.length - 1), k = Math.min(ramp.length - 2, Math.floor(x)), f = x - k;
    return [0, 1, 2].map(function (c) { return ramp[k][c] + f * (ramp[k + 1][c] - ramp[k][c]); });
  }

  var program = (function () {
    function shader(type, src) {
      var s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    }
    var p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER,
      'attribute vec3 aPos; attribute vec3 aNor; attribute vec3 aCol;' +
      'uniform mat4 uMvp; varying vec3 vNor; varying vec3 vCol;' +
      'void main() { gl_Position = uMvp * vec4(aPos, 1.0); vNor = aNor; vCol = aCol; }'));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER,
      'precision mediump float; uniform vec3 uEye; uniform float uLit;' +
      'varying vec3 vNor; varying vec3 vCol;' +
      'void main() { float l = 1.0; if (uLit > 0.5) l = 0.35 + 0.65 * abs(dot(normalize(vNor), uEye));' +
      ' gl_FragColor = vec4(vCol * l, 1.0); }'));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  })();
  var loc = {
    pos: gl.getAttribLocation(program, 'aPos'),
    nor: gl.getAttribLocation(program, 'aNor'),
    col: gl.getAttribLocation(program, 'aCol'),
    mvp: gl.getUniformLocation(program, 'uMvp'),
    eye: gl.getUniformLocation(program, 'uEye'),
    lit: gl.getUniformLocation(program, 'uLit')
  };
  function buffer(array) {
    var b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, array, gl.STATIC_DRAW);
    return b;
  }

  // Each shape expanded to one vertex per triangle corner, so per-face fields
  // and flat normals need no shared vertices.
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  var shapes = data.shapes.map(function (s) {
    if (!s) return null;
    var p = new Float32Array(bytes(s.positions)), idx = new Uint32Array(bytes(s.indices));
    var n = idx.length, pos = new Float32Array(3 * n), nor = new Float32Array(3 * n);
    for (var t = 0; t < n; t += 3) {
      var a = 3 * idx[t], b = 3 * idx[t + 1], c = 3 * idx[t + 2];
      var u = [p[b] - p[a], p[b + 1] - p[a + 1], p[b + 2] - p[a + 2]];
      var v = [p[c] - p[a], p[c + 1] - p[a + 1], p[c + 2] - p[a + 2]];
      var m = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
      var len = Math.hypot(m[0], m[1], m[2]) || 1;
      for (var k = 0; k < 3; k++) {
        var src = 3 * idx[t + k], dst = 3 * (t + k);
        for (var d = 0; d < 3; d++) {
          pos[dst + d] = p[src + d];
          nor[dst + d] = m[d] / len;
          lo[d] = Math.min(lo[d], p[src + d]);
          hi[d] = Math.max(hi[d], p[src + d]);
        }
      }
    }
    return { name: s.name, p: p, idx: idx, count: n, pos: buffer(pos), nor: buffer(nor),
      col: buffer(new Float32Array(3 * n)), lines: null, lineCount: 0 };
  });
  data.seams.forEach(function (seam) {
    var s = shapes[seam.shape];
    if (!s) return;
    var vs = new Uint32Array(bytes(seam.vertices)), rgb = hex(seam.colour);
    var pairs = [];
    for (var i = 0; i + 1 < vs.length; i++) pairs.push(vs[i], vs[i + 1]);
    if (seam.closed && vs.length > 2) pairs.push(vs[vs.length - 1], vs[0]);
    s.seamData = (s.seamData || []).concat(pairs.map(function (v) {
      return [s.p[3 * v], s.p[3 * v + 1], s.p[3 * v + 2]].concat(rgb);
    }));
  });
  shapes.forEach(function (s) {
    if (!s || !s.seamData) return;
    var flat = new Float32Array(6 * s.seamData.length);
    s.seamData.forEach(function (row, i) { flat.set(row, 6 * i); });
    s.lines = buffer(flat);
    s.lineCount = s.seamData.length;
  });

  // The colouring list: one entry per field key, in the order given.
  var select = document.getElementById('fw-colour'), keys = [];
  data.fields.forEach(function (f) {
    if (!shapes[f.shape] || keys.indexOf(f.key) >= 0) return;
    keys.push(f.key);
    var o = document.createElement('option');
    o.value = f.key;
    o.textContent = f.label;
    select.appendChild(o);
  });
  function colour(key) {
    var fs = data.fields.filter(function (f) { return f.key === key && shapes[f.shape]; });
    var min = Math.min.apply(null, fs.map(function (f) { return f.min; }));
    var max = Math.max.apply(null, fs.map(function (f) { return f.max; }));
    shapes.forEach(function (s, k) {
      if (!s) return;
      var f = fs.filter(function (g) { return g.shape === k; })[0];
      var vals = f ? new Float32Array(bytes(f.values)) : null, col = new Float32Array(3 * s.count);
      for (var i = 0; i < s.count; i++) {
        var rgb = [0.7, 0.7, 0.7];
        if (vals) {
          var v = f.per === 'face' ? vals[Math.floor(i / 3)] : vals[s.idx[i]];
          rgb = f.categorical ? cats[Math.round(v) % cats.length] :
            rampAt(max > min ? (v - min) / (max - min) : 0);
        }
        col.set(rgb, 3 * i);
      }
      gl.bindBuffer(gl.ARRAY_BUFFER, s.col);
      gl.bufferData(gl.ARRAY_BUFFER, col, gl.STATIC_DRAW);
    });
    var legend = document.getElementById('fw-legend'), f0 = fs[0];
    legend.textContent = '';
    if (!f0) return;
    if (f0.categorical) {
      legend.textContent = f0.label + ': ';
      var n = Math.round(max) + 1;
      for (var c = 0; c < n; c++) {
        var sw = document.createElement('span');
        sw.className = 'swatch';
        sw.style.background = data.panelColours[c % cats.length];
        sw.textContent = 'P' + (c + 1);
        legend.appendChild(sw);
      }
    } else {
      var bar = document.createElement('span');
      bar.className = 'bar';
      bar.style.background = 'linear-gradient(to right,' + data.ramp.join(',') + ')';
      legend.appendChild(document.createTextNode(
        f0.label + ': ' + (min * f0.scale).toPrecision(3) + ' '));
      legend.appendChild(bar);
      legend.appendChild(document.createTextNode(' ' + (max * f0.scale).toPrecision(3) + ' ' + f0.unit));
    }
    document.body.setAttribute('data-colour', key);
  }

  // Orbit camera about the shapes' centre, z up.
  var centre = [0, 1, 2].map(function (d) { return 0.5 * (lo[d] + hi[d]); });
  var radius = 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) || 1;
  var cam = { yaw: -1.2, pitch: 0.35, dist: 3.2 * radius };
  function mul(a, b) {
    var r = new Float32Array(16);
    for (var i = 0; i < 4; i++) for (var j = 0; j < 4; j++) {
      var s = 0;
      for (var k = 0; k < 4; k++) s += a[k * 4 + j] * b[i * 4 + k];
      r[i * 4 + j] = s;
    }
    return r;
  }
  function matrices() {
    var cp = Math.cos(cam.pitch);
    var dir = [cp * Math.cos(cam.yaw), cp * Math.sin(cam.yaw), Math.sin(cam.pitch)];
    var eye = [0, 1, 2].map(function (d) { return centre[d] + cam.dist * dir[d]; });
    var f = dir.map(function (x) { return -x; });
    var s = [f[1], -f[0], 0], sl = Math.hypot(s[0], s[1]) || 1;
    s = [s[0] / sl, s[1] / sl, 0];
    var u = [s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]];
    var view = new Float32Array([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
      -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]),
      -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]),
      f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2], 1]);
    var near = Math.max(1e-4, cam.dist - 2 * radius), far = cam.dist + 2 * radius;
    var t = 1 / Math.tan(0.3), aspect = canvas.width / canvas.height;
    var proj = new Float32Array([t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, (far + near) / (near - far), -1,
      0, 0, 2 * far * near / (near - far), 0]);
    return { mvp: mul(proj, view), eye: dir };
  }

  var show = document.getElementById('fw-show-target'), showP = document.getElementById('fw-show-predicted');
  var showSeams = document.getElementById('fw-show-seams');
  show.disabled = !shapes[0];
  showP.disabled = !shapes[1];
  function draw() {
    var m = matrices();
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(0.96, 0.96, 0.96, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.POLYGON_OFFSET_FILL);
    gl.polygonOffset(1, 1);
    gl.useProgram(program);
    gl.uniformMatrix4fv(loc.mvp, false, m.mvp);
    gl.uniform3fv(loc.eye, m.eye);
    [show, showP].forEach(function (box, k) {
      var s = shapes[k];
      if (!s || !box.checked) return;
      gl.uniform1f(loc.lit, 1);
      [[s.pos, loc.pos], [s.nor, loc.nor], [s.col, loc.col]].forEach(function (b) {
        gl.bindBuffer(gl.ARRAY_BUFFER, b[0]);
        gl.enableVertexAttribArray(b[1]);
        gl.vertexAttribPointer(b[1], 3, gl.FLOAT, false, 0, 0);
      });
      gl.drawArrays(gl.TRIANGLES, 0, s.count);
      if (s.lines && showSeams.checked) {
        gl.uniform1f(loc.lit, 0);
        gl.bindBuffer(gl.ARRAY_BUFFER, s.lines);
        gl.vertexAttribPointer(loc.pos, 3, gl.FLOAT, false, 24, 0);
        gl.vertexAttribPointer(loc.col, 3, gl.FLOAT, false, 24, 12);
        gl.disableVertexAttribArray(loc.nor);
        gl.vertexAttrib3f(loc.nor, 0, 0, 1);
        gl.drawArrays(gl.LINES, 0, s.lineCount);
      }
    });
    document.body.setAttribute('data-viewer', 'drawn');
  }
  var pending = false;
  function redraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(function () { pending = false; draw(); });
  }

  function fromHash() {
    var h = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('=');
      if (p[0]) h[decodeURIComponent(p[0])] = decodeURIComponent(p[1] || '');
    });
    if (h.show !== undefined) {
      var list = h.show.split(',');
      show.checked = list.indexOf('target') >= 0;
      showP.checked = list.indexOf('predicted') >= 0;
    } else {
      show.checked = !shapes[1];
      showP.checked = !!shapes[1];
    }
    if (keys.indexOf(h.colour) >= 0) select.value = h.colour;
    colour(select.value);
  }
  select.addEventListener('change', function () { colour(select.value); redraw(); });
  [show, showP, showSeams].forEach(function (b) { b.addEventListener('change', redraw); });
  window.addEventListener('hashchange', function () { fromHash(); redraw(); });

  // Pointer events cover mouse, pen and touch: one pointer orbits, two pinch.
  var pointers = {};
  function spread() {
    var ps = Object.keys(pointers).map(function (k) { return pointers[k]; });
    return ps.length === 2 ? Math.hypot(ps[0].x - ps[1].x, ps[0].y - ps[1].y) : 0;
  }
  canvas.addEventListener('pointerdown', function (e) {
    canvas.setPointerCapture(e.pointerId);
    pointers[e.pointerId] = { x: e.clientX, y: e.clientY };
  });
  canvas.addEventListener('pointermove', function (e) {
    var p = pointers[e.pointerId];
    if (!p) return;
    var before = spread();
    var dx = e.clientX - p.x, dy = e.clientY - p.y;
    pointers[e.pointerId] = { x: e.clientX, y: e.clientY };
    if (Object.keys(pointers).length === 2) {
      var after = spread();
      if (before > 0 && after > 0) cam.dist = Math.max(0.2 * radius, cam.dist * before / after);
    } else {
      cam.yaw -= 0.01 * dx;
      cam.pitch = Math.max(-1.5, Math.min(1.5, cam.pitch + 0.01 * dy));
    }
    redraw();
  });
  function release(e) { delete pointers[e.pointerId]; }
  canvas.addEventListener('pointerup', release);
  canvas.addEventListener('pointercancel', release);
  canvas.addEventListener('wheel', function (e) {
    e.preventDefault();
    cam.dist = Math.max(0.2 * radius, cam.dist * Math.exp(0.001 * e.deltaY));
    redraw();
  }, { passive: false });

  fromHash();
  draw();
})();
