"""Planar multibody models (runimpact.planar) against answers found without the library.

Known answers: equations of motion typed here by hand (double pendulum,
two-segment leg) and derived here with ``sympy.physics.mechanics.LagrangesMethod``
from a Lagrangian typed here; conservation of energy; a locked body against
the library's one-body MSD model (itself tested against closed forms);
scipy's B-spline against the compiled spline evaluator; Newton's laws.

Conventions (planar): x forward, z up, angles counter-clockwise; a
segment-frame point (a, b) is at O + (a cos phi - b sin phi, a sin phi + b cos phi).
"""


import numpy as np
import pytest
import sympy as sm
from scipy.integrate import solve_ivp
from scipy.interpolate import make_interp_spline
from sympy.physics import mechanics as me

import runimpact as ri
from runimpact import contact as ct
from runimpact import planar as pl
from runimpact.models import GROUND, Body, Contact, MSDModel, Parameter

G = 9.81


def is_zero(expr):
    """Symbolic zero: trigonometric sums expanded, then simplified if needed."""
    e = sm.expand(sm.expand_trig(sm.sympify(expr)))
    return e == 0 or sm.simplify(e) == 0


# ----------------------------------------------------------------- models
def pendulum(spring=False):
    """Double pendulum pinned at the origin: upper (root) and lower segments."""
    upper = pl.Segment("upper", 2.0, 0.08, com=(0.0, -0.3), points={"distal": (0.0, -0.6)})
    lower = pl.Segment("lower", 1.5, 0.05, com=(0.0, -0.25), points={"tip": (0.0, -0.5)})
    torque = (pl.RotationalSpringDamper("k_el", "c_el", "th0_el"),) if spring else ()
    params = dict(k_el=40.0, c_el=0.0, th0_el=0.2) if spring else {}
    return pl.PlanarModel("double-pendulum", [upper, lower],
                          [pl.Joint("elbow", "upper", "lower", "distal", torque=torque)],
                          pl.Base("upper", fixed=True), params=params)


LEG = dict(m1=7.0, I1=0.12, d1=0.18, L1=0.42, m2=3.5, I2=0.05, d2=0.19, L2=0.43)


def leg(k=2.0e4, c=0.0):
    """Free two-segment leg (thigh root, knee free) with a spring contact at the ankle."""
    p = LEG
    thigh = pl.Segment("thigh", p["m1"], p["I1"], com=(0.0, -p["d1"]), points={"knee": (0.0, -p["L1"])})
    shank = pl.Segment("shank", p["m2"], p["I2"], com=(0.0, -p["d2"]), points={"ankle": (0.0, -p["L2"])})
    law = ct.LinearContact({"k": "k_g", "c": "c_g"})
    return pl.PlanarModel("leg", [thigh, shank], [pl.Joint("knee", "thigh", "shank", "knee")],
                          pl.Base("thigh"), contacts=[pl.ContactPoint("shank", "ankle", law)],
                          params=dict(k_g=k, c_g=c))


ALLEN_H = dict(k1h=6.0e4, k2h=2.0e6, k3h=4.0e4, k4h=1.0, k5h=500.0, k6h=50.0)
AP_T = dict(d1=300.0, d2=60.0, c_ap=0.5, mu=0.8, v_ref=0.05)
T_DRIVE = 0.25


def driven_leg(knee=None, ankle=None, base=None):
    """Thigh (root, driven angle), shank and foot on driven knee and ankle.

    Heel: Allen vertical and horizontal laws; toe: Anderson-Pandy with smooth
    Coulomb friction.  Both points lie 0.07 m below the ankle (same height
    when the foot is level).
    """
    tt = np.linspace(0.0, T_DRIVE, 8)
    const = lambda v: pl.Spline(tt, np.full_like(tt, v))  # noqa: E731
    thigh = pl.Segment("thigh", 7.0, 0.12, com=(0.0, -0.18), points={"knee": (0.0, -0.42)})
    shank = pl.Segment("shank", 3.5, 0.05, com=(0.0, -0.19), points={"ankle": (0.0, -0.43)})
    foot = pl.Segment("foot", 1.0, 0.004, com=(0.05, -0.04),
                      points={"heel": (-0.05, -0.07), "toe": (0.15, -0.07)})
    joints = [pl.Joint("knee", "thigh", "shank", "knee", drive=knee or const(-0.3)),
              pl.Joint("ankle", "shank", "foot", "ankle", drive=ankle or const(0.3))]
    heel = pl.ContactPoint(
        "foot", "heel", ct.AllenContact({"k1": "k1h", "k2": "k2h", "k3": "k3h"}),
        ct.AllenHorizontalContact({"k4": "k4h", "k5": "k5h", "k6": "k6h"}))
    toe = pl.ContactPoint("foot", "toe", ct.AndersonPandyContact({"c": "c_ap"}),
                          pl.CoulombFriction("mu", "v_ref"))
    return pl.PlanarModel("driven-leg", [thigh, shank, foot], joints,
                          pl.Base("thigh", angle=base or const(0.0)), contacts=[heel, toe],
                          params={**ALLEN_H, **AP_T})


def wobbly():
    """Pendulum with a knee spring, an Allen wobbling mass (upper) and a linear one (lower)."""
    upper = pl.Segment("upper", 2.0, 0.08, com=(0.0, -0.3),
                       points={"proximal": (0.0, 0.0), "distal": (0.0, -0.6)})
    lower = pl.Segment("lower", 1.5, 0.05, com=(0.0, -0.25))
    wob = [pl.WobblingMass("uw", "upper", 3.0, 0.06, (0.0, -0.3), pl.AllenCoupling("k7", "k8")),
           pl.WobblingMass("lw", "lower", 2.0, 0.03, (0.01, -0.25),
                           pl.LinearCoupling("kl", "cl", "kp", "cp"))]
    return pl.PlanarModel(
        "wobbly", [upper, lower],
        [pl.Joint("elbow", "upper", "lower", "distal",
                  torque=(pl.RotationalSpringDamper("k_el", "c_el", "th0_el"),))],
        pl.Base("upper", fixed=True), wobbling=wob,
        params=dict(k_el=30.0, c_el=0.0, th0_el=0.1, k7=3.0e7, k8=0.0, eps_wobble=1e-6,
                    kl=3.0e4, cl=0.0, kp=1.5e4, cp=0.0))


