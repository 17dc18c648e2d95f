"""Tests of the plain NumPy reference conveyor model itself (tests/reference_model.py).

These check the oracle before it is used to judge ``maglev``: LQR gains, equilibrium,
stability, rigid-body conservation laws, quaternion convention, the vectorised force and
kinematics algebra against a naive per-point loop, and the lift-off timeline.
Units are SI (m, s, kg, N, A, rad) unless a name says otherwise.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import reference_model as rm
import scipy.linalg

P = rm.Params()


def equilibrium_params(**kw) -> rm.Params:
    """Control always on, reference held at the nominal 3 mm."""
    return dataclasses.replace(
        P, t_on=0.0, t_off=math.inf, ref_gaps=(P.c0,) * len(P.ref_times), **kw
    )


def equilibrium_state(p: rm.Params) -> np.ndarray:
    y = rm.initial_state(p)
    y[2] = -p.c0
    y[rm.CUR] = p.i0
    return y


def test_lqr_gains_match_design_figures():
    # docs/model.md ("Gains"): about 6.0 A/mm and 0.084 A s/mm for 280 kg.
    assert P.k_p / 1e3 == pytest.approx(6.0, abs=0.05)
    assert P.k_d / 1e3 == pytest.approx(0.084, abs=0.001)
    # Closed loop of the per-corner linear model is stable with these gains.
    m4 = P.mass / 4
    kc = 2 * P.k_mag * (P.i0 + P.i_pm) ** 2 / (P.c0 + P.c_pm) ** 3
    ki = 2 * P.k_mag * (P.i0 + P.i_pm) / (P.c0 + P.c_pm) ** 2
    a_cl = np.array([[0.0, 1.0], [(kc - ki * P.k_p) / m4, -ki * P.k_d / m4]])
    assert np.all(np.linalg.eigvals(a_cl).real < 0)
    # Gains are optimal: perturbing them raises the LQR cost x0' P x0 of a unit gap error.
    # (Checked through the Lyapunov equation of the closed loop.)

    def cost(kp, kd):
        acl = np.array([[0.0, 1.0], [(kc - ki * kp) / m4, -ki * kd / m4]])
        kk = np.array([[kp, kd]])
        qq = np.diag(P.lqr_q) + P.lqr_r * kk.T @ kk
        pm = scipy.linalg.solve_continuous_lyapunov(acl.T, -qq)
        return pm[0, 0]

    c_opt = cost(P.k_p, P.k_d)
    for f in (0.9, 1.1):
        assert cost(P.k_p * f, P.k_d) > c_opt
        assert cost(P.k_p, P.k_d * f) > c_opt


def test_replace_recomputes_derived_values():
    heavy = dataclasses.replace(P, mass=400.0)
    assert heavy.i0 > P.i0
    assert heavy.k_p != P.k_p and heavy.k_d != P.k_d
    assert heavy.inertia[0] == pytest.approx(P.inertia[0] * 400 / 280)
    fixed = dataclasses.replace(P, kp=5000.0)
    assert fixed.k_p == 5000.0 and fixed.k_d == P.k_d


def test_equilibrium_current():
    assert P.i0 == pytest.approx(-0.0865, abs=1e-4)
    # Four magnets at i0 and 3 mm carry the weight exactly.
    f = 4 * P.k_mag * (P.i0 + P.i_pm) ** 2 / (P.c0 + P.c_pm) ** 2
    assert f == pytest.approx(P.mass * P.g, rel=1e-12)


def test_breakpoints_and_reference_profile():
    assert rm.breakpoints(P) == [1.0, 2.0, 7.0, 8.0]
    for t, c in [(-1, 5e-3), (0.5, 5e-3), (1.5, 4e-3), (2, 3e-3), (5, 3e-3), (7.25, 3.5e-3)]:
        assert rm.c_ref(t, P) == pytest.approx(c, abs=1e-15)
    assert rm.c_ref(12.0, P) == pytest.approx(5e-3)
    assert not rm.control_on(0.999, P) and rm.control_on(1.0, P)
    assert rm.control_on(7.999, P) and not rm.control_on(8.0, P)


def test_equilibrium_rhs_is_zero():
    p = equilibrium_params()
    y = equilibrium_state(p)
    f = rm.rhs(0.5, y, p)
    assert np.max(np.abs(f[rm.VEL])) < 1e-12  # m/s^2
    assert np.max(np.abs(f[rm.OMEGA])) < 1e-12  # rad/s^2
    assert np.max(np.abs(f[rm.CUR])) < 1e-9  # A/s


def test_equilibrium_stays_put():
    p = equilibrium_params(t_end=3.0)
    y0 = equilibrium_state(p)
    sol = rm.solve(p, "DOP853", 1e-10, 1e-13, y0=y0)
    assert np.max(np.abs(sol.gap - p.c0)) < 1e-10
    assert np.max(np.abs(sol.current - p.i0)) < 1e-8
    assert np.max(np.abs(sol.y[:, rm.QUAT] - [1, 0, 0, 0])) < 1e-10
    assert np.max(np.abs(sol.y[:, rm.VEL])) < 1e-10


def test_controller_recovers_from_tilted_offset():
    """0.2 mm low, 1 mrad roll and pitch: all corners back at 3 mm within 1 um after 1 s."""
    p = equilibrium_params(t_end=1.5)
    y0 = equilibrium_state(p)
    y0[2] -= 0.2e-3
    half = 0.5e-3
    q = np.array([1.0, half, half, 0.0])
    y0[rm.QUAT] = q / np.linalg.norm(q)
    sol = rm.solve(p, "DOP853", 1e-8, 1e-11, y0=y0, t_eval=np.array([0.0, 0.05, 1.0, 1.5]))
    assert np.ptp(sol.gap[0]) > 5e-4  # tilt really shows up as different corner gaps [m]
    assert np.ptp(sol.gap[1]) > 1e-6
    assert np.max(np.abs(sol.gap[2:] - p.c0)) < 1e-6
    assert np.max(np.abs(sol.current[-1] - p.i0)) < 1e-3


def test_resting_on_stops_without_control():
    """Control off: the body stays put on the landing stops (the initial state is the static
    equilibrium on the stops, within 1 nm), currents stay 0."""
    p = dataclasses.replace(P, t_end=1.0)
    sol = rm.solve(p, "DOP853", 1e-9, 1e-12)
    g0 = -rm.initial_state(p)[2]
    assert g0 > p.c_land
    assert np.max(np.abs(sol.gap - g0)) < 1e-9
    assert np.all(sol.current == 0.0)
    assert np.max(np.abs(sol.y[-1, rm.VEL])) < 1e-6


def _free_body_quantities(y: np.ndarray, p: rm.Params):
    iner = np.array(p.inertia)
    r = rm.rotation(y[rm.QUAT])
    w = y[rm.OMEGA]
    v = y[rm.VEL]
    energy = 0.5 * p.mass * v @ v + 0.5 * w @ (iner * w)
    ang_mom = r @ (iner * w)  # world frame, about the COM [kg m^2/s]
    return energy, ang_mom


def test_torque_free_body_conserves_energy_and_angular_momentum():
    # Tumbling near the intermediate axis (y): a wrong Euler term or quaternion convention
    # shows up as drift of the world-frame angular momentum.
    p = dataclasses.replace(P, forces=False, t_end=6.0)
    y0 = rm.initial_state(p)
    y0[rm.VEL] = [0.3, -0.2, 0.1]
    y0[rm.OMEGA] = [0.05, 3.0, 0.1]
    t_eval = np.linspace(0.0, p.t_end, 61)
    sol = rm.solve(p, "DOP853", 1e-11, 1e-13, t_eval=t_eval, y0=y0)
    e0, l0 = _free_body_quantities(y0, p)
    w_body = sol.y[:, rm.OMEGA]
    assert np.ptp(w_body[:, 0]) > 1.0  # it really tumbles (rad/s)
    for y in sol.y:
        e, ang = _free_body_quantities(y, p)
        assert e == pytest.approx(e0, rel=1e-9)
        assert np.max(np.abs(ang - l0)) < 1e-8 * np.linalg.norm(l0)
        assert np.linalg.norm(y[rm.QUAT]) == pytest.approx(1.0, abs=1e-9)
    # Free translation: constant velocity, straight line.
    assert np.allclose(sol.y[:, rm.VEL], y0[rm.VEL], atol=1e-14)
    assert np.allclose(sol.y[:, rm.POS], y0[rm.POS] + np.outer(t_eval, y0[rm.VEL]), atol=1e-12)


def test_quaternion_convention_spin_about_body_axis():
    """Spin about body z at 2 rad/s: q = [cos(wt/2), 0, 0, sin(wt/2)], body x -> world."""
    p = dataclasses.replace(P, forces=False, t_end=1.0)
    y0 = rm.initial_state(p)
    y0[rm.OMEGA] = [0.0, 0.0, 2.0]
    t_eval = np.array([0.0, 0.25, 0.5, 1.0])
    sol = rm.solve(p, "DOP853", 1e-12, 1e-14, t_eval=t_eval, y0=y0)
    want = np.column_stack([np.cos(t_eval), 0 * t_eval, 0 * t_eval, np.sin(t_eval)])
    assert np.allclose(sol.y[:, rm.QUAT], want, atol=1e-10)
    # Positive spin about +z turns body x towards world +y.
    assert rm.rotation(sol.y[1, rm.QUAT])[1, 0] == pytest.approx(math.sin(0.5), abs=1e-10)


def _naive_rhs(t: float, y: np.ndarray, p: rm.Params) -> np.ndarray:
    """Per-point loop with explicit cross products (slow, for checking the vectorised rhs)."""
    x, v, q, w, cur = y[rm.POS], y[rm.VEL], y[rm.QUAT], y[rm.OMEGA], y[rm.CUR]
    q = q / np.linalg.norm(q)
    r = rm.rotation(q)
    ww = r @ w
    n = np.array([0.0, 0.0, 1.0])
    force = np.array([0.0, 0.0, -p.mass * p.g])
    torque = np.zeros(3)
    on = rm.control_on(t, p)
    didt = np.zeros(4)
    for j, (mx, my) in enumerate(p.magnet_xy):
        for k in range(p.n_seg):
            b = np.array([mx - p.pole_length / 2 + (k + 0.5) * p.pole_length / p.n_seg, my, 0])
            rb = r @ b
            c = -(n @ (x + rb))
            fj = p.k_mag / p.n_seg * (cur[j] + p.i_pm) ** 2 / (c + p.c_pm) ** 2 * n
            force += fj
            torque += np.cross(rb, fj)
        rb = r @ np.array([mx, my, 0.0])
        c = -(n @ (x + rb))
        cdot = -(n @ (v + np.cross(ww, rb)))
        fs = np.zeros(3)
        if c - p.c_land > 0:
            fs += n * max(0.0, p.k_stop * (c - p.c_land) + p.d_stop * cdot)
        if p.c_stuck - c > 0:
            fs -= n * max(0.0, p.k_stop * (p.c_stuck - c) - p.d_stop * cdot)
        force += fs
        torque += np.cross(rb, fs)
        iref = 0.0
        if on:
            iref = p.i0 + p.k_p * (c - rm.c_ref(t, p)) + p.k_d * cdot
            iref = min(max(iref, -p.i_max), p.i_max)
        didt[j] = p.omega_c * (iref - cur[j])
    iner = np.array(p.inertia)
    tb = r.T @ torque
    wdot = (tb - np.cross(w, iner * w)) / iner
    qw, qv = q[0], q[1:]
    qdot = 0.5 * np.concatenate([[-qv @ w], qw * w + np.cross(qv, w)])
    return np.concatenate([v, force / p.mass, qdot, wdot, didt])


@pytest.mark.parametrize("seed", range(6))
def test_vectorised_rhs_matches_naive_loop(seed):
    rng = np.random.default_rng(seed)
    y = rm.initial_state(P)
    y[rm.POS] = [rng.normal(), rng.normal(), -rng.uniform(0.5e-3, 6e-3)]
    y[rm.VEL] = rng.normal(size=3) * 0.01
    q = np.array([1.0, *(rng.normal(size=3) * 0.003)])
    y[rm.QUAT] = q * rng.uniform(0.9, 1.1)  # unnormalised on purpose
    y[rm.OMEGA] = rng.normal(size=3) * 0.05
    y[rm.CUR] = rng.uniform(-12, 12, size=4)
    t = rng.uniform(0, 10)
    got = rm.rhs(t, y, P)
    want = _naive_rhs(t, y, P)
    scale = np.maximum(np.abs(want), 1e-9)
    assert np.all(np.abs(got - want) <= 1e-9 * scale + 1e-12), (got, want)


def test_gap_rate_is_time_derivative_of_gap():
    rng = np.random.default_rng(7)
    y = rm.initial_state(P)
    y[rm.POS] = [0.1, -0.2, -3e-3]
    y[rm.VEL] = [0.5, -0.3, 0.02]
    q = np.array([1.0, 0.01, -0.02, 0.3])
    y[rm.QUAT] = q / np.linalg.norm(q)
    y[rm.OMEGA] = rng.normal(size=3)
    f = rm.rhs(0.0, y, dataclasses.replace(P, forces=False))
    h = 1e-6
    g_plus = rm.point_gaps(y + h * f, P)[0]
    g_minus = rm.point_gaps(y - h * f, P)[0]
    rate = rm.point_gaps(y, P)[1]
    assert np.allclose((g_plus - g_minus) / (2 * h), rate, rtol=1e-6, atol=1e-9)


def test_liftoff_timeline():
    sol = rm.solve(P, "DOP853", 1e-7, 1e-10)
    t, gap, cur = sol.t, sol.gap, sol.current
    assert t[0] == 0.0 and t[-1] == 10.0 and t.size == 1001
    # Symmetric car: the four corners move together.
    assert np.max(np.ptp(gap, axis=1)) < 1e-9
    on_stops = -rm.initial_state(P)[2]
    assert np.max(np.abs(gap[t < 1.0] - on_stops)) < 0.5e-6
    hold = (t >= 4.0) & (t <= 7.0)
    assert np.max(np.abs(gap[hold] - 3e-3)) < 1e-6
    assert np.max(np.abs(cur[hold] - P.i0)) < 1e-3
    assert gap.min() > P.c_stuck  # never sticks
    assert np.max(np.abs(cur)) < P.i_max
    # Landed again with the magnets off at the end.
    assert np.max(np.abs(gap[t >= 9.0] - on_stops)) < 0.5e-6
    assert np.max(np.abs(cur[t >= 9.0])) < 1e-6
