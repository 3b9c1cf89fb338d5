"""Unit tests of runimpact.book.widgets (the static-HTML explorer)."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from runimpact.book import widgets
from runimpact.book.widgets import WIDGET_VIEW_MIME, decimate_indices, explorer

T = np.linspace(0.0, 0.25, 2001)  # s


def impact(k, c):
    """Toy force (N) with a sharp peak whose height and time depend on k, c."""
    t_peak = 0.02 + 0.002 * c
    f = k * np.exp(-(((T - t_peak) / 0.003) ** 2)) + 0.1 * np.sin(np.pi * T / 0.25)
    return {
        "x": 1e3 * T,
        "curves": {"force": f, "half": 0.5 * f},
        "metrics": {"peak (N)": float(f.max()), "t_peak (ms)": 1e3 * float(T[f.argmax()])},
    }


GRID = {"k": [1.0, 2.0, 3.0], "c": [0, 1, 2, 3]}


def make(**kwargs):
    args = dict(x_label="time (ms)", y_label="force (N)", title="Impact")
    args.update(kwargs)
    return explorer(impact, GRID, **args)


def parsed(ex):
    return json.loads(ex.to_json())


# ----------------------------------------------------------------- grid ----
def test_compute_called_once_per_grid_point_in_row_major_order():
    calls = []

    def compute(k, c):
        calls.append((k, c))
        return impact(k, c)

    ex = explorer(compute, GRID, x_label="t", y_label="F", title="T")
    assert ex.n_points == 12
    assert calls == [(k, c) for k in GRID["k"] for c in GRID["c"]]
    data = parsed(ex)
    assert len(data["points"]) == 12
    # point_index agrees with the order of the points
    i = ex.point_index(k=3.0, c=1)
    assert i == 2 * 4 + 1
    assert data["points"][i]["m"][0] == pytest.approx(impact(3.0, 1)["metrics"]["peak (N)"], rel=1e-3)


def test_defaults_are_middle_values_unless_given():
    ex = make()
    data = parsed(ex)
    assert [c["default"] for c in data["controls"]] == [1, 1]
    ex2 = make(defaults={"c": 3})
    assert parsed(ex2)["controls"][1]["default"] == 3
    assert ex2.default_params() == {"k": 2.0, "c": 3}


def test_json_content_is_compact_and_rounded():
    ex = make(labels={"k": "k (kN/m)"})
    text = ex.to_json()
    data = json.loads(text)
    assert data["title"] == "Impact"
    assert data["xLabel"] == "time (ms)" and data["yLabel"] == "force (N)"
    assert data["curves"] == ["force", "half"]
    assert data["metrics"] == ["peak (N)", "t_peak (ms)"]
    assert data["controls"][0] == {"name": "k", "label": "k (kN/m)", "values": [1.0, 2.0, 3.0],
                                   "default": 1}
    assert " " not in text.replace("k (kN/m)", "").replace("force (N)", "").replace(
        "time (ms)", "").replace("peak (N)", "").replace("t_peak (ms)", "")
    # every number has at most 4 significant digits
    for token in re.findall(r"-?\d+\.?\d*(?:e[+-]?\d+)?", text):
        mantissa = token.lstrip("-").split("e")[0].replace(".", "").lstrip("0")
        assert len(mantissa) <= 4, token


def test_curves_decimated_to_max_points_and_peak_kept():
    ex = make(max_points=120)
    data = parsed(ex)
    for i, point in enumerate(data["points"]):
        x = point.get("x", data["x"])
        assert 2 <= len(x) <= 120
        for y in point["y"]:
            assert len(y) == len(x)
        # the sharp peak survives decimation (rounded to 4 digits)
        assert max(point["y"][0]) == pytest.approx(point["m"][0], rel=1e-3)
    # x is sorted and spans the original range
    x = data["points"][0].get("x", data["x"])
    assert x[0] == 0 and x[-1] == 250 and x == sorted(x)


def test_decimate_indices():
    y = np.zeros(10_000)
    y[4321] = 5.0
    y[777] = -3.0
    keep = decimate_indices([y], 100)
    assert len(keep) <= 100
    assert {0, 777, 4321, 9999} <= set(keep.tolist())
    assert np.all(np.diff(keep) > 0)
    assert decimate_indices([np.arange(50.0)], 400).tolist() == list(range(50))


def test_shared_x_when_identical():
    def compute(a):
        x = np.linspace(0, 1, 50)
        return {"x": x, "curves": {"y": a * x}}

    data = parsed(explorer(compute, {"a": [1, 2]}, x_label="x", y_label="y", title="t"))
    assert data["x"] is not None and len(data["x"]) == 50
    assert all("x" not in p for p in data["points"])
    assert data["metrics"] == [] and data["points"][0]["m"] == []


def test_axis_ranges_cover_every_grid_point():
    data = parsed(make())
    y_max = max(max(max(y) for y in p["y"]) for p in data["points"])
    assert data["yRange"][0] <= 0 and data["yRange"][1] >= y_max
    assert data["yTicks"][0] >= data["yRange"][0] and data["yTicks"][-1] <= data["yRange"][1]
    assert data["xRange"] == [0, 250]


def test_nan_metric_is_null_and_shown_as_dash():
    def compute(a):
        x = np.linspace(0, 1, 20)
        return {"x": x, "curves": {"y": a * x}, "metrics": {"m": math.nan}}

    ex = explorer(compute, {"a": [1, 2]}, x_label="x", y_label="y", title="t")
    assert parsed(ex)["points"][0]["m"] == [None]
    assert "\u2014" in ex.to_html()


# ---------------------------------------------------------------- errors ----
@pytest.mark.parametrize(
    ("controls", "match"),
    [
        ({}, "at least one parameter"),
        ({"k": []}, "control 'k' has no values"),
        ({"k": [1, 1]}, "control 'k' has repeated values"),
        ({"k": [1.0, float("nan")]}, "control 'k' has a non-finite value"),
        ({"k": "abc"}, "control 'k'"),
    ],
)
def test_bad_controls(controls, match):
    with pytest.raises((ValueError, TypeError), match=match):
        explorer(impact, controls, x_label="x", y_label="y", title="t")


def test_grid_larger_than_limit_is_refused():
    big = {"k": list(range(50)), "c": list(range(50))}
    with pytest.raises(ValueError, match=r"2500 points.*max_grid=2000"):
        explorer(impact, big, x_label="x", y_label="y", title="t")
    with pytest.raises(ValueError, match="max_grid=10"):
        explorer(impact, GRID, x_label="x", y_label="y", title="t", max_grid=10)


def test_mismatched_curve_length_names_the_curve():
    def compute(a):
        return {"x": np.arange(10.0), "curves": {"good": np.ones(10), "short": np.ones(9)}}

    with pytest.raises(ValueError, match=r"compute\(a=1\): curve 'short' has shape \(9,\)"):
        explorer(compute, {"a": [1, 2]}, x_label="x", y_label="y", title="t")


def test_nan_in_curve_names_the_curve_and_point():
    def compute(a):
        y = np.ones(10)
        if a == 2:
            y[3] = np.nan
        return {"x": np.arange(10.0), "curves": {"GRF": y}}

    with pytest.raises(ValueError, match=r"compute\(a=2\): curve 'GRF' contains 1 NaN"):
        explorer(compute, {"a": [1, 2]}, x_label="x", y_label="y", title="t")


def test_nan_in_x_and_missing_keys():
    with pytest.raises(ValueError, match="'x' contains NaN"):
        explorer(lambda a: {"x": [0, np.nan, 2], "curves": {"y": [1, 2, 3]}},
                 {"a": [1]}, x_label="x", y_label="y", title="t")
    with pytest.raises(ValueError, match="no 'curves' entry"):
        explorer(lambda a: {"x": [0, 1]}, {"a": [1]}, x_label="x", y_label="y", title="t")
    with pytest.raises(TypeError, match="expected a mapping"):
        explorer(lambda a: [1, 2], {"a": [1]}, x_label="x", y_label="y", title="t")
    with pytest.raises(TypeError, match="compute must be callable"):
        explorer(None, {"a": [1]}, x_label="x", y_label="y", title="t")


def test_inconsistent_curves_or_metrics_across_grid():
    def labels(a):
        return {"x": [0, 1], "curves": {f"y{a}": [0, a]}}

    with pytest.raises(ValueError, match="curve labels"):
        explorer(labels, {"a": [1, 2]}, x_label="x", y_label="y", title="t")

    def metrics(a):
        m = {"peak": 1.0} if a == 1 else {}
        return {"x": [0, 1], "curves": {"y": [0, a]}, "metrics": m}

    with pytest.raises(ValueError, match=r"compute\(a=2\): metric\(s\) \['peak'\] missing"):
        explorer(metrics, {"a": [1, 2]}, x_label="x", y_label="y", title="t")


def test_bad_defaults_and_labels():
    with pytest.raises(ValueError, match="default for control 'k' is 7"):
        make(defaults={"k": 7})
    with pytest.raises(ValueError, match="unknown control 'z'"):
        make(defaults={"z": 1})
    with pytest.raises(ValueError, match="unknown control"):
        make(labels={"z": "zz"})
    ex = make()
    with pytest.raises(ValueError, match="control 'k': 9 is not one of"):
        ex.point_index(k=9)


# ------------------------------------------------------- representations ----
def test_mimebundle_is_the_html_block_only():
    """No ipywidgets view: a reopened notebook would show "model not found"
    for it, while the HTML block redraws in the page with or without a kernel."""
    ex = make()
    bundle = ex._repr_mimebundle_()
    assert set(bundle) == {"text/plain", "text/html"}
    assert WIDGET_VIEW_MIME not in bundle
    assert "Impact" in bundle["text/plain"] and "12 points" in bundle["text/plain"]


def test_html_block_is_self_contained(monkeypatch):
    monkeypatch.delenv("RUNIMPACT_EXPLORER_JS", raising=False)
    html = make(defaults={"k": 3.0}).to_html()
    assert html.count('<input type="range" class="rie-slider"') == 2
    assert 'class="rie-data"' in html
    # grid JSON embedded and parseable
    m = re.search(r'<script type="application/json" class="rie-data">(.*?)</script>', html, re.S)
    payload = json.loads(m.group(1).replace("<\\/", "</"))
    assert len(payload["points"]) == 12
    # static fallback: curves for the default point, axis labels, metrics
    assert html.count('class="rie-curve"') == 2
    assert re.search(r'<path class="rie-curve" data-curve="0" stroke="#[0-9A-F]{6}" d="M[\d.]+,', html)
    assert "time (ms)" in html and "force (N)" in html
    peak = impact(3.0, 1)["metrics"]["peak (N)"]
    assert f"{peak:.4g}" in html
    # the script comes inline by default, and the bootstrap mounts the block
    assert "window.runimpactExplorer" in html
    assert widgets.javascript_source() in html.replace("<\\/", "</")


def test_html_block_without_inline_js(monkeypatch):
    monkeypatch.setenv("RUNIMPACT_EXPLORER_JS", "external")
    html = make().to_html()
    assert "function mount(root)" not in html
    assert "runimpactExplorerQueue" in html  # bootstrap still there
    assert make().to_html(inline_js=True).count("function mount(root)") == 1


def test_html_escapes_labels_and_script_content():
    ex = explorer(impact, GRID, x_label="<t>", y_label="F & G", title="</script><b>x")
    html = ex.to_html(inline_js=False)
    assert "</script><b>" not in html
    assert "&lt;t&gt;" in html and "F &amp; G" in html


def test_live_widget_recomputes_at_full_resolution():
    pytest.importorskip("ipywidgets")
    calls = []

    def compute(k, c):
        calls.append((k, c))
        return impact(k, c)

    ex = explorer(compute, GRID, x_label="t", y_label="F", title="T")
    n = len(calls)
    box = ex.widget()
    assert box is ex.widget()
    sliders = [w for w in box.children if type(w).__name__ == "SelectionSlider"]
    image = [w for w in box.children if type(w).__name__ == "Image"][0]
    assert [s.value for s in sliders] == [2.0, 1]
    first = bytes(image.value)
    assert first[:8] == b"\x89PNG\r\n\x1a\n"
    sliders[0].value = 3.0
    assert calls[n:] == [(2.0, 1), (3.0, 1)]
    assert bytes(image.value) != first
    sliders[0].value = 2.0  # cached
    assert calls[n:] == [(2.0, 1), (3.0, 1)]


def test_javascript_file_is_found_and_matches_python_geometry():
    js = widgets.javascript_source()
    assert js is not None
    assert "var W = 640, H = 360, ML = 64, MR = 16, MT = 16, MB = 48;" in js
    assert (widgets._W, widgets._H, widgets._ML, widgets._MR, widgets._MT, widgets._MB) == (
        640, 360, 64, 16, 16, 48)
    for colour in widgets.PALETTE:
        assert colour in js


def test_javascript_number_format_matches_python():
    """The JS redraw formats tick labels and metrics like Python's %.4g."""
    import shutil
    import subprocess

    node = shutil.which("node")
    if node is None:
        pytest.skip("node not installed")
    values = [0, 0.5, 300, 2.873, 83.57, 12340, 1.5e-5, -0.00012345, 1e6, 99999, -2.5, 7.0]
    script = (
        "global.window={};global.document={readyState:'complete',"
        "querySelectorAll:()=>[],getElementById:()=>null};"
        f"eval(require('fs').readFileSync({json.dumps(str(widgets._find_javascript()))},'utf8'));"
        f"console.log(JSON.stringify({json.dumps(values)}.map(window.runimpactExplorer.format)))"
    )
    out = subprocess.run([node, "-e", script], capture_output=True, text=True, check=True)
    assert json.loads(out.stdout) == [widgets._display_number(v) for v in values]


