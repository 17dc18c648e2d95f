"""Tests of maglev.digital (the discrete-time model of sampled levitation loops) against
closed forms, SciPy, and the core's sampled simulation of the conveyor and of one corner.

Units SI (m, s, A, V, rad). Runs start at the levitated trim with a constant 3 mm
reference and the controllers on from t = 0, so that nothing but the perturbation, the
sampling and the sensor noise moves the vehicle.
"""

from __future__ import annotations

import itertools
import math

import maglev
import numpy as np
import pytest
import scipy.linalg
import scipy.signal
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st
from maglev import digital, linear
from maglev.control import Reference, closed_loop_poles, lqr
from maglev.scenarios import ConveyorDesign, liftoff_model

COILS = ("current", "voltage")


# --------------------------------------------------------------------------------------------
# helpers: models, runs, reading the controller's measurement back from its command
# --------------------------------------------------------------------------------------------
def levitated_conveyor(design: ConveyorDesign, gap_offset: float = 0.0):
    """The rigid conveyor with a constant reference, control on from 0, and its trim with
    every gap raised by ``gap_offset`` [m] (a pure heave offset)."""
    ref = Reference((0.0,), (design.gap_nominal,))
    model = design.builder(ref, on_time=0.0, off_time=None).build()
    y = design.levitated_state(model)
    y[list(model.state_names).index("conveyor.z")] -= gap_offset
    return model, y


def one_corner(design: ConveyorDesign, gap_offset: float = 0.0):
    """One corner as a 1-DOF model: a body of the corner mass on a vertical prismatic joint
    under a rail, one magnet (one segment) with the design's law, coil and controller; its
    trim with the gap raised by ``gap_offset`` [m]."""
    ref = Reference((0.0,), (design.gap_nominal,))
    b = maglev.ModelBuilder()
    b.add(
        maglev.Rail("rail"),
        maglev.Body(
            "corner",
            design.corner_mass,
            np.eye(3),
            joint=maglev.PrismaticJoint(
                (0.0, 0.0, 1.0), initial_position=-design.gap_nominal - gap_offset
            ),
        ),
        maglev.Magnet(
            "magnet",
            "corner",
            "rail",
            (0.0, 0.0, 0.0),
            design.magnet_law(),
            length=design.pole_length,
            n_segments=1,
            driver=design.coil_part(),
            controller=design.controller(ref, 0.0, None),
            initial_current=design.equilibrium_current,
        ),
    )
    model = b.build()
    y = np.array(model.initial_state())
    for k, name in enumerate(model.state_names):
        if name.endswith((".held_command", ".pending_command")):
            y[k] = design.equilibrium_command
    return model, y


def measured_gap(design: ConveyorDesign, r: maglev.Result) -> np.ndarray:
    """The gap [m] the sampled controllers read, recovered from their held commands.

    RK4 records an output at a sample instant after the sample, so without delay the
    recorded command is the one just computed from the state recorded with it: invert the
    control law for the gap (the gap rate and current are read without noise)."""
    i0, c_ref = design.equilibrium_current, design.gap_nominal
    if design.coil == "voltage":
        g = design.voltage_gains
        rest = design.coil_resistance * i0 - r.current_ref
        rest = rest - g.k_gap_rate * r.gap_rate - g.k_current * (r.current - i0)
        return c_ref + rest / g.k_gap
    g = design.gains
    return c_ref + (r.current_ref - i0 - g.k_d * r.gap_rate) / g.k_p


def states_at_samples(design: ConveyorDesign, r: maglev.Result, delay: bool) -> np.ndarray:
    """The discrete state w[k] = [Δc, Δċ, Δi (, pending)] of magnet 0 from a run whose
    outputs are the sample instants; with the delay the held command recorded at kT is the
    command acting over [kT, (k+1)T), the model's pending p[k]."""
    cols = [
        r.gap[:, 0] - design.gap_nominal,
        r.gap_rate[:, 0],
        r.current[:, 0] - design.equilibrium_current,
    ]
    if delay:
        cols.append(r.current_ref[:, 0] - design.equilibrium_command)
    return np.column_stack(cols)


def fitted_poles(w: np.ndarray, n_fit: int) -> np.ndarray:
    """Eigenvalues of the least-squares one-step map w[k+1] = M w[k] over k < n_fit."""
    x0, x1 = w[:n_fit].T, w[1 : n_fit + 1].T
    return np.linalg.eigvals(x1 @ np.linalg.pinv(x0))


def dominant(z: np.ndarray) -> complex:
    """The pole of largest |z| (of a pair, the one with positive imaginary part)."""
    k = np.flatnonzero(np.isclose(np.abs(z), np.abs(z).max(), rtol=1e-9))
    return complex(z[k[np.argmax(z[k].imag)]])


