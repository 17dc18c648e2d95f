"""The EMS urban car as a model: :func:`build_vehicle` turns :class:`VehicleParams` into
bodies, joints, suspension elements, magnets, coils and controllers on a
:class:`maglev.ModelBuilder`, riding a track frame along a guideway.

Topology (every body on a free joint relative to the track frame, which runs along the
alignment at the prescribed speed):

- the car body;
- per bogie, a left and a right side frame (module) carrying its LIM as rigid mass and its
  magnets, each magnet under its own voltage-driven coil and state-feedback gap controller;
- air springs (vertical and lateral stiffness and damping, preloaded with the static body
  load) between each side frame and the car body;
- the anti-roll beams of a bogie as torsion springs on each side frame's roll relative to
  the car body, half the bogie's beams each (their stiffness and damping summed);
- traction rods, one per side frame, longitudinal springs between side frame and body;
- the LIMs: a thrust on each side frame, a PD on its position and speed error along the
  track relative to the prescribed motion (a speed controller with position feedback), so
  the car holds the prescribed speed; the thrust reacts on the track frame (the ground).

Lateral guidance is passive: the U-rail's restoring force at a lateral offset comes through
each magnet's force law. No element ties the car to the track laterally.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from maglev._maglev import InvalidParameterError
from maglev._validate import choice
from maglev.control import voltage_gains_lqr
from maglev.magnet import LinearLaw, StateFeedbackController, VoltageCoil
from maglev.model import (
    AirSpring,
    Body,
    Bushing,
    FreeJoint,
    Magnet,
    Marker,
    ModelBuilder,
    Spring,
    TorsionSpring,
    TrackFrame,
    TrackRail,
)
from maglev.tables import ForceTable
from maglev.vehicles.params import VehicleParams

__all__ = ["MAGNET_MODELS", "EmsVehicle", "MagnetTrim", "build_vehicle", "vehicle_modes"]

MAGNET_MODELS = ("table", "linear")
"""The magnet models: ``"table"`` (the measured-like force table, with saturation and the
U-rail guidance) and ``"linear"`` (seed 000 Eqs 1–2 about the trim, with the U-core
guidance of the corrected Eqs 3–4)."""

SIDES = (("left", 0), ("right", 1))

# A rotation taking marker z onto the body's x axis (a torsion spring about the track).
_Z_TO_X = (math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0)


@dataclass(frozen=True)
class MagnetTrim:
    """The operating point every magnet is trimmed to, and the controller designed there.

    Attributes
    ----------
    load : float
        Static load per magnet [N] (total weight / magnets).
    gap : float
        Nominal gap [m].
    current : float
        Trim current [A] that carries ``load`` at ``gap`` by the force table.
    k_c, k_i : float
        Gap stiffness −∂F/∂c [N/m] and current gain ∂F/∂i [N/A] at the trim.
    inductance : float
        Incremental inductance ∂ψ/∂i [H] at the trim.
    flux_d_gap : float
        ∂ψ/∂c [Wb/m] at the trim.
    lateral_stiffness : float
        Guidance stiffness −∂F_y/∂y [N/m] at the trim.
    gains : maglev.control.VoltageGains
        The state-feedback gains (LQR on the per-magnet corner model) and their poles.
    """

    load: float
    gap: float
    current: float
    k_c: float
    k_i: float
    inductance: float
    flux_d_gap: float
    lateral_stiffness: float
    gains: Any


@dataclass
class EmsVehicle:
    """A built vehicle: the builder (add a guideway's rails to it, or use it as it is), the
    parameters, the trim, and the names of its parts.

    Attributes
    ----------
    builder : maglev.ModelBuilder
        Bodies, elements and magnets of the car (and the track frame).
    params : VehicleParams
        What it was built from.
    magnet_model : {"table", "linear"}
        The magnets' force law.
    trim : MagnetTrim
        Operating point and controller design.
    law : ForceTable or LinearLaw
        The force law of every magnet.
    magnet_names : list[str]
        In the model's order: bogie by bogie from the front, left before right, front magnet
        first.
    side_frames : list[str]
        Side-frame body names, bogie by bogie from the front, left before right.
    magnet_offsets : numpy.ndarray (n_magnets, 2)
        Each magnet centre's (x, y) relative to the car centre [m] (x forwards, y left).
    """

    builder: ModelBuilder
    params: VehicleParams
    magnet_model: str
    trim: MagnetTrim
    law: Any
    magnet_names: list[str] = field(default_factory=list)
    side_frames: list[str] = field(default_factory=list)
    magnet_offsets: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    @property
    def body_name(self) -> str:
        """The car body's name."""
        return "car_body"

    def initial_state(self, model) -> np.ndarray:
        """The model's initial state with every coil at the trim current."""
        y = np.array(model.initial_state(), dtype=float)
        for k, name in enumerate(model.state_names):
            if name.endswith(".current"):
                y[k] = self.trim.current
        return y


def magnet_trim(params: VehicleParams, table: ForceTable) -> MagnetTrim:
    """The trim of a magnet carrying ``params.magnet_load`` at the nominal gap by ``table``,
    and the state-feedback gains designed there (LQR weights ``params.control``)."""
    load = params.magnet_load
    gap = params.magnet.nominal_gap
    try:
        current = float(table.equilibrium_current(load, gap))
    except ValueError:
        (c_low, c_high), (i_low, i_high) = _table_range(table)
        raise InvalidParameterError(
            f"{params.file_label}: magnet.nominal_gap = {gap!r} m with a magnet load of "
            f"{load:.6g} N (car.body_mass = {params.car.body_mass!r} kg and the side frames, "
            f"{params.total_mass:.6g} kg over {params.n_magnets} magnets): must be a trim the "
            f"force table {params.magnet.table!r} can give — no current in "
            f"[{i_low:g}, {i_high:g}] A carries that load at that gap (its gaps span "
            f"[{c_low:g}, {c_high:g}] m); change the gap, the masses or the magnets"
        ) from None
    if current >= params.magnet.current_limit:
        raise InvalidParameterError(
            f"{params.file_label}: magnet.current_limit = {params.magnet.current_limit!r} A: must "
            f"exceed the trim current {current:.6g} A (the current that carries the "
            f"{load:.6g} N magnet load at {gap} m), else the car cannot levitate"
        )
    e = table.evaluate(current, gap)
    k_c, k_i = float(-e.lift_d_gap), float(e.lift_d_current)
    inductance = float(e.flux_linkage_d_current)
    flux_d_gap = float(e.flux_linkage_d_gap)
    gains = voltage_gains_lqr(
        params.total_mass / params.n_magnets,
        k_c,
        k_i,
        inductance,
        params.magnet.resistance,
        flux_d_gap=flux_d_gap,
        q=params.control.q,
        r=params.control.r,
    )
    return MagnetTrim(
        load=load,
        gap=gap,
        current=current,
        k_c=k_c,
        k_i=k_i,
        inductance=inductance,
        flux_d_gap=flux_d_gap,
        lateral_stiffness=max(float(-e.guidance_d_lateral), 0.0),
        gains=gains,
    )


def build_vehicle(
    params: VehicleParams,
    *,
    magnet_model: str = "table",
    start: float = 0.0,
    speed: float = 0.0,
    track: str = "track",
    rails: tuple[str, str] = ("left", "right"),
    builder: ModelBuilder | None = None,
) -> EmsVehicle:
    """The car of ``params`` on a track frame ``track`` that starts at track coordinate
    ``start`` [m] (the car centre) and runs at ``speed`` [m/s].

    The magnets act on the rails named ``rails`` (left, right); add them (e.g.
    :class:`maglev.TrackRail` at ±track_gauge/2 with their profiles and spans) and set
    :attr:`ModelBuilder.guideway` on the returned builder before building. The car starts
    at its design pose: every magnet at the nominal gap on a level rail, the air springs at
    their free height carrying their preload, every coil at the trim current (use
    :meth:`EmsVehicle.initial_state`).

    Parameters
    ----------
    params : VehicleParams
        The vehicle (:func:`maglev.vehicles.load_vehicle`).
    magnet_model : {"table", "linear"}
        ``"table"``: the packaged force table (``params.magnet.table``) with its
        saturation, guidance and flux linkage; ``"linear"``: its tangent at the trim (seed
        000 Eqs 1–2) with the U-core guidance of the corrected Eqs 3–4 (see
        :class:`maglev.LinearLaw`'s ``pole_width``). Default ``"table"``.
    start, speed : float
        Track coordinate of the car centre at t = 0 [m] and running speed [m/s].
    track : str
        Name of the track frame; default ``"track"``.
    rails : (str, str)
        Left and right rail names.
    builder : ModelBuilder or None
        Add to this builder (a train: several cars with couplers); default a new one.
    """
    magnet_model = choice("magnet_model", magnet_model, MAGNET_MODELS)
    table = ForceTable.packaged(params.magnet.table)
    trim = magnet_trim(params, table)
    law = table if magnet_model == "table" else linear_law(table, trim, params.magnet.pole_width)
    b = builder if builder is not None else ModelBuilder()
    car, sf, mag = params.car, params.side_frame, params.magnet
    g = -float(b.gravity[2])
    b.add(TrackFrame(track, start=start, speed=speed))
    body = "car_body"
    b.add(
        Body(
            body,
            car.body_mass,
            np.diag(params.body_inertia_diag),
            joint=FreeJoint(parent=track, position=(0.0, 0.0, car.body_cg_height)),
        )
    )
    coil = VoltageCoil(
        resistance=mag.resistance,
        supply_voltage=mag.supply_voltage,
        current_limit=mag.current_limit,
    )
    gains = trim.gains
    controller = StateFeedbackController(
        k_gap=gains.k_gap,
        k_gap_rate=gains.k_gap_rate,
        k_current=gains.k_current,
        u_bias=mag.resistance * trim.current,
        i_bias=trim.current,
        reference=trim.gap,
    )
    n_springs_total = params.n_air_springs
    spring_preload = car.body_mass * g / n_springs_total
    # Heights in the track frame (z up from the rail faces): the pole face sits at −gap,
    # the side-frame seat of the air springs `seat` above the side frame's centre of mass.
    pole_z = -mag.nominal_gap - sf.cg_height
    seat = 0.5 * sf.size[2]
    spring_x = _spread(params.air_spring.count, sf.length)
    mass_share = params.total_mass / params.n_side_frames
    omega = 2.0 * math.pi * params.propulsion.frequency
    thrust_k = mass_share * omega**2
    thrust_c = 2.0 * params.propulsion.damping_ratio * mass_share * omega
    arb = params.anti_roll_beam
    rod = params.traction_rod
    vehicle = EmsVehicle(b, params, magnet_model, trim, law)
    offsets = []
    for i, xb in enumerate(params.bogie_positions):
        bogie = f"bogie{i + 1}"
        frames = []
        for side, index in SIDES:
            y = params.lateral_positions[index]
            name = f"{bogie}_{side}"
            frames.append(name)
            vehicle.side_frames.append(name)
            b.add(
                Body(
                    name,
                    params.side_frame_mass,
                    np.diag(params.side_frame_inertia_diag),
                    joint=FreeJoint(parent=track, position=(xb, y, sf.cg_height)),
                )
            )
            for k, xm in enumerate(params.magnet_positions):
                m_name = f"{name}_m{k + 1}"
                vehicle.magnet_names.append(m_name)
                offsets.append((xb + xm, y))
                b.add(
                    Magnet(
                        m_name,
                        name,
                        rails[index],
                        (xm, 0.0, pole_z),
                        law,
                        length=mag.pole_length,
                        n_segments=mag.segments,
                        driver=coil,
                        controller=controller,
                        initial_current=trim.current,
                    )
                )
            for k, xs in enumerate(spring_x):
                upper, lower = f"{name}_as{k + 1}_body", f"{name}_as{k + 1}_seat"
                body_z = sf.cg_height + seat + params.air_spring.height - car.body_cg_height
                b.add(
                    Marker(upper, body=body, position=(xb + xs, y, body_z)),
                    Marker(lower, body=name, position=(xs, 0.0, seat)),
                    AirSpring(
                        f"{name}_air_spring{k + 1}",
                        upper,
                        lower,
                        vertical_stiffness=params.air_spring.vertical_stiffness,
                        vertical_damping=params.air_spring.vertical_damping,
                        lateral_stiffness=params.air_spring.lateral_stiffness,
                        lateral_damping=params.air_spring.lateral_damping,
                        free_height=params.air_spring.height,
                        preload=spring_preload,
                    ),
                )
            # The traction rod: from the side frame's centre forwards to the body.
            rod_body_z = sf.cg_height - car.body_cg_height
            b.add(
                Marker(f"{name}_rod_frame", body=name),
                Marker(f"{name}_rod_body", body=body, position=(xb + rod.length, y, rod_body_z)),
                Spring(
                    f"{name}_traction_rod",
                    f"{name}_rod_frame",
                    f"{name}_rod_body",
                    stiffness=rod.stiffness * rod.count / 2.0,
                    damping=rod.damping * rod.count / 2.0,
                    free_length=rod.length,
                ),
                Marker(f"{name}_lim", body=name),
                Marker(f"{name}_lim_track", body=track, position=(xb, y, sf.cg_height)),
                Bushing(
                    f"{name}_lim_thrust",
                    f"{name}_lim",
                    f"{name}_lim_track",
                    stiffness=(thrust_k, 0.0, 0.0, 0.0, 0.0, 0.0),
                    damping=(thrust_c, 0.0, 0.0, 0.0, 0.0, 0.0),
                ),
            )
        if arb.count > 0:
            # The beams hold each module's roll to the car body's (their moments react on
            # the body through the air-spring seats): one torsion spring per side frame
            # with half the bogie's beams.
            for name in frames:
                b.add(
                    Marker(f"{name}_arb", body=name, orientation=_Z_TO_X),
                    Marker(
                        f"{name}_arb_body",
                        body=body,
                        position=(xb, 0.0, sf.cg_height - car.body_cg_height),
                        orientation=_Z_TO_X,
                    ),
                    TorsionSpring(
                        f"{name}_anti_roll",
                        f"{name}_arb",
                        f"{name}_arb_body",
                        stiffness=arb.stiffness * arb.count / 2.0,
                        damping=arb.damping * arb.count / 2.0,
                    ),
                )
    vehicle.magnet_offsets = np.asarray(offsets, dtype=float)
    return vehicle


def _table_range(table: ForceTable) -> tuple[tuple[float, float], tuple[float, float]]:
    """The (gap, current) ranges [m, A] of a force table's grid."""
    return (float(table.gap[0]), float(table.gap[-1])), (
        float(table.current[0]),
        float(table.current[-1]),
    )


def _spread(n: int, length: float) -> tuple[float, ...]:
    """``n`` positions centred in equal shares of ``length`` [m], about its middle."""
    return tuple(length * (-0.5 + (k + 0.5) / n) for k in range(n))


def linear_law(table: ForceTable, trim: MagnetTrim, pole_width: float) -> LinearLaw:
    """Seed 000's linear magnet model at the trim: the table's tangent lift (Eqs 1–2: F0,
    k_c, k_i, the incremental inductance) with the U-core guidance of the corrected Eqs 3–4
    for pole width ``pole_width`` [m]."""
    tangent = table.linearised(trim.current, trim.gap)
    return LinearLaw(
        f0=tangent.f0,
        k_c=tangent.k_c,
        k_i=tangent.k_i,
        c0=tangent.c0,
        i0=tangent.i0,
        inductance=tangent.inductance,
        pole_width=pole_width,
    )


def rails_for(params: VehicleParams, **kwargs) -> tuple[TrackRail, TrackRail]:
    """The left and right track rails at ±track_gauge/2 (keyword arguments go to both,
    e.g. ``spans``; give profiles per rail with :class:`maglev.TrackRail` yourself)."""
    left, right = params.lateral_positions
    return TrackRail("left", lateral=left, **kwargs), TrackRail("right", lateral=right, **kwargs)


_MOTIONS = {
    "dx": "longitudinal",
    "dy": "sway",
    "dz": "bounce",
    "dθx": "roll",
    "dθy": "pitch",
    "dθz": "yaw",
}


def vehicle_modes(params: VehicleParams | None = None, *, magnet_model: str = "table"):
    """The linearised car's modes at the trim, standing on a smooth straight rigid guideway
    (speed 0): one row per mode with its eigenvalue, frequency and damping ratio and the
    body and motion that dominate it (bounce, pitch, roll, sway, yaw, longitudinal of the
    car body or of the side frames), sorted by frequency. Real (overdamped) modes have
    frequency 0.

    Returns
    -------
    pandas.DataFrame
        Columns ``body`` (``"car_body"`` or ``"side_frames"``), ``motion``,
        ``frequency_hz``, ``damping_ratio``, ``eigenvalue`` (complex, 1/s), ``stable``
        (real part < 0), ``share`` (that body-motion group's share of the mode's kinetic
        energy: squared amplitudes weighted by the bodies' masses and moments of inertia).
    """
    import pandas as pd

    from maglev.guideway.alignment import Alignment, Tangent
    from maglev.linear import linearise
    from maglev.vehicles.params import load_vehicle

    params = params if params is not None else load_vehicle()
    vehicle = build_vehicle(params, magnet_model=magnet_model, start=20.0, speed=0.0)
    vehicle.builder.guideway = Alignment([Tangent(40.0)])
    vehicle.builder.add(*rails_for(params))
    model = vehicle.builder.build()
    lin = linearise(model, vehicle.initial_state(model), 0.0)
    n = lin.n_positions
    rows = []
    for k, lam in enumerate(lin.eigenvalues):
        if lam.imag < 0.0:
            continue
        amplitude = np.abs(lin.eigenvectors[:n, k])
        groups: dict[tuple[str, str], float] = {}
        for name, a in zip(lin.names[:n], amplitude, strict=True):
            body, coordinate = name.rsplit(".", 1)
            kind = "car_body" if body == vehicle.body_name else "side_frames"
            group = (kind, _MOTIONS.get(coordinate, coordinate))
            weight = _modal_weight(params, kind, coordinate)
            groups[group] = groups.get(group, 0.0) + weight * a * a
        total = sum(groups.values())
        if total == 0.0:
            continue  # an electrical or span mode without body motion
        (body, motion), top = max(groups.items(), key=lambda item: item[1])
        rows.append(
            {
                "body": body,
                "motion": motion,
                "frequency_hz": abs(lam.imag) / (2.0 * math.pi),
                "damping_ratio": -lam.real / abs(lam) if lam != 0 else 0.0,
                "eigenvalue": complex(lam),
                "stable": bool(lam.real < 0.0),
                "share": top / total,
            }
        )
    return pd.DataFrame(rows).sort_values("frequency_hz", ignore_index=True)


def _modal_weight(params: VehicleParams, kind: str, coordinate: str) -> float:
    """Mass [kg] or moment of inertia [kg·m²] of a body kind along a coordinate."""
    if kind == "car_body":
        mass, inertia = params.car.body_mass, params.body_inertia_diag
    else:
        mass, inertia = params.side_frame_mass, params.side_frame_inertia_diag
    axes = {"dθx": 0, "dθy": 1, "dθz": 2}
    return float(inertia[axes[coordinate]]) if coordinate in axes else float(mass)
