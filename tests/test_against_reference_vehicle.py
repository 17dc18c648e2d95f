"""Compare maglev's EMS urban car (linear magnets) with the independent NumPy model on a
straight, level guideway.

The reference (tests/reference_vehicle.py: Newton-Euler of the car body and eight side
frames in world coordinates, the air springs, anti-roll torsion springs, traction rods, LIM
thrust, linear magnets, voltage coils and state-feedback controllers written from the
equations of docs/model.md and docs/magnet_chain.md, without maglev) takes its numbers from
the vehicle parameters, the linear law and the gains.  maglev builds the same car with
``build_vehicle(load_vehicle(), magnet_model="linear")`` on ``Alignment([Tangent(80)])``.
Checks, SI units throughout:

* the oracle itself: its two right-hand sides agree; the design pose at the trim is static;
* the rates of the oracle and of maglev's core agree at tilted, displaced, spinning states
  with random currents, on smooth and on profiled rails (to 1e-12 of the largest rate), and
  only with the torsion damper on the relative angular velocity about its axis;
* (a) smooth rails, 80 km/h, 1.5 s from a perturbed start (car body 2 mm up and rolled
  1 mrad, a side frame pitched 0.3 mrad, another 0.5 mm to the left): the sensor gaps,
  currents and the car body's position and attitude of maglev dopri5 (rtol 1e-11) and SciPy
  DOP853 (rtol 1e-11) agree to 1e-8 of their excursions from the design pose;
* (b) independent random vertical profiles on both rails (1 mm peak, wavelengths 2-60 m,
  cubic not-a-knot splines through 5 cm samples on both sides), 80 km/h, 1.5 s: the gaps and
  currents of maglev dopri5 and SciPy RK45 (both rtol 1e-9; RK45, since the splines' third
  derivative jumps at every knot and DOP853 pays for it) agree to 1e-6 of their excursions.

Measured (2-core dev box): the rates agree to 4e-14 of the largest; (a) gaps 2.3e-15 m on
a 0.24 mm excursion (1e-11 relative), currents 3e-11 A on 1.3 A, car-body position 3e-14 m
on 2 mm, attitude 6e-16 on 5e-4 (all about 1e-11 relative: 1000x inside the tolerance);
(b) gaps 7.6e-12 m on 81 um and currents 5.9e-8 A on 0.6 A (1e-7 relative, 10x inside):
there the integrators' own errors set the level (maglev dopri5 at rtol 1e-9 against itself
at 1e-11: 7.0e-12 m; SciPy RK45 at 1e-9 against maglev at 1e-11: 8.6e-12 m; RK45 at 1e-10
would double the file's run time).  A modelling error shows far above these: the torsion
damper on the angle's time derivative instead of the axis rate changes the rates by 7e-7 of
the largest at the test's spinning state, a mislaid point by far more.
"""

from __future__ import annotations

import dataclasses
import math

import maglev
import numpy as np
import pytest
import reference_vehicle as rv
from maglev.guideway import Alignment, Profile, Tangent
from maglev.model import TrackRail
from maglev.vehicles import load_vehicle
from maglev.vehicles.ems import build_vehicle, rails_for

LENGTH = 80.0  # guideway [m]
START = 7.0  # car centre at t = 0 [m]
SPEED = 80.0 / 3.6  # [m/s]
SPACING = 0.05  # profile samples [m]
T_END = 1.5  # [s]
OUTPUT_RATE = 200.0  # [Hz]
SMOOTH_TOL = 1e-8  # of the excursion, case (a)
PROFILE_TOL = 1e-6  # of the excursion, case (b)
RATE_TOL = 1e-12  # of the largest rate

