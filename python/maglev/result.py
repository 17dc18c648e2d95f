"""The output of one simulation run: named NumPy channels, events, and exports.

A :class:`Result` is built from the plain dict that the Rust binding returns
(:meth:`Result.from_raw`). All quantities are SI (m, s, N, A, rad); mm appear only in
:meth:`Result.summary` and in plots. Arrays are read-only NumPy float64 arrays.

Channels (n = number of output samples, m = magnets, b = bodies, s = stops):

=====================  ==========  =========  =========================================
attribute              shape       unit       meaning
=====================  ==========  =========  =========================================
``t``                  (n,)        s          output times
``gap``                (n, m)      m          sensor gap of each magnet (> 0 when clear)
``gap_rate``           (n, m)      m/s        time derivative of the sensor gap
``current``            (n, m)      A          coil current
``current_ref``        (n, m)      A or V     controller command (V for a voltage command)
``voltage``            (n, m)      V          voltage across the coil (0: ideal driver)
``force``              (n, m)      N          total magnet force (attraction > 0)
``guidance_force``     (n, m)      N          total lateral force along the rail's lateral axis
``lateral``            (n, m)      m          sensor lateral offset from the rail centre line (*)
``rail_deflection``    (n, m)      m          downward span deflection under each sensor (0: rigid)
``position``           (n, 3)      m          main body (body 0) origin, world frame
``quaternion``         (n, 4)      –          main body attitude [w, x, y, z], body→world
``velocity``           (n, 3)      m/s        main body origin velocity, world frame
``angular_velocity``   (n, 3)      rad/s      main body angular velocity, world frame
``acceleration``       (n, 3)      m/s²       main body origin acceleration, world frame
``euler``              (n, 3)      rad        main body [roll, pitch, yaw], ZYX convention
``stop_force``         (n, s)      N          force of each unilateral stop
=====================  ==========  =========  =========================================

(*) computed for magnets whose law has guidance or whose coil is voltage-driven, and on
track rails; 0 otherwise.

``bodies`` maps each body name to a dict with the per-body arrays ``position``,
``quaternion``, ``velocity``, ``angular_velocity``, ``acceleration`` and ``euler`` (same
shapes and units as above).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    import matplotlib.figure
    import pandas
    import xarray

__all__ = ["Event", "Result", "RunStatus", "quaternion_to_euler"]

#: Units of every channel, by name (also used for xarray/pandas metadata).
UNITS: dict[str, str] = {
    "t": "s",
    "gap": "m",
    "gap_rate": "m/s",
    "current": "A",
    "current_ref": "A",
    "voltage": "V",
    "force": "N",
    "guidance_force": "N",
    "lateral": "m",
    "rail_deflection": "m",
    "position": "m",
    "quaternion": "1",
    "velocity": "m/s",
    "angular_velocity": "rad/s",
    "acceleration": "m/s^2",
    "angular_acceleration": "rad/s^2",
    "euler": "rad",
    "stop_force": "N",
}

_DESCRIPTIONS: dict[str, str] = {
    "gap": "sensor air gap of each magnet (positive when the pole is clear of the rail)",
    "gap_rate": "time derivative of the sensor air gap",
    "current": "coil current",
    "current_ref": "controller command (current [A], or voltage [V] for state feedback)",
    "voltage": "voltage applied to the coil (0 with an ideal current driver)",
    "force": "total magnet force (attraction positive)",
    "guidance_force": "total lateral (guidance) force along the rail's lateral axis",
    "lateral": "sensor lateral offset from the rail's centre line (left positive)",
    "rail_deflection": "downward deflection of the flexible spans under each sensor",
    "position": "body frame origin, world frame",
    "quaternion": "attitude quaternion [w, x, y, z], body to world",
    "velocity": "velocity of the body frame origin, world frame",
    "angular_velocity": "angular velocity, world frame",
    "acceleration": "acceleration of the body frame origin, world frame",
    "angular_acceleration": "angular acceleration of the body, world frame",
    "euler": "roll, pitch, yaw (ZYX: R = Rz(yaw) Ry(pitch) Rx(roll))",
    "stop_force": "force of each unilateral stop",
}

#: The per-magnet channels, (n, m) each.
MAGNET_CHANNELS = (
    "gap",
    "gap_rate",
    "current",
    "current_ref",
    "voltage",
    "force",
    "guidance_force",
    "lateral",
    "rail_deflection",
)
#: Every array channel of a Result (the per-body ones aside).
ARRAY_CHANNELS = ("t", *MAGNET_CHANNELS, "stop_force", "state", "element_force", "element_moment")
#: Channels a raw dict may lack (older cores, hand-made dicts): zeros then.
_OPTIONAL_MAGNET_CHANNELS = ("voltage", "guidance_force", "lateral", "rail_deflection")
_BODY_CHANNELS = {
    "position": "body_position",
    "quaternion": "body_quaternion",
    "velocity": "body_velocity",
    "angular_velocity": "body_angular_velocity",
    "acceleration": "body_acceleration",
}
_BODY_WIDTH = {
    "position": 3,
    "quaternion": 4,
    "velocity": 3,
    "angular_velocity": 3,
    "acceleration": 3,
}
_AXES = ("x", "y", "z")
_QUAT = ("w", "x", "y", "z")
_ANGLES = ("roll", "pitch", "yaw")


@dataclass(frozen=True)
class Event:
    """Something that happened during a run (touchdown, instability, control switched on …).

    Attributes
    ----------
    time : float
        When it happened [s].
    kind : str
        What happened, as named by the core (e.g. ``"contact"``, ``"unstable"``).
    element : str
        Name of the element concerned (magnet, stop, body), possibly empty.
    """

    time: float
    kind: str
    element: str

    def __str__(self) -> str:
        where = f" ({self.element})" if self.element else ""
        return f"t = {self.time:.4f} s: {self.kind}{where}"


@dataclass(frozen=True)
class RunStatus:
    """How a run ended: it reached its end time, or a terminal event stopped it early.

    Attributes
    ----------
    kind : str
        ``"completed"``, or what stopped the run: ``"collision"`` (a pole face reached the
        rail), ``"unstable"`` (a non-finite state, a state past a divergence bound, or a
        collapsed step), ``"step_limit"`` (``max_steps`` reached), ``"end_of_guideway"``
        or ``"interrupted"`` (Ctrl-C).
    time : float
        When the run ended [s] (``t_end`` when completed).
    element : str
        The element concerned (magnet, stop, body, ``integrator``, ``caller``), or empty.
    message : str
        What happened, in a sentence (empty when completed).
    """

    kind: str
    time: float
    element: str = ""
    message: str = ""

    @property
    def completed(self) -> bool:
        """Whether the run reached its end time."""
        return self.kind == "completed"

    def __str__(self) -> str:
        if self.completed:
            return f"completed at t = {self.time:.6g} s"
        where = f" ({self.element})" if self.element else ""
        text = f"STOPPED EARLY at t = {self.time:.6g} s: {self.kind}{where}"
        return f"{text}: {self.message}" if self.message else text


def quaternion_to_matrix(quaternion: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions [w, x, y, z] (..., 4) (normalised first):
    body → world for a body's attitude."""
    q = np.asarray(quaternion, dtype=float)
    if q.shape[-1:] != (4,):
        raise ValueError(f"quaternion must have shape (..., 4), got {q.shape}")
    w, x, y, z = np.moveaxis(q / np.linalg.norm(q, axis=-1, keepdims=True), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def quaternion_to_euler(quaternion: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [rad] of unit quaternions [w, x, y, z] (body→world), ZYX convention.

    The rotation is R = Rz(yaw) · Ry(pitch) · Rx(roll): yaw about world z, then pitch about
    the new y, then roll about the newest x. Roll and yaw lie in (−π, π], pitch in [−π/2, π/2].
    Quaternions are normalised first; at pitch = ±π/2 (gimbal lock) roll and yaw are not
    unique and the split returned is the one atan2 gives.

    Parameters
    ----------
    quaternion : array_like, shape (..., 4)
        [w, x, y, z] components (any non-zero norm).

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        [roll, pitch, yaw] [rad].
    """
    q = np.asarray(quaternion, dtype=float)
    if q.shape[-1:] != (4,):
        raise ValueError(f"quaternion must have shape (..., 4), got {q.shape}")
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = q / norm
    w, x, y, z = np.moveaxis(q, -1, 0)
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _array(raw: Mapping[str, Any], key: str, shape: tuple[int | None, ...]) -> np.ndarray:
    """raw[key] as a read-only float64 array of the given shape (None = any length)."""
    if key not in raw:
        raise ValueError(f"raw result is missing {key!r}")
    try:
        a = np.array(raw[key], dtype=float)  # a copy: the Result owns its data
    except (TypeError, ValueError) as exc:
        raise ValueError(f"raw[{key!r}] is not a numeric array") from exc
    if a.ndim != len(shape) or any(
        s is not None and s != d for s, d in zip(shape, a.shape, strict=True)
    ):
        want = "(" + ", ".join("?" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"raw[{key!r}] has shape {a.shape}, expected {want}")
    return _readonly(a)


class Result:
    """Output of one simulation run. Build it with :meth:`from_raw`.

    Attributes
    ----------
    t : numpy.ndarray (n,)
        Output times [s].
    gap, gap_rate, current, current_ref, voltage, force, guidance_force, lateral : ndarray (n, m)
        Per magnet, in the order of ``magnet_names``: sensor gap [m], gap rate [m/s], coil
        current [A], controller command [A, or V for a voltage command], coil voltage [V]
        (0 with an ideal current driver), total lift force [N], total guidance force [N]
        and the sensor's lateral offset from the rail [m].
    rail_deflection : numpy.ndarray (n, m)
        Downward deflection of the flexible spans under each magnet's sensor [m] (0 on a
        rigid guideway).
    position, velocity, angular_velocity, acceleration : numpy.ndarray (n, 3)
        Main body (body 0): origin position [m], origin velocity [m/s], angular velocity
        [rad/s], origin acceleration [m/s²], all in the world frame.
    quaternion : numpy.ndarray (n, 4)
        Main body attitude [w, x, y, z], body→world (dimensionless).
    euler : numpy.ndarray (n, 3)
        Main body [roll, pitch, yaw] [rad], ZYX convention (see :func:`quaternion_to_euler`).
    bodies : dict[str, dict[str, numpy.ndarray]]
        Per body name: ``position``, ``quaternion``, ``velocity``, ``angular_velocity``,
        ``acceleration``, ``euler`` (shapes and units as for the main body).
    stop_force : numpy.ndarray (n, s)
        Force of each unilateral stop [N], in the order of ``stop_names``.
    state : numpy.ndarray (n, n_state)
        The raw state vector ``[q | v | x]`` at each sample (SI units), entries named by
        ``state_names``; empty (n, 0) if the run did not return it.
    element_force, element_moment : numpy.ndarray (n, e, 3)
        World force [N] and moment [N·m] of each force element on its marker ``i``, in the
        order of ``element_names``.
    events : list[Event]
        What happened during the run, in time order.
    status : RunStatus
        Whether the run completed, or what stopped it, when and why.
    diagnostics : dict
        What the core measured during the run (per magnet, in ``magnet_names`` order:
        ``control_on_time``, ``saturated_time``, ``longest_saturation``, ``landed_time`` [s],
        ``never_lifted`` (bool); per stop, in ``stop_names`` order: ``max_penetration``,
        ``stop_travel`` [m], ``contact_changes``; ``events_dropped``; ``fastest_rate``
        [1/s], the largest stable linear mode at the start (NaN if not estimated) and
        ``fastest_rate_time`` [s]). Empty if the raw result had none.
    warnings : list[str]
        The warnings issued for this run (see :mod:`maglev.warnings`).
    model_spec : str or None
        The JSON description of the model the run came from (set by :func:`maglev.simulate`;
        ``maglev.Model.from_json(model_spec)`` rebuilds it), or None.
    n_steps, n_rejected : int
        Accepted and rejected integrator steps.
    wall_time : float
        Wall-clock time of the run [s].
    magnet_names, body_names, stop_names, element_names, state_names : list[str]
        Names along the magnet, body, stop, element and state axes.
    meta : dict
        The run's parameters (scenario inputs, controller gains, reference …); with force
        tables, ``force_tables`` maps each magnet using one to the table's provenance.
    """

    t: np.ndarray
    gap: np.ndarray
    gap_rate: np.ndarray
    current: np.ndarray
    current_ref: np.ndarray
    voltage: np.ndarray
    force: np.ndarray
    guidance_force: np.ndarray
    lateral: np.ndarray
    rail_deflection: np.ndarray
    stop_force: np.ndarray
    bodies: dict[str, dict[str, np.ndarray]]
    events: list[Event]
    status: RunStatus
    diagnostics: dict[str, Any]
    warnings: list[str]
    n_steps: int
    n_rejected: int
    wall_time: float
    magnet_names: list[str]
    body_names: list[str]
    stop_names: list[str]
    meta: dict[str, Any]

    @property
    def lateral_gap(self) -> np.ndarray:
        """The sensor's lateral offset from the rail's centre line [m] (n, m): ``lateral``
        under the name the vehicle studies use."""
        return self.lateral

    @property
    def lateral_force(self) -> np.ndarray:
        """Total guidance force along the rail's lateral axis [N] (n, m):
        ``guidance_force`` under the name the vehicle studies use."""
        return self.guidance_force

    def __init__(self) -> None:  # use from_raw
        raise TypeError("build a Result with Result.from_raw(raw, magnet_names, body_names, meta)")

    @classmethod
    def from_raw(
        cls,
        raw: Mapping[str, Any],
        magnet_names: Sequence[str],
        body_names: Sequence[str],
        meta: Mapping[str, Any] | None = None,
        *,
        stop_names: Sequence[str] | None = None,
        element_names: Sequence[str] | None = None,
        state_names: Sequence[str] | None = None,
    ) -> Result:
        """Build a Result from the dict returned by the Rust binding.

        Parameters
        ----------
        raw : mapping
            Keys ``t`` (n,) [s]; ``gap``, ``gap_rate``, ``current``, ``current_ref``, ``force``
            (n, m) [m, m/s, A, A, N]; ``body_position``, ``body_velocity``,
            ``body_angular_velocity``, ``body_acceleration`` (n, b, 3) [m, m/s, rad/s, m/s²];
            ``body_quaternion`` (n, b, 4); ``stop_force`` (n, s) [N]; ``events`` (list of
            (time [s], kind, element) tuples); ``n_steps``, ``n_rejected`` (int);
            ``wall_time`` [s]. The arrays are copied.
        magnet_names : sequence of str
            Names of the m magnets, in column order (unique).
        body_names : sequence of str
            Names of the b bodies; the first is the main body (unique, at least one).
        meta : mapping, optional
            The run's parameters, kept as ``meta`` (copied into a new dict). Default: empty.
        stop_names : sequence of str, optional
            Names of the s stops; default ``stop0``, ``stop1``, …
        element_names, state_names : sequence of str, optional
            Names of the force elements (``element_force``/``element_moment``, optional keys
            of shape (n, e, 3)) and of the state entries (``state``, optional, (n, n_state)).

        Raises
        ------
        ValueError
            If a key is missing, an array has the wrong shape, or names are not unique.
        """
        self = object.__new__(cls)
        magnet_names = [str(x) for x in magnet_names]
        body_names = [str(x) for x in body_names]
        if not body_names:
            raise ValueError("body_names must name at least one body (the main body first)")
        for what, names in (("magnet_names", magnet_names), ("body_names", body_names)):
            if len(set(names)) != len(names):
                raise ValueError(f"{what} must be unique, got {names}")
        m, b = len(magnet_names), len(body_names)

        t = _array(raw, "t", (None,))
        n = t.shape[0]
        if n and not np.all(np.isfinite(t)):
            raise ValueError("raw['t'] must be finite")
        if n > 1 and np.any(np.diff(t) < 0.0):
            raise ValueError("raw['t'] must be non-decreasing")
        self.t = t
        for key in MAGNET_CHANNELS:
            if key in _OPTIONAL_MAGNET_CHANNELS and key not in raw:
                setattr(self, key, _readonly(np.zeros((n, m))))
            else:
                setattr(self, key, _array(raw, key, (n, m)))

        per_body = {
            key: _array(raw, rk, (n, b, _BODY_WIDTH[key])) for key, rk in _BODY_CHANNELS.items()
        }
        per_body["euler"] = _readonly(quaternion_to_euler(per_body["quaternion"]))
        if "body_angular_acceleration" in raw:
            per_body["angular_acceleration"] = _array(raw, "body_angular_acceleration", (n, b, 3))
        self.bodies = {
            name: {key: _readonly(arr[:, j, :]) for key, arr in per_body.items()}
            for j, name in enumerate(body_names)
        }
        self._per_body = per_body

        self.stop_force = _array(raw, "stop_force", (n, None))
        s = self.stop_force.shape[1]
        if stop_names is None:
            stop_names = [f"stop{k}" for k in range(s)]
        stop_names = [str(x) for x in stop_names]
        if len(stop_names) != s:
            raise ValueError(f"stop_names has {len(stop_names)} names for {s} stop_force columns")

        def optional(key: str, width: tuple[int, ...]) -> np.ndarray:
            if key in raw:
                return _array(raw, key, (n, *((None,) * len(width))))
            return _readonly(np.zeros((n, *width)))

        self.state = optional("state", (0,))
        self.state_names = [str(x) for x in (state_names or [])]
        if state_names is not None and len(self.state_names) != self.state.shape[1]:
            raise ValueError(
                f"state_names has {len(self.state_names)} names for {self.state.shape[1]} "
                "state columns"
            )
        self.element_force = optional("element_force", (0, 3))
        self.element_moment = optional("element_moment", (0, 3))
        e = self.element_force.shape[1]
        self.element_names = (
            [str(x) for x in element_names]
            if element_names is not None
            else [f"element{k}" for k in range(e)]
        )
        if len(self.element_names) != e:
            raise ValueError(f"element_names has {len(self.element_names)} names for {e} elements")

        events = []
        for k, ev in enumerate(raw.get("events", [])):
            try:
                time, kind, element = ev
                events.append(Event(float(time), str(kind), str(element)))
            except (TypeError, ValueError) as exc:
                raise ValueError(
                    f"raw['events'][{k}] must be (time, kind, element), got {ev!r}"
                ) from exc
        events.sort(key=lambda e: e.time)
        self.events = events
        status = raw.get("status")
        if status is None:
            self.status = RunStatus("completed", float(t[-1]) if n else 0.0)
        else:
            try:
                kind, time, element, message = status
                self.status = RunStatus(str(kind), float(time), str(element), str(message))
            except (TypeError, ValueError) as exc:
                raise ValueError(
                    f"raw['status'] must be (kind, time, element, message), got {status!r}"
                ) from exc
        self.diagnostics = {
            key: (_readonly(np.array(v)) if isinstance(v, np.ndarray | list | tuple) else v)
            for key, v in dict(raw.get("diagnostics") or {}).items()
        }
        self.warnings = [str(w) for w in raw.get("warnings", [])]
        self.model_spec = None

        for key in ("n_steps", "n_rejected", "wall_time"):
            if key not in raw:
                raise ValueError(f"raw result is missing {key!r}")
        self.n_steps = int(raw["n_steps"])
        self.n_rejected = int(raw["n_rejected"])
        self.wall_time = float(raw["wall_time"])
        self.magnet_names = magnet_names
        self.body_names = body_names
        self.stop_names = stop_names
        self.meta = dict(meta or {})
        return self

    def point_acceleration(self, body: str, point) -> np.ndarray:
        """Acceleration (n, 3) [m/s², world] of a point fixed on ``body`` at body coordinates
        ``point`` [m]: ``a_o + α × r + ω × (ω × r)`` with ``r = R point`` (needs the run's
        angular accelerations)."""
        channels = self.bodies[body]
        if "angular_acceleration" not in channels:
            raise ValueError("this result has no angular accelerations")
        p = np.asarray(point, dtype=float)
        q = channels["quaternion"]
        w, v = q[:, :1], q[:, 1:]
        # r = R p for unit quaternions [w, v]: p + 2 w (v × p) + 2 v × (v × p).
        vp = np.cross(v, p)
        r = p + 2.0 * w * vp + 2.0 * np.cross(v, vp)
        omega = channels["angular_velocity"]
        alpha = channels["angular_acceleration"]
        return channels["acceleration"] + np.cross(alpha, r) + np.cross(omega, np.cross(omega, r))

    # ---- main-body views --------------------------------------------------------------------
    @property
    def position(self) -> np.ndarray:
        """Main body origin position (n, 3) [m], world frame."""
        return self.bodies[self.body_names[0]]["position"]

    @property
    def quaternion(self) -> np.ndarray:
        """Main body attitude (n, 4) [w, x, y, z], body→world."""
        return self.bodies[self.body_names[0]]["quaternion"]

    @property
    def velocity(self) -> np.ndarray:
        """Main body origin velocity (n, 3) [m/s], world frame."""
        return self.bodies[self.body_names[0]]["velocity"]

    @property
    def angular_velocity(self) -> np.ndarray:
        """Main body angular velocity (n, 3) [rad/s], world frame."""
        return self.bodies[self.body_names[0]]["angular_velocity"]

    @property
    def acceleration(self) -> np.ndarray:
        """Main body origin acceleration (n, 3) [m/s²], world frame."""
        return self.bodies[self.body_names[0]]["acceleration"]

    @property
    def euler(self) -> np.ndarray:
        """Main body [roll, pitch, yaw] (n, 3) [rad], ZYX: R = Rz(yaw) Ry(pitch) Rx(roll)."""
        return self.bodies[self.body_names[0]]["euler"]

    @property
    def duration(self) -> float:
        """Simulated time span t[-1] − t[0] [s] (0 for fewer than two samples)."""
        return float(self.t[-1] - self.t[0]) if self.t.size > 1 else 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated time per wall-clock time (dimensionless; > 1 is faster than real time).

        ``inf`` when the wall time is zero and something was simulated, ``nan`` when nothing was.
        """
        if self.wall_time > 0.0:
            return self.duration / self.wall_time
        return math.inf if self.duration > 0.0 else math.nan

    def __repr__(self) -> str:
        return (
            f"<maglev.Result: {self.status.kind} at {self.status.time:.6g} s, {self.t.size} "
            f"samples, {len(self.magnet_names)} magnets, {len(self.body_names)} bodies, "
            f"{len(self.events)} events>"
        )

    # ---- exports ----------------------------------------------------------------------------
    def to_xarray(self) -> xarray.Dataset:
        """All channels as an :class:`xarray.Dataset`.

        Dimensions ``time`` [s], ``magnet``, ``body``, ``axis`` (x, y, z), ``component``
        (quaternion w, x, y, z), ``angle`` (roll, pitch, yaw), ``stop`` and ``event``. Every
        variable has ``units`` and ``long_name`` attributes; the dataset attributes hold the
        solver statistics and the scalar (str/number/bool) entries of ``meta``, prefixed
        ``meta_``. Events are the variables ``event_time`` [s], ``event_kind``,
        ``event_element`` along ``event``.
        """
        import xarray as xr

        def attrs(key: str) -> dict[str, str]:
            return {"units": UNITS[key], "long_name": _DESCRIPTIONS[key]}

        data_vars: dict[str, Any] = {}
        for key in MAGNET_CHANNELS:
            data_vars[key] = (("time", "magnet"), getattr(self, key), attrs(key))
        for key, arr in self._per_body.items():
            last = {"quaternion": "component", "euler": "angle"}.get(key, "axis")
            data_vars[key] = (("time", "body", last), arr, attrs(key))
        data_vars["stop_force"] = (("time", "stop"), self.stop_force, attrs("stop_force"))
        data_vars["event_time"] = (
            ("event",),
            np.array([e.time for e in self.events], dtype=float),
            {"units": "s", "long_name": "time of the event"},
        )
        data_vars["event_kind"] = (("event",), np.array([e.kind for e in self.events], dtype=str))
        data_vars["event_element"] = (
            ("event",),
            np.array([e.element for e in self.events], dtype=str),
        )
        coords = {
            "time": ("time", self.t, {"units": "s", "long_name": "time"}),
            "magnet": ("magnet", np.array(self.magnet_names, dtype=str)),
            "body": ("body", np.array(self.body_names, dtype=str)),
            "axis": ("axis", np.array(_AXES)),
            "component": ("component", np.array(_QUAT)),
            "angle": ("angle", np.array(_ANGLES)),
            "stop": ("stop", np.array(self.stop_names, dtype=str)),
        }
        ds_attrs: dict[str, Any] = {
            "n_steps": self.n_steps,
            "n_rejected": self.n_rejected,
            "wall_time": self.wall_time,
            "wall_time_units": "s",
            "real_time_factor": self.real_time_factor,
            "frames": "world frame: x along the track, y to the left, z up",
        }
        for k, v in self.meta.items():
            if isinstance(v, str | bool | int | float | np.integer | np.floating):
                ds_attrs[f"meta_{k}"] = v
        return xr.Dataset(data_vars=data_vars, coords=coords, attrs=ds_attrs)

    def to_dataframe(self) -> pandas.DataFrame:
        """All channels as one wide :class:`pandas.DataFrame` indexed by ``time`` [s].

        Column names: ``gap[front_left]`` (per magnet channel), ``position[car_body,x]``
        (per body and axis; quaternion components w/x/y/z, Euler angles roll/pitch/yaw) and
        ``stop_force[stop0]``. SI units; ``df.attrs["units"]`` maps each column to its unit.
        """
        import pandas as pd

        cols: dict[str, np.ndarray] = {}
        units: dict[str, str] = {}
        for key in MAGNET_CHANNELS:
            arr = getattr(self, key)
            for j, name in enumerate(self.magnet_names):
                cols[f"{key}[{name}]"] = arr[:, j]
                units[f"{key}[{name}]"] = UNITS[key]
        for key, arr in self._per_body.items():
            labels = {"quaternion": _QUAT, "euler": _ANGLES}.get(key, _AXES)
            for j, body in enumerate(self.body_names):
                for k, lab in enumerate(labels):
                    cols[f"{key}[{body},{lab}]"] = arr[:, j, k]
                    units[f"{key}[{body},{lab}]"] = UNITS[key]
        for j, name in enumerate(self.stop_names):
            cols[f"stop_force[{name}]"] = self.stop_force[:, j]
            units[f"stop_force[{name}]"] = UNITS["stop_force"]
        index = pd.Index(np.array(self.t), name="time")
        df = pd.DataFrame({k: np.array(v) for k, v in cols.items()}, index=index)
        df.attrs["units"] = units
        return df

    # ---- human output -----------------------------------------------------------------------
    def _window(self, window: tuple[float, float] | None) -> tuple[float, float]:
        if window is None:
            window = self.meta.get("summary_window")
        if window is None:
            if self.t.size == 0:
                return (0.0, 0.0)
            t0, t1 = float(self.t[0]), float(self.t[-1])
            return (t0 + 0.5 * (t1 - t0), t1)
        w0, w1 = (float(x) for x in window)
        if not w0 <= w1:
            raise ValueError(f"window must be (t_start, t_end) with t_start <= t_end, got {window}")
        return (w0, w1)

    def summary(self, window: tuple[float, float] | None = None) -> str:
        """A short human-readable summary of the run, its status first.

        Parameters
        ----------
        window : (float, float), optional
            Time window [s] for the mean gap and current. Default: ``meta["summary_window"]``
            if the scenario set one (e.g. the levitated hold of a lift-off), else the second
            half of the run. A window the run did not reach is not averaged over: the means
            cover only the part of it the run reached, and are left out (``–``) if none.

        Returns
        -------
        str
            Several lines: the status, run length and solver statistics, per magnet the final
            gap, the mean gap over the window and the minimum gap [mm], the mean current over
            the window and the peak |current| [A], then the warnings and the events.
        """
        w0, w1 = self._window(window)
        lines = [
            f"status: {self.status}",
            f"maglev run: {self.duration:.6g} s simulated, {self.t.size} samples, "
            f"{self.n_steps} steps ({self.n_rejected} rejected), wall time "
            f"{self.wall_time * 1e3:.3g} ms, real-time factor {self.real_time_factor:.4g}",
        ]
        if self.t.size == 0 or not self.magnet_names:
            lines.append("no samples" if self.t.size == 0 else "no magnets")
        else:
            reached = min(w1, float(self.t[-1]))
            sel = (self.t >= w0) & (self.t <= reached)
            if not np.any(sel):
                note = (
                    f"(no means: the run ended at {float(self.t[-1]):.4g} s, before the "
                    f"window {w0:.4g}–{w1:.4g} s)"
                )
            elif reached < w1:
                note = (
                    f"(means over {w0:.4g}–{reached:.4g} s only: the run ended inside the "
                    f"window {w0:.4g}–{w1:.4g} s)"
                )
            else:
                note = f"(means over {w0:.3g}–{w1:.3g} s)"
            width = max(6, *(len(name) for name in self.magnet_names))
            lines.append(
                f"{'magnet':<{width}}  gap final  gap mean   gap min  | i mean   |i| max   {note}"
            )
            lines.append(f"{'':<{width}}       [mm]      [mm]      [mm]  |    [A]       [A]")
            for j, name in enumerate(self.magnet_names):
                g = self.gap[:, j] * 1e3
                i = self.current[:, j]
                g_mean = f"{np.mean(g[sel]):9.3f}" if np.any(sel) else f"{'–':>9}"
                i_mean = f"{np.mean(i[sel]):6.3f}" if np.any(sel) else f"{'–':>6}"
                lines.append(
                    f"{name:<{width}}  {g[-1]:9.3f} {g_mean} {np.min(g):9.3f}  |"
                    f" {i_mean} {np.max(np.abs(i)):9.3f}"
                )
        if self.warnings:
            lines.append(f"warnings ({len(self.warnings)}):")
            lines.extend(f"  {w}" for w in self.warnings)
        if self.events:
            lines.append(f"events ({len(self.events)}):")
            shown = self.events[:10]
            lines.extend(f"  {e}" for e in shown)
            if len(self.events) > len(shown):
                lines.append(f"  … and {len(self.events) - len(shown)} more")
        else:
            lines.append("events: none")
        return "\n".join(lines)

    def save(self, path, model=None) -> None:
        """Writes the run to a netCDF-4 file that :func:`maglev.load` reads back whole
        (channels, events, status, diagnostics, warnings, ``meta``, the model description
        when known, the package version and the seeds; see ``docs/saved_runs.md``).

        Parameters
        ----------
        path : str or path-like
            The file to write (replaced if it exists).
        model : maglev.Model, optional
            The model the run came from; default the one :func:`maglev.simulate` recorded.
        """
        from maglev.io import save_result

        save_result(self, path, model)

    def plot(self, path: str | None = None) -> matplotlib.figure.Figure:
        """Gap and current histories (see :func:`maglev.plot.plot_liftoff`).

        Parameters
        ----------
        path : str or path-like, optional
            Where to save the figure (format from the suffix, e.g. ``.png``). Default: not
            saved.
        """
        from .plot import plot_liftoff

        return plot_liftoff(self, path)
