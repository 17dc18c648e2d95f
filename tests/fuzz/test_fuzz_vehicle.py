"""Fuzz tests of the EMS car scenario ``maglev.scenarios.vehicle.vehicle_curve``: its keywords
(speed, roughness, spans, prescribed sag, run length) and ``overrides`` of the vehicle's
numeric keys (scaled by factors 1e-3…1e3, counts 1…6), each call in a forked child (see
``fuzz_harness``).

Every call must either be refused by a ``maglev.MaglevError`` that names one of its parameters,
or return a Result whose ``status`` is a ``RunStatus`` (completed at ``t_end``, or stopped
early with the terminal event that says why) and whose channels are finite when it completed.
Runs are short (``t_end`` ≤ 0.5 s: a call costs 0.1 s on a 60 m tangent and 0.3 s on the
580 m default guideway here, mostly set-up), and each child has 15 s before it counts as
hung. The findings of the long profile that the library still has are pinned
below (V1–V4), fixed since: each test pins its fix.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzz_harness import check, fuzz, run_isolated
from fuzz_strategies import fuzzed, log_uniform, overrides, uniform, valid_only
from hypothesis import given
from hypothesis import strategies as st

#: Seconds a child may take [s] (a valid call takes 0.1–0.3 s).
TIMEOUT = 15.0


def _numeric_keys() -> tuple[dict, dict, tuple]:
    """The packaged car's numeric keys: floats and float vectors (section.key → default) and
    counts (the optional ``car.body_inertia`` and ``control.sample_period`` are absent)."""
    from maglev.vehicles import load_vehicle

    floats, vectors, counts = {}, {}, []
    for section, values in load_vehicle().to_dict().items():
        for name, value in values.items():
            key = f"{section}.{name}"
            if isinstance(value, bool) or isinstance(value, str):
                continue
            if isinstance(value, int):
                counts.append(key)
            elif isinstance(value, float):
                floats[key] = value
            elif isinstance(value, list | tuple):
                vectors[key] = tuple(float(x) for x in value)
    return floats, vectors, tuple(counts)


FLOAT_KEYS, VECTOR_KEYS, COUNT_KEYS = _numeric_keys()


# --------------------------------------------------------------------------------------------
# strategies
# --------------------------------------------------------------------------------------------
FACTOR = log_uniform(1e-3, 1e3)


def _scaled(default: float):
    return FACTOR.map(lambda f: float(f"{default * f:.3g}"))


def _scaled_vector(default: tuple):
    return FACTOR.map(lambda f: [float(f"{x * f:.3g}") for x in default])


VEHICLE = (
    {key: fuzzed(_scaled(value), generic=False) for key, value in FLOAT_KEYS.items()}
    | {key: fuzzed(_scaled_vector(value), generic=False) for key, value in VECTOR_KEYS.items()}
    | {key: fuzzed(st.integers(1, 6), edges=(0, -1, 2.0, 7)) for key in COUNT_KEYS}
)

KEYWORDS = {
    "magnet_model": fuzzed(st.sampled_from(["table", "linear"]), junk=("Table", "", None, 1)),
    "speed_kmh": fuzzed(uniform(1.0, 300.0), edges=(0.0, -80.0, 1e-9, 600.0, 601.0)),
    "roughness_mm": fuzzed(uniform(0.0, 10.0), edges=(0.0, -1.0, 50.0, 51.0)),
    "roughness_seed": fuzzed(st.integers(0, 2**32), edges=(-1, 2**64, 1.5), junk=(None, "0")),
    "spans": fuzzed(
        st.sampled_from(["interactive", "prescribed", "rigid"]), junk=("Rigid", "", None, 3)
    ),
    "span_length": fuzzed(uniform(5.0, 60.0), edges=(0.0, 1e-3, 1e4, 2e4)),
    "bending_stiffness": fuzzed(log_uniform(1e8, 1e12), edges=(1e16, 1.1e16)),
    "mass_per_length": fuzzed(log_uniform(1e2, 1e5), edges=(1e8, 1.1e8)),
    "span_damping": fuzzed(uniform(0.0, 0.9), edges=(1.0, -0.1)),
    "span_modes": fuzzed(st.integers(1, 8), edges=(0, 9, 2.5)),
    "deflection_mm": fuzzed(uniform(0.0, 3.0), edges=(12.0, 100.0, 101.0, -1.0)),
    "t_end": fuzzed(uniform(0.01, 0.5), edges=(0.0, -1.0, 1e3), generic=False),
}


@st.composite
def vehicle_keywords(draw):
    """Up to 4 keywords and up to 3 vehicle overrides; a third of the examples valid in every
    field; half of them on a 60 m tangent instead of the 580 m default guideway."""
    with valid_only(draw(st.integers(0, 2)) == 0):
        kw = draw(overrides(KEYWORDS, max_keys=4))
        changes = draw(overrides(VEHICLE, max_keys=3))
    if changes:
        kw["overrides"] = changes
    kw.setdefault("t_end", draw(uniform(0.01, 0.5)))
    if draw(st.booleans()):
        kw["alignment"] = ("tangent", 60.0)
    return kw


# --------------------------------------------------------------------------------------------
# the call, run in the child
# --------------------------------------------------------------------------------------------
def run_vehicle(kw: dict):
    """``vehicle_curve(**kw)`` (a described alignment built first), with its status checked:
    a RunStatus of a documented kind, at ``t_end`` when completed."""
    from maglev.guideway import Alignment, Tangent
    from maglev.result import RunStatus
    from maglev.scenarios.vehicle import vehicle_curve

    kw = dict(kw)
    if isinstance(kw.get("alignment"), tuple):
        kw["alignment"] = Alignment([Tangent(kw["alignment"][1])])
    result = vehicle_curve(**kw)
    status = result.status
    if not isinstance(status, RunStatus):
        raise AssertionError(f"status is a {type(status).__name__}, not a RunStatus")
    kinds = {"completed", "collision", "unstable", "step_limit", "end_of_guideway"}
    if status.kind not in kinds:
        raise AssertionError(f"status kind {status.kind!r} is not one of {sorted(kinds)}")
    if status.completed and not math.isclose(status.time, float(kw["t_end"]), rel_tol=1e-9):
        raise AssertionError(f"completed at {status.time} s, not at t_end = {kw['t_end']} s")
    if not status.completed and not status.message:
        raise AssertionError(f"stopped early ({status.kind}) without a message")
    if status.completed and not np.all(np.isfinite(result.meta["car_body_acceleration"])):
        raise AssertionError("NaN/inf in meta['car_body_acceleration'] of a completed run")
    return result


#: Names a refusal may give besides the example's own keys: the run's settings and the
#: scenario's derived quantities.
RUN_NAMES = {"dt", "t_end", "output_rate", "method", "alignment.length", "span_length"}


def vehicle_names(kw: dict) -> set[str]:
    out = set(kw) | RUN_NAMES
    for key in kw.get("overrides", {}):
        section, name = key.split(".")
        out |= {key, section, name}
    return out


# --------------------------------------------------------------------------------------------
# tests
# --------------------------------------------------------------------------------------------
@fuzz(examples=25)
@given(kw=vehicle_keywords())
def test_vehicle_curve_keywords_and_overrides(kw):
    outcome = run_isolated(run_vehicle, kw, vehicle_names(kw), timeout=TIMEOUT)
    check(outcome, kw, f"run_vehicle({kw!r})")


#: Test name → (callable, names of an example), for ``fuzz_repro.py``.
REPRO = {
    "test_vehicle_curve_keywords_and_overrides": (run_vehicle, vehicle_names),
}


# --------------------------------------------------------------------------------------------
# findings
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("key", "value"),
    [("magnet.nominal_gap", 0.02), ("magnet.nominal_gap", 0.004), ("car.body_mass", 1.88e5)],
)
def test_a_trim_beyond_the_force_table_is_refused_naming_the_key(key, value):
    kw = {"overrides": {key: value}, "t_end": 0.05, "alignment": ("tangent", 60.0)}
    outcome = run_isolated(run_vehicle, kw, {key, key.split(".")[1]}, timeout=TIMEOUT)
    assert outcome.kind == "refused", outcome.describe()


@pytest.mark.parametrize(
    ("keyword", "value"),
    [("span_damping", 1.0), ("span_damping", -0.1), ("span_damping", ""), ("span_length", 1e-3)],
)
def test_a_bad_span_keyword_is_refused_naming_the_keyword(keyword, value):
    kw = {keyword: value, "t_end": 0.05, "alignment": ("tangent", 60.0)}
    outcome = run_isolated(run_vehicle, kw, {keyword}, timeout=TIMEOUT)
    assert outcome.kind == "refused", outcome.describe()


@pytest.mark.parametrize(
    ("key", "value"),
    [("side_frame.track_gauge", 250.0), ("car.body_size", [3720.0, 837.0, 775.0])],
)
def test_a_vehicle_length_beyond_the_cores_bounds_is_refused_naming_the_key(key, value):
    kw = {"overrides": {key: value}, "t_end": 0.05, "alignment": ("tangent", 60.0)}
    outcome = run_isolated(run_vehicle, kw, {key}, timeout=TIMEOUT)
    assert outcome.kind == "refused", outcome.describe()


@pytest.mark.parametrize("value", [3.0, ["ems_urban_car.toml"]])
def test_a_vehicle_that_is_neither_parameters_nor_a_path_is_refused_by_name(value):
    kw = {"vehicle": value, "t_end": 0.05, "alignment": ("tangent", 60.0)}
    outcome = run_isolated(run_vehicle, kw, {"vehicle"}, timeout=TIMEOUT)
    assert outcome.kind == "refused", outcome.describe()
