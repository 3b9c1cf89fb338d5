"""Models of the body at impact, declared once and derived with SymPy.

Conventions (stated once, for the whole library)
------------------------------------------------
- SI units everywhere: mass [kg], stiffness [N/m], damping [N s/m],
  displacement [m], velocity [m/s], force [N], time [s].
- Vertical displacements ``x_i`` of a mass--spring--damper (MSD) model are
  positive **downward**, zero at touchdown, as in the review
  (Nikooyan & Zadpoor 2011) and Liu & Nigg (2000).  All springs are
  unstretched at touchdown (free flight) and every mass moves down at its
  touchdown velocity.  The vertical ground reaction force (GRF) is reported
  positive **upward** (the force the ground exerts on the body).
- The compression of an element joining a lower body ``i`` (or the ground)
  and an upper body ``j`` is ``x_j - x_i`` (``x_ground = 0``): positive when
  the element is shortened.

An :class:`MSDModel` is a list of :class:`Body` and of elements
(:class:`Spring`, :class:`Damper`, :class:`Contact`) joining two bodies or a
body and the ground.  :meth:`MSDModel.equations` derives, with Lagrange's
equations and a Rayleigh dissipation function,

.. math:: M \\ddot X + C \\dot X + K X = W,

where ``W`` holds the weights and the forces of the nonlinear contact
elements.  Nothing is typed by hand: the matrices follow from the topology.

:class:`SpringMassRunner` is the 2-D spring-mass ("SLIP") running model; its
equations are nonlinear in the coordinates.

Both kinds of model expose :meth:`system`, the first-order system handed to
the code generator (:mod:`runimpact.codegen`) and the integrator.

Model transforms build a variant of a declared MSD model, validated and
with a note saying what was changed: :func:`with_gravity` (weights on or
off), :func:`with_preload` (:class:`PreloadedMSDModel`: springs at a fraction
of their static deflection, :func:`static_deflection`, at touchdown instead
of unstretched), :func:`rigid_link` (two bodies merged by an infinitely stiff
link) and :func:`mass_on_contact` (the one-body impact test: a mass striking
a contact law).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import sympy as sm

from .checks import finite
from .constants import G
from .contact import ContactLaw, LinearContact

__all__ = [
    "GROUND",
    "Parameter",
    "Body",
    "Spring",
    "Damper",
    "Contact",
    "Equations",
    "System",
    "MSDModel",
    "SpringMassRunner",
    "with_gravity",
    "PreloadedMSDModel",
    "static_deflection",
    "with_preload",
    "rigid_link",
    "mass_on_contact",
]

GROUND = "ground"

#: Largest downward displacement of a body from its touchdown position [m]
#: beyond which a simulated motion is reported as meaningless for a runner
#: (a body of 1.8 m cannot sink a metre into its legs and the ground).
MAX_BODY_DISPLACEMENT = 1.0

#: Smallest leg length of the spring-mass model, as a fraction of its rest
#: length L0, before its motion is reported as meaningless for a runner.
MIN_LEG_FRACTION = 0.5


@dataclass(frozen=True)
class Parameter:
    """A model parameter with its value in SI units.

    Parameters
    ----------
    name : str
        Symbol name, e.g. ``"k1"``.
    value : float or None
        Value in SI units; ``None`` when the source does not give it
        (simulation then refuses to run until it is supplied).
    unit : str
        SI unit, e.g. ``"N/m"``.
    description : str
        What the parameter is.
    minimum : float or None
        Smallest allowed value (inclusive unless ``strict``).
    strict : bool
        Whether ``minimum`` itself is excluded (masses must be > 0).
    maximum : float or None
        Largest allowed value (exclusive: a leg angle must stay below pi/2).
    """

    name: str
    value: float | None
    unit: str
    description: str = ""
    minimum: float | None = None
    strict: bool = False
    maximum: float | None = None

    def checked(self, value) -> float:
        """Return ``value`` as float or raise ``ValueError`` naming the parameter."""
        if value is None:
            raise ValueError(
                f"parameter {self.name!r} ({self.description}) has no value: "
                f"the source does not give it; pass {self.name}=... [{self.unit}]")
        v = finite(f"parameter {self.name!r}", value)
        if self.minimum is not None:
            bad = v <= self.minimum if self.strict else v < self.minimum
            if bad:
                op = ">" if self.strict else ">="
                raise ValueError(
                    f"parameter {self.name!r} ({self.description}) must be {op} {self.minimum} "
                    f"[{self.unit}], got {v!r}")
        if self.maximum is not None and v >= self.maximum:
            raise ValueError(
                f"parameter {self.name!r} ({self.description}) must be < {self.maximum:.6g} "
                f"[{self.unit}], got {v!r}")
        return v


@dataclass(frozen=True)
class Body:
    """A point mass moving vertically.

    Parameters
    ----------
    name : str
        Body name, also the name of its coordinate's index, e.g. ``"m1"``.
    mass : str
        Name of the mass parameter, m [kg].
    label : str
        What the mass represents ("lower-body rigid mass").
    """

    name: str
    mass: str
    label: str = ""


@dataclass(frozen=True)
class Spring:
    """Linear spring joining ``lower`` (a body or the ground) and ``upper``.

    Parameters
    ----------
    k : str
        Name of the stiffness parameter, k [N/m].
    lower, upper : str
        Body names; ``lower`` may be :data:`GROUND`.
    """

    k: str
    lower: str
    upper: str


@dataclass(frozen=True)
class Damper:
    """Linear (viscous) damper joining ``lower`` and ``upper``.

    Parameters
    ----------
    c : str
        Name of the damping parameter, c [N s/m].
    lower, upper : str
        Body names; ``lower`` may be :data:`GROUND`.
    """

    c: str
    lower: str
    upper: str


@dataclass(frozen=True)
class Contact:
    """Unilateral contact element (a :class:`~runimpact.contact.ContactLaw`).

    Parameters
    ----------
    force : str
        Name of the force symbol in ``W``, e.g. ``"F_g"`` [N].
    lower, upper : str
        Body names; ``lower`` is usually :data:`GROUND`.
    law : ContactLaw
        The force law of compression and compression rate.
    """

    force: str
    lower: str
    upper: str
    law: ContactLaw


@dataclass
class Equations:
    """Equations of motion ``M X'' + C X' + K X = W`` (SymPy).

    Attributes
    ----------
    M, C, K : sympy.Matrix
        Mass [kg], damping [N s/m] and stiffness [N/m] matrices.
    W : sympy.Matrix
        Weights and contact forces [N].
    q : list of sympy.Symbol
        Coordinates, x_i [m] (downward, zero at touchdown).
    """

    M: sm.Matrix
    C: sm.Matrix
    K: sm.Matrix
    W: sm.Matrix
    q: list

    def residual(self, qdd=None, qd=None):
        """``M X'' + C X' + K X - W`` for symbols ``X''``, ``X'``."""
        n = len(self.q)
        qdd = sm.Matrix(qdd if qdd is not None else sm.symbols(f"a1:{n + 1}"))
        qd = sm.Matrix(qd if qd is not None else sm.symbols(f"v1:{n + 1}"))
        return self.M * qdd + self.C * qd + self.K * sm.Matrix(self.q) - self.W


@dataclass
class System:
    """First-order system handed to the code generator.

    Attributes
    ----------
    q, u : list of sympy.Symbol
        Coordinates [m] and their rates [m/s]; the state is ``(q, u)``.
    qdd : list of sympy expressions
        Accelerations du/dt [m/s^2].
    outputs : dict
        Output name -> expression (``"grf"`` first, [N]; element forces [N]).
    params : list of sympy.Symbol
        Parameters in the order of the numeric parameter vector.
    """

    q: list
    u: list
    qdd: list
    outputs: dict
    params: list


def _sym(name: str) -> sm.Symbol:
    return sm.Symbol(name, real=True)


@dataclass(frozen=True)
class _Declared:
    """What every model carries besides its dynamics."""

    name: str
    title: str
    parameters: tuple
    citation: str
    source: str
    sketch: str
    notes: tuple

    # -- parameters ---------------------------------------------------------
    @property
    def params(self) -> dict[str, float | None]:
        """Parameter name -> value [SI units]."""
        return {p.name: p.value for p in self.parameters}

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(f"model {self.name!r} has no parameter {name!r}; "
                       f"it has {[p.name for p in self.parameters]}")

    def with_params(self, **values):
        """A copy with some parameter values replaced (validated)."""
        known = {p.name: p for p in self.parameters}
        unknown = sorted(set(values) - set(known))
        if unknown:
            close = {u: difflib.get_close_matches(u, list(known), n=1) for u in unknown}
            hint = "; ".join(f"did you mean {c[0]!r} for {u!r}?" for u, c in close.items() if c)
            raise ValueError(f"model {self.name!r} has no parameter(s) {unknown}"
                             f"{' (' + hint + ')' if hint else ''}; "
                             f"its parameters are {sorted(known)}")
        new = tuple(dataclasses.replace(p, value=known[p.name].checked(values[p.name]))
                    if p.name in values else p for p in self.parameters)
        model = dataclasses.replace(self, parameters=new)
        return model

    def values(self) -> dict[str, float]:
        """All parameter values, validated (raises for missing or bad ones)."""
        vals = {p.name: p.checked(p.value) for p in self.parameters}
        self._validate_laws(vals)
        return vals

    def _validate_laws(self, vals):
        pass

    def parameter_vector(self, overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """Numeric parameter vector in :attr:`System.params` order."""
        model = self.with_params(**overrides) if overrides else self
        vals = model.values()
        return np.array([vals[s.name] for s in self.system().params], dtype=float)

    def draw(self, ax=None, **options):
        """Draw the model's schematic from its declaration (:func:`runimpact.schematic.draw`).

        Masses, springs, dampers and contacts, labelled with their parameter
        names, placed from the same topology that :meth:`equations` derives
        the equations from.  ``options`` are those of
        :func:`runimpact.schematic.draw`; returns the matplotlib Axes.
        """
        from .schematic import draw

        return draw(self, ax=ax, **options)

    def symbol(self, name: str) -> sm.Symbol:
        """The SymPy symbol of a parameter, coordinate or contact force."""
        return _sym(name)

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r}: {self.title}>"


@dataclass(frozen=True, repr=False)
class MSDModel(_Declared):
    """A vertical mass--spring--damper model.

    Parameters
    ----------
    name, title : str
        Catalogue name and human-readable title.
    bodies : tuple of Body
        Bodies, lowest first (``x_1`` is the body nearest the ground).
    elements : tuple of Spring, Damper, Contact
        The connections.
    parameters : tuple of Parameter
        Every parameter with its value [SI].
    touchdown_velocity : tuple of str
        For each body, the parameter name of its downward touchdown
        velocity, v_i(0) [m/s].
    gravity : bool
        Whether weights act (Mizrahi & Susak's model has none).
    citation, source : str
        Bibliography key(s) and the table the values come from.
    sketch : str
        ASCII drawing of the model.
    notes : tuple of str
        Caveats (inconsistent printed values, assumptions).
    """

    bodies: tuple = ()
    elements: tuple = ()
    touchdown_velocity: tuple = ()
    gravity: bool = True

    def __post_init__(self):
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError(f"model {self.name!r}: duplicate body names {names}")
        known = set(names) | {GROUND}
        plist = [p.name for p in self.parameters]
        dup = sorted({n for n in plist if plist.count(n) > 1})
        if dup:
            raise ValueError(f"model {self.name!r}: duplicate parameter name(s) {dup}")
        pnames = set(plist)
        # Coordinates, rates, accelerations, time and contact forces are SymPy
        # symbols too: a parameter of the same name would merge with them.
        n = len(self.bodies)
        reserved = {f"{c}{i + 1}": what for i in range(n)
                    for c, what in (("x", "a coordinate"), ("v", "a velocity"),
                                    ("a", "an acceleration"))}
        reserved["t"] = "time"
        reserved.update({el.force: "a contact force" for el in self.elements
                         if isinstance(el, Contact)})
        clash = sorted(pn for pn in pnames if pn in reserved)
        if clash:
            raise ValueError(f"model {self.name!r}: parameter name(s) {clash} are taken by "
                             f"{', '.join(reserved[c] for c in clash)} of the equations; "
                             f"rename the parameter(s)")
        for el in self.elements:
            for end in (el.lower, el.upper):
                if end not in known:
                    raise ValueError(f"model {self.name!r}: element {el} joins unknown body {end!r}")
            if el.lower == el.upper:
                raise ValueError(f"model {self.name!r}: element {el} joins {el.lower!r} to itself")
            needed = el.law.parameters if isinstance(el, Contact) else (getattr(el, "k", None) or el.c,)
            for n in needed:
                if n not in pnames:
                    raise ValueError(f"model {self.name!r}: element {el} uses undeclared parameter {n!r}")
        for b in self.bodies:
            if b.mass not in pnames:
                raise ValueError(f"model {self.name!r}: body {b.name!r} uses undeclared mass {b.mass!r}")
        if len(self.touchdown_velocity) != len(self.bodies):
            raise ValueError(f"model {self.name!r}: give one touchdown velocity per body")
        if self.gravity and "g" not in pnames:
            raise ValueError(f"model {self.name!r}: gravity needs a parameter 'g'")

    # -- topology -----------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of bodies (degrees of freedom)."""
        return len(self.bodies)

    @property
    def coordinates(self) -> list:
        """Coordinate symbols x_1..x_n [m] (downward, zero at touchdown)."""
        return [_sym(f"x{i + 1}") for i in range(self.n)]

    @property
    def rates(self) -> list:
        """Velocity symbols v_1..v_n [m/s] (downward)."""
        return [_sym(f"v{i + 1}") for i in range(self.n)]

    @property
    def contacts(self) -> list:
        return [e for e in self.elements if isinstance(e, Contact)]

    def _position(self, body, q):
        if body == GROUND:
            return sm.Integer(0)
        return q[[b.name for b in self.bodies].index(body)]

    def compression(self, element, q):
        """Compression of ``element`` [m]: ``x_upper - x_lower``."""
        return self._position(element.upper, q) - self._position(element.lower, q)

    def _validate_laws(self, vals):
        for el in self.contacts:
            el.law.validate(vals)

    # -- derivation ---------------------------------------------------------
    def _lagrange(self, q, u, a, contact_force):
        """Residuals of Lagrange's equations with Rayleigh dissipation.

        ``contact_force(element, delta, rate)`` gives the force of each
        contact element (a symbol, or its law).  Springs and dampers in
        ``self.elements`` enter through V and R.
        """
        t = sm.Symbol("t")
        qt = [sm.Function(f"X{i}")(t) for i in range(self.n)]
        sym = self.symbol
        T = sum(sm.Rational(1, 2) * sym(b.mass) * qi.diff(t) ** 2 for b, qi in zip(self.bodies, qt))
        V = sm.Integer(0)
        R = sm.Integer(0)
        for el in self.elements:
            if isinstance(el, Spring):
                V += sm.Rational(1, 2) * sym(el.k) * self.compression(el, qt) ** 2
            elif isinstance(el, Damper):
                R += sm.Rational(1, 2) * sym(el.c) * self.compression(el, qt).diff(t) ** 2
        if self.gravity:
            V -= sum(sym(b.mass) * sym("g") * qi for b, qi in zip(self.bodies, qt))
        # Generalised forces of the contact elements: Q_i = -F d(delta)/d(x_i).
        Q = [sm.Integer(0)] * self.n
        for el in self.contacts:
            delta_t = self.compression(el, qt)
            F = contact_force(el, delta_t, delta_t.diff(t))
            for i, qi in enumerate(qt):
                Q[i] -= F * delta_t.diff(qi)
        L = T - V
        eqs = [L.diff(qi.diff(t)).diff(t) - L.diff(qi) + R.diff(qi.diff(t)) - Qi
               for qi, Qi in zip(qt, Q)]
        subs = {}
        for qi, xi, ui, ai in zip(qt, q, u, a):
            subs[qi.diff(t, 2)] = ai
            subs[qi.diff(t)] = ui
        sub2 = dict(zip(qt, q))
        return [sm.expand(e.subs(subs).subs(sub2)) for e in eqs]

    def equations(self) -> Equations:
        """Derive ``M, C, K, W`` (SymPy) from the topology.

        The equations hold during stance.  Linear ground contacts
        (:class:`~runimpact.contact.LinearContact`) are written, as the
        sources write them, as a spring in ``K`` and a damper in ``C``;
        nonlinear contact forces appear in ``W`` by their symbol (``F_g``).

        Returns
        -------
        Equations
        """
        q, u = self.coordinates, self.rates
        a = [_sym(f"a{i + 1}") for i in range(self.n)]
        sym = self.symbol

        def force(el, delta, rate):
            if el.law.linear:
                return sym(el.law.param("k")) * delta + sym(el.law.param("c")) * rate
            return sym(el.force)

        res = sm.Matrix(self._lagrange(q, u, a, force))
        M = res.jacobian(a)
        C = res.jacobian(u)
        K = res.jacobian(q)
        W = -(res - M * sm.Matrix(a) - C * sm.Matrix(u) - K * sm.Matrix(q))
        W = W.applyfunc(sm.expand)
        for Mat in (M, C, K):
            if any(e.free_symbols & set(q + u + a) for e in Mat):
                raise ValueError(f"model {self.name!r} is not linear in its springs and dampers")
        return Equations(M=M, C=C, K=K, W=W, q=q)

    def system(self) -> System:
        """First-order system with every contact force replaced by its law."""
        q, u = self.coordinates, self.rates
        a = [_sym(f"a{i + 1}") for i in range(self.n)]
        sym = self.symbol
        symbols = {p.name: sym(p.name) for p in self.parameters}
        forces = {}

        def force(el, delta, rate):
            F = sym(el.force)
            forces[el.force] = (el, F)
            return F

        res = sm.Matrix(self._lagrange(q, u, a, force))
        M = res.jacobian(a)
        rest = res - M * sm.Matrix(a)
        qdd = list(M.LUsolve(-rest)) if not M.is_diagonal() else [-rest[i] / M[i, i] for i in range(self.n)]
        laws = {}
        for name, (el, F) in forces.items():
            delta = self.compression(el, q)
            rate = self.compression(el, u)
            laws[F] = el.law.expression(delta, rate, symbols)
        outputs = {"grf": sm.Integer(0)}
        for el in self.elements:
            if isinstance(el, Contact):
                name, F = el.force, laws[sym(el.force)]
            elif isinstance(el, Spring):
                name, F = f"spring_{el.k}", sym(el.k) * self.compression(el, q)
            else:
                name, F = f"damper_{el.c}", sym(el.c) * self.compression(el, u)
            outputs[name] = F
            # The ground reaction is the sum of the forces of every element
            # attached to the ground: an element compressed above the ground
            # pushes the body up; one hung below it (upper end the ground)
            # pulls it down.
            if el.lower == GROUND:
                outputs["grf"] += F
            elif el.upper == GROUND:
                outputs["grf"] -= F
        qdd = [e.subs(laws) for e in qdd]
        params = [sym(p.name) for p in self.parameters]
        return System(q=q, u=u, qdd=qdd, outputs=outputs, params=params)

    def implausible(self, result) -> list[str]:
        """Why a simulated motion is meaningless for a runner (empty if it is not).

        A body that moves more than :data:`MAX_BODY_DISPLACEMENT` below its
        touchdown position is reported: the equations allow it (a weak
        contact lets the body sink), but no runner does.

        Parameters
        ----------
        result : runimpact.SimulationResult

        Returns
        -------
        list of str
        """
        return self.implausible_extremes(np.max(result.x, axis=0), self.values())

    def implausible_extremes(self, x_max, values) -> list[str]:
        """:meth:`implausible` from each body's largest displacement only.

        Parameters
        ----------
        x_max : array_like, shape (n,)
            Largest downward displacement of each body [m].
        values : mapping
            Parameter values [SI units].

        Returns
        -------
        list of str
        """
        out = []
        for name, d in zip(self.body_names, np.asarray(x_max, dtype=float)):
            if d > MAX_BODY_DISPLACEMENT:
                out.append(f"body {name!r} moved {d:.3g} m below its touchdown position (more "
                           f"than {MAX_BODY_DISPLACEMENT:g} m): the model's elements do not hold "
                           f"the body up; check its stiffnesses")
        return out

    def initial_state(self, values: Mapping[str, float]) -> np.ndarray:
        """State at touchdown: zero displacements, touchdown velocities [m/s]."""
        v0 = [values[name] for name in self.touchdown_velocity]
        return np.concatenate([np.zeros(self.n), np.asarray(v0, dtype=float)])

    @property
    def body_names(self) -> list[str]:
        return [b.name for b in self.bodies]


@dataclass(frozen=True, repr=False)
class SpringMassRunner(_Declared):
    """2-D spring-mass model of running (Blickhan 1989; McMahon & Cheng 1990).

    A point mass ``m`` [kg] on a massless leg spring ``k_leg`` [N/m] of rest
    length ``L0`` [m].  At touchdown the leg is at angle ``theta0`` [rad] from
    the vertical, the foot ahead of the mass; the foot stays fixed during
    stance and stance ends when the leg is back to ``L0``.

    Coordinates: ``x`` forward and ``y`` **downward**, both zero at touchdown
    (the library's vertical convention).  The equations of stance are

    .. math:: m \\ddot{\\mathbf r} = k (L_0 - |\\mathbf r|)\\,\\hat{\\mathbf r} + m g \\hat{\\mathbf y},

    where ``r`` runs from the foot to the mass.  Outputs: ``grf`` (vertical,
    upward positive) and ``grf_x`` (horizontal, forward positive) [N].

    ::

            m  o  ->  vx
              /
        k_leg/  L0, theta0 from vertical
            /
        ---*-------- ground (foot fixed during stance)
    """

    def system(self) -> System:
        sym = self.symbol
        x, y = _sym("x1"), _sym("x2")
        vx, vy = _sym("v1"), _sym("v2")
        m, k, L0, th, g = (sym(n) for n in ("m", "k_leg", "L0", "theta0", "g"))
        # Foot position relative to the touchdown position of the mass.
        fx, fy = L0 * sm.sin(th), L0 * sm.cos(th)
        rx, ry = x - fx, y - fy
        L = sm.sqrt(rx ** 2 + ry ** 2)
        F = sm.Max(0, k * (L0 - L))          # leg force, compression only [N]
        ax = F * rx / L / m
        ay = F * ry / L / m + g
        outputs = {"grf": -F * ry / L, "grf_x": F * rx / L, "leg_length": L, "leg_force": F}
        params = [sym(p.name) for p in self.parameters]
        return System(q=[x, y], u=[vx, vy], qdd=[ax, ay], outputs=outputs, params=params)

    def equations(self) -> Equations:
        """Lagrange's equations of stance in ``(x, y)``: M, forcing in W.

        The leg spring is nonlinear in the coordinates, so ``C = K = 0`` and
        all forces are in ``W``.
        """
        s = self.system()
        m = self.symbol("m")
        M = sm.diag(m, m)
        W = sm.Matrix([m * e for e in s.qdd])
        z = sm.zeros(2, 2)
        return Equations(M=M, C=z, K=z, W=W, q=s.q)

    def initial_state(self, values):
        return np.array([0.0, 0.0, values["vx0"], values["vy0"]])

    def implausible(self, result) -> list[str]:
        """Why a simulated stance is meaningless for a runner (empty if it is not).

        Reported: the mass below the ground (``y > L0 cos(theta0)``), or the
        leg shorter than :data:`MIN_LEG_FRACTION` of ``L0``.

        Parameters
        ----------
        result : runimpact.SimulationResult

        Returns
        -------
        list of str
        """
        vals = self.values()
        out = self.implausible_extremes(np.max(result.x, axis=0), vals)
        leg = result.forces.get("leg_length")
        if leg is not None and np.min(leg) < MIN_LEG_FRACTION * vals["L0"]:
            out.append(f"the leg was compressed to {np.min(leg) / vals['L0']:.0%} of its rest "
                       f"length (below {MIN_LEG_FRACTION:.0%}): check k_leg")
        return out

    def implausible_extremes(self, x_max, values) -> list[str]:
        """The mass below the ground, from its largest downward position ``x_max[1]`` [m].

        (The leg-length test of :meth:`implausible` needs the whole motion.)
        """
        below = float(x_max[1]) - values["L0"] * math.cos(values["theta0"])
        return [f"the mass fell {below:.3g} m below the ground"] if below > 0 else []

    @property
    def n(self):
        return 2

    @property
    def body_names(self):
        return ["x", "y"]

    @property
    def touchdown_velocity(self):
        return ("vx0", "vy0")


# ---------------------------------------------------------------------------
# model transforms: a new model from a declared one
# ---------------------------------------------------------------------------
#
# Each transform returns a new, validated model and leaves its argument
# unchanged; it appends a note saying what was done, so that a variant is
# never mistaken for the published model.


def _require_msd(m, what: str) -> None:
    if not isinstance(m, MSDModel):
        raise TypeError(f"m must be an MSDModel for {what}, got {type(m).__name__}")


def with_gravity(m: MSDModel, gravity: bool = True, *, g: float | None = None) -> MSDModel:
    """The model with the weights acting (or not), everything else unchanged.

    Switches the weights ``W_i = m_i g`` of the equations on or off.  When
    gravity is switched on and the model has no parameter ``g``, one is
    added, with the value ``g`` (default :data:`runimpact.constants.G`).
    A ``g`` given explicitly is always applied: it also sets an existing
    parameter ``g`` (e.g. ``with_gravity(ri.model("liu-nigg"), g=1.62)``, a
    model already with gravity, on the Moon); without ``g`` an existing
    parameter keeps its value.  The title says which variant it is and a
    note is appended.

    Parameters
    ----------
    m : MSDModel
        The model.
    gravity : bool, optional
        Whether the weights act (``True`` or ``False``; other values are
        rejected, so that ``gravity="no"`` does not switch gravity on).
    g : float or None, optional
        Gravitational acceleration, g [m/s^2] (> 0); only with
        ``gravity=True``.

    Returns
    -------
    MSDModel
        ``m`` itself when it already has the requested gravity and no ``g``
        is given.

    Raises
    ------
    TypeError
        If ``m`` is not an MSDModel, or ``gravity`` is not a bool.
    ValueError
        If ``g`` is not a positive number, or is given with ``gravity=False``.
    """
    _require_msd(m, "with_gravity")
    if not isinstance(gravity, (bool, np.bool_)):
        raise TypeError(f"gravity must be a bool (True or False), got {type(gravity).__name__} "
                        f"{gravity!r}")
    gravity = bool(gravity)
    g_val = None
    if g is not None:
        if isinstance(g, (bool, np.bool_)):
            raise ValueError(f"g must be a number [m/s^2], got {g!r}")
        try:
            g_val = float(g)
        except (TypeError, ValueError):
            raise ValueError(f"g must be a number [m/s^2], got {g!r}") from None
        if not (math.isfinite(g_val) and g_val > 0.0):
            raise ValueError(f"g must be a positive number [m/s^2], got {g!r}")
        if not gravity:
            raise ValueError(f"g = {g!r} has no effect with gravity=False: give g only with "
                             f"gravity=True")
    out = m
    if bool(m.gravity) != gravity:
        params = m.parameters
        if gravity and "g" not in m.params:
            params = params + (Parameter("g", G if g_val is None else g_val, "m/s^2",
                                         "gravitational acceleration", 0.0),)
        what = "with gravity, W = [m_i g]" if gravity else "without gravity, W = 0"
        out = dataclasses.replace(
            m, gravity=gravity, parameters=params, title=f"{m.title} ({what})",
            notes=m.notes + (f"Variant built by with_gravity(): {what}.",))
    if g_val is not None and out.params["g"] != g_val:
        out = out.with_params(g=g_val)
    return out


@dataclass(frozen=True, repr=False)
class PreloadedMSDModel(MSDModel):
    """An MSD model whose internal springs are pre-compressed at touchdown.

    At touchdown the displacements are ``preload`` times the static
    deflection of the bodies above the lowest one when that body is held
    at zero (:func:`static_deflection`): ``preload = 1`` is the body as it
    stands on its foot, ``preload = 0`` the library's free-flight state
    (springs unstretched).  Velocities are the touchdown velocities.
    Displacements are still measured from the unstretched configuration,
    so ``x_i(0) != 0``; subtract ``x(0)`` for displacements from touchdown.
    Build one from any MSD model with :func:`with_preload`.

    Attributes
    ----------
    preload : float
        Fraction of the static deflection at touchdown [-], >= 0.
    """

    preload: float = 1.0

    def __post_init__(self):
        super().__post_init__()
        if not (isinstance(self.preload, (int, float)) and math.isfinite(self.preload)
                and self.preload >= 0.0):
            raise ValueError(f"preload must be a non-negative number, got {self.preload!r}")

    def initial_state(self, values: Mapping[str, float]) -> np.ndarray:
        """State at touchdown: ``preload`` x static deflection [m], touchdown velocities [m/s]."""
        y0 = super().initial_state(values)
        y0[: self.n] = self.preload * static_deflection(self, values)
        return y0


def static_deflection(m: MSDModel, values: Mapping[str, float] | None = None) -> np.ndarray:
    """Static displacements [m] of a model's bodies with the lowest body held at 0.

    Solves ``K x = W`` for bodies 2..n with ``x_1 = 0``, ``K`` assembled
    from the springs joining bodies (ground contacts and contact elements
    between bodies carry nothing yet) and ``W_i = m_i g``: the springs'
    compression when the body stands on its foot.

    Parameters
    ----------
    m : MSDModel
        The model.
    values : mapping, optional
        Parameter values [SI] (default ``m.values()``).

    Returns
    -------
    numpy.ndarray, shape (n,)
        Downward displacements [m]; the first is 0 (all are 0 for a model
        without gravity).

    Raises
    ------
    ValueError
        If the springs do not hold every body above the lowest one.
    """
    _require_msd(m, "static_deflection")
    vals = m.values() if values is None else values
    names = m.body_names
    n = len(names)
    K = np.zeros((n, n))
    for el in m.elements:
        if isinstance(el, Spring) and el.lower != GROUND:
            i, j, k = names.index(el.lower), names.index(el.upper), vals[el.k]
            K[i, i] += k
            K[j, j] += k
            K[i, j] -= k
            K[j, i] -= k
    g = vals["g"] if m.gravity else 0.0
    W = np.array([vals[b.mass] * g for b in m.bodies])
    x = np.zeros(n)
    if n > 1:
        try:
            x[1:] = np.linalg.solve(K[1:, 1:], W[1:])
        except np.linalg.LinAlgError:
            raise ValueError(f"the springs of {m.name!r} do not hold every body above "
                             f"{names[0]!r} (singular stiffness matrix)") from None
    return x


def with_preload(m: MSDModel, preload: float = 1.0) -> PreloadedMSDModel:
    """The model with its springs pre-compressed at touchdown (:class:`PreloadedMSDModel`).

    Parameters
    ----------
    m : MSDModel
        The model (a :class:`PreloadedMSDModel` gets the new ``preload``).
    preload : float, optional
        Fraction of the static deflection (:func:`static_deflection`) at
        touchdown [-], >= 0; 1 is standing on the foot, 0 free flight.

    Returns
    -------
    PreloadedMSDModel

    Raises
    ------
    TypeError
        If ``m`` is not an MSDModel.
    ValueError
        If ``preload`` is not a non-negative number, or the springs cannot
        hold the bodies (:func:`static_deflection`).
    """
    _require_msd(m, "with_preload")
    try:
        preload = float(preload)
    except (TypeError, ValueError):
        raise ValueError(f"preload must be a non-negative number, got {preload!r}") from None
    fields = {f.name: getattr(m, f.name) for f in dataclasses.fields(MSDModel)}
    out = PreloadedMSDModel(**fields, preload=preload)
    if all(p.value is not None for p in out.parameters):
        static_deflection(out)           # fail here, not at the first simulation
    return out


def _used_parameters(bodies, elements, touchdown_velocity, gravity) -> set:
    used = {b.mass for b in bodies} | set(touchdown_velocity)
    for el in elements:
        if isinstance(el, Contact):
            used |= set(el.law.parameters)
        elif isinstance(el, Spring):
            used.add(el.k)
        else:
            used.add(el.c)
    if gravity:
        used.add("g")
    return used


def rigid_link(m: MSDModel, lower: str, upper: str, *, body: str, velocity: str | None = None,
               label: str | None = None, name: str | None = None,
               title: str | None = None) -> MSDModel:
    """The model with two bodies rigidly linked: merged into one body.

    The springs and dampers joining ``lower`` and ``upper`` are removed
    (the limit of an infinitely stiff link), the two bodies become one body
    ``body`` of mass ``m_lower + m_upper`` at the place of ``lower`` in the
    body list, and every other element attached to either body is attached
    to ``body``.  Parameters used only by the removed elements and bodies
    are dropped.  The merged body lands at the common touchdown velocity of
    the two.

    Parameters
    ----------
    m : MSDModel
        The model.
    lower, upper : str
        Names of the two bodies.
    body : str
        Name of the merged body and of its mass parameter [kg].
    velocity : str, optional
        Name of its touchdown-velocity parameter [m/s] (default: that of
        ``lower``).
    label : str, optional
        What the merged body represents (default: both labels).
    name, title : str, optional
        Name and title of the new model (default: derived from ``m``'s).

    Returns
    -------
    MSDModel
        One body fewer.

    Raises
    ------
    TypeError
        If ``m`` is not an MSDModel.
    ValueError
        If a body is unknown, the two are the same, a contact element joins
        them, a mass or touchdown velocity has no value, the touchdown
        velocities differ, or a new name clashes with one still in use.
    """
    _require_msd(m, "rigid_link")
    for which, v, optional in (("lower", lower, False), ("upper", upper, False), ("body", body, False),
                               ("velocity", velocity, True), ("label", label, True),
                               ("name", name, True), ("title", title, True)):
        if not isinstance(v, str) and not (optional and v is None):
            raise TypeError(f"{which} must be a name (str){' or None' if optional else ''}, got "
                            f"{type(v).__name__} {v!r}")
    names = m.body_names
    for which, b in (("lower", lower), ("upper", upper)):
        if b not in names:
            raise ValueError(f"{which} must be a body of {m.name!r} ({names}), got {b!r}")
    if lower == upper:
        raise ValueError(f"upper must be another body than lower, got {upper!r} twice")
    if body in names and body not in (lower, upper):
        raise ValueError(f"body {body!r} already names another body of {m.name!r}")
    i_lo, i_up = names.index(lower), names.index(upper)
    b_lo, b_up = m.bodies[i_lo], m.bodies[i_up]
    joined = {lower, upper}
    kept, removed = [], []
    for el in m.elements:
        if {el.lower, el.upper} == joined:
            if isinstance(el, Contact):
                raise ValueError(f"lower and upper ({lower!r}, {upper!r}) are joined by the contact "
                                 f"element {el.force!r}; a rigid link would remove it")
            removed.append(el)
            continue
        kept.append(dataclasses.replace(
            el, lower=body if el.lower in joined else el.lower,
            upper=body if el.upper in joined else el.upper))
    P = {p.name: p for p in m.parameters}
    mass = P[b_lo.mass].checked(P[b_lo.mass].value) + P[b_up.mass].checked(P[b_up.mass].value)
    v_lo, v_up = m.touchdown_velocity[i_lo], m.touchdown_velocity[i_up]
    u_lo, u_up = P[v_lo].checked(P[v_lo].value), P[v_up].checked(P[v_up].value)
    if u_lo != u_up:
        raise ValueError(f"{v_up} must equal {v_lo} for a rigid link ({lower!r} and {upper!r} move "
                         f"together): {v_lo} = {u_lo:g} m/s, {v_up} = {u_up:g} m/s")
    velocity = v_lo if velocity is None else str(velocity)
    desc = f"{b_lo.label or lower} + {b_up.label or upper}"
    new_body = Body(body, body, label if label is not None else f"{desc} (rigidly linked)")
    bodies = tuple(new_body if i == i_lo else b for i, b in enumerate(m.bodies) if i != i_up)
    tdv = tuple(velocity if i == i_lo else v for i, v in enumerate(m.touchdown_velocity)
                if i != i_up)
    used = _used_parameters(bodies, kept, tdv, m.gravity)
    for new in (body, velocity):
        if new in P and new in used and new not in (b_lo.mass, b_up.mass, v_lo, v_up):
            raise ValueError(f"{new!r} already names a parameter of {m.name!r} that is still used")
    mass_p = Parameter(body, mass, "kg", f"{desc} (rigidly linked)", 0.0, strict=True)
    vel_p = dataclasses.replace(P[v_lo], name=velocity, value=u_lo,
                                description=f"touchdown velocity of {body}")
    params = []
    for p in m.parameters:
        if p.name == b_lo.mass:
            params.append(mass_p)
        if p.name == v_lo:
            params.append(vel_p)
        if p.name in used and p.name not in (body, velocity):
            params.append(p)
    what = (f"{lower} and {upper} rigidly linked into {body} = {b_lo.mass} + {b_up.mass}"
            + (f" (removed: {', '.join(getattr(e, 'k', None) or e.c for e in removed)})"
               if removed else ""))
    return dataclasses.replace(
        m, name=name if name is not None else f"{m.name}-rigid-{lower}-{upper}",
        title=title if title is not None else f"{m.title}, {lower} and {upper} rigidly linked",
        parameters=tuple(params), bodies=bodies, elements=tuple(kept), touchdown_velocity=tdv,
        source=f"{m.source}; {what}", notes=m.notes + (f"Variant built by rigid_link(): {what}.",))


def mass_on_contact(law: ContactLaw, values: Mapping[str, float], *, mass: float, velocity: float,
                    gravity: bool = False, g: float = G, name: str | None = None,
                    title: str | None = None, label: str = "striking mass", citation: str = "",
                    source: str = "", sketch: str = "", notes: tuple = ()) -> MSDModel:
    """A single mass striking a contact law: the one-body impact-test model.

    One body ``m1`` of mass ``m`` on one :class:`Contact` element ``F_g``
    with the ground, landing at ``v0``; with ``gravity`` its weight acts
    (a drop test), without (the default) it does not (a horizontal
    pendulum).

    Parameters
    ----------
    law : ContactLaw
        The contact law.
    values : mapping
        The law's parameter values by model name (``law.parameters``), in the
        units of ``law.units`` (SI).
    mass : float
        The mass, m [kg] (> 0); parameter ``m``.
    velocity : float
        Velocity at first contact, v0 [m/s] (> 0), toward the contact;
        parameter ``v0``.
    gravity : bool, optional
        Whether the weight m g acts along the line of impact.
    g : float, optional
        Gravitational acceleration, g [m/s^2], with ``gravity``.
    name, title, label, citation, source, sketch, notes : optional
        The declaration of the model (:class:`MSDModel`).

    Returns
    -------
    MSDModel

    Raises
    ------
    ValueError
        If ``mass`` or ``velocity`` is not positive, or ``values`` misses or
        adds a parameter of the law, or a value is invalid for it.
    """
    if not isinstance(law, ContactLaw):
        raise TypeError(f"law must be a ContactLaw, got {type(law).__name__}")
    missing = [n for n in law.parameters if n not in values]
    extra = [n for n in values if n not in law.parameters]
    if missing or extra:
        raise ValueError(f"values must give exactly the parameters {list(law.parameters)} of "
                         f"{type(law).__name__}; missing {missing}, unknown {extra}")
    law.validate(values)                 # names a parameter that is not a valid number
    params = [Parameter("m", mass, "kg", label, 0.0, strict=True),
              Parameter("v0", velocity, "m/s", "velocity at first contact", 0.0, strict=True)]
    for p in params:
        p.checked(p.value)
    params += [Parameter(law.param(r), float(values[law.param(r)]), law.units.get(r, ""),
                         f"contact parameter {r}") for r in law.roles]
    if gravity:
        params.append(Parameter("g", g, "m/s^2", "gravitational acceleration", 0.0, strict=True))
        params[-1].checked(g)
    law.validate({p.name: p.value for p in params})
    return MSDModel(
        name=name if name is not None else f"mass-on-{type(law).__name__}",
        title=title if title is not None else f"Mass on a {type(law).__name__}",
        bodies=(Body("m1", "m", label),),
        elements=(Contact("F_g", GROUND, "m1", law),),
        parameters=tuple(params), touchdown_velocity=("v0",), gravity=bool(gravity),
        citation=citation, source=source, sketch=sketch, notes=tuple(notes))
