"""Fuzz tests of ``maglev.simulate``: the integration settings (dt, t_end, output_rate,
method, rtol, atol, max_step, y0) on two compiled models — the conveyor lift-off and a
sprung block — each run in a forked child (see ``fuzz_harness``); and the cost tests, where
the point is that the library bounds the cost of a run itself (a huge ``t_end``, a
subnormal ``dt``, a huge guideway or profile): it must refuse or finish, and a run that does
neither is a hang (or an abort on allocation) and fails.
"""

from __future__ import annotations

import maglev
import numpy as np
from fuzz_harness import check, fuzz, run_isolated
from fuzz_strategies import fuzzed, log_uniform, overrides, uniform
from hypothesis import given
from hypothesis import strategies as st
from maglev import Body, Marker, ModelBuilder, Spring
from maglev.scenarios import liftoff_model

COST_TIMEOUT = 10.0
"""Seconds a cost example may take [s]: a cheap refusal takes milliseconds, and the largest
legitimate run of this file well under a second."""


def _block() -> maglev.Model:
    b = ModelBuilder()
    b.add(
        Body("block", 2.0, (0.1, 0.1, 0.1)),
        Marker("top", body="block"),
        Marker("ceiling", position=(0.0, 0.0, 1.0)),
        Spring("hanger", "top", "ceiling", stiffness=2e3, free_length=0.9, damping=5.0),
    )
    return b.build()


MODELS = {
    "liftoff": liftoff_model(t_up=(0.05, 0.15), t_down=(0.25, 0.35), t_end=0.4)[0],
    "block": _block(),
}


def y0_strategy():
    """Initial states: None, the model's own (perturbed), or wrong ones."""
    return st.one_of(
        st.none(),
        st.tuples(st.just("own"), uniform(-1e-3, 1e-3)),
        st.sampled_from(
            [
                ("own", float("nan")),
                ("own", float("inf")),
                ("own", 1e300),
                ("short", 0.0),
                ("long", 0.0),
                ("2d", 0.0),
                ("list", 0.0),
                ("junk", "zeros"),
                ("junk", None),
                ("ints", 0.0),
            ]
        ),
    )


def make_y0(model, desc):
    if desc is None:
        return None
    kind, value = desc
    y = model.initial_state()
    if kind == "own":
        return y + value
    if kind == "short":
        return y[:-1]
    if kind == "long":
        return np.append(y, 0.0)
    if kind == "2d":
        return y[None, :]
    if kind == "list":
        return list(y)
    if kind == "ints":
        return np.zeros(y.size, dtype=np.int64)
    return value


SETTINGS = {
    "dt": fuzzed(log_uniform(1e-4, 5e-3), edges=(0.0, -1e-3, 0.5, 10.0, 1e300), generic=False),
    "t_end": fuzzed(uniform(0.01, 0.5), edges=(0.0, -1.0, 5e-324, 1e-9), generic=False),
    "output_rate": st.one_of(
        st.none(),
        fuzzed(
            st.sampled_from([10.0, 100.0, 500.0, 1000.0, 2000.0, 333.0]),
            edges=(0.0, -1.0, 1e-300),
            generic=False,
        ),
    ),
    "method": fuzzed(st.sampled_from(["rk4", "dopri5"]), junk=("RK4", "euler", "", None, 4)),
    "rtol": fuzzed(log_uniform(1e-10, 1e-2), edges=(0.0, -1.0, 1.0, 10.0), generic=False),
    "atol": fuzzed(log_uniform(1e-14, 1e-4), edges=(0.0, -1.0), generic=False),
    "max_step": fuzzed(log_uniform(1e-4, 0.1), edges=(0.0, -1.0, 1e300), generic=False),
    "y0": y0_strategy(),
}
BASE = {"t_end": 0.3}


def run_simulate(example):
    which, kw = example
    model = MODELS[which]
    kw = dict(kw)
    if "y0" in kw:
        kw["y0"] = make_y0(model, kw["y0"])
    return maglev.simulate(model, **{**BASE, **kw})


