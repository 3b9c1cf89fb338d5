"""Planar multibody models: rigid segments joined by pin joints, driven or free.

A :class:`PlanarModel` is a tree of rigid :class:`Segment` s joined by
:class:`Joint` s, with a :class:`Base` (the root segment's motion), optional
:class:`WobblingMass` es attached to segments by spring--dampers and foot
:class:`ContactPoint` s with a vertical and a horizontal law.  Its
equations of motion are derived with Kane's method
(:class:`sympy.physics.mechanics.KanesMethod`) in mass-matrix form

.. math:: M(q, t)\\,\\dot u = f(q, u, t), \\qquad \\dot q = u,

generated and compiled by :func:`runimpact.codegen.compile_mass_matrix_system`
(the mass matrix is solved by a Cholesky factorisation inside the compiled
right-hand side) and integrated by the library's compiled Dormand--Prince
integrator (:func:`simulate`).

Conventions (planar models)
---------------------------
- SI units: lengths [m], masses [kg], moments of inertia [kg m^2], angles
  [rad], forces [N], torques [N m], time [s].
- Axes: ``x`` forward (horizontal), ``z`` **upward**; the ground is
  ``z = 0``.  (The vertical MSD models of :mod:`runimpact.models` count
  displacements downward; a planar model has positions, not displacements.)
  The ground reaction force (GRF) is positive upward (``grf_z``) and forward
  (``grf_x``).
- Angles are counter-clockwise positive, seen with ``x`` to the right and
  ``z`` up (a positive angle turns ``+x`` towards ``+z``).
- Each segment has its own frame.  Its points (centre of mass, joint
  centres, contact points) are declared in that frame, for the *reference
  posture* in which every segment frame is parallel to the ground frame (all
  angles zero): a shank hanging below its knee has its ankle at
  ``(0, -L)``.  A segment frame turned by its absolute angle ``phi`` maps a
  point ``(a, b)`` to ``O + (a cos phi - b sin phi, a sin phi + b cos phi)``.
  The frame's ``z`` axis is the segment's longitudinal axis (used by
  :class:`LinearCoupling`).
- A joint's angle is the child's absolute angle minus the parent's.

Prescribed motion
-----------------
An angle-driven joint (or a base whose angle is driven) follows a
:class:`Spline`: a quintic interpolating spline of time fitted with
``scipy.interpolate.make_interp_spline(k=5)`` -- the quintic splines with
which Allen, King & Yeadon (2012) drive the 12 joints of their triple-jump
model.  Its piecewise-polynomial coefficients travel in the compiled
right-hand side's parameter vector and are evaluated there with their first
and second derivatives; driven angles are *not* coordinates of the model:
they are known functions of time and their derivatives enter the equations
(Kane's method with the prescribed angles as functions of time outside
``q``).  A joint or the base can instead be free; a free joint can carry a
passive :class:`RotationalSpringDamper` and/or an input torque (a
:class:`Spline` of torque [N m]).

Forces
------
- Contact: each :class:`ContactPoint` has a vertical law, any
  :class:`~runimpact.contact.ContactLaw` (e.g. Allen's
  :class:`~runimpact.contact.AllenContact`, Anderson & Pandy's
  :class:`~runimpact.contact.AndersonPandyContact`), of the compression
  ``-z`` and its rate ``-dz/dt``, and optionally a horizontal law:
  :class:`~runimpact.contact.AllenHorizontalContact` of the point's
  horizontal displacement ``s`` from where it touched down (an extra state,
  see :class:`ContactPoint`) or :class:`CoulombFriction`
  (:func:`runimpact.contact.smooth_coulomb`).  The laws' SymPy expressions
  are those of :mod:`runimpact.contact`, used unchanged.
- Wobbling masses: :class:`AllenCoupling` (Allen et al. 2012, after Pain &
  Challis 2001: a cubic spring--damper at each end of the segment, 3 degrees
  of freedom) or :class:`LinearCoupling` (Miller & Hamill 2009: linear
  spring--dampers along and across the segment, 2 degrees of freedom).

Outputs
-------
:func:`simulate` returns a :class:`PlanarResult`: GRF, every contact
point's forces, compression and rate, the whole-body centre of mass (COM)
position, velocity and acceleration, each segment's angle, angular velocity
and acceleration, COM and points, each joint's angle and the force and
moment the parent exerts on the child's subtree (Newton--Euler on the distal
subtree, :meth:`PlanarModel.derive`), wobbling-mass displacements,
excursions and coupling forces, and the mechanical energy.

Sweeps
------
:func:`sweep` runs many parameter sets and initial conditions of one model
in one compiled, parallel loop (the integrator of :func:`simulate`, the
same steps: each run equals :func:`simulate` of its parameters), keeps the
requested outputs on the grid and the largest and smallest value of
others over each run (by default every contact point's compression and
horizontal displacement and every wobbling mass's excursion: what Allen et
al.'s penalties need, :mod:`runimpact.matching`), and reports each run's
status and message (:class:`PlanarSweepResult`); a failed run is never
dropped, and its extremes are NaN.  :meth:`PlanarModel.rigid` fixes every
wobbling mass to its segment (the rigid pin-linked model of the same body).

Parameters
----------
Every number of a model is a named :class:`~runimpact.models.Parameter`
that can be changed without deriving the equations again
(:meth:`PlanarModel.with_params`): segment geometry is named after its
segment (``m_thigh`` [kg], ``I_thigh`` [kg m^2], ``xcom_thigh``,
``zcom_thigh`` [m], ``x_thigh_knee``, ``z_thigh_knee`` [m]), wobbling masses
after themselves (``m_<name>``, ``I_<name>``, ``xcom_<name>``,
``zcom_<name>``), and the parameters of laws, couplings and joint springs
are the names those objects are given (as for the contact laws of
:mod:`runimpact.contact`), with their values in ``PlanarModel.params``.
"""

from __future__ import annotations

import dataclasses
import keyword
import math
from dataclasses import dataclass, field
import warnings
from typing import Mapping

import numba
import numpy as np
import sympy as sm
from scipy.interpolate import PPoly, make_interp_spline
from sympy.physics import mechanics as me

from . import codegen, integrate
from .constants import G
from .contact import AllenHorizontalContact, ContactLaw, smooth_coulomb
from .integrate import PEAK_RESOLUTION, STATUS_MESSAGES, RunStatus
from .models import Parameter

__all__ = [
    "result",
    "Spline",
    "Segment",
    "RotationalSpringDamper",
    "Joint",
    "Base",
    "AllenCoupling",
    "LinearCoupling",
    "WobblingMass",
    "CoulombFriction",
    "ContactPoint",
    "PlanarModel",
    "PlanarEquations",
    "PlanarResult",
    "ContactHistory",
    "SegmentHistory",
    "JointHistory",
    "WobblingHistory",
    "PlanarSimulationError",
    "PlanarSweepResult",
    "simulate",
    "sweep",
]


# ====================================================================== helpers
def _identifier(kind: str, name) -> str:
    if not (isinstance(name, str) and name.isidentifier() and not keyword.iskeyword(name)):
        raise ValueError(f"{kind} name must be a Python identifier (letters, digits, _), got {name!r}")
    return name


