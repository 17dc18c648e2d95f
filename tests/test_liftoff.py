"""Conveyor lift-off (seed 001 §3.A) against physical laws: rest on the stops, levitation, events,
symmetry, static balance with an offset centre of mass, integrator agreement, the Result API,
force balance and rigid-body moments.

Truths used here, none taken from maglev: Eq 1 of seed 001 written out, the static deflection
of stiff stops, Newton's and Euler's equations for a rigid box, the steady tracking velocity of
a type-0 PD loop, finite differences, and solver convergence. Units: SI (m, s, kg, N, A, rad).
"""

from __future__ import annotations

import dataclasses
import math

import maglev
import numpy as np
import pytest
from maglev.scenarios import conveyor_liftoff, liftoff_model
from scipy.optimize import brentq, fsolve

# Reference conveyor (docs/model.md, "The reference conveyor"), written out independently.
K = 2.4639e-4  # N·m²/A²
I_PM = 9.1  # A
C_PM = 2.4e-3  # m
G = 9.80665  # m/s²
MASS = 280.0  # kg
BOX = (1.2, 1.0, 0.3)  # m
C0 = 3e-3  # m
C_LAND = 5e-3  # m
K_STOP = 1.0e7  # N/m
OMEGA_C = 500.0  # rad/s
N_SEG = 3
POLE = 0.15  # m
CORNERS = [(0.5, 0.4), (0.5, -0.4), (-0.5, 0.4), (-0.5, -0.4)]  # FL, FR, RL, RR [m]
SEG_DX = [-POLE / 2 + (k + 0.5) * POLE / N_SEG for k in range(N_SEG)]  # −0.05, 0, +0.05 m
HOLD = (3.0, 6.5)  # s


def force(i, c):
    """Seed 001 Eq 1 for one whole magnet [N]."""
    return K * (i + I_PM) ** 2 / (c + C_PM) ** 2


def i_equilibrium(mass: float, gap: float = C0) -> float:
    return math.sqrt(mass * G / 4.0 * (gap + C_PM) ** 2 / K) - I_PM


def rest_deflection(mass: float = MASS) -> float:
    """Static sink of each corner on its landing stop at 0 A [m]: k δ = m g/4 − F(0, c_land + δ)."""
    w = mass * G / 4.0
    return brentq(lambda d: K_STOP * d - (w - force(0.0, C_LAND + d)), 0.0, 1e-3, xtol=1e-16)