def simulate_names(example):
    return set(example[1]) | {"t_end", "output_dt"}


@fuzz(examples=70)
@given(which=st.sampled_from(sorted(MODELS)), kw=overrides(SETTINGS, max_keys=3))
def test_simulate_settings(which, kw):
    outcome = run_isolated(run_simulate, (which, kw), simulate_names((which, kw)))
    check(outcome, (which, kw), f"simulate(MODELS[{which!r}], **{{**{BASE!r}, **{kw!r}}})")


# --------------------------------------------------------------------------------------------
# cost: the library must bound it
# --------------------------------------------------------------------------------------------
@st.composite
def costly_example(draw):
    kind = draw(st.sampled_from(["simulate", "liftoff", "synthesise", "running", "segments"]))
    if kind == "simulate":
        kw = {
            "t_end": draw(st.sampled_from([1e3, 1e6, 1e12, 1e300, 0.5])),
            "dt": draw(st.sampled_from([1e-3, 1e-6, 1e-9, 1e-300, 5e-324])),
            "method": draw(st.sampled_from(["rk4", "dopri5"])),
        }
        if draw(st.booleans()):
            kw["output_rate"] = draw(st.sampled_from([1.0, 1e3, 1e9]))
        if kw["method"] == "dopri5" and draw(st.booleans()):
            kw["max_step"] = draw(st.sampled_from([1e-9, 1e-300]))
        return kind, (draw(st.sampled_from(sorted(MODELS))), kw)
    if kind == "liftoff":
        return kind, {
            "t_end": draw(st.sampled_from([1e4, 1e9])),
            "t_down": (0.25, 0.35),
            "t_up": (0.05, 0.15),
            "dt": draw(st.sampled_from([1e-3, 1e-7])),
        }
    if kind == "synthesise":
        return kind, {
            "length": draw(st.sampled_from([1e6, 1e9, 1e300])),
            "spacing": draw(st.sampled_from([0.01, 1e-9, 5e-324])),
            "band": (0.6, 6.0),
            "n_components": draw(st.sampled_from([None, 10**9])),
            "seed": 0,
        }
    if kind == "running":
        return kind, {"length": draw(st.sampled_from([1e5, 1e9, 1e300])), "t_end": 0.1}
    return kind, {"n_segments": draw(st.sampled_from([10**5, 10**7, 10**12])), "t_end": 0.1}


def run_costly(example):
    kind, kw = example
    if kind == "simulate":
        return run_simulate(kw)
    if kind == "liftoff":
        return maglev.scenarios.conveyor_liftoff(**kw)
    if kind == "synthesise":
        return gw_synthesise(**kw)
    if kind == "running":
        return maglev.scenarios.conveyor_running(**kw)
    return maglev.scenarios.conveyor_liftoff(t_up=(0.02, 0.05), t_down=(0.06, 0.08), **kw)


def gw_synthesise(**kw):
    return maglev.guideway.synthesise(maglev.guideway.PowerLawPsd(), **kw)


def cost_names(example) -> set[str]:
    kind, kw = example
    if kind == "simulate":
        kw = kw[1]
    return set(kw) | {"t_end", "dt", "length", "spacing", "n_components", "n_segments", "steps"}


@fuzz(examples=12, long_examples=30)
@given(example=costly_example())
def test_the_library_bounds_the_cost_of_a_run(example):
    outcome = run_isolated(run_costly, example, cost_names(example), timeout=COST_TIMEOUT)
    check(outcome, example, f"run_costly({example!r})  # tests/fuzz/test_fuzz_simulate.py")


#: Test name → (callable, names of an example), for ``fuzz_repro.py``.
REPRO = {
    "test_simulate_settings": (run_simulate, simulate_names),
    "test_the_library_bounds_the_cost_of_a_run": (run_costly, cost_names),
}
