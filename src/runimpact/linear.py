"""Linear analysis of a mass--spring--damper model: modes and frequency responses.

The equations of an :class:`~runimpact.models.MSDModel`,

.. math:: M \\ddot x + C \\dot x + K x = W,

are derived symbolically by :meth:`~runimpact.models.MSDModel.equations`.
This module evaluates ``M``, ``C`` and ``K`` at the model's parameter values
and studies small vibrations about equilibrium:

* :func:`matrices` -- numeric ``M, C, K`` [SI], optionally with some bodies
  (or the ground) *fixed* to a prescribed motion ``x_b(t)``.  The fixed
  coordinates leave the system and reappear as inputs,

  .. math:: M \\ddot x + C \\dot x + K x = K_b x_b + C_b \\dot x_b + M_b \\ddot x_b,

  with ``K_b = -K[free, fixed]`` (and likewise ``C_b``, ``M_b``): the
  *base-excitation input vectors*;
* :func:`modes` -- undamped natural frequencies [Hz] and mass-normalised
  mode shapes from ``scipy.linalg.eigh(K, M)``, and, because the damping of
  these models is not proportional (``C`` is not a combination of ``M`` and
  ``K``), the damping ratios and damped frequencies from the complex
  eigenvalues of the first-order state matrix;
* :func:`frequency_response` -- the complex response of a body to a
  harmonic prescribed base displacement ``x_b = X_b e^{i w t}``,

  .. math:: H(\\omega) = \\left(K - \\omega^2 M + i\\omega C\\right)^{-1}
            \\left(k_b + i\\omega c_b - \\omega^2 m_b\\right),

  the displacement transmissibility ``X/X_b`` (also the acceleration
  transmissibility ``A/A_b``), or the velocity or acceleration per unit base
  displacement;
* :func:`element_force_response` -- the force in a spring, damper or
  linear contact per unit base displacement [N/m].

Scope and conventions
---------------------
- The library's conventions hold: SI units, displacements positive
  **downward**.  A body "fixed" to the platform moves with it; ``"ground"``
  as the fixed body means the ground itself moves (the lower ends of the
  elements joining the ground are driven).
- Only the linear part of the equations enters.  Weights (constant terms of
  ``W``) only shift the equilibrium.  Nonlinear contact forces (symbols such
  as ``F_g`` in ``W``) are **left out**; :attr:`LinearSystem.omitted` lists
  those that act on a free body.  Fix the body they act on (e.g. the lower
  rigid mass on a vibrating platform) to remove them from the question.
- Linear contacts (:class:`~runimpact.contact.LinearContact`) are treated as
  bilateral (small vibrations about a compressed equilibrium: the contact
  never opens).

Sources: the whole-body vibration models of Yue & Mester (2002), reviewed
by Nikooyan & Zadpoor (2011, Figs 4b and 5b), in which the lower rigid mass
of the Liu & Nigg model stands on a vibrating platform.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg
import sympy as sm
from scipy.optimize import linear_sum_assignment

from .models import GROUND, Body, Contact, Damper, MSDModel, Parameter, Spring

__all__ = [
    "BASE",
    "LinearSystem",
    "Modes",
    "matrices",
    "modes",
    "frequency_response",
    "element_force_response",
]

#: Name of the body that stands for the moving ground when ``"ground"`` is fixed.
BASE = "_base"

_QUANTITIES = {"displacement": 0, "velocity": 1, "acceleration": 2}


# ---------------------------------------------------------------------------
# numeric matrices
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class LinearSystem:
    """Numeric linear equations of the free bodies of a model.

    ``M x'' + C x' + K x = K_b x_b + C_b x_b' + M_b x_b''`` (plus weights and
    the forces listed in :attr:`omitted`), ``x`` the displacements of
    :attr:`bodies` and ``x_b`` the prescribed displacements of :attr:`fixed`.

    Attributes
    ----------
    M : ndarray, shape (n, n)
        Mass matrix [kg].
    C : ndarray, shape (n, n)
        Damping matrix [N s/m].
    K : ndarray, shape (n, n)
        Stiffness matrix [N/m].
    M_b : ndarray, shape (n, n_fixed)
        Inertial coupling to the fixed coordinates [kg] (zero for lumped masses).
    C_b : ndarray, shape (n, n_fixed)
        Damping input matrix [N s/m].
    K_b : ndarray, shape (n, n_fixed)
        Stiffness input matrix [N/m].
    bodies : tuple of str
        Free bodies, in the model's order.
    fixed : tuple of str
        Fixed bodies (``"ground"`` for a moving ground).
    omitted : tuple of str
        Nonlinear contact forces acting on free bodies that the matrices
        leave out (e.g. ``("F_g",)``).
    model : str
        Catalogue name of the model.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    M_b: np.ndarray
    C_b: np.ndarray
    K_b: np.ndarray
    bodies: tuple
    fixed: tuple
    omitted: tuple
    model: str

    @property
    def n(self) -> int:
        """Number of free degrees of freedom."""
        return len(self.bodies)

    def _single(self, matrix: np.ndarray, name: str) -> np.ndarray:
        if len(self.fixed) != 1:
            raise ValueError(f"{name} needs exactly one fixed body; fixed are {list(self.fixed)}")
        return matrix[:, 0]

    @property
    def k_b(self) -> np.ndarray:
        """Stiffness input vector [N/m] of the single fixed body, shape (n,)."""
        return self._single(self.K_b, "k_b")

    @property
    def c_b(self) -> np.ndarray:
        """Damping input vector [N s/m] of the single fixed body, shape (n,)."""
        return self._single(self.C_b, "c_b")

    @property
    def m_b(self) -> np.ndarray:
        """Inertial input vector [kg] of the single fixed body, shape (n,)."""
        return self._single(self.M_b, "m_b")

    def state_matrix(self) -> np.ndarray:
        """First-order state matrix ``A`` [1/s, 1/s^2] of ``(x, x')``.

        ``A = [[0, I], [-M^-1 K, -M^-1 C]]``, shape (2n, 2n).
        """
        n = self.n
        Minv_K = np.linalg.solve(self.M, self.K)
        Minv_C = np.linalg.solve(self.M, self.C)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_C]])

    def index(self, body: str) -> int:
        """Row of ``body`` among the free bodies."""
        try:
            return self.bodies.index(body)
        except ValueError:
            raise KeyError(f"{body!r} is not a free body; free bodies are {list(self.bodies)}") from None


