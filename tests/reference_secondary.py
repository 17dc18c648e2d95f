"""Independent plain NumPy reference of the conveyor with secondary suspension (test oracle).

This module re-implements, without using any part of ``maglev``, the model that
``maglev.scenarios.conveyor_liftoff(secondary_stiffness=...)`` builds, reading every number
from the model spec JSON (``benches/data/conveyor_secondary.json``, written by
``benches/make_data.py``, or any spec dict of the same structure via :func:`from_spec`) so
that both sides run the same model.  It serves as the test oracle of
``tests/test_against_reference_secondary.py`` and ``tests/test_against_reference_running.py``
and as the SciPy baseline of ``benches/bench_multibody.py`` and ``benches/bench_running.py``.
Units are SI throughout (m, s, kg, N, A, rad).

The spec may also be the rigid conveyor (body 0 alone, carrying the magnets and stops
itself: no guides, no springs), and its rails may carry vertical profiles (the running
conveyor, ``maglev.scenarios.conveyor_running``).

Mechanics (derived here by Kane's method, not a multibody algorithm):

* The car body (body 0, on a free joint to the ground) has its origin at ``x`` (world),
  attitude quaternion ``q`` = [w, x, y, z] (body -> world, rotation ``R``), origin velocity
  ``v`` (world) and angular velocity ``w`` (car axes).
* Magnet body k sits on a prismatic guide of the car: its origin is at
  ``o_k = p_k + s_k a_k`` in car coordinates (``p_k`` the joint frame origin, ``a_k`` the
  guide axis in car axes), its axes are the joint frame's (constant ``R_Jk`` relative to
  the car), so it rotates with the car.  Its centre of mass in car coordinates is
  ``d_k = o_k + R_Jk com_k``.
* In car axes the acceleration of the centre of mass of body j is
  ``A_j = a - d_j x w' + s_k'' a_k + w x (w x d_j) + 2 w x (s_k' a_k)``, with
  ``a = R^T x''`` (the world acceleration of the car origin in car axes).
* Kane's equations with the generalised speeds ``[R^T v, w, s']`` (partial velocities
  ``I``, ``-[d_j]x`` and ``a_k``) give the symmetric (6 + n_guide)-square system
  ``M z = f`` (10 x 10; 6 x 6 for the rigid conveyor, Newton-Euler about the car origin) for
  ``z = [a, w', s'']``:
  translation ``sum_j m_j A_j = sum F``; rotation about the car origin
  ``sum_j (d_j x m_j A_j + I_j w' + w x I_j w) = sum r x F``; guide k
  ``a_k . m_k A_k = a_k . F_k`` (only the forces on magnet k), solved with
  ``numpy.linalg.solve`` at every call.  The constraint forces of the guides never appear.

Forces (all as point forces at body points, expressed in car axes):

* gravity ``m_j g`` at each centre of mass (the magnets' is offset by ``com`` = (0, 0, -30 mm));
* spring-dampers between markers: tension ``T = preload + k (L - L0) + d L'`` along the
  marker line, ``-T u`` on marker i's body and ``+T u`` on marker j's body at i's point;
* end stops along marker j's z axis with travel ``s = z_j . (r_i - r_j)``: beyond ``upper``
  ``-max(0, k (s - upper) + d s') z_j`` on i, below ``lower`` ``+max(0, k (lower - s) - d s')``;
* gap stops (landing skids on the car, rail contact on the magnets): gap ``c`` of the
  point against a rail (``c = n . (o_rail - r)``, for the flat rails at z = 0 ``c = -z``),
  landing ``max(0, k (c - c_land) + d c')`` along +n, stuck ``-max(0, k (c_st - c) - d c')``;
* rail profiles: a rail with ``vertical_profile = {s0, spacing, values}`` has its face moved
  along its normal by ``z(s)``, the not-a-knot cubic spline through ``values`` at
  ``s0 + k spacing`` (``scipy.interpolate.CubicSpline``), at the track coordinate
  ``s = t . (r - o_rail)`` of the point (``t`` the rail's x axis; for the conveyor's rails
  the world x of the point): ``c = n . (o_rail - r) + z(s)``, ``c' = -n . r' + z'(s) s'``,
  ``s' = t . r'``, for every gap (magnet segments, sensors, landing skids, rail contact);
  the force directions stay along ``n`` (the face's tilt by ``z'`` is neglected).  A point
  outside the profile's grid raises :class:`OffProfile` (never extrapolated);
* EM-PM magnets: N segments along the magnet's x axis, each ``(K/N)(i + i_pm)^2/(c + c_pm)^2``
  along +n at the segment centre;
* current driver ``i' = w_c (i_ref - i)``; PD controller on the sensor gap (the magnet's own
  centre): ``i_ref = clip(i_bias + k_p (c - c_ref(t)) + k_d c', +-limit)`` while
  ``on_time <= t < off_time``, else 0; ``c_ref`` piecewise linear through its knots.

State vector ``y`` (7 + 6 + 2 n_guide + n_mag entries; n_guide = n_mag = 4 with the
secondary suspension, n_guide = 0 for the rigid conveyor)::

    y[0:3]   car origin, world [m]          y[3:7]   quaternion [w, x, y, z]
    y[7:10]  car origin velocity, world     y[10:13] angular velocity, car axes [rad/s]
    then s (n_guide) [m], s' (n_guide) [m/s] of the guided bodies in spec order, and the
    currents (n_mag) [A], magnets in spec order.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import scipy.integrate
import scipy.interpolate

SPEC = Path(__file__).resolve().parent.parent / "benches" / "data" / "conveyor_secondary.json"
"""The default model spec (the secondary conveyor at k = 25 kN/m)."""


def quat_matrix(q) -> np.ndarray:
    """Rotation matrix (3, 3) of a quaternion [w, x, y, z] (normalised here)."""
    w, x, y, z = np.asarray(q, dtype=float) / math.sqrt(float(np.dot(q, q)))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (or broadcast (3,) against (n, 3))."""
    return np.stack(
        (
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ),
        axis=-1,
    )


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class OffProfile(ValueError):
    """A body point's track coordinate left the sampled rail profile."""


