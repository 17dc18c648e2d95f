"""Independent NumPy/SciPy reference of a conveyor on a curved guideway (test oracle).

Written without any part of ``maglev`` from the spec of the curved guideway (issue 4): the
same section list (tangent / clothoid / arc with cant), track rails that follow it, and the
rigid conveyor of ``tests/reference_model.py`` (its parameters, EM-PM law, segment split,
first-order current driver and PD gap controller; that module is independent of ``maglev``
too) hanging under four track rails, integrated in WORLD coordinates.  SI units throughout:
m, s, kg, N, A, rad.

Geometry (z up; the alignment is a plane curve in world x-y parametrised by its arc length s):

* heading psi(s) with d psi/ds = kappa (kappa > 0 turns left), cant phi(s) [rad], positive
  phi raises the LEFT side; both linear in s along a clothoid, constant on tangents and arcs;
* tangents and arcs in closed form (the arc by its chord, 2 sin(kappa u/2)/kappa along the
  mean heading); a clothoid that starts (or ends) at kappa = 0 by the Fresnel integrals of
  ``scipy.special.fresnel`` (forwards from its start, or backwards from its end), any other
  clothoid by ``scipy.integrate.quad`` of (cos psi, sin psi);
* track frame at s: origin c(s) = (x, y, 0), R(s) = Rz(psi) Rx(phi), columns t (along),
  y_t (left, canted), z_t (up, canted); its angular velocity when it moves at s_dot is
  s_dot (kappa e_z + phi' t);
* at a joint s belongs to the later section (one-sided quantities are those just after it).

Track coordinate of a world point r: the root of (r - c(s)) . t(s) = 0 by ``scipy.optimize.brentq``
in a bracket around a guess (widened until it brackets the root).

Track rail (lateral d, height h, roll theta, optional vertical profile Z(s) along z_t and
lateral profile Y(s) along y_t): face point P(s) = c + (d + Y) y_t + (h + Z) z_t, face normal
n = -sin(theta) y_t + cos(theta) z_t, gap g = n(s_r) . (P(s_r) - r).  The gap RATE of a body
point is a finite difference in time of that gap along the point's rigid motion
r(tau) = x + v tau + Exp(omega tau) R b (central 4-point stencil; one-sided 4th-order stencil
when the central one would reach across a section joint, where the cant rate and curvature
rate may step and the rate has a kink), not the closed form of the spec.

Dynamics: Newton-Euler of one free body, state (17,) laid out as in ``reference_model``::

    y[0:3] COM position, world [m]      y[3:6] COM velocity, world [m/s]
    y[6:10] quaternion body -> world    y[10:13] angular velocity, body axes [rad/s]
    y[13:17] magnet currents FL, FR, RL, RR [A]

Each magnet (corner k) acts against its own rail ``rails[k]``; segment j of magnet k pulls
with (K/N) (i + i_pm)^2 / (g + c_pm)^2 along +n(s_r) at the segment centre; the PD controller
reads the gap and gap rate at the magnet centre (the middle segment centre for odd N).  No
stops (the runs stay levitated).  Gravity -g e_z.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import reference_model as rm
import scipy.integrate
import scipy.interpolate
import scipy.optimize
import scipy.special

N_STATE = rm.N_STATE
POS, VEL, QUAT, OMEGA, CUR = rm.POS, rm.VEL, rm.QUAT, rm.OMEGA, rm.CUR

# --------------------------------------------------------------------------------------
# Alignment
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Section:
    """One section: curvature and cant linear from start to end over ``length`` [m]."""

    kind: str  # "tangent" | "clothoid" | "arc"
    length: float
    kappa0: float
    kappa1: float
    phi0: float
    phi1: float

    @staticmethod
    def from_spec(d: dict) -> Section:
        kind = d["type"]
        length = float(d["length"])
        if kind == "tangent":
            c = float(d.get("cant", 0.0))
            return Section(kind, length, 0.0, 0.0, c, c)
        if kind == "arc":
            k = float(d["curvature"])
            c = float(d.get("cant", 0.0))
            return Section(kind, length, k, k, c, c)
        if kind == "clothoid":
            return Section(
                kind,
                length,
                float(d["curvature_start"]),
                float(d["curvature_end"]),
                float(d.get("cant_start", 0.0)),
                float(d.get("cant_end", 0.0)),
            )
        raise ValueError(f"unknown section type {kind!r}")


def _fresnel_from_zero(u: float, a: float, psi0: float) -> tuple[float, float]:
    """Integral over [0, u] of (cos, sin)(psi0 + a v^2 / 2) dv by the Fresnel integrals."""
    if a == 0.0:
        return u * math.cos(psi0), u * math.sin(psi0)
    scale = math.sqrt(math.pi / abs(a))
    sz, cz = scipy.special.fresnel(u / scale)
    ic = scale * float(cz)  # integral of cos(|a| v^2 / 2)
    is_ = math.copysign(scale, a) * float(sz)  # integral of sin(a v^2 / 2)
    cp, sp = math.cos(psi0), math.sin(psi0)
    return cp * ic - sp * is_, sp * ic + cp * is_


class Alignment:
    """Plane alignment from a ``guideway`` spec dict (start position, heading, sections)."""

    def __init__(
        self,
        sections: Sequence[Section],
        start_position: Sequence[float] = (0.0, 0.0),
        start_heading: float = 0.0,
        clothoid_method: str = "auto",
    ) -> None:
        if not sections:
            raise ValueError("at least one section")
        self.sections = list(sections)
        self.clothoid_method = clothoid_method  # "auto" (Fresnel where possible) or "quad"
        self.starts: list[float] = []
        self._p0: list[tuple[float, float]] = []
        self._psi0: list[float] = []
        s, (x, y), psi = 0.0, start_position, float(start_heading)
        x, y = float(x), float(y)
        for k, sec in enumerate(self.sections):
            self.starts.append(s)
            self._p0.append((x, y))
            self._psi0.append(psi)
            dx, dy = self._offset(k, sec.length)
            x, y = x + dx, y + dy
            psi += 0.5 * (sec.kappa0 + sec.kappa1) * sec.length
            s += sec.length
        self.length = s
        self.joints = self.starts[1:]

    @staticmethod
    def from_spec(spec: dict, clothoid_method: str = "auto") -> Alignment:
        return Alignment(
            [Section.from_spec(d) for d in spec["sections"]],
            spec.get("start_position", (0.0, 0.0)),
            spec.get("start_heading", 0.0),
            clothoid_method,
        )

    # -- per-section closed forms ------------------------------------------------------

    def _offset(self, k: int, u: float) -> tuple[float, float]:
        """Position of local arc length ``u`` of section ``k`` relative to its start."""
        sec = self.sections[k]
        psi0 = self._psi0[k]
        k0, k1, length = sec.kappa0, sec.kappa1, sec.length
        if k0 == k1:  # tangent, arc (or a clothoid of constant curvature)
            if k0 == 0.0:
                return u * math.cos(psi0), u * math.sin(psi0)
            chord = 2.0 * math.sin(0.5 * k0 * u) / k0
            mid = psi0 + 0.5 * k0 * u
            return chord * math.cos(mid), chord * math.sin(mid)
        a = (k1 - k0) / length
        if self.clothoid_method == "auto" and k0 == 0.0:
            return _fresnel_from_zero(u, a, psi0)
        if self.clothoid_method == "auto" and k1 == 0.0:
            # Backwards from the end, where kappa = 0: psi = psi_end - (k0/L) w^2/2, w = L - u.
            psi_end = psi0 + 0.5 * k0 * length
            ex, ey = _fresnel_from_zero(length, -k0 / length, psi_end)
            wx, wy = _fresnel_from_zero(length - u, -k0 / length, psi_end)
            # p(u) - p(0) = G(L) - G(L - u), G integrating from the end backwards.
            return ex - wx, ey - wy

        def psi(v: float) -> float:
            return psi0 + k0 * v + 0.5 * a * v * v

        opts = {"epsabs": 1e-14, "epsrel": 1e-13, "limit": 200}
        ix = scipy.integrate.quad(lambda v: math.cos(psi(v)), 0.0, u, **opts)[0]
        iy = scipy.integrate.quad(lambda v: math.sin(psi(v)), 0.0, u, **opts)[0]
        return ix, iy

    def section_of(self, s: float) -> int:
        """Index of the section holding ``s`` (the later one at a joint); raises outside."""
        if not (0.0 <= s <= self.length):
            raise ValueError(f"s = {s!r} m outside the alignment [0, {self.length}]")
        return min(bisect.bisect_right(self.starts, s) - 1, len(self.sections) - 1)

    def point(self, s: float) -> tuple[float, float, float, float, float, float, float]:
        """``(x, y, heading, curvature, cant, curvature rate, cant rate)`` at ``s`` [m]."""
        k = self.section_of(s)
        sec = self.sections[k]
        u = s - self.starts[k]
        dx, dy = self._offset(k, u)
        x0, y0 = self._p0[k]
        dk = (sec.kappa1 - sec.kappa0) / sec.length
        dphi = (sec.phi1 - sec.phi0) / sec.length
        psi = self._psi0[k] + sec.kappa0 * u + 0.5 * dk * u * u
        return (
            x0 + dx,
            y0 + dy,
            psi,
            sec.kappa0 + dk * u,
            sec.phi0 + dphi * u,
            dk,
            dphi,
        )

    def evaluate(self, s: np.ndarray) -> dict[str, np.ndarray]:
        """Same keys as the spec's ``Alignment.evaluate``, for an array of ``s`` [m]."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        vals = np.array([self.point(float(v)) for v in s]).reshape(s.size, 7)
        keys = ("x", "y", "heading", "curvature", "cant", "curvature_rate", "cant_rate")
        return {k: vals[:, j].copy() for j, k in enumerate(keys)}

    def frame(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """Track frame at ``s``: origin (3,) [m] and rotation (3, 3) track -> world."""
        x, y, psi, _, phi, _, _ = self.point(s)
        return np.array([x, y, 0.0]), frame_rotation(psi, phi)

    def frame_angular_velocity(self, s: float, s_dot: float) -> np.ndarray:
        """World angular velocity [rad/s] of the track frame at ``s`` moving at ``s_dot``."""
        _, _, psi, kappa, _, _, dphi = self.point(s)
        return s_dot * np.array([dphi * math.cos(psi), dphi * math.sin(psi), kappa])

    def project(self, r: np.ndarray, guess: float, half_width: float = 1e-4) -> float:
        """Track coordinate [m] of the world point ``r``: (r - c(s)) . t(s) = 0 by brentq."""
        rx, ry = float(r[0]), float(r[1])

        def f(s: float) -> float:
            x, y, psi = self.point(s)[:3]
            return (rx - x) * math.cos(psi) + (ry - y) * math.sin(psi)

        lo, hi = guess - half_width, guess + half_width
        for _ in range(60):
            a, b = max(lo, 0.0), min(hi, self.length)
            try:
                return scipy.optimize.brentq(f, a, b, xtol=1e-14, rtol=4 * np.finfo(float).eps)
            except ValueError:  # f(a), f(b) of one sign: widen the bracket
                if a == 0.0 and b == self.length:
                    break
            lo, hi = guess - 4 * (guess - lo), guess + 4 * (hi - guess)
        raise ValueError(f"no track coordinate for r = {r} near s = {guess}")


def frame_rotation(psi: float, phi: float) -> np.ndarray:
    """R = Rz(psi) Rx(phi): columns t, y_t, z_t in world axes."""
    cp, sp = math.cos(psi), math.sin(psi)
    cf, sf = math.cos(phi), math.sin(phi)
    return np.array([[cp, -sp * cf, sp * sf], [sp, cp * cf, -cp * sf], [0.0, sf, cf]])


# --------------------------------------------------------------------------------------
# Rails and gaps
# --------------------------------------------------------------------------------------


class SampledProfile:
    """Uniform samples interpolated by SciPy's not-a-knot ``CubicSpline``; refuses to
    extrapolate."""

    def __init__(self, s0: float, spacing: float, values: Sequence[float]) -> None:
        self.s0, self.spacing = float(s0), float(spacing)
        self.values = np.asarray(values, dtype=float)
        self.knots = self.s0 + self.spacing * np.arange(self.values.size)
        self.spline = scipy.interpolate.CubicSpline(self.knots, self.values, bc_type="not-a-knot")

    @staticmethod
    def from_spec(d: dict | None) -> SampledProfile | None:
        return None if d is None else SampledProfile(d["s0"], d["spacing"], d["values"])

    def __call__(self, s: float) -> float:
        if not (self.knots[0] <= s <= self.knots[-1]):
            raise ValueError(f"s = {s!r} m outside the profile [{self.knots[0]}, {self.knots[-1]}]")
        return float(self.spline(s))


Profile = Callable[[float], float]


@dataclass(frozen=True)
class TrackRail:
    """A rail following the alignment: lateral d [m, + left], height h [m, + up along z_t],
    roll theta [rad] of the face normal about t, optional profiles Z(s), Y(s) [m]."""

    lateral: float = 0.0
    height: float = 0.0
    roll: float = 0.0
    vertical: Profile | None = None
    lateral_profile: Profile | None = None

    @staticmethod
    def from_spec(d: dict) -> TrackRail:
        tr = d["track"]
        return TrackRail(
            float(tr.get("lateral", 0.0)),
            float(tr.get("height", 0.0)),
            float(tr.get("roll", 0.0)),
            SampledProfile.from_spec(d.get("vertical_profile")),
            SampledProfile.from_spec(d.get("lateral_profile")),
        )


def gap(al: Alignment, rail: TrackRail, r: np.ndarray, guess: float) -> tuple[float, float]:
    """``(gap [m], s_r [m])`` of the world point ``r`` against ``rail``."""
    s = al.project(r, guess)
    c, rot = al.frame(s)
    yt, zt = rot[:, 1], rot[:, 2]
    ly = rail.lateral + (rail.lateral_profile(s) if rail.lateral_profile is not None else 0.0)
    lz = rail.height + (rail.vertical(s) if rail.vertical is not None else 0.0)
    face = c + ly * yt + lz * zt
    n = -math.sin(rail.roll) * yt + math.cos(rail.roll) * zt
    return float(n @ (face - r)), s


def rotation_vector_matrix(w: np.ndarray) -> np.ndarray:
    """Exp([w]x): rotation by the rotation vector ``w`` [rad] (Rodrigues)."""
    th = float(np.linalg.norm(w))
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-8:
        return np.eye(3) + k + 0.5 * k @ k
    return np.eye(3) + math.sin(th) / th * k + (1.0 - math.cos(th)) / (th * th) * k @ k


def rigid_motion(
    x: np.ndarray, v: np.ndarray, rot: np.ndarray, omega_world: np.ndarray, b: np.ndarray
) -> Callable[[float], np.ndarray]:
    """r(tau) = x + v tau + Exp(omega tau) R b of the body point ``b`` (body axes)."""
    rb = rot @ b

    def r(tau: float) -> np.ndarray:
        return x + v * tau + rotation_vector_matrix(omega_world * tau) @ rb

    return r


#: Finite-difference stencils ((offset, weight), ...) of d/dtau at 0, by order: central,
#: and one-sided forwards (the backwards one mirrors it).
_CENTRAL = {
    2: ((-1, -0.5), (1, 0.5)),
    4: ((-2, 1.0 / 12), (-1, -8.0 / 12), (1, 8.0 / 12), (2, -1.0 / 12)),
}
_FORWARD = {
    2: ((0, -1.5), (1, 2.0), (2, -0.5)),
    4: ((0, -25.0 / 12), (1, 4.0), (2, -3.0), (3, 4.0 / 3), (4, -0.25)),
}


def gap_rate_fd(
    al: Alignment,
    rail: TrackRail,
    motion: Callable[[float], np.ndarray],
    s_r: float,
    delta: float,
    order: int = 4,
) -> float:
    """d/dt of the gap along ``motion`` at tau = 0 by finite differences with time step
    ``delta`` [s] (``s_r``: track coordinate of ``motion(0)``): the central stencil of
    ``order`` (2 or 4), or the one-sided stencil of the same order on the side of the section
    holding ``s_r`` when the central one reaches across a joint (where the cant rate and the
    curvature rate may step, so that the rate has a kink)."""
    r0 = motion(0.0)
    psi = al.point(s_r)[2]
    tan = np.array([math.cos(psi), math.sin(psi), 0.0])
    memo: dict[int, tuple[float, float]] = {}

    def g(m: int) -> tuple[float, float]:
        if m not in memo:
            r = motion(m * delta)
            memo[m] = gap(al, rail, r, s_r + float(tan @ (r - r0)))
        return memo[m]

    k0 = al.section_of(s_r)
    forward = _FORWARD[order]
    for stencil in (_CENTRAL[order], forward, tuple((-m, -w) for m, w in forward)):
        if all(al.section_of(g(m)[1]) == k0 for m, _ in stencil):
            return sum(w * g(m)[0] for m, w in stencil) / delta
    # Only for a wild trial state of an integrator stage (the step is then rejected).
    return sum(w * g(m)[0] for m, w in _CENTRAL[order]) / delta


# --------------------------------------------------------------------------------------
# The conveyor on the curved guideway
# --------------------------------------------------------------------------------------


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def quat_from_matrix(rot: np.ndarray) -> np.ndarray:
    """[w, x, y, z] (w >= 0) of a rotation matrix."""
    m = rot
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0] * 4
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    return q if q[0] >= 0 else -q