@pytest.fixture(scope="module")
def pend():
    m = pendulum()
    m.compiled()
    return m


@pytest.fixture(scope="module")
def legm():
    m = leg()
    m.compiled()
    return m


@pytest.fixture(scope="module")
def driven():
    m = driven_leg()
    m.compiled()
    return m


# ====================================================== equations of motion
def pendulum_hand(s):
    """Double pendulum in (phi, theta) typed by hand (theta relative).

    M = [[I1 + I2 + m1 d1^2 + m2 (L^2 + d2^2 + 2 L d2 cos th), I2 + m2 (d2^2 + L d2 cos th)],
         [I2 + m2 (d2^2 + L d2 cos th), I2 + m2 d2^2]]
    f = [-g (m1 d1 sin phi + m2 (L sin phi + d2 sin(phi + th))) + m2 L d2 sin th (w2^2 - w1^2),
         -m2 L d2 sin th w1^2 - m2 g d2 sin(phi + th)],  w1 = phi', w2 = phi' + th'.
    """
    m1, I1, d1, L, m2, I2, d2, g = (s[k] for k in ("m1", "I1", "d1", "L", "m2", "I2", "d2", "g"))
    ph, th, w1, wt = s["phi"], s["th"], s["w1"], s["wt"]
    w2 = w1 + wt
    M = sm.Matrix([[I1 + I2 + m1 * d1**2 + m2 * (L**2 + d2**2 + 2 * L * d2 * sm.cos(th)),
                    I2 + m2 * (d2**2 + L * d2 * sm.cos(th))],
                   [I2 + m2 * (d2**2 + L * d2 * sm.cos(th)), I2 + m2 * d2**2]])
    f = sm.Matrix([-g * (m1 * d1 * sm.sin(ph) + m2 * (L * sm.sin(ph) + d2 * sm.sin(ph + th)))
                   + m2 * L * d2 * sm.sin(th) * (w2**2 - w1**2),
                   -m2 * L * d2 * sm.sin(th) * w1**2 - m2 * g * d2 * sm.sin(ph + th)])
    return M, f


def pendulum_symbols(eq):
    """Model symbols and the hand derivation's names for them (collinear geometry)."""
    S = eq.symbol
    d1, L, d2 = sm.symbols("d1 L d2", positive=True)
    geometry = {S("xcom_upper"): 0, S("zcom_upper"): -d1, S("x_upper_distal"): 0,
                S("z_upper_distal"): -L, S("xcom_lower"): 0, S("zcom_lower"): -d2,
                S("x_lower_tip"): 0, S("z_lower_tip"): -sm.Symbol("Ltip")}
    s = dict(m1=S("m_upper"), I1=S("I_upper"), m2=S("m_lower"), I2=S("I_lower"), g=S("g"),
             d1=d1, L=L, d2=d2, phi=S("q_angle"), th=S("q_elbow"), w1=S("u_angle"), wt=S("u_elbow"))
    return s, geometry


def test_double_pendulum_matches_hand_derivation(pend):
    eq = pend.derive()
    assert eq.coordinate_names == ["angle", "elbow"]
    s, geometry = pendulum_symbols(eq)
    M_hand, f_hand = pendulum_hand(s)
    M = eq.mass_matrix.xreplace(geometry)
    f = eq.forcing.xreplace(geometry)
    for i in range(2):
        assert is_zero(f[i] - f_hand[i]), f"f[{i}]"
        for j in range(2):
            assert is_zero(M[i, j] - M_hand[i, j]), f"M[{i},{j}]"


def lagrange(L_expr, q, forcelist=None, frame=None):
    LM = me.LagrangesMethod(L_expr, q, forcelist=forcelist, frame=frame)
    LM.form_lagranges_equations()
    return LM.mass_matrix, LM.forcing


def test_double_pendulum_matches_lagranges_method(pend):
    """General geometry (points off the segment axes), Lagrangian typed here."""
    eq = pend.derive()
    S = eq.symbol
    t = me.dynamicsymbols._t
    ph, th = me.dynamicsymbols("ph th")
    m1, I1, m2, I2, g = S("m_upper"), S("I_upper"), S("m_lower"), S("I_lower"), S("g")
    a1, b1 = S("xcom_upper"), S("zcom_upper")
    ja, jb = S("x_upper_distal"), S("z_upper_distal")
    a2, b2 = S("xcom_lower"), S("zcom_lower")

    def rot(phi, a, b):
        return (a * sm.cos(phi) - b * sm.sin(phi), a * sm.sin(phi) + b * sm.cos(phi))

    c1 = rot(ph, a1, b1)
    knee = rot(ph, ja, jb)
    r2 = rot(ph + th, a2, b2)
    c2 = (knee[0] + r2[0], knee[1] + r2[1])
    v1 = [sm.diff(e, t) for e in c1]
    v2 = [sm.diff(e, t) for e in c2]
    T = (m1 * (v1[0]**2 + v1[1]**2) + I1 * ph.diff(t)**2
         + m2 * (v2[0]**2 + v2[1]**2) + I2 * (ph.diff(t) + th.diff(t))**2) / 2
    V = g * (m1 * c1[1] + m2 * c2[1])
    M_L, f_L = lagrange(T - V, [ph, th])
    sub = {ph.diff(t): S("u_angle"), th.diff(t): S("u_elbow")}
    sub2 = {ph: S("q_angle"), th: S("q_elbow")}
    M_L = M_L.xreplace(sub).xreplace(sub2)
    f_L = f_L.xreplace(sub).xreplace(sub2)
    for i in range(2):
        assert is_zero(eq.forcing[i] - f_L[i]), f"f[{i}]"
        for j in range(2):
            assert is_zero(eq.mass_matrix[i, j] - M_L[i, j]), f"M[{i},{j}]"


