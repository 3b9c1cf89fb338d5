"""Schematics of the models, drawn from their declared topology.

A mass--spring--damper model (:class:`runimpact.models.MSDModel`) is a list
of bodies and of elements joining two of them (or a body and the ground);
:meth:`~runimpact.models.MSDModel.equations` derives ``M``, ``C``, ``K`` and
``W`` from exactly that list.  :func:`layout` places the same bodies and
elements on a page, and :func:`draw` draws them with matplotlib: masses as
boxes, springs as zigzags, dampers as dashpots and unilateral contacts as
boxes standing on the ground or on the body below, each labelled with its
parameter names.  Nothing is drawn that is not in the declaration, and
every body and element of the declaration is drawn, so a schematic cannot
disagree with the equations (``tests/test_schematic.py`` reads the topology
back from the drawing).

Placement
---------
- A body's *level* follows the topology, not the order of declaration: the
  ground is level 0 and a body sits one level above the highest body (or
  ground) it stands on (:func:`levels`).  Ly et al.'s sole ``m5``, declared
  last, is drawn under the foot ``m1``.
- Elements joining the same two bodies form a *group*, drawn side by side.
  Groups that pass a level (``k1, c1`` of the Liu--Nigg model join ``m1`` and
  ``m3`` past ``m2``) are placed in the outer columns, and every body's box
  spans only the columns of its own groups, so such an element never runs
  through a box it does not join.

:class:`runimpact.models.SpringMassRunner` is drawn as its mass on a leg
spring at the touchdown angle ``theta0``.

Units: the drawing has none (axes coordinates); labels are the parameter
names of the model (SI units in :mod:`runimpact.models`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .models import GROUND, Contact, Damper, MSDModel, Spring, SpringMassRunner

__all__ = ["levels", "BodyBox", "ElementLine", "Layout", "layout", "draw", "element_label"]

#: Height of a body's box and of the gap between two levels (drawing units).
BOX_HEIGHT = 0.55
GAP = 1.25
#: Width of one column (one element) and the margin of a box around its columns.
COLUMN = 0.62
MARGIN = 0.28


def levels(m: MSDModel) -> dict[str, int]:
    """Level of each body: 1 + the highest level among what it stands on (ground = 0).

    Parameters
    ----------
    m : runimpact.models.MSDModel

    Returns
    -------
    dict
        Body name -> level (1 for a body on the ground).

    Raises
    ------
    ValueError
        If the elements' lower/upper ends make a cycle, or a body stands on
        nothing (no element joins it from below).
    """
    _require_msd(m)
    below: dict[str, set] = {b.name: set() for b in m.bodies}
    for el in m.elements:
        below[el.upper].add(el.lower)
    out: dict[str, int] = {GROUND: 0}
    visiting: set = set()

    def level(name):
        if name in out:
            return out[name]
        if name in visiting:
            raise ValueError(f"model {m.name!r}: the elements' lower/upper ends make a cycle at {name!r}")
        if not below[name]:
            raise ValueError(f"model {m.name!r}: body {name!r} stands on no element "
                             f"(no element has it as its upper end)")
        visiting.add(name)
        out[name] = 1 + max(level(n) for n in below[name])
        visiting.discard(name)
        return out[name]

    for b in m.bodies:
        level(b.name)
    del out[GROUND]
    return out


def element_label(el) -> str:
    """The label of an element: its parameter names (and the force symbol of a contact)."""
    if isinstance(el, Spring):
        return el.k
    if isinstance(el, Damper):
        return el.c
    if isinstance(el, Contact):
        law = type(el.law).__name__.replace("Contact", "") or "contact"
        params = el.law.parameters
        if law == "Linear":
            return f"{el.force}: " + ", ".join(params)
        return f"{el.force}: {_law_title(law)} law"
    raise TypeError(f"unknown element {el!r}")


def _law_title(name: str) -> str:
    # "LiuNigg" -> "Liu-Nigg", "PowerLawSole" -> "power-law sole"
    titles = {"LiuNigg": "Liu–Nigg", "KluteBerge": "Klute–Berge", "PowerLawSole": "power-law sole",
              "HuntCrossley": "Hunt–Crossley", "AndersonPandy": "Anderson–Pandy"}
    return titles.get(name, name)


@dataclass(frozen=True)
class BodyBox:
    """A body's box: ``x0 <= x <= x1``, ``y0 <= y <= y1`` (drawing units)."""

    name: str
    label: str
    level: int
    x0: float
    x1: float
    y0: float
    y1: float


