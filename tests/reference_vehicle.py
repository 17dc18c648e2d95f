"""Independent NumPy/SciPy reference of the EMS urban car on a straight, level guideway (test
oracle of ``tests/test_against_reference_vehicle.py``, SciPy baseline of
``benches/bench_vehicle.py``).

It re-implements, without calling any part of ``maglev``, the car that
``maglev.vehicles.ems.build_vehicle(magnet_model="linear")`` builds, from the equations of
``docs/model.md``, ``docs/magnet_chain.md`` and ``docs/track.md`` (the conventions) and the
layout of ``docs/vehicle_parameters.md`` (the geometry).  The numbers come in as plain data
(:class:`Car`); :func:`car_from_params` fills it from the attributes of a ``VehicleParams``
and the linear law and gains the caller hands over (duck-typed: nothing here imports
maglev).  Units are SI throughout: m, s, kg, N, A, V, rad.

Guideway: one straight, level tangent along world x from the origin; the rail faces at
world z = Z_left(s) (left rail, y = +gauge/2) and z = Z_right(s) (right rail, y = -gauge/2),
s = world x of the point (the cross-section of a tangent); Z = 0 on smooth rails, else the
not-a-knot cubic spline through samples on a uniform grid (:class:`RailProfile`, which
evaluates ``scipy.interpolate.CubicSpline``'s piecewise coefficients directly).  Rails are
rigid.  The track frame runs at constant speed ``V`` along x from ``start``: its origin is
at (start + V t, 0, 0) and it does not rotate, so it is an inertial frame; nothing in the
mechanics below refers to it except the LIM thrust.

Bodies (9): the car body (0) and the side frames (1..8: bogie by bogie from the front, left
before right), each a rigid body in world coordinates:

* state: centre of mass ``x`` (world) [m], its velocity ``v`` (world) [m/s], attitude
  quaternion ``q`` = [w, x, y, z] (body -> world, rotation ``R``), angular velocity ``w``
  (body axes) [rad/s];
* Newton-Euler: ``m v' = sum F - m g e_z``; ``I w' + w x I w = R^T sum tau`` (I diagonal,
  principal axes, torques about the centre of mass); ``x' = v``;
  ``q' = 1/2 q (x) (0, w)`` (the quaternion is normalised whenever the state is read, and
  by :func:`rk4` after every step).

Elements (each a force at a world point; its torque about each body's centre of mass is
``(point - x) x F``; an element's reaction acts on the other body at the same world point):

* air springs (2 per side frame), upper point i on the car body, lower point j on the side
  frame, in the side frame's axes: ``d = R_j^T (r_i - r_j)``,
  ``d' = R_j^T (r_i' - r_j') - w_j x d`` (the time derivative of the components), force on
  i (j axes) ``(-k_l d_x - c_l d_x', -k_l d_y - c_l d_y', P - k_v (d_z - h0) - c_v d_z')``,
  minus that on the side frame at r_i; no moments;
* anti-roll beams: a torsion spring per side frame about the car body's x axis, on the
  angle ``phi = atan2(x_i . y_j, x_i . x_j)`` of the side frame's -z axis in the car body's
  (y, -z) plane (``x_i = -R_sf e_z``, ``x_j = -R_b e_z``, ``y_j = R_b e_y``, torsion axis
  ``z_j = R_b e_x``); moment ``(-k phi - d rate) z_j`` on the side frame, the opposite on
  the body, with ``rate = z_j . (w_i - w_j)`` the relative angular velocity about the axis
  (the power of the damping moment is then ``-d rate^2``; ``Car.torsion_rate = "angle"``
  takes the time derivative of phi instead, which differs at second order);
* traction rods (1 per side frame): from the side frame's centre of mass to a body point
  ``rod length`` ahead of it, tension ``T = k (L - L0) + d L'`` along the rod;
* LIM thrust (1 per side frame): ``F_x = -k (x_sf - (start + V t + x_bogie)) - c (v_sf - V)``
  at the side frame's centre of mass (the reaction goes to the ground);
* magnets (2 per side frame, N segments each along x): segment gap
  ``c = Z(s) - r_z``, rate ``c' = Z'(s) r_x' - r_z'``, lateral offset ``y = r_y - y_rail``;
  the linear law per segment ``F = (f0 - k_c (c - c0) + k_i (i - i0)) / N`` along +z (the
  attraction lifts the side frame) and ``-k_y y / N`` along y, or with a pole width w the
  U-core forms ``F [1 - (2y/(pi w)) atan(y/c)]`` along +z and ``-F (2c/(pi w)) atan(y/c)``
  along y; the face's slope Z' does not tilt the force;
* coils: ``L0 i' = u - R i - e``, back-EMF ``e = sum_k (-k_i / N) c_k'`` (reciprocity
  dpsi/dc = -dF/di, per segment share); the chopper clips ``u`` to the supply +-U and, at
  ``|i| >= i_max``, applies no voltage beyond ``R i + e`` (the one that holds the current);
* controllers at the sensor (the magnet's pole-face centre):
  ``u = u_bias - k_gap (c_s - c_ref) - k_gap_rate c_s' - k_current (i - i_bias)``.

State vector ``y`` (133,)::

    y[0:27]     centres of mass (9 x 3), world [m]
    y[27:54]    their velocities (9 x 3), world [m/s]
    y[54:90]    quaternions (9 x 4) [w, x, y, z], body -> world
    y[90:117]   angular velocities (9 x 3), body axes [rad/s]
    y[117:133]  coil currents (16) [A], magnets side frame by side frame, front first

Integration: ``scipy.integrate.solve_ivp`` (:func:`solve`) or the classical RK4 at a fixed
step (:func:`rk4`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.integrate
import scipy.interpolate

N_BODY = 9
N_FRAME = 8
POS = slice(0, 27)
VEL = slice(27, 54)
QUAT = slice(54, 90)
OMEGA = slice(90, 117)
CUR = slice(117, 133)
N_STATE = 133
G = 9.80665  # [m/s^2]


class OffProfile(ValueError):
    """A point's track coordinate left a rail profile's grid (never extrapolated)."""


class RailProfile:
    """Vertical rail profile Z(s) [m]: the not-a-knot cubic spline through ``values`` [m] at
    ``s0 + k spacing`` [m] (``scipy.interpolate.CubicSpline``), evaluated with its slope from
    the piecewise coefficients by an O(1) interval lookup.  Outside the grid it raises
    :class:`OffProfile`."""

    def __init__(self, s0: float, spacing: float, values) -> None:
        values = np.asarray(values, dtype=float)
        if values.ndim != 1 or values.size < 4 or not np.all(np.isfinite(values)):
            raise ValueError("a profile needs >= 4 finite samples")
        if not spacing > 0.0:
            raise ValueError(f"spacing = {spacing}: must be > 0 [m]")
        self.s0, self.spacing = float(s0), float(spacing)
        self.knots = self.s0 + self.spacing * np.arange(values.size)
        spline = scipy.interpolate.CubicSpline(self.knots, values, bc_type="not-a-knot")
        self.c = np.ascontiguousarray(spline.c.T)  # (n - 1, 4): t^3, t^2, t, 1
        self.s_max = float(self.knots[-1])

    def eval(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Z(s) [m] and Z'(s) [-] at ``s`` [m] (any shape)."""
        if np.any(s < self.s0) or np.any(s > self.s_max):
            raise OffProfile(f"track coordinate outside [{self.s0}, {self.s_max}] m")
        k = np.minimum(((s - self.s0) / self.spacing).astype(np.intp), self.c.shape[0] - 1)
        t = s - self.knots[k]
        c = self.c[k]
        c3, c2, c1, c0 = c[..., 0], c[..., 1], c[..., 2], c[..., 3]
        return ((c3 * t + c2) * t + c1) * t + c0, (3.0 * c3 * t + 2.0 * c2) * t + c1