def leg_hand(s):
    """Free two-segment leg, speeds (x', z', phi', theta'), typed by hand.

    Jacobians of the centres of mass (c = cos, s = sin of phi1 = phi and
    phi2 = phi + theta):  J1 = [[1, 0, d1 c1, 0], [0, 1, d1 s1, 0]],
    J2 = [[1, 0, L1 c1 + d2 c2, d2 c2], [0, 1, L1 s1 + d2 s2, d2 s2]],
    angular rows [0, 0, 1, 0] and [0, 0, 1, 1].  M = sum m J^T J + I Jw^T Jw.
    Forcing f = sum J^T (F - m Jdot u):  centripetal accelerations
    Jdot u = (-d1 s1 w1^2, d1 c1 w1^2) and
    (-L1 s1 w1^2 - d2 s2 w2^2, L1 c1 w1^2 + d2 c2 w2^2); weights (0, -m g);
    the ankle force (0, Fz) at the point (0, -L2) of the shank, whose
    Jacobian is J2 with d2 -> L2.
    """
    m1, I1, d1, L1, m2, I2, d2, L2, g = (s[k] for k in ("m1", "I1", "d1", "L1", "m2", "I2", "d2", "L2", "g"))
    ph, th, w1, wt, Fz = s["phi"], s["th"], s["w1"], s["wt"], s["Fz"]
    w2 = w1 + wt
    c1, s1, c2, s2 = sm.cos(ph), sm.sin(ph), sm.cos(ph + th), sm.sin(ph + th)
    M = sm.zeros(4, 4)
    M[0, 0] = M[1, 1] = m1 + m2
    M[0, 2] = m1 * d1 * c1 + m2 * (L1 * c1 + d2 * c2)
    M[0, 3] = m2 * d2 * c2
    M[1, 2] = m1 * d1 * s1 + m2 * (L1 * s1 + d2 * s2)
    M[1, 3] = m2 * d2 * s2
    M[2, 2] = I1 + I2 + m1 * d1**2 + m2 * (L1**2 + d2**2 + 2 * L1 * d2 * sm.cos(th))
    M[2, 3] = I2 + m2 * (d2**2 + L1 * d2 * sm.cos(th))
    M[3, 3] = I2 + m2 * d2**2
    for i in range(4):
        for j in range(i):
            M[i, j] = M[j, i]
    f = sm.Matrix([
        m1 * d1 * s1 * w1**2 + m2 * (L1 * s1 * w1**2 + d2 * s2 * w2**2),
        -m1 * d1 * c1 * w1**2 - m2 * (L1 * c1 * w1**2 + d2 * c2 * w2**2) - (m1 + m2) * g + Fz,
        -g * (m1 * d1 * s1 + m2 * (L1 * s1 + d2 * s2)) + m2 * L1 * d2 * sm.sin(th) * (w2**2 - w1**2)
        + Fz * (L1 * s1 + L2 * s2),
        -m2 * d2 * L1 * sm.sin(th) * w1**2 - m2 * g * d2 * s2 + Fz * L2 * s2,
    ])
    return M, f


def test_leg_matches_hand_derivation(legm):
    eq = legm.derive()
    S = eq.symbol
    assert eq.coordinate_names == ["x", "z", "angle", "knee"]
    d1, L1, d2, L2 = sm.symbols("d1 L1 d2 L2", positive=True)
    geometry = {S("xcom_thigh"): 0, S("zcom_thigh"): -d1, S("x_thigh_knee"): 0, S("z_thigh_knee"): -L1,
                S("xcom_shank"): 0, S("zcom_shank"): -d2, S("x_shank_ankle"): 0, S("z_shank_ankle"): -L2}
    s = dict(m1=S("m_thigh"), I1=S("I_thigh"), m2=S("m_shank"), I2=S("I_shank"), g=S("g"),
             d1=d1, L1=L1, d2=d2, L2=L2, phi=S("q_angle"), th=S("q_knee"), w1=S("u_angle"),
             wt=S("u_knee"), Fz=S("F_ankle_z"))
    M_hand, f_hand = leg_hand(s)
    M = eq.mass_matrix.xreplace(geometry)
    f = eq.forcing.xreplace(geometry)
    for i in range(4):
        assert is_zero(f[i] - f_hand[i]), f"f[{i}]"
        for j in range(4):
            assert is_zero(M[i, j] - M_hand[i, j]), f"M[{i},{j}]"
    # The contact force is the law of the ankle's compression -z and rate -z'.
    (F, law), = eq.forces
    assert F == S("F_ankle_z")
    z_ankle = eq.outputs["contact.ankle.z"].xreplace(geometry)
    assert is_zero(z_ankle - (S("q_z") - L1 * sm.cos(S("q_angle")) - L2 * sm.cos(S("q_angle") + S("q_knee"))))


def test_leg_matches_lagranges_method(legm):
    """Lagrangian typed here, with the contact force as a force on the ankle point."""
    eq = legm.derive()
    S = eq.symbol
    t = me.dynamicsymbols._t
    x, z, ph, th = me.dynamicsymbols("x z ph th")
    m1, I1, m2, I2, g = S("m_thigh"), S("I_thigh"), S("m_shank"), S("I_shank"), S("g")

    def rot(phi, a, b):
        return (a * sm.cos(phi) - b * sm.sin(phi), a * sm.sin(phi) + b * sm.cos(phi))

    r1 = rot(ph, S("xcom_thigh"), S("zcom_thigh"))
    k = rot(ph, S("x_thigh_knee"), S("z_thigh_knee"))
    r2 = rot(ph + th, S("xcom_shank"), S("zcom_shank"))
    ra = rot(ph + th, S("x_shank_ankle"), S("z_shank_ankle"))
    c1 = (x + r1[0], z + r1[1])
    c2 = (x + k[0] + r2[0], z + k[1] + r2[1])
    ankle = (x + k[0] + ra[0], z + k[1] + ra[1])
    v1 = [sm.diff(e, t) for e in c1]
    v2 = [sm.diff(e, t) for e in c2]
    T = (m1 * (v1[0]**2 + v1[1]**2) + I1 * ph.diff(t)**2
         + m2 * (v2[0]**2 + v2[1]**2) + I2 * (ph.diff(t) + th.diff(t))**2) / 2
    V = g * (m1 * c1[1] + m2 * c2[1])
    N = me.ReferenceFrame("N")
    A = me.Point("A")
    A.set_vel(N, sm.diff(ankle[0], t) * N.x + sm.diff(ankle[1], t) * N.y)
    M_L, f_L = lagrange(T - V, [x, z, ph, th], forcelist=[(A, S("F_ankle_z") * N.y)], frame=N)
    q = [x, z, ph, th]
    names = ["x", "z", "angle", "knee"]
    sub = {qi.diff(t): S(f"u_{n}") for qi, n in zip(q, names)}
    sub2 = {qi: S(f"q_{n}") for qi, n in zip(q, names)}
    M_L = M_L.xreplace(sub).xreplace(sub2)
    f_L = f_L.xreplace(sub).xreplace(sub2)
    for i in range(4):
        assert is_zero(eq.forcing[i] - f_L[i]), f"f[{i}]"
        for j in range(4):
            assert is_zero(eq.mass_matrix[i, j] - M_L[i, j]), f"M[{i},{j}]"


