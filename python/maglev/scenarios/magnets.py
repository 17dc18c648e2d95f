"""The magnet-model study (issue item 9): the conveyor lift-off with the analytic EM-PM law
and an ideal current driver against the generated force table with a voltage-driven coil,
and the two mixed variants that separate the force law's effect from the coil's.

Every number in the summary is computed from the runs and the laws: the equilibrium and
lift-off currents of each law, the EM-PM fit of the table (``maglev.fitting.fit_empm``),
the controllers' static current per gap error and electrical time constants, the back-EMF
and voltage along the runs, and the supply limit.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from maglev import analysis
from maglev._maglev import InvalidParameterError
from maglev._validate import positive
from maglev.fitting import EmPmFit, fit_empm
from maglev.result import Result
from maglev.scenarios.conveyor import GRAVITY, ConveyorDesign, conveyor_liftoff
from maglev.tables import ForceTable
from maglev.warnings import IgnoredParameterWarning

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "MAGNET_MODEL_VARIANTS",
    "MagnetModelCase",
    "MagnetModelStudy",
    "magnet_model_study",
    "required_voltage",
]

MAGNET_MODEL_VARIANTS: tuple[tuple[str, str], ...] = (
    ("empm", "current"),
    ("table", "voltage"),
    ("table", "current"),
    ("empm", "voltage"),
)
"""(force_law, coil) of the study's runs: (a) the analytic law on the ideal current driver,
(b) the force table on the voltage coil, then (c) and (d), which change one part each."""

_LAW_NAMES = {"empm": "EM-PM law", "table": "table", "linear": "linear law"}
_COIL_NAMES = {"current": "current driver", "voltage": "voltage coil"}
_FAILURES = ("rail_contact", "collision", "unstable")


def _label(force_law: str, coil: str) -> str:
    return f"{_LAW_NAMES[force_law]}, {_COIL_NAMES[coil]}"


@dataclass
class MagnetModelCase:
    """One run of the study.

    Attributes
    ----------
    label : str
        E.g. ``"EM-PM law, current driver"``.
    force_law : {"empm", "table"}
        The magnets' force law.
    coil : {"current", "voltage"}
        The coil: ideal current driver (PD controller) or voltage coil (state feedback).
    design : ConveyorDesign
        The design that was run (gains, equilibrium current, law).
    result : Result
        The lift-off run.
    required_voltage : numpy.ndarray (n, magnets)
        ``R i + dψ/dt`` along the run [V], with R the design's ``coil_resistance`` and ψ the
        law's flux linkage: the voltage a real coil would need to carry this current history
        (for the voltage coil it reproduces ``result.voltage`` while the chopper does not clip).
    back_emf : numpy.ndarray (n, magnets)
        Motional part ``(∂ψ/∂c) ċ`` of ``required_voltage`` [V].
    """

    label: str
    force_law: str
    coil: str
    design: ConveyorDesign
    result: Result
    required_voltage: np.ndarray
    back_emf: np.ndarray


def required_voltage(law: Any, result: Result, resistance: float) -> tuple[np.ndarray, np.ndarray]:
    """The coil voltage ``R i + dψ/dt`` [V] that a run's currents and gaps ask for, and its
    motional part ``(∂ψ/∂c) ċ`` [V], per magnet.

    ψ(i, c) is the law's flux linkage [Wb] at each magnet's current and sensor gap (exact
    for the level, symmetric lift-off, where every segment sits at the sensor gap); dψ/dt is
    a central difference over the output samples.

    Parameters
    ----------
    law : EmPmLaw, LinearLaw or ForceTable
        A law with flux linkage (``law.has_flux``).
    result : Result
        The run (``current`` [A], ``gap`` [m], ``gap_rate`` [m/s], ``t`` [s]).
    resistance : float
        Coil resistance R [Ω].

    Returns
    -------
    (numpy.ndarray, numpy.ndarray), each (n, magnets)
        Required voltage and back-EMF [V].
    """
    if not law.has_flux:
        raise InvalidParameterError(
            "required_voltage: the force law has no flux linkage (a table needs "
            "flux_linkage, a linear law an inductance)"
        )
    e = law.evaluate(result.current, result.gap)
    psi = np.asarray(e.flux_linkage, dtype=float)
    dpsi = np.gradient(psi, result.t, axis=0) if result.t.size > 1 else np.zeros_like(psi)
    emf = np.asarray(e.flux_linkage_d_gap, dtype=float) * result.gap_rate
    return resistance * result.current + dpsi, emf


@dataclass
class MagnetModelStudy:
    """The study's runs, their ``table`` and the numbers behind :meth:`summary`.

    Attributes
    ----------
    cases : list of MagnetModelCase
        The runs, in the order of ``table``.
    table : pandas.DataFrame
        One row per run (see :func:`magnet_model_study`).
    fit : EmPmFit
        EM-PM fit of the force table over ``meta["fit_range"]``.
    findings : dict
        The computed quantities the summary quotes (SI units, keys ending in the unit).
    window : (float, float)
        Statistics window of the levitated hold [s].
    meta : dict
        Study parameters.
    """

    cases: list[MagnetModelCase]
    table: pd.DataFrame
    fit: EmPmFit
    findings: dict[str, Any]
    window: tuple[float, float]
    meta: dict[str, Any] = field(default_factory=dict)

    def case(self, force_law: str, coil: str) -> MagnetModelCase:
        """The run with this force law and coil (KeyError if the study did not run it)."""
        for c in self.cases:
            if (c.force_law, c.coil) == (force_law, coil):
                return c
        raise KeyError(f"no case with force_law={force_law!r}, coil={coil!r}")

    def summary(self) -> str:
        """The table, then where the currents differ and why, in numbers from the runs."""
        return _summary(self)

    def plot(self, path=None, *, dpi: float = 150.0):
        """Gaps, currents and coil voltages of front_left for every run, at the lift-off
        (left) and at the landing (right), and the table's current minus the law's on each
        coil (:func:`maglev.plot.plot_magnet_models`).

        Parameters
        ----------
        path : str or path-like, optional
            Save the figure there (format from the suffix); default not saved.
        dpi : float, default 150
            Resolution when saving [dots per inch].

        Returns
        -------
        matplotlib.figure.Figure
        """
        from maglev.plot import plot_magnet_models

        return plot_magnet_models(self, path, dpi=dpi)


# ---- measurements -------------------------------------------------------------------------------
def _first(events, kind: str, after: float) -> dict[str, float]:
    """First event of ``kind`` at or after ``after`` for each element."""
    out: dict[str, float] = {}
    for e in events:
        if e.kind == kind and e.time >= after and e.element not in out:
            out[e.element] = e.time
    return out


def _settled(result: Result, nominal: float, band: float, start: float, end: float) -> float:
    """First time from which every gap stays within ``band`` of ``nominal`` up to ``end``."""
    sel = (result.t >= start) & (result.t <= end)
    t = result.t[sel]
    inside = np.all(np.abs(result.gap[sel] - nominal) <= band, axis=1)
    if t.size == 0 or not inside[-1]:
        return math.nan
    outside = np.flatnonzero(~inside)
    return float(t[0] if outside.size == 0 else t[outside[-1] + 1])


def _climb_rate(result: Result, j: int, high: float, low: float, t0: float, t1: float) -> float:
    """Mean rate [m/s] at which gap ``j`` falls from ``high`` to ``low`` within [t0, t1]."""
    sel = (result.t >= t0) & (result.t <= t1)
    t, g = result.t[sel], result.gap[sel, j]
    times = []
    for level in (high, low):
        k = np.flatnonzero(g <= level)
        if k.size == 0 or k[0] == 0:
            return math.nan
        a = k[0]
        # linear interpolation between the samples on either side of the crossing
        frac = (g[a - 1] - level) / (g[a - 1] - g[a])
        times.append(t[a - 1] + frac * (t[a] - t[a - 1]))
    return (high - low) / (times[1] - times[0])


def _row(case: MagnetModelCase, window, t_up, t_down, band) -> dict[str, Any]:
    r, d = case.result, case.design
    lifted = _first(r.events, "liftoff", t_up[0])
    landed = _first(r.events, "touchdown", t_down[0])
    n_stops = len(r.stop_names)
    failures = [e for e in r.events if e.kind in _FAILURES]
    sel = (r.t >= window[0]) & (r.t <= window[1])
    gap, cur = r.gap[sel], r.current[sel]
    worst = float(np.max(np.abs(gap - d.gap_nominal))) if gap.size else math.nan
    return {
        "label": case.label,
        "force_law": case.force_law,
        "coil": case.coil,
        "equilibrium_current_A": d.equilibrium_current,
        "liftoff_s": min(lifted.values()) if lifted else math.nan,
        "settled_s": _settled(r, d.gap_nominal, band, t_up[0], window[1]),
        "gap_mean_mm": float(np.mean(gap) * 1e3) if gap.size else math.nan,
        "gap_std_um": float(np.max(analysis.std(gap)) * 1e6) if gap.size else math.nan,
        "gap_worst_dev_um": worst * 1e6,
        "current_mean_A": float(np.mean(cur)) if cur.size else math.nan,
        "current_peak_A": float(np.max(np.abs(r.current))),
        "voltage_peak_V": (
            float(np.max(np.abs(r.voltage))) if case.coil == "voltage" else math.nan
        ),
        "required_voltage_peak_V": float(np.max(np.abs(case.required_voltage))),
        "back_emf_peak_V": float(np.max(np.abs(case.back_emf))),
        "touchdown_s": max(landed.values()) if len(landed) == n_stops and n_stops else math.nan,
        "lifted_and_landed": bool(len(lifted) == n_stops and len(landed) == n_stops and n_stops),
        "failures": len(failures),
    }


# ---- the explanation ----------------------------------------------------------------------------
def _fit_table(table: ForceTable, current_range, gap_range) -> EmPmFit:
    lift = table.lift
    if lift.ndim == 3:  # lateral axis: the centred column
        k0 = int(np.argmin(np.abs(table.lateral)))
        lift = lift[:, :, k0]
    si = (table.current >= current_range[0]) & (table.current <= current_range[1])
    sc = (table.gap >= gap_range[0]) & (table.gap <= gap_range[1])
    if si.sum() < 2 or sc.sum() < 2:
        raise InvalidParameterError(
            f"fit_range = {current_range!r} A, {gap_range!r} m: must hold at least 2 currents "
            f"and 2 gaps of the table ({table.current_range} A, {table.gap_range} m)"
        )
    return fit_empm(table.current[si], table.gap[sc], lift[np.ix_(si, sc)])


def _law_numbers(design: ConveyorDesign, law) -> dict[str, float]:
    """Equilibrium and lift-off currents, gains and inductances of one law [SI]."""
    weight = design.corner_mass * GRAVITY
    c0, c_land = design.gap_nominal, design.gap_landing
    i0 = law.equilibrium_current(weight, c0)
    i_lift = law.equilibrium_current(weight, c_land)
    e0 = law.evaluate(i0, c0)
    e_anchor = law.evaluate(0.0, c0)
    e_lift = law.evaluate(i_lift, c_land)
    out = {
        "i0_A": i0,
        "i_lift_A": i_lift,
        "force_at_zero_current_N": float(e_anchor.lift),
        "k_i_N_per_A": float(e0.lift_d_current),
        "k_c_N_per_m": float(-e0.lift_d_gap),
    }
    if law.has_flux:
        out["inductance_nominal_H"] = float(e0.flux_linkage_d_current)
        out["inductance_landing_H"] = float(e_lift.flux_linkage_d_current)
    return out


def _static_gain(design: ConveyorDesign) -> tuple[float, float]:
    """Steady current per gap error [A/m] and the current loop's time constant [s]."""
    if design.coil == "voltage":
        g = design.voltage_gains
        loop = design.coil_resistance + g.k_current
        law = design.magnet_law()
        i_lift = law.equilibrium_current(design.corner_mass * GRAVITY, design.gap_landing)
        inductance = float(law.evaluate(i_lift, design.gap_landing).flux_linkage_d_current)
        return -g.k_gap / loop, inductance / loop
    return design.gains.k_p, 1.0 / design.driver_cutoff