@dataclass
class Car:
    """Every number of the reference car (SI units).  Design pose: all bodies level, at the
    positions below relative to the track frame's origin (x along, y left, z up from the
    rail faces), at rest relative to it.

    Attributes
    ----------
    start, speed : float
        Track frame origin's x at t = 0 [m] and its speed [m/s].
    body_mass, body_inertia, body_z : float, (3,), float
        Car body [kg], principal moments [kg m^2], centre-of-mass height [m].
    frame_mass, frame_inertia : float, (3,)
        One side frame with its LIM [kg], principal moments [kg m^2].
    frame_xyz : (8, 3)
        Side-frame centres of mass relative to the track frame [m].
    magnet_x, pole_z : (2,), float
        Magnet centres along the side frame [m] (front first) and pole-face height above the
        side frame's centre of mass [m].
    segment_x : (N,)
        Segment centres along the magnet from its centre [m].
    f0, k_c, k_i, c0, i0, inductance, k_y : float
        Linear law of one magnet: force [N], gap stiffness [N/m], current gain [N/A], gap
        [m], current [A], inductance [H], guidance stiffness [N/m].
    resistance, supply, current_limit : float
        Coil [ohm], chopper supply [V], current limit [A].
    k_gap, k_gap_rate, k_current, u_bias, i_bias, c_ref : float
        Controller gains [V/m, V s/m, V/A], bias voltage [V] and current [A], reference gap [m].
    spring_x, seat_z, spring_top_z : (2,), float, float
        Air springs along the side frame [m]; seat height above the side frame's centre of
        mass [m]; upper point's height in car-body coordinates [m].
    k_v, c_v, k_l, c_l, h0, preload : float
        Air spring vertical and lateral stiffness [N/m] and damping [N s/m], free height [m],
        preload [N].
    rod_k, rod_c, rod_length, rod_z : float
        Traction rod stiffness [N/m], damping [N s/m], free length [m], height of its car-body
        end in car-body coordinates [m] (it lies ``rod_length`` ahead of the side frame).
    lim_k, lim_c : float
        LIM thrust stiffness [N/m] and damping [N s/m] along x.
    arb_k, arb_c : float
        Anti-roll torsion per side frame [N m/rad], [N m s/rad].
    torsion_rate : {"axis", "angle"}
        The torsion damper's rate: ``"axis"`` (default) the relative angular velocity about
        the torsion axis, ``z_j . (w_i - w_j)``, so the damping moment's power is
        ``-d (z_j . (w_i - w_j))^2 <= 0``; ``"angle"`` the time derivative of ``phi``
        (they differ by second-order terms when the side frame's axis tilts out of the
        torsion plane).
    rail_y : (2,)
        Left and right rail centre lines [m].
    profiles : (RailProfile or None, RailProfile or None)
        Left and right vertical profiles; None: a flat face.
    g : float
        Gravity [m/s^2] along -z.
    """

    start: float
    speed: float
    body_mass: float
    body_inertia: np.ndarray
    body_z: float
    frame_mass: float
    frame_inertia: np.ndarray
    frame_xyz: np.ndarray
    magnet_x: np.ndarray
    pole_z: float
    segment_x: np.ndarray
    f0: float
    k_c: float
    k_i: float
    c0: float
    i0: float
    inductance: float
    k_y: float
    pole_width: float | None
    resistance: float
    supply: float
    current_limit: float
    k_gap: float
    k_gap_rate: float
    k_current: float
    u_bias: float
    i_bias: float
    c_ref: float
    spring_x: np.ndarray
    seat_z: float
    spring_top_z: float
    k_v: float
    c_v: float
    k_l: float
    c_l: float
    h0: float
    preload: float
    rod_k: float
    rod_c: float
    rod_length: float
    rod_z: float
    lim_k: float
    lim_c: float
    arb_k: float
    arb_c: float
    rail_y: np.ndarray
    profiles: tuple = (None, None)
    g: float = G
    torsion_rate: str = "axis"
    _pre: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.torsion_rate not in ("axis", "angle"):
            raise ValueError(f"torsion_rate = {self.torsion_rate!r}: must be 'axis' or 'angle'")
        n = len(self.segment_x)
        # Side-frame points (local): the 2 N segments (magnet-major), the 2 sensors, the 2
        # air-spring seats.
        seg = [(xm + xs, 0.0, self.pole_z) for xm in self.magnet_x for xs in self.segment_x]
        sens = [(xm, 0.0, self.pole_z) for xm in self.magnet_x]
        seat = [(xs, 0.0, self.seat_z) for xs in self.spring_x]
        pre = self._pre
        pre["n_seg"] = n
        pre["frame_pts"] = np.array(seg + sens + seat, dtype=float)  # (2N + 4, 3)
        # Car-body points (body coordinates): the air springs' upper points (frame-major),
        # then the rods' car-body ends.
        top, rod = [], []
        for x, y, _ in self.frame_xyz:
            for xs in self.spring_x:
                top.append((x + xs, y, self.spring_top_z))
            rod.append((x + self.rod_length, y, self.rod_z))
        pre["top"] = np.array(top, dtype=float).reshape(N_FRAME, len(self.spring_x), 3)
        pre["rod"] = np.array(rod, dtype=float)
        pre["body_pts"] = np.vstack((pre["top"].reshape(-1, 3), pre["rod"]))
        # The point forces of :func:`rhs`: segments (on the side frames), air springs on the
        # car body, their reactions on the side frames, rods on the car body.
        n_top = N_FRAME * len(self.spring_x)
        o1 = N_FRAME * 2 * n
        o2, o3 = o1 + n_top, o1 + 2 * n_top
        total = o3 + N_FRAME
        frame_of = np.concatenate(
            (
                np.repeat(np.arange(N_FRAME), 2 * n),
                np.zeros(n_top, np.intp) - 1,
                np.repeat(np.arange(N_FRAME), len(self.spring_x)),
                np.zeros(N_FRAME, np.intp) - 1,
            )
        )
        incidence = np.zeros((N_BODY, total))
        incidence[frame_of + 1, np.arange(total)] = 1.0
        pre["incidence"] = incidence
        pre["offsets"] = (o1, o2, o3)
        pre["f_buf"] = np.zeros((total, 3))
        pre["a_buf"] = np.zeros((total, 3))
        pre["mass"] = np.array([self.body_mass] + [self.frame_mass] * N_FRAME)
        pre["inertia"] = np.vstack([self.body_inertia] + [self.frame_inertia] * N_FRAME)
        # Rail of each side frame (left frames on the left rail): lateral [m], profile.
        side = np.array([0 if y > 0 else 1 for y in self.frame_xyz[:, 1]])
        pre["side"] = side
        pre["rail_y"] = np.asarray(self.rail_y, dtype=float)[side][:, None]  # (8, 1)
        left, right = self.profiles
        if (
            left is not None
            and right is not None
            and (left.s0, left.spacing, left.c.shape) == (right.s0, right.spacing, right.c.shape)
        ):
            m = left.c.shape[0]
            pre["pair"] = (
                left.s0,
                1.0 / left.spacing,
                m - 1,
                np.vstack((left.c, right.c)),
                np.concatenate((left.knots[:-1], right.knots[:-1])),
                (side * m)[:, None],
            )

    @property
    def n_seg(self) -> int:
        """Segments per magnet [-]."""
        return self._pre["n_seg"]


