"""The conveyor running over the irregular guiderail: rails read at each magnet's own track
coordinate, reproducible profiles, the end of the guideway, and the stiffness study."""

import math

import maglev
import numpy as np
import pytest
from maglev.control import ramp_reference
from maglev.guideway import Profile
from maglev.scenarios import ConveyorDesign
from maglev.scenarios.conveyor import CORNERS
from maglev.scenarios.running import conveyor_running, rail_profiles, running_stiffness_study


def test_gap_is_nominal_plus_the_rail_profile_under_each_magnet():
    # A rail face displaced by a known smooth profile: at a frozen state the sensor gap of
    # each magnet is the flat-rail gap plus z(s) at that magnet's own track coordinate.
    s = np.linspace(0.0, 20.0, 2001)
    left = Profile(s, 1e-4 * np.sin(2 * np.pi * s / 3.0))
    right = Profile(s, 2e-4 * np.cos(2 * np.pi * s / 5.0))
    design = ConveyorDesign()
    builder = design.builder(
        ramp_reference([0.0], [3e-3]), 0.0, None, rail_profiles={"left": left, "right": right}
    )
    model = builder.build()
    y = design.levitated_state(model)
    x0 = 7.3
    y[model.state_names.index("conveyor.x")] = x0
    r = maglev.simulate(model, t_end=1e-3, dt=1e-3, y0=y)
    for j, (name, (x, yy)) in enumerate(CORNERS.items()):
        profile = left if yy > 0 else right
        expected = 3e-3 + np.interp(x0 + x, profile.s, profile.z)
        assert r.gap[0, j] == pytest.approx(expected, abs=1e-9), name


def test_gap_rate_includes_the_profile_slope_times_speed():
    # Riding at speed v over z(s) = a sin(2π s/λ) with the body held level and at rest
    # vertically, the gap rate is z'(s) v.
    s = np.linspace(0.0, 20.0, 4001)
    a, lam, v = 1e-4, 2.0, 3.0
    profile = Profile(s, a * np.sin(2 * np.pi * s / lam))
    design = ConveyorDesign()
    model = design.builder(
        ramp_reference([0.0], [3e-3]), 0.0, None, rail_profiles={"left": profile, "right": profile}
    ).build()
    y = design.levitated_state(model)
    x0 = 5.1
    y[model.state_names.index("conveyor.x")] = x0
    y[model.state_names.index("conveyor.vx")] = v
    r = maglev.simulate(model, t_end=1e-3, dt=1e-3, y0=y)
    for j, (x, _) in enumerate(CORNERS.values()):
        slope = a * 2 * np.pi / lam * np.cos(2 * np.pi * (x0 + x) / lam)
        assert r.gap_rate[0, j] == pytest.approx(slope * v, rel=1e-5, abs=1e-9)


def test_running_off_the_guideway_is_an_event_not_an_extrapolation():
    s = np.linspace(0.0, 3.0, 301)
    flat = Profile(s, np.zeros_like(s))
    design = ConveyorDesign()
    model = design.builder(
        ramp_reference([0.0], [3e-3]), 0.0, None, rail_profiles={"left": flat, "right": flat}
    ).build()
    y = design.levitated_state(model)
    y[model.state_names.index("conveyor.x")] = 1.0
    y[model.state_names.index("conveyor.vx")] = 2.0
    with pytest.warns(maglev.warnings.IncompleteRunWarning, match="end_of_guideway"):
        r = maglev.simulate(model, t_end=2.0, dt=1e-3, y0=y)
    assert r.status.kind == "end_of_guideway" and r.status.element == "front_left"
    ends = [e for e in r.events if e.kind == "end_of_guideway"]
    assert ends, r.events
    # The front segment centres (x + 0.5 + 0.05 m: where the rail is read) pass s = 3 m at
    # t = (3 − 1.55) / 2 = 0.725 s; the event is reported at the end of that step.
    assert 0.725 <= ends[0].time <= 0.725 + 1.5e-3
    assert r.t[-1] == pytest.approx(ends[0].time, abs=2e-3)
    assert np.all(np.isfinite(r.gap))


def test_profiles_are_reproducible_independent_and_versine_bounded():
    a = rail_profiles(12.0, seed=3)
    b = rail_profiles(12.0, seed=3)
    c = rail_profiles(12.0, seed=4)
    assert np.array_equal(a["left"].z, b["left"].z)
    assert not np.array_equal(a["left"].z, a["right"].z)
    assert not np.array_equal(a["left"].z, c["left"].z)
    # Faded in over the first 2 m: flat at the start.
    assert abs(a["left"].z[0]) < 1e-15
    v = maglev.guideway.versine(a["left"], 1.0)
    assert np.nanmax(np.abs(v)) <= 2e-3 + 1e-12


