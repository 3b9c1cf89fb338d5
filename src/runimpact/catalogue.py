"""The catalogue: every model of the review's Tables 1--3, declared once.

``model(name, **overrides)`` builds a model; ``catalogue()`` lists the
names.  Values are converted to SI units here, once, from the units printed
in the sources (kN/m, kN s/m).  Where a printed value is doubtful the model
carries a note; nothing is silently "corrected".

Sources: Nikooyan & Zadpoor 2011 (the review), Tables 1--3; the original
papers where ``../shared/notes/models.md`` records a check against them.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import math
from typing import Callable

from .constants import G
from .contact import KluteBergeContact, LinearContact, LiuNiggContact, PowerLawSoleContact
from .models import GROUND, Body, Contact, Damper, MSDModel, Parameter, Spring, SpringMassRunner

__all__ = ["model", "catalogue", "describe", "LN_SHOES", "LY_SHOES", "LY_SOILS", "KB_SETS"]

kN = 1e3

_REGISTRY: dict[str, tuple[Callable, str]] = {}


def _register(name, summary):
    def deco(fn):
        _REGISTRY[name] = (fn, summary)
        return fn
    return deco


def catalogue() -> list[str]:
    """Names of the catalogue's models, in the order of the book."""
    return list(_REGISTRY)


def describe() -> dict[str, str]:
    """Catalogue name -> one-line summary."""
    return {k: v[1] for k, v in _REGISTRY.items()}


