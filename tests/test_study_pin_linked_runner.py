"""The pin-linked study on a real runner (RBDS008): model, target, stored fits, scorecard.

Fast: no full fit is run (the stored fits are re-evaluated, one reduced fit
of a few seconds).  Skipped when the RBDS data are missing, except the
scorecard rule that needs none.
"""

import dataclasses

import numpy as np
import pytest

from runimpact import data
from runimpact import planar as P
from runimpact.book import scorecard
from runimpact.studies import pin_linked as pl


def _rbds():
    try:
        d = data.data_dir()
    except data.DataNotFoundError:
        return False
    need = ["subjects.csv", "RBDS008runT35forces.txt", "RBDS008runT35markers.txt", "RBDS008static.txt"]
    return all((d / n).is_file() for n in need)


needs_rbds = pytest.mark.skipif(
    not _rbds(),
    reason=f"RBDS008 files not found: set {data.ENV_VAR} to the RBDS data (figshare doi:{data.DATA_DOI})",
)


@pytest.fixture(scope="module")
def runner():
    return pl.load_runner(**pl.RUNNER)


@pytest.fixture(scope="module")
def stored(runner):
    return pl.runner_fits(runner=runner)


# ------------------------------------------------------------------ no data needed


def test_a_study_may_mark_a_number_differs():
    t = scorecard.target(pl.OBJECTIVE_ID)
    pub = list(scorecard.published(pl.OBJECTIVE_ID))
    # the published values themselves: still "differs" (not like for like), never "reproduced"
    status, rep, note = scorecard.judge(t, scorecard.Outcome(pub, "a running stance", status="differs"))
    assert status == "differs" and rep == pub and "a running stance" in note
    assert scorecard.judge(t, scorecard.Outcome(pub, ""))[0] == "reproduced"
    with pytest.raises(ValueError, match="tolerance rule"):
        scorecard.judge(t, scorecard.Outcome(pub, "", status="reproduced"))


def test_registered_for_both_targets():
    for i in (pl.OBJECTIVE_ID, pl.COMPRESSION_ID):
        assert scorecard.REGISTRY[i].name.endswith("pin_linked.runner_study")
        assert scorecard.REGISTRY[i].chapter == "pin-linked"


def test_stored_fits_record_the_runner():
    st = pl.runner_fits()
    assert st["runner"]["subject"] == pl.RUNNER["subject"] and st["runner"]["speed"] == pl.RUNNER["speed"]
    assert "not triple-jump" in st["note"]
    assert [s["k"] for s in st["stances"]] == list(pl.RUNNER_SPLIT["training"])
    for s in st["stances"]:
        for kind in ("rigid", "wobbling"):
            assert set(s[kind]) == set(pl.CONDITIONS)
        for lim, limit in (("20 mm", 0.020), ("40 mm", 0.040)):
            for kind in ("rigid", "wobbling"):
                r = pl.best_row(s[kind][lim])
                # a fit that respects its limit (the penalty: 1 mm beyond costs 100 %)
                assert r["d_vertical"] <= limit + 0.002 or r["foot_penalty"] > 0
        assert set(pl.best_row(s["wobbling"]["20 mm"])["fixed"]) == {"k4h", "k5h", "k4f", "k5f"}


def test_missing_stored_fits(tmp_path):
    with pytest.raises(FileNotFoundError, match="write_runner_fits"):
        pl.runner_fits(tmp_path / "none.json")


# ------------------------------------------------------------------ the runner


@needs_rbds
def test_runner_body_structure(runner):
    m = pl.runner_body(runner)
    assert [s.name for s in m.segments] == ["trunk", "thigh", "shank", "foot"]
    assert [w.name for w in m.wobbling] == ["trunk_w", "thigh_w", "shank_w"]
    seg = {s.name: s for s in m.segments}
    cal = runner.calibration.lengths
    assert seg["thigh"].points["distal"] == (0.0, -cal["thigh_R"])
    assert seg["shank"].points["distal"] == (0.0, -cal["shank_R"])
    total = sum(s.mass for s in m.segments) + sum(w.mass for w in m.wobbling)
    assert total == pytest.approx(runner.mass, rel=1e-9)          # de Leva fractions sum to 1
    r = m.rigid()
    assert sum(s.mass for s in r.segments) == pytest.approx(runner.mass, rel=1e-9)
    foot = seg["foot"].points
    assert foot["heel"][0] < 0 < foot["ball"][0] < foot["toe"][0]
    assert foot["heel"][1] == foot["toe"][1] < -0.05                 # the sole below the ankle
    assert "angle" in m.coordinate_names                             # the HAT angle is free