@pytest.fixture(scope="module")
def runs():
    return {
        k: conveyor_running(secondary_stiffness=k, length=12.0, irregularity_seed=1)
        for k in (None, 25e3)
    }


def test_running_keeps_speed_and_levitates(runs):
    for k, r in runs.items():
        # No longitudinal force: only pitching magnets on their guides exchange x momentum.
        assert r.velocity[-1, 0] == pytest.approx(3.0, rel=1e-4), k
        sel = r.t >= 1.0
        assert np.max(np.abs(r.gap[sel] - 3e-3)) < 1e-3, k
        assert not [e for e in r.events if e.kind in ("rail_contact", "collision", "unstable")]


def test_secondary_suspension_lowers_the_car_body_acceleration(runs):
    acc = {k: r.meta["sensor_acceleration"][r.t >= 1.0, 0] for k, r in runs.items()}
    assert np.std(acc[25e3]) < 0.5 * np.std(acc[None])


def test_point_acceleration_matches_the_finite_difference_of_point_velocity(runs):
    r = runs[25e3]
    p = (0.5, 0.4, 0.0)
    acc = r.point_acceleration("conveyor", p)[:, 2]
    # Point velocity v_o + ω × R p, differentiated numerically.
    q = r.quaternion
    w, vec = q[:, :1], q[:, 1:]
    vp = np.cross(vec, p)
    rp = p + 2 * w * vp + 2 * np.cross(vec, vp)
    vz = (r.velocity + np.cross(r.angular_velocity, rp))[:, 2]
    fd = np.gradient(vz, r.t)
    sel = slice(1000, 3000)
    scale = np.max(np.abs(acc[sel]))
    assert np.max(np.abs(fd[sel] - acc[sel])) < 0.03 * scale


def test_stiffness_study_table(tmp_path):
    study = running_stiffness_study((None, 32.5e3), length=8.0, irregularity_seed=2)
    t = study.table
    assert list(t["label"]) == ["no spring", "32.5 kN/m"]
    assert t["completed"].all()
    assert (t["gap_std_mm"] > 0).all() and (t["acceleration_std"] > 0).all()
    study.plot(tmp_path / "fig15.png")
    assert (tmp_path / "fig15.png").stat().st_size > 5_000


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"speed": 0.0}, "speed"),
        ({"speed": -3.0}, "speed"),
        ({"speed": math.nan}, "speed"),
        ({"length": 1.0}, "length"),
        ({"length": 12.0, "t_end": 100.0}, "t_end"),
        ({"length": 1e5}, r"length = 100000.0 m: must be <= 1000 m"),
        ({"irregularity_seed": -1}, "irregularity_seed = -1"),
        ({"irregularity_seed": 2**70}, "irregularity_seed"),
        ({"irregularity_seed": 1.5}, "irregularity_seed = 1.5"),
        ({"irregularity_seed": True}, "irregularity_seed = True"),
        ({"irregular": "no"}, "irregular = 'no'"),
        ({"irregular": None}, "irregular = None"),
    ],
)
def test_bad_running_parameters(kwargs, name):
    with pytest.raises(maglev.InvalidParameterError, match=name):
        conveyor_running(**kwargs)


def test_the_synthesis_bound_leaves_long_smooth_runs_alone():
    # The limit is on the synthesised profile (its cost grows with length²), not the run.
    r = conveyor_running(length=1e5, irregular=False, t_end=0.02)
    assert r.meta["profile_source"] == "flat" and r.meta["profiles"] is None
    assert r.meta["irregularity_seed"] is None
    assert np.abs(r.gap - 3e-3).max() < 1e-12


def test_a_fresh_irregularity_seed_is_drawn_and_recorded():
    runs = [conveyor_running(length=8.0, irregularity_seed=None, t_end=0.02) for _ in range(2)]
    seeds = [r.meta["irregularity_seed"] for r in runs]
    assert all(isinstance(s, int) and 0 <= s < 2**63 for s in seeds)
    assert seeds[0] != seeds[1]
    # The recorded seed gives the same rails again, bit for bit.
    again = rail_profiles(8.0, seed=seeds[0])
    for side in ("left", "right"):
        np.testing.assert_array_equal(runs[0].meta["profiles"][side].z, again[side].z)
    assert conveyor_running(length=8.0, t_end=0.02).meta["irregularity_seed"] == 0
