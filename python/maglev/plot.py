"""Figures like the seeds': gap and coil-current histories of the four corners with their
events, runs through curves, the running stiffness study (seed 002 Fig. 15), force tables
(seed 000 Figs 5–6) and the magnet-model study.

The figures are built on :class:`matplotlib.figure.Figure` directly, not through pyplot: no
global figure state, no GUI backend, nothing opened on screen, and saving renders with Agg,
so it works on a machine without a display. In Jupyter the returned figure displays inline.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

if TYPE_CHECKING:  # pragma: no cover
    from .result import Result

__all__ = [
    "plot_curve_passage",
    "plot_eigenvalue_locus",
    "plot_force_surface",
    "plot_force_vs_current",
    "plot_liftoff",
    "plot_magnet_models",
    "plot_running_study",
    "reference_gap",
]


def reference_gap(reference: Any, t: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Sample a gap reference for plotting.

    Parameters
    ----------
    reference : callable, (times, values) pair, mapping or None
        A callable c_ref(t) [m] of time [s] (e.g. :class:`maglev.control.Reference`), a pair
        of knot arrays (times [s], values [m]) interpolated linearly and held outside, or a
        mapping with keys ``"times"`` and ``"values"``.
    t : numpy.ndarray (n,)
        Times of the run [s].

    Returns
    -------
    (times, gap) or None
        Sample times [s] (the run's times plus any knots inside them, so ramp corners are
        exact) and the reference gap [m]; None when ``reference`` is missing or not usable.
    """
    t = np.asarray(t, dtype=float)
    if reference is None or t.size == 0:
        return None
    if callable(reference):
        ts = t
        if hasattr(reference, "times"):  # e.g. maglev.control.Reference: add its knots
            ts = _with_knots(t, reference.times)
        return ts, _evaluate(reference, ts)
    if isinstance(reference, Mapping):
        knots = (reference.get("times"), reference.get("values"))
    elif isinstance(reference, tuple | list) and len(reference) == 2:
        knots = (reference[0], reference[1])
    else:
        return None
    try:
        tk = np.asarray(knots[0], dtype=float)
        vk = np.asarray(knots[1], dtype=float)
    except (TypeError, ValueError):
        return None
    if tk.ndim != 1 or tk.shape != vk.shape or tk.size == 0:
        return None
    ts = _with_knots(t, tk)
    return ts, np.interp(ts, tk, vk)


def _with_knots(t: np.ndarray, knots) -> np.ndarray:
    """The sorted union of ``t`` and the knot times that fall inside [t[0], t[-1]]."""
    try:
        tk = np.asarray(knots, dtype=float).ravel()
    except (TypeError, ValueError):
        return t
    return np.union1d(t, tk[(tk >= t[0]) & (tk <= t[-1])])


def _evaluate(func, ts: np.ndarray) -> np.ndarray:
    """func(ts) as a float array of ts's shape, falling back to one call per sample."""
    try:
        out = np.asarray(func(ts), dtype=float)
        if out.shape == ts.shape:
            return out
    except (TypeError, ValueError):
        pass
    return np.array([float(func(x)) for x in ts])


# Legends outside the axes, on the right: they never hide a curve (and never need loc="best",
# which is slow on long runs).
_LEGEND = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": "small"}

# One look per corner: colour, line style, width and a hollow marker, widest first, so that
# corners that coincide (a symmetric run) still show as four distinct lines.
_CORNER_STYLES = (
    {"ls": "-", "lw": 2.6, "marker": "o"},
    {"ls": "--", "lw": 2.0, "marker": "s"},
    {"ls": "-.", "lw": 1.5, "marker": "^"},
    {"ls": ":", "lw": 1.2, "marker": "x"},
)

# Event kinds and their marker colour; anything else is drawn grey.
_EVENT_COLORS = {
    "liftoff": "tab:green",
    "touchdown": "tab:brown",
    "contact": "tab:purple",
    "rail_contact": "tab:red",
    "collision": "tab:red",
    "unstable": "tab:red",
}
_MAX_EVENT_MARKS = 12


