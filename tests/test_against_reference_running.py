"""Compare maglev's conveyor running over irregular rails against the independent NumPy model.

The reference (tests/reference_secondary.py: Kane's equations of the car body and, with the
secondary suspension, its four magnet bodies on guides, written without maglev; rail
profiles interpolated by SciPy's not-a-knot ``CubicSpline``) reads the spec that
``conveyor_running`` builds (design, rails with their vertical profiles from seed 0,
constant 3 mm reference, control on from t = 0) and starts from the same levitated state at
x = 1 m, 3 m/s.  A 12 m guideway (10.4 m of travel, 3.46 s), 100 Hz samples, SI units:

* the spline: the reference's lookups equal ``CubicSpline``'s, pass through the samples and
  reproduce a cubic (not-a-knot), and refuse to extrapolate;
* the right-hand sides of the oracle and of maglev's core agree at off-nominal states on
  the irregular rails (tilted, spinning, off-centre in x, both models);
* the run: maglev RK4 at dt = 0.1 ms within 1 um on the corner gaps and 1e-3 m/s^2 on the
  car-body vertical acceleration at sensor 1 of SciPy RK45 (rtol 1e-8, atol 1e-11), with
  and without the secondary suspension (k = 25 kN/m); maglev dopri5 at rtol 1e-10 within
  1 nm (the models, not the integrators, compared).

RK45 rather than DOP853 for the reference: the cubic spline's third derivative jumps at
every knot (1 cm, every 3.3 ms at 3 m/s, for each of the 20 or 24 gap points), which costs the
8th-order method more steps than the 5th-order one for the same accuracy.  Measured: RK4
within 0.01 nm on the gaps and 1e-6 m/s^2 on the acceleration (peaks 0.41 and 1.78 m/s^2
with and without the suspension), so the tolerances leave a wide margin.
"""

from __future__ import annotations

import math

import maglev
import numpy as np
import pytest
import reference_secondary as rs
import scipy.interpolate
from maglev.scenarios import ConveyorDesign
from maglev.scenarios.running import START_X, rail_profiles, running_model, sensor_points

LENGTH = 12.0  # guideway [m]
SPEED = 3.0  # [m/s]
SEED = 0
K_SECONDARY = 25e3  # N/m
OUTPUT_RATE = 100.0  # Hz
GAP_TOL = 1e-6  # m
ACC_TOL = 1e-3  # m/s^2
MODEL_GAP_TOL = 1e-9  # m
REFERENCE = ("RK45", 1e-8, 1e-11)
CASES = {"secondary": K_SECONDARY, "rigid": None}


def running_case(stiffness: float | None, length: float = LENGTH):
    """The spec, model and levitated initial state that ``conveyor_running`` builds."""
    design = ConveyorDesign(secondary_stiffness=stiffness)
    profiles = rail_profiles(length, seed=SEED)
    model, builder, y0, _ = running_model(design, profiles, SPEED)
    return builder.spec(), model, y0, profiles


def to_maglev(y: np.ndarray, p: rs.Params) -> np.ndarray:
    """Reference state -> maglev's ``[q | v | x]`` (car velocity in body axes)."""
    rot = rs.quat_matrix(y[rs.QUAT])
    return np.concatenate(
        (
            y[0:7],
            y[rs.s_slice(p)],
            y[rs.OMEGA],
            rot.T @ y[rs.VEL],
            y[rs.sd_slice(p)],
            y[rs.cur_slice(p)],
        )
    )


def rate_to_maglev(y: np.ndarray, dy: np.ndarray, p: rs.Params) -> np.ndarray:
    """Reference ``dy/dt`` -> maglev's (d/dt of the body-axes velocity: R^T a - w x v_b)."""
    rot = rs.quat_matrix(y[rs.QUAT])
    vb = rot.T @ y[rs.VEL]
    return np.concatenate(
        (
            dy[0:7],
            dy[rs.s_slice(p)],
            dy[rs.OMEGA],
            rot.T @ dy[rs.VEL] - np.cross(y[rs.OMEGA], vb),
            dy[rs.sd_slice(p)],
            dy[rs.cur_slice(p)],
        )
    )