def std_standard_error(s: digital.SampledLoop, n: int, stride: int) -> float:
    """Relative standard error of the sample standard deviation of n gap samples taken every
    ``stride`` sample periods from the stationary loop: √(Σ_j ρ_j² / (2n)) over all lags j,
    with the autocorrelation ρ_j = (Aʲ P)₀₀ / P₀₀ from the model."""
    p = s.covariance(1.0)
    a = np.linalg.matrix_power(s.a_closed, stride)
    m, total = p.copy(), 1.0
    for _ in range(4 * n):
        m = a @ m
        rho = m[0, 0] / p[0, 0]
        total += 2.0 * rho * rho
        if abs(rho) < 1e-8:
            break
    return math.sqrt(total / (2.0 * n))


# --------------------------------------------------------------------------------------------
# the continuous loop and the discretisation against closed forms and SciPy
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("coil", COILS)
def test_continuous_loop_poles_are_the_designs(coil):
    d = ConveyorDesign(coil=coil)
    loop = digital.corner_loop(d)
    if coil == "voltage":
        expected = d.voltage_gains.poles
    else:
        _, k_c, k_i = d.magnet_law().gains(d.equilibrium_current, d.gap_nominal)
        expected = closed_loop_poles(d.corner_mass, k_c, k_i, d.gains, d.driver_cutoff)
    np.testing.assert_allclose(np.sort_complex(loop.poles), np.sort_complex(expected), rtol=1e-12)
    assert loop.stable


def test_pd_loop_gain_is_the_closed_form_transfer_function():
    """L(s) = (k_i/m)(k_p + k_d s) ω_c / ((s + ω_c)(s² − k_c/m)), the PD loop broken at the
    current command (negative-feedback sign)."""
    d = ConveyorDesign()
    m, wc = d.corner_mass, d.driver_cutoff
    _, k_c, k_i = d.magnet_law().gains(d.equilibrium_current, d.gap_nominal)
    kp, kd = d.gains.k_p, d.gains.k_d
    w = np.geomspace(0.1, 1e5, 57)
    s = 1j * w
    expected = (k_i / m) * (kp + kd * s) * wc / ((s + wc) * (s * s - k_c / m))
    np.testing.assert_allclose(digital.corner_loop(d).loop_gain(w), expected, rtol=1e-12)


def test_lqr_loops_keep_kalmans_guarantees():
    """An LQR state feedback (diagonal Q, scalar R) broken at the plant input has
    |1 + L(jω)| ≥ 1 at every ω, hence a phase margin ≥ 60°. The voltage controller is such
    a loop, and so is the PD on the corner with an ideal driver (its gains are LQR on that
    model); the 500 rad/s driver lag of the real loop costs part of the margin (48.5°)."""
    d = ConveyorDesign(coil="voltage")
    c = ConveyorDesign()
    _, k_c, k_i = c.magnet_law().gains(c.equilibrium_current, c.gap_nominal)
    a, b = maglev.control.corner_model(c.corner_mass, k_c, k_i)
    ideal = digital.CornerLoop(a, b, [-c.gains.k_p, -c.gains.k_d], ("gap", "gap_rate"))
    w = np.geomspace(1e-2, 1e5, 3000)
    for loop in (digital.corner_loop(d), ideal):
        assert np.min(np.abs(1.0 + loop.loop_gain(w))) >= 1.0 - 1e-9
        assert loop.margins().phase_margin_deg >= 60.0
    assert 40.0 < digital.corner_loop(c).margins().phase_margin_deg < 60.0