def car_from_params(params, law, gains, *, start: float, speed: float, profiles=(None, None)):
    """The :class:`Car` of a vehicle's parameters (the attributes of
    ``maglev.vehicles.VehicleParams``: ``car``, ``side_frame``, ``magnet``, ``air_spring``,
    ``traction_rod``, ``anti_roll_beam``, ``propulsion`` and the derived layout), the linear
    law's numbers ``law`` (``f0, k_c, k_i, c0, i0, inductance, lateral_stiffness``) and the
    controller gains ``gains`` (``k_gap, k_gap_rate, k_current``), at track-frame ``start``
    [m] and ``speed`` [m/s], with rail ``profiles`` (left, right) as :class:`RailProfile` or
    None.  The layout is the builder's (docs/vehicle_parameters.md)."""
    car, sf, mag, air, rod, arb = (
        params.car,
        params.side_frame,
        params.magnet,
        params.air_spring,
        params.traction_rod,
        params.anti_roll_beam,
    )
    frames = [
        (xb, y, sf.cg_height) for xb in params.bogie_positions for y in params.lateral_positions
    ]
    n_air = air.count
    spring_x = [sf.length * (-0.5 + (k + 0.5) / n_air) for k in range(n_air)]
    seat = 0.5 * sf.size[2]
    share = params.total_mass / params.n_side_frames  # [kg] per LIM
    omega = 2.0 * math.pi * params.propulsion.frequency
    return Car(
        start=float(start),
        speed=float(speed),
        body_mass=car.body_mass,
        body_inertia=np.array(params.body_inertia_diag, dtype=float),
        body_z=car.body_cg_height,
        frame_mass=params.side_frame_mass,
        frame_inertia=np.array(params.side_frame_inertia_diag, dtype=float),
        frame_xyz=np.array(frames, dtype=float),
        magnet_x=np.array(params.magnet_positions, dtype=float),
        pole_z=-mag.nominal_gap - sf.cg_height,
        segment_x=np.array(params.segment_positions, dtype=float),
        f0=law.f0,
        k_c=law.k_c,
        k_i=law.k_i,
        c0=law.c0,
        i0=law.i0,
        inductance=law.inductance,
        k_y=law.lateral_stiffness,
        pole_width=law.pole_width,
        resistance=mag.resistance,
        supply=mag.supply_voltage,
        current_limit=mag.current_limit,
        k_gap=gains.k_gap,
        k_gap_rate=gains.k_gap_rate,
        k_current=gains.k_current,
        u_bias=mag.resistance * law.i0,
        i_bias=law.i0,
        c_ref=mag.nominal_gap,
        spring_x=np.array(spring_x),
        seat_z=seat,
        spring_top_z=sf.cg_height + seat + air.height - car.body_cg_height,
        k_v=air.vertical_stiffness,
        c_v=air.vertical_damping,
        k_l=air.lateral_stiffness,
        c_l=air.lateral_damping,
        h0=air.height,
        preload=car.body_mass * G / params.n_air_springs,
        rod_k=rod.stiffness * rod.count / 2.0,
        rod_c=rod.damping * rod.count / 2.0,
        rod_length=rod.length,
        rod_z=sf.cg_height - car.body_cg_height,
        lim_k=share * omega**2,
        lim_c=2.0 * params.propulsion.damping_ratio * share * omega,
        arb_k=arb.stiffness * arb.count / 2.0,
        arb_c=arb.damping * arb.count / 2.0,
        rail_y=np.array(params.lateral_positions, dtype=float),
        profiles=tuple(profiles),
    )