_SYMBOLIC: dict[str, tuple] = {}


def _structure_key(model) -> str:
    return repr((type(model).__name__, [p.name for p in model.parameters], model.bodies,
                 model.elements, model.gravity))


def _lambdified(model):
    """(parameter names, f(*values) -> (M, C, K)) for the model's structure (cached)."""
    key = _structure_key(model)
    if key not in _SYMBOLIC:
        eq = model.equations()
        names = [p.name for p in model.parameters]
        syms = [model.symbol(n) for n in names]
        f = sm.lambdify(syms, [eq.M, eq.C, eq.K], modules="numpy")
        _SYMBOLIC[key] = (names, f)
    return _SYMBOLIC[key]


def _check_model(model, what="model"):
    if not isinstance(model, MSDModel):
        raise TypeError(f"{what} must be an MSDModel (a vertical mass-spring-damper model), "
                        f"got {type(model).__name__}")


def _with_moving_ground(model: MSDModel) -> MSDModel:
    """The model with the ground replaced by a body :data:`BASE` (to be fixed)."""
    grounded = [el for el in model.elements if GROUND in (el.lower, el.upper)]
    if not grounded:
        raise ValueError(f"fixed/input 'ground': model {model.name!r} has no element joining the ground")
    for el in grounded:
        if isinstance(el, Contact) and not el.law.linear:
            raise ValueError(
                f"fixed/input 'ground': the ground contact {el.force!r} of model {model.name!r} is "
                f"nonlinear ({type(el.law).__name__}) and is not in the linear matrices; fix the body "
                f"it acts on instead (fixed={el.upper!r})")

    def move(end):
        return BASE if end == GROUND else end

    elements = tuple(dataclasses.replace(el, lower=move(el.lower), upper=move(el.upper))
                     for el in model.elements)
    extra = (Parameter("_m_base", 1.0, "kg", "placeholder mass of the moving ground", 0.0, True),
             Parameter("_v_base", 0.0, "m/s", "placeholder velocity of the moving ground"))
    return dataclasses.replace(
        model, bodies=(Body(BASE, "_m_base", "moving ground"),) + tuple(model.bodies),
        elements=elements, parameters=tuple(model.parameters) + extra,
        touchdown_velocity=("_v_base",) + tuple(model.touchdown_velocity))