def _findings(study_cases, fit, t_up, t_down) -> dict[str, Any]:
    """The numbers the summary quotes: per law (``laws``: equilibrium and lift-off currents,
    gains, inductances, open-loop L/R), per run (``controllers``: static current per gap
    error G, current-loop time constant, predicted and measured lift-off, climb and
    touchdown), the table's fit and the reference law."""
    by = {(c.force_law, c.coil): c for c in study_cases}
    base = study_cases[0].design
    ramp = (base.gap_landing - base.gap_nominal) / (t_up[1] - t_up[0])
    out: dict[str, Any] = {
        "ramp_rate_m_per_s": ramp,
        "supply_voltage_V": base.supply_voltage,
        "coil_resistance_ohm": base.coil_resistance,
        "fit": {"k": fit.k, "i_pm_A": fit.i_pm, "c_pm_m": fit.c_pm, "rms_N": fit.rms},
        "laws": {},
        "controllers": {},
    }
    for (law_name, coil), c in by.items():
        if law_name not in out["laws"]:
            out["laws"][law_name] = _law_numbers(c.design, c.design.magnet_law())
        gain, tau = _static_gain(c.design)
        law = out["laws"][law_name]
        _, k_c, k_i = c.design.magnet_law().gains(c.design.equilibrium_current, base.gap_nominal)
        stiffness = k_c / k_i  # current per gap that balances the PM force's gap change [A/m]
        climb_pred = gain * ramp / (gain - stiffness) if gain > stiffness else math.inf
        climb = _climb_rate(
            c.result,
            0,
            base.gap_landing - 0.25 * (base.gap_landing - base.gap_nominal),
            base.gap_nominal + 0.25 * (base.gap_landing - base.gap_nominal),
            t_up[0],
            t_up[1] + 0.5,
        )
        out["controllers"][(law_name, coil)] = {
            "static_gain_A_per_m": gain,
            "current_loop_time_constant_s": tau,
            "balancing_gain_A_per_m": stiffness,
            "liftoff_predicted_s": t_up[0] + tau + (law["i_lift_A"] - law["i0_A"]) / (gain * ramp),
            "climb_rate_predicted_m_per_s": climb_pred,
            "climb_rate_m_per_s": float(climb),
            "touchdown_predicted_s": t_down[0] + (base.gap_landing - base.gap_nominal) / climb_pred,
        }
    ref = base.law
    out["reference_law"] = {"k": ref.k, "i_pm_A": ref.i_pm, "c_pm_m": ref.c_pm}
    out["laws"]["fit"] = _law_numbers(base, fit.law())
    resistance = base.coil_resistance
    for law in out["laws"].values():
        if "inductance_nominal_H" in law:
            law["open_loop_time_constant_nominal_s"] = law["inductance_nominal_H"] / resistance
            law["open_loop_time_constant_landing_s"] = law["inductance_landing_H"] / resistance
    return out


