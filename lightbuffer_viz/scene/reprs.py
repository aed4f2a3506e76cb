"""Short, informative reprs (counts, bounds, sizes), in the manner of PyVista's tables."""

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Sequence


def vec(v: "np.typing.ArrayLike", digits: int = 3) -> str:
    """``(x, y, z)`` with ``digits`` significant digits.

    Parameters
    ----------
    v : array_like of float
        The vector (any length; flattened).
    digits : int, default 3
        Significant digits.

    Returns
    -------
    str
        The text.
    """
    return "(" + ", ".join(f"{float(x):.{digits}g}" for x in np.ravel(v)) + ")"


def bounds(lo: "np.typing.ArrayLike", hi: "np.typing.ArrayLike") -> str:
    """``x [a, b]  y [c, d]  z [e, f]``.

    Parameters
    ----------
    lo, hi : (3,) array_like of float
        The min and max corners.

    Returns
    -------
    str
        The text.
    """
    return "  ".join(f"{ax} [{float(a):.4g}, {float(b):.4g}]" for ax, a, b in zip("xyz", lo, hi))


def table(title: str, rows: "Sequence[tuple[str, str]]") -> str:
    """A title line and ``name  value`` rows, the names aligned.

    Parameters
    ----------
    title : str
        The first line.
    rows : sequence of (str, str)
        The rows' names and values.

    Returns
    -------
    str
        The lines, joined.
    """
    width = max((len(k) for k, _ in rows), default=0)
    return "\n".join([title] + [f"  {k:<{width}}  {v}" for k, v in rows])
