"""The EMS urban car's parameters: a TOML file read into frozen dataclasses, checked key by key.

:func:`load_vehicle` reads a vehicle file (default: the packaged ``ems_urban_car.toml``, the
seed-000 car of issue #10) with :mod:`tomllib`, applies dotted-key overrides
(``{"car.n_bogies": 5}``), checks every value and returns a :class:`VehicleParams`. Every
refusal is an :class:`~maglev.InvalidParameterError` whose message names the file and the
dotted key, in the format ``"<file>: <section>.<key> = <value>: must be <range> [unit]"``.
The parameters, their units, defaults and origins are tabled in ``docs/vehicle_parameters.md``.

All values are SI (m, kg, N, s, A, V, Ω, rad). Heights are measured upwards from the rail
faces; positions along the car (x) from the car centre, forwards.
"""

from __future__ import annotations

import difflib
import importlib.resources
import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from maglev._maglev import InvalidParameterError
from maglev._validate import count, finite, label, non_negative, positive, refuse, show

__all__ = [
    "DEFAULT_VEHICLE_FILE",
    "STANDARD_GRAVITY",
    "AirSpringParams",
    "AntiRollBeamParams",
    "CarParams",
    "ControlParams",
    "MagnetParams",
    "PropulsionParams",
    "SideFrameParams",
    "TractionRodParams",
    "VehicleParams",
    "load_vehicle",
]

DEFAULT_VEHICLE_FILE = importlib.resources.files("maglev") / "data" / "ems_urban_car.toml"
"""The packaged parameter file of the seed-000 EMS urban car (a ``Traversable``)."""

STANDARD_GRAVITY = 9.80665
"""Standard gravity [m/s²] (the models' default), for :attr:`VehicleParams.magnet_load`."""

OPTIONAL_DEFAULTS: dict[str, Any] = {
    "car.name": "ems_urban",
    "car.n_bogies": 4,
    "car.body_inertia": None,  # None: a uniform box of car.body_size
    "magnet.table": "ems_u_magnet",
    "control.sample_period": None,  # None: continuous control
}
"""The optional keys and the value used when a file leaves them out (every other key is
required); an override to ``None`` also restores the default."""

MAX_NOMINAL_GAP = 0.05
"""Upper bound [m] on ``magnet.nominal_gap`` (a sanity bound: the force table's own range,
6–14 mm for ``ems_u_magnet``, is checked by the builder)."""


# ---- checks ------------------------------------------------------------------------------------
Check = Callable[[str, Any, str], Any]


def _positive(name: str, value, unit: str) -> float:
    return positive(name, value, unit)


def _non_negative(name: str, value, unit: str) -> float:
    return non_negative(name, value, unit)


def _real(name: str, value, unit: str) -> float:
    return finite(name, value, unit)


def _text(name: str, value, unit: str) -> str:
    return label(name, value)


def _count(minimum: int) -> Check:
    def check(name: str, value, unit: str) -> int:
        return count(name, value, minimum)

    return check


def _up_to(high: float, *, zero: bool = False) -> Check:
    """A positive (``zero``: non-negative) number at most ``high`` [its unit]: the sanity
    bound of a vehicle's length, mass or stiffness (beyond it the model's own limits would
    refuse it under a derived name)."""

    def check(name: str, value, unit: str) -> float:
        return (non_negative if zero else positive)(name, value, unit, high=high)

    return check


def _height(name: str, value, unit: str) -> float:
    return finite(name, value, unit, magnitude=10.0)


def _gap(name: str, value, unit: str) -> float:
    return positive(name, value, unit, high=MAX_NOMINAL_GAP)


def _vector(size: int, element: Check) -> Check:
    """``size`` numbers (a TOML array, a list, a tuple or a 1-D NumPy array), each checked by
    ``element`` as ``name[i]``; returned as a tuple of floats."""

    def check(name: str, value, unit: str) -> tuple[float, ...]:
        if type(value).__module__ == "numpy" and getattr(value, "ndim", 0) == 1:
            value = value.tolist()
        if isinstance(value, str | bytes) or not isinstance(value, list | tuple):
            raise refuse(name, value, f"an array of {size} real numbers", unit, wrong_type=True)
        if len(value) != size:
            raise refuse(name, value, f"an array of {size} real numbers, not {len(value)}", unit)
        return tuple(element(f"{name}[{i}]", v, unit) for i, v in enumerate(value))

    return check


