"""The secondary-suspension stiffness study of seed 002 §4.2 on the lift-off: for each guide
spring stiffness, did the conveyor levitate stably, with what gap and current statistics,
and what does the linearised closed loop say (the eigenvalue that crosses into the right
half-plane as the spring softens)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from maglev import analysis
from maglev._maglev import InvalidParameterError
from maglev._validate import finite, flag, fresh_seed, non_negative, positive, show
from maglev.model import MAX_STIFFNESS
from maglev.result import Result
from maglev.scenarios.conveyor import (
    _SUSPENSION_FIELDS,
    ConveyorDesign,
    check_schedule,
    conveyor_liftoff,
    liftoff_model,
)

if TYPE_CHECKING:
    import pandas as pd

SEED_002_STIFFNESSES = (22.5e3, 25.0e3, 27.5e3, 30.0e3, 32.5e3)
"""Guide spring stiffnesses of seed 002 Figs 13–15 [N/m]."""

FAILURE_EVENTS = ("rail_contact", "collision", "unstable")
"""Event kinds that mean a levitation failed."""


def check_window(window) -> tuple[float, float]:
    """A statistics window ``(start, end)`` [s] with start < end, else InvalidParameterError."""
    try:
        start, end = window
    except (TypeError, ValueError):
        raise InvalidParameterError(
            f"window = {show(window)}: must be two times (start, end) [s] or None"
        ) from None
    start = finite("window[0]", start, "s", magnitude=1.0e9)
    end = finite("window[1]", end, "s", magnitude=1.0e9)
    if not start < end:
        raise InvalidParameterError(f"window = ({start:g}, {end:g}) s: must have start < end")
    return start, end


@dataclass
class SweepCase:
    """One stiffness of the sweep.

    Attributes
    ----------
    label : str
        ``"rigid"`` or the stiffness in kN/m.
    stiffness : float or None
        Guide spring stiffness [N/m]; None for the rigid conveyor.
    result : Result
        The lift-off run.
    eigenvalues : numpy.ndarray
        Closed-loop eigenvalues [1/s] linearised about the levitated equilibrium.
    stability : Any
        The linear model's verdict (``maglev.linear.Stability``).
    """

    label: str
    stiffness: float | None
    result: Result
    eigenvalues: np.ndarray
    stability: Any


@dataclass
class StiffnessSweep:
    """The whole sweep: one :class:`SweepCase` per stiffness and the summary ``table``."""

    cases: list[SweepCase]
    table: pd.DataFrame
    window: tuple[float, float]
    meta: dict[str, Any] = field(default_factory=dict)

    def plot_locus(self, path: str | None = None):
        """Closed-loop eigenvalues for every stiffness in the complex plane."""
        from maglev.plot import plot_eigenvalue_locus

        return plot_eigenvalue_locus(self, path)


def _statistics(result: Result, window: tuple[float, float], nominal: float) -> dict[str, float]:
    sel = (result.t >= window[0]) & (result.t <= window[1])
    gap = result.gap[sel]
    current = result.current[sel]
    if gap.size == 0:
        nan = float("nan")
        return dict.fromkeys(
            (
                "gap_mean_mm",
                "gap_std_um",
                "gap_ptp_um",
                "gap_worst_dev_um",
                "current_mean_A",
                "current_std_A",
                "current_max_abs_A",
            ),
            nan,
        )
    g1 = gap[:, 0]
    return {
        "gap_mean_mm": float(np.mean(g1) * 1e3),
        "gap_std_um": analysis.std(g1) * 1e6,
        "gap_ptp_um": analysis.peak_to_peak(g1) * 1e6,
        "gap_worst_dev_um": float(np.max(np.abs(gap - nominal)) * 1e6),
        "current_mean_A": float(np.mean(current[:, 0])),
        "current_std_A": analysis.std(current[:, 0]),
        "current_max_abs_A": float(np.max(np.abs(current))),
    }


def secondary_stiffness_sweep(
    stiffnesses: Sequence[float] = SEED_002_STIFFNESSES,
    *,
    damping_ratio: float = 0.3,
    include_rigid: bool = True,
    gap_tolerance: float = 0.25e-3,
    window: tuple[float, float] | None = None,
    t_up: tuple[float, float] = (1.0, 2.0),
    t_down: tuple[float, float] = (7.0, 8.0),
    **liftoff: Any,
) -> StiffnessSweep:
    """Runs the lift-off for each guide stiffness and judges the levitation.

    Parameters
    ----------
    stiffnesses : sequence of float
        Guide spring stiffnesses [N/m], each within (0, 1e12]; default those of seed 002
        (22.5–32.5 kN/m).
    damping_ratio : float, default 0.3
        ζ of the guide dampers (c = 2 ζ √(k m), m = car body mass / 4), within [0, 10];
        not applied to the rigid row.
    include_rigid : bool, default True
        Also run the conveyor without a secondary suspension (the first row).
    gap_tolerance : float, default 0.25e-3
        A run levitated stably if every corner gap stays within this of the nominal gap [m]
        (within (0, 1])
        over ``window`` and no rail contact, collision or instability happened while the
        controllers were on.
    window : (float, float) or None
        Statistics window [s]; default from 1 s after the lift-off ramp to the landing ramp.
    t_up, t_down : (float, float)
        Lift-off and landing ramps [s].
    **liftoff
        Further keyword arguments of :func:`maglev.scenarios.conveyor_liftoff` (``dt``,
        ``method``, design overrides such as ``mass``; the suspension's own, such as
        ``magnet_mass``, apply to the suspended rows only). ``noise_seed=None`` draws one
        seed for every case, recorded in ``meta``.

    Returns
    -------
    StiffnessSweep
        ``table`` has one row per case: ``label``, ``stiffness_N_per_m``, ``levitated``,
        ``linear_stable``, ``max_real_per_s`` (largest real part of a non-neutral closed-loop
        eigenvalue), ``critical_frequency_Hz``, ``critical_mode`` (the position coordinates
        dominating that eigenvector), the gap and current statistics of sensor 1 (front_left) over
        ``window``, ``gap_worst_dev_um`` over all corners, ``first_failure_s`` and
        ``first_failure`` (the first rail contact / collision / instability event).
    """
    from maglev import linear

    if "secondary_stiffness" in liftoff or "secondary_damping_ratio" in liftoff:
        name = (
            "secondary_stiffness"
            if "secondary_stiffness" in liftoff
            else ("secondary_damping_ratio")
        )
        raise InvalidParameterError(
            f"{name} = {show(liftoff[name])}: set by the sweep itself (use stiffnesses and "
            "damping_ratio)"
        )
    if isinstance(stiffnesses, str) or not isinstance(stiffnesses, Sequence | np.ndarray):
        raise InvalidParameterError(
            f"stiffnesses = {show(stiffnesses)}: must be a sequence of stiffnesses [N/m]"
        )
    ks = [
        positive(f"stiffnesses[{k}]", x, "N/m", high=MAX_STIFFNESS)
        for k, x in enumerate(stiffnesses)
    ]
    non_negative("damping_ratio", damping_ratio, "", high=10.0)
    flag("include_rigid", include_rigid)
    positive("gap_tolerance", gap_tolerance, "m", high=1.0)
    t_up, t_down, _ = check_schedule(t_up, t_down, liftoff.get("t_end", 10.0))
    if window is None:
        window = (t_up[1] + 1.0, t_down[0])
    else:
        window = check_window(window)
    cases_in: list[tuple[str, float | None]] = [("rigid", None)] if include_rigid else []
    cases_in += [(f"{k / 1e3:g} kN/m", k) for k in ks]
    design_keys = set(ConveyorDesign.__dataclass_fields__)
    design_over = {k: v for k, v in liftoff.items() if k in design_keys}
    run_over = {k: v for k, v in liftoff.items() if k not in design_keys}
    if "noise_seed" in design_over and design_over["noise_seed"] is None:
        design_over["noise_seed"] = fresh_seed()  # one drawn seed for every case (in meta)
    t_hold = 0.5 * (t_up[1] + t_down[0])
    cases, rows = [], []
    for label, k in cases_in:
        if k is None:  # the rigid conveyor: no suspension to set
            over = {n: v for n, v in design_over.items() if n not in _SUSPENSION_FIELDS}
        else:
            over = dict(design_over, secondary_stiffness=k, secondary_damping_ratio=damping_ratio)
        design = ConveyorDesign(**over)
        result = conveyor_liftoff(t_up=t_up, t_down=t_down, **run_over, **over)
        model, _, _ = liftoff_model(
            design, t_up=t_up, t_down=t_down, t_end=liftoff.get("t_end", 10.0)
        )
        eq = linear.equilibrium(model, design.levitated_state(model), t=t_hold)
        lin = linear.linearise(model, eq.y, t=t_hold)
        verdict = lin.verdict()
        on = [
            e for e in result.events if e.kind in FAILURE_EVENTS and t_up[0] <= e.time <= t_down[1]
        ]
        stats = _statistics(result, window, design.gap_nominal)
        levitated = (
            not on
            and result.t[-1] >= window[1]
            and stats["gap_worst_dev_um"] <= gap_tolerance * 1e6
        )
        critical = verdict.critical
        rows.append(
            {
                "label": label,
                "stiffness_N_per_m": np.nan if k is None else k,
                "levitated": bool(levitated),
                "linear_stable": bool(verdict.stable),
                "max_real_per_s": float(verdict.max_real),
                "critical_frequency_Hz": float(abs(np.imag(critical.eigenvalue)) / (2 * np.pi)),
                "critical_mode": ", ".join(critical.positions or critical.names),
                **stats,
                "first_failure_s": on[0].time if on else np.nan,
                "first_failure": f"{on[0].kind} ({on[0].element})" if on else "",
            }
        )
        cases.append(SweepCase(label, k, result, lin.eigenvalues, verdict))
    import pandas as pd  # here, not at the top: slow to import

    table = pd.DataFrame(rows)
    meta = {
        "damping_ratio": damping_ratio,
        "gap_tolerance": gap_tolerance,
        **run_over,
        **design_over,
    }
    return StiffnessSweep(cases=cases, table=table, window=window, meta=meta)
