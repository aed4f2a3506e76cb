"""Validation helpers shared by the scene model and the file loader.

Each returns a clean value (a numpy array, a float, an int...) or raises
:class:`~lightbuffer_viz.errors.SceneError` naming the source, the field and
what is allowed.
"""

import numbers
from typing import TYPE_CHECKING

import numpy as np

from ..errors import SceneError

if TYPE_CHECKING:
    from collections.abc import Sequence


def real_array(value: "np.typing.ArrayLike", source: str, field: str, shape: tuple[int | None, ...],
               dtype: "np.typing.DTypeLike" = np.float64) -> np.ndarray:
    """Return ``value`` as a finite array of ``shape`` (``None`` = any size on that axis).

    Parameters
    ----------
    value : array_like
        Numbers: a numeric array, or (nested) lists/tuples of real numbers.
        Booleans and strings are refused (numpy would turn ``"1"`` or
        ``True`` into a number silently).
    source, field : str
        Where the value comes from, for the error message.
    shape : tuple of int or None
        Expected shape; ``()`` for a scalar.
    dtype : numpy dtype, default float64
        The array's dtype.

    Returns
    -------
    numpy.ndarray
        The array, of ``dtype`` and ``shape``.

    Raises
    ------
    SceneError
        For values that are not numbers, the wrong shape, or NaN / infinite values.
    """
    if not _all_numbers(value):
        raise SceneError(source, field, f"expected numbers of shape {_shape_text(shape)}, got {describe(value)}")
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise SceneError(source, field, f"expected numbers of shape {_shape_text(shape)}, "
                         f"got {describe(value)}") from None
    if arr.ndim != len(shape) or any(s is not None and a != s for a, s in zip(arr.shape, shape)):
        raise SceneError(source, field, f"expected shape {_shape_text(shape)}, got {arr.shape}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise SceneError(source, field, f"{bad} value(s) are NaN or infinite; only finite numbers are allowed")
    return arr


def vec3(value: "np.typing.ArrayLike", source: str, field: str) -> np.ndarray:
    """Return ``value`` as a finite (3,) float64 array.

    Parameters
    ----------
    value : array_like
        Three real numbers.
    source, field : str
        Where the value comes from, for the error message.

    Returns
    -------
    (3,) float64 ndarray
        The vector.

    Raises
    ------
    SceneError
        When ``value`` is not three finite real numbers.
    """
    return real_array(value, source, field, (3,))


def number(value: object, source: str, field: str, lo: float | None = None, hi: float | None = None) -> float:
    """Return ``value`` as a float: a finite real number (not a bool), within ``[lo, hi]`` when given.

    Parameters
    ----------
    value : object
        The value to check.
    source, field : str
        Where the value comes from, for the error message.
    lo, hi : float, optional
        Inclusive bounds.

    Returns
    -------
    float
        The number.

    Raises
    ------
    SceneError
        For a bool, a non-number, NaN or infinity, or a number out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise SceneError(source, field, f"expected a finite number{_range_text(lo, hi)}, got {value!r}")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise SceneError(source, field, f"must be{_range_text(lo, hi)}, got {value!r}")
    return float(value)


def positive(value: object, source: str, field: str, allow_zero: bool = False) -> float:
    """Return ``value`` as a float that is finite and ``> 0`` (``>= 0`` with ``allow_zero``).

    Parameters
    ----------
    value : object
        The value to check.
    source, field : str
        Where the value comes from, for the error message.
    allow_zero : bool, default False
        Accept 0.

    Returns
    -------
    float
        The number.

    Raises
    ------
    SceneError
        For a bool, a non-number, NaN or infinity, or a number not positive.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise SceneError(source, field, f"expected a finite number, got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        raise SceneError(source, field, f"must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return float(value)


def integer(value: object, source: str, field: str, lo: int, hi: int) -> int:
    """Return ``value`` as an int from ``lo`` to ``hi`` (inclusive); bools and floats are refused.

    Parameters
    ----------
    value : object
        The value to check.
    source, field : str
        Where the value comes from, for the error message.
    lo, hi : int
        Inclusive bounds.

    Returns
    -------
    int
        The integer.

    Raises
    ------
    SceneError
        For a bool, a float or another non-integer, or an integer out of range.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise SceneError(source, field, f"expected an integer from {lo} to {hi}, got {value!r}")
    if not lo <= value <= hi:
        raise SceneError(source, field, f"must be from {lo} to {hi}, got {value}")
    return int(value)


def boolean(value: object, source: str, field: str) -> bool:
    """Return ``value`` if it is a bool (``true`` / ``false``); 0, 1 and strings are refused.

    Parameters
    ----------
    value : object
        The value to check.
    source, field : str
        Where the value comes from, for the error message.

    Returns
    -------
    bool
        The value.

    Raises
    ------
    SceneError
        For anything but a bool.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise SceneError(source, field, f"expected true or false, got {value!r}")
    return bool(value)


def text(value: object, source: str, field: str) -> str:
    """Return ``value`` if it is a non-empty string.

    Parameters
    ----------
    value : object
        The value to check.
    source, field : str
        Where the value comes from, for the error message.

    Returns
    -------
    str
        The value.

    Raises
    ------
    SceneError
        For a non-string or a blank string.
    """
    if not isinstance(value, str) or not value.strip():
        raise SceneError(source, field, f"expected a non-empty string, got {value!r}")
    return value


def choice(value: object, source: str, field: str, allowed: "Sequence") -> object:
    """Return ``value`` if it is one of ``allowed`` (a sequence).

    Parameters
    ----------
    value : object
        The value to check.
    source, field : str
        Where the value comes from, for the error message.
    allowed : sequence
        The allowed values.

    Returns
    -------
    object
        The value.

    Raises
    ------
    SceneError
        When ``value`` is not allowed; the message lists the allowed values.
    """
    allowed = tuple(allowed)
    if value not in allowed:
        raise SceneError(source, field, f"must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


def describe(value: object) -> str:
    """A short name of ``value``'s kind for error messages ("a string", "an array"...).

    Parameters
    ----------
    value : object
        Any value.

    Returns
    -------
    str
        The description, e.g. ``"a string ('x')"`` or ``"an array of 3 value(s)"``.
    """
    if isinstance(value, (bool, np.bool_)):
        return f"a boolean ({value!r})"
    if isinstance(value, str):
        return f"a string ({value!r})"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, (list, tuple)):
        odd = _first_non_number(value)
        return f"an array of {len(value)} value(s)" if odd is None else f"an array containing {describe(odd)}"
    if isinstance(value, np.ndarray):
        return f"a {value.dtype} array of shape {value.shape}"
    if isinstance(value, numbers.Number):
        return f"a number ({value!r})"
    return f"a {type(value).__name__}"


def _all_numbers(value):
    """True for a real number or numeric array, or (nested) lists/tuples of them; False for bools and strings."""
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "iuf" or (value.dtype.kind == "O" and _all_numbers(value.tolist()))
    if isinstance(value, (list, tuple)):
        return all(_all_numbers(v) for v in value)
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _first_non_number(values):
    """The first leaf of nested lists/tuples that is not a real number, or None."""
    for v in values:
        odd = _first_non_number(v) if isinstance(v, (list, tuple)) else (None if _all_numbers(v) else v)
        if odd is not None:
            return odd
    return None


def _range_text(lo, hi):
    if lo is not None and hi is not None:
        return f" from {lo} to {hi}"
    if lo is not None:
        return f" >= {lo}"
    return f" <= {hi}" if hi is not None else ""


def _shape_text(shape):
    sizes = ["N" if s is None else str(s) for s in shape]
    return "(" + ", ".join(sizes) + ("," if len(sizes) == 1 else "") + ")"