class Case:
    """One running case on both sides."""

    def __init__(self, stiffness: float | None) -> None:
        self.stiffness = stiffness
        self.spec, self.model, self.y0_maglev, self.profiles = running_case(stiffness)
        self.run = maglev.scenarios.conveyor_running(
            speed=SPEED,
            secondary_stiffness=stiffness,
            irregularity_seed=SEED,
            length=LENGTH,
            dt=1e-4,
            output_rate=OUTPUT_RATE,
        )
        # The start state conveyor_running trimmed to the rails (trim_to_rails).
        self.y0_maglev = np.asarray(self.run.state[0])
        self.t = np.asarray(self.run.t)
        self.params = rs.from_spec(self.spec, t_end=float(self.t[-1]))
        self.y0 = rs.from_joint_state(self.y0_maglev, self.params)
        method, rtol, atol = REFERENCE
        self.ref = rs.solve(self.params, method, rtol, atol, t_eval=self.t, y0=self.y0)
        point = sensor_points()["sensor1"]
        self.ref_acc = np.array(
            [
                rs.point_acceleration(t, y, self.params, point)[2]
                for t, y in zip(self.t, self.ref.y, strict=True)
            ]
        )


@pytest.fixture(scope="module", params=list(CASES))
def case(request) -> Case:
    return Case(CASES[request.param])


def _max_err(got, ref, t) -> tuple[float, str]:
    err = np.abs(np.asarray(got) - ref)
    k = np.unravel_index(np.argmax(err), err.shape)
    where = f"at t = {t[k[0]]:.2f} s" + (f", corner {k[1]}" if err.ndim == 2 else "")
    return float(err.max()), where


def test_reference_spline_is_scipys_not_a_knot_spline():
    rng = np.random.default_rng(3)
    values = rng.normal(scale=1e-4, size=50)
    prof = rs.RailProfile(0.5, 0.01, values)
    knots = 0.5 + 0.01 * np.arange(50)
    spline = scipy.interpolate.CubicSpline(knots, values, bc_type="not-a-knot")
    s = np.concatenate((knots, rng.uniform(knots[0], knots[-1], size=500)))
    z, dz = prof.eval(s)
    np.testing.assert_allclose(z, spline(s), rtol=0, atol=1e-17)
    np.testing.assert_allclose(dz, spline(s, 1), rtol=0, atol=1e-14)
    np.testing.assert_allclose(prof.eval(knots)[0], values, rtol=0, atol=1e-18)
    # Not-a-knot reproduces a cubic (a natural spline would not, at the ends).
    cubic = np.polynomial.Polynomial([1e-4, -2e-4, 3e-4, -5e-4])
    exact = rs.RailProfile(0.0, 0.1, cubic(np.arange(12) * 0.1))
    x = np.linspace(0.0, 1.1, 101)
    np.testing.assert_allclose(exact.eval(x)[0], cubic(x), rtol=0, atol=1e-17)
    np.testing.assert_allclose(exact.eval(x)[1], cubic.deriv()(x), rtol=0, atol=1e-16)
    for outside in (0.5 - 1e-9, knots[-1] + 1e-9, math.nan):
        with pytest.raises(rs.OffProfile):
            prof.eval(np.array([outside]))


@pytest.mark.parametrize("name", list(CASES))
def test_spec_has_the_scenario_rails(name):
    spec, model, _, profiles = running_case(CASES[name])
    r = maglev.scenarios.conveyor_running(
        secondary_stiffness=CASES[name], length=LENGTH, t_end=1e-3, dt=1e-3
    )
    assert r.state_names == model.state_names
    for rail in spec["rails"]:
        side = rail["name"]
        vp = rail["vertical_profile"]
        ref_profile = r.meta["profiles"][side]
        np.testing.assert_array_equal(vp["values"], ref_profile.z)
        np.testing.assert_array_equal(profiles[side].z, ref_profile.z)
        np.testing.assert_allclose(
            vp["s0"] + vp["spacing"] * np.arange(len(vp["values"])),
            ref_profile.s,
            rtol=0,
            atol=1e-12,
        )
    p = rs.from_spec(spec)
    assert p.n_guide == (0 if CASES[name] is None else 4)
    assert p.has_profiles


