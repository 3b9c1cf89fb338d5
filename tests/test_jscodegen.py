"""The JavaScript printed from the models' equations, and the in-page integrator and
metrics (runimpact-sim.js), against the Python library, under Node.js.

The JavaScript integrator is a port of :func:`runimpact.integrate.dopri5`, so
with the same equations it takes the same steps: the tests ask for the same
output grid and (nearly always) the same number of right-hand-side
evaluations, and impact peaks, active peaks, their times and loading rates
equal to 1e-7 relative (the book promises 1e-6).
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import sympy as sm

import runimpact as ri
from runimpact import metrics
from runimpact.jscodegen import _JSPrinter, javascript_model
from runimpact.models import with_preload

SIM_JS = Path(ri.__file__).resolve().parent / "book" / "_static" / "runimpact-sim.js"
NODE = shutil.which("node")
needs_node = pytest.mark.skipif(NODE is None, reason="node is not installed")


def _node(script: str):
    out = subprocess.run([NODE, "-e", script], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def _perturbed(model, rng):
    """Random parameter values around the model's own (stiffness, damping, velocities)."""
    vals = model.params
    out = {}
    for p in model.parameters:
        v = vals.get(p.name)
        if v is None:
            continue
        if p.unit in ("N/m", "N s/m") and v > 0:
            out[p.name] = v * rng.uniform(0.6, 1.5)
        elif p.unit == "m/s" and p.name in getattr(model, "touchdown_velocity", ()) and v > 0:
            out[p.name] = v * rng.uniform(0.7, 1.4)
    return out


CASES = [("derrick", {}), ("liu-nigg", {"shoe": "hard"}), ("liu-nigg", {"shoe": "soft"}),
         ("ly", {"shoe": 3, "soil": 2}), ("spring-mass-2d", {}), ("klute-berge", {"foot": 8})]


def _python(model, params):
    res = ri.simulate(model, params=params)
    ip = metrics.impact_peak(res.t, res.grf, rule="simulated")
    ap = metrics.active_peak(res.t, res.grf, impact=ip)
    return {"n": len(res.t), "nfev": res.nfev, "t_last": float(res.t[-1]),
            "takeoffs": res.takeoffs,
            "ip": None if ip is None else [ip.time, ip.value, ip.index],
            "ap": [ap.time, ap.value, ap.index],
            "lr": metrics.loading_rate_max(res.t, res.grf),
            "lr2080": metrics.loading_rate_20_80(res.t, res.grf),
            "grf_max": float(np.max(res.grf)), "bw": res.body_weight()}


@needs_node
def test_javascript_simulation_agrees_with_python():
    rng = np.random.default_rng(20261220)
    lines = [f"const sim = require({json.dumps(str(SIM_JS))});", "const out = [];"]
    expected = []
    for name, opts in CASES:
        m = ri.model(name, **opts)
        for trial in range(2):
            params = {} if trial == 0 else _perturbed(m, rng)
            js = javascript_model(m.with_params(**params) if params else m)
            lines.append(
                f"{{ const m = {js.source}; const r = sim.simulate(m, sim.parameters(m, {{}}), {{}});"
                " const ip = sim.impactPeak(r.t, r.grf, {rule: 'simulated'});"
                " const ap = sim.activePeak(r.t, r.grf, ip);"
                " out.push({ok: r.ok, n: r.t.length, nfev: r.nfev, t_last: r.t[r.t.length - 1],"
                " takeoffs: r.takeoffs, ip: ip && [ip.time, ip.value, ip.index],"
                " ap: [ap.time, ap.value, ap.index], lr: sim.loadingRateMax(r.t, r.grf),"
                " lr2080: sim.loadingRate2080(r.t, r.grf), grf_max: Math.max(...r.grf),"
                " bw: r.bodyWeight}); }")
            expected.append((name, opts, params, _python(m, params)))
    lines.append("console.log(JSON.stringify(out));")
    got = _node("\n".join(lines))
    assert len(got) == len(expected)
    n_impact = same_steps = 0
    for g, (name, opts, params, e) in zip(got, expected):
        where = f"{name} {opts} {params}"
        assert g["ok"], where
        # The same method: the same output grid and take-off.  The step
        # sequence is the same unless a libm difference of an ulp (JavaScript's
        # Math.pow against the Python side's exp(e log x), in a fractional
        # power of a contact law)
        # tips an accept/reject decision; then the runs differ by the error
        # control's tolerance, far below 1e-6.
        same_steps += g["nfev"] == e["nfev"]
        assert g["n"] == e["n"], where
        assert g["t_last"] == pytest.approx(e["t_last"], rel=1e-9), where
        assert g["takeoffs"] == pytest.approx(e["takeoffs"], rel=1e-7), where
        assert (g["ip"] is None) == (e["ip"] is None), where
        if e["ip"] is not None:
            n_impact += 1
            assert g["ip"][2] == e["ip"][2], where
            assert g["ip"][0] == pytest.approx(e["ip"][0], rel=1e-12), where
            assert g["ip"][1] == pytest.approx(e["ip"][1], rel=1e-7), where
        assert g["ap"][2] == e["ap"][2], where
        assert g["ap"][1] == pytest.approx(e["ap"][1], rel=1e-7), where
        for k in ("lr", "lr2080", "grf_max", "bw"):
            assert g[k] == pytest.approx(e[k], rel=1e-7), (where, k)
    assert n_impact >= 4          # the comparison covers curves with an impact peak
    assert same_steps >= len(got) - 2   # and mostly step for step