def _pair_difference(a: MagnetModelCase, b: MagnetModelCase) -> tuple[float, float]:
    """Largest |i_b − i_a| of front_left [A] and when [s] (same output times)."""
    n = min(a.result.t.size, b.result.t.size)
    d = b.result.current[:n, 0] - a.result.current[:n, 0]
    k = int(np.argmax(np.abs(d)))
    return float(d[k]), float(a.result.t[k])


def _where(a: MagnetModelCase, b: MagnetModelCase, t: float, near: float = 0.02) -> str:
    """Words for the instant ``t`` [s]: next to a lift-off or touchdown of either run (within
    ``near`` [s]), with how far apart the two runs' events are, or on a ramp."""
    best = None
    for kind in ("liftoff", "touchdown"):
        ta = [e.time for e in a.result.events if e.kind == kind]
        tb = [e.time for e in b.result.events if e.kind == kind]
        for x in ta + tb:
            if abs(x - t) <= near and (best is None or abs(x - t) < abs(best[1] - t)):
                best = (kind, x, ta, tb)
    if best is None:
        return "on a ramp, away from the skid contacts"
    kind, _, ta, tb = best
    pa = min(ta, key=lambda x: abs(x - t)) if ta else math.nan
    pb = min(tb, key=lambda x: abs(x - t)) if tb else math.nan
    return (
        f"on the current edge at the {kind}, whose times differ by {(pb - pa) * 1e3:+.1f} ms "
        "(a timing difference, not a level difference)"
    )


