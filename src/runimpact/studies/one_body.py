"""One GRF peak for one-body models, two for multi-body: the review's claim, tested.

Nikooyan & Zadpoor (2011, sections 2.2 and 4.2) state that one-body models
give a single peak of the vertical ground reaction force, while multi-body
models give an impact and an active peak.  The test here simulates the
library's one-body models -- the 1-D hopping model (``"hopping-1d"``) and
the 2-D spring-mass runner (``"spring-mass-2d"``) -- over a small grid of
stiffnesses and touchdown conditions, and the four-body Liu & Nigg model as
published (catalogue ``"liu-nigg"``, hard shoe, touchdown 0.6 m/s), and
counts the peaks of each GRF curve.

Peak count
----------
A *peak* is a local maximum of the GRF whose topographic prominence is at
least :data:`runimpact.metrics.IMPACT_MIN_PROMINENCE` (2 %) of the curve's
maximum -- the threshold :func:`runimpact.metrics.impact_peak` uses.  A
curve is single-peaked when it has exactly one such maximum and
:func:`runimpact.metrics.impact_peak` (``rule="simulated"``) finds no
impact peak; it has an impact and an active peak when it has exactly two,
the first being the impact peak and the second
:func:`runimpact.metrics.active_peak`.

The claim holds only if every one-body curve is single-peaked and the LN
curve has an impact and an active peak.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
from scipy import signal

from .. import metrics
from ..catalogue import model
from ..scorecard import Outcome, reproduces
from ..simulate import SimulationResult, simulate

__all__ = ["ONE_BODY_CASES", "T_END", "LN_T_END", "LN_DT", "PeakCount", "count_peaks",
           "one_body_curves", "single_peak_claim"]

#: Longest simulated stance of a one-body model [s] (every case takes off earlier).
T_END = 1.0
#: Simulated time [s] and output interval [s] of the four-body Liu & Nigg
#: curve (Nigg & Liu 1999 simulated 250 ms).
LN_T_END = 0.25
LN_DT = 1e-4

#: One-body cases: (catalogue name, parameter overrides in SI units).  Hopping:
#: k_ver [N/m] x v0 [m/s]; spring-mass: k_leg [N/m] over 7-16 kN/m (Farley &
#: Gonzalez 1996) x touchdown leg angle theta0 [rad].
ONE_BODY_CASES: tuple[tuple[str, dict[str, float]], ...] = tuple(
    [("hopping-1d", {"k_ver": k, "v0": v}) for k in (10e3, 20e3, 40e3) for v in (0.5, 0.8, 1.2)]
    + [("spring-mass-2d", {"k_leg": k, "theta0": th}) for k in (7e3, 10e3, 16e3)
       for th in (0.25, 0.35)]
)


@dataclass(frozen=True)
class PeakCount:
    """Peaks of one GRF curve.

    Attributes
    ----------
    n : int
        Number of local maxima of prominence >= 2 % of the maximum.
    indices : tuple of int
        Their sample indices.
    times : tuple of float
        Their times after touchdown, t [s].
    values : tuple of float
        Their forces, F [N].
    impact : metrics.Peak or None
        The impact peak by :func:`runimpact.metrics.impact_peak`
        (``rule="simulated"``), or None.
    active : metrics.Peak
        The active peak by :func:`runimpact.metrics.active_peak`.
    """

    n: int
    indices: tuple
    times: tuple
    values: tuple
    impact: metrics.Peak | None
    active: metrics.Peak

    @property
    def single(self) -> bool:
        """One peak and no impact peak."""
        return self.n == 1 and self.impact is None

    @property
    def impact_and_active(self) -> bool:
        """Exactly two peaks: an impact peak, then the active peak."""
        return (self.n == 2 and self.impact is not None
                and (self.impact.index, self.active.index) == self.indices)


def count_peaks(t, f) -> PeakCount:
    """Count the peaks of a GRF curve (definition in the module docstring).

    Parameters
    ----------
    t : array_like, shape (n,)
        Time from touchdown, t [s].
    f : array_like, shape (n,)
        Vertical ground reaction force, F [N].

    Returns
    -------
    PeakCount
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    threshold = metrics.IMPACT_MIN_PROMINENCE * float(np.max(f))
    idx, _ = signal.find_peaks(f, prominence=max(threshold, np.finfo(float).tiny))
    impact = metrics.impact_peak(t, f, rule="simulated")
    active = metrics.active_peak(t, f, impact=impact)
    return PeakCount(int(idx.size), tuple(int(i) for i in idx), tuple(float(t[i] - t[0]) for i in idx),
                     tuple(float(f[i]) for i in idx), impact, active)