# ---- kinematics ---------------------------------------------------------------------------
def rotations(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3), body -> world, of quaternions (n, 4) [w, x, y, z]
    (normalised here)."""
    q = q / np.sqrt(np.einsum("ij,ij->i", q, q))[:, None]
    w, x, y, z = q.T
    r = np.empty((q.shape[0], 3, 3))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - w * z)
    r[:, 0, 2] = 2 * (x * z + w * y)
    r[:, 1, 0] = 2 * (x * y + w * z)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - w * x)
    r[:, 2, 0] = 2 * (x * z - w * y)
    r[:, 2, 1] = 2 * (y * z + w * x)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (broadcasting)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def _rail(
    car: Car, s: np.ndarray, stacked: bool = True
) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Z and Z' of the rail under side-frame points ``s`` (8, k) [m] (row f on the rail of
    side frame f); ``stacked``: one lookup in both rails' splines where they share a grid,
    else one per rail (:meth:`RailProfile.eval`)."""
    if car.profiles[0] is None and car.profiles[1] is None:
        return 0.0, 0.0
    pair = car._pre.get("pair") if stacked else None
    if pair is not None:  # both rails on one grid: one lookup in their stacked splines
        s0, inv, last, coef, knots, rows = pair
        u = (s - s0) * inv
        if u.min() < 0.0 or u.max() > last + 1:
            raise OffProfile(f"track coordinate outside [{s0}, {s0 + (last + 1) / inv}] m")
        k = np.minimum(u.astype(np.intp), last) + rows
        t = s - knots[k]
        c = coef[k]
        c3, c2, c1, c0 = c[..., 0], c[..., 1], c[..., 2], c[..., 3]
        return ((c3 * t + c2) * t + c1) * t + c0, (3.0 * c3 * t + 2.0 * c2) * t + c1
    z = np.zeros_like(s)
    dz = np.zeros_like(s)
    side = car._pre["side"]
    for r, prof in enumerate(car.profiles):
        if prof is not None:
            rows = side == r
            z[rows], dz[rows] = prof.eval(s[rows])
    return z, dz


class Kinematics(NamedTuple):
    """What the right-hand side computes first from the state (world frame)."""

    rot: np.ndarray  # (9, 3, 3)
    omega_w: np.ndarray  # (9, 3) angular velocity, world [rad/s]
    frame_arm: np.ndarray  # (8, K, 3) R p of the side-frame points [m]
    frame_r: np.ndarray  # (8, K, 3) world positions [m]
    frame_v: np.ndarray  # (8, K, 3) world velocities [m/s]


def kinematics(y: np.ndarray, car: Car) -> Kinematics:
    """Rotations, world angular velocities and the side-frame points of state ``y``."""
    rot = rotations(y[QUAT].reshape(N_BODY, 4))
    w = y[OMEGA].reshape(N_BODY, 3)
    omega_w = np.einsum("bij,bj->bi", rot, w)
    x = y[POS].reshape(N_BODY, 3)
    v = y[VEL].reshape(N_BODY, 3)
    arm = np.einsum("fij,kj->fki", rot[1:], car._pre["frame_pts"])
    r = x[1:, None, :] + arm
    rv = v[1:, None, :] + _cross(omega_w[1:, None, :], arm)
    return Kinematics(rot, omega_w, arm, r, rv)


