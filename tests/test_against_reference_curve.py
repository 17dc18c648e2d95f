"""Compare maglev's curved guideway against the independent NumPy/SciPy reference.

The reference (tests/reference_curve.py, no maglev inside: closed-form tangents and arcs,
Fresnel or ``quad`` clothoids, brentq projection, finite-difference gap rates, Newton-Euler
in world coordinates, the conveyor of tests/reference_model.py) is checked on its own first
(closed forms, a circle, a straight rail).  The maglev model is written here as a raw JSON
spec dict (``guideway``, a ``track`` body, the conveyor on a ``free`` joint under it, four
track rails, four magnets), not through the Python builder, and compared:

* at perturbed states (off-centre, tilted, spinning, off-nominal currents) along a
  tangent -> clothoid (cant ramp) -> arc -> clothoid (kappa != 0 at both ends) -> clothoid
  (to kappa = 0) -> tangent alignment with raised, rolled and profiled rails: world pose and
  velocity of the body, sensor gaps, gap rates, magnet forces, current commands, world
  accelerations;
* over a 2 s run at 3 m/s from a tangent through a clothoid into an arc with balancing
  cant: maglev dopri5 (tight) and RK4 (dt = 0.1 ms) against SciPy DOP853, sensor gaps and
  world COM position at 50 Hz.

Units: m, s, rad, A, N.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import reference_curve as rc
import reference_model as rm
import scipy.integrate

CORNERS = ("front_left", "front_right", "rear_left", "rear_right")
G = 9.80665
SPEED = 3.0  # m/s


# --------------------------------------------------------------------------------------
# Capability probe
# --------------------------------------------------------------------------------------


def _probe_guideway() -> bool:
    try:
        from maglev import _maglev

        spec = {
            "guideway": {"sections": [{"type": "tangent", "length": 10.0}]},
            "bodies": [
                {
                    "name": "track",
                    "mass": 0.0,
                    "inertia": [[0.0] * 3] * 3,
                    "joint": {"type": "track", "s0": 1.0, "speed": 1.0},
                },
                {
                    "name": "car",
                    "mass": 1.0,
                    "inertia": [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]],
                    "joint": {"type": "free", "parent": "track"},
                },
            ],
            "rails": [{"name": "r", "track": {"lateral": 0.4}}],
        }
        _maglev.Model.from_json(json.dumps(spec))
        return True
    except Exception:
        return False


needs_guideway = pytest.mark.skipif(
    not _probe_guideway(), reason="maglev's core has no curved guideway yet"
)


# --------------------------------------------------------------------------------------
# Geometry and specs
# --------------------------------------------------------------------------------------


def balancing_cant(kappa: float, speed: float = SPEED) -> float:
    return -math.atan(kappa * speed * speed / G)


#: Tangent -> clothoid (cant ramp) -> arc -> clothoid (kappa 0.15 -> 0.05: quad) ->
#: clothoid (to kappa = 0: backwards Fresnel) -> tangent; 26 m, turning 1.65 rad.
WINDING = {
    "start_position": [3.0, -2.0],
    "start_heading": 0.4,
    "sections": [
        {"type": "tangent", "length": 4.0, "cant": 0.01},
        {
            "type": "clothoid",
            "length": 6.0,
            "curvature_start": 0.0,
            "curvature_end": 0.15,
            "cant_start": 0.01,
            "cant_end": -0.03,
        },
        {"type": "arc", "length": 5.0, "curvature": 0.15, "cant": -0.03},
        {
            "type": "clothoid",
            "length": 4.0,
            "curvature_start": 0.15,
            "curvature_end": 0.05,
            "cant_start": -0.03,
            "cant_end": -0.01,
        },
        {
            "type": "clothoid",
            "length": 4.0,
            "curvature_start": 0.05,
            "curvature_end": 0.0,
            "cant_start": -0.01,
            "cant_end": 0.0,
        },
        {"type": "tangent", "length": 3.0},
    ],
}

KAPPA_RUN = 0.02  # 1/m (R = 50 m)
#: The run: tangent, clothoid with the cant ramping to the balancing cant of 3 m/s, arc.
RUN = {
    "sections": [
        {"type": "tangent", "length": 1.2},
        {
            "type": "clothoid",
            "length": 4.5,
            "curvature_start": 0.0,
            "curvature_end": KAPPA_RUN,
            "cant_start": 0.0,
            "cant_end": balancing_cant(KAPPA_RUN),
        },
        {"type": "arc", "length": 10.0, "curvature": KAPPA_RUN, "cant": balancing_cant(KAPPA_RUN)},
    ]
}


def _profile(seed: int, length: float, amplitude: float) -> dict:
    """Long-wave profile samples (0.25 m spacing) with a little noise [m]."""
    rng = np.random.default_rng(seed)
    s = np.arange(0.0, length + 0.25 + 1e-9, 0.25)
    v = amplitude * (np.sin(2 * np.pi * s / 7.0 + seed) + 0.5 * np.cos(2 * np.pi * s / 3.1))
    v += 0.01 * amplitude * rng.standard_normal(s.size)
    return {"s0": 0.0, "spacing": 0.25, "values": v.tolist()}


def winding_rails(p: rm.Params) -> list[dict]:
    """Four track rails over the magnets: raised, rolled, with vertical/lateral profiles."""
    length = sum(d["length"] for d in WINDING["sections"])
    (_, yl), (_, yr) = p.magnet_xy[0], p.magnet_xy[1]
    return [
        {
            "name": "rail_fl",
            "track": {"lateral": yl, "height": 0.0, "roll": 0.0},
            "vertical_profile": _profile(1, length, 3e-4),
        },
        {
            "name": "rail_fr",
            "track": {"lateral": yr, "height": 1e-3, "roll": 0.04},
            "vertical_profile": _profile(2, length, 2e-4),
            "lateral_profile": _profile(3, length, 2e-3),
        },
        {
            "name": "rail_rl",
            "track": {"lateral": yl, "height": -5e-4, "roll": -0.03},
            "lateral_profile": _profile(4, length, 2e-3),
        },
        {"name": "rail_rr", "track": {"lateral": yr}},
    ]


def flat_rails(p: rm.Params) -> list[dict]:
    return [
        {"name": f"rail_{k}", "track": {"lateral": p.magnet_xy[k][1]}} for k in range(len(CORNERS))
    ]


def model_spec(
    p: rm.Params,
    guideway: dict,
    rails: list[dict],
    s0: float,
    speed: float,
    acceleration: float = 0.0,
    z0: float = -3e-3,
) -> dict:
    """The conveyor under ``rails`` on a track frame, as a raw maglev JSON spec dict.

    Control on from t = 0, constant reference ``p.c0``, bias and initial current ``p.i0``.
    """
    magnets = []
    for k, (x, y) in enumerate(p.magnet_xy):
        magnets.append(
            {
                "name": CORNERS[k],
                "body": "conveyor",
                "rail": rails[k]["name"],
                "position": [x, y, 0.0],
                "axis": [1.0, 0.0, 0.0],
                "length": p.pole_length,
                "n_segments": p.n_seg,
                "law": {"type": "empm", "k": p.k_mag, "i_pm": p.i_pm, "c_pm": p.c_pm},
                "driver": {"cutoff": p.omega_c, "current_limit": p.i_max},
                "controller": {
                    "type": "pd",
                    "k_p": p.k_p,
                    "k_d": p.k_d,
                    "i_bias": p.i0,
                    "on_time": 0.0,
                    "reference": {"times": [0.0], "values": [p.c0]},
                },
                "initial_current": p.i0,
            }
        )
    ix, iy, iz = p.inertia
    return {
        "gravity": [0.0, 0.0, -p.g],
        "guideway": guideway,
        "bodies": [
            {
                "name": "track",
                "mass": 0.0,
                "inertia": [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
                "joint": {
                    "type": "track",
                    "s0": s0,
                    "speed": speed,
                    "acceleration": acceleration,
                },
            },
            {
                "name": "conveyor",
                "mass": p.mass,
                "com": [0.0, 0.0, 0.0],
                "inertia": [[ix, 0.0, 0.0], [0.0, iy, 0.0], [0.0, 0.0, iz]],
                "joint": {
                    "type": "free",
                    "parent": "track",
                    "q0": [0.0, 0.0, z0, 1.0, 0.0, 0.0, 0.0],
                    "v0": [0.0] * 6,
                },
            },
        ],
        "rails": rails,
        "magnets": magnets,
    }


def reference_of(p: rm.Params, spec: dict, **kw) -> rc.CurvedConveyor:
    """The reference conveyor for a spec written by :func:`model_spec`."""
    joint = spec["bodies"][0]["joint"]
    return rc.CurvedConveyor(
        p,
        rc.Alignment.from_spec(spec["guideway"]),
        [rc.TrackRail.from_spec(r) for r in spec["rails"]],
        joint["s0"],
        joint["speed"],
        joint.get("acceleration", 0.0),
        **kw,
    )


def _axis_angle_quat(w: np.ndarray) -> np.ndarray:
    th = float(np.linalg.norm(w))
    if th == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate(([math.cos(th / 2)], math.sin(th / 2) * w / th))


# --------------------------------------------------------------------------------------
# The reference on its own
# --------------------------------------------------------------------------------------


def test_arc_geometry_is_the_circle():
    r_arc, psi0, x0, y0 = 12.5, 0.7, 1.0, -3.0
    al = rc.Alignment([rc.Section("arc", 30.0, 1 / r_arc, 1 / r_arc, -0.05, -0.05)], (x0, y0), psi0)
    cx, cy = x0 - r_arc * math.sin(psi0), y0 + r_arc * math.cos(psi0)  # centre, to the left
    s = np.linspace(0.0, 30.0, 41)
    e = al.evaluate(s)
    ang = psi0 - math.pi / 2 + s / r_arc
    np.testing.assert_allclose(e["x"], cx + r_arc * np.cos(ang), rtol=0, atol=1e-13)
    np.testing.assert_allclose(e["y"], cy + r_arc * np.sin(ang), rtol=0, atol=1e-13)
    np.testing.assert_allclose(e["heading"], psi0 + s / r_arc, rtol=0, atol=1e-15)
    assert np.all(e["curvature"] == 1 / r_arc)
    assert np.all(e["cant"] == -0.05) and np.all(e["cant_rate"] == 0.0)
    # Frame: t along the heading, z_t up canted towards the centre (negative cant, left turn).
    c, rot = al.frame(10.0)
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-15)
    assert np.linalg.det(rot) == pytest.approx(1.0, abs=1e-15)
    n_h = np.array([-math.sin(psi0 + 0.8), math.cos(psi0 + 0.8), 0.0])
    assert rot[:, 2] @ n_h == pytest.approx(math.sin(0.05), abs=1e-15)  # leans to the centre


def test_clothoid_fresnel_and_quad_paths_agree():
    al_f = rc.Alignment.from_spec(WINDING)
    al_q = rc.Alignment.from_spec(WINDING, clothoid_method="quad")
    s = np.linspace(0.0, al_f.length, 261)
    ef, eq = al_f.evaluate(s), al_q.evaluate(s)
    for key in ("x", "y"):
        np.testing.assert_allclose(ef[key], eq[key], rtol=0, atol=2e-14)
    # A clothoid not starting at kappa = 0 (quad) is the tail of one that does (Fresnel).
    tail = rc.Alignment([rc.Section("clothoid", 4.0, 0.1, 0.3, 0, 0)], (0, 0), 0.0)
    whole_start = rc.Alignment([rc.Section("clothoid", 6.0, 0.0, 0.3, 0, 0)], (0, 0), 0.0)
    x2, y2, psi2 = whole_start.point(2.0)[:3]
    shifted = rc.Alignment([rc.Section("clothoid", 4.0, 0.1, 0.3, 0, 0)], (x2, y2), psi2)
    for u in (0.5, 2.0, 4.0):
        a, b = shifted.point(u), whole_start.point(2.0 + u)
        assert a[0] == pytest.approx(b[0], abs=1e-14) and a[1] == pytest.approx(b[1], abs=1e-14)
        assert a[2] == pytest.approx(b[2], abs=1e-15)
    assert tail.point(4.0)[3] == pytest.approx(0.3, abs=1e-15)


def test_alignment_derivatives_and_continuity():
    al = rc.Alignment.from_spec(WINDING)
    h = 1e-5
    for s in np.linspace(0.3, al.length - 0.3, 37):
        if min(abs(s - j) for j in al.joints) < 2 * h:
            continue
        xp, yp, pp, kp = al.point(s + h)[:4]
        xm, ym, pm, km = al.point(s - h)[:4]
        x, y, psi, kappa, phi, dk, dphi = al.point(s)
        assert (xp - xm) / (2 * h) == pytest.approx(math.cos(psi), abs=1e-9)
        assert (yp - ym) / (2 * h) == pytest.approx(math.sin(psi), abs=1e-9)
        assert (pp - pm) / (2 * h) == pytest.approx(kappa, abs=1e-9)
        assert (kp - km) / (2 * h) == pytest.approx(dk, abs=1e-9)
    for j in al.joints:  # position and heading continuous across the joints
        a, b = al.point(j - 1e-12), al.point(j)
        assert a[0] == pytest.approx(b[0], abs=1e-11) and a[1] == pytest.approx(b[1], abs=1e-11)
        assert a[2] == pytest.approx(b[2], abs=1e-11)
    # Total turn: sum of the mean curvatures times the lengths.
    turn = sum(0.5 * (s.kappa0 + s.kappa1) * s.length for s in al.sections)
    assert al.point(al.length)[2] - WINDING["start_heading"] == pytest.approx(turn, abs=1e-14)


def test_projection_on_a_circle_is_atan2():
    r_arc = 20.0
    al = rc.Alignment([rc.Section("arc", 60.0, 1 / r_arc, 1 / r_arc, 0.0, 0.0)], (0, 0), 0.0)
    rng = np.random.default_rng(7)
    for _ in range(20):
        ang = rng.uniform(0.05, 2.9)  # angle swept from the start [rad]
        rho = r_arc + rng.uniform(-1.0, 1.0)  # distance from the centre (0, r)
        r = np.array([rho * math.sin(ang), r_arc - rho * math.cos(ang), rng.uniform(-1, 1)])
        s = al.project(r, guess=r_arc * ang + rng.uniform(-0.5, 0.5))
        expected = r_arc * math.atan2(r[0], r_arc - r[1])
        assert s == pytest.approx(expected, abs=1e-12)


def test_fd_gap_rate_on_a_straight_rail_is_the_flat_closed_form():
    psi, cant, roll = 0.3, 0.02, 0.1
    al = rc.Alignment([rc.Section("tangent", 50.0, 0.0, 0.0, cant, cant)], (1.0, 2.0), psi)
    rail = rc.TrackRail(lateral=0.4, height=1e-3, roll=roll)
    rng = np.random.default_rng(3)
    _, rot = al.frame(10.0)
    n = -math.sin(roll) * rot[:, 1] + math.cos(roll) * rot[:, 2]
    for _ in range(10):
        x = np.array([1.0, 2.0, 0.0]) + 10.0 * rot[:, 0] + rng.uniform(-0.01, 0.01, 3)
        v = rng.uniform(-3.0, 3.0, 3)
        w = rng.uniform(-0.5, 0.5, 3)
        q = _axis_angle_quat(rng.uniform(-0.05, 0.05, 3))
        rb_body = np.array([0.5, 0.4, 0.0])
        rbody = rm.rotation(q)
        motion = rc.rigid_motion(x, v, rbody, w, rb_body)
        r0 = motion(0.0)
        g, s = rc.gap(al, rail, r0, 10.5)
        c, _ = al.frame(s)
        # Flat closed form: g = n . (c + d y_t + h z_t - r), g_dot = -n . r_dot.
        face = c + 0.4 * rot[:, 1] + 1e-3 * rot[:, 2]
        assert g == pytest.approx(float(n @ (face - r0)), abs=1e-15)
        rate = rc.gap_rate_fd(al, rail, motion, s, 1e-4, order=4)
        expected = -float(n @ (v + np.cross(w, rbody @ rb_body)))
        assert rate == pytest.approx(expected, abs=2e-11)


def spec_gap_rate(al: rc.Alignment, rail: rc.TrackRail, r, rdot, s, dy=None, dz=None) -> float:
    """The spec's closed-form gap rate (section 3), for cross-checking the FD oracle."""
    c, rot = al.frame(s)
    _, _, psi, kappa, _, _, dphi = al.point(s)
    t, yt, zt = rot[:, 0], rot[:, 1], rot[:, 2]
    n_h = np.array([-math.sin(psi), math.cos(psi), 0.0])
    d = r - c
    sdot = float(t @ rdot) / (1.0 - kappa * float(d @ n_h))
    rho_y, rho_z = float(d @ yt), float(d @ zt)
    rho_y_dot = float(rdot @ yt) + sdot * dphi * rho_z
    rho_z_dot = float(rdot @ zt) - sdot * dphi * rho_y
    ny, nz = -math.sin(rail.roll), math.cos(rail.roll)
    yp = dy(s) if dy is not None else 0.0
    zp = dz(s) if dz is not None else 0.0
    return ny * (yp * sdot - rho_y_dot) + nz * (zp * sdot - rho_z_dot)