def rotation(q) -> np.ndarray:
    """Body → world rotation of the unit quaternion [w, x, y, z]."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat(axis: str, angle: float) -> np.ndarray:
    q = np.zeros(4)
    q[0] = math.cos(angle / 2)
    q[1 + "xyz".index(axis)] = math.sin(angle / 2)
    return q


def qmul(p, q) -> np.ndarray:
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ]
    )


def window(r, t0: float, t1: float) -> np.ndarray:
    return (r.t >= t0) & (r.t <= t1)


@pytest.fixture(scope="module")
def run_1e3():
    return conveyor_liftoff(dt=1e-3)


@pytest.fixture(scope="module")
def run_1e4():
    return conveyor_liftoff(dt=1e-4)


@pytest.fixture(scope="module")
def run_dopri5():
    return conveyor_liftoff(method="dopri5", rtol=1e-7, atol=1e-10)


@pytest.fixture(scope="module")
def run_300kg():
    return conveyor_liftoff(mass=300.0)


@pytest.fixture(params=["dt=1e-3", "dt=1e-4"])
def rk4_run(request, run_1e3, run_1e4):
    return {"dt=1e-3": run_1e3, "dt=1e-4": run_1e4}[request.param]


# ---- levitation and rest ------------------------------------------------------------------------
def test_holds_nominal_gap_while_levitated(rk4_run):
    sel = window(rk4_run, *HOLD)
    err = np.abs(rk4_run.gap[sel] - C0).max()
    assert err < 10e-6, f"max |gap − 3 mm| over 3–6.5 s: {err * 1e6:.3f} um"


def test_rests_on_the_stops_at_the_end(rk4_run):
    r = rk4_run
    sel = r.t >= 9.5
    expected = C_LAND + rest_deflection()
    assert 20e-6 < expected - C_LAND < 40e-6  # the oracle: ~32 µm sink on a 1e7 N/m stop
    err = np.abs(r.gap[sel] - expected).max()
    assert err < 1e-9, f"gap {r.gap[sel].max() * 1e3:.7f} mm vs {expected * 1e3:.7f} mm"
    assert np.abs(r.velocity[sel]).max() < 1e-9
    assert np.abs(r.current[sel]).max() < 1e-9


def test_rests_on_the_stops_before_control_switches_on(rk4_run):
    r = rk4_run
    sel = window(r, 0.2, 0.999)
    expected = C_LAND + rest_deflection()
    err = np.abs(r.gap[sel] - expected).max()
    assert err < 1e-9, f"gap {r.gap[sel].max() * 1e3:.7f} mm vs {expected * 1e3:.7f} mm"
    assert np.all(r.current[r.t < 1.0] == 0.0)
    assert np.abs(r.velocity[sel]).max() < 1e-9


def test_initial_state_is_the_static_rest_on_the_stops(run_1e3):
    """At t = 0 the conveyor should already sit at its static rest (no start transient):
    gap = c_land + δ with k δ = m g/4 − F(0, c_land + δ), forces in balance."""
    r = run_1e3
    expected = C_LAND + rest_deflection()
    imbalance = r.force[0].sum() + r.stop_force[0].sum() - MASS * G
    assert abs(r.gap[0, 0] - expected) < 1e-9 and abs(imbalance) < 1e-3, (
        f"initial gap {r.gap[0, 0] * 1e3:.7f} mm vs static rest {expected * 1e3:.7f} mm "
        f"({(r.gap[0, 0] - expected) * 1e6:+.3f} um); force imbalance {imbalance:+.3f} N"
    )


def test_steady_ramp_velocity_of_the_pd_loop(run_1e4):
    """On the 5 → 3 mm ramp (2 mm/s) the P part sees the tracking error while the force must
    stay m g/4, i.e. i − i0 = (k_c/k_i)(c − c0) with k_c/k_i = (i0 + i_pm)/(c0 + c_pm). With
    i − i0 = k_p (c − c_ref) + const the body climbs at v = k_p v_ref / (k_p − k_c/k_i)."""
    r = run_1e4
    k_p = r.meta["k_p"]
    slope = (i_equilibrium(MASS) + I_PM) / (C0 + C_PM)  # k_c / k_i [A/m]
    v_ref = 2e-3  # m/s
    expected = k_p * v_ref / (k_p - slope)
    sel = window(r, 1.6, 1.95)
    v = r.velocity[sel, 2]
    assert np.abs(v - expected).max() < 1e-4 * expected, (
        f"ramp velocity {v.min() * 1e3:.6f}–{v.max() * 1e3:.6f} mm/s, "
        f"closed form {expected * 1e3:.6f} mm/s"
    )


# ---- events -------------------------------------------------------------------------------------
def test_liftoff_and_touchdown_events(rk4_run):
    events = rk4_run.events
    stops = set(rk4_run.stop_names)
    assert len(stops) == 4
    lift = [e for e in events if e.kind == "liftoff"]
    down = [e for e in events if e.kind == "touchdown"]
    assert {e.element for e in lift} == stops, [str(e) for e in events]
    assert {e.element for e in down} == stops, [str(e) for e in events]
    assert all(1.0 < e.time < 2.0 for e in lift), [str(e) for e in lift]
    assert all(7.0 < e.time < 8.5 for e in down), [str(e) for e in down]
    bad = [e for e in events if e.kind in ("rail_contact", "collision", "unstable")]
    assert not bad, [str(e) for e in bad]


# ---- symmetry and mass -------------------------------------------------------------------------
def test_symmetric_corners_are_equal(run_1e3):
    r = run_1e3
    for name in ("gap", "gap_rate", "current", "force"):
        a = getattr(r, name)
        scale = max(np.abs(a).max(), 1e-30)
        assert np.abs(a - a[:, :1]).max() <= 1e-9 * scale, name
    assert np.abs(r.euler).max() < 1e-12
    assert np.abs(r.angular_velocity).max() < 1e-12
    assert np.abs(r.position[:, :2]).max() < 1e-12


def test_heavier_conveyor_levitates(run_300kg):
    r = run_300kg
    sel = window(r, *HOLD)
    err = np.abs(r.gap[sel] - C0).max()
    assert err < 10e-6, f"300 kg: max |gap − 3 mm| over 3–6.5 s: {err * 1e6:.3f} um"
    mean = r.current[sel].mean(axis=0)
    assert np.all(np.abs(mean - i_equilibrium(300.0)) < 1e-3), (mean, i_equilibrium(300.0))
    assert not [e for e in r.events if e.kind in ("rail_contact", "collision", "unstable")]


def test_offset_centre_of_mass_static_balance():
    """Centre of mass moved 50 mm forward and 30 mm right (through ``Body.com``): each corner's
    PD loop settles where i_j = i0 + k_p (c_j − c0) carries its share. The rigid body's three
    equilibrium equations (vertical force, two moments about the centre of mass) fix its
    height, pitch and roll; solved here with Eq 1 per segment on the tilted geometry."""
    model, _, builder = liftoff_model()
    com = np.array([0.05, -0.03, 0.0])
    builder.bodies[0] = dataclasses.replace(builder.bodies[0], com=tuple(com))
    r = maglev.simulate(builder.build(), t_end=10.0, dt=1e-3)
    assert not [e for e in r.events if e.kind in ("rail_contact", "collision", "unstable")]
    i0 = i_equilibrium(MASS)
    k_p = builder.magnets[0].controller.k_p

    def pose(x):
        z, pitch, roll = x
        return np.array([0.0, 0.0, z]), rotation(qmul(quat("y", pitch), quat("x", roll)))

    def sensor_gaps(x):
        r0, rot = pose(x)
        return np.array([-(r0 + rot @ [xm, ym, 0.0])[2] for xm, ym in CORNERS])

    def residual(x):
        r0, rot = pose(x)
        currents = i0 + k_p * (sensor_gaps(x) - C0)
        r_com = r0 + rot @ com
        total = np.zeros(3)
        moment = np.zeros(3)
        for (xm, ym), i in zip(CORNERS, currents, strict=True):
            for dx in SEG_DX:
                p = r0 + rot @ [xm + dx, ym, 0.0]
                f = np.array([0.0, 0.0, force(i, -p[2]) / N_SEG])
                total += f
                moment += np.cross(p - r_com, f)
        return [total[2] / (MASS * G) - 1.0, moment[0] / (MASS * G), moment[1] / (MASS * G)]

    x = fsolve(residual, [-C0, 0.0, 0.0], xtol=1e-14)
    assert np.abs(residual(x)).max() < 1e-12
    expected = sensor_gaps(x)
    sel = window(r, 4.0, 6.5)
    got = r.gap[sel]
    assert np.ptp(expected) > 0.1e-3  # the offset really tilts the body
    err = np.abs(got - expected).max()
    assert err < 10e-9, (
        f"settled gaps {got.mean(axis=0) * 1e3} mm vs static balance {expected * 1e3} mm"
    )
    # Planarity of a rigid body: c_FL + c_RR = c_FR + c_RL.
    g = got.mean(axis=0)
    assert abs(g[0] + g[3] - g[1] - g[2]) < 1e-9


# ---- integrators --------------------------------------------------------------------------------
def test_dopri5_agrees_with_rk4(run_dopri5, run_1e4):
    assert run_dopri5.t.shape == run_1e4.t.shape
    np.testing.assert_allclose(run_dopri5.t, run_1e4.t, rtol=0, atol=1e-9)
    diff = np.abs(run_dopri5.gap - run_1e4.gap)
    k = np.unravel_index(np.argmax(diff), diff.shape)
    assert diff.max() < 0.5e-6, (
        f"dopri5 vs RK4 dt=1e-4: {diff.max() * 1e6:.4f} um at t = {run_1e4.t[k[0]]:.3f} s"
    )


def test_rk4_converges_with_step(run_1e3, run_1e4):
    """Step convergence: dividing the RK4 step by 10 moves the gaps by well under 2 µm."""
    diff = np.abs(run_1e3.gap - run_1e4.gap).max()
    assert diff < 2e-6, f"RK4 1e-3 vs 1e-4: {diff * 1e6:.4f} um"


# ---- Result API on a real run -------------------------------------------------------------------
def test_result_shapes_and_exports(run_1e3):
    r = run_1e3
    n = r.t.size
    assert n == 10001
    assert r.t[0] == 0.0 and r.t[-1] == pytest.approx(10.0, abs=1e-12)
    for name in ("gap", "current", "force", "gap_rate", "current_ref", "stop_force"):
        assert getattr(r, name).shape == (n, 4), name
    for name in ("position", "velocity", "acceleration", "angular_velocity", "euler"):
        assert getattr(r, name).shape == (n, 3), name
    assert r.quaternion.shape == (n, 4)
    ds = r.to_xarray()
    assert ds["gap"].shape == (n, 4)
    np.testing.assert_array_equal(ds["gap"].values, r.gap)
    np.testing.assert_array_equal(ds["time"].values, r.t)
    assert ds["gap"].attrs["units"] == "m"
    assert list(ds["magnet"].values) == r.magnet_names
    assert sorted(ds["event_kind"].values.tolist()) == sorted(e.kind for e in r.events)
    df = r.to_dataframe()
    assert len(df) == n
    np.testing.assert_array_equal(df.index.to_numpy(), r.t)
    np.testing.assert_array_equal(df["gap[front_left]"].to_numpy(), r.gap[:, 0])
    np.testing.assert_array_equal(df["current[rear_right]"].to_numpy(), r.current[:, 3])


def test_position_matches_gap(run_1e3):
    """Level body under rails at z = 0: the body origin sits at z = −gap."""
    r = run_1e3
    np.testing.assert_allclose(r.position[:, 2], -r.gap[:, 0], rtol=0, atol=1e-12)


def test_acceleration_is_zero_while_levitated(run_1e3):
    sel = window(run_1e3, *HOLD)
    assert np.abs(run_1e3.acceleration[sel]).max() < 1e-3


def test_acceleration_is_the_derivative_of_velocity(run_1e3):
    r = run_1e3
    sel = window(r, 1.2, 1.9)
    a = r.acceleration[sel, 2]
    fd = np.gradient(r.velocity[:, 2], r.t)[sel]
    peak = np.abs(a).max()
    assert peak > 0.05, f"the lift-off transient should accelerate the body: {peak:.3g} m/s²"
    err = np.abs(fd - a).max()
    assert err < 0.03 * peak, f"|a − dv/dt| ≤ {err:.3e} m/s² vs peak {peak:.3e} m/s²"
    # And velocity is the derivative of position (the same check one level down).
    v_fd = np.gradient(r.position[:, 2], r.t)[sel]
    v = r.velocity[sel, 2]
    assert np.abs(v_fd - v).max() < 0.03 * np.abs(v).max()


# ---- force balance ------------------------------------------------------------------------------
@pytest.mark.parametrize("span", [(0.2, 0.999), HOLD, (9.5, 10.0)], ids=["rest", "hold", "landed"])
def test_force_balance_at_rest(run_1e3, span):
    r = run_1e3
    sel = window(r, *span)
    total = r.force[sel].sum(axis=1) + r.stop_force[sel].sum(axis=1)
    err = np.abs(total - MASS * G).max()
    assert err < 1e-3, f"magnet + stop forces − m g: {err:.3e} N over {span} s"


def test_stop_forces_vanish_while_levitated_and_magnets_follow_eq1(run_1e3):
    r = run_1e3
    sel = window(r, *HOLD)
    assert np.all(r.stop_force[sel] == 0.0)
    # At a level pose every segment sees the sensor gap: F = Eq 1 at (current, gap).
    np.testing.assert_allclose(r.force, force(r.current, r.gap), rtol=1e-10)


# ---- rigid-body moments from the segment forces -------------------------------------------------
POSES = {
    "pitch": (1.0e-3, 0.0, (0.0, 0.0, 0.0, 0.0)),
    "roll": (0.0, 1.2e-3, (0.0, 0.0, 0.0, 0.0)),
    "pitch+roll, unequal currents": (1.0e-3, -0.7e-3, (0.5, -0.3, 1.0, 0.2)),
}


@pytest.mark.parametrize("pose", POSES.values(), ids=POSES.keys())
def test_moments_from_segment_forces(pose):
    pitch, roll, currents = pose
    model, _, _ = liftoff_model()
    ix = {name: k for k, name in enumerate(model.state_names)}
    q = qmul(quat("y", pitch), quat("x", roll))
    y = np.array(model.initial_state(), dtype=float)
    y[ix["conveyor.z"]] = -C0
    for k, c in zip(("qw", "qx", "qy", "qz"), q, strict=True):
        y[ix[f"conveyor.{k}"]] = c
    for name, i in zip(model.magnet_names, currents, strict=True):
        y[ix[f"{name}.current"]] = i

    # Hand computation: 12 segment forces, vertical (rail normal +z), about the centre of mass.
    rot = rotation(q)
    r0 = np.array([0.0, 0.0, -C0])
    total = np.zeros(3)
    torque = np.zeros(3)
    for (xm, ym), i in zip(CORNERS, currents, strict=True):
        centre_gap = -(r0 + rot @ [xm, ym, 0.0])[2]
        assert 1e-3 < centre_gap < 5e-3  # no stop in contact
        for dx in SEG_DX:
            p = rot @ [xm + dx, ym, 0.0]
            f = np.array([0.0, 0.0, force(i, -(r0 + p)[2]) / N_SEG])
            total += f
            torque += np.cross(p, f)
    a, b, c = BOX
    inertia = MASS / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    wdot = rot.T @ torque / inertia  # ω = 0: no gyroscopic term; body axes
    vdot = rot.T @ (total / MASS - [0.0, 0.0, G])  # body-axis origin acceleration
    idot = -OMEGA_C * np.asarray(currents)  # control off: i_ref = 0

    ydot = model.derivative(0.5, y, mode_time=0.5)
    got_w = ydot[[ix["conveyor.wx"], ix["conveyor.wy"], ix["conveyor.wz"]]]
    got_v = ydot[[ix["conveyor.vx"], ix["conveyor.vy"], ix["conveyor.vz"]]]
    got_i = ydot[[ix[f"{n}.current"] for n in model.magnet_names]]
    assert np.abs(wdot).max() > 0.1  # the pose does produce a moment
    np.testing.assert_allclose(got_w, wdot, rtol=1e-9, atol=1e-12 * np.abs(wdot).max())
    np.testing.assert_allclose(got_v, vdot, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got_i, idot, rtol=1e-12, atol=1e-12)
    # At rest the coordinates do not move.
    np.testing.assert_array_equal(ydot[: ix["conveyor.wx"]], 0.0)
