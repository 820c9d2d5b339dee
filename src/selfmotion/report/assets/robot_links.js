// Links of the robot views (spec.links.robots = [{id, axis: "arc"|"time", rows, values, points, curve, fig4,
// panel, run}], one entry per view; rows: the rows of the followed series drawn as frames, values: their arc
// length (rad) or time (s), points: their joint-space point (deg, as the 3D plot)).
//   view -> panels: on a selfmotion:frame event sent by the view (slider, play), the 3D cursor (last trace of
//     #joint-space) moves to that configuration and the cursor line (last shape) of #fig4 or of the run's panel
//     to its arc length or time;
//   panels -> view: hovering the followed curve in 3D, #fig4 (for the Fig. 4 curve) or the run's line in its
//     panel sends a selfmotion:frame event addressed to the view (detail.target), which poses the arm there.
window.selfmotionReport.onReady(function (spec) {
  "use strict";
  var report = window.selfmotionReport, guard = report.guard, nearest = report.nearest;
  var FRAME_EVENT = window.selfmotionRobotView.FRAME_EVENT;
  var scene = document.getElementById("joint-space"), fig4 = document.getElementById("fig4");
  var robots = (spec.links.robots || []), byId = {};
  robots.forEach(function (link) { byId[link.id] = link; });
  function firstPoint(ev) { return ev && ev.points && ev.points.length ? ev.points[0] : null; }
  function moveLine(gd, x) {
    if (!gd || !gd.layout.shapes || !gd.layout.shapes.length) return;
    var last = gd.layout.shapes.length - 1, update = {};
    update["shapes[" + last + "].x0"] = x;
    update["shapes[" + last + "].x1"] = x;
    update["shapes[" + last + "].visible"] = true;
    Plotly.relayout(gd, update);
  }
  function position(link, row) {  // the entry of link.rows nearest the series row
    return nearest(link.rows, row);
  }
  document.addEventListener(FRAME_EVENT, guard("robot view frame", function (ev) {
    var detail = ev.detail || {}, link = byId[detail.source];
    if (!link) return;  // not sent by a view (a hover, relayed to the view)
    var k = position(link, detail.index);
    if (k < 0) return;
    var point = link.points[k];
    if (scene) {
      Plotly.restyle(scene, { x: [[point[0]]], y: [[point[1]]], z: [[point[2]]] }, [scene.data.length - 1]);
      report.cursor = point;
    }
    var panel = link.fig4 ? fig4 : (link.panel ? document.getElementById(link.panel) : null);
    if (panel) {
      moveLine(panel, link.values[k]);
      report.robotCursor = { view: link.id, value: link.values[k] };
    }
  }));
  function pose(link, k) {
    if (k < 0) return;
    document.dispatchEvent(new CustomEvent(FRAME_EVENT, { detail: { index: link.rows[k], source: "report", target: link.id } }));
  }
  if (scene) {
    scene.on("plotly_hover", guard("3d hover to robot", function (ev) {
      var p = firstPoint(ev), meta = p && p.data && p.data.meta;
      if (!meta || meta.role !== "curve" || !p.customdata) return;
      var sigma = p.customdata[1];
      if (sigma === null || sigma === undefined) return;
      robots.forEach(function (link) { if (link.curve === meta.curve) pose(link, nearest(link.values, sigma)); });
    }));
  }
  if (fig4) {
    var onFig4 = guard("fig4 to robot", function (ev) {
      var p = firstPoint(ev);
      if (!p) return;
      robots.forEach(function (link) { if (link.fig4) pose(link, nearest(link.values, p.x)); });
    });
    fig4.on("plotly_hover", onFig4);
    fig4.on("plotly_click", onFig4);
  }
  robots.forEach(function (link) {
    var gd = link.panel ? document.getElementById(link.panel) : null;
    if (!gd) return;
    var onPanel = guard("simulation to robot", function (ev) {
      var points = (ev && ev.points) || [];
      for (var i = 0; i < points.length; i++) {
        var meta = points[i].data && points[i].data.meta;
        if (meta && meta.run === link.run) { pose(link, nearest(link.values, points[i].x)); return; }
      }
    });
    gd.on("plotly_hover", onPanel);
    gd.on("plotly_click", onPanel);
  });
});
