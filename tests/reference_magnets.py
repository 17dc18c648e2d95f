"""Independent NumPy/SciPy reference of the rigid conveyor with force-table laws and voltage coils.

Test oracle of ``tests/test_against_reference_magnets.py`` and SciPy baseline of
``benches/bench_magnets.py``.  It re-implements, without using any part of ``maglev``, the
magnet chain of the rigid conveyor that ``maglev.scenarios.liftoff_model(design)`` builds
(``docs/magnet_chain.md``), reading every number from the model spec dict
(``builder.spec()``, or a saved ``benches/data/*.json``) with :func:`from_spec`, so that the
two sides cannot drift apart.  Units are SI (m, s, kg, N, A, V, ohm, H, Wb, rad).

What comes from ``tests/reference_model.py`` (imported, not copied): the rigid body
(Newton-Euler, quaternion kinematics), gravity, the gap geometry of the segment and sensor
points (:func:`reference_model.point_gaps`), the landing and stuck stops, the reference
ramp, the breakpoints and the output grid.  Its ``rhs`` is called with its EM-PM force
switched off (``i_pm = 0`` and zero currents make every magnet force exactly 0), which
leaves body dynamics, gravity and stops; this module adds the magnets.

What is new here, per magnet of ``N`` pole-face segments, each carrying ``1/N`` of the
whole magnet's law at its own gap ``c_k`` and gap rate ``c'_k``:

* force laws, lift ``F`` [N] and flux linkage ``psi`` [Wb] of the whole magnet:

  - ``table``: ``scipy.interpolate.RectBivariateSpline(current, gap, values, kx=3, ky=3,
    s=0)`` of the spec's lift and flux_linkage grids (FITPACK's interpolating spline has
    not-a-knot end conditions), partials by ``.ev(..., dx=1)`` / ``dy=1``; a point outside
    the grid is clamped to its edge and the partial along a clamped axis is 0 (never
    extrapolated, as ``docs/magnet_chain.md`` specifies);
  - ``empm``: ``F = K a^2/b^2``, ``psi = 2 K a/b + L_s i`` with ``a = i + i_pm``,
    ``b = c + c_pm`` (one co-energy ``K a^2/b``);
  - ``linear``: ``F = f0 - k_c (c - c0) + k_i (i - i0)``, ``psi = L0 (i - i0) - k_i (c - c0)``;

* coils, state the current ``i``:

  - current driver: ``di/dt = w_c (i_ref - i)``;
  - voltage coil: ``di/dt = (u - R i - sum_k dpsi_k/dc c'_k) / sum_k dpsi_k/di`` with the
    chopper ``u = clip(u_cmd, -U_s, U_s)`` and, at ``|i| >= i_max``, no voltage beyond
    ``clip(R i + e, -U_s, U_s)`` (``e`` the back-EMF: the voltage that holds the current);
    a current command goes through the inner current loop ``u_cmd = R i_ref + g (i_ref - i)``;

* controllers on the sensor gap ``c`` and rate ``c'`` at the magnet centre, 0 while off:

  - PD, a current command ``i_ref = clip(i_bias + k_p (c - c_ref) + k_d c', +-i_max)``;
  - state feedback, a voltage command
    ``u = u_bias - k_gap (c - c_ref) - k_gap_rate c' - k_current (i - i_bias)``.

Scope (anything else raises ``NotImplementedError``): one free body (the conveyor, centre
of mass at its origin, diagonal inertia) under flat ground rails with normal +z at z = 0;
magnets and stops at body z = 0 with pole faces along body x, sensors at the magnet
centres, stops at the magnet centres; every magnet with the same law and controller timing
and reference; laws without a lateral axis or guidance; continuous (not sampled)
controllers.  State vector: that of ``reference_model`` (17 entries, currents last).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import reference_model as rm
import scipy.integrate
import scipy.optimize
from scipy.interpolate import RectBivariateSpline

# ----------------------------------------------------------------------------------------
# Force laws
# ----------------------------------------------------------------------------------------


class TableLaw:
    """A force table of the whole magnet: lift and flux linkage on a (current, gap) grid,
    interpolated by FITPACK's interpolating bicubic splines (``RectBivariateSpline``, s = 0).

    ``current`` (n_i,) [A], ``gap`` (n_c,) [m], ``lift`` and ``flux_linkage`` (n_i, n_c)
    [N], [Wb] (``flux_linkage`` may be None: no voltage coil then)."""

    def __init__(self, current, gap, lift, flux_linkage=None) -> None:
        self.current = np.asarray(current, dtype=float)
        self.gap = np.asarray(gap, dtype=float)
        shape = (self.current.size, self.gap.size)
        self.lift_spline = self._spline(lift, shape)
        self.flux_spline = None if flux_linkage is None else self._spline(flux_linkage, shape)
        self.i_range = (float(self.current[0]), float(self.current[-1]))
        self.c_range = (float(self.gap[0]), float(self.gap[-1]))

    def _spline(self, values, shape) -> RectBivariateSpline:
        v = np.asarray(values, dtype=float).reshape(shape)
        spl = RectBivariateSpline(self.current, self.gap, v, kx=3, ky=3, s=0)
        # FITPACK's interpolating knots: the data points less the second and the last but
        # one, i.e. not-a-knot end conditions (needs >= 4 knots per axis).
        for knots, x in zip(spl.get_knots(), (self.current, self.gap), strict=True):
            expected = np.concatenate([[x[0]] * 4, x[2:-2], [x[-1]] * 4])
            if not np.array_equal(knots, expected):
                raise AssertionError("RectBivariateSpline knots are not the not-a-knot ones")
        return spl

    @property
    def has_flux(self) -> bool:
        return self.flux_spline is not None

    def _clamp(self, i, c):
        ic = np.minimum(np.maximum(i, self.i_range[0]), self.i_range[1])
        cc = np.minimum(np.maximum(c, self.c_range[0]), self.c_range[1])
        return ic, cc, ic != i, cc != c

    def lift(self, i, c) -> np.ndarray:
        """Lift [N] at currents ``i`` [A] and gaps ``c`` [m] (arrays of one shape)."""
        ic, cc, _, _ = self._clamp(i, c)
        return self.lift_spline.ev(ic, cc)

    def flux_partials(self, i, c) -> tuple[np.ndarray, np.ndarray]:
        """(dpsi/di [H], dpsi/dc [Wb/m]); 0 along a clamped axis."""
        return self.lift_and_flux_partials(i, c)[1:]

    def lift_and_flux_partials(self, i, c) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lift [N], dpsi/di [H], dpsi/dc [Wb/m]) with one clamping; 0 along a clamped
        axis."""
        ic, cc, out_i, out_c = self._clamp(i, c)
        d_i = self.flux_spline.ev(ic, cc, dx=1)
        d_c = self.flux_spline.ev(ic, cc, dy=1)
        if out_i.any():
            d_i[out_i] = 0.0
        if out_c.any():
            d_c[out_c] = 0.0
        return self.lift_spline.ev(ic, cc), d_i, d_c

    def evaluate(self, i, c) -> dict[str, np.ndarray]:
        """Every value and first partial (keys as ``maglev.LawEvaluation``'s, without the
        lateral ones), and ``clamped`` (bit 1 current, bit 2 gap)."""
        i, c = np.broadcast_arrays(np.asarray(i, dtype=float), np.asarray(c, dtype=float))
        ic, cc, out_i, out_c = self._clamp(i, c)
        out = {}
        splines = [("lift", self.lift_spline)]
        if self.flux_spline is not None:
            splines.append(("flux_linkage", self.flux_spline))
        for name, spl in splines:
            out[name] = spl.ev(ic, cc)
            out[f"{name}_d_current"] = np.where(out_i, 0.0, spl.ev(ic, cc, dx=1))
            out[f"{name}_d_gap"] = np.where(out_c, 0.0, spl.ev(ic, cc, dy=1))
        out["clamped"] = out_i.astype(np.uint8) | (out_c.astype(np.uint8) << 1)
        return out


