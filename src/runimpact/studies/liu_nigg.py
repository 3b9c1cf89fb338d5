"""The four-body Liu & Nigg (LN) model: Nigg & Liu (1999) reproduced and investigated.

Nigg & Liu (1999) simulated the LN model (catalogue ``"liu-nigg"``) with a
hard and a soft shoe, one touchdown velocity (:data:`V0`) for all four masses and all
springs unstretched, and report the vertical impact force peak ``Fzi`` and
the maximal vertical loading rate ``Gzi`` (Results and Fig 2b).  Their
``hard1`` and ``hard2`` conditions (Fig 2b caption) lower, in the hard-shoe
system, either ``k1`` and ``c1`` (the spring and damper joining the lower and
upper rigid masses, m1--m3) to 1 kN/m and 100 kg/s, or ``k2`` and ``c2`` (the
lower rigid to lower wobbling mass, m1--m2) to 2 kN/m and 250 kg/s.  Figs 4--6
vary the pairs (k1, c1) and (k2, c2) and report ``Fzi`` [BW], the maximal
deceleration ``a_z`` of the lower rigid mass [g] and the maximal vertical
displacement ``d_z`` of the upper rigid mass [mm].

Simulated as published the model does **not** give the published numbers
(Zadpoor & Nikooyan 2006); the scorecard reports what it gives.  This module
holds the computations of the book's Liu--Nigg chapter:

* the published conditions and their metrics (:func:`simulate_ln`,
  :func:`ln_metrics`, :func:`sweep_ln`);
* the coupling sweeps of Figs 4--6 (:func:`coupling_sweeps`);
* an integrator independent of the library's -- SciPy's ``solve_ivp`` on
  equations typed by hand (:func:`ln_rhs`, :func:`simulate_independent`,
  :func:`integrator_check`);
* the sensitivity of the impact peak to the touchdown velocity, the initial
  state of the springs (:func:`runimpact.models.with_preload`), the mass order of the
  1999 prose (:data:`MASSES_1999`) and the loading-rate definition
  (:func:`velocity_sensitivity`, :func:`variant_table`,
  :func:`loading_rate_definitions`);
* a bounded search for conditions that would give the published peaks
  (:func:`search_conditions`, :data:`SEARCHES`, :data:`PLAUSIBLE`);
* the explicit tests that decide the published claims
  (:func:`damping_dominates`, :func:`shoe_not_coupling`,
  :func:`negligible`, :func:`published_unreachable`);

Definitions
-----------
Impact peak, ``Fzi`` [N]
    :func:`runimpact.metrics.impact_peak` with ``rule="simulated"`` (the
    library's impact peak of model curves; :func:`fzi_peak`).  Its time is
    a sample instant of the output grid.
Maximal loading rate, ``Gzi`` [N/s]
    Nigg & Liu print N/ms; every rate of this module is returned in N/s
    (the chapter displays N/ms).  The maximum instantaneous rate dF/dt
    before the impact peak,
    :func:`runimpact.metrics.loading_rate_max` (``numpy.gradient`` of the
    GRF on the output grid, one-sided at touchdown).  With the damping
    exponent ``d < 1`` of the LN shoe law, ``F = A_c (a x^b + c x^d v^e)``,
    dF/dt grows without bound as ``x -> 0`` at touchdown (``F ~ t^d``, so
    ``dF/dt ~ t^(d-1)``), so this maximum is the rate over the first output
    interval and depends on the grid (:data:`DT` = 0.1 ms here).  Nigg &
    Liu (1999) do not define theirs.  Bounded alternatives: the 20--80 %
    slope of the rise (:func:`runimpact.metrics.loading_rate_20_80`) and the
    mean rate from touchdown to the peak, ``Fzi / t_zi``
    (:class:`runimpact.metrics.ImpactMetrics`).
Maximal deceleration of the lower rigid mass, ``a_z`` [m/s^2]
    ``max(-a1)`` over the simulated record, ``a1`` the acceleration of m1
    (downward positive), so a positive number for a body being stopped.
Maximal vertical displacement of the upper rigid mass, ``d_z`` [m]
    ``max(x3 - x3(0))`` over the simulated 250 ms (Nigg & Liu simulated
    250 ms).  The value within the first 100 ms (``dz_100``) is reported too.

Published values
    Read from the targets file through :func:`runimpact.book.scorecard.published`
    (:func:`published_fzi`, :func:`published_gzi`, :func:`published_ranges`,
    :data:`LN00_PEAK_TIME`, :data:`DZ_DISCUSSION`, :data:`K_VARIATION`,
    :data:`MASSES_1999`), never typed here; the model's parameters and the
    touchdown velocity (:data:`V0`) from the catalogue.

Conventions are the library's: SI units, displacements downward from
touchdown, GRF upward.

References
----------
- Nigg BM, Liu W (1999). The effect of muscle stiffness and damping on
  simulated impact force peaks during running. J Biomech 32:849--856.
- Liu W, Nigg BM (2000). A mechanical model to determine the influence of
  masses and mass distribution on the impact force during running.
  J Biomech 33:219--224.
- Zadpoor AA, Nikooyan AA (2006). Letter to the editor. J Biomech
  39:388--390.
- Farley CT, Gonzalez O (1996). Leg stiffness and stride frequency in human
  running. J Biomech 29:181--186.
"""

from __future__ import annotations

import itertools
import json as _json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np
from scipy import integrate as _integrate
from scipy import optimize

from .. import metrics
from ..book import scorecard
from ..catalogue import LN_SHOES, model
from ..constants import G
from ..models import with_preload
from ..book.scorecard import DEFAULT_RTOL, Outcome, reproduces
from ..simulate import SimulationResult, compiled, simulate, sweep

__all__ = [
    "V0",
    "T_END",
    "DT",
    "CONDITIONS",
    "MASSES_1999",
    "published_fzi",
    "published_gzi",
    "published_ln00_peak",
    "LN00_PEAK_TIME",
    "published_ranges",
    "DZ_DISCUSSION",
    "K_VARIATION",
    "COUPLING_GRID",
    "K4_GRID",
    "PLAUSIBLE",
    "SEARCHES",
    "VARIANTS",
    "ln_model",
    "simulate_ln",
    "fzi_peak",
    "LNMetrics",
    "ln_metrics",
    "result_metrics",
    "LNSweep",
    "condition_arrays",
    "sweep_ln",
    "CouplingSweep",
    "coupling_sweeps",
    "ln_rhs",
    "simulate_independent",
    "integrator_check",
    "velocity_sensitivity",
    "variant_table",
    "loading_rate_definitions",
    "SearchResult",
    "search_conditions",
    "run_searches",
    "search_overrides",
    "elasticity",
    "fzi_elasticities",
    "damping_dominates",
    "shoe_not_coupling",
    "negligible",
    "k4_variation",
    "published_unreachable",
    "plausible_envelope",
    "published_conditions",
    "sweep_ranges",
    "published_claims",
    "ln_incorrect",
    "SOBOL_PARAMETERS",
    "SOBOL_SPREAD",
    "SOBOL_V0",
    "SOBOL_OUTPUTS",
    "SOBOL_N_FULL",
    "SOBOL_FILE",
    "sobol_problem",
    "sobol_study",
    "sobol_write",
    "sobol_load",
    "sobol_ranking",
    "sobol_damping_dominates",
]

#: Touchdown velocity of every mass, v0 [m/s]: Nigg & Liu's (1999), the
#: catalogue's default for the model (read from it, not typed here).
V0 = float(model("liu-nigg").values()["v1_0"])
#: Simulated time after touchdown [s] (Nigg & Liu 1999 simulated 250 ms).
T_END = 0.25
#: Output interval [s] on which peaks and rates are read.
DT = 1e-4

#: Nigg & Liu's conditions: name -> (shoe, parameter overrides in SI units).
#: ``hard1``: k1 [N/m] and c1 [N s/m] (m1--m3) lowered; ``hard2``: k2, c2 (m1--m2).
CONDITIONS: dict[str, tuple[str, dict[str, float]]] = {
    "hard": ("hard", {}),
    "soft": ("soft", {}),
    "hard1": ("hard", {"k1": 1.0e3, "c1": 100.0}),
    "hard2": ("hard", {"k2": 2.0e3, "c2": 250.0}),
}

#: The order in which Nigg & Liu's (1999) Methods print the masses (target
#: ``nl99.masses.prose``): upper rigid, upper wobbling, lower rigid, lower wobbling.
_PROSE_ORDER = ("m3", "m4", "m1", "m2")
#: The masses as Nigg & Liu's (1999) prose gives them [kg] (target
#: ``nl99.masses.prose``, read from the targets file).  Liu & Nigg (2000) and
#: the review have other m2 and m3: the prose swaps the two middle masses.
MASSES_1999: dict[str, float] = dict(sorted(zip(
    _PROSE_ORDER, (float(x) for x in scorecard.published("nl99.masses.prose")))))

#: Time of Liu & Nigg's (2000) hard-shoe impact peak [s] (target
#: ``ln00.hard.impact_time``, printed in ms; "about" that time).
LN00_PEAK_TIME = 1e-3 * float(scorecard.published("ln00.hard.impact_time"))
#: The "simulated vertical displacement" of the Discussion [m] (target
#: ``nl99.discussion.dz``, printed in cm).
DZ_DISCUSSION = float(scorecard.published("nl99.discussion.dz", si=True))
#: The leg-spring stiffness range within which Nigg & Liu say their
#: variations of k1, k2 and k4 lie, (low, high) [N/m] (target
#: ``nl99.k_variation_range``; quoted from Farley & Gonzalez 1996, whose own
#: abstract gives another range, target ``fg96.k_leg_range``).
K_VARIATION: tuple[float, float] = tuple(
    float(x) for x in scorecard.published("nl99.k_variation_range", si=True))


def published_fzi() -> dict[str, float]:
    """Published impact peaks Fzi [N] by condition (targets ``nl99.<condition>.impact_peak``).

    Nigg & Liu (1999) Results and Fig 2b caption, read from the targets file
    (:func:`runimpact.book.scorecard.published`).

    Returns
    -------
    dict
        Condition of :data:`CONDITIONS` -> Fzi [N].
    """
    return {c: float(scorecard.published(f"nl99.{c}.impact_peak")) for c in CONDITIONS}