# ============================================================ conservation
def test_double_pendulum_conserves_energy_and_free_joint_transmits_no_moment(pend):
    r = pl.simulate(pend, 2.0, q0={"angle": 2.0, "elbow": -1.0}, u0={"elbow": 3.0}, dt=1e-3,
                    rtol=1e-10, atol=1e-12)
    E = r.total_energy
    assert np.ptp(r.segments["lower"].angle) > 3.0          # a large, chaotic swing
    assert np.max(np.abs(E - E[0])) < 1e-7 * np.max(np.abs(r.energy["kinetic"]))
    # A pin without torque transmits no moment (Newton-Euler on the lower segment).
    scale = 1.5 * 9.81 * 0.25
    assert np.max(np.abs(r.joints["elbow"].moment)) < 1e-10 * scale
    assert np.all(r.joints["elbow"].torque == 0)


def test_spring_joint_and_wobbling_masses_conserve_energy():
    m = wobbly()
    r = pl.simulate(m, 1.0, q0={"angle": 0.8, "elbow": -0.4, "uw_dx": 0.004, "uw_dz": -0.003,
                                "uw_rot": 0.05, "lw_dx": 0.003, "lw_dz": 0.002}, dt=1e-3,
                    rtol=1e-10, atol=1e-12)
    E = r.total_energy
    assert np.max(r.energy["elastic"]) > 0.1          # the springs do store energy
    assert np.max(np.abs(r.wobbling["lw"].displacement)) > 1e-3
    assert np.max(np.abs(E - E[0])) < 1e-7 * np.max(r.energy["kinetic"])
    # The joint moment equals the spring torque -k (theta - theta0).
    tau = -30.0 * (r.joints["elbow"].angle - 0.1)
    assert np.allclose(r.joints["elbow"].torque, tau, rtol=0, atol=1e-12)
    assert np.allclose(r.joints["elbow"].moment, tau, rtol=0, atol=1e-8 * np.max(np.abs(tau)))
    # With damping on, energy only decreases.
    rd = pl.simulate(m.with_params(k8=200.0, cl=50.0, cp=50.0, c_el=0.5), 0.5,
                     q0={"angle": 0.8, "uw_dx": 0.004, "lw_dz": 0.002}, dt=1e-3, rtol=1e-10, atol=1e-12)
    Ed = rd.total_energy
    assert Ed[-1] < Ed[0] - 1e-3
    assert np.all(np.diff(Ed) < 1e-9)


def test_leg_on_spring_contact_conserves_energy(legm):
    """Dropped on its ankle onto a linear spring (no damping): T + V + k x^2/2 is constant."""
    k = 2.0e4
    r = pl.simulate(legm, 0.6, q0={"angle": 0.3, "knee": -0.5, "z": 0.95}, u0={"x": 1.0, "angle": -1.0},
                    dt=2e-4, rtol=1e-10, atol=1e-12)
    cp = r.contacts["ankle"]
    assert cp.compression.max() > 0.01                       # it did land
    x = np.maximum(cp.compression, 0.0)
    E = r.total_energy + 0.5 * k * x**2
    assert np.max(np.abs(E - E[0])) < 1e-6 * abs(E[0])
    # Newton on the whole body: m a_com = GRF + weight.
    mt = legm.total_mass()
    assert np.allclose(mt * (r.com_acceleration[:, 1] + G), r.grf_z, atol=1e-8 * r.grf_z.max())
    assert np.allclose(mt * r.com_acceleration[:, 0], r.grf_x, atol=1e-8 * r.grf_z.max())
    assert np.all(r.grf_x == 0)


# =================================================== locked joints = one body
def test_locked_model_equals_one_body_model(driven):
    """Every angle driven at a constant: the body translates and its GRF is the
    one-body model's with the same two laws in parallel (runimpact.simulate)."""
    v0 = 1.2
    r = pl.simulate(driven, 0.2, com_velocity=(0.0, -v0), touchdown=True, dt=1e-4,
                    rtol=1e-10, atol=1e-12)
    heel, toe = r.contacts["heel"], r.contacts["toe"]
    assert np.allclose(heel.compression, toe.compression, atol=1e-12)   # foot level
    mass = driven.total_mass()
    params = (Parameter("m", mass, "kg", minimum=0.0, strict=True),
              Parameter("v0", v0, "m/s"), Parameter("g", G, "m/s^2"),
              *(Parameter(k, v, "") for k, v in {**ALLEN_H, **AP_T}.items()))
    one = MSDModel(
        name="one-body", title="one body, two ground laws", parameters=params,
        citation="", source="", sketch="", notes=(),
        bodies=(Body("m1", "m"),),
        elements=(Contact("F_h", GROUND, "m1", ct.AllenContact({"k1": "k1h", "k2": "k2h", "k3": "k3h"})),
                  Contact("F_t", GROUND, "m1", ct.AndersonPandyContact({"c": "c_ap"}))),
        touchdown_velocity=("v0",))
    ref = ri.simulate(one, 0.2, dt=1e-4, rtol=1e-10, atol=1e-12, stop_at_takeoff=False)
    n = min(len(ref.t), len(r.t))
    assert np.allclose(ref.t[:n], r.t[:n])
    assert np.max(r.grf_z) > 500.0
    assert np.allclose(r.grf_z[:n], ref.grf[:n], rtol=0, atol=1e-6 * ref.grf.max())
    # One-body displacement (down) = compression of the contact points.
    assert np.allclose(heel.compression[:n], ref.x[:n, 0], atol=1e-9)
    assert np.allclose(r.grf_x, 0.0, atol=1e-9)
    assert np.allclose(r.segments["foot"].angular_velocity, 0.0, atol=1e-12)