def _guidance(car, lift, gap, lateral):
    """Per-segment (lift, guidance) from the linear lift ``lift`` [N]: with a pole width w,
    seed 000's U-core forms ``lift·[1 − (2y/(πw)) atan(y/c)]`` and
    ``−lift·(2c/(πw)) atan(y/c)``; else ``(lift, −k_y y / N)``."""
    if car.pole_width is None:
        return lift, -car.k_y / len(car.segment_x) * lateral
    k = 2.0 / (np.pi * car.pole_width)
    angle = np.arctan(lateral / gap)
    return lift * (1.0 - k * lateral * angle), -lift * k * gap * angle


def _gaps(kin: Kinematics, car: Car, lo: int, hi: int):
    """Gap [m], gap rate [m/s] and lateral offset [m] (8, hi - lo) of side-frame points
    (the rails looked up one by one)."""
    r, rv = kin.frame_r[:, lo:hi], kin.frame_v[:, lo:hi]
    z, dz = _rail(car, r[..., 0], stacked=False)
    return z - r[..., 2], dz * rv[..., 0] - rv[..., 2], r[..., 1] - car._pre["rail_y"]


def sensor_gaps(y: np.ndarray, car: Car) -> np.ndarray:
    """Gaps [m] (16,) at the magnet centres (the sensors) of state ``y``."""
    n2 = 2 * car.n_seg
    return _gaps(kinematics(y, car), car, n2, n2 + 2)[0].reshape(-1)


def rhs_plain(t: float, y: np.ndarray, car: Car) -> np.ndarray:
    """dy/dt (133,) of state ``y`` at time ``t`` [s], element by element as the module's
    docstring writes them (:func:`rhs` is the same, assembled for speed)."""
    pre = car._pre
    n = car.n_seg
    kin = kinematics(y, car)
    rot, ww = kin.rot, kin.omega_w
    x = y[POS].reshape(N_BODY, 3)
    v = y[VEL].reshape(N_BODY, 3)
    w = y[OMEGA].reshape(N_BODY, 3)
    cur = y[CUR]
    force = np.zeros((N_BODY, 3))
    torque = np.zeros((N_BODY, 3))  # world axes, about each centre of mass

    # Magnets: segments, sensors.
    c, cd, lat = _gaps(kin, car, 0, 2 * n)  # (8, 2N)
    cs, csd, _ = _gaps(kin, car, 2 * n, 2 * n + 2)  # (8, 2)
    ci = cur.reshape(N_FRAME, 2)
    lift = (
        car.f0 - car.k_c * (c - car.c0) + car.k_i * np.repeat(ci - car.i0, n, axis=1)
    ) / n  # (8, 2N) along +z
    lift, guide = _guidance(car, lift, c, lat)  # lift along +z, guidance along +y
    arm = kin.frame_arm[:, : 2 * n]
    force[1:, 1] += guide.sum(axis=1)
    force[1:, 2] += lift.sum(axis=1)
    torque[1:, 0] += (arm[..., 1] * lift - arm[..., 2] * guide).sum(axis=1)
    torque[1:, 1] -= (arm[..., 0] * lift).sum(axis=1)
    torque[1:, 2] += (arm[..., 0] * guide).sum(axis=1)

    # Coils and controllers.
    emf = (-car.k_i / n) * cd.reshape(N_FRAME, 2, n).sum(axis=2)  # (8, 2) [V]
    u = (
        car.u_bias
        - car.k_gap * (cs - car.c_ref)
        - car.k_gap_rate * csd
        - car.k_current * (ci - car.i_bias)
    )
    u = np.clip(u, -car.supply, car.supply)
    hold = car.resistance * ci + emf
    u = np.where((ci >= car.current_limit) & (u > hold), hold, u)
    u = np.where((ci <= -car.current_limit) & (u < hold), hold, u)
    di = ((u - hold) / car.inductance).reshape(-1)

    # Air springs: i on the car body (upper), j on the side frame (seat).
    ns = len(car.spring_x)
    rb, xb, vb, wb = rot[0], x[0], v[0], ww[0]
    top_arm = pre["top"] @ rb.T  # (8, ns, 3)
    top_r = xb + top_arm
    top_v = vb + _cross(wb, top_arm)
    lo = 2 * n + 2
    seat_r, seat_v = kin.frame_r[:, lo : lo + ns], kin.frame_v[:, lo : lo + ns]
    rf = rot[1:]
    d = np.einsum("fji,fkj->fki", rf, top_r - seat_r)
    dd = np.einsum("fji,fkj->fki", rf, top_v - seat_v) - _cross(w[1:, None, :], d)
    fj = np.empty_like(d)
    fj[..., 0] = -car.k_l * d[..., 0] - car.c_l * dd[..., 0]
    fj[..., 1] = -car.k_l * d[..., 1] - car.c_l * dd[..., 1]
    fj[..., 2] = car.preload - car.k_v * (d[..., 2] - car.h0) - car.c_v * dd[..., 2]
    fw = np.einsum("fij,fkj->fki", rf, fj)  # on the car body at top_r, world
    force[0] += fw.sum(axis=(0, 1))
    torque[0] += _cross(top_arm, fw).sum(axis=(0, 1))
    force[1:] -= fw.sum(axis=1)
    torque[1:] -= _cross(top_r - x[1:, None, :], fw).sum(axis=1)

    # Traction rods: i at the side frame's centre of mass, j on the car body.
    rod_arm = pre["rod"] @ rb.T  # (8, 3)
    rod_r = xb + rod_arm
    rod_v = vb + _cross(wb, rod_arm)
    dr = x[1:] - rod_r
    length = np.sqrt(_dot(dr, dr))
    unit = dr / length[:, None]
    tension = car.rod_k * (length - car.rod_length) + car.rod_c * _dot(unit, v[1:] - rod_v)
    f_rod = tension[:, None] * unit  # on the car body at x_sf; minus that on the side frame
    force[1:] -= f_rod
    force[0] += f_rod.sum(axis=0)
    torque[0] += _cross(x[1:] - xb, f_rod).sum(axis=0)

    # LIM thrust against the track frame.
    track_x = car.start + car.speed * t + car.frame_xyz[:, 0]
    force[1:, 0] += -car.lim_k * (x[1:, 0] - track_x) - car.lim_c * (v[1:, 0] - car.speed)

    # Anti-roll torsion springs: side frame i against the car body j, about the body's x.
    xi = -rf[:, :, 2]
    xj, yj, zj = -rb[:, 2], rb[:, 1], rb[:, 0]
    a, b = xi @ xj, xi @ yj
    phi = np.arctan2(b, a)
    phid = _torsion_rate(car, ww[1:], wb, xi, xj, yj, zj, a, b)
    moment = (-car.arb_k * phi - car.arb_c * phid)[:, None] * zj
    torque[1:] += moment
    torque[0] -= moment.sum(axis=0)

    # Gravity, Newton-Euler.
    mass, inertia = pre["mass"], pre["inertia"]
    force[:, 2] -= mass * car.g
    out = np.empty(N_STATE)
    out[POS] = y[VEL]
    out[VEL] = (force / mass[:, None]).reshape(-1)
    tb = np.einsum("bji,bj->bi", rot, torque)
    out[OMEGA] = ((tb - _cross(w, inertia * w)) / inertia).reshape(-1)
    q = y[QUAT].reshape(N_BODY, 4)
    q = q / np.sqrt(np.einsum("ij,ij->i", q, q))[:, None]
    qw, qx, qy, qz = q.T
    wx, wy, wz = w.T
    qd = np.empty((N_BODY, 4))
    qd[:, 0] = -0.5 * (qx * wx + qy * wy + qz * wz)
    qd[:, 1] = 0.5 * (qw * wx + qy * wz - qz * wy)
    qd[:, 2] = 0.5 * (qw * wy + qz * wx - qx * wz)
    qd[:, 3] = 0.5 * (qw * wz + qx * wy - qy * wx)
    out[QUAT] = qd.reshape(-1)
    out[CUR] = di
    return out