@dataclass(frozen=True)
class ElementLine:
    """An element drawn in the column ``x`` from ``y0`` (its lower end) to ``y1``.

    ``lower``/``upper`` are the body names (or ``"ground"``) the ends touch.
    """

    element: object
    kind: str
    label: str
    lower: str
    upper: str
    x: float
    y0: float
    y1: float


@dataclass
class Layout:
    """Where :func:`draw` puts every body and element of a model.

    Attributes
    ----------
    model : str
        Catalogue name of the model.
    bodies : dict
        Body name -> :class:`BodyBox`.
    elements : list of ElementLine
        One per declared element, in declaration order.
    ground : tuple (x0, x1) or None
        Extent of the ground line (None if no element stands on it).
    """

    model: str
    bodies: dict
    elements: list
    ground: tuple | None = None
    extent: tuple = field(default=(0.0, 1.0, 0.0, 1.0))

    def touching(self, line: ElementLine) -> tuple[str, str]:
        """The boxes (or the ground) that the ends of ``line`` touch, read from the geometry.

        The lower end touches the box whose top is at ``y0`` and whose
        columns include ``x`` (the ground at ``y = 0``); the upper end, the
        box whose bottom is at ``y1``.
        """
        def at(y, x, side):
            if side == "top" and abs(y) < 1e-9 and self.ground is not None \
                    and self.ground[0] - 1e-9 <= x <= self.ground[1] + 1e-9:
                return GROUND
            for b in self.bodies.values():
                edge = b.y1 if side == "top" else b.y0
                if abs(edge - y) < 1e-9 and b.x0 - 1e-9 <= x <= b.x1 + 1e-9:
                    return b.name
            return None
        return at(line.y0, line.x, "top"), at(line.y1, line.x, "bottom")

    def crossings(self) -> list[tuple[str, str]]:
        """(element label, body) for every element line that runs through a box it does not join."""
        out = []
        for ln in self.elements:
            for b in self.bodies.values():
                if b.name in (ln.lower, ln.upper):
                    continue
                if b.x0 < ln.x < b.x1 and ln.y0 < b.y1 and b.y0 < ln.y1:
                    out.append((ln.label, b.name))
        return out


def _require_msd(m):
    if not isinstance(m, MSDModel):
        raise TypeError(f"a mass-spring-damper model (MSDModel) is needed, got {type(m).__name__}")


def _kind(el) -> str:
    return "spring" if isinstance(el, Spring) else "damper" if isinstance(el, Damper) else "contact"


def layout(m: MSDModel) -> Layout:
    """Place the bodies and elements of ``m`` (see the module docstring).

    Parameters
    ----------
    m : runimpact.models.MSDModel

    Returns
    -------
    Layout

    Raises
    ------
    TypeError
        For a model that is not a mass--spring--damper model.
    ValueError
        As :func:`levels`.
    """
    _require_msd(m)
    lev = levels(m)
    lev_of = {GROUND: 0, **lev}
    # Groups of elements joining the same pair, in declaration order.
    groups: dict[tuple, list] = {}
    for el in m.elements:
        groups.setdefault((el.lower, el.upper), []).append(el)
    keys = list(groups)

    def span(key):
        return lev_of[key[1]] - lev_of[key[0]]

    # Bypassing groups first (outer left columns, widest span first), then the others by level.
    order = sorted(keys, key=lambda k: (-(span(k) > 1), -span(k), lev_of[k[0]], keys.index(k)))
    bypass = [k for k in order if span(k) > 1]
    rest = [k for k in order if span(k) <= 1]
    columns: dict[int, float] = {}
    x = 0.0
    col_of: dict[tuple, list] = {}
    for key in bypass + rest:
        xs = []
        for _ in groups[key]:
            xs.append(x)
            x += COLUMN
        col_of[key] = xs
        x += 0.25 * COLUMN            # a little air between groups
    width = x
    # Body boxes span the columns of their own groups.
    boxes = {}
    for b in m.bodies:
        xs = [c for key, cs in col_of.items() if b.name in key for c in cs]
        lo, hi = min(xs) - MARGIN, max(xs) + MARGIN
        lv = lev[b.name]
        y0 = lv * GAP + (lv - 1) * BOX_HEIGHT
        boxes[b.name] = BodyBox(b.name, b.label, lv, lo, hi, y0, y0 + BOX_HEIGHT)
    lines = []
    index = {key: 0 for key in groups}
    for el in m.elements:
        key = (el.lower, el.upper)
        xc = col_of[key][index[key]]
        index[key] += 1
        y0 = 0.0 if el.lower == GROUND else boxes[el.lower].y1
        y1 = boxes[el.upper].y0
        lines.append(ElementLine(el, _kind(el), element_label(el), el.lower, el.upper, xc, y0, y1))
    on_ground = [ln.x for ln in lines if ln.lower == GROUND]
    ground = (min(on_ground) - MARGIN - 0.2, max(on_ground) + MARGIN + 0.2) if on_ground else None
    top = max(b.y1 for b in boxes.values())
    return Layout(m.name, boxes, lines, ground, (-1.2, width + 2.6, -0.45, top + 0.35))