def published_gzi() -> dict[str, float]:
    """Published maximal loading rates Gzi [N/s] by condition, from the targets file.

    Targets ``nl99.hard.loading_rate``, ``nl99.soft.loading_rate`` and, for
    hard1 and hard2 ("almost identical"), ``nl99.hard12.loading_rate``;
    printed in N/ms, returned in N/s.

    Returns
    -------
    dict
        Condition -> Gzi [N/s].
    """
    ids = {"hard": "nl99.hard.loading_rate", "soft": "nl99.soft.loading_rate",
           "hard1": "nl99.hard12.loading_rate", "hard2": "nl99.hard12.loading_rate"}
    return {c: float(scorecard.published(i, si=True)) for c, i in ids.items()}


def published_ln00_peak() -> float:
    """Liu & Nigg's (2000) hard-shoe impact peak [N] (target ``ln00.hard.impact_peak``).

    Its time (target ``ln00.hard.impact_time``) is :data:`LN00_PEAK_TIME`.
    """
    return float(scorecard.published("ln00.hard.impact_peak"))


def published_ranges() -> dict[str, tuple[float, float]]:
    """Published ranges over the coupling variations (Nigg & Liu 1999 Figs 4--6).

    Targets ``nl99.sweep.fzi_range``, ``az_range``, ``dz_range``, in the
    units printed: Fzi [BW], a_z [g], d_z [mm] (the keys ``"fzi"``,
    ``"az"``, ``"dz"``; compare with :class:`CouplingSweep`'s ``fzi_bw``,
    ``az_g``, ``dz_mm``).

    Returns
    -------
    dict
        Key -> (low, high).
    """
    return {k: tuple(float(v) for v in scorecard.published(f"nl99.sweep.{k}_range"))
            for k in ("fzi", "az", "dz")}


def _coupling_grid() -> dict[int, tuple[np.ndarray, np.ndarray]]:
    # Pair i: k_i from its hard1/hard2 value to the upper end of K_VARIATION in
    # 1 kN/m steps; c_i from its reduced value to twice the typical one in 50 N s/m steps.
    typical = model("liu-nigg").values()
    k_hi = K_VARIATION[1]
    grid = {}
    for i, cond in ((1, "hard1"), (2, "hard2")):
        low = CONDITIONS[cond][1]
        k_lo, c_lo, c_hi = low[f"k{i}"], low[f"c{i}"], 2.0 * typical[f"c{i}"]
        grid[i] = (np.linspace(k_lo, k_hi, int(round((k_hi - k_lo) / 1e3)) + 1),
                   np.linspace(c_lo, c_hi, int(round((c_hi - c_lo) / 50.0)) + 1))
    return grid


#: The coupling variations of Figs 4--6 [SI]: pair -> (stiffness values [N/m],
#: damping values [N s/m]).  The paper does not list its grid; this one
#: spans from the hard1 / hard2 values to the upper end of the leg-stiffness
#: range the paper cites for its variations (:data:`K_VARIATION`), and from
#: the reduced damping to twice the typical one.
COUPLING_GRID: dict[int, tuple[np.ndarray, np.ndarray]] = _coupling_grid()

#: The variation of the upper-body coupling for the k4 claim [SI]: k4 over
#: :data:`K_VARIATION` (the range the paper gives for its stiffness
#: variations) and c4 from half to twice the typical value (the paper writes
#: "c3", a damper the model does not have; the upper damper is c4).
K4_GRID: dict[str, np.ndarray] = {
    "k4": np.linspace(*K_VARIATION, 6),
    "c4": model("liu-nigg").values()["c4"] * np.array([0.5, 0.75, 1.0, 1.5, 2.0])}

#: Physically plausible ranges of the search variables (see
#: :func:`search_conditions`): name -> (low, high, reason).
PLAUSIBLE: dict[str, tuple[float, float, str]] = {
    "v0": (0.2, 1.0, "touchdown velocity of the whole body [m/s]: the centre of mass lands at "
                     "g t_f / 2, 0.5-0.7 m/s for flight times of 0.1-0.15 s; 1.0 m/s needs 0.2 s "
                     "of flight"),
    "v_foot": (0.2, 1.0, "touchdown velocity of the foot (m1) [m/s]: the range Liu & Nigg (2000) "
                         "simulated"),
    "A_c": (1.0, 4.0, "contact-area factor [-]: between the pendulum's area and four times it; "
                      "the paper argues for 2"),
    "a_scale": (0.5, 2.0, "factor on the shoe stiffness a [-]: within a factor 2 of the law fitted "
                          "to the pendulum tests"),
    "c_scale": (0.5, 2.0, "factor on the shoe damping c [-]: within a factor 2 of the fitted law"),
    "preload": (0.0, 1.0, "fraction of the static deflection of the springs at touchdown [-]: "
                          "from free flight (0) to standing (1)"),
}

#: The searches of the chapter: label -> (free variables, options).  Options:
#: ``masses`` ("2000" or "1999") and ``fit`` (the conditions fitted; default
#: hard and soft).
SEARCHES: dict[str, tuple[tuple[str, ...], dict]] = {
    "v0 (all masses)": (("v0",), {}),
    "v0 of the foot only": (("v_foot",), {}),
    "A_c": (("A_c",), {}),
    "v0 + A_c": (("v0", "A_c"), {}),
    "v0 of the foot + A_c": (("v_foot", "A_c"), {}),
    "v0 + shoe stiffness a": (("v0", "a_scale"), {}),
    "v0 + shoe damping c": (("v0", "c_scale"), {}),
    "v0 + spring preload": (("v0", "preload"), {}),
    "1999 masses, v0": (("v0",), {"masses": "1999"}),
    "1999 masses, v0 + A_c": (("v0", "A_c"), {"masses": "1999"}),
    "v0 + A_c, all four fitted": (("v0", "A_c"), {"fit": tuple(CONDITIONS)}),
    "v0 of foot and body + A_c, all four fitted": (("v_foot", "v0", "A_c"),
                                                   {"fit": tuple(CONDITIONS)}),
}

#: Variants of the initial conditions and masses: label -> keywords of :func:`ln_model`.
VARIANTS: dict[str, dict] = {
    "as published (springs unstretched)": {},
    "springs at static equilibrium": {"preload": 1.0},
    "1999 prose masses (m2, m3 swapped)": {"masses": "1999"},
    "1999 masses, static equilibrium": {"masses": "1999", "preload": 1.0},
    "no gravity": {"g": 0.0},
}

_VEL = ("v1_0", "v2_0", "v3_0", "v4_0")


# ---------------------------------------------------------------------------
# models
# ---------------------------------------------------------------------------


def ln_model(condition: str = "hard", v0: float = V0, *, masses: str = "2000",
             preload: float = 0.0, **overrides):
    """The LN model in one of Nigg & Liu's conditions.

    Parameters
    ----------
    condition : str, optional
        ``"hard"``, ``"soft"``, ``"hard1"`` or ``"hard2"`` (:data:`CONDITIONS`).
    v0 : float, optional
        Touchdown velocity of all four masses, v0 [m/s], downward.
    masses : str, optional
        ``"2000"`` (Liu & Nigg 2000 and the review: m2 = 6.00, m3 = 12.58 kg,
        the default) or ``"1999"`` (:data:`MASSES_1999`, the 1999 prose).
    preload : float, optional
        Fraction of the static spring deflection at touchdown [-]
        (:func:`runimpact.models.with_preload`); 0, the default, is the
        published free flight with springs unstretched.
    **overrides
        Further parameter values in SI units (e.g. ``k4=5e3`` [N/m]); they
        take precedence over the condition and ``masses``.

    Returns
    -------
    runimpact.models.MSDModel
        A :class:`runimpact.models.PreloadedMSDModel` when ``preload != 0``.

    Raises
    ------
    ValueError
        For an unknown condition or mass set, or an invalid parameter.
    """
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {sorted(CONDITIONS)}, got {condition!r}")
    if masses not in ("2000", "1999"):
        raise ValueError(f"masses must be '2000' or '1999', got {masses!r}")
    shoe, params = CONDITIONS[condition]
    extra = dict(MASSES_1999) if masses == "1999" else {}
    m = model("liu-nigg", shoe=shoe, v0=v0, **{**params, **extra, **overrides})
    if preload != 0:
        m = with_preload(m, preload)
    return m


def simulate_ln(condition: str = "hard", *, t_end: float = T_END, dt: float = DT,
                v0: float = V0, **overrides) -> SimulationResult:
    """Simulate the LN model from touchdown in one of Nigg & Liu's conditions.

    Parameters
    ----------
    condition : str, optional
        ``"hard"``, ``"soft"``, ``"hard1"`` or ``"hard2"``.
    t_end : float, optional
        Simulated time, t [s].
    dt : float, optional
        Output interval, dt [s].
    v0 : float, optional
        Touchdown velocity of all masses, v0 [m/s].
    **overrides
        Parameter values in SI units, and ``masses`` / ``preload`` of
        :func:`ln_model`.

    Returns
    -------
    runimpact.SimulationResult
        GRF [N] on the output grid, states in the library's convention.
    """
    return simulate(ln_model(condition, v0=v0, **overrides), t_end, dt=dt)


# ---------------------------------------------------------------------------
# metrics
# ---------------------------------------------------------------------------


def fzi_peak(result: SimulationResult) -> metrics.Peak:
    """Impact peak ``Fzi`` of a simulated run, which must have one.

    :func:`runimpact.metrics.impact_peak` with ``rule="simulated"`` on the
    run's GRF.

    Parameters
    ----------
    result : runimpact.SimulationResult

    Returns
    -------
    runimpact.metrics.Peak
        ``(time [s], value [N], index)``.

    Raises
    ------
    ValueError
        If the curve has no impact peak.
    """
    p = metrics.impact_peak(result.t, result.grf, rule="simulated")
    if p is None:
        raise ValueError(f"the GRF of {result.model.title!r} has no impact peak")
    return p


