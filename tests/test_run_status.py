"""Run status, core diagnostics and run warnings (issue #9 item 1, with the divergence bounds
of item 3): each case of the issue reproduced through ``maglev.simulate``, the scenarios and
the CLI, with the status and the warnings it must give; plus cases found by a seeded random
search over the conveyor design and the step (see ``FUZZ_CASES``)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import warnings

import maglev
import numpy as np
import pytest
from maglev import cli
from maglev import warnings as mw
from maglev.result import RunStatus
from maglev.scenarios import ConveyorDesign, conveyor_liftoff, liftoff_model
from maglev.scenarios.conveyor import GRAVITY
from run_checks import run_and_check

#: The core's divergence bounds (src/simulate/diagnostics.rs): a magnet's sensor gap beyond
#: 1 m [m], a coil current beyond 10x what its driver delivers, a body speed beyond 1e3 m/s.
GAP_BOUND = 1.0
CURRENT_BOUND_FACTOR = 10.0
SPEED_BOUND = 1.0e3

MAGNETS = ["front_left", "front_right", "rear_left", "rear_right"]
STOPS = [f"{name}_stop" for name in MAGNETS]


@pytest.fixture(scope="module")
def liftoff():
    """The default lift-off model (280 kg, control on over 1–8 s, t_end = 10 s)."""
    return liftoff_model()[0]


@pytest.fixture(scope="module")
def bound(liftoff):
    """RK4's stability bound [s] of the default lift-off (about 2.4 ms)."""
    return liftoff.rk4_step_bound(liftoff.initial_state(), 10.0)[0]


def _means_window(summary: str) -> tuple[float, float] | None:
    """The window the summary's means cover [s], or None when it gives no means."""
    header = summary.splitlines()[2]
    if "no means" in header or header in ("no magnets", "no samples"):
        return None
    found = re.search(r"means over (\S+)–(\S+) s", header)
    assert found, header
    return float(found.group(1)), float(found.group(2))


def _check_summary(result) -> str:
    """The summary starts with the status and never averages over a window not reached."""
    text = result.summary()
    assert text.splitlines()[0] == f"status: {result.status}"
    window = _means_window(text)
    if window is not None:
        w0, w1 = window
        assert w0 < w1, text  # never "means over 0.003–0.003 s"
        assert w1 <= float(result.t[-1]) * (1 + 1e-3), text
    return text


def _lift_off(**kw):
    return run_and_check(conveyor_liftoff, **kw)


# ---- a completed run ---------------------------------------------------------------------
def test_a_completed_run_says_so_and_warns_of_nothing():
    r = _lift_off()
    assert isinstance(r.status, RunStatus)
    assert r.status.completed and r.status.kind == "completed"
    assert r.status.time == pytest.approx(10.0, rel=1e-12)
    assert (r.status.element, r.status.message) == ("", "")
    assert r.warnings == [] and r.caught == set()
    text = _check_summary(r)
    assert text.splitlines()[0] == "status: completed at t = 10 s"
    assert _means_window(text) == (3.0, 7.0)


def test_diagnostics_have_one_entry_per_magnet_and_per_stop_in_si_units(liftoff, bound):
    r = run_and_check(maglev.simulate, liftoff, t_end=10.0, dt=1e-3)
    d = r.diagnostics
    assert r.magnet_names == MAGNETS and r.stop_names == STOPS
    for key in ("control_on_time", "saturated_time", "longest_saturation", "landed_time"):
        assert d[key].shape == (4,) and d[key].dtype == float, key
    assert d["never_lifted"].shape == (4,) and d["never_lifted"].dtype == bool
    for key in ("max_penetration", "stop_travel"):
        assert d[key].shape == (4,) and d[key].dtype == float, key
    assert d["contact_changes"].shape == (4,)
    assert np.issubdtype(d["contact_changes"].dtype, np.integer)
    # Seconds: control is on from t_up[0] = 1 s to t_down[1] = 8 s.
    np.testing.assert_allclose(d["control_on_time"], 7.0, rtol=1e-9)
    np.testing.assert_array_equal(d["saturated_time"], 0.0)
    assert np.all((d["landed_time"] > 0.0) & (d["landed_time"] < 1.0))  # the ramp starts on it
    assert not d["never_lifted"].any()
    # Metres: the free travel is landing gap − stuck gap = 5 mm − 1 mm.
    np.testing.assert_allclose(d["stop_travel"], 0.004, rtol=1e-12)
    assert np.all((d["max_penetration"] > 0.0) & (d["max_penetration"] < 1e-4))
    np.testing.assert_array_equal(d["contact_changes"], 2)  # lift-off and touchdown
    assert d["events_dropped"] == 0
    # 1/s and s: the fastest linear mode and RK4's bound for it, as the step check saw them.
    assert d["stable_step"] == pytest.approx(bound, rel=1e-12)
    assert d["fastest_rate"] == pytest.approx(2.7853 / bound, rel=1e-3)  # a real mode
    assert 0.0 <= d["fastest_rate_time"] <= 10.0