def _fixed_names(fixed) -> tuple:
    if fixed is None:
        return ()
    if isinstance(fixed, str):
        return (fixed,)
    try:
        names = tuple(fixed)
    except TypeError:
        raise TypeError(f"fixed must be a body name, a sequence of body names or None, "
                        f"got {fixed!r}") from None
    if not all(isinstance(n, str) for n in names):
        raise TypeError(f"fixed must contain body names (str), got {fixed!r}")
    return names


def matrices(model: MSDModel, *, fixed: str | Sequence[str] | None = None) -> LinearSystem:
    """Numeric mass, damping and stiffness matrices of a model [SI].

    The symbolic ``M, C, K`` of ``model.equations()`` are evaluated at
    ``model.values()`` (derived once per model structure, then cached).

    Parameters
    ----------
    model : runimpact.models.MSDModel
        A vertical MSD model with every parameter set.
    fixed : str or sequence of str, optional
        Bodies whose displacement is prescribed, e.g. ``"m1"`` for a lower
        rigid mass fixed to a vibrating platform, or ``"ground"`` for a
        moving ground (the lower ends of the elements joining the ground,
        which must then be linear).  Their rows and columns leave the
        matrices and return as the input matrices ``K_b, C_b, M_b``.

    Returns
    -------
    LinearSystem
        ``M`` [kg], ``C`` [N s/m], ``K`` [N/m] of the free bodies and the
        input matrices of the fixed ones.

    Raises
    ------
    TypeError
        If ``model`` is not an :class:`~runimpact.models.MSDModel`.
    ValueError
        For an unknown or repeated name in ``fixed``, for fixing every body,
        for a moving ground under a nonlinear contact, or for a missing or
        invalid parameter value (the message names the parameter).
    """
    _check_model(model)
    names = _fixed_names(fixed)
    if len(set(names)) != len(names):
        raise ValueError(f"fixed names a body twice: {list(names)}")
    allowed = list(model.body_names) + [GROUND]
    for n in names:
        if n not in allowed:
            raise ValueError(f"fixed: model {model.name!r} has no body {n!r}; bodies are {allowed}")
    vals = model.values()                    # validates (ValueError names the parameter)
    work = _with_moving_ground(model) if GROUND in names else model
    fixed_bodies = [BASE if n == GROUND else n for n in names]
    pnames, f = _lambdified(work)
    wvals = {**vals, "_m_base": 1.0, "_v_base": 0.0}
    M, C, K = (np.array(np.broadcast_to(np.asarray(a, dtype=float), (work.n, work.n)))
               for a in f(*[wvals[n] for n in pnames]))
    order = list(work.body_names)
    idx_fixed = [order.index(b) for b in fixed_bodies]
    idx_free = [i for i in range(work.n) if i not in idx_fixed]
    if not idx_free:
        raise ValueError(f"fixed: fixing {list(names)} leaves model {model.name!r} no free body")
    free = tuple(order[i] for i in idx_free)
    sub = np.ix_(idx_free, idx_free)
    cross = np.ix_(idx_free, idx_fixed)
    omitted = tuple(el.force for el in model.contacts
                    if not el.law.linear and (el.upper in free or el.lower in free))
    return LinearSystem(M=M[sub] + 0.0, C=C[sub] + 0.0, K=K[sub] + 0.0,
                        M_b=0.0 - M[cross], C_b=0.0 - C[cross], K_b=0.0 - K[cross],
                        bodies=free, fixed=tuple(names), omitted=omitted, model=model.name)


