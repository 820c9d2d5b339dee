// The page's core: window.selfmotionReport. Loaded first, in the head.
//   figurePlotted(id): called by each figure once Plotly has drawn it;
//   onReady(fn): fn(spec) runs once the document is parsed and every figure in spec.figures is drawn
//     (spec is the JSON data block); failures are recorded in .errors, never thrown at the page;
//   guard(where, fn): an event handler that records, instead of throwing, what goes wrong;
//   nearest(sorted, value): index of the entry of a sorted array nearest to value.
// .ready turns true once every onReady function has run.
(function () {
  "use strict";
  var spec = JSON.parse(document.getElementById("selfmotion-data").textContent);
  var report = { ready: false, links: spec.links, errors: [] };
  var drawn = {}, waiting = [], started = false;
  window.selfmotionReport = report;
  function record(where, err) {
    report.errors.push(where + ": " + err);
    if (window.console) console.warn("selfmotion report:", where, err);
  }
  report.guard = function (where, fn) {
    return function (ev) { try { fn(ev); } catch (err) { record(where, err); } };
  };
  report.nearest = function (sorted, value) {
    var lo = 0, hi = sorted.length - 1;
    if (hi < 0) return -1;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (sorted[mid] < value) lo = mid; else hi = mid; }
    return Math.abs(sorted[hi] - value) < Math.abs(sorted[lo] - value) ? hi : lo;
  };
  function start() {
    if (started || document.readyState === "loading") return;
    if (!spec.figures.every(function (id) { return drawn[id]; })) return;
    started = true;
    waiting.forEach(function (fn) { try { fn(spec); } catch (err) { record("linking", err); } });
    report.ready = true;
  }
  report.onReady = function (fn) { waiting.push(fn); };
  report.figurePlotted = function (id) { drawn[id] = true; start(); };
  document.addEventListener("DOMContentLoaded", start);
  window.addEventListener("unhandledrejection", function (ev) { record("plotting", ev.reason); });
})();