def _no_liftoff(case: MagnetModelCase, findings: dict, meta: dict) -> str:
    """Why a run did not lift off and land: the current it can reach against the lift-off
    current at the landing gap."""
    d = case.design
    i_lift = findings["laws"][case.force_law]["i_lift_A"]
    limits = [(d.current_limit, f"the current limit {d.current_limit:g} A")]
    if case.coil == "voltage":
        most = d.supply_voltage / d.coil_resistance
        limits.append(
            (most, f"supply/R = {d.supply_voltage:g} V / {d.coil_resistance:g} Ω = {most:.3g} A")
        )
    reach, words = min(limits)
    peak = float(np.max(np.abs(case.result.current)))
    text = (
        f"- {case.label}: did not lift off and land (peak current {peak:.3f} A); the lift-off "
        f"current at {meta['gap_landing'] * 1e3:g} mm is {i_lift:.3f} A"
    )
    if reach < i_lift:
        return f"{text}, and {words} cannot reach it."
    return f"{text}, within reach ({words})."


def _pair(cases, key: str, values: tuple[str, str]):
    """Two cases that differ in ``key`` (values[0] first), preferring a pair that agrees in
    the other part; ``(first, second, same_other_part)`` or None."""
    other = "coil" if key == "force_law" else "force_law"
    firsts = [c for c in cases if getattr(c, key) == values[0]]
    seconds = [c for c in cases if getattr(c, key) == values[1]]
    for x in firsts:
        for y in seconds:
            if getattr(x, other) == getattr(y, other):
                return x, y, True
    if firsts and seconds:
        return firsts[0], seconds[0], False
    return None