@settings(max_examples=15, deadline=None)
@given(
    period=st.floats(1e-5, 5e-3),
    coil=st.sampled_from(COILS),
)
def test_zoh_is_scipys_cont2discrete(period, coil):
    loop = digital.corner_loop(ConveyorDesign(coil=coil))
    phi, gamma = digital.zoh(loop.a, loop.b, period)
    ref = scipy.signal.cont2discrete(
        (loop.a, loop.b, np.eye(3), np.zeros((3, 1))), period, method="zoh"
    )
    np.testing.assert_allclose(phi, ref[0], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(gamma, ref[1], rtol=1e-10, atol=1e-16)


@settings(max_examples=15, deadline=None)
@given(
    period=st.floats(1e-5, 5e-3),
    coil=st.sampled_from(COILS),
    delay=st.booleans(),
)
def test_sampled_poles_are_the_roots_of_one_plus_loop_gain(period, coil, delay):
    """Independently of the augmented matrix: with L₀(z) = b(z)/a(z) from scipy's ss2tf of
    (Φ, Γ, F), the closed-loop poles are the roots of a + b, or with the delay
    (L = z⁻¹ L₀) of z·a + b."""
    s = digital.corner_loop(ConveyorDesign(coil=coil)).sampled(period, delay)
    num, den = scipy.signal.ss2tf(s.phi, s.gamma, s.loop.feedback[None, :], [[0.0]])
    num, den = np.ravel(num), np.ravel(den)
    if delay:
        den = np.concatenate([den, [0.0]])
    num = np.concatenate([np.zeros(den.size - num.size), num])
    expected = np.roots(den + num)
    got = s.poles
    assert got.size == expected.size
    for z in expected:
        assert np.min(np.abs(got - z)) <= 1e-6 * max(1.0, abs(z))
    assert s.stable == bool(np.all(np.abs(expected) < 1.0))


@pytest.mark.parametrize("coil", COILS)
def test_sampled_poles_tend_to_the_continuous_ones(coil):
    """ln(z)/T → the continuous poles as T → 0, the error O(T): halving T halves it
    (measured ratios 1.92 … 1.99 and 2.04 … 2.00; 1.4 % and 1.2 % at T = 50 µs)."""
    loop = digital.corner_loop(ConveyorDesign(coil=coil))
    errors = []
    for period in (4e-4, 2e-4, 1e-4, 5e-5):
        s_poles = loop.sampled(period).s_poles
        errors.append(max(np.min(np.abs(s_poles - p)) / abs(p) for p in loop.poles))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert errors[-1] < 0.02
    np.testing.assert_allclose(ratios, 2.0, atol=0.1)


# --------------------------------------------------------------------------------------------
# B1: the sampled simulation tends to the continuous one, error ∝ T
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("coil", COILS)
def test_sampled_run_tends_to_the_continuous_run_with_error_proportional_to_period(coil):
    """A 0.1 mm heave offset from the trim, 0.3 s. The held command lags the continuous one
    by T/2 on average, so the gap error is first order in T: halving T halves it. Measured
    ratios 2.046, 2.022, 2.011 (current) and 1.999, 2.000, 2.000 (voltage); the O(T²) terms
    shift a ratio by O(ω T) ≲ 0.2 at T = 1 ms; band 2 ± 0.15. RK4 at 62.5 µs (a divisor of
    every T) keeps the integration error (< 1e-12 m) far below the smallest sampling error
    (0.36 µm). The linear model predicts each error: the max of |w_T[k] − e^{A_cl kT} x0|
    agrees with the simulation to 0.9 % (current) and 0.6 % (voltage), the size of the
    nonlinearity at 0.1 mm of 5.4 mm (c + c_pm); asserted to 3 %."""
    offset, t_end, dt = 1e-4, 0.3, 6.25e-5
    periods = (1e-3, 5e-4, 2.5e-4, 1.25e-4)
    cont = ConveyorDesign(coil=coil)
    model, y = levitated_conveyor(cont, offset)
    r0 = maglev.simulate(model, t_end=t_end, dt=dt, y0=y)
    loop = digital.corner_loop(cont)
    x0 = np.array([offset, 0.0, 0.0])
    step = scipy.linalg.expm(loop.closed_loop * (r0.t[1] - r0.t[0]))
    x_cont = np.empty((r0.t.size, 3))
    x_cont[0] = x0
    for k in range(1, r0.t.size):
        x_cont[k] = step @ x_cont[k - 1]
    errors = []
    for period in periods:
        d = ConveyorDesign(coil=coil, sample_period=period)
        model, y = levitated_conveyor(d, offset)
        r = maglev.simulate(model, t_end=t_end, dt=dt, y0=y)
        assert not r.events
        np.testing.assert_array_equal(r.t, r0.t)
        errors.append(float(np.max(np.abs(r.gap - r0.gap))))
        stride = round(1e-3 / period)
        w = loop.sampled(period).response(x0, round(t_end / period))[::stride]
        predicted = float(np.max(np.abs(w[:, 0] - x_cont[:, 0])))
        assert errors[-1] == pytest.approx(predicted, rel=0.03)
    assert all(a > b for a, b in itertools.pairwise(errors))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    np.testing.assert_allclose(ratios, 2.0, atol=0.15)
    assert r0.gap[-1, 0] == pytest.approx(cont.gap_nominal, abs=1e-9)


# --------------------------------------------------------------------------------------------
# B2: phase margins of the sampled loop
# --------------------------------------------------------------------------------------------
@settings(max_examples=12, deadline=None)
@given(
    period=st.floats(2e-5, 1e-3),
    coil=st.sampled_from(COILS),
)
def test_one_sample_delay_lowers_the_phase_margin_by_crossover_times_period(period, coil):
    """z⁻¹ has |z⁻¹| = 1 and phase −ωT at every ω: the crossover stays and the margin drops
    by exactly ω_c T. The delayed loop is evaluated from its own augmented state space, not
    as z⁻¹ L, so this checks the augmentation and the crossover search."""
    loop = digital.corner_loop(ConveyorDesign(coil=coil))
    m0 = loop.sampled(period).margins()
    m1 = loop.sampled(period, delay=True).margins()
    assert m1.crossover == pytest.approx(m0.crossover, rel=1e-10)
    assert m0.phase_margin - m1.phase_margin == pytest.approx(m0.crossover * period, abs=1e-9)
    w = np.geomspace(1.0, 0.99 * math.pi / period, 50)
    np.testing.assert_allclose(
        np.abs(loop.sampled(period, True).loop_gain(w)),
        np.abs(loop.sampled(period).loop_gain(w)),
        rtol=1e-9,
    )


@pytest.mark.parametrize("coil", COILS)
def test_zero_order_hold_costs_half_a_period_of_phase_at_crossover(coil):
    """For small T the hold acts like a delay T/2: L_T(e^{jωT}) = L(jω) e^{−jωT/2} (1 +
    O((ωT)²)), aliasing included (|L| falls like 1/ω² above crossover). So the sampled
    margin is the continuous one less ω_c T/2 up to O((ω_c T)²): the remainder divided by
    (ω_c T)² measured −0.002 (current) and 0.032 (voltage) at every T; asserted ≤ 0.1. At
    T = 1e-4 the first-order term is 0.0084 rad (current) and 0.016 rad (voltage), so the
    bound checks the ½: ⅓ or ⅔ of a period would miss by 30× the bound."""
    loop = digital.corner_loop(ConveyorDesign(coil=coil))
    mc = loop.margins()
    assert mc.crossover == pytest.approx(167.46 if coil == "current" else 311.26, rel=1e-4)
    remainders = []
    for period in (5e-4, 2e-4, 1e-4, 5e-5, 2.5e-5):
        ms = loop.sampled(period).margins()
        wt = mc.crossover * period
        remainder = ms.phase_margin - (mc.phase_margin - 0.5 * wt)
        assert abs(remainder) <= 0.1 * wt * wt
        remainders.append(remainder / (wt * wt))
        assert ms.crossover == pytest.approx(mc.crossover, rel=wt * wt)
    if coil == "voltage":  # the O(T²) coefficient has settled: a clean second-order term
        np.testing.assert_allclose(remainders[1:], remainders[-1], rtol=0.05)


def test_margins_of_a_loop_without_crossover_are_infinite():
    loop = digital.CornerLoop(np.array([[-1.0]]), np.array([[1.0]]), np.array([0.5]), ("x",))
    m = loop.margins()
    assert math.isnan(m.crossover) and m.phase_margin == math.inf
    assert m.delay_margin == math.inf
    # a first-order lag with gain 2: |L| = 2/|jω + 1| = 1 at ω = √3, phase margin π − atan √3
    loop = digital.CornerLoop(np.array([[-1.0]]), np.array([[1.0]]), np.array([2.0]), ("x",))
    m = loop.margins()
    assert m.crossover == pytest.approx(math.sqrt(3.0), rel=1e-12)
    assert m.phase_margin == pytest.approx(math.pi - math.atan(math.sqrt(3.0)), rel=1e-12)
    assert m.phase_margin_deg == pytest.approx(120.0, rel=1e-12)


# --------------------------------------------------------------------------------------------
# B3: the nonlinear sampled simulation agrees with the discrete linear model
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("coil", "delay"), list(itertools.product(COILS, (False, True))))
def test_simulation_matches_the_discrete_linear_model(coil, delay):
    """A 10 µm heave offset of the rigid conveyor (all four corners alike: the per-corner
    loop), T = 0.2 ms, 150 ms, output at every sample. The EM-PM law's quadratic terms are
    (3/2) Δc/(c + c_pm) of the linear ones, so the mismatch is second order in the
    amplitude: measured max |Δc_sim − Δc_lin| / amplitude = 1.2e-4 … 1.7e-4 at 10 µm,
    asserted ≤ 0.2 · amplitude/(c0 + c_pm) = 3.7e-4; doubling the amplitude multiplies the
    mismatch by 3.986 … 3.998 (asserted 4 ± 0.2). The commands agree too (the held
    command recorded at kT is the model's u[k]): to 0.03 … 0.09 % of their peak, asserted
    0.5 %. The poles of the least-squares one-step map fitted
    to the simulated states give the decay of the slowest mode: within 1 % of the model's
    dominant pole at 10 µm (measured 0.12 … 0.77 %, a shift ∝ amplitude), and the
    extrapolation to zero amplitude, 2 s(a) − s(2a), within 0.1 % (measured ≤ 0.036 %)."""
    period = 2e-4
    n = 750
    d = ConveyorDesign(coil=coil, sample_period=period, sample_delay=delay)
    s = digital.sampled_loop(d)
    assert s.period == period and s.delay is delay and s.stable
    c_scale = d.gap_nominal + d.law.c_pm
    mismatch, fitted = [], []
    for amplitude in (1e-5, 2e-5):
        model, y = levitated_conveyor(d, amplitude)
        r = maglev.simulate(model, t_end=n * period, dt=period / 4, y0=y, output_rate=1 / period)
        assert r.t.size == n + 1
        np.testing.assert_allclose(r.t, period * np.arange(n + 1), rtol=0, atol=1e-12)
        w_sim = states_at_samples(d, r, delay)
        w_lin = s.response([amplitude, 0.0, 0.0], n)
        mismatch.append(float(np.max(np.abs(w_sim[:, 0] - w_lin[:, 0]))))
        u_lin = s.commands(w_lin)
        u_sim = r.current_ref[:, 0] - d.equilibrium_command
        assert np.max(np.abs(u_sim - u_lin)) <= 0.005 * np.max(np.abs(u_lin))
        # the four corners move alike (heave only)
        np.testing.assert_allclose(r.gap, r.gap[:, :1].repeat(4, axis=1), rtol=0, atol=1e-12)
        fitted.append(np.log(dominant(fitted_poles(w_sim, 400))) / period)
    assert mismatch[0] <= 0.2 * 1e-5 * (1e-5 / c_scale)
    assert mismatch[1] / mismatch[0] == pytest.approx(4.0, abs=0.2)
    model_pole = s.dominant_s_pole
    assert abs(fitted[0] - model_pole) <= 0.01 * abs(model_pole)
    extrapolated = 2.0 * fitted[0] - fitted[1]
    assert abs(extrapolated - model_pole) <= 1e-3 * abs(model_pole)