# The perturbed start of case (a): (body, displacement in track axes [m], axis, angle [rad]).
PERTURBATION = (
    ("car_body", (0.0, 0.0, 0.002), (1.0, 0.0, 0.0), 1e-3),
    ("bogie2_left", (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 3e-4),
    ("bogie3_right", (0.0, 5e-4, 0.0), (0.0, 0.0, 1.0), 0.0),
)


def random_profile(rng: np.random.Generator, s: np.ndarray, peak: float = 1e-3) -> np.ndarray:
    """A vertical profile [m] at ``s`` [m]: 24 sines of wavelengths 2-60 m, amplitudes
    growing with the wavelength, random phases, faded in from 13 m to 23 m (the car starts
    on flat rail), scaled to ``peak`` [m]."""
    lam = np.geomspace(2.0, 60.0, 24)
    amp = lam * rng.uniform(0.5, 1.0, lam.size)
    phase = rng.uniform(0.0, 2.0 * math.pi, lam.size)
    z = (amp[:, None] * np.sin(2 * math.pi * s[None, :] / lam[:, None] + phase[:, None])).sum(0)
    ramp = np.clip((s - 13.0) / 10.0, 0.0, 1.0)
    z *= 0.5 * (1.0 - np.cos(math.pi * ramp))
    return z * (peak / np.max(np.abs(z)))


@dataclasses.dataclass
class Case:
    model: maglev.Model
    y0m: np.ndarray  # maglev's start state
    car: rv.Car
    y0: np.ndarray  # the reference's start state


def _perturb(builder, name, shift, axis, angle, w=(0.0, 0.0, 0.0), v=(0.0, 0.0, 0.0)) -> None:
    for k, body in enumerate(builder.bodies):
        if body.name == name:
            j = body.joint
            h = 0.5 * angle
            q = (math.cos(h), *(math.sin(h) * np.asarray(axis)))
            builder.bodies[k] = dataclasses.replace(
                body,
                joint=dataclasses.replace(
                    j,
                    position=tuple(np.add(j.position, shift)),
                    orientation=q,
                    angular_velocity=w,
                    velocity=v,
                ),
            )
            return
    raise KeyError(name)


def make_case(profiles: bool, perturbation=PERTURBATION, spin: bool = False) -> Case:
    """The car on the tangent, smooth or with random profiles (seed 2024), its start
    perturbed by ``perturbation`` (with body rates if ``spin``), in both models."""
    p = load_vehicle()
    vehicle = build_vehicle(p, magnet_model="linear", start=START, speed=SPEED)
    b = vehicle.builder
    b.guideway = Alignment([Tangent(LENGTH)])
    refs = (None, None)
    if profiles:
        s = np.arange(int(round(LENGTH / SPACING)) + 1) * SPACING
        rng = np.random.default_rng(2024)
        zl, zr = random_profile(rng, s), random_profile(rng, s)
        left, right = p.lateral_positions
        b.add(
            TrackRail("left", lateral=left, vertical_profile=Profile(s, zl)),
            TrackRail("right", lateral=right, vertical_profile=Profile(s, zr)),
        )
        refs = (rv.RailProfile(0.0, SPACING, zl), rv.RailProfile(0.0, SPACING, zr))
    else:
        b.add(*rails_for(p))
    spins = np.random.default_rng(7)
    for name, shift, axis, angle in perturbation:
        w = tuple(spins.normal(0.0, 0.03, 3)) if spin else (0.0, 0.0, 0.0)
        v = tuple(spins.normal(0.0, 0.01, 3)) if spin else (0.0, 0.0, 0.0)
        _perturb(b, name, shift, axis, angle, w, v)
    model = b.build()
    y0m = vehicle.initial_state(model)
    car = rv.car_from_params(
        p, vehicle.law, vehicle.trim.gains, start=START, speed=SPEED, profiles=refs
    )
    return Case(model, y0m, car, rv.from_track_state(model.state_names, y0m, 0.0, car))


def reference_start(car: rv.Car, perturbation=PERTURBATION) -> np.ndarray:
    """The perturbed start built in the reference's own terms."""
    y = rv.design_state(car)
    order = ["car_body"] + [f"bogie{k}_{side}" for k in range(1, 5) for side in ("left", "right")]
    for name, shift, axis, angle in perturbation:
        body = order.index(name)
        y[rv.POS][3 * body : 3 * body + 3] += shift
        y = rv.rotated(y, body, axis, angle)
    return y


def to_maglev_rate(y: np.ndarray, dy: np.ndarray, names: list[str], speed: float) -> np.ndarray:
    """The reference's rate ``dy`` at ``y`` in maglev's layout: positions relative to the
    track frame (rate ``v - V e_x``), quaternion rates as they are, body-axes velocities
    whose rate is the spatial acceleration ``R^T a - w x v_b``."""
    index = {n: k for k, n in enumerate(names)}
    bodies = ["car_body"] + [n[:-2] for n in names if n.endswith(".x") and n[:-2] != "car_body"]
    out = np.empty(len(names))
    rot = rv.rotations(y[rv.QUAT].reshape(rv.N_BODY, 4))
    vel = y[rv.VEL].reshape(rv.N_BODY, 3)
    acc = dy[rv.VEL].reshape(rv.N_BODY, 3)
    w = y[rv.OMEGA].reshape(rv.N_BODY, 3)
    for b, name in enumerate(bodies):
        vb = rot[b].T @ vel[b]
        parts = {
            "xyz": vel[b] - (speed, 0.0, 0.0),
            ("qw", "qx", "qy", "qz"): dy[rv.QUAT].reshape(rv.N_BODY, 4)[b],
            ("wx", "wy", "wz"): dy[rv.OMEGA].reshape(rv.N_BODY, 3)[b],
            ("vx", "vy", "vz"): rot[b].T @ acc[b] - np.cross(w[b], vb),
        }
        for keys, values in parts.items():
            for key, value in zip(keys, values, strict=True):
                out[index[f"{name}.{key}"]] = value
    cur = [k for k, n in enumerate(names) if n.endswith(".current")]
    out[cur] = dy[rv.CUR]
    return out


@pytest.fixture(scope="module")
def smooth() -> Case:
    return make_case(profiles=False)


@pytest.fixture(scope="module")
def profiled() -> Case:
    return make_case(profiles=True, perturbation=())


def t_eval() -> np.ndarray:
    return np.arange(int(round(T_END * OUTPUT_RATE)) + 1) / OUTPUT_RATE


def test_the_start_states_agree(smooth):
    # maglev's perturbed joints read into the reference equal the reference's own
    # perturbation of its design pose.
    np.testing.assert_allclose(smooth.y0, reference_start(smooth.car), rtol=0, atol=1e-14)


def test_the_design_pose_is_static_in_the_reference():
    case = make_case(profiles=False, perturbation=())
    dy = rv.rhs(0.0, case.y0, case.car)
    # At rest relative to the track frame, every acceleration, angular acceleration and
    # current rate vanishes: the trim carries the car by the linear law's f0.
    assert np.max(np.abs(dy[rv.VEL])) < 1e-11
    assert np.max(np.abs(dy[rv.OMEGA])) < 1e-11
    assert np.max(np.abs(dy[rv.CUR])) < 1e-11
    np.testing.assert_allclose(dy[rv.POS].reshape(-1, 3), [[SPEED, 0.0, 0.0]] * 9, atol=0)


@pytest.mark.parametrize("profiles", [False, True], ids=["smooth", "profiled"])
def test_fast_rhs_equals_plain_rhs(profiles):
    case = make_case(profiles=profiles, spin=True)
    y = case.y0.copy()
    y[rv.CUR] += np.random.default_rng(3).normal(0.0, 0.5, 16)
    for t in (0.0, 0.4):
        fast, plain = rv.rhs(t, y, case.car), rv.rhs_plain(t, y, case.car)
        np.testing.assert_allclose(fast, plain, rtol=0, atol=1e-13 * np.abs(plain).max())


@pytest.mark.parametrize("profiles", [False, True], ids=["smooth", "profiled"])
def test_rates_match_maglev_derivative(profiles):
    case = make_case(profiles=profiles, spin=True)
    rng = np.random.default_rng(5)
    ym = case.y0m.copy()
    cur = [k for k, n in enumerate(case.model.state_names) if n.endswith(".current")]
    ym[cur] += rng.normal(0.0, 0.5, len(cur))
    for t in (0.0, 0.3):
        y = rv.from_track_state(case.model.state_names, ym, t, case.car)
        ref = to_maglev_rate(y, rv.rhs(t, y, case.car), case.model.state_names, SPEED)
        got = np.asarray(case.model.derivative(t, ym))
        scale = np.abs(ref).max()
        np.testing.assert_allclose(got, ref, rtol=0, atol=RATE_TOL * scale, err_msg=f"t = {t}")


def test_the_torsion_damper_acts_on_the_axis_rate():
    # The comparison above can tell the two readings of the torsion damper's rate apart:
    # with the time derivative of the angle (docs/model.md writes d*phi') the rates of the
    # pitched, spinning side frame differ from maglev's by far more than the tolerance;
    # maglev damps the relative angular velocity about the axis (src/multibody/elements.rs).
    case = make_case(profiles=False, spin=True)
    car = dataclasses.replace(case.car, torsion_rate="angle")
    ref = to_maglev_rate(case.y0, rv.rhs(0.0, case.y0, car), case.model.state_names, SPEED)
    got = np.asarray(case.model.derivative(0.0, case.y0m))
    assert np.abs(got - ref).max() > 1e3 * RATE_TOL * np.abs(ref).max()


def _excursion(values: np.ndarray, design) -> float:
    return float(np.max(np.abs(np.asarray(values) - design)))


def _both(case, rtol: float, atol: float, method: str, reference_atol: float):
    """maglev's DOPRI5 run of ``case`` and the reference's SciPy run (``method``)."""
    r = maglev.simulate(
        case.model,
        t_end=T_END,
        dt=1e-3,
        output_rate=OUTPUT_RATE,
        method="dopri5",
        rtol=rtol,
        atol=atol,
        y0=case.y0m,
    )
    assert r.status.completed
    return r, rv.solve(case.car, case.y0, T_END, t_eval(), method, rtol, reference_atol)


def test_perturbed_start_on_smooth_rails_matches_reference(smooth):
    r, sol = _both(smooth, 1e-11, 1e-14, "DOP853", 1e-13)
    np.testing.assert_allclose(r.t, sol.t, rtol=0, atol=1e-12)
    car = smooth.car
    design_pos = (START + SPEED * sol.t[:, None]) * [1.0, 0.0, 0.0] + [0.0, 0.0, car.body_z]
    checks = {
        "gap": (r.gap, sol.gap, car.c_ref),
        "current": (r.current, sol.current, car.i0),
        "body position": (r.bodies["car_body"]["position"], sol.body_position(0), design_pos),
        "body attitude": (r.bodies["car_body"]["quaternion"], sol.body_quaternion(0), [1, 0, 0, 0]),
    }
    for label, (got, ref, design) in checks.items():
        excursion = _excursion(ref, design)
        diff = float(np.max(np.abs(np.asarray(got) - ref)))
        assert diff <= SMOOTH_TOL * excursion, f"{label}: {diff:.3e} on {excursion:.3e}"
    # Not vacuous: the side frame's pitch moves its gaps by > 0.1 mm, the coils by > 0.5 A,
    # the body heaves 2 mm and rolls, and a lateral offset loads the guidance.
    assert _excursion(sol.gap, car.c_ref) > 1e-4
    assert _excursion(sol.current, car.i0) > 0.5
    assert np.max(np.abs(r.lateral)) > 1e-4
    # Linear regime of the chopper: no voltage reaches the supply.
    assert np.max(np.abs(r.voltage)) < car.supply


def test_random_rail_profiles_match_reference(profiled):
    r, sol = _both(profiled, 1e-9, 1e-12, "RK45", 1e-12)
    car = profiled.car
    for label, got, ref, design in (
        ("gap", r.gap, sol.gap, car.c_ref),
        ("current", r.current, sol.current, car.i0),
    ):
        excursion = _excursion(ref, design)
        diff = float(np.max(np.abs(np.asarray(got) - ref)))
        assert diff <= PROFILE_TOL * excursion, f"{label}: {diff:.3e} on {excursion:.3e}"
    # The rails move the gaps by tens of um and left and right differ (independent rails).
    assert _excursion(sol.gap, car.c_ref) > 3e-5
    left = [k for k, n in enumerate(r.magnet_names) if "_left_" in n]
    right = [k for k, n in enumerate(r.magnet_names) if "_right_" in n]
    assert np.max(np.abs(sol.gap[:, left] - sol.gap[:, right])) > 1e-5