def _summary(study: MagnetModelStudy) -> str:
    f = study.findings
    tab = study.table
    cols = [
        "label",
        "liftoff_s",
        "settled_s",
        "gap_mean_mm",
        "gap_std_um",
        "equilibrium_current_A",
        "current_mean_A",
        "current_peak_A",
        "voltage_peak_V",
        "required_voltage_peak_V",
        "touchdown_s",
    ]
    lines = [
        "Magnet-model study: conveyor lift-off "
        f"(statistics over {study.window[0]:g}–{study.window[1]:g} s)",
        tab[cols].to_string(index=False, float_format=lambda x: f"{x:.4g}"),
    ]
    laws, ctl, meta = f["laws"], f["controllers"], study.meta
    c0_mm, cl_mm = meta["gap_nominal"] * 1e3, meta["gap_landing"] * 1e3

    def row(law, coil):
        return tab[(tab.force_law == law) & (tab.coil == coil)].iloc[0]

    law_pair = _pair(study.cases, "force_law", ("empm", "table"))
    if law_pair is not None:
        a, b, same = law_pair
        ra, rb = row(a.force_law, a.coil), row(b.force_law, b.coil)
        ca, cb = ctl[(a.force_law, a.coil)], ctl[(b.force_law, b.coil)]
        law, tab_law, fit_law = laws["empm"], laws["table"], laws["fit"]
        fit, ref = f["fit"], f["reference_law"]
        weight = meta["corner_weight_N"]
        f0_table = tab_law["force_at_zero_current_N"]
        f0_law = law["force_at_zero_current_N"]
        dk_i = tab_law["k_i_N_per_A"] / law["k_i_N_per_A"] - 1.0
        if abs(f0_table / f0_law - 1.0) < 5e-3:
            generated = meta["force_table_provenance"].startswith("generated by maglev.magnetics")
            why = "; the generated magnet was calibrated there" if generated else ""
            anchor = (
                f"Both carry nearly the same force at 0 A and {c0_mm:g} mm ({f0_table:.1f} vs "
                f"{f0_law:.1f} N{why})."
            )
        else:
            anchor = (
                f"At 0 A and {c0_mm:g} mm they carry {f0_table:.1f} vs {f0_law:.1f} N "
                f"({f0_table - f0_law:+.1f} N)."
            )
        rel = {
            "K": fit["k"] / ref["k"] - 1.0,
            "i_pm": fit["i_pm_A"] / ref["i_pm_A"] - 1.0,
            "c_pm": fit["c_pm_m"] / ref["c_pm_m"] - 1.0,
        }
        parts = [f"{'lower' if v < 0 else 'higher'} {name}" for name, v in rel.items()]
        words = ", ".join(parts[:-1]) + " and " + parts[-1]
        di0 = tab_law["i0_A"] - law["i0_A"]
        if abs(fit_law["i0_A"] - tab_law["i0_A"]) > abs(di0):
            resolve = (
                f"which moves its i0 to {fit_law['i0_A']:+.4f} A: a difference of "
                f"{abs(di0) * 1e3:.1f} mA is below what the EM-PM form resolves on this table."
            )
        else:
            resolve = f"and its i0, {fit_law['i0_A']:+.4f} A, reproduces the table's."
        dmax, tmax = _pair_difference(a, b)
        if ra.lifted_and_landed and rb.lifted_and_landed:
            lift_clause = (
                f"the lift-off {(rb.liftoff_s - ra.liftoff_s) * 1e3:+.1f} ms later (predicted "
                f"{(cb['liftoff_predicted_s'] - ca['liftoff_predicted_s']) * 1e3:+.1f} ms from "
                "the lift-off currents and the static gains G, "
                f"{cb['static_gain_A_per_m'] * 1e-3:.3f} vs "
                f"{ca['static_gain_A_per_m'] * 1e-3:.3f} A/mm)"
            )
        else:
            lift_clause = "and not every run lifted off and landed (see below)"
        header = (
            f"Force law (table vs EM-PM law, both on the {_COIL_NAMES[a.coil]}):"
            if same
            else f"Force law ({b.label} vs {a.label}: the coils differ too, so the run "
            "differences also hold the coil's effect; the mixed variants separate them):"
        )
        lines += [
            "",
            header,
            f"- Levitated current {rb.current_mean_A:+.4f} vs {ra.current_mean_A:+.4f} A "
            f"({(rb.current_mean_A - ra.current_mean_A) * 1e3:+.2f} mA), as the laws' "
            f"equilibrium currents ({tab_law['i0_A']:+.4f}, {law['i0_A']:+.4f} A). {anchor} "
            f"The corner weight W = {weight:.1f} N is {weight - f0_law:+.1f} N from it, "
            "so i0 ≈ (W − F(0, c0))/k_i, with k_i = "
            f"{tab_law['k_i_N_per_A']:.1f} vs {law['k_i_N_per_A']:.1f} N/A ({dk_i:+.1%}).",
            f"- Why: fit_empm on the table ({meta['fit_range_text']}) gives K = {fit['k']:.4e} "
            f"N·m²/A² ({rel['K']:+.1%} against the analytic law), i_pm = {fit['i_pm_A']:.3f} A "
            f"({rel['i_pm']:+.1%}), c_pm = {fit['c_pm_m'] * 1e3:.4f} mm ({rel['c_pm']:+.1%}), "
            f"r.m.s. residual {fit['rms_N']:.1f} N: the {words} largely cancel in F(0, c0) but "
            f"not in the slopes. The fitted law's k_i is {fit_law['k_i_N_per_A']:.1f} N/A; its "
            f"own F(0, c0) is {fit_law['force_at_zero_current_N'] - f0_table:+.1f} N off the "
            f"table's, {resolve}",
            f"- Away from the calibration point the difference grows: the lift-off current at "
            f"{cl_mm:g} mm (F = W) is {tab_law['i_lift_A']:.3f} vs {law['i_lift_A']:.3f} A "
            f"({tab_law['i_lift_A'] - law['i_lift_A']:+.3f} A; the fitted law: "
            f"{fit_law['i_lift_A']:.3f} A), the peak currents {rb.current_peak_A:.3f} vs "
            f"{ra.current_peak_A:.3f} A, {lift_clause}. The largest instantaneous difference, "
            f"{dmax:+.3f} A at {tmax:.3f} s, is {_where(a, b, tmax)}.",
        ]
    coil_pair = _pair(study.cases, "coil", ("current", "voltage"))
    if coil_pair is not None:
        a, b, same = coil_pair
        cur, vol = ctl[(a.force_law, a.coil)], ctl[(b.force_law, b.coil)]
        rc, rv = row(a.force_law, a.coil), row(b.force_law, b.coil)
        dmax, tmax = _pair_difference(a, b)
        supply = f["supply_voltage_V"]
        step = float(np.median(np.diff(b.result.t))) if b.result.t.size > 1 else 0.0
        clipped = float(np.sum(np.any(np.abs(b.result.voltage) >= 0.999 * supply, axis=1)) * step)
        limit = (
            "never at the limit" if clipped == 0.0 else f"at the limit for {clipped * 1e3:.0f} ms"
        )
        delay = rv.liftoff_s - rc.liftoff_s
        lag = vol["current_loop_time_constant_s"] - cur["current_loop_time_constant_s"]
        gain_delay = vol["liftoff_predicted_s"] - cur["liftoff_predicted_s"] - lag
        peak_v = rv.voltage_peak_V
        vlaw = laws[b.force_law]
        r_i = f["coil_resistance_ohm"] * vlaw["i_lift_A"]
        if abs(lag) < 0.1 * abs(delay):
            lag_text = "The delay is not the coil's L/R: open loop that is"
            lag_tail = "but the current feedback closes it to"
        else:
            lag_text = "Part of the delay is the coil's lag: open loop L/R is"
            lag_tail = "and with the current feedback"
        header = (
            f"Coil (voltage coil vs ideal current driver, both with the {_LAW_NAMES[a.force_law]}):"
            if same
            else f"Coil ({b.label} vs {a.label}: the force laws differ too; the mixed variants "
            "separate them):"
        )
        failed = [c for c, r in ((a, rc), (b, rv)) if not r.lifted_and_landed]
        if failed:
            lines += ["", header, *(_no_liftoff(c, f, meta) for c in failed)]
            return "\n".join(lines)
        lines += [
            "",
            header,
            f"- Lift-off {rv.liftoff_s:.3f} vs {rc.liftoff_s:.3f} s ({delay * 1e3:+.0f} ms), "
            f"touchdown {rv.touchdown_s:.3f} vs {rc.touchdown_s:.3f} s "
            f"({(rv.touchdown_s - rc.touchdown_s) * 1e3:+.0f} ms); peak currents "
            f"{rv.current_peak_A:.3f} vs {rc.current_peak_A:.3f} A; the largest current "
            f"difference, {dmax:+.3f} A at {tmax:.3f} s, is {_where(a, b, tmax)}. Levitated "
            f"currents {rv.current_mean_A:+.4f} vs {rc.current_mean_A:+.4f} A (at rest the coil "
            "needs only R·i0).",
            f"- {lag_text} {vlaw['open_loop_time_constant_landing_s'] * 1e3:.1f} ms at {cl_mm:g} "
            f"mm ({vlaw['open_loop_time_constant_nominal_s'] * 1e3:.1f} ms at {c0_mm:g} mm), "
            f"{lag_tail} "
            f"L/(R + k_current) = {vol['current_loop_time_constant_s'] * 1e3:.2f} ms, against the "
            f"driver's 1/ω_c = {cur['current_loop_time_constant_s'] * 1e3:.2f} ms "
            f"({lag * 1e3:+.2f} ms).",
            f"- The static current per gap error G accounts for {gain_delay * 1e3:+.0f} ms of "
            f"the {delay * 1e3:+.0f} ms: the LQR voltage controller has G = −k_gap/(R + k_current)"
            f" = {vol['static_gain_A_per_m'] * 1e-3:.3f} A/mm, the PD k_P = "
            f"{cur['static_gain_A_per_m'] * 1e-3:.3f} A/mm. On the "
            f"{f['ramp_rate_m_per_s'] * 1e3:g} mm/s ramp the current reaches the lift-off current "
            f"{laws[b.force_law]['i_lift_A']:.3f} A at t_on + τ + (i_lift − i0)/(G·ramp) = "
            f"{vol['liftoff_predicted_s']:.3f} vs {cur['liftoff_predicted_s']:.3f} s (measured "
            f"{rv.liftoff_s:.3f}, {rc.liftoff_s:.3f} s). Levitated, the type-0 loop runs ahead "
            "of the reference at G·ramp/(G − k_c/k_i) "
            f"(k_c/k_i = {cur['balancing_gain_A_per_m'] * 1e-3:.3f} A/mm): "
            f"{vol['climb_rate_predicted_m_per_s'] * 1e3:.2f} vs "
            f"{cur['climb_rate_predicted_m_per_s'] * 1e3:.2f} mm/s (measured "
            f"{vol['climb_rate_m_per_s'] * 1e3:.2f}, {cur['climb_rate_m_per_s'] * 1e3:.2f} mm/s);"
            f" the touchdown follows (predicted {vol['touchdown_predicted_s']:.3f} vs "
            f"{cur['touchdown_predicted_s']:.3f} s).",
            f"- Back-EMF (∂ψ/∂c)·ċ peaks at {rv.back_emf_peak_V:.2f} V "
            f"({rc.back_emf_peak_V:.2f} V along the driver's run), "
            f"{rv.back_emf_peak_V / peak_v:.0%} of the peak coil voltage {peak_v:.2f} V, which "
            f"is {peak_v / supply:.0%} of the ±{supply:g} V supply ({limit}); R·i_lift = "
            f"{r_i:.2f} V of it is resistive. The ideal driver's current history would need "
            f"{rc.required_voltage_peak_V:.2f} V from the same coil "
            f"({rc.required_voltage_peak_V / supply:.0%} of the supply).",
        ]
    return "\n".join(lines)