# ============================================================== drives
def test_driven_joint_reproduces_its_input(driven):
    tt = np.linspace(0.0, T_DRIVE, 12)
    knee_data = -0.3 - 1.2 * np.sin(9.0 * tt)
    ankle_data = 0.3 + 0.4 * tt - 2.0 * tt**2
    base_data = 0.2 * np.cos(6.0 * tt)
    m = driven.with_drives(knee=pl.Spline(tt, knee_data), ankle=pl.Spline(tt, ankle_data),
                           base=pl.Spline(tt, base_data))
    assert m._structure_key() == driven._structure_key()     # no new derivation
    dt = T_DRIVE / 11 / 20      # the knots lie on the output grid
    r = pl.simulate(m, T_DRIVE, q0={"z": 1.5}, dt=dt)
    assert r.t[-1] == pytest.approx(T_DRIVE)

    def axis_angle(seg, a, b):
        p = r.segments[seg].points
        v = p[b] - p[a]
        return np.arctan2(v[:, 0], -v[:, 1])      # angle of a segment hanging along -z

    thigh = axis_angle("thigh", "origin", "knee")
    shank = axis_angle("shank", "origin", "ankle")
    knee_measured = shank - thigh
    ref = make_interp_spline(tt, knee_data, k=5)
    assert np.allclose(thigh, make_interp_spline(tt, base_data, k=5)(r.t), atol=1e-12)
    assert np.allclose(knee_measured, ref(r.t), atol=1e-12)
    on_knots = np.isin(np.round(r.t / dt).astype(int), np.arange(12) * 20)
    assert on_knots.sum() == 12
    assert np.allclose(knee_measured[on_knots], knee_data, atol=1e-12)
    assert np.allclose(r.joints["knee"].rate, ref(r.t, 1), rtol=1e-10, atol=1e-10)
    assert np.allclose(r.joints["knee"].acceleration, ref(r.t, 2), rtol=1e-9, atol=1e-8)
    foot = r.segments["foot"].angle
    assert np.allclose(foot - shank, make_interp_spline(tt, ankle_data, k=5)(r.t), atol=1e-12)


def test_spline_evaluator_matches_scipy():
    rng = np.random.default_rng(3)
    tt = np.sort(rng.uniform(0, 1, 15))
    yy = rng.normal(size=15)
    s = pl.Spline(tt, yy, name="test")
    ref = make_interp_spline(tt, yy, k=5)
    ts = np.concatenate([rng.uniform(tt[0], tt[-1], 200), tt])
    for nu in range(3):
        assert np.allclose(s(ts, nu), ref(ts, nu), rtol=1e-10, atol=1e-10 * np.abs(ref(ts, nu)).max())
    assert np.allclose(s(tt), yy, atol=1e-12)
    # The compiled evaluator, through a model whose base angle is the spline.
    seg = pl.Segment("a", 1.0, 0.1, points={"p": (1.0, 0.0)})
    m = pl.PlanarModel("spin", [seg], [], pl.Base("a", fixed=True, angle=pl.Spline(tt - tt[0], yy)))
    r = pl.simulate(m, tt[-1] - tt[0], dt=1e-3)
    assert np.allclose(r.segments["a"].angle, ref(r.t + tt[0]), atol=1e-12)
    assert np.allclose(r.segments["a"].angular_velocity, ref(r.t + tt[0], 1), rtol=1e-10, atol=1e-9)
    assert np.allclose(r.segments["a"].angular_acceleration, ref(r.t + tt[0], 2), rtol=1e-9, atol=1e-7)
    assert m.coordinate_names == []


# ============================================================ contact laws
def test_every_contact_force_equals_its_law(driven):
    tt = np.linspace(0.0, T_DRIVE, 10)
    # The toe lands first and slides, then the foot rolls back onto the heel.
    m = driven.with_drives(ankle=pl.Spline(tt, 0.25 + 0.5 * tt), knee=pl.Spline(tt, -0.3 + 0.8 * tt),
                           base=pl.Spline(tt, 0.3 * tt))
    r = pl.simulate(m, 0.2, com_velocity=(2.0, -1.0), touchdown=True, dt=1e-4)
    heel, toe = r.contacts["heel"], r.contacts["toe"]
    vals = m.values()
    assert heel.compression.max() > 5e-3 and toe.compression.max() > 5e-3    # both land
    assert np.abs(heel.fx).max() > 100.0 and np.abs(toe.fx).max() > 100.0    # and push sideways
    assert np.abs(toe.vx[toe.compression > 0]).max() > 10 * vals["v_ref"]    # the toe slides
    def own(law):           # the law's own parameter values
        return {k: vals[k] for k in law.parameters}

    heel_v = ct.AllenContact({"k1": "k1h", "k2": "k2h", "k3": "k3h"})
    toe_v = ct.AndersonPandyContact({"c": "c_ap"})
    heel_h = ct.AllenHorizontalContact({"k4": "k4h", "k5": "k5h", "k6": "k6h"})
    fz_h = heel_v.force(heel.compression, heel.compression_rate, **own(heel_v))
    fz_t = toe_v.force(toe.compression, toe.compression_rate, **own(toe_v))
    assert np.allclose(heel.fz, fz_h, rtol=1e-12, atol=1e-9)
    assert np.allclose(toe.fz, fz_t, rtol=1e-12, atol=1e-9)
    fx_h = heel_h.force(heel.s, heel.vx, heel.fz, **own(heel_h))
    fx_t = ct.smooth_coulomb(toe.vx, vals["mu"], vals["v_ref"], toe.fz)
    assert np.allclose(heel.fx, fx_h, rtol=1e-12, atol=1e-9)
    assert np.allclose(toe.fx, fx_t, rtol=1e-12, atol=1e-9)
    assert np.allclose(r.grf_z, heel.fz + toe.fz) and np.allclose(r.grf_x, heel.fx + toe.fx)
    # s is the heel's horizontal displacement from where it touched down.
    i = np.flatnonzero(heel.compression > 0)[0]
    w = -heel.compression[i - 1] / (heel.compression[i] - heel.compression[i - 1])
    x_td = heel.x[i - 1] + w * (heel.x[i] - heel.x[i - 1])
    on = heel.compression > 0
    assert np.allclose(heel.s[on][:50], (heel.x - x_td)[on][:50], atol=2e-6)
    assert np.all(heel.s[:i - 1] == 0)
    # Newton on the whole body holds with all the laws at work.
    mt = m.total_mass()
    assert np.allclose(mt * r.com_acceleration[:, 0], r.grf_x, atol=1e-8 * r.grf_z.max())
    assert np.allclose(mt * (r.com_acceleration[:, 1] + G), r.grf_z, atol=1e-8 * r.grf_z.max())


