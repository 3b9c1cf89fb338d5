"""Generate JavaScript from a model's SymPy equations, for simulations in the browser.

:func:`javascript_model` prints the same first-order system that
:mod:`runimpact.codegen` compiles with Numba (``model.system()``: the
accelerations and the outputs as SymPy expressions, common subexpressions
eliminated with ``sympy.cse``) as JavaScript, with SymPy's JavaScript code
printer.  The result is the text of a JavaScript object literal::

    {name, nState, params: [...], outputs: [...], velocity: [...], masses: [...],
     gravity, G, defaults: [...], rhs(t, y, p, dy), grf(y, p), out(y, p, o)}

``rhs``, ``grf`` and ``out`` have the arguments and meaning of the generated
Python functions ``rhs``, ``grf`` and ``outputs`` (state ``y = [q, u]`` in m
and m/s, parameter vector ``p`` in SI units, forces in N); ``velocity``
holds the indices in ``p`` of the touchdown velocities (the initial state is
zero displacements and these velocities); ``masses`` the indices of the
bodies' masses and ``gravity`` that of ``g`` (or null, then the constant
``G`` [m/s^2]) for the body weight; ``defaults`` the model's parameter
values.  The integrator and the metrics that run on them are in
``runimpact/book/_static/runimpact-sim.js`` (a port of
:func:`runimpact.integrate.dopri5` and of the impact-peak definitions of
:mod:`runimpact.metrics`); ``tests/test_jscodegen.py`` runs both under
Node.js against :func:`runimpact.simulate`.

Only models whose state at touchdown is zero displacements and the touchdown
velocities can be printed (every catalogue model); a preloaded model
(:func:`runimpact.models.with_preload`) or a planar multibody model cannot,
and :func:`javascript_model` says so.

Examples
--------
>>> import runimpact as ri
>>> js = javascript_model(ri.model("derrick"))
>>> js.n_state, js.param_names[:3]
(4, ['m1', 'm2', 'k1'])
>>> "rhs: function" in js.source
True
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import sympy as sm
from sympy.printing.jscode import JavascriptCodePrinter

__all__ = ["JSModel", "javascript_model", "JS_HELPERS"]


class _JSPrinter(JavascriptCodePrinter):
    """JavaScript printer with the NaN semantics of :mod:`runimpact.codegen`.

    ``Max``, ``Min``, ``sign`` and ``Heaviside`` call helpers that behave as
    the generated Python helpers do (a NaN argument gives NaN, never 0), and
    ``Piecewise`` prints as one nested conditional expression that is NaN
    when no condition holds, as in the Python source.
    """

    def __init__(self, settings=None):
        super().__init__(dict({"precision": 17}, **(settings or {})))

    def _fold(self, helper, expr):
        args = [self._print(a) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = f"{helper}({out}, {a})"
        return out

    def _print_Max(self, expr):
        return self._fold("_fmax", expr)

    def _print_Min(self, expr):
        return self._fold("_fmin", expr)

    def _print_sign(self, expr):
        return f"_sign({self._print(expr.args[0])})"

    def _print_Abs(self, expr):
        return f"Math.abs({self._print(expr.args[0])})"

    def _print_Heaviside(self, expr):
        h0 = expr.args[1] if len(expr.args) > 1 else sm.Rational(1, 2)
        return f"_heaviside({self._print(expr.args[0])}, {self._print(h0)})"

    def _print_Piecewise(self, expr):
        out = "NaN"
        for e, c in reversed(expr.args):
            if c == True:  # noqa: E712 - SymPy true
                out = f"({self._print(e)})"
            else:
                out = f"(({self._print(c)}) ? ({self._print(e)}) : {out})"
        return out

    def _print_Rational(self, expr):
        return f"({int(expr.p)}/{int(expr.q)})"

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_BooleanTrue(self, expr):
        return "true"

    def _print_BooleanFalse(self, expr):
        return "false"


#: Helpers the generated functions call; same results as the helpers of the
#: Python source of :mod:`runimpact.codegen` (NaN in, NaN out).
JS_HELPERS = """
function _fmax(a, b) { return (a > b || a !== a) ? a : b; }
function _fmin(a, b) { return (a < b || a !== a) ? a : b; }
function _sign(a) { return a > 0 ? 1.0 : (a < 0 ? -1.0 : (a === 0 ? 0.0 : a)); }
function _heaviside(a, h0) { return a > 0 ? 1.0 : (a < 0 ? 0.0 : (a === 0 ? h0 : a)); }
""".strip()


@dataclass
class JSModel:
    """A model's equations printed as JavaScript (see the module docstring).

    Attributes
    ----------
    source : str
        Text of the JavaScript object literal.
    n_state : int
        Length of the state ``[q, u]``.
    param_names : list of str
        Names of the parameter vector entries, in order (as in
        :attr:`runimpact.codegen.CompiledSystem.param_names`).
    output_names : list of str
        Names of the outputs, ``"grf"`` first.
    defaults : list of float
        The model's parameter values [SI units], in the order of ``param_names``
        (NaN where the model gives none).
    """

    source: str
    n_state: int
    param_names: list = field(default_factory=list)
    output_names: list = field(default_factory=list)
    defaults: list = field(default_factory=list)


def _lines(printer, targets, exprs, indent="    "):
    temps, reduced = sm.cse(exprs, symbols=sm.numbered_symbols("_c"), optimizations="basic")
    out = [f"{indent}var {printer.doprint(v)} = {printer.doprint(e)};" for v, e in temps]
    for tgt, e in zip(targets, reduced):
        out.append(f"{indent}{tgt} = {printer.doprint(e)};")
    return out


def _mass_names(model) -> list[str]:
    if hasattr(model, "bodies"):
        return [b.mass for b in model.bodies]
    return ["m"]


def javascript_model(model) -> JSModel:
    """Print a model's equations of motion and outputs as JavaScript.

    Parameters
    ----------
    model : MSDModel, SpringMassRunner or str
        A model of :mod:`runimpact.models` (or a catalogue name).  A
        parameter without a value gets ``NaN`` in ``defaults``: the page must
        set it.

    Returns
    -------
    JSModel

    Raises
    ------
    ValueError
        For a model whose touchdown state is not zero displacements and the
        touchdown velocities (a preloaded model), or that has no
        ``system()`` (a planar multibody model): it cannot run in the browser.
    """
    from .models import PreloadedMSDModel
    from .simulate import _resolve_model

    model = _resolve_model(model)
    if isinstance(model, PreloadedMSDModel):
        raise ValueError(f"model {model.name!r} starts from a preloaded state, which the browser "
                         f"simulation does not set up; use the model without preload")
    if not hasattr(model, "system") or not hasattr(model, "touchdown_velocity"):
        raise ValueError(f"model {getattr(model, 'name', model)!r} is not a mass-spring-damper or "
                         f"spring-mass model: it cannot run in the browser")
    key = _structure_key(model)
    if key not in _CACHE:
        _CACHE[key] = _structure_source(model)
    src, param_names, output_names, n_state = _CACHE[key]
    values = model.params                   # None where the source gives no value
    defaults = [math.nan if values.get(p) is None else float(values[p]) for p in param_names]
    line = f"  defaults: [{', '.join(repr(v) if math.isfinite(v) else 'NaN' for v in defaults)}],"
    body = src.replace(_DEFAULTS_MARK, line)
    return JSModel(source=body, n_state=n_state, param_names=list(param_names),
                   output_names=list(output_names), defaults=defaults)


_DEFAULTS_MARK = "  /*defaults*/"
_CACHE: dict = {}
_DESCRIPTIVE = ("name", "title", "notes", "citation", "source", "sketch")


def _structure_key(model):
    """What the printed equations depend on: everything but parameter values and prose."""
    import dataclasses

    fields = {}
    for f in dataclasses.fields(model):
        if f.name in _DESCRIPTIVE:
            continue
        v = getattr(model, f.name)
        if f.name == "parameters":
            v = tuple(p.name for p in v)
        fields[f.name] = v
    return type(model).__qualname__, repr(fields)


def _structure_source(model):
    """The printed object literal (defaults left as a mark) and its layout."""
    from .constants import G

    system = model.system()
    q, u = list(system.q), list(system.u)
    n = len(q)
    ys = [sm.Symbol(f"y{i}", real=True) for i in range(2 * n)]
    ps = [sm.Symbol(f"p{i}", real=True) for i in range(len(system.params))]
    rename = dict(zip(q + u, ys)) | dict(zip(system.params, ps))
    printer = _JSPrinter()
    param_names = [s.name for s in system.params]
    index = {name: i for i, name in enumerate(param_names)}
    unknown = [v for v in model.touchdown_velocity if v not in index]
    unknown += [m for m in _mass_names(model) if m not in index]
    if unknown:
        raise ValueError(f"model {model.name!r}: {unknown} are not parameters of its equations")

    def unpack(indent="    "):
        lines = [f"{indent}var {y} = y[{i}];" for i, y in enumerate(ys)]
        lines += [f"{indent}var {p} = p[{i}];" for i, p in enumerate(ps)]
        return lines

    qdd = [sm.sympify(e).xreplace(rename) for e in system.qdd]
    outs = [sm.sympify(e).xreplace(rename) for e in system.outputs.values()]
    rhs = ["  rhs: function (t, y, p, dy) {"] + unpack()
    rhs += [f"    dy[{i}] = {ys[n + i]};" for i in range(n)]
    rhs += _lines(printer, [f"dy[{n + i}]" for i in range(n)], qdd) + ["  },"]
    grf = ["  grf: function (y, p) {"] + unpack()
    grf += _lines(printer, ["var _out"], [outs[0]]) + ["    return _out;", "  },"]
    out = ["  out: function (y, p, o) {"] + unpack()
    out += _lines(printer, [f"o[{i}]" for i in range(len(outs))], outs) + ["  }"]
    head = [
        "{",
        f"  name: {json.dumps(str(model.name))},",
        f"  nState: {2 * n},",
        f"  params: {json.dumps(param_names)},",
        f"  outputs: {json.dumps(list(system.outputs))},",
        f"  velocity: {json.dumps([index[v] for v in model.touchdown_velocity])},",
        f"  masses: {json.dumps([index[m] for m in _mass_names(model)])},",
        f"  gravity: {index['g'] if 'g' in index else 'null'},",
        f"  G: {G!r},",
        _DEFAULTS_MARK,
    ]
    # Unused variables are harmless; helpers are defined by runimpact-sim.js.
    src = "\n".join(head + rhs + grf + out + ["}"])
    return src, tuple(param_names), tuple(system.outputs), 2 * n