def _torsion_rate(car, wi, wj, xi, xj, yj, zj, a, b):
    """The torsion springs' rate [rad/s] (8,): ``z_j . (w_i - w_j)`` (``car.torsion_rate =
    "axis"``) or the time derivative of ``phi`` (``"angle"``)."""
    if car.torsion_rate == "axis":
        return (wi - wj) @ zj
    xid = _cross(wi, xi)
    xjd, yjd = _cross(wj, xj), _cross(wj, yj)
    ad = xid @ xj + xi @ xjd
    bd = xid @ yj + xi @ yjd
    return (a * bd - b * ad) / (a * a + b * b)


def rhs(t: float, y: np.ndarray, car: Car) -> np.ndarray:
    """dy/dt (133,) of state ``y`` at time ``t`` [s] (:func:`rhs_plain` with the point
    forces gathered into one array, their torques by one cross product and their sums per
    body by one matrix product)."""
    pre = car._pre
    n = car.n_seg
    n2 = 2 * n
    ns = len(car.spring_x)
    x = y[POS].reshape(N_BODY, 3)
    v = y[VEL].reshape(N_BODY, 3)
    w = y[OMEGA].reshape(N_BODY, 3)
    rot = rotations(y[QUAT].reshape(N_BODY, 4))
    ww = np.einsum("bij,bj->bi", rot, w)
    rb, rf = rot[0], rot[1:]
    # Every body-fixed point: the side frames' (8, K) and the car body's (16 + 8).
    arm_f = np.einsum("fij,kj->fki", rf, pre["frame_pts"])
    arm_b = pre["body_pts"] @ rb.T
    vel_f = v[1:, None, :] + _cross(ww[1:, None, :], arm_f)
    vel_b = v[0] + _cross(ww[0], arm_b)
    pos_f = x[1:, None, :] + arm_f
    pos_b = x[0] + arm_b

    # Gaps, rates, lateral offsets of the segments and sensors (8, 2N + 2).
    r, rv = pos_f[:, : n2 + 2], vel_f[:, : n2 + 2]
    z, dz = _rail(car, r[..., 0])
    gap = z - r[..., 2]
    rate = dz * rv[..., 0] - rv[..., 2]
    ci = y[CUR].reshape(N_FRAME, 2)
    cs, csd = gap[:, n2:], rate[:, n2:]

    # Coils and controllers.
    emf = (-car.k_i / n) * rate[:, :n2].reshape(N_FRAME, 2, n).sum(axis=2)
    u = (
        car.u_bias
        - car.k_gap * (cs - car.c_ref)
        - car.k_gap_rate * csd
        - car.k_current * (ci - car.i_bias)
    )
    u = np.clip(u, -car.supply, car.supply)
    hold = car.resistance * ci + emf
    u = np.where((ci >= car.current_limit) & (u > hold), hold, u)
    u = np.where((ci <= -car.current_limit) & (u < hold), hold, u)

    # Point forces (world) and their arms from each body's centre of mass.
    fe, ae = pre["f_buf"], pre["a_buf"]
    o1, o2, o3 = pre["offsets"]
    seg = fe[:o1].reshape(N_FRAME, n2, 3)
    linear = (car.f0 - car.k_c * (gap[:, :n2] - car.c0)) / n + (car.k_i / n) * np.repeat(
        ci - car.i0, n, axis=1
    )
    seg[..., 2], seg[..., 1] = _guidance(car, linear, gap[:, :n2], r[:, :n2, 1] - pre["rail_y"])
    ae[:o1] = arm_f[:, :n2].reshape(-1, 3)
    # Air springs, in the seat's (side frame's) axes.
    top_r, top_v = pos_b[: N_FRAME * ns].reshape(N_FRAME, ns, 3), vel_b[: N_FRAME * ns]
    k0 = n2 + 2
    dw = np.concatenate(
        (top_r - pos_f[:, k0 : k0 + ns], top_v.reshape(N_FRAME, ns, 3) - vel_f[:, k0 : k0 + ns]),
        axis=1,
    )
    dj = np.einsum("fji,fkj->fki", rf, dw)
    d = dj[:, :ns]
    dd = dj[:, ns:] - _cross(w[1:, None, :], d)
    fj = -car.k_l * d - car.c_l * dd
    fj[..., 2] = car.preload - car.k_v * (d[..., 2] - car.h0) - car.c_v * dd[..., 2]
    fw = np.einsum("fij,fkj->fki", rf, fj).reshape(-1, 3)
    fe[o1:o2] = fw
    ae[o1:o2] = arm_b[: N_FRAME * ns]
    fe[o2:o3] = -fw
    ae[o2:o3] = top_r.reshape(-1, 3) - np.repeat(x[1:], ns, axis=0)
    # Traction rods: on the car body at the side frame's centre of mass.
    dr = x[1:] - pos_b[N_FRAME * ns :]
    length = np.sqrt(_dot(dr, dr))
    unit = dr / length[:, None]
    tension = car.rod_k * (length - car.rod_length) + car.rod_c * _dot(
        unit, v[1:] - vel_b[N_FRAME * ns :]
    )
    f_rod = tension[:, None] * unit
    fe[o3:] = f_rod
    ae[o3:] = x[1:] - x[0]
    wrench = pre["incidence"] @ np.hstack((fe, _cross(ae, fe)))  # (9, 6)
    force, torque = wrench[:, :3], wrench[:, 3:]
    force[1:] -= f_rod
    # LIM thrust.
    track_x = car.start + car.speed * t + car.frame_xyz[:, 0]
    force[1:, 0] += -car.lim_k * (x[1:, 0] - track_x) - car.lim_c * (v[1:, 0] - car.speed)
    # Anti-roll torsion springs.
    xi = -rf[:, :, 2]
    xj, yj, zj = -rb[:, 2], rb[:, 1], rb[:, 0]
    a, b = xi @ xj, xi @ yj
    rate_t = _torsion_rate(car, ww[1:], ww[0], xi, xj, yj, zj, a, b)
    moment = (-car.arb_k * np.arctan2(b, a) - car.arb_c * rate_t)[:, None] * zj
    torque[1:] += moment
    torque[0] -= moment.sum(axis=0)

    mass, inertia = pre["mass"], pre["inertia"]
    force[:, 2] -= mass * car.g
    out = np.empty(N_STATE)
    out[POS] = y[VEL]
    out[VEL] = (force / mass[:, None]).reshape(-1)
    tb = np.einsum("bji,bj->bi", rot, torque)
    out[OMEGA] = ((tb - _cross(w, inertia * w)) / inertia).reshape(-1)
    q = y[QUAT].reshape(N_BODY, 4)
    q = q / np.sqrt(np.einsum("ij,ij->i", q, q))[:, None]
    qw, qx, qy, qz = q.T
    wx, wy, wz = w.T
    qd = np.empty((N_BODY, 4))
    qd[:, 0] = -0.5 * (qx * wx + qy * wy + qz * wz)
    qd[:, 1] = 0.5 * (qw * wx + qy * wz - qz * wy)
    qd[:, 2] = 0.5 * (qw * wy + qz * wx - qx * wz)
    qd[:, 3] = 0.5 * (qw * wz + qx * wy - qy * wx)
    out[QUAT] = qd.reshape(-1)
    out[CUR] = ((u - hold) / car.inductance).reshape(-1)
    return out