def test_stability_boundary_of_the_simulation_is_the_models():
    """Sampled with a one-sample delay, the corner's PD loop loses stability at the critical
    period T* (3.415 ms; about the continuous delay margin 5.05 ms over 1.5: hold T/2 plus
    delay T). The 1-DOF corner simulated at 0.9 T* decays and at 1.1 T* grows, each at the
    rate of the model's dominant pole (from a 1 µm offset, where the law is linear to 1e-4);
    the one-step map fitted to 60 samples has the model's dominant pole to 1e-3."""
    d0 = ConveyorDesign(sample_period=1e-3, sample_delay=True)
    t_star = digital.critical_period(d0)
    margins = digital.continuous_margins(d0)
    assert t_star == pytest.approx(margins.delay_margin / 1.5, rel=0.02)
    assert digital.critical_period(d0, delay=False) > 2.5 * t_star
    for factor, stable in ((0.9, True), (1.1, False)):
        period = factor * t_star
        d = ConveyorDesign(sample_period=period, sample_delay=True)
        s = digital.sampled_loop(d)
        assert s.stable is stable
        model, y = one_corner(d, 1e-6)
        n = 60
        r = maglev.simulate(model, t_end=n * period, dt=period / 8, y0=y, output_rate=1 / period)
        z = dominant(fitted_poles(states_at_samples(d, r, True), n - 1))
        assert abs(z - dominant(s.poles)) <= 1e-3
        assert (abs(z) < 1.0) is stable


