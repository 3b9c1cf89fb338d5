"""Active models: muscle tuning of the Liu--Nigg body when the shoe changes.

The computations of the book's chapter *Active models: muscle tuning*
(review section 3, eqs 11--13).  A controller retunes the lower-body
soft-tissue coupling ``k2`` [N/m], ``c2`` [N s/m] of the four-body Liu &
Nigg model when the shoe changes from a default shoe to a harder and to a
softer one, by minimising one of three costs with a bounded compass search
(:mod:`runimpact.tuning`).  Two bodies:

``"published"``
    The Liu--Nigg model as published (review Tables 2--3, touchdown
    0.6 m/s for all masses, springs unstretched): :func:`published_body`.
``"fitted"``
    The Liu--Nigg model fitted to a real runner in the validation chapter
    (RBDS008 at 3.5 m/s; the stored fit of lowest cost of the ``main`` free
    set on the ``halves`` split), read from that chapter's stored fits
    (:data:`FITS_FILE`): :func:`fitted_body`.

The review's active body is Zadpoor et al.'s (2007) *modified* Liu--Nigg
model, whose parameters are not available here; both bodies are
substitutes, labelled as such.

What is chosen here (the review does not print it)
-------------------------------------------------
- **Shoes.** The review's default shoe ``(b0, d0)`` is not printed.  The
  shoe change is half the difference between Liu & Nigg's soft and hard
  shoes in each direction, ``step = (soft - hard) / 2`` in ``(b, d)``:
  harder = default - step, softer = default + step (:func:`shoes`).  For the
  published body the default is the midpoint of the two published shoes, so
  that the harder and the softer shoe *are* the published hard and soft
  shoes.  For the fitted body the default is the runner's own fitted shoe
  (the hard shoe's exponents with the fitted ``a`` and ``c``).
- **Bounds** ``k2`` in 1--100 kN/m and ``c2`` in 50--5000 N s/m (a factor
  of about ten either side of the published 6 kN/m and 650 N s/m); the
  search runs in their logarithms and starts from the best point of a
  7 x 7 log-grid over the bounds and the published values (the costs have
  kinks and more than one valley).
- **Lambda** is the vibration chapter's amplitude of ``x2 - x1``
  (:func:`runimpact.tuning.soft_tissue_amplitude`).

The claim (:func:`claim_test`)
------------------------------
``review.claim.active_constant_force``: tuning with ``J_f`` keeps the
impact and active peaks near their defaults, with ``J_v1`` keeps the
vibration amplitude, and ``J_fv`` balances both.  Test, for each shoe
change on each body:

1. ``J_f``: after tuning, both peaks lie within :data:`FORCE_TOL` of
   their default values;
2. ``J_v1``: after tuning, Lambda lies within :data:`VIBRATION_TOL` of its
   default;
3. ``J_fv`` ("balances both"; the review: it predicts forces *and*
   vibration levels in agreement with runners, whose both stay nearly
   constant): after tuning, both peaks lie within :data:`FORCE_TOL` and
   Lambda within :data:`VIBRATION_TOL` of their defaults.  The note also
   gives the weaker reading, a compromise: the force error
   ``|dp1|/p1_0 + |dp2|/p2_0`` against that of the ``J_v1`` optimum, the
   vibration error ``|dLambda|/Lambda_0`` against that of the ``J_f``
   optimum.

A part whose cost is undefined on a body (``J_f`` and ``J_fv`` need an
impact peak, which the fitted body does not have) is *untestable* there.
The claim holds if every testable part holds on both bodies; the note says
which parts were testable.
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

import warnings

from .. import tuning
from ..book.scorecard import Outcome, reproduces
from ..catalogue import LN_SHOES
from ..catalogue import model as _model
from ..fit import FitBoundWarning
from ..simulate import simulate

__all__ = [
    "V0",
    "BOUNDS",
    "COARSE",
    "FITS_FILE",
    "FIT_KEY",
    "FORCE_TOL",
    "VIBRATION_TOL",
    "BODIES",
    "shoe_step",
    "published_body",
    "fitted_parameters",
    "fitted_body",
    "body",
    "shoes",
    "retune",
    "landscape_grid",
    "landscapes",
    "PartResult",
    "ClaimTest",
    "claim_test",
    "TuningExplorer",
]

#: Touchdown velocity of the published body, all masses [m/s] (Nigg & Liu 1999).
V0 = 0.6
#: Search bounds of the controlled couplings [N/m, N s/m].
BOUNDS = {"k2": (1.0e3, 1.0e5), "c2": (50.0, 5.0e3)}
#: Points per parameter of the coarse log-grid that starts each search
#: (:meth:`runimpact.tuning.ActiveModel.tune`).
COARSE = 7
#: The validation chapter's stored fits (read as JSON; see :func:`fitted_parameters`).
FITS_FILE = Path(__file__).with_name("liu_nigg_validation_fits.json")
#: The stored fit used: free set ``main`` on the ``halves`` split.
FIT_KEY = "main/halves"
#: Largest relative change of each peak after tuning with J_f for "nearly constant" [-].
FORCE_TOL = 0.05
#: Largest relative change of Lambda after tuning with J_v1 [-].
VIBRATION_TOL = 0.05
#: The two bodies.
BODIES = ("published", "fitted")
#: The LN masses, scaled together to a runner's mass.
_MASSES = ("m1", "m2", "m3", "m4")
#: LN's split of k4 + k5 (10 and 18 kN/m in parallel), as in the validation chapter.
_K4_SHARE = 10.0 / 28.0


def shoe_step() -> dict:
    """Half the difference soft - hard of Liu & Nigg's shoe exponents, ``{"b": ..., "d": ...}`` [-]."""
    return {k: 0.5 * (LN_SHOES["soft"][k] - LN_SHOES["hard"][k]) for k in ("b", "d")}