@dataclass(frozen=True)
class LNMetrics:
    """Nigg & Liu's outcome variables of one simulated stance.

    The impact part is the library's record of the impact of a curve
    (:class:`runimpact.metrics.ImpactMetrics`, rule ``"simulated"``); the
    rest are the body kinematics Nigg & Liu report.  The properties give
    the impact part under Nigg & Liu's names.  NaN where undefined (no
    impact peak: ``impact.kind is None``).

    Attributes
    ----------
    impact : runimpact.metrics.ImpactMetrics
        Impact peak, its time and the loading rates [N, s, N/s].
    az : float
        Maximal deceleration of the lower rigid mass m1 [m/s^2] (positive).
    az_m2 : float
        Maximal deceleration of the lower wobbling mass m2 [m/s^2].
    dz : float
        Maximal downward displacement of the upper rigid mass m3 from its
        touchdown position over the record [m].
    dz_100 : float
        The same within the first 100 ms [m].
    """

    impact: metrics.ImpactMetrics
    az: float
    az_m2: float
    dz: float
    dz_100: float

    @property
    def fzi(self) -> float:
        """Impact peak, Fzi [N]."""
        return self.impact.peak

    @property
    def t_fzi(self) -> float:
        """Time of the impact peak after touchdown [s]."""
        return self.impact.time

    @property
    def gzi_max(self) -> float:
        """Maximal instantaneous loading rate before the peak on the output grid [N/s]."""
        return self.impact.loading_rate_max

    @property
    def gzi_2080(self) -> float:
        """20--80 % slope of the rise to the peak [N/s]."""
        return self.impact.loading_rate_20_80

    @property
    def gzi_mean(self) -> float:
        """Mean rate from touchdown to the peak, (Fzi - F(0)) / t_zi [N/s]."""
        return self.impact.loading_rate_mean

    @property
    def bw(self) -> float:
        """Body weight, m g [N]."""
        return self.impact.body_weight

    @property
    def fzi_bw(self) -> float:
        """Impact peak [BW]."""
        return self.impact.peak_bw

    @property
    def az_g(self) -> float:
        """Maximal deceleration of m1 [g]."""
        return self.az / G

    def as_dict(self) -> dict:
        """The values as a flat dict: Nigg & Liu's names, SI units."""
        return {"fzi": self.fzi, "t_fzi": self.t_fzi, "gzi_max": self.gzi_max,
                "gzi_2080": self.gzi_2080, "gzi_mean": self.gzi_mean, "az": self.az,
                "az_m2": self.az_m2, "dz": self.dz, "dz_100": self.dz_100, "bw": self.bw}


