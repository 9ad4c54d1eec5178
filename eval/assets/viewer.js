// 3D viewer of the sweep report: LiDAR points coloured by label, the ground-truth skeleton and
// each model's predicted skeleton, drawn on a 2D canvas through a perspective orbit camera.
// Data: one JSON script element per viewer, whose id is the viewer element's data-source.
(function () {
  'use strict';

  var WIDTH = 960, HEIGHT = 600, TIMELINE_HEIGHT = 22, FOV = 50 * Math.PI / 180;
  var GRID_COLOR = 'rgb(52,58,70)', SENSOR_COLOR = 'rgb(130,140,155)', HUD_COLOR = 'rgb(200,205,215)';
  var TIMELINE_BG = 'rgb(232,235,240)', CURSOR_COLOR = 'rgb(30,30,30)';

  function rgb(c) { return 'rgb(' + c[0] + ',' + c[1] + ',' + c[2] + ')'; }

  function element(tag, cls, parent) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (parent) parent.appendChild(e);
    return e;
  }

  // Centre and size of the subject: the ground-truth joints of the first frame.
  function subject(data) {
    var gt = data.frames[0].gt, lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (var i = 0; i + 2 < gt.length; i += 3)
      for (var k = 0; k < 3; ++k) {
        lo[k] = Math.min(lo[k], gt[i + k]);
        hi[k] = Math.max(hi[k], gt[i + k]);
      }
    var size = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1.0);
    return { centre: [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2], size: size, floor: lo[2] };
  }

  function Viewer(root, data) {
    this.data = data;
    this.frame = 0;
    this.playing = false;
    this.subject = subject(data);
    this.droppedColor = rgb(data.dropped_color);
    this.labelColor = {};
    for (var i = 0; i < data.labels.length; ++i) this.labelColor[data.labels[i].id] = rgb(data.labels[i].color);
    this.build(root);
    this.resetCamera();
    this.draw();
  }

  // Canvas, controls, timeline and legend.
  Viewer.prototype.build = function (root) {
    var self = this, n = this.data.frames.length;
    var ratio = window.devicePixelRatio || 1;
    this.canvas = element('canvas', 'view', root);
    this.canvas.width = Math.round(WIDTH * ratio);
    this.canvas.height = Math.round(HEIGHT * ratio);
    this.canvas.style.width = WIDTH + 'px';
    this.canvas.tabIndex = 0;
    this.ctx = this.canvas.getContext('2d');
    this.ctx.setTransform(ratio, 0, 0, ratio, 0, 0);

    var controls = element('div', 'controls', root);
    this.playButton = element('button', 'play', controls);
    this.playButton.type = 'button';
    this.playButton.textContent = 'Play';
    this.slider = element('input', '', controls);
    this.slider.type = 'range';
    this.slider.min = 0;
    this.slider.max = n - 1;
    this.slider.step = 1;
    this.slider.value = 0;
    this.frameLabel = element('span', 'frame', controls);
    var reset = element('button', 'reset', controls);
    reset.type = 'button';
    reset.textContent = 'Reset view';

    this.timeline = element('canvas', 'timeline', root);
    this.timeline.width = Math.round(WIDTH * ratio);
    this.timeline.height = Math.round(TIMELINE_HEIGHT * ratio);
    this.timeline.style.width = WIDTH + 'px';
    this.tctx = this.timeline.getContext('2d');
    this.tctx.setTransform(ratio, 0, 0, ratio, 0, 0);

    this.buildLegend(element('div', 'legend', root));

    this.playButton.addEventListener('click', function () { self.setPlaying(!self.playing); });
    this.slider.addEventListener('input', function () { self.setFrame(parseInt(self.slider.value, 10)); });
    reset.addEventListener('click', function () { self.resetCamera(); self.draw(); });
    this.bindMouse();
    this.bindTimeline();
    this.canvas.addEventListener('keydown', function (e) {
      if (e.key === ' ') self.setPlaying(!self.playing);
      else if (e.key === 'ArrowRight') self.setFrame(Math.min(self.frame + 1, n - 1));
      else if (e.key === 'ArrowLeft') self.setFrame(Math.max(self.frame - 1, 0));
      else return;
      e.preventDefault();
    });
  };

  // Labels that occur in some frame, then the skeletons, then the dropped-frame mark.
  Viewer.prototype.buildLegend = function (legend) {
    var used = {}, frames = this.data.frames;
    for (var f = 0; f < frames.length; ++f)
      for (var i = 0; i < frames[f].labels.length; ++i) used[frames[f].labels[i]] = true;
    function item(color, text) {
      var it = element('span', 'item', legend);
      element('span', 'swatch', it).style.background = color;
      element('span', '', it).textContent = text;
    }
    for (var k = 0; k < this.data.labels.length; ++k) {
      var l = this.data.labels[k];
      if (used[l.id]) item(rgb(l.color), 'points: ' + l.name);
    }
    item(rgb(this.data.gt_color), 'ground truth');
    for (var m = 0; m < this.data.models.length; ++m)
      item(rgb(this.data.models[m].color), 'prediction: ' + this.data.models[m].name);
    item(this.droppedColor, 'dropped frame');
  };

  Viewer.prototype.resetCamera = function () {
    var c = this.subject.centre;
    this.target = c.slice();
    // From the sensor's side (the origin), turned a little so depth shows, slightly above.
    this.yaw = Math.atan2(-c[1], -c[0]) + 0.6;
    if (!isFinite(this.yaw) || (c[0] === 0 && c[1] === 0)) this.yaw = 0.6;
    this.pitch = 0.3;
    this.distance = Math.max(2.0, 1.9 * this.subject.size);
  };

  // Camera basis: eye position, right, up and forward unit vectors.
  Viewer.prototype.basis = function () {
    var cp = Math.cos(this.pitch), sp = Math.sin(this.pitch), cy = Math.cos(this.yaw), sy = Math.sin(this.yaw);
    var t = this.target, d = this.distance;
    return {
      eye: [t[0] + d * cp * cy, t[1] + d * cp * sy, t[2] + d * sp],
      right: [-sy, cy, 0],
      up: [-sp * cy, -sp * sy, cp],
      forward: [-cp * cy, -cp * sy, -sp],
      focal: (HEIGHT / 2) / Math.tan(FOV / 2)
    };
  };

  // Screen position [x, y, depth] of a world point, or null behind the camera or not a number
  // (a prediction's missing joint is null).
  function project(b, x, y, z) {
    if (!(Number.isFinite(x) && Number.isFinite(y) && Number.isFinite(z))) return null;
    var dx = x - b.eye[0], dy = y - b.eye[1], dz = z - b.eye[2];
    var depth = dx * b.forward[0] + dy * b.forward[1] + dz * b.forward[2];
    if (depth < 0.05) return null;
    var s = b.focal / depth;
    return [WIDTH / 2 + s * (dx * b.right[0] + dy * b.right[1] + dz * b.right[2]),
            HEIGHT / 2 - s * (dx * b.up[0] + dy * b.up[1] + dz * b.up[2]), depth];
  }

  Viewer.prototype.drawGrid = function (b) {
    var ctx = this.ctx, c = this.subject.centre, z = this.subject.floor, steps = 24;
    ctx.strokeStyle = GRID_COLOR;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (var i = -6; i <= 6; ++i)
      for (var axis = 0; axis < 2; ++axis)
        for (var s = 0; s < steps; ++s) {
          var u0 = -6 + 12 * s / steps, u1 = -6 + 12 * (s + 1) / steps;
          var p = axis ? project(b, Math.round(c[0]) + i, Math.round(c[1]) + u0, z)
                       : project(b, Math.round(c[0]) + u0, Math.round(c[1]) + i, z);
          var q = axis ? project(b, Math.round(c[0]) + i, Math.round(c[1]) + u1, z)
                       : project(b, Math.round(c[0]) + u1, Math.round(c[1]) + i, z);
          if (!p || !q) continue;
          ctx.moveTo(p[0], p[1]);
          ctx.lineTo(q[0], q[1]);
        }
    ctx.stroke();
    var o = project(b, 0, 0, 0);
    if (o) {
      ctx.fillStyle = SENSOR_COLOR;
      ctx.fillRect(Math.round(o[0]) - 4, Math.round(o[1]) - 1, 9, 3);
      ctx.fillRect(Math.round(o[0]) - 1, Math.round(o[1]) - 4, 3, 9);
      ctx.font = '11px sans-serif';
      ctx.fillText('sensor', Math.round(o[0]) + 7, Math.round(o[1]) - 6);
    }
  };

  // Points as small squares on whole pixels, so each shows exactly its label's colour.
  Viewer.prototype.drawPoints = function (b, frame) {
    var ctx = this.ctx, pts = frame.points, labels = frame.labels, current = null;
    for (var i = 0; 3 * i + 2 < pts.length; ++i) {
      var p = project(b, pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
      if (!p) continue;
      var color = this.labelColor[labels[i]] || 'rgb(150,150,150)';
      if (color !== current) {
        ctx.fillStyle = color;
        current = color;
      }
      var size = p[2] < 8 ? 3 : 2;
      ctx.fillRect(Math.round(p[0]) - 1, Math.round(p[1]) - 1, size, size);
    }
  };

  Viewer.prototype.drawSkeleton = function (b, joints, color) {
    var ctx = this.ctx, parents = this.data.parents, screen = [];
    for (var j = 0; j < parents.length; ++j) screen.push(project(b, joints[3 * j], joints[3 * j + 1], joints[3 * j + 2]));
    ctx.strokeStyle = color;
    ctx.fillStyle = color;
    ctx.lineWidth = 3;
    ctx.lineCap = 'round';
    ctx.beginPath();
    for (var k = 1; k < parents.length; ++k) {
      var a = screen[k], p = screen[parents[k]];
      if (!a || !p) continue;
      ctx.moveTo(p[0], p[1]);
      ctx.lineTo(a[0], a[1]);
    }
    ctx.stroke();
    for (var i = 0; i < screen.length; ++i) {
      if (!screen[i]) continue;
      ctx.beginPath();
      ctx.arc(screen[i][0], screen[i][1], 3.5, 0, 2 * Math.PI);
      ctx.fill();
    }
  };

  Viewer.prototype.draw = function () {
    var ctx = this.ctx, data = this.data, frame = data.frames[this.frame], b = this.basis();
    ctx.fillStyle = rgb(data.background);
    ctx.fillRect(0, 0, WIDTH, HEIGHT);
    this.drawGrid(b);
    this.drawPoints(b, frame);
    this.drawSkeleton(b, frame.gt, rgb(data.gt_color));
    var missing = [];
    for (var m = 0; m < data.models.length; ++m) {
      var joints = frame.pred[data.models[m].name];
      if (joints) this.drawSkeleton(b, joints, rgb(data.models[m].color));
      else missing.push(data.models[m].name);
    }
    // Frame, time and what this frame lacks.
    ctx.font = '13px sans-serif';
    ctx.fillStyle = HUD_COLOR;
    var text = 'frame ' + (this.frame + 1) + ' / ' + data.frames.length + '   t = ' + frame.t.toFixed(3) + ' s   ' +
               (frame.points.length / 3) + ' points';
    ctx.fillText(text, 12, 20);
    if (missing.length) ctx.fillText('no prediction: ' + missing.join(', '), 12, 40);
    if (frame.dropped) {
      ctx.fillStyle = this.droppedColor;
      ctx.fillRect(WIDTH - 150, 8, 138, 24);
      ctx.fillStyle = 'rgb(255,240,240)';
      ctx.font = 'bold 13px sans-serif';
      ctx.fillText('DROPPED FRAME', WIDTH - 139, 25);
    }
    this.slider.value = this.frame;
    this.frameLabel.textContent = 'frame ' + (this.frame + 1) + ' / ' + data.frames.length + ', t = ' +
                                  frame.t.toFixed(3) + ' s' + (frame.dropped ? ' (dropped)' : '');
    this.drawTimeline();
  };

  // One tick per dropped frame and a cursor at the current one.
  Viewer.prototype.drawTimeline = function () {
    var ctx = this.tctx, frames = this.data.frames, n = frames.length;
    var w = Math.max(2, WIDTH / n);
    ctx.fillStyle = TIMELINE_BG;
    ctx.fillRect(0, 0, WIDTH, TIMELINE_HEIGHT);
    ctx.fillStyle = this.droppedColor;
    for (var i = 0; i < n; ++i)
      if (frames[i].dropped) ctx.fillRect(Math.floor(i * WIDTH / n), 3, Math.ceil(w), TIMELINE_HEIGHT - 6);
    ctx.fillStyle = CURSOR_COLOR;
    ctx.fillRect(Math.floor((this.frame + 0.5) * WIDTH / n) - 1, 0, 3, TIMELINE_HEIGHT);
  };

  Viewer.prototype.setFrame = function (f) {
    if (!(f >= 0 && f < this.data.frames.length)) return;
    this.frame = f;
    this.draw();
  };

  // Plays at the file's frame rate, looping at the end.
  Viewer.prototype.setPlaying = function (on) {
    var self = this;
    this.playing = on;
    this.playButton.textContent = on ? 'Pause' : 'Play';
    if (!on) return;
    var last = null, period = 1000 / this.data.fps;
    function step(now) {
      if (!self.playing) return;
      if (last === null) last = now;
      if (now - last >= period) {
        last += period * Math.floor((now - last) / period);
        self.setFrame((self.frame + 1) % self.data.frames.length);
      }
      window.requestAnimationFrame(step);
    }
    window.requestAnimationFrame(step);
  };

  // Drag orbits (shift or right button pans), wheel zooms, double-click resets.
  Viewer.prototype.bindMouse = function () {
    var self = this, canvas = this.canvas, drag = null;
    canvas.addEventListener('contextmenu', function (e) { e.preventDefault(); });
    canvas.addEventListener('pointerdown', function (e) {
      drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
      canvas.focus();
      canvas.setPointerCapture(e.pointerId);
      canvas.style.cursor = 'grabbing';
    });
    canvas.addEventListener('pointermove', function (e) {
      if (!drag) return;
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      if (drag.pan) {
        var b = self.basis(), s = self.distance * 0.0016;
        for (var k = 0; k < 3; ++k) self.target[k] += (-dx * b.right[k] + dy * b.up[k]) * s;
      } else {
        self.yaw -= dx * 0.008;
        self.pitch = Math.max(-1.5, Math.min(1.5, self.pitch + dy * 0.008));
      }
      self.draw();
    });
    function end() {
      drag = null;
      canvas.style.cursor = '';
    }
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', end);
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      self.distance = Math.max(0.3, Math.min(300, self.distance * Math.exp(e.deltaY * 0.0015)));
      self.draw();
    }, { passive: false });
    canvas.addEventListener('dblclick', function () { self.resetCamera(); self.draw(); });
  };

  // Clicking or dragging on the timeline seeks.
  Viewer.prototype.bindTimeline = function () {
    var self = this, t = this.timeline, down = false;
    function seek(e) {
      var r = t.getBoundingClientRect(), n = self.data.frames.length;
      var f = Math.floor((e.clientX - r.left) / Math.max(1, r.width) * n);
      self.setFrame(Math.max(0, Math.min(n - 1, f)));
    }
    t.addEventListener('pointerdown', function (e) { down = true; t.setPointerCapture(e.pointerId); seek(e); });
    t.addEventListener('pointermove', function (e) { if (down) seek(e); });
    t.addEventListener('pointerup', function () { down = false; });
  };

  var roots = document.querySelectorAll('.viewer[data-source]');
  for (var i = 0; i < roots.length; ++i) {
    try {
      var source = document.getElementById(roots[i].getAttribute('data-source'));
      new Viewer(roots[i], JSON.parse(source.textContent));
    } catch (err) {
      var msg = element('p', 'error', roots[i]);
      msg.textContent = 'viewer failed: ' + err.message;
    }
  }
})();