Q_UNITS = ("1/m²", "s²/m²", "1/A²")
"""Units of the LQR state weights ``control.q``: gap error, gap rate, current."""


def _q_weights(name: str, value, unit: str) -> tuple[float, ...]:
    """Three weights, each ≥ 0 in its own unit, the gap weight > 0."""
    _vector(3, _real)(name, value, unit)  # shape and type
    return tuple(
        (positive if i == 0 else non_negative)(f"{name}[{i}]", v, Q_UNITS[i])
        for i, v in enumerate(value)
    )


def _param(unit: str, check: Check):
    """A dataclass field carrying its unit and its check (read by the loader and the tests)."""
    return field(metadata={"unit": unit, "check": check})


# ---- the sections ------------------------------------------------------------------------------
@dataclass(frozen=True)
class CarParams:
    """The car body and the bogie layout (section ``[car]``)."""

    name: str = _param("", _text)
    """The vehicle's name [-]; optional, default ``"ems_urban"``."""
    n_bogies: int = _param("", _count(1))
    """Bogies under the car (integer ≥ 1) [-]; optional, default 4 [a]."""
    bogie_pitch: float = _param("m", _up_to(100.0))
    """Spacing of the bogie centres along the car [m]; 3.0 [d] (4 bogies under 12 m)."""
    body_mass: float = _param("kg", _up_to(1.0e7))
    """Car-body mass without the side frames [kg]; 18 800 [d] (26 t − 8 × 900 kg)."""
    body_size: tuple[float, float, float] = _param("m", _vector(3, _up_to(100.0)))
    """Length, width, height of the body's box [m]; (12.0, 2.7, 2.5) [p]. The length is the
    car's length for the bogie layout; all three give the default inertia."""
    body_inertia: tuple[float, float, float] | None = _param("kg·m²", _vector(3, _up_to(1.0e10)))
    """Principal moments (Ixx, Iyy, Izz) about the body's centre of mass [kg·m²]; optional,
    default ``None``: a uniform box of ``body_size`` (:attr:`VehicleParams.body_inertia_diag`)."""
    body_cg_height: float = _param("m", _up_to(10.0))
    """Height of the body's centre of mass above the rail faces [m]; 1.0 [a]."""


@dataclass(frozen=True)
class SideFrameParams:
    """One side frame (module): the left or right half of a bogie (section ``[side_frame]``)."""

    structure_mass: float = _param("kg", _up_to(1.0e6))
    """Mass of the module without its LIM [kg]; 500 [a] (a 900 kg module = 500 + 400 kg LIM)."""
    lim_mass: float = _param("kg", _up_to(1.0e6, zero=True))
    """Mass of the module's linear induction motor [kg]; 400 [a]."""
    length: float = _param("m", _up_to(100.0))
    """Length of the module along the track [m]; 2.8 [a]."""
    size: tuple[float, float, float] = _param("m", _vector(3, _up_to(100.0)))
    """Length, width, height of the module's box, for its inertia [m]; (2.8, 0.3, 0.4) [a]."""
    cg_height: float = _param("m", _height)
    """Height of the module's centre of mass above the rail faces [m]; −0.15 [a] (below the
    rail faces: the module hangs under the rail)."""
    magnets: int = _param("", _count(1))
    """Magnets per side frame (integer ≥ 1) [-]; 2 [a] (front and rear halves)."""
    track_gauge: float = _param("m", _up_to(10.0))
    """Lateral distance of the left and right magnet centre lines [m]; 1.85 [p]."""


@dataclass(frozen=True)
class AntiRollBeamParams:
    """Anti-roll beams: each couples a bogie's left and right side frames in their relative
    roll (section ``[anti_roll_beam]``)."""

    count: int = _param("", _count(0))
    """Beams per bogie (integer ≥ 0) [-]; 4 [s]."""
    stiffness: float = _param("N·m/rad", _up_to(1.0e12))
    """Torsional stiffness of each beam [N·m/rad]; 2.0e6 [a]."""
    damping: float = _param("N·m·s/rad", _up_to(1.0e12, zero=True))
    """Torsional damping of each beam [N·m·s/rad]; 2.0e3 [a]."""


