"""Short float64 vectors in registers for the batched kernels (numba intrinsics).

A batch of ``B`` independent right-hand sides is stored *lane-interleaved*: entry ``i`` of
member ``b`` is ``x[i * B + b]``, so row ``i`` of the whole batch is the contiguous slice
``x[i * B : (i + 1) * B]``.  The batched banded kernels (:mod:`.banded`) work on such rows
as LLVM vectors ``<B x double>``:

* a numba-level type :class:`Lanes` whose data model *is* an LLVM vector, so a loop-carried
  accumulator lives in SIMD registers (numba has no such type, and its SLP vectoriser is
  off by default, so scalar code over the ``B`` lanes would stay scalar);
* intrinsics to load/store a row, zero a vector, and the few arithmetic operations the
  banded products and substitutions need (scalar x vector, with numba's ``fastmath``
  flags, so multiply-add pairs contract to FMA).

The width ``B`` is a compile-time constant taken from the length of a tuple argument
(``lanes = (0,) * B``): numba specialises a kernel per tuple length, and LLVM sees a fixed
vector width.  Loads and stores are unchecked (the kernels are compiled without bounds
checking anyway) and require C-contiguous 1-D float64 arrays.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic, models, register_model

__all__ = ["Lanes", "vzeros", "vload", "vstore", "vfma", "vfms", "vscale", "vadd", "vsub"]

_FAST = ("fast",)  # the flags numba's fastmath=True puts on float arithmetic
_F64 = ir.DoubleType()


class Lanes(types.Type):
    """``B`` float64 values held as one LLVM vector ``<B x double>``."""

    def __init__(self, width: int):
        self.width = int(width)
        super().__init__(name=f"f64x{self.width}")


@register_model(Lanes)
class _LanesModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, ir.VectorType(_F64, fe_type.width))


def _width(t) -> int | None:
    """Vector width carried by a typing argument: a homogeneous tuple or a :class:`Lanes`."""
    if isinstance(t, types.UniTuple):
        return t.count
    if isinstance(t, Lanes):
        return t.width
    return None


def _row_ptr(context, builder, aryty, ary, idx, idxty, width):
    a = context.make_array(aryty)(context, builder, ary)
    i = context.cast(builder, idx, idxty, types.intp)
    return builder.bitcast(builder.gep(a.data, [i]), ir.VectorType(_F64, width).as_pointer())


def _is_f64_c(arr) -> bool:
    return (
        isinstance(arr, types.Array)
        and arr.ndim == 1
        and arr.layout == "C"
        and arr.dtype == types.float64
    )


def _splat(builder, x, width):
    vt = ir.VectorType(_F64, width)
    v = builder.insert_element(ir.Constant(vt, ir.Undefined), x, ir.Constant(ir.IntType(32), 0))
    mask = ir.Constant(ir.VectorType(ir.IntType(32), width), [0] * width)
    return builder.shuffle_vector(v, ir.Constant(vt, ir.Undefined), mask)


@intrinsic
def vzeros(typingctx, lanes):
    """A zero vector as wide as ``lanes`` (a tuple of length B, or a vector)."""
    w = _width(lanes)
    if w is None:
        return None

    def codegen(context, builder, sig, args):
        return ir.Constant(ir.VectorType(_F64, w), None)

    return Lanes(w)(lanes), codegen


@intrinsic
def vload(typingctx, arr, i, lanes):
    """``arr[i : i + B]`` as a vector (``arr``: C-contiguous 1-D float64; unchecked)."""
    w = _width(lanes)
    if w is None or not _is_f64_c(arr) or not isinstance(i, types.Integer):
        return None

    def codegen(context, builder, sig, args):
        p = _row_ptr(context, builder, sig.args[0], args[0], args[1], sig.args[1], w)
        return builder.load(p, align=8)

    return Lanes(w)(arr, i, lanes), codegen


@intrinsic
def vstore(typingctx, arr, i, v):
    """``arr[i : i + B] = v`` (unchecked)."""
    if not (isinstance(v, Lanes) and _is_f64_c(arr) and isinstance(i, types.Integer)):
        return None
    w = v.width

    def codegen(context, builder, sig, args):
        p = _row_ptr(context, builder, sig.args[0], args[0], args[1], sig.args[1], w)
        builder.store(args[2], p, align=8)
        return context.get_dummy_value()

    return types.none(arr, i, v), codegen


def _scalar_times(context, builder, sig, args):
    """``a * x`` for the arguments ``(acc, a, x)`` of :func:`vfma` / :func:`vfms`."""
    a = context.cast(builder, args[1], sig.args[1], types.float64)
    return builder.fmul(_splat(builder, a, sig.args[0].width), args[2], flags=_FAST)


def _fma_typing(acc, a, x) -> bool:
    return isinstance(acc, Lanes) and acc == x and isinstance(a, types.Float)


@intrinsic
def vfma(typingctx, acc, a, x):
    """``acc + a * x`` (``a`` scalar)."""
    if not _fma_typing(acc, a, x):
        return None

    def codegen(context, builder, sig, args):
        return builder.fadd(args[0], _scalar_times(context, builder, sig, args), flags=_FAST)

    return acc(acc, a, x), codegen


@intrinsic
def vfms(typingctx, acc, a, x):
    """``acc - a * x`` (``a`` scalar)."""
    if not _fma_typing(acc, a, x):
        return None

    def codegen(context, builder, sig, args):
        return builder.fsub(args[0], _scalar_times(context, builder, sig, args), flags=_FAST)

    return acc(acc, a, x), codegen


@intrinsic
def vscale(typingctx, a, x):
    """``a * x`` (``a`` scalar)."""
    if not (isinstance(x, Lanes) and isinstance(a, types.Float)):
        return None

    def codegen(context, builder, sig, args):
        s = _splat(builder, context.cast(builder, args[0], sig.args[0], types.float64), x.width)
        return builder.fmul(s, args[1], flags=_FAST)

    return x(a, x), codegen


@intrinsic
def vadd(typingctx, x, y):
    """``x + y``."""
    if not (isinstance(x, Lanes) and x == y):
        return None

    def codegen(context, builder, sig, args):
        return builder.fadd(args[0], args[1], flags=_FAST)

    return x(x, y), codegen


@intrinsic
def vsub(typingctx, x, y):
    """``x - y``."""
    if not (isinstance(x, Lanes) and x == y):
        return None

    def codegen(context, builder, sig, args):
        return builder.fsub(args[0], args[1], flags=_FAST)

    return x(x, y), codegen
