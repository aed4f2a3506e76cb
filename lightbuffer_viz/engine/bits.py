"""Bit rows of luxels: one ``uint64`` per luxel row, bit ``i`` = column ``i``.

``popcount`` is the hardware population count through LLVM's ``ctpop``
intrinsic (as pynndescent does), not a bit loop.
"""

import numpy as np
from numba import njit, types
from numba.extending import intrinsic

ONE = np.uint64(1)
ALL = np.uint64(0xFFFFFFFFFFFFFFFF)


@intrinsic
def _ctpop(typingctx, x):
    sig = types.uint64(types.uint64)

    def codegen(context, builder, signature, args):
        return builder.ctpop(args[0])

    return sig, codegen


@njit(cache=True, nogil=True)
def popcount(x):
    """Number of set bits of a uint64."""
    return _ctpop(np.uint64(x))


@njit(cache=True, nogil=True)
def span_mask(i0, i1):
    """uint64 with bits ``i0..i1`` (inclusive) set; ``0 <= i0 <= i1 <= 63``."""
    n = i1 - i0 + 1
    if n >= 64:
        return ALL
    return ((ONE << np.uint64(n)) - ONE) << np.uint64(i0)


def rows_from_mask(mask):
    """(gy, gx) bool -> (gy,) uint64 bit rows."""
    mask = np.asarray(mask, bool)
    weights = np.left_shift(np.uint64(1), np.arange(mask.shape[1], dtype=np.uint64))
    return (mask.astype(np.uint64) * weights).sum(axis=1, dtype=np.uint64)


def rows_to_bool(rows, mask):
    """(N, gy) uint64 bit rows -> (N, L) bool in luxel order (the mask's row-major set cells)."""
    mask = np.asarray(mask, bool)
    j, i = np.nonzero(mask)
    return ((rows[:, j] >> i.astype(np.uint64)) & np.uint64(1)).astype(bool)