def test_takeoff_stop_and_initial_state(driven):
    r = pl.simulate(driven, 0.25, com_velocity=(0.5, -1.0), touchdown=True, stop_at_takeoff=True)
    assert r.status == 1 and r.takeoff == pytest.approx(r.t[-1])
    assert r.grf_z[-1] <= 1e-6 * r.grf_z.max()
    assert r.com_velocity[0] == pytest.approx([0.5, -1.0], abs=1e-12)
    zmin = min(c.z[0] for c in r.contacts.values())
    assert zmin == pytest.approx(0.0, abs=1e-12)


def test_compiled_integrator_matches_solve_ivp(legm):
    """The generated right-hand side integrated by scipy gives the library's trajectory."""
    c = legm.compiled()
    p = legm.parameter_vector()
    y0 = legm.initial_state({"angle": 0.3, "knee": -0.5, "z": 0.9}, {"x": 1.0, "z": -0.5})
    r = pl.simulate(legm, 0.3, q0={"angle": 0.3, "knee": -0.5, "z": 0.9}, u0={"x": 1.0, "z": -0.5},
                    dt=1e-3, rtol=1e-10, atol=1e-12)

    def f(t, y):
        dy = np.empty_like(y)
        c.rhs(t, np.ascontiguousarray(y), p, dy)
        return dy

    sol = solve_ivp(f, (0, 0.3), y0, method="DOP853", rtol=1e-11, atol=1e-13, t_eval=r.t, max_step=1e-3)
    assert r.contacts["ankle"].compression.max() > 0.005
    for i, name in enumerate(legm.coordinate_names):
        assert np.allclose(r.q[name], sol.y[i], atol=1e-8), name


def test_hanging_pendulum_joint_force_is_the_weight_below(pend):
    r = pl.simulate(pend, 0.1, dt=1e-2)
    assert np.allclose(r.joints["elbow"].force, [[0.0, 1.5 * G]] * len(r.t), atol=1e-12)
    assert np.allclose(r.q["angle"], 0.0) and np.allclose(r.com[:, 0], 0.0)


# =============================================================== bad input
@pytest.mark.parametrize("kw, match", [
    (dict(mass=0.0, inertia=0.1), "'mass' must be > 0"),
    (dict(mass=-1.0, inertia=0.1), "'mass' must be > 0"),
    (dict(mass=1.0, inertia=0.0), "'inertia' must be > 0"),
    (dict(mass=1.0, inertia=-0.2), "'inertia' must be > 0"),
    (dict(mass=float("nan"), inertia=0.1), "mass"),
])
def test_segment_rejects_bad_mass_or_inertia(kw, match):
    with pytest.raises(ValueError, match=match):
        pl.Segment("shank", **kw)


def test_joint_naming_unknown_segment_or_point():
    a = pl.Segment("thigh", 1.0, 0.1, points={"knee": (0, -0.4)})
    b = pl.Segment("shank", 1.0, 0.1)
    with pytest.raises(ValueError, match="unknown segment 'shin'"):
        pl.PlanarModel("m", [a, b], [pl.Joint("knee", "thigh", "shin", "knee")], pl.Base("thigh"))
    with pytest.raises(ValueError, match="unknown point 'ankle'"):
        pl.PlanarModel("m", [a, b], [pl.Joint("knee", "thigh", "shank", "ankle")], pl.Base("thigh"))
    with pytest.raises(ValueError, match=r"segment\(s\) \['shank'\] hang from no joint"):
        pl.PlanarModel("m", [a, b], [], pl.Base("thigh"))
    with pytest.raises(ValueError, match="unknown segment 'hip'"):
        pl.PlanarModel("m", [a, b], [pl.Joint("knee", "thigh", "shank", "knee")], pl.Base("hip"))
    with pytest.raises(ValueError, match="child of two joints"):
        c = pl.Segment("foot", 1.0, 0.1)
        pl.PlanarModel("m", [a, b, c], [pl.Joint("j1", "thigh", "shank", "knee"),
                                         pl.Joint("j2", "foot", "shank", "origin"),
                                         pl.Joint("j3", "shank", "foot", "origin")], pl.Base("thigh"))


def test_spline_rejects_too_few_knots_and_times_outside_its_range():
    with pytest.raises(ValueError, match="too few knots"):
        pl.Spline([0.0, 0.1, 0.2, 0.3, 0.4], [0.0] * 5)
    with pytest.raises(ValueError, match="strictly increasing"):
        pl.Spline([0.0, 0.1, 0.1, 0.3, 0.4, 0.5], [0.0] * 6)
    s = pl.Spline(np.linspace(0, 0.2, 6), np.zeros(6), name="knee")
    with pytest.raises(ValueError, match="spline 'knee'.*outside the spline's time range"):
        s(0.3)
    with pytest.raises(ValueError, match="outside"):
        s([-0.1, 0.1])


def test_simulation_beyond_a_drive_is_refused(driven):
    with pytest.raises(ValueError, match=r"spline of 'base'.*\[0, 0.3\] s.*outside its time range"):
        pl.simulate(driven, 0.3)


