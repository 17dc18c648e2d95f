"""Figures of the EMS car on seed 000's guideway, like seed 000 Figs 8–11: one magnet's
vertical air gap, coil current and span deflection, and its lateral air gap, against its
track coordinate, one curve per magnet model, the guideway's sections marked.

Built on :class:`matplotlib.figure.Figure` (no pyplot), as :mod:`maglev.plot`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from maglev._maglev import InvalidParameterError

__all__ = ["plot_vehicle_gaps", "plot_vehicle_lateral"]

_LABELS = {"linear": "linear law", "table": "force table (nonlinear)"}
_STYLES = {
    "linear": {"color": "tab:blue", "lw": 0.9, "ls": "--", "zorder": 3},
    "table": {"color": "tab:red", "lw": 0.9, "ls": "-"},
}
_LEGEND = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": "small"}


def _runs(results: Any) -> dict[str, Any]:
    """label → Result from a VehicleComparison, one Result or a mapping label → Result."""
    if hasattr(results, "results") and isinstance(results.results, Mapping):
        results = results.results
    if hasattr(results, "t") and hasattr(results, "meta"):
        model = str(results.meta.get("magnet_model", "run"))
        return {model: results}
    if isinstance(results, Mapping) and results:
        return dict(results)
    raise InvalidParameterError(
        "results must be a VehicleComparison, a Result of vehicle_curve or a mapping label → Result"
    )


def _column(result: Any, magnet: str) -> int:
    names = list(result.magnet_names)
    if magnet not in names:
        raise InvalidParameterError(
            f"magnet = {magnet!r}: must be a magnet of the run, one of {names}"
        )
    return names.index(magnet)


def _station(result: Any, j: int) -> np.ndarray:
    """Track coordinate of magnet ``j`` [m]: the car centre's plus the magnet's offset
    along the car."""
    offsets = np.asarray(result.meta.get("magnet_offsets", np.zeros((j + 1, 2))), dtype=float)
    return np.asarray(result.meta["s"], dtype=float) + offsets[j, 0]


def _mark_sections(axes, sections, *, labels: bool = True) -> None:
    """Vertical lines at the joints between sections, and each section's name on top."""
    for ax in axes:
        for sec in sections[1:]:
            ax.axvline(float(sec["start"]), color="0.3", lw=0.8, ls=":")
    if not labels:
        return
    ax = axes[0]
    low, high = ax.get_xlim()
    for sec in sections:
        a, b = max(float(sec["start"]), low), min(float(sec["end"]), high)
        if b > a:
            ax.text(
                0.5 * (a + b),
                1.01,
                sec["name"],
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="bottom",
                fontsize="small",
            )


def _shade_start(axes, result: Any, j: int, settle: float) -> None:
    t = np.asarray(result.t, dtype=float)
    if settle <= 0.0 or t.size < 2 or t[0] >= settle:
        return
    s = _station(result, j)
    end = float(np.interp(min(settle, float(t[-1])), t, s))
    for k, ax in enumerate(axes):
        ax.axvspan(
            float(s[0]),
            end,
            color="0.85",
            alpha=0.6,
            lw=0,
            label="start transient (left out of the table)" if k == 0 else None,
        )


def _label(key: str) -> str:
    return _LABELS.get(key, key)


def _style(key: str, k: int) -> dict[str, Any]:
    return _STYLES.get(key, {"color": f"C{k + 2}", "lw": 0.9})


def _frame(runs: dict[str, Any], magnet: str):
    first = next(iter(runs.values()))
    return first, _column(first, magnet), list(first.meta["sections"])


def _difference_note(
    ax, runs: dict[str, Any], magnet: str, channel: str, scale: float, unit: str, settle: float
) -> None:
    """A note with the largest |table − linear| of ``channel`` at the same output times
    from ``settle`` [s] on (after the start transient)."""
    if "linear" not in runs or "table" not in runs:
        return
    a, b = runs["linear"], runs["table"]
    n = min(a.t.size, b.t.size)
    after = np.asarray(b.t)[:n] >= settle
    if not np.any(after):
        return
    d = np.asarray(getattr(b, channel))[:n, _column(b, magnet)]
    d = (d - np.asarray(getattr(a, channel))[:n, _column(a, magnet)])[after]
    ax.annotate(
        f"largest |table − linear| from t = {settle:g} s: {np.max(np.abs(d)) * scale:.3g} {unit}",
        xy=(0.99, 0.96),
        xycoords="axes fraction",
        ha="right",
        va="top",
        fontsize="x-small",
        bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.7", "alpha": 0.9},
    )


def _save(fig: Figure, path, dpi: float) -> None:
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)