def published_body() -> tuning.ActiveModel:
    """The Liu--Nigg model as published, 0.6 m/s, in the default shoe midway between its two shoes."""
    mid = {k: 0.5 * (LN_SHOES["soft"][k] + LN_SHOES["hard"][k]) for k in ("b", "d")}
    return tuning.ActiveModel(_model("liu-nigg", shoe="hard", v0=V0, **mid), BOUNDS, coarse=COARSE)


def fitted_parameters(path: str | Path = FITS_FILE, key: str = FIT_KEY) -> dict:
    """The stored validation fit of lowest cost, as Liu--Nigg model parameters [SI units].

    The stored free parameters map to the model as in the validation
    chapter: ``v_low`` sets the touchdown velocities of m1 and m2, ``v_up``
    those of m3 and m4 [m/s]; ``k45`` [N/m] splits into ``k4``, ``k5`` in
    LN's 10 : 18 proportion; the four masses keep LN's proportions scaled to
    the runner's mass [kg]; ``a``, ``c``, ``k1``, ``k3``, ``c4`` are model
    parameters.

    Parameters
    ----------
    path : path-like, optional
        The stored fits (default :data:`FITS_FILE`).
    key : str, optional
        ``"free set/split"`` of the stored fits (default :data:`FIT_KEY`).

    Returns
    -------
    dict
        ``"params"`` (model parameter overrides), ``"runner"`` (the file's
        record of the runner), ``"seed"``, ``"cost"`` [N] and ``"at_bound"``.

    Raises
    ------
    FileNotFoundError, KeyError, ValueError
        For a missing file, a missing ``key`` (the message lists the stored
        ones), or a record without the runner's mass.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"no stored validation fits at {str(p)!r}")
    stored = json.loads(p.read_text(encoding="utf-8"))
    fits = stored.get("fits", {})
    if key not in fits:
        raise KeyError(f"no stored fit {key!r} in {str(p)!r}; stored: {sorted(fits)}")
    row = min(fits[key], key=lambda r: r["cost"])
    runner = stored.get("runner", {})
    mass = runner.get("mass")
    if not isinstance(mass, (int, float)) or not mass > 0:
        raise ValueError(f"the stored fits at {str(p)!r} do not record the runner's mass")
    ln = _model("liu-nigg", shoe="hard")
    total = sum(ln.params[n] for n in _MASSES)
    q = row["params"]
    over = {n: ln.params[n] * float(mass) / total for n in _MASSES}
    for k, v in q.items():
        if k == "v_low":
            over.update(v1_0=v, v2_0=v)
        elif k == "v_up":
            over.update(v3_0=v, v4_0=v)
        elif k == "k45":
            over.update(k4=_K4_SHARE * v, k5=(1 - _K4_SHARE) * v)
        else:
            over[k] = v
    return {"params": over, "runner": dict(runner), "seed": row.get("seed"),
            "cost": row.get("cost"), "at_bound": list(row.get("at_bound", []))}


def fitted_body(path: str | Path = FITS_FILE, key: str = FIT_KEY) -> tuning.ActiveModel:
    """The Liu--Nigg model fitted to the validation chapter's runner, in its own shoe."""
    return tuning.ActiveModel(_model("liu-nigg", shoe="hard").with_params(
        **fitted_parameters(path, key)["params"]), BOUNDS, coarse=COARSE)