# ---------------------------------------------------------------------------
# drawing
# ---------------------------------------------------------------------------
def _zigzag(ax, x, y0, y1, color, n=6, amp=0.11):
    lead = 0.18 * (y1 - y0)
    ys = np.linspace(y0 + lead, y1 - lead, 2 * n + 1)
    xs = x + amp * np.array([0] + [(-1) ** i for i in range(1, 2 * n)] + [0])
    ax.plot([x, x, *xs, x, x], [y0, y0 + lead, *ys, y1 - lead, y1], color=color, lw=1.3,
            solid_joinstyle="miter")


def _dashpot(ax, x, y0, y1, color, w=0.12):
    mid = 0.5 * (y0 + y1)
    h = 0.22 * (y1 - y0)
    ax.plot([x, x], [y0, mid - 0.15 * h], color=color, lw=1.3)          # rod to the piston
    ax.plot([x - 0.8 * w, x + 0.8 * w], [mid - 0.15 * h] * 2, color=color, lw=2.2)   # piston
    ax.plot([x - w, x - w, x + w, x + w], [mid - h, mid + h, mid + h, mid - h], color=color, lw=1.3)
    ax.plot([x, x], [mid + h, y1], color=color, lw=1.3)                 # cylinder to the body


def _contact(ax, x, y0, y1, color, w=0.16):
    from matplotlib.patches import FancyBboxPatch

    mid = 0.5 * (y0 + y1)
    h = 0.2 * (y1 - y0)
    ax.plot([x, x], [mid + h, y1], color=color, lw=1.3)
    ax.add_patch(FancyBboxPatch((x - w, mid - h), 2 * w, 2 * h, boxstyle="round,pad=0.02",
                                fc="#fde9c9", ec=color, lw=1.3))
    # open end: the element touches what is below, it cannot pull on it
    ax.plot([x, x], [y0 + 0.08 * (y1 - y0), mid - h], color=color, lw=1.3)
    ax.plot([x - 0.7 * w, x + 0.7 * w], [y0 + 0.08 * (y1 - y0)] * 2, color=color, lw=1.3)