def _finite(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _positive(name: str, value) -> float:
    v = _finite(name, value)
    if v <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def _pair(name: str, value) -> tuple[float, float]:
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (x, z) [m], got {value!r}") from None
    return (_finite(f"{name}[0] (x)", a), _finite(f"{name}[1] (z)", b))


# ====================================================================== splines
class Spline:
    """Quintic interpolating spline of time: a prescribed angle [rad] or torque [N m].

    Fitted with ``scipy.interpolate.make_interp_spline(t, values, k=5)``
    (interpolating: the spline passes through every sample) and kept as the
    equivalent piecewise polynomial (``scipy.interpolate.PPoly``), whose
    breakpoints and coefficients are what the compiled right-hand side
    evaluates.

    Parameters
    ----------
    t : array_like (n,)
        Sample times [s], strictly increasing, n >= 6 (a quintic needs six
        samples).  Simulations start at t = 0, so ``t[0] <= 0`` is needed
        for a drive used from the start.
    values : array_like (n,)
        Samples: angle [rad] for a joint drive, torque [N m] for an input.
    name : str, optional
        Used in error messages.

    Attributes
    ----------
    breaks : ndarray (m + 1,)
        Breakpoints [s].
    coefficients : ndarray (m, 6)
        Coefficients of interval ``i``, highest power first, in powers of
        ``t - breaks[i]``.
    t_min, t_max : float
        Time range [s]; evaluating outside it raises ``ValueError``.
    """

    order = codegen.SPLINE_ORDER

    def __init__(self, t, values, name: str | None = None):
        label = f"spline {name!r}" if name else "spline"
        t = np.asarray(t, dtype=float)
        y = np.asarray(values, dtype=float)
        if t.ndim != 1 or y.shape != t.shape:
            raise ValueError(f"{label}: parameters 't' and 'values' must be 1-D arrays of equal "
                             f"length, got shapes {t.shape} and {y.shape}")
        if t.size < self.order:
            raise ValueError(f"{label}: too few knots: a quintic spline needs at least "
                             f"{self.order} samples in 't', got {t.size}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
            raise ValueError(f"{label}: parameters 't' and 'values' must be finite")
        if np.any(np.diff(t) <= 0):
            raise ValueError(f"{label}: parameter 't' must be strictly increasing")
        self.name = name
        self.t_data = t.copy()
        self.values_data = y.copy()
        self._bspline = make_interp_spline(t, y, k=self.order - 1)
        pp = PPoly.from_spline(self._bspline)
        keep = np.flatnonzero(np.diff(pp.x) > 0)
        self.breaks = np.concatenate([pp.x[keep], [pp.x[keep[-1] + 1]]])
        self.coefficients = np.ascontiguousarray(pp.c[:, keep].T)
        self._pp = PPoly(self.coefficients.T.copy(), self.breaks, extrapolate=False)

    @classmethod
    def constant(cls, value: float, t_end: float, name: str | None = None) -> "Spline":
        """A spline equal to ``value`` on ``[0, t_end]`` (a locked joint).

        Parameters
        ----------
        value : float
            Angle [rad] (or torque [N m]).
        t_end : float
            End of the time range [s], > 0.
        """
        t_end = _positive("t_end", t_end)
        return cls(np.linspace(0.0, t_end, cls.order), np.full(cls.order, _finite("value", value)),
                   name=name)

    @property
    def t_min(self) -> float:
        return float(self.breaks[0])

    @property
    def t_max(self) -> float:
        return float(self.breaks[-1])

    def __call__(self, t, nu: int = 0):
        """The spline (``nu = 0``) or its ``nu``-th derivative at times ``t`` [s].

        Raises
        ------
        ValueError
            If any time lies outside ``[t_min, t_max]``.
        """
        ta = np.asarray(t, dtype=float)
        tol = 1e-9 * (self.t_max - self.t_min)
        if np.any(~np.isfinite(ta)) or np.any(ta < self.t_min - tol) or np.any(ta > self.t_max + tol):
            label = f"spline {self.name!r}" if self.name else "spline"
            raise ValueError(f"{label}: parameter 't' outside the spline's time range "
                             f"[{self.t_min:g}, {self.t_max:g}] s: got {t!r}")
        out = self._pp(np.clip(ta, self.t_min, self.t_max), nu)
        return float(out) if np.ndim(out) == 0 else out

    def data(self) -> np.ndarray:
        """Breakpoints then coefficients, as the compiled code reads them."""
        return np.concatenate([self.breaks, self.coefficients.ravel()])

    def __repr__(self):
        return (f"Spline({self.name!r}, {len(self.t_data)} samples, "
                f"[{self.t_min:g}, {self.t_max:g}] s)")


# ===================================================================== segments
@dataclass(frozen=True)
class Segment:
    """A rigid planar segment.

    Parameters
    ----------
    name : str
        Segment name (an identifier), e.g. ``"thigh"``.
    mass : float
        Mass, m [kg], > 0.
    inertia : float
        Moment of inertia about the centre of mass for rotation in the plane,
        I [kg m^2], > 0.
    com : (float, float)
        Centre of mass in the segment frame, (x, z) [m].
    points : mapping, optional
        Point name -> (x, z) [m] in the segment frame: joint centres and
        contact points (``{"knee": (0, -0.42)}``).  ``"origin"`` is
        ``(0, 0)`` and ``"com"`` the centre of mass, always.
    """

    name: str
    mass: float
    inertia: float
    com: tuple = (0.0, 0.0)
    points: Mapping[str, tuple] = field(default_factory=dict)

    def __post_init__(self):
        _identifier("segment", self.name)
        m = _finite(f"segment {self.name!r}: parameter 'mass' [kg]", self.mass)
        if m <= 0:
            raise ValueError(f"segment {self.name!r}: parameter 'mass' must be > 0 [kg], got {self.mass!r}")
        i = _finite(f"segment {self.name!r}: parameter 'inertia' [kg m^2]", self.inertia)
        if i <= 0:
            raise ValueError(f"segment {self.name!r}: parameter 'inertia' must be > 0 [kg m^2], "
                             f"got {self.inertia!r}")
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "inertia", i)
        object.__setattr__(self, "com", _pair(f"segment {self.name!r}: parameter 'com'", self.com))
        pts = {}
        for k, v in dict(self.points).items():
            _identifier(f"segment {self.name!r}: point", k)
            if k in ("origin", "com"):
                raise ValueError(f"segment {self.name!r}: point name {k!r} is reserved")
            pts[k] = _pair(f"segment {self.name!r}: point {k!r}", v)
        object.__setattr__(self, "points", pts)

    @classmethod
    def hanging(cls, name: str, inertial, points: Mapping[str, tuple] | None = None,
                distal: str = "distal") -> "Segment":
        """A segment whose frame origin is its proximal landmark and which hangs along -z.

        Parameters
        ----------
        name : str
            Segment name.
        inertial : runimpact.anthropometry.InertialParameters
            Mass [kg], CM distance from the proximal landmark [m], moment of
            inertia [kg m^2] and length [m] (e.g. from
            :func:`runimpact.anthropometry.segment_parameters`).
        points : mapping, optional
            Further points (x, z) [m] in the segment frame.
        distal : str
            Name of the point at ``(0, -length)`` (the distal landmark).

        Returns
        -------
        Segment
            CM at ``(0, -com)``, ``distal`` at ``(0, -length)``.
        """
        pts = {distal: (0.0, -float(inertial.length)), **dict(points or {})}
        return cls(name, inertial.mass, inertial.inertia, com=(0.0, -float(inertial.com)), points=pts)

    def point(self, name: str) -> tuple[float, float]:
        """Coordinates (x, z) [m] of a named point in the segment frame."""
        if name == "origin":
            return (0.0, 0.0)
        if name == "com":
            return self.com
        if name not in self.points:
            raise ValueError(f"segment {self.name!r} has no point {name!r}; its points are "
                             f"{['origin', 'com', *self.points]}")
        return self.points[name]

    def has_point(self, name: str) -> bool:
        return name in ("origin", "com") or name in self.points


# ======================================================================= joints
@dataclass(frozen=True)
class RotationalSpringDamper:
    """Passive joint torque ``tau = -k (theta - theta0) - c dtheta/dt`` on the child.

    Parameters (names of model parameters)
    --------------------------------------
    k : rotational stiffness [N m/rad], >= 0
    c : rotational damping [N m s/rad], >= 0
    angle0 : rest angle, theta0 [rad]
    """

    k: str
    c: str
    angle0: str

    units = {"k": "N m/rad", "c": "N m s/rad", "angle0": "rad"}
    minimum = {"k": 0.0, "c": 0.0, "angle0": None}

    @property
    def parameters(self) -> dict:
        return {"k": self.k, "c": self.c, "angle0": self.angle0}


@dataclass(frozen=True)
class Joint:
    """A pin joint between a parent and a child segment.

    Parameters
    ----------
    name : str
        Joint name (an identifier); also the name of its angle coordinate
        when it is free.
    parent, child : str
        Segment names.
    parent_point, child_point : str
        The joint centre: a point of the parent and a point of the child
        (they coincide).  Default ``"origin"`` for the child.
    drive : Spline, optional
        Prescribed joint angle [rad] (child minus parent absolute angle) as a
        function of time: an angle-driven joint.  ``None``: a free joint.
    torque : sequence, optional
        Torques on a free joint (on the child; the opposite on the parent):
        :class:`RotationalSpringDamper` (passive) and/or :class:`Spline`
        (input torque [N m] as a function of time).
    """

    name: str
    parent: str
    child: str
    parent_point: str
    child_point: str = "origin"
    drive: Spline | None = None
    torque: tuple = ()

    def __post_init__(self):
        _identifier("joint", self.name)
        if self.drive is not None and not isinstance(self.drive, Spline):
            raise ValueError(f"joint {self.name!r}: parameter 'drive' must be a Spline or None, "
                             f"got {self.drive!r}")
        torque = tuple(self.torque) if isinstance(self.torque, (tuple, list)) else (self.torque,)
        for tq in torque:
            if not isinstance(tq, (RotationalSpringDamper, Spline)):
                raise ValueError(f"joint {self.name!r}: parameter 'torque' takes "
                                 f"RotationalSpringDamper and Spline objects, got {tq!r}")
        if torque and self.drive is not None:
            raise ValueError(f"joint {self.name!r}: an angle-driven joint takes no 'torque' "
                             f"(its torque is an output, JointHistory.moment)")
        object.__setattr__(self, "torque", torque)

    @property
    def driven(self) -> bool:
        return self.drive is not None


@dataclass(frozen=True)
class Base:
    """The root segment's motion.

    Parameters
    ----------
    segment : str
        The root segment (every other segment hangs from it by joints).
    fixed : bool
        ``False`` (default): the root frame's origin moves freely; its
        coordinates ``x``, ``z`` [m] are coordinates of the model.
        ``True``: the origin is pinned at (``x_base``, ``z_base``) [m]
        (parameters, default 0): a pendulum.
    angle : Spline, optional
        Prescribed absolute angle of the root segment [rad] as a function of
        time; ``None`` (default): a free coordinate ``angle`` [rad].
    """

    segment: str
    fixed: bool = False
    angle: Spline | None = None

    def __post_init__(self):
        if self.angle is not None and not isinstance(self.angle, Spline):
            raise ValueError(f"base: parameter 'angle' must be a Spline or None, got {self.angle!r}")


# ============================================================== wobbling masses
@dataclass(frozen=True)
class AllenCoupling:
    """Allen, King & Yeadon (2012) wobbling-mass coupling (after Pain & Challis 2001).

    At each attachment ``i`` (a point of the fixed segment and the point of
    the wobbling mass that coincides with it at rest) a non-linear
    spring--damper acts along the line joining them:

    .. math:: \\mathbf R_i = -\\bigl(k_7 |\\mathbf r_i|^3 + k_8\\,\\tfrac{d|\\mathbf r_i|}{dt}\\bigr)\\,\\hat{\\mathbf r}_i ,

    with ``r_i`` [m] the position of the wobbling mass's attachment point
    from the segment's (the force ``R_i`` acts on the wobbling mass, ``-R_i``
    on the segment).  ``d|r|/dt = r_dot . r_hat`` [m/s].  The stiffness term
    is ``-k7 |r|^2 r`` (no singularity); the damping term
    ``-k8 (r_dot . r) r / |r|^2`` is regularised as
    ``-k8 (r_dot . r) r / (|r|^2 + eps^2)``, so that it vanishes smoothly at
    ``r = 0`` (the rest position, where ``r_hat`` is undefined).

    The wobbling mass has 3 degrees of freedom relative to its segment
    (coordinates ``<name>_dx``, ``<name>_dz`` [m] in the segment frame and
    ``<name>_rot`` [rad]).

    Parameters (names of model parameters)
    --------------------------------------
    k7 : cubic stiffness [N/m^3], >= 0
    k8 : damping [N s/m], >= 0
    eps : regularisation length [m], > 0 (e.g. 1e-6 m)
    attachments : tuple of str
        Points of the fixed segment (default its ``"proximal"`` and
        ``"distal"`` points), "coupled at both ends".
    """

    k7: str
    k8: str
    eps: str = "eps_wobble"
    attachments: tuple = ("proximal", "distal")

    units = {"k7": "N/m^3", "k8": "N s/m", "eps": "m"}
    minimum = {"k7": 0.0, "k8": 0.0, "eps": 0.0}
    strict = {"eps"}
    dof = ("dx", "dz", "rot")

    @property
    def parameters(self) -> dict:
        return {"k7": self.k7, "k8": self.k8, "eps": self.eps}

    @staticmethod
    def coefficients(mass: float, frequency: float, damping_ratio: float,
                     amplitude: float) -> tuple[float, float]:
        """``(k7, k8)`` that give a wobbling mass a frequency and damping ratio at an amplitude.

        The coupling is non-linear, so it has no natural frequency; for a
        translation ``d`` of the wobbling mass along the segment (both ends
        displaced alike, ``|r_i| = d``) its two ends exert ``2 k7 d^3``
        and ``2 k8 d'``: a secant stiffness ``k = 2 k7 d^2`` and a damping
        ``c = 2 k8``.  This returns the coefficients whose secant stiffness
        at ``d = amplitude`` and damping give the linear oscillator
        ``(mass, k, c)`` the frequency and damping ratio asked for:
        ``k = m (2 pi f)^2``, ``k7 = k / (2 d^2)``,
        ``k8 = zeta sqrt(k m)`` (``c = 2 zeta sqrt(k m)``).

        Parameters
        ----------
        mass : float
            Wobbling mass [kg], > 0.
        frequency : float
            Natural frequency of the equivalent linear oscillator [Hz], > 0.
        damping_ratio : float
            Its damping ratio [-], >= 0.
        amplitude : float
            Displacement at which the secant stiffness is matched [m], > 0.

        Returns
        -------
        k7 : float
            Cubic stiffness [N/m^3].
        k8 : float
            Damping [N s/m].
        """
        m = _positive("mass [kg]", mass)
        f = _positive("frequency [Hz]", frequency)
        d = _positive("amplitude [m]", amplitude)
        zeta = _finite("damping_ratio", damping_ratio)
        if zeta < 0:
            raise ValueError(f"damping_ratio must be >= 0, got {damping_ratio!r}")
        k = m * (2.0 * math.pi * f) ** 2
        return k / (2.0 * d * d), zeta * math.sqrt(k * m)


@dataclass(frozen=True)
class LinearCoupling:
    """Miller & Hamill (2009) wobbling-mass coupling: linear, along and across the segment.

    The wobbling mass translates relative to its segment and turns with it;
    two linear spring--dampers at the rest position of its centre of mass
    act along the segment's longitudinal axis (the segment frame's ``z``)
    and across it (``x``):

    .. math:: F_\\parallel = -k_\\parallel d_z - c_\\parallel \\dot d_z, \\qquad
              F_\\perp = -k_\\perp d_x - c_\\perp \\dot d_x ,

    with ``(d_x, d_z)`` [m] the displacement of the wobbling mass from its
    rest position in the segment frame (coordinates ``<name>_dx``,
    ``<name>_dz``) and its rate relative to the segment.  Miller & Hamill
    attach them "at the segment's centre of mass"; the element is a bushing
    whose energy is ``(k_par d_z^2 + k_perp d_x^2)/2``: its force pair is
    completed by the couple that makes it exert no net moment on the
    segment's rotation (the pair is not collinear when ``d`` is not along
    the force).

    Parameters (names of model parameters)
    --------------------------------------
    k_long, c_long : stiffness [N/m] and damping [N s/m] along the segment, >= 0
    k_perp, c_perp : stiffness [N/m] and damping [N s/m] across it, >= 0
    """

    k_long: str
    c_long: str
    k_perp: str
    c_perp: str

    units = {"k_long": "N/m", "c_long": "N s/m", "k_perp": "N/m", "c_perp": "N s/m"}
    minimum = {"k_long": 0.0, "c_long": 0.0, "k_perp": 0.0, "c_perp": 0.0}
    strict = frozenset()
    dof = ("dx", "dz")
    attachments = ()

    @property
    def parameters(self) -> dict:
        return {"k_long": self.k_long, "c_long": self.c_long, "k_perp": self.k_perp,
                "c_perp": self.c_perp}


@dataclass(frozen=True)
class WobblingMass:
    """A soft-tissue (wobbling) mass attached to a segment by a coupling.

    Parameters
    ----------
    name : str
        Name (an identifier); its coordinates are ``<name>_dx``,
        ``<name>_dz`` (and ``<name>_rot``).
    segment : str
        The fixed segment it is attached to.
    mass : float
        Mass, m [kg], > 0 (the segment's ``mass`` is then the fixed part).
    inertia : float
        Moment of inertia about its centre of mass, I [kg m^2], > 0.
    com : (float, float)
        Rest position of its centre of mass in the segment frame [m].
    coupling : AllenCoupling or LinearCoupling
    """

    name: str
    segment: str
    mass: float
    inertia: float
    com: tuple
    coupling: AllenCoupling | LinearCoupling

    def __post_init__(self):
        _identifier("wobbling mass", self.name)
        for attr, unit in (("mass", "kg"), ("inertia", "kg m^2")):
            v = _finite(f"wobbling mass {self.name!r}: parameter {attr!r} [{unit}]", getattr(self, attr))
            if v <= 0:
                raise ValueError(f"wobbling mass {self.name!r}: parameter {attr!r} must be > 0 "
                                 f"[{unit}], got {getattr(self, attr)!r}")
            object.__setattr__(self, attr, v)
        object.__setattr__(self, "com", _pair(f"wobbling mass {self.name!r}: parameter 'com'", self.com))
        if not isinstance(self.coupling, (AllenCoupling, LinearCoupling)):
            raise ValueError(f"wobbling mass {self.name!r}: parameter 'coupling' must be an "
                             f"AllenCoupling or a LinearCoupling, got {self.coupling!r}")


# ====================================================================== contact
@dataclass(frozen=True)
class CoulombFriction:
    """Smooth Coulomb friction ``F_x = -mu F_z tanh(v_slip / v_ref)`` of a contact point.

    The expression is :func:`runimpact.contact.smooth_coulomb`; ``v_slip``
    is the point's horizontal velocity [m/s] and ``F_z`` its vertical force.

    Parameters (names of model parameters)
    --------------------------------------
    mu : friction coefficient [-], >= 0
    v_ref : regularisation velocity [m/s], > 0
    """

    mu: str = "mu"
    v_ref: str = "v_ref"

    units = {"mu": "-", "v_ref": "m/s"}

    @property
    def parameters(self) -> tuple:
        return (self.mu, self.v_ref)

    def validate(self, values):
        """Raise ``ValueError`` naming the model parameter if a value is invalid."""
        mu, v_ref = float(values[self.mu]), float(values[self.v_ref])
        if not (math.isfinite(mu) and mu >= 0):
            raise ValueError(f"CoulombFriction: parameter {self.mu!r} (mu) must be >= 0, got {mu!r}")
        if not (math.isfinite(v_ref) and v_ref > 0):
            raise ValueError(f"CoulombFriction: parameter {self.v_ref!r} (v_ref) must be > 0 [m/s], "
                             f"got {v_ref!r}")

    def expression(self, v_slip, normal, symbols):
        return smooth_coulomb(v_slip, symbols[self.mu], symbols[self.v_ref], normal)


@dataclass(frozen=True)
class ContactPoint:
    """A point of a segment that can touch the ground (z = 0).

    Parameters
    ----------
    segment, point : str
        The segment and one of its points (e.g. ``"foot"``, ``"heel"``).
    vertical : ContactLaw
        Vertical law of the compression ``-z`` [m] and its rate ``-dz/dt``
        [m/s] (:mod:`runimpact.contact`).
    horizontal : AllenHorizontalContact or CoulombFriction, optional
        Horizontal law.  :class:`~runimpact.contact.AllenHorizontalContact`
        needs the horizontal displacement ``s`` [m] of the point from where
        it touched down: ``s`` is an extra state with ``ds/dt = dx/dt``
        while the point is compressed (``-z > 0``) and
        ``ds/dt = -s / tau_anchor`` while it is off the ground, so that it is
        zero at every touchdown (it relaxes in a few ``tau_anchor`` after a
        take-off; model parameter ``tau_anchor`` [s], default 1 ms).  ``None``:
        no horizontal force.
    name : str, optional
        Contact name (default: the point's name); unique in a model.
    """

    segment: str
    point: str
    vertical: ContactLaw
    horizontal: AllenHorizontalContact | CoulombFriction | None = None
    name: str | None = None

    def __post_init__(self):
        if self.name is None:
            object.__setattr__(self, "name", self.point)
        _identifier("contact point", self.name)
        if not isinstance(self.vertical, ContactLaw):
            raise ValueError(f"contact point {self.name!r}: parameter 'vertical' must be a "
                             f"ContactLaw, got {self.vertical!r}")
        if self.horizontal is not None and not isinstance(
                self.horizontal, (AllenHorizontalContact, CoulombFriction)):
            raise ValueError(f"contact point {self.name!r}: parameter 'horizontal' must be an "
                             f"AllenHorizontalContact, a CoulombFriction or None, got {self.horizontal!r}")

    @property
    def needs_anchor(self) -> bool:
        return isinstance(self.horizontal, AllenHorizontalContact)

    def parameters(self) -> tuple:
        out = tuple(self.vertical.parameters)
        if self.horizontal is not None:
            out += tuple(self.horizontal.parameters)
        return out


# ======================================================================== model
class PlanarSimulationError(RuntimeError):
    """The integrator failed on a planar model; ``status`` and ``t_reached`` [s] tell where.

    A failed :func:`sweep` sets ``status`` to every run's status and
    ``result`` to the :class:`PlanarSweepResult` (good runs intact).
    """

    def __init__(self, message, status=None, t_reached=None, result=None):
        super().__init__(message)
        self.status = status
        self.t_reached = t_reached
        self.result = result


@dataclass
class PlanarEquations:
    """Derived equations of a :class:`PlanarModel` (SymPy, plain symbols).

    Attributes
    ----------
    q, u, udot : list of sympy.Symbol
        Coordinates [m or rad], speeds (``dq/dt = u``) and their rates.
    coordinate_names : list of str
    mass_matrix : sympy.Matrix (n, n)
        M (kg, kg m, kg m^2 entries by coordinate type).
    forcing : sympy.Matrix (n, 1)
        f, such that ``M du/dt = f``; contact, coupling and joint forces
        appear as the symbols of ``forces``.
    forces : list of (sympy.Symbol, expression)
        Element forces [N] and torques [N m] by their laws.
    extra : list of (sympy.Symbol, expression)
        Extra states (horizontal contact displacements) and their rates.
    inputs : list of (sympy.Symbol, sympy.Symbol, sympy.Symbol)
        Prescribed functions of time (value, first, second derivative), in
        the order of :attr:`PlanarModel.splines`.
    params : list of sympy.Symbol
        Named parameters, in parameter-vector order.
    time : sympy.Symbol
    outputs : dict
        Output name -> expression.
    energy : dict
        ``"kinetic"``, ``"gravity"``, ``"elastic"`` -> expression [J].
    """

    q: list
    u: list
    udot: list
    coordinate_names: list
    mass_matrix: sm.Matrix
    forcing: sm.Matrix
    forces: list
    extra: list
    inputs: list
    params: list
    time: sm.Symbol
    outputs: dict
    energy: dict
    symbols: dict

    def symbol(self, name: str) -> sm.Symbol:
        """The SymPy symbol of a parameter, coordinate (``q_<name>``) or speed (``u_<name>``)."""
        if name in self.symbols:
            return self.symbols[name]
        raise KeyError(f"no symbol {name!r}")

    def accelerations(self) -> sm.Matrix:
        """du/dt = M^-1 f with every element force replaced by its law (small models only)."""
        f = self.forcing.xreplace(dict(self.forces))
        return self.mass_matrix.LUsolve(f)

    def system(self) -> codegen.MassMatrixSystem:
        return codegen.MassMatrixSystem(
            q=self.q, u=self.u, udot=self.udot, mass_matrix=self.mass_matrix, forcing=self.forcing,
            forces=self.forces, extra=self.extra, inputs=self.inputs, params=self.params,
            time=self.time, outputs=self.outputs, grf=self.outputs["grf_z"])


_DERIVED: dict[str, PlanarEquations] = {}
_COMPILED: dict[tuple, codegen.CompiledMassMatrixSystem] = {}


@dataclass(frozen=True, repr=False)
class PlanarModel:
    """A planar tree of rigid segments joined by pin joints.

    Parameters
    ----------
    name : str
        Model name.
    segments : sequence of Segment
    joints : sequence of Joint
        One joint per segment other than the root; together they form a tree.
    base : Base
        The root segment's motion.
    wobbling : sequence of WobblingMass, optional
    contacts : sequence of ContactPoint, optional
    params : mapping, optional
        Values (SI) of the parameters named by the contact laws, couplings
        and joint springs; ``g`` [m/s^2] (default 9.81), ``tau_anchor`` [s]
        (default 1e-3), ``eps_wobble`` [m] (default 1e-6) and the base's
        ``x_base``, ``z_base`` [m] (default 0) may be given too.
    title, citation : str, optional

    Raises
    ------
    ValueError
        For an unknown segment or point, a segment without (or with two)
        parent joints, a cycle, a duplicate name or a missing or invalid
        parameter value; the message names it.
    """

    name: str
    segments: tuple
    joints: tuple
    base: Base
    wobbling: tuple = ()
    contacts: tuple = ()
    params: Mapping[str, float] = field(default_factory=dict)
    title: str = ""
    citation: str = ""

    def __post_init__(self):
        object.__setattr__(self, "segments", tuple(self.segments))
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "wobbling", tuple(self.wobbling))
        object.__setattr__(self, "contacts", tuple(self.contacts))
        self._validate_structure()
        object.__setattr__(self, "joints", self._ordered_joints())
        params = {"g": G, **dict(self.params)}
        if self.base.fixed:
            params.setdefault("x_base", 0.0)
            params.setdefault("z_base", 0.0)
        if any(c.needs_anchor for c in self.contacts):
            params.setdefault("tau_anchor", 1e-3)
        if any(isinstance(w.coupling, AllenCoupling) and w.coupling.eps == "eps_wobble"
               for w in self.wobbling):
            params.setdefault("eps_wobble", 1e-6)
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "_parameters", self._build_parameters())
        self.values()   # validate every value now

    # ---------------------------------------------------------- validation
    def _validate_structure(self):
        for kind, items in (("segments", self.segments), ("joints", self.joints),
                            ("wobbling", self.wobbling), ("contacts", self.contacts)):
            cls = {"segments": Segment, "joints": Joint, "wobbling": WobblingMass,
                   "contacts": ContactPoint}[kind]
            for it in items:
                if not isinstance(it, cls):
                    raise ValueError(f"model {self.name!r}: parameter {kind!r} takes {cls.__name__} "
                                     f"objects, got {it!r}")
        if not self.segments:
            raise ValueError(f"model {self.name!r}: parameter 'segments' is empty")
        if not isinstance(self.base, Base):
            raise ValueError(f"model {self.name!r}: parameter 'base' must be a Base, got {self.base!r}")
        names = [s.name for s in self.segments]
        seg = {s.name: s for s in self.segments}
        for kind, lst in (("segment", names), ("joint", [j.name for j in self.joints]),
                          ("wobbling mass", [w.name for w in self.wobbling]),
                          ("contact point", [c.name for c in self.contacts])):
            dup = sorted({n for n in lst if lst.count(n) > 1})
            if dup:
                raise ValueError(f"model {self.name!r}: duplicate {kind} name(s) {dup}")
        reserved = {"x", "z", "angle"}
        clash = reserved & {j.name for j in self.joints}
        if clash:
            raise ValueError(f"model {self.name!r}: joint name(s) {sorted(clash)} are reserved "
                             f"for the base coordinates")

        def known(owner, segment):
            if segment not in seg:
                raise ValueError(f"model {self.name!r}: {owner} names unknown segment {segment!r}; "
                                 f"segments are {names}")
            return seg[segment]

        def point(owner, segment, p):
            s = known(owner, segment)
            if not s.has_point(p):
                raise ValueError(f"model {self.name!r}: {owner} names unknown point {p!r} of segment "
                                 f"{segment!r}; its points are {['origin', 'com', *s.points]}")

        known("base", self.base.segment)
        children = {}
        for j in self.joints:
            point(f"joint {j.name!r}", j.parent, j.parent_point)
            point(f"joint {j.name!r}", j.child, j.child_point)
            if j.child == j.parent:
                raise ValueError(f"model {self.name!r}: joint {j.name!r} joins segment {j.child!r} to itself")
            if j.child == self.base.segment:
                raise ValueError(f"model {self.name!r}: joint {j.name!r} makes the root segment "
                                 f"{j.child!r} a child")
            if j.child in children:
                raise ValueError(f"model {self.name!r}: segment {j.child!r} is the child of two joints "
                                 f"({children[j.child]!r} and {j.name!r})")
            children[j.child] = j.name
        missing = [n for n in names if n != self.base.segment and n not in children]
        if missing:
            raise ValueError(f"model {self.name!r}: segment(s) {missing} hang from no joint")
        for w in self.wobbling:
            known(f"wobbling mass {w.name!r}", w.segment)
            for a in w.coupling.attachments:
                point(f"wobbling mass {w.name!r}", w.segment, a)
        for c in self.contacts:
            point(f"contact point {c.name!r}", c.segment, c.point)

    def _ordered_joints(self) -> tuple:
        """Joints ordered parent before child (raises on a cycle)."""
        placed = {self.base.segment}
        todo = list(self.joints)
        ordered = []
        while todo:
            progress = False
            for j in list(todo):
                if j.parent in placed:
                    ordered.append(j)
                    placed.add(j.child)
                    todo.remove(j)
                    progress = True
            if not progress:
                raise ValueError(f"model {self.name!r}: joints {[j.name for j in todo]} form a cycle "
                                 f"or do not reach the root segment {self.base.segment!r}")
        return tuple(ordered)

    # ---------------------------------------------------------- parameters
    def _build_parameters(self) -> tuple:
        P = []

        def add(name, value, unit, description, minimum=None, strict=False):
            P.append(Parameter(name, value, unit, description, minimum, strict))

        user = dict(self.params)
        for s in self.segments:
            add(f"m_{s.name}", s.mass, "kg", f"mass of segment {s.name}", 0.0, True)
            add(f"I_{s.name}", s.inertia, "kg m^2", f"moment of inertia of segment {s.name}", 0.0, True)
            add(f"xcom_{s.name}", s.com[0], "m", f"centre of mass of {s.name}, x in its frame")
            add(f"zcom_{s.name}", s.com[1], "m", f"centre of mass of {s.name}, z in its frame")
            for pn, (px, pz) in s.points.items():
                add(f"x_{s.name}_{pn}", px, "m", f"point {pn} of {s.name}, x in its frame")
                add(f"z_{s.name}_{pn}", pz, "m", f"point {pn} of {s.name}, z in its frame")
        for w in self.wobbling:
            add(f"m_{w.name}", w.mass, "kg", f"mass of wobbling mass {w.name}", 0.0, True)
            add(f"I_{w.name}", w.inertia, "kg m^2", f"moment of inertia of wobbling mass {w.name}", 0.0, True)
            add(f"xcom_{w.name}", w.com[0], "m", f"rest position of {w.name}, x in the {w.segment} frame")
            add(f"zcom_{w.name}", w.com[1], "m", f"rest position of {w.name}, z in the {w.segment} frame")
        generated = {p.name for p in P}
        named: dict[str, tuple] = {"g": ("m/s^2", "gravitational acceleration", 0.0, False)}
        if self.base.fixed:
            named["x_base"] = ("m", "position of the fixed base, x", None, False)
            named["z_base"] = ("m", "position of the fixed base, z", None, False)
        if any(c.needs_anchor for c in self.contacts):
            named["tau_anchor"] = ("s", "relaxation time of a horizontal contact anchor off the ground",
                                   0.0, True)
        for w in self.wobbling:
            cp = w.coupling
            for role, pname in cp.parameters.items():
                named.setdefault(pname, (cp.units[role], f"{role} of the {w.name} coupling",
                                         cp.minimum[role], role in cp.strict))
        for j in self.joints:
            for tq in j.torque:
                if isinstance(tq, RotationalSpringDamper):
                    for role, pname in tq.parameters.items():
                        named.setdefault(pname, (tq.units[role], f"{role} of joint {j.name}",
                                                 tq.minimum[role], False))
        for c in self.contacts:
            for pname in c.vertical.parameters:
                role = next(r for r in c.vertical.roles if c.vertical.param(r) == pname)
                named.setdefault(pname, (c.vertical.units.get(role, ""),
                                         f"{role} of the vertical law of contact {c.name}", None, False))
            if c.horizontal is not None:
                h = c.horizontal
                roles = h.roles if isinstance(h, AllenHorizontalContact) else ("mu", "v_ref")
                for role in roles:
                    pname = h.param(role) if isinstance(h, AllenHorizontalContact) else getattr(h, role)
                    named.setdefault(pname, (h.units.get(role, ""),
                                             f"{role} of the horizontal law of contact {c.name}", None, False))
        for pname, (unit, desc, minimum, strict) in named.items():
            if pname in generated:
                raise ValueError(f"model {self.name!r}: parameter name {pname!r} is also a segment "
                                 f"parameter; choose another")
            if pname not in user:
                raise ValueError(f"model {self.name!r}: parameter {pname!r} ({desc}) has no value; "
                                 f"give it in params [{unit}]")
            add(pname, user[pname], unit, desc, minimum, strict)
        unknown = sorted(set(user) - set(named))
        if unknown:
            raise ValueError(f"model {self.name!r}: params {unknown} are used by no law, coupling "
                             f"or joint")
        return tuple(P)

    @property
    def parameters(self) -> tuple:
        """Every :class:`~runimpact.models.Parameter` of the model."""
        return self._parameters

    def values(self) -> dict[str, float]:
        """Parameter name -> value [SI], validated (raises naming a bad one)."""
        vals = {p.name: p.checked(p.value) for p in self._parameters}
        for c in self.contacts:
            c.vertical.validate(vals)
            if c.horizontal is not None:
                c.horizontal.validate(vals)
        return vals

    def with_params(self, **values) -> "PlanarModel":
        """A copy with some parameter values replaced (validated; no new derivation)."""
        known = {p.name: p for p in self._parameters}
        unknown = sorted(set(values) - set(known))
        if unknown:
            raise ValueError(f"model {self.name!r} has no parameter(s) {unknown}")
        for k, v in values.items():
            known[k].checked(v)       # the message names the parameter
        segs = []
        for s in self.segments:
            kw = {}
            if f"m_{s.name}" in values:
                kw["mass"] = values[f"m_{s.name}"]
            if f"I_{s.name}" in values:
                kw["inertia"] = values[f"I_{s.name}"]
            com = list(s.com)
            for i, ax in enumerate("xz"):
                if f"{ax}com_{s.name}" in values:
                    com[i] = values[f"{ax}com_{s.name}"]
            pts = dict(s.points)
            for pn, xz in s.points.items():
                xz = list(xz)
                for i, ax in enumerate("xz"):
                    if f"{ax}_{s.name}_{pn}" in values:
                        xz[i] = values[f"{ax}_{s.name}_{pn}"]
                pts[pn] = tuple(xz)
            segs.append(dataclasses.replace(s, com=tuple(com), points=pts, **kw))
        wobs = []
        for w in self.wobbling:
            kw = {}
            if f"m_{w.name}" in values:
                kw["mass"] = values[f"m_{w.name}"]
            if f"I_{w.name}" in values:
                kw["inertia"] = values[f"I_{w.name}"]
            com = list(w.com)
            for i, ax in enumerate("xz"):
                if f"{ax}com_{w.name}" in values:
                    com[i] = values[f"{ax}com_{w.name}"]
            wobs.append(dataclasses.replace(w, com=tuple(com), **kw))
        generated = {p.name for p in self._parameters} - set(self.params)
        params = dict(self.params)
        params.update({k: v for k, v in values.items() if k not in generated})
        return dataclasses.replace(self, segments=tuple(segs), wobbling=tuple(wobs), params=params)

    def with_drives(self, **drives) -> "PlanarModel":
        """A copy with new drive splines (same structure: no new derivation).

        Parameters
        ----------
        **drives : Spline
            Joint name -> its new angle drive [rad]; ``base=`` for the
            driven base angle [rad].

        Returns
        -------
        PlanarModel
        """
        joints = {j.name: j for j in self.joints}
        base = self.base
        new = []
        for name, spline in drives.items():
            if name == "base":
                if base.angle is None:
                    raise ValueError(f"model {self.name!r}: the base angle is free, not driven")
                base = dataclasses.replace(base, angle=spline)
                continue
            if name not in joints:
                raise ValueError(f"model {self.name!r}: no joint {name!r}; joints are {list(joints)}")
            if not joints[name].driven:
                raise ValueError(f"model {self.name!r}: joint {name!r} is free, not driven")
            joints[name] = dataclasses.replace(joints[name], drive=spline)
        new = tuple(joints[j.name] for j in self.joints)
        return dataclasses.replace(self, joints=new, base=base)

    # ---------------------------------------------------------- structure
    @property
    def root(self) -> str:
        return self.base.segment

    def segment(self, name: str) -> Segment:
        for s in self.segments:
            if s.name == name:
                return s
        raise ValueError(f"model {self.name!r} has no segment {name!r}")

    @property
    def splines(self) -> list[tuple[str, Spline]]:
        """(owner, spline) of every prescribed function, in parameter-vector order.

        Owners: ``"base"`` (driven base angle), a joint name (its angle
        drive), ``"<joint>.torque<i>"`` (input torques).
        """
        out = []
        if self.base.angle is not None:
            out.append(("base", self.base.angle))
        for j in self.joints:
            if j.driven:
                out.append((j.name, j.drive))
        for j in self.joints:
            for i, tq in enumerate(j.torque):
                if isinstance(tq, Spline):
                    out.append((f"{j.name}.torque{i}", tq))
        return out

    @property
    def coordinate_names(self) -> list[str]:
        """Names of the free coordinates, in state order (base, free joints, wobbling)."""
        names = []
        if not self.base.fixed:
            names += ["x", "z"]
        if self.base.angle is None:
            names.append("angle")
        names += [j.name for j in self.joints if not j.driven]
        for w in self.wobbling:
            names += [f"{w.name}_{d}" for d in w.coupling.dof]
        return names

    def _structure_key(self) -> str:
        """What the derivation depends on (not parameter values, not spline data)."""
        segs = tuple((s.name, tuple(s.points)) for s in self.segments)
        joints = tuple((j.name, j.parent, j.child, j.parent_point, j.child_point, j.driven,
                        tuple(type(t).__name__ if isinstance(t, Spline) else repr(t) for t in j.torque))
                       for j in self.joints)
        base = (self.base.segment, self.base.fixed, self.base.angle is not None)
        wob = tuple((w.name, w.segment, repr(w.coupling)) for w in self.wobbling)
        con = tuple((c.name, c.segment, c.point, repr(c.vertical), repr(c.horizontal))
                    for c in self.contacts)
        return repr((segs, joints, base, wob, con, [p.name for p in self._parameters]))

    # ---------------------------------------------------------- derivation
    def derive(self) -> PlanarEquations:
        """Kane's equations of the model (cached by structure).

        Returns
        -------
        PlanarEquations

        Notes
        -----
        *Kinematics.* Each segment's absolute angle is the root angle plus
        the joint angles on its path; each frame origin follows from its
        parent's joint point.  Velocities are time derivatives of the
        positions with ``dq/dt = u``; driven angles are functions of time
        ``theta(t)`` outside ``q`` (their derivatives enter the velocities
        and accelerations).
        *Dynamics.* ``KanesMethod(N, q, u, kd_eqs=dq/dt - u)`` with every
        segment and wobbling mass a rigid body under gravity, contact forces
        at their points, joint torques as equal and opposite torques on
        child and parent, and coupling forces at both ends; the forces enter
        as symbols (``forces``) whose laws are computed first in the
        generated code.
        *Joint reactions* from Newton--Euler on the distal subtree ``S`` of
        a joint at point ``J``: force on the subtree from the parent
        ``F_J = sum_S m (a + g z_hat) - sum_{contacts in S} F_c`` and moment
        about ``J``
        ``M_J = sum_S [(r - r_J) x m (a + g z_hat) + I alpha] - sum (r_c - r_J) x F_c``
        (z components; coupling forces are internal to ``S``).
        """
        key = self._structure_key()
        if key not in _DERIVED:
            _DERIVED[key] = _derive(self)
        return _DERIVED[key]

    def compiled(self, solver: str = "cholesky") -> codegen.CompiledMassMatrixSystem:
        """The compiled system (derived, generated and compiled once per structure).

        Parameters
        ----------
        solver : {"cholesky", "lapack"}
            How the compiled right-hand side solves ``M du/dt = f``
            (:func:`runimpact.codegen.generate_mass_matrix_source`).
        """
        key = (self._structure_key(), solver)
        if key not in _COMPILED:
            _COMPILED[key] = codegen.compile_mass_matrix_system(self.derive().system(), solver=solver)
        return _COMPILED[key]

    def parameter_vector(self) -> np.ndarray:
        """Named parameters, then the spline header and the spline data (see :mod:`runimpact.codegen`)."""
        vals = self.values()
        eq = self.derive()
        named = [vals[s.name] for s in eq.params]
        splines = [sp for _, sp in self.splines]
        hdr = len(named)
        header = []
        data = []
        offset = hdr + 2 * len(splines)
        for sp in splines:
            d = sp.data()
            header += [float(offset), float(len(sp.breaks) - 1)]
            data.append(d)
            offset += len(d)
        return np.ascontiguousarray(np.concatenate([np.array(named, dtype=float),
                                                    np.array(header, dtype=float), *data]))

    def total_mass(self) -> float:
        """Mass of every segment and wobbling mass [kg]."""
        return sum(s.mass for s in self.segments) + sum(w.mass for w in self.wobbling)

    def rigid(self, name: str | None = None) -> "PlanarModel":
        """The same body with every wobbling mass fixed to its segment (a rigid, pin-linked model).

        Each segment's mass becomes its fixed part plus its wobbling masses
        [kg]; its centre of mass the mass-weighted mean of theirs (at rest)
        [m]; its moment of inertia the sum of theirs about the new centre
        of mass (parallel-axis theorem) [kg m^2].  Joints, drives, base and
        contact points are unchanged, so the rigid model has the same total
        mass and, at rest, the same mass distribution.  Parameters used
        only by the couplings are dropped.

        Parameters
        ----------
        name : str, optional
            Name of the new model (default ``"<name>-rigid"``).

        Returns
        -------
        PlanarModel
        """
        if not self.wobbling:
            return self if name is None else dataclasses.replace(self, name=name)
        segs = []
        for s in self.segments:
            parts = [(s.mass, s.inertia, s.com)] + [(w.mass, w.inertia, w.com)
                                                    for w in self.wobbling if w.segment == s.name]
            m = sum(p[0] for p in parts)
            cx = sum(p[0] * p[2][0] for p in parts) / m
            cz = sum(p[0] * p[2][1] for p in parts) / m
            inertia = sum(p[1] + p[0] * ((p[2][0] - cx) ** 2 + (p[2][1] - cz) ** 2) for p in parts)
            segs.append(dataclasses.replace(s, mass=m, inertia=inertia, com=(cx, cz)))
        used = {"g", "x_base", "z_base", "tau_anchor"}
        for c in self.contacts:
            used |= set(c.parameters())
        for j in self.joints:
            for tq in j.torque:
                if isinstance(tq, RotationalSpringDamper):
                    used |= set(tq.parameters.values())
        params = {k: v for k, v in self.params.items() if k in used}
        return dataclasses.replace(self, name=name or f"{self.name}-rigid", segments=tuple(segs),
                                   wobbling=(), params=params)

    def __repr__(self):
        return (f"<PlanarModel {self.name!r}: {len(self.segments)} segments, "
                f"{len(self.coordinate_names)} coordinates, {len(self.splines)} splines, "
                f"{len(self.contacts)} contact points>")

    # ---------------------------------------------------------- initial state
    def initial_state(self, q0: Mapping[str, float] | None = None,
                      u0: Mapping[str, float] | None = None,
                      com_velocity: tuple | None = None, touchdown: bool = False) -> np.ndarray:
        """State ``[q, u, extra, clock]`` at t = 0.

        Parameters
        ----------
        q0, u0 : mapping, optional
            Coordinate name -> value [m or rad] and rate [m/s or rad/s];
            missing ones are 0 (see :attr:`coordinate_names`).
        com_velocity : (float, float), optional
            Whole-body COM velocity (vx, vz) [m/s] at t = 0: the base's
            ``x``, ``z`` rates are set to give it (after ``u0``; needs a free
            base).
        touchdown : bool
            Shift the base's ``z`` so that the lowest contact point is at the
            ground (z = 0) at t = 0 (needs a free base and contact points).

        Returns
        -------
        numpy.ndarray
        """
        names = self.coordinate_names
        q0 = dict(q0 or {})
        u0 = dict(u0 or {})
        for label, d in (("q0", q0), ("u0", u0)):
            unknown = sorted(set(d) - set(names))
            if unknown:
                raise ValueError(f"parameter {label!r} names unknown coordinate(s) {unknown}; the "
                                 f"coordinates are {names}")
            for k, v in d.items():
                _finite(f"{label}[{k!r}]", v)
        c = self.compiled()
        n = len(names)
        y = np.zeros(c.n_state)
        y[:n] = [float(q0.get(k, 0.0)) for k in names]
        y[n:2 * n] = [float(u0.get(k, 0.0)) for k in names]
        if (com_velocity is not None or touchdown) and self.base.fixed:
            raise ValueError("parameters 'com_velocity' and 'touchdown' need a free base "
                             "(Base(fixed=False))")
        p = self.parameter_vector()
        self.check_time(0.0)
        if touchdown and not self.contacts:
            raise ValueError("parameter 'touchdown' needs contact points")
        vel = None
        if com_velocity is not None:
            vel = (np.array([_finite("com_velocity[0] (vx)", com_velocity[0])]),
                   np.array([_finite("com_velocity[1] (vz)", com_velocity[1])]))
        Y = np.ascontiguousarray(y[None, :])
        _place(self, c, Y, np.ascontiguousarray(p[None, :]), touchdown, vel)
        return Y[0]

    @staticmethod
    def _outputs_at(c, y, p):
        Y = np.ascontiguousarray(y[None, :])
        outs = np.empty((1, len(c.output_names)))
        dy = np.empty_like(Y)
        c.evaluate(Y, p, outs, dy)
        return outs[0]

    def check_time(self, t_end: float):
        """Refuse a run to ``t_end`` [s] that leaves a driving spline's time range.

        Raises
        ------
        ValueError
            Naming the joint or element whose spline does not cover [0, t_end].
        """
        for owner, sp in self.splines:
            tol = 1e-9 * (sp.t_max - sp.t_min)
            if sp.t_min > tol or sp.t_max < t_end - tol:
                raise ValueError(f"model {self.name!r}: the spline of {owner!r} covers "
                                 f"[{sp.t_min:g}, {sp.t_max:g}] s, which does not contain the "
                                 f"simulated interval [0, {t_end:g}] s (evaluated outside its "
                                 f"time range)")