def model(name: str, **overrides):
    """A model from the catalogue.

    Parameters
    ----------
    name : str
        One of :func:`catalogue`.
    **overrides
        Model options (e.g. ``shoe="soft"``) and parameter values in SI units
        (e.g. ``k1=1000.0`` [N/m]).

    Returns
    -------
    MSDModel or SpringMassRunner

    Raises
    ------
    KeyError
        For an unknown model name.
    ValueError
        For an unknown option or parameter, or an invalid value.
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a catalogue name (str), got {type(name).__name__} {name!r}")
    try:
        build, _ = _REGISTRY[name]
    except KeyError:
        close = difflib.get_close_matches(name, catalogue(), n=1)
        raise KeyError(f"no model {name!r} in the catalogue"
                       f"{f' (did you mean {close[0]!r}?)' if close else ''}; "
                       f"models are {catalogue()}") from None
    signature = inspect.signature(build).parameters
    options = {k: overrides.pop(k) for k in list(overrides) if k in signature}
    for k, v in options.items():
        if isinstance(v, (bool, type(None))):
            raise ValueError(f"model {name!r}: option {k}={v!r} is not a valid value "
                             f"(options of {name!r}: {list(signature)})")
    try:
        m = build(**options)
    except (TypeError, ValueError) as err:
        raise ValueError(f"model {name!r} with options {options}: {err} "
                         f"(options of {name!r}: {list(signature)})") from None
    return m.with_params(**overrides) if overrides else m


def _P(name, value, unit, description, minimum=None, strict=False, maximum=None):
    p = Parameter(name, None, unit, description, minimum, strict, maximum)
    return p if value is None else dataclasses.replace(p, value=p.checked(value))


def _mass(name, value, description):
    return _P(name, value, "kg", description, 0.0, strict=True)


def _k(name, value, description="spring stiffness"):
    return _P(name, value, "N/m", description, 0.0)


def _c(name, value, description="damping coefficient"):
    return _P(name, value, "N s/m", description, 0.0)


def _v(name, value, description):
    return _P(name, value, "m/s", description)


_g = _P("g", G, "m/s^2", "gravitational acceleration", 0.0)


# ---------------------------------------------------------------- one-body
@_register("hopping-1d", "1-D spring-mass hopping (Blickhan 1989; review eq 1)")
def _hopping(mass=70.0, k_ver=20.0 * kN, v0=0.8):
    return MSDModel(
        name="hopping-1d", title="One-body 1-D hopping model",
        bodies=(Body("m1", "m", "whole-body mass"),),
        elements=(Contact("F_g", GROUND, "m1", LinearContact({"k": "k_ver", "c": "c_ver"})),),
        parameters=(_mass("m", mass, "body mass"), _k("k_ver", k_ver, "vertical stiffness"),
                    _c("c_ver", 0.0, "leg damping (0: the undamped model of eq 1)"),
                    _v("v0", v0, "downward touchdown velocity"), _g),
        touchdown_velocity=("v0",),
        citation="blickhan1989; nikooyan2011review", source="review eq 1 (k_ver; the review's eq 2 mislabels it k_leg)",
        sketch="""
              [ m ]   x (down)
                |
                }  k_ver
                |
            ==========  ground
        """,
        notes=("Illustrative values (m = 70 kg, k_ver = 20 kN/m, v0 = 0.8 m/s); the review gives no numbers.",),
    )


@_register("spring-mass-2d", "2-D spring-mass running model, SLIP (Blickhan 1989; McMahon & Cheng 1990)")
def _slip(mass=70.0, k_leg=10.0 * kN, L0=0.95, theta0=0.35, vx0=3.5, vy0=0.6):
    return SpringMassRunner(
        name="spring-mass-2d", title="One-body 2-D spring-mass running model",
        parameters=(_mass("m", mass, "body mass"), _k("k_leg", k_leg, "leg stiffness"),
                    _P("L0", L0, "m", "rest leg length", 0.0, strict=True),
                    _P("theta0", theta0, "rad", "leg angle from vertical at touchdown", 0.0,
                       maximum=math.pi / 2),
                    _v("vx0", vx0, "forward speed at touchdown"),
                    _v("vy0", vy0, "downward velocity at touchdown"), _g),
        citation="blickhan1989; mcmahon1990", source="review section 2.1.1 (eq 3 is 1-D; this is the 2-D model it describes)",
        sketch=SpringMassRunner.__doc__.split("::")[1],
        notes=("Illustrative running values (3.5 m/s, k_leg = 10 kN/m, L0 = 0.95 m).",),
    )


# ---------------------------------------------------------------- two-body
@_register("mizrahi-susak", "two-body model of Mizrahi & Susak (review Fig 3a)")
def _mizrahi(subject="A", v0=1.0):
    values = {"A": (62, 10, 0.81, 0.94, 8.45, 45.2), "B": (56, 9, 0.79, 0.78, 5.32, 42.3)}
    if subject not in values:
        raise ValueError(f"subject must be 'A' or 'B', got {subject!r}")
    m1, m2, c1, c2, k1, k2 = values[subject]
    return MSDModel(
        name="mizrahi-susak", title=f"Two-body model of Mizrahi & Susak, subject {subject}",
        bodies=(Body("m1", "m1", "mass on the ground spring"), Body("m2", "m2", "upper mass")),
        elements=(Contact("F_g", GROUND, "m1", LinearContact({"k": "k1", "c": "c1"})),
                  Spring("k2", "m1", "m2"), Damper("c2", "m1", "m2")),
        parameters=(_mass("m1", m1, "mass on the ground element"), _mass("m2", m2, "upper mass"),
                    _k("k1", k1 * kN), _k("k2", k2 * kN), _c("c1", c1 * kN), _c("c2", c2 * kN),
                    _v("v1_0", v0, "touchdown velocity of m1"), _v("v2_0", v0, "touchdown velocity of m2")),
        touchdown_velocity=("v1_0", "v2_0"), gravity=False,
        citation="nikooyan2011review", source="review Tables 1-2, ref [35]",
        sketch="""
              [ m2 ]
               |  |
            k2 }  [= c2
               |  |
              [ m1 ]
               |  |
            k1 }  [= c1
               |  |
            ==========  ground
        """,
        notes=("No gravity: review Table 1 gives W = 0 for this model.",
               "Table 2 puts m1 = 62 kg on the ground spring and m2 = 10 kg above it, contradicting the "
               "stated 1:6 lower:upper mass ratio: the masses are probably swapped (inferred).",
               "Touchdown velocity not in the review: 1.0 m/s assumed."),
    )


@_register("ozguven-berme", "two-body model of Ozguven & Berme (review Fig 3b)")
def _ozguven(v0=1.0):
    return MSDModel(
        name="ozguven-berme", title="Two-body model of Ozguven & Berme",
        bodies=(Body("m1", "m1", "lower body"), Body("m2", "m2", "upper body")),
        elements=(Contact("F_g", GROUND, "m1", LinearContact({"k": "k1", "c": "c1"})),
                  Spring("k2", "m1", "m2"), Damper("c2", "m1", "m2")),
        parameters=(_mass("m1", 12.05, "lower-body mass"), _mass("m2", 63.45, "upper-body mass"),
                    _k("k1", 122.0 * kN), _k("k2", 11.22 * kN),
                    _c("c1", None, "ground damping: not available in the source"), _c("c2", 0.84 * kN),
                    _v("v1_0", v0, "touchdown velocity of m1"), _v("v2_0", v0, "touchdown velocity of m2"), _g),
        touchdown_velocity=("v1_0", "v2_0"),
        citation="nikooyan2011review", source="review Tables 1-2, ref [36]",
        sketch="""
              [ m2 ]
               |  |
            k2 }  [= c2
               |  |
              [ m1 ]
               |  |
            k1 }  [= c1 (NA)
               |  |
            ==========  ground
        """,
        notes=("c1 is not available (the damping ratio of the first mode was not published): supply it.",
               "Touchdown velocity not in the review: 1.0 m/s assumed."),
    )


@_register("derrick", "two-body model of Derrick, Caldwell & Hamill 2000 (review Fig 3c)")
def _derrick():
    return MSDModel(
        name="derrick", title="Two-body model of Derrick et al. 2000",
        bodies=(Body("m1", "m1", "lower body (20% of 76 kg)"), Body("m2", "m2", "upper body")),
        elements=(Contact("F_g", GROUND, "m1", LinearContact({"k": "k1", "c": "c1"})),
                  Spring("k2", "m1", "m2")),
        parameters=(_mass("m1", 15.0, "lower-body mass"), _mass("m2", 61.0, "upper-body mass"),
                    _k("k1", 78.4 * kN), _k("k2", 34.1 * kN), _c("c1", 0.76 * kN),
                    _v("v1_0", 0.73, "touchdown velocity of m1 (original: V1 = -0.73 m/s upward)"),
                    _v("v2_0", 0.66, "touchdown velocity of m2 (original: V2 = -0.66 m/s upward)"), _g),
        touchdown_velocity=("v1_0", "v2_0"),
        citation="derrick2000; nikooyan2011review", source="review Tables 1-2, ref [37]; original paper",
        sketch="""
              [ m2 ]
                |
            k2  }
                |
              [ m1 ]
               |  |
            k1 }  [= c1
               |  |
            ==========  ground
        """,
        notes=("The original's printed GRF equation has a sign error; GRF = k1 x1 + c1 v1 here.",
               "Measured (original): impact 1.59-2.39 BW, active 2.44-2.92 BW, stance 228-243 ms."),
    )


# ---------------------------------------------------------------- three-body
@_register("kim", "three-body model of Kim et al. (review Fig 4a)")
def _kim(v0=1.0):
    return MSDModel(
        name="kim", title="Three-body model of Kim et al.",
        bodies=(Body("m1", "m1", "foot"), Body("m2", "m2", "tibia"), Body("m3", "m3", "rest of the body")),
        elements=(Contact("F_g", GROUND, "m1", LinearContact({"k": "k1", "c": "c1"})),
                  Spring("k2", "m1", "m2"), Damper("c2", "m1", "m2"),
                  Spring("k3", "m2", "m3"), Damper("c3", "m2", "m3")),
        parameters=(_mass("m1", 1.12, "foot"), _mass("m2", 3.26, "tibia"), _mass("m3", 50.62, "rest of body"),
                    _k("k1", 0.05 * kN, "shoe-ground stiffness (printed 0.05 kN/m: implausible)"),
                    _k("k2", 94.10 * kN), _k("k3", 40.10 * kN),
                    _c("c1", 0.17 * kN), _c("c2", 0.44 * kN), _c("c3", 0.04 * kN),
                    _v("v1_0", v0, "touchdown velocity of m1"), _v("v2_0", v0, "touchdown velocity of m2"),
                    _v("v3_0", v0, "touchdown velocity of m3"), _g),
        touchdown_velocity=("v1_0", "v2_0", "v3_0"),
        citation="nikooyan2011review", source="review Tables 1-2, ref [38]",
        sketch="""
              [ m3 ]  rest of body
               |  |
            k3 }  [= c3
              [ m2 ]  tibia
            k2 }  [= c2
              [ m1 ]  foot
            k1 }  [= c1   shoe-ground
            ==========  ground
        """,
        notes=("Printed k1 = 0.05 kN/m is implausible for a shoe-ground contact (probably a typo; inferred).",
               "Touchdown velocity not in the review: 1.0 m/s assumed."),
    )


LN_SHOES = {"soft": {"b": 1.56, "d": 0.73}, "hard": {"b": 1.38, "d": 0.75}}
"""Liu & Nigg shoe exponents (review Table 3); A_c = 2, a = 1e6, c = 2e4, e = 1 for both."""


def _ln_shoe_params(shoe):
    if shoe not in LN_SHOES:
        raise ValueError(f"shoe must be one of {sorted(LN_SHOES)}, got {shoe!r}")
    s = LN_SHOES[shoe]
    return (_P("A_c", 2.0, "-", "contact area factor", 0.0, strict=True),
            _P("a", 1.0e6, "N/m^b", "shoe stiffness coefficient", 0.0),
            _P("b", s["b"], "-", "shoe stiffness exponent", 0.0, strict=True),
            _P("c", 2.0e4, "N s/m^(d+1)", "shoe damping coefficient"),
            _P("d", s["d"], "-", "shoe damping exponent", 0.0, strict=True),
            _P("e", 1.0, "-", "shoe velocity exponent"))


_LN_MASSES = (("m1", 6.15, "lower-body rigid mass"), ("m2", 6.00, "lower-body wobbling mass"),
              ("m3", 12.58, "upper-body rigid mass"), ("m4", 50.34, "upper-body wobbling mass"))
_LN_SKETCH = """
          [ m4 ] upper wobbling
          |  |  |
       k4 } k5 } [= c4
          [ m3 ] upper rigid -------+
           |  |                     |
        k1 }  [= c1            k3   }
           |  |                     |
          [ m1 ] lower rigid --k2,c2-- [ m2 ] lower wobbling
            |
           F_g = A_c (a x1^b + c x1^d x1'^e)
        ==========  ground
"""


def _ln_elements(ground):
    return ground + (Spring("k1", "m1", "m3"), Damper("c1", "m1", "m3"),
                     Spring("k2", "m1", "m2"), Damper("c2", "m1", "m2"),
                     Spring("k3", "m2", "m3"),
                     Spring("k4", "m3", "m4"), Spring("k5", "m3", "m4"), Damper("c4", "m3", "m4"))


def _ln_params():
    return (tuple(_mass(n, v, d) for n, v, d in _LN_MASSES)
            + (_k("k1", 6 * kN), _k("k2", 6 * kN), _k("k3", 10 * kN), _k("k4", 10 * kN), _k("k5", 18 * kN),
               _c("c1", 300.0), _c("c2", 650.0), _c("c4", 1900.0)))


def _velocities(n, v0, what="touchdown velocity"):
    return tuple(_v(f"v{i}_0", v0, f"{what} of m{i}") for i in range(1, n + 1))


# ---------------------------------------------------------------- Yue & Mester three-body
@_register("yue-mester-3", "three-body Yue & Mester model: LN with one upper-body mass (review Fig 4b)")
def _yue3(shoe="hard", v0=0.6):
    return MSDModel(
        name="yue-mester-3", title="Three-body model of Yue & Mester",
        bodies=(Body("m1", "m1", "lower-body rigid mass"), Body("m2", "m2", "lower-body wobbling mass"),
                Body("m3", "m34", "upper body (m3 + m4 of LN)")),
        elements=(Contact("F_g", GROUND, "m1", LiuNiggContact()),
                  Spring("k1", "m1", "m3"), Damper("c1", "m1", "m3"),
                  Spring("k2", "m1", "m2"), Damper("c2", "m1", "m2"),
                  Spring("k3", "m2", "m3")),
        parameters=(_mass("m1", 6.15, "lower-body rigid mass"), _mass("m2", 6.00, "lower-body wobbling mass"),
                    _mass("m34", 12.58 + 50.34, "upper-body mass"),
                    _k("k1", 6 * kN), _k("k2", 6 * kN), _k("k3", 10 * kN), _c("c1", 300.0), _c("c2", 650.0))
                   + _ln_shoe_params(shoe) + _velocities(3, v0) + (_g,),
        touchdown_velocity=("v1_0", "v2_0", "v3_0"),
        citation="nikooyan2011review", source="review Tables 1-3, ref [40] Fig 4(b)",
        sketch="""
              [ m3+m4 ]  upper body
              |  |    |
           k1 }  [=c1 } k3
              [ m1 ]--k2,c2--[ m2 ]
                |
               F_g (LN shoe)
            ==========
        """,
        notes=(f"Shoe: {shoe} (LN shoe law).",),
    )


# ---------------------------------------------------------------- four-body
@_register("liu-nigg", "four-body Liu & Nigg model (review Fig 5a; Nigg & Liu 1999)")
def _liu_nigg(shoe="hard", v0=0.6):
    return MSDModel(
        name="liu-nigg", title=f"Four-body Liu & Nigg model, {shoe} shoe",
        bodies=tuple(Body(n, n, d) for n, _, d in _LN_MASSES),
        elements=_ln_elements((Contact("F_g", GROUND, "m1", LiuNiggContact()),)),
        parameters=_ln_params() + _ln_shoe_params(shoe) + _velocities(4, v0) + (_g,),
        touchdown_velocity=("v1_0", "v2_0", "v3_0", "v4_0"),
        citation="liu2000; nigg1999; nikooyan2011review",
        source="review Tables 1-3, ref [39]; masses and topology checked against Liu & Nigg 2000",
        sketch=_LN_SKETCH,
        notes=("Nigg & Liu 1999's prose swaps m2 and m3 (says upper rigid 6, lower wobbling 12.6); "
               "the masses here are Liu & Nigg 2000's.",
               "k4 and k5 act in parallel between m3 and m4; there is no c3.",
               "Simulated as published, the model does not give the published 1339/1187 N impact peaks "
               "(Zadpoor & Nikooyan 2006)."),
    )


@_register("yue-mester-4", "four-body Yue & Mester model on a vibrating platform (review Fig 5b)")
def _yue4(v0=0.0):
    return MSDModel(
        name="yue-mester-4", title="Four-body model of Yue & Mester (vibrating platform)",
        bodies=tuple(Body(n, n, d) for n, _, d in _LN_MASSES),
        elements=_ln_elements((Contact("F_g", GROUND, "m1", LinearContact({"k": "k_p", "c": "c_p"})),)),
        parameters=_ln_params() + (_k("k_p", 1.0e7, "platform contact stiffness (stiff: m1 fixed to the platform)"),
                                   _c("c_p", 0.0, "platform contact damping"))
                   + _velocities(4, v0, "initial velocity") + (_g,),
        touchdown_velocity=("v1_0", "v2_0", "v3_0", "v4_0"),
        citation="nikooyan2011review", source="review Tables 1-2, ref [40] Fig 5(b)",
        sketch=_LN_SKETCH.replace("F_g = A_c (a x1^b + c x1^d x1'^e)", "vibrating platform (fixed to m1)"),
        notes=("In Yue & Mester the lower rigid mass is fixed to a vibrating platform (prescribed motion). "
               "Here it stands on a stiff linear contact k_p: the platform excitation itself belongs to the "
               "vibration chapter; modal analysis uses M and K with x1 fixed.",),
    )


# ---------------------------------------------------------------- five-body
LY_SHOES = {1: (222.0, 2.1679, 914.0), 2: (218.0, 1.9519, 1370.0), 3: (362.0, 2.3018, 1870.0),
            4: (403.0, 2.4346, 2170.0)}
"""Ly et al. shoes: (k6 [kN/m, inferred unit], b6 [-], c6 [N s/m, inferred unit]) (review Table 3)."""

LY_SOILS = {1: 99.0, 2: 143.0, 3: 210.0, 4: 359.0, 5: 429.0, 6: 880.0}
"""Ly et al. soil stiffness k_s [kN/m, inferred unit] (review Table 3)."""


@_register("ly", "five-body Ly et al. 2010 model: LN with a sole mass and soil (review Fig 6)")
def _ly(shoe=1, soil=1, v0=0.6):
    if shoe not in LY_SHOES:
        raise ValueError(f"shoe must be one of {sorted(LY_SHOES)}, got {shoe!r}")
    if soil not in LY_SOILS:
        raise ValueError(f"soil must be one of {sorted(LY_SOILS)}, got {soil!r}")
    k6, b6, c6 = LY_SHOES[shoe]
    bodies = tuple(Body(n, n, d) for n, _, d in _LN_MASSES) + (Body("m5", "m5", "shoe sole"),)
    elements = (Contact("F_g", GROUND, "m5", LinearContact({"k": "k_s", "c": "c_s"})),
                Contact("F_s", "m5", "m1", PowerLawSoleContact({"k": "k6", "b": "b6", "c": "c6", "R0": "R0"})))
    return MSDModel(
        name="ly", title=f"Five-body model of Ly et al., shoe {shoe}, soil {soil}",
        bodies=bodies, elements=_ln_elements(elements),
        parameters=_ln_params() + (_mass("m5", 0.30, "shoe sole"),
                                   _k("k_s", LY_SOILS[soil] * kN, "soil stiffness"),
                                   _c("c_s", 0.0, "soil damping (none in Ly et al.)"),
                                   _k("k6", k6 * kN, "sole stiffness at x = R0"),
                                   _P("b6", b6, "-", "sole exponent", 0.0, strict=True),
                                   _c("c6", c6, "sole damping"),
                                   _P("R0", 0.040, "m", "sole reference compression", 0.0, strict=True))
                   + _velocities(5, v0) + (_g,),
        touchdown_velocity=tuple(f"v{i}_0" for i in range(1, 6)),
        citation="nikooyan2011review", source="review Tables 1-3, ref [43]",
        sketch="""
              (LN masses m1..m4 as in liu-nigg)
              [ m1 ] foot
                |  F_s = k6 x (x/R0)^(b6-1) + c6 x'   (x = x1 - x5)
              [ m5 ] sole
                }  k_s  soil
            ==========
        """,
        notes=("Units of k_s, k6 and c6 are not printed; kN/m and N s/m are inferred.",
               "Touchdown velocity not in the review: LN's 0.6 m/s assumed.",
               "The review's K row 3 misplaces a 0: it is [-k1, -k3, k1+k3+k4+k5, -(k4+k5), 0]."),
    )


KB_SETS = {
    1: (23.5e5, 1.72, 2.0e4, 0.91, 1.00), 2: (8.4e5, 1.59, 2.0e4, 0.95, 1.00),
    3: (5.2e5, 1.53, 54.9e4, 1.56, 1.00), 4: (7.1e5, 1.59, 3.6e4, 1.05, 1.00),
    5: (53.8e5, 2.05, 1.1e4, 0.90, 1.00), 6: (7.9e5, 1.70, 5.0e4, 1.14, 1.00),
    7: (4.0e5, 1.68, 0.05e4, 0.44, 1.00), 8: (0.16e5, 0.90, 3.8e4, 1.25, 0.73),
    9: (0.50e5, 1.06, 9.9e4, 1.71, 0.65), 10: (0.85e5, 1.15, 12.3e4, 1.81, 0.61),
}
"""Klute & Berge contact sets (a, b, c, d, e), review Table 3: 1-7 prosthetic feet, 8-10 shoes."""


@_register("klute-berge", "five-body Klute & Berge 2004 prosthetic model (review Fig 7)")
def _klute(foot=1, v0=0.6, body_mass=90.0):
    if foot not in KB_SETS:
        raise ValueError(f"foot must be one of {sorted(KB_SETS)} (1-7 feet, 8-10 shoes), got {foot!r}")
    a, b, c, d, e = KB_SETS[foot]
    share = (0.02, 0.07, 0.06, 0.25, 0.60)
    labels = ("prosthetic foot", "lower wobbling", "lower rigid", "upper rigid", "upper wobbling")
    bodies = tuple(Body(f"m{i}", f"m{i}", lab) for i, lab in enumerate(labels, 1))
    elements = (Contact("F_g", GROUND, "m1", KluteBergeContact()),)
    for i in range(2, 6):
        elements += (Spring(f"k{i}", f"m{i - 1}", f"m{i}"), Damper(f"c{i}", f"m{i - 1}", f"m{i}"))
    ks = {2: 1.0e5, 3: 50.0, 4: 75.0, 5: 10.0}
    cs = {2: 10.0, 3: 0.5, 4: 1.5, 5: 1.1}
    return MSDModel(
        name="klute-berge", title=f"Five-body model of Klute & Berge, contact set {foot}",
        bodies=bodies, elements=elements,
        parameters=tuple(_mass(f"m{i}", s * body_mass, lab) for i, (s, lab) in enumerate(zip(share, labels), 1))
                   + tuple(_k(f"k{i}", ks[i] * kN) for i in range(2, 6))
                   + tuple(_c(f"c{i}", cs[i] * kN) for i in range(2, 6))
                   + (_P("a", a, "N/m^b", "contact stiffness coefficient", 0.0),
                      _P("b", b, "-", "contact stiffness exponent", 0.0, strict=True),
                      _P("c", c, "N s^e/m^(d+e)", "contact damping coefficient"),
                      _P("d", d, "-", "contact damping exponent", 0.0, strict=True),
                      _P("e", e, "-", "contact velocity exponent", 0.0, strict=True))
                   + _velocities(5, v0) + (_g,),
        touchdown_velocity=tuple(f"v{i}_0" for i in range(1, 6)),
        citation="nikooyan2011review", source="review Tables 1-3, ref [44]",
        sketch="""
              [ m5 ] upper wobbling
            k5 }[= c5
              [ m4 ] upper rigid
            k4 }[= c4
              [ m3 ] lower rigid
            k3 }[= c3
              [ m2 ] lower wobbling
            k2 }[= c2
              [ m1 ] prosthetic foot
               F_g = a x^b + sgn(x') c x^d |x'|^e
            ==========
        """,
        notes=("Masses are 2/7/6/25/60 % of 90 kg (review Table 2).",
               "k2 = 1.0e5 kN/m as printed (a near-rigid link).",
               "Touchdown velocity not in the review: 0.6 m/s assumed."),
    )