def test_warnings_are_kept_in_the_result_in_the_order_issued():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", mw.MaglevWarning)
        r = conveyor_liftoff(mass=1e6)
    assert [str(w.message) for w in caught] == r.warnings
    assert len(r.warnings) == 12


def test_the_warnings_form_one_tree_and_can_be_silenced_or_raised():
    categories = [
        mw.IncompleteRunWarning,
        mw.SaturationWarning,
        mw.StopPenetrationWarning,
        mw.NoLiftoffWarning,
        mw.StepSizeWarning,
        mw.EventChatterWarning,
        mw.IgnoredParameterWarning,
    ]
    assert maglev.MaglevWarning is mw.MaglevWarning
    assert issubclass(mw.MaglevWarning, UserWarning)
    assert all(issubclass(c, mw.MaglevWarning) for c in categories)
    with warnings.catch_warnings():  # pytest turns warnings into errors: silenced, none is
        warnings.simplefilter("ignore", maglev.MaglevWarning)
        r = conveyor_liftoff(mass=1e6)
    assert len(r.warnings) == 12  # still kept in the result
    with warnings.catch_warnings():
        warnings.simplefilter("error", maglev.MaglevWarning)
        with pytest.raises(mw.SaturationWarning, match="front_left"):
            conveyor_liftoff(mass=1e6)


# ---- --dt 0.5 and --dt 0.004: refused up front, and what happens without the check -------
@pytest.mark.parametrize("dt", ["0.5", "0.004"])
def test_the_cli_refuses_a_step_beyond_rk4s_bound(dt, capsys):
    assert cli.main(["liftoff", "--dt", dt]) == cli.EXIT_USAGE
    err = capsys.readouterr().err
    assert f"dt = {dt}: must be <= 2.397e-3 s" in err and "--dt" in err


def test_simulate_refuses_a_step_beyond_rk4s_bound(liftoff, bound):
    with pytest.raises(maglev.InvalidParameterError, match=r"^dt = 0.004: must be <= 2.397e-3 s"):
        maglev.simulate(liftoff, t_end=10.0, dt=0.004)
    assert bound == pytest.approx(2.397e-3, rel=1e-3)


def test_a_diverging_run_stops_as_unstable_when_the_gap_leaves_its_bound(liftoff):
    r = run_and_check(maglev.simulate, liftoff, t_end=10.0, dt=0.5, check_step=False)
    assert r.status.kind == "unstable" and not r.status.completed
    # The state that crossed the bound is not kept: the samples end before it.
    assert r.status.time == 1.5 and r.t[-1] == 1.0
    assert r.status.element == "front_left"
    assert "beyond any rail's reach (|gap| <= 1 m)" in r.status.message
    assert r.events[-1] == maglev.Event(1.5, "unstable", "front_left")
    assert mw.IncompleteRunWarning in r.caught
    assert r.warnings[0].startswith("the run stopped before t_end = 10 s: STOPPED EARLY")
    # Up to the step that crossed a bound, the state was within all of them.
    before = r.t < r.status.time
    assert np.all(np.abs(r.gap[before]) <= GAP_BOUND)
    assert np.all(np.abs(r.current[before]) <= CURRENT_BOUND_FACTOR * 10.0)
    _check_summary(r)


def test_a_diverged_state_is_never_reported_as_a_result(liftoff):
    r = run_and_check(maglev.simulate, liftoff, t_end=10.0, dt=0.5, check_step=False)
    assert r.status.kind == "unstable"
    assert np.abs(r.current).max() <= CURRENT_BOUND_FACTOR * 10.0
    assert np.abs(r.gap).max() <= GAP_BOUND
    assert "1601665833" not in r.summary()


