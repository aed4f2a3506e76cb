"""Validation helpers shared by the scene model and the file loader.

Each returns a clean numpy array or raises :class:`~lightbuffer_viz.errors.SceneError`
naming the source, the field and what is allowed.
"""

import numbers

import numpy as np

from ..errors import SceneError


def real_array(value, source, field, shape, dtype=np.float64):
    """Return ``value`` as a finite array of ``shape`` (``None`` = any size on that axis)."""
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise SceneError(source, field, f"expected numbers of shape {_shape_text(shape)}, "
                         f"got {type(value).__name__}") from None
    if arr.ndim != len(shape) or any(s is not None and a != s for a, s in zip(arr.shape, shape)):
        raise SceneError(source, field, f"expected shape {_shape_text(shape)}, got {arr.shape}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise SceneError(source, field, f"{bad} value(s) are NaN or infinite; only finite numbers are allowed")
    return arr


def vec3(value, source, field):
    return real_array(value, source, field, (3,))


def positive(value, source, field, allow_zero=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise SceneError(source, field, f"expected a finite number, got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        raise SceneError(source, field, f"must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return float(value)


def integer(value, source, field, lo, hi):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise SceneError(source, field, f"expected an integer from {lo} to {hi}, got {value!r}")
    if not lo <= value <= hi:
        raise SceneError(source, field, f"must be from {lo} to {hi}, got {value}")
    return int(value)


def choice(value, source, field, allowed):
    if value not in allowed:
        raise SceneError(source, field, f"must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


def _shape_text(shape):
    return "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
