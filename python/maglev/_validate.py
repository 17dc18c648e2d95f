"""Argument checks shared by the Python layer: each raises InvalidParameterError naming the
parameter, its value and the allowed range, as ``"name = value: must be <range> unit"`` (the
core's format; ``[unit]`` after words: ``"must be a real number [kg]"``).

Numbers: a value is a real number (``int``, ``float`` or a NumPy integer/float scalar; never a
``bool`` or a string — strings are not coerced), finite, and inside the range the caller
states. Flags are ``bool`` (or ``numpy.bool_``). Choices are one of the listed strings.
"""

from __future__ import annotations

import math
import numbers
import warnings

from maglev._maglev import InvalidParameterError


def show(value) -> str:
    """``value`` as it appears in a message (as the core writes it): floats by ``repr``
    (``nan``, ``0.003``, ``1e+20``), ints as digits (a huge one shortened), anything else by
    ``repr``."""
    if isinstance(value, bool):
        return repr(value)
    if isinstance(value, numbers.Integral):
        text = str(int(value))
        return text if len(text) <= 24 else f"{text[:6]}…({len(text)} digits)"
    if isinstance(value, numbers.Real):
        return repr(float(value))
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


class WrongTypeError(InvalidParameterError, TypeError):
    """A value of the wrong type (a string for a number, ``'no'`` for a flag): an
    InvalidParameterError that is also a TypeError."""


def refuse(
    name: str, value, allowed: str, unit: str = "", *, wrong_type: bool = False
) -> InvalidParameterError:
    """The error ``"name = value: must be <allowed> [unit]"`` (to ``raise``); after a bound
    the unit follows bare, as in the core's messages (``finite and > 0 kg``)."""
    if not unit:
        tail = ""
    elif allowed[-1:].isdigit() or allowed.endswith(("]", ")")):
        tail = f" {unit}"
    else:
        tail = f" [{unit}]"
    kind = WrongTypeError if wrong_type else InvalidParameterError
    return kind(f"{name} = {show(value)}: must be {allowed}{tail}")


