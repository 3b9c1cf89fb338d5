"""Shoes, pendulums and contact models: the computations of the book's shoe chapter.

Running shoes enter impact models through a contact law, a force of the
compression ``x`` [m] and of its rate ``v`` [m/s] (:mod:`runimpact.contact`).
Their parameters were identified from *pendulum impact tests*: a pendulum
of known mass hits the heel of a (shod) foot at a known velocity and the
force and the deformation are recorded (Aerts & De Clercq 1993).  Wright et
al. (1998, Table 2 and Fig. 2) and Liu & Nigg (2000; Nigg & Liu 1999,
Fig. 2a) both fitted their laws to such tests; Miller & Hamill (2009,
section 2.6) defined their softer / normal / harder shoes by the
force--deformation slope of a simulated impact test on their heel element.

This module holds

* the simulated pendulum impact test (:func:`pendulum_model`,
  :func:`pendulum_test`, :class:`PendulumTest`) with its energy balance and
  force--deformation slopes (:func:`impact_slopes`), for the shoes of
  :data:`SHOES`;
* the identification of a law's parameters from a force curve by least
  squares (:func:`fit_law`, :func:`multistart_fits`, :func:`profile_fits`,
  :func:`noisy_fits`, built on :func:`runimpact.fit.fit_grf`) and the
  sensitivity functions that explain how well they are determined
  (:func:`sensitivity`, :class:`Sensitivity`);
* conversions between laws: the linear stiffness a nonlinear shoe "is" at a
  load (:func:`stiffness_at_load`);
* the heel-element impact test of Miller & Hamill (:func:`mh_slopes`,
  :func:`heel_element`, :func:`identify_heel_element`,
  :func:`minimum_chord_slope`);
* the sign and the exponents of the damping term (:func:`wright_readings`,
  :func:`loading_rate_vs_interval`, :func:`touchdown_loading_rate`);
* the qualitative check
  of the scorecard target ``wright98.pendulum.setup``
  (:func:`pendulum_setup_check`; not registered, see there).

The pendulum test
-----------------
One body, the pendulum bob of mass ``m`` [kg], moves along the line of
impact with velocity ``v0`` [m/s] at first contact; the shoe is a massless
unilateral element between the bob and a rigid support
(:class:`~runimpact.models.Contact` to the ground).  The pendulum of Aerts &
De Clercq swings horizontally at impact, so **gravity does not act along
the line of impact** (``gravity=False``; its small effect through the
pendulum's arc is neglected).  The test runs until the force returns to zero
(the rebound); the deformation ``x`` of the shoe is the bob's displacement
from first contact.

Energy balance
    ``E_in = m v0^2 / 2`` is returned as the bob's kinetic energy at
    separation, ``E_ret = m v_sep^2 / 2``, or absorbed by the shoe,
    ``E_diss = \\int F v dt`` (the area of the force--deformation loop,
    trapezoidal rule on the output grid).  It includes the elastic energy
    still stored in the element when its force reaches zero before the
    deformation does: a massless element cannot give it back.

Force--deformation slope [N/m] (:func:`impact_slopes`)
    ``chord``: (F_80 - F_20) / (x_80 - x_20), the chord of the loading branch
    between 20 % and 80 % of the peak force (first crossings, linear
    interpolation); ``secant``: F_max / x(F_max); ``energy``: the linear
    spring that would store the impact energy at the peak force,
    ``F_max^2 / (2 E_in)``.  Miller & Hamill (2009) do not define their
    slope; the chord is used where one definition is needed.

Loading rate [N/s]
    ``max``: the maximum instantaneous dF/dt before the peak force
    (:func:`runimpact.metrics.loading_rate_max`, ``numpy.gradient`` of the
    force on the output grid, one-sided at touchdown) -- grid-dependent
    when the damping exponent ``d < 1``; ``20-80``: the average rate between
    20 % and 80 % of the rise to the peak force
    (:func:`runimpact.metrics.loading_rate_20_80`; Milner et al. 2006, as
    Miller & Hamill 2009).

References
----------
- Aerts P, De Clercq D (1993). Deformation characteristics of the heel
  region of the shod foot during a simulated heel strike: the effect of
  varying midsole hardness. J Sports Sci 11:449--461.
- Wright IC, Neptune RR, van den Bogert AJ, Nigg BM (1998). Passive
  regulation of impact forces in heel-toe running. Clin Biomech 13:521--531.
- Nigg BM, Liu W (1999). J Biomech 32:849--856; Liu W, Nigg BM (2000).
  J Biomech 33:219--224.
- Miller RH, Hamill J (2009). Computer simulation of the effects of shoe
  cushioning on internal and external loading during running impacts.
  Comput Methods Biomech Biomed Eng 12:481--490.
- Anderson FC, Pandy MG (1999). Comput Methods Biomech Biomed Eng
  2:201--231.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
from scipy import optimize
from scipy.stats import qmc

from .. import metrics
from ..catalogue import LN_SHOES
from ..contact import (AndersonPandyContact, ContactLaw, HuntCrossleyContact,
                       KluteBergeContact, LinearContact, LiuNiggContact, WrightContact,
                       linearised_stiffness, secant_stiffness, wright_area_factor)
from ..fit import FitResult, fit_grf
from ..book import scorecard
from ..models import MSDModel, mass_on_contact
from ..book.scorecard import Outcome, reproduces
from ..simulate import simulate, sweep

__all__ = [
    "PENDULUM_IDS", "STRIP_WIDTH_ID", "HARDNESS_ID", "pendulum_setup", "PENDULUM_MASS", "PENDULUM_VELOCITY",
    "PENDULUM_AREA", "Shoe", "SHOES", "shoe",
    "pendulum_model", "PendulumTest", "pendulum_test", "pendulum_tests", "impact_slopes",
    "SLOPE_DEFINITIONS", "LAW_FITS", "LawFit", "fit_law", "multistart_fits", "profile_fits",
    "noisy_fits", "spread", "Sensitivity", "sensitivity", "stiffness_at_load",
    "compression_at_load", "mh_slopes", "HEEL_TEST", "heel_element", "HeelIdentification",
    "identify_heel_element", "heel_identifications", "minimum_chord_slope",
    "wright_readings", "loading_rate_vs_interval", "touchdown_loading_rate",
    "pendulum_setup_check",
]

#: Target ids of the impact test's set-up (Wright et al. 1998, Fig. 2
#: caption, after Aerts & De Clercq 1993): the values are read from the
#: targets table, never typed here.
PENDULUM_IDS = {"mass": "wright98.pendulum.mass", "velocity": "wright98.pendulum.velocity",
                "area": "wright98.pendulum.area"}


def pendulum_setup() -> dict[str, float]:
    """The pendulum impact test's set-up, read from the targets table.

    Returns
    -------
    dict
        ``mass`` m [kg], ``velocity`` at first contact v0 [m/s] and contact
        ``area`` A_p [m^2] (the table prints it in cm^2).
    """
    mass = float(scorecard.published(PENDULUM_IDS["mass"]))
    velocity = float(scorecard.published(PENDULUM_IDS["velocity"]))
    area_cm2 = float(scorecard.published(PENDULUM_IDS["area"]))
    return {"mass": mass, "velocity": velocity, "area": area_cm2 / 1e4}


#: Target id of the width w [m] of eqn (2)'s perimeter strip (Wright et al. 1998, 2.3).
STRIP_WIDTH_ID = "wright98.sole.strip_width"

_SETUP = pendulum_setup()
#: Pendulum of the impact test, from :func:`pendulum_setup`: mass [kg],
#: velocity at first contact [m/s], contact area [m^2].
PENDULUM_MASS = _SETUP["mass"]
PENDULUM_VELOCITY = _SETUP["velocity"]
PENDULUM_AREA = _SETUP["area"]

#: Output interval of the pendulum simulations [s] (10 us: a contact lasts
#: 25--50 ms).
DT = 1e-5
#: Longest simulated pendulum contact [s].
T_END = 0.5


# ---------------------------------------------------------------------------
# shoes
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Shoe:
    """A contact law with parameter values: one shoe (or heel element).

    Attributes
    ----------
    key : str
        Short name, e.g. ``"wright-hard"``.
    label : str
        Name for legends.
    law : ContactLaw
        The law, with its roles as parameter names.
    values : mapping
        Role -> value [SI units of ``law.units``].
    source : str
        Where the values come from.
    stiffness, damping : tuple of str
        Roles scaled by the explorer's stiffness and damping factors.
    """

    key: str
    label: str
    law: ContactLaw
    values: Mapping[str, float]
    source: str
    stiffness: tuple = ()
    damping: tuple = ()

    def __post_init__(self):
        missing = [r for r in self.law.roles if r not in self.values]
        extra = [r for r in self.values if r not in self.law.roles]
        if missing or extra:
            raise ValueError(f"shoe {self.key!r}: values must give exactly the roles "
                             f"{list(self.law.roles)} of {type(self.law).__name__}; missing {missing}, "
                             f"unknown {extra}")
        self.law.validate(dict(self.values))

    def with_values(self, **values) -> "Shoe":
        """A copy with some parameter values replaced (validated)."""
        return dataclasses.replace(self, values={**self.values, **{k: float(v) for k, v in values.items()}})

    def force(self, x, v):
        """Force of the shoe [N] at compression ``x`` [m] and rate ``v`` [m/s]."""
        return self.law.force(x, v, **self.values)


#: Target id of the midsole hardness [Asker C] of the hard / soft shoe (Wright et al. 1998, 2.3).
HARDNESS_ID = "wright98.shoe.hardness"


def _wright(name: str) -> Shoe:
    hard, soft = scorecard.published(HARDNESS_ID)
    hardness = f"EVA {hard if name == 'hard' else soft:g} Asker C"
    return Shoe(f"wright-{name}", f"Wright {name} ({hardness})", WrightContact(),
                WrightContact.shoe(name, f=1.0),
                "Wright et al. 1998 Table 2; f = 1: the parameters describe the pendulum test itself",
                stiffness=("a",), damping=("c",))


def _ln(name: str) -> Shoe:
    values = {"A_c": 1.0, "a": 1.0e6, "b": LN_SHOES[name]["b"], "c": 2.0e4, "d": LN_SHOES[name]["d"],
              "e": 1.0}
    return Shoe(f"ln-{name}", f"Liu-Nigg {name}", LiuNiggContact(), values,
                "Liu & Nigg 2000 / Nigg & Liu 1999 with A_c = 1 (the pendulum's own contact area; "
                "A_c = 2 in running)", stiffness=("a",), damping=("c",))


#: The shoes of the chapter, by key: Wright et al.'s Table 2 and Liu &
#: Nigg's shoe laws, each at the pendulum's own contact area.
SHOES: dict[str, Shoe] = {s.key: s for s in (_wright("hard"), _wright("soft"), _ln("hard"), _ln("soft"))}


def shoe(key: str) -> Shoe:
    """The shoe ``key`` of :data:`SHOES`.

    Keys: ``"wright-hard"``, ``"wright-soft"``, ``"ln-hard"``, ``"ln-soft"``.
    """
    try:
        return SHOES[key]
    except KeyError:
        raise KeyError(f"no shoe {key!r}; shoes are {sorted(SHOES)}") from None


def _as_shoe(s) -> Shoe:
    return shoe(s) if isinstance(s, str) else s


# ---------------------------------------------------------------------------
# the pendulum impact test
# ---------------------------------------------------------------------------


def pendulum_model(s, *, mass: float = PENDULUM_MASS, velocity: float = PENDULUM_VELOCITY) -> MSDModel:
    """One-body model of a pendulum impact test on shoe ``s``.

    :func:`runimpact.models.mass_on_contact` with the shoe's law and values,
    without gravity (the pendulum swings horizontally at impact).

    Parameters
    ----------
    s : Shoe or str
        The shoe (its law and values); a key of :data:`SHOES`.
    mass : float
        Pendulum mass, m [kg], > 0.
    velocity : float
        Velocity at first contact, v0 [m/s], > 0.

    Returns
    -------
    MSDModel
        Parameters ``m`` [kg], ``v0`` [m/s] and the law's roles; no gravity.
    """
    s = _as_shoe(s)
    law = s.law
    return mass_on_contact(
        law, {law.param(r): s.values[r] for r in law.roles}, mass=mass, velocity=velocity,
        gravity=False, name=f"pendulum-{type(law).__name__}",
        title=f"Pendulum impact test: {s.label}", label="pendulum bob",
        citation="aerts1993; wright1998", source=s.source,
        sketch="""
            support |=|=[ shoe ]<-- ( m ) v0      (horizontal; x = shoe deformation)
        """,
        notes=("Horizontal pendulum: gravity does not act along the line of impact.",))


@dataclass(frozen=True)
class PendulumTest:
    """A simulated pendulum impact test, first contact to separation.

    Attributes
    ----------
    label : str
        The shoe.
    mass : float
        Pendulum mass, m [kg].
    velocity : float
        Velocity at first contact, v0 [m/s].
    t : numpy.ndarray
        Time from first contact [s]; the last sample is the separation.
    x : numpy.ndarray
        Deformation of the shoe (the bob's displacement) [m].
    v : numpy.ndarray
        Deformation rate (the bob's velocity toward the support) [m/s].
    force : numpy.ndarray
        Contact force [N].
    """

    label: str
    mass: float
    velocity: float
    t: np.ndarray
    x: np.ndarray
    v: np.ndarray
    force: np.ndarray

    @property
    def i_peak(self) -> int:
        return int(np.argmax(self.force))

    @property
    def peak_force(self) -> float:
        """Largest force, F_max [N]."""
        return float(self.force[self.i_peak])

    @property
    def time_of_peak(self) -> float:
        """Time of the largest force [s]."""
        return float(self.t[self.i_peak])

    @property
    def deformation_at_peak(self) -> float:
        """Deformation at the largest force [m]."""
        return float(self.x[self.i_peak])

    @property
    def max_deformation(self) -> float:
        """Largest deformation, x_max [m]."""
        return float(np.max(self.x))

    @property
    def separation_deformation(self) -> float:
        """Deformation when the force returns to zero [m] (> 0 when damping clips the force)."""
        return float(self.x[-1])

    @property
    def contact_time(self) -> float:
        """First contact to separation [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def rebound_velocity(self) -> float:
        """Bob velocity away from the support at separation [m/s]."""
        return float(-self.v[-1])

    @property
    def restitution(self) -> float:
        """Coefficient of restitution, v_sep / v0 [-]."""
        return self.rebound_velocity / self.velocity

    @property
    def energy_in(self) -> float:
        """Kinetic energy at first contact, m v0^2 / 2 [J]."""
        return 0.5 * self.mass * self.velocity ** 2

    @property
    def energy_returned(self) -> float:
        """Kinetic energy at separation, m v_sep^2 / 2 [J]."""
        return 0.5 * self.mass * float(self.v[-1]) ** 2

    @property
    def energy_dissipated(self) -> float:
        """Energy absorbed by the shoe, the loop area \\int F v dt [J] (trapezoidal rule)."""
        return float(np.trapezoid(self.force * self.v, self.t))

    @property
    def energy_balance(self) -> float:
        """E_in - E_ret - E_diss [J]: zero to the integration and quadrature error."""
        return self.energy_in - self.energy_returned - self.energy_dissipated

    @property
    def returned_fraction(self) -> float:
        """E_ret / E_in [-]."""
        return self.energy_returned / self.energy_in

    def loading(self):
        """``(x, F)`` of the loading branch (first contact to the largest deformation)."""
        i = int(np.argmax(self.x))
        return self.x[: i + 1], self.force[: i + 1]

    def unloading(self):
        """``(x, F)`` of the unloading branch (largest deformation to separation)."""
        i = int(np.argmax(self.x))
        return self.x[i:], self.force[i:]

    def summary(self) -> dict:
        """Key numbers (SI units) of the test."""
        return {"peak_force": self.peak_force, "time_of_peak": self.time_of_peak,
                "deformation_at_peak": self.deformation_at_peak,
                "max_deformation": self.max_deformation,
                "separation_deformation": self.separation_deformation,
                "contact_time": self.contact_time, "energy_in": self.energy_in,
                "energy_returned": self.energy_returned, "energy_dissipated": self.energy_dissipated,
                "returned_fraction": self.returned_fraction, "restitution": self.restitution,
                "energy_balance": self.energy_balance}


def pendulum_test(s, *, mass: float = PENDULUM_MASS, velocity: float = PENDULUM_VELOCITY,
                  dt: float = DT, t_end: float = T_END, rtol: float = 1e-8, atol: float = 1e-10,
                  **values) -> PendulumTest:
    """Simulate the pendulum impact test of shoe ``s`` until the rebound.

    Parameters
    ----------
    s : Shoe or str
        The shoe; a key of :data:`SHOES`.
    mass : float
        Pendulum mass, m [kg].
    velocity : float
        Velocity at first contact, v0 [m/s].
    dt : float
        Output interval [s].
    t_end : float
        Longest simulated contact [s].
    rtol, atol : float
        Integrator tolerances (as :func:`runimpact.simulate`).
    **values : float
        Shoe parameter overrides (roles of the law, SI units).

    Returns
    -------
    PendulumTest

    Raises
    ------
    RuntimeError
        If the pendulum has not separated from the shoe by ``t_end``.
    """
    s = _as_shoe(s)
    if values:
        s = s.with_values(**values)
    m = pendulum_model(s, mass=mass, velocity=velocity)
    r = simulate(m, t_end, dt=dt, rtol=rtol, atol=atol)
    if r.status != 1:
        raise RuntimeError(f"pendulum test of {s.label!r} (m = {mass} kg, v0 = {velocity} m/s): no "
                           f"separation within t_end = {t_end} s")
    return PendulumTest(s.label, float(mass), float(velocity), r.t, r.displacement("m1"),
                        r.velocity("m1"), r.grf)


def pendulum_tests(keys: Sequence[str] = tuple(SHOES), **kwargs) -> dict[str, PendulumTest]:
    """Pendulum tests of several shoes: key -> :class:`PendulumTest`."""
    return {k: pendulum_test(k, **kwargs) for k in keys}


def _first_crossing(x, f, level):
    """Deformation where the loading branch ``f`` first reaches ``level`` (interpolated)."""
    j = int(np.argmax(f >= level))
    if j == 0:
        return float(x[0])
    return float(np.interp(level, f[j - 1: j + 1], x[j - 1: j + 1]))


#: Slope definitions of :func:`impact_slopes`.
SLOPE_DEFINITIONS = {
    "chord": "chord of the loading branch from 20 % to 80 % of the peak force",
    "secant": "peak force / deformation at the peak force",
    "energy": "linear spring storing the impact energy at the peak force, F_max^2 / (2 E_in)",
}


def impact_slopes(test: PendulumTest) -> dict[str, float]:
    """Force--deformation slopes of a pendulum test [N/m] (:data:`SLOPE_DEFINITIONS`).

    Parameters
    ----------
    test : PendulumTest

    Returns
    -------
    dict
        ``{"chord", "secant", "energy"}`` [N/m].
    """
    i = test.i_peak
    x, f = test.x[: i + 1], test.force[: i + 1]
    fp = test.peak_force
    x20, x80 = _first_crossing(x, f, 0.2 * fp), _first_crossing(x, f, 0.8 * fp)
    return {"chord": 0.6 * fp / (x80 - x20), "secant": fp / test.deformation_at_peak,
            "energy": fp ** 2 / (2.0 * test.energy_in)}


# ---------------------------------------------------------------------------
# identification
# ---------------------------------------------------------------------------


#: Laws that :func:`fit_law` can fit: base shoe (fixed roles and starting
#: values) and bounds of the free parameters (SI units; ``log10_X`` is the
#: decimal logarithm of role X).
LAW_FITS: dict[str, dict] = {
    "liu-nigg": {
        "shoe": Shoe("fit-ln", "Liu-Nigg law (A_c = 1, e = 1)", LiuNiggContact(),
                     {"A_c": 1.0, "a": 1e6, "b": 1.5, "c": 1e4, "d": 0.7, "e": 1.0},
                     "fitted", ("a",), ("c",)),
        "free": {"log10_a": (4.0, 9.0), "b": (1.0, 3.0), "c": (0.0, 1.0e5), "d": (0.2, 1.6)},
    },
    "klute-berge": {
        "shoe": Shoe("fit-kb", "signed-power law a x^b + c x^d sgn(v)|v|^e", KluteBergeContact(),
                     {"a": 1e6, "b": 1.5, "c": 1e4, "d": 0.7, "e": 1.0}, "fitted", ("a",), ("c",)),
        "free": {"log10_a": (4.0, 9.0), "b": (1.0, 3.0), "log10_c": (2.0, 6.0), "d": (0.2, 1.6),
                 "e": (0.3, 3.0)},
    },
    "hunt-crossley": {
        "shoe": Shoe("fit-hc", "Hunt-Crossley law", HuntCrossleyContact(),
                     {"k": 1e7, "n": 1.5, "alpha": 0.5}, "fitted", ("k",), ("alpha",)),
        "free": {"log10_k": (4.0, 10.0), "n": (1.0, 3.0), "alpha": (0.0, 3.0)},
    },
    "linear": {
        "shoe": Shoe("fit-lin", "linear spring-damper", LinearContact(), {"k": 1e5, "c": 100.0},
                     "fitted", ("k",), ("c",)),
        "free": {"log10_k": (3.0, 7.0), "c": (0.0, 3000.0)},
    },
}


def _natural(free_values: Mapping[str, float]) -> dict[str, float]:
    """Free parameters (``log10_X`` or ``X``) -> law roles."""
    out = {}
    for k, v in free_values.items():
        out[k[6:] if k.startswith("log10_") else k] = 10.0 ** v if k.startswith("log10_") else v
    return out


def _transform(values):
    return {(k[6:] if k.startswith("log10_") else k): (10.0 ** np.asarray(v) if k.startswith("log10_")
                                                       else np.asarray(v))
            for k, v in values.items()}


@dataclass
class LawFit:
    """One least-squares fit of a law to a force curve.

    Attributes
    ----------
    law : str
        Key of :data:`LAW_FITS`.
    params : dict
        Fitted free parameters, role -> value [SI units] (not logarithms).
    free : dict
        Free parameters as searched (``log10_X`` or ``X``) -> value.
    start : dict
        Starting point, as ``free``.
    rmse : float
        RMS force difference from the target over the target's samples [N].
    shoe : Shoe
        The fitted shoe (fixed and fitted values).
    result : runimpact.fit.FitResult
        The full result.
    """

    law: str
    params: dict
    free: dict
    start: dict
    rmse: float
    shoe: Shoe
    result: FitResult = field(repr=False)

    def test(self, **kwargs) -> PendulumTest:
        """The fitted shoe's pendulum test (same conditions as the target by default)."""
        return pendulum_test(self.shoe, **kwargs)


def _law_fit(law: str):
    try:
        return LAW_FITS[law]
    except KeyError:
        raise KeyError(f"no law {law!r} to fit; laws are {sorted(LAW_FITS)}") from None


def fit_law(target, law: str = "liu-nigg", *, x0: Mapping[str, float] | None = None,
            fixed: Mapping[str, float] | None = None, free: Mapping[str, tuple] | None = None,
            t=None, f=None, mass: float | None = None, velocity: float | None = None,
            dt: float = 1e-4, max_nfev: int = 200) -> LawFit:
    """Fit a contact law to a pendulum test's force curve by least squares.

    The pendulum (mass, velocity) is known, so the force history F(t)
    determines the force--deformation loop (``x`` follows by integrating
    ``m x'' = -F`` twice); the fit minimises the RMS difference of the
    simulated and target forces on the target's time samples
    (:func:`runimpact.fit.fit_grf`, ``method="least_squares"``: a local,
    bound-constrained trust-region search from ``x0``).

    Parameters
    ----------
    target : PendulumTest or None
        Curve to fit; its mass and velocity are the test's.  ``None``: give
        ``t``, ``f``, ``mass`` and ``velocity``.
    law : str
        Key of :data:`LAW_FITS`.
    x0 : mapping, optional
        Start, free parameter -> value (``log10_X`` for logarithmic ones);
        default the middle of the bounds.
    fixed : mapping, optional
        Roles held at given values [SI units] (removed from the free set).
    free : mapping, optional
        Bounds replacing those of :data:`LAW_FITS`.
    t, f : array_like, optional
        Target samples, time [s] from first contact and force [N] (default
        the target test's samples every ``dt``).
    mass, velocity : float, optional
        Pendulum mass [kg] and velocity [m/s] (default the target's).
    dt : float
        Output interval of the fit's simulations [s] (the model curve is
        interpolated linearly from this grid).
    max_nfev : int
        Largest number of least-squares iterations.

    Returns
    -------
    LawFit
    """
    spec = _law_fit(law)
    base = spec["shoe"]
    fixed = dict(fixed or {})
    bounds = dict(free if free is not None else spec["free"])
    for role in fixed:
        for name in (role, f"log10_{role}"):
            bounds.pop(name, None)
    if not bounds:
        raise ValueError("fit_law: no free parameter left (all fixed)")
    if target is not None:
        mass = target.mass if mass is None else mass
        velocity = target.velocity if velocity is None else velocity
        if t is None:
            step = max(1, int(round(dt / float(np.median(np.diff(target.t))))))
            t, f = target.t[::step], target.force[::step]
    if t is None or f is None or mass is None or velocity is None:
        raise ValueError("fit_law: give a target test, or t, f, mass and velocity")
    s = base.with_values(**fixed)
    model = pendulum_model(s, mass=mass, velocity=velocity)
    if x0 is None:
        x0 = {k: 0.5 * (lo + hi) for k, (lo, hi) in bounds.items()}
    x0 = {k: float(x0[k]) for k in bounds}
    t = np.asarray(t, dtype=float)
    res = fit_grf(model, t, f, bounds, method="least_squares", x0=x0, transform=_transform,
                  dt=dt, t_end=float(t[-1]) + 0.05, polish_max_nfev=max_nfev)
    params = _natural(res.params)
    return LawFit(law, params, dict(res.params), x0, float(res.rmse), s.with_values(**params), res)


def _starts(bounds: Mapping[str, tuple], n: int, seed: int) -> list[dict]:
    """``n`` Latin-hypercube starting points inside the middle 90 % of the bounds."""
    u = qmc.LatinHypercube(d=len(bounds), seed=seed).random(n)
    u = 0.05 + 0.9 * u
    return [{k: lo + (hi - lo) * ui for (k, (lo, hi)), ui in zip(bounds.items(), row)} for row in u]


def multistart_fits(target, law: str = "liu-nigg", *, n_starts: int = 6, seed: int = 0,
                    **kwargs) -> list[LawFit]:
    """Fits of ``law`` to ``target`` from ``n_starts`` Latin-hypercube starting points.

    Parameters
    ----------
    target : PendulumTest
    law : str
        Key of :data:`LAW_FITS`.
    n_starts : int
        Number of starting points.
    seed : int
        Seed of the starting points.
    **kwargs
        Passed to :func:`fit_law`.

    Returns
    -------
    list of LawFit
        In the order of the starting points.
    """
    bounds = dict(kwargs.pop("free", None) or _law_fit(law)["free"])
    return [fit_law(target, law, x0=x0, free=bounds, **kwargs) for x0 in _starts(bounds, n_starts, seed)]


def profile_fits(target, law: str, role: str, values: Sequence[float], **kwargs) -> list[LawFit]:
    """Profile of the fit: ``role`` held at each of ``values``, the others fitted.

    A flat profile (RMS error nearly constant over a wide range of the
    fixed parameter, the other parameters compensating) means that the
    curve does not determine the parameter: different parameter sets, the
    same curve.

    Parameters
    ----------
    target : PendulumTest
    law : str
        Key of :data:`LAW_FITS`.
    role : str
        Law role held fixed (e.g. ``"b"``).
    values : sequence of float
        Its values [SI units].
    **kwargs
        Passed to :func:`fit_law` (e.g. ``x0``, which may include ``role``).

    Returns
    -------
    list of LawFit
    """
    x0 = kwargs.pop("x0", None)
    out = []
    for val in values:
        start = None if x0 is None else {k: v for k, v in x0.items() if k not in (role, f"log10_{role}")}
        out.append(fit_law(target, law, x0=start, fixed={role: float(val)}, **kwargs))
    return out


def noisy_fits(target: PendulumTest, law: str = "liu-nigg", *, n: int = 8, noise: float = 0.02,
               n_points: int = 20, seed: int = 0, **kwargs) -> list[LawFit]:
    """Fits to ``n`` noisy, sparse copies of a curve (as digitised from a figure).

    Each copy samples the target's force at ``n_points`` instants equally
    spaced over the contact (first contact excluded) and adds independent
    Gaussian errors of standard deviation ``noise * F_max``.

    Parameters
    ----------
    target : PendulumTest
    law : str
        Key of :data:`LAW_FITS`.
    n : int
        Number of noisy copies.
    noise : float
        Standard deviation of the errors as a fraction of the peak force [-].
    n_points : int
        Samples per copy.
    seed : int
        Seed of the errors.
    **kwargs
        Passed to :func:`fit_law`.

    Returns
    -------
    list of LawFit
        Their ``rmse`` is measured against the noisy samples.
    """
    rng = np.random.default_rng(seed)
    t = np.linspace(target.t[0], target.t[-1], n_points + 1)[1:]
    f0 = np.interp(t, target.t, target.force)
    out = []
    for _ in range(n):
        f = f0 + noise * target.peak_force * rng.standard_normal(t.size)
        out.append(fit_law(None, law, t=t, f=f, mass=target.mass, velocity=target.velocity, **kwargs))
    return out


def spread(fits: Sequence[LawFit]) -> dict[str, tuple[float, float]]:
    """Smallest and largest fitted value of every parameter (and of ``rmse``) over ``fits``."""
    out = {}
    for k in fits[0].params:
        vals = [ft.params[k] for ft in fits]
        out[k] = (min(vals), max(vals))
    out["rmse"] = (min(ft.rmse for ft in fits), max(ft.rmse for ft in fits))
    return out


# ---------------------------------------------------------------------------
# sensitivity functions
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Sensitivity:
    """Sensitivity functions of a pendulum test's force to the shoe parameters.

    Attributes
    ----------
    t : numpy.ndarray
        Time from first contact [s], up to the nominal separation.
    force : numpy.ndarray
        Nominal force [N].
    names : tuple of str
        Parameters (law roles).
    values : tuple of float
        Their nominal values [SI units].
    S : numpy.ndarray, shape (len(t), len(names))
        Normalised sensitivities ``p dF/dp`` [N]: the change of the force
        per relative change of the parameter (central differences).
    """

    t: np.ndarray
    force: np.ndarray
    names: tuple
    values: tuple
    S: np.ndarray

    def correlation(self) -> np.ndarray:
        """Cosines between the sensitivity functions [-] (|value| near 1: the
        two parameters change the curve alike and can compensate each other)."""
        norms = np.linalg.norm(self.S, axis=0)
        return (self.S.T @ self.S) / np.outer(norms, norms)

    def condition_number(self) -> float:
        """Ratio of the largest to the smallest singular value of ``S`` [-]."""
        sv = np.linalg.svd(self.S, compute_uv=False)
        return float(sv[0] / sv[-1])

    def rms(self) -> dict[str, float]:
        """RMS over time of each sensitivity function [N]."""
        return {n: float(np.sqrt(np.mean(self.S[:, i] ** 2))) for i, n in enumerate(self.names)}


def sensitivity(s, names: Sequence[str] | None = None, *, rel_step: float = 1e-4,
                mass: float = PENDULUM_MASS, velocity: float = PENDULUM_VELOCITY,
                dt: float = 2e-5, t_end: float = T_END) -> Sensitivity:
    """Normalised sensitivity functions ``p dF(t)/dp`` of a pendulum test.

    All perturbed runs are one :func:`runimpact.sweep` (two per parameter:
    ``p (1 +- rel_step)``); after a run's separation its force is 0.

    Parameters
    ----------
    s : Shoe or str
        The shoe.
    names : sequence of str, optional
        Law roles (default all roles of the law with a non-zero value
        other than the area factors ``f``, ``A_c``, which only scale the
        force with ``a`` and ``c``).
    rel_step : float
        Relative perturbation [-].
    mass, velocity : float
        Pendulum mass [kg] and velocity at first contact [m/s].
    dt : float
        Output interval [s].
    t_end : float
        Longest contact [s].

    Returns
    -------
    Sensitivity
    """
    s = _as_shoe(s)
    if names is None:
        names = [r for r in s.law.roles if r not in ("f", "A_c") and s.values[r] != 0]
    names = list(names)
    for n in names:
        if n not in s.values:
            raise ValueError(f"sensitivity: {n!r} is not a parameter of {s.label!r} "
                             f"(roles {list(s.law.roles)})")
        if s.values[n] == 0:
            raise ValueError(f"sensitivity: parameter {n!r} is 0; a relative sensitivity needs "
                             f"a non-zero value")
    if not (0 < rel_step < 0.1):
        raise ValueError(f"sensitivity: rel_step must be in (0, 0.1), got {rel_step!r}")
    model = pendulum_model(s, mass=mass, velocity=velocity)
    runs = 1 + 2 * len(names)
    arrays = {n: np.full(runs, float(s.values[n])) for n in names}
    for i, n in enumerate(names):
        arrays[n][1 + 2 * i] *= 1 + rel_step
        arrays[n][2 + 2 * i] *= 1 - rel_step
    sw = sweep(model, arrays, t_end, dt=dt)
    if np.any(sw.status != 1):
        raise RuntimeError("sensitivity: a run did not separate within t_end")
    g = np.nan_to_num(sw.grf, nan=0.0)
    k = int(sw.n_valid[0])
    S = np.empty((k, len(names)))
    for i in range(len(names)):
        S[:, i] = (g[1 + 2 * i, :k] - g[2 + 2 * i, :k]) / (2 * rel_step)
    return Sensitivity(sw.t[:k], g[0, :k], tuple(names), tuple(float(s.values[n]) for n in names), S)


# ---------------------------------------------------------------------------
# conversions between laws
# ---------------------------------------------------------------------------


def compression_at_load(s, load: float) -> float:
    """Static compression [m] at which shoe ``s`` carries ``load`` [N] (v = 0).

    Parameters
    ----------
    s : Shoe or str
    load : float
        Force [N], > 0.

    Returns
    -------
    float
        x with F(x, 0) = load [m].
    """
    s = _as_shoe(s)
    if not (math.isfinite(load) and load > 0):
        raise ValueError(f"compression_at_load: parameter 'load' must be > 0 [N], got {load!r}")

    def g(logx):
        return float(s.force(10.0 ** logx, 0.0)) - load

    lo, hi = -9.0, 0.0
    if g(hi) < 0:
        raise ValueError(f"compression_at_load: {s.label!r} does not reach {load} N below 1 m")
    return 10.0 ** optimize.brentq(g, lo, hi, xtol=1e-12)


def stiffness_at_load(s, load: float) -> dict[str, float]:
    """What linear spring a shoe "is" at a static load.

    Parameters
    ----------
    s, load
        As in :func:`compression_at_load`.

    Returns
    -------
    dict
        ``x`` [m] the compression at that load; ``tangent`` dF/dx [N/m]
        (:func:`runimpact.contact.linearised_stiffness`, v = 0); ``secant``
        F/x [N/m] (:func:`runimpact.contact.secant_stiffness`).
    """
    s = _as_shoe(s)
    x = compression_at_load(s, load)
    return {"x": x, "tangent": float(linearised_stiffness(s.law, x, 0.0, **s.values)),
            "secant": float(secant_stiffness(s.law, x, **s.values))}


# ---------------------------------------------------------------------------
# Miller & Hamill's heel element
# ---------------------------------------------------------------------------

def mh_slopes() -> dict[str, float]:
    """Heel-element impact-test force--deformation slopes of Miller & Hamill [N/m].

    Miller & Hamill (2009, section 2.6), softer / normal / harder: target
    ``mh09.shoe.slopes`` read from the targets file
    (:func:`runimpact.book.scorecard.published`, printed in kN/m).

    Returns
    -------
    dict
        ``"softer"``, ``"normal"``, ``"harder"`` -> slope [N/m].
    """
    values = scorecard.published("mh09.shoe.slopes", si=True)
    return dict(zip(("softer", "normal", "harder"), (float(v) for v in values)))

#: Conditions assumed for Miller & Hamill's heel-element impact test.  The
#: paper does not state them: it says the slopes "approximate the 'soft' and
#: 'hard' force-deformation slopes from impact tests of commercial running
#: shoes (Aerts and de Clercq 1993)", so the test is taken to be that
#: pendulum impact (mass [kg], velocity [m/s]).
HEEL_TEST = {"mass": PENDULUM_MASS, "velocity": PENDULUM_VELOCITY}


def heel_element(d1: float, d2: float, c: float) -> Shoe:
    """Miller & Hamill's heel element: the Anderson--Pandy law with given values.

    Parameters
    ----------
    d1 : float
        Force scale [N].
    d2 : float
        Exponential rate [1/m].
    c : float
        Damping per unit elastic force [s/m].

    Returns
    -------
    Shoe
    """
    return Shoe("mh-heel", f"heel element (d1 = {d1:.4g} N, d2 = {d2:g} 1/m, c = {c:g} s/m)",
                AndersonPandyContact(), {"d1": float(d1), "d2": float(d2), "c": float(c)},
                "identified (Miller & Hamill 2009 give no element parameters)",
                stiffness=("d1",), damping=("c",))


def minimum_chord_slope(d2: float, energy: float) -> float:
    """Smallest 20--80 % chord slope an undamped exponential element can have [N/m].

    For ``d1 -> 0`` the element's force is ``F ~ d1 exp(d2 x)`` over the
    whole loading, so ``x_80 - x_20 = ln(4)/d2`` and the stored energy is
    ``E = F_max / d2``: the chord slope tends to
    ``0.6 F_max d2 / ln 4 = 0.6 E d2^2 / ln 4``.  (Damping lowers it.)

    Parameters
    ----------
    d2 : float
        Exponential rate [1/m], > 0.
    energy : float
        Impact energy, m v0^2/2 [J], > 0.

    Returns
    -------
    float
        Slope [N/m].
    """
    if not (d2 > 0 and energy > 0):
        raise ValueError(f"minimum_chord_slope: d2 and energy must be > 0, got {d2!r}, {energy!r}")
    return 0.6 * energy * d2 ** 2 / math.log(4.0)


@dataclass(frozen=True)
class HeelIdentification:
    """A heel-element parameter set giving a target slope under :data:`HEEL_TEST`.

    Attributes
    ----------
    target : float
        Target slope [N/m].
    definition : str
        Slope definition (key of :data:`SLOPE_DEFINITIONS`).
    shoe : Shoe
        The identified element (d1 solved; d2 and c chosen).
    test : PendulumTest
        Its impact test.
    slope : float
        Its slope by ``definition`` [N/m] (equal to ``target`` to the solver
        tolerance).
    """

    target: float
    definition: str
    shoe: Shoe
    test: PendulumTest
    slope: float

    @property
    def d1(self) -> float:
        return float(self.shoe.values["d1"])


def identify_heel_element(slope: float, d2: float, c: float, *, definition: str = "chord",
                          mass: float = HEEL_TEST["mass"], velocity: float = HEEL_TEST["velocity"],
                          dt: float = 2e-5) -> HeelIdentification:
    """Solve the force scale d1 that gives a heel element the slope ``slope``.

    This is an identification, not a reproduction: Miller & Hamill (2009)
    give the slopes, not the element's parameters.  The slope is one
    number and the element has three parameters, so ``d2`` and ``c`` are
    chosen and ``d1`` is solved (Brent's method on log10 d1).

    Parameters
    ----------
    slope : float
        Target force--deformation slope [N/m].
    d2 : float
        Exponential rate [1/m].
    c : float
        Damping per unit elastic force [s/m].
    definition : str
        Slope definition, a key of :data:`SLOPE_DEFINITIONS`.
    mass, velocity : float
        Impact test [kg], [m/s] (default :data:`HEEL_TEST`).
    dt : float
        Output interval [s].

    Returns
    -------
    HeelIdentification

    Raises
    ------
    ValueError
        If the slope cannot be reached with this ``d2`` and ``c`` (e.g.
        below :func:`minimum_chord_slope`).
    """
    if definition not in SLOPE_DEFINITIONS:
        raise ValueError(f"definition must be one of {sorted(SLOPE_DEFINITIONS)}, got {definition!r}")

    def run(logd1):
        return pendulum_test(heel_element(10.0 ** logd1, d2, c), mass=mass, velocity=velocity, dt=dt,
                             t_end=2.0)

    def g(logd1):
        return math.log(impact_slopes(run(logd1))[definition] / slope)

    lo, hi = -2.0, 7.0
    g_lo, g_hi = g(lo), g(hi)
    if not g_lo < 0 < g_hi:
        raise ValueError(f"identify_heel_element: a {definition} slope of {slope / 1e3:g} kN/m is "
                         f"not reachable with d2 = {d2:g} 1/m, c = {c:g} s/m (slopes from "
                         f"{slope * math.exp(g_lo) / 1e3:.3g} to {slope * math.exp(g_hi) / 1e3:.3g} "
                         f"kN/m for d1 = 1e-2..1e7 N)")
    logd1 = optimize.brentq(g, lo, hi, xtol=1e-9)
    test = run(logd1)
    return HeelIdentification(float(slope), definition, heel_element(10.0 ** logd1, d2, c), test,
                              impact_slopes(test)[definition])


def heel_identifications(d2_values: Sequence[float] = (30.0, 60.0, 120.0),
                         c_values: Sequence[float] = (0.0, 0.5, 1.0), *,
                         slopes: Mapping[str, float] | None = None,
                         definition: str = "chord") -> list[dict]:
    """Identify the heel element for every slope and every shape (d2, c).

    Parameters
    ----------
    d2_values : sequence of float
        Exponential rates of the element, d2 [1/m].
    c_values : sequence of float
        Damping factors of the element, c [s/m].
    slopes : mapping, optional
        Condition -> target slope [N/m] (default :func:`mh_slopes`).
    definition : str, optional
        Slope definition (:data:`SLOPE_DEFINITIONS`).

    Returns
    -------
    list of dict
        One row per (condition, d2, c): ``condition``, ``target`` [N/m],
        ``d2`` [1/m], ``c`` [s/m], ``d1`` [N] (None if unreachable), and for
        reachable ones ``peak_force`` [N], ``max_deformation`` [m],
        ``returned_fraction`` [-], ``slopes`` (every definition) and the
        :class:`HeelIdentification` as ``identification``.
    """
    slopes = mh_slopes() if slopes is None else slopes
    rows = []
    for (name, target), d2, c in itertools.product(slopes.items(), d2_values, c_values):
        row = {"condition": name, "target": float(target), "d2": float(d2), "c": float(c)}
        try:
            ident = identify_heel_element(target, d2, c, definition=definition)
        except ValueError:
            row.update(d1=None)
        else:
            t = ident.test
            row.update(d1=ident.d1, peak_force=t.peak_force, max_deformation=t.max_deformation,
                       returned_fraction=t.returned_fraction, slopes=impact_slopes(t),
                       identification=ident)
        rows.append(row)
    return rows


# ---------------------------------------------------------------------------
# the damping term: sign and exponents
# ---------------------------------------------------------------------------


def wright_readings(name: str = "hard", **kwargs) -> dict[str, PendulumTest]:
    """Wright et al.'s shoe under the two readings of the sign of v.

    ``"adopted"``: :class:`~runimpact.contact.WrightContact` (v_z the
    element's upward velocity, so the printed c < 0 damps).  ``"literal"``:
    v_z read as the compression rate, ``F = a x^b + c x^d sgn(v)|v|^e``
    with the printed c < 0 (:class:`~runimpact.contact.KluteBergeContact`),
    which lowers the force while the shoe is compressed and raises it while
    it recovers.

    Parameters
    ----------
    name : {"hard", "soft"}
        Table 2 shoe.
    **kwargs
        Passed to :func:`pendulum_test` (mass, velocity, dt).

    Returns
    -------
    dict
        ``{"adopted": PendulumTest, "literal": PendulumTest}``.
    """
    adopted = shoe(f"wright-{name}")
    v = adopted.values
    literal = Shoe(f"wright-{name}-literal", f"Wright {name}, v read as compression rate",
                   KluteBergeContact(), {"a": v["f"] * v["a"], "b": v["b"], "c": v["f"] * v["c"],
                                         "d": v["d"], "e": v["e"]},
                   "Wright et al. 1998 Table 2, literal reading of v_z", ("a",), ("c",))
    return {"adopted": pendulum_test(adopted, **kwargs), "literal": pendulum_test(literal, **kwargs)}


def touchdown_loading_rate(s, interval: float, *, velocity: float = PENDULUM_VELOCITY) -> float:
    """Predicted maximum sampled loading rate of a damping-led onset [N/s].

    Just after first contact ``x ~ v0 t`` and ``v ~ v0``, so a damping term
    ``C x^d v^e`` gives ``F ~ C v0^(d+e) t^d`` (the elastic term
    ``a x^b`` with ``b > d`` is smaller).  The one-sided difference over the
    first output interval ``h`` is then ``C v0^(d+e) h^(d-1)``, which grows
    without bound as ``h -> 0`` when ``d < 1``.

    Parameters
    ----------
    s : Shoe or str
        A Liu--Nigg or Wright shoe.
    interval : float
        Output (sampling) interval h [s].
    velocity : float
        Velocity at first contact, v0 [m/s].

    Returns
    -------
    float
        ``C v0^(d+e) h^(d-1)`` [N/s], with ``C = A_c c`` (Liu--Nigg) or
        ``-f c`` (Wright).
    """
    s = _as_shoe(s)
    v = s.values
    if isinstance(s.law, LiuNiggContact):
        C = v["A_c"] * v["c"]
    elif isinstance(s.law, WrightContact):
        C = -v["f"] * v["c"]
    else:
        raise ValueError(f"touchdown_loading_rate: needs a Liu-Nigg or Wright shoe, got {s.label!r}")
    return C * velocity ** (v["d"] + v["e"]) * interval ** (v["d"] - 1.0)


def loading_rate_vs_interval(s, intervals: Sequence[float] = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6),
                             **values) -> dict[str, np.ndarray]:
    """Loading rates of a pendulum test sampled at several output intervals.

    Parameters
    ----------
    s : Shoe or str
    intervals : sequence of float
        Output intervals [s].
    **values : float
        Shoe parameter overrides (e.g. ``d=1.0``).

    Returns
    -------
    dict
        ``interval`` [s]; ``max`` (maximum instantaneous dF/dt,
        :func:`runimpact.metrics.loading_rate_max` up to the peak force) and
        ``20-80`` (:func:`runimpact.metrics.loading_rate_20_80`) [N/s].
    """
    out = {"interval": np.asarray(intervals, dtype=float), "max": [], "20-80": []}
    for h in intervals:
        test = pendulum_test(s, dt=float(h), **values)
        peak = metrics.Peak(test.time_of_peak, test.peak_force, test.i_peak)
        out["max"].append(metrics.loading_rate_max(test.t, test.force, until=test.time_of_peak))
        out["20-80"].append(metrics.loading_rate_20_80(test.t, test.force, peak=peak))
    out["max"] = np.asarray(out["max"])
    out["20-80"] = np.asarray(out["20-80"])
    return out


# ---------------------------------------------------------------------------
# scorecard
# ---------------------------------------------------------------------------


@reproduces("wright98.pendulum.setup", chapter="shoes")
def pendulum_setup_check() -> Mapping[str, Outcome]:
    """The pendulum impact test of Wright et al. (1998, Fig. 2) with the Table 2 shoes.

    The paper gives the set-up (its Fig. 2 caption: mass, velocity and
    contact area, read by :func:`pendulum_setup`) and Table 2 but no number
    read from the curves of Fig. 2, so the curves cannot be
    compared with the published ones: this is a qualitative check, and its
    status is ``not-yet``, never ``reproduced``.  The value holds what is
    computed: ``[F_max hard (N), x_max hard (mm), F_max soft (N), x_max soft (mm)]``.
    The check also raises if the energy balance of a test fails or a loop
    does not dissipate energy.

    Registered with status ``not-yet``: the study runs, but no comparison
    with published numbers is possible until the curves of Fig. 2 are
    digitised.

    The three set-up values (:data:`PENDULUM_IDS`) are the simulated test's
    inputs, and the shoes' hardness (:data:`HARDNESS_ID`) names them: their
    rows are of kind ``input``, read here, not scored.

    Returns
    -------
    dict
        ``{"wright98.pendulum.setup": Outcome(value, note, status="not-yet")}``.
    """
    tests = {k: pendulum_test(f"wright-{k}") for k in ("hard", "soft")}
    ln = {k: pendulum_test(f"ln-{k}") for k in ("hard", "soft")}
    for k, t in {**tests, **{f"ln-{k}": t for k, t in ln.items()}}.items():
        if abs(t.energy_balance) > 1e-5 * t.energy_in:
            raise RuntimeError(f"pendulum test {k}: energy balance off by {t.energy_balance:.3g} J")
        if not 0 < t.returned_fraction < 1:
            raise RuntimeError(f"pendulum test {k}: returned fraction {t.returned_fraction:.3g}")
    setup = pendulum_setup()
    f_area = wright_area_factor(setup["area"], Ap=setup["area"],
                                w=float(scorecard.published(STRIP_WIDTH_ID)))
    parts = []
    for k, t in tests.items():
        parts.append(f"{k}: F_max {t.peak_force:.0f} N at {1e3 * t.deformation_at_peak:.1f} mm, x_max "
                     f"{1e3 * t.max_deformation:.1f} mm, {100 * t.returned_fraction:.0f} % of "
                     f"{t.energy_in:.2f} J returned, contact {1e3 * t.contact_time:.1f} ms")
    ln_text = "; ".join(f"{k} {t.peak_force:.0f} N, {1e3 * t.max_deformation:.1f} mm"
                        for k, t in ln.items())
    df = [100 * (ln[k].peak_force / tests[k].peak_force - 1) for k in tests]
    dx = [100 * (ln[k].max_deformation / tests[k].max_deformation - 1) for k in tests]
    compare = (f"peak forces {min(df):+.0f} to {max(df):+.0f} % and largest deformations "
               f"{min(dx):+.0f} to {max(dx):+.0f} % relative to Wright's")
    note = ("Value: F_max hard [N] / x_max hard [mm] / F_max soft [N] / x_max soft [mm]. "
            "Qualitative check only: the paper's text gives no number read from Fig. 2, so the simulated curves "
            "cannot be compared with the published ones. Set-up reproduced: one-body horizontal pendulum "
            f"(no gravity), {setup['mass']:g} kg at {setup['velocity']:g} m/s, Table 2 laws with f = 1 (the "
            "parameters describe the pendulum test; eqn (2) as printed would give "
            f"f = {f_area:.2f} for a square element of the pendulum's area), v_z read as the upward "
            "velocity (c < 0 damps). Simulated to separation: " + "; ".join(parts)
            + ". Energy balance holds to < 1e-5 of the impact energy. Liu & Nigg's shoe laws, fitted to "
            f"Aerts & De Clercq's pendulum data (A_c = 1): {ln_text} -- {compare}, so at least one of the "
            "two published fits does not follow the same curves closely. Needs: the curves of Fig. 2 "
            "(or of Aerts & De Clercq 1993) digitised.")
    value = [tests["hard"].peak_force, 1e3 * tests["hard"].max_deformation,
             tests["soft"].peak_force, 1e3 * tests["soft"].max_deformation]
    out = {"wright98.pendulum.setup": Outcome(value, note, status="not-yet")}
    return out


@reproduces("mh09.shoe.slopes", chapter="shoes")
def heel_slopes_check() -> Mapping[str, Outcome]:
    """Miller & Hamill's softer / normal / harder heel slopes (:func:`mh_slopes`).

    The paper gives neither the heel element's parameters nor the impact-test
    conditions nor the slope definition, so the slopes cannot be computed
    from published inputs: the status is ``not-yet``.  The note reports what
    can be computed on the same (assumed) pendulum test -- the slopes of
    Wright's and Liu & Nigg's shoes -- and that the chapter's heel elements
    meet the published slopes by construction (an identification).
    """
    slopes = {name: impact_slopes(pendulum_test(name))["chord"]
              for name in ("wright-soft", "wright-hard", "ln-soft", "ln-hard")}
    listed = ", ".join(f"{k} {v / 1e3:.0f}" for k, v in slopes.items())
    note = ("Miller & Hamill give no heel-element parameters, test conditions or slope definition, so "
            "the published slopes cannot be computed from published inputs. On the Wright et al. pendulum "
            f"test ({PENDULUM_MASS:g} kg at {PENDULUM_VELOCITY:g} m/s) and the 20-80 % chord "
            f"({SLOPE_DEFINITIONS['chord']}), the known shoes give [kN/m]: {listed}. The chapter "
            "identifies Anderson-Pandy heel elements that give "
            + "/".join(f"{v / 1e3:g}" for v in mh_slopes().values())
            + " kN/m by construction; that is an identification, not a reproduction. Needs: the "
            "element parameters of the original.")
    return {"mh09.shoe.slopes": Outcome(None, note, status="not-yet")}