@dataclass(frozen=True)
class AirSpringParams:
    """Air springs between the side frames and the car body (section ``[air_spring]``)."""

    count: int = _param("", _count(1))
    """Air springs per side frame (integer ≥ 1) [-]; 2 [d] (4 per bogie [s])."""
    vertical_stiffness: float = _param("N/m", _up_to(1.0e12))
    """Vertical stiffness of each spring [N/m]; 8.0e4 [d] (body bounce ≈ 1.3 Hz on 16)."""
    vertical_damping: float = _param("N·s/m", _up_to(1.0e12, zero=True))
    """Vertical damping of each spring [N·s/m]; 3.0e3 [a]."""
    lateral_stiffness: float = _param("N/m", _up_to(1.0e12))
    """Lateral stiffness of each spring [N/m]; 6.0e4 [a]."""
    lateral_damping: float = _param("N·s/m", _up_to(1.0e12, zero=True))
    """Lateral damping of each spring [N·s/m]; 3.0e3 [a]."""
    height: float = _param("m", _up_to(10.0))
    """Vertical distance from the side-frame seat to the car-body seat [m]; 0.3 [a]."""


@dataclass(frozen=True)
class TractionRodParams:
    """Traction rods: longitudinal links between each bogie and the car body (section
    ``[traction_rod]``)."""

    count: int = _param("", _count(1))
    """Rods per bogie (integer ≥ 1) [-]; 2 [s]."""
    stiffness: float = _param("N/m", _up_to(1.0e12))
    """Axial stiffness of each rod [N/m]; 5.0e6 [a]."""
    damping: float = _param("N·s/m", _up_to(1.0e12, zero=True))
    """Axial damping of each rod [N·s/m]; 5.0e4 [a]."""
    length: float = _param("m", _positive)
    """Length of each rod between its joints [m]; 0.5 [a]."""


@dataclass(frozen=True)
class MagnetParams:
    """One levitation magnet and its chopper (section ``[magnet]``)."""

    pole_width: float = _param("m", _up_to(1.0))
    """Width of each of the two pole faces [m]; 0.028 [a]."""
    pole_length: float = _param("m", _up_to(10.0))
    """Length of the magnet along the track [m]; 1.3 [a] (at most side_frame.length /
    side_frame.magnets)."""
    segments: int = _param("", _count(1))
    """Force segments per magnet along its length (integer ≥ 1) [-]; 4 [a]."""
    turns: float = _param("", _positive)
    """Coil turns [-]; 450 [d] (16 kN at 25 A, 10 mm for the sheet's l = 1.46 m)."""
    nominal_gap: float = _param("m", _gap)
    """Nominal air gap [m]; 0.010 [s]; must be in (0, 0.05] here (the table's range is the
    builder's check)."""
    resistance: float = _param("Ω", _positive)
    """Coil resistance [Ω]; 1.0 [p]."""
    supply_voltage: float = _param("V", _positive)
    """Chopper supply (DC bus) voltage, the bound on the coil voltage [V]; 330 [p]."""
    current_limit: float = _param("A", _positive)
    """Largest coil current [A]; 55 [s] (the measured table's top; the chopper's 120 A peak
    lasts 10 s only)."""
    table: str = _param("", _text)
    """The force table: a packaged name or a file the builder reads [-]; optional, default
    ``"ems_u_magnet"``."""


@dataclass(frozen=True)
class ControlParams:
    """LQR gap control of each magnet's voltage-driven corner model (section ``[control]``)."""

    q: tuple[float, float, float] = _param("1/m², s²/m², 1/A²", _q_weights)
    """State weights on the gap error [1/m²], gap rate [s²/m²] and current [1/A²]; (1e8, 1e3,
    1.0) [a]. Each ≥ 0, the gap weight > 0."""
    r: float = _param("1/V²", _positive)
    """Weight on the coil voltage [1/V²]; 1e-3 [a]."""
    sample_period: float | None = _param("s", _positive)
    """Controller sample period [s]; optional, default ``None``: continuous control."""