def body(name: str) -> tuning.ActiveModel:
    """One of :data:`BODIES` (``"published"`` or ``"fitted"``)."""
    if name == "published":
        return published_body()
    if name == "fitted":
        return fitted_body()
    raise ValueError(f"body must be one of {BODIES}, got {name!r}")


def _active(active):
    if not isinstance(active, tuning.ActiveModel):
        raise TypeError(f"active must be a runimpact.tuning.ActiveModel (e.g. body('published')), "
                        f"got {type(active).__name__}")


def shoes(active: tuning.ActiveModel) -> dict:
    """The harder and the softer shoe of a body: its default shoe -/+ :func:`shoe_step`."""
    _active(active)
    step = shoe_step()
    d = active.default_shoe
    return {"harder": {k: round(d[k] - step[k], 10) for k in ("b", "d")},
            "softer": {k: round(d[k] + step[k], 10) for k in ("b", "d")}}


def retune(active: tuning.ActiveModel, costs=tuning.COSTS) -> dict:
    """Every defined cost's tuning for each shoe change: ``(change, cost) -> Tuning``.

    Costs undefined for the body (:meth:`runimpact.tuning.ActiveModel.defined`)
    are left out.  An optimum on a bound is kept (its ``at_bound`` says so);
    the bound warning is not repeated here.
    """
    _active(active)
    if isinstance(costs, str) or not all(isinstance(c, str) for c in costs):
        raise ValueError(f"costs must be a sequence of cost names from {tuning.COSTS}, got {costs!r}")
    for c in costs:
        if c not in tuning.COSTS:
            raise ValueError(f"costs: {c!r} is not one of {tuning.COSTS}")
    out = {}
    for change, shoe in shoes(active).items():
        for c in costs:
            if active.defined(c):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", FitBoundWarning)
                    out[(change, c)] = active.tune(shoe, c)
    return out


def landscape_grid(n: int = 41) -> tuple[np.ndarray, np.ndarray]:
    """A log-spaced grid of ``n`` values of k2 [N/m] and of c2 [N s/m] over :data:`BOUNDS`."""
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, numbers.Integral) or n < 2:
        raise ValueError(f"n must be an integer of at least 2, got {n!r}")
    return np.geomspace(*BOUNDS["k2"], int(n)), np.geomspace(*BOUNDS["c2"], int(n))