@dataclass(frozen=True)
class EmPmLaw:
    """EM-PM hybrid (seed 001 Eq 1) with the flux linkage of its co-energy ``K a^2/b``."""

    k: float  # [N m^2/A^2]
    i_pm: float  # [A]
    c_pm: float  # [m]
    leakage_inductance: float = 0.0  # [H]
    has_flux: bool = True

    def lift(self, i, c):
        a = np.asarray(i) + self.i_pm
        b = np.asarray(c) + self.c_pm
        return self.k * a * a / (b * b)

    def flux_partials(self, i, c):
        a = np.asarray(i) + self.i_pm
        b = np.asarray(c) + self.c_pm
        return 2.0 * self.k / b + self.leakage_inductance, -2.0 * self.k * a / (b * b)

    def lift_and_flux_partials(self, i, c):
        return self.lift(i, c), *self.flux_partials(i, c)


@dataclass(frozen=True)
class LinearLaw:
    """Tangent law about ``(i0, c0)`` (seed 001 Eq 5 corrected), reciprocal flux linkage."""

    f0: float  # [N]
    k_c: float  # [N/m]
    k_i: float  # [N/A]
    c0: float  # [m]
    i0: float  # [A]
    inductance: float = 0.0  # [H]

    @property
    def has_flux(self) -> bool:
        return self.inductance > 0.0

    def lift(self, i, c):
        return self.f0 - self.k_c * (np.asarray(c) - self.c0) + self.k_i * (np.asarray(i) - self.i0)

    def flux_partials(self, i, c):
        shape = np.broadcast(np.asarray(i), np.asarray(c)).shape
        return np.full(shape, self.inductance), np.full(shape, -self.k_i)

    def lift_and_flux_partials(self, i, c):
        return self.lift(i, c), *self.flux_partials(i, c)