def magnet_model_study(
    variants: Sequence[tuple[str, str]] = MAGNET_MODEL_VARIANTS,
    *,
    force_table: ForceTable | str = "empm_conveyor",
    window: tuple[float, float] | None = None,
    settle_band: float = 20e-6,
    fit_current: tuple[float, float] = (-5.0, 5.0),
    fit_gap: tuple[float, float] = (1e-3, 8e-3),
    t_up: tuple[float, float] = (1.0, 2.0),
    t_down: tuple[float, float] = (7.0, 8.0),
    **liftoff: Any,
) -> MagnetModelStudy:
    """Runs the conveyor lift-off with each (force law, coil) of ``variants`` and explains
    where the currents differ.

    Parameters
    ----------
    variants : sequence of (force_law, coil)
        ``force_law`` "empm" (the analytic EM-PM law) or "table" (``force_table``), ``coil``
        "current" (ideal current driver under the PD controller) or "voltage" (voltage coil
        under the LQR state-feedback controller); default :data:`MAGNET_MODEL_VARIANTS`:
        (a) EM-PM + current, (b) table + voltage, (c) table + current, (d) EM-PM + voltage.
    force_table : ForceTable or str, default "empm_conveyor"
        The table of the "table" runs (a packaged name or a table with flux linkage).
    window : (float, float) or None
        Statistics window of the levitated hold [s]; default from 1 s after the lift-off ramp
        to the landing ramp.
    settle_band : float, default 20e-6
        ``settled_s`` is the first time from which every gap stays within this of the nominal
        gap [m] until the end of ``window`` (1 % of the 2 mm lift).
    fit_current, fit_gap : (float, float)
        Current [A] and gap [m] ranges of the EM-PM fit of the table; default −5…5 A and
        1–8 mm (the seeds' FEM range).
    t_up, t_down : (float, float)
        Lift-off and landing ramps [s].
    **liftoff
        Further keywords of :func:`maglev.scenarios.conveyor_liftoff`: ``dt`` [s] (default
        1e-3), ``t_end`` [s], ``method``, and design overrides (``mass`` [kg],
        ``coil_resistance`` [Ω], ``supply_voltage`` [V], ``sample_period`` [s], …).

    Returns
    -------
    MagnetModelStudy
        ``table`` has one row per run: ``label``, ``force_law``, ``coil``,
        ``equilibrium_current_A`` (the design's), ``liftoff_s`` (first corner off its skid),
        ``settled_s``, ``gap_mean_mm`` and ``gap_std_um`` (largest corner std) and
        ``gap_worst_dev_um`` over ``window``, ``current_mean_A`` over ``window``,
        ``current_peak_A`` (|i| over the run), ``voltage_peak_V`` (|u| of the voltage coil;
        NaN for the ideal driver), ``required_voltage_peak_V`` (|R i + dψ/dt|),
        ``back_emf_peak_V``, ``touchdown_s`` (last corner down), ``lifted_and_landed``,
        ``failures`` (rail contact, collision, instability events).
    """
    positive("settle_band", settle_band, "m")
    variants = [tuple(v) for v in variants]
    if not variants:
        raise InvalidParameterError("variants: give at least one (force_law, coil) pair")
    for law, coil in variants:
        if law not in ("empm", "table") or coil not in ("current", "voltage"):
            raise InvalidParameterError(
                f"variants: ({law!r}, {coil!r}) must be (force_law in 'empm', 'table'; coil in "
                "'current', 'voltage')"
            )
    if len(set(variants)) != len(variants):
        raise InvalidParameterError(f"variants: {variants!r} has a duplicate")
    for key in ("force_law", "coil", "force_table"):
        if key in liftoff:
            raise InvalidParameterError(
                f"{key}: set by the study (variants, force_table), not as a keyword"
            )
    table = force_table if isinstance(force_table, ForceTable) else ForceTable.packaged(force_table)
    design_keys = set(ConveyorDesign.__dataclass_fields__)
    over = {k: v for k, v in liftoff.items() if k in design_keys}
    window = window or (t_up[1] + 1.0, t_down[0])
    cases = []
    for law, coil in variants:
        # The variants share one coil and one table: a current-driver variant still reads the
        # coil's resistance and supply (for the voltage it would need), an analytic one the
        # table (for the fit), so the scenario's "ignored parameter" warning does not apply.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IgnoredParameterWarning)
            design = ConveyorDesign(**over, force_law=law, coil=coil, force_table=table)
            result = conveyor_liftoff(
                t_up=t_up, t_down=t_down, **liftoff, force_law=law, coil=coil, force_table=table
            )
        if design.magnet_law().has_flux:
            u_req, emf = required_voltage(design.magnet_law(), result, design.coil_resistance)
        else:  # a table without flux linkage: no inductance, no voltage to speak of
            u_req = emf = np.full(result.current.shape, np.nan)
        cases.append(MagnetModelCase(_label(law, coil), law, coil, design, result, u_req, emf))
    rows = [_row(c, window, t_up, t_down, settle_band) for c in cases]
    fit = _fit_table(table, fit_current, fit_gap)
    base = cases[0].design
    meta = {
        "t_up": t_up,
        "t_down": t_down,
        "settle_band": settle_band,
        "fit_range": (fit_current, fit_gap),
        "fit_range_text": (
            f"{fit_current[0]:g}…{fit_current[1]:g} A, {fit_gap[0] * 1e3:g}–{fit_gap[1] * 1e3:g} mm"
        ),
        "gap_nominal": base.gap_nominal,
        "gap_landing": base.gap_landing,
        "corner_weight_N": base.corner_mass * GRAVITY,
        "force_table_provenance": table.provenance,
        **liftoff,
    }
    findings = _findings(cases, fit, t_up, t_down)
    import pandas as pd  # here, not at the top: slow to import

    return MagnetModelStudy(cases, pd.DataFrame(rows), fit, findings, window, meta)
