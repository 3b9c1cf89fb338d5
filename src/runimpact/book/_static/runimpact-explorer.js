/*
 * runimpact explorer: client-side view of a precomputed parameter grid.
 *
 * The HTML block written by runimpact.widgets.Explorer.to_html() holds the
 * grid as JSON (<script type="application/json" class="rie-data">), one
 * <input type="range"> per control (disabled until this script runs), an SVG
 * plot and a metrics table drawn in Python for the default parameters.  This
 * script enables the sliders and, on every "input" event, redraws the SVG
 * (axes, tick labels, legend, curves) and the metrics from the grid point
 * that the sliders select.  No kernel and no network are used.
 *
 * Loaded either inline (in the HTML block) or as a file (the book adds it
 * with html_js_files); the second copy to load does nothing.
 */
(function () {
  "use strict";
  var VERSION = 1;
  if (window.runimpactExplorer && window.runimpactExplorer.version >= VERSION) {
    return;
  }

  var SVGNS = "http://www.w3.org/2000/svg";
  var W = 640, H = 360, ML = 64, MR = 16, MT = 16, MB = 48;
  var PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7",
                 "#E69F00", "#56B4E9", "#000000", "#F0E442"];

  /* Format like Python's "%.4g" (null/NaN -> em dash). */
  function fmt(v) {
    if (typeof v === "boolean") { return v ? "True" : "False"; }
    if (v === null || v === undefined || typeof v !== "number" || !isFinite(v)) {
      return typeof v === "string" ? v : "\u2014";
    }
    if (v === 0) { return "0"; }
    var e = Math.floor(Math.log10(Math.abs(Number(v.toPrecision(4)))));
    var s;
    if (e < -4 || e >= 4) {
      s = v.toExponential(3).replace(/\.?0+e/, "e");
      s = s.replace(/e([+-])(\d)$/, "e$10$2");
    } else {
      s = v.toFixed(Math.max(0, 3 - e));
      if (s.indexOf(".") >= 0) { s = s.replace(/\.?0+$/, ""); }
    }
    return s === "-0" ? "0" : s;
  }

  function node(name, attrs, text) {
    var el = document.createElementNS(SVGNS, name);
    for (var k in attrs) {
      if (Object.prototype.hasOwnProperty.call(attrs, k)) { el.setAttribute(k, attrs[k]); }
    }
    if (text !== undefined) { el.textContent = text; }
    return el;
  }

  function r1(v) { return (Math.round(v * 10) / 10).toFixed(1); }

  function draw(svg, data, index, clipId) {
    var pt = data.points[index];
    var x = pt.x || data.x;
    var x0 = data.xRange[0], x1 = data.xRange[1];
    var y0 = data.yRange[0], y1 = data.yRange[1];
    var pw = W - ML - MR, ph = H - MT - MB;
    function sx(v) { return ML + (v - x0) * pw / ((x1 - x0) || 1); }
    function sy(v) { return MT + ph - (v - y0) * ph / ((y1 - y0) || 1); }
    var i, j;

    while (svg.firstChild) { svg.removeChild(svg.firstChild); }
    var axes = node("g", {"class": "rie-axes", fill: "none", stroke: "currentColor"});
    for (i = 0; i < data.xTicks.length; i++) {
      axes.appendChild(node("line", {x1: r1(sx(data.xTicks[i])), y1: MT,
        x2: r1(sx(data.xTicks[i])), y2: MT + ph, "stroke-opacity": "0.12"}));
    }
    for (i = 0; i < data.yTicks.length; i++) {
      axes.appendChild(node("line", {x1: ML, y1: r1(sy(data.yTicks[i])),
        x2: ML + pw, y2: r1(sy(data.yTicks[i])), "stroke-opacity": "0.12"}));
    }
    axes.appendChild(node("rect", {x: ML, y: MT, width: pw, height: ph, "stroke-opacity": "0.6"}));
    svg.appendChild(axes);

    var ticks = node("g", {"class": "rie-ticks", fill: "currentColor", "font-size": "12"});
    for (i = 0; i < data.xTicks.length; i++) {
      ticks.appendChild(node("text", {x: r1(sx(data.xTicks[i])), y: MT + ph + 16,
        "text-anchor": "middle"}, data.xTickLabels ? data.xTickLabels[i] : fmt(data.xTicks[i])));
    }
    for (i = 0; i < data.yTicks.length; i++) {
      ticks.appendChild(node("text", {x: ML - 6, y: r1(sy(data.yTicks[i]) + 4),
        "text-anchor": "end"}, fmt(data.yTicks[i])));
    }
    ticks.appendChild(node("text", {"class": "rie-xlabel", x: ML + pw / 2, y: H - 8,
      "text-anchor": "middle", "font-size": "13"}, data.xLabel));
    ticks.appendChild(node("text", {"class": "rie-ylabel",
      transform: "translate(14 " + (MT + ph / 2) + ") rotate(-90)",
      "text-anchor": "middle", "font-size": "13"}, data.yLabel));
    svg.appendChild(ticks);

    var defs = node("defs", {});
    var clip = node("clipPath", {id: clipId});
    clip.appendChild(node("rect", {x: ML, y: MT, width: pw, height: ph}));
    defs.appendChild(clip);
    svg.appendChild(defs);

    var curves = node("g", {"class": "rie-curves", fill: "none", "stroke-width": "2",
      "clip-path": "url(#" + clipId + ")"});
    for (j = 0; j < pt.y.length; j++) {
      var y = pt.y[j], d = [];
      for (i = 0; i < x.length; i++) { d.push(r1(sx(x[i])) + "," + r1(sy(y[i]))); }
      curves.appendChild(node("path", {"class": "rie-curve", "data-curve": j,
        stroke: PALETTE[j % PALETTE.length], d: "M" + d.join(" L")}));
    }
    svg.appendChild(curves);

    var legend = node("g", {"class": "rie-legend", "font-size": "12", fill: "currentColor"});
    for (j = 0; j < data.curves.length; j++) {
      var ly = MT + 14 + 16 * j, lx = ML + pw - 8;
      legend.appendChild(node("line", {x1: lx - 22, y1: ly - 4, x2: lx - 4, y2: ly - 4,
        stroke: PALETTE[j % PALETTE.length], "stroke-width": "2"}));
      legend.appendChild(node("text", {x: lx - 26, y: ly, "text-anchor": "end"}, data.curves[j]));
    }
    svg.appendChild(legend);
  }

  function mount(root) {
    if (!root || root.getAttribute("data-rie-mounted") === "1") { return; }
    var script = root.querySelector("script.rie-data");
    var svg = root.querySelector("svg.rie-plot");
    if (!script || !svg) { return; }
    var data;
    try {
      data = JSON.parse(script.textContent);
    } catch (err) {
      if (window.console) { window.console.error("runimpact explorer: bad JSON", err); }
      return;
    }
    root.setAttribute("data-rie-mounted", "1");
    var sliders = root.querySelectorAll("input.rie-slider");
    var outputs = root.querySelectorAll("output.rie-value");
    var cells = root.querySelectorAll("td.rie-metric");
    var clipId = (root.id || "rie") + "-clip";

    function update() {
      var index = 0;
      for (var c = 0; c < data.controls.length; c++) {
        var ctl = data.controls[c];
        var k = Math.max(0, Math.min(ctl.values.length - 1, parseInt(sliders[c].value, 10) || 0));
        index = index * ctl.values.length + k;
        var text = fmt(ctl.values[k]);
        if (outputs[c]) { outputs[c].textContent = text; }
        sliders[c].setAttribute("aria-valuetext", text);
      }
      draw(svg, data, index, clipId);
      var m = data.points[index].m;
      for (var i = 0; i < cells.length; i++) {
        var mi = parseInt(cells[i].getAttribute("data-metric"), 10);
        cells[i].textContent = fmt(m[mi]);
      }
      root.setAttribute("data-rie-index", String(index));
    }

    for (var s = 0; s < sliders.length; s++) {
      sliders[s].disabled = false;
      sliders[s].addEventListener("input", update);
      sliders[s].addEventListener("change", update);
    }
    var note = root.querySelector(".rie-nojs");
    if (note) { note.style.display = "none"; }
    update();
  }

  function mountAll() {
    var roots = document.querySelectorAll("div.rie-root");
    for (var i = 0; i < roots.length; i++) { mount(roots[i]); }
  }

  window.runimpactExplorer = {version: VERSION, mount: mount, mountAll: mountAll, format: fmt};

  var queue = window.runimpactExplorerQueue || [];
  window.runimpactExplorerQueue = [];
  for (var q = 0; q < queue.length; q++) { mount(document.getElementById(queue[q])); }
  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", mountAll);
  } else {
    mountAll();
  }
})();