# ---- states -------------------------------------------------------------------------------
def design_state(car: Car) -> np.ndarray:
    """The design pose at t = 0: every body level at its design place, moving with the
    track frame, the coils at the trim current."""
    y = np.zeros(N_STATE)
    x = np.vstack([(0.0, 0.0, car.body_z), car.frame_xyz])
    x[:, 0] += car.start
    y[POS] = x.reshape(-1)
    vel = np.zeros((N_BODY, 3))
    vel[:, 0] = car.speed
    y[VEL] = vel.reshape(-1)
    q = np.zeros((N_BODY, 4))
    q[:, 0] = 1.0
    y[QUAT] = q.reshape(-1)
    y[CUR] = car.i0
    return y


def rotated(y: np.ndarray, body: int, axis, angle: float) -> np.ndarray:
    """``y`` with body ``body`` turned by ``angle`` [rad] about ``axis`` (its own axes; a
    unit vector) from its current attitude, about its centre of mass."""
    out = y.copy()
    h = 0.5 * angle
    a = np.asarray(axis, dtype=float)
    dq = np.array([math.cos(h), *(math.sin(h) * a)])
    q = out[QUAT].reshape(N_BODY, 4)
    w, x1, y1, z1 = q[body]
    w2, x2, y2, z2 = dq
    q[body] = (
        w * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    )
    out[QUAT] = q.reshape(-1)
    return out


