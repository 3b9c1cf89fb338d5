"""Reference models typed by hand for the tests, independent of ``runimpact``.

Nothing here imports the package: the equations are typed from the printed
equations of Liu & Nigg (2000) as recorded in the project's model notes
(``/work/shared/notes/models.md``), and the parameter values are typed from
the same source.  ``tests/test_simulate.py`` checks that the values equal the
catalogue's, so that a change to either is seen.

Conventions (the library's): displacements x_i [m] positive downward and zero
at touchdown; velocities v_i [m/s] downward; the ground force F_g [N] is
positive upward (it pushes the foot up).

Liu & Nigg four-body model
--------------------------
Bodies: m1 lower-body rigid, m2 lower-body wobbling, m3 upper-body rigid, m4
upper-body wobbling.  k1, c1 join m1-m3; k2, c2 join m1-m2; k3 joins m2-m3;
k4, c4 and k5 join m3-m4 (k4 and k5 in parallel); there is no c3::

    m1 x1'' = m1 g - Fg - k1 (x1 - x3) - k2 (x1 - x2) - c1 (v1 - v3) - c2 (v1 - v2)
    m2 x2'' = m2 g + k2 (x1 - x2) - k3 (x2 - x3) + c2 (v1 - v2)
    m3 x3'' = m3 g + k1 (x1 - x3) + k3 (x2 - x3) - (k4 + k5)(x3 - x4)
                   + c1 (v1 - v3) - c4 (v3 - v4)
    m4 x4'' = m4 g + (k4 + k5)(x3 - x4) + c4 (v3 - v4)

Ground (shoe) force: Fg = A_c (a x1^b + c x1^d v1^e) while x1 > 0, else 0,
and never negative (the ground cannot pull the foot down).
"""

import numpy as np

#: Liu & Nigg (2000) parameters common to both shoes [SI: kg, N/m, N s/m, m/s^2].
LN_COMMON = dict(m1=6.15, m2=6.00, m3=12.58, m4=50.34,
                 k1=6.0e3, k2=6.0e3, k3=10.0e3, k4=10.0e3, k5=18.0e3,
                 c1=300.0, c2=650.0, c4=1900.0,
                 A_c=2.0, a=1.0e6, c=2.0e4, e=1.0, g=9.81)
#: Shoe exponents b (stiffness) and d (damping) [-].
LN_SHOE = {"hard": dict(b=1.38, d=0.75), "soft": dict(b=1.56, d=0.73)}
#: Touchdown velocity of every mass [m/s] (Nigg & Liu 1999).
LN_V0 = 0.6


def ln_params(shoe="hard", **overrides):
    """Parameter values [SI] of the LN model with ``shoe`` ("hard" or "soft")."""
    return LN_COMMON | LN_SHOE[shoe] | overrides


def ln_y0(v0=LN_V0):
    """State at touchdown ``[x1..x4, v1..v4]``: springs unstretched, all masses at ``v0``."""
    return [0.0] * 4 + [v0] * 4


def ln_ground_force_scalar(x1, v1, p):
    """Fg [N] for one compression x1 [m] and compression rate v1 [m/s]."""
    if not x1 > 0:
        return 0.0
    F = p["A_c"] * (p["a"] * x1 ** p["b"] + p["c"] * x1 ** p["d"] * v1 ** p["e"])
    return F if F > 0 else 0.0


def ln_ground_force(x1, v1, p):
    """Fg [N], vectorised over arrays ``x1`` [m] and ``v1`` [m/s]."""
    x1, v1 = np.broadcast_arrays(np.asarray(x1, dtype=float), np.asarray(v1, dtype=float))
    return np.array([ln_ground_force_scalar(a, b, p) for a, b in zip(x1.ravel(), v1.ravel())]
                    ).reshape(x1.shape)


def ln_rhs(p):
    """``f(t, y)`` of the LN equations for :func:`scipy.integrate.solve_ivp`.

    ``y = [x1, x2, x3, x4, v1, v2, v3, v4]``; returns ``[v1..v4, a1..a4]``.
    """
    m1, m2, m3, m4 = p["m1"], p["m2"], p["m3"], p["m4"]
    k1, k2, k3, k4, k5 = p["k1"], p["k2"], p["k3"], p["k4"], p["k5"]
    c1, c2, c4, g = p["c1"], p["c2"], p["c4"], p["g"]

    def f(t, y):
        x1, x2, x3, x4, v1, v2, v3, v4 = y
        Fg = ln_ground_force_scalar(x1, v1, p)
        a1 = (m1 * g - Fg - k1 * (x1 - x3) - k2 * (x1 - x2) - c1 * (v1 - v3) - c2 * (v1 - v2)) / m1
        a2 = (m2 * g + k2 * (x1 - x2) - k3 * (x2 - x3) + c2 * (v1 - v2)) / m2
        a3 = (m3 * g + k1 * (x1 - x3) + k3 * (x2 - x3) - (k4 + k5) * (x3 - x4)
              + c1 * (v1 - v3) - c4 * (v3 - v4)) / m3
        a4 = (m4 * g + (k4 + k5) * (x3 - x4) + c4 * (v3 - v4)) / m4
        return [v1, v2, v3, v4, a1, a2, a3, a4]

    return f