def test_a_diverging_run_in_a_fresh_process_reports_its_status():
    code = (
        "import json, warnings\n"
        "import maglev\n"
        "from maglev.scenarios import liftoff_model\n"
        "warnings.simplefilter('ignore')\n"
        "r = maglev.simulate(liftoff_model()[0], t_end=10.0, dt=0.5, check_step=False)\n"
        "s = r.status\n"
        "print(json.dumps([s.kind, s.time, s.element, s.message, r.t.size]))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert out.returncode == 0, out.stderr
    assert "PanicException" not in out.stderr
    kind, time, element, message, n = json.loads(out.stdout)
    assert (kind, time, element, n) == ("unstable", 1.5, "front_left", 3)
    assert "|gap| <= 1 m" in message


@pytest.mark.parametrize("dt", [0.004, 0.0045, 0.005])
def test_a_step_past_the_bound_makes_the_contacts_chatter(liftoff, dt):
    r = run_and_check(
        maglev.simulate, liftoff, t_end=10.0, dt=dt, output_rate=1 / dt, check_step=False
    )
    assert r.status.completed
    assert mw.EventChatterWarning in r.caught
    changes = r.diagnostics["contact_changes"]
    assert np.all(changes > mw.CHATTER_CHANGES)
    assert len(r.events) == changes.sum() > 100  # 136 at 4 ms (the issue counted 140)
    chatter = [w for w in r.warnings if "changed contact" in w]
    assert len(chatter) == 4 and all(s in " ".join(chatter) for s in STOPS)


@pytest.mark.parametrize("fraction", [0.99, 1.04])
def test_just_inside_or_outside_the_bound_the_contacts_do_not_chatter(liftoff, bound, fraction):
    dt = fraction * bound
    r = run_and_check(
        maglev.simulate, liftoff, t_end=10.0, dt=dt, output_rate=1 / dt, check_step=False
    )
    assert r.status.completed
    assert mw.EventChatterWarning not in r.caught
    np.testing.assert_array_equal(r.diagnostics["contact_changes"], 2)


def test_a_step_past_the_bound_warns_also_when_not_refused(liftoff):
    r = run_and_check(maglev.simulate, liftoff, t_end=10.0, dt=0.004, check_step=False)
    assert mw.StepSizeWarning in r.caught


def test_a_step_close_to_the_bound_warns(liftoff, bound):
    dt = 0.9 * bound
    r = run_and_check(maglev.simulate, liftoff, t_end=10.0, dt=dt)
    assert r.status.completed
    assert r.caught == {mw.StepSizeWarning}
    (text,) = r.warnings
    assert text.startswith(f"dt = {dt:g} s is more than 0.8 of RK4's stability bound")
    assert f"use dt <= {0.8 * bound:.3g} s" in text


def test_a_step_well_inside_the_bound_does_not_warn(liftoff, bound):
    r = run_and_check(maglev.simulate, liftoff, t_end=10.0, dt=0.75 * bound)
    assert r.status.completed and r.caught == set()


# ---- --mass 1e6: never lifts off, the stops are pressed in -------------------------------
def _stop_sink(design: ConveyorDesign) -> float:
    """How far [m] each of the four landing stops sinks under the conveyor at 0 A, from
    k δ = m g / 4 − F(0 A, c_landing + δ): the closed form m g / (4 k) less the magnet's
    pull (a fixed point; the pull is a few newtons against 2.5 MN)."""
    weight = design.mass * GRAVITY / 4.0
    law = design.magnet_law()
    sink = weight / design.stop_stiffness
    for _ in range(5):
        sink = (weight - law.force(0.0, design.gap_landing + sink)) / design.stop_stiffness
    return sink


def test_a_body_too_heavy_to_lift_warns_of_saturation_no_liftoff_and_penetration():
    r = _lift_off(mass=1e6)
    assert r.status.completed
    assert r.caught == {mw.SaturationWarning, mw.NoLiftoffWarning, mw.StopPenetrationWarning}
    d = r.diagnostics
    np.testing.assert_allclose(d["saturated_time"], 7.0, rtol=1e-9)
    np.testing.assert_allclose(d["longest_saturation"], 7.0, rtol=1e-9)
    assert d["never_lifted"].all()
    np.testing.assert_allclose(d["landed_time"], d["control_on_time"], rtol=1e-12)
    sink = _stop_sink(ConveyorDesign(mass=1e6))
    assert sink == pytest.approx(1e6 * GRAVITY / 4e7, rel=1e-6)  # 245.17 mm
    np.testing.assert_allclose(d["max_penetration"], sink, atol=1e-6)
    np.testing.assert_allclose(r.gap[-1], 0.005 + sink, atol=1e-6)
    np.testing.assert_array_equal(d["contact_changes"], 0)
    assert r.events == []
    for name in MAGNETS:
        assert sum(w.startswith(f"magnet {name}:") for w in r.warnings) == 1  # saturation
        assert f"magnet {name} never lifted off" in " ".join(r.warnings)
    for stop in STOPS:
        assert f"stop {stop} was pressed in by 245.2 mm" in " ".join(r.warnings)
    text = _check_summary(r)
    assert "warnings (12):" in text and text.endswith("events: none")


def test_the_cli_exits_0_on_a_completed_run_with_warnings_and_lists_them_once(capsys):
    assert cli.main(["liftoff", "--mass", "1e6"]) == 0  # documented: 0 success, 3 incomplete
    out, err = capsys.readouterr()
    assert out.startswith("status: completed at t = 10 s\n")
    assert "warnings (12):" in out and "pressed in by 245.2 mm" in out
    assert "Warning" not in err  # the summary lists them: not repeated on stderr
    assert cli.main(["liftoff", "--mass", "1e6", "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("maglev liftoff: warning: NoLiftoffWarning: magnet") == 4


# ---- --mass 1: stops within milliseconds; the summary gives no means ---------------------
def test_a_body_too_light_for_its_stops_stops_early_and_the_summary_gives_no_means():
    r = _lift_off(mass=1)
    assert r.status.kind in ("unstable", "collision"), r.status
    assert r.status.time < 0.01 and r.t[-1] <= r.status.time
    assert r.status.element in [*MAGNETS, "conveyor"]
    assert mw.IncompleteRunWarning in r.caught
    text = _check_summary(r)
    assert _means_window(text) is None
    assert "no means: the run ended at 0.002 s, before the window 3–7 s" in text
    assert "means over 0.00" not in text


def test_the_cli_exits_3_on_a_run_that_did_not_complete(capsys):
    assert cli.main(["liftoff", "--mass", "1"]) == cli.EXIT_INCOMPLETE == 3
    out, err = capsys.readouterr()
    assert out.startswith("status: STOPPED EARLY at t = 0.0025 s")
    assert "maglev liftoff: the run did not complete: unstable at t = 0.0025 s" in err


def test_the_cli_process_exits_non_zero_on_a_run_that_did_not_complete():
    out = subprocess.run(
        [sys.executable, "-m", "maglev.cli", "liftoff", "--mass", "1", "--json"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert out.returncode == 3, out.stderr
    record = json.loads(out.stdout)
    assert record["completed"] is False and record["status"]["kind"] == "unstable"
    assert record["status"]["time_s"] == pytest.approx(0.0025)


def test_a_body_too_light_for_its_stops_runs_with_a_small_enough_step():
    r = _lift_off(mass=1, dt=1e-5)
    assert r.status.kind in ("completed", "collision"), r.status
    assert r.events[0].kind == "rail_contact"  # the magnets pull it up to the rail at once
    assert r.events[0].time == pytest.approx(2.09e-3, rel=0.01)
    if r.status.completed:
        assert _means_window(_check_summary(r)) == (3.0, 7.0)


# ---- a free body on a default stop -------------------------------------------------------
def _body_on_stop(z: float, *, magnet: bool = False, stuck_gap: float | None = None):
    """A 1 kg block on a default GapStop (1e7 N/m, 5e4 N·s/m, landing gap 5 mm) under a rail
    at z = 0 (gap = −z), its origin at height ``z`` [m]; with ``magnet`` an uncontrolled
    EM-PM magnet at the stop."""
    b = maglev.ModelBuilder()
    b.add(
        maglev.Rail("rail"),
        maglev.Body("block", 1.0, (0.01, 0.01, 0.01), joint=maglev.FreeJoint(position=(0, 0, z))),
        maglev.GapStop("skid", "block", "rail", (0, 0, 0), landing_gap=0.005, stuck_gap=stuck_gap),
    )
    if magnet:
        b.add(maglev.Magnet("magnet", "block", "rail", (0, 0, 0), ConveyorDesign().magnet_law()))
    return b.build()


@pytest.mark.parametrize("z", [-0.005, -0.004], ids=["on_the_skid", "dropped_1mm"])
def test_a_free_body_thrown_off_its_stop_is_not_a_completed_run(z):
    model = _body_on_stop(z)
    try:
        r = run_and_check(maglev.simulate, model, t_end=10.0, dt=1e-3)
    except maglev.InvalidParameterError as exc:  # refusing the step is an answer too
        assert str(exc).startswith("dt = 0.001: must be <=")
        return
    assert r.status.kind == "unstable", (r.status, r.position[-1])
    before = r.t < r.status.time
    assert np.all(np.abs(r.position[before, 2]) <= GAP_BOUND + 0.005)


def test_a_free_body_under_a_stuck_stop_stops_as_unstable_at_the_speed_bound():
    r = run_and_check(maglev.simulate, _body_on_stop(-0.005, stuck_gap=0.001), t_end=10.0)
    # It leaves through the stop's gap bound (|gap| <= 1 m) or the speed bound.
    assert r.status.kind == "unstable" and r.status.element in ("block", "skid")
    assert "(<= 1000 m/s" in r.status.message or "(|gap| <= 1 m)" in r.status.message
    assert r.status.time < 0.1
    assert np.all(np.linalg.norm(r.velocity[r.t < r.status.time], axis=1) <= SPEED_BOUND)


def test_a_body_under_an_uncontrolled_magnet_is_pulled_to_the_rail():
    r = run_and_check(maglev.simulate, _body_on_stop(-0.005, magnet=True), t_end=10.0)
    assert r.status.kind == "collision" and r.status.element == "magnet"
    assert r.status.time < 0.01
    assert "a pole-face segment reached the rail" in r.status.message
    assert r.caught == {mw.IncompleteRunWarning}


# ---- other ways to stop ------------------------------------------------------------------
def test_a_non_finite_state_stops_as_unstable():
    b = maglev.ModelBuilder()
    try:
        b.add(
            maglev.Body("speck", 1e-300, (1e-300, 1e-300, 1e-300)),
            maglev.Marker("top", body="speck"),
            maglev.Marker("ceiling", position=(0.0, 0.0, 1.0)),
            maglev.Spring("hanger", "top", "ceiling", stiffness=1e12, free_length=0.9),
        )
        model = b.build()
    except maglev.InvalidParameterError as exc:
        pytest.skip(f"a NaN-producing model is not reachable any more: {exc}")
    r = run_and_check(maglev.simulate, model, t_end=1.0, dt=1e-3, check_step=False)
    assert r.status == RunStatus(
        "unstable", 1e-3, "integrator", "the state became non-finite (speck.x = NaN)"
    )
    assert r.events == [maglev.Event(1e-3, "unstable", "integrator")]
    _check_summary(r)


def test_dopri5_at_its_step_limit_stops_early_and_says_so(liftoff):
    r = run_and_check(
        maglev.simulate, liftoff, t_end=10.0, method="dopri5", max_step=1.0, max_steps=100
    )
    assert r.status.kind == "step_limit" and r.status.element == "integrator"
    assert r.n_steps == 100 and 0.0 < r.status.time == r.t[-1] < 10.0
    assert r.status.message.startswith("max_steps = 100 steps taken before t_end")
    assert r.caught == {mw.IncompleteRunWarning}
    assert _check_summary(r).startswith("status: STOPPED EARLY at t = ")


def test_a_run_ending_inside_the_summary_window_averages_only_the_part_reached():
    r = run_and_check(
        maglev.simulate,
        liftoff_model()[0],
        t_end=10.0,
        method="dopri5",
        max_steps=1000,
        meta={"summary_window": (3.0, 7.0)},
    )
    assert r.status.kind == "step_limit" and 3.0 < r.status.time < 7.0
    text = _check_summary(r)
    w0, w1 = _means_window(text)
    assert w0 == 3.0 and w1 == pytest.approx(r.status.time, rel=1e-3)
    assert "only: the run ended inside the window 3–7 s" in text


def test_events_past_the_cap_are_counted_and_warned_about():
    """A block hung from an undamped spring swings across a soft stop's landing gap ten
    times a second for 1100 s: 11207 contact changes, of which 10000 events are kept."""
    z_eq = 1.0 - (0.9 + 2.0 * GRAVITY / 2e3)
    b = maglev.ModelBuilder(gravity=(0.0, 0.0, -GRAVITY))
    b.add(
        maglev.Rail("rail", origin=(0.0, 0.0, 0.2)),
        maglev.Body(
            "block", 2.0, (0.1, 0.1, 0.1), joint=maglev.FreeJoint(position=(0, 0, z_eq + 0.01))
        ),
        maglev.Marker("top", body="block"),
        maglev.Marker("ceiling", position=(0.0, 0.0, 1.0)),
        maglev.Spring("hanger", "top", "ceiling", stiffness=2e3, free_length=0.9, damping=0.0),
        maglev.GapStop(
            "skid", "block", "rail", (0, 0, 0), landing_gap=0.2 - z_eq, stiffness=100.0, damping=0.0
        ),
    )
    r = run_and_check(maglev.simulate, b.build(), t_end=1100.0, dt=2e-3, output_rate=10.0)
    assert r.status.completed
    d = r.diagnostics
    assert len(r.events) == 10_000
    assert d["events_dropped"] == d["contact_changes"][0] - 10_000 > 0
    assert r.caught == {mw.EventChatterWarning}
    assert f"{d['events_dropped']} events were not kept (a run keeps at most 10000)" in r.warnings
    assert "… and 9990 more" in r.summary()


def test_a_force_table_left_at_the_start_is_an_event_with_the_axis_named():
    """Landing at 20 mm, past the table's 8 mm: each lookup is clamped at t = 0 (and again
    after the landing), an event per magnet and axis each time it leaves the table."""
    r = _lift_off(force_law="table", force_table="empm_conveyor", gap_landing=0.02)
    clamped = [e for e in r.events if e.kind == "table_range"]
    assert [(e.time, e.element) for e in clamped[:4]] == [(0.0, f"{m}.gap") for m in MAGNETS]
    assert {e.element for e in clamped} == {f"{m}.gap" for m in MAGNETS}


# ---- found by a seeded random search (design overrides x step, check_step=False) ----------
FUZZ_CASES = [
    # (design overrides, dt [s], the bound that fires, its time [s])
    ({"mass": 9570.0, "stop_damping": 141.0, "current_limit": 17.9}, 0.00623, "current", 0.13706),
    ({"mass": 36200.0}, 0.0229, "current", 0.1145),
    ({"mass": 5.8, "stop_stiffness": 13700.0}, 0.00911, "gap", 0.01822),
    ({"current_limit": 11.8}, 0.0298, "gap", 0.149),
    ({"mass": 250.0, "stop_damping": 138.0}, 0.0142, "gap", 0.1278),
]


@pytest.mark.parametrize(("design", "dt", "which", "when"), FUZZ_CASES)
def test_fuzz_found_divergences_stop_at_the_bound_they_cross(design, dt, which, when):
    conveyor = ConveyorDesign(**design)
    model = liftoff_model(conveyor, t_up=(0.1, 0.2), t_down=(0.6, 0.7), t_end=1.0)[0]
    r = run_and_check(
        maglev.simulate, model, t_end=1.0, dt=dt, output_rate=1 / dt, check_step=False
    )
    assert r.status.kind == "unstable" and r.status.element in MAGNETS
    assert r.status.time == pytest.approx(when, abs=dt / 2) and r.t[-1] < r.status.time
    limit = CURRENT_BOUND_FACTOR * conveyor.current_limit
    if which == "current":
        found = re.search(r"\(\|current\| <= (\S+) A\)", r.status.message)
        assert found and float(found.group(1)) == pytest.approx(limit), r.status.message
    else:
        assert "(|gap| <= 1 m)" in r.status.message
    before = r.t < r.status.time
    assert np.all(np.abs(r.current[before]) <= limit)
    assert np.all(np.abs(r.gap[before]) <= GAP_BOUND)
    assert np.all(np.isfinite(r.state))
