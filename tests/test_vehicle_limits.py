"""The EMS car at the limits of its guideway (issue #10 items 5 and 6): stiff spans that must
give the rigid guideway, the default spans against the static beam, a prescribed sag in the
gaps, running past the end, magnets beside their rails, alignments with a curvature or cant
step (and what the library cannot express), and bad vehicle files through ``vehicle_curve``.

Each comparison's tolerance is derived in its test from a closed form (beam deflection,
controller gains and poles, the car's geometry); the runs are 1–3 s of simulated time.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import maglev
import numpy as np
import pytest
from maglev.guideway import (
    Alignment,
    Arc,
    Clothoid,
    Profile,
    Tangent,
    prescribed_deflection,
)
from maglev.model import TrackRail
from maglev.scenarios.vehicle import START, seed000_alignment, vehicle_curve, vehicle_model
from maglev.vehicles import load_vehicle
from maglev.vehicles.ems import build_vehicle
from maglev.warnings import IncompleteRunWarning, TableRangeWarning

G = 9.80665  # m/s²
SPEED = 80.0 / 3.6  # m/s, the scenario's default 80 km/h
EI = 3.5e10  # N·m², vehicle_curve's default bending stiffness
SPAN = 25.0  # m, vehicle_curve's default span length
PARAMS = load_vehicle()


def _tangent(length: float) -> Alignment:
    return Alignment([Tangent(length)])


def _magnet_offsets(params=PARAMS) -> np.ndarray:
    """Each magnet centre's x ahead of the car centre [m], in the model's magnet order."""
    return np.array(
        [xb + xm for xb in params.bogie_positions for _ in (0, 1) for xm in params.magnet_positions]
    )


def _segment_offsets(params=PARAMS) -> np.ndarray:
    """Segment centres along a magnet about its centre [m] (the core's segment_centres)."""
    n = params.magnet.segments
    return params.magnet.pole_length * (-0.5 + (np.arange(n) + 0.5) / n)


def _front_reach(params=PARAMS) -> float:
    """How far ahead of the car centre the foremost point the core reads the rail at lies
    [m]: the front segment centre of the front bogie's front magnet."""
    return float(np.max(_magnet_offsets(params)) + np.max(_segment_offsets(params)))


def _static_deflection(s_car: float, bending_stiffness: float, params=PARAMS) -> np.ndarray:
    """Static downward deflection [m] of simply supported spans of length :data:`SPAN` from
    s = 0 under each magnet centre, with the car centre at ``s_car`` and every segment
    carrying its share of the trim load (both rails on one girder). The beam's closed form
    for a point load F at a (b = L − a): w(x) = F b x (L² − b² − x²) / (6 L EI), x ≤ a."""
    force = params.total_mass * G / params.n_magnets / params.magnet.segments
    loads = (s_car + _magnet_offsets(params)[:, None] + _segment_offsets(params)[None, :]).ravel()
    out = []
    for s in s_car + _magnet_offsets(params):
        j = math.floor(s / SPAN)
        x = s - j * SPAN
        a = loads[np.floor(loads / SPAN) == j] - j * SPAN
        b = SPAN - a
        left = force * b * x * (SPAN**2 - b**2 - x**2)
        right = force * a * (SPAN - x) * (SPAN**2 - a**2 - (SPAN - x) ** 2)
        out.append(np.sum(np.where(x <= a, left, right)) / (6.0 * SPAN * bending_stiffness))
    return np.array(out)


# ---- 1. stiff, default and prescribed spans -------------------------------------------------
def test_spans_ten_thousand_times_stiffer_give_the_rigid_guideway():
    """EI × 1e4 (ζ = 0.5, one mode) against the rigid guideway on the same rough rails.

    Tolerances: the rail moves by at most its deflection w_max, the static closed form at
    EI × 1e4 along the run (1e-4 of the default car's ~2.1 mm), plus at most the 16 %
    overshoot of a ζ = 0.5 mode (exp(−πζ/√(1 − ζ²))): |Δgap| ≤ 1.2 w_max. The controller
    turns a gap error into a current by at most its static gain G = |k_gap| / (R + k_current)
    (u = u_bias − k_gap Δc − k_gap_rate Δċ − k_current Δi, at u = R i): |Δi| ≤ 2 G w_max.
    """
    stiff = 1.0e4 * EI
    common = dict(
        alignment=_tangent(80.0),
        roughness_mm=5.0,
        roughness_seed=0,
        t_end=1.5,
        dt=2.5e-4,  # the stiff mode: ω = (π/L)²√(EI/μ) = 2954 rad/s, beyond RK4 at 1 ms
        output_rate=200.0,
    )
    flexible = vehicle_curve(
        "table",
        spans="interactive",
        bending_stiffness=stiff,
        span_damping=0.5,
        span_modes=1,
        **common,
    )
    rigid = vehicle_curve("table", spans="rigid", **common)
    assert flexible.status.completed and rigid.status.completed
    w_max = max(_static_deflection(s, stiff).max() for s in flexible.meta["s"])
    # 1/EI: the default car's static ~2.1 mm becomes ~0.21 µm.
    assert 1.5e-7 < w_max < 3.0e-7
    assert 0.9 * w_max <= flexible.meta["max_deflection"] <= 1.2 * w_max
    dgap = np.abs(flexible.gap - rigid.gap).max()
    assert dgap <= 1.2 * w_max < 1e-6
    # The spans are in the loop: the car starts lowered onto their sag (by ~w_max).
    drop = (
        flexible.bodies["bogie2_left"]["position"][0, 2]
        - rigid.bodies["bogie2_left"]["position"][0, 2]
    )
    assert -1.2 * w_max < drop < -0.3 * w_max
    trim = flexible.meta["trim"]
    gain = abs(trim["gains"]["k_gap"]) / (PARAMS.magnet.resistance + trim["gains"]["k_current"])
    assert np.abs(flexible.current - rigid.current).max() <= 2.0 * gain * w_max


def test_default_spans_deflect_as_the_static_beam_under_the_car():
    """Default spans (EI 3.5e10 N·m², 25 m, 3 modes) on a smooth tangent: the largest rail
    deflection under the car lies in the 2–5 mm band, and while every magnet is on the
    second span (it was unloaded at the start) each deflection is the static beam's under
    the 16 magnets' trim loads within 5 % of its peak (the dynamic part at the speed
    parameter α = v / (2 f₁ L) = 0.094 and the modal truncation are a few per cent)."""
    r = vehicle_curve(
        "table", alignment=_tangent(80.0), roughness_mm=0.0, spans="interactive", t_end=2.5
    )
    assert r.status.completed
    assert 2e-3 <= r.meta["max_deflection"] <= 5e-3
    s = r.meta["s"]
    reach = _front_reach()
    on_second = (s - reach >= SPAN) & (s + reach <= 2 * SPAN)
    assert on_second.sum() > 100
    static = np.array([_static_deflection(x, EI) for x in s[on_second]])
    assert 2e-3 <= static.max() <= 5e-3
    err = np.abs(r.rail_deflection[on_second] - static).max()
    assert err <= 0.05 * static.max()


def test_the_largest_deflection_is_the_passage_not_a_start_transient():
    r = vehicle_curve(
        "table", alignment=_tangent(80.0), roughness_mm=0.0, spans="interactive", t_end=1.0
    )
    static = max(_static_deflection(x, EI).max() for x in np.linspace(7.0, 50.0, 87))
    # A moving load at α = 0.094 amplifies the static deflection by a few per cent.
    assert r.meta["max_deflection"] <= 1.1 * static


def _prescribed_runs(amplitude: float, first_support: float):
    """The default car on a 90 m tangent over two prescribed half-sine sags of
    ``amplitude`` [m] from ``first_support`` [m] on both rails, and the same car on the
    level rails."""
    s = np.arange(0.0, 90.0 + 0.025, 0.05)
    w = prescribed_deflection(
        s, first_support=first_support, length=SPAN, amplitude=amplitude, count=2
    )
    out = []
    for profiles in ({side: Profile(s, -w) for side in ("left", "right")}, None):
        model, car = vehicle_model(
            PARAMS,
            _tangent(90.0),
            magnet_model="table",
            speed=SPEED,
            profiles=profiles,
            spans=None,
        )
        y0 = car.initial_state(model)
        out.append(maglev.simulate(model, t_end=2.5, dt=1e-3, output_rate=200.0, y0=y0))
    return (*out, car)


def test_a_prescribed_sag_shows_up_in_the_gaps_within_the_controllers_tracking():
    """A 12 mm half-sine sag per 25 m span (from s = 20 m, ahead of the car at the start)
    against level rails: the side frames follow the rail down by the sag w under their
    magnets, and the gaps differ only by the tracking error. At each support the rail's
    vertical speed steps by Δẇ = 2 A (π/L) v (the slope of |sin| flips), and a loop whose
    slowest closed-loop pole has real part −σ lags a speed step by at most Δẇ/σ."""
    amplitude, first = 0.012, 20.0
    sagged, level, car = _prescribed_runs(amplitude, first)
    assert sagged.status.completed and level.status.completed
    s = START + SPEED * sagged.t
    w = prescribed_deflection(
        s[:, None] + _magnet_offsets()[None, :],
        first_support=first,
        length=SPAN,
        amplitude=amplitude,
        count=2,
    )
    assert w.max() > 0.99 * amplitude
    for k, frame in enumerate(car.side_frames):
        dz = sagged.bodies[frame]["position"][:, 2] - level.bodies[frame]["position"][:, 2]
        under = w[:, 2 * k : 2 * k + 2].mean(axis=1)
        assert dz.min() == pytest.approx(-amplitude, rel=0.05)
        assert np.abs(dz + under).max() <= 0.1 * amplitude
    sigma = min(abs(p.real) for p in car.trim.gains.poles)
    lag = 2.0 * amplitude * (math.pi / SPAN) * SPEED / sigma
    dgap = np.abs(sagged.gap - level.gap)
    assert dgap.max() <= lag
    assert dgap.max() >= 0.2 * lag  # the sag does reach the gaps
    # Before the front segments reach the first support nothing differs but the few nm by
    # which the profile's cubic spline rings ahead of the kink at the support.
    before = s + _front_reach() < first
    assert before.sum() > 10
    assert dgap[before].max() < 1e-6 * amplitude


def test_the_prescribed_scenario_runs_with_its_default_sag():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", maglev.MaglevWarning)
        r = vehicle_curve(
            "table",
            alignment=_tangent(80.0),
            roughness_mm=0.0,
            spans="prescribed",
            deflection_mm=12.0,
            t_end=1.0,
        )
    assert r.status.completed, str(r.status)


# ---- 2. the end of the guideway -------------------------------------------------------------
def test_running_past_the_end_stops_when_the_front_segment_leaves():
    """The core ends a run when a point it reads the rail at leaves the alignment: the
    foremost is the front segment centre of the front magnets, 4.5 + 0.7 + 1.3/3 m ahead of
    the car centre, which starts at START and runs at v: t = (length − START − 5.633) / v,
    reported at the end of the RK4 step that crosses it."""
    length, dt = 30.0, 1e-3
    model, car = vehicle_model(
        PARAMS, _tangent(length), magnet_model="table", speed=SPEED, profiles=None, spans=None
    )
    with pytest.warns(IncompleteRunWarning, match="end_of_guideway"):
        r = maglev.simulate(
            model, t_end=1.5, dt=dt, output_rate=1000.0, y0=car.initial_state(model)
        )
    leave = (length - START - _front_reach()) / SPEED
    assert _front_reach() == pytest.approx(4.5 + 0.7 + 1.3 / 3)
    assert r.status.kind == "end_of_guideway"
    assert r.status.element in ("bogie1_left_m1", "bogie1_right_m1")
    assert "ran off the guideway" in r.status.message
    assert leave <= r.status.time <= leave + dt + 1e-9
    assert r.events[-1].kind == "end_of_guideway"
    assert r.t[-1] <= r.status.time


def test_vehicle_curve_refuses_a_run_past_the_end_stating_the_leaving_time():
    """The scenario refuses up front a t_end past the time its car's front (the front side
    frames' ends, 4.5 + 2.8/2 = 5.9 m ahead of the centre) leaves the alignment, and
    states that time; a run to it completes (the core's end comes 0.27 m / v later, when
    the front segment centre leaves)."""
    length = 30.0
    reach = max(PARAMS.bogie_positions) + PARAMS.side_frame.length / 2
    travel = (length - START - reach) / SPEED
    with pytest.raises(maglev.InvalidParameterError, match=r"^t_end = 1\.0 s: ") as info:
        vehicle_curve(alignment=_tangent(length), t_end=1.0)
    message = str(info.value)
    stated = [float(x) for x in re.findall(r"at ([0-9.]+) s", message)]
    assert stated and stated[0] == pytest.approx(travel, rel=1e-5)
    assert f"must be <= {travel:.6g} s" in message
    r = vehicle_curve(
        alignment=_tangent(length),
        roughness_mm=0.0,
        spans="rigid",
        t_end=math.floor(travel * 1e4) / 1e4,
    )
    assert r.status.completed
    assert travel < (length - START - _front_reach()) / SPEED


# ---- 3. magnets beside their rails ----------------------------------------------------------
def _offset_run(gauge: float, t_end: float = 1.0):
    """The car with its magnets at ±gauge/2 on rails at the default ±0.925 m."""
    params = load_vehicle(overrides={"side_frame.track_gauge": gauge})
    car = build_vehicle(params, magnet_model="table", start=START, speed=SPEED)
    car.builder.guideway = _tangent(60.0)
    left, right = PARAMS.lateral_positions
    car.builder.add(TrackRail("left", lateral=left), TrackRail("right", lateral=right))
    model = car.builder.build()
    return model, car


def test_magnets_beyond_the_tables_lateral_reach_are_reported():
    """Track gauge 2.0 m on rails 1.85 m apart: each magnet starts (2.0 − 1.85)/2 = 75 mm
    outboard of its rail, five times the table's ±15 mm. The library must say so: a
    refusal naming a magnet, or a TableRangeWarning for every magnet's lateral lookup
    (with its table_range events); never a silent result."""
    table = maglev.ForceTable.packaged(PARAMS.magnet.table)
    model, car = _offset_run(2.0)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            r = maglev.simulate(
                model, t_end=1.0, dt=1e-3, output_rate=200.0, y0=car.initial_state(model)
            )
    except maglev.InvalidParameterError as exc:  # a refusal up front is as good
        assert any(name in str(exc) for name in car.magnet_names), str(exc)
        return
    offset = np.abs(r.lateral[0])
    np.testing.assert_allclose(offset, 0.075, atol=1e-12)
    assert offset.min() > 4.0 * max(abs(x) for x in table.lateral_range)
    ranged = [str(w.message) for w in caught if issubclass(w.category, TableRangeWarning)]
    for name in car.magnet_names:
        assert any(m.startswith(f"{name}.lateral:") for m in ranged), name
        events = [e for e in r.events if e.kind == "table_range"]
        assert any(e.element == f"{name}.lateral" for e in events), name
    assert len(r.warnings) >= len(car.magnet_names)
    # What happened (reported here as it is): the run completes on the table's edge values
    # and the guidance pulls the side frames back towards the rails.
    assert r.status.completed
    assert np.all(np.abs(r.lateral[-1]) < offset)


def test_a_lateral_offset_within_the_table_is_restored():
    """Track gauge 1.87 m on rails 1.85 m apart: each magnet 10 mm outboard. The run
    completes with no warning, every guidance force points back towards its rail, equals
    the table's at the trim at the start, stays within the table's value at each sample's
    current, gap and offset, and the offsets shrink."""
    table = maglev.ForceTable.packaged(PARAMS.magnet.table)
    model, car = _offset_run(1.87)
    r = maglev.simulate(model, t_end=1.0, dt=1e-3, output_rate=200.0, y0=car.initial_state(model))
    assert r.status.completed and not r.warnings
    lateral, guidance = r.lateral, r.guidance_force
    np.testing.assert_allclose(np.abs(lateral[0]), 0.010, atol=1e-12)
    off = np.abs(lateral) > 1e-4
    assert off.mean() > 0.9
    assert np.all(np.sign(guidance[off]) == -np.sign(lateral[off]))
    start = table.evaluate(car.trim.current, PARAMS.magnet.nominal_gap, 0.010).guidance
    assert abs(float(start)) > 0.0
    np.testing.assert_allclose(np.abs(guidance[0]), abs(float(start)), rtol=1e-9)
    looked_up = np.asarray(table.evaluate(r.current, r.gap, np.abs(lateral)).guidance)
    # The three segments of a magnet read slightly different gaps and offsets than its
    # sensor: 2 % of the table's value.
    np.testing.assert_allclose(np.abs(guidance), np.abs(looked_up), rtol=0.02)
    assert np.all(np.abs(lateral[-1]) < 0.5 * np.abs(lateral[0]))


# ---- 4. steps in the alignment --------------------------------------------------------------
def _curve_run(alignment: Alignment, t_end: float = 3.0) -> maglev.Result:
    return vehicle_curve("table", alignment=alignment, roughness_mm=0.0, spans="rigid", t_end=t_end)


def test_a_curvature_step_runs_with_a_larger_transient_than_a_clothoid():
    """Tangent then an R = 800 m arc with no clothoid (the curvature steps at the joint, which
    Alignment accepts) against the same arc behind a 20 m clothoid: both complete, and the
    step's gap and lateral excursions and the body's lateral acceleration exceed the
    clothoid's."""
    kappa = 1.0 / 800.0
    step = _curve_run(Alignment([Tangent(30.0), Arc(60.0, kappa)]))
    eased = _curve_run(Alignment([Tangent(30.0), Clothoid(20.0, 0.0, kappa), Arc(40.0, kappa)]))
    assert step.status.completed and eased.status.completed
    gap_step, gap_eased = (np.abs(r.gap - PARAMS.magnet.nominal_gap).max() for r in (step, eased))
    assert gap_step > 1.2 * gap_eased
    assert np.abs(step.lateral).max() > 1.2 * np.abs(eased.lateral).max()
    acc = [np.abs(r.meta["car_body_acceleration"][:, 1]).max() for r in (step, eased)]
    assert acc[0] > 1.1 * acc[1]


def test_a_cant_step_is_a_step_in_the_rails_and_ends_in_a_collision():
    """A 4° cant step at the joint (Tangent then a canted arc, no clothoid) lifts the outer
    rail and drops the inner one by 0.925 m × sin 4° = 64.5 mm: far more than the 10 mm
    gap. The run stops with a collision when the front segments reach the joint."""
    kappa, cant = 1.0 / 800.0, -math.radians(4.0)
    with pytest.warns(IncompleteRunWarning, match="collision"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TableRangeWarning)
            r = _curve_run(Alignment([Tangent(30.0), Arc(60.0, kappa, cant)]), t_end=2.0)
    assert r.status.kind == "collision"
    reach = (30.0 - START - _front_reach()) / SPEED
    assert reach <= r.status.time <= reach + 1e-3 + 1e-9
    assert r.status.element.startswith("bogie1_")


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: Tangent(0.0), r"^Tangent\.length = 0\.0: must be"),
        (lambda: Tangent(-5.0), r"^Tangent\.length = -5\.0: must be"),
        (lambda: Arc(0.0, 1e-3), r"^Arc\.length = 0\.0: must be"),
        (lambda: Clothoid(-1.0, 0.0, 1e-3), r"^Clothoid\.length = -1\.0: must be"),
        (lambda: Arc(10.0, math.nan), r"^Arc\.curvature = nan: must be"),
        (lambda: Arc(10.0, math.inf), r"^Arc\.curvature = inf: must be"),
        (lambda: Clothoid(10.0, 0.0, math.nan), r"^Clothoid\.curvature_end = nan: must be"),
        (lambda: Tangent(10.0, math.nan), r"^Tangent\.cant = nan: must be"),
        (lambda: seed000_alignment(radius=math.nan), r"^radius = nan: must be"),
        (lambda: seed000_alignment(radius=0.0), r"^radius = 0\.0: must be"),
        (lambda: seed000_alignment(transition=-60.0), r"^transition = -60\.0: must be"),
        (lambda: Alignment([]), r"^Alignment\.sections = \[\]: must hold at least one"),
    ],
)
def test_empty_negative_or_nan_sections_are_refused_by_name(build, match):
    with pytest.raises(maglev.InvalidParameterError, match=match):
        build()