@pytest.mark.parametrize("name", list(CASES))
def test_levitated_state_is_static_on_flat_rails(name):
    """The reference's own physics: with the profiles removed, maglev's trimmed start state
    has no acceleration and no current rate (and the x speed is kept)."""
    spec, _, y0m, _ = running_case(CASES[name])
    flat = {**spec, "rails": [{**r, "vertical_profile": None} for r in spec["rails"]]}
    p = rs.from_spec(flat)
    assert not p.has_profiles
    y = rs.from_joint_state(y0m, p)
    dy = rs.rhs(0.0, y, p)
    assert dy[0] == SPEED
    np.testing.assert_allclose(dy[7:], 0.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(rs.sensor_gaps(y, p)[0], 3e-3, rtol=0, atol=1e-15)


def perturbed_states(p: rs.Params, y0: np.ndarray, n: int = 6) -> list[np.ndarray]:
    """Off-nominal states along the irregular rails: tilted, spinning, moving in every
    direction, off-centre guides and currents."""
    rng = np.random.default_rng(11)
    out = []
    for _ in range(n):
        y = y0.copy()
        y[0] = rng.uniform(1.0, LENGTH - 1.0)
        y[1] = rng.normal(scale=1e-3)
        y[2] += rng.normal(scale=3e-4)
        q = np.array([1.0, *rng.normal(scale=1e-3, size=3)])
        y[rs.QUAT] = q / np.linalg.norm(q)
        y[rs.VEL] += rng.normal(scale=0.05, size=3)
        y[rs.OMEGA] = rng.normal(scale=0.1, size=3)
        y[rs.s_slice(p)] += rng.normal(scale=3e-4, size=p.n_guide)
        y[rs.sd_slice(p)] = rng.normal(scale=0.02, size=p.n_guide)
        y[rs.cur_slice(p)] += rng.normal(scale=1.0, size=p.n_mag)
        out.append(y)
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_rhs_matches_maglev_derivative_on_irregular_rails(name):
    spec, model, y0m, _ = running_case(CASES[name])
    p = rs.from_spec(spec)
    flat = rs.from_spec({**spec, "rails": [{**r, "vertical_profile": None} for r in spec["rails"]]})
    for k, y in enumerate(perturbed_states(p, rs.from_joint_state(y0m, p))):
        dy = rs.rhs(0.5, y, p)
        np.testing.assert_allclose(
            dy, rs.rhs_plain(0.5, y, p), rtol=0, atol=1e-10 * np.abs(dy).max(), err_msg=str(k)
        )
        ref = rate_to_maglev(y, dy, p)
        got = np.asarray(model.derivative(0.5, to_maglev(y, p)))
        scale = np.abs(ref).max()
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * scale, err_msg=f"state {k}")
        # The profiles matter at this state (the check is not vacuous).
        assert np.abs(rate_to_maglev(y, rs.rhs(0.5, y, flat), p) - ref).max() > 1e-3 * scale


def test_rk4_running_matches_reference(case):
    r = case.run
    assert r.n_steps == round(case.t[-1] / 1e-4)
    assert not [e for e in r.events if e.kind in ("rail_contact", "collision", "unstable")]
    assert np.all(np.isfinite(case.ref.gap))
    gap_err, where = _max_err(r.gap, case.ref.gap, case.t)
    assert gap_err <= GAP_TOL, f"max gap error {gap_err * 1e6:.4f} um {where}"
    acc = r.meta["sensor_acceleration"][:, 0]
    acc_err, where = _max_err(acc, case.ref_acc, case.t)
    assert acc_err <= ACC_TOL, f"max acceleration error {acc_err:.3e} m/s^2 {where}"


def test_running_comparison_is_not_vacuous(case):
    """The rails move the gaps and shake the car body: the reference's gaps leave nominal by
    tens of um and its car-body acceleration reaches 0.1 m/s^2, all along the run."""
    dev = np.abs(case.ref.gap - 3e-3)
    assert dev.max() > 2e-5
    assert np.abs(case.ref_acc).max() > 0.1
    late = case.t > case.t[-1] - 1.0
    assert dev[late].max() > 1e-5
    # The reference car has travelled the guideway at the speed it started with.
    np.testing.assert_allclose(case.ref.y[-1, 0], START_X + SPEED * case.t[-1], rtol=0, atol=1e-3)


def test_dopri5_running_matches_reference_model(case):
    # conveyor_running takes no tolerances: simulate its model (same spec and start) directly.
    r = maglev.simulate(
        case.model,
        t_end=float(case.t[-1]),
        dt=1e-4,
        output_rate=OUTPUT_RATE,
        method="dopri5",
        rtol=1e-10,
        atol=1e-13,
        y0=case.y0_maglev,
    )
    np.testing.assert_allclose(r.t, case.t, rtol=0, atol=1e-9)
    gap_err, where = _max_err(r.gap, case.ref.gap, case.t)
    assert gap_err <= MODEL_GAP_TOL, f"max gap error {gap_err * 1e9:.4f} nm {where}"