def landscapes(active: tuning.ActiveModel, n: int = 41) -> dict:
    """The landscape of each shoe change over :func:`landscape_grid`: ``change -> Landscape``."""
    k2, c2 = landscape_grid(n)
    return {change: active.landscape(shoe, k2, c2) for change, shoe in shoes(active).items()}


# ---------------------------------------------------------------------------
# the claim
# ---------------------------------------------------------------------------


def _force_error(f: Mapping, ref: Mapping) -> float:
    return abs(f["p1"] - ref["p1"]) / ref["p1"] + abs(f["p2"] - ref["p2"]) / ref["p2"]


def _vibration_error(f: Mapping, ref: Mapping) -> float:
    return abs(f["lam"] - ref["lam"]) / ref["lam"]


@dataclass(frozen=True)
class PartResult:
    """One part of the claim on one body and one shoe change.

    Attributes
    ----------
    part : str
        ``"J_f"``, ``"J_v1"`` or ``"J_fv"``.
    change : str
        ``"harder"`` or ``"softer"``.
    holds : bool or None
        None when the part is untestable on the body.
    detail : str
        The numbers behind the verdict.
    """

    part: str
    change: str
    holds: bool | None
    detail: str


@dataclass(frozen=True)
class ClaimTest:
    """The claim's test on the bodies (:func:`claim_test`).

    Attributes
    ----------
    parts : dict
        Body -> list of :class:`PartResult`.
    verdict : bool
        Every testable part holds on every body.
    body_verdicts : dict
        Body -> True / False (its testable parts) .
    """

    parts: dict
    verdict: bool
    body_verdicts: dict

    def note(self) -> str:
        """The test and its outcome, one sentence per body."""
        out = []
        for b, rows in self.parts.items():
            tested = [r for r in rows if r.holds is not None]
            untested = sorted({r.part for r in rows if r.holds is None})
            text = "; ".join(f"{r.part} {r.change}: {r.detail} -> {'holds' if r.holds else 'fails'}"
                             for r in tested)
            if untested:
                text += f"; untestable: {', '.join(untested)} (no impact peak in the default run)"
            out.append(f"{b} body: {text}")
        return " | ".join(out)


def _parts(tunings: Mapping, change: str, default: Mapping, defined: Mapping) -> list:
    rows = []
    tf, tv, tfv = (tunings.get((change, c)) for c in tuning.COSTS)
    if defined["J_f"]:
        a = tf.after
        e1, e2 = (abs(a[k] - default[k]) / default[k] for k in ("p1", "p2"))
        rows.append(PartResult("J_f", change, bool(e1 <= FORCE_TOL and e2 <= FORCE_TOL),
                               f"p1 {100 * e1:.1f} %, p2 {100 * e2:.1f} % from default "
                               f"(limit {100 * FORCE_TOL:g} %)"))
    else:
        rows.append(PartResult("J_f", change, None, "undefined"))
    e = _vibration_error(tv.after, default)
    rows.append(PartResult("J_v1", change, bool(e <= VIBRATION_TOL),
                           f"Lambda {100 * e:.2f} % from default (limit {100 * VIBRATION_TOL:g} %)"))
    if defined["J_fv"]:
        a = tfv.after
        e1, e2 = (abs(a[k] - default[k]) / default[k] for k in ("p1", "p2"))
        ev = _vibration_error(a, default)
        ef, ef_v1 = e1 + e2, _force_error(tv.after, default)
        ev_f = _vibration_error(tf.after, default)
        holds = e1 <= FORCE_TOL and e2 <= FORCE_TOL and ev <= VIBRATION_TOL
        rows.append(PartResult("J_fv", change, bool(holds),
                               f"p1 {100 * e1:.1f} %, p2 {100 * e2:.1f} %, Lambda {100 * ev:.1f} % from "
                               f"default (limits {100 * FORCE_TOL:g} %, {100 * VIBRATION_TOL:g} %); as a "
                               f"compromise: force error {ef:.3f} vs {ef_v1:.3f} at the J_v1 optimum, "
                               f"vibration error {ev:.3f} vs {ev_f:.3f} at the J_f optimum"))
    else:
        rows.append(PartResult("J_fv", change, None, "undefined"))
    return rows