@needs_rbds
def test_runner_stance_target_and_initial(runner):
    model, target, initial = pl.runner_stance(runner, 0)
    st = runner.stances[0]
    assert st.side == "R"
    assert target.dt == pytest.approx(pl.RUNNER_DT)
    assert target.contact_time == pytest.approx(st.contact_time, abs=pl.RUNNER_DT)
    bw = runner.mass * 9.81
    assert 2.0 < target.grf_z.max() / bw < 3.5
    assert target.grf_x.min() < -0.1 * bw < 0.1 * bw < target.grf_x.max()   # braking then propulsion
    assert abs(initial["com_velocity"][0] - runner.speed) < 0.4
    assert -1.0 < initial["com_velocity"][1] < 0.0
    assert initial["touchdown"] and abs(initial["q0"]["angle"]) < 0.5
    # the measured stance is what the model simulates, from the spline of the measured angles
    res = P.simulate(model.rigid(), target.contact_time, dt=1e-3, stop_at_takeoff=True,
                     q0=initial["q0"], u0=initial["u0"], com_velocity=initial["com_velocity"], touchdown=True)
    assert res.grf_z.max() > bw


@needs_rbds
def test_stored_fits_are_of_this_runner(runner, stored):
    assert stored["runner"] == runner.identity()
    other = dataclasses.replace(runner, mass=runner.mass + 1.0)
    with pytest.raises(ValueError, match="another runner"):
        pl.runner_fits(runner=other)


@needs_rbds
def test_reduced_check(runner, stored):
    r = pl.runner_reduced_check(runner, stored)
    assert r["ok"], (r["fit"].objective, r["stored"]["objective"])


@needs_rbds
def test_held_out_and_tables(runner, stored):
    held = [pl.held_out_evaluation(runner, stored, velocities=v) for v in ("measured", "corrected")]
    for h in held:
        for kind in ("rigid", "wobbling"):
            for lim in pl.CONDITIONS:
                rows = h[kind][lim]
                assert [r["k"] for r in rows] == list(pl.RUNNER_SPLIT["held_out"])
                assert all(np.isfinite(r["objective"]) for r in rows)
    with pytest.raises(ValueError, match="velocities"):
        pl.held_out_evaluation(runner, stored, velocities="fitted")
    tb = pl.runner_tables(stored, held)
    n_train = 2 * 3 * len(stored["stances"])
    n_held = 2 * 3 * len(pl.RUNNER_SPLIT["held_out"])
    assert len(tb["table1"]) == len(tb["table2"]) == n_train + 3 * n_held   # measured, corrected, fitted
    assert {r[1] for r in tb["table1"]} == set(pl.RUNNER_SETS)
    for row in tb["table1"]:
        comps, total = row[4:10], row[10]
        assert total == pytest.approx(pl.phase_score(*comps), rel=1e-9)   # Table 1's formula
    assert len(tb["coefficients"]) == len(tb["seeds"]) == n_train
    for kind, _, lim, objs in tb["seeds"]:
        assert len(objs) == len(stored["settings"][kind]["seeds"]) == 2
    summ = pl.runner_summary(stored, held)
    assert set(summ["wobbling"]) == set(pl.RUNNER_SETS)
    # the stored held-out fits use the best training coefficients, and fit only the velocities
    for kind in ("rigid", "wobbling"):
        for lim in pl.CONDITIONS:
            params, src = pl._transfer(stored, kind, lim)
            assert stored["held_out"]["source"][kind][lim] == src
            for r in stored["held_out"][kind][lim]:
                assert r["fixed"] == params
                assert set(r["free"]) == {"com_velocity.x", "com_velocity.z", "u0.angle"}
            # the correction is what the source fit changed in its own measured velocities
            dv = pl.velocity_correction(stored, kind, lim)
            st = next(x for x in stored["stances"] if x["k"] == src)
            best = pl.best_row(st[kind][lim])
            assert dv["com_velocity.x"] + st["initial"]["com_velocity"][0] == pytest.approx(
                best["params"]["com_velocity.x"])


@needs_rbds
def test_touchdown_velocity_from_the_impulse(runner):
    model, target, initial = pl.runner_stance(runner, 0)
    vx, vz = initial["com_velocity"]
    px, pz = initial["pelvis_velocity"]
    # the whole body lands moving forward at about the belt speed and downward
    assert abs(vx - runner.speed) < 0.15 and -1.0 < vz < -0.5
    assert (vx, vz) != (px, pz)
    # the stored fits were made from these measured velocities
    stored = pl.runner_fits()
    assert stored["stances"][0]["initial"]["com_velocity"] == pytest.approx([vx, vz], rel=1e-12)


@needs_rbds
def test_runner_joint_loads(runner, stored):
    jl = pl.runner_joint_loads(runner, stored)
    assert [r["k"] for r in jl["stances"]] == list(pl.RUNNER_SPLIT["training"])
    for now, kept in zip(jl["stances"], stored["joint_loads"]["stances"]):
        assert now["largest"] == pytest.approx(kept["largest"], rel=1e-6)
        assert now["largest"] == max(now["rms"].values()) and now["grf_rms"] > 0


