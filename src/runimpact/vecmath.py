"""Vector ``exp`` and ``log`` over rows of numbers, for compiled loops.

A sweep evaluates the ground reaction force at every point of every run's
output grid (3,001 points per run for 0.3 s at 0.1 ms), and a nonlinear
contact law such as Liu & Nigg's a x^b + c x^d v^e costs one ``log`` and two
``exp`` per point.  Called one number at a time, these take about 15 ns per
point, most of the time of the grid.  The GRF of a whole grid is therefore
computed in stages (:func:`runimpact.codegen.generate_batch_source`), with
the logarithms and exponentials of all points taken by the functions of this
module, several numbers per instruction.

The vector functions are GNU libc's ``libmvec`` (the x86-64 vector ABI
functions ``_ZGVeN8v_exp`` and ``_ZGVeN8v_log`` with AVX-512, ``_ZGVdN4v_*``
with AVX2), which every x86-64 Linux with glibc 2.22 or later has: a
well-kept, tested library, so this module writes no mathematics of its own,
only the calls.  On this project's machine they take 0.7 ns (``exp``, 8
lanes) and 1.2 ns (``log``, 4 lanes) per number, against 6.2 and 3.2 ns for
the scalar functions.

Accuracy.  libmvec's results are within a few units in the last place of
the correctly rounded ones, as the scalar functions are, but they are not
always the same bits (measured: at most 2 units for ``exp`` and 1 for ``log``
away from the scalar functions; ``tests/test_vecmath.py`` holds them to 4).
So a sweep's GRF may differ from :func:`runimpact.simulate`'s (which calls
the scalar functions) by a few units in the last place, far inside the
integrator's tolerances.  Each number's result does not depend on where it
stands in a row or what else is in the row, so results do not depend on
chunking or threads.

Where libmvec is not available (another C library or processor, or a Numba
compiling for a CPU other than the host's: ``NUMBA_CPU_NAME``), or when the
environment variable ``RUNIMPACT_VECTOR_MATH=scalar`` is set, the same
functions loop over ``math.exp`` and ``math.log``: the same results as the
scalar code, bit for bit, only slower.  :data:`BACKEND` says which is in use.

Functions
---------
``exp_rows(x, out, m)``, ``log_rows(x, out, m)``
    ``out[:m] = exp(x[:m])`` (or ``log``), in place allowed (``out is x``).
    Both arrays must hold at least :func:`padded` ``(m)`` numbers: the last
    vector reads and writes up to ``WIDTH - 1`` numbers beyond ``m``
    (their values are left as whatever the function gives).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
import os

import numba
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["BACKEND", "WIDTH", "exp_rows", "log_rows", "padded", "pow_call"]

#: Environment variable that forces the scalar functions (value ``scalar``).
ENV = "RUNIMPACT_VECTOR_MATH"

_SYMBOLS = {8: ("_ZGVeN8v_exp", "_ZGVeN8v_log"), 4: ("_ZGVdN4v_exp", "_ZGVdN4v_log")}


def _choose() -> tuple[int, str, str]:
    """(width, backend name, reason) for this process."""
    if os.environ.get(ENV, "").strip().lower() == "scalar":
        return 1, "scalar", f"{ENV}=scalar"
    if numba.config.CPU_NAME not in (None, "host"):
        return 1, "scalar", f"Numba compiles for CPU {numba.config.CPU_NAME!r}, not the host's"
    try:
        import llvmlite.binding as llb
        features = llb.get_host_cpu_features()
    except Exception as exc:                      # pragma: no cover - llvmlite always has it
        return 1, "scalar", f"host CPU features unknown ({exc})"
    if features.get("avx512f", False):
        width = 8
    elif features.get("avx2", False):
        width = 4
    else:
        return 1, "scalar", "the processor has neither AVX-512 nor AVX2"
    path = ctypes.util.find_library("mvec")
    if path is None:
        return 1, "scalar", "no libmvec (GNU libc's vector math library) found"
    try:
        lib = ctypes.CDLL(path)
        for name in _SYMBOLS[width]:
            getattr(lib, name)
        llb.load_library_permanently(path)
    except (OSError, AttributeError) as exc:
        return 1, "scalar", f"libmvec at {path} cannot be used ({exc})"
    return width, f"libmvec ({width} lanes)", f"{path}"


#: Numbers per vector call (1: the scalar functions).
WIDTH, BACKEND, _REASON = _choose()


def padded(m: int) -> int:
    """``m`` rounded up to a multiple of :data:`WIDTH` (the length the row functions touch)."""
    return -(-int(m) // WIDTH) * WIDTH


def _vector_call(symbol, width):
    """An intrinsic ``f(x, out, i)``: ``out[i:i + width] = symbol(x[i:i + width])``."""
    from llvmlite import ir

    @intrinsic
    def call(typingctx, x, out, i):
        sig = types.void(x, out, i)

        def codegen(context, builder, signature, args):
            xa, oa, idx = args
            vt = ir.VectorType(ir.DoubleType(), width)
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(vt, [vt]), symbol)
            xs = context.make_array(signature.args[0])(context, builder, xa)
            os_ = context.make_array(signature.args[1])(context, builder, oa)
            src = builder.bitcast(builder.gep(xs.data, [idx]), vt.as_pointer())
            dst = builder.bitcast(builder.gep(os_.data, [idx]), vt.as_pointer())
            builder.store(builder.call(fn, [builder.load(src, align=8)]), dst, align=8)
            return context.get_dummy_value()

        return sig, codegen

    return call


@intrinsic
def pow_call(typingctx, a, b):
    """``a ** b`` (C's ``pow``, the function Numba's ``**`` of floats calls: the same bits).

    A call the compiler may not speculate: in a loop over the rows of a
    staged function, a rarely taken ``a ** b`` branch (``_powlv``'s
    fallback) stays a branch, instead of a ``pow`` computed for every row
    and then discarded (which made a vectorised loop twice as slow).
    """
    if not (isinstance(a, types.Float) and isinstance(b, types.Float)):
        return None
    sig = types.float64(types.float64, types.float64)

    def codegen(context, builder, signature, args):
        from llvmlite import ir
        d = ir.DoubleType()
        x, y = (context.cast(builder, v, t, types.float64)
                for v, t in zip(args, signature.args))
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(d, [d, d]), "pow")
        return builder.call(fn, [x, y])

    return sig, codegen


if WIDTH > 1:
    _vexp = _vector_call(_SYMBOLS[WIDTH][0], WIDTH)
    _vlog = _vector_call(_SYMBOLS[WIDTH][1], WIDTH)
    _W = WIDTH

    @numba.njit(inline="always")
    def exp_rows(x, out, m):
        """``out[:padded(m)] = exp(x[:padded(m)])`` with libmvec (see the module docstring)."""
        for i in range(0, m, _W):
            _vexp(x, out, i)

    @numba.njit(inline="always")
    def log_rows(x, out, m):
        """``out[:padded(m)] = log(x[:padded(m)])`` with libmvec (see the module docstring)."""
        for i in range(0, m, _W):
            _vlog(x, out, i)

else:
    @numba.njit(inline="always")
    def exp_rows(x, out, m):
        """``out[:m] = exp(x[:m])`` with ``math.exp`` (the scalar fallback)."""
        for i in range(m):
            out[i] = math.exp(x[i])

    @numba.njit(inline="always")
    def log_rows(x, out, m):
        """``out[:m] = log(x[:m])`` with ``math.log`` (the scalar fallback; -inf at 0, NaN below)."""
        for i in range(m):
            v = x[i]
            out[i] = math.log(v) if v > 0.0 else (-math.inf if v == 0.0 else math.nan)