def law_from_spec(law: dict) -> TableLaw | EmPmLaw | LinearLaw:
    """The law of a magnet spec's ``law`` entry."""
    kind = law["type"]
    if kind == "table":
        if law.get("lateral") is not None or law.get("guidance") is not None:
            raise NotImplementedError("tables with a lateral axis or guidance")
        return TableLaw(law["current"], law["gap"], law["lift"], law.get("flux_linkage"))
    if kind == "empm":
        if law.get("pole_width") is not None:
            raise NotImplementedError("the lateral correction (pole_width)")
        return EmPmLaw(law["k"], law["i_pm"], law["c_pm"], law.get("leakage_inductance") or 0.0)
    if kind == "linear":
        if (law.get("lateral_stiffness") or 0.0) != 0.0:
            raise NotImplementedError("lateral stiffness")
        return LinearLaw(
            law["f0"], law["k_c"], law["k_i"], law["c0"], law["i0"], law.get("inductance") or 0.0
        )
    raise NotImplementedError(f"law type {kind!r}")


# ----------------------------------------------------------------------------------------
# The model
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Model:
    """The rigid conveyor of a spec: body, geometry and stops as :class:`reference_model.Params`
    (``body``, its EM-PM magnets switched off), the shared law, and per-magnet coil and
    controller parameters as arrays (n_mag,) in spec order."""

    body: rm.Params
    law: TableLaw | EmPmLaw | LinearLaw
    coil: str  # "current" | "voltage"
    command: str  # "current" (PD) | "voltage" (state feedback)
    # coil [per magnet]
    cutoff: np.ndarray  # current driver w_c [rad/s]
    current_limit: np.ndarray  # [A] (inf: none)
    resistance: np.ndarray  # [ohm]
    supply_voltage: np.ndarray  # [V]
    loop_gain: np.ndarray  # inner current loop [V/A]
    # controller [per magnet]
    k_gap: np.ndarray  # PD k_p [A/m] or state feedback k_gap [V/m]
    k_gap_rate: np.ndarray  # PD k_d [A s/m] or k_gap_rate [V s/m]
    k_current: np.ndarray  # [V/A] (state feedback)
    u_bias: np.ndarray  # [V]
    i_bias: np.ndarray  # [A]
    y0: np.ndarray  # initial state (17,) of the spec

    @property
    def n_mag(self) -> int:
        return self.body._n_mag

    @property
    def n_seg(self) -> int:
        return self.body.n_seg


