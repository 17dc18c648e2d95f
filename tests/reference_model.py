"""Independent plain NumPy/SciPy reference model of the conveyor lift-off (test oracle, baseline).

This module re-implements the reference conveyor of ``docs/model.md`` ("The reference conveyor")
without using any part of ``maglev``: one rigid body (the conveyor) hanging under a flat,
ground-fixed rail at world z = 0 (rail normal n = +z), four U-core magnets with
segmented pole faces, landing and stuck stops at the four corners, a first-order current
driver per magnet and an LQR-tuned PD gap controller per corner.  It serves as the test
oracle for ``maglev`` and as the SciPy baseline in ``benches/bench_liftoff.py``.

Units are SI throughout: metres, seconds, kilograms, newtons, amperes, radians.

Rigid body: Newton-Euler written out directly (not a multibody algorithm).

* translation in the world frame: m a = F - m g e_z,
* rotation in body axes: I w_dot + w x (I w) = tau_body (I diagonal, principal axes),
* attitude quaternion q = [w, x, y, z] rotating body -> world, q_dot = 1/2 q (x) (0, w_body);
  the quaternion is renormalised whenever the state is read.

State vector ``y`` (17,) of this implementation::

    y[0:3]    COM position in the world frame [m]
    y[3:6]    COM velocity in the world frame [m/s]
    y[6:10]   quaternion [w, x, y, z], body -> world [-]
    y[10:13]  angular velocity in body axes [rad/s]
    y[13:17]  magnet currents, corners FL, FR, RL, RR [A]

Gaps are ``c = n . (r_rail - r_world(b)) = -z_world(b)`` for a body point ``b``: the magnet
hangs below the rail, the attraction pulls the body up (+z) and closes the gap.
"""

from __future__ import annotations

import bisect
import math
import time
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.integrate
import scipy.linalg

#: Layout of the state vector (slices into ``y``).
POS = slice(0, 3)
VEL = slice(3, 6)
QUAT = slice(6, 10)
OMEGA = slice(10, 13)
CUR = slice(13, 17)
N_STATE = 17


@dataclass(frozen=True)
class Params:
    """Parameters of the reference conveyor (SI units). Derived values are set on creation.

    Use ``dataclasses.replace(p, field=value)`` to vary a parameter; the derived values
    (equilibrium current ``i0`` [A], gains in use ``k_p`` [A/m] and ``k_d`` [A s/m], inertia
    [kg m^2], segment geometry) are then recomputed.  ``kp``/``kd`` override the LQR gains.
    """

    mass: float = 280.0  # body mass [kg]
    box: tuple[float, float, float] = (1.2, 1.0, 0.3)  # uniform box for the inertia [m]
    g: float = 9.80665  # gravity along -z [m/s^2]
    # Magnet centres (x, y) in body axes [m], order FL, FR, RL, RR; at body z = 0.
    magnet_xy: tuple[tuple[float, float], ...] = (
        (0.5, 0.4),
        (0.5, -0.4),
        (-0.5, 0.4),
        (-0.5, -0.4),
    )
    pole_length: float = 0.15  # pole face length along body x [m]
    n_seg: int = 3  # equal segments per pole face [-]
    k_mag: float = 2.4639e-4  # magnet constant K [N m^2 / A^2]
    i_pm: float = 9.1  # permanent-magnet equivalent current [A]
    c_pm: float = 2.4e-3  # permanent-magnet equivalent gap [m]
    c_land: float = 5e-3  # landing-stop gap [m]
    c_stuck: float = 1e-3  # stuck-stop gap [m]
    k_stop: float = 1.0e7  # stop stiffness [N/m]
    d_stop: float = 5.0e4  # stop damping [N s/m]
    omega_c: float = 500.0  # current driver cut-off [rad/s]
    i_max: float = 10.0  # command limit [A]
    c0: float = 3e-3  # nominal gap for i0 and the LQR linearisation [m]
    t_on: float = 1.0  # control switched on [s]
    t_off: float = 8.0  # control switched off [s]
    ref_times: tuple[float, ...] = (0.0, 1.0, 2.0, 7.0, 8.0, 10.0)  # c_ref corners [s]
    ref_gaps: tuple[float, ...] = (5e-3, 5e-3, 3e-3, 3e-3, 5e-3, 5e-3)  # c_ref values [m]
    lqr_q: tuple[float, float] = (4e6, 4e2)  # LQR state weights on [dc (m), dc_dot (m/s)]
    lqr_r: float = 0.25  # LQR input weight on di [A]
    kp: float | None = None  # proportional gain override [A/m]; None -> LQR (see k_p)
    kd: float | None = None  # derivative gain override [A s/m]; None -> LQR (see k_d)
    t_end: float = 10.0  # end of the run [s]
    forces: bool = True  # False: no magnets, stops or gravity (torque-free body)

    # Derived values (not constructor arguments), filled in __post_init__.
    i0: float = field(init=False)  # equilibrium current at c0 [A]
    k_p: float = field(init=False)  # gain in use [A/m]: kp, or the LQR gain
    k_d: float = field(init=False)  # gain in use [A s/m]: kd, or the LQR gain
    inertia: tuple[float, float, float] = field(init=False)  # principal inertia [kg m^2]

    def __post_init__(self) -> None:
        m = self.mass
        a, b, c = self.box
        inertia = (m / 12 * (b * b + c * c), m / 12 * (a * a + c * c), m / 12 * (a * a + b * b))
        object.__setattr__(self, "inertia", inertia)
        i0 = math.sqrt(m * self.g / 4 * (self.c0 + self.c_pm) ** 2 / self.k_mag) - self.i_pm
        object.__setattr__(self, "i0", i0)
        kp, kd = self.kp, self.kd
        if kp is None or kd is None:
            kp_lqr, kd_lqr = lqr_gains(self)
            kp = kp_lqr if kp is None else kp
            kd = kd_lqr if kd is None else kd
        object.__setattr__(self, "k_p", float(kp))
        object.__setattr__(self, "k_d", float(kd))
        # Body-frame points (3, 4 N + 4): the 4 x N segment centres (corner-major), then the
        # 4 magnet centres (sensors and stops).
        seg = []
        n = self.n_seg
        for x, y in self.magnet_xy:
            for k in range(n):
                seg.append((x - self.pole_length / 2 + (k + 0.5) * self.pole_length / n, y, 0.0))
        pts = np.array(seg + [(x, y, 0.0) for x, y in self.magnet_xy], dtype=float).T
        pts.setflags(write=False)
        object.__setattr__(self, "_pts", pts)
        object.__setattr__(self, "_n_mag", len(self.magnet_xy))