def claim_test(tunings: Mapping[str, Mapping], actives: Mapping[str, tuning.ActiveModel]) -> ClaimTest:
    """Decide the claim from each body's tunings (module docstring).

    Parameters
    ----------
    tunings : mapping
        Body name -> :func:`retune` result.
    actives : mapping
        Body name -> its :class:`runimpact.tuning.ActiveModel`.

    Returns
    -------
    ClaimTest

    Raises
    ------
    ValueError
        If the bodies of ``tunings`` and ``actives`` differ, or a body has
        no J_v1 tuning for a shoe change.
    """
    if set(tunings) != set(actives) or not tunings:
        raise ValueError(f"tunings and actives must name the same bodies, got {sorted(tunings)} and "
                         f"{sorted(actives)}")
    parts, verdicts = {}, {}
    for b, act in actives.items():
        rows = []
        for change in ("harder", "softer"):
            if (change, "J_v1") not in tunings[b]:
                raise ValueError(f"tunings[{b!r}] has no J_v1 tuning for the {change} shoe")
            rows += _parts(tunings[b], change, act.default, {c: act.defined(c) for c in tuning.COSTS})
        parts[b] = rows
        verdicts[b] = all(r.holds for r in rows if r.holds is not None)
    return ClaimTest(parts=parts, verdict=all(verdicts.values()), body_verdicts=verdicts)


@reproduces("review.claim.active_constant_force", chapter="active-models")
def active_constant_force() -> Mapping[str, Outcome]:
    """The review's claim on muscle tuning (section 3), decided on both bodies.

    Returns
    -------
    dict
        Target id -> :class:`runimpact.book.scorecard.Outcome` (boolean value).
    """
    actives = {b: body(b) for b in BODIES}
    test = claim_test({b: retune(a) for b, a in actives.items()}, actives)
    step = shoe_step()
    note = (f"Test per body and shoe change (default shoe -/+ (b, d) step ({step['b']:.2f}, "
            f"{step['d']:.2f}); published body: default midway between Liu & Nigg's shoes, so the "
            f"changes are their hard and soft shoes, 0.6 m/s; fitted body: RBDS008's stored "
            f"validation fit in its own shoe): J_f keeps both peaks within {100 * FORCE_TOL:g} %, "
            f"J_v1 keeps Lambda within {100 * VIBRATION_TOL:g} %, J_fv keeps both peaks and Lambda "
            f"within these limits. Compass search in "
            f"log(k2, c2), k2 1-100 kN/m, c2 50-5000 N s/m, from the best point of a 7 x 7 log-grid over the bounds and the published 6 kN/m, 650 N s/m. "
            f"Holds if every testable part holds on both bodies. {test.note()}. Both bodies are "
            f"substitutes: the review's body (Zadpoor et al. 2007's modified model) is not available.")
    return {"review.claim.active_constant_force": Outcome(test.verdict, note)}


@reproduces("review.fig2.impact_peak", "review.fig2.active_peak", chapter="active-models")
def fig2_peaks() -> Mapping[str, Outcome]:
    """The review's Fig 2 peaks: not comparable, the body behind them is not available.

    The published body's default-shoe peaks are shown for context, never judged.
    """
    act = published_body()
    bw = simulate(act.model(), tuning.T_END).body_weight()
    why = ("Fig 2 is drawn with Zadpoor et al.'s (2007) modified four-body model, whose parameters "
           "are not printed in the review nor available here; ")
    return {
        "review.fig2.impact_peak": Outcome(
            act.default["p1"] / bw, why + f"shown: the published Liu-Nigg body in the default shoe of "
            f"the active-models chapter, 0.6 m/s, impact peak at {1e3 * act.default['t1']:.1f} ms "
            f"(not comparable).", status="not-yet"),
        "review.fig2.active_peak": Outcome(
            act.default["p2"] / bw, why + f"shown: the same run's active peak at "
            f"{1e3 * act.default['t2']:.0f} ms (not comparable).", status="not-yet"),
    }


