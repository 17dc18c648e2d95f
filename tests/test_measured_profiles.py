"""Measured rail profiles in the running scenario (``conveyor_running(profiles=...)``): the
three input forms, one rail only, inputs refused by name, and the start state trimmed to the
rails so that a run begins on its gap even where the rail is not flat under the car."""

from __future__ import annotations

import math

import maglev
import numpy as np
import pytest
from maglev.guideway import Alignment, PowerLawPsd, Profile, Tangent
from maglev.scenarios import ConveyorDesign, conveyor_running
from maglev.scenarios.conveyor import CORNERS
from maglev.scenarios.running import START_X, running_model, trim_to_rails

GAP = 3e-3  # nominal gap [m]
SPEED = 3.0  # [m/s]
S = np.linspace(0.0, 20.0, 2001)  # profile grid [m]
RAMP = 2e-3 * S  # 2 mm rise over the 1 m between front and rear magnets
SINE = 1e-3 * np.sin(2.0 * np.pi * S / 1.2)  # 2 mm peak to peak over the car length
XS = np.array([x for x, _ in CORNERS.values()])
YS = np.array([y for _, y in CORNERS.values()])


def height_under_magnets(z: np.ndarray) -> np.ndarray:
    """The rail height [m] under each magnet of the car at its start position."""
    return np.interp(START_X + XS, S, z)


def test_a_ramp_under_the_car_starts_on_the_gap_and_stays_there():
    # Untrimmed, the front magnets would start 2 mm off their gap.
    under = height_under_magnets(RAMP)
    assert np.ptp(under) == pytest.approx(2e-3, rel=1e-9)
    r = conveyor_running(profiles={"left": (S, RAMP), "right": (S, RAMP)}, t_end=0.2)
    assert r.meta["profile_source"] == "measured"
    assert r.meta["trim"] == "exact"
    assert np.abs(r.gap[0] - GAP).max() < 1e-6
    assert np.abs(r.meta["trim_residual"]).max() < 1e-9
    # The car is pitched along the ramp and climbs it at the speed: no gap rate, and on a
    # straight ramp nothing changes afterwards.
    assert np.abs(r.gap_rate[0]).max() < 1e-6
    first = r.t <= 0.05
    assert np.abs(r.gap[first] - GAP).max() < 1e-6
    assert r.position[-1, 2] - r.position[0, 2] == pytest.approx(2e-3 * SPEED * 0.2, rel=1e-3)


def test_a_sine_under_the_car_starts_on_the_gap_as_a_profile_object():
    profile = Profile(S, SINE)
    under = height_under_magnets(SINE)
    # Not flat under the car: untrimmed, the front magnets would start 1 mm off their gap.
    assert np.ptp(under) > 0.4e-3 and np.abs(under).max() > 0.9e-3
    r = conveyor_running(profiles={"left": profile, "right": profile}, t_end=0.2)
    assert r.meta["profiles"]["left"] is profile
    assert np.abs(r.gap[0] - GAP).max() < 1e-6
    # The slope under the magnets times the speed is up to 15 mm/s; the trimmed car follows.
    assert np.abs(r.gap_rate[0]).max() < 1e-6
    # The rail's curvature is not followed at once: a small band over the first 50 ms.
    first = r.t <= 0.05
    assert np.abs(r.gap[first] - GAP).max() < 60e-6


def test_a_csv_profile_gives_the_same_run_as_its_arrays(tmp_path):
    with_header = tmp_path / "left.csv"
    rows = "\n".join(f"{float(s)!r}, {float(z)!r}" for s, z in zip(S, RAMP, strict=True))
    with_header.write_text(f"# measured 2024\ns [m],z [m]\n\n{rows}\n")
    bare = tmp_path / "right.csv"
    bare.write_text("\n".join(f"{float(s)!r},{float(z)!r}" for s, z in zip(S, SINE, strict=True)))
    from_files = conveyor_running(profiles={"left": with_header, "right": str(bare)}, t_end=0.1)
    from_arrays = conveyor_running(profiles={"left": (S, RAMP), "right": (S, SINE)}, t_end=0.1)
    np.testing.assert_array_equal(from_files.meta["profiles"]["left"].z, RAMP)
    np.testing.assert_array_equal(from_files.meta["profiles"]["right"].s, S)
    np.testing.assert_array_equal(from_files.gap, from_arrays.gap)