# ---------------------------------------------------------------------------
# modes
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Modes:
    """Natural modes of the free bodies of a model (ascending frequency).

    Attributes
    ----------
    frequencies : ndarray, shape (n,)
        Undamped natural frequencies, f_i = w_i / 2 pi [Hz], from
        ``eigh(K, M)``.
    shapes : ndarray, shape (n, n)
        Mass-normalised mode shapes, one per column (``shapes.T @ M @ shapes
        = I``) [kg^-1/2]; each column's largest component is positive.
    damping_ratios : ndarray, shape (n,)
        Damping ratio zeta_i [-] of the poles attributed to each mode (> 1 for
        an overdamped mode; NaN for a zero-frequency mode).
    damped_frequencies : ndarray, shape (n,)
        Damped natural frequency |Im p| / 2 pi [Hz] of those poles (0 for an
        overdamped mode).
    pole_frequencies : ndarray, shape (n,)
        Natural frequency of the damped system, sqrt(p_a p_b) / 2 pi [Hz],
        of each mode's two poles p_a, p_b.
    modal_damping_ratios : ndarray, shape (n,)
        ``phi_i^T C phi_i / (2 w_i)`` [-]: the damping ratio if the damping
        were proportional (classical); compare with ``damping_ratios``.
    poles : ndarray, shape (2n,)
        Eigenvalues p of the state matrix [rad/s], complex.
    bodies : tuple of str
        Free bodies (rows of ``shapes``).
    fixed : tuple of str
        Fixed bodies.
    system : LinearSystem
        The matrices analysed.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    damping_ratios: np.ndarray
    damped_frequencies: np.ndarray
    pole_frequencies: np.ndarray
    modal_damping_ratios: np.ndarray
    poles: np.ndarray
    bodies: tuple
    fixed: tuple
    system: LinearSystem

    def __len__(self):
        return len(self.frequencies)

    def shape(self, i: int, *, normalise: str = "mass") -> dict:
        """Mode shape ``i`` as body -> amplitude.

        Parameters
        ----------
        i : int
            Mode index (0 = lowest frequency).
        normalise : {"mass", "max"}
            ``"mass"``: as stored [kg^-1/2]; ``"max"``: largest |component| = 1 [-].

        Returns
        -------
        dict
            Body name -> component.
        """
        if normalise not in ("mass", "max"):
            raise ValueError(f"normalise must be 'mass' or 'max', got {normalise!r}")
        n = len(self.frequencies)
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)) or not 0 <= i < n:
            raise ValueError(f"i must be a mode index from 0 to {n - 1} (the model has {n} modes), "
                             f"got {i!r}")
        phi = self.shapes[:, int(i)]
        if normalise == "max":
            phi = phi / np.max(np.abs(phi))
        return dict(zip(self.bodies, (float(v) for v in phi)))


def _mac(phi, psi, M):
    """Modal assurance criterion (mass-weighted) between real phi and complex psi."""
    num = abs(phi @ M @ psi) ** 2
    den = (phi @ M @ phi) * np.real(np.conj(psi) @ M @ psi)
    return num / den if den > 0 else 0.0


def _attribute_poles(phi, M, poles, vecs):
    """Two poles per undamped mode, matched by the modal assurance criterion.

    Complex-conjugate pairs stay together; real (overdamped) poles are
    matched two per mode among the modes left.
    """
    n = phi.shape[1]
    scale = max(1.0, float(np.max(np.abs(poles))))
    upper = [k for k, p in enumerate(poles) if p.imag > 1e-9 * scale]
    real = [k for k, p in enumerate(poles) if abs(p.imag) <= 1e-9 * scale]
    pairs = [None] * n
    if upper:
        mac = np.array([[_mac(phi[:, i], vecs[:, k], M) for k in upper] for i in range(n)])
        rows, cols = linear_sum_assignment(-mac)
        for i, j in zip(rows, cols):
            p = poles[upper[j]]
            pairs[i] = (p, np.conj(p))
    left = [i for i in range(n) if pairs[i] is None]
    if left:
        if len(real) != 2 * len(left):      # pragma: no cover - defensive
            raise RuntimeError("could not attribute the state matrix's poles to the modes")
        mac = np.array([[_mac(phi[:, i], vecs[:, k], M) for k in real] for i in left for _ in (0, 1)])
        rows, cols = linear_sum_assignment(-mac)
        got: dict[int, list] = {i: [] for i in left}
        for r, c in zip(rows, cols):
            got[left[r // 2]].append(poles[real[c]].real)
        for i in left:
            pairs[i] = tuple(got[i])
    return pairs


def modes(model: MSDModel, *, fixed: str | Sequence[str] | None = None) -> Modes:
    """Natural frequencies, mode shapes and damping ratios of a model.

    Undamped modes solve ``K phi = w^2 M phi`` (``scipy.linalg.eigh``).  The
    damping of the MSD models of running is not proportional, so the damped
    system is analysed separately: the eigenvalues ``p`` of the state matrix
    (:meth:`LinearSystem.state_matrix`) come in complex-conjugate pairs
    ``p = -zeta w_n +/- i w_n sqrt(1 - zeta^2)`` (or, overdamped, in real
    pairs); each pair is attributed to the undamped mode whose shape its
    eigenvector resembles most (mass-weighted modal assurance criterion), and
    ``w_n = sqrt(p_a p_b)``, ``zeta = -(p_a + p_b) / (2 w_n)``.

    Parameters
    ----------
    model : runimpact.models.MSDModel
        The model, with every parameter set.
    fixed : str or sequence of str, optional
        Bodies held fixed (zero displacement), e.g. ``"m1"``; see
        :func:`matrices`.  Without it a model whose only ground element is a
        nonlinear contact floats freely and has a zero-frequency mode.

    Returns
    -------
    Modes
        Frequencies [Hz], mass-normalised shapes, damping ratios [-].

    Raises
    ------
    TypeError, ValueError
        As :func:`matrices`.
    """
    sys = matrices(model, fixed=fixed)
    w2, phi = scipy.linalg.eigh(sys.K, sys.M)
    tol = 1e-10 * max(1.0, float(np.max(np.abs(w2))))
    if np.any(w2 < -tol):  # pragma: no cover - K of springs is positive semi-definite
        raise ValueError(f"model {model.name!r}: stiffness matrix is not positive semi-definite")
    w2 = np.clip(w2, 0.0, None)
    for i in range(phi.shape[1]):
        if phi[np.argmax(np.abs(phi[:, i])), i] < 0:
            phi[:, i] = -phi[:, i]
    w = np.sqrt(w2)
    poles, vecs = np.linalg.eig(sys.state_matrix())
    pairs = _attribute_poles(phi, sys.M, poles, vecs[: sys.n])
    n = sys.n
    zeta = np.full(n, np.nan)
    fd = np.zeros(n)
    fn = np.zeros(n)
    for i, (pa, pb) in enumerate(pairs):
        wn2 = float(np.real(pa * pb))
        if wn2 > tol:
            wn = math.sqrt(wn2)
            fn[i] = wn / (2 * math.pi)
            zeta[i] = float(-np.real(pa + pb) / (2 * wn))
            fd[i] = abs(float(np.imag(pa))) / (2 * math.pi)
    with np.errstate(divide="ignore", invalid="ignore"):
        modal = np.where(w > 0, np.einsum("ji,jk,ki->i", phi, sys.C, phi) / (2 * w), np.nan)
    return Modes(frequencies=w / (2 * math.pi), shapes=phi, damping_ratios=zeta,
                 damped_frequencies=fd, pole_frequencies=fn, modal_damping_ratios=modal,
                 poles=poles, bodies=sys.bodies, fixed=sys.fixed, system=sys)


# ---------------------------------------------------------------------------
# frequency response
# ---------------------------------------------------------------------------
#: Highest excitation frequency accepted [Hz]: far above any mode of a body
#: model, and low enough that w**2 times a mass does not overflow.
MAX_FREQUENCY = 1e9


def _frequencies(f) -> np.ndarray:
    try:
        arr = np.asarray(f, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"f must be a number or a 1-D array of frequencies [Hz], got {f!r:.60}") from None
    if arr.ndim > 1:
        raise ValueError(f"f must be a number or a 1-D array of frequencies [Hz], got shape {arr.shape}")
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError("f must hold finite, non-negative frequencies [Hz]")
    if np.any(arr > MAX_FREQUENCY):
        raise ValueError(f"f must not exceed {MAX_FREQUENCY:g} Hz (got {float(np.max(arr)):g} Hz): the "
                         f"response of the model's matrices is not computable in floating point there")
    return np.atleast_1d(arr)


def _input_name(input):
    if not isinstance(input, str):
        raise ValueError(f"input must be one body name or 'ground', got {input!r}")
    return input


def _free_response(sys: LinearSystem, w: np.ndarray) -> np.ndarray:
    """X / X_b of every free body, shape (len(w), n), complex."""
    out = np.empty((len(w), sys.n), dtype=complex)
    for j, wj in enumerate(w):
        Z = sys.K - wj ** 2 * sys.M + 1j * wj * sys.C
        rhs = sys.k_b + 1j * wj * sys.c_b - wj ** 2 * sys.m_b
        try:
            out[j] = np.linalg.solve(Z, rhs)
        except np.linalg.LinAlgError:
            raise ValueError(
                f"f = {wj / (2 * math.pi):g} Hz: the dynamic stiffness K - w^2 M + i w C of model "
                f"{sys.model!r} is singular there (a free, undamped rigid-body mode at 0 Hz?)") from None
    return out


def _all_displacements(model, f, input):
    """Body name (incl. 'ground') -> complex X / X_b, and w [rad/s]."""
    input = _input_name(input)
    f = _frequencies(f)
    w = 2 * math.pi * f
    sys = matrices(model, fixed=input)
    H = _free_response(sys, w)
    X = {b: H[:, sys.index(b)] for b in sys.bodies}
    X[input] = np.ones(len(w), dtype=complex)
    X.setdefault(GROUND, np.zeros(len(w), dtype=complex))
    return X, w, sys


def frequency_response(model: MSDModel, f, *, input: str, output: str | Sequence[str] | None = None,
                       relative_to: str | None = None, quantity: str = "displacement") -> np.ndarray:
    """Complex response to a harmonic prescribed base displacement.

    The base (the body named ``input``, e.g. the lower rigid mass standing on
    a vibrating platform, or the ground) moves as ``x_b = X_b e^{i w t}``.
    The free bodies respond with

    .. math:: X = \\left(K - \\omega^2 M + i\\omega C\\right)^{-1}
              \\left(k_b + i\\omega c_b - \\omega^2 m_b\\right) X_b

    (:func:`matrices` gives ``K, C, M`` and the input vectors).  With
    ``quantity="displacement"`` the result is the displacement
    transmissibility ``X / X_b`` [-], which is also the acceleration
    transmissibility ``A / A_b``; its modulus is the amplitude ratio and its
    argument the phase lead [rad].

    Parameters
    ----------
    model : runimpact.models.MSDModel
        The model, with every parameter set.
    f : float or array_like, shape (m,)
        Excitation frequencies, f [Hz], >= 0.
    input : str
        The body whose displacement is prescribed (``"m1"``) or ``"ground"``.
    output : str or sequence of str, optional
        Body (or bodies) whose response is returned; the input body itself
        (response 1) and ``"ground"`` are allowed.  Default: every body of
        the model, in order.
    relative_to : str, optional
        Return the response of ``output`` minus that of this body (or
        ``"ground"``), e.g. a wobbling mass relative to its bone.
    quantity : {"displacement", "velocity", "acceleration"}
        Response per unit base displacement: ``X / X_b`` [-],
        ``i w X / X_b`` [1/s] or ``-w^2 X / X_b`` [1/s^2].

    Returns
    -------
    ndarray, complex
        Shape (m,) for one output (a scalar ``f`` still gives shape (1,)),
        (m, k) for a sequence of k outputs or for all bodies.

    Raises
    ------
    ValueError
        For an invalid ``f``, ``input``, ``output``, ``relative_to`` or
        ``quantity`` (the message names it), for a nonlinear ground contact
        under ``input="ground"``, or for a frequency where the system is
        singular.
    """
    if quantity not in _QUANTITIES:
        raise ValueError(f"quantity must be one of {list(_QUANTITIES)}, got {quantity!r}")
    _check_model(model)
    X, w, _ = _all_displacements(model, f, input)
    known = list(model.body_names) + [GROUND]
    single = isinstance(output, str)
    if output is None:
        outs = list(model.body_names)
    elif single:
        outs = [output]
    else:
        try:
            outs = list(output)
        except TypeError:
            raise ValueError(f"output must be a body name or a sequence of body names of "
                             f"{model.name!r} ({known}), got {output!r}") from None
        if not outs:
            raise ValueError(f"output must name at least one body of {model.name!r} ({known}); "
                             f"got an empty sequence (None: every body)")
    for o in outs:
        if o not in known:
            raise ValueError(f"output: model {model.name!r} has no body {o!r}; bodies are {known}")
    if relative_to is not None and relative_to not in known:
        raise ValueError(f"relative_to: model {model.name!r} has no body {relative_to!r}; "
                         f"bodies are {known}")
    ref = X[relative_to] if relative_to is not None else 0.0
    factor = (1j * w) ** _QUANTITIES[quantity]
    res = np.stack([factor * (X[o] - ref) for o in outs], axis=1)
    if not np.all(np.isfinite(res)):
        raise ValueError(f"f: the response of {model.name!r} is not finite up to "
                         f"{float(np.max(w)) / (2 * math.pi):g} Hz (floating-point overflow)")
    return res[:, 0] if single else res


def _element(model, name):
    for el in model.elements:
        if isinstance(el, Spring) and el.k == name:
            return el, {"k": name}
        if isinstance(el, Damper) and el.c == name:
            return el, {"c": name}
        if isinstance(el, Contact) and el.force == name:
            if not el.law.linear:
                raise ValueError(f"element {name!r} is a nonlinear contact ({type(el.law).__name__}): "
                                 f"it has no linear force response")
            return el, {"k": el.law.param("k"), "c": el.law.param("c")}
    names = [getattr(el, "k", None) or getattr(el, "c", None) or el.force for el in model.elements]
    raise ValueError(f"element: model {model.name!r} has no element {name!r}; elements are {names}")


def element_force_response(model: MSDModel, f, element: str, *, input: str) -> np.ndarray:
    """Force in one element per unit base displacement [N/m], complex.

    The force is positive in compression, ``F = k (X_u - X_l) + i w c
    (X_u - X_l)``, with ``X_u``, ``X_l`` the responses of the element's
    upper and lower ends (:func:`frequency_response`).  For a body, the
    sum of the forces of the elements joining it from below is the load it
    receives from below.

    Parameters
    ----------
    model, f, input
        As in :func:`frequency_response`.
    element : str
        A spring (its stiffness name, ``"k1"``), a damper (``"c1"``) or a
        linear contact (its force name, ``"F_g"``).

    Returns
    -------
    ndarray, complex, shape (m,)
        Force amplitude per unit base displacement [N/m].

    Raises
    ------
    ValueError
        For an unknown or nonlinear ``element`` and as :func:`frequency_response`.
    """
    _check_model(model)
    el, roles = _element(model, element)
    X, w, _ = _all_displacements(model, f, input)
    vals = model.values()
    delta = X[el.upper] - X[el.lower]
    return (vals.get(roles.get("k"), 0.0) + 1j * w * vals.get(roles.get("c"), 0.0)) * delta