# --------------------------------------------------------------------------------------------
# modal loops of the conveyor against the core's linearisation
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("coil", COILS)
def test_conveyor_modal_loops_have_the_linearised_conveyors_poles(coil):
    """Heave, pitch (modal mass I_yy/(4a²) = 35.7 kg, k_c (1 + e²/a²) from the three
    segments) and roll (I_xx/(4b²) = 39.7 kg) per-corner loops have the poles of the whole
    conveyor linearised by the core, to 1e-6 (measured ≤ 1.7e-7: finite differences)."""
    d = ConveyorDesign(coil=coil)
    model, _, _ = liftoff_model(d)
    lam = linear.linearise(model, d.levitated_state(model), t=4.5).eigenvalues
    loops = digital.conveyor_modal_loops(d)
    assert loops["pitch"].b[1, 0] == pytest.approx(loops["heave"].b[1, 0] * 70.0 / 35.7, rel=1e-9)
    for loop in loops.values():
        for p in loop.poles:
            assert np.min(np.abs(lam - p)) <= 1e-6 * abs(p)


@pytest.mark.parametrize("coil", COILS)
def test_conveyor_loses_stability_in_pitch_where_the_modal_model_says(coil):
    """Sampled with a delay, the conveyor's pitch loop (modal mass 35.7 kg) loses stability
    at a shorter period than heave (per-corner): 1.84 ms against 3.42 ms (current), 2.07
    against 2.74 ms (voltage). From a 4 µrad pitch (±2 µm at the corners), the pitch
    coordinates (front minus rear of gap, rate, current, held command) sampled at 0.9 and
    1.1 times the pitch loop's critical period decay and grow as its dominant discrete
    pole says, heave stable all along: the fitted pole agrees to 3e-4 (measured ≤ 8e-5)."""
    d0 = ConveyorDesign(coil=coil, sample_period=1e-3, sample_delay=True)
    loops = digital.conveyor_modal_loops(d0)
    t_pitch = digital.critical_period(loops["pitch"], delay=True)
    t_heave = digital.critical_period(loops["heave"], delay=True)
    assert t_pitch < 0.8 * t_heave
    sign = np.array([1.0, 1.0, -1.0, -1.0]) / 4.0  # front_left, front_right, rear_left, rear_right
    for factor in (0.9, 1.1):
        period = factor * t_pitch
        d = ConveyorDesign(coil=coil, sample_period=period, sample_delay=True)
        model, y = levitated_conveyor(d)
        names = list(model.state_names)
        theta = 4e-6
        y[names.index("conveyor.qy")] = math.sin(theta / 2)
        y[names.index("conveyor.qw")] = math.cos(theta / 2)
        n = 80
        r = maglev.simulate(model, t_end=n * period, dt=period / 8, y0=y, output_rate=1 / period)
        w = np.column_stack(
            [
                (r.gap - d.gap_nominal) @ sign,
                r.gap_rate @ sign,
                (r.current - d.equilibrium_current) @ sign,
                (r.current_ref - d.equilibrium_command) @ sign,
            ]
        )
        assert abs(w[0, 0]) == pytest.approx(0.5 * theta, rel=1e-3)  # a θ with a = 0.5 m
        pitch = loops["pitch"].sampled(period, delay=True)
        assert pitch.stable is (factor < 1.0)
        assert loops["heave"].sampled(period, delay=True).stable
        z = dominant(fitted_poles(w, n - 1))
        assert abs(z - dominant(pitch.poles)) <= 3e-4