@dataclass(frozen=True)
class PropulsionParams:
    """The LIM speed loops: each side frame's thrust is a PD on its position and speed error
    relative to the prescribed motion along the track (section ``[propulsion]``)."""

    frequency: float = _param("Hz", _positive)
    """Natural frequency of the speed loop [Hz]; 0.5 [a]."""
    damping_ratio: float = _param("", _positive)
    """Damping ratio of the speed loop [-]; 1.0 [a]."""


SECTIONS: dict[str, type] = {
    "car": CarParams,
    "side_frame": SideFrameParams,
    "anti_roll_beam": AntiRollBeamParams,
    "air_spring": AirSpringParams,
    "traction_rod": TractionRodParams,
    "magnet": MagnetParams,
    "control": ControlParams,
    "propulsion": PropulsionParams,
}
"""The file's sections, in order, and the dataclass each is read into."""


def parameter_keys() -> list[str]:
    """Every parameter as ``"section.key"``, in file order."""
    return [f"{s}.{f.name}" for s, cls in SECTIONS.items() for f in fields(cls)]


def parameter_unit(key: str) -> str:
    """The unit of the parameter ``"section.key"`` (``""`` for counts and names)."""
    section, name = key.split(".", 1)
    return next(f.metadata["unit"] for f in fields(SECTIONS[section]) if f.name == name)