def one_body_curves() -> list[tuple[str, dict[str, float], SimulationResult]]:
    """Simulate every one-body case of :data:`ONE_BODY_CASES` to take-off.

    Returns
    -------
    list of (name, overrides, SimulationResult)

    Raises
    ------
    RuntimeError
        If a case does not take off within :data:`T_END` (its curve would be
        incomplete and its peaks not countable).
    """
    out = []
    for name, params in ONE_BODY_CASES:
        r = simulate(model(name, **params), T_END)
        if r.status != 1:
            raise RuntimeError(f"{name} {params}: no take-off within {T_END} s")
        out.append((name, params, r))
    return out


def _grid_text() -> str:
    """The case grid of :data:`ONE_BODY_CASES` in words (values in SI units)."""
    parts = []
    for name in dict.fromkeys(n for n, _ in ONE_BODY_CASES):
        cases = [p for n, p in ONE_BODY_CASES if n == name]
        values = {k: sorted({p[k] for p in cases}) for k in cases[0]}
        grid = " x ".join(f"{k} {'/'.join(f'{v:g}' for v in vs)}" for k, vs in values.items())
        parts.append(f"{name}, {len(cases)} curves ({grid})")
    return " and ".join(parts) + " (SI units: N/m, m/s, rad)"


def _label(name, params):
    return name + " " + ", ".join(f"{k}={v:g}" for k, v in params.items())


@reproduces("review.claim.one_body_single_peak", chapter="one-body")
def single_peak_claim() -> Mapping[str, Outcome]:
    """Test: every one-body curve has one peak, the LN curve an impact and an active peak.

    Returns
    -------
    dict
        ``{"review.claim.one_body_single_peak": Outcome(bool, note)}``.
    """
    counts = [(name, params, count_peaks(r.t, r.grf)) for name, params, r in one_body_curves()]
    ln_model = model("liu-nigg", shoe="hard")
    ln = simulate(ln_model, LN_T_END, dt=LN_DT)
    ln_count = count_peaks(ln.t, ln.grf)
    bad = [_label(n, p) + f" ({c.n} peaks)" for n, p, c in counts if not c.single]
    holds = not bad and ln_count.impact_and_active
    note = (f"Peaks = local maxima of prominence >= {100 * metrics.IMPACT_MIN_PROMINENCE:g} % of the "
            f"curve maximum (metrics threshold); impact peak by metrics.impact_peak "
            f"(rule 'simulated'). One-body curves, each simulated to take-off: "
            f"{_grid_text()}: ")
    note += ("one peak each" if not bad else "not single-peaked: " + "; ".join(bad)) + ". "
    note += (f"Four-body LN as published (hard shoe, {ln_model.params['v1_0']:g} m/s, "
             f"{1e3 * ln.t[-1]:.0f} ms): "
             f"{ln_count.n} peaks")
    if ln_count.n:
        note += " (" + ", ".join(f"{v:.0f} N at {1e3 * t:.1f} ms"
                                 for t, v in zip(ln_count.times, ln_count.values)) + ")"
    note += (", impact then active" if ln_count.impact_and_active
             else ", not an impact peak followed by an active peak") + "."
    return {"review.claim.one_body_single_peak": Outcome(bool(holds), note)}