# --------------------------------------------------------------------------------------------
# B4: sensor noise and quantisation
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("coil", "delay"), list(itertools.product(COILS, (False, True))))
def test_one_corner_gap_scatter_is_the_discrete_lyapunov_prediction(coil, delay):
    """White gap noise σ = 10 µm at T = 0.2 ms on the 1-DOF corner, 30 s: the standard
    deviation of the gap at the 1 kHz outputs is SampledLoop.gap_std(σ) within four
    standard errors of the estimate (≈ 2 %, from the model's autocorrelation)."""
    period, sigma = 2e-4, 1e-5
    d = ConveyorDesign(
        coil=coil, sample_period=period, sample_delay=delay, sensor_noise=sigma, noise_seed=11
    )
    model, y = one_corner(d)
    r = maglev.simulate(model, t_end=30.0, dt=period, y0=y)
    gap = r.gap[r.t >= 0.2, 0]
    s = digital.sampled_loop(d)
    predicted = s.gap_std(sigma)
    se = std_standard_error(s, gap.size, round(1e-3 / period))
    assert 0.01 < se < 0.03
    assert gap.std() == pytest.approx(predicted, rel=4.0 * se)
    assert abs(gap.mean() - d.gap_nominal) < 0.1 * predicted


def test_covariance_is_the_sum_of_the_noise_propagated_through_the_loop():
    """P = Σ_k Aᵏ g gᵀ (Aᵀ)ᵏ σ², summed directly by doubling (P₂ₙ = Pₙ + Aⁿ Pₙ (Aⁿ)ᵀ over
    2¹⁶ terms, |z|^(2¹⁶) < 1e-300), independent of the Lyapunov solver."""
    for coil, delay in itertools.product(COILS, (False, True)):
        s = digital.sampled_loop(ConveyorDesign(coil=coil), 2e-4, delay)
        a, p = s.a_closed.copy(), np.outer(s.noise_input, s.noise_input)
        for _ in range(16):
            p = p + a @ p @ a.T
            a = a @ a
        np.testing.assert_allclose(s.covariance(1.0), p, rtol=1e-8, atol=1e-12 * np.abs(p).max())
        assert s.gap_std(3e-6) == pytest.approx(3e-6 * math.sqrt(p[0, 0]), rel=1e-8)


def test_conveyor_gap_scatter_grows_with_the_noise_and_is_the_modal_prediction():
    """The four corners' noise is independent, so it excites heave, pitch and roll (and a
    twist that does not move the body): each corner's gap variance is a quarter of the sum
    of the three modal loops' (conveyor_gap_std). Measured 0.5 % … 2 % from the prediction
    with seed 1 (20 s); the per-corner (heave) prediction alone is 14 % too high.
    Same seed, twice the noise: the run is the same run scaled by two (linear to 1e-3 at
    these amplitudes); no noise: the trim does not move."""
    period = 2e-4
    stds = {}
    for sigma, t_end in ((0.0, 1.0), (5e-6, 20.0), (1e-5, 20.0)):
        d = ConveyorDesign(sample_period=period, sensor_noise=sigma, noise_seed=1)
        model, y = levitated_conveyor(d)
        r = maglev.simulate(model, t_end=t_end, dt=period, y0=y)
        assert not r.events
        stds[sigma] = r.gap[r.t >= 0.5].std(axis=0)
    assert np.all(stds[0.0] < 1e-15)
    assert np.all(np.isfinite(stds[1e-5])) and np.all(stds[1e-5] > 0.0)
    np.testing.assert_allclose(stds[1e-5] / stds[5e-6], 2.0, rtol=1e-3)
    d = ConveyorDesign(sample_period=period)
    modal = digital.conveyor_gap_std(d, 1e-5)
    heave_only = digital.sampled_loop(d).gap_std(1e-5)
    assert heave_only / modal == pytest.approx(1.15, abs=0.02)
    np.testing.assert_allclose(stds[1e-5], modal, rtol=0.06)