def equilibrium_current(p: Params, gap: float | None = None) -> float:
    """Current [A] at which one magnet carries a quarter of the weight at ``gap`` [m]."""
    c = p.c0 if gap is None else gap
    return math.sqrt(p.mass * p.g / 4 * (c + p.c_pm) ** 2 / p.k_mag) - p.i_pm


def lqr_gains(p: Params) -> tuple[float, float]:
    """PD gains (k_P [A/m], k_D [A s/m]) from LQR on the per-corner linearised model.

    Model: m4 dc'' = k_c dc - k_i di, x = [dc, dc'], u = di, with m4 = m/4,
    k_c = 2K(i0+i_pm)^2/(c0+c_pm)^3 [N/m], k_i = 2K(i0+i_pm)/(c0+c_pm)^2 [N/A];
    u = -K x, k_P = -K[0,0], k_D = -K[0,1].
    """
    m4 = p.mass / 4
    i0 = equilibrium_current(p)
    kc = 2 * p.k_mag * (i0 + p.i_pm) ** 2 / (p.c0 + p.c_pm) ** 3
    ki = 2 * p.k_mag * (i0 + p.i_pm) / (p.c0 + p.c_pm) ** 2
    a = np.array([[0.0, 1.0], [kc / m4, 0.0]])
    b = np.array([[0.0], [-ki / m4]])
    q = np.diag(p.lqr_q)
    r = np.array([[p.lqr_r]])
    pmat = scipy.linalg.solve_continuous_are(a, b, q, r)
    k = np.linalg.solve(r, b.T @ pmat)
    return float(-k[0, 0]), float(-k[0, 1])


def c_ref(t: float, p: Params) -> float:
    """Reference gap [m] at time ``t`` [s]: piecewise linear, held constant outside."""
    ts = p.ref_times
    if t <= ts[0]:
        return p.ref_gaps[0]
    if t >= ts[-1]:
        return p.ref_gaps[-1]
    k = bisect.bisect_right(ts, t) - 1
    t0, t1 = ts[k], ts[k + 1]
    c0, c1 = p.ref_gaps[k], p.ref_gaps[k + 1]
    return c0 + (c1 - c0) * (t - t0) / (t1 - t0)


def control_on(t: float, p: Params) -> bool:
    """Whether the gap controller is active at time ``t`` [s] (t_on <= t < t_off)."""
    return p.t_on <= t < p.t_off