def _box_of_inertia(mass: float, inertia) -> tuple[float, float, float]:
    """The uniform box whose principal inertia is the diagonal ``inertia`` [kg m^2], so that
    ``reference_model.Params(box=...)`` reproduces it."""
    jm = np.asarray(inertia, dtype=float)
    if jm.shape != (3, 3) or np.any(jm != np.diag(np.diag(jm))):
        raise NotImplementedError("a non-diagonal inertia")
    ix, iy, iz = np.diag(jm)
    half_sum = 6.0 * (ix + iy + iz) / mass  # a^2 + b^2 + c^2
    sq = (half_sum - 12.0 * ix / mass, half_sum - 12.0 * iy / mass, half_sum - 12.0 * iz / mass)
    if min(sq) < 0.0:
        raise NotImplementedError("an inertia no box has")
    return tuple(math.sqrt(s) for s in sq)


def _same(name: str, values: list) -> object:
    if any(v != values[0] for v in values[1:]):
        raise NotImplementedError(f"magnets or stops differing in {name}")
    return values[0]


def from_spec(spec: dict, t_end: float = 10.0) -> Model:
    """The reference model of a maglev model spec (``ModelBuilder.spec()``) of the rigid
    conveyor; ``t_end`` [s] is the end of the run (the spec has none)."""
    (body,) = spec["bodies"]
    joint = body["joint"]
    if joint["type"] != "free" or joint["parent"] is not None:
        raise NotImplementedError("a body not on a free joint to the ground")
    if any(x != 0.0 for x in (*joint["position"], *body["com"])) or joint["orientation"] != [
        1.0,
        0.0,
        0.0,
        0.0,
    ]:
        raise NotImplementedError("a joint frame or centre of mass off the body origin")
    if spec.get("elements") or spec.get("markers"):
        raise NotImplementedError("force elements")
    gx, gy, gz = spec["gravity"]
    if gx != 0.0 or gy != 0.0 or gz >= 0.0:
        raise NotImplementedError("gravity not along -z")
    for rail in spec["rails"]:
        if rail["body"] is not None or rail["origin"][2] != 0.0:
            raise NotImplementedError("a rail not fixed at z = 0")
        if rail["orientation"] != [1.0, 0.0, 0.0, 0.0] or rail.get("vertical_profile"):
            raise NotImplementedError("a rail not flat with normal +z")
    mags = spec["magnets"]
    stops = spec["stops"]
    for m in mags:
        if m["body"] != body["name"] or m["position"][2] != 0.0 or m["axis"] != [1.0, 0.0, 0.0]:
            raise NotImplementedError("a magnet off the body plane or not along x")
        if m.get("sensor") is not None:
            raise NotImplementedError("a sensor away from the magnet centre")
    if [s["position"] for s in stops] != [m["position"] for m in mags]:
        raise NotImplementedError("stops not at the magnet centres")
    laws = [m["law"] for m in mags]
    laws = [
        {"type": "table", **spec["tables"][w["name"]]} if w.get("type") == "table_ref" else w
        for w in laws
    ]
    law_spec = _same("law", laws)
    ctrl = [m["controller"] for m in mags]
    if any(c is None for c in ctrl):
        raise NotImplementedError("a magnet without a controller")
    if any(c.get("sampling") is not None for c in ctrl):
        raise NotImplementedError("sampled controllers")
    kind = _same("controller type", [c["type"] for c in ctrl])
    on = _same("on_time", [c["on_time"] for c in ctrl])
    off = _same("off_time", [c["off_time"] for c in ctrl])
    ref = _same("reference", [c["reference"] for c in ctrl])
    coils = [m["coil"] for m in mags]
    coil = _same("coil type", [c["type"] for c in coils])

    def per(key_fn) -> np.ndarray:
        return np.array([float(key_fn(k)) for k in range(len(mags))])

    def limit(k: int) -> float:
        v = coils[k].get("current_limit")
        return math.inf if v is None else v

    mass = body["mass"]
    p = rm.Params(
        mass=mass,
        box=_box_of_inertia(mass, body["inertia"]),
        g=-gz,
        magnet_xy=tuple((m["position"][0], m["position"][1]) for m in mags),
        pole_length=_same("length", [m["length"] for m in mags]),
        n_seg=_same("n_segments", [m["n_segments"] for m in mags]),
        i_pm=0.0,  # with zero currents: no EM-PM force in reference_model.rhs
        c_land=_same("landing_gap", [s["landing_gap"] for s in stops]),
        c_stuck=_same("stuck_gap", [s["stuck_gap"] for s in stops]),
        k_stop=_same("stiffness", [s["stiffness"] for s in stops]),
        d_stop=_same("damping", [s["damping"] for s in stops]),
        t_on=on,
        t_off=math.inf if off is None else off,
        ref_times=tuple(ref["times"]),
        ref_gaps=tuple(ref["values"]),
        kp=0.0,
        kd=0.0,
        t_end=t_end,
    )
    if not np.allclose(np.diag(body["inertia"]), p.inertia, rtol=1e-13, atol=0.0):
        raise AssertionError("the box inertia does not reproduce the spec's")
    law = law_from_spec(law_spec)
    if coil == "voltage" and not law.has_flux:
        raise ValueError("a voltage coil needs a law with flux linkage")
    if kind == "pd":
        gains = (per(lambda k: ctrl[k]["k_p"]), per(lambda k: ctrl[k]["k_d"]))
        k_current = np.zeros(len(mags))
        u_bias = np.zeros(len(mags))
    else:
        gains = (per(lambda k: ctrl[k]["k_gap"]), per(lambda k: ctrl[k]["k_gap_rate"]))
        k_current = per(lambda k: ctrl[k]["k_current"])
        u_bias = per(lambda k: ctrl[k]["u_bias"])
    # Initial state: the spec's q0 (position, quaternion), v0 ([w; v] in body axes).
    y0 = np.zeros(rm.N_STATE)
    q0 = np.asarray(joint["q0"], dtype=float)
    v0 = np.asarray(joint["v0"], dtype=float)
    y0[rm.POS] = q0[:3]
    y0[rm.QUAT] = q0[3:7]
    y0[rm.OMEGA] = v0[:3]
    y0[rm.VEL] = rm.rotation(q0[3:7]) @ v0[3:6]
    y0[rm.CUR] = [m.get("initial_current", 0.0) for m in mags]
    return Model(
        body=p,
        law=law,
        coil=coil,
        command="current" if kind == "pd" else "voltage",
        cutoff=per(lambda k: coils[k].get("cutoff") or 0.0),
        current_limit=per(limit),
        resistance=per(lambda k: coils[k].get("resistance") or 0.0),
        supply_voltage=per(lambda k: coils[k].get("supply_voltage") or 0.0),
        loop_gain=per(lambda k: coils[k].get("current_loop_gain") or 0.0),
        k_gap=gains[0],
        k_gap_rate=gains[1],
        k_current=k_current,
        u_bias=u_bias,
        i_bias=per(lambda k: ctrl[k]["i_bias"]),
        y0=y0,
    )