def _corner_style(k: int, n_samples: int) -> dict[str, Any]:
    """Line keywords of corner ``k``: colour, style, width and markers every ~1/12 of the
    run, staggered between corners so that coinciding lines show every marker."""
    style = dict(_CORNER_STYLES[k % len(_CORNER_STYLES)])
    step = max(n_samples // 12, 1)
    style.update(
        color=f"C{k % 10}",
        markevery=(((k % len(_CORNER_STYLES)) * step) // len(_CORNER_STYLES), step),
        ms=5.0,
        mfc="none",
    )
    return style


def _spread_note(values: np.ndarray, scale: float, unit: str) -> str | None:
    """A note when the columns of ``values`` (n, m) coincide to 1 % of their range: their
    largest spread across columns, in ``unit`` (``values`` times ``scale``); else None."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[1] < 2 or v.shape[0] == 0:
        return None
    finite = np.isfinite(v).all(axis=1)
    if not finite.any():
        return None
    v = v[finite] * scale
    spread = float(np.max(np.ptp(v, axis=1)))
    span = float(np.ptp(v))
    if span == 0.0 or spread > 0.01 * span:
        return None
    size = "below 0.001" if spread < 1e-3 else f"{spread:.2g}"
    return f"all {v.shape[1]} corners coincide (largest spread {size} {unit})"


def _event_groups(events: Any, status: Any = None) -> list[tuple[float, str, str]]:
    """Events grouped by kind and time (to 1 µs): (time [s], kind, label) in time order,
    plus the run's stop when its status says it did not complete."""
    groups: dict[tuple[str, float], list[str]] = {}
    for e in events or ():
        key = (str(e.kind), round(float(e.time), 6))
        groups.setdefault(key, []).append(str(e.element))
    out = []
    for (kind, time), elements in groups.items():
        if len(elements) == 1:
            where = f" ({elements[0]})" if elements[0] else ""
        else:
            where = f" ×{len(elements)}"
        out.append((time, kind, f"{kind}{where}, {time:.4g} s"))
    if status is not None and not getattr(status, "completed", True):
        time = float(getattr(status, "time", np.nan))
        kind = str(getattr(status, "kind", "stopped"))
        if np.isfinite(time) and (kind, round(time, 6)) not in groups:
            out.append((time, kind, f"run stopped: {kind}, {time:.4g} s"))
    out.sort(key=lambda g: g[0])
    return out


def _mark_events(
    axes: Any,
    groups: list[tuple[float, str, str]],
    *,
    scale: float = 1.0,
    offset: float = 0.0,
    labels: bool = True,
    inside: bool = False,
) -> None:
    """Vertical lines on every axis in ``axes`` at ``offset + scale · time`` of each event
    (default the time [s]; a start station and a speed give the station [m]), labelled on
    the first axis (above it, or with ``inside`` just above its bottom, left of each line); at
    most ``_MAX_EVENT_MARKS``."""
    if not groups:
        return
    shown = groups[:_MAX_EVENT_MARKS]
    for ax in axes:
        for time, kind, _ in shown:
            # vlines (a collection, not a Line2D): the data lines stay the axes' only lines.
            ax.vlines(
                offset + time * scale,
                0.0,
                1.0,
                transform=ax.get_xaxis_transform(),
                colors=_EVENT_COLORS.get(kind, "0.4"),
                linestyles=(0, (4, 3)),
                linewidths=0.9,
            )
    if not labels:
        return
    first = axes[0]
    # Labels horizontal; successive ones alternate between two rows so that events close in
    # time stay legible.
    for n, (time, kind, label) in enumerate(shown):
        row = 9 * (n % 2)
        first.annotate(
            label,
            xy=(offset + time * scale, 0.0 if inside else 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(-3, 3 + row) if inside else (0, 2 + row),
            textcoords="offset points",
            ha="right" if inside else "center",
            va="bottom",
            fontsize="x-small",
            color=_EVENT_COLORS.get(kind, "0.3"),
        )
    if len(groups) > len(shown):
        first.annotate(
            f"… {len(groups) - len(shown)} more events not marked",
            xy=(1.0, 0.02),
            xycoords="axes fraction",
            ha="right",
            va="bottom",
            fontsize="x-small",
        )


def _note(ax: Any, text: str | None, x: float = 0.99, y: float = 0.04) -> None:
    """A small boxed note in ``ax`` at axes fraction (x, y), right-aligned at x = 0.99 and
    centred otherwise (nothing when ``text`` is None)."""
    if text:
        ax.annotate(
            text,
            xy=(x, y),
            xycoords="axes fraction",
            ha="right" if x >= 0.99 else "center",
            va="bottom",
            fontsize="x-small",
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "0.7", "alpha": 0.9},
        )


def plot_liftoff(
    result: Result,
    path: str | os.PathLike[str] | None = None,
    *,
    show_command: bool = False,
    title: str | None = None,
    dpi: float = 150.0,
) -> Figure:
    """Two stacked panels over time: corner gaps [mm] with the reference, coil currents [A],
    and the run's events.

    Like seed 001 Figs 9–10 and seed 002 Fig 6. The reference gap is drawn dashed black when
    ``result.meta["reference"]`` is present (see :func:`reference_gap` for the forms
    accepted). Each corner has its own colour, line style, width and marker, so corners that
    coincide stay visible; when they coincide a note gives their largest spread. Events
    (lift-off, touchdown, contact, instability …, grouped by kind and time) are vertical
    dashed lines labelled with kind and time [s]; a run that stopped early is marked where
    it stopped.

    Parameters
    ----------
    result : maglev.result.Result
        The run to plot.
    path : str or path-like, optional
        Save the figure there (format from the suffix, e.g. ``.png``); the folder must exist.
        Default: not saved.
    show_command : bool, default False
        Also draw the current commands ``current_ref`` [A], dotted.
    title : str, optional
        Figure title. Default: ``result.meta["title"]`` if set, else a generic title.
    dpi : float, default 150.0
        Resolution when saving [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = Figure(figsize=(9.0, 6.0), layout="constrained")
    ax_gap, ax_cur = fig.subplots(2, 1, sharex=True)
    t = result.t
    styles = [_corner_style(k, t.size) for k in range(len(result.magnet_names))]

    for j, name in enumerate(result.magnet_names):
        ax_gap.plot(t, result.gap[:, j] * 1e3, label=name, **styles[j])
    ref = reference_gap(result.meta.get("reference"), t)
    if ref is not None:
        ax_gap.plot(ref[0], ref[1] * 1e3, color="k", ls="--", lw=1.0, label="reference")
    ax_gap.set_ylabel("air gap [mm]")
    ax_gap.grid(True, alpha=0.3)
    ax_gap.legend(**_LEGEND)
    _note(ax_gap, _spread_note(result.gap, 1e6, "µm"), x=0.5, y=0.55)

    for j, name in enumerate(result.magnet_names):
        ax_cur.plot(t, result.current[:, j], label=name, **styles[j])
        if show_command:
            ax_cur.plot(
                t,
                result.current_ref[:, j],
                color=styles[j]["color"],
                ls=":",
                lw=1.0,
                label=f"{name} (command)",
            )
    ax_cur.set_ylabel("coil current [A]")
    ax_cur.set_xlabel("time [s]")
    ax_cur.grid(True, alpha=0.3)
    ax_cur.legend(**_LEGEND)
    _note(ax_cur, _spread_note(result.current, 1e3, "mA"), x=0.5, y=0.55)
    if t.size > 1:
        ax_cur.set_xlim(float(t[0]), float(t[-1]))
    _mark_events((ax_gap, ax_cur), _event_groups(result.events, getattr(result, "status", None)))

    fig.suptitle(title or result.meta.get("title") or "Gap and coil current of each magnet")
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


def plot_eigenvalue_locus(sweep: Any, path: str | os.PathLike | None = None, *, dpi: int = 150):
    """Closed-loop eigenvalues of a stiffness sweep (``maglev.scenarios.sweep``) in the
    complex plane, one colour per case, with a zoom on the region near the imaginary axis.

    Neutral eigenvalues (|λ| < 1e-6 1/s: the unguided x, y and yaw of the conveyor) are
    left out. Returns the figure; saves it to ``path`` if given.
    """
    from matplotlib import colormaps

    fig = Figure(figsize=(11, 5), layout="constrained")
    ax_all, ax_zoom = fig.subplots(1, 2)
    cmap = colormaps["viridis"]
    n = len(sweep.cases)
    for k, case in enumerate(sweep.cases):
        lam = np.asarray(case.eigenvalues)
        lam = lam[np.abs(lam) > 1e-6]
        color = "k" if case.stiffness is None else cmap(k / max(n - 1, 1))
        marker = "x" if case.stiffness is None else "o"
        for ax in (ax_all, ax_zoom):
            ax.scatter(lam.real, lam.imag, s=14, color=color, marker=marker, label=case.label)
    for ax in (ax_all, ax_zoom):
        ax.axvline(0.0, color="0.4", lw=0.8)
        ax.axhline(0.0, color="0.8", lw=0.6)
        ax.set_xlabel("Re λ [1/s]")
        ax.set_ylabel("Im λ [rad/s]")
        ax.grid(True, alpha=0.3)
    ax_zoom.set_xlim(-60.0, 20.0)
    ax_zoom.set_ylim(-150.0, 150.0)
    ax_zoom.set_title("near the imaginary axis")
    ax_all.set_title("all non-neutral eigenvalues")
    ax_zoom.legend(**_LEGEND)
    fig.suptitle("Closed-loop eigenvalues vs guide spring stiffness (lift-off hold, 3 mm)")
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


def plot_curve_passage(
    alignment: Any,
    results: Mapping[str, Result],
    path: str | os.PathLike | None = None,
    *,
    start: float = 1.0,
    dpi: int = 150,
):
    """A run through a curve: the alignment's plan view, its curvature [1/km] (left axis) and
    cant [°] (right axis) against the track coordinate, and every corner's gap deviation
    from nominal [mm] against the track coordinate of the car centre, one column per result,
    with the ±1 mm allowance and the runs' events marked.

    Parameters
    ----------
    alignment : maglev.guideway.Alignment
        The guideway the runs rode.
    results : mapping of str to Result
        Runs to compare (label → result), e.g. rigid and with a secondary suspension; each
        with ``meta["speed"]`` [m/s] (as :func:`maglev.scenarios.conveyor_running` gives)
        and, optionally, ``meta["design"]["gap_nominal"]`` [m] (default 3 mm).
    path : path-like, optional
        Where to save the figure (PNG at ``dpi``).
    start : float, default 1.0
        Track coordinate of the car centre at t = 0 [m].
    dpi : int, default 150
        Resolution when saving [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    s = np.linspace(0.0, alignment.length, 600)
    geometry = alignment.evaluate(s)
    fig = Figure(figsize=(11, 6.5), layout="constrained")
    grid = fig.add_gridspec(2, max(2, len(results)))
    plan = fig.add_subplot(grid[0, 0])
    plan.plot(geometry["x"], geometry["y"], color="k")
    for joint in alignment.section_starts[1:]:
        p = alignment.evaluate([joint])
        plan.plot(p["x"], p["y"], "o", color="tab:red", ms=4)
    plan.set_aspect("equal", adjustable="datalim")
    plan.set_xlabel("x [m]")
    plan.set_ylabel("y [m]")
    plan.set_title("plan view (section joints ●)", fontsize="medium")
    profile = fig.add_subplot(grid[0, 1:])
    (curvature,) = profile.plot(s, geometry["curvature"] * 1e3, color="tab:blue", label="curvature")
    profile.set_xlabel("track coordinate s [m]")
    profile.set_ylabel("curvature [1/km]", color="tab:blue")
    profile.tick_params(axis="y", colors="tab:blue")
    profile.grid(True, alpha=0.3)
    cant_axis = profile.twinx()
    (cant,) = cant_axis.plot(
        s, np.degrees(geometry["cant"]), color="tab:orange", ls="--", label="cant"
    )
    cant_axis.set_ylabel("cant [°]", color="tab:orange")
    cant_axis.tick_params(axis="y", colors="tab:orange")
    profile.legend(handles=[curvature, cant], loc="center", fontsize="small")
    profile.set_title("curvature and cant along the track", fontsize="medium")
    axes = []
    for column, (label, r) in enumerate(results.items()):
        ax = fig.add_subplot(grid[1, column], sharey=axes[0] if axes else None)
        axes.append(ax)
        speed = float(r.meta.get("speed", 0.0))
        nominal = float((r.meta.get("design") or {}).get("gap_nominal", 3e-3))
        station = start + speed * r.t
        deviation = (r.gap - nominal) * 1e3
        for k, name in enumerate(r.magnet_names):
            ax.plot(station, deviation[:, k], label=name, **_corner_style(k, r.t.size))
        ax.axhline(1.0, color="k", lw=0.7, ls="--", label="±1 mm allowance")
        ax.axhline(-1.0, color="k", lw=0.7, ls="--")
        ax.set_xlabel("car centre s [m]")
        ax.set_ylabel(f"gap − {nominal * 1e3:g} mm [mm]")
        peak = np.nanmax(np.abs(deviation)) if np.isfinite(deviation).any() else np.nan
        ax.set_title(f"{label}: peak |deviation| {peak:.2f} mm", fontsize="medium")
        ax.grid(True, alpha=0.3)
        groups = _event_groups(r.events, getattr(r, "status", None))
        _mark_events([ax], groups, scale=speed, offset=start, inside=True)
        _note(ax, _spread_note(r.gap, 1e6, "µm"))
        if column == len(results) - 1:
            ax.legend(**_LEGEND)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


def plot_running_study(
    study: Any,
    path: str | os.PathLike | None = None,
    *,
    gap_allowance: float = 1.0e-3,
    acceleration_spec: float = 1.0,
    dpi: float = 150.0,
) -> Figure:
    """The running stiffness study (:func:`maglev.scenarios.running_stiffness_study`), like
    seed 002 Fig. 15: per case, the standard deviation at sensor 1 (bars) and the peak
    (markers, labelled pass/fail) of the gap deviation from nominal [mm; peak over all
    corners] and of the car-body vertical acceleration at sensor 1 [m/s²], against the
    specification lines the study judges the peaks by.

    Parameters
    ----------
    study : maglev.scenarios.running.RunningStudy
        The study; its ``table`` has the columns ``label``, ``gap_std_mm``,
        ``gap_peak_dev_mm``, ``acceleration_std`` and ``acceleration_peak``.
    path : str or path-like, optional
        Save the figure there (format from the suffix); default not saved.
    gap_allowance : float, default 1e-3
        The gap allowance ±``gap_allowance`` [m] drawn on the gap panel (the study's
        ``GAP_ALLOWANCE``).
    acceleration_spec : float, default 1.0
        The acceleration specification [m/s²] drawn on the acceleration panel (the study's
        ``ACCELERATION_SPEC``).
    dpi : float, default 150
        Resolution when saving [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    table = study.table
    fig = Figure(figsize=(10.0, 4.8), layout="constrained")
    ax_gap, ax_acc = fig.subplots(1, 2)
    labels = [str(v) for v in table["label"]]
    x = np.arange(len(labels))
    panels = (
        (
            ax_gap,
            table["gap_std_mm"],
            table["gap_peak_dev_mm"],
            gap_allowance * 1e3,
            "tab:blue",
            ("standard deviation, sensor 1", "peak |gap − nominal|, any corner"),
            "gap deviation from nominal [mm]",
            f"allowance ±{gap_allowance * 1e3:g} mm",
        ),
        (
            ax_acc,
            table["acceleration_std"],
            table["acceleration_peak"],
            acceleration_spec,
            "tab:orange",
            ("standard deviation, sensor 1", "peak |acceleration|, sensor 1"),
            "car-body vertical acceleration [m/s²]",
            f"specification {acceleration_spec:g} m/s²",
        ),
    )
    for ax, std, peak, limit, color, names, ylabel, limit_label in panels:
        std = np.asarray(std, dtype=float)
        peak = np.asarray(peak, dtype=float)
        ax.bar(x, std, color=color, alpha=0.85, label=names[0])
        ax.plot(x, peak, "D", color="k", mfc="none", ms=6, ls="none", label=names[1])
        ax.axhline(limit, color="tab:red", lw=1.2, ls="--", label=limit_label)
        passed = peak <= limit
        for xi, p, ok in zip(x, peak, passed, strict=True):
            if np.isfinite(p):
                ax.annotate(
                    "pass" if ok else "fail",
                    xy=(xi, p),
                    xytext=(0, 5),
                    textcoords="offset points",
                    ha="center",
                    fontsize="x-small",
                    color="tab:green" if ok else "tab:red",
                )
        top = np.nanmax(np.concatenate([peak, std, [limit]]))
        ax.set_ylim(0.0, 1.2 * top)
        ax.set_xticks(x, labels, rotation=30, ha="right")
        ax.set_xlabel("guide spring stiffness")
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    window = getattr(study, "window", None)
    since = f", from t = {window[0]:g} s" if window else ""
    fig.suptitle(f"Running at constant speed over the irregular rail{since} (pass/fail on peaks)")
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


# ---- magnets: force tables and the magnet-model study ------------------------------------------
def _lift_at_zero_lateral(table: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Current knots [A], gap knots [m] and lift [N] (n_i, n_c) of a table at lateral 0."""
    lift = np.asarray(table.lift)
    if lift.ndim == 3:
        lateral = np.asarray(table.lateral)
        if lateral[0] > 0.0 or lateral[-1] < 0.0:
            raise ValueError(
                f"the table's lateral axis {lateral[0]}…{lateral[-1]} m does not contain 0"
            )
        lift = np.asarray(table.force(table.current[:, None], table.gap[None, :], 0.0))
    return np.asarray(table.current), np.asarray(table.gap), lift


def plot_force_surface(
    table: Any,
    path: str | os.PathLike | None = None,
    *,
    n: int = 81,
    title: str | None = None,
    dpi: float = 150.0,
) -> Figure:
    """The lift surface F(current, gap) of a force table at lateral offset 0, like seed 000
    Fig. 6: a 3-D surface (left) and filled contours with labelled isolines (right), both
    from the core's spline interpolation on an ``n`` × ``n`` grid over the table's range,
    with the table's knots marked on the contour map.

    Parameters
    ----------
    table : maglev.tables.ForceTable
        The table (a lateral axis, if any, must contain 0).
    path : path-like, optional
        Save the figure there (format from the suffix); default not saved.
    n : int, default 81
        Samples per axis of the interpolated surface.
    title : str, optional
        Figure title; default names the table's grid.
    dpi : float, default 150
        Resolution when saving [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    current, gap, lift = _lift_at_zero_lateral(table)
    i = np.linspace(current[0], current[-1], int(n))
    c = np.linspace(gap[0], gap[-1], int(n))
    force = np.asarray(table.force(i[:, None], c[None, :], 0.0)) * 1e-3  # kN, (n_i, n_c)
    ii, cc = np.meshgrid(i, c * 1e3, indexing="ij")
    fig = Figure(figsize=(12.0, 5.0), layout="constrained")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot_surface(ii, cc, force, cmap="viridis", linewidth=0, antialiased=True)
    ax3.set_xlabel("coil current [A]")
    ax3.set_ylabel("air gap [mm]")
    ax3.set_zlabel("lift force [kN]")
    ax3.view_init(elev=25.0, azim=-130.0)
    ax = fig.add_subplot(1, 2, 2)
    from matplotlib.ticker import MaxNLocator

    levels = MaxNLocator(nbins=20, steps=[1, 2, 5, 10]).tick_values(0.0, float(np.max(force)))
    filled = ax.contourf(ii, cc, force, levels=levels, cmap="viridis")
    lines = ax.contour(ii, cc, force, levels=levels[2::2], colors="k", linewidths=0.6)
    ax.clabel(lines, fmt="%g kN", fontsize=7)
    ki, kc = np.meshgrid(current, gap * 1e3, indexing="ij")
    ax.plot(ki.ravel(), kc.ravel(), ".", color="w", ms=1.5, alpha=0.7)
    ax.set_xlabel("coil current [A]")
    ax.set_ylabel("air gap [mm]")
    ax.set_title("lift force [kN]; table knots ·", fontsize="medium")
    fig.colorbar(filled, ax=ax, label="lift force [kN]")
    lateral = "" if np.asarray(table.lift).ndim == 2 else " at lateral offset 0"
    fig.suptitle(
        title or f"Force table: lift F(current, gap){lateral}, {current.size} × {gap.size} knots"
    )
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


def plot_force_vs_current(
    table: Any,
    gaps: Any = (6e-3, 8e-3, 10e-3, 12e-3),
    path: str | os.PathLike | None = None,
    *,
    magnet: Any = None,
    title: str | None = None,
    dpi: float = 150.0,
) -> Figure:
    """Lift force against coil current at fixed gaps, lateral offset 0, like seed 000
    Fig. 5: the table (spline, solid; knots as dots where a gap is a knot) and, with
    ``magnet``, the unsaturated closed form ``μ0 N² A i²/(4 c²)`` (dashed) with N =
    ``magnet.turns`` and A = ``magnet.pole_area`` (one pole face) for comparison.

    Parameters
    ----------
    table : maglev.tables.ForceTable
        The table.
    gaps : sequence of float, default (6e-3, 8e-3, 10e-3, 12e-3)
        Gaps [m] of the curves, inside the table's gap range.
    path : path-like, optional
        Save the figure there; default not saved.
    magnet : maglev.magnetics.UCoreMagnet, optional
        The magnet whose unsaturated closed form is drawn (e.g.
        ``maglev.magnetics.ems_u_magnet()`` for the ``"ems_u_magnet"`` table); default None
        (not drawn).
    title : str, optional
        Figure title.
    dpi : float, default 150
        Resolution when saving [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    current, gap_knots, lift = _lift_at_zero_lateral(table)
    gaps = np.atleast_1d(np.asarray(gaps, dtype=float))
    low, high = gap_knots[0], gap_knots[-1]
    bad = gaps[(gaps < low) | (gaps > high)]
    if bad.size:
        raise ValueError(f"gaps {bad.tolist()} m: outside the table's gap range {low}…{high} m")
    i = np.linspace(current[0], current[-1], 200)
    fig = Figure(figsize=(8.0, 5.5), layout="constrained")
    ax = fig.add_subplot()
    mu0 = 4e-7 * np.pi
    top = 0.0
    for k, c in enumerate(gaps):
        color = f"C{k % 10}"
        f = np.asarray(table.force(i, c, 0.0)) * 1e-3
        top = max(top, float(np.max(f)))
        ax.plot(i, f, color=color, lw=1.6, label=f"{c * 1e3:g} mm, table")
        on_knot = np.flatnonzero(np.isclose(gap_knots, c, rtol=0.0, atol=1e-9))
        if on_knot.size:
            ax.plot(current, lift[:, on_knot[0]] * 1e-3, "o", color=color, ms=3)
        if magnet is not None:
            closed = mu0 * magnet.turns**2 * magnet.pole_area * i**2 / (4.0 * c * c) * 1e-3
            ax.plot(i, closed, color=color, ls="--", lw=1.0, label=f"{c * 1e3:g} mm, unsaturated")
    ax.set_ylim(0.0, 1.15 * top)
    ax.set_xlim(float(i[0]), float(i[-1]))
    ax.set_xlabel("coil current [A]")
    ax.set_ylabel("lift force [kN]")
    ax.grid(True, alpha=0.3)
    ax.legend(**_LEGEND)
    note = ""
    if magnet is not None:
        note = f"; dashed: μ0N²Ai²/(4c²), N = {magnet.turns:g}, A = {magnet.pole_area:.4g} m²"
    ax.set_title(f"table: solid (knots ●){note}", fontsize="small")
    fig.suptitle(title or "Lift force against current at fixed gaps (lateral offset 0)")
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig


_LAW_COLORS = {"empm": "tab:blue", "table": "tab:orange", "linear": "tab:green"}
_COIL_STYLES = {"current": "-", "voltage": "--"}


def plot_magnet_models(
    study: Any, path: str | os.PathLike | None = None, *, dpi: float = 150.0
) -> Figure:
    """The magnet-model study (:func:`maglev.scenarios.magnet_model_study`): gap (with the
    reference), coil current and coil voltage of front_left for every run, around the
    lift-off (left column) and the landing (right column). Colour: force law; line style:
    coil (solid current driver, dashed voltage coil). The voltage panel shows the voltage
    coil's applied voltage and, thin dotted, the voltage ``R i + dψ/dt`` the ideal driver's
    current history would need from the same coil. When the study ran both laws on a coil,
    a last row shows the force law's effect alone: table current minus EM-PM-law current
    on that coil [A].

    Parameters
    ----------
    study : maglev.scenarios.magnets.MagnetModelStudy
        The study.
    path : str or path-like, optional
        Save the figure there (format from the suffix); default not saved.
    dpi : float, default 150
        Resolution when saving [dots per inch].

    Returns
    -------
    matplotlib.figure.Figure
    """
    t_up = study.meta["t_up"]
    t_down = study.meta["t_down"]
    spans = ((t_up[0] - 0.15, t_up[1] + 0.35), (t_down[0] - 0.35, t_down[1] + 0.35))
    by = {(c.force_law, c.coil): c for c in study.cases}
    pairs = [
        coil for coil in ("current", "voltage") if ("empm", coil) in by and ("table", coil) in by
    ]
    rows = 4 if pairs else 3
    fig = Figure(figsize=(12.0, 2.6 * rows + 0.6), layout="constrained")
    axes = fig.subplots(rows, 2, sharey="row", squeeze=False)
    supply = study.findings.get("supply_voltage_V")
    for col, (t0, t1) in enumerate(spans):
        ax_g, ax_i, ax_u = axes[:3, col]
        for case in study.cases:
            r = case.result
            sel = (r.t >= t0) & (r.t <= t1)
            color = _LAW_COLORS.get(case.force_law, "k")
            ls = _COIL_STYLES.get(case.coil, "-")
            ax_g.plot(r.t[sel], r.gap[sel, 0] * 1e3, color=color, ls=ls, lw=1.3, label=case.label)
            ax_i.plot(r.t[sel], r.current[sel, 0], color=color, ls=ls, lw=1.3, label=case.label)
            if case.coil == "voltage":
                ax_u.plot(r.t[sel], r.voltage[sel, 0], color=color, ls=ls, lw=1.3, label=case.label)
            else:
                ax_u.plot(
                    r.t[sel],
                    case.required_voltage[sel, 0],
                    color=color,
                    ls=":",
                    lw=1.0,
                    label=f"{case.label}: R i + dψ/dt needed",
                )
        first = study.cases[0].result
        sel = (first.t >= t0) & (first.t <= t1)
        ref = reference_gap(first.meta.get("reference"), first.t[sel])
        if ref is not None:
            ax_g.plot(ref[0], ref[1] * 1e3, color="k", lw=0.8, ls="-.", label="reference")
        if pairs:
            ax_d = axes[3, col]
            for coil in pairs:
                a, b = by[("empm", coil)].result, by[("table", coil)].result
                n = min(a.t.size, b.t.size)
                sel = (a.t[:n] >= t0) & (a.t[:n] <= t1)
                diff = b.current[:n, 0] - a.current[:n, 0]
                ax_d.plot(
                    a.t[:n][sel],
                    diff[sel],
                    color="k" if coil == "current" else "tab:red",
                    ls=_COIL_STYLES[coil],
                    lw=1.1,
                    label=f"table − EM-PM law, {coil} {'driver' if coil == 'current' else 'coil'}",
                )
            ax_d.axhline(0.0, color="0.5", lw=0.6)
        for ax in axes[:, col]:
            ax.grid(True, alpha=0.3)
            ax.set_xlim(t0, t1)
        axes[-1, col].set_xlabel("time [s]")
        ax_g.set_title("lift-off" if col == 0 else "landing", fontsize="medium")
    axes[0, 0].set_ylabel("air gap, front_left [mm]")
    axes[1, 0].set_ylabel("coil current [A]")
    axes[2, 0].set_ylabel("coil voltage [V]")
    axes[0, 1].legend(**_LEGEND)
    axes[2, 1].legend(**_LEGEND)
    if pairs:
        axes[3, 0].set_ylabel("current difference [A]")
        axes[3, 1].legend(**_LEGEND)
    if supply is not None:
        axes[2, 1].annotate(
            f"supply ±{supply:g} V (off scale)",
            xy=(0.98, 0.95),
            xycoords="axes fraction",
            ha="right",
            va="top",
            fontsize="small",
        )
    fig.suptitle(
        "Conveyor lift-off: analytic EM-PM law vs force table, current driver vs voltage coil"
    )
    if path is not None:
        fig.savefig(os.fspath(path), dpi=dpi)
    return fig