# =================================================================== derivation
def _rot(phi, a, b):
    """Components in the ground frame of the segment-frame vector (a, b)."""
    c, s = sm.cos(phi), sm.sin(phi)
    return (a * c - b * s, a * s + b * c)


def _derive(model: PlanarModel) -> PlanarEquations:
    t = me.dynamicsymbols._t
    sym = {p.name: sm.Symbol(p.name, real=True) for p in model.parameters}
    P = sym
    names = model.coordinate_names
    qd = [me.dynamicsymbols(f"q_{n}") for n in names]
    ud = [me.dynamicsymbols(f"u_{n}") for n in names]
    qmap = dict(zip(names, qd))
    # Prescribed functions of time: base angle, joint angles, input torques.
    spl = model.splines
    th = [me.dynamicsymbols(f"th_{owner.replace('.', '_')}") for owner, _ in spl]
    thmap = {owner: f for (owner, _), f in zip(spl, th)}

    # --- kinematics (expressions in q(t), theta(t)) ---------------------
    root = model.root
    phi = {root: thmap["base"] if model.base.angle is not None else qmap["angle"]}
    origin = {}
    if model.base.fixed:
        origin[root] = (P["x_base"], P["z_base"])
    else:
        origin[root] = (qmap["x"], qmap["z"])
    jangle = {}
    segs = {s.name: s for s in model.segments}

    def ptsym(seg, pname):
        if pname == "origin":
            return (sm.Integer(0), sm.Integer(0))
        if pname == "com":
            return (P[f"xcom_{seg}"], P[f"zcom_{seg}"])
        return (P[f"x_{seg}_{pname}"], P[f"z_{seg}_{pname}"])

    def pos(seg, local):
        ox, oz = origin[seg]
        rx, rz = _rot(phi[seg], *local)
        return (ox + rx, oz + rz)

    parent_of = {}
    for j in model.joints:
        a = thmap[j.name] if j.driven else qmap[j.name]
        jangle[j.name] = a
        phi[j.child] = phi[j.parent] + a
        jx, jz = pos(j.parent, ptsym(j.parent, j.parent_point))
        cx, cz = _rot(phi[j.child], *ptsym(j.child, j.child_point))
        origin[j.child] = (jx - cx, jz - cz)
        parent_of[j.child] = j

    # Wobbling masses: centre of mass and angle.
    wpos, wphi = {}, {}
    for w in model.wobbling:
        host = w.segment
        dx, dz = qmap[f"{w.name}_dx"], qmap[f"{w.name}_dz"]
        rest = (P[f"xcom_{w.name}"], P[f"zcom_{w.name}"])
        wpos[w.name] = pos(host, (rest[0] + dx, rest[1] + dz))
        wphi[w.name] = phi[host] + (qmap[f"{w.name}_rot"] if isinstance(w.coupling, AllenCoupling) else 0)

    # --- time derivatives with dq/dt = u --------------------------------
    qdot = {q.diff(t): u for q, u in zip(qd, ud)}

    def ddt(e):
        return sm.diff(e, t).xreplace(qdot)

    def vel(p2):
        return (ddt(p2[0]), ddt(p2[1]))

    N = me.ReferenceFrame("N")
    bodies = []
    body_info = []   # (name, host segment or None, mass sym, inertia sym, com pos, angle, frame)
    frames = {}
    points = {}

    def mkpoint(label, p2):
        pt = me.Point(label)
        v = vel(p2)
        pt.set_vel(N, v[0] * N.x + v[1] * N.y)
        return pt

    for s in model.segments:
        F = me.ReferenceFrame(f"F_{s.name}")
        F.orient_axis(N, N.z, phi[s.name])
        F.set_ang_vel(N, ddt(phi[s.name]) * N.z)
        frames[s.name] = F
        com = pos(s.name, ptsym(s.name, "com"))
        C = mkpoint(f"C_{s.name}", com)
        body = me.RigidBody(f"B_{s.name}", C, F, P[f"m_{s.name}"],
                            (me.inertia(F, 0, 0, P[f"I_{s.name}"]), C))
        bodies.append(body)
        body_info.append((s.name, s.name, P[f"m_{s.name}"], P[f"I_{s.name}"], com, phi[s.name]))
    for w in model.wobbling:
        if isinstance(w.coupling, AllenCoupling):
            F = me.ReferenceFrame(f"F_{w.name}")
            F.orient_axis(N, N.z, wphi[w.name])
            F.set_ang_vel(N, ddt(wphi[w.name]) * N.z)
        else:
            F = frames[w.segment]
        frames[w.name] = F
        C = mkpoint(f"C_{w.name}", wpos[w.name])
        bodies.append(me.RigidBody(f"B_{w.name}", C, F, P[f"m_{w.name}"],
                                   (me.inertia(F, 0, 0, P[f"I_{w.name}"]), C)))
        body_info.append((w.name, w.segment, P[f"m_{w.name}"], P[f"I_{w.name}"], wpos[w.name],
                          wphi[w.name]))

    g = P["g"]
    loads = [(b.masscenter, -b.mass * g * N.y) for b in bodies]
    forces = []          # (symbol, expression in dynamicsymbols)
    extra = []           # (dynamicsymbol state, rate expression)
    outputs = {}
    Fsym = {}

    def fsym(label):
        s = sm.Symbol(f"F_{label}", real=True)
        Fsym[label] = s
        return s

    # Contacts.
    contact_info = []
    for c in model.contacts:
        p2 = pos(c.segment, ptsym(c.segment, c.point))
        v2 = vel(p2)
        delta, rate = -p2[1], -v2[1]
        Fz = fsym(f"{c.name}_z")
        forces.append((Fz, codegen.unevaluated(c.vertical.expression(delta, rate, P))))
        Fx = sm.Integer(0)
        s_state = None
        if c.horizontal is not None:
            Fx = fsym(f"{c.name}_x")
            if isinstance(c.horizontal, AllenHorizontalContact):
                s_state = me.dynamicsymbols(f"s_{c.name}")
                rate_s = sm.Piecewise((v2[0], delta > 0), (-s_state / P["tau_anchor"], True))
                extra.append((s_state, rate_s))
                forces.append((Fx, codegen.unevaluated(c.horizontal.expression(s_state, v2[0], Fz, P))))
            else:
                forces.append((Fx, codegen.unevaluated(c.horizontal.expression(v2[0], Fz, P))))
        pt = mkpoint(f"P_{c.name}", p2)
        loads.append((pt, Fx * N.x + Fz * N.y))
        contact_info.append((c, p2, v2, delta, rate, Fx, Fz, s_state))

    # Joint torques.
    joint_torque = {}
    for j in model.joints:
        if not j.torque:
            continue
        tau = sm.Integer(0)
        for i, tq in enumerate(j.torque):
            if isinstance(tq, RotationalSpringDamper):
                a = jangle[j.name]
                tau += -P[tq.k] * (a - P[tq.angle0]) - P[tq.c] * ddt(a)
            else:
                tau += thmap[f"{j.name}.torque{i}"]
        T = fsym(f"{j.name}_torque")
        forces.append((T, tau))
        joint_torque[j.name] = T
        loads.append((frames[j.child], T * N.z))
        loads.append((frames[j.parent], -T * N.z))

    # Wobbling couplings.
    wob_force = {}
    elastic = sm.Integer(0)
    for w in model.wobbling:
        host = w.segment
        cp = w.coupling
        if isinstance(cp, AllenCoupling):
            total = [sm.Integer(0), sm.Integer(0)]
            rest = (P[f"xcom_{w.name}"], P[f"zcom_{w.name}"])
            for a in cp.attachments:
                la = ptsym(host, a)
                A = pos(host, la)
                # The wobbling mass's point that sits on A at rest.
                off = _rot(wphi[w.name], la[0] - rest[0], la[1] - rest[1])
                W = (wpos[w.name][0] + off[0], wpos[w.name][1] + off[1])
                r = (W[0] - A[0], W[1] - A[1])
                rd = vel(r)
                rr = r[0] ** 2 + r[1] ** 2
                rrd = r[0] * rd[0] + r[1] * rd[1]
                k7, k8, eps = P[cp.k7], P[cp.k8], P[cp.eps]
                coef = -k7 * rr - k8 * rrd / (rr + eps ** 2)
                Rx, Rz = fsym(f"{w.name}_{a}_x"), fsym(f"{w.name}_{a}_z")
                forces += [(Rx, coef * r[0]), (Rz, coef * r[1])]
                loads.append((mkpoint(f"W_{w.name}_{a}", W), Rx * N.x + Rz * N.y))
                loads.append((mkpoint(f"A_{w.name}_{a}", A), -Rx * N.x - Rz * N.y))
                total[0] += Rx
                total[1] += Rz
                elastic += k7 * rr ** 2 / 4
            wob_force[w.name] = tuple(total)
        else:
            dx, dz = qmap[f"{w.name}_dx"], qmap[f"{w.name}_dz"]
            Fp, Fl = fsym(f"{w.name}_perp"), fsym(f"{w.name}_long")
            forces += [(Fp, -P[cp.k_perp] * dx - P[cp.c_perp] * ddt(dx)),
                       (Fl, -P[cp.k_long] * dz - P[cp.c_long] * ddt(dz))]
            Fh = frames[host]
            Fvec = Fp * Fh.x + Fl * Fh.y
            rest = pos(host, (P[f"xcom_{w.name}"], P[f"zcom_{w.name}"]))
            loads.append((bodies[[b.name for b in bodies].index(f"B_{w.name}")].masscenter, Fvec))
            loads.append((mkpoint(f"R_{w.name}", rest), -Fvec))
            loads.append((Fh, -(dx * Fl - dz * Fp) * N.z))
            fx, fz = _rot(phi[host], Fp, Fl)
            wob_force[w.name] = (fx, fz)
            elastic += (P[cp.k_perp] * dx ** 2 + P[cp.k_long] * dz ** 2) / 2

    for j in model.joints:
        for tq in j.torque:
            if isinstance(tq, RotationalSpringDamper):
                elastic += P[tq.k] * (jangle[j.name] - P[tq.angle0]) ** 2 / 2

    # --- Kane's equations -----------------------------------------------
    if qd:
        kd = [q.diff(t) - u for q, u in zip(qd, ud)]
        kane = me.KanesMethod(N, q_ind=qd, u_ind=ud, kd_eqs=kd)
        kane.kanes_equations(bodies, loads)
        M = kane.mass_matrix
        f = kane.forcing
    else:               # every angle prescribed, base fixed: kinematics only
        M, f = sm.zeros(0, 0), sm.zeros(0, 1)

    # --- plain symbols ----------------------------------------------------
    qs = [sm.Symbol(f"q_{n}", real=True) for n in names]
    us = [sm.Symbol(f"u_{n}", real=True) for n in names]
    uds = [sm.Symbol(f"ud_{n}", real=True) for n in names]
    ins = [tuple(sm.Symbol(f"{b}_{owner.replace('.', '_')}", real=True) for b in ("th", "thd", "thdd"))
           for owner, _ in spl]
    ts = sm.Symbol("t", real=True)
    extra_syms = [sm.Symbol(f"s_{c.name}", real=True) for c in model.contacts if c.needs_anchor]
    second = {u.diff(t): a for u, a in zip(ud, uds)}
    second |= {f.diff(t, 2): i[2] for f, i in zip(th, ins)}
    first = {f.diff(t): i[1] for f, i in zip(th, ins)}
    zeroth = dict(zip(qd, qs)) | dict(zip(ud, us)) | {f: i[0] for f, i in zip(th, ins)}
    zeroth |= {e: s for (e, _), s in zip(extra, extra_syms)}

    def plain(e):
        e = sm.sympify(e)
        return e.xreplace(second).xreplace(first).xreplace(zeroth).xreplace({t: ts})

    Mp = M.applyfunc(plain)
    fp = f.applyfunc(plain)
    forces_p = [(s, plain(e)) for s, e in forces]
    extra_p = [(s, plain(r)) for s, (_, r) in zip(extra_syms, extra)]

    def acc(v2):
        return (ddt(v2[0]), ddt(v2[1]))

    # --- outputs ------------------------------------------------------------
    zero = sm.Integer(0)
    out = {}
    out["grf_z"] = sum((ci[6] for ci in contact_info), zero)
    out["grf_x"] = sum((ci[5] for ci in contact_info), zero)
    for (c, p2, v2, delta, rate, Fx, Fz, s_state) in contact_info:
        pre = f"contact.{c.name}"
        out[f"{pre}.fz"] = Fz
        out[f"{pre}.fx"] = Fx
        out[f"{pre}.compression"] = delta
        out[f"{pre}.rate"] = rate
        out[f"{pre}.x"] = p2[0]
        out[f"{pre}.z"] = p2[1]
        out[f"{pre}.vx"] = v2[0]
        out[f"{pre}.s"] = s_state if s_state is not None else zero
    mtot = sum((b[2] for b in body_info), zero)
    com = [sum((b[2] * b[4][k] for b in body_info), zero) / mtot for k in range(2)]
    comv = [ddt(e) for e in com]
    coma = [ddt(e) for e in comv]
    for k, ax in enumerate("xz"):
        out[f"com.{ax}"] = com[k]
        out[f"com.v{ax}"] = comv[k]
        out[f"com.a{ax}"] = coma[k]
    body_acc = {}
    for (bname, host, m, I, c2, ang) in body_info:
        v2 = vel(c2)
        body_acc[bname] = (acc(v2), ddt(ddt(ang)))
    for s in model.segments:
        pre = f"seg.{s.name}"
        a = phi[s.name]
        out[f"{pre}.angle"] = a
        out[f"{pre}.omega"] = ddt(a)
        out[f"{pre}.alpha"] = ddt(ddt(a))
        c2 = pos(s.name, ptsym(s.name, "com"))
        v2 = vel(c2)
        out[f"{pre}.com_x"], out[f"{pre}.com_z"] = c2
        out[f"{pre}.com_vx"], out[f"{pre}.com_vz"] = v2
        for pn in ("origin", *s.points):
            p2 = pos(s.name, ptsym(s.name, pn))
            out[f"{pre}.{pn}.x"], out[f"{pre}.{pn}.z"] = p2
    # Subtrees (segments and their wobbling masses) below each joint.
    children = {}
    for j in model.joints:
        children.setdefault(j.parent, []).append(j.child)

    def subtree(sname):
        res = [sname]
        for ch in children.get(sname, []):
            res += subtree(ch)
        return res

    for j in model.joints:
        pre = f"joint.{j.name}"
        a = jangle[j.name]
        out[f"{pre}.angle"] = a
        out[f"{pre}.rate"] = ddt(a)
        out[f"{pre}.acceleration"] = ddt(ddt(a))
        segs_below = set(subtree(j.child))
        rJ = pos(j.parent, ptsym(j.parent, j.parent_point))
        Fx_ = zero
        Fz_ = zero
        Mj = zero
        for (bname, host, m, I, c2, ang) in body_info:
            if host not in segs_below:
                continue
            (ax, az), alpha = body_acc[bname]
            gx, gz = m * ax, m * (az + g)
            Fx_ += gx
            Fz_ += gz
            Mj += (c2[0] - rJ[0]) * gz - (c2[1] - rJ[1]) * gx + I * alpha
        for (c, p2, v2, delta, rate, Fx, Fz, s_state) in contact_info:
            if c.segment not in segs_below:
                continue
            Fx_ -= Fx
            Fz_ -= Fz
            Mj -= (p2[0] - rJ[0]) * Fz - (p2[1] - rJ[1]) * Fx
        out[f"{pre}.fx"] = Fx_
        out[f"{pre}.fz"] = Fz_
        out[f"{pre}.moment"] = Mj
        out[f"{pre}.torque"] = joint_torque.get(j.name, zero)
    for w in model.wobbling:
        pre = f"wob.{w.name}"
        out[f"{pre}.x"], out[f"{pre}.z"] = wpos[w.name]
        out[f"{pre}.fx"], out[f"{pre}.fz"] = wob_force[w.name]
        # Excursion of the centre of mass from its rest position in the segment [m].
        out[f"{pre}.excursion"] = sm.sqrt(qmap[f"{w.name}_dx"] ** 2 + qmap[f"{w.name}_dz"] ** 2)
    kinetic = zero
    gravity = zero
    for (bname, host, m, I, c2, ang) in body_info:
        v2 = vel(c2)
        kinetic += m * (v2[0] ** 2 + v2[1] ** 2) / 2 + I * ddt(ang) ** 2 / 2
        gravity += m * g * c2[1]
    energy = {"kinetic": kinetic, "gravity": gravity, "elastic": elastic}
    for k, e in energy.items():
        out[f"energy.{k}"] = e
    out_p = {k: plain(v) for k, v in out.items()}
    energy_p = {k: plain(v) for k, v in energy.items()}

    symbols = dict(sym)
    symbols |= {f"q_{n}": s for n, s in zip(names, qs)} | {f"u_{n}": s for n, s in zip(names, us)}
    symbols |= {f"ud_{n}": s for n, s in zip(names, uds)}
    symbols |= {str(s): s for tr in ins for s in tr}
    symbols |= {str(s): s for s in extra_syms} | {s.name: s for s in Fsym.values()} | {"t": ts}
    return PlanarEquations(
        q=qs, u=us, udot=uds, coordinate_names=list(names), mass_matrix=Mp, forcing=fp,
        forces=forces_p, extra=extra_p, inputs=ins, params=[sym[p.name] for p in model.parameters],
        time=ts, outputs=out_p, energy=energy_p, symbols=symbols)


