"""The designed experiment of the pin-linked chapter (runimpact.studies.pin_linked, second part).

A DESIGNED EXPERIMENT WITH KNOWN TRUTH, not triple-jump data: a running
stance with wobbling masses and a foot that compresses at most 20 mm is the
target; the rigid pin-linked model is fitted under Allen et al.'s three
foot-compression limits, and the wobbling model is fitted to show that the
search recovers the truth.  The full fits are stored
(``pin_linked_experiment_fits.json``); these tests check that the stored
fits still belong to the truth the code makes and still give their stored
objectives, re-run a reduced fit against them, and check the decisions of
the two claims (and that the decisions can come out either way).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from runimpact import fit
from runimpact import matching as mt
from runimpact.book import scorecard
from runimpact.studies import pin_linked as pk


@pytest.fixture(scope="module")
def truth():
    target, res = pk.truth_target()
    return target, res


@pytest.fixture(scope="module")
def stored(truth):
    return pk.experiment_fits(target=truth[0])


def test_the_truth_is_a_plausible_stance_with_a_20mm_foot(truth):
    target, r = truth
    d = pk.StanceDesign()
    bw = d.body_weight
    assert r.model.total_mass() == pytest.approx(72.6, rel=1e-12)
    assert 0.20 < target.contact_time < 0.24 and r.status == 1
    # the foot compresses at most 20 mm, vertically and horizontally
    assert max(h.compression.max() for h in r.contacts.values()) <= 0.020
    assert max(np.abs(h.s).max() for h in r.contacts.values()) <= 0.020
    # wobbling masses move, within Allen et al.'s limits
    for w, h in r.wobbling.items():
        assert 0.002 < h.excursion.max() < mt.WOBBLING_LIMITS[w.removesuffix("_w")]
    # the GRF follows the designed one: impact peak, then the active peak
    _, fx, fz = pk.designed_grf(d, r.t)
    assert np.sqrt(np.mean((r.grf_z - fz) ** 2)) < 0.1 * bw
    assert np.sqrt(np.mean((r.grf_x - fx) ** 2)) < 0.1 * bw
    early = r.t < 0.04
    assert r.grf_z[early].max() > 1.4 * bw and r.grf_z.max() > 1.8 * bw
    assert r.grf_x[r.t < 0.08].min() < -0.2 * bw and r.grf_x[r.t > 0.14].max() > 0.2 * bw
    # the trunk stays within 3 degrees of its designed lean
    assert np.all(np.abs(r.segments["trunk"].angle - d.lean) < np.radians(3.0))
    # designed joint angles in the ranges of running (degrees, this library's signs)
    knee = -np.degrees(r.joints["knee"].angle)
    hip = np.degrees(r.joints["hip"].angle)
    assert 15 < knee[0] < 35 and 40 < knee.max() < 55 and 15 < knee[-1] < 35
    assert 25 < hip[0] < 45 and hip[-1] < -5


def test_the_truth_scores_zero_and_the_rigid_model_does_not(truth):
    target, r = truth
    init = pk.truth_initial()
    p = r.model.params
    obj = fit.PlanarObjective(r.model, target, {"k1h": (1e3, 1e6, "log")}, limit="20 mm",
                              q0=init["q0"], com_velocity=init["com_velocity"])
    assert obj([[p["k1h"]]])[0] == pytest.approx(0.0, abs=1e-9)
    rigid = r.model.rigid()
    assert rigid.total_mass() == pytest.approx(r.model.total_mass()) and not rigid.wobbling
    obj_r = fit.PlanarObjective(rigid, target, {"k1h": (1e3, 1e6, "log")}, limit="20 mm",
                                q0=init["q0"], com_velocity=init["com_velocity"])
    assert obj_r([[p["k1h"]]])[0] > 5.0                       # the truth's foot does not do


def test_stored_fits_belong_to_this_truth_and_reproduce(truth, stored):
    target, r = truth
    assert stored["target"] == pytest.approx(pk.target_identity(target))
    assert "DESIGNED EXPERIMENT" in stored["note"]
    assert stored["settings"]["rigid"] == {k: list(v) if isinstance(v, tuple) else v
                                           for k, v in pk.FIT_SETTINGS.items()}
    assert set(stored["rigid"]) == set(pk.CONDITIONS)
    init = pk.truth_initial()
    rigid = r.model.rigid()
    for cond, rows in stored["rigid"].items():
        assert [row["seed"] for row in rows] == list(pk.FIT_SETTINGS["seeds"])
        best = pk.best_row(rows)
        now = pk.evaluate_row(best, target, rigid, init)
        # to the study's own tolerance (designed_experiment): the truth and the fits are simulated
        # again, and builds on other machines agree to about 1e-7, not to the last digit
        assert now["objective"] == pytest.approx(best["objective"], rel=1e-6), cond
        assert now["d_vertical"] == pytest.approx(best["d_vertical"], rel=1e-6), cond
        assert best["n_failed"] < 0.05 * best["nfev"]
        lim = mt.FOOT_LIMITS[cond]
        assert best["limit"] == lim
    wob = pk.best_row(stored["wobbling"])
    now = pk.evaluate_row(wob, target, r.model, init)
    assert now["objective"] == pytest.approx(wob["objective"], rel=1e-6)
    # a changed target is refused by name
    other = mt.StanceTarget(target.t, target.grf_x, 1.01 * target.grf_z, name=target.name)
    with pytest.raises(ValueError, match="another target: .*peak_fz"):
        pk.experiment_fits(target=other)


def test_a_reduced_fit_comes_close_to_the_stored_full_fit(truth, stored):
    import warnings

    target, r = truth
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check = pk.reduced_check(target, r.model.rigid(), pk.truth_initial(), stored=stored)
    res = check["fit"]
    warned = [w for w in caught if issubclass(w.category, fit.FitBoundWarning)]
    assert bool(res.at_bound) == bool(warned)                   # a bound reached is said
    for k in res.at_bound:
        assert k in str(warned[0].message) and k in res.summary()
    assert check["ok"], (check["objective_ratio"], check["compression_difference"])
    assert res.nfev < 5000 and res.elapsed < 30.0
    assert res.limit is None and res.foot_penalty == 0.0


def test_the_wobbling_model_recovers_the_truth(stored):
    row = pk.best_row(stored["wobbling"])
    assert row["objective"] < 1.0 and row["limit"] == 0.020
    errors = pk.recovery_errors(row["params"], stored["truth"])
    names = set(errors)
    assert {"com_velocity.x", "com_velocity.z", "u0.angle", "static_force_h", "static_force_f"} <= names
    assert {n for n in names if n.startswith(("k7", "k8"))} == {f"k{i}_{s}" for i in (7, 8)
                                                                 for s in ("trunk", "thigh", "shank")}
    bad = {k: v for k, v in errors.items() if not v[2]}
    # Found, not expected: the damping of the 2.1 kg shank mass is not recovered
    # (the stored fit puts it at 2.1 x the truth, a second seed at 2.6 x, with
    # objectives of 0.6-1 %); every other value is within its stated tolerance.
    assert set(bad) <= {"k8_shank"}, bad


@pytest.fixture(scope="module")
def joint_loads(truth, stored):
    target, r = truth
    return pk.designed_joint_loads(stored, target, r, pk.truth_initial())


def test_claim_decisions_on_the_stored_fits(stored, joint_loads):
    o = pk.ordering_decision(stored["rigid"])
    il = pk.internal_loading_decision(stored["rigid"], stored["wobbling"], joint_loads)
    assert o["value"] == (o["ordered"] and o["hits_limit"] and o["needs_more_than_40mm"])
    assert o["margin"] >= pk.ORDER_MARGIN
    assert il["threshold"] == pytest.approx(15.2)
    assert il["value"] == (il["rigid_20mm"] > il["threshold"] >= il["compliant_20mm"]
                           and il["joint_load_difference"] > il["threshold"])
    assert il["joint_load_condition"] == min(pk.CONDITIONS, key=lambda c: pk.best_row(stored["rigid"][c])["objective"])


def test_joint_loads_of_the_rigid_fits_against_the_truth(truth, stored, joint_loads):
    target, r = truth
    # the truth against itself: no difference; the rigid fits' loads differ, more than their GRF
    same = pk.joint_load_difference(r, r)
    assert same["largest"] == 0.0 and same["grf_rms"] == 0.0
    for c in pk.CONDITIONS:
        d = joint_loads[c]
        assert set(d["rms"]) == set(pk.JOINTS)
        assert d["objective"] == pytest.approx(pk.best_row(stored["rigid"][c])["objective"])
        assert d["largest"] == max(d["rms"].values()) > 0.0
        # the reference peaks are the truth's own (hip < knee < ankle: less mass below)
        for j in pk.JOINTS:
            assert d["peak_reference"][j] == pytest.approx(np.hypot(*r.joints[j].force.T).max())
    # Found, not expected: the rigid model matching the GRF to about 9 % gets the hip's reaction
    # force wrong by about 22 % of its peak (the wobbling masses of thigh and shank carry load)
    best = joint_loads[joint_loads["best"]]
    assert best["largest"] > best["grf_rms"]
    with pytest.raises(ValueError, match="joint 'elbow'"):
        pk.joint_load_difference(r, r, joints=("elbow",))


def _rows(j20, j40, jun, d20=0.020, dun=0.045, spread=0.0):
    def row(j, d):
        return {"objective": j, "d_vertical": d, "d_horizontal": 0.01}
    return {"20 mm": [row(j20, d20), row(j20 + spread, d20)], "40 mm": [row(j40, 0.039)],
            "unrestricted": [row(jun, dun)]}


def test_the_decisions_can_go_either_way():
    assert pk.ordering_decision(_rows(45.0, 18.0, 12.0))["value"]            # Allen et al.'s pattern
    assert not pk.ordering_decision(_rows(45.0, 18.0, 12.0, dun=0.030))["value"]
    assert not pk.ordering_decision(_rows(45.0, 18.0, 12.0, d20=0.015))["value"]
    assert not pk.ordering_decision(_rows(12.05, 12.0, 11.95))["value"]      # within the margin
    assert not pk.ordering_decision(_rows(45.0, 18.0, 12.0, spread=7.0))["value"]
    rig = _rows(44.0, 18.0, 12.0)
    wrong, right = {"best": "unrestricted", "unrestricted": {"largest": 30.0}}, \
        {"best": "unrestricted", "unrestricted": {"largest": 5.0}}
    assert pk.internal_loading_decision(rig, [{"objective": 1.0}], wrong)["value"]
    assert not pk.internal_loading_decision(rig, [{"objective": 1.0}], right)["value"]   # loads right
    assert not pk.internal_loading_decision(rig, [{"objective": 20.0}], wrong)["value"]
    assert not pk.internal_loading_decision(_rows(9.0, 9.0, 9.0), [{"objective": 1.0}], wrong)["value"]


def test_designed_outcomes_say_it_is_a_designed_experiment(stored, joint_loads):
    out = pk.designed_experiment()
    o = pk.ordering_decision(stored["rigid"])
    il = pk.internal_loading_decision(stored["rigid"], stored["wobbling"], joint_loads)
    for tid, dec in ((pk.ORDERING_ID, o), (pk.INTERNAL_LOADING_ID, il)):
        assert out[tid].value is dec["value"]
        assert "DESIGNED EXPERIMENT" in out[tid].note and "not triple-jump data" in out[tid].note
        assert "Holds on the designed experiment" in out[tid].note
    assert "joint reaction forces" in out[pk.INTERNAL_LOADING_ID].note
    # the scorecard rows are the combined decisions (runner and designed experiment:
    # tests/test_study_pin_linked_runner.py)
    for tid in (pk.ORDERING_ID, pk.INTERNAL_LOADING_ID):
        assert scorecard.REGISTRY[tid].name.endswith("pin_linked.claims")


def test_broken_stored_fits_are_an_error(stored, tmp_path, monkeypatch):
    import json

    bad = copy.deepcopy(stored)
    for row in bad["rigid"]["20 mm"]:
        row["objective"] -= 1.0                    # no longer what their parameters give
    path = tmp_path / "fits.json"
    path.write_text(json.dumps(bad), encoding="utf-8")
    monkeypatch.setattr(pk, "EXPERIMENT_FILE", path)
    with pytest.raises(RuntimeError, match="stored rigid 20 mm fit gives"):
        pk.designed_experiment()
    entry = scorecard.compute([pk.ORDERING_ID])[0]
    assert entry.status == "error" and "regenerate" in entry.note
    monkeypatch.setattr(pk, "EXPERIMENT_FILE", tmp_path / "none.json")
    with pytest.raises(FileNotFoundError, match="write_experiment_fits"):
        pk.experiment_fits()