def test_log_x_axis_ticks_at_decades_and_positive_x():
    import json as _json

    import numpy as _np

    from runimpact.book import widgets as _w

    def compute(k):
        f = _np.logspace(0, 2, 50)          # 1-100 Hz
        return {"x": f, "curves": {"|T|": 1.0 / (1.0 + (f / k) ** 2)}, "metrics": {"k": float(k)}}

    ex = _w.explorer(compute, {"k": [5.0, 10.0]}, x_label="frequency (Hz)", y_label="|T|",
                     title="log", log_x=True)
    data = _json.loads(ex.to_json())
    assert data["xLog"] is True
    assert data["xTicks"] == [0.0, 1.0, 2.0] and data["xTickLabels"] == ["1", "10", "100"]
    assert data["xRange"] == [0.0, 2.0]
    html = ex._repr_mimebundle_()["text/html"]
    assert ">100</text>" in html                    # the static SVG shows decade labels
    assert ex.render_png(dpi=50)[:4] == b"\x89PNG"    # the live figure draws on a log axis
    lin = _json.loads(_w.explorer(compute, {"k": [5.0]}, x_label="f", y_label="T", title="lin").to_json())
    assert lin["xLog"] is False and lin["xTickLabels"] is None

    def bad(k):
        return {"x": _np.linspace(0.0, 1.0, 5), "curves": {"y": _np.ones(5)}}

    with pytest.raises(ValueError, match="positive"):
        _w.explorer(bad, {"k": [1.0]}, x_label="f", y_label="T", title="bad", log_x=True)