def test_fd_gap_rate_on_the_curve_matches_the_spec_closed_form():
    """The oracle's FD rate and the spec's formula agree on canted, curved, profiled rails
    (evidence for the formula the core implements, from an independent derivation)."""
    p = rm.Params()
    al = rc.Alignment.from_spec(WINDING)
    rails = [rc.TrackRail.from_spec(r) for r in winding_rails(p)]
    rng = np.random.default_rng(11)
    worst = 0.0
    for s_mid in (2.0, 7.0, 12.5, 17.0, 21.0, 24.0):
        _, rot_t = al.frame(s_mid)
        c_t, _ = al.frame(s_mid)
        x = c_t + rot_t @ np.array([0.02, 0.003, -3e-3])
        v = rot_t @ np.array([3.0, 0.05, -0.02]) + rng.uniform(-0.05, 0.05, 3)
        w = rng.uniform(-0.2, 0.2, 3)
        rbody = rot_t @ rm.rotation(_axis_angle_quat(rng.uniform(-0.01, 0.01, 3)))
        for k, rail in enumerate(rails):
            b = np.array([*p.magnet_xy[k], 0.0])
            motion = rc.rigid_motion(x, v, rbody, w, b)
            r0 = motion(0.0)
            _, s = rc.gap(al, rail, r0, s_mid + float(rot_t[:, 0] @ (r0 - x)))
            fd = rc.gap_rate_fd(al, rail, motion, s, 1e-4, order=4)
            dy = rail.lateral_profile.spline.derivative() if rail.lateral_profile else None
            dz = rail.vertical.spline.derivative() if rail.vertical else None
            closed = spec_gap_rate(al, rail, r0, v + np.cross(w, rbody @ b), s, dy, dz)
            worst = max(worst, abs(fd - closed))
    assert worst < 1e-9, f"max |FD - closed form| = {worst:.3e} m/s"