# ---------------------------------------------------------------------------
# explorer
# ---------------------------------------------------------------------------


class TuningExplorer:
    """Compute function of the chapter's explorer: shoe (b, d) and cost -> tuned k2, c2 and the GRF.

    Parameters
    ----------
    active : runimpact.tuning.ActiveModel
        The body (default: :func:`published_body`).
    b, d : sequence of float
        Shoe exponents of the grid [-].
    """

    #: Names of the metrics returned by :meth:`__call__`, in order.
    METRICS = ("tuned k2 (kN/m)", "tuned c2 (N s/m)", "cost before", "cost after",
               "impact peak before (BW)", "impact peak after (BW)", "default impact peak (BW)",
               "active peak before (BW)", "active peak after (BW)", "default active peak (BW)",
               "Λ before (mm)", "Λ after (mm)", "default Λ (mm)")

    def __init__(self, active: tuning.ActiveModel | None = None, *,
                 b=(1.29, 1.38, 1.47, 1.56, 1.65), d=(0.72, 0.74, 0.76)):
        self.active = published_body() if active is None else active
        self.controls = {"b": [float(v) for v in b], "d": [float(v) for v in d],
                         "cost": [c for c in tuning.COSTS if self.active.defined(c)]}
        self.labels = {"b": "shoe stiffness exponent b (-)", "d": "shoe damping exponent d (-)",
                       "cost": "cost"}
        self._bw = simulate(self.active.model(), tuning.T_END).body_weight()

    def __len__(self) -> int:
        return math.prod(len(v) for v in self.controls.values())

    def __call__(self, b: float, d: float, cost: str) -> dict:
        """The explorer's data at one grid point.

        Returns
        -------
        dict
            ``x``: time from touchdown [ms]; ``curves``: the GRF [BW] of the
            default shoe, of the new shoe before and after tuning;
            ``metrics``: :attr:`METRICS` (NaN where the tuning is impossible,
            e.g. no impact peak at the start).
        """
        act, bw = self.active, self._bw
        shoe = {"b": float(b), "d": float(d)}
        ref = simulate(act.model(), tuning.T_END)
        before = simulate(act.model(shoe), tuning.T_END)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", FitBoundWarning)
                tn = act.tune(shoe, cost)
        except ValueError:
            tn = None
        after = simulate(act.model(shoe, tn.optimum), tuning.T_END) if tn is not None else before
        n = min(len(ref.t), len(before.t), len(after.t))
        nan = math.nan
        dflt = act.default
        bef = tn.before if tn is not None else dict.fromkeys(("p1", "p2", "lam"), nan)
        aft = tn.after if tn is not None else dict.fromkeys(("p1", "p2", "lam"), nan)
        vals = ((tn.optimum["k2"] / 1e3, tn.optimum["c2"], tn.fun_start, tn.fun) if tn is not None
                else (nan, nan, nan, nan))
        vals += (bef["p1"] / bw, aft["p1"] / bw, dflt["p1"] / bw, bef["p2"] / bw, aft["p2"] / bw,
                 dflt["p2"] / bw, 1e3 * bef["lam"], 1e3 * aft["lam"], 1e3 * dflt["lam"])
        return {"x": 1e3 * ref.t[:n],
                "curves": {"default shoe": ref.grf[:n] / bw, "new shoe, passive": before.grf[:n] / bw,
                           "new shoe, tuned": after.grf[:n] / bw},
                "metrics": dict(zip(self.METRICS, (float(v) for v in vals)))}
