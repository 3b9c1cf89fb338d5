"""Bad inputs and edge cases: each gives a clear error naming the problem, or the right answer.

The cases were found by trying the library as a careless student and as
hostile input would.  Where a case is legitimate physics (a weak contact
that lets the body sink), the run is returned with a ``PhysicsWarning`` and
the reason in ``result.warnings``; the decision is documented in
:mod:`runimpact.simulate`.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import runimpact as ri
from runimpact.contact import LinearContact
from runimpact.models import GROUND, Body, Contact, MSDModel, Parameter, Spring
from runimpact.simulate import MIN_ATOL, PhysicsWarning, SimulationError

G = 9.81
M, K, V0 = 70.0, 20e3, 0.8


def hopping(**params):
    return ri.model("hopping-1d", **params)


def hop_contact_time(m=M, k=K, v0=V0, g=G):
    """Closed-form stance time of the undamped hopping model [s], from x = v0 = 0 downward."""
    w = math.sqrt(k / m)
    # x(t) = g/w^2 (1 - cos wt) + v0/w sin wt; x = 0 again at wt = 2 pi - 2 atan(g / (w v0)) ...
    # solved numerically here to stay independent of the library's formula.
    from scipy.optimize import brentq
    x = lambda t: g / w ** 2 * (1 - math.cos(w * t)) + v0 / w * math.sin(w * t)
    return brentq(x, 0.5 * math.pi / w, 2 * math.pi / w - 1e-9)


# ======================================================================
# 1. A sweep with a run that cannot start
# ======================================================================
@pytest.mark.parametrize("bad", [0, 7, 49])
def test_sweep_reports_the_run_that_cannot_start_and_keeps_the_others(bad):
    v = np.full(50, V0)
    v[bad] = 1e200
    clean = ri.sweep(hopping(), {"v0": np.full(50, V0)})
    with pytest.raises(SimulationError, match=rf"1 of 50 runs failed: the run could not start.*"
                                              rf"\(runs \[{bad}\]\)") as info:
        ri.sweep(hopping(), {"v0": v})
    s = info.value.result
    assert s is not None and s.status[bad] == -4
    assert "could not start" in s.messages[bad]
    good = np.arange(50) != bad
    assert np.all(s.status[good] == 1)                      # took off, not "reached t_end"
    assert np.allclose(s.peak()[good], clean.peak()[good], rtol=0, atol=0)
    assert np.isnan(s.peak()[bad])
    assert s.failed.tolist() == [bad] and s.ok.sum() == 49


def test_sweep_errors_option():
    v = np.array([V0, 1e200, V0])
    with pytest.warns(RuntimeWarning, match="1 of 3 runs failed"):
        s = ri.sweep(hopping(), {"v0": v}, errors="warn")
    assert s.status.tolist() == [1, -4, 1]
    s2 = ri.sweep(hopping(), {"v0": v}, errors="ignore")
    assert s2.status.tolist() == [1, -4, 1]
    with pytest.raises(ValueError, match="errors must be one of"):
        ri.sweep(hopping(), {"v0": v}, errors="skip")


# ======================================================================
# 2. A contact stiffer than the output grid resolves
# ======================================================================
def test_unresolved_stiff_contact_is_an_error_naming_dt():
    with pytest.raises(SimulationError, match=r"dt = 0.0001 s does not resolve") as info:
        ri.simulate(hopping(k_ver=1e12))
    assert info.value.status == -5


def test_stiff_contact_resolved_by_a_fine_grid_gives_the_true_peak():
    k = 1e12
    r = ri.simulate(hopping(k_ver=k), t_end=1e-3, dt=2e-7)
    # Undamped spring under gravity: F_max = m g + sqrt((m g)^2 + k m v0^2).
    f_max = M * G + math.sqrt((M * G) ** 2 + k * M * V0 ** 2)
    assert r.grf.max() == pytest.approx(f_max, rel=1e-3)
    assert r.status == 1


def test_sweep_marks_unresolved_runs():
    s = ri.sweep(hopping(), {"k_ver": [K, 1e12]}, errors="ignore")
    assert s.status.tolist() == [1, -5]
    assert "does not resolve" in s.messages[1]


# ======================================================================
# 3. Take-off times without stopping at take-off
# ======================================================================
@pytest.mark.parametrize("dt", [1e-4, 5e-3])
def test_takeoff_times_are_located_not_rounded_to_the_grid(dt):
    tc = hop_contact_time()
    r = ri.simulate(hopping(), t_end=1.0, dt=dt, stop_at_takeoff=False)
    assert r.takeoffs[0] == pytest.approx(tc, abs=1e-7)
    r1 = ri.simulate(hopping(), t_end=1.0, dt=dt)
    assert r1.takeoffs == [pytest.approx(tc, abs=1e-7)]


# ======================================================================
# 4. Tolerances and initial states that cannot be integrated
# ======================================================================
@pytest.mark.parametrize("atol", [1e-200, 1e-30, MIN_ATOL / 2])
def test_atol_below_the_floor_is_refused(atol):
    with pytest.raises(ValueError, match=r"atol = .* is below"):
        ri.simulate(hopping(), atol=atol)


def test_rtol_below_double_precision_is_refused():
    with pytest.raises(ValueError, match=r"rtol = .* is below"):
        ri.simulate(hopping(), rtol=1e-17)


def test_absurd_touchdown_velocity_cannot_start():
    with pytest.raises(SimulationError, match=r"could not start.*touchdown velocities") as info:
        ri.simulate(hopping(v0=1e200))
    assert info.value.status == -4 and info.value.t_reached == 0.0


def test_tiny_end_time_integrates():
    r = ri.simulate(hopping(), t_end=1e-20, dt=1e-21)
    assert r.status == 0 and r.t[-1] == pytest.approx(1e-20)
    assert r.x[-1, 0] == pytest.approx(V0 * 1e-20, rel=1e-9)


def test_minimum_atol_still_integrates():
    r = ri.simulate(hopping(), atol=MIN_ATOL, rtol=1e-12)
    assert r.takeoffs[0] == pytest.approx(hop_contact_time(), abs=1e-9)


# ======================================================================
# 5. Meaningless physics is returned, never silently
# ======================================================================
def test_body_sinking_into_the_ground_warns():
    with pytest.warns(PhysicsWarning, match=r"moved .* m below its touchdown position"):
        r = ri.simulate(hopping(k_ver=1e-3), t_end=5)
    assert r.warnings and "check its stiffnesses" in r.warnings[0]


def test_plausible_run_has_no_warnings():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", PhysicsWarning)
        r = ri.simulate(hopping())
    assert r.warnings == []


def test_spring_mass_leg_pointing_up_is_refused():
    with pytest.raises(ValueError, match=r"parameter 'theta0'.*must be < 1.5708"):
        ri.simulate("spring-mass-2d", params={"theta0": 3.14})


def test_spring_mass_weak_leg_warns():
    # A weak leg at 2 m/s: the mass vaults over a leg compressed to 39 % of its length.
    with pytest.warns(PhysicsWarning, match="leg was compressed to 39% of its rest length"):
        r = ri.simulate("spring-mass-2d", params={"k_leg": 30.0, "vx0": 2.0}, t_end=1.0)
    assert r.warnings


def test_spring_mass_collapsing_onto_its_foot_is_an_error_not_a_nan():
    # A vertical weak leg: the mass falls onto its foot, where the leg direction is 0/0.
    with pytest.raises(SimulationError, match=r"not finite .*leg was compressed to 0%"):
        ri.simulate("spring-mass-2d", params={"k_leg": 100.0, "theta0": 0.0, "vx0": 0.0},
                    t_end=0.5)


# ======================================================================
# 7. Custom models: names that would merge, springs to the ground
# ======================================================================
def _one_body(param_names=("m", "k", "c", "v0", "g"), elements=None):
    values = {"m": M, "k": K, "c": 0.0, "v0": V0, "g": G}
    params = tuple(Parameter(n, values.get(n, 1.0), "") for n in param_names)
    elements = elements or (Contact("F_g", GROUND, "m1", LinearContact({"k": "k", "c": "c"})),)
    return MSDModel(name="custom", title="custom", parameters=params, citation="", source="",
                    sketch="", notes=(), bodies=(Body("m1", "m"),), elements=elements,
                    touchdown_velocity=("v0",))


@pytest.mark.parametrize("name", ["x1", "v1", "a1", "t", "F_g"])
def test_parameter_named_like_a_symbol_of_the_equations_is_refused(name):
    with pytest.raises(ValueError, match=rf"parameter name\(s\) \['{name}'\] are taken"):
        _one_body(("m", "k", "c", "v0", "g", name))


def test_duplicate_parameter_names_are_refused():
    with pytest.raises(ValueError, match=r"duplicate parameter name\(s\) \['k'\]"):
        _one_body(("m", "k", "c", "v0", "g", "k"))


def test_spring_to_the_ground_is_part_of_the_ground_reaction():
    m = _one_body(elements=(Spring("k", GROUND, "m1"),))
    r = ri.simulate(m, t_end=0.1)
    assert np.max(r.grf) > 1000
    assert np.allclose(r.grf, K * r.x[:, 0], rtol=1e-12, atol=1e-9)
    # The same body on a LinearContact gives the same GRF while in contact.
    c = ri.simulate(_one_body(), t_end=0.1)
    n = min(len(c.t), len(r.t)) - 1
    assert np.allclose(r.grf[:n], c.grf[:n], rtol=1e-9)


# ======================================================================
# 8. Large sweeps, memory, interruption, cache, names and types
# ======================================================================
def test_sweep_larger_than_the_memory_limit_is_refused_before_it_starts():
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"would take 2.24 GiB .*split the sweep"):
        ri.sweep(hopping(), {"v0": np.full(100_000, V0)}, 0.3)
    assert time.perf_counter() - t0 < 5       # refused before the per-run set-up


def test_sweep_progress_is_reported_and_an_interrupt_stops_it_between_chunks():
    calls = []

    def progress(done, total):
        calls.append((done, total))
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ri.sweep(hopping(), {"v0": np.linspace(0.5, 1.0, 2000)}, progress=progress)
    assert len(calls) == 2 and calls[0][0] < calls[1][0] < 2000 and calls[0][1] == 2000
    full = []
    ri.sweep(hopping(), {"v0": np.linspace(0.5, 1.0, 200)}, progress=lambda d, n: full.append(d))
    assert full[-1] == 200 and full == sorted(full)


def test_ctrl_c_stops_a_long_sweep_promptly(tmp_path):
    # Python raises KeyboardInterrupt on SIGINT only if SIGINT was not ignored when it
    # started, and a background job of a non-interactive shell (a CI runner, say) starts
    # with SIGINT ignored: restore the default handler, as an interactive session has it.
    script = textwrap.dedent("""
        import signal, sys, time, numpy as np, runimpact as ri
        signal.signal(signal.SIGINT, signal.default_int_handler)
        m = ri.model("liu-nigg")
        ri.sweep(m, {"k1": [6e3, 7e3]})                     # compile first
        print("ready", flush=True)
        try:
            ri.sweep(m, {"k1": np.linspace(1e3, 2e4, 100_000)}, 0.25, dt=1e-3)
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter(), flush=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.5)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    assert out.startswith("interrupted")
    # Within about a second of Ctrl-C (chunks of about 0.2 s; generous for a loaded machine).
    assert float(out.split()[1]) - sent < 5.0