def test_the_guideway_ends_where_the_profile_ends():
    s = np.linspace(0.0, 10.0, 1001)
    r = conveyor_running(profiles={"left": (s, 1e-3 * np.sin(s)), "right": (s, 0.0 * s)})
    assert r.t[-1] == pytest.approx(math.floor((10.0 - 1.6) / SPEED * 100.0) / 100.0)
    assert not r.events


def test_one_rail_only_the_other_flat_rigid_car_least_squares():
    """A ramp on the left rail only twists the rails by w = 2 mm over the magnets' base:
    a rigid car takes the least-squares plane, each corner w/4 off in the diagonal pattern,
    and says so; with a secondary suspension every magnet reaches its gap."""
    rigid = conveyor_running(profiles={"left": (S, RAMP)}, t_end=0.1)
    assert set(rigid.meta["profiles"]) == {"left"}
    assert rigid.meta["trim"] == "least_squares"
    res = rigid.meta["trim_residual"]
    np.testing.assert_allclose(res, rigid.gap[0] - GAP, rtol=0, atol=1e-12)
    pattern = np.array([1.0, -1.0, -1.0, 1.0])  # front_left, front_right, rear_left, rear_right
    np.testing.assert_allclose(res, 0.5e-3 * pattern, rtol=0, atol=1e-6)
    # The least-squares plane: the residual is orthogonal to heave, pitch and roll.
    basis = np.stack([np.ones(4), XS, YS])
    assert np.abs(basis @ res).max() < 1e-9
    suspended = conveyor_running(profiles={"right": (S, RAMP)}, t_end=0.1, secondary_stiffness=25e3)
    assert suspended.meta["trim"] == "exact"
    assert np.abs(suspended.gap[0] - GAP).max() < 1e-6
    assert np.abs(suspended.gap_rate[0]).max() < 1e-6


def test_measured_profiles_on_an_alignment_are_trimmed_too():
    r = conveyor_running(
        alignment=Alignment([Tangent(20.0)]),
        profiles={"left": (S, SINE), "right": (S, SINE)},
        t_end=0.1,
    )
    assert np.abs(r.gap[0] - GAP).max() < 1e-6
    assert np.abs(r.gap_rate[0]).max() < 1e-6


@pytest.mark.parametrize("stiffness", [None, 25e3])
def test_the_synthetic_irregular_rail_starts_on_its_gap_too(stiffness):
    # Faded in over 2 m, the synthesised profile is not flat under the car at x = 1 m:
    # the untrimmed start (the flat-rail equilibrium) is 0.35 mm off for seed 3.
    design = ConveyorDesign(secondary_stiffness=stiffness)
    r = conveyor_running(
        length=12.0, irregularity_seed=3, t_end=0.05, secondary_stiffness=stiffness
    )
    model, _, y0, _ = running_model(design, r.meta["profiles"], SPEED)
    untrimmed = maglev.simulate(model, t_end=1e-3, y0=y0).gap[0]
    assert np.abs(untrimmed - GAP).max() > 3e-4
    if stiffness is None:
        # Rigid: the rails twist under the car; the least-squares plane.
        assert r.meta["trim"] == "least_squares"
        res = r.meta["trim_residual"]
        assert np.abs(r.gap[0] - GAP - res).max() < 1e-12
        assert np.abs(np.stack([np.ones(4), XS, YS]) @ res).max() < 1e-9
        assert np.abs(res).max() < 0.25 * np.abs(untrimmed - GAP).max()
    else:
        assert r.meta["trim"] == "exact"
        assert np.abs(r.gap[0] - GAP).max() < 1e-6


def test_trim_to_rails_leaves_a_flat_start_alone():
    design = ConveyorDesign(secondary_stiffness=25e3)
    model, _, y0, _ = running_model(design, None, SPEED)
    y, res = trim_to_rails(model, y0, design.gap_nominal)
    np.testing.assert_allclose(y, y0, rtol=0, atol=1e-15)
    assert np.abs(res).max() < 1e-15