class CurvedConveyor:
    """The reference conveyor under four track rails on a curved alignment.

    ``rails[k]`` is the rail of magnet ``k`` (order FL, FR, RL, RR of ``p.magnet_xy``).  The
    PD controller (gains ``p.k_p``, ``p.k_d``, bias ``i_bias`` [A], default ``p.i0``) is on
    for t >= ``on_time`` with reference ``c_ref(t)`` [m] (default constant ``p.c0``).  The
    track frame (only used for the initial state and as the projection guess) moves as
    s(t) = s0 + speed t + acceleration t^2/2.
    """

    def __init__(
        self,
        p: rm.Params,
        alignment: Alignment,
        rails: Sequence[TrackRail],
        s0: float,
        speed: float,
        acceleration: float = 0.0,
        *,
        c_ref: Callable[[float], float] | None = None,
        i_bias: float | None = None,
        on_time: float = 0.0,
        fd_delta: float = 1e-3,
        fd_order: int = 2,
    ) -> None:
        if len(rails) != len(p.magnet_xy):
            raise ValueError("one rail per magnet")
        self.p, self.al, self.rails = p, alignment, list(rails)
        self.s0, self.speed, self.acc = float(s0), float(speed), float(acceleration)
        self.c_ref = c_ref if c_ref is not None else (lambda t: p.c0)
        self.i_bias = p.i0 if i_bias is None else float(i_bias)
        self.on_time = float(on_time)
        self.fd_delta = float(fd_delta)
        self.fd_order = int(fd_order)
        self.nfev = 0
        n = p.n_seg
        pts = p._pts  # (3, 4 n + 4): segment centres, corner-major, then magnet centres
        self.segments = [pts[:, k * n : (k + 1) * n].T.copy() for k in range(len(rails))]
        self.centres = pts[:, len(rails) * n :].T.copy()

    def track_s(self, t: float) -> tuple[float, float]:
        """(s [m], s_dot [m/s]) of the track frame at time ``t`` [s]."""
        return self.s0 + self.speed * t + 0.5 * self.acc * t * t, self.speed + self.acc * t

    def world_state(
        self,
        p_rel: Sequence[float] = (0.0, 0.0, 0.0),
        q_rel: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
        omega_rel: Sequence[float] = (0.0, 0.0, 0.0),
        v_rel: Sequence[float] = (0.0, 0.0, 0.0),
        currents: Sequence[float] | float | None = None,
        t: float = 0.0,
    ) -> np.ndarray:
        """World state (17,) of the body at pose (p_rel, q_rel) in the track frame at time
        ``t``, with angular velocity ``omega_rel`` and origin velocity ``v_rel`` relative to
        the track frame, both in body axes; currents default to ``i_bias``."""
        s, sd = self.track_s(t)
        c, rt = self.al.frame(s)
        wt = self.al.frame_angular_velocity(s, sd)
        rrel = rm.rotation(np.asarray(q_rel, dtype=float))
        rw = rt @ rrel
        rho = rt @ np.asarray(p_rel, dtype=float)
        y = np.zeros(N_STATE)
        y[POS] = c + rho
        y[VEL] = sd * rt[:, 0] + np.cross(wt, rho) + rw @ np.asarray(v_rel, dtype=float)
        y[QUAT] = quat_from_matrix(rw)
        y[OMEGA] = rw.T @ wt + np.asarray(omega_rel, dtype=float)
        y[CUR] = self.i_bias if currents is None else currents
        return y

    def _guess(self, t: float, r: np.ndarray) -> float:
        """A guess of the track coordinate of ``r``: one Newton step from the track frame."""
        s, _ = self.track_s(t)
        s = min(max(s, 0.0), self.al.length)
        x, y, psi, kappa = self.al.point(s)[:4]
        dx, dy = float(r[0]) - x, float(r[1]) - y
        f = dx * math.cos(psi) + dy * math.sin(psi)
        lat = -dx * math.sin(psi) + dy * math.cos(psi)
        return s + f / (1.0 - kappa * lat)

    def evaluate(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        """Gaps, rates, forces and the state derivative at ``(t, y)``.

        Keys: ``segment_gap`` (4, N) [m], ``gap``/``gap_rate`` (4,) at the magnet centres
        [m, m/s], ``force`` (4,) total attraction per magnet [N], ``current_ref`` (4,) [A],
        ``acceleration`` (3,) world COM [m/s^2], ``angular_acceleration`` (3,) world
        [rad/s^2], ``s_centre`` (4,) track coordinates of the magnet centres [m], ``dy`` (17,).
        """
        p = self.p
        x, v = y[POS], y[VEL]
        rot = rm.rotation(y[QUAT])
        w_b = y[OMEGA]
        w_w = rot @ w_b
        cur = y[CUR]
        nm, ns = len(self.rails), p.n_seg
        seg_gap = np.empty((nm, ns))
        force = np.zeros(nm)
        f_tot = np.zeros(3)
        tau_w = np.zeros(3)
        gaps = np.empty(nm)
        rates = np.empty(nm)
        s_c = np.empty(nm)
        for k, rail in enumerate(self.rails):
            rc = x + rot @ self.centres[k]
            gaps[k], s_c[k] = gap(self.al, rail, rc, self._guess(t, rc))
            motion = rigid_motion(x, v, rot, w_w, self.centres[k])
            rates[k] = gap_rate_fd(self.al, rail, motion, s_c[k], self.fd_delta, self.fd_order)
            psi = self.al.point(s_c[k])[2]
            tan = np.array([math.cos(psi), math.sin(psi), 0.0])
            fk = p.k_mag / ns * (cur[k] + p.i_pm) ** 2
            for j, b in enumerate(self.segments[k]):
                rb = rot @ b
                r = x + rb
                if np.array_equal(b, self.centres[k]):
                    g, s = gaps[k], s_c[k]  # the middle segment of an odd split
                else:
                    g, s = gap(self.al, rail, r, s_c[k] + float(tan @ (r - rc)))
                seg_gap[k, j] = g
                _, rt = self.al.frame(s)
                n = -math.sin(rail.roll) * rt[:, 1] + math.cos(rail.roll) * rt[:, 2]
                f = fk / (g + p.c_pm) ** 2
                force[k] += f
                f_tot += f * n
                tau_w += f * _cross(rb, n)
        if t >= self.on_time:
            iref = self.i_bias + p.k_p * (gaps - self.c_ref(t)) + p.k_d * rates
            iref = np.clip(iref, -p.i_max, p.i_max)
        else:
            iref = np.zeros(nm)
        dy = np.empty(N_STATE)
        dy[POS] = v
        acc = f_tot / p.mass - np.array([0.0, 0.0, p.g])
        dy[VEL] = acc
        qw, qx, qy, qz = y[QUAT] / np.linalg.norm(y[QUAT])
        wx, wy, wz = w_b
        dy[6] = -0.5 * (qx * wx + qy * wy + qz * wz)
        dy[7] = 0.5 * (qw * wx + qy * wz - qz * wy)
        dy[8] = 0.5 * (qw * wy + qz * wx - qx * wz)
        dy[9] = 0.5 * (qw * wz + qx * wy - qy * wx)
        inertia = np.array(p.inertia)
        tau_b = rot.T @ tau_w
        dw = (tau_b - _cross(w_b, inertia * w_b)) / inertia
        dy[OMEGA] = dw
        dy[CUR] = p.omega_c * (iref - cur)
        return {
            "segment_gap": seg_gap,
            "gap": gaps,
            "gap_rate": rates,
            "force": force,
            "current_ref": iref,
            "acceleration": acc,
            "angular_acceleration": rot @ dw,
            "s_centre": s_c,
            "dy": dy,
        }

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        self.nfev += 1
        return self.evaluate(t, y)["dy"]

    def solve(
        self,
        y0: np.ndarray,
        t_end: float,
        t_eval: np.ndarray,
        rtol: float = 1e-11,
        atol: float | np.ndarray | None = None,
        method: str = "DOP853",
        first_step: float | None = 1e-4,
    ) -> scipy.integrate._ivp.ivp.OdeResult:
        """``solve_ivp`` over [0, t_end]; default atol 1e-13 on the mechanics, 1e-10 A on
        the currents (the finite-difference rate carries rounding noise of ~1e-11 m/s)."""
        if atol is None:
            atol = np.full(N_STATE, 1e-13)
            atol[CUR] = 1e-10
        sol = scipy.integrate.solve_ivp(
            self.rhs,
            (0.0, t_end),
            y0,
            method=method,
            rtol=rtol,
            atol=atol,
            t_eval=t_eval,
            first_step=first_step,
        )
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        return sol