# ------------------------------------------------ grid controls in the page ----
def test_named_options_are_a_dropdown_and_numbers_value_spaced_sliders():
    def compute(shoe, k, n):
        f = {"hard": 2.0, "soft": 1.0}[shoe] * k * np.sin(np.pi * T / 0.25) + n
        return {"x": 1e3 * T, "curves": {"f": f}, "metrics": {"peak": float(f.max())}}

    ex = explorer(compute, {"shoe": ["hard", "soft"], "k": [0.05, 0.1, 0.15, 0.1974, 0.3],
                            "n": [3, 1, 2]},
                  x_label="t", y_label="F", title="T", defaults={"k": 0.1974})
    html = ex.to_html(inline_js=False)
    sel = re.search(r'<select class="rie-select" id="[^"]+" data-control="0" disabled>(.*?)</select>',
                    html)
    assert sel and re.findall(r"<option value=\"(\d)\"[^>]*>(\w+)</option>", sel.group(1)) == [
        ("0", "hard"), ("1", "soft")]
    # the slider's position is the value (0.05 ... 0.3), not the index
    k = re.search(r'<input type="range" class="rie-slider" id="[^"]+" data-control="1" '
                  r'data-spacing="value" min="([^"]+)" max="([^"]+)" step="any" value="([^"]+)"', html)
    assert k and [float(v) for v in k.groups()] == [0.05, 0.3, 0.1974]
    # values that do not increase keep an index-spaced slider
    assert re.search(r'data-control="2" min="0" max="2" step="1" value="1"', html)


