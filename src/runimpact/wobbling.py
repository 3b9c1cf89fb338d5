"""Wobbling-mass identification of Miller & Hamill (2009, Appendix A).

Miller & Hamill attach a wobbling mass to the HAT, each thigh and each calf
(50, 66 and 46 % of the segment's mass, after Gruber et al. 1998) by two
linear spring--dampers, along and across the segment (A1).  For the thigh
and calf they take a damped natural frequency ``f_DN`` [Hz] and a "damping
rate" ``sigma`` (printed "Hz") from Wakeling & Nigg (2001):

============  ===============  ===============
segment       f_DN long/perp   sigma long/perp
============  ===============  ===============
thigh         16 / 18 Hz       34 / 29
calf          22 / 18 Hz       28 / 23
============  ===============  ===============

and compute the stiffness and damping "from under-damped vibration theory"
(:data:`MH09_VIBRATION`, :data:`MH09_WOBBLING_FRACTIONS`).

Under-damped vibration theory
-----------------------------
A mass m on a spring k and damper c has the poles ``s = -sigma +- i omega_d``
with decay rate ``sigma = zeta omega_n`` [1/s], damped angular frequency
``omega_d = 2 pi f_DN = omega_n sqrt(1 - zeta^2)`` and ``omega_n = 2 pi f_N``.
Hence, in closed form (:func:`damping_ratio`),

.. math:: \\zeta = \\frac{\\sigma}{\\sqrt{\\sigma^2 + (2\\pi f_{DN})^2}}, \\qquad
          f_N = \\frac{f_{DN}}{\\sqrt{1 - \\zeta^2}}, \\qquad
          k = m (2\\pi f_N)^2, \\qquad c = 2 \\zeta \\sqrt{k m}

(the last three are the paper's A3, A5 and A6; ``k = m (omega_d^2 +
sigma^2)`` and ``c = 2 m sigma`` follow).

The paper's iteration
---------------------
The paper prints A2 as ``zeta = sigma / sqrt(sigma^2 + (2 pi f_N)^2)`` --
with the *undamped* ``f_N`` -- and, "by combining Equations (A2) and
(A3)", approximates the damping ratio iteratively (A4, garbled in the
available text).  That system, ``zeta = sigma / sqrt(sigma^2 + (2 pi
f_DN)^2 / (1 - zeta^2))``, has a root of its own: with ``x = zeta^2`` and
``r = (2 pi f_DN / sigma)^2`` it is ``x^2 - (2 + r) x + 1 = 0``
(:func:`damping_ratio_printed`), and the fixed-point iteration from
``zeta = 0`` converges to it (:func:`damping_ratio_iteration`).  It is not
the damping ratio of the theory: a mass with the resulting k and c rings at
``f_DN`` but decays at ``zeta omega_n``, 2--5 % slower than ``sigma``
(:func:`free_vibration` shows it).  Both are computed; the book uses the
closed form, which is what the iteration was meant to approximate.

The unit of sigma
-----------------
The paper prints the damping rates in "Hz".  Two readings:

``"1/s"`` (chosen)
    sigma is the decay rate of the envelope ``exp(-sigma t)`` [1/s], the
    real part of the poles in Formenti's (1999) formula, which A2 copies: A2
    adds ``sigma^2`` to ``(2 pi f)^2`` under one root, so sigma must have the
    unit of an angular frequency, rad/s = 1/s; a rate in Hz would need the
    2 pi that ``f_N`` gets.  It gives zeta = 0.20--0.32: an oscillation
    that loses 1 - exp(-sigma / f_DN) = 72--88 % of its amplitude a cycle,
    as the damped soft-tissue vibrations whose frequencies were measured.
``"Hz"``
    sigma in cycles per second, decay rate ``2 pi sigma``: zeta = 0.79--0.90.
    The amplitude would fall by a factor exp(2 pi sigma / f_DN) of 3 10^3
    to 6 10^5 in one damped period: no oscillation whose frequency could be
    measured.

Masses come from de Leva (1996) (:mod:`runimpact.anthropometry`), as in the
paper: thigh and shank ("calf") mass fractions of the subject's sex.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from . import anthropometry, checks

__all__ = ["MH09_WOBBLING_FRACTIONS", "MH09_VIBRATION", "SIGMA_UNITS", "DIRECTIONS",
           "decay_rate", "damping_ratio", "damping_ratio_printed", "damping_ratio_iteration",
           "natural_frequency", "stiffness", "damping", "Identification", "identify",
           "free_vibration", "segment_mass", "wobbling_mass", "identify_segment"]

#: Wobbling fraction of each segment's mass [-] (Miller & Hamill 2009, Appendix A, after Gruber et al. 1998).
MH09_WOBBLING_FRACTIONS: Mapping[str, float] = {"hat": 0.50, "thigh": 0.66, "calf": 0.46}
#: Damped natural frequency f_DN [Hz] and damping rate sigma (as printed, unit read by ``sigma_unit``)
#: of the thigh and calf wobbling masses, along ("long") and across ("perp") the segment.
MH09_VIBRATION: Mapping[str, Mapping[str, tuple]] = {
    "thigh": {"long": (16.0, 34.0), "perp": (18.0, 29.0)},
    "calf": {"long": (22.0, 28.0), "perp": (18.0, 23.0)},
}
#: The two readings of the printed unit of sigma.
SIGMA_UNITS = ("1/s", "Hz")
#: The two directions of the spring--dampers.
DIRECTIONS = ("long", "perp")
#: de Leva segment of each Miller & Hamill segment.
_LEVA = {"thigh": ("thigh",), "calf": ("shank",),
         "hat": ("head", "trunk", "upper_arm", "upper_arm", "forearm", "forearm", "hand", "hand")}


def decay_rate(sigma, sigma_unit: str = "1/s") -> float:
    """The envelope's decay rate [1/s] of a printed damping rate under one reading of its unit.

    Parameters
    ----------
    sigma : float
        The damping rate as printed, > 0.
    sigma_unit : {"1/s", "Hz"}
        ``"1/s"``: sigma is the decay rate; ``"Hz"``: the decay rate is 2 pi sigma.

    Returns
    -------
    float
        Decay rate [1/s].
    """
    s = checks.positive("sigma", sigma)
    if sigma_unit not in SIGMA_UNITS:
        raise ValueError(f"sigma_unit must be one of {SIGMA_UNITS}, got {sigma_unit!r}")
    return s if sigma_unit == "1/s" else 2 * math.pi * s


def damping_ratio(f_dn, sigma) -> float:
    """Damping ratio from the damped frequency and decay rate, in closed form [-].

    Parameters
    ----------
    f_dn : float
        Damped natural frequency f_DN [Hz], > 0.
    sigma : float
        Decay rate [1/s], > 0.

    Returns
    -------
    float
        ``sigma / sqrt(sigma^2 + (2 pi f_DN)^2)``.
    """
    f = checks.positive("f_dn [Hz]", f_dn)
    s = checks.positive("sigma [1/s]", sigma)
    return s / math.hypot(s, 2 * math.pi * f)


def damping_ratio_printed(f_dn, sigma) -> float:
    """The root of the paper's printed A2--A3 system, in closed form [-].

    ``zeta^2`` is the smaller root of ``x^2 - (2 + r) x + 1 = 0``,
    ``r = (2 pi f_DN / sigma)^2`` (written in the cancellation-free form
    ``2 / (2 + r + sqrt(r (4 + r)))``).

    Parameters
    ----------
    f_dn : float
        Damped natural frequency [Hz], > 0.
    sigma : float
        Decay rate [1/s], > 0.
    """
    f = checks.positive("f_dn [Hz]", f_dn)
    s = checks.positive("sigma [1/s]", sigma)
    r = (2 * math.pi * f / s) ** 2
    return math.sqrt(2.0 / (2.0 + r + math.sqrt(r * (4.0 + r))))


def damping_ratio_iteration(f_dn, sigma, tol: float = 1e-12, max_iter: int = 200) -> tuple[float, int]:
    """The paper's iteration of A2 and A3 from zeta = 0 (fixed point) [-].

    ``zeta <- sigma / sqrt(sigma^2 + (2 pi f_N)^2)`` with
    ``f_N = f_DN / sqrt(1 - zeta^2)``, until two iterates differ by less
    than ``tol``.

    Parameters
    ----------
    f_dn : float
        Damped natural frequency [Hz], > 0.
    sigma : float
        Decay rate [1/s], > 0.
    tol : float, optional
        Convergence tolerance on zeta [-], > 0.
    max_iter : int, optional
        Largest number of iterations, >= 1.

    Returns
    -------
    (zeta, iterations)

    Raises
    ------
    RuntimeError
        If the iteration has not converged after ``max_iter`` steps.
    """
    f = checks.positive("f_dn [Hz]", f_dn)
    s = checks.positive("sigma [1/s]", sigma)
    tol = checks.positive("tol", tol)
    if not isinstance(max_iter, numbers.Integral) or isinstance(max_iter, (bool, np.bool_)) or max_iter < 1:
        raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    z, change = 0.0, math.inf
    for i in range(1, int(max_iter) + 1):
        fn = f / math.sqrt(1.0 - z * z)
        new = s / math.hypot(s, 2 * math.pi * fn)
        change = abs(new - z)
        if change < tol:
            return new, i
        z = new
    raise RuntimeError(f"damping-ratio iteration did not converge in max_iter = {max_iter} steps "
                       f"(f_dn = {f} Hz, sigma = {s} 1/s; last change {change:.3g})")


def natural_frequency(f_dn, zeta) -> float:
    """Undamped natural frequency ``f_N = f_DN / sqrt(1 - zeta^2)`` (A3) [Hz]."""
    f = checks.positive("f_dn [Hz]", f_dn)
    z = checks.nonnegative("zeta", zeta)
    if z >= 1:
        raise ValueError(f"zeta must be < 1 (under-damped), got {zeta!r}")
    return f / math.sqrt(1.0 - z * z)


def stiffness(mass, f_n) -> float:
    """Spring stiffness ``k = m (2 pi f_N)^2`` (A5) [N/m]."""
    return checks.positive("mass [kg]", mass) * (2 * math.pi * checks.positive("f_n [Hz]", f_n)) ** 2


def damping(zeta, k, mass) -> float:
    """Damping coefficient ``c = 2 zeta sqrt(k m)`` (A6) [N s/m]."""
    return 2 * checks.nonnegative("zeta", zeta) * math.sqrt(checks.positive("k [N/m]", k)
                                                             * checks.positive("mass [kg]", mass))


@dataclass(frozen=True)
class Identification:
    """Spring--damper of one wobbling mass in one direction.

    Attributes
    ----------
    mass : float
        Wobbling mass, m [kg].
    f_dn : float
        Damped natural frequency [Hz] (input).
    sigma : float
        Decay rate [1/s] (input, after the unit reading).
    zeta : float
        Damping ratio [-].
    f_n : float
        Undamped natural frequency [Hz].
    k : float
        Stiffness [N/m].
    c : float
        Damping coefficient [N s/m].
    method : str
        ``"closed-form"`` or ``"paper-iteration"``.
    iterations : int
        Iterations of the paper's method (0 for the closed form).
    """

    mass: float
    f_dn: float
    sigma: float
    zeta: float
    f_n: float
    k: float
    c: float
    method: str
    iterations: int = 0


def identify(mass, f_dn, sigma, *, sigma_unit: str = "1/s", method: str = "closed-form") -> Identification:
    """k and c of a wobbling mass from its damped frequency and damping rate (A2--A6).

    Parameters
    ----------
    mass : float
        Wobbling mass, m [kg], > 0.
    f_dn : float
        Damped natural frequency f_DN [Hz], > 0.
    sigma : float
        Damping rate as printed, > 0 (unit by ``sigma_unit``).
    sigma_unit : {"1/s", "Hz"}, optional
        Reading of sigma's unit (:func:`decay_rate`); ``"1/s"`` is the chosen one.
    method : {"closed-form", "paper-iteration"}, optional
        ``"closed-form"``: zeta = sigma / sqrt(sigma^2 + (2 pi f_DN)^2);
        ``"paper-iteration"``: the printed A2--A3 iterated.

    Returns
    -------
    Identification
    """
    m = checks.positive("mass [kg]", mass)
    f = checks.positive("f_dn [Hz]", f_dn)
    s = decay_rate(sigma, sigma_unit)
    if method == "closed-form":
        z, n = damping_ratio(f, s), 0
    elif method == "paper-iteration":
        z, n = damping_ratio_iteration(f, s)
    else:
        raise ValueError(f"method must be 'closed-form' or 'paper-iteration', got {method!r}")
    fn = natural_frequency(f, z)
    k = stiffness(m, fn)
    return Identification(m, f, s, z, fn, k, damping(z, k, m), method, n)


def free_vibration(mass, k, c) -> tuple[float, float]:
    """Damped frequency [Hz] and decay rate [1/s] of ``m x'' + c x' + k x = 0`` (its poles).

    An independent check of an identification: the roots of
    ``m s^2 + c s + k`` by :func:`numpy.roots`.

    Raises
    ------
    ValueError
        If the system is not under-damped (no oscillation).
    """
    m = checks.positive("mass [kg]", mass)
    k = checks.positive("k [N/m]", k)
    c = checks.nonnegative("c [N s/m]", c)
    roots = np.roots([m, c, k])
    if np.all(np.abs(roots.imag) == 0):
        raise ValueError(f"m = {m}, k = {k}, c = {c}: not under-damped (zeta >= 1), no damped frequency")
    r = roots[np.argmax(roots.imag)]
    return float(r.imag / (2 * math.pi)), float(-r.real)


def segment_mass(body_mass, segment: str, sex: str = "male") -> float:
    """Mass of a Miller & Hamill segment from de Leva (1996) [kg].

    Parameters
    ----------
    body_mass : float
        Subject's body mass [kg], > 0.
    segment : {"thigh", "calf", "hat"}
        ``"calf"`` is de Leva's shank; ``"hat"`` is head, trunk and both arms.
    sex : {"male", "female"}
    """
    m = checks.positive("body_mass [kg]", body_mass)
    if segment not in _LEVA:
        raise ValueError(f"segment must be one of {sorted(_LEVA)}, got {segment!r}")
    if sex not in anthropometry.DE_LEVA:
        raise ValueError(f"sex must be one of {sorted(anthropometry.DE_LEVA)}, got {sex!r}")
    table = anthropometry.DE_LEVA[sex]
    return m * sum(table[s].mass for s in _LEVA[segment])


def wobbling_mass(body_mass, segment: str, sex: str = "male") -> float:
    """The wobbling part of a segment, fraction x de Leva mass [kg] (:data:`MH09_WOBBLING_FRACTIONS`)."""
    total = segment_mass(body_mass, segment, sex)      # checks the arguments
    return MH09_WOBBLING_FRACTIONS[segment] * total


def identify_segment(body_mass, segment: str, sex: str = "male", *, sigma_unit: str = "1/s",
                     method: str = "closed-form") -> dict:
    """Both spring--dampers of a thigh or calf wobbling mass (Appendix A's inputs).

    Parameters
    ----------
    body_mass : float
        Subject's body mass [kg], > 0.
    segment : {"thigh", "calf"}
        The paper gives vibration data for these two (the HAT's k, c were
        optimised).
    sex, sigma_unit, method
        As :func:`segment_mass` and :func:`identify`.

    Returns
    -------
    dict
        ``{"long": Identification, "perp": Identification}``.
    """
    if segment not in MH09_VIBRATION:
        raise ValueError(f"segment must be one of {sorted(MH09_VIBRATION)} (the paper optimised the HAT's "
                         f"k and c), got {segment!r}")
    m = wobbling_mass(body_mass, segment, sex)
    return {d: identify(m, *MH09_VIBRATION[segment][d], sigma_unit=sigma_unit, method=method)
            for d in DIRECTIONS}