def test_sampled_profile_is_scipys_not_a_knot_spline():
    prof = rc.SampledProfile(1.0, 0.5, [0.0, 1.0, 8.0, 27.0, 64.0, 125.0])
    s = np.linspace(1.0, 3.5, 11)
    cubic = ((s - 1.0) / 0.5) ** 3  # not-a-knot reproduces a cubic exactly
    np.testing.assert_allclose([prof(v) for v in s], cubic, rtol=0, atol=1e-12)
    with pytest.raises(ValueError):
        prof(3.6)


def test_track_frame_velocity_is_the_derivative_of_a_fixed_point():
    """world_state's velocities are d/dt of a track-fixed point and frame (FD in s)."""
    p = rm.Params()
    cv = rc.CurvedConveyor(p, rc.Alignment.from_spec(WINDING), [rc.TrackRail()] * 4, 7.0, 3.0)
    p_rel = np.array([0.1, 0.05, -3e-3])
    y = cv.world_state(p_rel=p_rel)
    h = 1e-6
    ends = []
    for ds in (h, -h):
        c, rot = cv.al.frame(7.0 + ds)
        ends.append((c + rot @ p_rel, rot))
    np.testing.assert_allclose(y[rc.VEL], 3.0 * (ends[0][0] - ends[1][0]) / (2 * h), atol=1e-8)
    rdot = 3.0 * (ends[0][1] - ends[1][1]) / (2 * h)
    _, rot = cv.al.frame(7.0)
    skew = rdot @ rot.T
    w_world = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
    np.testing.assert_allclose(rm.rotation(y[rc.QUAT]) @ y[rc.OMEGA], w_world, atol=1e-8)