def _number(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise refuse(name, value, "a real number", unit, wrong_type=True)
    try:
        return float(value)
    except OverflowError:  # an int beyond the float range
        raise refuse(name, value, "finite", unit) from None


def _range_text(low, high, low_open: bool, high_open: bool, unit: str) -> str:
    """``finite and > 0 kg and <= 1e+07 kg``: each bound with its unit, as the core's."""
    text = "finite"
    tail = f" {unit}" if unit else ""
    if low is not None:
        text += f" and {'>' if low_open else '>='} {low:g}{tail}"
    if high is not None:
        text += f" and {'<' if high_open else '<='} {high:g}{tail}"
    return text


def bounded(
    name: str,
    value,
    unit: str,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
    magnitude: float | None = None,
) -> float:
    """``value`` as float if finite and within ``[low, high]`` (open at an end with
    ``low_open``/``high_open``; ``magnitude``: ``|value| <= magnitude``), else raise."""
    v = _number(name, value, unit)
    if magnitude is not None:
        low, high = -magnitude, magnitude
    ok = math.isfinite(v)
    if ok and low is not None:
        ok = v > low if low_open else v >= low
    if ok and high is not None:
        ok = v < high if high_open else v <= high
    if not ok:
        if magnitude is not None:
            allowed = f"finite and within ±{magnitude:g}" + (f" {unit}" if unit else "")
        else:
            allowed = _range_text(low, high, low_open, high_open, unit)
        raise refuse(name, v, allowed, "" if (low, high) != (None, None) else unit)
    return v


def finite(name: str, value, unit: str, *, magnitude: float | None = None) -> float:
    """``value`` as float if finite (and ``|value| <= magnitude`` if given), else raise."""
    return bounded(name, value, unit, magnitude=magnitude)


def positive(name: str, value, unit: str, *, high: float | None = None) -> float:
    """``value`` as float if finite and > 0 (and <= ``high`` if given), else raise."""
    return bounded(name, value, unit, 0.0, high, low_open=True)


def non_negative(name: str, value, unit: str, *, high: float | None = None) -> float:
    """``value`` as float if finite and ≥ 0 (and <= ``high`` if given), else raise."""
    return bounded(name, value, unit, 0.0, high)


def count(name: str, value, minimum: int = 1, maximum: int | None = None) -> int:
    """``value`` as int if an integer (Python or NumPy) within ``[minimum, maximum]``, else
    raise (a float, even 3.0, a bool or a string is refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise refuse(name, value, f"an integer >= {minimum}", wrong_type=True)
    v = int(value)
    if v < minimum or (maximum is not None and v > maximum):
        allowed = f"an integer >= {minimum}"
        if maximum is not None:
            allowed += f" and <= {maximum}"
        raise refuse(name, v, allowed)
    return v


def flag(name: str, value) -> bool:
    """``value`` as bool if it is one (``bool`` or ``numpy.bool_``), else raise: ``'no'``,
    ``0`` or ``None`` are not flags."""
    import numpy as np

    if not isinstance(value, bool | np.bool_):
        raise refuse(name, value, "True or False (a bool)", wrong_type=True)
    return bool(value)


def choice(name: str, value, options) -> str:
    """``value`` if it is one of the strings ``options``, else raise."""
    if not isinstance(value, str) or value not in options:
        listed = ", ".join(repr(o) for o in options)
        raise refuse(name, value, f"one of {listed}", wrong_type=not isinstance(value, str))
    return value


def label(name: str, value) -> str:
    """``value`` if it is a non-empty string (an element's name or a reference to one)."""
    if not isinstance(value, str) or not value:
        raise refuse(name, value, "a non-empty string", wrong_type=not isinstance(value, str))
    return value


def optional_label(name: str, value) -> str | None:
    """``value`` if None or a non-empty string, else raise."""
    return None if value is None else label(name, value)


MAX_SEED = 2**63
"""Drawn seeds lie in [0, 2⁶³) (they fit a signed 64-bit integer everywhere)."""


def seed(name: str, value, limit: int = 2**64) -> int:
    """An explicit seed as int within [0, ``limit``), or a freshly drawn one for ``None``
    (record the returned value, e.g. in a result's ``meta``, to repeat the run)."""
    if value is None:
        return fresh_seed()
    return count(name, value, 0, limit - 1)


def fresh_seed() -> int:
    """A new seed in [0, 2⁶³) from the operating system's entropy (numpy SeedSequence)."""
    import numpy as np

    return int(np.random.SeedSequence().entropy) % MAX_SEED


def ignored(name: str, value, reason: str) -> None:
    """A parameter set to ``value`` that the chosen configuration ignores (``reason`` says
    why): a :class:`maglev.warnings.IgnoredParameterWarning` where that class exists, else
    an InvalidParameterError."""
    message = f"{name} = {show(value)}: ignored, {reason}"
    try:
        from maglev.warnings import IgnoredParameterWarning
    except ImportError:
        raise InvalidParameterError(message) from None
    warnings.warn(message, IgnoredParameterWarning, stacklevel=3)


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
    """``value`` as a float ndarray if every element is a finite real number within
    ``[low, high]`` (open at an end if ``low_open``/``high_open``), else raise naming
    ``name`` and the range. Strings and booleans are refused, not converted."""
    import numpy as np

    raw = np.asarray(value) if not isinstance(value, str) else np.asarray([value])
    if raw.dtype.kind in "USb" or (
        raw.dtype.kind == "O" and any(isinstance(x, str | bool) for x in raw.ravel())
    ):
        raise refuse(name, value, "real numbers", unit)
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise refuse(name, value, "real numbers", unit) from None
    if not np.all(np.isfinite(a)):
        raise InvalidParameterError(f"{name}: must be finite (got NaN or inf) [{unit}]")
    bad = np.zeros(a.shape, dtype=bool)
    if low is not None:
        bad |= (a <= low) if low_open else (a < low)
    if high is not None:
        bad |= (a >= high) if high_open else (a > high)
    if np.any(bad):
        k = int(np.flatnonzero(bad.ravel())[0])
        where = (
            f"[{', '.join(str(int(i)) for i in np.unravel_index(k, a.shape))}]" if a.ndim else ""
        )
        allowed = _range_text(low, high, low_open, high_open, unit)
        raise refuse(f"{name}{where}", float(a.ravel()[k]), allowed)
    return a


def plain(value):
    """``value`` with NumPy scalars and arrays replaced by Python numbers and lists (for
    ``json.dumps``), recursively through dicts, lists and tuples."""
    import numpy as np

    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value