@needs_node
def test_javascript_find_peaks_matches_scipy():
    """Plateaus, equal maxima and prominences as scipy.signal.find_peaks."""
    from scipy.signal import find_peaks

    rng = np.random.default_rng(7)
    curves = [np.round(rng.normal(size=60), 1).tolist() for _ in range(20)]
    curves.append([0, 1, 1, 1, 0, 2, 2, 0, 3, 3, 3, 3, 1, 3])
    curves.append([0, 0, 0])
    lines = [f"const sim = require({json.dumps(str(SIM_JS))});",
             f"const cs = {json.dumps(curves)};",
             "console.log(JSON.stringify(cs.map(c => [0, 0.3, 1.0].map(p => sim.findPeaks(c, p)))));"]
    got = _node("\n".join(lines))
    for c, g in zip(curves, got):
        for p, peaks in zip([0, 0.3, 1.0], g):
            want = find_peaks(np.asarray(c, dtype=float), prominence=p)[0].tolist()
            assert peaks == want, (c, p)


@needs_node
def test_printer_keeps_nan_semantics_of_the_python_source():
    x, y = sm.symbols("x y", real=True)
    printer = _JSPrinter()
    exprs = {
        "max": sm.Max(0, x), "min": sm.Min(x, 1), "sign": sm.sign(x),
        "heaviside": sm.Heaviside(x), "abs": sm.Abs(x),
        "pw": sm.Piecewise((x, x > 0), (y, y > 0)),
        "rational": sm.Rational(1, 3) * x,
    }
    funcs = {k: f"function (x, y) {{ return {printer.doprint(e)}; }}" for k, e in exprs.items()}
    points = [(2.0, 1.0), (-2.0, 1.0), (-2.0, -1.0), (0.0, 0.0), ("NaN", 1.0)]
    script = (f"require({json.dumps(str(SIM_JS))});"
              "const f = {" + ",".join(f"{json.dumps(k)}: {v}" for k, v in funcs.items()) + "};"
              f"const pts = {json.dumps(points)}.map(p => p.map(v => v === 'NaN' ? NaN : v));"
              "const out = {}; for (const k in f) out[k] = pts.map(p => String(f[k](p[0], p[1])));"
              "console.log(JSON.stringify(out));")
    got = _node(script)
    ns = {}
    exec("import math\n" + ri.codegen.helper_source("_fmax( _fmin( _sign( _heaviside("), ns)
    nan = float("nan")

    def py(k, a, b):
        return {"max": ns["_fmax"](0.0, a), "min": ns["_fmin"](a, 1.0), "sign": ns["_sign"](a),
                "heaviside": ns["_heaviside"](a, 0.5), "abs": abs(a),
                "pw": a if a > 0 else (b if b > 0 else nan), "rational": a / 3}[k]

    for k in exprs:
        for (a, b), g in zip(points, got[k]):
            a = nan if a == "NaN" else a
            want = py(k, a, b)
            if math.isnan(want):
                assert g == "NaN", (k, a, b, g)
            else:
                assert float(g) == pytest.approx(want, rel=1e-15, abs=0), (k, a, b, g)


def test_javascript_model_layout_and_refusals():
    m = ri.model("derrick")
    js = javascript_model(m)
    assert js.param_names == [p.name for p in m.system().params]
    assert js.output_names[0] == "grf" and js.n_state == 4
    assert js.defaults[js.param_names.index("k1")] == m.params["k1"]
    assert '"velocity": ' not in js.source and "velocity: [5, 6]" in js.source
    assert "masses: [0, 1]" in js.source and "gravity: 7" in js.source
    with pytest.raises(ValueError, match="preloaded"):
        javascript_model(with_preload(m, 1.0))
    with pytest.raises(TypeError):
        javascript_model(object())
    # a parameter without a value becomes NaN, for the page to set
    ob = javascript_model(ri.model("ozguven-berme"))
    assert math.isnan(ob.defaults[ob.param_names.index("c1")])