# ====================================================================== results
@dataclass
class ContactHistory:
    """Time histories of one contact point (SI units).

    Attributes
    ----------
    fz, fx : ndarray
        Vertical (upward) and horizontal (forward) force on the body [N].
    compression : ndarray
        Compression ``-z`` [m] (positive below the ground).
    compression_rate : ndarray
        ``-dz/dt`` [m/s].
    x, z : ndarray
        Position of the point [m].
    vx : ndarray
        Horizontal velocity (slip velocity) [m/s].
    s : ndarray
        Horizontal displacement from the touchdown position [m] (Allen's
        horizontal law; zeros otherwise).
    """

    fz: np.ndarray
    fx: np.ndarray
    compression: np.ndarray
    compression_rate: np.ndarray
    x: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    s: np.ndarray


@dataclass
class SegmentHistory:
    """Time histories of one segment.

    Attributes
    ----------
    angle, angular_velocity, angular_acceleration : ndarray
        Absolute angle [rad], [rad/s], [rad/s^2].
    com, com_velocity : ndarray (m, 2)
        Centre of mass (x, z) [m] and its velocity [m/s].
    points : dict
        Point name -> ndarray (m, 2) of (x, z) [m] (``"origin"`` included).
    """

    angle: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    points: dict


@dataclass
class JointHistory:
    """Time histories of one joint.

    Attributes
    ----------
    angle, rate, acceleration : ndarray
        Joint angle (child minus parent) [rad], [rad/s], [rad/s^2].
    force : ndarray (m, 2)
        Force (x, z) the parent exerts on the child's subtree at the joint [N].
    moment : ndarray
        Moment about the joint centre the parent exerts on the subtree
        [N m]: the joint torque that the motion needs (for an angle-driven
        joint, the torque of its driver; for a free joint, its spring and
        input torque).
    torque : ndarray
        Applied torque of a free joint (spring--damper plus input) [N m];
        zeros for a joint without.
    """

    angle: np.ndarray
    rate: np.ndarray
    acceleration: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    torque: np.ndarray


