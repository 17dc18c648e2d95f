"""Fuzz tests of the scenario keywords: ``maglev.scenarios.conveyor_liftoff``,
``conveyor_running`` and ``ConveyorDesign`` with mostly valid, sometimes edge, NaN/inf,
NumPy-scalar or wrong-typed keywords, each run in a forked child (see ``fuzz_harness``).

Runs are kept short (t_end ≤ 0.5 s, dt ≥ 0.2 ms, guideway ≤ 40 m); the cost of huge inputs
is the subject of ``test_fuzz_simulate.py``'s cost tests.
"""

from __future__ import annotations

import maglev
import numpy as np
from fuzz_harness import check, fuzz, run_isolated
from fuzz_strategies import fuzzed, fuzzed_vector, log_uniform, overrides, uniform, valid_only
from hypothesis import given
from hypothesis import strategies as st
from maglev.scenarios import ConveyorDesign, conveyor_liftoff, conveyor_running, liftoff_model

# --------------------------------------------------------------------------------------------
# strategies
# --------------------------------------------------------------------------------------------
METHODS = fuzzed(st.sampled_from(["rk4", "dopri5"]), junk=("RK4", "euler", "", None, 4))


def pair(lo, hi):
    """An increasing pair in [lo, hi], sometimes reversed, NaN, too short or a scalar."""
    good = st.tuples(uniform(lo, hi), uniform(lo, hi)).map(lambda p: tuple(sorted(p)))
    return st.one_of(
        good,
        good,
        good,
        good.map(lambda p: p[::-1]),
        st.sampled_from([(lo, float("nan")), (lo,), (lo, hi, hi), lo, "ab", None, (-1.0, lo)]),
    )


def law_description():
    """An EM-PM law as (class name, keywords), built in the child; or junk."""
    fields = {
        "k": fuzzed(log_uniform(1e-5, 1e-3)),
        "i_pm": fuzzed(uniform(0.0, 20.0)),
        "c_pm": fuzzed(uniform(0.0, 5e-3)),
        "pole_width": st.one_of(st.none(), fuzzed(uniform(0.01, 0.05))),
        "leakage_inductance": fuzzed(uniform(0.0, 0.05)),
    }
    return st.one_of(
        overrides(fields, max_keys=2).map(lambda kw: ("EmPmLaw", kw)),
        st.sampled_from([("str", "empm"), ("none", None)]),
    )