def resting_height(model: Model) -> float:
    """Centre-of-mass height [m] at rest on the landing stops at 0 A, from this module's law:
    the stop sink d solves ``k d = m g / 4 - F(0, c_land + d)`` (level, symmetric conveyor)."""
    p = model.body
    w = p.mass * p.g / p._n_mag

    def excess(d: float) -> float:
        return w - float(model.law.lift(np.array(0.0), np.array(p.c_land + d))) - p.k_stop * d

    if excess(0.0) <= 0.0:
        return -p.c_land
    d = scipy.optimize.brentq(excess, 0.0, w / p.k_stop, xtol=1e-15, rtol=1e-15)
    return -(p.c_land + d)


# ----------------------------------------------------------------------------------------
# Right-hand side
# ----------------------------------------------------------------------------------------


def _command(t: float, on: bool, cc, cr, cur, m: Model) -> np.ndarray:
    """Controller command per magnet: current [A] (PD) or voltage [V]; 0 while off."""
    if not on:
        return np.zeros(m.n_mag)
    e = cc - rm.c_ref(t, m.body)
    if m.command == "current":
        lim = m.current_limit
        return np.minimum(np.maximum(m.i_bias + m.k_gap * e + m.k_gap_rate * cr, -lim), lim)
    return m.u_bias - m.k_gap * e - m.k_gap_rate * cr - m.k_current * (cur - m.i_bias)


