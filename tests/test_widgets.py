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
def test_mimebundle_has_html_and_widget_view():
    ex = make()
    bundle = ex._repr_mimebundle_()
    assert set(bundle) == {"text/plain", "text/html", WIDGET_VIEW_MIME}
    view = bundle[WIDGET_VIEW_MIME]
    assert view["version_major"] == 2 and isinstance(view["model_id"], str)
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
