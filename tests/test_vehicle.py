"""The EMS urban car against truths outside the code: the static load distribution at the
trim, left/right symmetry on a tangent, stability of the linearised car with its modes, the
outputs of the curve run, and refusals of bad input."""

from __future__ import annotations

import math
import warnings

import maglev
import numpy as np
import pytest
from maglev.guideway import Alignment, Tangent
from maglev.scenarios.vehicle import vehicle_curve
from maglev.vehicles import load_vehicle
from maglev.vehicles.ems import build_vehicle, rails_for

G = 9.80665


def _tangent_model(magnet_model="table", speed=0.0, **overrides):
    p = load_vehicle(overrides=overrides or None)
    v = build_vehicle(p, magnet_model=magnet_model, start=10.0, speed=speed)
    v.builder.guideway = Alignment([Tangent(200.0)])
    v.builder.add(*rails_for(p))
    model = v.builder.build()
    return p, v, model


@pytest.mark.parametrize("magnet_model", ["table", "linear"])
def test_the_trim_is_a_static_equilibrium_with_the_load_shared_equally(magnet_model):
    p, v, model = _tangent_model(magnet_model)
    y0 = v.initial_state(model)
    rate = np.asarray(model.derivative(0.0, y0))
    # Every rate of the trimmed car at rest (positions, accelerations, currents) is zero
    # to rounding.
    assert np.max(np.abs(rate)) < 1e-9
    r = maglev.simulate(model, t_end=0.01, dt=1e-3, y0=y0)
    force = r.force[0]
    # Each magnet carries an equal share of the car's weight: the side frame's own weight
    # and its two air springs' preloads, split between its two magnets by symmetry.
    share = p.total_mass * G / p.n_magnets
    side_frame = (p.side_frame_mass * G + 2 * p.car.body_mass * G / p.n_air_springs) / 2
    assert share == pytest.approx(side_frame, rel=1e-12)
    np.testing.assert_allclose(force, share, rtol=1e-9)
    assert force.sum() == pytest.approx(p.total_mass * G, rel=1e-9)
    np.testing.assert_allclose(r.gap[0], p.magnet.nominal_gap, atol=1e-12)
    np.testing.assert_allclose(r.current[0], v.trim.current, rtol=1e-12)
    # The trim current carries the load by the table itself.
    table = maglev.ForceTable.packaged("ems_u_magnet")
    lift = float(table.evaluate(v.trim.current, p.magnet.nominal_gap).lift)
    assert lift == pytest.approx(share, rel=1e-9)


def test_a_smooth_tangent_run_is_left_right_symmetric():
    r = vehicle_curve(
        "table",
        alignment=Alignment([Tangent(120.0)]),
        roughness_mm=0.0,
        spans="interactive",
        t_end=2.0,
    )
    assert r.status.completed
    names = r.magnet_names
    left = [k for k, n in enumerate(names) if "_left_" in n]
    right = [names.index(names[k].replace("_left_", "_right_")) for k in left]
    np.testing.assert_allclose(r.gap[:, left], r.gap[:, right], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.current[:, left], r.current[:, right], rtol=0, atol=1e-9)
    assert np.max(np.abs(r.lateral)) < 1e-9
    # The spans deflect under the car (both rails on one girder), and the gaps follow.
    assert r.meta["max_deflection"] > 1e-3