def test_reference_reduces_to_the_flat_reference_on_a_straight_track():
    """Heading 0, no cant, rails at the magnets' y: the curved oracle's dynamics equal
    tests/reference_model.py's (control on, the same reference gap) at a tilted state."""
    p = rm.Params()
    al = rc.Alignment([rc.Section("tangent", 20.0, 0.0, 0.0, 0.0, 0.0)], (-10.0, 0.0), 0.0)
    rails = [rc.TrackRail(lateral=y) for _, y in p.magnet_xy]
    t = 4.0  # hold phase of the flat reference (c_ref = 3 mm, control on)
    cv = rc.CurvedConveyor(p, al, rails, 10.0, 0.0, c_ref=lambda tt: rm.c_ref(tt, p), fd_order=4)
    cv.fd_delta = 1e-4
    y = rm.initial_state(p)
    y[2] = -3.2e-3
    y[rc.VEL] = [0.3, -0.1, 0.02]
    y[rc.QUAT] = _axis_angle_quat(np.array([2e-3, -1e-3, 0.2]))
    y[rc.OMEGA] = [0.05, -0.03, 0.4]
    y[rc.CUR] = [0.1, -0.2, 0.3, -0.1]
    e = cv.evaluate(t, y)
    flat = rm.rhs(t, y, p)
    gap, rate, _ = rm.point_gaps(y, p)
    np.testing.assert_allclose(e["gap"], gap[-4:], rtol=0, atol=1e-15)
    np.testing.assert_allclose(e["gap_rate"], rate[-4:], rtol=0, atol=1e-10)
    np.testing.assert_allclose(e["segment_gap"].ravel(), gap[:-4], rtol=0, atol=1e-15)
    np.testing.assert_allclose(e["dy"][:13], flat[:13], rtol=1e-12, atol=1e-11)
    np.testing.assert_allclose(e["dy"][13:], flat[13:], rtol=0, atol=1e-5)