# ---- the whole vehicle -------------------------------------------------------------------------
@dataclass(frozen=True)
class VehicleParams:
    """Every parameter of one EMS car, by section, and the derived quantities a builder needs.

    Build one with :func:`load_vehicle` (a TOML file) or :meth:`from_dict`; change values with
    :meth:`replace`. Equality compares the parameters, not :attr:`source`.
    """

    car: CarParams
    """Car body and bogie layout."""
    side_frame: SideFrameParams
    """One side frame (module)."""
    anti_roll_beam: AntiRollBeamParams
    """The anti-roll beams of a bogie."""
    air_spring: AirSpringParams
    """The air springs of a side frame."""
    traction_rod: TractionRodParams
    """The traction rods of a bogie."""
    magnet: MagnetParams
    """One magnet and its chopper."""
    control: ControlParams
    """The gap controller of each magnet."""
    propulsion: PropulsionParams
    """The LIM speed loops."""
    source: str = field(default="<dict>", compare=False)
    """Where the parameters came from: the file's path, or ``"<dict>"``."""

    # -- construction --
    @classmethod
    def from_dict(
        cls, data: Mapping[str, Mapping[str, Any]], source: str = "<dict>"
    ) -> VehicleParams:
        """Parameters from nested mappings ``{section: {key: value}}`` (what :mod:`tomllib`
        returns), checked as a file is; ``source`` names them in messages (a path is shown by
        its file name)."""
        return _build(data, source, None)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """``{section: {key: value}}`` with lists for arrays and the unset optional keys left
        out: :meth:`from_dict` of it gives back equal parameters."""
        out: dict[str, dict[str, Any]] = {}
        for section in SECTIONS:
            part = getattr(self, section)
            table: dict[str, Any] = {}
            for f in fields(part):
                value = getattr(part, f.name)
                if value is None:
                    continue
                table[f.name] = list(value) if isinstance(value, tuple) else value
            out[section] = table
        return out

    def to_toml(self) -> str:
        """The parameters as TOML text (what :func:`load_vehicle` reads back), without the
        comments of the packaged file."""
        lines: list[str] = [f"# vehicle parameters (from {self.source})"]
        for section, table in self.to_dict().items():
            lines += ["", f"[{section}]"]
            lines += [f"{key} = {_toml_value(value)}" for key, value in table.items()]
        return "\n".join(lines) + "\n"

    def replace(self, overrides: Mapping[str, Any]) -> VehicleParams:
        """New parameters with ``overrides`` applied: dotted keys to values,
        ``{"car.n_bogies": 5, "magnet.segments": 2}`` (``None`` restores an optional key's
        default), checked as a file is."""
        return _build(self.to_dict(), self.source, overrides)

    # -- counts --
    @property
    def file_label(self) -> str:
        """How error messages name the source: the file's name, or ``"<dict>"``."""
        return _file_label(self.source)

    @property
    def n_bogies(self) -> int:
        """Bogies under the car [-]."""
        return self.car.n_bogies

    @property
    def n_side_frames(self) -> int:
        """Side frames (modules) of the car: two per bogie [-]."""
        return 2 * self.car.n_bogies

    @property
    def n_magnets(self) -> int:
        """Magnets of the car [-]."""
        return self.n_side_frames * self.side_frame.magnets

    @property
    def n_segments(self) -> int:
        """Magnet force segments of the car [-]."""
        return self.n_magnets * self.magnet.segments

    @property
    def n_air_springs(self) -> int:
        """Air springs of the car [-]."""
        return self.n_side_frames * self.air_spring.count

    @property
    def n_anti_roll_beams(self) -> int:
        """Anti-roll beams of the car [-]."""
        return self.car.n_bogies * self.anti_roll_beam.count

    @property
    def n_traction_rods(self) -> int:
        """Traction rods of the car [-]."""
        return self.car.n_bogies * self.traction_rod.count

    # -- masses --
    @property
    def side_frame_mass(self) -> float:
        """Mass of one side frame with its LIM [kg]."""
        return self.side_frame.structure_mass + self.side_frame.lim_mass

    @property
    def total_mass(self) -> float:
        """Mass of the car: body plus all side frames [kg] (26 000 for the default)."""
        return self.car.body_mass + self.n_side_frames * self.side_frame_mass

    @property
    def magnet_load(self) -> float:
        """The car's weight shared equally by its magnets [N] (≈ 15.94 kN for the default)."""
        return self.total_mass * STANDARD_GRAVITY / self.n_magnets

    @property
    def body_inertia_diag(self) -> tuple[float, float, float]:
        """Principal moments (Ixx, Iyy, Izz) of the body [kg·m²]: ``car.body_inertia`` if
        given, else a uniform box of ``car.body_size``."""
        if self.car.body_inertia is not None:
            return self.car.body_inertia
        return _box(self.car.body_mass, self.car.body_size)

    @property
    def side_frame_inertia_diag(self) -> tuple[float, float, float]:
        """Principal moments (Ixx, Iyy, Izz) of one side frame with its LIM [kg·m²]: a uniform
        box of ``side_frame.size`` with :attr:`side_frame_mass`."""
        return _box(self.side_frame_mass, self.side_frame.size)

    @property
    def body_bounce_frequency(self) -> float:
        """Car-body bounce frequency on the air springs' vertical stiffness [Hz] (side frames
        held): ``sqrt(n_air_springs·k/m_body)/(2π)``, ≈ 1.31 for the default."""
        k = self.n_air_springs * self.air_spring.vertical_stiffness
        return math.sqrt(k / self.car.body_mass) / (2.0 * math.pi)

    # -- layout --
    @property
    def bogie_positions(self) -> tuple[float, ...]:
        """x of each bogie centre from the car centre, front first [m]: ``bogie_pitch``
        apart, symmetric about 0."""
        n, pitch = self.car.n_bogies, self.car.bogie_pitch
        return tuple(((n - 1) / 2.0 - k) * pitch for k in range(n))

    @property
    def magnet_positions(self) -> tuple[float, ...]:
        """x of each magnet centre from its side frame's centre, front first [m]: the module
        in equal parts, one magnet centred on each."""
        n, length = self.side_frame.magnets, self.side_frame.length
        return tuple(((n - 1) / 2.0 - k) * length / n for k in range(n))

    @property
    def segment_positions(self) -> tuple[float, ...]:
        """x of each force segment's centre from its magnet's centre, front first [m]: the
        magnet's ``pole_length`` in equal parts."""
        n, length = self.magnet.segments, self.magnet.pole_length
        return tuple(((n - 1) / 2.0 - k) * length / n for k in range(n))

    @property
    def lateral_positions(self) -> tuple[float, float]:
        """y of the left and right magnet centre lines from the car's centre line [m]:
        ``±track_gauge/2``, left (+y) first."""
        half = self.side_frame.track_gauge / 2.0
        return (half, -half)


def _box(mass: float, size: tuple[float, float, float]) -> tuple[float, float, float]:
    a, b, c = size
    return (
        mass * (b * b + c * c) / 12.0,
        mass * (a * a + c * c) / 12.0,
        mass * (a * a + b * b) / 12.0,
    )