def ln_metrics(t, f, x, a, body_weight: float) -> LNMetrics:
    """Nigg & Liu's outcome variables of one LN stance from its arrays.

    Parameters
    ----------
    t : array_like, shape (m,)
        Time from touchdown, t [s].
    f : array_like, shape (m,)
        GRF, F [N].
    x : array_like, shape (m, 4)
        Displacements of m1..m4 [m], downward (``x - x[0]`` is used).
    a : array_like, shape (m, 4)
        Accelerations of m1..m4 [m/s^2], downward positive.
    body_weight : float
        Body weight [N].

    Returns
    -------
    LNMetrics
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    a = np.asarray(a, dtype=float)
    impact = metrics.impact_metrics(t, f, body_weight, rule="simulated")
    # Deceleration = upward acceleration; the library's a is downward positive.
    dx3 = x[:, 2] - x[0, 2]
    return LNMetrics(impact, float(np.max(-a[:, 0])), float(np.max(-a[:, 1])),
                     float(np.max(dx3)), float(np.max(dx3[t <= 0.1 + 1e-12])))


def result_metrics(result: SimulationResult) -> LNMetrics:
    """:func:`ln_metrics` of a :class:`~runimpact.SimulationResult` of the LN model."""
    return ln_metrics(result.t, result.grf, result.x, result.a, result.body_weight())


# ---------------------------------------------------------------------------
# sweeps
# ---------------------------------------------------------------------------


@dataclass
class LNSweep:
    """Metrics of many LN runs (one :func:`runimpact.sweep` call per chunk).

    Attributes
    ----------
    t : ndarray (m,)
        Output times [s].
    grf : ndarray (runs, m)
        GRF [N], NaN-padded after a run stopped.
    params : dict
        Swept parameter -> array of values [SI].
    metrics : list of LNMetrics
        One per run.
    """

    t: np.ndarray
    grf: np.ndarray
    params: dict
    metrics: list

    def __len__(self):
        return len(self.metrics)

    def get(self, name: str) -> np.ndarray:
        """Array of one metric (an :class:`LNMetrics` field or property) over the runs."""
        return np.array([getattr(m, name) for m in self.metrics], dtype=float)


def condition_arrays(conditions: Sequence[str], **params) -> dict[str, np.ndarray]:
    """Parameter arrays that put Nigg & Liu's conditions into one sweep.

    Parameters
    ----------
    conditions : sequence of str
        Names of :data:`CONDITIONS`, one per run.
    **params
        Further values [SI] for every run (scalars).

    Returns
    -------
    dict
        Parameter -> array (shoe exponents ``b``, ``d`` and the condition's
        couplings, plus ``params``).
    """
    rows = []
    for c in conditions:
        if c not in CONDITIONS:
            raise ValueError(f"condition must be one of {sorted(CONDITIONS)}, got {c!r}")
        shoe, over = CONDITIONS[c]
        rows.append({**LN_SHOES[shoe], **over})
    base = ln_model("hard").params
    keys = sorted(set().union(*rows))
    out = {k: np.array([r.get(k, base[k]) for r in rows], dtype=float) for k in keys}
    for k, v in params.items():
        out[k] = np.full(len(rows), float(v))
    return out


def sweep_ln(params: Mapping[str, object], *, condition: str = "hard", v0: float = V0,
             masses: str = "2000", preload: float = 0.0, t_end: float = T_END, dt: float = DT,
             chunk: int = 250, **fixed) -> LNSweep:
    """Simulate the LN model for many parameter sets and compute their metrics.

    Parameters
    ----------
    params : mapping
        Parameter name -> array of values [SI] (equal lengths; scalars
        broadcast), as for :func:`runimpact.sweep`; empty for one run of
        the base model.
    condition, v0, masses, preload
        The base model (:func:`ln_model`).
    t_end, dt : float, optional
        Simulated time and output interval [s].
    chunk : int, optional
        Runs per :func:`runimpact.sweep` call (bounds the memory of the states).
    **fixed
        Parameter overrides of the base model [SI].

    Returns
    -------
    LNSweep
    """
    base = ln_model(condition, v0=v0, masses=masses, preload=preload, **fixed)
    arrays = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in params.items()}
    if not arrays:               # one run of the base model: a sweep over its own m1
        arrays = {"m1": np.array([base.values()["m1"]])}
    runs = max(len(a) for a in arrays.values())
    arrays = {k: np.broadcast_to(a, (runs,)) if len(a) == 1 else a for k, a in arrays.items()}
    c = compiled(base)
    n = base.n
    grf_rows, ms = [], []
    t = None
    for start in range(0, runs, max(1, int(chunk))):
        part = {k: a[start:start + chunk] for k, a in arrays.items()}
        s = sweep(base, part, t_end, dt=dt, keep_states=True)
        t = s.t
        grf_rows.append(s.grf)
        for i in range(len(s)):
            m = base.with_params(**{k: a[i] for k, a in part.items()})
            vals = m.values()
            p = np.array([vals[name] for name in c.param_names], dtype=float)
            k = int(s.n_valid[i])
            y = np.ascontiguousarray(s.states[i, :k])
            outs = np.empty((k, len(c.output_names)))
            deriv = np.empty_like(y)
            c.evaluate(y, p, outs, deriv)
            bw = vals["g"] * sum(vals[b.mass] for b in m.bodies)
            ms.append(ln_metrics(s.t[:k], s.grf[i, :k], y[:, :n], deriv[:, n:],
                                 bw if bw > 0 else G * sum(vals[b.mass] for b in m.bodies)))
    return LNSweep(t=t, grf=np.vstack(grf_rows), params={k: np.asarray(a) for k, a in arrays.items()},
                   metrics=ms)


@dataclass
class CouplingSweep:
    """One coupling pair varied over a grid (Nigg & Liu 1999 Figs 4--6).

    Attributes
    ----------
    pair : int
        1 (k1, c1: m1--m3) or 2 (k2, c2: m1--m2).
    k : ndarray (nk,)
        Stiffness values [N/m].
    c : ndarray (nc,)
        Damping values [N s/m].
    fzi_bw, az_g, dz_mm, gzi_max, gzi_2080 : ndarray (nk, nc)
        Impact peak [BW], max deceleration of m1 [g], max displacement of
        m3 over the record [mm], loading rates [N/s].
    dz100_mm : ndarray (nk, nc)
        Max displacement of m3 within 100 ms [mm].
    """

    pair: int
    k: np.ndarray
    c: np.ndarray
    fzi_bw: np.ndarray
    az_g: np.ndarray
    dz_mm: np.ndarray
    dz100_mm: np.ndarray
    gzi_max: np.ndarray
    gzi_2080: np.ndarray

    def range(self, name: str) -> tuple[float, float]:
        """(min, max) of a metric grid over the sweep (NaN ignored)."""
        a = getattr(self, name)
        return float(np.nanmin(a)), float(np.nanmax(a))


def coupling_sweeps(grid: Mapping[int, tuple] | None = None, *, condition: str = "hard",
                    **kwargs) -> dict[int, CouplingSweep]:
    """The k1/c1 and k2/c2 sweeps of Nigg & Liu's Figs 4--6.

    Parameters
    ----------
    grid : mapping, optional
        Pair -> (stiffness values [N/m], damping values [N s/m]); default
        :data:`COUPLING_GRID`.
    condition : str, optional
        Base condition (default the hard shoe).
    **kwargs
        Passed to :func:`sweep_ln` (``v0``, ``masses``, ``preload``, ...).

    Returns
    -------
    dict
        Pair -> :class:`CouplingSweep`.
    """
    grid = COUPLING_GRID if grid is None else grid
    out = {}
    for pair, (ks, cs) in grid.items():
        if pair not in (1, 2):
            raise ValueError(f"pair must be 1 or 2, got {pair!r}")
        ks, cs = np.asarray(ks, dtype=float), np.asarray(cs, dtype=float)
        K, C = (a.ravel() for a in np.meshgrid(ks, cs, indexing="ij"))
        s = sweep_ln({f"k{pair}": K, f"c{pair}": C}, condition=condition, **kwargs)
        shape = (len(ks), len(cs))
        out[pair] = CouplingSweep(
            pair=pair, k=ks, c=cs,
            fzi_bw=s.get("fzi_bw").reshape(shape), az_g=s.get("az_g").reshape(shape),
            dz_mm=1e3 * s.get("dz").reshape(shape), dz100_mm=1e3 * s.get("dz_100").reshape(shape),
            gzi_max=s.get("gzi_max").reshape(shape), gzi_2080=s.get("gzi_2080").reshape(shape))
    return out


# ---------------------------------------------------------------------------
# an independent integrator
# ---------------------------------------------------------------------------


def ln_rhs(p: Mapping[str, float]) -> Callable:
    """Right-hand side of the LN equations, typed by hand (not generated).

    The equations of Liu & Nigg (2000), displacements downward:

    .. code-block:: text

        m1 x1'' = m1 g - Fg - k1 (x1-x3) - k2 (x1-x2) - c1 (v1-v3) - c2 (v1-v2)
        m2 x2'' = m2 g + k2 (x1-x2) - k3 (x2-x3) + c2 (v1-v2)
        m3 x3'' = m3 g + k1 (x1-x3) + k3 (x2-x3) - (k4+k5)(x3-x4) + c1 (v1-v3) - c4 (v3-v4)
        m4 x4'' = m4 g + (k4+k5)(x3-x4) + c4 (v3-v4)

    with ``Fg = max(0, A_c (a x1^b + c x1^d v1^e))`` for ``x1 > 0``, else 0.

    Parameters
    ----------
    p : mapping
        Parameter values [SI] (``ln_model(...).values()``).

    Returns
    -------
    callable
        ``f(t, y)`` for :func:`scipy.integrate.solve_ivp`, ``y = [x1..x4, v1..v4]``.
    """
    m1, m2, m3, m4 = p["m1"], p["m2"], p["m3"], p["m4"]
    k1, k2, k3, k45 = p["k1"], p["k2"], p["k3"], p["k4"] + p["k5"]
    c1, c2, c4, g = p["c1"], p["c2"], p["c4"], p["g"]
    A_c, a, b, c, d, e = p["A_c"], p["a"], p["b"], p["c"], p["d"], p["e"]

    def f(t, y):
        x1, x2, x3, x4, v1, v2, v3, v4 = y
        Fg = max(0.0, A_c * (a * x1 ** b + c * x1 ** d * v1 ** e)) if x1 > 0 else 0.0
        a1 = (m1 * g - Fg - k1 * (x1 - x3) - k2 * (x1 - x2) - c1 * (v1 - v3) - c2 * (v1 - v2)) / m1
        a2 = (m2 * g + k2 * (x1 - x2) - k3 * (x2 - x3) + c2 * (v1 - v2)) / m2
        a3 = (m3 * g + k1 * (x1 - x3) + k3 * (x2 - x3) - k45 * (x3 - x4) + c1 * (v1 - v3)
              - c4 * (v3 - v4)) / m3
        a4 = (m4 * g + k45 * (x3 - x4) + c4 * (v3 - v4)) / m4
        return [v1, v2, v3, v4, a1, a2, a3, a4]

    return f


def ln_ground_force(x1, v1, p: Mapping[str, float]):
    """Ground force of :func:`ln_rhs`, vectorised: F_g [N] for x1 [m], v1 [m/s] (unilateral)."""
    x1 = np.asarray(x1, dtype=float)
    xp = np.maximum(x1, 0.0)
    F = p["A_c"] * (p["a"] * xp ** p["b"] + p["c"] * xp ** p["d"] * np.asarray(v1) ** p["e"])
    return np.where(x1 > 0, np.maximum(F, 0.0), 0.0)


def simulate_independent(condition: str = "hard", method: str = "Radau", *, t_end: float = T_END,
                         dt: float = DT, rtol: float = 1e-10, atol: float = 1e-12,
                         v0: float = V0, **overrides):
    """Simulate the LN model with SciPy's ``solve_ivp`` on :func:`ln_rhs`.

    Nothing of the library's derivation, code generation or integrator is
    used: only the parameter values and the initial state of
    :func:`ln_model`.

    Parameters
    ----------
    condition : str, optional
        One of :data:`CONDITIONS`.
    method : str, optional
        ``solve_ivp`` method (``"Radau"``, implicit; ``"DOP853"``, explicit 8th order).
    t_end, dt : float, optional
        Simulated time and output interval [s].
    rtol, atol : float, optional
        Tolerances of ``solve_ivp`` (``atol`` in m and m/s).
    v0 : float, optional
        Touchdown velocity of all masses [m/s].
    **overrides
        Parameter values [SI], ``masses`` and ``preload`` of :func:`ln_model`.

    Returns
    -------
    t : ndarray (m,)
        Time [s].
    grf : ndarray (m,)
        GRF [N].
    y : ndarray (m, 8)
        States ``[x1..x4, v1..v4]`` [m, m/s].

    Raises
    ------
    RuntimeError
        If ``solve_ivp`` fails.
    """
    m = ln_model(condition, v0=v0, **overrides)
    p = m.values()
    n_grid = int(np.floor(t_end / dt + 1e-9)) + 1
    t = np.arange(n_grid) * dt
    sol = _integrate.solve_ivp(ln_rhs(p), (0.0, t[-1]), m.initial_state(p), method=method,
                               rtol=rtol, atol=atol, max_step=1e-3, t_eval=t)
    if not sol.success:
        raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
    return sol.t, ln_ground_force(sol.y[0], sol.y[4], p), sol.y.T


def integrator_check(conditions: Sequence[str] = tuple(CONDITIONS),
                     methods: Sequence[str] = ("Radau", "DOP853"), *, t_end: float = T_END,
                     dt: float = DT, **overrides) -> list[dict]:
    """Impact peaks by the library's integrator and by ``solve_ivp`` on :func:`ln_rhs`.

    Parameters
    ----------
    conditions : sequence of str, optional
    methods : sequence of str, optional
        ``solve_ivp`` methods.
    t_end, dt : float, optional
        Simulated time and output interval [s].
    **overrides
        Passed to both (:func:`ln_model`).

    Returns
    -------
    list of dict
        Per condition and method: ``fzi_lib``, ``fzi_ref`` [N], ``t_lib``,
        ``t_ref`` [s], ``rel_diff`` (relative difference of the peaks) and
        ``max_diff`` (largest GRF difference over the record [N]).
    """
    rows = []
    for cond in conditions:
        lib = simulate_ln(cond, t_end=t_end, dt=dt, **overrides)
        p_lib = metrics.impact_peak(lib.t, lib.grf, rule="simulated")
        for method in methods:
            t, f, _ = simulate_independent(cond, method, t_end=t_end, dt=dt, **overrides)
            p_ref = metrics.impact_peak(t, f, rule="simulated")
            k = min(len(t), len(lib.t))
            rows.append({"condition": cond, "method": method, "fzi_lib": p_lib.value,
                         "fzi_ref": p_ref.value, "t_lib": p_lib.time, "t_ref": p_ref.time,
                         "rel_diff": abs(p_lib.value - p_ref.value) / p_ref.value,
                         "max_diff": float(np.max(np.abs(lib.grf[:k] - f[:k])))})
    return rows


# ---------------------------------------------------------------------------
# sensitivity
# ---------------------------------------------------------------------------


def velocity_sensitivity(v=np.linspace(0.2, 1.0, 9), *, conditions: Sequence[str] = ("hard", "soft"),
                         which: str = "all", **kwargs) -> dict[str, LNSweep]:
    """Impact metrics against the touchdown velocity.

    Parameters
    ----------
    v : array_like
        Touchdown velocities [m/s].
    conditions : sequence of str, optional
    which : str, optional
        ``"all"``: every mass lands at ``v``; ``"foot"``: only m1 (the others at
        :data:`V0`), as Liu & Nigg (2000) varied it.
    **kwargs
        Passed to :func:`sweep_ln`.

    Returns
    -------
    dict
        Condition -> :class:`LNSweep` over ``v``.
    """
    v = np.atleast_1d(np.asarray(v, dtype=float))
    if which == "all":
        params = {name: v for name in _VEL}
    elif which == "foot":
        params = {"v1_0": v}
    else:
        raise ValueError(f"which must be 'all' or 'foot', got {which!r}")
    return {c: sweep_ln(params, condition=c, **kwargs) for c in conditions}


def variant_table(variants: Mapping[str, dict] | None = None,
                  conditions: Sequence[str] = tuple(CONDITIONS)) -> list[dict]:
    """Metrics of every condition under variants of the initial state and masses.

    Parameters
    ----------
    variants : mapping, optional
        Label -> keywords of :func:`ln_model` (default :data:`VARIANTS`).
    conditions : sequence of str, optional

    Returns
    -------
    list of dict
        One row per variant: ``variant`` and, per condition, its
        :class:`LNMetrics` under the condition's name.
    """
    variants = VARIANTS if variants is None else variants
    rows = []
    for label, kw in variants.items():
        kw = dict(kw)
        opts = {k: kw.pop(k) for k in ("masses", "preload") if k in kw}
        s = sweep_ln(condition_arrays(conditions, **kw), **opts)
        rows.append({"variant": label, **dict(zip(conditions, s.metrics))})
    return rows


def loading_rate_definitions(conditions: Sequence[str] = tuple(CONDITIONS),
                             grids: Sequence[float] = (1e-5, 1e-4, 1e-3),
                             windows: Sequence[float] = (1e-3, 5e-3), **overrides) -> dict:
    """The loading rate of each condition by several definitions [N/s].

    Parameters
    ----------
    conditions : sequence of str, optional
    grids : sequence of float, optional
        Output intervals [s] for the maximum instantaneous rate.
    windows : sequence of float, optional
        Ends of the windows from touchdown for mean rates [s].
    **overrides
        Passed to :func:`simulate_ln`.

    Returns
    -------
    dict
        Definition label -> {condition: rate [N/s]}.
    """
    out: dict[str, dict] = {}
    for cond in conditions:
        ref = simulate_ln(cond, **overrides)
        m = result_metrics(ref)
        if not m.impact.found:
            raise ValueError(f"the GRF of condition {cond!r} has no impact peak")
        for dt in grids:
            r = simulate_ln(cond, dt=dt, t_end=m.t_fzi + 2 * dt, **overrides)
            key = f"max dF/dt, {1e3 * dt:g} ms grid"
            out.setdefault(key, {})[cond] = metrics.loading_rate_max(r.t, r.grf, until=m.t_fzi)
        for w in windows:
            key = f"mean over 0-{1e3 * w:g} ms"
            out.setdefault(key, {})[cond] = metrics.loading_rate_mean(ref.t, ref.grf, 0.0, w)
        out.setdefault("mean touchdown to peak", {})[cond] = m.gzi_mean
        out.setdefault("20-80 % of the rise", {})[cond] = m.gzi_2080
    return out


# ---------------------------------------------------------------------------
# search for the published numbers
# ---------------------------------------------------------------------------

_SEARCH_BOUNDS = {"v0": (0.05, 3.0, 0.8), "v_foot": (0.05, 5.0, 1.0), "A_c": (0.02, 50.0, 2.0),
                  "a_scale": (0.02, 20.0, 1.0), "c_scale": (0.02, 20.0, 1.0),
                  "preload": (0.0, 3.0, 0.5)}


@dataclass(frozen=True)
class SearchResult:
    """Outcome of :func:`search_conditions`.

    Attributes
    ----------
    label : str
    free : tuple of str
        The free variables.
    masses : str
        Mass set (``"2000"`` or ``"1999"``).
    x : dict
        Fitted values of the free variables.
    fzi : dict
        Condition -> impact peak [N] at the fitted values (NaN if none).
    t_fzi : dict
        Condition -> its time [s].
    gzi_2080 : dict
        Condition -> 20--80 % loading rate [N/s].
    max_rel_error : float
        Largest relative error of the fitted peaks [-].
    checks : dict
        Relative errors [-] of what was *not* fitted: the peaks of the
        other reported conditions (by name), the hard-shoe peak time
        against Liu & Nigg's (:data:`LN00_PEAK_TIME`, ``"t_hard"``), and the 20--80 % loading
        rates against the published Gzi (``"Gzi hard"``, ...).
    reaches : bool
        Whether every fitted peak is within :data:`DEFAULT_RTOL` of the published one.
    plausible : bool
        Whether every fitted value lies in its :data:`PLAUSIBLE` range.
    implausible : tuple of str
        Variables outside their plausible range.
    """

    label: str
    free: tuple
    masses: str
    x: dict
    fzi: dict
    t_fzi: dict
    gzi_2080: dict
    max_rel_error: float
    checks: dict
    reaches: bool
    plausible: bool
    implausible: tuple


def search_overrides(x: Mapping[str, float]) -> tuple[dict, float]:
    """Translate search variables into model settings.

    Parameters
    ----------
    x : mapping
        Search variable -> value (see :func:`search_conditions`).

    Returns
    -------
    params : dict
        Parameter overrides [SI] for :func:`ln_model`.
    preload : float
        The ``preload`` of :func:`ln_model` [-].
    """
    params: dict[str, float] = {}
    preload = 0.0
    for name, value in x.items():
        value = float(value)
        if name == "v0":
            for vn in _VEL:
                params.setdefault(vn, value)
        elif name == "v_foot":
            params["v1_0"] = value
        elif name == "A_c":
            params["A_c"] = value
        elif name == "a_scale":
            params["a"] = 1.0e6 * value
        elif name == "c_scale":
            params["c"] = 2.0e4 * value
        elif name == "preload":
            preload = value
        else:
            raise ValueError(f"unknown search variable {name!r}; known: {sorted(_SEARCH_BOUNDS)}")
    if "v_foot" in x and "v0" in x:
        params["v1_0"] = float(x["v_foot"])
    return params, preload


def _condition_metrics(x: Mapping[str, float], conditions: Sequence[str], masses: str) -> list:
    params, preload = search_overrides(x)
    s = sweep_ln(condition_arrays(conditions, **params), masses=masses, preload=preload)
    return s.metrics


def search_conditions(free: Sequence[str], *, masses: str = "2000",
                      fit: Sequence[str] = ("hard", "soft"),
                      report: Sequence[str] = tuple(CONDITIONS),
                      targets: Mapping[str, float] | None = None,
                      start: Mapping[str, float] | None = None, label: str = "") -> SearchResult:
    """Search (bounded least squares) for conditions that give the published peaks.

    Minimises the relative errors ``Fzi / Fzi_published - 1`` of the
    conditions ``fit`` over the free variables with
    :func:`scipy.optimize.least_squares` (trust-region reflective, bounds).

    Variables: ``v0`` (touchdown velocity of every mass [m/s]), ``v_foot``
    (of m1 only; the others land at ``v0`` or :data:`V0`), ``A_c`` (contact
    area factor), ``a_scale`` and ``c_scale`` (factors on the shoe's ``a``
    and ``c``), ``preload`` (fraction of the static spring deflection at
    touchdown).  Every one is searched over a wide bracket (well beyond
    :data:`PLAUSIBLE`), then judged against :data:`PLAUSIBLE`.

    Parameters
    ----------
    free : sequence of str
        Free variables.
    masses : str, optional
        ``"2000"`` or ``"1999"`` (:func:`ln_model`).
    fit : sequence of str, optional
        Conditions whose peaks are fitted.
    report : sequence of str, optional
        Conditions whose metrics are reported at the solution.
    targets : mapping, optional
        Condition -> target peak [N] (default :func:`published_fzi`).
    start : mapping, optional
        Starting values (default mid-bracket guesses).
    label : str, optional
        Label of the search.

    Returns
    -------
    SearchResult
    """
    free = tuple(free)
    if not free:
        raise ValueError("free must name at least one variable")
    unknown = [f for f in free if f not in _SEARCH_BOUNDS]
    if unknown:
        raise ValueError(f"unknown search variable(s) {unknown}; known: {sorted(_SEARCH_BOUNDS)}")
    targets = published_fzi() if targets is None else targets
    lo = np.array([_SEARCH_BOUNDS[f][0] for f in free])
    hi = np.array([_SEARCH_BOUNDS[f][1] for f in free])
    x0 = np.array([(start or {}).get(f, _SEARCH_BOUNDS[f][2]) for f in free], dtype=float)
    fit = tuple(fit)
    report = tuple(dict.fromkeys((*fit, *report)))
    tgt = np.array([targets[c] for c in fit])

    def residuals(xv):
        ms = _condition_metrics(dict(zip(free, xv)), fit, masses)
        r = np.array([m.fzi for m in ms]) / tgt - 1.0
        return np.where(np.isfinite(r), r, 1.0)   # no impact peak: a large residual

    sol = optimize.least_squares(residuals, x0, bounds=(lo, hi), diff_step=1e-3, xtol=1e-8,
                                 ftol=1e-10)
    x = {f: float(v) for f, v in zip(free, sol.x)}
    ms = dict(zip(report, _condition_metrics(x, report, masses)))
    err = np.array([abs(ms[c].fzi / targets[c] - 1.0) for c in fit])
    max_err = float(np.max(np.where(np.isfinite(err), err, np.inf)))
    implausible = tuple(f for f, v in x.items() if not PLAUSIBLE[f][0] <= v <= PLAUSIBLE[f][1])
    checks = {c: ms[c].fzi / targets[c] - 1.0 for c in report if c not in fit and c in targets}
    if "hard" in ms:
        checks["t_hard"] = ms["hard"].t_fzi / LN00_PEAK_TIME - 1.0
    gzi = published_gzi()
    checks.update({f"Gzi {c}": ms[c].gzi_2080 / gzi[c] - 1.0 for c in report if c in gzi})
    return SearchResult(label=label or " + ".join(free), free=free, masses=masses, x=x,
                        fzi={c: m.fzi for c, m in ms.items()},
                        t_fzi={c: m.t_fzi for c, m in ms.items()},
                        gzi_2080={c: m.gzi_2080 for c, m in ms.items()},
                        max_rel_error=max_err, checks=checks,
                        reaches=bool(max_err <= DEFAULT_RTOL),
                        plausible=not implausible, implausible=implausible)


def run_searches(searches: Mapping[str, tuple] | None = None, **kwargs) -> list[SearchResult]:
    """Run every search of :data:`SEARCHES` (or ``searches``) with :func:`search_conditions`."""
    searches = SEARCHES if searches is None else searches
    return [search_conditions(free, label=label, **{**opts, **kwargs})
            for label, (free, opts) in searches.items()]


# ---------------------------------------------------------------------------
# the claims, decided by explicit tests
# ---------------------------------------------------------------------------


def elasticity(f_minus: float, f_plus: float, rel: float) -> float:
    """Log-sensitivity ``d ln F / d ln p`` by a central difference.

    Parameters
    ----------
    f_minus, f_plus : float
        The output at ``p (1 - rel)`` and ``p (1 + rel)`` (positive).
    rel : float
        Relative step, 0 < rel < 1 [-].

    Returns
    -------
    float
        Elasticity [-]: the % change of F per % change of p.
    """
    if not 0.0 < rel < 1.0:
        raise ValueError(f"rel must lie in (0, 1), got {rel!r}")
    if not (f_minus > 0 and f_plus > 0):
        raise ValueError(f"f_minus and f_plus must be positive, got {f_minus!r}, {f_plus!r}")
    return (math.log(f_plus) - math.log(f_minus)) / (math.log1p(rel) - math.log1p(-rel))


def fzi_elasticities(condition: str = "hard", rel: float = 0.1,
                     names: Sequence[str] = ("k1", "c1", "k2", "c2"), **kwargs) -> dict[str, float]:
    """Elasticities of Fzi to the coupling parameters at the typical system.

    One :func:`sweep_ln` of ``2 len(names)`` runs (each parameter at
    ``1 -/+ rel`` times its value, the others typical).

    Parameters
    ----------
    condition : str, optional
    rel : float, optional
        Relative step [-].
    names : sequence of str, optional
        Parameters.
    **kwargs
        Passed to :func:`sweep_ln`.

    Returns
    -------
    dict
        Parameter -> elasticity of Fzi [-].
    """
    base = ln_model(condition).params
    rows = {n: [] for n in names}
    for n in names:
        for j in range(len(names)):
            for s in (-1.0, 1.0):
                rows[n].append(base[n] * (1 + s * rel) if names[j] == n else base[n])
    s = sweep_ln({n: np.array(v) for n, v in rows.items()}, condition=condition, **kwargs)
    f = s.get("fzi")
    return {n: elasticity(f[2 * j], f[2 * j + 1], rel) for j, n in enumerate(names)}


def damping_dominates(elasticities: Mapping[str, float], pairs: Sequence[int] = (1, 2)) -> bool:
    """Test of "changes in c1/c2 affect Fzi more than changes in k1/k2".

    True when, for every pair ``i``, ``|e(c_i)| > |e(k_i)|``: a given
    percentage change of the damping changes the impact peak more than the
    same percentage change of the stiffness.

    Parameters
    ----------
    elasticities : mapping
        Parameter name -> elasticity of Fzi (:func:`fzi_elasticities`).
    pairs : sequence of int, optional

    Returns
    -------
    bool
    """
    return all(abs(elasticities[f"c{i}"]) > abs(elasticities[f"k{i}"]) for i in pairs)


def shoe_not_coupling(g_hard: float, g_soft: float, g_coupling, *, ratio: float = 0.1) -> bool:
    """Test of "Gzi depends on the shoe but not on k1, c1, k2, c2".

    True when the hard shoe's loading rate exceeds the soft shoe's (the
    published direction) by more than the scorecard's tolerance (2 % of the
    hard shoe's: the shoe matters) and the spread (max - min) of the loading
    rate over the coupling variations (hard shoe) is less than ``ratio``
    times the shoe effect ``g_hard - g_soft`` (the couplings do not).

    Parameters
    ----------
    g_hard, g_soft : float
        Loading rates of the typical system in the hard and soft shoe.
    g_coupling : array_like
        Loading rates over the coupling variations (hard shoe).
    ratio : float, optional
        Largest coupling spread as a fraction of the shoe effect [-], default 0.1.

    Returns
    -------
    bool
    """
    g = np.asarray(g_coupling, dtype=float)
    g = g[np.isfinite(g)]
    if g.size == 0:
        raise ValueError("g_coupling holds no finite loading rate")
    spread = float(max(g.max(), g_hard) - min(g.min(), g_hard))
    effect = g_hard - g_soft
    return bool(effect > DEFAULT_RTOL * abs(g_hard) and spread < ratio * effect)


def negligible(reference: float, varied, *, tol: float = DEFAULT_RTOL) -> bool:
    """True when every varied value is within ``tol`` (relative) of the reference.

    ``tol`` defaults to the scorecard's tolerance (2 %): a change smaller
    than the tolerance within which a number counts as reproduced is "almost
    no effect".

    Parameters
    ----------
    reference : float
    varied : array_like
    tol : float, optional

    Returns
    -------
    bool
    """
    v = np.asarray(varied, dtype=float)
    if not np.all(np.isfinite(v)) or not math.isfinite(reference) or reference == 0:
        raise ValueError("reference and varied values must be finite, reference non-zero")
    return bool(np.max(np.abs(v / reference - 1.0)) < tol)


def k4_variation(grid: Mapping[str, np.ndarray] | None = None, **kwargs) -> tuple[LNMetrics, LNSweep]:
    """Metrics of the hard shoe with k4 and c4 varied over a grid.

    Parameters
    ----------
    grid : mapping, optional
        ``{"k4": values [N/m], "c4": values [N s/m]}`` (default :data:`K4_GRID`).
    **kwargs
        Passed to :func:`sweep_ln`.

    Returns
    -------
    reference : LNMetrics
        The typical system.
    varied : LNSweep
        Every combination of the grid.
    """
    grid = K4_GRID if grid is None else grid
    K, C = (a.ravel() for a in np.meshgrid(grid["k4"], grid["c4"], indexing="ij"))
    ref = sweep_ln({}, **kwargs).metrics[0]
    return ref, sweep_ln({"k4": K, "c4": C}, **kwargs)


def published_unreachable(reproduced: Mapping[str, float], independent: Mapping[str, float],
                          published: Mapping[str, float], *, rtol: float = DEFAULT_RTOL,
                          agree: float = 1e-4) -> bool:
    """Test of "the published peaks do not come from the published model".

    True when the two integrators agree (every relative difference of
    ``reproduced`` and ``independent`` below ``agree``, so that the numbers
    are the model's and not the integrator's) and every published value
    lies outside the tolerance ``max(rtol |p|, 0.5)`` of the reproduced one.

    Parameters
    ----------
    reproduced, independent : mapping
        Condition -> peak [N] by the library and by an independent integrator.
    published : mapping
        Condition -> published peak [N].
    rtol : float, optional
        Relative tolerance of a reproduction [-] (the scorecard's).
    agree : float, optional
        Largest relative disagreement of the integrators [-].

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        If the integrators disagree (then nothing can be concluded).
    """
    for c, p in published.items():
        r, i = reproduced[c], independent[c]
        if abs(r - i) > agree * abs(i):
            raise ValueError(f"{c}: the integrators disagree ({r} vs {i} N); nothing to conclude")
    return all(abs(reproduced[c] - p) > max(rtol * abs(p), 0.5) for c, p in published.items())


def plausible_envelope(v=np.linspace(0.2, 1.0, 9), *, rtol: float = DEFAULT_RTOL) -> dict:
    """Can any plausible variant of the initial conditions give the published pair?

    Variants: touchdown velocity ``v`` of all masses or of the foot only,
    the 2000 or the 1999 masses, springs unstretched or at static
    equilibrium.  For each variant the hard- and soft-shoe peaks are
    computed; a variant *reaches* the publication when both are within
    ``rtol`` of the published hard- and soft-shoe peaks (:func:`published_fzi`).

    Parameters
    ----------
    v : array_like
        Touchdown velocities [m/s] (the plausible range, :data:`PLAUSIBLE`).
    rtol : float, optional

    Returns
    -------
    dict
        ``reaches`` (bool), ``n`` (number of variants), ``best`` (the variant
        with the smallest largest relative error: dict with its options and
        peaks) and ``rows`` (every variant).
    """
    v = np.atleast_1d(np.asarray(v, dtype=float))
    pub = published_fzi()
    rows = []
    for masses, preload, which in itertools.product(("2000", "1999"), (0.0, 1.0), ("all", "foot")):
        res = velocity_sensitivity(v, which=which, masses=masses, preload=preload)
        fh, fs = res["hard"].get("fzi"), res["soft"].get("fzi")
        for i, vi in enumerate(v):
            err = max(abs(fh[i] / pub["hard"] - 1), abs(fs[i] / pub["soft"] - 1))
            rows.append({"masses": masses, "preload": preload, "which": which, "v": float(vi),
                         "hard": float(fh[i]), "soft": float(fs[i]),
                         "max_rel_error": float(err) if np.isfinite(err) else float("inf")})
    best = min(rows, key=lambda r: r["max_rel_error"])
    return {"reaches": any(r["max_rel_error"] <= rtol for r in rows), "n": len(rows),
            "best": best, "rows": rows}


def _per_ms(rate: float) -> float:
    """A loading rate [N/s] in N/ms, the unit Nigg & Liu and the targets file print."""
    return rate / 1e3


# ---------------------------------------------------------------------------
# scorecard studies
# ---------------------------------------------------------------------------


def _setup(condition: str) -> str:
    shoe, params = CONDITIONS[condition]
    m = ln_model(condition)
    vals = m.values()
    text = (f"Four-body model of Liu & Nigg as published ({shoe} shoe b = {vals['b']:g}, "
            f"d = {vals['d']:g}; Liu & Nigg 2000 masses; touchdown {V0:g} m/s for all masses, "
            f"springs unstretched")
    if params:
        text += "; " + ", ".join(f"{k} = {v:g}" for k, v in params.items()) + " (SI)"
    return text + f"; output grid {DT * 1e3:g} ms)"


_DISCREPANCY = ("Known Liu-Nigg discrepancy: Zadpoor & Nikooyan (2006) showed the published "
                "simulation was not correct; investigated in the liu-nigg chapter.")

_FZI = ("Fzi = first GRF maximum within 100 ms of prominence >= 2 % of the maximum "
        "(metrics.impact_peak, rule 'simulated')")

def _span(values, scale: float = 1.0) -> str:
    """'low-high' of an array of grid values, scaled (e.g. 1e-3 for N/m -> kN/m)."""
    return f"{scale * float(np.min(values)):g}-{scale * float(np.max(values)):g}"


_GRID_TEXT = (" and ".join(f"k{i} {_span(k, 1e-3)} kN/m x c{i} {_span(c)} N s/m"
                           for i, (k, c) in COUPLING_GRID.items())
              + f" (liu_nigg.COUPLING_GRID: from the hard1/hard2 values to "
                f"{1e-3 * K_VARIATION[1]:g} kN/m and twice the typical damping; the paper does "
                f"not list its grid), hard shoe, {V0:g} m/s, springs unstretched")


@reproduces("nl99.hard.impact_peak", "nl99.soft.impact_peak", "nl99.hard.loading_rate",
            "nl99.soft.loading_rate", "ln00.hard.impact_peak", "ln00.hard.impact_time",
            "nl99.hard1.impact_peak", "nl99.hard2.impact_peak", "nl99.hard12.loading_rate",
            "nl99.masses.prose", "nl99.k_variation_range", chapter="liu-nigg")
def published_conditions() -> Mapping[str, Outcome]:
    """Impact peaks [N], their time and maximal loading rates of the published conditions.

    The loading rates are computed in N/s and reported in N/ms, the unit of
    the targets; the peak time in ms.  Two rows compare the set-up the
    paper states with the one it simulates: the masses of the 1999 prose
    with the model's (Liu & Nigg 2000), in the printed order [kg], and the
    stiffness range within which the paper says its variations of k1, k2
    and k4 lie with the lowest and highest of those stiffnesses in the
    paper's own conditions (typical, hard1, hard2) [kN/m].

    Returns
    -------
    dict
        Target id -> :class:`runimpact.book.scorecard.Outcome`.
    """
    runs = {c: simulate_ln(c) for c in CONDITIONS}
    peaks = {c: fzi_peak(r) for c, r in runs.items()}
    res = {c: result_metrics(r) for c, r in runs.items()}
    out = {}
    for c in ("hard", "soft", "hard1", "hard2"):
        p = peaks[c]
        out[f"nl99.{c}.impact_peak"] = Outcome(
            p.value, f"{_setup(c)}. {_FZI}: {p.value:.0f} N at {1e3 * p.time:.1f} ms. {_DISCREPANCY}")
    p = peaks["hard"]
    out["ln00.hard.impact_peak"] = Outcome(
        p.value, f"{_setup('hard')}. {_FZI}: {p.value:.0f} N at {1e3 * p.time:.1f} ms, where Liu & "
                 f"Nigg (2000) report about {1e3 * LN00_PEAK_TIME:g} ms. {_DISCREPANCY}")
    out["ln00.hard.impact_time"] = Outcome(
        1e3 * p.time, f"{_setup('hard')}. Time of the impact peak ({_FZI}), a sample instant of the "
                      f"{DT * 1e3:g} ms grid: {1e3 * p.time:.1f} ms, against the about "
                      f"{1e3 * LN00_PEAK_TIME:g} ms of Liu & Nigg (2000) (their impact peak: target "
                      f"ln00.hard.impact_peak). {_DISCREPANCY}")
    vals = ln_model("hard").values()
    prose = [vals[k] for k in _PROSE_ORDER]
    out["nl99.masses.prose"] = Outcome(
        prose, "The model's masses (Liu & Nigg 2000, the review's Table 2) in the order the 1999 "
               "Methods print them (upper rigid, upper wobbling, lower rigid, lower wobbling): "
               + " / ".join(f"{x:g}" for x in prose) + " kg, total "
               f"{sum(prose):.2f} kg. The prose swaps the two middle masses; the chapter simulates "
               "the 2000 masses and keeps the prose's as a variant (liu_nigg.MASSES_1999).")
    ks = [ln_model(c).values()[k] / 1e3 for c in ("hard", "hard1", "hard2")
          for k in ("k1", "k2", "k4")]
    out["nl99.k_variation_range"] = Outcome(
        (min(ks), max(ks)),
        f"Lowest and highest of k1, k2 and k4 over the paper's typical system and its hard1 and "
        f"hard2 conditions (Fig 2b caption): {min(ks):g}-{max(ks):g} kN/m. The paper says its "
        f"variations lie within the quoted range, but hard1 and hard2 lower k1 and k2 below it. "
        f"The chapter's sweeps span from the hard1/hard2 values to the range's upper end "
        f"({_GRID_TEXT}). Farley & Gonzalez's own abstract gives another range (fg96.k_leg_range).")
    for c in ("hard", "soft"):
        r = runs[c]
        lr = _per_ms(res[c].gzi_max)
        fine = simulate_ln(c, t_end=peaks[c].time, dt=DT / 10)
        lr_fine = _per_ms(metrics.loading_rate_max(fine.t, fine.grf, until=peaks[c].time))
        lr2080 = _per_ms(res[c].gzi_2080)
        d = r.model.values()["d"]
        out[f"nl99.{c}.loading_rate"] = Outcome(
            lr,
            f"{_setup(c)}. Gzi = maximum instantaneous dF/dt before the impact peak, numpy.gradient "
            f"of the GRF on the {DT * 1e3:g} ms grid (metrics.loading_rate_max). The value depends "
            f"on the definition: with d = {d:g} < 1 dF/dt is unbounded at touchdown, so this maximum "
            f"is the first interval's rate and grows as the grid is refined ({lr_fine:.0f} N/ms on a "
            f"{DT * 1e2:g} ms grid); the 20-80 % slope of the rise to the impact peak "
            f"(metrics.loading_rate_20_80) is {lr2080:.1f} N/ms. Nigg & Liu (1999) do not state "
            f"their definition. {_DISCREPANCY}")
    g1, g2 = _per_ms(res["hard1"].gzi_max), _per_ms(res["hard2"].gzi_max)
    l1, l2 = _per_ms(res["hard1"].gzi_2080), _per_ms(res["hard2"].gzi_2080)
    out["nl99.hard12.loading_rate"] = Outcome(
        0.5 * (g1 + g2),
        f"Mean of the Gzi of hard1 ({g1:.1f} N/ms) and hard2 ({g2:.1f} N/ms), same definition as "
        f"nl99.hard.loading_rate (max dF/dt before the impact peak on the {DT * 1e3:g} ms grid; "
        f"hard: {_per_ms(res['hard'].gzi_max):.1f} N/ms): as published, the couplings leave it "
        f"unchanged, but its value is the grid's first-interval rate. 20-80 % slopes: hard1 "
        f"{l1:.1f}, hard2 {l2:.1f}, hard {_per_ms(res['hard'].gzi_2080):.1f} N/ms. "
        f"{_setup('hard1')}. {_DISCREPANCY}")
    return out


@reproduces("nl99.sweep.fzi_range", "nl99.sweep.az_range", "nl99.sweep.dz_range",
            "nl99.discussion.dz", chapter="liu-nigg")
def sweep_ranges() -> Mapping[str, Outcome]:
    """Ranges of Fzi [BW], a_z [g] and d_z [mm] over the coupling sweeps (Figs 4--6).

    Also the typical system's d_z [cm] against the Discussion's displacement.

    Returns
    -------
    dict
        Target id -> :class:`runimpact.book.scorecard.Outcome`.
    """
    sw = coupling_sweeps()
    rng = {name: (min(sw[1].range(name)[0], sw[2].range(name)[0]),
                  max(sw[1].range(name)[1], sw[2].range(name)[1]))
           for name in ("fzi_bw", "az_g", "dz_mm", "dz100_mm")}
    n = sum(s.fzi_bw.size for s in sw.values())
    typ = sweep_ln({}).metrics[0]
    lo, hi = rng["dz_mm"]
    dz_cm = 1e2 * DZ_DISCUSSION
    inside = lo / 10 <= dz_cm <= hi / 10
    p_lo, p_hi = published_ranges()["dz"]
    return {
        "nl99.sweep.fzi_range": Outcome(
            rng["fzi_bw"], f"{n} runs: {_GRID_TEXT}. {_FZI}, divided by the body weight "
                           f"({typ.bw:.1f} N). Typical system {typ.fzi_bw:.2f} BW. {_DISCREPANCY}"),
        "nl99.sweep.az_range": Outcome(
            rng["az_g"], f"{n} runs: {_GRID_TEXT}. a_z = max(-a1) over the 250 ms record, a1 the "
                         f"acceleration of m1 (downward positive), in g = {G} m/s^2; it occurs "
                         f"during the impact. Typical system {typ.az_g:.2f} g. {_DISCREPANCY}"),
        "nl99.sweep.dz_range": Outcome(
            (lo, hi), f"{n} runs: {_GRID_TEXT}. d_z = max(x3 - x3(0)) over the simulated 250 ms "
                      f"(within the first 100 ms: {rng['dz100_mm'][0]:.0f}-{rng['dz100_mm'][1]:.0f} "
                      f"mm). Typical system {1e3 * typ.dz:.0f} mm. The published mm range is "
                      f"inconsistent with the Discussion's {dz_cm:g} cm; read as cm "
                      f"({10 * p_lo:g}-{10 * p_hi:g} mm) it "
                      f"{'brackets' if p_lo <= dz_cm <= p_hi else 'does not bracket'} {dz_cm:g} cm, "
                      f"and the reproduced range {lo / 10:.1f}-{hi / 10:.1f} cm "
                      f"{'contains' if inside else 'does not contain'} {dz_cm:g} cm. {_DISCREPANCY}"),
        "nl99.discussion.dz": Outcome(
            1e2 * typ.dz, f"d_z = max(x3 - x3(0)) over the simulated 250 ms of the typical system, "
                          f"hard shoe ({_setup('hard')}): {1e2 * typ.dz:.1f} cm, against the "
                          f"Discussion's {dz_cm:g} cm (the paper does not say which system). "
                          f"Over the coupling sweeps d_z spans {lo / 10:.1f}-{hi / 10:.1f} cm "
                          f"(target nl99.sweep.dz_range, printed in mm). {_DISCREPANCY}"),
    }


@reproduces("nl99.claim.damping_dominates", "nl99.claim.lr_insensitive",
            "nl99.claim.k4_negligible", chapter="liu-nigg")
def published_claims() -> Mapping[str, Outcome]:
    """The three claims of Nigg & Liu's Results, each decided by an explicit test.

    Returns
    -------
    dict
        Target id -> :class:`runimpact.book.scorecard.Outcome` (boolean values).
    """
    out = {}
    e = fzi_elasticities()
    sw = coupling_sweeps()
    ranges = {}
    for i, s in sw.items():
        j_c = int(np.argmin(np.abs(s.c - ln_model().params[f"c{i}"])))
        j_k = int(np.argmin(np.abs(s.k - ln_model().params[f"k{i}"])))
        ranges[i] = (np.ptp(s.fzi_bw[j_k, :]), np.ptp(s.fzi_bw[:, j_c]))
    verdict = damping_dominates(e)
    out["nl99.claim.damping_dominates"] = Outcome(
        verdict,
        "Test: for each pair i = 1, 2 the elasticity of Fzi to c_i exceeds that to k_i in magnitude "
        f"(central differences, +/-10 % about the typical hard-shoe system, {V0:g} m/s, springs "
        "unstretched): " + ", ".join(f"e({n}) = {v:.3f}" for n, v in e.items())
        + ". Over the coupling grid: Fzi spans " + "; ".join(
            f"{ranges[i][0]:.3f} BW along c{i} (k{i} typical) vs {ranges[i][1]:.3f} BW along k{i} "
            f"(c{i} typical)" for i in sw) + ".")
    runs = {c: result_metrics(simulate_ln(c)) for c in ("hard", "soft")}
    g = {c: m.gzi_2080 for c, m in runs.items()}
    gm = {c: m.gzi_max for c, m in runs.items()}
    coupled = np.concatenate([s.gzi_2080.ravel() for s in sw.values()])
    coupled_m = np.concatenate([s.gzi_max.ravel() for s in sw.values()])
    v2080 = shoe_not_coupling(g["hard"], g["soft"], coupled)
    vmax = shoe_not_coupling(gm["hard"], gm["soft"], coupled_m)
    out["nl99.claim.lr_insensitive"] = Outcome(
        v2080,
        "Test: Gzi(hard) > Gzi(soft) and the spread of Gzi over the coupling grid (" + _GRID_TEXT
        + f") is below 10 % of the shoe effect. With Gzi = 20-80 % slope of the rise (bounded, "
        f"grid-independent): hard {_per_ms(g['hard']):.1f}, soft {_per_ms(g['soft']):.1f} N/ms, "
        f"coupling spread {_per_ms(np.nanmax(coupled) - np.nanmin(coupled)):.2f} N/ms -> "
        f"{'holds' if v2080 else 'fails'}. "
        f"With max dF/dt on the 0.1 ms grid (the scorecard's Gzi, unbounded as the grid is "
        f"refined): hard {_per_ms(gm['hard']):.1f}, soft {_per_ms(gm['soft']):.1f} N/ms (the soft "
        f"shoe is higher), spread {_per_ms(np.nanmax(coupled_m) - np.nanmin(coupled_m)):.2f} N/ms -> "
        f"{'holds' if vmax else 'fails'}. The verdict uses the 20-80 % definition.")
    ref, var = k4_variation()
    checks = {"Fzi": (ref.fzi, var.get("fzi")), "Gzi 20-80 %": (ref.gzi_2080, var.get("gzi_2080")),
              "Gzi max 0.1 ms": (ref.gzi_max, var.get("gzi_max"))}
    small = {"a_z": (ref.az, var.get("az")), "d_z": (ref.dz, var.get("dz"))}
    verdict = all(negligible(r, v) for r, v in checks.values())
    dev = {k: 100 * float(np.max(np.abs(v / r - 1))) for k, (r, v) in {**checks, **small}.items()}
    out["nl99.claim.k4_negligible"] = Outcome(
        verdict,
        f"Test: over k4 = {_span(K4_GRID['k4'], 1e-3)} kN/m x c4 = {_span(K4_GRID['c4'])} N s/m "
        f"({len(var)} runs, hard shoe; the paper's "
        f"'c3' does not exist in the model, the upper damper is c4) Fzi and Gzi stay within 2 % "
        f"(the scorecard's tolerance) of the typical system. Largest changes: "
        + ", ".join(f"{k} {v:.2f} %" for k, v in dev.items())
        + " (a_z and d_z: the paper says only a small effect).")
    return out


@reproduces("review.claim.ln_incorrect", chapter="liu-nigg")
def ln_incorrect() -> Mapping[str, Outcome]:
    """The review's claim that the LN model as published was not correctly simulated.

    Returns
    -------
    dict
        Target id -> :class:`runimpact.book.scorecard.Outcome` (boolean value).
    """
    rows = integrator_check(methods=("Radau",))
    lib = {r["condition"]: r["fzi_lib"] for r in rows}
    ref = {r["condition"]: r["fzi_ref"] for r in rows}
    pub = published_fzi()
    unreachable = published_unreachable(lib, ref, pub)
    env = plausible_envelope()
    verdict = unreachable and not env["reaches"]
    b = env["best"]
    worst = max(r["rel_diff"] for r in rows)
    return {"review.claim.ln_incorrect": Outcome(
        verdict,
        "Test, as far as this reproduction goes: (1) with the published parameters and initial "
        "conditions the library's integrator and solve_ivp (Radau) on hand-typed equations agree "
        f"(largest relative difference of the peaks {worst:.1e}) and every published impact peak "
        "(hard, soft, hard1, hard2) lies outside the 2 % tolerance: "
        + ", ".join(f"{c} {lib[c]:.0f} vs {p:.0f} N" for c, p in pub.items())
        + f"; (2) none of {env['n']} plausible variants (touchdown velocity 0.2-1.0 m/s of all "
        "masses or of the foot only, 2000 or 1999 masses, springs unstretched or at static "
        f"equilibrium) gives both {pub['hard']:.0f} and {pub['soft']:.0f} N within 2 %; the closest is "
        f"{b['which']} v = {b['v']:.1f} m/s, {b['masses']} masses, preload {b['preload']:g}: "
        f"{b['hard']:.0f} / {b['soft']:.0f} N. Claim holds if (1) and (2). The review's second "
        "half (the correctly simulated model does not match experiments) is not tested here.")}


# ---------------------------------------------------------------------------
# global sensitivity (Sobol indices)
# ---------------------------------------------------------------------------

#: The model parameters of the global sensitivity study (the 13 of the body
#: and its contact scale), each varied uniformly within +/- SOBOL_SPREAD of
#: its typical value, and the touchdown velocity of all four masses.
SOBOL_PARAMETERS = ("m1", "m2", "m3", "m4", "k1", "k2", "k3", "k4", "k5", "c1", "c2", "c4", "A_c")
#: Relative half-width of every parameter's range in the Sobol study [-].
SOBOL_SPREAD = 0.3
#: Range of the touchdown velocity in the Sobol study, v0 [m/s].
SOBOL_V0 = (0.4, 0.8)
#: The outputs of the Sobol study: name -> measure of :func:`runimpact.sweep`.
SOBOL_OUTPUTS = {"fzi": "impact_peak", "t_fzi": "impact_time", "gzi_2080": "loading_rate_20_80"}
#: Base samples of the stored (full) study: 8192 x (14 + 2) = 131,072 runs.
SOBOL_N_FULL = 8192
#: Where the full study is stored.
SOBOL_FILE = Path(__file__).with_name("liu_nigg_sobol.json")


def sobol_problem(condition: str = "hard", spread: float = SOBOL_SPREAD,
                  v0: tuple[float, float] = SOBOL_V0) -> dict:
    """The SALib problem of the Sobol study: factor names and uniform bounds [SI].

    Parameters
    ----------
    condition : str, optional
        Condition whose typical values are the centres (:data:`CONDITIONS`).
    spread : float, optional
        Relative half-width of each parameter's range, 0 < spread < 1 [-].
    v0 : (float, float), optional
        Range of the touchdown velocity [m/s].

    Returns
    -------
    dict
        ``{"num_vars", "names", "bounds"}``; the last factor is ``"v0"``.
    """
    if not 0.0 < spread < 1.0:
        raise ValueError(f"spread must lie in (0, 1), got {spread!r}")
    lo, hi = (float(x) for x in v0)
    if not 0.0 < lo < hi:
        raise ValueError(f"v0 must be a range (low, high) of positive speeds [m/s], got {v0!r}")
    base = ln_model(condition).params
    bounds = [[base[n] * (1 - spread), base[n] * (1 + spread)] for n in SOBOL_PARAMETERS]
    return {"num_vars": len(SOBOL_PARAMETERS) + 1, "names": [*SOBOL_PARAMETERS, "v0"],
            "bounds": bounds + [[lo, hi]]}


def sobol_study(n_base: int = 512, *, condition: str = "hard", seed: int = 0,
                spread: float = SOBOL_SPREAD, v0: tuple[float, float] = SOBOL_V0,
                executor=None) -> dict:
    """Sobol indices of the impact peak, its time and the loading rate over the LN parameters.

    Saltelli's sampling and Sobol's first-order and total indices (SALib,
    ``sample.sobol`` and ``analyze.sobol`` without second-order terms) of
    the outputs :data:`SOBOL_OUTPUTS`, from one measures-only
    :func:`runimpact.sweep` of ``n_base (D + 2)`` runs (D = 14 factors:
    :data:`SOBOL_PARAMETERS` and the touchdown velocity).

    Parameters
    ----------
    n_base : int, optional
        Base samples, a power of 2.
    condition : str, optional
        The condition whose typical values are the centres of the ranges.
    seed : int, optional
        Seed of the sampling and of the bootstrap confidence intervals.
    spread, v0
        The ranges (:func:`sobol_problem`).
    executor : concurrent.futures.Executor, optional
        Passed to :func:`runimpact.sweep`.

    Returns
    -------
    dict
        ``{"n_base", "runs", "names", "bounds", "missing": {output: runs
        without a value}, "indices": {output: {"S1", "S1_conf", "ST",
        "ST_conf"}: lists in ``names`` order}}``.

    Raises
    ------
    ValueError
        If a run fails or has no impact peak: the indices would describe a
        different set of runs (the ranges must keep every run an impact).
    """
    from SALib.analyze import sobol as analyze
    from SALib.sample import sobol as sample
    if int(n_base) != n_base or n_base < 2 or int(n_base) & (int(n_base) - 1):
        raise ValueError(f"n_base must be a power of 2 (>= 2), got {n_base!r}")
    problem = sobol_problem(condition, spread, v0)
    X = sample.sample(problem, int(n_base), calc_second_order=False, seed=seed)
    params = {n: X[:, j] for j, n in enumerate(SOBOL_PARAMETERS)}
    params.update({name: X[:, -1] for name in _VEL})
    s = sweep(ln_model(condition), params, T_END, dt=DT, keep_grf=False, errors="raise",
              executor=executor)
    out = {"n_base": int(n_base), "runs": int(X.shape[0]), "seed": int(seed),
           "condition": condition, "spread": float(spread), "v0": [float(x) for x in v0],
           "names": problem["names"], "bounds": problem["bounds"], "missing": {}, "indices": {}}
    for key, measure in SOBOL_OUTPUTS.items():
        Y = s.measures[measure]
        bad = int(np.count_nonzero(~np.isfinite(Y)))
        out["missing"][key] = bad
        if bad:
            raise ValueError(f"{bad} of {Y.size} runs have no {measure.replace('_', ' ')}: "
                             f"narrow the ranges (spread = {spread}, v0 = {v0})")
        Si = analyze.analyze(problem, Y, calc_second_order=False, seed=seed)
        out["indices"][key] = {k: [float(x) for x in Si[k]] for k in ("S1", "S1_conf", "ST", "ST_conf")}
    return out


def sobol_write(n_base: int = SOBOL_N_FULL, path: Path | None = None, **kwargs) -> dict:
    """Run the full Sobol study and store it as JSON (:data:`SOBOL_FILE`)."""
    res = sobol_study(n_base, **kwargs)
    p = SOBOL_FILE if path is None else Path(path)
    p.write_text(_json.dumps(res, indent=1) + "\n", encoding="utf-8")
    return res


def sobol_load(path: Path | None = None) -> dict:
    """The stored full Sobol study (:func:`sobol_write`)."""
    p = SOBOL_FILE if path is None else Path(path)
    return _json.loads(p.read_text(encoding="utf-8"))


def sobol_ranking(res: Mapping, output: str = "fzi", index: str = "ST") -> list[tuple[str, float]]:
    """Factors sorted by a Sobol index of one output, largest first: ``[(name, index)]``."""
    vals = res["indices"][output][index]
    return sorted(zip(res["names"], vals), key=lambda kv: -kv[1])


def sobol_damping_dominates(res: Mapping, output: str = "fzi", pairs: Sequence[int] = (1, 2)) -> bool:
    """Nigg & Liu's "damping dominates stiffness" read from total Sobol indices.

    True when, for every coupling pair ``i``, the total index of ``c_i``
    exceeds that of ``k_i`` (each varied over the same relative range):
    the damping explains more of the output's variance than the stiffness.
    """
    st = dict(zip(res["names"], res["indices"][output]["ST"]))
    return all(st[f"c{i}"] > st[f"k{i}"] for i in pairs)