def test_other_bad_input_names_the_culprit(legm, driven):
    with pytest.raises(ValueError, match="'m_thigh'"):
        legm.with_params(m_thigh=-2.0)
    with pytest.raises(ValueError, match="no parameter"):
        legm.with_params(m_thigh_typo=2.0)
    with pytest.raises(ValueError, match="unknown coordinate"):
        legm.initial_state({"hip": 0.1})
    with pytest.raises(ValueError, match="'k_g'.*has no value"):
        thigh = pl.Segment("thigh", 1.0, 0.1, points={"knee": (0, -0.4)})
        pl.PlanarModel("m", [thigh], [], pl.Base("thigh"),
                       contacts=[pl.ContactPoint("thigh", "knee", ct.LinearContact({"k": "k_g"}))],
                       params={"c": 1.0})
    with pytest.raises(ValueError, match=r"'mu' \(mu\) must be >= 0"):
        driven.with_params(mu=-1.0)
    with pytest.raises(ValueError, match="'k4h'"):
        driven.with_params(k4h=-1.0)
    with pytest.raises(ValueError, match="t_end"):
        pl.simulate(legm, -1.0)
    with pytest.raises(ValueError, match="'mass' must be > 0"):
        pl.WobblingMass("w", "thigh", 0.0, 0.1, (0, 0), pl.LinearCoupling("a", "b", "c", "d"))


def test_lapack_solver_gives_the_cholesky_derivatives(pend):
    """The two ways of solving M du/dt = f inside the compiled rhs agree."""
    c, cl = pend.compiled(), pend.compiled(solver="lapack")
    p = pend.parameter_vector()
    rng = np.random.default_rng(1)
    for _ in range(5):
        y = pend.initial_state(dict(zip(["angle", "elbow"], rng.normal(size=2))),
                               dict(zip(["angle", "elbow"], rng.normal(size=2))))
        d1, d2 = np.empty_like(y), np.empty_like(y)
        c.rhs(0.0, y, p, d1)
        cl.rhs(0.0, y, p, d2)
        assert np.allclose(d1, d2, rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="solver must be"):
        pend.compiled(solver="qr")


def test_segment_from_de_leva_parameters():
    from runimpact import anthropometry as an
    thigh = pl.Segment.hanging("thigh", an.segment_parameters("thigh", 72.6, 0.45), distal="knee")
    assert thigh.mass == pytest.approx(0.1416 * 72.6)
    assert thigh.com == pytest.approx((0.0, -0.4095 * 0.45))
    assert thigh.point("knee") == pytest.approx((0.0, -0.45))


# ================================================================== sweeps
def _sweep_vs_simulate(model, runs, t_end, **kw):
    """planar.sweep of the runs against planar.simulate of each run; returns the sweep."""
    params = {k: np.array([r["params"][k] for r in runs]) for k in runs[0]["params"]}
    vx = np.array([r["com_velocity"][0] for r in runs])
    vz = np.array([r["com_velocity"][1] for r in runs])
    sw = pl.sweep(model, params, t_end, com_velocity=(vx, vz), touchdown=True,
                  outputs=("grf_z", "grf_x", "com.z"), **kw)
    for i, r in enumerate(runs):
        ref = pl.simulate(model.with_params(**r["params"]), t_end, com_velocity=r["com_velocity"],
                          touchdown=True, **kw)
        k = int(sw.n_valid[i])
        grid = np.abs(ref.t - np.round(ref.t / kw.get("dt", 1e-4)) * kw.get("dt", 1e-4)) < 1e-12
        assert k == int(grid.sum())                         # every grid row, no more
        for name, ref_curve in (("grf_z", ref.grf_z), ("grf_x", ref.grf_x), ("com.z", ref.com[:, 1])):
            np.testing.assert_allclose(sw.outputs[name][i, :k], ref_curve[:k], rtol=0, atol=1e-9)
            assert np.all(np.isnan(sw.outputs[name][i, k:]))
        for c, h in ref.contacts.items():
            assert sw.max_compression(c)[i] == pytest.approx(h.compression[:k].max(), abs=1e-12)
            assert sw.max_horizontal(c)[i] == pytest.approx(np.abs(h.s[:k]).max(), abs=1e-12)
        assert sw.status[i] == ref.status and sw.nfev[i] == ref.nfev
        if ref.status == 1:
            assert sw.takeoff[i] == pytest.approx(ref.takeoff, abs=1e-12)
        np.testing.assert_allclose(sw.states[i], ref.model.initial_state(
            com_velocity=r["com_velocity"], touchdown=True), rtol=0, atol=1e-12)
    return sw


def test_sweep_runs_equal_simulate_of_their_parameters(driven):
    runs = [{"params": {"k1h": 6.0e4, "k2h": 2.0e6, "mu": 0.8}, "com_velocity": (0.5, -1.0)},
            {"params": {"k1h": 3.0e4, "k2h": 5.0e6, "mu": 0.5}, "com_velocity": (0.8, -0.7)},
            {"params": {"k1h": 1.2e5, "k2h": 1.0e6, "mu": 1.0}, "com_velocity": (0.2, -1.3)}]
    sw = _sweep_vs_simulate(driven, runs, 0.25, stop_at_takeoff=True, dt=1e-4)
    assert np.all(sw.status == 1) and len(sw) == 3 and sw.ok.all() and sw.failed.size == 0
    assert len(set(np.round(sw.takeoff, 6))) == 3                 # three different runs
    dh, dv = sw.foot_displacements()
    assert np.all(dv > 5e-3) and np.all(dh > 0)
    assert sw.messages == ["stopped at take-off"] * 3
    # the same without stopping at take-off, on another grid
    _sweep_vs_simulate(driven, runs[:2], 0.2, stop_at_takeoff=False, dt=2e-4)


def test_sweep_of_a_wobbling_model_and_its_excursions():
    m = wobbly()
    k7 = np.array([3.0e7, 1.0e8])
    sw = pl.sweep(m, {"k7": k7, "kl": [3.0e4, 1.0e4]}, 0.2, q0={"uw_dx": [0.01, 0.02], "elbow": 0.3},
                  outputs=("wob.uw.x", "joint.elbow.angle"), dt=1e-3)
    for i in range(2):
        ref = pl.simulate(m.with_params(k7=k7[i], kl=[3.0e4, 1.0e4][i]), 0.2, dt=1e-3,
                          q0={"uw_dx": [0.01, 0.02][i], "elbow": 0.3})
        np.testing.assert_allclose(sw.outputs["wob.uw.x"][i], ref.wobbling["uw"].com[:, 0], atol=1e-9, rtol=0)
        np.testing.assert_allclose(sw.outputs["joint.elbow.angle"][i], ref.joints["elbow"].angle,
                                   atol=1e-9, rtol=0)
        for w in ("uw", "lw"):
            exc = ref.wobbling[w].excursion
            np.testing.assert_allclose(exc, np.hypot(*ref.wobbling[w].displacement.T), atol=1e-15)
            assert sw.max_excursion(w)[i] == pytest.approx(exc.max(), abs=1e-12)
    assert sw.max_excursion("uw")[1] > sw.max_excursion("uw")[0]    # it started twice as far


