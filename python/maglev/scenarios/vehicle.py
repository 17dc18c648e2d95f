"""The EMS urban car of seed 000 on its curved, canted, rough and flexible guideway (seed 000
Table 1): 370 m tangent, 60 m clothoid with the cant ramped to 4°, an 800 m-radius curve,
80 km/h, random roughness of ±5 mm peak on each rail, and simply supported 25 m spans.

:func:`vehicle_curve` runs one magnet model (``"table"`` or ``"linear"``) and returns a
:class:`maglev.Result` with the per-magnet channels, the span deflections, the car-body
accelerations and the sections of the guideway in ``meta``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from maglev._maglev import InvalidParameterError
from maglev._validate import bounded, choice, count, non_negative, positive
from maglev._validate import seed as checked_seed
from maglev.guideway.alignment import Alignment, Arc, Clothoid, Tangent
from maglev.guideway.irregularity import GermanPsd, Profile, synthesise
from maglev.guideway.spans import MAX_SPAN_MODES, MAX_SPANS, Spans, prescribed_deflection
from maglev.model import TrackRail
from maglev.result import Result, quaternion_to_matrix
from maglev.simulation import simulate
from maglev.vehicles.ems import EmsVehicle, build_vehicle
from maglev.vehicles.params import VehicleParams, load_vehicle

__all__ = [
    "SPAN_MODELS",
    "seed000_alignment",
    "roughness_profiles",
    "VehicleCurveSetup",
    "vehicle_curve",
    "vehicle_curve_setup",
    "vehicle_model",
]

SPAN_MODELS = ("interactive", "prescribed", "rigid")
"""How the guideway bends: ``"interactive"`` spans (modal states loaded by the magnets),
a ``"prescribed"`` half-sine sag per span, or a ``"rigid"`` guideway."""

ROUGHNESS_SPACING = 0.05
"""Sample spacing of the roughness profiles [m] (wavelengths down to 0.5 m, ten samples
each)."""

ROUGHNESS_BAND = (2.0 * math.pi / 100.0, 2.0 * math.pi / 0.5)
"""Wavenumber band of the roughness [rad/m]: wavelengths 0.5–100 m."""

ROUGHNESS_PSD = GermanPsd(A=4.032e-7, omega_c=0.8246, omega_r=0.0206)
"""Default roughness spectrum: the German form with the literature's low-disturbance rail
values (corners at 7.6 m and 305 m wavelength; ``A Ω_c²/Ω⁴`` at short wavelengths)."""

ROUGHNESS_FADE = 20.0
"""Length [m] over which the roughness (and a prescribed sag) fades in ahead of the car's
front at t = 0 (the run starts at the trim on a smooth, level rail)."""

START = 7.0
"""Track coordinate of the default car's centre at t = 0 [m] (its rear magnets then lie over
s > 0); a longer car starts half a metre past its rear end."""


def start_of(params: VehicleParams) -> float:
    """Track coordinate [m] of the car centre at t = 0: :data:`START`, or for a car longer
    than the default, its half length (to the rear end of the last side frame) + 0.5 m."""
    return max(START, _reach(params) + 0.5)


def _reach(params: VehicleParams) -> float:
    return float(np.max(np.abs(params.bogie_positions))) + params.side_frame.length / 2


def seed000_alignment(
    *,
    tangent: float = 370.0,
    transition: float = 60.0,
    radius: float = 800.0,
    arc: float = 150.0,
    cant_deg: float = 4.0,
    direction: str = "left",
) -> Alignment:
    """Seed 000's guideway: ``tangent`` [m], a clothoid of ``transition`` [m] that ramps
    the curvature to 1/``radius`` and the cant to ``cant_deg`` [°] (the outer rail raised),
    and an arc of ``arc`` [m] (defaults: 370 m, 60 m, 800 m, 150 m, 4°, turning left)."""
    positive("tangent", tangent, "m")
    positive("transition", transition, "m")
    positive("radius", radius, "m")
    positive("arc", arc, "m")
    non_negative("cant_deg", cant_deg, "°")
    direction = choice("direction", direction, ("left", "right"))
    kappa = (1.0 if direction == "left" else -1.0) / radius
    # Positive cant raises the left rail: a left curve raises the right (outer) one.
    cant = -math.copysign(math.radians(cant_deg), kappa)
    return Alignment(
        [
            Tangent(tangent),
            Clothoid(transition, 0.0, kappa, 0.0, cant),
            Arc(arc, kappa, cant),
        ]
    )


def _fade(s: np.ndarray, start: float) -> np.ndarray:
    """The raised-cosine fade-in from 0 at ``start`` [m] to 1 at ``start`` +
    :data:`ROUGHNESS_FADE` (0 before ``start``)."""
    ramp = np.clip((s - start) / ROUGHNESS_FADE, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(math.pi * ramp))


def roughness_profiles(
    length: float, *, peak: float, seed: int, psd: Any = None, fade_start: float = 0.0
) -> dict[str, Profile]:
    """Independent left and right vertical roughness profiles [m] over [0, ``length``]:
    synthesised from ``psd`` (default :data:`ROUGHNESS_PSD`) over wavelengths 0.5–100 m,
    zero before ``fade_start`` [m] (the car's front at t = 0 in :func:`vehicle_curve`) and
    faded in from there over the first :data:`ROUGHNESS_FADE` m and scaled so that the larger
    |z| of each rail is ``peak`` [m] (seed 000 Table 1: ±5 mm peak)."""
    psd = psd or ROUGHNESS_PSD
    out = {}
    for side, child in zip(("left", "right"), np.random.SeedSequence(seed).spawn(2), strict=True):
        raw = synthesise(
            psd,
            length,
            ROUGHNESS_SPACING,
            ROUGHNESS_BAND,
            seed=np.random.default_rng(child),
        )
        z = raw.z * _fade(raw.s, fade_start)
        largest = float(np.max(np.abs(z)))
        out[side] = Profile(raw.s, z * (peak / largest) if largest > 0.0 else z)
    return out


def vehicle_model(
    params: VehicleParams,
    alignment: Alignment,
    *,
    magnet_model: str,
    speed: float,
    profiles: dict[str, Profile] | None,
    spans: Spans | None,
) -> tuple[Any, EmsVehicle]:
    """The compiled model of the car on ``alignment`` (rails at ±gauge/2 with ``profiles``,
    on ``spans`` if given) and the vehicle; the car centre starts at :func:`start_of`."""
    vehicle = build_vehicle(params, magnet_model=magnet_model, start=start_of(params), speed=speed)
    b = vehicle.builder
    b.guideway = alignment
    profiles = profiles or {}
    span_name = None
    if spans is not None:
        b.add(spans)
        span_name = spans.name
    for side, y in zip(("left", "right"), params.lateral_positions, strict=True):
        b.add(TrackRail(side, lateral=y, vertical_profile=profiles.get(side), spans=span_name))
    return b.build(), vehicle


def _sections(alignment: Alignment) -> list[dict[str, Any]]:
    names = {Tangent: "tangent", Clothoid: "clothoid", Arc: "curve"}
    out, start = [], 0.0
    for section in alignment.sections:
        end = start + section.length
        out.append({"name": names[type(section)], "start": start, "end": end})
        start = end
    return out


def _body_acceleration(result: Result, body: str, gravity: float) -> np.ndarray:
    """The car body's specific force in its own axes less its value at rest (0, 0, g)
    [m/s²] (n, 3): what an accelerometer on the body reads, gravity's 1 g removed."""
    data = result.bodies[body]
    rot = quaternion_to_matrix(data["quaternion"])  # body → world
    specific = data["acceleration"] + np.array([0.0, 0.0, gravity])
    local = np.einsum("nji,nj->ni", rot, specific)
    return local - np.array([0.0, 0.0, gravity])


@dataclass
class VehicleCurveSetup:
    """A curve run made ready: see :func:`vehicle_curve_setup`.

    Attributes
    ----------
    model : maglev.Model
        The compiled car on its guideway.
    vehicle : maglev.vehicles.EmsVehicle
        The car (names, trim, law).
    y0 : numpy.ndarray
        Trimmed start state.
    t_end : float
        End of the run [s].
    speed : float
        Running speed [m/s].
    start : float
        Track coordinate of the car centre at t = 0 [m].
    span_row : maglev.guideway.Spans or None
        The interactive spans, if any.
    meta : dict
        The run's ``meta`` (see :func:`vehicle_curve`).
    """

    model: Any
    vehicle: EmsVehicle
    y0: np.ndarray
    t_end: float
    speed: float
    start: float
    span_row: Spans | None
    meta: dict


def _start_on_spans(model, car: EmsVehicle, spans: Spans, start: float, y: np.ndarray) -> None:
    """Starts the car on the spans' static sag under it: every span's modal coordinates at
    the static solution under the magnets' trim forces (one per segment, at the car's start
    on a tangent), every side frame lowered and pitched to the least-squares line of the
    sag under its segments, the car body to the line of its side frames. Writes into ``y``."""
    p = car.params
    names = list(model.state_names)
    index = {name: k for k, name in enumerate(names)}
    segments = np.asarray(p.segment_positions)
    per_segment = car.trim.load / len(segments)
    stations = start + car.magnet_offsets[:, :1] + segments[None, :]  # (magnets, segments)
    q = spans.static_coordinates(stations.ravel(), per_segment)  # (count, modes)
    base = index[f"{spans.name}.0.q1"]
    for j in range(spans.count):
        first = base + 2 * spans.modes * j
        y[first : first + spans.modes] = q[j]
    sag = spans.deflection(y[None, :], names, stations.ravel())[0].reshape(stations.shape)
    lowered, frame_positions = [], []
    magnets_per_frame = p.side_frame.magnets
    frame_x = np.asarray(p.magnet_positions)[:, None] + segments[None, :]
    for f, frame in enumerate(car.side_frames):
        w = sag[f * magnets_per_frame : (f + 1) * magnets_per_frame].ravel()
        slope, offset = np.polyfit(frame_x.ravel(), -w, 1)
        y[index[f"{frame}.z"]] += offset
        # A pitch θ about y lowers the points ahead (x > 0): z(x) = offset − θ x.
        half = 0.5 * math.atan(-slope)
        y[index[f"{frame}.qw"]], y[index[f"{frame}.qy"]] = math.cos(half), math.sin(half)
        lowered.append(offset)
        frame_positions.append(p.bogie_positions[f // 2])
    # The body follows the least-squares line of its side frames (the air springs start
    # evenly loaded).
    slope, offset = np.polyfit(frame_positions, lowered, 1)
    y[index[f"{car.body_name}.z"]] += offset
    half = 0.5 * math.atan(-slope)
    y[index[f"{car.body_name}.qw"]], y[index[f"{car.body_name}.qy"]] = (
        math.cos(half),
        math.sin(half),
    )


def vehicle_curve_setup(
    magnet_model: str = "table",
    speed_kmh: float = 80.0,
    *,
    vehicle: VehicleParams | str | None = None,
    overrides: dict[str, Any] | None = None,
    alignment: Alignment | None = None,
    roughness_mm: float = 5.0,
    roughness_seed: int | None = 0,
    spans: str = "interactive",
    span_length: float = 25.0,
    bending_stiffness: float = 3.5e10,
    mass_per_length: float = 1.0e4,
    span_damping: float = 0.02,
    span_modes: int = 3,
    deflection_mm: float = 12.0,
    t_end: float | None = None,
) -> VehicleCurveSetup:
    """Everything :func:`vehicle_curve` runs, built and checked but not run: the model,
    the car, its trimmed start state, the end time and the run's ``meta`` (same parameters
    as :func:`vehicle_curve` but the integration settings)."""
    magnet_model = choice("magnet_model", magnet_model, ("table", "linear"))
    speed = positive("speed_kmh", speed_kmh, "km/h", high=600.0) / 3.6
    spans = choice("spans", spans, SPAN_MODELS)
    roughness = non_negative("roughness_mm", roughness_mm, "mm", high=50.0) * 1e-3
    if isinstance(vehicle, VehicleParams):
        params = vehicle.replace(overrides) if overrides else vehicle
    elif vehicle is None or isinstance(vehicle, str | os.PathLike):
        params = load_vehicle(vehicle, overrides=overrides)
    else:
        raise InvalidParameterError(
            f"vehicle = {vehicle!r}: must be maglev.vehicles.VehicleParams, the path of a "
            "vehicle TOML file, or None (the packaged car)"
        )
    if alignment is None:
        alignment = seed000_alignment()
    elif not isinstance(alignment, Alignment):
        raise InvalidParameterError(
            f"alignment = {alignment!r}: must be a maglev.guideway.Alignment or None"
        )
    length = float(alignment.length)
    reach = _reach(params)
    start = start_of(params)
    if start + reach >= length:
        raise InvalidParameterError(
            f"alignment.length = {length} m: must exceed {start + reach:g} m (the car, "
            f"±{reach:g} m about its centre at s = {start} m)"
        )
    travel = (length - reach - start) / speed
    if t_end is None:
        t_end = math.floor(travel * 100.0) / 100.0
        if t_end <= 0.0:
            raise InvalidParameterError(
                f"alignment.length = {length} m: too short for a run: the car's front would "
                f"leave it after {travel:.3g} s at {speed_kmh} km/h"
            )
    t_end = positive("t_end", t_end, "s")
    if t_end > travel:
        raise InvalidParameterError(
            f"t_end = {t_end} s: the car's front would leave the {length:g} m guideway at "
            f"{travel:.6g} s at {speed_kmh} km/h; must be <= {travel:.6g} s"
        )
    seed = checked_seed("roughness_seed", roughness_seed)
    front = start + reach
    profiles = (
        roughness_profiles(length, peak=roughness, seed=seed, fade_start=front)
        if roughness > 0
        else {}
    )
    span_row = None
    span_length = positive("span_length", span_length, "m", high=1.0e4)
    n_spans = int(length // span_length)
    if spans == "interactive":
        positive("bending_stiffness", bending_stiffness, "N·m²", high=1.0e16)
        positive("mass_per_length", mass_per_length, "kg/m", high=1.0e8)
        bounded("span_damping", span_damping, "", 0.0, 1.0, high_open=True)
        if n_spans > MAX_SPANS:
            raise InvalidParameterError(
                f"span_length = {span_length} m: must be >= {length / MAX_SPANS:g} m (the "
                f"{length:g} m guideway would need {n_spans} spans; at most {MAX_SPANS})"
            )
    if spans != "rigid" and n_spans < 1:
        raise InvalidParameterError(
            f"span_length = {span_length} m: must be <= the guideway's {length:g} m"
        )
    if spans == "interactive":
        span_row = Spans(
            "girder",
            0.0,
            span_length,
            n_spans,
            bending_stiffness,
            mass_per_length,
            damping_ratio=span_damping,
            modes=count("span_modes", span_modes, 1, MAX_SPAN_MODES),
        )
    elif spans == "prescribed":
        sag = non_negative("deflection_mm", deflection_mm, "mm", high=100.0) * 1e-3
        grid = np.arange(0.0, length + 0.5 * ROUGHNESS_SPACING, ROUGHNESS_SPACING)

        def sagged(side: str) -> Profile:
            # On the roughness's own grid, or a plain one without roughness.
            s = profiles[side].s if side in profiles else grid
            z = profiles[side].z if side in profiles else np.zeros_like(s)
            w = prescribed_deflection(
                s, first_support=0.0, length=span_length, amplitude=sag, count=n_spans
            )
            return Profile(s, z - w * _fade(s, front))

        profiles = {side: sagged(side) for side in ("left", "right")}
    model, car = vehicle_model(
        params,
        alignment,
        magnet_model=magnet_model,
        speed=speed,
        profiles=profiles,
        spans=span_row,
    )
    trim = car.trim
    y0 = car.initial_state(model)
    if span_row is not None:
        _start_on_spans(model, car, span_row, start, y0)
    meta = {
        "scenario": "vehicle_curve",
        "magnet_model": magnet_model,
        "speed": speed,
        "speed_kmh": float(speed_kmh),
        "sections": _sections(alignment),
        "total_mass": params.total_mass,
        "vehicle": params.to_dict(),
        "vehicle_source": params.source,
        "roughness_seed": seed,
        "roughness_peak": roughness,
        "spans": spans,
        "span_row": None if span_row is None else span_row.spec(),
        "trim": {
            "current": trim.current,
            "load": trim.load,
            "gap": trim.gap,
            "k_c": trim.k_c,
            "k_i": trim.k_i,
            "inductance": trim.inductance,
            "lateral_stiffness": trim.lateral_stiffness,
            "gains": {
                "k_gap": trim.gains.k_gap,
                "k_gap_rate": trim.gains.k_gap_rate,
                "k_current": trim.gains.k_current,
            },
        },
        "magnet_offsets": car.magnet_offsets,
        "title": f"EMS car, {magnet_model} magnets, {speed_kmh:g} km/h",
    }
    return VehicleCurveSetup(
        model=model,
        vehicle=car,
        y0=y0,
        t_end=float(t_end),
        speed=speed,
        start=start,
        span_row=span_row,
        meta=meta,
    )


def vehicle_curve(
    magnet_model: str = "table",
    speed_kmh: float = 80.0,
    *,
    dt: float = 1e-3,
    output_rate: float = 200.0,
    method: str = "rk4",
    **scenario: Any,
) -> Result:
    """The EMS car over seed 000's guideway: tangent run-in, clothoid and curve.

    Parameters
    ----------
    magnet_model : {"table", "linear"}
        ``"table"``: the packaged measured-like force table (saturation, U-rail guidance,
        flux linkage); ``"linear"``: seed 000 Eqs 1–2 about the trim (the table's tangent at
        the nominal gap and trim current) with the U-core guidance of the corrected Eqs 3–4.
        Same controllers either way.
    speed_kmh : float
        Running speed [km/h] (> 0); default 80.

    The car and guideway keywords below are :func:`vehicle_curve_setup`'s (they go to it).

    vehicle : VehicleParams, path or None
        The car (a TOML file or loaded parameters); default the packaged car.
    overrides : dict or None
        Dotted-key overrides of the vehicle file (``{"car.n_bogies": 5}``).
    alignment : maglev.guideway.Alignment or None
        Default :func:`seed000_alignment` (370 m tangent, 60 m clothoid, R = 800 m arc of
        150 m, 4° cant).
    roughness_mm : float
        Peak roughness of each rail [mm] (≥ 0; 0: smooth); default 5 (Table 1).
    roughness_seed : int or None
        Seed of the roughness (left and right independent); None draws one (recorded in
        ``meta["roughness_seed"]``). Default 0.
    spans : {"interactive", "prescribed", "rigid"}
        Flexible spans as modal states loaded by the magnets (default), a prescribed
        half-sine sag of ``deflection_mm`` per span, or a rigid guideway.
    span_length, bending_stiffness, mass_per_length, span_damping, span_modes
        The spans: length [m] (25), EI [N·m²] (3.5e10), μ [kg/m] (1e4), ζ (0.02), modes (3).
        The row holds the whole spans that fit from s = 0 (23 on the default 580 m); the
        rest of the guideway (5 m) rests on rigid ground (``meta["span_row"]``).
    deflection_mm : float
        Midspan sag of the prescribed shape [mm]; default 12 (Table 1's largest).
    t_end : float or None
        End [s]; default when the front magnets reach the end of the alignment.
    dt, output_rate, method
        Integration settings (see :func:`maglev.simulate`); default RK4 at 1 ms, output at
        200 Hz.

    Returns
    -------
    Result
        Per magnet (``magnet_names``): ``gap``, ``lateral_gap``, ``force``,
        ``lateral_force``, ``current``, ``voltage``, ``rail_deflection`` (n, 16). ``meta``:
        ``sections`` (list of ``{"name", "start", "end"}`` [m]), ``s`` (car centre's track
        coordinate at each output time [m]), ``total_mass`` [kg], ``car_body_acceleration``
        (n, 3) [m/s²] (body axes, 1 g removed), ``midspan_deflection`` (n, spans) [m] and
        ``max_deflection`` [m] (largest rail deflection under any magnet), ``trim``
        (current [A], gains), ``magnet_offsets`` (n_magnets, 2) [m].
    """
    setup = vehicle_curve_setup(magnet_model, speed_kmh, **scenario)
    result = simulate(
        setup.model,
        t_end=setup.t_end,
        dt=dt,
        output_rate=output_rate,
        method=method,
        y0=setup.y0,
        meta=setup.meta,
    )
    car, span_row = setup.vehicle, setup.span_row
    result.meta["s"] = setup.start + setup.speed * result.t
    gravity = -float(setup.vehicle.builder.gravity[2])
    result.meta["car_body_acceleration"] = _body_acceleration(result, car.body_name, gravity)
    if span_row is not None and result.state.shape[1]:
        result.meta["midspan_deflection"] = span_row.midspan(result.state, result.state_names)
    result.meta["max_deflection"] = (
        float(np.max(result.rail_deflection)) if result.rail_deflection.size else 0.0
    )
    return result