class RailProfile:
    """Vertical profile z(s) [m] of a rail: the not-a-knot cubic spline
    (``scipy.interpolate.CubicSpline(bc_type="not-a-knot")``) through ``values`` at the
    uniform grid ``s0 + k spacing`` [m], evaluated from its piecewise-cubic coefficients with
    an O(1) interval lookup.  Never extrapolated: outside [s_min, s_max] :meth:`eval` raises
    :class:`OffProfile`."""

    def __init__(self, s0: float, spacing: float, values) -> None:
        values = np.asarray(values, dtype=float)
        if values.ndim != 1 or values.size < 4 or not np.all(np.isfinite(values)):
            raise ValueError("a profile needs >= 4 finite samples")
        if not spacing > 0.0:
            raise ValueError(f"spacing = {spacing}: must be > 0")
        self.s0 = float(s0)
        self.spacing = float(spacing)
        self.knots = self.s0 + np.arange(values.size) * self.spacing
        self.spline = scipy.interpolate.CubicSpline(
            self.knots, values, bc_type="not-a-knot", extrapolate=False
        )
        self.coefficients = np.ascontiguousarray(self.spline.c.T)  # (n - 1, 4), t^3 first
        self.s_min = float(self.knots[0])
        self.s_max = float(self.knots[-1])

    @classmethod
    def from_spec(cls, spec: dict) -> RailProfile:
        """From a spec's ``rails[k].vertical_profile`` = {"s0", "spacing", "values"}."""
        return cls(spec["s0"], spec["spacing"], spec["values"])

    def eval(self, s) -> tuple[np.ndarray, np.ndarray]:
        """z(s) [m] and z'(s) [-] at track coordinates ``s`` [m] (array)."""
        s = np.asarray(s, dtype=float)
        if not (np.all(s >= self.s_min) and np.all(s <= self.s_max)):
            raise OffProfile(f"track coordinate outside [{self.s_min}, {self.s_max}] m")
        k = np.minimum(((s - self.s0) / self.spacing).astype(int), self.coefficients.shape[0] - 1)
        t = s - self.knots[k]
        c = self.coefficients[k]
        c3, c2, c1, c0 = c[..., 0], c[..., 1], c[..., 2], c[..., 3]
        return ((c3 * t + c2) * t + c1) * t + c0, (3.0 * c3 * t + 2.0 * c2) * t + c1


class _ProfileTable(NamedTuple):
    """The profiles of a set of gap points stacked for one vectorised lookup: the rails'
    coefficient tables one after the other, and per point its rail's grid and row offset."""

    coefficients: np.ndarray  # (sum of intervals, 4)
    knots: np.ndarray  # (sum of intervals,) left knot of each row [m]
    s0: np.ndarray  # (n,) per point [m]
    inv_spacing: np.ndarray  # (n,) [1/m]
    last: np.ndarray  # (n,) index of the point rail's last interval (within its rail)
    n_int: np.ndarray  # (n,) float(last + 1): the grid end in units of the spacing
    offset: np.ndarray  # (n,) first row of the point's rail
    mask: np.ndarray | None  # (n,) bool: the point's rail has a profile (None: all do)


def _profile_table(profiles, rail: np.ndarray) -> _ProfileTable | None:
    """The table for gap points on ``rail`` (rail indices), None if no rail has a profile."""
    used = sorted({int(r) for r in rail if profiles[int(r)] is not None})
    if not used:
        return None
    rows, knots, start = [], [], {}
    n_rows = 0
    for r in used:
        prof = profiles[r]
        start[r] = n_rows
        rows.append(prof.coefficients)
        knots.append(prof.knots[:-1])
        n_rows += prof.coefficients.shape[0]
    n = rail.size
    s0, inv = np.zeros(n), np.ones(n)
    last, offset = np.zeros(n, np.intp), np.zeros(n, np.intp)
    mask = np.zeros(n, bool)
    for k, r in enumerate(rail.tolist()):
        prof = profiles[r]
        if prof is None:
            continue
        mask[k] = True
        s0[k], inv[k] = prof.s0, 1.0 / prof.spacing
        last[k], offset[k] = prof.coefficients.shape[0] - 1, start[r]
    return _ProfileTable(
        np.concatenate(rows),
        np.concatenate(knots),
        s0,
        inv,
        last,
        (last + 1).astype(float),
        offset,
        None if mask.all() else mask,
    )