def test_sweep_reports_failed_runs_and_keeps_the_others(driven):
    # run 1: a heel 1e4 times stiffer spikes within one output interval (status -5)
    params = {"k1h": [6.0e4, 6.0e8, 3.0e4], "k2h": [2.0e6, 2.0e10, 5.0e6]}
    kw = dict(com_velocity=(0.5, -1.0), touchdown=True, stop_at_takeoff=True, dt=1e-3)
    with pytest.raises(pl.PlanarSimulationError, match=r"1 of 3 runs failed.*\(runs \[1\]\)") as err:
        pl.sweep(driven, params, 0.25, **kw)
    sw = err.value.result
    assert list(sw.status[[0, 2]]) == [1, 1] and sw.status[1] == -5 and list(sw.failed) == [1]
    assert "does not resolve the GRF peak" in sw.messages[1]
    assert np.isnan(sw.max_compression("heel")[1]) and np.isfinite(sw.max_compression("heel")[[0, 2]]).all()
    with pytest.raises(pl.PlanarSimulationError) as one:            # simulate says the same
        pl.simulate(driven.with_params(k1h=6.0e8, k2h=2.0e10), 0.25, **kw)
    assert one.value.status == -5
    for i in (0, 2):                                                # the good runs are intact
        ref = pl.simulate(driven.with_params(k1h=params["k1h"][i], k2h=params["k2h"][i]), 0.25, **kw)
        k = int(sw.n_valid[i])
        np.testing.assert_allclose(sw.grf_z[i, :k], ref.grf_z[:k], atol=1e-9, rtol=0)
    with pytest.warns(RuntimeWarning, match="1 of 3 runs failed"):
        pl.sweep(driven, params, 0.25, errors="warn", **kw)
    quiet = pl.sweep(driven, params, 0.25, errors="ignore", **kw)
    assert list(quiet.status) == list(sw.status)


def test_sweep_refuses_bad_input_by_name(driven):
    with pytest.raises(ValueError, match=r"unknown parameter 'k1hh' \(did you mean 'k1h'\?\)"):
        pl.sweep(driven, {"k1hh": [1.0]}, 0.1)
    with pytest.raises(ValueError, match=r"run 1: .*'k1h'"):
        pl.sweep(driven, {"k1h": [6.0e4, -1.0]}, 0.1, touchdown=True)
    with pytest.raises(ValueError, match="differ in length"):
        pl.sweep(driven, {"k1h": [6.0e4, 5.0e4]}, 0.1, com_velocity=([0.1, 0.2, 0.3], -1.0))
    with pytest.raises(ValueError, match=r"unknown output 'grfz' \(did you mean 'grf_z'\?\)"):
        pl.sweep(driven, {"k1h": [6.0e4]}, 0.1, outputs=("grfz",))
    with pytest.raises(ValueError, match=r"unknown coordinate 'kne'"):
        pl.sweep(driven, None, 0.1, q0={"kne": 0.1})
    with pytest.raises(ValueError, match="must be finite"):
        pl.sweep(driven, {"k1h": [np.nan]}, 0.1)
    with pytest.raises(ValueError, match="memory_limit"):
        pl.sweep(driven, {"k1h": np.full(10, 6.0e4)}, 0.2, memory_limit=1000)
    with pytest.raises(ValueError, match="covers"):
        pl.sweep(driven, {"k1h": [6.0e4]}, 1.0)


def test_rigid_model_keeps_mass_centre_and_inertia():
    m = wobbly()
    r = m.rigid()
    assert r.name == "wobbly-rigid" and r.wobbling == () and r.total_mass() == pytest.approx(m.total_mass())
    assert not {"k7", "k8", "kl", "cl", "kp", "cp", "eps_wobble"} & set(r.params)
    assert {"k_el", "c_el", "th0_el"} <= set(r.params)
    up, low = r.segment("upper"), r.segment("lower")
    # upper: 2 kg at (0, -0.3) with 3 kg at (0, -0.3); lower: 1.5 kg at (0, -0.25), 2 kg at (0.01, -0.25)
    assert up.mass == 5.0 and up.com == pytest.approx((0.0, -0.3)) and up.inertia == pytest.approx(0.14)
    cx = 2.0 * 0.01 / 3.5
    assert low.com == pytest.approx((cx, -0.25))
    assert low.inertia == pytest.approx(0.05 + 0.03 + 1.5 * cx ** 2 + 2.0 * (0.01 - cx) ** 2)
    # at rest the two bodies have the same mass centre
    a = pl.simulate(m, 0.01, dt=0.01, q0={"elbow": 0.4})
    b = pl.simulate(r, 0.01, dt=0.01, q0={"elbow": 0.4})
    np.testing.assert_allclose(a.com[0], b.com[0], atol=1e-15)


def test_allen_coupling_coefficients_by_hand():
    # m = 2 kg, f = 10 Hz: k = 2 (20 pi)^2 = 7895.68 N/m at 10 mm -> k7 = k / (2 * 1e-4)
    k7, k8 = pl.AllenCoupling.coefficients(2.0, 10.0, 0.3, 0.01)
    assert k7 == pytest.approx(7895.6835 / 2e-4, rel=1e-7)
    assert k8 == pytest.approx(0.3 * np.sqrt(7895.6835 * 2.0), rel=1e-7)    # 37.70 N s/m
    with pytest.raises(ValueError, match="damping_ratio"):
        pl.AllenCoupling.coefficients(2.0, 10.0, -0.1, 0.01)
    with pytest.raises(ValueError, match="amplitude"):
        pl.AllenCoupling.coefficients(2.0, 10.0, 0.1, 0.0)