FLAT = (S, 0.0 * S)


@pytest.mark.parametrize(
    ("profiles", "kwargs", "match"),
    [
        ({"middle": FLAT}, {}, "'middle'"),
        ({}, {}, "profiles = {}"),
        ([FLAT, FLAT], {}, "profiles = "),
        ({"left": 3.0}, {}, r'profiles\["left"\] = float'),
        ({"left": (S,)}, {}, r'profiles\["left"\] = tuple'),
        ({"left": (S, RAMP[:-1])}, {}, r'profiles\["left"\]\.z has 2000 points'),
        ({"left": (S[:3], RAMP[:3])}, {}, r'profiles\["left"\]\.s has 3 points'),
        ({"right": (S, np.where(S > 5, np.nan, 0.0))}, {}, r'profiles\["right"\]\.z\[501\] = nan'),
        ({"left": (S[::-1], RAMP)}, {}, r'profiles\["left"\]\.s\[1\] = .*strictly increasing'),
        ({"left": (np.stack([S, S]), np.stack([S, S]))}, {}, r'profiles\["left"\]\.s has shape'),
        ({"left": (S + 0.5, RAMP)}, {}, r'profiles\["left"\] = s in \[0\.5, 20\.5\] m: .*\[0\.4,'),
        (
            {"left": FLAT, "right": FLAT},
            {"length": 25.0, "t_end": None},
            r'profiles\["left"\] = .*must cover',
        ),
        ({"left": FLAT}, {"irregularity_seed": 3}, "irregularity_seed = 3"),
        ({"left": FLAT}, {"irregularity_seed": 0}, "irregularity_seed = 0"),
        ({"left": FLAT}, {"irregularity_seed": None}, "irregularity_seed = None"),
        ({"left": FLAT}, {"irregular": False}, "irregular = False"),
        ({"left": FLAT}, {"psd": PowerLawPsd(1e-8)}, "psd = "),
        ({"left": FLAT}, {"versine_bound": 1e-3}, "versine_bound = 0.001"),
        ({"left": FLAT}, {"chord": 2.0}, "chord = 2.0"),
    ],
)
def test_bad_profiles_are_refused_by_name(profiles, kwargs, match):
    with pytest.raises(maglev.InvalidParameterError, match=match):
        conveyor_running(profiles=profiles, **{"t_end": 0.1, **kwargs})


def test_a_profile_not_covering_the_run_names_the_range_needed():
    s = np.linspace(0.0, 5.0, 501)
    with pytest.raises(maglev.InvalidParameterError) as err:
        conveyor_running(profiles={"right": (s, 0.0 * s)}, t_end=2.0)
    # The car's front reaches 1 + 0.6 + 3 m/s × 2 s = 7.6 m.
    assert 'profiles["right"] = s in [0, 5] m: must cover s in [0.4, 7.6] m' in str(err.value)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("s,z\n0,0\n1,0,3\n2,0\n3,0\n", r"line 3: '1,0,3': must be 2 comma-separated"),
        ("s,z\n0,0\n1,x\n2,0\n3,0\n", r"line 3: '1,x': must be two numbers"),
        ("0,0\n1,0\n1,0\n3,0\n", r"line 3: s = 1\.0: must be > 1\.0 \(line 2\)"),
        ("0,0\n1,nan\n2,0\n3,0\n", r"line 2: '1,nan': must be finite"),
        ("s,z\n0,0\n1,0\n", r"2 data lines: must be >= 4"),
        ("", r"0 data lines"),
    ],
)
def test_bad_csv_profiles_name_the_file_and_the_line(tmp_path, text, match):
    path = tmp_path / "rail.csv"
    path.write_text(text)
    with pytest.raises(maglev.InvalidParameterError, match=match) as err:
        conveyor_running(profiles={"left": path}, t_end=0.1)
    assert str(err.value).startswith(f'profiles["left"] = {str(path)!r}')


def test_a_missing_csv_file_is_named(tmp_path):
    path = tmp_path / "nowhere.csv"
    with pytest.raises(maglev.InvalidParameterError, match=r'profiles\["right"\] = .*nowhere'):
        conveyor_running(profiles={"right": path}, t_end=0.1)
