"""Short, informative reprs (counts, bounds, sizes), in the manner of PyVista's tables."""

import numpy as np


def vec(v, digits=3):
    """``(x, y, z)`` with ``digits`` significant digits."""
    return "(" + ", ".join(f"{float(x):.{digits}g}" for x in np.ravel(v)) + ")"


def bounds(lo, hi):
    """``x [a, b]  y [c, d]  z [e, f]``."""
    return "  ".join(f"{ax} [{float(a):.4g}, {float(b):.4g}]" for ax, a, b in zip("xyz", lo, hi))


def table(title, rows):
    """A title line and ``name  value`` rows, the names aligned."""
    width = max((len(k) for k, _ in rows), default=0)
    return "\n".join([title] + [f"  {k:<{width}}  {v}" for k, v in rows])