def _profile_eval(tab: _ProfileTable, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """z and z' of every point of ``tab`` at track coordinates ``s`` (0 off-profile rails)."""
    if tab.mask is not None:
        s = np.where(tab.mask, s, tab.s0)
    u = (s - tab.s0) * tab.inv_spacing  # position on the grid [intervals]
    if not u.min() >= 0.0 or (u > tab.n_int).any():  # (NaN fails the first test)
        raise OffProfile("a body point left its rail's profile")
    k = np.minimum(u.astype(np.intp), tab.last)
    k += tab.offset
    t = s - tab.knots[k]
    c3, c2, c1, c0 = tab.coefficients[k].T
    z = ((c3 * t + c2) * t + c1) * t + c0
    dz = (3.0 * c3 * t + 2.0 * c2) * t + c1
    if tab.mask is not None:
        z = np.where(tab.mask, z, 0.0)
        dz = np.where(tab.mask, dz, 0.0)
    return z, dz


@dataclass
class Params:
    """The model read from a spec (SI units). Build it with :func:`load`.

    Bodies: index 0 the car body, 1..n_guide the magnet bodies (prismatic guides on the car;
    none for the rigid conveyor, whose magnets are on body 0).
    Point sets are given by ``*_body`` (body index) and ``*_local`` (car-axes offset of the
    point from its body's origin, constant because no body rotates relative to the car).
    Treat an instance as immutable (:func:`rhs` caches a layout on it); vary a parameter with
    ``dataclasses.replace``.
    """

    gravity: np.ndarray  # (3,) world [m/s^2]
    mass: np.ndarray  # (nb,) [kg]
    com_local: np.ndarray  # (nb, 3) car axes offset of each com from its body origin [m]
    inertia: np.ndarray  # (nb, 3, 3) about the com, car axes [kg m^2]
    base: np.ndarray  # (nb, 3) guide frame origin in car coordinates (0 for the car) [m]
    axis: np.ndarray  # (nb, 3) guide axis in car axes (0 for the car)
    x0: np.ndarray  # initial joint coordinates of the free joint (7,)
    v0: np.ndarray  # initial joint velocities of the free joint (6,), [w_body; v_body]
    s0: np.ndarray  # (n_guide,) initial guide travel [m]
    sd0: np.ndarray  # (n_guide,) initial guide rate [m/s]
    # magnets (nm) and their segments
    mag_body: np.ndarray  # (nm,) body index carrying the magnet
    seg_body: np.ndarray  # (nm * nseg,)
    seg_local: np.ndarray  # (nm * nseg, 3)
    seg_k: np.ndarray  # (nm * nseg,) segment force constant K/N [N m^2/A^2]
    seg_ipm: np.ndarray
    seg_cpm: np.ndarray
    seg_rail: np.ndarray  # (nm * nseg,) rail index
    n_seg: int
    sens_body: np.ndarray  # (nm,)
    sens_local: np.ndarray  # (nm, 3)
    sens_rail: np.ndarray  # (nm,)
    cutoff: np.ndarray  # (nm,) [rad/s]
    limit: np.ndarray  # (nm,) [A]
    k_p: np.ndarray  # (nm,) [A/m]
    k_d: np.ndarray  # (nm,) [A s/m]
    i_bias: np.ndarray  # (nm,) [A]
    on_time: np.ndarray  # (nm,) [s]
    off_time: np.ndarray  # (nm,) [s]
    ref_times: list[np.ndarray]
    ref_values: list[np.ndarray]
    i0: np.ndarray  # (nm,) initial currents [A]
    # rails
    rail_origin: np.ndarray  # (nr, 3)
    rail_normal: np.ndarray  # (nr, 3) world
    # gap stops
    gs_body: np.ndarray
    gs_local: np.ndarray
    gs_rail: np.ndarray
    gs_land: np.ndarray  # +inf: none
    gs_stuck: np.ndarray  # -inf: none
    gs_k: np.ndarray
    gs_d: np.ndarray
    # springs (marker i, marker j)
    sp_bi: np.ndarray
    sp_li: np.ndarray
    sp_bj: np.ndarray
    sp_lj: np.ndarray
    sp_k: np.ndarray
    sp_d: np.ndarray
    sp_l0: np.ndarray
    sp_pre: np.ndarray
    # end stops (marker i, marker j, axis = marker j's z in car axes)
    es_bi: np.ndarray
    es_li: np.ndarray
    es_bj: np.ndarray
    es_lj: np.ndarray
    es_axis: np.ndarray
    es_lower: np.ndarray
    es_upper: np.ndarray
    es_k: np.ndarray
    es_d: np.ndarray
    t_end: float = 10.0
    rail_tangent: np.ndarray | None = None  # (nr, 3) world track direction (rail x axis)
    rail_profile: tuple = ()  # (nr,) RailProfile or None per rail; () for flat rails

    @property
    def n_mag(self) -> int:
        return int(self.mag_body.size)

    @property
    def n_guide(self) -> int:
        """Number of guided (magnet) bodies: n_mag with a secondary suspension, 0 rigid."""
        return int(self.mass.size) - 1

    @property
    def n_state(self) -> int:
        return 13 + 2 * self.n_guide + self.n_mag

    @property
    def has_profiles(self) -> bool:
        """Whether any rail carries a vertical profile."""
        return any(r is not None for r in self.rail_profile)


def load(path: Path | str = SPEC, t_end: float = 10.0) -> Params:
    """Reads a model spec file (the JSON ``ModelBuilder.spec()`` writes) into :class:`Params`
    (see :func:`from_spec`)."""
    return from_spec(json.loads(Path(path).read_text()), t_end)


def from_spec(spec: dict, t_end: float = 10.0) -> Params:
    """Reads a model spec (the dict ``ModelBuilder.spec()`` returns, or its JSON parsed) into
    :class:`Params`.

    Supported structure (raises ``ValueError`` otherwise): body 0 on a free joint to the
    ground with the identity joint frame; every other body (none for the rigid conveyor) on
    a prismatic joint whose parent is body 0 and that carries nothing else; rails fixed to
    the ground with any constant frame and optionally a uniform-grid ``vertical_profile``
    (not on a body, no lateral profile); markers on body 0 or
    on the magnet bodies; elements of type ``spring`` and ``stop``.
    """
    spec = json.loads(json.dumps(spec))  # plain lists and floats, a private copy
    bodies = spec["bodies"]
    names = [b["name"] for b in bodies]
    root = bodies[0]["joint"]
    if root["type"] != "free" or root["parent"] is not None:
        raise ValueError("body 0 must be on a free joint to the ground")
    if any(root["position"]) or root["orientation"] != [1.0, 0.0, 0.0, 0.0]:
        raise ValueError("the free joint's frame must be the world frame")
    nb = len(bodies)
    mass = np.array([b["mass"] for b in bodies], dtype=float)
    com_local = np.zeros((nb, 3))
    inertia = np.zeros((nb, 3, 3))
    base = np.zeros((nb, 3))
    axis = np.zeros((nb, 3))
    rel = [np.eye(3)] * nb  # body -> car rotation (constant)
    s0, sd0 = [], []
    for k, b in enumerate(bodies):
        j = b["joint"]
        if k > 0:
            if j["type"] != "prismatic" or j["parent"] != names[0]:
                raise ValueError(f"body {b['name']}: must be on a prismatic joint on body 0")
            rj = quat_matrix(j["orientation"])
            rel[k] = rj
            base[k] = j["position"]
            a = np.asarray(j["axis"], dtype=float)
            axis[k] = rj @ (a / np.linalg.norm(a))
            s0.append(j["q0"][0])
            sd0.append(j["v0"][0])
        com_local[k] = rel[k] @ np.asarray(b["com"], dtype=float)
        inertia[k] = rel[k] @ np.asarray(b["inertia"], dtype=float) @ rel[k].T

    bidx = {n: k for k, n in enumerate(names)}
    rails = spec["rails"]
    ridx = {r["name"]: k for k, r in enumerate(rails)}
    rail_origin = np.array([r["origin"] for r in rails], dtype=float)
    rail_normal = np.array([quat_matrix(r["orientation"])[:, 2] for r in rails])
    rail_tangent = np.array([quat_matrix(r["orientation"])[:, 0] for r in rails])
    for r in rails:
        unknown = set(r) - {"name", "body", "origin", "orientation", "vertical_profile"}
        if unknown:
            raise ValueError(f"rail {r['name']}: {sorted(unknown)} are not implemented")
        if r.get("body") is not None:
            raise ValueError(f"rail {r['name']}: rails on a body are not implemented")
    rail_profile = tuple(
        None if r.get("vertical_profile") is None else RailProfile.from_spec(r["vertical_profile"])
        for r in rails
    )

    def local(body: int, point) -> np.ndarray:
        return rel[body] @ np.asarray(point, dtype=float)

    mags = spec["magnets"]
    nseg = {m["n_segments"] for m in mags}
    if len(nseg) != 1:
        raise ValueError("all magnets must have the same number of segments")
    n_seg = nseg.pop()
    seg_body, seg_local, seg_k, seg_ipm, seg_cpm, seg_rail = [], [], [], [], [], []
    sens_body, sens_local, sens_rail = [], [], []
    ctl = {k: [] for k in ("cutoff", "limit", "k_p", "k_d", "i_bias", "on", "off", "i0")}
    ref_t, ref_v = [], []
    for m in mags:
        law = m["law"]
        if law["type"] != "empm":
            raise ValueError("only the EM-PM law is implemented")
        bi = bidx[m["body"]]
        centre = np.asarray(m["position"], dtype=float)
        ax = np.asarray(m["axis"], dtype=float)
        ax = ax / np.linalg.norm(ax)
        for i in range(n_seg):
            p = centre + ax * m["length"] * (-0.5 + (i + 0.5) / n_seg)
            seg_body.append(bi)
            seg_local.append(local(bi, p))
            seg_k.append(law["k"] / n_seg)
            seg_ipm.append(law["i_pm"])
            seg_cpm.append(law["c_pm"])
            seg_rail.append(ridx[m["rail"]])
        if m["sensor"] is None:
            sb, sp = bi, centre
        else:
            sb, sp = bidx[m["sensor"]["body"]], np.asarray(m["sensor"]["position"], dtype=float)
        sens_body.append(sb)
        sens_local.append(local(sb, sp))
        sens_rail.append(ridx[m["rail"]])
        c = m["controller"]
        if c is None or c["type"] != "pd":
            raise ValueError("every magnet must have a PD controller")
        coil = m.get("coil") or m["driver"]
        ctl["cutoff"].append(coil["cutoff"])
        ctl["limit"].append(coil["current_limit"])
        ctl["k_p"].append(c["k_p"])
        ctl["k_d"].append(c["k_d"])
        ctl["i_bias"].append(c["i_bias"])
        ctl["on"].append(c["on_time"] if c["on_time"] is not None else -math.inf)
        ctl["off"].append(c["off_time"] if c["off_time"] is not None else math.inf)
        ctl["i0"].append(m["initial_current"])
        ref_t.append(np.asarray(c["reference"]["times"], dtype=float))
        ref_v.append(np.asarray(c["reference"]["values"], dtype=float))

    stops = spec["stops"]

    def opt(v, default):
        return default if v is None else float(v)

    markers = {mk["name"]: mk for mk in spec["markers"]}

    def marker(name: str) -> tuple[int, np.ndarray, np.ndarray]:
        mk = markers[name]
        if mk["body"] is None:
            raise ValueError(f"marker {name}: ground markers are not implemented")
        b = bidx[mk["body"]]
        return b, local(b, mk["position"]), rel[b] @ quat_matrix(mk["orientation"])

    springs = [e for e in spec["elements"] if e["type"] == "spring"]
    ends = [e for e in spec["elements"] if e["type"] == "stop"]
    other = [e["type"] for e in spec["elements"] if e["type"] not in ("spring", "stop")]
    if other:
        raise ValueError(f"element types {other} are not implemented")
    spi = [marker(e["marker_i"]) for e in springs]
    spj = [marker(e["marker_j"]) for e in springs]
    esi = [marker(e["marker_i"]) for e in ends]
    esj = [marker(e["marker_j"]) for e in ends]

    def arr(v, dtype=float):
        return np.asarray(v, dtype=dtype)

    return Params(
        gravity=arr(spec["gravity"]),
        mass=mass,
        com_local=com_local,
        inertia=inertia,
        base=base,
        axis=axis,
        x0=arr(root["q0"]),
        v0=arr(root["v0"]),
        s0=arr(s0),
        sd0=arr(sd0),
        mag_body=arr([bidx[m["body"]] for m in mags], int),
        seg_body=arr(seg_body, int),
        seg_local=arr(seg_local),
        seg_k=arr(seg_k),
        seg_ipm=arr(seg_ipm),
        seg_cpm=arr(seg_cpm),
        seg_rail=arr(seg_rail, int),
        n_seg=n_seg,
        sens_body=arr(sens_body, int),
        sens_local=arr(sens_local),
        sens_rail=arr(sens_rail, int),
        cutoff=arr(ctl["cutoff"]),
        limit=arr(ctl["limit"]),
        k_p=arr(ctl["k_p"]),
        k_d=arr(ctl["k_d"]),
        i_bias=arr(ctl["i_bias"]),
        on_time=arr(ctl["on"]),
        off_time=arr(ctl["off"]),
        ref_times=ref_t,
        ref_values=ref_v,
        i0=arr(ctl["i0"]),
        rail_origin=rail_origin,
        rail_normal=rail_normal,
        gs_body=arr([bidx[s["body"]] for s in stops], int),
        gs_local=arr([local(bidx[s["body"]], s["position"]) for s in stops]).reshape(-1, 3),
        gs_rail=arr([ridx[s["rail"]] for s in stops], int),
        gs_land=arr([opt(s["landing_gap"], math.inf) for s in stops]),
        gs_stuck=arr([opt(s["stuck_gap"], -math.inf) for s in stops]),
        gs_k=arr([s["stiffness"] for s in stops]),
        gs_d=arr([s["damping"] for s in stops]),
        sp_bi=arr([m[0] for m in spi], int),
        sp_li=arr([m[1] for m in spi]).reshape(-1, 3),
        sp_bj=arr([m[0] for m in spj], int),
        sp_lj=arr([m[1] for m in spj]).reshape(-1, 3),
        sp_k=arr([e["stiffness"] for e in springs]),
        sp_d=arr([e["damping"] for e in springs]),
        sp_l0=arr([e["free_length"] for e in springs]),
        sp_pre=arr([e.get("preload", 0.0) for e in springs]),
        es_bi=arr([m[0] for m in esi], int),
        es_li=arr([m[1] for m in esi]).reshape(-1, 3),
        es_bj=arr([m[0] for m in esj], int),
        es_lj=arr([m[1] for m in esj]).reshape(-1, 3),
        es_axis=arr([m[2][:, 2] for m in esj]).reshape(-1, 3),
        es_lower=arr([opt(e["lower"], -math.inf) for e in ends]),
        es_upper=arr([opt(e["upper"], math.inf) for e in ends]),
        es_k=arr([e["stiffness"] for e in ends]),
        es_d=arr([e["damping"] for e in ends]),
        t_end=t_end,
        rail_tangent=rail_tangent,
        rail_profile=rail_profile if any(r is not None for r in rail_profile) else (),
    )


# ---- state layout ---------------------------------------------------------------------------
POS = slice(0, 3)
QUAT = slice(3, 7)
VEL = slice(7, 10)
OMEGA = slice(10, 13)


def s_slice(p: Params) -> slice:
    return slice(13, 13 + p.n_guide)


def sd_slice(p: Params) -> slice:
    return slice(13 + p.n_guide, 13 + 2 * p.n_guide)


def cur_slice(p: Params) -> slice:
    return slice(13 + 2 * p.n_guide, 13 + 2 * p.n_guide + p.n_mag)


def initial_state(p: Params) -> np.ndarray:
    """The spec's initial state in this module's layout (world velocity of the car origin)."""
    y = np.zeros(p.n_state)
    y[POS] = p.x0[:3]
    y[QUAT] = p.x0[3:7]
    y[OMEGA] = p.v0[:3]
    y[VEL] = quat_matrix(p.x0[3:7]) @ p.v0[3:6]
    y[s_slice(p)] = p.s0
    y[sd_slice(p)] = p.sd0
    y[cur_slice(p)] = p.i0
    return y


def from_joint_state(q: np.ndarray, p: Params) -> np.ndarray:
    """A state in the spec's joint convention -> this module's layout.

    ``q`` = [free-joint position (3), quaternion (4), guide travels (n_guide), angular
    velocity (3, car axes), origin velocity (3, car axes), guide rates (n_guide), currents
    (n_mag)]: the joint coordinates then the joint velocities in body order, as the spec's
    ``q0``/``v0`` (free joint velocity = [angular; linear], body axes), then the currents.
    """
    q = np.asarray(q, dtype=float)
    ng, nm = p.n_guide, p.n_mag
    if q.shape != (p.n_state,):
        raise ValueError(f"state of shape {q.shape}: expected ({p.n_state},)")
    y = np.empty(p.n_state)
    y[POS] = q[0:3]
    y[QUAT] = q[3:7]
    v = q[7 + ng :]
    y[OMEGA] = v[0:3]
    y[VEL] = quat_matrix(q[3:7]) @ v[3:6]
    y[s_slice(p)] = q[7 : 7 + ng]
    y[sd_slice(p)] = v[6 : 6 + ng]
    y[cur_slice(p)] = v[6 + ng : 6 + ng + nm]
    return y


def point_acceleration(t: float, y: np.ndarray, p: Params, point, on: bool | None = None):
    """World acceleration (3,) [m/s^2] of a point fixed on the car body at car coordinates
    ``point`` [m]: ``x'' + R (w' x r + w x (w x r))`` from :func:`rhs` at (t, y)."""
    dy = rhs(t, y, p, on)
    r = np.asarray(point, dtype=float)
    w = y[OMEGA]
    rel = np.cross(dy[OMEGA], r) + np.cross(w, np.cross(w, r))
    return dy[VEL] + quat_matrix(y[QUAT]) @ rel


def c_ref(t: float, p: Params) -> np.ndarray:
    """Reference gaps [m] of all magnets at time ``t`` [s] (held outside the knots)."""
    return np.array(
        [np.interp(t, ts, vs) for ts, vs in zip(p.ref_times, p.ref_values, strict=True)]
    )


def breakpoints(p: Params) -> list[float]:
    """Times in (0, t_end) where the right-hand side is non-smooth in time."""
    ts = {*p.on_time.tolist(), *p.off_time.tolist()}
    for r in p.ref_times:
        ts.update(r.tolist())
    return sorted(t for t in ts if 0.0 < t < p.t_end)


class Kinematics(NamedTuple):
    """Car-frame kinematics at one state."""

    rot: np.ndarray  # (3, 3) car -> world
    origin: np.ndarray  # (nb, 3) body origins in car coordinates [m]
    rate: np.ndarray  # (nb,) guide rates s' (0 for the car) [m/s]


def _kin(y: np.ndarray, p: Params) -> Kinematics:
    ng = p.n_guide
    s = np.concatenate(([0.0], y[13 : 13 + ng]))
    sd = np.concatenate(([0.0], y[13 + ng : 13 + 2 * ng]))
    origin = p.base + s[:, None] * p.axis
    return Kinematics(quat_matrix(y[QUAT]), origin, sd)


def _points(kin: Kinematics, w: np.ndarray, p: Params, body: np.ndarray, loc: np.ndarray):
    """Car-frame positions and velocities (relative to the car origin's motion) of points."""
    pos = kin.origin[body] + loc
    vel = _cross(w, pos) + kin.rate[body, None] * p.axis[body]
    return pos, vel


def track_coordinates(y, kin, w, p, body, loc, rail) -> tuple[np.ndarray, np.ndarray]:
    """Track coordinate s = t . (r - o_rail) [m] and its rate s' = t . r' [m/s] of body
    points on their rails (t the rail's x axis, world)."""
    pos, vel = _points(kin, w, p, body, loc)
    r_world = y[POS] + pos @ kin.rot.T
    v_world = y[VEL] + vel @ kin.rot.T
    tw = p.rail_tangent[rail]
    s = np.einsum("ij,ij->i", tw, r_world - p.rail_origin[rail])
    return s, np.einsum("ij,ij->i", tw, v_world)


def _gaps(y, kin, w, p, body, loc, rail):
    """Gap [m] and gap rate [m/s] of body points against their rails (with the rails'
    vertical profiles), and the car-axes normal of each rail (rows), for the state ``y``."""
    pos, vel = _points(kin, w, p, body, loc)
    nw = p.rail_normal[rail]  # (n, 3) world
    nb = nw @ kin.rot  # rows: R^T n
    gap = np.einsum("ij,ij->i", nw, p.rail_origin[rail] - y[POS]) - np.einsum("ij,ij->i", nb, pos)
    rate = -(nw @ y[VEL]) - np.einsum("ij,ij->i", nb, vel)
    if p.has_profiles and rail.size:
        s, sdot = track_coordinates(y, kin, w, p, body, loc, rail)
        for k in np.unique(rail).tolist():
            prof = p.rail_profile[k]
            if prof is None:
                continue
            on = rail == k
            z, dz = prof.eval(s[on])
            gap[on] += z
            rate[on] += dz * sdot[on]
    return gap, rate, nb, pos


def sensor_gaps(y: np.ndarray, p: Params) -> tuple[np.ndarray, np.ndarray]:
    """Sensor gaps [m] and gap rates [m/s] (n_mag,) for one state."""
    kin = _kin(y, p)
    g, r, _, _ = _gaps(y, kin, y[OMEGA], p, p.sens_body, p.sens_local, p.sens_rail)
    return g, r


def rhs_plain(t: float, y: np.ndarray, p: Params, on: bool | None = None) -> np.ndarray:
    """Time derivative of the state ``y`` at time ``t`` [s], written for reading (one block
    per force kind); :func:`rhs` computes the same faster.

    ``on`` forces the controllers' on/off state for the whole call (the piecewise solve
    passes the state of its interval); ``None`` decides from ``t``.
    """
    nm = p.n_mag
    ng = p.n_guide
    nb = ng + 1
    kin = _kin(y, p)
    rot = kin.rot
    w = y[OMEGA]
    cur = y[cur_slice(p)]

    # Point forces: lists of (body index, car-frame point, car-frame force).
    bodies, points, forces = [], [], []

    # Gravity at the centres of mass.
    d, _ = _points(kin, w, p, np.arange(nb), p.com_local)
    g_car = rot.T @ p.gravity
    bodies.append(np.arange(nb))
    points.append(d)
    forces.append(p.mass[:, None] * g_car)

    # Magnets: controller from the sensor gaps, segment forces along the rail normals.
    sg, sr, _, _ = _gaps(y, kin, w, p, p.sens_body, p.sens_local, p.sens_rail)
    if on is None:
        on_mask = (p.on_time <= t) & (t < p.off_time)
    else:
        on_mask = np.full(nm, bool(on))
    iref = np.clip(p.i_bias + p.k_p * (sg - c_ref(t, p)) + p.k_d * sr, -p.limit, p.limit)
    iref = np.where(on_mask, iref, 0.0)
    cur_rate = p.cutoff * (iref - cur)
    gseg, _, nseg, pseg = _gaps(y, kin, w, p, p.seg_body, p.seg_local, p.seg_rail)
    ii = np.repeat(cur, p.n_seg) + p.seg_ipm
    dd = gseg + p.seg_cpm
    fseg = p.seg_k * ii * ii / (dd * dd)
    bodies.append(p.seg_body)
    points.append(pseg)
    forces.append(fseg[:, None] * nseg)

    # Gap stops (landing skids, rail contact).
    gg, gr, ngs, pgs = _gaps(y, kin, w, p, p.gs_body, p.gs_local, p.gs_rail)
    land = gg > p.gs_land
    stuck = gg < p.gs_stuck
    with np.errstate(invalid="ignore"):
        f_land = np.maximum(p.gs_k * (gg - p.gs_land) + p.gs_d * gr, 0.0)
        f_stuck = np.maximum(p.gs_k * (p.gs_stuck - gg) - p.gs_d * gr, 0.0)
    fgs = np.where(land, f_land, 0.0) - np.where(stuck, f_stuck, 0.0)
    bodies.append(p.gs_body)
    points.append(pgs)
    forces.append(fgs[:, None] * ngs)

    # Springs between markers: -T u on i, +T u on j, both at i's point.
    if p.sp_k.size:
        pi, vi = _points(kin, w, p, p.sp_bi, p.sp_li)
        pj, vj = _points(kin, w, p, p.sp_bj, p.sp_lj)
        delta = pi - pj
        length = np.sqrt(np.einsum("ij,ij->i", delta, delta))
        u = delta / length[:, None]
        ldot = np.einsum("ij,ij->i", u, vi - vj)
        tension = p.sp_pre + p.sp_k * (length - p.sp_l0) + p.sp_d * ldot
        fs = -tension[:, None] * u
        bodies += [p.sp_bi, p.sp_bj]
        points += [pi, pi]
        forces += [fs, -fs]

    # End stops along marker j's z axis.
    if p.es_k.size:
        pi, vi = _points(kin, w, p, p.es_bi, p.es_li)
        pj, vj = _points(kin, w, p, p.es_bj, p.es_lj)
        ax = p.es_axis  # car axes (marker j is on the car or moves parallel to it)
        trav = np.einsum("ij,ij->i", ax, pi - pj)
        trate = np.einsum("ij,ij->i", ax, vi - vj)
        with np.errstate(invalid="ignore"):
            up = np.maximum(p.es_k * (trav - p.es_upper) + p.es_d * trate, 0.0)
            lo = np.maximum(p.es_k * (p.es_lower - trav) - p.es_d * trate, 0.0)
        fe = np.where(trav > p.es_upper, -up, 0.0) + np.where(trav < p.es_lower, lo, 0.0)
        fe = fe[:, None] * ax
        bodies += [p.es_bi, p.es_bj]
        points += [pi, pi]
        forces += [fe, -fe]

    bidx = np.concatenate(bodies)
    pts = np.concatenate(points)
    frc = np.concatenate(forces)
    f_tot = frc.sum(axis=0)
    m_tot = _cross(pts, frc).sum(axis=0)
    f_body = np.zeros((nb, 3))
    np.add.at(f_body, bidx, frc)

    # Kane's equations M z = f, z = [a (car axes), w', s''].
    m = p.mass
    a = p.axis[1:]
    mk = m[1:]
    dk = d[1:]
    b = _cross(w, _cross(w, d)) + 2.0 * _cross(w, kin.rate[:, None] * p.axis)  # (nb, 3)
    iw = np.einsum("kij,j->ki", p.inertia, w)  # I_j w
    n = 6 + ng
    mm = np.zeros((n, n))
    md = (m[:, None] * d).sum(axis=0)
    smd = _skew(md)
    mm[0:3, 0:3] = np.eye(3) * m.sum()
    mm[0:3, 3:6] = -smd
    mm[3:6, 0:3] = smd
    # sum_j (I_j - m_j [d_j]x^2) = sum_j I_j + m_j (|d|^2 E - d d^T)
    dd2 = np.einsum("ij,ij->i", d, d)
    mm[3:6, 3:6] = p.inertia.sum(axis=0) + np.eye(3) * (m * dd2).sum() - (m[:, None] * d).T @ d
    ma = mk[:, None] * a
    mda = mk[:, None] * _cross(dk, a)
    mm[0:3, 6:] = ma.T
    mm[3:6, 6:] = mda.T
    mm[6:, 0:3] = ma
    mm[6:, 3:6] = mda
    mm[6:, 6:] = np.diag(mk)
    mb = m[:, None] * b
    f = np.empty(n)
    f[0:3] = f_tot - mb.sum(axis=0)
    f[3:6] = m_tot - _cross(d, mb).sum(axis=0) - _cross(w, iw).sum(axis=0)
    f[6:] = np.einsum("ij,ij->i", a, f_body[1:] - mb[1:])
    z = np.linalg.solve(mm, f)

    return _state_rate(y, rot, z, cur_rate, ng)


def _state_rate(y: np.ndarray, rot: np.ndarray, z: np.ndarray, cur_rate, ng: int) -> np.ndarray:
    """ẏ from the solved accelerations ``z = [a (car axes), ω̇, s̈]``: the car's position and
    quaternion rates, velocities, the guides' rates and the current rates."""
    out = np.empty_like(y)
    out[POS] = y[VEL]
    out[VEL] = rot @ z[0:3]
    out[OMEGA] = z[3:6]
    qw, qx, qy, qz = y[QUAT]
    wx, wy, wz = y[OMEGA]
    out[3] = -0.5 * (qx * wx + qy * wy + qz * wz)
    out[4] = 0.5 * (qw * wx + qy * wz - qz * wy)
    out[5] = 0.5 * (qw * wy + qz * wx - qx * wz)
    out[6] = 0.5 * (qw * wz + qx * wy - qy * wx)
    out[13 : 13 + ng] = y[13 + ng : 13 + 2 * ng]
    out[13 + ng : 13 + 2 * ng] = z[6:]
    out[13 + 2 * ng :] = cur_rate
    return out


class _Layout(NamedTuple):
    """Every body point of :func:`rhs` in one array, with the slices of each kind, and the
    constant parts of Kane's matrix."""

    body: np.ndarray  # (n,) body index of each point
    fixed: np.ndarray  # (n, 3) car coordinates of the point at s = 0 (base + local)
    axis: np.ndarray  # (n, 3) guide axis of the point's body (0 on the car)
    applied: np.ndarray  # (n,) row whose position is the point of application
    incidence: np.ndarray  # (ng, n): 1 where point k is on magnet body j (forces per magnet)
    com: slice
    sens: slice
    seg: slice
    gs: slice
    gap: slice  # sensors, segments and gap stops (contiguous)
    sp_i: slice
    sp_j: slice
    es_i: slice
    es_j: slice
    gap_normal: np.ndarray  # (ng, 3) world rail normal of each gap point
    gap_offset: np.ndarray  # (ng,) n . o_rail of each gap point [m]
    gap_tangent: np.ndarray  # (ng, 3) world track direction of each gap point's rail
    gap_s_offset: np.ndarray  # (ng,) t . o_rail of each gap point [m]
    profiles: _ProfileTable | None  # the gap points' rail profiles (None: all rails flat)
    m0: np.ndarray  # (6 + ng, 6 + ng) Kane's matrix without the blocks that depend on s
    inertia_sum: np.ndarray  # (3, 3)
    eye3: np.ndarray
    ref: tuple[np.ndarray, np.ndarray] | None  # the common reference of all magnets


def _layout(p: Params) -> _Layout:
    cached = getattr(p, "_layout_cache", None)
    if cached is not None:
        return cached
    ng = p.n_guide
    nb = ng + 1
    parts = [
        ("com", np.arange(nb), p.com_local),
        ("sens", p.sens_body, p.sens_local),
        ("seg", p.seg_body, p.seg_local),
        ("gs", p.gs_body, p.gs_local),
        ("sp_i", p.sp_bi, p.sp_li),
        ("sp_j", p.sp_bj, p.sp_lj),
        ("es_i", p.es_bi, p.es_li),
        ("es_j", p.es_bj, p.es_lj),
    ]
    slices, start = {}, 0
    for name, b, _ in parts:
        slices[name] = slice(start, start + len(b))
        start += len(b)
    body = np.concatenate([b for _, b, _ in parts]).astype(int)
    local = np.concatenate([loc.reshape(-1, 3) for _, _, loc in parts])
    applied = np.arange(body.size)
    applied[slices["sp_j"]] = applied[slices["sp_i"]]
    applied[slices["es_j"]] = applied[slices["es_i"]]
    incidence = np.zeros((nb, body.size))
    incidence[body, np.arange(body.size)] = 1.0
    rail = np.concatenate((p.sens_rail, p.seg_rail, p.gs_rail))
    normal = p.rail_normal[rail]
    tangent = p.rail_tangent[rail]
    # Constant blocks: total mass, the guide columns m_k a_k and m_k (d_k x a_k) -- d_k x a_k
    # does not depend on s_k because d_k = base_k + com_k + s_k a_k and a_k x a_k = 0.
    a = p.axis[1:]
    mk = p.mass[1:]
    dk0 = p.base[1:] + p.com_local[1:]
    m0 = np.zeros((6 + ng, 6 + ng))
    m0[0:3, 0:3] = np.eye(3) * p.mass.sum()
    m0[6:, 0:3] = mk[:, None] * a
    m0[6:, 3:6] = mk[:, None] * np.cross(dk0, a)
    m0[0:3, 6:] = m0[6:, 0:3].T
    m0[3:6, 6:] = m0[6:, 3:6].T
    m0[6:, 6:] = np.diag(mk)
    same = all(
        np.array_equal(t, p.ref_times[0]) and np.array_equal(v, p.ref_values[0])
        for t, v in zip(p.ref_times, p.ref_values, strict=True)
    )
    lay = _Layout(
        body=body,
        fixed=p.base[body] + local,
        axis=p.axis[body],
        applied=applied,
        incidence=incidence[1:],
        gap=slice(slices["sens"].start, slices["gs"].stop),
        gap_normal=normal,
        gap_offset=np.einsum("ij,ij->i", normal, p.rail_origin[rail]),
        gap_tangent=tangent,
        gap_s_offset=np.einsum("ij,ij->i", tangent, p.rail_origin[rail]),
        profiles=_profile_table(p.rail_profile, rail) if p.has_profiles else None,
        m0=m0,
        inertia_sum=p.inertia.sum(axis=0),
        eye3=np.eye(3),
        ref=(p.ref_times[0], p.ref_values[0]) if same else None,
        **slices,
    )
    object.__setattr__(p, "_layout_cache", lay)
    return lay


def _antisym(c: np.ndarray) -> np.ndarray:
    """Sum of row-wise cross products from ``c = P^T F`` (3, 3): sum_k p_k x f_k."""
    return np.array([c[1, 2] - c[2, 1], c[2, 0] - c[0, 2], c[0, 1] - c[1, 0]])


def rhs(t: float, y: np.ndarray, p: Params, on: bool | None = None) -> np.ndarray:
    """Time derivative of the state ``y`` at time ``t`` [s]: the equations of
    :func:`rhs_plain` with all body points in one array and the constant parts of Kane's
    matrix precomputed (a few times faster; the two agree to rounding).

    ``on`` forces the controllers' on/off state for the whole call (the piecewise solve
    passes the state of its interval); ``None`` decides from ``t``.
    """
    lay = _layout(p)
    nm = p.n_mag
    ng = p.n_guide
    qw, qx, qy, qz = y[3:7].tolist()
    sc = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    w_, x_, y_, z_ = qw * sc, qx * sc, qy * sc, qz * sc
    rot = np.array(
        [
            [1 - 2 * (y_ * y_ + z_ * z_), 2 * (x_ * y_ - w_ * z_), 2 * (x_ * z_ + w_ * y_)],
            [2 * (x_ * y_ + w_ * z_), 1 - 2 * (x_ * x_ + z_ * z_), 2 * (y_ * z_ - w_ * x_)],
            [2 * (x_ * z_ - w_ * y_), 2 * (y_ * z_ + w_ * x_), 1 - 2 * (x_ * x_ + y_ * y_)],
        ]
    )
    wx, wy, wz = y[10:13].tolist()
    # Row-vector form of the cross product: (w x p) for rows p is p @ wt.
    wt = np.array([[0.0, wz, -wy], [-wz, 0.0, wx], [wy, -wx, 0.0]])
    s_ext = np.zeros(ng + 1)
    s_ext[1:] = y[13 : 13 + ng]
    sd_ext = np.zeros(ng + 1)
    sd_ext[1:] = y[13 + ng : 13 + 2 * ng]
    cur = y[13 + 2 * ng : 13 + 2 * ng + nm]

    pos = lay.fixed + s_ext[lay.body, None] * lay.axis  # car coordinates [m]
    rel_v = sd_ext[lay.body, None] * lay.axis  # guide velocity of each point, car axes
    vel = pos @ wt + rel_v  # velocity relative to the car origin's motion, car axes

    # Gaps of sensors, segments and gap stops: c = n.(o - x) - (R^T n).P.
    g = lay.gap
    nrow = lay.gap_normal @ rot  # rows R^T n
    gap = lay.gap_offset - lay.gap_normal @ y[0:3] - np.einsum("ij,ij->i", nrow, pos[g])
    rate = -(lay.gap_normal @ y[7:10]) - np.einsum("ij,ij->i", nrow, vel[g])
    if lay.profiles is not None:
        # Rail profiles at the track coordinate s = t.(x - o) + (R^T t).P, rate t.(x' + R V).
        trow = lay.gap_tangent @ rot
        track = lay.gap_tangent @ y[0:3] - lay.gap_s_offset + np.einsum("ij,ij->i", trow, pos[g])
        track_rate = lay.gap_tangent @ y[7:10] + np.einsum("ij,ij->i", trow, vel[g])
        z, dz = _profile_eval(lay.profiles, track)
        gap = gap + z
        rate = rate + dz * track_rate
    nseg = nm * p.n_seg
    e_seg = nm + nseg
    sg, sr = gap[:nm], rate[:nm]
    gg, gr = gap[e_seg:], rate[e_seg:]

    frc = np.zeros_like(pos)
    frc[lay.com] = p.mass[:, None] * (p.gravity @ rot)
    # Controller and driver.
    if on is None:
        on_mask = (p.on_time <= t) & (t < p.off_time)
        active = bool(on_mask.any())
    else:
        on_mask = None
        active = bool(on)
    if active:
        if lay.ref is not None:
            ref = float(np.interp(t, *lay.ref))
        else:
            ref = c_ref(t, p)
        iref = np.clip(p.i_bias + p.k_p * (sg - ref) + p.k_d * sr, -p.limit, p.limit)
        if on_mask is not None:
            iref = np.where(on_mask, iref, 0.0)
    else:
        iref = 0.0
    cur_rate = p.cutoff * (iref - cur)
    # Magnet segments.
    ii = np.repeat(cur, p.n_seg) + p.seg_ipm
    dd = gap[nm:e_seg] + p.seg_cpm
    frc[lay.seg] = (p.seg_k * ii * ii / (dd * dd))[:, None] * nrow[nm:e_seg]
    # Gap stops.
    land = gg > p.gs_land
    stuck = gg < p.gs_stuck
    if land.any() or stuck.any():
        fgs = np.where(
            land, np.maximum(p.gs_k * (gg - p.gs_land) + p.gs_d * gr, 0.0), 0.0
        ) - np.where(stuck, np.maximum(p.gs_k * (p.gs_stuck - gg) - p.gs_d * gr, 0.0), 0.0)
        frc[lay.gs] = fgs[:, None] * nrow[e_seg:]
    # Springs: -T u on i, +T u on j (applied at i's point, see lay.applied).
    delta = pos[lay.sp_i] - pos[lay.sp_j]
    length = np.sqrt(np.einsum("ij,ij->i", delta, delta))
    u = delta / length[:, None]
    ldot = np.einsum("ij,ij->i", u, vel[lay.sp_i] - vel[lay.sp_j])
    fs = -(p.sp_pre + p.sp_k * (length - p.sp_l0) + p.sp_d * ldot)[:, None] * u
    frc[lay.sp_i] = fs
    frc[lay.sp_j] = -fs
    # End stops along marker j's z.
    ax = p.es_axis
    trav = np.einsum("ij,ij->i", ax, pos[lay.es_i] - pos[lay.es_j])
    up = trav > p.es_upper
    lo = trav < p.es_lower
    if up.any() or lo.any():
        trate = np.einsum("ij,ij->i", ax, vel[lay.es_i] - vel[lay.es_j])
        fe = np.where(
            up, -np.maximum(p.es_k * (trav - p.es_upper) + p.es_d * trate, 0.0), 0.0
        ) + np.where(lo, np.maximum(p.es_k * (p.es_lower - trav) - p.es_d * trate, 0.0), 0.0)
        fe = fe[:, None] * ax
        frc[lay.es_i] = fe
        frc[lay.es_j] = -fe

    f_tot = frc.sum(axis=0)
    m_tot = _antisym(pos[lay.applied].T @ frc)  # moments about the car origin
    f_mag = lay.incidence @ frc  # total force on each magnet body

    # Kane's equations M z = f, z = [a (car axes), w', s''] (see the module docstring).
    m = p.mass
    d = pos[lay.com]
    mmd = m[:, None] * d
    md = mmd.sum(axis=0)
    mm = lay.m0.copy()
    smd = np.array([[0.0, -md[2], md[1]], [md[2], 0.0, -md[0]], [-md[1], md[0], 0.0]])
    mm[0:3, 3:6] = -smd
    mm[3:6, 0:3] = smd
    mm[3:6, 3:6] = lay.inertia_sum + lay.eye3 * np.vdot(mmd, d) - mmd.T @ d
    mb = m[:, None] * ((d @ wt + 2.0 * rel_v[lay.com]) @ wt)  # m (w x (w x d) + 2 w x s' a)
    siw = lay.inertia_sum @ y[10:13]  # sum_j I_j w
    f = np.empty(6 + ng)
    f[0:3] = f_tot - mb.sum(axis=0)
    f[3] = m_tot[0] - (wy * siw[2] - wz * siw[1])
    f[4] = m_tot[1] - (wz * siw[0] - wx * siw[2])
    f[5] = m_tot[2] - (wx * siw[1] - wy * siw[0])
    f[3:6] -= _antisym(d.T @ mb)
    f[6:] = np.einsum("ij,ij->i", p.axis[1:], f_mag - mb[1:])
    z = np.linalg.solve(mm, f)

    return _state_rate(y, rot, z, cur_rate, ng)


class Solution(NamedTuple):
    """Result of :func:`solve`: samples ``t`` (n,) [s], sensor ``gap`` (n, n_mag) [m],
    ``current`` (n, n_mag) [A], full states ``y`` (n, n_state) and the rhs call count."""

    t: np.ndarray
    gap: np.ndarray
    current: np.ndarray
    y: np.ndarray
    nfev: int


def output_times(p: Params, output_rate: float = 100.0) -> np.ndarray:
    """Sample times [s]: multiples of 1/output_rate [Hz] from 0 to t_end inclusive."""
    return np.arange(int(round(p.t_end * output_rate)) + 1) / output_rate


def solve(
    p: Params,
    method: str = "DOP853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    t_eval: np.ndarray | None = None,
    deadline: float | None = None,
    y0: np.ndarray | None = None,
) -> Solution:
    """Integrates 0..t_end [s] from ``y0`` (default :func:`initial_state`) with
    ``scipy.integrate.solve_ivp``, restarting at each breakpoint with the controllers' on/off
    state of that interval (the same convention as maglev: a step's mode is that of its
    midpoint).  Raises ``RuntimeError`` if the solver fails, ``TimeoutError`` past
    ``deadline`` (``time.perf_counter()`` seconds), :class:`OffProfile` if a point leaves a
    rail profile."""
    fun = rhs
    if deadline is not None:

        def fun(t, y, p, on):
            if time.perf_counter() > deadline:
                raise TimeoutError("time budget of the solve exceeded")
            return rhs(t, y, p, on)

    t_eval = output_times(p) if t_eval is None else np.asarray(t_eval, dtype=float)
    y = initial_state(p) if y0 is None else np.array(y0, dtype=float)
    edges = [0.0, *breakpoints(p), p.t_end]
    ys = np.full((t_eval.size, p.n_state), np.nan)
    nfev = 0
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
        last = k == len(edges) - 2
        sel = (t_eval >= a) & ((t_eval <= b) if last else (t_eval < b))
        tm = 0.5 * (a + b)
        on = bool(np.all((p.on_time <= tm) & (tm < p.off_time)))
        if on != bool(np.any((p.on_time <= tm) & (tm < p.off_time))):
            raise ValueError("controllers switching at different times are not supported")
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
        y[QUAT] /= np.linalg.norm(y[QUAT])
    gap = np.full((t_eval.size, p.n_mag), np.nan)  # (NaN past t_end)
    for k, yk in enumerate(ys):
        if np.all(np.isfinite(yk)):
            gap[k] = sensor_gaps(yk, p)[0]
    return Solution(t_eval, gap, ys[:, cur_slice(p)].copy(), ys, nfev)


def invariants(y: np.ndarray, p: Params) -> tuple[float, np.ndarray, np.ndarray]:
    """Mechanical energy [J] (kinetic + gravity + spring potential; no stop, magnet or damper
    terms), linear momentum [N s] and angular momentum about the world origin [N m s] (world
    axes) of the bodies at state ``y`` -- for conservation checks of the equations."""
    kin = _kin(y, p)
    rot = kin.rot
    w = y[OMEGA]
    nb = p.n_guide + 1
    d, rel = _points(kin, w, p, np.arange(nb), p.com_local)
    r_world = y[POS] + d @ rot.T
    v_world = y[VEL] + rel @ rot.T
    energy = 0.0
    lin = np.zeros(3)
    ang = np.zeros(3)
    for j in range(nb):
        m = p.mass[j]
        energy += 0.5 * m * v_world[j] @ v_world[j] + 0.5 * w @ p.inertia[j] @ w
        energy -= m * p.gravity @ r_world[j]
        lin += m * v_world[j]
        ang += np.cross(r_world[j], m * v_world[j]) + rot @ p.inertia[j] @ w
    pi, _ = _points(kin, w, p, p.sp_bi, p.sp_li)
    pj, _ = _points(kin, w, p, p.sp_bj, p.sp_lj)
    length = np.linalg.norm(pi - pj, axis=1)
    energy += float(np.sum(p.sp_pre * (length - p.sp_l0) + 0.5 * p.sp_k * (length - p.sp_l0) ** 2))
    return float(energy), lin, ang
