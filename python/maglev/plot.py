"""Figures like the seeds': gap and coil-current histories of the four corners, and runs
through curves.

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

__all__ = ["plot_curve_passage", "plot_eigenvalue_locus", "plot_liftoff", "reference_gap"]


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


def plot_liftoff(
    result: Result,
    path: str | os.PathLike[str] | None = None,
    *,
    show_command: bool = False,
    title: str | None = None,
    dpi: float = 150.0,
) -> Figure:
    """Two stacked panels over time: corner gaps [mm] with the reference, coil currents [A].

    Like seed 001 Figs 9–10 and seed 002 Fig 6. The reference gap is drawn dashed when
    ``result.meta["reference"]`` is present (see :func:`reference_gap` for the forms accepted).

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
    colors = [f"C{k % 10}" for k in range(len(result.magnet_names))]

    for j, name in enumerate(result.magnet_names):
        ax_gap.plot(t, result.gap[:, j] * 1e3, color=colors[j], lw=1.2, label=name)
    ref = reference_gap(result.meta.get("reference"), t)
    if ref is not None:
        ax_gap.plot(ref[0], ref[1] * 1e3, color="k", ls="--", lw=1.0, label="reference")
    ax_gap.set_ylabel("air gap [mm]")
    ax_gap.grid(True, alpha=0.3)
    ax_gap.legend(**_LEGEND)

    for j, name in enumerate(result.magnet_names):
        ax_cur.plot(t, result.current[:, j], color=colors[j], lw=1.2, label=name)
        if show_command:
            ax_cur.plot(
                t,
                result.current_ref[:, j],
                color=colors[j],
                ls=":",
                lw=1.0,
                label=f"{name} (command)",
            )
    ax_cur.set_ylabel("coil current [A]")
    ax_cur.set_xlabel("time [s]")
    ax_cur.grid(True, alpha=0.3)
    ax_cur.legend(**_LEGEND)
    if t.size > 1:
        ax_cur.set_xlim(float(t[0]), float(t[-1]))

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
    """A run through a curve: the alignment's plan view with its curvature and cant, and
    every corner's gap deviation from nominal against the track coordinate of the car
    centre, one column per result.

    Parameters
    ----------
    alignment : maglev.guideway.Alignment
        The guideway the runs rode.
    results : mapping of str to Result
        Runs to compare (label → result), e.g. rigid and with a secondary suspension; each
        with ``meta["speed"]`` [m/s] (as :func:`maglev.scenarios.conveyor_running` gives).
    path : path-like, optional
        Where to save the figure (PNG at ``dpi``).
    start : float, default 1.0
        Track coordinate of the car centre at t = 0 [m].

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
    plan.set_title("plan view (joints ●)")
    profile = fig.add_subplot(grid[0, 1:])
    profile.plot(s, geometry["curvature"] * 1e3, color="tab:blue", label="curvature [1/km]")
    profile.plot(s, np.degrees(geometry["cant"]) * 10.0, color="tab:orange", label="cant [0.1°]")
    profile.set_xlabel("s [m]")
    profile.legend(loc="best")
    profile.grid(True, alpha=0.3)
    for column, (label, r) in enumerate(results.items()):
        ax = fig.add_subplot(grid[1, column])
        station = start + float(r.meta.get("speed", 0.0)) * r.t
        for k, name in enumerate(r.magnet_names):
            ax.plot(station, (r.gap[:, k] - 3e-3) * 1e3, label=name)
        ax.axhline(1.0, color="k", lw=0.6, ls="--")
        ax.axhline(-1.0, color="k", lw=0.6, ls="--")
        ax.set_xlabel("car centre s [m]")
        ax.set_ylabel("gap − 3 mm [mm]")
        ax.set_title(label)
        ax.grid(True, alpha=0.3)
        if column == 0:
            ax.legend(fontsize=7, loc="best")
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig
