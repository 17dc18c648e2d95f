"""The EM-PM hybrid conveyor of seeds 001/002: the reference model and its lift-off run.

Reference parameters (the project's design defaults, documented in ``docs/model.md``): 280 kg
(230 kg conveyor + 50 kg load) as a uniform 1.2 × 1.0 × 0.3 m box; four magnets at
(±0.5, ±0.4) m from the centre of mass under two rails at y = ±0.4 m; EM-PM law
F = K (i + i_pm)²/(c + c_pm)² with K = 2.4639e-4 N·m²/A², i_pm = 9.1 A, c_pm = 2.4 mm; pole
faces 150 mm long in 3 segments; nominal gap 3 mm; landing stops at 5 mm; stuck at 1 mm;
command limit ±10 A; driver cut-off 500 rad/s; PD gains by LQR on the per-corner model with
Q = diag(4e6, 4e2), R = 0.25.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from functools import cached_property

import numpy as np
from scipy.optimize import brentq

from maglev._maglev import InvalidParameterError, Model
from maglev._validate import (
    bounded,
    choice,
    count,
    finite,
    flag,
    fresh_seed,
    ignored,
    non_negative,
    positive,
    show,
)
from maglev.control import (
    PdGains,
    Reference,
    VoltageGains,
    liftoff_reference,
    pd_gains_lqr,
    voltage_gains_lqr,
)
from maglev.guideway.alignment import Alignment
from maglev.magnet import (
    CurrentDriver,
    EmPmLaw,
    LinearLaw,
    PdController,
    Sampling,
    StateFeedbackController,
    VoltageCoil,
)
from maglev.model import (
    MAX_CURRENT,
    MAX_DAMPING,
    MAX_GAP,
    MAX_MASS,
    MAX_POLE_LENGTH,
    MAX_SEGMENTS,
    MAX_STIFFNESS,
    Body,
    Bushing,
    FreeJoint,
    GapStop,
    Magnet,
    Marker,
    ModelBuilder,
    Rail,
    TrackFrame,
    TrackRail,
    _inertia,
    box_inertia,
)
from maglev.result import Result
from maglev.scenarios.secondary import add_suspended_conveyor
from maglev.simulation import rk4_step, simulate
from maglev.tables import ForceTable

GRAVITY = 9.80665
"""Standard gravity [m/s²]."""

CORNERS: dict[str, tuple[float, float]] = {
    "front_left": (0.5, 0.4),
    "front_right": (0.5, -0.4),
    "rear_left": (-0.5, 0.4),
    "rear_right": (-0.5, -0.4),
}
"""Magnet positions (x, y) [m] from the centre of mass, in output column order."""

RAIL_Y = 0.4
"""Lateral offset of the two rails [m]."""

BODY_SIZE = (1.2, 1.0, 0.3)
"""Box whose uniform-density inertia stands for the conveyor [m]."""

MIN_GAP = 1.0e-6
"""Smallest gap of the design [m] (1 µm)."""

MAX_SINK = 1.0
"""Largest static sink [m] of a landing or guide stop under the weight it carries (a softer
stop is refused by its stiffness)."""

MAX_SPRING_DEFLECTION = 1.0
"""Largest static deflection [m] of a guide spring under the car body (a softer spring is
refused by its ``secondary_stiffness``)."""

_SUSPENSION_FIELDS = (
    "secondary_damping_ratio",
    "magnet_mass",
    "magnet_size",
    "guide_travel",
    "guide_stop_stiffness",
    "guide_stop_damping",
    "gap_sensor",
)
"""ConveyorDesign fields that only a secondary suspension uses."""

_VOLTAGE_FIELDS = (
    "coil_resistance",
    "supply_voltage",
    "lqr_q_voltage",
    "lqr_r_voltage",
    "voltage_control",
)
"""ConveyorDesign fields that only a voltage coil uses."""


def _weights(name: str, value, n: int, units: tuple[str, ...]) -> tuple[float, ...]:
    """``n`` LQR weights, each finite, >= 0 and <= 1e20 [units], named ``name[k]``."""
    if isinstance(value, str | bytes):
        items = None
    else:
        try:
            items = list(value)
        except TypeError:
            items = None
    if items is None or len(items) != n:
        raise InvalidParameterError(
            f"{name} = {show(value)}: must be {n} weights [{', '.join(units)}]"
        )
    return tuple(
        non_negative(f"{name}[{k}]", x, unit, high=1.0e20)
        for k, (x, unit) in enumerate(zip(items, units, strict=True))
    )


def _differs(value, default) -> bool:
    """Whether a design field was set to something other than its default (sequences by
    their items)."""
    if isinstance(default, tuple) and not isinstance(value, str):
        try:
            return tuple(value) != default
        except TypeError:
            return True
    try:
        return bool(value != default)
    except (TypeError, ValueError):  # e.g. an array compared with a scalar
        return True


def check_schedule(t_up, t_down, t_end) -> tuple[tuple[float, float], tuple[float, float], float]:
    """The lift-off schedule as floats, or InvalidParameterError in the caller's terms.

    ``t_up`` = (start, end) of the lift-off ramp [s], ``0 <= t_up[0] < t_up[1]``;
    ``t_down`` = (start, end) of the landing ramp [s], after the lift-off ramp:
    ``t_up[1] < t_down[0] < t_down[1]``; ``t_end`` [s] at or after the landing ramp's end.
    """

    def pair(name: str, value, what: str) -> tuple[float, float]:
        if isinstance(value, str | bytes):
            items = None
        else:
            try:
                items = list(value)
            except TypeError:
                items = None
        if items is None or len(items) != 2:
            raise InvalidParameterError(
                f"{name} = {show(value)}: must be two times (start, end of the {what}) [s]"
            )
        return (
            finite(f"{name}[0]", items[0], "s", magnitude=1.0e9),
            finite(f"{name}[1]", items[1], "s", magnitude=1.0e9),
        )

    u0, u1 = pair("t_up", t_up, "lift-off ramp")
    d0, d1 = pair("t_down", t_down, "landing ramp")
    te = finite("t_end", t_end, "s", magnitude=1.0e9)
    if not 0.0 <= u0 < u1:
        raise InvalidParameterError(
            f"t_up = ({u0:g}, {u1:g}) s: the lift-off ramp must start at or after 0 s and end "
            "after it starts"
        )
    if not u1 < d0:
        raise InvalidParameterError(
            f"t_down = ({d0:g}, {d1:g}) s: the landing ramp must start after the lift-off ramp "
            f"ends (t_up[1] = {u1:g} s)"
        )
    if not d0 < d1:
        raise InvalidParameterError(
            f"t_down = ({d0:g}, {d1:g}) s: the landing ramp must end after it starts"
        )
    if te < d1:
        raise InvalidParameterError(
            f"t_end = {te:g} s: must be >= the end of the landing ramp (t_down[1] = {d1:g} s), "
            "or the run stops before the conveyor has landed"
        )
    return (u0, u1), (d0, d1), te


@dataclass(frozen=True)
class TrackRun:
    """The conveyor riding a track frame along a (curved) guideway.

    The car body's free joint is relative to a :class:`maglev.TrackFrame` that runs along
    ``alignment`` from ``start`` at ``speed``; the rails follow the alignment. The lift
    magnets carry no lateral or longitudinal force, so the car is held to the frame by an
    idealised guidance: a bushing between the car's centre and the frame's origin with
    stiffness ``guidance_stiffness`` [N/m] along x and y (and ``guidance_stiffness · 0.5²``
    [N·m/rad] in yaw, as guides at ±0.5 m would give) and damping ratio
    ``guidance_damping_ratio`` on the car mass — standing for guide wheels or guidance
    magnets and the propulsion's speed control. On a curve it carries the centripetal
    force that the cant does not balance.

    Attributes
    ----------
    alignment : maglev.guideway.Alignment
        The guideway.
    start : float
        Track coordinate of the car centre at t = 0 [m].
    speed : float
        Running speed [m/s].
    guidance_stiffness : float, default 5e4
        Lateral and longitudinal guidance stiffness [N/m] (≥ 0; about 2 Hz for the 280 kg
        conveyor).
    guidance_damping_ratio : float, default 0.5
        Damping ratio of the guidance on the car mass (≥ 0).
    """

    alignment: Alignment
    start: float
    speed: float
    guidance_stiffness: float = 5.0e4
    guidance_damping_ratio: float = 0.5

    def __post_init__(self) -> None:
        non_negative("guidance_stiffness", self.guidance_stiffness, "N/m")
        non_negative("guidance_damping_ratio", self.guidance_damping_ratio, "")

    def add_guidance(self, b: ModelBuilder, mass: float) -> None:
        """Adds the guidance bushing between ``conveyor`` and ``track`` to ``b``."""
        k = self.guidance_stiffness
        c = 2.0 * self.guidance_damping_ratio * math.sqrt(k * mass)
        arm2 = 0.5**2
        b.add(
            Marker("conveyor_guide", body="conveyor"),
            Marker("track_guide", body="track"),
            Bushing(
                "guidance",
                "conveyor_guide",
                "track_guide",
                stiffness=(k, k, 0.0, 0.0, 0.0, k * arm2),
                damping=(c, c, 0.0, 0.0, 0.0, c * arm2),
            ),
        )


@dataclass(frozen=True)
class ConveyorDesign:
    """Everything that defines the rigid conveyor and its levitation loops.

    Every field is checked, whatever the configuration uses, and refused by name when it is
    not a real number (strings are not converted; flags are bools), not finite or outside
    its range: ``mass`` (0, 1e7] kg; gaps [1e-6, 1] m with gap_stuck < gap_nominal <
    gap_landing; ``n_segments`` [1, 1000]; ``pole_length`` and ``magnet_size`` [1e-3, 10]
    m; ``current_limit`` [1e-3, 1e5] A; ``driver_cutoff`` [1, 1e7] rad/s; LQR state weights
    [0, 1e20], input weights [1e-12, 1e12]; ``coil_resistance`` [1e-6, 1e6] Ω;
    ``supply_voltage`` [1e-3, 1e6] V; ``sensor_noise``, ``gap_quantum`` [0, 1] m;
    stiffnesses (0, 1e12] N/m, and stiff enough that a guide spring deflects, and a stop
    sinks, at most 1 m under its load; dampings [0, 1e10] N·s/m;
    ``secondary_damping_ratio`` [0, 10]; ``magnet_mass`` (0, 1e7] kg with 4·magnet_mass <
    mass; ``guide_travel`` [1e-6, 1] m. A parameter the configuration ignores, set to other
    than its default (``secondary_damping_ratio`` or ``magnet_mass`` without
    ``secondary_stiffness``; ``coil_resistance`` with ``coil="current"``; ``force_table``
    unless ``force_law="table"``; ``law`` with it; ``lqr_q`` under voltage state feedback),
    is warned about (``maglev.warnings.IgnoredParameterWarning``) or, where that class is
    missing, refused.

    Attributes
    ----------
    mass : float
        Total levitated mass [kg]; default 280.
    gap_nominal : float
        Levitated gap [m]; default 3e-3.
    gap_landing : float
        Gap on the landing stops [m]; default 5e-3.
    gap_stuck : float
        Gap where a magnet touches the rail [m]; default 1e-3.
    n_segments : int
        Pole-face segments per magnet; default 3.
    pole_length : float
        Pole-face length [m]; default 0.15.
    current_limit : float
        Command limit ±i_max [A]; default 10.
    driver_cutoff : float
        Current driver cut-off ω_c [rad/s]; default 500.
    lqr_q : 2 floats
        LQR state weights on Δc [1/m²] and Δċ [s²/m²]; default (4e6, 4e2).
    lqr_r : float
        LQR input weight on Δi [1/A²]; default 0.25.
    force_law : {"empm", "linear", "table"}
        The EM-PM law, its linearisation about the equilibrium at ``gap_nominal``, or a
        force table (``force_table``); default "empm".
    force_table : ForceTable or str
        With ``force_law="table"``: the table, a packaged table's name or a .csv/.npz path;
        default "empm_conveyor" (generated by :mod:`maglev.magnetics` for this magnet).
    law : EmPmLaw
        EM-PM parameters; default the reference magnet.
    coil : {"current", "voltage"}
        An ideal current driver (cut-off ``driver_cutoff``) under the PD controller, or a
        voltage-driven coil (``coil_resistance``, ``supply_voltage``, inductance and
        back-EMF from the law's flux linkage, current limit ``current_limit``) under a
        state-feedback controller designed by LQR with the electrical state; default
        "current".
    coil_resistance : float
        Coil resistance [Ω] of the voltage coil; default 2.0 (assumed).
    supply_voltage : float
        Chopper supply voltage [V] of the voltage coil; default 48 (assumed).
    lqr_q_voltage : 3 floats
        LQR state weights of the voltage controller on Δc [1/m²], Δċ [s²/m²], Δi [1/A²];
        default (4e6, 4e2, 1).
    lqr_r_voltage : float
        LQR input weight on Δu [1/V²]; default 3e-3.
    voltage_control : {"state_feedback", "pd"}
        With ``coil="voltage"``: LQR state feedback on gap, gap rate and current (default),
        or the PD controller of the current driver around the chopper's inner current loop,
        whose gain ``ω_c L_inc − R`` makes that loop the same first-order lag
        (``driver_cutoff``) as the ideal driver at the trim.
    sample_period : float or None
        Digital controllers sampled at this period [s] (zero-order hold); default None
        (continuous).
    sample_delay : bool
        One-sample computational delay of the digital controllers; default False.
    sensor_noise : float
        Gap sensor noise standard deviation [m] of the digital controllers; default 0.
    gap_quantum : float
        Gap sensor quantisation step [m] of the digital controllers; default 0.
    noise_seed : int or None
        Seed of the sensor noise (each magnet its own stream), in [0, 2⁶⁴); default 0. None
        draws a fresh seed, kept in this field (so a result's ``meta["design"]`` records
        it).
    stop_stiffness : float
        Landing/stuck stop stiffness per corner [N/m]; default 1e7.
    stop_damping : float
        Stop damping per corner [N·s/m]; default 5e4.
    inertia : 3×3 or 3 floats or None
        Body inertia about the centre of mass [kg·m²]; default the uniform box (of the car
        body alone with a secondary suspension).
    secondary_stiffness : float or None
        Guide spring stiffness per corner [N/m]; None (default) for the rigid conveyor.
    secondary_damping_ratio : float
        ζ = c / (2 √(k m)) of the guide dampers, m = car body mass / 4; default 0.3.
    magnet_mass : float
        Mass of one magnet body with a secondary suspension [kg]; default 30.4.
    magnet_size : 3 floats
        Magnet box for its inertia (length, width, height) [m]; default (0.15, 0.02, 0.06).
    guide_travel : float
        End-stop travel of a guide about the levitated spring deflection [m]; default 2e-3.
    guide_stop_stiffness, guide_stop_damping : float
        Guide end-stop contact [N/m], [N·s/m]; default 1e7, 2e4.
    gap_sensor : {"magnet", "car_body"}
        With a secondary suspension, where the gap sensors sit: on the magnets (default) or
        on the car body above each magnet (the gap the magnet would have at its levitated
        spring deflection).
    """

    mass: float = 280.0
    gap_nominal: float = 3e-3
    gap_landing: float = 5e-3
    gap_stuck: float = 1e-3
    n_segments: int = 3
    pole_length: float = 0.15
    current_limit: float = 10.0
    driver_cutoff: float = 500.0
    lqr_q: tuple[float, float] = (4e6, 4e2)
    lqr_r: float = 0.25
    force_law: str = "empm"
    force_table: ForceTable | str = "empm_conveyor"
    law: EmPmLaw = EmPmLaw()
    coil: str = "current"
    coil_resistance: float = 2.0
    supply_voltage: float = 48.0
    lqr_q_voltage: tuple[float, float, float] = (4e6, 4e2, 1.0)
    lqr_r_voltage: float = 3e-3
    voltage_control: str = "state_feedback"
    sample_period: float | None = None
    sample_delay: bool = False
    sensor_noise: float = 0.0
    gap_quantum: float = 0.0
    noise_seed: int | None = 0
    stop_stiffness: float = 1.0e7
    stop_damping: float = 5.0e4
    inertia: Sequence | None = None
    secondary_stiffness: float | None = None
    secondary_damping_ratio: float = 0.3
    magnet_mass: float = 30.4
    magnet_size: tuple[float, float, float] = (0.15, 0.02, 0.06)
    guide_travel: float = 2e-3
    guide_stop_stiffness: float = 1.0e7
    guide_stop_damping: float = 2.0e4
    gap_sensor: str = "magnet"

    def __post_init__(self) -> None:
        # Every field is checked, whatever the configuration uses (ranges in the docstring).
        positive("mass", self.mass, "kg", high=MAX_MASS)
        for name in ("gap_nominal", "gap_landing", "gap_stuck"):
            bounded(name, getattr(self, name), "m", MIN_GAP, MAX_GAP)
        count("n_segments", self.n_segments, 1, MAX_SEGMENTS)
        bounded("pole_length", self.pole_length, "m", 1.0e-3, MAX_POLE_LENGTH)
        bounded("current_limit", self.current_limit, "A", 1.0e-3, MAX_CURRENT)
        bounded("driver_cutoff", self.driver_cutoff, "rad/s", 1.0, 1.0e7)
        _weights("lqr_q", self.lqr_q, 2, ("1/m²", "s²/m²"))
        bounded("lqr_r", self.lqr_r, "1/A²", 1.0e-12, 1.0e12)
        choice("force_law", self.force_law, ("empm", "linear", "table"))
        if not isinstance(self.force_table, ForceTable | str | os.PathLike):
            raise TypeError(
                f"force_table = {self.force_table!r}: must be a ForceTable, a packaged table's "
                "name or a .csv/.npz path"
            )
        if not isinstance(self.law, EmPmLaw):
            raise TypeError(f"law = {self.law!r}: must be a maglev.EmPmLaw")
        choice("coil", self.coil, ("current", "voltage"))
        bounded("coil_resistance", self.coil_resistance, "Ω", 1.0e-6, 1.0e6)
        bounded("supply_voltage", self.supply_voltage, "V", 1.0e-3, 1.0e6)
        _weights("lqr_q_voltage", self.lqr_q_voltage, 3, ("1/m²", "s²/m²", "1/A²"))
        bounded("lqr_r_voltage", self.lqr_r_voltage, "1/V²", 1.0e-12, 1.0e12)
        choice("voltage_control", self.voltage_control, ("state_feedback", "pd"))
        if self.sample_period is not None:
            positive("sample_period", self.sample_period, "s")
        flag("sample_delay", self.sample_delay)
        non_negative("sensor_noise", self.sensor_noise, "m", high=MAX_GAP)
        non_negative("gap_quantum", self.gap_quantum, "m", high=MAX_GAP)
        positive("stop_stiffness", self.stop_stiffness, "N/m", high=MAX_STIFFNESS)
        non_negative("stop_damping", self.stop_damping, "N·s/m", high=MAX_DAMPING)
        if self.inertia is not None:
            _inertia("inertia", self.inertia)
        if self.secondary_stiffness is not None:
            positive("secondary_stiffness", self.secondary_stiffness, "N/m", high=MAX_STIFFNESS)
        non_negative("secondary_damping_ratio", self.secondary_damping_ratio, "", high=10.0)
        positive("magnet_mass", self.magnet_mass, "kg", high=MAX_MASS)
        try:
            size = tuple(self.magnet_size)
        except TypeError:
            size = ()
        if len(size) != 3:
            raise InvalidParameterError(
                f"magnet_size = {self.magnet_size!r}: must be 3 lengths (length, width, height) [m]"
            )
        for k, x in enumerate(size):
            bounded(f"magnet_size[{k}]", x, "m", 1.0e-3, MAX_POLE_LENGTH)
        bounded("guide_travel", self.guide_travel, "m", MIN_GAP, MAX_GAP)
        positive("guide_stop_stiffness", self.guide_stop_stiffness, "N/m", high=MAX_STIFFNESS)
        non_negative("guide_stop_damping", self.guide_stop_damping, "N·s/m", high=MAX_DAMPING)
        choice("gap_sensor", self.gap_sensor, ("magnet", "car_body"))

        # Consistency, named in the user's terms.
        if not self.gap_stuck < self.gap_nominal < self.gap_landing:
            raise InvalidParameterError(
                f"gaps: must satisfy 0 < gap_stuck ({self.gap_stuck} m) < gap_nominal "
                f"({self.gap_nominal} m) < gap_landing ({self.gap_landing} m)"
            )
        self._check_sink("stop_stiffness", self.stop_stiffness, self.corner_mass)
        if self.secondary_stiffness is not None:
            self._check_sink(
                "guide_stop_stiffness",
                self.guide_stop_stiffness,
                self.corner_mass,
            )
            if 4.0 * self.magnet_mass >= self.mass:
                raise InvalidParameterError(
                    f"magnet_mass = {self.magnet_mass} kg: four magnets must weigh less than "
                    f"mass = {self.mass} kg"
                )
            deflection = self.car_mass / 4.0 * GRAVITY / self.secondary_stiffness
            if deflection > MAX_SPRING_DEFLECTION:
                floor = self.car_mass / 4.0 * GRAVITY / MAX_SPRING_DEFLECTION
                raise InvalidParameterError(
                    f"secondary_stiffness = {self.secondary_stiffness} N/m: must be >= "
                    f"{floor:.4g} N/m (the guide springs would deflect {deflection:.3g} m under "
                    f"the car body, more than {MAX_SPRING_DEFLECTION} m)"
                )
        if self.sample_period is not None:
            if self.noise_seed is None:  # a fresh seed, kept in the design (and meta)
                object.__setattr__(self, "noise_seed", fresh_seed())
            # Sampling checks period, noise, quantum, seed and names them.
            self.sampling  # noqa: B018
        else:
            for name, default in (
                ("sample_delay", False),
                ("sensor_noise", 0.0),
                ("gap_quantum", 0.0),
                ("noise_seed", 0),
            ):
                if getattr(self, name) != default:
                    raise InvalidParameterError(
                        f"{name} = {getattr(self, name)!r}: only digital controllers have it; "
                        "set sample_period too"
                    )
        self._flag_ignored()
        if self.force_law == "table" and not isinstance(self.force_table, ForceTable):
            self.table  # noqa: B018 - loads it, naming a bad name or path

    def _check_sink(self, name: str, stiffness: float, mass: float) -> None:
        """A stop must carry ``mass`` [kg] (its share of the weight) within MAX_SINK, else
        InvalidParameterError naming ``name`` and the least stiffness."""
        sink = mass * GRAVITY / stiffness
        if sink > MAX_SINK:
            raise InvalidParameterError(
                f"{name} = {stiffness} N/m: must be >= {mass * GRAVITY / MAX_SINK:.4g} N/m (the "
                f"stops would sink {sink:.3g} m under {mass:g} kg, more than {MAX_SINK} m)"
            )

    def _flag_ignored(self) -> None:
        """Warns about (or refuses) the set parameters the configuration ignores."""
        rigid = self.secondary_stiffness is None
        current = self.coil == "current"
        state_feedback = not current and self.voltage_control == "state_feedback"
        rules = [
            (rigid, "without secondary_stiffness (a rigid conveyor)", _SUSPENSION_FIELDS),
            (current, "with coil = 'current' (no voltage coil)", _VOLTAGE_FIELDS),
            (
                state_feedback,
                "with coil = 'voltage' and voltage_control = 'state_feedback' (no PD, no "
                "current driver)",
                ("lqr_q", "lqr_r", "driver_cutoff"),
            ),
            (
                not current and not state_feedback,
                "with voltage_control = 'pd' (the PD gains come from lqr_q, lqr_r)",
                ("lqr_q_voltage", "lqr_r_voltage"),
            ),
            (self.force_law != "table", "unless force_law = 'table'", ("force_table",)),
            (self.force_law == "table", "with force_law = 'table' (the table's law)", ("law",)),
        ]
        fields = self.__dataclass_fields__
        for applies, reason, names in rules:
            if not applies:
                continue
            for name in names:
                if _differs(getattr(self, name), fields[name].default):
                    ignored(name, getattr(self, name), reason)

    @property
    def car_mass(self) -> float:
        """Car body mass [kg]: all of ``mass`` when rigid, less the magnets otherwise."""
        if self.secondary_stiffness is None:
            return self.mass
        return self.mass - 4.0 * self.magnet_mass

    @property
    def corner_mass(self) -> float:
        """Mass carried by one magnet [kg]."""
        return self.mass / 4.0

    @cached_property
    def sampling(self) -> Sampling | None:
        """The digital timing of the controllers, or None (continuous)."""
        if self.sample_period is None:
            return None
        return Sampling(
            period=self.sample_period,
            delay=self.sample_delay,
            noise_std=self.sensor_noise,
            quantum=self.gap_quantum,
            seed=self.noise_seed,
        )

    @cached_property
    def table(self) -> ForceTable | None:
        """The force table of ``force_law="table"`` (None otherwise)."""
        if self.force_law != "table":
            return None
        if isinstance(self.force_table, ForceTable):
            return self.force_table
        return ForceTable.load(self.force_table)

    @property
    def equilibrium_current(self) -> float:
        """Coil current [A] that carries a corner at the nominal gap, from the magnets' law
        (the closed form of Eq 1 for the analytic laws)."""
        return self.magnet_law().equilibrium_current(self.corner_mass * GRAVITY, self.gap_nominal)

    @cached_property
    def _magnet_law(self) -> EmPmLaw | LinearLaw | ForceTable:
        if self.force_law == "table":
            return self.table
        if self.force_law == "linear":
            i0 = self.law.equilibrium_current(self.corner_mass * GRAVITY, self.gap_nominal)
            return self.law.linearised(i0, self.gap_nominal)
        return self.law

    def magnet_law(self) -> EmPmLaw | LinearLaw | ForceTable:
        """The force law each magnet uses."""
        return self._magnet_law

    @cached_property
    def gains(self) -> PdGains:
        """PD gains by LQR on the per-corner linearised model at the nominal gap."""
        _, k_c, k_i = self.magnet_law().gains(self.equilibrium_current, self.gap_nominal)
        self._check_authority(k_i)
        try:
            return pd_gains_lqr(self.corner_mass, k_c, k_i, q=self.lqr_q, r=self.lqr_r)
        except InvalidParameterError as exc:
            raise InvalidParameterError(
                f"lqr_q = {show(self.lqr_q)}, lqr_r = {show(self.lqr_r)}: no PD gains for "
                f"these weights ({exc})"
            ) from None

    def _check_authority(self, k_i: float) -> None:
        """The magnets must have a current gain at the trim (a controller acts through it),
        else InvalidParameterError naming the design's parameters."""
        if not (math.isfinite(k_i) and k_i > 0.0):
            raise InvalidParameterError(
                f"mass = {self.mass} kg, gap_nominal = {self.gap_nominal} m: the magnets have "
                f"no current gain at this trim (dF/di = {k_i:.3g} N/A at "
                f"{self.equilibrium_current:.6g} A), so no controller can hold the gap; "
                "choose another mass, gap or force law"
            )

    @cached_property
    def voltage_gains(self) -> VoltageGains:
        """State-feedback gains (and closed-loop poles) of the voltage controller by LQR on
        the per-corner model with the electrical state, at the nominal gap."""
        law = self.magnet_law()
        if not law.has_flux:
            raise InvalidParameterError(
                "coil = 'voltage': the force law has no flux linkage (a table needs "
                "flux_linkage, a linear law an inductance)"
            )
        e = law.evaluate(self.equilibrium_current, self.gap_nominal)
        self._check_authority(float(e.lift_d_current))
        try:
            return voltage_gains_lqr(
                self.corner_mass,
                float(-e.lift_d_gap),
                float(e.lift_d_current),
                float(e.flux_linkage_d_current),
                self.coil_resistance,
                flux_d_gap=float(e.flux_linkage_d_gap),
                q=self.lqr_q_voltage,
                r=self.lqr_r_voltage,
            )
        except InvalidParameterError as exc:
            raise InvalidParameterError(
                f"lqr_q_voltage = {show(self.lqr_q_voltage)}, lqr_r_voltage = "
                f"{show(self.lqr_r_voltage)}: no state-feedback gains for these weights ({exc})"
            ) from None

    @property
    def current_loop_gain(self) -> float | None:
        """Gain [V/A] of the chopper's inner current loop under a PD (``voltage_control=
        "pd"``): ``ω_c L_inc − R`` at the trim, so the loop is the ideal driver's lag; else
        None."""
        if self.coil != "voltage" or self.voltage_control != "pd":
            return None
        e = self.magnet_law().evaluate(self.equilibrium_current, self.gap_nominal)
        gain = self.driver_cutoff * float(e.flux_linkage_d_current) - self.coil_resistance
        if gain <= 0.0:
            raise InvalidParameterError(
                f"voltage_control = 'pd': the inner current loop needs ω_c L − R > 0, got "
                f"{gain:.3g} V/A (driver_cutoff = {self.driver_cutoff} rad/s too low for "
                f"coil_resistance = {self.coil_resistance} Ω)"
            )
        return gain

    def coil_part(self) -> CurrentDriver | VoltageCoil:
        """The coil of every magnet."""
        if self.coil == "voltage":
            return VoltageCoil(
                resistance=self.coil_resistance,
                supply_voltage=self.supply_voltage,
                current_limit=self.current_limit,
                current_loop_gain=self.current_loop_gain,
            )
        return CurrentDriver(self.driver_cutoff, self.current_limit)

    def controller(
        self, reference: Reference, on_time: float, off_time: float | None
    ) -> PdController | StateFeedbackController:
        """The gap controller of every magnet: PD on a current driver, state feedback on a
        voltage coil; sampled if ``sample_period`` is set."""
        i0 = self.equilibrium_current
        if self.coil == "voltage" and self.voltage_control == "state_feedback":
            g = self.voltage_gains
            return StateFeedbackController(
                k_gap=g.k_gap,
                k_gap_rate=g.k_gap_rate,
                k_current=g.k_current,
                u_bias=self.coil_resistance * i0,
                i_bias=i0,
                reference=reference,
                on_time=on_time,
                off_time=off_time,
                sampling=self.sampling,
            )
        gains = self.gains
        return PdController(
            k_p=gains.k_p,
            k_d=gains.k_d,
            i_bias=i0,
            reference=reference,
            on_time=on_time,
            off_time=off_time,
            sampling=self.sampling,
        )

    @property
    def equilibrium_command(self) -> float:
        """The controllers' command at the levitated equilibrium [A, or V for a voltage
        coil]."""
        i0 = self.equilibrium_current
        voltage_command = self.coil == "voltage" and self.voltage_control == "state_feedback"
        return self.coil_resistance * i0 if voltage_command else i0

    def as_meta(self) -> dict:
        """The design as plain data for a result's ``meta`` (a table by its provenance)."""
        out = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, ForceTable):
                value = f"ForceTable({value.provenance[:80]!r})"
            elif isinstance(value, EmPmLaw):
                value = asdict(value)
            out[name] = value
        if self.table is not None:
            out["force_table_provenance"] = self.table.provenance
        return out

    def control_meta(self) -> dict:
        """Gains and closed-loop poles of the design's controller, for a result's ``meta``."""
        if self.coil == "voltage" and self.voltage_control == "state_feedback":
            g = self.voltage_gains
            return {
                "k_gap": g.k_gap,
                "k_gap_rate": g.k_gap_rate,
                "k_current": g.k_current,
                "closed_loop_poles": g.poles.tolist(),
            }
        from maglev.control import closed_loop_poles

        _, k_c, k_i = self.magnet_law().gains(self.equilibrium_current, self.gap_nominal)
        return {
            "k_p": self.gains.k_p,
            "k_d": self.gains.k_d,
            "current_loop_gain": self.current_loop_gain,
            "closed_loop_poles": closed_loop_poles(
                self.corner_mass, k_c, k_i, self.gains, self.driver_cutoff
            ).tolist(),
        }

    def resting_height(self) -> float:
        """Centre-of-mass height [m] resting on the landing stops at 0 A (rails at z = 0):
        the stop sink δ solves ``k δ = m g/4 − F(0, c_land + δ)``."""

        def excess(sink: float) -> float:
            weight = self.corner_mass * GRAVITY
            pull = self.magnet_law().force(0.0, self.gap_landing + sink)
            return weight - pull - self.stop_stiffness * sink

        upper = self.corner_mass * GRAVITY / self.stop_stiffness
        if excess(0.0) <= 0.0:
            return -self.gap_landing
        try:
            sink = brentq(excess, 0.0, upper, xtol=1e-15, rtol=1e-15, maxiter=500)
        except (RuntimeError, ValueError):  # pragma: no cover - the ranges prevent it
            raise InvalidParameterError(
                f"stop_stiffness = {self.stop_stiffness} N/m, mass = {self.mass} kg: no resting "
                "height on the landing stops found"
            ) from None
        return -(self.gap_landing + sink)

    def levitated_state(self, model: Model) -> np.ndarray:
        """The levitated equilibrium of ``model`` (built from this design) in closed form:
        every gap at nominal, at rest (relative to the track frame, if any), currents at the
        equilibrium current; with a secondary suspension every guide at its spring
        deflection (the springs carry the car body, the magnets carry their own weight and
        the springs', so the current is the rigid one)."""
        y = np.array(model.initial_state(), dtype=float)
        index = {n: k for k, n in enumerate(model.state_names)}
        y[[index[f"conveyor.{c}"] for c in ("x", "y", "qx", "qy", "qz")]] = 0.0
        y[index["conveyor.qw"]] = 1.0
        y[index["conveyor.z"]] = -self.gap_nominal
        # The velocities stay those of the spec: at rest, or at rest relative to a track
        # frame (whose motion the core has folded into the car's absolute velocities).
        for name, k in index.items():
            if name.endswith("_magnet.s"):
                y[k] = self.car_mass / 4.0 * GRAVITY / self.secondary_stiffness
            elif name.endswith(".current"):
                y[k] = self.equilibrium_current
            elif name.endswith((".held_command", ".pending_command")):
                y[k] = self.equilibrium_command
        return y

    def builder(
        self,
        reference: Reference,
        on_time: float,
        off_time: float | None,
        rail_profiles: dict | None = None,
        track: TrackRun | None = None,
    ) -> ModelBuilder:
        """The conveyor as a :class:`ModelBuilder`, resting on its landing stops at t = 0.

        The controllers are those of the rigid conveyor (gains by LQR on the rigid per-corner
        model), also with a secondary suspension, as in seed 002. With ``track`` the rails
        follow its alignment (at lateral ±0.4 m, the profiles over the alignment's s) and
        the car rides a track frame (see :class:`TrackRun`)."""
        b = ModelBuilder(gravity=(0.0, 0.0, -GRAVITY))
        profiles = rail_profiles or {}
        parent = None
        if track is None:
            b.add(
                Rail("left", origin=(0.0, RAIL_Y, 0.0), vertical_profile=profiles.get("left")),
                Rail("right", origin=(0.0, -RAIL_Y, 0.0), vertical_profile=profiles.get("right")),
            )
        else:
            parent = "track"
            b.guideway = track.alignment
            b.add(
                TrackFrame(parent, start=track.start, speed=track.speed),
                TrackRail("left", lateral=RAIL_Y, vertical_profile=profiles.get("left")),
                TrackRail("right", lateral=-RAIL_Y, vertical_profile=profiles.get("right")),
            )
        driver = self.coil_part()
        controller = self.controller(reference, on_time, off_time)
        law = self.magnet_law()
        if self.secondary_stiffness is not None:
            add_suspended_conveyor(
                b, self, CORNERS, law, driver, controller, BODY_SIZE, GRAVITY, parent
            )
            if track is not None:
                track.add_guidance(b, self.car_mass)
            return b
        inertia = box_inertia(self.mass, BODY_SIZE) if self.inertia is None else self.inertia
        b.add(
            Body(
                "conveyor",
                self.mass,
                inertia,
                joint=FreeJoint(parent=parent, position=(0.0, 0.0, self.resting_height())),
            )
        )
        if track is not None:
            track.add_guidance(b, self.mass)
        for name, (x, y) in CORNERS.items():
            rail = "left" if y > 0 else "right"
            b.add(
                self.magnet(name, "conveyor", rail, (x, y, 0.0), law, driver, controller),
                self.gap_stop(
                    f"{name}_stop", "conveyor", rail, (x, y, 0.0), self.gap_landing, self.gap_stuck
                ),
            )
        return b

    def magnet(self, name, body, rail, position, law, driver, controller, **sensor) -> Magnet:
        """One corner magnet of this design on ``body`` at ``position`` [m, body axes]."""
        return Magnet(
            name,
            body,
            rail,
            position,
            law,
            length=self.pole_length,
            n_segments=self.n_segments,
            driver=driver,
            controller=controller,
            **sensor,
        )

    def gap_stop(self, name, body, rail, position, landing_gap, stuck_gap) -> GapStop:
        """A landing skid and/or rail-contact stop of this design's stiffness and damping."""
        return GapStop(
            name,
            body,
            rail,
            position,
            landing_gap=landing_gap,
            stuck_gap=stuck_gap,
            stiffness=self.stop_stiffness,
            damping=self.stop_damping,
        )


def liftoff_model(
    design: ConveyorDesign | None = None,
    *,
    t_up: tuple[float, float] = (1.0, 2.0),
    t_down: tuple[float, float] = (7.0, 8.0),
    t_end: float = 10.0,
) -> tuple[Model, Reference, ModelBuilder]:
    """The compiled lift-off model, its gap reference and the builder it came from."""
    design = design or ConveyorDesign()
    t_up, t_down, t_end = check_schedule(t_up, t_down, t_end)
    reference = liftoff_reference(design.gap_landing, design.gap_nominal, t_up, t_down, t_end)
    builder = design.builder(reference, on_time=t_up[0], off_time=t_down[1])
    return builder.build(), reference, builder


def conveyor_liftoff(
    *,
    dt: float | None = None,
    t_end: float = 10.0,
    output_rate: float | None = None,
    method: str = "rk4",
    rtol: float = 1e-6,
    atol: float = 1e-9,
    t_up: tuple[float, float] = (1.0, 2.0),
    t_down: tuple[float, float] = (7.0, 8.0),
    **design: object,
) -> Result:
    """The lift-off experiment of seed 001 §3.A / seed 002 §2.3.

    The conveyor rests on its landing stops (5 mm) with the coils at 0 A; control switches on
    at ``t_up[0]`` and the gap reference ramps to the nominal gap by ``t_up[1]``, holds, ramps
    back to the landing gap over ``t_down`` and control switches off at ``t_down[1]``; the
    conveyor lands and the run ends at ``t_end``.

    Parameters
    ----------
    dt : float or None, default None
        Step [s] (RK4), first step (dopri5). Default: 1 ms, halved until it lies within
        :data:`maglev.warnings.STEP_MARGIN` of RK4's stability bound for the model's fastest
        linear mode (:func:`maglev.simulation.rk4_step`; e.g. 0.5 ms with a secondary
        suspension, whose guide end stops hold the light magnet bodies).
    t_end : float, default 10.0
        End of the run [s].
    output_rate : float or None
        Output samples per second [Hz]; default 1 kHz (every step for dt > 1 ms).
    method : {"rk4", "dopri5"}, default "rk4"
        Integrator.
    rtol, atol : float
        Tolerances of dopri5.
    t_up, t_down : (float, float)
        Lift-off and landing ramps [s].
    **design
        Overrides of :class:`ConveyorDesign`: ``mass`` [kg], ``gap_nominal`` [m],
        ``gap_landing`` [m], ``gap_stuck`` [m], ``n_segments``, ``pole_length`` [m],
        ``current_limit`` [A], ``driver_cutoff`` [rad/s], ``lqr_q``, ``lqr_r``, ``force_law``
        ("empm" | "linear" | "table"), ``force_table``, ``law``, ``coil`` ("current" |
        "voltage"), ``coil_resistance`` [Ω], ``supply_voltage`` [V], ``sample_period`` [s],
        ``sample_delay``, ``sensor_noise`` [m], ``gap_quantum`` [m], ``noise_seed``,
        ``stop_stiffness`` [N/m], ``stop_damping`` [N·s/m], ``inertia`` [kg·m²] (see
        :class:`ConveyorDesign`).

    Returns
    -------
    Result
        Gaps, currents and forces of the four corners (front_left, front_right, rear_left,
        rear_right), the body's pose and acceleration, the events (lift-off, touchdown, rail
        contact) and ``meta`` with the design, gains, equilibrium current and reference.
    """
    unknown = set(design) - set(ConveyorDesign.__dataclass_fields__)
    if unknown:
        allowed = ", ".join(sorted(ConveyorDesign.__dataclass_fields__))
        raise InvalidParameterError(
            f"unknown conveyor_liftoff parameter(s) {sorted(unknown)}: allowed are dt, t_end, "
            f"output_rate, method, rtol, atol, t_up, t_down, {allowed}"
        )
    t_up, t_down, t_end = check_schedule(t_up, t_down, t_end)
    with warnings.catch_warnings(record=True) as caught:  # e.g. an ignored parameter
        warnings.simplefilter("always")
        conveyor = ConveyorDesign(**design)  # type: ignore[arg-type]
    for w in caught:  # issued again under the caller's filters, and kept in the result
        warnings.warn(w.message, w.category, stacklevel=2)
    model, reference, _ = liftoff_model(conveyor, t_up=t_up, t_down=t_down, t_end=t_end)
    meta = {
        "scenario": "conveyor_liftoff",
        "design": conveyor.as_meta(),
        **conveyor.control_meta(),
        "equilibrium_current": conveyor.equilibrium_current,
        "reference": reference,
        "summary_window": (t_up[1] + 1.0, t_down[0]),
        "title": f"Conveyor lift-off, {conveyor.mass:g} kg",
    }
    if dt is None:
        dt = rk4_step(model, t_end=t_end) if method == "rk4" else 1e-3
    result = simulate(
        model,
        t_end=t_end,
        dt=dt,
        output_rate=output_rate,
        method=method,
        rtol=rtol,
        atol=atol,
        meta=meta,
    )
    if caught and isinstance(getattr(result, "warnings", None), list):
        result.warnings = [*(str(w.message) for w in caught), *result.warnings]
    return result