def test_an_arc_tighter_than_the_rail_offset_is_not_reported_as_the_end_of_the_guideway():
    alignment = Alignment([Tangent(30.0), Arc(1e-3, 5.0), Tangent(40.0)])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", maglev.MaglevWarning)
            r = _curve_run(alignment, t_end=2.0)
    except maglev.InvalidParameterError as exc:
        assert "rails[left].track.lateral = 0.925" in str(exc), str(exc)
        assert "smallest curve radius, 0.2 m" in str(exc), str(exc)
        return
    car_front = r.meta["s"][-1] + _front_reach()
    assert r.status.kind != "end_of_guideway" or car_front >= alignment.length - 0.1, str(r.status)


# ---- 5. bad vehicle files through vehicle_curve ---------------------------------------------
PACKAGED = Path(maglev.vehicles.params.DEFAULT_VEHICLE_FILE)


def _edited(tmp_path: Path, name: str, old: str, new: str) -> Path:
    text = PACKAGED.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    path = tmp_path / name
    path.write_text(text.replace(old, new), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("old", "new", "match"),
    [
        (
            "vertical_stiffness = 8.0e4",
            "",
            r"air_spring\.vertical_stiffness is missing \(required, N/m\)",
        ),
        (
            "vertical_damping = 3.0e3",
            "vertical_damping = 3.0e3\nvertical_dampign = 1.0",
            r"air_spring\.vertical_dampign is not a parameter .*did you mean "
            r"air_spring\.vertical_damping\?",
        ),
        (
            "lateral_stiffness = 6.0e4",
            "lateral_stiffness = -6.0e4",
            r"air_spring\.lateral_stiffness = -60000\.0: must be finite and > 0 N/m",
        ),
        ("nominal_gap = 0.010", "nominal_gap = -0.010", r"magnet\.nominal_gap = -0\.01: must be"),
    ],
    ids=["missing", "unknown", "negative", "negative gap"],
)
def test_a_bad_vehicle_file_is_refused_by_vehicle_curve_naming_file_and_key(
    tmp_path, old, new, match
):
    path = _edited(tmp_path, "my_car.toml", old, new)
    with pytest.raises(maglev.InvalidParameterError, match=r"^my_car\.toml: " + match):
        vehicle_curve(vehicle=str(path), t_end=0.05)
    with pytest.raises(maglev.InvalidParameterError, match=r"^my_car\.toml: " + match):
        vehicle_curve(vehicle=path, t_end=0.05)


def test_an_unchanged_copy_of_the_vehicle_file_runs(tmp_path):
    path = _edited(tmp_path, "my_car.toml", "body_mass = 18800.0", "body_mass = 18800.0")
    r = vehicle_curve(
        vehicle=str(path), alignment=_tangent(40.0), roughness_mm=0.0, spans="rigid", t_end=0.05
    )
    assert r.status.completed
    assert r.meta["vehicle_source"] == str(path)
    assert r.meta["total_mass"] == pytest.approx(PARAMS.total_mass)