@dataclass
class WobblingHistory:
    """Time histories of one wobbling mass.

    Attributes
    ----------
    displacement : ndarray (m, 2)
        (dx, dz) from the rest position, in the segment frame [m].
    com : ndarray (m, 2)
        Centre of mass (x, z) in the ground frame [m].
    force : ndarray (m, 2)
        Total coupling force on the wobbling mass (x, z) [N].
    excursion : ndarray (m,)
        Distance of the centre of mass from its rest position,
        ``|(dx, dz)|`` [m] (what Allen et al.'s wobbling penalty limits).
    """

    displacement: np.ndarray
    com: np.ndarray
    force: np.ndarray
    excursion: np.ndarray


@dataclass
class PlanarResult:
    """Time histories of a planar simulation (SI units, planar conventions).

    Attributes
    ----------
    t : ndarray (m,)
        Time [s].
    q, u : dict
        Coordinate name -> value [m or rad] and rate [m/s or rad/s].
    grf_z, grf_x : ndarray
        Vertical (upward) and horizontal (forward) ground reaction force [N].
    contacts : dict of ContactHistory
    com, com_velocity, com_acceleration : ndarray (m, 2)
        Whole-body centre of mass (x, z) [m], [m/s], [m/s^2].
    segments : dict of SegmentHistory
    joints : dict of JointHistory
    wobbling : dict of WobblingHistory
    energy : dict
        ``"kinetic"``, ``"gravity"`` (m g z of every body) and ``"elastic"``
        (joint springs and wobbling couplings; contact springs excluded)
        [J].
    takeoff : float or None
        Time the GRF fell to zero after contact [s] (the run stops there
        with ``stop_at_takeoff``).
    status : int
        Integrator status (0: reached ``t_end``; 1: stopped at take-off).
    nfev : int
        Right-hand-side evaluations.
    outputs : dict
        Every raw output by name.
    model : PlanarModel
    """

    t: np.ndarray
    q: dict
    u: dict
    grf_z: np.ndarray
    grf_x: np.ndarray
    contacts: dict
    com: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    segments: dict
    joints: dict
    wobbling: dict
    energy: dict
    takeoff: float | None
    status: int
    nfev: int
    outputs: dict
    model: PlanarModel

    @property
    def total_energy(self) -> np.ndarray:
        """Kinetic + gravitational + elastic (internal) energy [J]."""
        return self.energy["kinetic"] + self.energy["gravity"] + self.energy["elastic"]