# ------------------------------------------------------- simulation explorer ----
import runimpact as ri  # noqa: E402


@pytest.fixture(scope="module")
def derrick_explorer():
    m = ri.model("derrick")
    M = m.params["m1"] + m.params["m2"]
    return widgets.simulation_explorer(
        m, [widgets.Slider("m1/M (-)", 0.05, 0.30, {"m1": M, "m2": (-M, M)}),
            widgets.Slider("k1 (kN/m)", 20.0, 300.0, {"k1": 1e3})],
        title="Derrick", t_end=0.6,
        metrics=["impact peak (BW)", "time of impact peak (ms)", "contact time (ms)",
                 "impact transient kind"],
        reference=[{"label": "measured", "x": [0.0, 100.0], "y": [1.0, 2.0]}])


def test_slider_maps_display_values_to_si_parameters():
    s = widgets.Slider("k (kN/m)", 1.0, 12.0, {"k1": 1e3, "k2": (2e3, 5.0)})
    assert s.si(6.0, {"k1": 0.0, "k2": 0.0}) == {"k1": 6000.0, "k2": 12005.0}
    r = widgets.Slider("factor (-)", 0.5, 2.0, "a", relative=True)
    assert r.si(2.0, {"a": 3.5}) == {"a": 7.0}
    for bad in ((1.0, 1.0, "k"), (2.0, 1.0, "k"), (0.0, 1.0, {"k": 0.0}), (0.0, 1.0, {})):
        with pytest.raises((ValueError, TypeError)):
            widgets.Slider("x", *bad)
    with pytest.raises(ValueError, match="outside"):
        widgets.Slider("x", 0.0, 1.0, "k", default=2.0)