def from_track_state(names: list[str], values: np.ndarray, t: float, car: Car) -> np.ndarray:
    """A state given by name in the track-frame convention of ``docs/track.md`` (per body
    ``<b>.x, .y, .z`` relative to the track frame, ``.qw .. .qz``, ``.wx .. .wz`` and
    ``.vx .. .vz`` the absolute angular and origin velocity in body axes; ``<magnet>.current``)
    -> this module's layout, at time ``t`` [s] (the track frame's origin at
    ``start + speed t``).  Bodies in this module's order: ``car_body``, then the side frames
    in ``names``' order; magnets likewise."""
    index = {n: k for k, n in enumerate(names)}
    bodies = ["car_body"] + [
        n[:-2] for n in names if n.endswith(".x") and not n.startswith("car_body")
    ]
    if len(bodies) != N_BODY:
        raise ValueError(f"{len(bodies)} bodies in the names: expected {N_BODY}")
    values = np.asarray(values, dtype=float)
    y = np.empty(N_STATE)
    pos, vel, quat, omega = (y[s].reshape(N_BODY, -1) for s in (POS, VEL, QUAT, OMEGA))
    origin = np.array([car.start + car.speed * t, 0.0, 0.0])
    for b, name in enumerate(bodies):

        def get(keys, name=name):
            return np.array([values[index[f"{name}.{k}"]] for k in keys])

        pos[b] = origin + get("xyz")
        quat[b] = get(("qw", "qx", "qy", "qz"))
        omega[b] = get(("wx", "wy", "wz"))
        vel[b] = rotations(quat[b][None])[0] @ get(("vx", "vy", "vz"))
    currents = [values[k] for k, n in enumerate(names) if n.endswith(".current")]
    y[CUR] = currents
    return y


# ---- integration --------------------------------------------------------------------------
class Solution(NamedTuple):
    """Samples ``t`` (n,) [s], sensor ``gap`` (n, 16) [m], ``current`` (n, 16) [A], states
    ``y`` (n, 133) and the number of right-hand-side calls."""

    t: np.ndarray
    gap: np.ndarray
    current: np.ndarray
    y: np.ndarray
    nfev: int

    def body_position(self, body: int = 0) -> np.ndarray:
        """Centre of mass (n, 3) of ``body`` (0: the car body) [m], world."""
        return self.y[:, POS].reshape(-1, N_BODY, 3)[:, body]

    def body_quaternion(self, body: int = 0) -> np.ndarray:
        """Unit quaternion (n, 4) of ``body``, body -> world."""
        q = self.y[:, QUAT].reshape(-1, N_BODY, 4)[:, body]
        return q / np.linalg.norm(q, axis=1)[:, None]


def _solution(t: np.ndarray, ys: np.ndarray, car: Car, nfev: int) -> Solution:
    gap = np.array([sensor_gaps(yk, car) for yk in ys])
    return Solution(t, gap, ys[:, CUR].copy(), ys, nfev)


def solve(
    car: Car,
    y0: np.ndarray,
    t_end: float,
    t_eval: np.ndarray,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    deadline: float | None = None,
) -> Solution:
    """Integrate 0..``t_end`` [s] with ``scipy.integrate.solve_ivp`` (no breakpoints: the
    model is smooth in t), sampled at ``t_eval`` [s].  Raises RuntimeError if the solver
    fails and TimeoutError once ``time.perf_counter()`` passes ``deadline`` [s]."""

    def fun(t, y):
        if deadline is not None and time.perf_counter() > deadline:
            raise TimeoutError("time budget of the solve exceeded")
        return rhs(t, y, car)

    sol = scipy.integrate.solve_ivp(
        fun, (0.0, t_end), y0, method=method, rtol=rtol, atol=atol, t_eval=t_eval
    )
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return _solution(np.asarray(sol.t), sol.y.T, car, int(sol.nfev))


def rk4(car: Car, y0: np.ndarray, t_end: float, dt: float, every: int) -> Solution:
    """The classical RK4 at the fixed step ``dt`` [s] over 0..``t_end`` (a whole number of
    steps), the quaternions renormalised after every step, sampled every ``every`` steps
    (from t = 0)."""
    n = int(round(t_end / dt))
    if abs(n * dt - t_end) > 1e-9 * t_end:
        raise ValueError(f"t_end = {t_end}: must be a whole number of steps of {dt} s")
    y = np.array(y0, dtype=float)
    ts, ys = [0.0], [y.copy()]
    for k in range(n):
        t = k * dt
        k1 = rhs(t, y, car)
        k2 = rhs(t + 0.5 * dt, y + 0.5 * dt * k1, car)
        k3 = rhs(t + 0.5 * dt, y + 0.5 * dt * k2, car)
        k4 = rhs(t + dt, y + dt * k3, car)
        y = y + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        q = y[QUAT].reshape(N_BODY, 4)
        y[QUAT] = (q / np.linalg.norm(q, axis=1)[:, None]).reshape(-1)
        if (k + 1) % every == 0:
            ts.append((k + 1) * dt)
            ys.append(y.copy())
    return _solution(np.array(ts), np.array(ys), car, 4 * n)