# --------------------------------------------------------------------------------------
# maglev against the reference
# --------------------------------------------------------------------------------------


def _build(spec: dict):
    from maglev import _maglev

    return _maglev.Model.from_json(json.dumps(spec))


def _sample0(model, y: np.ndarray) -> dict:
    """maglev's outputs at (t = 0, y): one tiny RK4 step, first sample."""
    out = model.simulate(t_end=1e-6, dt=1e-6, output_dt=1e-6, method="rk4", y0=y)
    return {k: np.asarray(v)[0] for k, v in out.items() if isinstance(v, np.ndarray)}


def _perturbed(rng: np.random.Generator, p: rm.Params) -> dict:
    return {
        "p_rel": np.array([rng.uniform(-0.05, 0.05), rng.uniform(-5e-3, 5e-3), -3e-3])
        + np.array([0.0, 0.0, rng.uniform(-4e-4, 4e-4)]),
        "q_rel": _axis_angle_quat(rng.uniform(-1.5e-3, 1.5e-3, 3)),
        "omega_rel": rng.uniform(-0.05, 0.05, 3),
        "v_rel": rng.uniform(-0.05, 0.05, 3),
        "currents": p.i0 + rng.uniform(-0.5, 0.5, 4),
    }


#: Measured (10 states): gaps 2.4e-16 m, gap rates 1.1e-12 m/s (the FD oracle's rounding),
#: forces 1.2e-13 relative, accelerations 1.1e-12 m/s^2 and 4.1e-12 rad/s^2.
GAP_TOL = 1e-13  # m
RATE_TOL = 1e-10  # m/s
#: Track coordinates of the body origin at t = 0: every section, and straddling joints.
S0_CASES = (2.0, 4.2, 7.0, 10.3, 12.5, 15.1, 17.0, 19.4, 21.0, 23.2)


