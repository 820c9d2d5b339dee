// Links between the figures: hovering (or clicking) a 2D panel moves the cursor of the 3D plot
// (#joint-space, its last trace) to that configuration; hovering the Fig. 4 curve in 3D moves the
// cursor line (the last shape) of the Fig. 4 panels (#fig4) to its arc length.
// spec.links.fig4 = {curve, arc_length: [...], points: [[deg x3], ...]};
// spec.links.simulations = [{id, runs: [{t: [...], points: [...]}, ...]}, ...].
window.selfmotionReport.onReady(function (spec) {
  "use strict";
  var report = window.selfmotionReport, guard = report.guard, nearest = report.nearest;
  var scene = document.getElementById("joint-space");
  if (!scene) return;
  function moveCursor(point) {
    if (!point) return;
    Plotly.restyle(scene, { x: [[point[0]]], y: [[point[1]]], z: [[point[2]]] }, [scene.data.length - 1]);
    report.cursor = point;
  }
  function firstPoint(ev) { return ev && ev.points && ev.points.length ? ev.points[0] : null; }
  var fig4 = document.getElementById("fig4"), link4 = spec.links.fig4;
  if (fig4 && link4) {
    var onFig4 = guard("fig4 hover", function (ev) {
      var p = firstPoint(ev);
      if (!p) return;
      var i = nearest(link4.arc_length, p.x);
      if (i >= 0) moveCursor(link4.points[i]);
    });
    fig4.on("plotly_hover", onFig4);
    fig4.on("plotly_click", onFig4);
    var lastShape = fig4.layout.shapes.length - 1;
    scene.on("plotly_hover", guard("3d hover", function (ev) {
      var p = firstPoint(ev), meta = p && p.data && p.data.meta;
      if (!meta || meta.role !== "curve" || meta.curve !== link4.curve || !p.customdata) return;
      var sigma = p.customdata[1];
      if (sigma === null || sigma === undefined) return;
      var update = {};
      update["shapes[" + lastShape + "].x0"] = sigma;
      update["shapes[" + lastShape + "].x1"] = sigma;
      update["shapes[" + lastShape + "].visible"] = true;
      Plotly.relayout(fig4, update);
      report.fig4Cursor = sigma;
    }));
  }
  (spec.links.simulations || []).forEach(function (panel) {
    var gd = document.getElementById(panel.id);
    if (!gd) return;
    var onSimulation = guard("simulation hover", function (ev) {
      var p = firstPoint(ev), meta = p && p.data && p.data.meta;
      if (!meta || meta.run === undefined) return;
      var run = panel.runs[meta.run];
      var i = nearest(run.t, p.x);
      if (i >= 0) moveCursor(run.points[i]);
    });
    gd.on("plotly_hover", onSimulation);
    gd.on("plotly_click", onSimulation);
  });
});
