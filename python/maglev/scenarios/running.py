"""The conveyor running at constant speed over the irregular guiderail (seed 001 §2.C,
seed 002 §§3.3, 4): gaps, forces, currents and car-body accelerations, and the
secondary-suspension stiffness study of seed 002 Figs 13–15.

The vehicle starts at the trimmed levitated equilibrium (gaps at nominal, currents at their
equilibrium value, the springs at their static deflection) moving at ``speed`` along x; no
longitudinal force acts, so it coasts at that speed (no constraint is added). Each rail
carries its own random vertical profile, synthesised from a PSD with an explicit seed and
bounded to the allowable versine; every magnet segment reads the rail at its own track
coordinate, so rear magnets see what the front ones saw 1 m earlier. The profiles are faded
in over ``lead_in`` so that the start is on a flat rail.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from maglev import analysis
from maglev._maglev import InvalidParameterError
from maglev._validate import positive
from maglev.control import ramp_reference
from maglev.guideway import (
    DEFAULT_A,
    DEFAULT_BAND,
    DEFAULT_CHORD,
    DEFAULT_SPACING,
    DEFAULT_VERSINE_BOUND,
    PowerLawPsd,
    Profile,
    limit_versine,
    synthesise,
)
from maglev.guideway.alignment import Alignment
from maglev.result import Result
from maglev.scenarios.conveyor import CORNERS, ConveyorDesign, TrackRun
from maglev.simulation import simulate

if TYPE_CHECKING:
    import pandas as pd

START_X = 1.0
"""Car-body centre position at t = 0 along the guideway [m] (the rear poles on the rail)."""

OVERHANG = 0.6
"""Distance from the car-body centre to the front pole-face ends [m] (0.5 + 0.075, rounded up)."""

GAP_ALLOWANCE = 1.0e-3
"""Allowable gap deviation from nominal, seed 002 [m]."""

ACCELERATION_SPEC = 1.0
"""Car-body acceleration specification of the manufactured conveyor, seed 002 [m/s²]."""


def rail_profiles(
    length: float,
    *,
    seed: int,
    psd: Any = None,
    band: tuple[float, float] = DEFAULT_BAND,
    spacing: float = DEFAULT_SPACING,
    versine_bound: float = DEFAULT_VERSINE_BOUND,
    chord: float = DEFAULT_CHORD,
    lead_in: float = 2.0,
) -> dict[str, Profile]:
    """Independent left and right rail profiles [m] over [0, ``length``] from one seed.

    Each is synthesised from ``psd`` (default ``PowerLawPsd(DEFAULT_A)``, S = A/Ω²) over
    ``band`` [rad/m] by the sum of cosines, faded in by a raised cosine over the first
    ``lead_in`` metres, then scaled down if needed so that its chord versine (chord
    ``chord``) stays within ±``versine_bound`` (``maglev.guideway.limit_versine``).
    """
    psd = psd or PowerLawPsd(DEFAULT_A)
    left_seed, right_seed = np.random.SeedSequence(seed).spawn(2)
    out = {}
    for side, child in (("left", left_seed), ("right", right_seed)):
        raw = synthesise(psd, length, spacing, band, seed=np.random.default_rng(child))
        ramp = np.clip(raw.s / lead_in, 0.0, 1.0) if lead_in > 0 else np.ones_like(raw.s)
        faded = Profile(raw.s, raw.z * 0.5 * (1.0 - np.cos(math.pi * ramp)))
        out[side] = limit_versine(faded, versine_bound, chord).profile
    return out


def sensor_points() -> dict[str, tuple[float, float, float]]:
    """Car-body sensor points (seed 002 Fig. 5: at the four corners above the magnets) in
    car-body coordinates [m], named sensor1 … sensor4 in corner order."""
    return {f"sensor{k + 1}": (x, y, 0.0) for k, (x, y) in enumerate(CORNERS.values())}


def sensor_accelerations(result: Result) -> np.ndarray:
    """Vertical car-body acceleration [m/s²] at the four sensor points, (n, 4): the
    kinematic acceleration along the car body's z axis (what an accelerometer on the car
    reads, less gravity; on level straight track the world vertical to second order)."""
    q = result.bodies["conveyor"]["quaternion"]
    w, x, y, z = q.T
    up = np.stack([2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)], 1)
    return np.stack(
        [
            np.einsum("ij,ij->i", result.point_acceleration("conveyor", p), up)
            for p in sensor_points().values()
        ],
        axis=1,
    )


def running_model(
    conveyor: ConveyorDesign,
    profiles: dict[str, Profile] | None,
    speed: float,
    track: TrackRun | None = None,
):
    """The running conveyor: ``(model, builder, y0, reference)`` with the controllers on
    from t = 0 at a constant nominal-gap reference, and ``y0`` the levitated equilibrium at
    ``START_X`` moving at ``speed`` [m/s] (``profiles`` None: flat rails). With ``track``
    the car rides its track frame (from ``track.start`` at ``track.speed``) along its
    alignment instead of coasting along straight rails."""
    reference = ramp_reference([0.0], [conveyor.gap_nominal])
    builder = conveyor.builder(
        reference, on_time=0.0, off_time=None, rail_profiles=profiles, track=track
    )
    model = builder.build()
    y0 = conveyor.levitated_state(model)
    if track is None:
        y0[model.state_names.index("conveyor.x")] = START_X
        y0[model.state_names.index("conveyor.vx")] = speed
    return model, builder, y0, reference


def conveyor_running(
    *,
    speed: float = 3.0,
    secondary_stiffness: float | None = None,
    secondary_damping_ratio: float = 0.3,
    irregularity_seed: int = 0,
    length: float | None = None,
    alignment: Alignment | None = None,
    guidance_stiffness: float = 5.0e4,
    guidance_damping_ratio: float = 0.5,
    t_end: float | None = None,
    psd: Any = None,
    versine_bound: float = DEFAULT_VERSINE_BOUND,
    chord: float = DEFAULT_CHORD,
    irregular: bool = True,
    dt: float = 1e-3,
    output_rate: float | None = None,
    method: str = "rk4",
    rtol: float = 1e-6,
    atol: float = 1e-9,
    **design: Any,
) -> Result:
    """The conveyor running at ``speed`` over the irregular guiderail.

    Parameters
    ----------
    speed : float, default 3.0
        Running speed [m/s] (> 0).
    secondary_stiffness : float or None
        Guide spring stiffness per corner [N/m]; None for the rigid conveyor.
    secondary_damping_ratio : float, default 0.3
        ζ of the guide dampers.
    irregularity_seed : int, default 0
        Seed of the rail profiles (same seed, same rails, bit for bit).
    length : float, default 32.0
        Guideway length [m] of the straight run (with ``alignment``: its length).
    alignment : maglev.guideway.Alignment or None
        A (curved) guideway: the car rides a :class:`maglev.TrackFrame` from s = 1 m at
        ``speed``, the rails follow the alignment at ±0.4 m and the profiles run over its s.
        Default None: straight rails, the car coasting at ``speed``.
    guidance_stiffness, guidance_damping_ratio : float
        The idealised guidance to the track frame with ``alignment`` [N/m, -] (see
        :class:`maglev.scenarios.TrackRun`); default 5e4 N/m, 0.5.
    t_end : float or None
        End of the run [s]; default until the front poles reach the end of the guideway
        (rounded down to 10 ms).
    psd, versine_bound, chord
        Irregularity PSD (default S = A/Ω², A = 5e-8 m·rad), allowable versine [m] (±2 mm)
        and its chord [m] (1 m).
    irregular : bool, default True
        False: smooth rails (no irregularity; the alignment's geometry only).
    dt, output_rate, method, rtol, atol
        Integration settings (see :func:`maglev.simulate`).
    **design
        Overrides of :class:`maglev.scenarios.ConveyorDesign` (e.g. ``mass``).

    Returns
    -------
    Result
        With ``meta["profiles"]`` (the rail profiles), ``meta["speed"]`` and
        ``meta["sensor_acceleration"]`` (n, 4) [m/s²]: the vertical car-body acceleration at
        the sensor points.
    """
    speed = positive("speed", speed, "m/s")
    if alignment is not None:
        if length is not None:
            raise InvalidParameterError(
                f"length = {length} m: give either length (straight rails) or alignment "
                f"(whose length, {alignment.length} m, is the guideway's), not both"
            )
        length = alignment.length
    length = positive("length", 32.0 if length is None else length, "m")
    travel = length - START_X - OVERHANG
    if travel <= 0.0:
        raise InvalidParameterError(
            f"length = {length} m: must exceed {START_X + OVERHANG} m (start and overhang)"
        )
    if t_end is None:
        # Rounded down to 10 ms, so that the output grid ends on the last sample.
        t_end = math.floor(travel / speed * 100.0) / 100.0
    elif t_end > travel / speed:
        raise InvalidParameterError(
            f"t_end = {t_end} s: the conveyor would run off the {length} m guideway; "
            f"must be <= {travel / speed:.6g} s at {speed} m/s"
        )
    conveyor = ConveyorDesign(
        secondary_stiffness=secondary_stiffness,
        secondary_damping_ratio=secondary_damping_ratio,
        **design,
    )
    profiles = (
        rail_profiles(
            length, seed=irregularity_seed, psd=psd, versine_bound=versine_bound, chord=chord
        )
        if irregular
        else None
    )
    track = (
        None
        if alignment is None
        else TrackRun(alignment, START_X, speed, guidance_stiffness, guidance_damping_ratio)
    )
    model, builder, y0, reference = running_model(conveyor, profiles, speed, track)
    result = simulate(
        model,
        t_end=t_end,
        dt=dt,
        output_rate=output_rate,
        method=method,
        rtol=rtol,
        atol=atol,
        y0=y0,
        meta={
            "scenario": "conveyor_running",
            "design": conveyor.as_meta(),
            **conveyor.control_meta(),
            "speed": speed,
            "irregularity_seed": irregularity_seed,
            "profiles": profiles,
            "reference": reference,
            "title": f"Conveyor at {speed:g} m/s, "
            + ("rigid" if secondary_stiffness is None else f"k = {secondary_stiffness:g} N/m"),
        },
    )
    result.meta["sensor_acceleration"] = sensor_accelerations(result)
    return result


@dataclass
class RunningStudy:
    """The stiffness study over the irregular rail: one row per case in ``table``."""

    table: pd.DataFrame
    results: dict[str, Result] = field(default_factory=dict)
    window: tuple[float, float] = (1.0, math.inf)

    def plot(self, path=None):
        """Standard deviation and peak of the gap deviation and of the car-body acceleration
        at sensor 1 per case, against the ±1 mm allowance and the 1 m/s² specification, like
        seed 002 Fig. 15 (see :func:`maglev.plot.plot_running_study`); saved to ``path`` if
        given."""
        from ..plot import plot_running_study

        return plot_running_study(
            self, path, gap_allowance=GAP_ALLOWANCE, acceleration_spec=ACCELERATION_SPEC
        )


def running_stiffness_study(
    stiffnesses: Sequence[float | None] = (None, 22.5e3, 25.0e3, 27.5e3, 30.0e3, 32.5e3),
    *,
    damping_ratio: float = 0.3,
    window_start: float = 1.0,
    **running: Any,
) -> RunningStudy:
    """Seed 002's study: for each stiffness (None = no spring), the running run's standard
    deviation of the gap and of the car-body vertical acceleration at sensor 1 over
    [``window_start``, end] (after the start transient), the peaks, and pass/fail against the
    ±1 mm gap allowance and the 1 m/s² acceleration specification (on the peaks)."""
    rows, results = [], {}
    for k in stiffnesses:
        label = "no spring" if k is None else f"{k / 1e3:g} kN/m"
        r = conveyor_running(
            secondary_stiffness=k, secondary_damping_ratio=damping_ratio, **running
        )
        sel = r.t >= window_start
        dev = r.gap[sel] - running.get("gap_nominal", ConveyorDesign().gap_nominal)
        acc = r.meta["sensor_acceleration"][sel]
        failures = [e for e in r.events if e.kind in ("rail_contact", "collision", "unstable")]
        rows.append(
            {
                "label": label,
                "stiffness_N_per_m": np.nan if k is None else k,
                "gap_std_mm": analysis.std(r.gap[sel, 0]) * 1e3,
                "gap_peak_dev_mm": float(np.max(np.abs(dev)) * 1e3),
                "acceleration_std": analysis.std(acc[:, 0]),
                "acceleration_peak": float(np.max(np.abs(acc[:, 0]))),
                "gap_within_allowance": bool(np.max(np.abs(dev)) <= GAP_ALLOWANCE),
                "acceleration_within_spec": bool(np.max(np.abs(acc[:, 0])) <= ACCELERATION_SPEC),
                "failures": len(failures),
                "completed": bool(r.t[-1] >= r.meta["t_end"] - 1e-9),
            }
        )
        results[label] = r
    import pandas as pd  # here, not at the top: slow to import

    return RunningStudy(pd.DataFrame(rows), results, (window_start, math.inf))


__all__ = [
    "ACCELERATION_SPEC",
    "GAP_ALLOWANCE",
    "RunningStudy",
    "conveyor_running",
    "rail_profiles",
    "running_model",
    "running_stiffness_study",
    "sensor_accelerations",
    "sensor_points",
]