@needs_guideway
def test_alignment_binding_matches_reference():
    from maglev import _maglev

    al = rc.Alignment.from_spec(WINDING)
    bind = _maglev.Alignment.from_json(json.dumps(WINDING))
    assert bind.length == pytest.approx(al.length, abs=1e-12)
    np.testing.assert_allclose(bind.section_starts, al.starts, rtol=0, atol=1e-12)
    s = np.linspace(0.0, al.length, 521)
    got, ref = bind.evaluate(s), al.evaluate(s)
    for key, tol in (("x", 1e-12), ("y", 1e-12), ("heading", 1e-13), ("curvature", 1e-15)):
        err = np.abs(np.asarray(got[key]) - ref[key]).max()
        assert err <= tol, f"{key}: max error {err:.3e}"
    for key in ("cant", "curvature_rate", "cant_rate"):
        np.testing.assert_allclose(got[key], ref[key], rtol=0, atol=1e-15, err_msg=key)
    origins, rots = bind.track_frame(s)
    for k in range(0, s.size, 20):
        c, rot = al.frame(float(s[k]))
        np.testing.assert_allclose(origins[k], c, rtol=0, atol=1e-12)
        np.testing.assert_allclose(rots[k], rot, rtol=0, atol=1e-14)


@needs_guideway
def test_initial_state_world_motion_matches_reference():
    p = rm.Params()
    spec = model_spec(p, RUN, flat_rails(p), 0.6, SPEED)
    cv = reference_of(p, spec)
    model = _build(spec)
    o = _sample0(model, np.asarray(model.initial_state()))
    y = cv.world_state(p_rel=(0.0, 0.0, -3e-3))
    np.testing.assert_allclose(o["body_position"][1], y[rc.POS], rtol=0, atol=1e-13)
    np.testing.assert_allclose(o["body_velocity"][1], y[rc.VEL], rtol=0, atol=1e-13)
    np.testing.assert_allclose(o["gap"], cv.evaluate(0.0, y)["gap"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(o["gap_rate"], 0.0, rtol=0, atol=1e-12)


@needs_guideway
@pytest.mark.parametrize("s0", S0_CASES)
def test_perturbed_states_match_reference(s0):
    """World kinematics, sensor gaps/rates, magnet forces, current commands and world
    accelerations at a perturbed state (track frame at s0, 3 m/s, 0.5 m/s^2)."""
    p = rm.Params()
    spec = model_spec(p, WINDING, winding_rails(p), s0, SPEED, 0.5)
    cv = reference_of(p, spec, fd_delta=1e-4, fd_order=4)
    rng = np.random.default_rng(int(s0 * 10))
    pert = _perturbed(rng, p)
    # The pose and velocity relative to the track frame go into the spec (which gives
    # them relative); the core's state carries the velocities absolute.
    joint = next(b for b in spec["bodies"] if b["name"] == "conveyor")["joint"]
    joint["q0"] = [*map(float, pert["p_rel"]), *map(float, pert["q_rel"])]
    joint["v0"] = [*map(float, pert["omega_rel"]), *map(float, pert["v_rel"])]
    model = _build(spec)
    names = list(model.state_names)
    y_m = np.asarray(model.initial_state(), dtype=float).copy()
    for k, name in enumerate(CORNERS):
        y_m[names.index(f"{name}.current")] = pert["currents"][k]
    y = cv.world_state(**pert)
    o = _sample0(model, y_m)
    e = cv.evaluate(0.0, y)
    rot = rm.rotation(y[rc.QUAT])
    acc_tol = 1e-11 * max(10.0, float(np.abs(e["acceleration"]).max()))  # m/s^2

    checks = [
        ("body_position", o["body_position"][1], y[rc.POS], 1e-13),
        ("body_quaternion", o["body_quaternion"][1], y[rc.QUAT], 1e-14),
        ("body_velocity", o["body_velocity"][1], y[rc.VEL], 1e-13),
        ("body_angular_velocity", o["body_angular_velocity"][1], rot @ y[rc.OMEGA], 1e-14),
        ("gap", o["gap"], e["gap"], GAP_TOL),
        ("gap_rate", o["gap_rate"], e["gap_rate"], RATE_TOL),
        ("force", o["force"] / e["force"] - 1.0, 0.0, 1e-11),
        ("current_ref", o["current_ref"], e["current_ref"], p.k_d * RATE_TOL),
        ("body_acceleration", o["body_acceleration"][1], e["acceleration"], acc_tol),
        ("body_angular_acceleration", o["body_angular_acceleration"][1],
         e["angular_acceleration"], 10 * acc_tol),
    ]  # fmt: skip
    dy = np.asarray(model.derivative(0.0, y_m))
    cur_rate = np.array([dy[names.index(f"{n}.current")] for n in CORNERS])
    checks.append(("current derivative", cur_rate, e["dy"][rc.CUR], p.omega_c * p.k_d * RATE_TOL))
    failures = []
    for name, got, ref, tol in checks:
        err = float(np.max(np.abs(np.asarray(got) - ref)))
        if not err <= tol:
            failures.append(f"{name}: max error {err:.3e} > {tol:.0e} (maglev {got}, ref {ref})")
    assert not failures, f"s0 = {s0}: " + "; ".join(failures)


# --------------------------------------------------------------------------------------
# The run through the clothoid into the arc
# --------------------------------------------------------------------------------------

RUN_S0 = 0.6  # m, the car's rear end 2.5 cm after the start of the guideway
RUN_T = 2.0  # s: to s = 6.6 m, the front magnets in the arc from s = 5.7 m
RUN_OUTPUT_DT = 0.02  # s
RUN_GAP_TOL = 1e-8  # m
RUN_POS_TOL = 1e-8  # m


@pytest.fixture(scope="module")
def run_case():
    p = rm.Params()
    spec = model_spec(p, RUN, flat_rails(p), RUN_S0, SPEED)
    cv = reference_of(p, spec, fd_delta=1e-3, fd_order=2)
    t = np.arange(round(RUN_T / RUN_OUTPUT_DT) + 1) * RUN_OUTPUT_DT
    y0 = cv.world_state(p_rel=(0.0, 0.0, -3e-3))
    # rtol 1e-7: within 2e-9 m (gaps) and 5e-10 m (COM) of rtol 1e-11, in ~6000 rhs calls.
    atol = np.concatenate([[1e-9] * 3, [1e-8] * 3, [1e-9] * 4, [1e-8] * 3, [1e-6] * 4])
    sol = cv.solve(y0, RUN_T, t, rtol=1e-7, atol=atol)
    gaps = np.array([cv.evaluate(tk, yk)["gap"] for tk, yk in zip(sol.t, sol.y.T, strict=True)])
    return spec, t, sol.y.T, gaps


def _compare_run(out: dict, t, y_ref, gap_ref, gap_tol, pos_tol):
    np.testing.assert_allclose(np.asarray(out["t"]), t, rtol=0, atol=1e-9)
    gap = np.asarray(out["gap"])
    pos = np.asarray(out["body_position"])[:, 1]
    gerr = np.abs(gap - gap_ref)
    perr = np.abs(pos - y_ref[:, rc.POS])
    kg = np.unravel_index(np.argmax(gerr), gerr.shape)
    kp = np.unravel_index(np.argmax(perr), perr.shape)
    assert gerr.max() <= gap_tol and perr.max() <= pos_tol, (
        f"max gap error {gerr.max():.3e} m at t = {t[kg[0]]:.2f} s, magnet {CORNERS[kg[1]]}; "
        f"max COM position error {perr.max():.3e} m at t = {t[kp[0]]:.2f} s, axis {kp[1]}"
    )
    assert not out["events"], out["events"]


def test_run_is_not_vacuous(run_case):
    """The reference run leaves the tangent, twists the car by ~0.8 mm on the cant ramp and
    turns it (so the comparison sees curvature, cant and cant rate)."""
    _, t, y, gaps = run_case
    assert np.abs(gaps - 3e-3).max() > 5e-4
    assert np.abs(gaps[-1] - 3e-3).max() < 1e-4  # settled again in the arc
    assert abs(y[-1, 1]) > 0.05  # turned left off the x axis [m]
    assert np.ptp(y[:, 0]) == pytest.approx(SPEED * RUN_T, rel=1e-2)


@needs_guideway
def test_dopri5_run_matches_reference(run_case):
    spec, t, y_ref, gap_ref = run_case
    model = _build(spec)
    out = model.simulate(
        t_end=RUN_T, dt=1e-4, output_dt=RUN_OUTPUT_DT, method="dopri5", rtol=1e-10, atol=1e-13
    )
    _compare_run(out, t, y_ref, gap_ref, RUN_GAP_TOL, RUN_POS_TOL)


@needs_guideway
def test_rk4_run_matches_reference(run_case):
    spec, t, y_ref, gap_ref = run_case
    model = _build(spec)
    out = model.simulate(t_end=RUN_T, dt=1e-4, output_dt=RUN_OUTPUT_DT, method="rk4")
    # Fixed-step RK4 loses its order where a magnet point crosses a section joint: the rail
    # slope φ'·d steps there, so the gap rate and the PD command step inside a step (the
    # track frame's own crossings are breakpoints, the points' are not). Measured: 1.2e-7,
    # 9.4e-8, 5.2e-8, 1.8e-8 m at dt = 2e-4, 1e-4, 5e-5, 2.5e-5 s (first order); DOPRI5
    # controls it (1e-8 above).
    _compare_run(out, t, y_ref, gap_ref, 1.5e-7, 5e-8)


@needs_guideway
def test_body_motion_is_continuous_where_the_track_frame_rotation_steps():
    """The track frame's angular velocity s_dot (kappa e_z + phi' t) steps where the cant
    rate steps (here at s = 1.2 m, tangent -> clothoid with a cant ramp, at t = 0.2 s); no
    force is impulsive, so the conveyor's WORLD velocity and angular velocity must stay
    continuous (only its velocity relative to the track frame jumps).  maglev's state from
    t = 0.19 s is carried to t = 0.21 s by the reference and compared there."""
    p = rm.Params()
    spec = model_spec(p, RUN, flat_rails(p), RUN_S0, SPEED)
    cv = reference_of(p, spec, fd_delta=1e-3, fd_order=2)
    model = _build(spec)
    out = model.simulate(t_end=0.21, dt=1e-5, output_dt=0.01, method="rk4")
    t = np.asarray(out["t"])
    k0, k1 = int(np.argmin(np.abs(t - 0.19))), int(np.argmin(np.abs(t - 0.21)))
    names = list(model.state_names)

    def world(k: int) -> np.ndarray:
        y = np.empty(rc.N_STATE)
        y[rc.POS] = np.asarray(out["body_position"])[k, 1]
        y[rc.VEL] = np.asarray(out["body_velocity"])[k, 1]
        y[rc.QUAT] = np.asarray(out["body_quaternion"])[k, 1]
        rot = rm.rotation(y[rc.QUAT])
        y[rc.OMEGA] = rot.T @ np.asarray(out["body_angular_velocity"])[k, 1]
        state = np.asarray(out["state"])[k]
        y[rc.CUR] = [state[names.index(f"{n}.current")] for n in CORNERS]
        return y

    atol = np.concatenate([[1e-12] * 3, [1e-11] * 3, [1e-12] * 4, [1e-11] * 3, [1e-9] * 4])
    sol = scipy.integrate.solve_ivp(
        cv.rhs, (t[k0], t[k1]), world(k0), method="DOP853", rtol=1e-10, atol=atol,
        first_step=1e-5,
    )  # fmt: skip
    ref = sol.y[:, -1]
    got = world(k1)
    w_err = np.abs(
        rm.rotation(got[rc.QUAT]) @ got[rc.OMEGA] - rm.rotation(ref[rc.QUAT]) @ ref[rc.OMEGA]
    )
    v_err = np.abs(got[rc.VEL] - ref[rc.VEL])
    assert w_err.max() < 1e-7 and v_err.max() < 1e-9, (
        f"at t = {t[k1]:.2f} s: world angular velocity error {w_err} rad/s "
        f"(s_dot * cant-rate step = {SPEED * balancing_cant(KAPPA_RUN) / 4.5:.6f} rad/s), "
        f"world velocity error {v_err} m/s"
    )