def plot_vehicle_gaps(
    results: Any,
    path: str | os.PathLike | None = None,
    *,
    magnet: str = "bogie1_left_m1",
    settle: float = 1.0,
    dpi: float = 150.0,
) -> Figure:
    """Three stacked panels against the magnet's track coordinate [m]: its vertical air gap
    [mm] (seed 000 Figs 8–9), its coil current [A] and the downward span deflection under
    it [mm], one curve per model, the section joints dotted and named on top, the start
    transient shaded.

    Parameters
    ----------
    results : VehicleComparison, Result or mapping of str to Result
        Runs of :func:`maglev.scenarios.vehicle_curve` on one guideway (keys ``"linear"``
        and ``"table"`` get the study's labels).
    path : str or path-like, optional
        Save the figure there (format from the suffix); default not saved.
    magnet : str
        The magnet shown; default ``"bogie1_left_m1"`` (front bogie, left, front magnet).
    settle : float
        Start transient [s] shaded (0: none); default 1 (the study's).
    dpi : float
        Resolution when saving [dots per inch]; default 150.

    Returns
    -------
    matplotlib.figure.Figure
    """
    runs = _runs(results)
    first, j, sections = _frame(runs, magnet)
    fig = Figure(figsize=(10.0, 7.5), layout="constrained")
    ax_gap, ax_cur, ax_def = fig.subplots(3, 1, sharex=True)
    for k, (key, r) in enumerate(runs.items()):
        jj = _column(r, magnet)
        s = _station(r, jj)
        style = _style(key, k)
        ax_gap.plot(s, np.asarray(r.gap)[:, jj] * 1e3, label=_label(key), **style)
        ax_cur.plot(s, np.asarray(r.current)[:, jj], label=_label(key), **style)
        ax_def.plot(s, np.asarray(r.rail_deflection)[:, jj] * 1e3, label=_label(key), **style)
    nominal = (first.meta.get("trim") or {}).get("gap")
    if nominal is not None:
        ax_gap.axhline(nominal * 1e3, color="k", lw=0.6, label=f"nominal {nominal * 1e3:g} mm")
    ax_gap.set_ylabel("vertical air gap [mm]")
    ax_cur.set_ylabel("coil current [A]")
    ax_def.set_ylabel("span deflection [mm]")
    ax_def.set_xlabel(f"track coordinate of {magnet} [m]")
    s = _station(first, j)
    if s.size > 1:
        ax_def.set_xlim(float(s[0]), float(s[-1]))
    _shade_start((ax_gap, ax_cur, ax_def), first, j, settle)
    _mark_sections((ax_gap, ax_cur, ax_def), sections)
    for ax in (ax_gap, ax_cur, ax_def):
        ax.grid(True, alpha=0.3)
    ax_gap.legend(**_LEGEND)
    _difference_note(ax_gap, runs, magnet, "gap", 1e6, "µm", settle)
    _difference_note(ax_cur, runs, magnet, "current", 1.0, "A", settle)
    title = first.meta.get("speed_kmh")
    fig.suptitle(
        f"{magnet}: vertical air gap, coil current and span deflection"
        + (f", {title:g} km/h" if title is not None else "")
    )
    _save(fig, path, dpi)
    return fig


def plot_vehicle_lateral(
    results: Any,
    path: str | os.PathLike | None = None,
    *,
    magnet: str = "bogie1_left_m1",
    settle: float = 1.0,
    dpi: float = 150.0,
) -> Figure:
    """The magnet's lateral air gap (sensor offset from the rail centre line, left
    positive) [mm] against its track coordinate [m] (seed 000 Figs 10–11), one curve per
    model, the section joints dotted and named on top, the start transient shaded.

    Parameters are those of :func:`plot_vehicle_gaps`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    runs = _runs(results)
    first, j, sections = _frame(runs, magnet)
    fig = Figure(figsize=(10.0, 4.0), layout="constrained")
    ax = fig.subplots()
    for k, (key, r) in enumerate(runs.items()):
        jj = _column(r, magnet)
        ax.plot(
            _station(r, jj),
            np.asarray(r.lateral_gap)[:, jj] * 1e3,
            label=_label(key),
            **_style(key, k),
        )
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_ylabel("lateral air gap [mm]")
    ax.set_xlabel(f"track coordinate of {magnet} [m]")
    s = _station(first, j)
    if s.size > 1:
        ax.set_xlim(float(s[0]), float(s[-1]))
    _shade_start((ax,), first, j, settle)
    _mark_sections((ax,), sections)
    ax.grid(True, alpha=0.3)
    ax.legend(**_LEGEND)
    _difference_note(ax, runs, magnet, "lateral_gap", 1e6, "µm", settle)
    speed = first.meta.get("speed_kmh")
    fig.suptitle(f"{magnet}: lateral air gap" + (f", {speed:g} km/h" if speed is not None else ""))
    _save(fig, path, dpi)
    return fig