def inertia():
    return st.one_of(
        st.none(),
        st.tuples(uniform(1.0, 100.0), uniform(1.0, 100.0), uniform(1.0, 100.0)),
        st.just([[30.0, 0.0, 0.0], [0.0, 40.0, 0.0], [0.0, 0.0, 50.0]]),
        st.sampled_from(
            [
                [1.0, 1.0, 5.0],
                [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
                [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                [float("nan"), 1.0, 1.0],
                [1.0, 1.0],
                "box",
                7.0,
            ]
        ),
    )


DESIGN = {
    "mass": fuzzed(log_uniform(50.0, 2000.0), edges=(1e-3, 1e6)),
    "gap_nominal": fuzzed(uniform(2e-3, 4e-3), edges=(-2.4e-3, -3e-3, 1e-3, 5e-3)),
    "gap_landing": fuzzed(uniform(4.2e-3, 8e-3), edges=(3e-3, 0.1)),
    "gap_stuck": fuzzed(uniform(5e-4, 1.8e-3), edges=(3e-3,)),
    "n_segments": fuzzed(st.integers(1, 8), edges=(0, -1, 3.0, 2.5, 200)),
    "pole_length": fuzzed(uniform(0.05, 0.3)),
    "current_limit": fuzzed(uniform(1.0, 30.0)),
    "driver_cutoff": fuzzed(log_uniform(50.0, 3000.0)),
    "lqr_q": st.one_of(
        st.tuples(log_uniform(1e2, 1e8), log_uniform(1.0, 1e4)), fuzzed_vector(2, 0.0, 1e6)
    ),
    "lqr_r": fuzzed(log_uniform(1e-3, 10.0)),
    "force_law": fuzzed(st.sampled_from(["empm", "linear", "table"]), junk=("EMPM", "", None, 1)),
    "force_table": st.sampled_from(
        ["empm_conveyor", "ems_u_magnet", "no_such_table", "/nonexistent/t.npz", "", None, 1.0]
    ),
    "law": law_description(),
    "coil": fuzzed(st.sampled_from(["current", "voltage"]), junk=("Voltage", None, 0)),
    "coil_resistance": fuzzed(uniform(0.5, 10.0)),
    "supply_voltage": fuzzed(uniform(12.0, 400.0)),
    "lqr_q_voltage": st.one_of(
        st.tuples(log_uniform(1e2, 1e8), log_uniform(1.0, 1e4), log_uniform(1e-2, 1e2)),
        fuzzed_vector(3, 0.0, 1e6),
    ),
    "lqr_r_voltage": fuzzed(log_uniform(1e-4, 1.0)),
    "voltage_control": fuzzed(st.sampled_from(["state_feedback", "pd"]), junk=("PD", None)),
    "sample_period": st.one_of(st.none(), fuzzed(log_uniform(2e-4, 5e-3), edges=(1e-3,))),
    "sample_delay": fuzzed(st.booleans(), junk=(0, 1, "yes", None)),
    "sensor_noise": fuzzed(uniform(0.0, 1e-5)),
    "gap_quantum": fuzzed(uniform(0.0, 1e-5)),
    "noise_seed": fuzzed(st.integers(0, 2**32), edges=(-1, 2**64, 1.5)),
    "stop_stiffness": fuzzed(log_uniform(1e6, 1e8)),
    "stop_damping": fuzzed(uniform(0.0, 1e5)),
    "inertia": inertia(),
    "secondary_stiffness": st.one_of(st.none(), fuzzed(log_uniform(1e4, 1e6))),
    "secondary_damping_ratio": fuzzed(uniform(0.0, 1.0)),
    "magnet_mass": fuzzed(uniform(5.0, 60.0)),
    "magnet_size": fuzzed_vector(3, 0.01, 0.3),
    "guide_travel": fuzzed(uniform(1e-3, 5e-3)),
    "guide_stop_stiffness": fuzzed(log_uniform(1e6, 1e8)),
    "guide_stop_damping": fuzzed(uniform(0.0, 5e4)),
    "gap_sensor": fuzzed(st.sampled_from(["magnet", "car_body"]), junk=("body", None)),
}

# Settings that stay cheap: no tiny dt, no huge t_end (the cost tests cover those).
STEP = fuzzed(log_uniform(2e-4, 2e-3), edges=(0.0, -1e-3, 0.5, 1e300), generic=False)
RUN = {
    "dt": STEP,
    "output_rate": st.one_of(
        st.none(), fuzzed(st.sampled_from([100.0, 250.0, 500.0, 1000.0, 333.0]), generic=False)
    ),
    "method": METHODS,
    "rtol": fuzzed(log_uniform(1e-8, 1e-3), edges=(0.0, -1.0, 10.0), generic=False),
    "atol": fuzzed(log_uniform(1e-12, 1e-6), edges=(0.0, -1.0), generic=False),
}
LIFTOFF = {
    **RUN,
    "t_end": fuzzed(uniform(0.36, 0.5), edges=(0.0, -1.0, 0.1, 5e-324), generic=False),
    "t_up": pair(0.0, 0.2),
    "t_down": pair(0.2, 0.35),
}
LIFTOFF_BASE = {"t_up": (0.05, 0.15), "t_down": (0.25, 0.35), "t_end": 0.4}


@st.composite
def liftoff_keywords(draw):
    """Up to 2 run and 3 design keywords; a third of the examples valid in every field."""
    with valid_only(draw(st.integers(0, 2)) == 0):
        kw = draw(overrides(LIFTOFF, max_keys=2))
        kw.update(draw(overrides(DESIGN, max_keys=3)))
    if draw(st.integers(0, 19)) == 0:
        kw["masss"] = 1.0  # an unknown keyword
    return kw


def build(kw: dict) -> dict:
    """The keywords with described parts (``law``) built: run in the child."""
    kw = dict(kw)
    law = kw.get("law")
    if isinstance(law, tuple) and len(law) == 2:
        kind, value = law
        kw["law"] = maglev.EmPmLaw(**value) if kind == "EmPmLaw" else value
    return kw


def names(kw: dict) -> set[str]:
    out = set(kw)
    law = kw.get("law")
    if isinstance(law, tuple) and law[0] == "EmPmLaw":
        out |= set(law[1]) | {"law"}
    return out


def run_liftoff(kw):
    return conveyor_liftoff(**{**LIFTOFF_BASE, **build(kw)})


# --------------------------------------------------------------------------------------------
# tests
# --------------------------------------------------------------------------------------------
#: Settings a run always has (defaults if not given): a refusal may name them.
RUN_NAMES = {"dt", "t_end", "method", "output_rate", "rtol", "atol", "output_dt", "max_step"}


def liftoff_names(kw):
    return names(kw) | RUN_NAMES | {"t_up", "t_down"}


@fuzz(examples=70)
@given(kw=liftoff_keywords())
def test_conveyor_liftoff_keywords(kw):
    outcome = run_isolated(run_liftoff, kw, liftoff_names(kw))
    check(outcome, kw, f"conveyor_liftoff(**{{**{LIFTOFF_BASE!r}, **{kw!r}}})")


RUNNING = {
    **RUN,
    "speed": fuzzed(uniform(0.5, 20.0), edges=(0.0, -3.0, 1e-9)),
    "secondary_stiffness": DESIGN["secondary_stiffness"],
    "secondary_damping_ratio": DESIGN["secondary_damping_ratio"],
    "irregularity_seed": fuzzed(st.integers(0, 2**31), edges=(-1, 2**70, 1.5)),
    "length": st.one_of(st.none(), fuzzed(uniform(5.0, 40.0), edges=(0.0, 1.6, 1.7, -5.0))),
    "alignment": st.one_of(
        st.none(),
        st.tuples(uniform(20.0, 500.0), uniform(0.0, 10.0), uniform(1.0, 20.0)).map(
            lambda c: ("curve", c)
        ),
        st.sampled_from([("junk", "curve"), ("junk", 3.0)]),
    ),
    "guidance_stiffness": fuzzed(log_uniform(1e3, 1e6)),
    "guidance_damping_ratio": fuzzed(uniform(0.0, 2.0)),
    "psd": st.one_of(
        st.none(),
        st.tuples(log_uniform(1e-9, 1e-6), uniform(1.0, 3.0)).map(lambda p: ("PowerLawPsd", p)),
        st.tuples(log_uniform(1e-9, 1e-6), log_uniform(0.1, 5.0)).map(lambda p: ("CornerPsd", p)),
        st.sampled_from([("junk", "white"), ("junk", 1e-8)]),
    ),
    "versine_bound": fuzzed(log_uniform(1e-4, 1e-2)),
    "chord": fuzzed(uniform(0.2, 3.0), edges=(50.0,)),
    "irregular": fuzzed(st.booleans(), junk=(0, None, "no")),
}
RUNNING_BASE = {"t_end": 0.3, "length": 8.0}
RUNNING_DESIGN = {
    k: DESIGN[k]
    for k in ("mass", "gap_nominal", "coil", "sample_period", "n_segments", "gap_sensor", "law")
}


def build_running(kw: dict) -> dict:
    kw = build(kw)
    alignment = kw.get("alignment")
    if isinstance(alignment, tuple):
        kind, value = alignment
        kw["alignment"] = maglev.guideway.curve(*value) if kind == "curve" else value
        if kind == "curve":
            kw.setdefault("length", None)
    psd = kw.get("psd")
    if isinstance(psd, tuple):
        kind, value = psd
        kw["psd"] = getattr(maglev.guideway, kind)(*value) if kind != "junk" else value
    return kw


@st.composite
def running_keywords(draw):
    """Up to 3 running and 1 design keyword; a third of the examples valid in every field."""
    with valid_only(draw(st.integers(0, 2)) == 0):
        kw = draw(overrides(RUNNING, max_keys=3))
        kw.update(draw(overrides(RUNNING_DESIGN, max_keys=1)))
        if draw(st.booleans()):
            t_end = fuzzed(uniform(0.05, 0.5), edges=(0.0, -1.0, 100.0), generic=False)
            kw["t_end"] = draw(t_end)
    return kw


def run_running(kw):
    built = build_running(kw)
    if built.get("alignment") is not None and "length" not in kw:
        built["length"] = None
    return conveyor_running(**{**RUNNING_BASE, **built})


def running_names(kw):
    return names(kw) | RUN_NAMES | {"length", "psd", "A", "n"}


@fuzz(examples=40)
@given(kw=running_keywords())
def test_conveyor_running_keywords(kw):
    outcome = run_isolated(run_running, kw, running_names(kw))
    check(outcome, kw, f"conveyor_running(**{{**{RUNNING_BASE!r}, **{kw!r}}})")


def design_properties(kw):
    """A ConveyorDesign, its derived quantities and its compiled lift-off model."""
    design = ConveyorDesign(**build(kw))
    out = {
        "car_mass": design.car_mass,
        "equilibrium_current": design.equilibrium_current,
        "equilibrium_command": design.equilibrium_command,
        "resting_height": design.resting_height(),
        "gains": design.gains.__dict__ if hasattr(design.gains, "__dict__") else design.gains,
    }
    if design.coil == "voltage":
        out["voltage_gains"] = design.voltage_gains
    model, _, _ = liftoff_model(design, t_up=(0.05, 0.15), t_down=(0.25, 0.35), t_end=0.4)
    y = model.initial_state()
    out["derivative"] = np.asarray(model.derivative(0.2, y))
    out["levitated_state"] = design.levitated_state(model)
    return out


@st.composite
def design_keywords(draw):
    """1 to 4 design fields; a third of the examples valid in every field."""
    with valid_only(draw(st.integers(0, 2)) == 0):
        return draw(overrides(DESIGN, max_keys=4, min_keys=1))


def design_names(kw):
    return names(kw) | {"gaps"}


@fuzz(examples=70)
@given(kw=design_keywords())
def test_conveyor_design_fields(kw):
    outcome = run_isolated(design_properties, kw, design_names(kw))
    check(outcome, kw, f"ConveyorDesign(**{kw!r})")


#: Test name → (callable, names of an example), for ``fuzz_repro.py``.
REPRO = {
    "test_conveyor_liftoff_keywords": (run_liftoff, liftoff_names),
    "test_conveyor_running_keywords": (run_running, running_names),
    "test_conveyor_design_fields": (design_properties, design_names),
}