def rotation(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) body -> world of the quaternion ``q`` = [w, x, y, z] (normalised)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def point_gaps(y: np.ndarray, p: Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gaps [m] and gap rates [m/s] at all body points of ``p`` for one state ``y``.

    Returns ``(gap, rate, rb)``: gap and rate (4N + 4,) for the segment centres (corner-major)
    followed by the magnet centres, and the world-frame offsets ``rb = R b`` (3, 4N + 4) [m].
    """
    rmat = rotation(y[QUAT])
    rb = rmat @ p._pts
    ww = rmat @ y[OMEGA]  # angular velocity in world axes [rad/s]
    gap = -(y[2] + rb[2])
    # rate = -(v + w_world x rb)_z
    rate = -(y[5] + ww[0] * rb[1] - ww[1] * rb[0])
    return gap, rate, rb


def rhs(t: float, y: np.ndarray, p: Params, on: bool | None = None) -> np.ndarray:
    """Time derivative of the state ``y`` (17,) at time ``t`` [s].

    ``on`` forces the controller state (used by :func:`solve` so that a solver stage that
    lands exactly on a switching time sees the state of its own interval); ``None`` decides
    from ``t``.  Vectorised over the 4 corners x N segments.
    """
    qw, qx, qy, qz = y[6:10].tolist()
    s = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw *= s
    qx *= s
    qy *= s
    qz *= s
    wx, wy, wz = y[10:13].tolist()
    # Rotation matrix body -> world (scalars).
    r00 = 1 - 2 * (qy * qy + qz * qz)
    r01 = 2 * (qx * qy - qw * qz)
    r02 = 2 * (qx * qz + qw * qy)
    r10 = 2 * (qx * qy + qw * qz)
    r11 = 1 - 2 * (qx * qx + qz * qz)
    r12 = 2 * (qy * qz - qw * qx)
    r20 = 2 * (qx * qz - qw * qy)
    r21 = 2 * (qy * qz + qw * qx)
    # r22 is not needed: body points have z = 0 and only (w_world)_x,y enter the gap rate.

    out = np.empty(N_STATE)
    out[0:3] = y[3:6]
    ix, iy, iz = p.inertia
    cur = y[13:17]
    if p.forces:
        pts = p._pts[:2]  # body-frame (x, y) of all points; body z = 0 (magnets in body plane)
        # World angular velocity (x, y components) [rad/s].
        wwx = r00 * wx + r01 * wy + r02 * wz
        wwy = r10 * wx + r11 * wy + r12 * wz
        # gap = -(z + (R b)_z); rate = -(v_z + wwx (R b)_y - wwy (R b)_x), linear in (b_x, b_y).
        gr = np.dot(
            (
                (-r20, -r21),
                (wwy * r00 - wwx * r10, wwy * r01 - wwx * r11),
            ),
            pts,
        )
        nm = p._n_mag
        ns = nm * p.n_seg
        gseg = gr[0, :ns] - y[2]
        cc = gr[0, ns:] - y[2]  # corner gaps [m]
        cr = gr[1, ns:] - y[5]  # corner gap rates [m/s]
        # Magnet segments: F = (K/N) (i + i_pm)^2 / (c + c_pm)^2 along +n.
        ii = cur + p.i_pm
        dd = gseg + p.c_pm
        f = np.empty(ns + nm)
        f[:ns] = (ii * ii * (p.k_mag / p.n_seg)).repeat(p.n_seg) / (dd * dd)
        # Landing (+n) and stuck (-n) stops at the magnet centres.
        dl = cc - p.c_land
        ds = p.c_stuck - cc
        f[ns:] = np.maximum(p.k_stop * dl + p.d_stop * cr, 0.0) * (dl > 0.0) - np.maximum(
            p.k_stop * ds - p.d_stop * cr, 0.0
        ) * (ds > 0.0)
        fz = f.sum()
        # World torque of the forces f e_z at offsets R b: (sum (R b)_y f, -sum (R b)_x f, 0).
        sx, sy = np.dot(pts, f).tolist()
        tx = r10 * sx + r11 * sy
        ty = -(r00 * sx + r01 * sy)
        out[3] = 0.0
        out[4] = 0.0
        out[5] = fz / p.mass - p.g
        # Body torque = R^T tau_world.
        bx_t = r00 * tx + r10 * ty
        by_t = r01 * tx + r11 * ty
        bz_t = r02 * tx + r12 * ty
        if on is None:
            on = control_on(t, p)
        if on:
            iref = p.i0 + p.k_p * (cc - c_ref(t, p)) + p.k_d * cr
            iref = np.minimum(np.maximum(iref, -p.i_max), p.i_max)
            out[13:17] = p.omega_c * (iref - cur)
        else:
            out[13:17] = -p.omega_c * cur
    else:
        out[3:6] = 0.0
        bx_t = by_t = bz_t = 0.0
        out[13:17] = -p.omega_c * cur
    # Euler: I w_dot = tau - w x (I w), I diagonal.
    out[10] = (bx_t - (iz - iy) * wy * wz) / ix
    out[11] = (by_t - (ix - iz) * wz * wx) / iy
    out[12] = (bz_t - (iy - ix) * wx * wy) / iz
    # q_dot = 1/2 q (x) (0, w_body).
    out[6] = -0.5 * (qx * wx + qy * wy + qz * wz)
    out[7] = 0.5 * (qw * wx + qy * wz - qz * wy)
    out[8] = 0.5 * (qw * wy + qz * wx - qx * wz)
    out[9] = 0.5 * (qw * wz + qx * wy - qy * wx)
    return out


def initial_state(p: Params) -> np.ndarray:
    """Initial state (17,): level, at rest on the landing stops, currents 0 A.

    COM at z0 = -(c_land + d0) [m] with the static stop sink d0 solving
    k_s d0 = m g / 4 - F_pm(c_land + d0), F_pm(c) = K i_pm^2 / (c + c_pm)^2 the force of one
    magnet at 0 A (fixed-point iteration: a contraction, since dF/dc << k_s).
    """
    d0 = 0.0
    for _ in range(50):
        f_pm = p.k_mag * p.i_pm**2 / (p.c_land + d0 + p.c_pm) ** 2
        d0 = max(0.0, (p.mass * p.g / 4 - f_pm) / p.k_stop)
    y = np.zeros(N_STATE)
    y[2] = -(p.c_land + d0)
    y[6] = 1.0
    return y


def breakpoints(p: Params) -> list[float]:
    """Times [s] inside (0, t_end) where the right-hand side is non-smooth in t.

    The control switches (t_on, t_off) and the corners of the reference ramp; for the
    defaults [1, 2, 7, 8].
    """
    ts = {p.t_on, p.t_off, *p.ref_times}
    return sorted(t for t in ts if 0.0 < t < p.t_end)


def corner_gaps(y: np.ndarray, p: Params) -> np.ndarray:
    """Gaps [m] at the magnet centres for states ``y`` (17,) or (n, 17); shape (4,) / (n, 4)."""
    y2 = np.atleast_2d(y)
    out = np.empty((y2.shape[0], p._n_mag))
    for k, yk in enumerate(y2):
        out[k] = point_gaps(yk, p)[0][p._n_mag * p.n_seg :]
    return out if np.ndim(y) == 2 else out[0]


class Solution(NamedTuple):
    """Result of :func:`solve`: samples ``t`` (n,) [s], ``gap`` (n, 4) [m] at the magnet
    centres, ``current`` (n, 4) [A], full states ``y`` (n, 17) and the number of rhs calls."""

    t: np.ndarray
    gap: np.ndarray
    current: np.ndarray
    y: np.ndarray
    nfev: int


def output_times(p: Params, output_rate: float = 100.0) -> np.ndarray:
    """Sample times [s]: multiples of 1/output_rate [Hz] from 0 to t_end inclusive."""
    n = int(round(p.t_end * output_rate))
    return np.arange(n + 1) / output_rate


def solve(
    p: Params | None = None,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    t_eval: np.ndarray | None = None,
    y0: np.ndarray | None = None,
    deadline: float | None = None,
) -> Solution:
    """Integrate 0..t_end [s] with ``scipy.integrate.solve_ivp``, restarting at each breakpoint.

    ``t_eval`` defaults to 100 Hz samples; ``y0`` to :func:`initial_state`.  Each interval
    between breakpoints is integrated separately with the controller state of that interval,
    so no step straddles a discontinuity.  Raises ``RuntimeError`` if the solver fails and
    ``TimeoutError`` once ``time.perf_counter()`` passes ``deadline`` [s] (if given; this
    wraps the rhs, so leave it ``None`` when timing).
    """
    fun = rhs
    if deadline is not None:

        def fun(t, y, p, on):
            if time.perf_counter() > deadline:
                raise TimeoutError("time budget of the solve exceeded")
            return rhs(t, y, p, on)

    p = Params() if p is None else p
    t_eval = output_times(p) if t_eval is None else np.asarray(t_eval, dtype=float)
    y = initial_state(p) if y0 is None else np.asarray(y0, dtype=float).copy()
    edges = [0.0, *breakpoints(p), p.t_end]
    ys = np.full((t_eval.size, N_STATE), np.nan)
    nfev = 0
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
        last = k == len(edges) - 2
        sel = (t_eval >= a) & ((t_eval <= b) if last else (t_eval < b))
        on = control_on(0.5 * (a + b), p)
        # Always end t_eval at b: the last column is then the state handed to the next interval.
        te = t_eval[sel]
        if te.size == 0 or te[-1] != b:
            te = np.append(te, b)
        sol = scipy.integrate.solve_ivp(
            fun, (a, b), y, method=method, rtol=rtol, atol=atol, t_eval=te, args=(p, on)
        )
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp failed on [{a}, {b}]: {sol.message}")
        nfev += sol.nfev
        ys[sel] = sol.y.T[: sel.sum()]
        y = sol.y[:, -1].copy()
    gap = corner_gaps(ys, p)
    return Solution(t_eval, gap, ys[:, CUR].copy(), ys, nfev)
