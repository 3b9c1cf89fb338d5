"""Schematics drawn from the declared topology (runimpact.schematic) cannot disagree with it."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest

import runimpact as ri
from runimpact import schematic
from runimpact.models import GROUND, Body, Contact, Damper, MSDModel, Parameter, Spring
from runimpact.contact import LinearContact

MSD = [n for n in ri.catalogue() if isinstance(ri.model(n), MSDModel)]


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


@pytest.mark.parametrize("name", MSD)
def test_every_body_and_element_is_drawn_with_its_label(name):
    m = ri.model(name)
    ax = m.draw()
    lay = ax.schematic_layout
    texts = [t.get_text() for t in ax.texts]
    assert set(lay.bodies) == {b.name for b in m.bodies}
    for b in m.bodies:
        assert b.name in texts
        if b.label:
            assert b.label in texts
    assert [ln.element for ln in lay.elements] == list(m.elements)
    for el, ln in zip(m.elements, lay.elements):
        assert ln.label in texts
        names = [el.k] if isinstance(el, Spring) else [el.c] if isinstance(el, Damper) else [el.force]
        if isinstance(el, Contact) and isinstance(el.law, LinearContact):
            names += list(el.law.parameters)
        assert all(n in ln.label for n in names), (ln.label, names)


@pytest.mark.parametrize("name", MSD)
def test_the_topology_read_back_from_the_drawing_is_the_declared_one(name):
    """Each element's ends touch exactly the boxes (or ground) it joins; no line runs through another box."""
    m = ri.model(name)
    lay = schematic.layout(m)
    read = [(ln.label, *lay.touching(ln)) for ln in lay.elements]
    declared = [(schematic.element_label(el), el.lower, el.upper) for el in m.elements]
    assert read == declared
    assert lay.crossings() == []
    # The same topology gives the equations: every off-diagonal coupling of K + C (or of a contact
    # in W) is a drawn element between those two bodies.
    eq = m.equations()
    drawn = {frozenset((ln.lower, ln.upper)) for ln in lay.elements if ln.lower != GROUND}
    names = m.body_names
    for i in range(m.n):
        for j in range(i + 1, m.n):
            coupled = eq.K[i, j] != 0 or eq.C[i, j] != 0
            contact = any(isinstance(el, Contact) and {el.lower, el.upper} == {names[i], names[j]}
                          for el in m.elements)
            assert (coupled or contact) == (frozenset((names[i], names[j])) in drawn), (names[i], names[j])


def test_levels_follow_the_topology_not_the_declaration_order():
    lv = schematic.levels(ri.model("ly"))
    assert lv["m5"] == 1 and lv["m1"] == 2 and lv["m2"] == 3 and lv["m3"] == 4 and lv["m4"] == 5
    lay = schematic.layout(ri.model("liu-nigg"))
    b = lay.bodies
    assert b["m1"].y1 < b["m2"].y0 < b["m2"].y1 < b["m3"].y0
    # k1, c1 pass m2: their columns lie outside m2's box
    for ln in lay.elements:
        if ln.label in ("k1", "c1"):
            assert not (b["m2"].x0 <= ln.x <= b["m2"].x1)


def test_an_element_added_to_a_model_appears_in_its_schematic():
    m = ri.model("derrick")
    extra = MSDModel(**{**{f: getattr(m, f) for f in ("name", "title", "citation", "source", "sketch",
                                                        "notes", "touchdown_velocity", "gravity")},
                        "bodies": m.bodies, "elements": m.elements + (Damper("c9", "m1", "m2"),),
                        "parameters": m.parameters + (Parameter("c9", 10.0, "N s/m", "extra"),)})
    ax = extra.draw()
    assert "c9" in [t.get_text() for t in ax.texts]
    assert ri.model("derrick").equations().C[0, 1] == 0 and extra.equations().C[0, 1] != 0


def test_bad_topologies_and_models_are_refused():
    p = (Parameter("m1", 1.0, "kg"), Parameter("m2", 1.0, "kg"), Parameter("k", 1.0, "N/m"),
         Parameter("g", 9.81, "m/s^2"), Parameter("v", 1.0, "m/s"))
    floating = MSDModel(name="x", title="x", parameters=p, citation="", source="", sketch="", notes=(),
                        bodies=(Body("m1", "m1"), Body("m2", "m2")),
                        elements=(Spring("k", GROUND, "m1"),), touchdown_velocity=("v", "v"))
    with pytest.raises(ValueError, match="stands on no element"):
        schematic.levels(floating)
    with pytest.raises(TypeError, match="MSDModel"):
        schematic.layout(ri.model("spring-mass-2d"))


def test_spring_mass_runner_is_drawn():
    ax = ri.model("spring-mass-2d").draw()
    texts = [t.get_text() for t in ax.texts]
    assert "m" in texts and any("k_leg" in t for t in texts) and ax.schematic_layout is None
