"""Bad input raises a clear maglev exception naming the parameter, and no Rust panic escapes.

Each case must raise ``maglev.MaglevError`` that is also a ``ValueError`` (the project's
rule: "a clear Python exception naming the parameter"), with the parameter's name in the
message.
A ``pyo3_runtime.PanicException`` derives from ``BaseException``, not ``Exception``, so it is
caught separately and reported as a failure.
"""

from __future__ import annotations

import maglev
import pytest
from maglev import Body, EmPmLaw, FreeJoint, GapStop, Magnet, ModelBuilder, Rail
from maglev.scenarios import conveyor_liftoff


def raised(call) -> BaseException:
    """The exception ``call()`` raises (any BaseException); fails if it returns normally."""
    try:
        call()
    except BaseException as exc:  # a Rust panic is a BaseException, not an Exception
        return exc
    pytest.fail("no exception raised")


def check_error(exc: BaseException, *names: str, kind: type = maglev.MaglevError) -> None:
    assert type(exc).__name__ != "PanicException", f"Rust panic escaped: {exc!r}"
    assert isinstance(exc, Exception), f"{type(exc).__name__} is not an Exception: {exc!r}"
    assert isinstance(exc, maglev.MaglevError), f"{type(exc).__name__}: {exc}"
    assert isinstance(exc, kind), f"{type(exc).__name__} is not a {kind.__name__}: {exc}"
    assert isinstance(exc, ValueError), f"{type(exc).__name__}: {exc}"
    message = str(exc)
    for name in names:
        assert name in message, f"{name!r} not named in: {message}"


# ---- scenario level -----------------------------------------------------------------------------
SCENARIO_CASES = {
    "mass<0": ({"mass": -1}, ["mass"]),
    "mass=nan": ({"mass": float("nan")}, ["mass"]),
    "inertia not positive definite": ({"inertia": [[1, 0, 0], [0, -1, 0], [0, 0, 1]]}, ["inertia"]),
    "inertia violates triangle inequality": ({"inertia": [1, 1, 5]}, ["inertia"]),
    "n_segments=0": ({"n_segments": 0}, ["n_segments"]),
    "dt=0": ({"dt": 0}, ["dt"]),
    "dt<0": ({"dt": -1e-3}, ["dt"]),
    "gap_nominal below -c_pm": ({"gap_nominal": -0.003}, ["gap_nominal"]),
    "current_limit=0": ({"current_limit": 0}, ["current_limit"]),
    "driver_cutoff<0": ({"driver_cutoff": -5}, ["driver_cutoff"]),
    "unknown keyword": ({"masss": 1}, ["masss"]),
    "unknown method": ({"method": "euler"}, ["method", "euler"]),
    "output_rate not a multiple of dt": ({"dt": 1e-3, "output_rate": 300}, ["output_rate"]),
}


@pytest.mark.parametrize(("kwargs", "names"), SCENARIO_CASES.values(), ids=SCENARIO_CASES.keys())
def test_conveyor_liftoff_rejects_bad_input(kwargs, names):
    exc = raised(lambda: conveyor_liftoff(**kwargs))
    check_error(exc, *names, kind=maglev.InvalidParameterError)


def test_non_positive_definite_inertia_message_says_why():
    exc = raised(lambda: conveyor_liftoff(inertia=[[1, 0, 0], [0, -1, 0], [0, 0, 1]]))
    check_error(exc, "inertia", "positive definite")


def test_triangle_inequality_message_says_why():
    exc = raised(lambda: conveyor_liftoff(inertia=[1, 1, 5]))
    check_error(exc, "inertia")
    # The allowed range: each principal moment at most the sum of the other two.
    assert "sum of the other two" in str(exc) or "triangle" in str(exc), str(exc)


# ---- builder level ------------------------------------------------------------------------------
LAW = EmPmLaw()


def body(name: str = "car", parent: str | None = None, z: float = -3e-3) -> Body:
    return Body(name, 100.0, [10.0, 10.0, 10.0], joint=FreeJoint(parent=parent, position=(0, 0, z)))


def builder(*elements) -> ModelBuilder:
    return ModelBuilder().add(Rail("left", origin=(0.0, 0.4, 0.0)), *elements)


def test_valid_builder_model_builds():
    """The baseline the error cases below depart from does build."""
    model = builder(body(), Magnet("m1", "car", "left", (0.0, 0.4, 0.0), LAW)).build()
    assert model.magnet_names == ["m1"]
    assert model.body_names == ["car"]


BUILDER_CASES = {
    "magnet on unknown body": (
        lambda: builder(body(), Magnet("m1", "nobody", "left", (0.0, 0.4, 0.0), LAW)),
        ["magnets[m1]", "nobody"],
        maglev.ModelError,
    ),
    "magnet on unknown rail": (
        lambda: builder(body(), Magnet("m1", "car", "ghost_rail", (0.0, 0.4, 0.0), LAW)),
        ["magnets[m1]", "ghost_rail"],
        maglev.ModelError,
    ),
    "stop on unknown body": (
        lambda: builder(body(), GapStop("s1", "nobody", "left", (0.0, 0.4, 0.0), landing_gap=5e-3)),
        ["stops[s1]", "nobody"],
        maglev.ModelError,
    ),
    "joint parent does not exist": (
        lambda: builder(body(parent="ghost")),
        ["bodies[car]", "parent", "ghost"],
        maglev.ModelError,
    ),
    "parents form a cycle": (
        lambda: builder(body("a", parent="b"), body("b", parent="a")),
        ["parent", "cycle"],
        maglev.ModelError,
    ),
    "body is its own parent": (
        lambda: builder(body("a", parent="a")),
        ["bodies[a]", "parent"],
        maglev.ModelError,
    ),
    "duplicate body names": (
        lambda: builder(body("a"), body("a")),
        ["bodies[a]", "duplicate"],
        maglev.ModelError,
    ),
    "initial gap with c + c_pm <= 0": (
        # Body origin 3 mm above the rail face: gap −3 mm < −c_pm = −2.4 mm.
        lambda: builder(body(z=+3e-3), Magnet("m1", "car", "left", (0.0, 0.4, 0.0), LAW)),
        ["magnets[m1]", "gap"],
        maglev.InvalidParameterError,
    ),
    "magnet with zero segments": (
        lambda: builder(body(), Magnet("m1", "car", "left", (0.0, 0.4, 0.0), LAW, n_segments=0)),
        ["magnets[m1]", "n_segments"],
        maglev.InvalidParameterError,
    ),
}


@pytest.mark.parametrize(
    ("make", "names", "kind"), BUILDER_CASES.values(), ids=BUILDER_CASES.keys()
)
def test_builder_rejects_inconsistent_models(make, names, kind):
    b = make()
    exc = raised(b.build)
    check_error(exc, *names, kind=kind)