def _stored(j, d20=0.020, dun=0.045, spread=0.0, jl=20.0):
    """Fake stored runner fits: objectives j[kind][limit], two seeds a row."""
    def rows(o, d):
        return [{"objective": o, "d_vertical": d, "d_horizontal": 0.01},
                {"objective": o + spread, "d_vertical": d, "d_horizontal": 0.01}]
    d = {"20 mm": d20, "40 mm": 0.039, "unrestricted": dun}
    st = {kind: {c: rows(j[kind][i], d[c]) for i, c in enumerate(pl.CONDITIONS)} for kind in ("rigid", "wobbling")}
    stored = {"stances": [st, st, st]}
    loads = {"stances": [{"largest": jl, "grf_rms": 5.0}] * 3}
    return stored, loads


def test_runner_decisions_can_go_either_way():
    allen = {"rigid": (45.0, 18.0, 12.0), "wobbling": (44.0, 16.0, 12.0)}
    s, jl = _stored(allen)
    assert pl.runner_ordering_decision(s)["value"]
    assert pl.runner_internal_loading_decision(s, jl)["value"]
    assert not pl.runner_ordering_decision(_stored(allen, dun=0.030)[0])["value"]
    assert not pl.runner_ordering_decision(_stored(allen, d20=0.012)[0])["value"]
    assert not pl.runner_ordering_decision(_stored(allen, spread=7.0)[0])["value"]
    s, jl = _stored(allen, jl=5.0)                     # the GRF fixes the joint loads
    assert not pl.runner_internal_loading_decision(s, jl)["value"]
    s, jl = _stored({"rigid": (45.0, 18.0, 12.0), "wobbling": (14.0, 13.0, 12.0)})   # matches at 20 mm
    assert not pl.runner_internal_loading_decision(s, jl)["value"]
    s, jl = _stored({"rigid": (45.0, 30.0, 25.0), "wobbling": (44.0, 30.0, 25.0)})   # no match at all
    assert not pl.runner_internal_loading_decision(s, jl)["value"]


def test_the_verdict_needs_both_tests():
    def outs(o, il, who):
        return {pl.ORDERING_ID: scorecard.Outcome(o, f"{who} ordering"),
                pl.INTERNAL_LOADING_ID: scorecard.Outcome(il, f"{who} loading")}
    c = pl.combine_claims(outs(True, True, "R"), outs(True, False, "D"))
    assert c[pl.ORDERING_ID].value is True and "holds on both" in c[pl.ORDERING_ID].note
    il = c[pl.INTERNAL_LOADING_ID]
    assert il.value is False and "holds on the runner but not on the designed experiment" in il.note
    assert "R loading" in il.note and "D loading" in il.note
    c = pl.combine_claims(outs(False, False, "R"), outs(False, True, "D"))
    assert c[pl.ORDERING_ID].value is False and "fails on both" in c[pl.ORDERING_ID].note
    assert "holds on the designed experiment but not on the runner" in c[pl.INTERNAL_LOADING_ID].note


@needs_rbds
def test_claims_combine_the_runner_and_the_designed_experiment(runner, stored):
    rc = pl.runner_claims(runner, stored)
    entries = {e.id: e for e in scorecard.compute([pl.ORDERING_ID, pl.INTERNAL_LOADING_ID])}
    assert scorecard.REGISTRY[pl.ORDERING_ID].name.endswith("pin_linked.claims")
    for tid, key in ((pl.ORDERING_ID, "ordering"), (pl.INTERNAL_LOADING_ID, "internal_loading")):
        e = entries[tid]
        assert f"Holds on the runner: {'yes' if rc[key]['value'] else 'no'}" in e.note, e.note
        des_ok = "Holds on the designed experiment: yes" in e.note
        assert des_ok or "Holds on the designed experiment: no" in e.note
        assert e.status == ("claim-holds" if rc[key]["value"] and des_ok else "claim-fails"), e.note
        assert "REAL RUNNER" in e.note and "RBDS008" in e.note and "DESIGNED EXPERIMENT" in e.note
        assert "Verdict" in e.note
    assert "joint reaction forces" in entries[pl.INTERNAL_LOADING_ID].note
    # without the runner's data: the stored values and stored joint loads, said so
    off = pl.runner_claims(None, stored)
    assert off["ordering"] == rc["ordering"] and not off["checked"]
    assert "not re-evaluated" in pl.runner_outcomes(off)[pl.ORDERING_ID].note


@needs_rbds
def test_scorecard_entries_differ():
    entries = {e.id: e for e in scorecard.compute([pl.OBJECTIVE_ID, pl.COMPRESSION_ID])}
    for i, n in ((pl.OBJECTIVE_ID, 3), (pl.COMPRESSION_ID, 3)):
        e = entries[i]
        assert e.status == "differs", e.note
        assert len(e.reproduced) == n and all(np.isfinite(e.reproduced))
        assert "not the triple-jump" in e.note and "RBDS008" in e.note
    assert "held-out" in entries[pl.OBJECTIVE_ID].note and "corrected" in entries[pl.OBJECTIVE_ID].note