@pytest.mark.parametrize("coil", COILS)
def test_the_noise_the_controller_reads_is_seeded_white_and_gaussian(coil):
    """The measurement recovered from the held command minus the true gap is the sensor
    noise: standard deviation σ (within 4 standard errors, 1/√(2n) pooled over 4 × 10001
    samples), zero mean, white (lag-1 correlation within 4/√n), one independent stream per
    magnet, normal (Kolmogorov–Smirnov p > 1e-3). The same seed gives the same run bit for
    bit, another seed another run; the noise at sample k does not depend on the step."""
    period, sigma = 2e-4, 1e-5
    d = ConveyorDesign(coil=coil, sample_period=period, sensor_noise=sigma, noise_seed=5)
    model, y = levitated_conveyor(d)
    run = {"t_end": 2.0, "y0": y, "output_rate": 1 / period}
    r = maglev.simulate(model, dt=period, **run)
    noise = measured_gap(d, r) - r.gap
    n = noise.shape[0]
    assert noise.std() == pytest.approx(sigma, rel=4.0 / math.sqrt(2 * noise.size))
    assert abs(noise.mean()) < 4.0 * sigma / math.sqrt(noise.size)
    for j in range(4):
        assert abs(np.corrcoef(noise[1:, j], noise[:-1, j])[0, 1]) < 4.0 / math.sqrt(n)
        for k in range(j + 1, 4):
            assert abs(np.corrcoef(noise[:, j], noise[:, k])[0, 1]) < 4.0 / math.sqrt(n)
    assert scipy.stats.kstest(noise.ravel() / sigma, "norm").pvalue > 1e-3
    again = maglev.simulate(model, dt=period, **run)
    for channel in ("gap", "gap_rate", "current", "current_ref", "voltage"):
        np.testing.assert_array_equal(getattr(again, channel), getattr(r, channel))
    finer = maglev.simulate(model, dt=period / 4, **run)
    np.testing.assert_allclose(measured_gap(d, finer) - finer.gap, noise, rtol=0, atol=1e-9 * sigma)
    other = ConveyorDesign(coil=coil, sample_period=period, sensor_noise=sigma, noise_seed=6)
    r6 = maglev.simulate(levitated_conveyor(other)[0], dt=period, **run)
    noise6 = measured_gap(other, r6) - r6.gap
    assert abs(np.corrcoef(noise6[:, 0], noise[:, 0])[0, 1]) < 4.0 / math.sqrt(n)


@pytest.mark.parametrize("coil", COILS)
def test_quantised_measurements_are_multiples_of_the_quantum(coil):
    """With a 1 µm quantum (and 3 µm noise, which dithers it) every gap the controller read
    is a whole number of quanta (to 1e-6 of one); the measurement error is noise plus
    rounding, of variance σ² + q²/12 (Widrow; valid here since σ > q), within 4 standard
    errors; the 1-DOF corner's gap scatter is gap_std(√(σ² + q²/12)) within 4 standard
    errors of the estimate. Without noise, the trim at 3000 quanta stays (within the
    trim's round-off, 1e-12 m) and the controllers read exactly 3000 quanta throughout."""
    period, sigma, q = 2e-4, 3e-6, 1e-6
    d = ConveyorDesign(
        coil=coil, sample_period=period, sensor_noise=sigma, gap_quantum=q, noise_seed=2
    )
    model, y = levitated_conveyor(d, 3.3e-6)  # off the quantum grid to start with
    r = maglev.simulate(model, t_end=2.0, dt=period, y0=y, output_rate=1 / period)
    c_meas = measured_gap(d, r)
    counts = c_meas / q
    assert np.max(np.abs(counts - np.round(counts))) < 1e-6
    assert len(np.unique(np.round(counts))) > 10
    error = (c_meas - r.gap)[r.t >= 0.1]
    expected = math.sqrt(sigma**2 + q**2 / 12.0)
    assert error.std() == pytest.approx(expected, rel=4.0 / math.sqrt(2 * error.size))

    model, y = one_corner(d)
    r = maglev.simulate(model, t_end=30.0, dt=period, y0=y)
    gap = r.gap[r.t >= 0.2, 0]
    s = digital.sampled_loop(d)
    se = std_standard_error(s, gap.size, round(1e-3 / period))
    assert gap.std() == pytest.approx(s.gap_std(expected), rel=4.0 * se)

    quiet = ConveyorDesign(coil=coil, sample_period=period, gap_quantum=q)
    model, y = levitated_conveyor(quiet)
    r = maglev.simulate(model, t_end=0.5, dt=period, y0=y)
    assert np.max(np.abs(r.gap - quiet.gap_nominal)) < 1e-12
    np.testing.assert_allclose(measured_gap(quiet, r) / q, 3000.0, rtol=1e-9)


# --------------------------------------------------------------------------------------------
# B5: linearise on every combination of the conveyor's switches
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("force_law", "coil"), list(itertools.product(("linear", "empm", "table"), COILS))
)
def test_linearise_every_combination_gives_the_per_corner_poles(force_law, coil):
    """At t = 4.5 s (levitated, reference constant), continuous and sampled at 0.2 ms: a
    stable verdict, the four coil currents among the coordinates and no held state; the
    sampled controller's linearisation (its continuous limit) is the continuous one's; the
    heave eigenvalues (eigenvectors with the body's z the largest position and the four
    currents equal) are the per-corner poles to 1e-4 (measured ≤ 1.7e-7)."""
    a = {}
    for period in (None, 2e-4):
        d = ConveyorDesign(force_law=force_law, coil=coil, sample_period=period)
        model, _, _ = liftoff_model(d)
        eq = linear.equilibrium(model, d.levitated_state(model), t=4.5)
        lm = linear.linearise(model, eq.y, t=4.5)
        assert lm.verdict().stable
        currents = [f"{m}.current" for m in model.magnet_names]
        assert all(c in lm.names for c in currents)
        assert not any(n.endswith(("held_command", "pending_command")) for n in lm.names)
        if period is not None:
            assert any(k == "held" for k in model.state_kinds)
        if coil == "voltage":
            per_corner = d.voltage_gains.poles
        else:
            _, k_c, k_i = d.magnet_law().gains(d.equilibrium_current, d.gap_nominal)
            per_corner = closed_loop_poles(d.corner_mass, k_c, k_i, d.gains, d.driver_cutoff)
        dz = lm.index("conveyor.dz")
        icur = [lm.index(c) for c in currents]
        for p in per_corner:
            k = int(np.argmin(np.abs(lm.eigenvalues - p)))
            assert abs(lm.eigenvalues[k] - p) <= 1e-4 * abs(p)
            v = lm.eigenvectors[:, k]
            positions = np.abs(v[: lm.n_positions])
            assert int(np.argmax(positions)) == dz
            np.testing.assert_allclose(v[icur], v[icur[0]], atol=1e-6 * np.abs(v).max())
        a[period] = lm.a
    np.testing.assert_allclose(a[2e-4], a[None], rtol=1e-12, atol=0.0)