def _toml_value(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


# ---- loading -----------------------------------------------------------------------------------
def load_vehicle(
    path: str | Path | None = None, *, overrides: Mapping[str, Any] | None = None
) -> VehicleParams:
    """Read a vehicle parameter file into checked :class:`VehicleParams`.

    ``path``: a TOML file; default ``None``, the packaged :data:`DEFAULT_VEHICLE_FILE` (the
    seed-000 EMS urban car). ``overrides``: dotted keys to values applied before the checks,
    e.g. ``{"car.n_bogies": 5, "side_frame.magnets": 3}``; ``None`` restores an optional key's
    default. Raises FileNotFoundError for a missing file and InvalidParameterError, naming the
    file and the key, for invalid TOML, an unknown, missing or invalid key.
    """
    if path is None:
        source, raw = str(DEFAULT_VEHICLE_FILE), DEFAULT_VEHICLE_FILE.read_bytes()
    else:
        source = str(path)
        try:
            raw = Path(path).read_bytes()
        except FileNotFoundError as err:
            raise FileNotFoundError(
                err.errno, f"vehicle parameter file {source}: not found", source
            ) from None
    name = _file_label(source)
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise InvalidParameterError(f"{name}: not UTF-8 text ({err})") from None
    except tomllib.TOMLDecodeError as err:
        raise InvalidParameterError(f"{name}: not valid TOML: {err}") from err
    return _build(data, source, overrides)


def _file_label(source: str) -> str:
    return source if source.startswith("<") else Path(source).name


def _known(names) -> str:
    return ", ".join(names)


def _unknown(where: str, key: str, section: str | None) -> InvalidParameterError:
    """``<file>: section.key is not a parameter (known: …)`` with the closest name."""
    if section is None:
        options = list(SECTIONS)
        text = f"{where}: [{key}] is not a section (known: {_known(options)})"
    else:
        options = [f.name for f in fields(SECTIONS[section])]
        text = f"{where}: {section}.{key} is not a parameter (known: {_known(options)})"
    elsewhere = (
        [s for s, cls in SECTIONS.items() if key in {f.name for f in fields(cls)}]
        if section is not None
        else []
    )
    close = difflib.get_close_matches(key, options, n=1)
    if elsewhere:
        text += f"; {key} is a parameter of [{elsewhere[0]}]"
    elif close:
        text += f"; did you mean {close[0] if section is None else f'{section}.{close[0]}'}?"
    return InvalidParameterError(text)


def _name(where: str, dotted: str, overridden: set[str]) -> str:
    """A value's name in messages: ``<file>: section.key`` (``<file> (override): …`` for a
    value given in ``overrides``)."""
    return f"{where} (override): {dotted}" if dotted in overridden else f"{where}: {dotted}"


def _build(data, source: str, overrides: Mapping[str, Any] | None) -> VehicleParams:
    where = _file_label(source)
    if not isinstance(data, Mapping):
        raise refuse(where, data, "a mapping of sections", wrong_type=True)
    tables: dict[str, dict[str, Any]] = {}
    for section, table in data.items():
        if section not in SECTIONS:
            raise _unknown(where, str(section), None)
        if not isinstance(table, Mapping):
            raise refuse(f"{where}: {section}", table, "a table ([section])", wrong_type=True)
        known = {f.name for f in fields(SECTIONS[section])}
        for key in table:
            if key not in known:
                raise _unknown(where, str(key), section)
        tables[section] = dict(table)
    overridden = _apply(tables, where, overrides)

    parts: dict[str, Any] = {}
    for section, cls in SECTIONS.items():
        if section not in tables:
            raise InvalidParameterError(f"{where}: [{section}] is missing (a required section)")
        table = tables[section]
        values: dict[str, Any] = {}
        for f in fields(cls):
            dotted = f"{section}.{f.name}"
            unit = f.metadata["unit"]
            value = table.get(f.name)
            if value is None:
                what = unit or ("an integer" if f.type == "int" else "a string")
                if dotted not in OPTIONAL_DEFAULTS:
                    if dotted in overridden:  # an override to None of a required key
                        raise InvalidParameterError(
                            f"{where} (override): {dotted} = None: a required key has no"
                            f" default ({what})"
                        )
                    raise InvalidParameterError(f"{where}: {dotted} is missing (required, {what})")
                value = OPTIONAL_DEFAULTS[dotted]
                if value is None:
                    values[f.name] = None
                    continue
            name = _name(where, dotted, overridden)
            values[f.name] = f.metadata["check"](name, value, unit)
        parts[section] = cls(**values)
    params = VehicleParams(**parts, source=source)
    _cross_check(params, where, overridden)
    return params


def _apply(tables: dict[str, dict[str, Any]], where: str, overrides) -> set[str]:
    """Put ``overrides`` (dotted keys) into ``tables``; the set of the keys overridden."""
    if overrides is None:
        return set()
    if not isinstance(overrides, Mapping):
        raise refuse(
            f"{where}: overrides",
            overrides,
            "a mapping of 'section.key' to values",
            wrong_type=True,
        )
    done: set[str] = set()
    for dotted, value in overrides.items():
        parts = dotted.split(".") if isinstance(dotted, str) else []
        if len(parts) != 2 or not all(parts):
            raise InvalidParameterError(
                f"{where}: overrides key {dotted!r}: must be 'section.key' (e.g. 'car.n_bogies')"
            )
        section, key = parts
        if section not in SECTIONS:
            raise _unknown(where, section, None)
        if key not in {f.name for f in fields(SECTIONS[section])}:
            raise _unknown(where, key, section)
        tables.setdefault(section, {})[key] = value
        done.add(dotted)
    return done


def _cross_check(p: VehicleParams, where: str, overridden: set[str]) -> None:
    """The checks between keys; each names the key it reports and the bound's origin."""

    def name(dotted: str) -> str:
        return _name(where, dotted, overridden)

    car, frame, magnet = p.car, p.side_frame, p.magnet
    # the magnets of a side frame fit along it
    room = frame.length / frame.magnets
    if magnet.pole_length > room * (1.0 + 1e-12):
        raise refuse(
            name("magnet.pole_length"),
            magnet.pole_length,
            f"<= side_frame.length / side_frame.magnets = {room:g}",
            "m",
        )
    # neighbouring modules do not overlap
    if car.bogie_pitch < frame.length * (1.0 - 1e-12):
        raise refuse(
            name("car.bogie_pitch"),
            car.bogie_pitch,
            f">= side_frame.length = {frame.length:g}",
            "m",
        )
    # the end bogies' centres lie within the car's ends (modules overhang by half at most)
    length = car.body_size[0]
    if car.n_bogies > 1 and (car.n_bogies - 1) * car.bogie_pitch > length * (1.0 + 1e-12):
        most = length / (car.n_bogies - 1)
        key = "car.n_bogies" if "car.n_bogies" in overridden else "car.bogie_pitch"
        value = car.n_bogies if key == "car.n_bogies" else car.bogie_pitch
        raise refuse(
            name(key),
            value,
            f"such that (car.n_bogies - 1) × car.bogie_pitch <= car.body_size[0] = {length:g} m"
            f" (end bogie centres within the car; bogie_pitch <= {most:g} m for"
            f" {car.n_bogies} bogies)",
        )
    # the two poles of a magnet fit within the gauge
    if frame.track_gauge <= 2.0 * magnet.pole_width:
        raise refuse(
            name("side_frame.track_gauge"),
            frame.track_gauge,
            f"> 2 × magnet.pole_width = {2.0 * magnet.pole_width:g}",
            "m",
        )
    # the supply holds the current limit in steady state
    held = magnet.supply_voltage / magnet.resistance
    if magnet.current_limit >= held:
        raise refuse(
            name("magnet.current_limit"),
            magnet.current_limit,
            f"< magnet.supply_voltage / magnet.resistance = {held:g}",
            "A",
        )
    # a rigid body's principal moments obey the triangle inequality
    inertia = car.body_inertia
    if inertia is not None:
        a, b, c = inertia
        if a > (b + c) * (1 + 1e-12) or b > (a + c) * (1 + 1e-12) or c > (a + b) * (1 + 1e-12):
            raise InvalidParameterError(
                f"{name('car.body_inertia')} = {show(list(inertia))}: must satisfy the triangle"
                " inequality (each moment <= the sum of the other two) [kg·m²]"
            )