def _settings(t_end, dt, rtol, atol, h_max):
    for name, value in (("t_end", t_end), ("dt", dt), ("rtol", rtol), ("atol", atol), ("h_max", h_max)):
        _positive(name, value)
    if dt > t_end:
        raise ValueError(f"dt ({dt} s) must not exceed t_end ({t_end} s)")


def simulate(model: PlanarModel, t_end: float, *, q0=None, u0=None, com_velocity=None,
             touchdown: bool = False, params: Mapping[str, float] | None = None, dt: float = 1e-4,
             rtol: float = 1e-8, atol: float = 1e-10, h_max: float = 1e-3,
             max_steps: int = 2_000_000, stop_at_takeoff: bool = False) -> PlanarResult:
    """Simulate a planar model from t = 0.

    Parameters
    ----------
    model : PlanarModel
    t_end : float
        Largest simulated time [s]; every spline must cover ``[0, t_end]``.
    q0, u0, com_velocity, touchdown
        Initial state, see :meth:`PlanarModel.initial_state`.
    params : mapping, optional
        Parameter overrides (SI), validated.
    dt : float
        Output interval [s].
    rtol, atol : float
        Tolerances of the compiled Dormand--Prince integrator (``atol`` in
        state units: m, rad, m/s, rad/s).
    h_max : float
        Largest step [s].
    max_steps : int
        Step limit.
    stop_at_takeoff : bool
        Stop when the total vertical GRF falls to zero after contact (every
        contact point has left the ground: Allen et al.'s take-off rule).

    Returns
    -------
    PlanarResult

    Raises
    ------
    ValueError
        For invalid input (the message names it), e.g. a spline that does
        not cover ``[0, t_end]``.
    PlanarSimulationError
        If the integrator fails (its status), an output is not finite
        (status -3), or the output grid does not resolve the peak GRF
        (status -5: the largest vertical GRF at the integrator's steps
        exceeds the output's largest by more than
        :data:`~runimpact.integrate.PEAK_RESOLUTION`; reduce ``dt``), as
        :func:`sweep` reports it for each of its runs.
    """
    if params:
        model = model.with_params(**params)
    _settings(t_end, dt, rtol, atol, h_max)
    model.check_time(float(t_end))
    c = model.compiled()
    p = model.parameter_vector()
    y0 = model.initial_state(q0, u0, com_velocity, touchdown)
    res = c.run(y0, p, float(t_end), float(dt), float(rtol), float(atol), float(h_max),
                int(max_steps), bool(stop_at_takeoff))
    t, y, status, nfev, peak = res[0], res[1], int(res[2]), int(res[3]), res[5]
    if status < 0:
        raise PlanarSimulationError(
            f"simulation of {model.name!r} failed at t = {t[-1]:.6g} s: "
            f"{STATUS_MESSAGES.get(status, status)}", status=status, t_reached=float(t[-1]))
    outs = np.empty((len(t), len(c.output_names)))
    dy = np.empty_like(y)
    c.evaluate(np.ascontiguousarray(y), p, outs, dy)
    bad = ~np.all(np.isfinite(outs), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise PlanarSimulationError(
            f"simulation of {model.name!r}: the outputs are not finite at t = {t[i]:.6g} s "
            f"(a singular configuration)", status=-3, t_reached=float(t[i]))
    grf = outs[:, c.output_names.index("grf_z")]
    if peak[0] > 0 and np.max(grf) < (1 - PEAK_RESOLUTION) * peak[0]:
        raise PlanarSimulationError(
            f"simulation of {model.name!r}: the output interval dt = {dt:g} s does not resolve the "
            f"ground reaction force: its largest value at the integrator's steps is {peak[0]:.6g} N "
            f"at t = {peak[1]:.6g} s, the output's largest is {np.max(grf):.6g} N. Reduce dt.",
            status=-5, t_reached=float(t[-1]))
    return result(model, c, t, y, outs, status, nfev)


def result(model, c, t, y, outs, status, nfev) -> PlanarResult:
    """A :class:`PlanarResult` from a compiled run's raw arrays.

    For modules that extend a planar model's derived system (extra states or
    outputs) and integrate it themselves, e.g. :mod:`runimpact.musculoskeletal`.

    Parameters
    ----------
    model : PlanarModel
        The model whose coordinates the states begin with.
    c : codegen.MassMatrixSystem
        The compiled system (its ``output_names`` name the columns of ``outs``).
    t : ndarray, shape (n,)
        Time [s].
    y : ndarray, shape (n, n_states)
        States (coordinates, then speeds, then any extra states) in SI units.
    outs : ndarray, shape (n, n_outputs)
        The system's outputs at ``t``.
    status, nfev : int
        The integrator's status and number of right-hand-side evaluations.
    """
    O = {name: outs[:, i] for i, name in enumerate(c.output_names)}
    names = model.coordinate_names
    n = len(names)
    q = {k: y[:, i] for i, k in enumerate(names)}
    u = {k: y[:, n + i] for i, k in enumerate(names)}

    def xy(a, b):
        return np.column_stack([O[a], O[b]])

    contacts = {}
    for cp in model.contacts:
        pre = f"contact.{cp.name}"
        contacts[cp.name] = ContactHistory(
            fz=O[f"{pre}.fz"], fx=O[f"{pre}.fx"], compression=O[f"{pre}.compression"],
            compression_rate=O[f"{pre}.rate"], x=O[f"{pre}.x"], z=O[f"{pre}.z"], vx=O[f"{pre}.vx"],
            s=O[f"{pre}.s"])
    segments = {}
    for s in model.segments:
        pre = f"seg.{s.name}"
        segments[s.name] = SegmentHistory(
            angle=O[f"{pre}.angle"], angular_velocity=O[f"{pre}.omega"],
            angular_acceleration=O[f"{pre}.alpha"], com=xy(f"{pre}.com_x", f"{pre}.com_z"),
            com_velocity=xy(f"{pre}.com_vx", f"{pre}.com_vz"),
            points={pn: xy(f"{pre}.{pn}.x", f"{pre}.{pn}.z") for pn in ("origin", *s.points)})
    joints = {}
    for j in model.joints:
        pre = f"joint.{j.name}"
        joints[j.name] = JointHistory(
            angle=O[f"{pre}.angle"], rate=O[f"{pre}.rate"], acceleration=O[f"{pre}.acceleration"],
            force=xy(f"{pre}.fx", f"{pre}.fz"), moment=O[f"{pre}.moment"], torque=O[f"{pre}.torque"])
    wobbling = {}
    for w in model.wobbling:
        pre = f"wob.{w.name}"
        wobbling[w.name] = WobblingHistory(
            displacement=np.column_stack([q[f"{w.name}_dx"], q[f"{w.name}_dz"]]),
            com=xy(f"{pre}.x", f"{pre}.z"), force=xy(f"{pre}.fx", f"{pre}.fz"),
            excursion=O[f"{pre}.excursion"])
    grf = O["grf_z"]
    takeoff = None
    if model.contacts:
        on = grf > 0
        idx = np.flatnonzero(on[:-1] & ~on[1:])
        if idx.size:
            takeoff = float(t[idx[0] + 1])
        if status == 1:
            takeoff = float(t[-1])
    return PlanarResult(
        t=t, q=q, u=u, grf_z=grf, grf_x=O["grf_x"], contacts=contacts,
        com=xy("com.x", "com.z"), com_velocity=xy("com.vx", "com.vz"),
        com_acceleration=xy("com.ax", "com.az"), segments=segments, joints=joints,
        wobbling=wobbling, energy={k: O[f"energy.{k}"] for k in ("kinetic", "gravity", "elastic")},
        takeoff=takeoff, status=status, nfev=nfev, outputs=O, model=model)


# ======================================================================= sweeps
# Compiled kernels, built on first use (and cached on disk by Numba): the
# initial placement of many runs, and many runs of the integrator with the
# outputs the caller needs evaluated on their grids.
_KERNELS: dict[str, object] = {}


def _place_rows(rhs, outputs, Y, P, clock, n_out, touch, iz, zidx, setvel, iux, iuz, ivx, ivz,
                VX, VZ):
    """Touchdown placement and COM velocity of every row of ``Y`` (in place).

    The arithmetic of :meth:`PlanarModel.initial_state` (which calls this
    with one row): ``z`` lowered by the lowest contact point's height, then
    the base's ``x``, ``z`` rates raised by the difference between the
    wanted and the actual COM velocity.
    """
    n = Y.shape[1]
    dy = np.empty(n)
    out = np.empty(n_out)
    for r in range(Y.shape[0]):
        if touch:
            rhs(Y[r, clock], Y[r], P[r], dy)
            outputs(Y[r], P[r], dy, out)
            zmin = out[zidx[0]]
            for k in range(1, zidx.shape[0]):
                if out[zidx[k]] < zmin:
                    zmin = out[zidx[k]]
            Y[r, iz] -= zmin
        if setvel:
            rhs(Y[r, clock], Y[r], P[r], dy)
            outputs(Y[r], P[r], dy, out)
            Y[r, iux] += VX[r] - out[ivx]
            Y[r, iuz] += VZ[r] - out[ivz]


def _sweep_rows(dopri5, rhs, grf, outputs, Y0, P, t_end, dt, rtol, atol, h_max, max_steps, stop,
                clock, n_out, rec, ext, peak_resolution, R, EMAX, EMIN, n_valid, status, nfev,
                takeoff):
    """:func:`runimpact.integrate.dopri5` for every row of ``Y0``/``P``, outputs on the grid.

    ``dopri5`` and ``peak_resolution`` are arguments, not globals, so that
    this kernel's disk cache never keeps an older integrator (Numba's cache
    follows the file that defines a function, not the functions it calls).

    For each run: the outputs ``rec`` on the grid rows (``R``), the largest
    and smallest of the outputs ``ext`` over the grid rows (``EMAX``,
    ``EMIN``), the first take-off time located by the integrator
    (``takeoff``, NaN if none), the number of grid rows, the status and the
    evaluations.  A run whose outputs are not finite gets status -3; one
    whose grid misses its GRF peak (:data:`~runimpact.integrate.PEAK_RESOLUTION`)
    status -5, as :func:`simulate` raises them.
    """
    for r in numba.prange(Y0.shape[0]):
        t, y, st, nf, ev, peak = dopri5(rhs, grf, Y0[r], P[r], t_end, dt, rtol, atol, h_max,
                                        max_steps, stop)
        m = min(t.shape[0], R.shape[1])
        # The take-off row is appended off the grid; keep grid rows only.
        if m > 1 and abs(t[m - 1] - (m - 1) * dt) > 1e-9 * dt:
            m -= 1
        dy = np.empty(Y0.shape[1])
        out = np.empty(n_out)
        for k in range(ext.shape[0]):
            EMAX[r, k] = -np.inf
            EMIN[r, k] = np.inf
        finite = True
        f_max = 0.0
        for i in range(m):
            rhs(y[i, clock], y[i], P[r], dy)
            outputs(y[i], P[r], dy, out)
            for k in range(n_out):
                if not np.isfinite(out[k]):
                    finite = False
            f = grf(y[i], P[r])
            if f > f_max:
                f_max = f
            for k in range(rec.shape[0]):
                R[r, i, k] = out[rec[k]]
            for k in range(ext.shape[0]):
                v = out[ext[k]]
                if v > EMAX[r, k]:
                    EMAX[r, k] = v
                if v < EMIN[r, k]:
                    EMIN[r, k] = v
        if st >= 0 and not finite:
            st = -3
        if st >= 0 and peak[0] > 0.0 and f_max < (1.0 - peak_resolution) * peak[0]:
            st = -5
        n_valid[r] = m
        status[r] = st
        nfev[r] = nf
        takeoff[r] = ev[0] if ev.shape[0] > 0 else np.nan


def _kernel(name: str):
    """The compiled kernel ``name`` ("place" or "sweep"), compiled or loaded on first use."""
    if name not in _KERNELS:
        from numba import types as nt
        vec, mat, i8, f8, b1 = nt.float64[::1], nt.float64[:, ::1], nt.int64, nt.float64, nt.boolean
        ivec = nt.int64[::1]
        rhs_t = nt.FunctionType(integrate.RHS_SIGNATURE)
        grf_t = nt.FunctionType(integrate.GRF_SIGNATURE)
        out_t = nt.FunctionType(codegen.OUTPUTS_DY_SIGNATURE)
        if name == "place":
            sig = nt.void(rhs_t, out_t, mat, mat, i8, i8, b1, i8, ivec, b1, i8, i8, i8, i8, vec, vec)
            _KERNELS[name] = numba.njit(sig, cache=True, error_model="numpy")(_place_rows)
        else:
            dop_t = nt.FunctionType(integrate._DOPRI5_SIGNATURE)
            sig = nt.void(dop_t, rhs_t, grf_t, out_t, mat, mat, f8, f8, f8, f8, f8, i8, b1, i8, i8,
                          ivec, ivec, f8, nt.float64[:, :, ::1], mat, mat, ivec, ivec, ivec, vec)
            _KERNELS[name] = numba.njit(sig, cache=True, parallel=True,
                                        error_model="numpy")(_sweep_rows)
    return _KERNELS[name]


def _place(model: "PlanarModel", c, Y, P, touchdown: bool, velocity) -> None:
    """Touchdown placement and COM velocity of the rows of ``Y`` (in place; see :func:`_place_rows`)."""
    if not touchdown and velocity is None:
        return
    names = model.coordinate_names
    n = len(names)
    outn = c.output_names
    if touchdown:
        iz = names.index("z")
        zidx = np.array([outn.index(f"contact.{cp.name}.z") for cp in model.contacts], dtype=np.int64)
    else:
        iz, zidx = 0, np.zeros(1, dtype=np.int64)
    if velocity is not None:
        iux, iuz = n + names.index("x"), n + names.index("z")
        vx = np.ascontiguousarray(velocity[0], dtype=float)
        vz = np.ascontiguousarray(velocity[1], dtype=float)
    else:
        iux = iuz = 0
        vx = vz = np.zeros(Y.shape[0])
    _kernel("place")(c.rhs, c.outputs, Y, P, int(c.clock), len(outn), bool(touchdown), int(iz), zidx,
                     velocity is not None, int(iux), int(iuz), outn.index("com.vx"),
                     outn.index("com.vz"), vx, vz)


@dataclass
class PlanarSweepResult(RunStatus):
    """Results of many runs of one planar model on a common time grid (SI units).

    Attributes
    ----------
    t : ndarray (m,)
        Output times [s].
    outputs : dict
        Output name -> ndarray (runs, m) on the grid (e.g. ``"grf_z"``,
        ``"grf_x"`` [N]); NaN after a run stopped (take-off or failure).
    maxima, minima : dict
        Output name -> ndarray (runs,): largest / smallest value over the
        run's grid rows (e.g. ``"contact.heel.compression"`` [m]); NaN for
        a failed run.
    n_valid : ndarray (runs,)
        Grid rows of each run (a failed run keeps the rows it computed
        before it failed).
    status : ndarray (runs,)
        Integrator status of each run (negative: failed; see
        :data:`~runimpact.integrate.STATUS_MESSAGES` and :attr:`messages`).
    nfev : ndarray (runs,)
        Right-hand-side evaluations of each run.
    takeoff : ndarray (runs,)
        First time the total vertical GRF fell to zero after contact [s],
        located by bisection on the integrator's dense output; NaN if the
        run did not take off.
    params : dict
        Swept parameter name -> ndarray (runs,) [SI].
    initial : dict
        Swept initial conditions -> ndarray (runs,): ``"q0.<coordinate>"``,
        ``"u0.<coordinate>"`` [m, rad, m/s, rad/s], ``"com_velocity.x"``,
        ``"com_velocity.z"`` [m/s].
    states : ndarray (runs, n_state)
        Initial state of every run (as :meth:`PlanarModel.initial_state`).
    model : PlanarModel
    """

    t: np.ndarray
    outputs: dict
    maxima: dict
    minima: dict
    n_valid: np.ndarray
    status: np.ndarray
    nfev: np.ndarray
    takeoff: np.ndarray
    params: dict
    initial: dict
    states: np.ndarray
    model: PlanarModel

    def __len__(self):
        return int(self.status.shape[0])

    @property
    def grf_z(self) -> np.ndarray:
        """Vertical GRF [N] (runs, m), if recorded."""
        return self.outputs["grf_z"]

    @property
    def grf_x(self) -> np.ndarray:
        """Horizontal GRF [N] (runs, m), if recorded."""
        return self.outputs["grf_x"]

    def curve(self, i: int, name: str = "grf_z"):
        """``(t, values)`` of run ``i`` without padding."""
        k = int(self.n_valid[i])
        return self.t[:k], self.outputs[name][i, :k]

    def max_compression(self, contact: str) -> np.ndarray:
        """Largest vertical compression of a contact point in each run [m]."""
        return self.maxima[f"contact.{contact}.compression"]

    def max_horizontal(self, contact: str) -> np.ndarray:
        """Largest horizontal displacement ``|s|`` of a contact point in each run [m]."""
        name = f"contact.{contact}.s"
        return np.maximum(self.maxima[name], -self.minima[name])

    def max_excursion(self, wobbling: str) -> np.ndarray:
        """Largest excursion of a wobbling mass from its rest position in each run [m]."""
        return self.maxima[f"wob.{wobbling}.excursion"]

    def foot_displacements(self, contacts=None) -> tuple[np.ndarray, np.ndarray]:
        """Largest horizontal and vertical displacement of any of ``contacts`` [m].

        Parameters
        ----------
        contacts : sequence of str, optional
            Contact point names (default every contact point of the model).

        Returns
        -------
        d_horizontal, d_vertical : ndarray (runs,)
            ``max |s|`` and ``max compression`` over the points and the run
            [m]: the ``d`` of Allen et al.'s foot penalty
            (:func:`runimpact.matching.foot_penalty`).
        """
        names = [cp.name for cp in self.model.contacts] if contacts is None else list(contacts)
        if not names:
            raise ValueError("the model has no contact points")
        dv = np.max([self.max_compression(c) for c in names], axis=0)
        dh = np.max([self.max_horizontal(c) for c in names], axis=0)
        return dh, dv


_ERRORS = ("raise", "warn", "ignore")


def _did_you_mean(kind: str, name, known) -> str:
    import difflib
    close = difflib.get_close_matches(str(name), list(known), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"unknown {kind} {name!r}{hint}"


def _column(label: str, v) -> np.ndarray:
    try:
        a = np.atleast_1d(np.asarray(v, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"values of {label!r} must be numbers, got {v!r:.80}") from None
    if a.ndim != 1:
        raise ValueError(f"values of {label!r} must be a scalar or a 1-D array, got shape {a.shape}")
    return a


def sweep(model: PlanarModel, params: Mapping[str, object] | None = None, t_end: float = 0.3, *,
          q0: Mapping[str, object] | None = None, u0: Mapping[str, object] | None = None,
          com_velocity=None, touchdown: bool = False,
          outputs: tuple | list = ("grf_z", "grf_x"), extremes: tuple | list | None = None,
          dt: float = 1e-4, rtol: float = 1e-8, atol: float = 1e-10, h_max: float = 1e-3,
          max_steps: int = 2_000_000, stop_at_takeoff: bool = False, errors: str = "raise",
          progress=None, memory_limit: float = 2 * 1024 ** 3) -> PlanarSweepResult:
    """Simulate a planar model for many parameter sets and initial conditions in one compiled loop.

    Run ``r`` is :func:`simulate` of ``model.with_params(**{k: v[r]})`` with
    the initial conditions of run ``r`` (same integrator, same steps: equal
    to rounding, ``tests/test_planar.py``).  The runs go to a compiled,
    parallel kernel (``numba.prange`` over the runs; ``numba.set_num_threads``
    limits the cores) in chunks of about 0.2 s, so that Ctrl-C stops a long
    sweep within about a second and ``progress`` can report.  Only the
    requested outputs are kept, on the grid, with the largest and smallest
    value of the ``extremes`` over each run.

    Parameters
    ----------
    model : PlanarModel
    params : mapping, optional
        Model parameter name -> values [SI] (arrays of equal length;
        scalars broadcast).  Any named parameter (contact laws, couplings,
        joint springs, segment geometry and masses); drive splines are not
        swept (use :meth:`PlanarModel.with_drives` and another sweep).
    t_end : float
        Largest simulated time [s]; every spline must cover ``[0, t_end]``.
    q0, u0 : mapping, optional
        Coordinate name -> initial value [m or rad] / rate [m/s or rad/s],
        scalars or arrays (one value per run), as in :func:`simulate`.
    com_velocity : (vx, vz), optional
        Whole-body COM velocity at t = 0 [m/s], scalars or arrays.
    touchdown : bool
        Lower the base so that the lowest contact point is at the ground
        at t = 0 (each run with its own geometry).
    outputs : sequence of str
        Outputs kept on the grid (names of ``model.compiled().output_names``:
        ``"grf_z"``, ``"grf_x"``, ``"seg.<segment>.angle"``, ``"com.z"``, ...).
    extremes : sequence of str, optional
        Outputs whose largest and smallest value over each run are kept;
        default every contact point's compression and horizontal
        displacement ``s`` and every wobbling mass's excursion.
    dt, rtol, atol, h_max, max_steps, stop_at_takeoff
        As in :func:`simulate`.
    errors : {"raise", "warn", "ignore"}
        What a failed run does: raise :class:`PlanarSimulationError` (its
        ``result`` holds the whole :class:`PlanarSweepResult`, good runs
        intact), issue a ``RuntimeWarning``, or nothing.  Whatever the
        choice, every run's status and message are in the result.
    progress : callable, optional
        ``progress(done, total)`` after each chunk.
    memory_limit : float
        Largest memory the outputs may take [bytes]; a larger sweep is
        refused before it starts.

    Returns
    -------
    PlanarSweepResult

    Raises
    ------
    ValueError
        For an unknown parameter, coordinate or output (with a did-you-mean
        hint), an invalid value (the message names the run), arrays of
        different lengths, invalid settings, or outputs above
        ``memory_limit``.
    PlanarSimulationError
        If a run fails and ``errors="raise"``.
    """
    import time as _time

    _settings(t_end, dt, rtol, atol, h_max)
    if errors not in _ERRORS:
        raise ValueError(f"errors must be one of {_ERRORS}, got {errors!r}")
    if not isinstance(max_steps, (int, np.integer)) or isinstance(max_steps, bool) or max_steps < 1:
        raise ValueError(f"max_steps must be a positive integer, got {max_steps!r}")
    model.check_time(float(t_end))
    params = dict(params or {})
    known = {p.name: p for p in model.parameters}
    for k in params:
        if k not in known:
            raise ValueError(f"model {model.name!r}: " + _did_you_mean("parameter", k, known))
    names = model.coordinate_names
    columns: dict[str, np.ndarray] = {}
    for k, v in params.items():
        columns[k] = _column(k, v)
    init: dict[str, np.ndarray] = {}
    for label, d in (("q0", q0), ("u0", u0)):
        for k, v in dict(d or {}).items():
            if k not in names:
                raise ValueError(f"parameter {label!r}: " + _did_you_mean("coordinate", k, names)
                                 + f"; the coordinates are {names}")
            init[f"{label}.{k}"] = _column(f"{label}[{k!r}]", v)
    if com_velocity is not None:
        try:
            vx, vz = com_velocity
        except (TypeError, ValueError):
            raise ValueError(f"com_velocity must be a pair (vx, vz) [m/s], got {com_velocity!r}") from None
        init["com_velocity.x"] = _column("com_velocity[0] (vx)", vx)
        init["com_velocity.z"] = _column("com_velocity[1] (vz)", vz)
        if model.base.fixed:
            raise ValueError("parameter 'com_velocity' needs a free base (Base(fixed=False))")
    if touchdown:
        if model.base.fixed:
            raise ValueError("parameter 'touchdown' needs a free base (Base(fixed=False))")
        if not model.contacts:
            raise ValueError("parameter 'touchdown' needs contact points")
    allcols = {**columns, **init}
    lengths = {len(a) for a in allcols.values() if len(a) != 1}
    if len(lengths) > 1:
        raise ValueError(f"swept arrays differ in length: { {k: len(a) for k, a in allcols.items()} }")
    runs = lengths.pop() if lengths else 1
    for k, a in allcols.items():
        if not np.all(np.isfinite(a)):
            r = int(np.flatnonzero(~np.isfinite(a))[0])
            raise ValueError(f"run {r}: {k!r} must be finite, got {a[r]!r}")
    columns = {k: np.broadcast_to(a, (runs,)).copy() for k, a in columns.items()}
    init = {k: np.broadcast_to(a, (runs,)).copy() for k, a in init.items()}

    c = model.compiled()
    outn = list(c.output_names)
    if extremes is None:
        extremes = [f"contact.{cp.name}.{q}" for cp in model.contacts for q in ("compression", "s")]
        extremes += [f"wob.{w.name}.excursion" for w in model.wobbling]
    outputs, extremes = list(outputs), list(extremes)
    for o in outputs + extremes:
        if o not in outn:
            raise ValueError(f"model {model.name!r}: " + _did_you_mean("output", o, outn))
    n_grid = int(np.floor(float(t_end) / float(dt) + 1e-9)) + 1
    need = 8.0 * runs * (n_grid * len(outputs) + 2 * len(extremes) + c.n_state)
    if need > memory_limit:
        raise ValueError(f"the sweep's outputs would take {need / 1024 ** 3:.2f} GiB ({runs} runs x "
                         f"{n_grid} samples x {len(outputs)} outputs), more than memory_limit = "
                         f"{memory_limit / 1024 ** 3:.2f} GiB: split the sweep, raise dt or keep "
                         f"fewer outputs")

    # Parameter vectors: the model's, with the swept named parameters set.
    base = model.parameter_vector()
    P = np.repeat(base[None, :], runs, axis=0)
    pnames = c.param_names
    for k, a in columns.items():
        P[:, pnames.index(k)] = a
    # Validate every run's values (the message names the run).
    if columns:
        vals0 = model.values()
        touched = set(columns)
        laws = []
        for cp in model.contacts:
            for law in (cp.vertical, cp.horizontal):
                if law is not None:
                    if set(law.parameters) & touched:
                        laws.append(law)
        for r in range(runs):
            try:
                for k, a in columns.items():
                    known[k].checked(a[r])
                if laws:
                    vals = dict(vals0)
                    vals.update({k: float(a[r]) for k, a in columns.items()})
                    for law in laws:
                        law.validate(vals)
            except ValueError as err:
                raise ValueError(f"run {r}: {err}") from None
    # Initial states: coordinates and rates, then touchdown placement and COM velocity.
    n = len(names)
    Y0 = np.zeros((runs, c.n_state))
    for i, k in enumerate(names):
        if f"q0.{k}" in init:
            Y0[:, i] = init[f"q0.{k}"]
        if f"u0.{k}" in init:
            Y0[:, n + i] = init[f"u0.{k}"]
    vel = (init["com_velocity.x"], init["com_velocity.z"]) if com_velocity is not None else None
    _place(model, c, Y0, P, bool(touchdown), vel)

    rec = np.array([outn.index(o) for o in outputs], dtype=np.int64)
    ext = np.array([outn.index(o) for o in extremes], dtype=np.int64)
    R = np.full((runs, n_grid, len(outputs)), np.nan)
    EMAX = np.full((runs, len(extremes)), np.nan)
    EMIN = np.full((runs, len(extremes)), np.nan)
    n_valid = np.zeros(runs, dtype=np.int64)
    status = np.zeros(runs, dtype=np.int64)
    nfev = np.zeros(runs, dtype=np.int64)
    takeoff = np.full(runs, np.nan)
    kern = _kernel("sweep")
    args = (float(t_end), float(dt), float(rtol), float(atol), float(h_max), int(max_steps),
            bool(stop_at_takeoff), int(c.clock), len(outn), rec, ext, float(PEAK_RESOLUTION))
    done = 0
    chunk = max(1, 2 * numba.get_num_threads())
    while done < runs:
        stop = min(runs, done + chunk)
        t0 = _time.perf_counter()
        kern(integrate.dopri5, c.rhs, c.grf, c.outputs, Y0[done:stop], P[done:stop], *args, R[done:stop],
             EMAX[done:stop], EMIN[done:stop], n_valid[done:stop], status[done:stop],
             nfev[done:stop], takeoff[done:stop])
        per_run = max(_time.perf_counter() - t0, 1e-6) / (stop - done)
        chunk = int(min(max(1, 2 * (stop - done)), max(1.0, 0.2 / per_run)))
        done = stop
        if progress is not None:
            progress(done, runs)
    failed = status < 0
    EMAX[failed] = np.nan          # a failed run's extremes are never mistaken for a whole run's
    EMIN[failed] = np.nan
    result = PlanarSweepResult(
        t=np.arange(n_grid) * float(dt), outputs={o: R[:, :, i] for i, o in enumerate(outputs)},
        maxima={o: EMAX[:, i] for i, o in enumerate(extremes)},
        minima={o: EMIN[:, i] for i, o in enumerate(extremes)}, n_valid=n_valid, status=status,
        nfev=nfev, takeoff=takeoff, params=columns, initial=init, states=Y0, model=model)
    if failed.any():
        by = {}
        for r in np.flatnonzero(failed):
            by.setdefault(int(status[r]), []).append(int(r))
        parts = [f"{STATUS_MESSAGES.get(k, k)} (runs {v[:10]}{'...' if len(v) > 10 else ''})"
                 for k, v in sorted(by.items())]
        msg = f"sweep of {model.name!r}: {int(failed.sum())} of {runs} runs failed: " + "; ".join(parts)
        if errors == "raise":
            raise PlanarSimulationError(msg, status=status, result=result)
        if errors == "warn":
            warnings.warn(msg, RuntimeWarning, stacklevel=2)
    return result