def test_simulation_explorer_defaults_config_and_first_paint(derrick_explorer):
    ex = derrick_explorer
    assert ex.defaults == [pytest.approx(15 / 76), pytest.approx(78.4)]
    p = ex.params_for(values=[0.25, 100.0])
    assert p["m1"] == pytest.approx(19.0) and p["m2"] == pytest.approx(57.0) and p["k1"] == 1e5
    run = ex.run()
    res = ri.simulate(ri.model("derrick"), 0.6)
    from runimpact import metrics as mt
    ip = mt.impact_peak(res.t, res.grf, rule="simulated")
    assert run["metrics"]["impact peak (BW)"] == pytest.approx(ip.value / res.body_weight(), rel=1e-12)
    assert run["metrics"]["contact time (ms)"] == pytest.approx(1e3 * res.takeoffs[0])
    assert run["metrics"]["impact transient kind"] == "peak"
    html = ex.to_html(inline_js=True)
    cfg = json.loads(re.search(r'class="rie-data">(.*?)</script>', html).group(1).replace("<\\/", "</"))
    assert cfg["mode"] == "sim" and cfg["dropdowns"] == [] and cfg["tEnd"] == 0.6
    assert cfg["controls"][0]["params"] == [["m1", 76.0, 0.0], ["m2", -76.0, 76.0]]
    assert cfg["overrides"][0]["k1"] == 78400.0
    # the table and the value boxes are filled for the default parameters
    assert f">{run['metrics']['impact peak (BW)']:.4g}</td>" in html
    assert html.count('step="any"') == 2 and html.count("rie-reference") >= 1
    # the model's equations, the integrator and the explorer script are in the block
    assert html.count("(window.runimpactModels=window.runimpactModels||{})[") == 1 and "rhs: function (t, y, p, dy)" in html
    assert "function dopri5(" in html and "function mountSim(" in html
    assert set(ex._repr_mimebundle_()) == {"text/plain", "text/html"}


