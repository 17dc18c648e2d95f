"""Tests of the fuzz harness itself: each outcome (ok, refused, crashed, hung, panicked,
non-finite, unnamed refusal, foreign error, stray warning) is told apart in a forked child,
so the fuzz tests can trust it."""

from __future__ import annotations

import os
import time
import warnings

import maglev
import numpy as np
import pytest
from fuzz_harness import (
    CRASHED,
    FOREIGN,
    HUNG,
    NONFINITE,
    OK,
    PANICKED,
    REFUSED,
    REFUSED_VALID,
    STRAY_WARNING,
    UNNAMED,
    names_in,
    run_isolated,
)


class PanicException(BaseException):
    """Stands for ``pyo3_runtime.PanicException`` (recognised by its name)."""


def refuse_named(_):
    raise maglev.InvalidParameterError("mass = -1.0: must be finite and > 0 [kg]")


def refuse_unnamed(_):
    raise maglev.InvalidParameterError("something is wrong")


def deep_value_error(_):
    return np.zeros(3).reshape(7)


def abort(_):
    os.abort()


def exit_code(_):
    os._exit(3)


def sleep(_):
    time.sleep(30)


def panic(_):
    raise PanicException("index out of bounds")


def internal(_):
    raise maglev.InternalError("a caught panic")


def stray_warning(_):
    warnings.warn("overflow encountered", RuntimeWarning, stacklevel=1)
    return 1.0


def nan_array(_):
    return {"x": np.array([1.0, np.nan])}


def run_unstable(_):
    """The lift-off conveyor started 1e300 m off: its first step overflows."""
    model = maglev.scenarios.liftoff_model(t_up=(0.05, 0.15), t_down=(0.25, 0.35), t_end=0.4)[0]
    return maglev.simulate(model, t_end=0.3, y0=model.initial_state() + 1e300)


def huge_allocation(_):
    return np.ones(2**40)  # 8 TiB: beyond the child's address-space limit


def test_a_return_is_ok_and_summarised():
    out = run_isolated(lambda x: x + 1.0, 1.0)
    assert out.kind == OK and not out.failed
    assert "2.0" in out.detail


def test_a_named_maglev_error_is_a_refusal():
    out = run_isolated(refuse_named, None, names=["mass"])
    assert out.kind == REFUSED and not out.failed
    assert out.exc_type.endswith("InvalidParameterError")


def test_a_refusal_of_a_valid_example_fails():
    assert run_isolated(refuse_named, None, names=["mass"], expect_ok=True).kind == REFUSED_VALID


def test_a_maglev_error_naming_no_parameter_fails():
    out = run_isolated(refuse_unnamed, None, names=["mass", "dt"])
    assert out.kind == UNNAMED and out.failed


def test_an_error_from_deep_inside_numpy_is_foreign():
    out = run_isolated(deep_value_error, None, names=["reshape"])
    assert out.kind == FOREIGN and out.failed
    assert out.exc_type == "builtins.ValueError"


def test_a_type_error_of_maglev_naming_the_parameter_is_a_refusal():
    def bad_law(_):
        return maglev.Magnet("m", "car", "rail", (0.0, 0.0, 0.0), law="empm")

    assert run_isolated(bad_law, None, names=["law"]).kind == REFUSED


@pytest.mark.parametrize("fn", [abort, exit_code])
def test_a_dying_child_is_a_crash(fn):
    out = run_isolated(fn, None)
    assert out.kind == CRASHED and out.failed
    assert ("SIGABRT" in out.detail) if fn is abort else ("exit code 3" in out.detail)


def test_a_sleeping_child_is_a_hang_and_is_killed():
    out = run_isolated(sleep, None, timeout=0.5)
    assert out.kind == HUNG and out.failed
    assert "killed" in out.detail


@pytest.mark.parametrize("fn", [panic, internal])
def test_a_panic_or_internal_error_is_a_panic(fn):
    out = run_isolated(fn, None, names=["index"])
    assert out.kind == PANICKED and out.failed


def test_a_numpy_warning_is_stray():
    out = run_isolated(stray_warning, None)
    assert out.kind == STRAY_WARNING and "RuntimeWarning" in out.detail


def test_nan_in_a_plain_value_is_non_finite():
    out = run_isolated(nan_array, None)
    assert out.kind == NONFINITE and "['x']" in out.detail


def test_a_result_with_nan_is_accepted_only_when_its_status_says_so():
    out = run_isolated(run_unstable, None)
    if out.status is None:  # Result.status not there yet: the NaN is silent
        assert out.kind == NONFINITE and "no Result.status" in out.detail
    else:
        assert out.kind == OK and out.status == "unstable"


def test_an_allocation_beyond_the_memory_limit_fails_fast():
    out = run_isolated(huge_allocation, None, memory_mib=512)
    assert out.failed
    assert out.kind in (FOREIGN, CRASHED)


def test_names_are_matched_as_whole_words():
    message = "elements[spring].stiffness = -1.0: must be >= 0 [N/m]"
    assert names_in(message, ["spring", "stiffness", "stiff", "s", "N"]) == [
        "spring",
        "stiffness",
        "N",
    ]