def test_output_arrays_follow_the_simulated_not_the_requested_duration():
    r = ri.simulate(hopping(), t_end=1e6)
    assert r.status == 1 and r.t[-1] < 0.3 and len(r.t) < 3000


def test_damaged_kernel_cache_is_rebuilt_with_a_warning(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    code = "import warnings; warnings.simplefilter('always'); import runimpact as ri; " \
           "print(ri.simulate('hopping-1d').grf.max())"
    first = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                           check=True)
    files = [f for f in tmp_path.rglob("integrate.dopri5*.nbc")]
    assert files
    for f in files:
        f.write_bytes(f.read_bytes()[:50])             # truncated
    second = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert second.returncode == 0, second.stderr
    assert "could not be loaded" in second.stderr and "recompiled" in second.stderr
    assert second.stdout == first.stdout
    third = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                           check=True)
    assert "could not be loaded" not in third.stderr


def test_simulate_takes_a_catalogue_name():
    assert ri.simulate("hopping-1d").grf.max() == pytest.approx(ri.simulate(hopping()).grf.max())
    assert ri.sweep("hopping-1d", {"v0": [0.8]}).status.tolist() == [1]


@pytest.mark.parametrize("bad", [42, None, {"k": 1}])
def test_simulate_refuses_what_is_not_a_model(bad):
    with pytest.raises(TypeError, match="model must be a model"):
        ri.simulate(bad)


