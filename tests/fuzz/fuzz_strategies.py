"""Hypothesis strategies shared by the fuzz tests: a parameter is mostly valid, sometimes an
edge value (0, −0, subnormal, huge, NaN, ±inf), a NumPy scalar, or the wrong type, so that
a run reaches deep into the library and its checks are exercised one at a time."""

from __future__ import annotations

import contextlib
import contextvars
import math

import numpy as np
from hypothesis import strategies as st

NON_FINITE = (math.nan, math.inf, -math.inf)
EDGE_FLOATS = (0.0, -0.0, -1.0, 5e-324, 1e-300, 1e-12, 1e12, 1e300, -1e300, 1.7976931348623157e308)
JUNK = ("1", "", None, True, False, [1.0], (1.0, 2.0), {}, 1 + 0j, b"1", "nan")


_VALID_ONLY = contextvars.ContextVar("valid_only", default=False)


@contextlib.contextmanager
def valid_only(on: bool = True):
    """Within the block, :func:`fuzzed`, :func:`fuzzed_vector` and :func:`mostly` draw only
    their valid values (a clean example reaches deep into a run)."""
    token = _VALID_ONLY.set(on)
    try:
        yield
    finally:
        _VALID_ONLY.reset(token)


def round3(x: float) -> float:
    """``x`` to 3 significant digits (readable reproducers)."""
    return float(f"{x:.3g}")


def uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats in [lo, hi] to 3 significant digits."""
    return st.floats(lo, hi, allow_nan=False).map(round3).filter(lambda x: lo <= x <= hi)


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Positive floats log-uniform in [lo, hi] to 3 significant digits."""
    return (
        st.floats(math.log10(lo), math.log10(hi), allow_nan=False)
        .map(lambda e: round3(10.0**e))
        .filter(lambda x: lo <= x <= hi)
    )


def _numpy_scalar(value):
    if isinstance(value, bool):
        return np.bool_(value)
    if isinstance(value, int):
        return np.int64(value)
    if isinstance(value, float):
        return np.float64(value)
    return value


@st.composite
def fuzzed(draw, valid: st.SearchStrategy, edges=(), *, junk=JUNK, p_valid: int = 60, generic=True):
    """A value: ``valid`` (``p_valid`` % of draws), an edge (``edges``, NaN/inf and, with
    ``generic``, the generic edge floats, which include costly ones such as a subnormal step),
    ``valid`` as a NumPy scalar, or junk of the wrong type."""
    r = draw(st.integers(0, 99))
    if r < p_valid or _VALID_ONLY.get():
        return draw(valid)
    if r < p_valid + (100 - p_valid) * 4 // 10:
        pool = list(edges) + (list(EDGE_FLOATS) if generic else []) + list(NON_FINITE)
        return draw(st.sampled_from(pool))
    if r < p_valid + (100 - p_valid) * 7 // 10:
        return _numpy_scalar(draw(valid))
    return draw(st.sampled_from(list(junk))) if junk else draw(valid)


def float_vector(n: int, lo: float, hi: float) -> st.SearchStrategy[tuple]:
    """``n`` floats in [lo, hi] as a tuple."""
    return st.tuples(*[uniform(lo, hi)] * n)


@st.composite
def mostly(draw, valid: st.SearchStrategy, invalid: st.SearchStrategy, p_valid: int = 90):
    """``valid`` in ``p_valid`` % of the draws, else ``invalid``."""
    if draw(st.integers(0, 99)) < p_valid or _VALID_ONLY.get():
        return draw(valid)
    return draw(invalid)


@st.composite
def fuzzed_vector(draw, n: int, lo: float, hi: float, p_valid: int = 60):
    """An ``n``-vector: valid (``p_valid`` % of draws), with one entry fuzzed, of the wrong
    length, or junk."""
    r = draw(st.integers(0, 99))
    v = list(draw(float_vector(n, lo, hi)))
    if r < p_valid or _VALID_ONLY.get():
        return tuple(v)
    if r < p_valid + (100 - p_valid) // 2:
        k = draw(st.integers(0, n - 1))
        v[k] = draw(st.sampled_from(list(NON_FINITE) + ["1", None, 1e300]))
        return tuple(v)
    if r < p_valid + (100 - p_valid) * 3 // 4:
        return tuple(v[: draw(st.integers(0, n - 1))]) + (tuple(v) if draw(st.booleans()) else ())
    return draw(st.sampled_from([None, 1.0, "abc", np.array(v), [v]]))


@st.composite
def overrides(draw, spec: dict, *, max_keys: int = 3, min_keys: int = 0):
    """A dict of up to ``max_keys`` keywords of ``spec`` (name → strategy of its value)."""
    keys = draw(
        st.lists(st.sampled_from(sorted(spec)), min_size=min_keys, max_size=max_keys, unique=True)
    )
    return {k: draw(spec[k]) for k in keys}
