"""Turns a run's status and the core's diagnostics into warnings (see :mod:`maglev.warnings`).

The core counts during the run (time at the command limit, stop penetration, lift-off,
contact changes) and estimates the fastest linear mode at the start; this module only
compares those numbers with the thresholds of :mod:`maglev.warnings` and words them.
"""

from __future__ import annotations

import math
import warnings as _warnings
from typing import TYPE_CHECKING

import numpy as np

from maglev import warnings as mw

if TYPE_CHECKING:  # pragma: no cover
    from maglev.result import Result

__all__ = ["issue_warnings", "run_warnings"]


def run_warnings(result: Result, *, method: str, dt: float) -> list[tuple[type[Warning], str]]:
    """The warnings a run deserves, as ``(category, message)`` pairs.

    Parameters
    ----------
    result : maglev.Result
        A run with its ``status`` and ``diagnostics``.
    method : {"rk4", "dopri5"}
        The integrator used (the step-size check applies to RK4).
    dt : float
        The RK4 step [s].
    """
    out: list[tuple[type[Warning], str]] = []
    status = result.status
    if not status.completed:
        t_end = result.meta.get("t_end")
        of = f" = {t_end:.6g} s" if isinstance(t_end, int | float) else ""
        out.append((mw.IncompleteRunWarning, f"the run stopped before t_end{of}: {status}"))
    d = result.diagnostics
    if not d:
        return out
    names = result.magnet_names
    on = np.asarray(d.get("control_on_time", []), dtype=float)
    longest = np.asarray(d.get("longest_saturation", []), dtype=float)
    for j, name in enumerate(names[: len(on)]):
        limit = max(0.1, mw.SATURATION_THRESHOLD * on[j])
        if on[j] > 0.0 and longest[j] > limit:
            out.append(
                (
                    mw.SaturationWarning,
                    f"magnet {name}: the controller's command sat at its limit for "
                    f"{longest[j]:.3g} s without a break ({d['saturated_time'][j]:.3g} s of "
                    f"{on[j]:.3g} s on); the loop was open meanwhile",
                )
            )
    for j, name in enumerate(names):
        if j < len(d.get("never_lifted", [])) and bool(d["never_lifted"][j]):
            out.append(
                (
                    mw.NoLiftoffWarning,
                    f"magnet {name} never lifted off its landing stops although its "
                    f"controller was on for {on[j]:.3g} s",
                )
            )
    depth = np.asarray(d.get("max_penetration", []), dtype=float)
    travel = np.asarray(d.get("stop_travel", []), dtype=float)
    for j, name in enumerate(result.stop_names[: len(depth)]):
        scale = travel[j] if math.isfinite(travel[j]) and travel[j] > 0.0 else math.inf
        if depth[j] > mw.PENETRATION_FRACTION * scale:
            out.append(
                (
                    mw.StopPenetrationWarning,
                    f"stop {name} was pressed in by {depth[j] * 1e3:.4g} mm, more than "
                    f"{mw.PENETRATION_FRACTION:g} of its free travel ({scale * 1e3:.4g} mm): "
                    "the load exceeds what the stop can carry",
                )
            )
    changes = np.asarray(d.get("contact_changes", []), dtype=np.int64)
    for j, name in enumerate(result.stop_names[: len(changes)]):
        if changes[j] > mw.CHATTER_CHANGES:
            out.append(
                (
                    mw.EventChatterWarning,
                    f"stop {name} changed contact {int(changes[j])} times (more than "
                    f"{mw.CHATTER_CHANGES}): the contact chatters, often a sign of a step "
                    "too large or of an unstable loop",
                )
            )
    dropped = int(d.get("events_dropped", 0))
    if dropped:
        out.append(
            (
                mw.EventChatterWarning,
                f"{dropped} events were not kept (a run keeps at most 10000)",
            )
        )
    rate = float(d.get("fastest_rate", math.nan))
    checks = (
        (
            float(d.get("stable_step", math.nan)),
            f"({rate:.4g} 1/s at the start, phase at t = "
            f"{d.get('fastest_rate_time', math.nan):.3g} s): that mode is damped wrongly",
        ),
        (
            float(d.get("contact_stable_step", math.nan)),
            f"after the first contact ({d.get('contact_element', '')} at t = "
            f"{d.get('contact_time', math.nan):.4g} s, {d.get('contact_rate', math.nan):.4g} "
            "1/s): the contact is integrated wrongly",
        ),
    )
    for bound, where in checks:
        if method == "rk4" and math.isfinite(bound) and dt > mw.STEP_MARGIN * bound:
            out.append(
                (
                    mw.StepSizeWarning,
                    f"dt = {dt:g} s is more than {mw.STEP_MARGIN:g} of RK4's stability bound "
                    f"{bound:.3g} s for the fastest linear mode {where}; use dt <= "
                    f"{mw.STEP_MARGIN * bound:.3g} s",
                )
            )
    clamped: dict[str, list[float]] = {}
    for e in result.events:
        if e.kind == "table_range":
            clamped.setdefault(e.element, []).append(e.time)
    for element, times in clamped.items():
        out.append(
            (
                mw.TableRangeWarning,
                f"{element}: the force-table lookup left the table {len(times)} time(s) (first "
                f"at t = {times[0]:.4g} s) and was clamped to its edge: forces there are the "
                "edge's, not the magnet's",
            )
        )
    return out


def issue_warnings(result: Result, *, method: str, dt: float, stacklevel: int = 3) -> None:
    """Issues :func:`run_warnings` with :func:`warnings.warn` and keeps their text in
    ``result.warnings``."""
    found = run_warnings(result, method=method, dt=dt)
    result.warnings = [message for _, message in found]
    for category, message in found:
        _warnings.warn(message, category, stacklevel=stacklevel)