def test_builder_option_of_the_wrong_type_names_the_option():
    with pytest.raises(ValueError, match=r"model 'hopping-1d' with options \{'mass': 'x'\}: "
                                         r"parameter 'm' must be a number"):
        ri.model("hopping-1d", mass="x")


def test_unknown_model_name_suggests_the_nearest():
    with pytest.raises(KeyError, match=r"did you mean 'hopping-1d'\?"):
        ri.model("hoping-1d")


def test_unknown_parameter_suggests_the_nearest():
    with pytest.raises(ValueError, match=r"did you mean 'k_ver' for 'kver'\?"):
        ri.model("hopping-1d").with_params(kver=1e4)
    with pytest.raises(ValueError, match=r"no parameter 'kver' \(did you mean 'k_ver'\?\)"):
        ri.sweep("hopping-1d", {"kver": [1e4]})


@pytest.mark.parametrize("kwargs, name, exc", [
    (dict(t_end="0.3"), "t_end", TypeError),
    (dict(dt="1e-4"), "dt", TypeError),
    (dict(max_steps=None), "max_steps", TypeError),
    (dict(max_steps=10.5), "max_steps", TypeError),
    (dict(max_steps=0), "max_steps", TypeError),
    (dict(stop_at_takeoff="yes"), "stop_at_takeoff", TypeError),
    (dict(rtol=True), "rtol", TypeError),
])
def test_settings_of_the_wrong_type_name_the_setting(kwargs, name, exc):
    with pytest.raises(exc, match=name):
        ri.simulate(hopping(), **kwargs)
    with pytest.raises(exc, match=name):
        ri.sweep(hopping(), {"v0": [V0]}, **kwargs)


