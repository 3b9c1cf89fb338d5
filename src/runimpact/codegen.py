"""Generate compiled right-hand sides from a model's SymPy equations.

:func:`compile_system` turns a :class:`~runimpact.models.System` (coordinates,
rates, accelerations and outputs as SymPy expressions) into Python source
with common subexpressions eliminated (``sympy.cse``), and compiles it with
Numba.  The generated functions are:

``rhs(t, y, p, dy)``
    writes the state derivative ``[u, du/dt]`` of state ``y = [q, u]`` into
    ``dy``, for parameter vector ``p`` (SI units).
``grf(y, p)``
    returns the vertical ground reaction force [N].
``outputs(y, p, out)``
    writes every output (GRF first, then the element forces) into ``out``.

and, for sweeps, two *staged* functions (:func:`generate_batch_source`,
:func:`generate_lanes_source`), compiled on first use: ``grf_batch``, the
GRF of many states, and ``rhs_lanes``, ``rhs`` of many runs at once.  They
compute the same expressions with the same operations, except that their
logarithms and exponentials are taken for all states or runs together by
:mod:`runimpact.vecmath` (so they differ from ``grf`` and ``rhs`` only in
the last places, and not at all with its scalar fallback).

The source is kept on the result (:attr:`CompiledSystem.source`) so that a
reader can see exactly what runs.  Compiled systems are cached in memory by
the text of their source and the names of their parameters and outputs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import sympy as sm
from sympy.printing.pycode import PythonCodePrinter

from . import integrate, vecmath

__all__ = ["CompiledSystem", "compile_system"]


class _NumbaPrinter(PythonCodePrinter):
    """Python printer whose output Numba compiles (``math`` functions, ternaries)."""

    # Max, Min, sign and Heaviside propagate NaN (Python's max(0, nan) is 0,
    # max(nan, 0) is nan): a NaN force must reach the integrator's
    # non-finite check, never become 0 N.
    def _fold(self, helper, expr):
        """``helper(helper(a, b), c)...`` of the arguments of ``expr``."""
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
        a = self._print(expr.args[0])
        return f"_sign({a})"

    def _print_Abs(self, expr):
        return f"abs({self._print(expr.args[0])})"

    def _print_Piecewise(self, expr):
        result = []
        for e, c in expr.args:
            if c == True:  # noqa: E712 - SymPy true
                result.append(f"({self._print(e)})")
                break
            result.append(f"(({self._print(e)}) if ({self._print(c)}) else ")
        else:
            result.append("(float('nan'))")
        return "".join(result) + ")" * (len(result) - 1)

    def _print_Heaviside(self, expr):
        a = self._print(expr.args[0])
        h0 = expr.args[1] if len(expr.args) > 1 else sm.Rational(1, 2)
        return f"_heaviside({a}, {self._print(h0)})"        # exact: 1/3 prints as 1/3

    # A power whose exponent is a parameter (the contact laws' x^b, v^e) is
    # ``_pow(x, e)``: ``x`` itself when e = 1 (pow(x, 1) is x, for every x
    # including NaN, infinities and -0), so that a linear term such as
    # Liu & Nigg's v^e with e = 1 costs no ``pow`` call.  Numeric exponents
    # print as before.
    def _print_Pow(self, expr, rational=False):
        if expr.exp.is_Number:
            return super()._print_Pow(expr, rational=rational)
        return f"_pow({self._print(expr.base)}, {self._print(expr.exp)})"

    # Powers of one base with two or more parameter exponents (the contact
    # laws' x^b and x^d) share the logarithm of the base (:func:`_shared_powers`):
    # ``_powl(x, log x, e)`` is x for e = 1, exp(e log x) for a finite x > 0
    # (unless that overflows), and x ** e otherwise (zero, negative, NaN and
    # infinite bases, NaN exponents, overflow: exactly as ``**``).
    def _print_PowL(self, expr):
        return "_powl({}, {}, {})".format(*(self._print(a) for a in expr.args))

    def _print_LogP(self, expr):
        return f"_logp({self._print(expr.args[0])})"

    # The staged (batch) GRF of :func:`generate_batch_source`: the same
    # branches as ``_logp``/``_powl``, with the logarithm and exponential
    # taken beforehand for the whole batch (``la``, ``ea``).
    def _print_LogPV(self, expr):
        return "_logpv({}, {})".format(*(self._print(a) for a in expr.args))

    def _print_EMul(self, expr):
        return "({}) * ({})".format(*(self._print(a) for a in expr.args))

    def _print_PowLV(self, expr):
        return "_powlv({}, {}, {}, {})".format(*(self._print(a) for a in expr.args))


# Helpers of the generated source (compiled and inlined by Numba; plain
# Python when the source is executed without Numba).  Only those a source
# calls are written into it (:func:`helper_source`).
_HELPERS = '''
def _fmax(a, b):
    return a if (a > b or a != a) else b


def _fmin(a, b):
    return a if (a < b or a != a) else b


def _sign(a):
    return 1.0 if a > 0 else (-1.0 if a < 0 else (0.0 if a == 0 else a))


def _heaviside(a, h0):
    return 1.0 if a > 0 else (0.0 if a < 0 else (h0 if a == 0 else a))


def _pow(a, b):
    return a * 1.0 if b == 1.0 else a ** b


def _logp(a):
    return math.log(a) if a > 0.0 else 0.0


def _powl(a, la, b):
    if b == 1.0:
        return a * 1.0
    e = b * la
    if a > 0.0 and a < math.inf and e < 709.0:
        return math.exp(e)
    return a ** b


def _logpv(a, la):
    return la if a > 0.0 else 0.0


def _powlv(a, la, b, ea):
    if b == 1.0:
        return a * 1.0
    e = b * la
    if a > 0.0 and a < math.inf and e < 709.0:
        return ea
    return _pow_call(a, b)


def _powv(a, b):
    return a * 1.0 if b == 1.0 else _pow_call(a, b)


def _powlvf(a, la, b, ea):
    if b == 1.0:
        return a * 1.0
    e = b * la
    return ea if (a > 0.0 and a < math.inf and e < 709.0) else math.nan


def _powvf(a, b):
    return a * 1.0 if b == 1.0 else math.nan


def _powl_ok(a, la, b):
    return b == 1.0 or (a > 0.0 and a < math.inf and b * la < 709.0)
'''


@dataclass
class CompiledSystem:
    """Compiled functions of a model's equations (see module docstring).

    Attributes
    ----------
    rhs, grf, outputs : numba dispatchers
        The generated functions (signatures in :mod:`runimpact.integrate`).
    run, evaluate : numba dispatchers
        :func:`~runimpact.integrate.dopri5` and ``evaluate`` bound to this
        system's functions (same arguments, without the functions).
        (Sweeps call :func:`~runimpact.integrate.sweep_measures_serial` with
        ``rhs`` and ``grf`` from Python, once per chunk of runs.)
    n_state : int
        Length of the state ``[q, u]``.
    output_names : list of str
        Names of ``outputs`` entries, GRF first.
    param_names : list of str
        Names of the parameter vector entries, in order.
    source : str
        The generated Python source.
    batch_source : str
        The generated source of ``grf_batch`` (:func:`generate_batch_source`),
        which sweeps use for the GRF of a whole output grid.
    batch_rows : int
        Rows of the workspace ``grf_batch`` needs.
    lanes_source : str
        The generated source of ``rhs_lanes`` (:func:`generate_lanes_source`),
        with which sweeps integrate several runs at once.
    lanes_rows : int
        Rows of the workspace ``rhs_lanes`` needs.
    grf_lanes_source, grf_lanes_rows : str, int
        The same for ``grf_lanes`` (:func:`generate_grf_lanes_source`).
    grf_columns : tuple of int
        The state entries the GRF depends on (the rows of ``grf_batch``'s input).
    """

    rhs: object
    grf: object
    outputs: object
    run: object
    evaluate: object
    n_state: int
    output_names: list
    param_names: list
    source: str
    batch_source: str = ""
    batch_rows: int = 0
    lanes_source: str = ""
    lanes_rows: int = 0
    grf_columns: tuple = ()
    _batch: object = None
    grf_lanes_source: str = ""
    grf_lanes_rows: int = 0
    _lanes: object = None
    _grf_lanes: object = None

    @property
    def grf_batch(self):
        """``grf_batch(Y, p, out, m, W)`` compiled (on first use; see :func:`generate_batch_source`)."""
        if self._batch is None:
            self._batch = _compile_staged(self.batch_source, "grf_batch",
                                          integrate.GRF_BATCH_SIGNATURE)
        return self._batch

    @property
    def grf_lanes(self):
        """``grf_lanes(Y, P, out, m, W)`` compiled (on first use; see :func:`generate_grf_lanes_source`)."""
        if self._grf_lanes is None:
            self._grf_lanes = _compile_staged(self.grf_lanes_source, "grf_lanes",
                                              integrate.GRF_LANES_SIGNATURE)
        return self._grf_lanes

    @property
    def rhs_lanes(self):
        """``rhs_lanes(t, Y, P, DY, m, W)`` compiled (on first use; see :func:`generate_lanes_source`)."""
        if self._lanes is None:
            self._lanes = _compile_staged(self.lanes_source, "rhs_lanes",
                                          integrate.RHS_LANES_SIGNATURE)
        return self._lanes


def _compile_staged(source, name, signature):
    """Compile the function ``name`` of a staged source (:func:`_staged_body`)."""
    namespace = {"_vexp_rows": vecmath.exp_rows, "_vlog_rows": vecmath.log_rows,
                 "_pow_call": vecmath.pow_call}
    exec(compile(source, f"<runimpact generated {name}>", "exec"), namespace)
    jit_helpers(namespace)
    return numba.njit(signature, error_model="numpy")(namespace[name])


_CACHE: dict[str, CompiledSystem] = {}

# Thin per-system wrappers: calling the shared kernels from compiled code
# avoids converting the dispatchers to function pointers on every call.
_BOUND = """
dopri5 = integrate.dopri5
evaluate_kernel = integrate.evaluate

def run(y0, p, t_end, dt, rtol, atol, h_max, max_steps, stop):
    return dopri5(rhs, grf, y0, p, t_end, dt, rtol, atol, h_max, max_steps, stop)

def evaluate(y, p, outs, deriv):
    evaluate_kernel(rhs, outputs, y, p, outs, deriv)
"""


_HELPER_NAMES = ("_fmax", "_fmin", "_sign", "_heaviside", "_pow", "_logp", "_powl", "_logpv",
                 "_powlv", "_powv", "_powlvf", "_powvf", "_powl_ok")


def helper_source(body: str) -> str:
    """Definitions of the printer's helpers that ``body`` calls ("" if none)."""
    blocks = [b for b in _HELPERS.strip().split("\n\n\n")]
    used = [b for b, name in zip(blocks, _HELPER_NAMES) if f"{name}(" in body]
    return "\n\n\n".join(used) + ("\n\n\n" if used else "")


def jit_helpers(namespace: dict) -> None:
    """Compile (inlined) the helpers defined in ``namespace`` by :func:`helper_source`."""
    for name in _HELPER_NAMES:
        if name in namespace:
            namespace[name] = numba.njit(inline="always")(namespace[name])


class PowL(sm.Function):
    """``PowL(x, LogP(x), e)``: x^e computed as exp(e log x) (printed as ``_powl``)."""


class LogP(sm.Function):
    """``LogP(x)``: log x for x > 0, else 0 (printed as ``_logp``; only read by ``PowL``)."""


def _shared_powers(exprs) -> dict:
    """``{x**e: PowL(x, LogP(x), e)}`` for each base raised to two or more exponents.

    A base raised to two or more different non-numeric exponents across
    ``exprs`` (all of a system's functions together: Liu & Nigg's
    a x^b + c x^d v^e has x^b and x^d) is given one logarithm, which
    common-subexpression elimination then computes once: one ``log`` and
    two ``exp`` instead of two ``pow`` calls (about 40 % less time).
    Deciding once per system keeps ``rhs``, ``grf`` and ``outputs``
    computing each force the same way, to the bit.  exp(e log x) differs
    from ``x ** e`` by a few units in the last place (relative error about
    |e log x| 1e-16 for normal results; a subnormal result, below 2.2e-308,
    may differ by one unit of the subnormal spacing); zero, negative,
    infinite and NaN bases, NaN exponents, e = 1 and results beyond
    exp(709) give exactly ``x ** e``'s result.  Bases with one exponent are
    left as they are.  (The mass-matrix printer, :class:`_MMPrinter`, does
    not do this: its powers print as ``**``.)
    """
    powers = set()
    for e in exprs:
        powers |= {a for a in sm.sympify(e).atoms(sm.Pow) if not a.exp.is_Number}
    by_base: dict = {}
    for pw in powers:
        by_base.setdefault(pw.base, set()).add(pw.exp)
    return {pw: PowL(pw.base, LogP(pw.base), pw.exp) for pw in powers
            if len(by_base[pw.base]) > 1}


def _lines(printer, targets, exprs, indent="    ", shared=None):
    if shared:
        exprs = [sm.sympify(e).xreplace(shared) for e in exprs]
    temps, reduced = sm.cse(exprs, symbols=sm.numbered_symbols("_c"), optimizations="basic")
    out = [f"{indent}{printer.doprint(v)} = {printer.doprint(e)}" for v, e in temps]
    for tgt, e in zip(targets, reduced):
        out.append(f"{indent}{tgt} = {printer.doprint(e)}")
    return out


def generate_source(system) -> str:
    """Python source of ``rhs``, ``grf`` and ``outputs`` for ``system``."""
    q, u = list(system.q), list(system.u)
    n = len(q)
    state = q + u
    ys = [sm.Symbol(f"_y{i}", real=True) for i in range(2 * n)]
    ps = [sm.Symbol(f"_p{i}", real=True) for i in range(len(system.params))]
    rename = dict(zip(state, ys)) | dict(zip(system.params, ps))
    printer = _NumbaPrinter({"fully_qualified_modules": True, "standard": "python3"})

    def unpack(indent="    "):
        lines = [f"{indent}{y} = y[{i}]" for i, y in enumerate(ys)]
        lines += [f"{indent}{p} = p[{i}]" for i, p in enumerate(ps)]
        return lines

    qdd = [sm.sympify(e).xreplace(rename) for e in system.qdd]
    outs = [sm.sympify(e).xreplace(rename) for e in system.outputs.values()]
    shared = _shared_powers(qdd + outs)        # once for the three functions
    src = ["def rhs(t, y, p, dy):"]
    src += unpack()
    src += [f"    dy[{i}] = {ys[n + i]}" for i in range(n)]
    src += _lines(printer, [f"dy[{n + i}]" for i in range(n)], qdd, shared=shared)
    src += ["", "def grf(y, p):"] + unpack()
    src += _lines(printer, ["_out"], [outs[0]], shared=shared) + ["    return _out"]
    src += ["", "def outputs(y, p, out):"] + unpack()
    src += _lines(printer, [f"out[{i}]" for i in range(len(outs))], outs, shared=shared)
    body = "\n".join(src) + "\n"
    return "import math\n\n" + helper_source(body) + body


class VLog(sm.Function):
    """log x of every point of a batch, taken in one vector pass (:mod:`runimpact.vecmath`)."""


class VExp(sm.Function):
    """exp x of every point of a batch, taken in one vector pass (:mod:`runimpact.vecmath`)."""


class LogPV(sm.Function):
    """``LogPV(x, VLog(x))``: :class:`LogP` with the logarithm taken beforehand."""


class PowLV(sm.Function):
    """``PowLV(x, l, e, VExp(EMul(e, l)))``: :class:`PowL` with the exponential taken beforehand."""


class EMul(sm.Function):
    """``EMul(e, l)``: the product ``(e) * (l)``, unflattened (printed as ``_powl`` computes it).

    SymPy would flatten ``(1.5 b) l`` to ``1.5 (b l)``, another rounding.
    """


_VECTOR_CALLS = {VLog: "_vlog_rows", VExp: "_vexp_rows"}


def _vectorised(expr):
    """``expr`` with each ``LogP``/``PowL`` written with a batch ``VLog``/``VExp``."""
    expr = expr.replace(LogP, lambda x: LogPV(x, VLog(x)))
    return expr.replace(PowL, lambda x, lx, e: PowLV(x, lx, e, VExp(EMul(e, lx))))


def _staged_body(printer, targets, exprs, ys, ps, y_at, p_at=None, indent="    "):
    """Loops over the rows ``i < m`` computing ``targets[k] = exprs[k]``, with vector passes between.

    Every :class:`VLog`/:class:`VExp` of ``exprs`` (after common-subexpression
    elimination) becomes a row of the workspace ``W``: a loop over the
    rows writes its argument there, one call of :mod:`runimpact.vecmath`
    takes the function of the whole row, and a later loop reads it.  A
    value's *level* is the number of such passes it waits for.  Each level
    has up to two loops: one writes the workspace rows (the next calls'
    arguments, and the values of the level a later loop reads), the other
    the targets.  Each loop computes the values it needs; one of level 0
    that is plain arithmetic is computed again by each loop that reads it,
    not stored, so that every loop writes few rows.  Each value is computed
    with the same operations as in the scalar functions (a value computed
    twice is the same number: numba contracts no multiply and add into an
    FMA without fastmath), so the results differ from theirs only by
    the vector functions' last-place differences (none with the scalar
    fallback).

    ``y_at(j)`` is the text of state ``j`` of row ``i`` (``"Y[i, 3]"``);
    ``p_at(k)``, if given, that of parameter ``k`` of row ``i`` (parameters
    per row), else the parameters are scalars the caller loads.  Targets may
    use ``i``.  Returns ``(lines, rows)``: the body and the number of
    workspace rows.
    """
    temps, reduced = sm.cse(list(exprs), symbols=sm.numbered_symbols("_c"),
                            optimizations="basic")
    calls = {}          # call expression -> (symbol, argument with calls lifted)
    order = []          # lifted calls in order of definition

    def lift(e):
        if not isinstance(e, sm.Basic) or not e.args:
            return e
        new = e.func(*[lift(a) for a in e.args])
        if isinstance(new, (VLog, VExp)):
            if new not in calls:
                sym = sm.Symbol(f"_v{len(calls)}", real=True)
                calls[new] = (sym, new.args[0])
                order.append(new)
            return calls[new][0]
        return new

    temps = [(v, lift(e)) for v, e in temps]
    finals = [lift(e) for e in reduced]
    level = {y: 0 for y in ys} | {p: 0 for p in ps}

    def level_of(e):
        return max((level[s] for s in sm.sympify(e).free_symbols), default=0)

    # Calls are registered while lifting, in dependency order: a call's
    # level is set once its argument's symbols are all defined.
    stmts = []          # (level, kind, symbol or target, expression)
    pending = list(order)

    def register(force=False):
        for c in list(pending):
            sym, arg = calls[c]
            if force or arg.free_symbols <= set(level):
                level[sym] = level_of(arg) + 1
                stmts.append((level_of(arg), "arg", sym, arg))
                pending.remove(c)

    for v, e in temps:
        register()
        level[v] = level_of(e)
        stmts.append((level[v], "temp", v, e))
    register()
    for tgt, e in zip(targets, finals):
        stmts.append((level_of(e), "out", tgt, e))
    top = max(lv for lv, *_ in stmts)

    def powers_of(e):
        e = sm.sympify(e)
        return ({("l", a) for a in e.atoms(PowLV)}
                | {("p", a) for a in e.atoms(sm.Pow) if not a.exp.is_Number})

    temp_of = {sym: e for lv, kind, sym, e in stmts if kind == "temp"}
    level_t = {sym: lv for lv, kind, sym, e in stmts if kind == "temp"}
    rank = {sym: k for k, (lv, kind, sym, e) in enumerate(stmts)}
    # A temp of level 0 that is plain arithmetic (sums, products, integer
    # powers) is recomputed in each loop that reads it rather than kept in a
    # workspace row: a loop that writes few rows is one the compiler
    # vectorises (it checks each row a loop writes against those it reads
    # for overlap, and gives up past a few such checks).  (Recomputed
    # branches such as Max's were seen to stop a loop vectorising.)
    def plain(e):
        return all(isinstance(a, (sm.Add, sm.Mul, sm.Symbol, sm.Number))
                   or (isinstance(a, sm.Pow) and a.exp.is_Integer)
                   for a in sm.preorder_traversal(sm.sympify(e)))

    recompute = {v for v, e in temp_of.items() if level_t[v] == 0 and plain(e)}

    def closure(exprs, lv):
        """The temps a loop of level ``lv`` computing ``exprs`` computes: those
        of its level and the recomputed ones, with all they need, in order."""
        need, stack = set(), [x for e in exprs for x in sm.sympify(e).free_symbols]
        while stack:
            x = stack.pop()
            if x in temp_of and x not in need and (level_t[x] == lv or x in recompute):
                need.add(x)
                stack.extend(sm.sympify(temp_of[x]).free_symbols)
        return sorted(need, key=rank.get)

    # Per level two kinds of loop: one writes the workspace rows (the vector
    # calls' arguments, and the temps later loops read), one the targets;
    # each computes the temps it needs.  Levels are settled from the top
    # down, since a loop's reads decide which earlier temps are stored.
    units = {}          # level -> [(statements, temps computed)]
    stored = set()
    for lv in range(top, -1, -1):
        args = [(k, sym, e) for l_, k, sym, e in stmts if l_ == lv and k == "arg"]
        keep = [(k, sym, e) for l_, k, sym, e in stmts
                if l_ == lv and k == "temp" and sym in stored]
        outs = [(k, sym, e) for l_, k, sym, e in stmts if l_ == lv and k == "out"]
        units[lv] = []
        for group in (args + keep, outs):
            if not group:
                continue
            comp = closure([e for k, sym, e in group] + [sym for k, sym, e in group
                                                        if k == "temp"], lv)
            units[lv].append((group, comp))
            for v in comp:
                for x in sm.sympify(temp_of[v]).free_symbols:
                    if x in temp_of and x not in comp:
                        stored.add(x)
            for k, sym, e in group:
                for x in sm.sympify(e).free_symbols:
                    if x in temp_of and x not in comp:
                        stored.add(x)
    rows = {calls[c][0]: k for k, c in enumerate(order)}
    for v in sorted(stored, key=rank.get):
        rows[v] = len(rows)
    per_row = list(ys) + (list(ps) if p_at is not None else [])
    index = {y: j for j, y in enumerate(ys)} | {p: k for k, p in enumerate(ps)}
    n_rows = [len(rows)]            # and a flag row per loop that has powers
    fast = _FastStagedPrinter(printer._settings)

    def at(x):
        return y_at(index[x]) if x in set(ys) else p_at(index[x])
    lines = []
    for lv in range(top + 1):
        for group, comp in units[lv]:
            body = [("temp", v, temp_of[v]) for v in comp]
            body += [(k, sym, e) for k, sym, e in group if k != "temp"]
            used = set()
            for _, sym, e in body:
                used |= sm.sympify(e).free_symbols
            defined = set(comp)
            # A loop whose statements raise to a parameter power (_powlv's or
            # _powv's rarely taken ``**``) runs twice: a loop without the
            # ``**`` (``_powlvf``/``_powvf``, NaN there, so the compiler can
            # vectorise it) that flags each row whose powers needed it, then
            # the exact statements again for the flagged rows only.
            powers = set()
            for _, sym, e in body:
                powers |= powers_of(e)
            if powers:
                flag = n_rows[0]
                n_rows[0] += 1
            passes = [(fast, False), (printer, True)] if powers else [(printer, False)]
            for pr, guarded in passes:
                # (the flagged rows counted first, in a vector loop: most
                # often there are none, and the exact pass is skipped)
                ind1 = indent + "    " if guarded else indent
                ind2 = ind1 + "    "
                if guarded:
                    lines.append(f"{indent}_nf = 0")
                    lines.append(f"{indent}for i in range(m):")
                    lines.append(f"{indent}    _nf += W[{flag}, i] != 0.0")
                    lines.append(f"{indent}if _nf > 0:")
                lines.append(f"{ind1}for i in range(m):")
                if guarded:
                    lines.append(f"{ind2}if W[{flag}, i] == 0.0:")
                    lines.append(f"{ind2}    continue")
                for x in per_row:
                    if x in used:
                        lines.append(f"{ind2}{x} = {at(x)}")
                for x in sorted(used - defined - set(per_row), key=lambda x: x.name):
                    if x in rows:
                        lines.append(f"{ind2}{x} = W[{rows[x]}, i]")
                for k, sym, e in body:
                    if k == "temp":
                        lines.append(f"{ind2}{sym} = {pr.doprint(e)}")
                        if sym in rows and level_t[sym] == lv:
                            lines.append(f"{ind2}W[{rows[sym]}, i] = {sym}")
                    elif k == "arg":
                        lines.append(f"{ind2}W[{rows[sym]}, i] = {pr.doprint(e)}")
                    else:
                        lines.append(f"{ind2}{sym} = {pr.doprint(e)}")
                if powers and not guarded:
                    oks = []
                    for kind, a in sorted(powers, key=sm.default_sort_key):
                        if kind == "l":
                            x, lx, ex, _ = (printer.doprint(v) for v in a.args)
                            oks.append(f"_powl_ok({x}, {lx}, {ex})")
                        else:
                            oks.append(f"({printer.doprint(a.exp)}) == 1.0")
                    lines.append(f"{ind2}W[{flag}, i] = 0.0 if ({' and '.join(oks)}) else 1.0")
        for c in order:
            sym, arg = calls[c]
            if level[sym] == lv + 1:
                r = rows[sym]
                lines.append(f"{indent}{_VECTOR_CALLS[type(c)]}(W[{r}], W[{r}], m)")
    return lines, n_rows[0]


class _StagedPrinter(_NumbaPrinter):
    """The printer of staged sources: a parameter power is ``_powv`` (see ``_powlv``)."""

    def _print_Pow(self, expr, rational=False):
        if expr.exp.is_Number:
            return super()._print_Pow(expr, rational=rational)
        return f"_powv({self._print(expr.base)}, {self._print(expr.exp)})"


class _FastStagedPrinter(_StagedPrinter):
    """The staged printer without the ``**`` of parameter powers (``_powlvf``, ``_powvf``)."""

    def _print_Pow(self, expr, rational=False):
        if expr.exp.is_Number:
            return super()._print_Pow(expr, rational=rational)
        return f"_powvf({self._print(expr.base)}, {self._print(expr.exp)})"

    def _print_PowLV(self, expr):
        return "_powlvf({}, {}, {}, {})".format(*(self._print(a) for a in expr.args))


def _batch_symbols(system):
    q, u = list(system.q), list(system.u)
    n = len(q)
    ys = [sm.Symbol(f"_y{i}", real=True) for i in range(2 * n)]
    ps = [sm.Symbol(f"_p{i}", real=True) for i in range(len(system.params))]
    rename = dict(zip(q + u, ys)) | dict(zip(system.params, ps))
    printer = _StagedPrinter({"fully_qualified_modules": True, "standard": "python3"})
    qdd = [sm.sympify(e).xreplace(rename) for e in system.qdd]
    outs = [sm.sympify(e).xreplace(rename) for e in system.outputs.values()]
    shared = _shared_powers(qdd + outs)
    return n, ys, ps, printer, qdd, outs, shared


def grf_columns(system) -> tuple:
    """Indices of the state entries the vertical GRF depends on (ascending)."""
    n, ys, ps, printer, qdd, outs, shared = _batch_symbols(system)
    used = sm.sympify(outs[0]).free_symbols
    return tuple(j for j, y in enumerate(ys) if y in used)


def generate_batch_source(system) -> tuple[str, int]:
    """Source of ``grf_batch(Y, p, out, m, W)`` for ``system``, and its workspace rows.

    ``grf_batch`` writes the vertical GRF [N] of ``m`` states into
    ``out[:m]``.  Only the state entries the GRF reads are given
    (:func:`grf_columns`), one row each: ``Y[k, i]`` is entry
    ``grf_columns(system)[k]`` of state ``i``, so that every loop runs over
    contiguous numbers.  It computes ``grf``'s expression, with its logarithms
    and exponentials (the shared powers of :func:`_shared_powers`) taken for
    all rows at once by :mod:`runimpact.vecmath` (see :func:`_staged_body`).
    ``W`` is a workspace of at least ``rows`` rows and
    :func:`runimpact.vecmath.padded` ``(m)`` columns.  Without shared powers
    it is one loop of ``grf``'s expression, the same numbers.
    """
    n, ys, ps, printer, qdd, outs, shared = _batch_symbols(system)
    expr = _vectorised(sm.sympify(outs[0]).xreplace(shared))
    cols = grf_columns(system)
    lines, rows = _staged_body(printer, ["out[i]"], [expr], ys, ps,
                               lambda j: f"Y[{cols.index(j)}, i]")
    src = ["def grf_batch(Y, p, out, m, W):"]
    src += [f"    {p} = p[{i}]" for i, p in enumerate(ps)]
    src += lines
    body = "\n".join(src) + "\n"
    return "import math\n\n" + helper_source(body) + body, rows


def generate_grf_lanes_source(system) -> tuple[str, int]:
    """Source of ``grf_lanes(Y, P, out, m, W)``: ``grf`` of ``m`` runs at once, and its rows.

    The layout of :func:`generate_lanes_source` (``Y[j, i]``, ``P[k, i]``);
    ``out[i]`` is lane ``i``'s vertical GRF [N].
    """
    n, ys, ps, printer, qdd, outs, shared = _batch_symbols(system)
    expr = _vectorised(sm.sympify(outs[0]).xreplace(shared))
    lines, rows = _staged_body(printer, ["out[i]"], [expr], ys, ps, lambda j: f"Y[{j}, i]",
                               lambda k: f"P[{k}, i]")
    body = "\n".join(["def grf_lanes(Y, P, out, m, W):"] + lines) + "\n"
    return "import math\n\n" + helper_source(body) + body, rows


def generate_lanes_source(system) -> tuple[str, int]:
    """Source of ``rhs_lanes(t, Y, P, DY, m, W)`` for ``system``, and its workspace rows.

    ``rhs`` for ``m`` runs at once, one per *lane*: state ``j`` of lane
    ``i`` is ``Y[j, i]``, parameter ``k`` is ``P[k, i]``, and the derivative
    goes to ``DY[j, i]`` (``t[i]`` is the lane's time, unused by these
    time-independent models).  Lanes are the fastest index so that each
    loop runs over contiguous numbers.  The logarithms and exponentials of
    all lanes are taken at once as in :func:`generate_batch_source`;
    otherwise every derivative is computed with ``rhs``'s operations.
    """
    n, ys, ps, printer, qdd, outs, shared = _batch_symbols(system)
    exprs = [_vectorised(e.xreplace(shared)) for e in qdd]
    lines, rows = _staged_body(printer, [f"DY[{n + k}, i]" for k in range(n)], exprs, ys, ps,
                               lambda j: f"Y[{j}, i]", lambda k: f"P[{k}, i]")
    src = ["def rhs_lanes(t, Y, P, DY, m, W):"]
    src += ["    for i in range(m):"] + [f"        DY[{k}, i] = Y[{n + k}, i]" for k in range(n)]
    src += lines
    body = "\n".join(src) + "\n"
    return "import math\n\n" + helper_source(body) + body, rows


def compile_system(system) -> CompiledSystem:
    """Generate and compile the system's functions (cached by source).

    Parameters
    ----------
    system : runimpact.models.System

    Returns
    -------
    CompiledSystem
    """
    source = generate_source(system)
    param_names = [s.name for s in system.params]
    output_names = list(system.outputs)
    # The source names parameters by position only: two models of the same
    # structure share it, but each needs its own names.
    key = repr((source, param_names, output_names))
    if key in _CACHE:
        return _CACHE[key]
    batch_source, batch_rows = generate_batch_source(system)
    lanes_source, lanes_rows = generate_lanes_source(system)
    grf_lanes_source, grf_lanes_rows = generate_grf_lanes_source(system)
    namespace: dict = {}
    exec(compile(source, "<runimpact generated rhs>", "exec"), namespace)
    jit_helpers(namespace)
    rhs = numba.njit(integrate.RHS_SIGNATURE, error_model="numpy")(namespace["rhs"])
    grf = numba.njit(integrate.GRF_SIGNATURE, error_model="numpy")(namespace["grf"])
    outputs = numba.njit(integrate.OUTPUTS_SIGNATURE, error_model="numpy")(namespace["outputs"])
    bound = {"rhs": rhs, "grf": grf, "outputs": outputs, "integrate": integrate}
    exec(_BOUND, bound)
    compiled = CompiledSystem(
        rhs=rhs, grf=grf, outputs=outputs,
        run=numba.njit(bound["run"]), evaluate=numba.njit(bound["evaluate"]),
        n_state=2 * len(system.q),
        output_names=output_names,
        param_names=param_names,
        source=source,
        batch_source=batch_source,
        batch_rows=batch_rows,
        lanes_source=lanes_source,
        lanes_rows=lanes_rows,
        grf_lanes_source=grf_lanes_source,
        grf_lanes_rows=grf_lanes_rows,
        grf_columns=grf_columns(system),
    )
    _CACHE[key] = compiled
    return compiled


# ======================================================================
# Mass-matrix form: M(q, t) du/dt = f(q, u, t), for planar multibody models
# ======================================================================
# Added for :mod:`runimpact.planar`.  The functions above are untouched.
#
# A :class:`MassMatrixSystem` holds a model's mass matrix M and forcing f
# (SymPy, e.g. from ``sympy.physics.mechanics.KanesMethod``), the element
# forces they use (contact and coupling forces, computed first), extra
# first-order states (e.g. the horizontal spring extension of a contact
# point), prescribed inputs (quintic splines of time whose piecewise-
# polynomial coefficients travel in the parameter vector) and outputs.
# :func:`compile_mass_matrix_system` generates
#
# ``rhs(t, y, p, dy)``      state ``y = [q, u, extra, clock]``; fills M and f,
#                           solves M du/dt = f (Cholesky, M is symmetric
#                           positive definite) and writes ``dy``;
# ``grf(y, p)``             vertical GRF [N] (time read from the clock state);
# ``outputs(y, p, dy, out)`` every output; ``dy`` (from ``rhs``) supplies du/dt,
#
# with the signatures of :mod:`runimpact.integrate`, so that
# :func:`runimpact.integrate.dopri5` integrates them unchanged.  The last
# state is a clock (d clock/dt = 1): ``grf`` and ``outputs`` have no time
# argument, and the integrator's dense output reproduces a linear clock
# exactly.
#
# The generated source is written to a file named by the hash of its text
# (in :func:`generated_cache_dir`) and imported, so that Numba's disk cache
# keeps the compiled functions across processes; the spline evaluator and
# the Cholesky solver are part of that text, so a change to either changes
# the hash.  Without a writable cache directory the source is executed in
# memory and compiled without a disk cache.

import hashlib as _hashlib
import importlib.util as _importlib_util
import os as _os
import sys as _sys
from pathlib import Path as _Path

from numba import types as _nbtypes

_VEC = _nbtypes.float64[::1]
_MAT = _nbtypes.float64[:, ::1]
#: Signature of a mass-matrix system's ``outputs(y, p, dy, out)``.
OUTPUTS_DY_SIGNATURE = _nbtypes.void(_VEC, _VEC, _VEC, _VEC)
_RHS_T = _nbtypes.FunctionType(integrate.RHS_SIGNATURE)
_OUT_DY_T = _nbtypes.FunctionType(OUTPUTS_DY_SIGNATURE)

#: Number of polynomial coefficients of a quintic spline interval.
SPLINE_ORDER = 6

# Helpers compiled into every generated mass-matrix module.  Kept as text:
# they are part of the hashed source (see above).
_MM_HELPERS = '''
@numba.njit(inline="always", cache=_CACHE)
def _mm_fmax(a, b):
    return a if (a > b or a != a) else b


@numba.njit(inline="always", cache=_CACHE)
def _mm_fmin(a, b):
    return a if (a < b or a != a) else b


@numba.njit(cache=_CACHE, error_model="numpy")
def _ppoly3(p, hdr, j, t):
    """Value, first and second derivative of spline j at time t.

    The spline header at p[hdr + 2 j], p[hdr + 2 j + 1] holds the offset of
    its data and its number of intervals n; the data are the n + 1
    breakpoints, then 6 coefficients per interval (highest power first, in
    powers of t - breakpoint, as scipy's PPoly).  Outside the breakpoints
    (beyond a rounding tolerance) the result is NaN.
    """
    off = int(p[hdr + 2 * j])
    n = int(p[hdr + 2 * j + 1])
    a = p[off]
    b = p[off + n]
    tol = 1e-9 * (b - a)
    if not (t >= a - tol and t <= b + tol):
        nan = math.nan
        return nan, nan, nan
    lo = 0
    hi = n - 1
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if p[off + mid] <= t:
            lo = mid
        else:
            hi = mid - 1
    x = t - p[off + lo]
    c = off + n + 1 + 6 * lo
    v = p[c]
    d1 = 0.0
    d2 = 0.0
    for k in range(1, 6):
        d2 = d2 * x + 2.0 * d1
        d1 = d1 * x + v
        v = v * x + p[c + k]
    return v, d1, d2


@numba.njit(cache=_CACHE, error_model="numpy")
def _chol_solve(A, b, n):
    """Solve A x = b in place (b becomes x) for symmetric positive definite A.

    Only the lower triangle of A is read; it is overwritten by the Cholesky
    factor.  A matrix that is not positive definite gives NaN.
    """
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        if not s > 0.0:
            for i in range(n):
                b[i] = math.nan
            return
        d = math.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= A[i, k] * b[k]
        b[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= A[k, i] * b[k]
        b[i] = s / A[i, i]
'''


class FMax(sm.Function):
    """Unevaluated maximum of its arguments, for generated code.

    ``sympy.Max`` re-simplifies itself whenever an expression holding it is
    rebuilt (substitution, common-subexpression elimination), which costs
    seconds on the contact laws of a multibody model; ``FMax`` is left as
    it is and printed as a NaN-propagating maximum.  :func:`unevaluated`
    turns ``Max``/``Min`` into ``FMax``/``FMin``.
    """

    is_real = True


class FMin(sm.Function):
    """Unevaluated minimum (see :class:`FMax`)."""

    is_real = True


def unevaluated(expr):
    """``expr`` with every ``Max``/``Min`` replaced by :class:`FMax`/:class:`FMin`."""
    expr = sm.sympify(expr)
    if not expr.has(sm.Max, sm.Min):
        return expr
    return expr.replace(sm.Max, FMax).replace(sm.Min, FMin)


class _MMPrinter(_NumbaPrinter):
    """The Numba printer, plus :class:`FMax`/:class:`FMin` (NaN-propagating).

    Powers print as Python's ``**`` here (not ``_pow``): the generated
    mass-matrix modules, and their disk caches, are unchanged.
    """

    def _print_Pow(self, expr, rational=False):
        return PythonCodePrinter._print_Pow(self, expr, rational=rational)

    def _print_FMax(self, expr):
        return self._fold("_mm_fmax", expr)

    def _print_FMin(self, expr):
        return self._fold("_mm_fmin", expr)


def _mm_lines(printer, targets, exprs, indent="    "):
    """Like :func:`_lines`, with SymPy's plain ``cse`` (no ``factor_terms``
    pre-pass, which costs seconds on a multibody model's outputs)."""
    temps, reduced = sm.cse(exprs, symbols=sm.numbered_symbols("_c"))
    out = [f"{indent}{printer.doprint(v)} = {printer.doprint(e)}" for v, e in temps]
    for tgt, e in zip(targets, reduced):
        out.append(f"{indent}{tgt} = {printer.doprint(e)}")
    return out


@dataclass
class MassMatrixSystem:
    """A model's equations in mass-matrix form, for :func:`compile_mass_matrix_system`.

    Attributes
    ----------
    q, u : list of sympy.Symbol
        Coordinates and speeds (``dq/dt = u``); SI units.
    udot : list of sympy.Symbol
        Symbols of du/dt, usable in ``outputs`` only.
    mass_matrix : sympy.Matrix (n, n)
        M(q, t), symmetric positive definite.
    forcing : sympy.Matrix (n, 1)
        f(q, u, t); may use the ``forces`` symbols.
    forces : list of (sympy.Symbol, expression)
        Element forces [N] (or torques [N m]), computed before M and f; an
        expression may use earlier ``forces`` symbols.
    extra : list of (sympy.Symbol, expression)
        Further first-order states and their rates (may use ``forces``).
    inputs : list of (sympy.Symbol, sympy.Symbol, sympy.Symbol)
        Prescribed functions of time: value, first and second derivative of
        spline ``j`` of the parameter vector's spline header.
    params : list of sympy.Symbol
        Named parameters, ``p[0:len(params)]``; the spline header follows at
        ``p[len(params)]``.
    time : sympy.Symbol
        The time symbol, t [s].
    outputs : dict
        Output name -> expression (may use everything above).
    grf : expression
        Vertical ground reaction force [N], for take-off detection.
    """

    q: list
    u: list
    udot: list
    mass_matrix: object
    forcing: object
    forces: list
    extra: list
    inputs: list
    params: list
    time: object
    outputs: dict
    grf: object


@dataclass
class CompiledMassMatrixSystem:
    """Compiled functions of a :class:`MassMatrixSystem`.

    Attributes
    ----------
    rhs, grf, outputs : numba dispatchers
        ``rhs(t, y, p, dy)``, ``grf(y, p)``, ``outputs(y, p, dy, out)``.
    n_q : int
        Number of coordinates (= speeds).
    n_state : int
        Length of the state ``[q, u, extra, clock]``.
    clock : int
        Index of the clock state (the last).
    output_names, param_names : list of str
    spline_header : int
        Index in the parameter vector of the spline header.
    source : str
        The generated Python source.
    path : str or None
        The file the source was imported from (None: executed in memory).
    """

    rhs: object
    grf: object
    outputs: object
    n_q: int
    n_state: int
    clock: int
    output_names: list
    param_names: list
    spline_header: int
    source: str
    path: object = None

    def run(self, y0, p, t_end, dt, rtol, atol, h_max, max_steps, stop):
        """:func:`runimpact.integrate.dopri5` on this system; returns its tuple."""
        return integrate.dopri5(self.rhs, self.grf, y0, p, t_end, dt, rtol, atol, h_max,
                                max_steps, stop)

    def evaluate(self, y, p, outs, deriv):
        """Outputs and state derivatives at every row of ``y`` (in place)."""
        evaluate_timed(self.rhs, self.outputs, y, p, outs, deriv, self.clock)


def _evaluate_timed(rhs, outputs, y, p, outs, deriv, clock):
    for i in range(y.shape[0]):
        rhs(y[i, clock], y[i], p, deriv[i])
        outputs(y[i], p, deriv[i], outs[i])


_EVALUATE_TIMED = []


def evaluate_timed(rhs, outputs, y, p, outs, deriv, clock):
    """Derivatives and outputs of a time-dependent system at every row of ``y`` (in place).

    ``rhs`` is called at the time held in column ``clock`` of ``y``, then
    ``outputs(y, p, dy, out)`` with that derivative.  (The kernel is
    compiled, or loaded from Numba's disk cache, on first use, so that
    importing the library does not pay for it.)
    """
    if not _EVALUATE_TIMED:
        sig = _nbtypes.void(_RHS_T, _OUT_DY_T, _MAT, _VEC, _MAT, _MAT, _nbtypes.int64)
        _EVALUATE_TIMED.append(numba.njit(sig, cache=True)(_evaluate_timed))
    _EVALUATE_TIMED[0](rhs, outputs, y, p, outs, deriv, clock)


_MM_CACHE: dict[str, CompiledMassMatrixSystem] = {}


def generated_cache_dir():
    """Directory of generated modules (``RUNIMPACT_CACHE_DIR``, else ``~/.cache/runimpact``).

    Returns
    -------
    pathlib.Path or None
        None when the directory cannot be created or written.
    """
    base = _os.environ.get("RUNIMPACT_CACHE_DIR")
    path = _Path(base) if base else _Path.home() / ".cache" / "runimpact" / "generated"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError:
        return None
    return path


def generate_mass_matrix_source(system: MassMatrixSystem, cache: bool = True,
                                solver: str = "cholesky") -> str:
    """Python source of ``rhs``, ``grf`` and ``outputs`` of a mass-matrix system.

    Parameters
    ----------
    system : MassMatrixSystem
    cache : bool
        Whether the Numba decorators in the source use the disk cache (only
        for source imported from a file).
    solver : {"cholesky", "lapack"}
        How ``rhs`` solves ``M du/dt = f``: the compiled Cholesky
        factorisation of the lower triangle (default), or
        ``numpy.linalg.solve`` (LAPACK's LU) on the full matrix (kept for
        the benchmark that compares them).

    Returns
    -------
    str
    """
    q, u = list(system.q), list(system.u)
    n = len(q)
    extra = list(system.extra)
    n_state = 2 * n + len(extra) + 1
    clock = n_state - 1
    ys = [sm.Symbol(f"_y{i}", real=True) for i in range(n_state - 1)]
    ps = [sm.Symbol(f"_p{i}", real=True) for i in range(len(system.params))]
    acc = [sm.Symbol(f"_a{i}", real=True) for i in range(n)]
    fs = [sm.Symbol(f"_f{i}", real=True) for i in range(len(system.forces))]
    ins = [tuple(sm.Symbol(f"_i{j}_{k}", real=True) for k in range(3))
           for j in range(len(system.inputs))]
    t = sm.Symbol("t", real=True)
    rename = {s: y for s, y in zip(q + u + [e for e, _ in extra], ys)}
    rename |= dict(zip(system.params, ps)) | dict(zip(system.udot, acc))
    rename |= {f: s for (f, _), s in zip(system.forces, fs)}
    for sy, sx in zip(system.inputs, ins):
        rename |= dict(zip(sy, sx))
    rename[system.time] = t
    hdr = len(system.params)
    printer = _MMPrinter({"fully_qualified_modules": True, "standard": "python3"})

    def ren(e):
        return unevaluated(e).xreplace(rename)

    # Element forces in terms of the state only (earlier forces substituted),
    # so that no common subexpression refers to a force not yet computed.
    force_exprs = []
    done: dict = {}
    for (_, e), f in zip(system.forces, fs):
        e = ren(e).xreplace(done)
        force_exprs.append(e)
        done[f] = e

    def head(time_from_clock):
        lines = [f"    {y} = y[{i}]" for i, y in enumerate(ys)]
        if time_from_clock:
            lines.append(f"    t = y[{clock}]")
        lines += [f"    {p} = p[{i}]" for i, p in enumerate(ps)]
        for j, (v, d1, d2) in enumerate(ins):
            lines.append(f"    {v}, {d1}, {d2} = _ppoly3(p, {hdr}, {j}, t)")
        return lines

    dec = "@numba.njit({sig}, cache=_CACHE, error_model=\"numpy\")"
    src = []
    # rhs
    src += [dec.format(sig="RHS_SIGNATURE"), "def rhs(t, y, p, dy):"] + head(False)
    src += _mm_lines(printer, [str(f) for f in fs] + [f"dy[{2 * n + k}]" for k in range(len(extra))],
                  force_exprs + [ren(r).xreplace(done) for _, r in extra])
    src += [f"    dy[{i}] = {ys[n + i]}" for i in range(n)]
    src += [f"    dy[{clock}] = 1.0", f"    _M = np.empty(({n}, {n}))", f"    _b = np.empty({n})"]
    if solver not in ("cholesky", "lapack"):
        raise ValueError(f"solver must be 'cholesky' or 'lapack', got {solver!r}")
    M = system.mass_matrix
    targets, exprs = [], []
    for i in range(n):
        for j in range(i + 1):
            targets.append(f"_M[{i}, {j}]")
            exprs.append(ren(M[i, j]))
    for i in range(n):
        targets.append(f"_b[{i}]")
        exprs.append(ren(system.forcing[i]))
    src += _mm_lines(printer, targets, exprs)
    if solver == "cholesky":
        src += [f"    _chol_solve(_M, _b, {n})"]
    else:
        src += [f"    _M[{j}, {i}] = _M[{i}, {j}]" for i in range(n) for j in range(i)]
        src += ["    _b = np.linalg.solve(_M, _b)"]
    src += [f"    dy[{n + i}] = _b[{i}]" for i in range(n)]
    # grf
    src += ["", dec.format(sig="GRF_SIGNATURE"), "def grf(y, p):"] + head(True)
    src += _mm_lines(printer, ["_out"], [ren(system.grf).xreplace(done)]) + ["    return _out"]
    # outputs
    src += ["", dec.format(sig="OUTPUTS_DY_SIGNATURE"), "def outputs(y, p, dy, out):"] + head(True)
    src += [f"    {a} = dy[{n + i}]" for i, a in enumerate(acc)]
    src += _mm_lines(printer, [str(f) for f in fs], force_exprs)
    src += _mm_lines(printer, [f"out[{i}]" for i in range(len(system.outputs))],
                  [ren(e) for e in system.outputs.values()])
    body = "\n".join(src) + "\n"
    # The printer's own helpers (_fmax, ...) that the body calls, compiled
    # inline before the functions that use them are compiled.
    helpers = globals().get("helper_source")
    helper_names = globals().get("_HELPER_NAMES", ())
    head_src = ["import math", "import numba", "import numpy as np",
                "from runimpact.integrate import RHS_SIGNATURE, GRF_SIGNATURE",
                "from runimpact.codegen import OUTPUTS_DY_SIGNATURE", "",
                f"_CACHE = {bool(cache)}", ""]
    used = helpers(body) if helpers else ""
    if used:
        head_src += [used]
        head_src += [f"{name} = numba.njit(inline='always', cache=_CACHE)({name})"
                     for name in helper_names if f"def {name}(" in used]
    head_src += [_MM_HELPERS, ""]
    return "\n".join(head_src) + "\n" + body


def _import_generated(source: str):
    """Write ``source`` to the cache directory (named by its hash) and import it."""
    directory = generated_cache_dir()
    if directory is None:
        return None, None
    digest = _hashlib.sha256(source.encode()).hexdigest()[:20]
    name = f"runimpact_mm_{digest}"
    path = directory / f"{name}.py"
    try:
        if not path.exists() or path.read_text() != source:
            tmp = path.with_suffix(f".tmp{_os.getpid()}")
            tmp.write_text(source)
            _os.replace(tmp, path)   # atomic: another process may read it
    except OSError:
        return None, None
    if name in _sys.modules:
        return _sys.modules[name], str(path)
    spec = _importlib_util.spec_from_file_location(name, path)
    module = _importlib_util.module_from_spec(spec)
    _sys.modules[name] = module
    spec.loader.exec_module(module)
    return module, str(path)


def compile_mass_matrix_system(system: MassMatrixSystem,
                               solver: str = "cholesky") -> CompiledMassMatrixSystem:
    """Generate and compile a mass-matrix system (cached in memory and on disk).

    Parameters
    ----------
    system : MassMatrixSystem
    solver : {"cholesky", "lapack"}
        See :func:`generate_mass_matrix_source`.

    Returns
    -------
    CompiledMassMatrixSystem
    """
    source = generate_mass_matrix_source(system, cache=True, solver=solver)
    param_names = [s.name for s in system.params]
    output_names = list(system.outputs)
    key = repr((source, param_names, output_names))
    if key in _MM_CACHE:
        return _MM_CACHE[key]
    module, path = _import_generated(source)
    if module is None:
        source = generate_mass_matrix_source(system, cache=False, solver=solver)
        namespace: dict = {}
        exec(compile(source, "<runimpact generated mass-matrix rhs>", "exec"), namespace)
        funcs = namespace
    else:
        funcs = vars(module)
    n = len(system.q)
    n_state = 2 * n + len(system.extra) + 1
    compiled = CompiledMassMatrixSystem(
        rhs=funcs["rhs"], grf=funcs["grf"], outputs=funcs["outputs"], n_q=n, n_state=n_state,
        clock=n_state - 1, output_names=output_names, param_names=param_names,
        spline_header=len(system.params), source=source, path=path)
    _MM_CACHE[key] = compiled
    return compiled


__all__ += ["MassMatrixSystem", "CompiledMassMatrixSystem", "compile_mass_matrix_system",
            "generate_mass_matrix_source", "generated_cache_dir", "evaluate_timed", "FMax", "FMin",
            "unevaluated", "OUTPUTS_DY_SIGNATURE", "SPLINE_ORDER"]
