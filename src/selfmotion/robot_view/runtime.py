"""The browser side of the robot view: poses the drawn arm at a frame, plays, and links to other plots.

``RUNTIME_JS`` defines ``window.selfmotionRobotView`` once per page (include it
after plotly.js and before any view is mounted); each view is then mounted by
``selfmotionRobotView.mount(divId, payload)`` with the payload built by
:func:`selfmotion.robot_view.figure.robot_view` (its ``mount_script``). Per
frame the runtime applies each body's placement ``oMb = [R | t]`` to the parts
of that body, sent once in the body's frame (``x_world = R x_body + t``), and
restyles the Plotly traces; the tip marker is the tip frame's origin,
``oMb_tip * tipOffset``.

Linking, both ways, by one DOM event on ``document``:
``new CustomEvent(FRAME_EVENT, {detail: {index, source}})``, where ``index`` is
the position in the caller's series (the row of ``Q`` given to the figure
builder, a curve sample or a time step) and ``source`` the sender's id. A view
dispatches it (``source`` = its div id) whenever its slider moves or it plays,
and poses itself at the frame nearest ``index`` when another sender
dispatches it (a hovered curve point). On a page with several views, a sender
names the view it means by ``detail.target`` (a div id); an event without a
target is taken by every view except when another view sent it (its index
counts the rows of that view's series, not of this one's).

For tests and other scripts, ``selfmotionRobotView.views[divId]`` has
``frame``, ``playing``, ``pose(frame)``, ``play()``, ``pause()``,
``drawnTip(frame)`` (world position, m) and ``partPoints(frame, part)``
(world vertices as ``[xs, ys, zs]``, m).
"""

from __future__ import annotations

#: Name of the DOM event that carries the frame index between the robot view and other plots.
FRAME_EVENT = "selfmotion:frame"