def _applied_voltage(cmd, cur, back_emf, m: Model) -> np.ndarray:
    """The chopper's voltage [V] for a command (voltage, or current through the inner loop):
    clipped to the supply; at the current limit no more than ``R i + e`` (clipped to the
    supply), the voltage that holds the current against resistance and back-EMF ``e``."""
    u_cmd = cmd if m.command == "voltage" else m.resistance * cmd + m.loop_gain * (cmd - cur)
    us = m.supply_voltage
    u = np.minimum(np.maximum(u_cmd, -us), us)
    hold = np.minimum(np.maximum(m.resistance * cur + back_emf, -us), us)
    beyond = ((cur >= m.current_limit) & (u > hold)) | ((cur <= -m.current_limit) & (u < hold))
    return np.where(beyond, hold, u)


class Chain(NamedTuple):
    """What the magnets evaluate at one state (per magnet unless said otherwise)."""

    gap: np.ndarray  # sensor gap [m]
    rate: np.ndarray  # sensor gap rate [m/s]
    command: np.ndarray  # [A] or [V]
    voltage: np.ndarray  # applied coil voltage [V] (0 for the current driver)
    current_rate: np.ndarray  # [A/s]
    segment_force: np.ndarray  # (n_mag * n_seg,) lift of each segment [N]

    @property
    def force(self) -> np.ndarray:
        """Lift of each magnet [N]."""
        return self.segment_force.reshape(self.gap.size, -1).sum(axis=1)


def chain(t: float, y: np.ndarray, m: Model, on: bool) -> Chain:
    """Sensor, controller, coil and law of every magnet at state ``y`` (17,).

    A voltage coil's current outside a table's current range (clamped: dpsi/di = 0, as in
    the core) has an infinite rate (a division by zero)."""
    gap, rate, _ = rm.point_gaps(y, m.body)
    nm, n = m.n_mag, m.n_seg
    ns = nm * n
    cc, cr = gap[ns:], rate[ns:]
    cur = y[rm.CUR]
    i_seg = cur.repeat(n)
    cmd = _command(t, on, cc, cr, cur, m)
    if m.coil == "current":
        f_seg = m.law.lift(i_seg, gap[:ns])
        u = np.zeros(nm)
        di = m.cutoff * (cmd - cur)
    else:
        f_seg, dpsi_di, dpsi_dc = m.law.lift_and_flux_partials(i_seg, gap[:ns])
        inductance = dpsi_di.reshape(nm, n).sum(axis=1) / n
        back_emf = (dpsi_dc * rate[:ns]).reshape(nm, n).sum(axis=1) / n
        u = _applied_voltage(cmd, cur, back_emf, m)
        di = (u - m.resistance * cur - back_emf) / inductance
    return Chain(cc, cr, cmd, u, di, f_seg / n)


def rhs(t: float, y: np.ndarray, m: Model, on: bool | None = None) -> np.ndarray:
    """Time derivative of the state ``y`` (17,) at ``t`` [s]; ``on`` forces the controller
    mode (None: decided from ``t``)."""
    if on is None:
        on = rm.control_on(t, m.body)
    # Body dynamics, gravity and stops from reference_model (its magnets carry no force).
    y_body = y.copy()
    y_body[rm.CUR] = 0.0
    out = rm.rhs(t, y_body, m.body, on=False)
    c = chain(t, y, m, on)
    p = m.body
    f = c.segment_force
    out[5] += f.sum() / p.mass
    # The segment forces f e_z (world) act at body points b = (b_x, b_y, 0); in body axes
    # e_z is n = R^T e_z, so the body torque is sum b x n f.
    qw, qx, qy, qz = y[rm.QUAT].tolist()
    s = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    qw, qx, qy, qz = qw * s, qx * s, qy * s, qz * s
    nx, ny, nz = 2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)
    sx, sy = p._pts[:2, : f.size] @ f  # sum b_x f, sum b_y f
    out[rm.OMEGA] += np.array([nz * sy, -nz * sx, ny * sx - nx * sy]) / np.asarray(p.inertia)
    out[rm.CUR] = c.current_rate
    return out