def test_the_linearised_car_is_stable_at_the_trim_with_its_modes_listed():
    from maglev.vehicles.ems import vehicle_modes

    modes = vehicle_modes()
    assert modes["stable"].all()
    oscillating = modes[modes["frequency_hz"] > 0.0]
    found = set(zip(oscillating["body"], oscillating["motion"], strict=True))
    for body in ("car_body", "side_frames"):
        for motion in ("bounce", "pitch", "roll", "sway", "yaw"):
            assert (body, motion) in found, (body, motion)
    car = oscillating[oscillating["body"] == "car_body"].set_index("motion")
    # Bounce on the 16 air springs: √(16 k / m_body)/2π, the side frames held by the
    # magnets' much stiffer loops (~30 Hz), so within a few per cent.
    bounce = math.sqrt(16 * 8.0e4 / 18800.0) / (2 * math.pi)
    assert car.loc["bounce", "frequency_hz"] == pytest.approx(bounce, rel=0.03)
    # Roll on the air springs at ±0.925 m (and the anti-roll springs to the side frames)
    # lies above bounce; sway, on the springs' lateral shear alone, below it.
    assert car.loc["sway", "frequency_hz"] < bounce < car.loc["roll", "frequency_hz"]
    frames = oscillating[oscillating["body"] == "side_frames"]
    assert frames.groupby("motion")["frequency_hz"].min()["bounce"] > 10.0


def test_the_curve_run_returns_the_documented_outputs():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", maglev.MaglevWarning)
        r = vehicle_curve("linear", t_end=1.0, output_rate=100.0)
    n, m = len(r.t), len(r.magnet_names)
    assert m == 16
    for key in (
        "gap",
        "lateral_gap",
        "force",
        "lateral_force",
        "current",
        "voltage",
        "rail_deflection",
    ):
        assert getattr(r, key).shape == (n, m)
    assert [s["name"] for s in r.meta["sections"]] == ["tangent", "clothoid", "curve"]
    assert r.meta["sections"][1]["start"] == pytest.approx(370.0)
    assert r.meta["s"].shape == (n,)
    assert r.meta["s"][-1] - r.meta["s"][0] == pytest.approx(80 / 3.6 * r.t[-1])
    assert r.meta["total_mass"] == pytest.approx(26000.0)
    assert r.meta["car_body_acceleration"].shape == (n, 3)
    assert r.meta["midspan_deflection"].shape == (n, 23)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"magnet_model": "spline"}, r"magnet_model = 'spline': must be one of"),
        ({"speed_kmh": -5.0}, r"speed_kmh = -5\.0: must be"),
        ({"spans": "soft"}, r"spans = 'soft'"),
        ({"t_end": 40.0}, r"t_end = 40\.0 s: the car's front would leave"),
        ({"alignment": Alignment([Tangent(10.0)])}, r"alignment\.length = 10\.0 m: must exceed"),
        (
            {"overrides": {"air_spring.vertical_stiffness": -1.0}},
            r"ems_urban_car\.toml \(override\): air_spring\.vertical_stiffness = -1\.0",
        ),
    ],
)
def test_bad_input_is_refused_by_name(kwargs, match):
    args = {"magnet_model": "table"} | kwargs
    with pytest.raises(maglev.InvalidParameterError, match=match):
        vehicle_curve(**args)


def test_quasi_static_curving_balances_the_cant_deficiency():
    """On a long smooth arc the magnets' guidance forces carry m(v²/R·cos φ − g·sin φ)
    along the canted track plane (here the cant over-balances: the net pulls inwards)."""
    from maglev.scenarios.vehicle import seed000_alignment

    alignment = seed000_alignment(tangent=30.0, arc=400.0)
    r = vehicle_curve(
        "table", alignment=alignment, roughness_mm=0.0, spans="rigid", output_rate=100.0
    )
    assert r.status.completed
    v, m, phi = r.meta["speed"], r.meta["total_mass"], math.radians(4.0)
    deficiency = m * (v * v / 800.0 * math.cos(phi) - G * math.sin(phi))
    settled = r.t > r.t[-1] - 2.0
    guidance = r.lateral_force[settled].sum(axis=1).mean()
    assert guidance == pytest.approx(deficiency, rel=0.02)
    lift = r.force[settled].sum(axis=1).mean()
    assert lift == pytest.approx(m * (G * math.cos(phi) + v * v / 800.0 * math.sin(phi)), rel=1e-4)