def test_pd_through_the_chopper_current_loop_matches_linearisation_and_simulation():
    """A voltage coil under the PD (voltage_control="pd"): the loop of
    current_loop_corner_loop has the conveyor's heave eigenvalues (core linearisation, to
    1e-6), and sampled at 0.2 ms with a delay a 10 µm heave offset follows the discrete
    model to 3e-4 of the amplitude (second order, as for the other loops)."""
    if "voltage_control" not in ConveyorDesign.__dataclass_fields__:
        pytest.skip("ConveyorDesign has no voltage_control switch in this version")
    d = ConveyorDesign(coil="voltage", voltage_control="pd")
    loop = digital.corner_loop(d)
    assert loop.command == "current" and loop.stable
    g, ind = d.current_loop_gain, loop.b[2, 0] / (d.current_loop_gain + d.coil_resistance)
    assert g == pytest.approx(d.driver_cutoff / ind - d.coil_resistance, rel=1e-12)
    model, _, _ = liftoff_model(d)
    lam = linear.linearise(model, d.levitated_state(model), t=4.5).eigenvalues
    for p in loop.poles:
        assert np.min(np.abs(lam - p)) <= 1e-6 * abs(p)
    period, n, amplitude = 2e-4, 500, 1e-5
    ds = ConveyorDesign(
        coil="voltage", voltage_control="pd", sample_period=period, sample_delay=True
    )
    model, y = levitated_conveyor(ds, amplitude)
    r = maglev.simulate(model, t_end=n * period, dt=period / 4, y0=y, output_rate=1 / period)
    w_lin = digital.sampled_loop(ds).response([amplitude, 0.0, 0.0], n)
    w_sim = states_at_samples(ds, r, True)
    assert np.max(np.abs(w_sim[:, 0] - w_lin[:, 0])) <= 3e-4 * amplitude


# --------------------------------------------------------------------------------------------
# API details
# --------------------------------------------------------------------------------------------
def test_sampled_loop_takes_its_period_and_delay_from_the_design():
    d = ConveyorDesign(sample_period=5e-4, sample_delay=True)
    s = digital.sampled_loop(d)
    assert s.period == 5e-4 and s.delay and s.n_states == 4
    assert s.state_names == ("gap", "gap_rate", "current", "pending")
    assert not digital.sampled_loop(d, delay=False).delay
    assert digital.sampled_loop(d, 1e-4).period == 1e-4
    with pytest.raises(maglev.InvalidParameterError, match="period"):
        digital.sampled_loop(ConveyorDesign())
    with pytest.raises(maglev.InvalidParameterError, match="period"):
        digital.sampled_loop(d, -1e-3)
    with pytest.raises(maglev.InvalidParameterError, match="CornerLoop or a ConveyorDesign"):
        digital.sampled_loop("design", 1e-3)
    with pytest.raises(maglev.InvalidParameterError, match="feedback"):
        digital.CornerLoop(np.eye(2), np.ones((2, 1)), [1.0, 2.0, 3.0], ("a", "b"))
    with pytest.raises(maglev.InvalidParameterError, match="x0"):
        s.response([1.0, 2.0], 3)
    with pytest.raises(maglev.InvalidParameterError, match="n_samples"):
        s.response([1.0, 0.0, 0.0], -1)
    with pytest.raises(maglev.InvalidParameterError, match="noise_std"):
        s.covariance(-1.0)


def test_voltage_design_on_a_law_without_flux_is_refused_by_name():
    from maglev import ForceTable

    table = ForceTable.packaged("empm_conveyor")
    no_flux = ForceTable(table.current, table.gap, lift=table.lift)
    d = ConveyorDesign(force_law="table", force_table=no_flux, coil="voltage")
    with pytest.raises(maglev.InvalidParameterError, match="flux linkage"):
        digital.corner_loop(d)


def test_lqr_helper_is_consistent_with_the_loops_feedback():
    """The voltage loop's F is the LQR gain of voltage_corner_model with the design's
    weights (recomputed here from maglev.control.lqr)."""
    d = ConveyorDesign(coil="voltage")
    loop = digital.corner_loop(d)
    k, _ = lqr(loop.a, loop.b, np.diag(d.lqr_q_voltage), d.lqr_r_voltage)
    np.testing.assert_allclose(loop.feedback, k[0], rtol=1e-9)