# ----------------------------------------------------------------------------------------
# Solve
# ----------------------------------------------------------------------------------------


class Solution(NamedTuple):
    """Result of :func:`solve`: samples ``t`` (n,) [s], sensor ``gap`` (n, 4) [m],
    ``current`` (n, 4) [A], applied coil ``voltage`` (n, 4) [V], command (n, 4) [A or V],
    states ``y`` (n, 17) and the number of rhs calls."""

    t: np.ndarray
    gap: np.ndarray
    current: np.ndarray
    voltage: np.ndarray
    command: np.ndarray
    y: np.ndarray
    nfev: int


def solve(
    m: Model,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-13,
    t_eval: np.ndarray | None = None,
    y0: np.ndarray | None = None,
    deadline: float | None = None,
) -> Solution:
    """Integrate 0..t_end with ``scipy.integrate.solve_ivp``, restarting at every breakpoint
    (``reference_model.breakpoints``: control switches and reference corners) with the
    controller mode of that interval, so no step straddles a discontinuity.

    ``t_eval`` defaults to 100 Hz samples, ``y0`` to the spec's initial state.  The voltage
    and command of a sample are those of the interval it was integrated in (a sample on a
    breakpoint belongs to the interval it ends, the last sample to the last interval).
    Raises ``RuntimeError`` if the solver fails and ``TimeoutError`` once
    ``time.perf_counter()`` passes ``deadline`` [s] (leave it None when timing)."""
    p = m.body
    fun = rhs
    if deadline is not None:

        def fun(t, y, m, on):
            if time.perf_counter() > deadline:
                raise TimeoutError("time budget of the solve exceeded")
            return rhs(t, y, m, on)

    t_eval = rm.output_times(p) if t_eval is None else np.asarray(t_eval, dtype=float)
    y = (m.y0 if y0 is None else np.asarray(y0, dtype=float)).copy()
    edges = [0.0, *rm.breakpoints(p), p.t_end]
    ys = np.full((t_eval.size, rm.N_STATE), np.nan)
    modes = np.zeros(t_eval.size, dtype=bool)
    nfev = 0
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
        first = k == 0
        sel = ((t_eval > a) | (first & (t_eval >= a))) & (t_eval <= b)
        on = rm.control_on(0.5 * (a + b), p)
        te = t_eval[sel]
        if te.size == 0 or te[-1] != b:
            te = np.append(te, b)
        # A rejected trial step may take a voltage coil's current out of a table (an infinite
        # rate, see chain) or overflow; its error norm is then NaN and solve_ivp shrinks the
        # step (by its minimum factor).  The accepted samples are checked finite below.
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            sol = scipy.integrate.solve_ivp(
                fun, (a, b), y, method=method, rtol=rtol, atol=atol, t_eval=te, args=(m, on)
            )
        if sol.status == 0 and not np.all(np.isfinite(sol.y)):
            raise RuntimeError(f"solve_ivp on [{a}, {b}]: non-finite accepted states")
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp failed on [{a}, {b}]: {sol.message}")
        nfev += sol.nfev
        ys[sel] = sol.y.T[: sel.sum()]
        modes[sel] = on
        y = sol.y[:, -1].copy()
    nm = m.n_mag
    gap = np.empty((t_eval.size, nm))
    volt = np.empty((t_eval.size, nm))
    cmd = np.empty((t_eval.size, nm))
    for k, (tk, yk) in enumerate(zip(t_eval, ys, strict=True)):
        c = chain(float(tk), yk, m, bool(modes[k]))
        gap[k], volt[k], cmd[k] = c.gap, c.voltage, c.command
    return Solution(t_eval, gap, ys[:, rm.CUR].copy(), volt, cmd, ys, nfev)


def with_body(m: Model, **changes) -> Model:
    """``m`` with fields of its :class:`reference_model.Params` replaced (e.g. ``t_on``)."""
    return dataclasses.replace(m, body=dataclasses.replace(m.body, **changes))