def draw(m, ax=None, *, title: str | None = None, show_body_labels: bool = True, fontsize: float = 9):
    """Draw the schematic of a model from its declaration.

    Parameters
    ----------
    m : runimpact.models.MSDModel or runimpact.models.SpringMassRunner
        The model.
    ax : matplotlib.axes.Axes, optional
        Where to draw (a new figure if None).
    title : str, optional
        Axes title (default: the model's title).
    show_body_labels : bool, optional
        Write what each mass represents beside its name.
    fontsize : float, optional
        Font size of the labels [pt].

    Returns
    -------
    matplotlib.axes.Axes
        With ``ax.schematic_layout`` set to the :class:`Layout` drawn (None
        for the spring-mass runner).

    Raises
    ------
    TypeError
        For a model of another kind.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    if ax is None:
        _, ax = plt.subplots(figsize=(4.6, 4.2))
    if isinstance(m, SpringMassRunner):
        _draw_runner(m, ax, title, fontsize)
        ax.schematic_layout = None
        return ax
    lay = layout(m)
    colors = {"spring": "#0b4f8a", "damper": "#8a3b0b", "contact": "#6b4a00"}
    if lay.ground is not None:
        g0, g1 = lay.ground
        ax.plot([g0, g1], [0, 0], color="k", lw=1.6)
        for xh in np.arange(g0, g1, 0.14):
            ax.plot([xh, xh - 0.1], [0, -0.12], color="k", lw=0.7)
        ax.text(g1 + 0.08, -0.06, "ground", fontsize=fontsize - 1, va="center", color="0.3")
    for b in lay.bodies.values():
        ax.add_patch(Rectangle((b.x0, b.y0), b.x1 - b.x0, b.y1 - b.y0, fc="#dfe8f1", ec="k", lw=1.2))
        ax.text(0.5 * (b.x0 + b.x1), 0.5 * (b.y0 + b.y1), b.name, ha="center", va="center",
                fontsize=fontsize + 1, weight="bold")
        if show_body_labels and b.label:
            ax.text(b.x1 + 0.1, 0.5 * (b.y0 + b.y1), b.label, ha="left", va="center",
                    fontsize=fontsize - 1, color="0.25")
    for ln in lay.elements:
        c = colors[ln.kind]
        {"spring": _zigzag, "damper": _dashpot, "contact": _contact}[ln.kind](ax, ln.x, ln.y0, ln.y1, c)
        ax.text(ln.x + 0.14, 0.5 * (ln.y0 + ln.y1) + 0.2 * (ln.y1 - ln.y0), ln.label,
                fontsize=fontsize - 1, color=c, ha="left", va="center",
                bbox=dict(fc="white", ec="none", alpha=0.75, pad=0.5))
    x0, x1, y0, y1 = lay.extent
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(m.title if title is None else title, fontsize=fontsize + 1)
    ax.schematic_layout = lay
    return ax


def _draw_runner(m: SpringMassRunner, ax, title, fontsize):
    from matplotlib.patches import Circle

    vals = {p.name: p.value for p in m.parameters}
    th = vals.get("theta0") or 0.0
    L = 2.0
    foot = (0.0, 0.0)
    mass = (-L * math.sin(th), L * math.cos(th))      # the foot is ahead of the mass
    ax.plot([-1.6, 1.0], [0, 0], color="k", lw=1.6)
    for xh in np.arange(-1.6, 1.0, 0.14):
        ax.plot([xh, xh - 0.1], [0, -0.12], color="k", lw=0.7)
    # leg spring along the leg
    n = 8
    s = np.linspace(0.15, 0.85, 2 * n + 1)
    ux, uy = (mass[0] - foot[0]) / L, (mass[1] - foot[1]) / L
    px, py = -uy, ux
    off = 0.1 * np.array([0] + [(-1) ** i for i in range(1, 2 * n)] + [0])
    xs = foot[0] + L * s * ux + off * px
    ys = foot[1] + L * s * uy + off * py
    ax.plot([foot[0], xs[0]], [foot[1], ys[0]], color="#0b4f8a", lw=1.3)
    ax.plot(xs, ys, color="#0b4f8a", lw=1.3)
    ax.plot([xs[-1], mass[0]], [ys[-1], mass[1]], color="#0b4f8a", lw=1.3)
    ax.add_patch(Circle(mass, 0.28, fc="#dfe8f1", ec="k", lw=1.2))
    ax.text(*mass, "m", ha="center", va="center", fontsize=fontsize + 1, weight="bold")
    ax.text(0.5 * (foot[0] + mass[0]) + 0.25, 0.5 * (foot[1] + mass[1]), "k_leg, L0",
            fontsize=fontsize - 1, color="#0b4f8a")
    ax.plot([0, 0], [0, 1.0], color="0.5", lw=0.8, ls=":")
    ax.text(0.05, 0.75, "theta0", fontsize=fontsize - 1, color="0.3")
    ax.annotate("", xy=(mass[0] + 0.7, mass[1]), xytext=(mass[0] + 0.3, mass[1]),
                arrowprops=dict(arrowstyle="->", color="0.3"))
    ax.text(mass[0] + 0.75, mass[1], "vx0", fontsize=fontsize - 1, va="center", color="0.3")
    ax.text(-1.6, -0.35, "foot fixed during stance", fontsize=fontsize - 1, color="0.3")
    ax.set_xlim(-2.2, 1.6)
    ax.set_ylim(-0.5, mass[1] + 0.5)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(m.title if title is None else title, fontsize=fontsize + 1)
