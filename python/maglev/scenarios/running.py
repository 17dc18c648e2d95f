"""The conveyor running at constant speed over the irregular guiderail (seed 001 §2.C,
seed 002 §§3.3, 4): gaps, forces, currents and car-body accelerations, and the
secondary-suspension stiffness study of seed 002 Figs 13–15.

The vehicle starts levitated (currents at their equilibrium value, the springs at their
static deflection) moving at ``speed`` along x; no longitudinal force acts, so it coasts at
that speed (no constraint is added). Each rail carries its own vertical profile: random,
synthesised from a PSD with an explicit seed and bounded to the allowable versine, or
measured (``profiles=``). Every magnet segment reads the rail at its own track coordinate,
so rear magnets see what the front ones saw 1 m earlier. The start state is trimmed to the
rails (:func:`trim_to_rails`): heave, pitch and roll (and, with a secondary suspension, the
guide travels) put every gap at nominal and every gap rate at zero, or as near as a rigid
car allows (the least-squares plane through the four corners).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from maglev import analysis
from maglev._maglev import InvalidParameterError
from maglev._validate import flag, positive
from maglev._validate import seed as checked_seed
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
from maglev.guideway.irregularity import MAX_VERSINE_BOUND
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

SYNTHESIS_MAX_SAMPLES = 100_001
"""Most samples per rail of a synthesised irregular profile: ``length`` ≤ 1000 m at the
0.01 m spacing. The sum of cosines costs components × samples, both ∝ ``length`` (about
12 s per pair of rails at the limit); longer runs take measured ``profiles`` or smooth rails."""

PROFILE_MAX_SAMPLES = 10_000_000
"""Most samples of a measured rail profile (the core's limit on a rail profile)."""

TRIM_TOLERANCE = 1e-12
"""Newton steps of :func:`trim_to_rails` stop below this correction [m, rad, m/s, rad/s]."""

RAILS = ("left", "right")
"""Names of the conveyor's rails, the keys of ``profiles``."""


class _Default:
    """Marks a keyword default of :func:`conveyor_running`, so that a synthesis setting
    left at its default can be told from one given (with measured profiles, a conflict)."""


class _DefaultInt(_Default, int):
    pass


class _DefaultFloat(_Default, float):
    pass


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


def _probe(model, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sensor gaps [m] and gap rates [m/s] of ``model`` at state ``y`` (t = 0)."""
    # One step (a sampled controller's period at least): only the first sample is read.
    step = max([1e-4, *model.sample_periods])
    raw = model.simulate(t_end=step, dt=step, output_dt=step, y0=y)
    return np.array(raw["gap"][0], dtype=float), np.array(raw["gap_rate"][0], dtype=float)


def _newton(residual, p0: np.ndarray, h: float, iterations: int = 12) -> np.ndarray:
    """Gauss–Newton on ``residual(p)`` (least squares; forward-difference Jacobian with step
    ``h``), from ``p0``, until the step is below :data:`TRIM_TOLERANCE`. Directions that do
    not move the residual (a zero Jacobian column, e.g. a guide whose magnet carries no
    sensor) are left alone."""
    p = np.array(p0, dtype=float)
    for _ in range(iterations):
        r = residual(p)
        jac = np.column_stack([(residual(p + h * e) - r) / h for e in np.eye(p.size)])
        live = np.abs(jac).max(axis=0) > 1e-3
        if not live.any():
            break
        step = np.zeros_like(p)
        step[live] = np.linalg.lstsq(jac[:, live], -r, rcond=None)[0]
        p += step
        if np.abs(step).max() < TRIM_TOLERANCE:
            break
    return p


def trim_to_rails(model, y0: np.ndarray, gap_nominal: float) -> tuple[np.ndarray, np.ndarray]:
    """The start state ``y0`` of a conveyor ``model`` trimmed to its rails.

    Heave, pitch and roll of the car body (states ``conveyor.z``, ``conveyor.qx``,
    ``conveyor.qy``) are set so that the four sensor gaps are ``gap_nominal`` [m] in the
    least-squares sense, then its vertical and pitch/roll velocities (``conveyor.vz``,
    ``.wx``, ``.wy``) so that the gap rates are zero — the car follows the rail's slope at
    its speed. A rigid car has 3 degrees of freedom for 4 gaps: on a twisted rail the gaps
    are those of the least-squares plane. With a secondary suspension each magnet's guide
    (``<corner>_magnet.s`` and ``.s_rate``) then takes up the rest, so that every magnet
    sits at its gap (the springs' extra deflections are orthogonal to heave, pitch and
    roll, so they exert no net force or moment on the car body). Everything else (position
    along the track, speed, currents) is kept. The gaps are evaluated by the model itself
    (the rails' splines, the track geometry), so any rail and alignment is trimmed alike.

    Parameters
    ----------
    model : maglev.Model
        A conveyor model (body ``conveyor``; magnets in corner order).
    y0 : (n_state,) array
        Untrimmed start state, e.g. :meth:`ConveyorDesign.levitated_state` placed on the
        track.
    gap_nominal : float
        Target gap [m].

    Returns
    -------
    (y, residual)
        The trimmed state and ``gap − gap_nominal`` [m] per magnet at it (zeros to ~1e-15
        m unless the rails twist under a rigid car).
    """
    index = {n: k for k, n in enumerate(model.state_names)}
    y = np.array(y0, dtype=float)
    iz, iw, ix, iy, iq = (index[f"conveyor.{c}"] for c in ("z", "qw", "qx", "qy", "qz"))
    guides = [k for n, k in index.items() if n.endswith("_magnet.s")]
    guide_rates = [k for n, k in index.items() if n.endswith("_magnet.s_rate")]
    rates = [index[f"conveyor.{c}"] for c in ("vz", "wx", "wy")]

    def posed(p: np.ndarray) -> np.ndarray:
        out = y.copy()
        out[[iz, ix, iy]] = p
        out[iw] = math.sqrt(max(0.0, 1.0 - p[1] ** 2 - p[2] ** 2 - out[iq] ** 2))
        return out

    y = posed(_newton(lambda p: _probe(model, posed(p))[0] - gap_nominal, y[[iz, ix, iy]], 1e-7))
    # Then the guides (gaps), the car's velocities and the guides' rates (gap rates).
    for columns, channel, target, h in (
        (guides, 0, gap_nominal, 1e-7),
        (rates, 1, 0.0, 1e-6),
        (guide_rates, 1, 0.0, 1e-6),
    ):
        if columns:
            base = y.copy()

            def with_(p: np.ndarray, base=base, columns=columns) -> np.ndarray:
                out = base.copy()
                out[columns] = p
                return out

            def miss(p: np.ndarray, with_=with_, channel=channel, target=target) -> np.ndarray:
                return _probe(model, with_(p))[channel] - target

            y = with_(_newton(miss, base[columns], h))
    return y, _probe(model, y)[0] - gap_nominal


def _read_profile_csv(name: str, path) -> tuple[np.ndarray, np.ndarray]:
    """Columns s [m] and z [m] of a CSV file (``#`` comments, blank lines and one header
    line allowed); errors name ``name``, the file and the line."""
    shown = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidParameterError(
            f"{name} = {shown!r}: cannot be read as a CSV file of s [m], z [m] ({exc})"
        ) from None
    s, z, rows = [], [], []
    header_allowed = True
    for number, line in enumerate(lines, 1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        fields = [c.strip() for c in text.split(",")]
        where = f"{name} = {shown!r}, line {number}"
        if len(fields) != 2:
            raise InvalidParameterError(
                f"{where}: {text!r}: must be 2 comma-separated columns, s [m] and z [m]"
            )
        try:
            values = [float(c) for c in fields]
        except ValueError:
            if header_allowed:
                header_allowed = False
                continue
            raise InvalidParameterError(
                f"{where}: {text!r}: must be two numbers s, z [m]"
            ) from None
        header_allowed = False
        if not all(math.isfinite(v) for v in values):
            raise InvalidParameterError(f"{where}: {text!r}: must be finite [m]")
        if s and values[0] <= s[-1]:
            raise InvalidParameterError(
                f"{where}: s = {values[0]!r}: must be > {s[-1]!r} (line {rows[-1]}): s must be "
                "strictly increasing [m]"
            )
        s.append(values[0])
        z.append(values[1])
        rows.append(number)
    if len(s) < 4:
        raise InvalidParameterError(
            f"{name} = {shown!r}: {len(s)} data lines: must be >= 4 (rows s, z [m])"
        )
    return np.array(s), np.array(z)


def _rail_profile(side: str, value) -> Profile:
    """One rail's measured profile as a :class:`Profile`, checked by name."""
    name = f'profiles["{side}"]'
    if isinstance(value, str | os.PathLike):
        s, z = _read_profile_csv(name, value)
    else:
        if isinstance(value, Profile):
            pair = (value.s, value.z)
        else:
            try:
                pair = tuple(value)
            except TypeError:
                pair = ()
            if len(pair) != 2:
                raise InvalidParameterError(
                    f"{name} = {type(value).__name__}: must be an (s, z) pair of arrays [m], "
                    "a maglev.guideway.Profile or a CSV path"
                )
        arrays = []
        for label, a in zip(("s", "z"), pair, strict=True):
            try:
                arr = np.asarray(a, dtype=float)
            except (TypeError, ValueError):
                raise InvalidParameterError(
                    f"{name}.{label} = {type(a).__name__}: must be a 1-D array of real numbers [m]"
                ) from None
            if arr.ndim != 1:
                raise InvalidParameterError(
                    f"{name}.{label} has shape {arr.shape}: must be 1-D [m]"
                )
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                k = int(bad[0])
                raise InvalidParameterError(
                    f"{name}.{label}[{k}] = {float(arr[k])!r}: must be finite [m]"
                )
            arrays.append(arr)
        s, z = arrays
        if z.size != s.size:
            raise InvalidParameterError(
                f"{name}.z has {z.size} points: must have as many as s ({s.size})"
            )
        if s.size < 4:
            raise InvalidParameterError(f"{name}.s has {s.size} points: must have >= 4")
        bad = np.flatnonzero(~(np.diff(s) > 0.0))
        if bad.size:
            k = int(bad[0]) + 1
            raise InvalidParameterError(
                f"{name}.s[{k}] = {float(s[k])!r}: must be > s[{k - 1}] = {float(s[k - 1])!r} "
                "(strictly increasing) [m]"
            )
    if s.size > PROFILE_MAX_SAMPLES:
        raise InvalidParameterError(
            f"{name} has {s.size} samples: must have <= {PROFILE_MAX_SAMPLES} "
            "(resample it coarser, e.g. Profile.resampled(spacing))"
        )
    return value if isinstance(value, Profile) else Profile(s, z)


def _measured_profiles(profiles) -> dict[str, Profile]:
    """``profiles`` as ``{"left"/"right": Profile}``, each checked by name."""
    if not isinstance(profiles, Mapping) or not profiles:
        raise InvalidParameterError(
            f"profiles = {profiles!r}: must be a dict mapping 'left' and/or 'right' to a "
            "profile ((s, z) arrays [m], a Profile or a CSV path)"
        )
    unknown = [k for k in profiles if k not in RAILS]
    if unknown:
        raise InvalidParameterError(
            f"profiles key {unknown[0]!r}: must be 'left' or 'right' (the rails)"
        )
    return {side: _rail_profile(side, profiles[side]) for side in RAILS if side in profiles}


def _check_coverage(profiles: dict[str, Profile], end: float) -> None:
    """Each profile must cover the car's travel: from its rear at the start to its front at
    the end of the run (centre from ``START_X`` to ``end`` − ``OVERHANG``)."""
    lo, hi = START_X - OVERHANG, end
    for side, prof in profiles.items():
        if prof.s[0] > lo or prof.s[-1] < hi:
            raise InvalidParameterError(
                f'profiles["{side}"] = s in [{prof.s[0]:g}, {prof.s[-1]:g}] m: must cover s in '
                f"[{lo:g}, {hi:g}] m (the car, ±{OVERHANG:g} m about its centre, from "
                f"x = {START_X:g} m to x = {hi - OVERHANG:g} m; shorten t_end or length) [m]"
            )


def conveyor_running(
    *,
    speed: float = 3.0,
    secondary_stiffness: float | None = None,
    secondary_damping_ratio: float = 0.3,
    irregularity_seed: int | None = _DefaultInt(0),
    length: float | None = None,
    alignment: Alignment | None = None,
    profiles: Mapping[str, Any] | None = None,
    guidance_stiffness: float = 5.0e4,
    guidance_damping_ratio: float = 0.5,
    t_end: float | None = None,
    psd: Any = None,
    versine_bound: float = _DefaultFloat(DEFAULT_VERSINE_BOUND),
    chord: float = _DefaultFloat(DEFAULT_CHORD),
    irregular: bool = True,
    dt: float = 1e-3,
    output_rate: float | None = None,
    method: str = "rk4",
    rtol: float = 1e-6,
    atol: float = 1e-9,
    **design: Any,
) -> Result:
    """The conveyor running at ``speed`` over the irregular guiderail.

    The start state is trimmed to the rails (:func:`trim_to_rails`): every gap at nominal
    and every gap rate at zero, or the least-squares plane of a rigid car on a twisted rail
    (see ``meta["trim_residual"]``).

    Parameters
    ----------
    speed : float, default 3.0
        Running speed [m/s] (> 0).
    secondary_stiffness : float or None
        Guide spring stiffness per corner [N/m]; None for the rigid conveyor.
    secondary_damping_ratio : float, default 0.3
        ζ of the guide dampers.
    irregularity_seed : int or None, default 0
        Seed of the synthesised rail profiles, an int in [0, 2⁶⁴) (same seed, same rails,
        bit for bit); None draws a fresh one, recorded in ``meta["irregularity_seed"]``.
    length : float, default 32.0
        Guideway length [m] of the straight run (with ``alignment``: its length; with
        ``profiles``: default where the shorter profile ends). A synthesised irregular
        profile is limited to :data:`SYNTHESIS_MAX_SAMPLES` samples per rail at 0.01 m,
        i.e. ``length`` ≤ 1000 m.
    alignment : maglev.guideway.Alignment or None
        A (curved) guideway: the car rides a :class:`maglev.TrackFrame` from s = 1 m at
        ``speed``, the rails follow the alignment at ±0.4 m and the profiles run over its s.
        Default None: straight rails, the car coasting at ``speed``.
    profiles : dict or None
        Measured vertical rail profiles instead of synthesised ones: ``{"left": …,
        "right": …}`` (either key alone: the other rail is flat), each an ``(s, z)`` pair of
        arrays [m] (``s`` strictly increasing, finite, ≥ 4 points, as many ``z``), a
        :class:`maglev.guideway.Profile` or the path of a CSV file with two columns s [m],
        z [m] (comma-separated, an optional header line, ``#`` comments). ``z`` is the
        rail-face displacement along the gap normal, positive opening the gap (up). Each
        must cover the car's travel, s from 0.4 m (the car's rear at the start) to its
        front at the end of the run. Used as given: no fade-in, no versine bound; not with
        ``irregularity_seed``, ``psd``, ``versine_bound``, ``chord`` or
        ``irregular=False``. A non-uniform grid is resampled linearly onto its mean
        spacing (as :class:`maglev.Rail` does). Default None: synthesised (``irregular``).
    guidance_stiffness, guidance_damping_ratio : float
        The idealised guidance to the track frame with ``alignment`` [N/m, -] (see
        :class:`maglev.scenarios.TrackRun`); default 5e4 N/m, 0.5.
    t_end : float or None
        End of the run [s]; default until the front poles reach the end of the guideway
        (rounded down to 10 ms).
    psd, versine_bound, chord
        Irregularity PSD (default S = A/Ω², A = 5e-8 m·rad), allowable versine [m] (±2 mm;
        > 0 and <= 1 m) and its chord [m] (1 m).
    irregular : bool, default True
        False: smooth rails (no irregularity; the alignment's geometry only).
    dt, output_rate, method, rtol, atol
        Integration settings (see :func:`maglev.simulate`).
    **design
        Overrides of :class:`maglev.scenarios.ConveyorDesign` (e.g. ``mass``).

    Returns
    -------
    Result
        With ``meta["profiles"]`` (the rail profiles, None for flat rails),
        ``meta["profile_source"]`` ("synthesised", "measured" or "flat"),
        ``meta["irregularity_seed"]`` (the seed used, None with measured or flat rails),
        ``meta["trim_residual"]`` ((4,) gap − nominal at the trimmed start [m], per magnet),
        ``meta["trim"]`` ("exact", or "least_squares" when the residual exceeds 1 nm),
        ``meta["speed"]`` and ``meta["sensor_acceleration"]`` (n, 4) [m/s²]: the vertical
        car-body acceleration at the sensor points.
    """
    speed = positive("speed", speed, "m/s")
    irregular = flag("irregular", irregular)
    if t_end is not None:
        t_end = positive("t_end", t_end, "s")
    measured = None
    if profiles is not None:
        measured = _measured_profiles(profiles)
        given = [
            (name, value)
            for name, value, left_out in (
                ("irregular", irregular, irregular is True),
                ("irregularity_seed", irregularity_seed, isinstance(irregularity_seed, _Default)),
                ("psd", psd, psd is None),
                ("versine_bound", versine_bound, isinstance(versine_bound, _Default)),
                ("chord", chord, isinstance(chord, _Default)),
            )
            if not left_out
        ]
        if given:
            name, value = given[0]
            raise InvalidParameterError(
                f"{name} = {value!r}: must be left out with measured profiles (it sets the "
                "synthesised irregularity; give either profiles or the synthesis settings)"
            )
    if alignment is not None:
        if not isinstance(alignment, Alignment):
            raise InvalidParameterError(
                f"alignment = {alignment!r}: must be a maglev.guideway.Alignment or None"
            )
        if length is not None:
            raise InvalidParameterError(
                f"length = {length} m: give either length (straight rails) or alignment "
                f"(whose length, {alignment.length} m, is the guideway's), not both"
            )
        length = alignment.length
    if length is None:
        length = 32.0 if measured is None else min(float(p.s[-1]) for p in measured.values())
    length = positive("length", length, "m")
    travel = length - START_X - OVERHANG
    if travel <= 0.0:
        raise InvalidParameterError(
            f"length = {length} m: must exceed {START_X + OVERHANG} m (start and overhang)"
        )
    synthesised = measured is None and irregular
    if synthesised:
        versine_bound = positive("versine_bound", versine_bound, "m", high=MAX_VERSINE_BOUND)
        chord = positive("chord", chord, "m")
        samples = math.floor(length / DEFAULT_SPACING * (1.0 + 1e-12)) + 1
        if samples > SYNTHESIS_MAX_SAMPLES:
            top = (SYNTHESIS_MAX_SAMPLES - 1) * DEFAULT_SPACING
            raise InvalidParameterError(
                f"length = {length} m: must be <= {top:g} m with a synthesised irregular "
                f"profile ({samples} samples per rail at {DEFAULT_SPACING} m; the limit is "
                f"{SYNTHESIS_MAX_SAMPLES}); for a longer run give measured profiles or "
                "irregular=False"
            )
    if t_end is None:
        # Rounded down to 10 ms, so that the output grid ends on the last sample.
        t_end = math.floor(travel / speed * 100.0) / 100.0
    elif measured is not None:
        _check_coverage(measured, START_X + OVERHANG + speed * t_end)
    if t_end > travel / speed:
        raise InvalidParameterError(
            f"t_end = {t_end} s: the conveyor would run off the {length} m guideway; "
            f"must be <= {travel / speed:.6g} s at {speed} m/s"
        )
    conveyor = ConveyorDesign(
        secondary_stiffness=secondary_stiffness,
        secondary_damping_ratio=secondary_damping_ratio,
        **design,
    )
    seed = None
    if measured is not None:
        _check_coverage(measured, START_X + OVERHANG + speed * float(t_end))
        rails, source = measured, "measured"
    elif synthesised:
        seed = checked_seed("irregularity_seed", irregularity_seed)
        rails = rail_profiles(length, seed=seed, psd=psd, versine_bound=versine_bound, chord=chord)
        source = "synthesised"
    else:
        rails, source = None, "flat"
    track = (
        None
        if alignment is None
        else TrackRun(alignment, START_X, speed, guidance_stiffness, guidance_damping_ratio)
    )
    model, builder, y0, reference = running_model(conveyor, rails, speed, track)
    y0, residual = trim_to_rails(model, y0, conveyor.gap_nominal)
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
            "irregularity_seed": seed,
            "profiles": rails,
            "profile_source": source,
            "trim_residual": residual,
            "trim": "exact" if np.abs(residual).max() <= 1e-9 else "least_squares",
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
    "PROFILE_MAX_SAMPLES",
    "SYNTHESIS_MAX_SAMPLES",
    "RunningStudy",
    "conveyor_running",
    "rail_profiles",
    "running_model",
    "running_stiffness_study",
    "sensor_accelerations",
    "sensor_points",
    "trim_to_rails",
]