#: The runtime (JavaScript): defines ``window.selfmotionRobotView`` with ``mount(divId, payload)`` and ``views``.
RUNTIME_JS = r"""
(function () {
  "use strict";
  if (window.selfmotionRobotView) return;
  var FRAME_EVENT = "selfmotion:frame";

  function decode(text) {  // base64 little-endian float64, as written by numpy
    var binary = atob(text), bytes = new Uint8Array(binary.length);
    for (var i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    return new Float64Array(bytes.buffer);
  }

  function View(gd, payload) {
    this.gd = gd;
    this.id = gd.id;
    this.payload = payload;
    this.count = payload.frames;
    this.bodies = payload.bodies;
    this.poses = decode(payload.poses);        // (frames, bodies, 12): R row-major, then t
    this.samples = payload.samples;
    this.parts = payload.parts.map(function (part) {
      return {trace: part.trace, body: part.body, local: decode(part.vertices)};
    });
    this.tipOffset = payload.tip.offset;       // 4x4 row-major, tip frame in its body's frame
    this.colors = payload.colors;              // per frame, per part: palette index or -1 (own colour)
    this.frame = 0;
    this.playing = false;
    this.timer = null;
  }

  View.prototype.placement = function (frame, body) {
    var base = (frame * this.bodies + body) * 12, p = this.poses;
    return p.subarray(base, base + 12);
  };

  View.prototype.partPoints = function (frame, index) {
    var part = this.parts[index], m = this.placement(frame, part.body), v = part.local, n = v.length / 3;
    var xs = new Array(n), ys = new Array(n), zs = new Array(n);
    for (var i = 0; i < n; i++) {
      var a = v[3 * i], b = v[3 * i + 1], c = v[3 * i + 2];
      xs[i] = m[0] * a + m[1] * b + m[2] * c + m[9];
      ys[i] = m[3] * a + m[4] * b + m[5] * c + m[10];
      zs[i] = m[6] * a + m[7] * b + m[8] * c + m[11];
    }
    return [xs, ys, zs];
  };

  View.prototype.drawnTip = function (frame) {
    var m = this.placement(frame, this.payload.tip.body), o = this.tipOffset;
    return [0, 1, 2].map(function (r) {
      return m[3 * r] * o[3] + m[3 * r + 1] * o[7] + m[3 * r + 2] * o[11] + m[9 + r];
    });
  };

  View.prototype.frameOf = function (index) {  // the frame whose sample is nearest the series index
    var s = this.samples, lo = 0, hi = s.length - 1;
    while (lo < hi) { var mid = (lo + hi) >> 1; if (s[mid] < index) lo = mid + 1; else hi = mid; }
    if (lo > 0 && Math.abs(s[lo - 1] - index) <= Math.abs(s[lo] - index)) lo -= 1;
    return lo;
  };

  View.prototype.pose = function (frame, options) {
    options = options || {};
    frame = Math.max(0, Math.min(this.count - 1, Math.round(frame)));
    this.frame = frame;
    var payload = this.payload, three = payload.dims === 3, self = this;
    var xs = [], ys = [], zs = [], traces = [], colors = [];
    this.parts.forEach(function (part, index) {
      var points = self.partPoints(frame, index), color = self.colors ? self.colors[frame][index] : -1;
      xs.push(points[0]); ys.push(points[1]); zs.push(points[2]); traces.push(part.trace);
      colors.push(color >= 0 ? payload.palette[color] : payload.parts[index].color);
    });
    if (payload.tip.trace !== null) {  // 2D: the tip is a marker; 3D: a ball among the parts
      var tip = this.drawnTip(frame);
      xs.push([tip[0]]); ys.push([tip[1]]); zs.push([tip[2]]); traces.push(payload.tip.trace);
      colors.push(payload.tip.color);
    }
    var update = three ? {x: xs, y: ys, z: zs} : {x: xs, y: ys};
    if (this.colors) update[three ? "color" : "line.color"] = colors;
    var layout = {};
    if (options.slider !== false) layout["sliders[0].active"] = frame;
    this.moving = true;
    Plotly.update(this.gd, update, layout, traces);  // one redraw for the arm, its colours and the slider
    this.moving = false;
    if (!options.quiet) {
      document.dispatchEvent(new CustomEvent(FRAME_EVENT, {detail: {index: this.samples[frame], frame: frame, source: this.id}}));
    }
  };

  // Playing keeps to payload.fps in real time: a slow renderer skips frames rather than slowing down.
  View.prototype.play = function () {
    if (this.playing) return;
    var self = this;
    this.playing = true;
    if (this.frame >= this.count - 1) this.pose(0);
    var startFrame = this.frame, startTime = performance.now();
    function step(now) {
      if (!self.playing) return;
      var frame = Math.min(self.count - 1, startFrame + Math.floor((now - startTime) * self.payload.fps / 1000));
      if (frame !== self.frame) self.pose(frame);
      if (frame >= self.count - 1) { self.pause(); return; }
      self.timer = requestAnimationFrame(step);
    }
    this.timer = requestAnimationFrame(step);
  };

  View.prototype.pause = function () {
    this.playing = false;
    if (this.timer !== null) cancelAnimationFrame(this.timer);
    this.timer = null;
  };

  var views = {};

  function mount(divId, payload) {
    var gd = document.getElementById(divId);
    if (!gd) throw new Error("selfmotion robot view: no element #" + divId);
    var view = new View(gd, payload);
    views[divId] = view;
    gd.on("plotly_sliderchange", function (event) {
      if (event.interaction && !view.moving) view.pose(event.slider.active, {slider: false});
    });
    gd.on("plotly_buttonclicked", function (event) {
      if (event.button.label === payload.buttons.play) view.play();
      else if (event.button.label === payload.buttons.pause) view.pause();
    });
    document.addEventListener(FRAME_EVENT, function (event) {
      var detail = event.detail || {};
      if (detail.source === divId || typeof detail.index !== "number") return;
      // addressed to another view, or sent by another view (whose index counts rows of another series)
      if (detail.target !== undefined ? detail.target !== divId : !!views[detail.source]) return;
      view.pose(view.frameOf(detail.index), {quiet: true});
    });
    view.pose(0, {quiet: true, slider: false});
    view.ready = true;
    return view;
  }

  window.selfmotionRobotView = {FRAME_EVENT: FRAME_EVENT, views: views, mount: mount};
})();
"""
