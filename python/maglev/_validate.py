"""Argument checks shared by the Python layer: each raises InvalidParameterError naming the
parameter, its value and the allowed range."""

from __future__ import annotations

import math
import numbers

from maglev._maglev import InvalidParameterError


def _number(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidParameterError(f"{name} = {value!r}: must be a real number [{unit}]")
    return float(value)


def finite(name: str, value, unit: str) -> float:
    """``value`` as float if finite, else raise."""
    v = _number(name, value, unit)
    if not math.isfinite(v):
        raise InvalidParameterError(f"{name} = {v}: must be finite [{unit}]")
    return v


def positive(name: str, value, unit: str) -> float:
    """``value`` as float if finite and > 0, else raise."""
    v = _number(name, value, unit)
    if not (math.isfinite(v) and v > 0.0):
        raise InvalidParameterError(f"{name} = {v}: must be finite and > 0 {unit}")
    return v


def non_negative(name: str, value, unit: str) -> float:
    """``value`` as float if finite and ≥ 0, else raise."""
    v = _number(name, value, unit)
    if not (math.isfinite(v) and v >= 0.0):
        raise InvalidParameterError(f"{name} = {v}: must be finite and >= 0 {unit}")
    return v


def count(name: str, value, minimum: int = 1) -> int:
    """``value`` as int if an integer ≥ ``minimum``, else raise."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise InvalidParameterError(f"{name} = {value!r}: must be an integer >= {minimum}")
    return int(value)


def finite_array(
    name: str,
    value,
    unit: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
):
    """``value`` as a float ndarray if every element is finite and within ``[low, high]``
    (open at an end if ``low_open``/``high_open``), else raise naming ``name`` and the range."""
    import numpy as np

    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{name} = {value!r}: must be real numbers [{unit}]") from None
    if not np.all(np.isfinite(a)):
        raise InvalidParameterError(f"{name}: must be finite (got NaN or inf) [{unit}]")
    bad = np.zeros(a.shape, dtype=bool)
    if low is not None:
        bad |= (a <= low) if low_open else (a < low)
    if high is not None:
        bad |= (a >= high) if high_open else (a > high)
    if np.any(bad):
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        left = "(" if low_open or low is None else "["
        right = ")" if high_open or high is None else "]"
        rng = f"{left}{lo}, {hi}{right}"
        first = a[bad].flat[0]
        raise InvalidParameterError(f"{name} = {first:g} {unit}: must be within {rng} {unit}")
    return a