_values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10),
    st.sampled_from(["0.1", None, [0.1], b"x"]),
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(["t_end", "dt", "rtol", "atol", "h_max"]), value=_values)
def test_any_setting_value_gives_a_result_or_an_error_naming_it(name, value):
    kwargs = {"t_end": 0.3, "dt": 1e-3}
    kwargs[name] = value
    try:
        r = ri.simulate(hopping(), **kwargs)
    except (TypeError, ValueError) as err:
        assert name in str(err)
    except SimulationError as err:
        # Legal settings the integrator cannot meet (e.g. h_max = 1e-300) say so.
        assert err.status is not None and err.status < 0
    else:
        assert np.all(np.isfinite(r.grf)) and r.status in (0, 1)


def test_fit_whose_runs_cannot_start_says_so():
    from runimpact.fit import fit_grf
    r = ri.simulate(hopping(), dt=5e-4)
    with pytest.raises(SimulationError, match=r"fails at the fitted parameters \(v0 = .*check the bounds"):
        fit_grf(hopping(), r.t, r.grf, {"v0": (0.5, 1e200)}, maxiter=3, popsize=4, seed=0)


# ======================================================================
# Review findings: core (simulate, sweep, settings)
# ======================================================================
@pytest.mark.parametrize("kwargs, match", [
    (dict(rtol=0.5), r"rtol = 0.5 is above"),
    (dict(rtol=1e300), r"rtol = 1e\+300 is above"),
    (dict(atol=1.0), r"atol = 1.0 is above"),
    (dict(max_steps=10 ** 30), r"max_steps must be a positive integer below 2\*\*62"),
])
def test_tolerances_and_step_limits_that_give_wrong_answers_are_refused(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        ri.simulate("liu-nigg", **kwargs)


def test_loosest_accepted_tolerance_still_gives_the_peak():
    tight = ri.simulate("liu-nigg").grf.max()
    loose = ri.simulate("liu-nigg", rtol=1e-2, atol=1e-3).grf.max()
    assert loose == pytest.approx(tight, rel=0.05)


def test_sweep_reports_meaningless_runs_like_simulate():
    with pytest.warns(PhysicsWarning, match=r"1 of 2 runs are meaningless .*runs \[0\]"):
        s = ri.sweep(hopping(), {"k_ver": [0.0, K]}, 0.6)
    assert any("moved 2.25 m below" in w for w in s.warnings[0]) and s.warnings[1] == []
    with pytest.warns(PhysicsWarning):
        r = ri.simulate(hopping(k_ver=0.0), 0.6)
    assert set(s.warnings[0]) == set(r.warnings)


def test_spring_mass_below_the_ground_in_a_sweep():
    with pytest.warns(PhysicsWarning, match="below the ground"):
        s = ri.sweep("spring-mass-2d", {"k_leg": [0.0, 1e4]}, 0.6)
    assert s.warnings[1] == []


def test_a_ground_that_carries_nothing_warns():
    with pytest.warns(PhysicsWarning, match="zero throughout"):
        r = ri.simulate("liu-nigg", params={"c": -1e9})
    assert r.warnings


@pytest.mark.parametrize("values, match", [
    ([True, False], "must be numbers"), ([], "are empty"), ([None, 1e4], "must be numbers"),
    (None, "must be numbers"), (["1e4"], "must be numbers"),
])
def test_sweep_values_that_are_not_numbers(values, match):
    with pytest.raises(ValueError, match=rf"values of 'k_ver' {match}"):
        ri.sweep(hopping(), {"k_ver": values})


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(memory_limit="1GB"), ValueError, "memory_limit"),
    (dict(memory_limit=float("nan")), ValueError, "memory_limit"),
    (dict(progress=5), TypeError, "progress must be a callable"),
])
def test_sweep_options_are_checked_before_the_sweep(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        ri.sweep(hopping(), {"v0": [V0]}, **kwargs)


def test_booleans_are_not_numbers():
    with pytest.raises(ValueError, match=r"parameter 'm' must be a number, got True"):
        ri.model("hopping-1d", m=True)
    with pytest.raises(ValueError, match=r"option shoe=True is not a valid value"):
        ri.model("ly", shoe=True)


def test_params_must_be_a_mapping():
    with pytest.raises(TypeError, match="params must be a mapping"):
        ri.simulate(hopping(), params=[("m", 70.0)])


def test_an_output_too_large_for_memory_is_a_clear_error(monkeypatch):
    from runimpact import integrate
    assert integrate.MAX_OUTPUT_BYTES == 2 * 1024 ** 3
    # 1e-10 s output interval over a 0.3 s stance: 3e9 rows, far beyond 2 GiB.
    with pytest.raises(SimulationError, match=r"output would exceed 2 GiB") as info:
        ri.simulate(hopping(), dt=1e-10)
    assert info.value.status == -6


# Review findings: metrics, fit, data, contact, linear, model transforms
# (metrics itself: tests/test_bad_inputs_metrics.py)

def _review_hop_run():
    hop = ri.model("hopping-1d")
    return hop, ri.simulate(hop.with_params(k_ver=15e3), 0.4, dt=5e-4)


def test_review_with_gravity_needs_a_bool_and_applies_g():
    from runimpact import models as MO
    ms, ln = ri.model("mizrahi-susak"), ri.model("liu-nigg")
    with pytest.raises(TypeError, match="gravity must be a bool"):
        MO.with_gravity(ms, gravity="no")
    assert MO.with_gravity(ln, True, g=1.62).params["g"] == 1.62     # an explicit g is applied
    assert MO.with_gravity(ms, g=1.62).params["g"] == 1.62
    assert MO.with_gravity(ln) is ln                                  # no g: unchanged
    with pytest.raises(ValueError, match="no effect with gravity=False"):
        MO.with_gravity(ln, False, g=1.62)


def test_review_rigid_link_body_must_be_a_name():
    from runimpact import models as MO
    with pytest.raises(TypeError, match="body must be a name"):
        MO.rigid_link(ri.model("liu-nigg"), "m1", "m2", body=5)


def test_review_mass_on_contact_names_a_bad_value():
    from runimpact import contact as C, models as MO
    with pytest.raises(ValueError, match="parameter 'k' must be a number"):
        MO.mass_on_contact(C.LinearContact(), {"k": "a", "c": 0.0}, mass=1, velocity=1)


def test_review_fit_grf_rejects_time_in_ms_and_flipped_sign():
    from runimpact import fit as F
    hop, r = _review_hop_run()
    with pytest.raises(ValueError, match="milliseconds"):
        F.fit_grf(hop, r.t * 1000, r.grf, {"k_ver": (5e3, 5e4)}, method="least_squares")
    with pytest.raises(ValueError, match="sign flipped"):
        F.fit_grf(hop, r.t, -r.grf, {"k_ver": (5e3, 5e4)}, method="least_squares")
    with pytest.raises(ValueError, match="f has no positive force"):
        F.fit_grf(hop, r.t, 0 * r.grf, {"k_ver": (5e3, 5e4)}, method="least_squares")


def test_review_fit_grf_flat_cost_is_a_failure():
    from runimpact import fit as F
    hop, r = _review_hop_run()
    res = F.fit_grf(hop, r.t + 1.0, r.grf, {"k_ver": (5e3, 5e4)}, method="least_squares")
    assert not res.success and "cost is flat" in res.message


def test_review_fit_grf_model_transform_and_failure_cost():
    from runimpact import fit as F
    hop, r = _review_hop_run()
    res = F.fit_grf("hopping-1d", r.t, r.grf, {"k_ver": (5e3, 5e4)}, method="least_squares")
    assert res.params["k_ver"] == pytest.approx(15e3, rel=1e-3)
    with pytest.raises(TypeError, match="fit_grf needs an MSDModel"):
        F.fit_grf(ri.model("spring-mass-2d"), r.t, r.grf, {"k_ver": (5e3, 5e4)})
    with pytest.raises(TypeError, match="transform must return a mapping"):
        F.fit_grf(hop, r.t, r.grf, {"k": (5e3, 5e4)}, transform=lambda v: 5)
    for bad in (np.nan, -1.0, 0.0):
        with pytest.raises(ValueError, match="failure_cost must be a positive finite"):
            F.fit_grf(hop, r.t, r.grf, {"k_ver": (5e3, 5e4)}, failure_cost=bad)


def test_review_bounds_reached_wide_ranges_and_bad_input():
    from runimpact import fit as F
    # 3x the lower bound of a wide range is not "at the bound" (log-space test for positive bounds)
    assert F.bounds_reached({"k": 15000.0}, {"k": (5e3, 8e9)}) == {}
    assert F.bounds_reached({"k": 5001.0}, {"k": (5e3, 8e9)}) == {"k": "lower"}
    assert F.bounds_reached({"k": 8e9}, {"k": (5e3, 8e9)}) == {"k": "upper"}
    with pytest.raises(ValueError, match="inverted"):
        F.bounds_reached({"a": 1.0}, {"a": (2.0, 0.0)})
    with pytest.raises(ValueError, match="no value for free parameter 'b'"):
        F.bounds_reached({"a": 1.0}, {"b": (0, 2)})


def test_review_fit_grf_wide_bounds_not_at_bound():
    from runimpact import fit as F
    hop, r = _review_hop_run()
    res = F.fit_grf(hop, r.t, r.grf, {"k_ver": (5e3, 8e9)}, popsize=15, maxiter=30)
    assert res.params["k_ver"] == pytest.approx(15e3, rel=1e-2) and res.at_bound == []


def test_review_curve_rmse_and_onset_validate():
    from runimpact import fit as F
    _, r = _review_hop_run()
    with pytest.raises(ValueError, match="t_ref must be strictly increasing"):
        F.curve_rmse(r.t, r.grf, r.t[::-1], r.grf[::-1])
    g = r.grf.copy()
    g[3] = np.nan
    with pytest.raises(ValueError, match="f_ref contains 1 NaN"):
        F.curve_rmse(r.t, r.grf, r.t, g)
    with pytest.raises(ValueError, match="f must have the same length as t"):
        F.curve_rmse(r.t, r.grf[:-1], r.t, r.grf)
    assert F.curve_rmse(r.t, r.grf, r.t, r.grf) == 0.0
    with pytest.raises(ValueError, match="threshold"):
        F.onset(r.t, r.grf, np.nan)


def test_review_frequency_response_and_modes():
    from runimpact import linear as L
    ln = ri.model("liu-nigg")
    with pytest.raises(ValueError, match="f must not exceed"):
        L.frequency_response(ln, 1e300, input="m1", output="m4")
    with pytest.raises(ValueError, match="output must name at least one body"):
        L.frequency_response(ln, 10.0, input="m1", output=[])
    with pytest.raises(ValueError, match="output must be a body name"):
        L.frequency_response(ln, 10.0, input="m1", output=5)
    with pytest.raises(ValueError, match="i must be a mode index from 0 to 1"):
        L.modes(ri.model("mizrahi-susak")).shape(9)


_LNV = dict(A_c=2.0, a=1e6, b=1.38, c=2e4, d=0.75, e=1.0)


def test_review_contact_non_finite_inputs():
    from runimpact import contact as C
    with pytest.raises(ValueError, match="'delta' must be finite"):
        C.LinearContact().force(np.nan, 0.5, k=1.0, c=1.0)
    with pytest.raises(ValueError, match="'x' must be finite"):
        C.linearised_stiffness(C.LiuNiggContact(), np.nan, **_LNV)
    with pytest.raises(ValueError, match="'v_slip' must be finite"):
        C.smooth_coulomb(np.nan, 0.5, 0.1)


def test_review_linearised_stiffness_at_touchdown_is_infinite_for_d_below_1():
    from runimpact import contact as C
    assert float(C.linearised_stiffness(C.LiuNiggContact(), 0.0, 0.5, **_LNV)) == math.inf
    assert float(C.linearised_stiffness(C.LinearContact(), 0.0, 0.0, k=5.0, c=1.0)) == 5.0


def test_review_contact_keywords_signs_and_types():
    from runimpact import contact as C
    with pytest.raises(TypeError, match=r"unknown parameter\(s\) \['z'\]"):
        C.LinearContact().force(0.01, 0.5, k=1e4, c=100.0, z=3)
    for bad in ("a", None):
        with pytest.raises(ValueError, match="parameter 'k' must be a number"):
            C.LinearContact().force(0.01, 0.5, k=bad, c=1.0)
    with pytest.raises(TypeError, match="names must be a mapping"):
        C.LinearContact(5)
    with pytest.raises(TypeError, match="law must be a ContactLaw"):
        C.secant_stiffness("lin", 0.01, k=1.0, c=1.0)
    with pytest.raises(ValueError, match="parameter 'e' must be a number"):
        C.hunt_crossley_alpha("0.5", 1.0)


def test_review_data_inputs():
    import dataclasses
    from runimpact import data as D
    with pytest.raises(ValueError, match="x needs more than 15 samples"):
        D.lowpass(np.zeros(5), 300, 50)
    for bad in (3.54, np.nan, np.inf, True):
        with pytest.raises(ValueError, match="speed must be 2.5, 3.5 or 4.5"):
            D.speed_code(bad)
    with pytest.raises(ValueError, match="subject must be"):
        D.subject_id(True)
    with pytest.raises(TypeError, match="path must be a directory name"):
        D.load_forces(8, 3.5, path=123)
    with pytest.raises(TypeError, match="trial must be a ForceTrial"):
        D.stances(None)
    with pytest.raises(TypeError, match="steps must be Step objects"):
        D.mean_stance([(np.zeros(3), np.zeros(3))])
    try:
        trial = D.load_forces(8, 3.5)
    except D.DataNotFoundError:
        pytest.skip("RBDS data not available")
    with pytest.raises(ValueError, match="speed must be 2.5, 3.5 or 4.5"):
        D.load_forces(8, 3.54)
    with pytest.raises(ValueError, match="threshold must be positive"):
        D.stances(trial, threshold=-1e6)
    with pytest.raises(TypeError, match="trial must be a ForceTrial"):
        D.stances(trial.fy)
    fy = trial.fy.copy()
    fy[10] = np.nan
    with pytest.raises(ValueError, match="trial RBDS008 at 3.5 m/s: fy contains 1 NaN.*sample 10"):
        D.stances(dataclasses.replace(trial, fy=fy))
    with pytest.raises(ValueError, match="too many"):
        D.mean_stance(D.stances(trial), n=10**9)