def test_models_of_one_structure_share_one_script_and_dropdowns_combine():
    m = ri.model("derrick")
    models = {(f"k1 x{f}", f"c1 x{g}"): m.with_params(k1=f * 78.4e3, c1=g * 760.0)
              for f in (1, 2) for g in (1, 3)}
    ex = widgets.simulation_explorer(models, [widgets.Slider("k2 (kN/m)", 10.0, 80.0, {"k2": 1e3})],
                                     title="D", choice_label=("stiffness", "damping"),
                                     default_choice=("k1 x2", "c1 x1"))
    html = ex.to_html(inline_js=False)
    assert html.count("(window.runimpactModels=window.runimpactModels||{})[") == 1
    cfg = json.loads(re.search(r'class="rie-data">(.*?)</script>', html).group(1))
    assert [d["options"] for d in cfg["dropdowns"]] == [["k1 x1", "k1 x2"], ["c1 x1", "c1 x3"]]
    assert [d["default"] for d in cfg["dropdowns"]] == [1, 0]
    assert cfg["combos"] == [[0, 0], [0, 1], [1, 0], [1, 1]] and cfg["defaultChoice"] == 2
    assert [o["c1"] for o in cfg["overrides"]] == [760.0, 2280.0, 760.0, 2280.0]
    assert html.count('<select class="rie-select"') == 2


@pytest.mark.parametrize("kwargs, match", [
    ({"metrics": ["peak wobble"]}, "unknown metric"),
    ({"curves": {"x": "no_such_output"}}, "not an output"),
    ({"sliders": [widgets.Slider("q", 0.0, 1.0, "no_such")]}, "not a parameter"),
    ({"sliders": [widgets.Slider("k1", 100.0, 200.0, {"k1": 1.0})]}, "outside"),
    ({"reference": [{"label": "r", "x": [0.0, 1.0], "y": [1.0]}]}, "same length"),
    ({"y_unit": "lbf"}, "y_unit"),
    ({"rule": "eyeball"}, "rule"),
    ({"dt": -1.0}, "dt"),
])
def test_simulation_explorer_bad_input_names_the_problem(kwargs, match):
    args = {"models": ri.model("derrick"), "sliders": [], "title": "D"}
    args.update(kwargs)
    with pytest.raises((ValueError, TypeError), match=match):
        widgets.simulation_explorer(**args)


def test_simulation_explorer_refuses_mismatched_dropdown_keys():
    m = ri.model("derrick")
    with pytest.raises(ValueError, match="one option per dropdown"):
        widgets.simulation_explorer({("a", "b"): m, ("c",): m}, [], title="D",
                                    choice_label=("x", "y"))
    with pytest.raises(ValueError, match="default_choice"):
        widgets.simulation_explorer({"a": m}, [], title="D", default_choice="b")


def test_time_axis_follows_the_shown_curve_when_lengths_differ():
    """A short stance is not drawn on the axis of the longest one (half empty)."""
    def compute(tc):
        t = np.linspace(0.0, tc, 50)
        return {"x": 1e3 * t, "curves": {"f": np.sin(np.pi * t / tc)}}

    ex = explorer(compute, {"tc": [0.1, 0.4]}, x_label="t", y_label="F", title="T",
                  defaults={"tc": 0.1})
    data = parsed(ex)
    assert data["xFit"] is True and data["xRange"] == [0.0, 400.0]
    svg = ex.svg()
    # the default curve (0-100 ms) spans the whole plot width
    xs = [float(v) for v in re.findall(r'd="M([\d.]+),', svg)]
    ends = re.search(r'class="rie-curve"[^>]*d="M[^"]* L([\d.]+),[\d.]+"', svg)
    assert xs[0] == widgets._ML and float(ends.group(1)) == widgets._W - widgets._MR
    assert ">100</text>" in svg and ">400</text>" not in svg
    shared = explorer(lambda k: {"x": [0.0, 1.0, 2.0], "curves": {"f": [0.0, k, 0.0]}},
                      {"k": [1.0, 2.0]}, x_label="t", y_label="F", title="T")
    assert parsed(shared)["xFit"] is False
