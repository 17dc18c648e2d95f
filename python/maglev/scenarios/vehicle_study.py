"""The EMS car's linear-against-nonlinear magnet study on seed 000's guideway (issue #10
item 4): the same car, guideway and roughness (one seed) with the linear magnet law and with
the force table, per section (tangent, clothoid, curve) of the guideway.

:func:`vehicle_linear_vs_nonlinear` runs :func:`maglev.scenarios.vehicle.vehicle_curve`
with ``magnet_model="linear"`` and ``"table"`` and returns a :class:`VehicleComparison`:
the two results, a table with one row per (model, section) from
:func:`vehicle_section_table` (gap and lateral-gap peaks and standard deviations, peak
current and voltage, span deflection under the car, ISO 2631-1 and Sperling ride values of
the car body) and the numbers its :meth:`~VehicleComparison.summary` quotes when it compares
the two models with each other and with seed 000's figures: the table's gains and guidance
stiffness along the table run, the linear law's error at the states that run passed
through, the saturation knee, the supply limit. Every number is computed from the runs and
the laws; nothing is tuned to the seed.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from maglev import analysis
from maglev._maglev import InvalidParameterError
from maglev._validate import non_negative
from maglev.result import Result
from maglev.scenarios.vehicle import seed000_alignment, vehicle_curve

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = [
    "LATERAL_FACTOR",
    "SEED_000",
    "SETTLE",
    "STUDY_MODELS",
    "VehicleComparison",
    "vehicle_linear_vs_nonlinear",
    "vehicle_section_table",
]

STUDY_MODELS = ("linear", "table")
"""The magnet models of the study, in the order of its table: seed 000 Eqs 1–2 about the
trim (the table's tangent there) and the force table (saturation, U-rail guidance)."""

MODEL_LABELS = {"linear": "linear law", "table": "force table"}
"""How the summary and the figures name the models."""

SETTLE = 1.0
"""Start [s] left out of the tangent's statistics by default: the car starts trimmed on the
spans' static sag, and the roughness fades in over the 20 m ahead of it (a little over the
first second at 80 km/h)."""

LATERAL_FACTOR = 1.4
"""ISO 2631-1's multiplying factor k for the horizontal axes (clause 7.2.3), applied to the
lateral weighted r.m.s. in the ``k_a_wy_m_s2`` column."""

SEED_000 = {
    "curve_gap_max_mm": {"table": 11.0, "linear": 10.5},
    "curve_lateral_mm": {"table": (-1.7, 2.5), "linear": (-4.0, 4.0)},
}
"""What seed 000 shows (Figs 8–11, read off the figures, "about"): the largest vertical air
gap in the curve [mm] and the range of the lateral air gap [mm], nonlinear (table) and
linear magnets."""

_COLUMNS = (
    "model",
    "section",
    "s_start_m",
    "s_end_m",
    "t_start_s",
    "t_end_s",
    "samples",
    "gap_min_mm",
    "gap_max_mm",
    "gap_std_mm",
    "lateral_min_mm",
    "lateral_max_mm",
    "lateral_std_mm",
    "current_max_A",
    "voltage_peak_V",
    "supply_limited_pct",
    "deflection_max_mm",
    "a_wz_m_s2",
    "a_wy_m_s2",
    "k_a_wy_m_s2",
    "sperling_z",
    "sperling_y",
)


def _sections(result: Any) -> list[dict[str, Any]]:
    sections = result.meta.get("sections")
    if not sections:
        raise InvalidParameterError(
            "result.meta['sections'] is missing: give a run of maglev.scenarios.vehicle_curve"
        )
    return [dict(s) for s in sections]


def section_mask(result: Any, section: dict[str, Any], settle: float = 0.0) -> np.ndarray:
    """The output samples whose car centre ``meta["s"]`` [m] lies in the section's
    [start, end), from ``settle`` [s] on (boolean, one per output time)."""
    s = np.asarray(result.meta["s"], dtype=float)
    t = np.asarray(result.t, dtype=float)
    return (s >= float(section["start"])) & (s < float(section["end"])) & (t >= settle)


def _supply(result: Any) -> float:
    vehicle = result.meta.get("vehicle") or {}
    return float((vehicle.get("magnet") or {}).get("supply_voltage", math.nan))


def _comfort(t: np.ndarray, acc: np.ndarray, t0: float, t1: float) -> dict[str, float]:
    """ISO 2631-1 a_w (Wk vertical, Wd lateral; the whole record filtered, averaged over
    [t0, t1]) and Sperling's W_z over [t0, t1] of the car body's acceleration."""
    a_wz = analysis.weighted_rms(t, acc[:, 2], "k", t_start=t0, t_end=t1)
    a_wy = analysis.weighted_rms(t, acc[:, 1], "d", t_start=t0, t_end=t1)
    return {
        "a_wz_m_s2": float(a_wz),
        "a_wy_m_s2": float(a_wy),
        "k_a_wy_m_s2": LATERAL_FACTOR * float(a_wy),
        "sperling_z": float(
            analysis.sperling_index(t, acc[:, 2], "vertical", t_start=t0, t_end=t1)
        ),
        "sperling_y": float(
            analysis.sperling_index(t, acc[:, 1], "horizontal", t_start=t0, t_end=t1)
        ),
    }


def _section_row(result: Any, section: dict[str, Any], settle: float) -> dict[str, Any]:
    mask = section_mask(result, section, settle if section["name"] == "tangent" else 0.0)
    t = np.asarray(result.t, dtype=float)
    row: dict[str, Any] = {
        "section": section["name"],
        "s_start_m": float(section["start"]),
        "s_end_m": float(section["end"]),
        "samples": int(np.count_nonzero(mask)),
    }
    nan = {c: math.nan for c in _COLUMNS[4:] if c != "samples"}
    if row["samples"] < 2:  # not reached (or a single sample): no statistics
        return {**row, **nan}
    tw = t[mask]
    gap = np.asarray(result.gap, dtype=float)[mask] * 1e3
    lat = np.asarray(result.lateral_gap, dtype=float)[mask] * 1e3
    volt = np.abs(np.asarray(result.voltage, dtype=float)[mask])
    supply = _supply(result)
    limited = np.any(volt >= 0.999 * supply, axis=1) if math.isfinite(supply) else volt[:, 0] < 0
    row.update(
        {
            "t_start_s": float(tw[0]),
            "t_end_s": float(tw[-1]),
            "gap_min_mm": float(gap.min()),
            "gap_max_mm": float(gap.max()),
            "gap_std_mm": float(np.max(np.std(gap, axis=0))),
            "lateral_min_mm": float(lat.min()),
            "lateral_max_mm": float(lat.max()),
            "lateral_std_mm": float(np.max(np.std(lat, axis=0))),
            "current_max_A": float(np.max(np.asarray(result.current, dtype=float)[mask])),
            "voltage_peak_V": float(volt.max()),
            "supply_limited_pct": 100.0 * float(np.mean(limited)),
            "deflection_max_mm": float(
                np.max(np.asarray(result.rail_deflection, dtype=float)[mask]) * 1e3
            ),
        }
    )
    acc = np.asarray(result.meta["car_body_acceleration"], dtype=float)
    row.update(_comfort(t, acc, float(tw[0]), float(tw[-1])))
    return row


def vehicle_section_table(
    result: Any, *, settle: float = SETTLE, model: str | None = None
) -> pd.DataFrame:
    """Per-section statistics of one :func:`~maglev.scenarios.vehicle.vehicle_curve` run.

    A sample belongs to a section when the car centre's track coordinate ``meta["s"]`` [m]
    lies in the section's [start, end) (``meta["sections"]``); the tangent's samples start at
    ``settle`` [s] (the start transient is left out). Peaks and minima are over all magnets
    and the section's samples; standard deviations are each magnet's over the section's
    samples, the largest of them.

    Parameters
    ----------
    result : Result
        A run of ``vehicle_curve`` (or an object with the same channels and ``meta``).
    settle : float
        Time [s] from which the tangent's samples count (≥ 0); default :data:`SETTLE`, 1 s.
    model : str or None
        The ``model`` column; default ``result.meta["magnet_model"]``.

    Returns
    -------
    pandas.DataFrame
        One row per section, in track order. Columns: ``model``, ``section``, ``s_start_m``,
        ``s_end_m`` (the section [m]), ``t_start_s``, ``t_end_s`` (first and last sample
        used [s]), ``samples``; vertical gap ``gap_min_mm``, ``gap_max_mm``, ``gap_std_mm``
        [mm]; lateral gap (sensor offset from the rail centre line, left positive)
        ``lateral_min_mm``, ``lateral_max_mm``, ``lateral_std_mm`` [mm]; ``current_max_A``
        [A]; ``voltage_peak_V`` (largest |u| [V]); ``supply_limited_pct`` (share of the
        samples with some coil at the supply voltage [%]); ``deflection_max_mm`` (largest
        downward span deflection under any magnet [mm]); car-body ride values (body axes,
        ``meta["car_body_acceleration"]``): ``a_wz_m_s2`` (ISO 2631-1 Wk weighted r.m.s.,
        vertical [m/s²]), ``a_wy_m_s2`` (Wd, lateral [m/s²]), ``k_a_wy_m_s2``
        (:data:`LATERAL_FACTOR` · a_wy, k = 1.4 [m/s²]), ``sperling_z``, ``sperling_y``
        (Sperling's W_z, vertical and horizontal, dimensionless). The weighting filter runs
        over the whole record and is averaged over the section's samples; the sample rate is
        that of ``result.t``. A section with fewer than 2 samples (not reached) has NaN
        values.
    """
    settle = non_negative("settle", settle, "s")
    model = model if model is not None else str(result.meta.get("magnet_model", ""))
    rows = [{"model": model, **_section_row(result, sec, settle)} for sec in _sections(result)]
    import pandas as pd  # here, not at the top: slow to import

    return pd.DataFrame(rows, columns=list(_COLUMNS))


# ---- the numbers behind the comparison ------------------------------------------------------
def _force_table(result: Result):
    from maglev.tables import ForceTable

    name = ((result.meta.get("vehicle") or {}).get("magnet") or {}).get("table", "ems_u_magnet")
    return ForceTable.load(name, name="magnet.table")


def _knee(table, gap: float) -> tuple[float, float]:
    """The current [A] at which the table's ∂F/∂i at ``gap`` peaks (the onset of iron
    saturation: beyond it each ampere adds less force) and that peak [N/A]."""
    low, high = table.current_range
    i = np.linspace(low, high, 1101)
    k_i = np.asarray(table.evaluate(i, gap).lift_d_current, dtype=float)
    k = int(np.argmax(k_i))
    return float(i[k]), float(k_i[k])


def _range(x: np.ndarray) -> tuple[float, float]:
    return (float(np.min(x)), float(np.max(x))) if x.size else (math.nan, math.nan)


def _linear_law(table, trim: dict[str, Any], r: Result):
    """The linear law the study's linear run used (rebuilt from the trim and the vehicle's
    pole width in ``r.meta``)."""
    from maglev.vehicles.ems import MagnetTrim, linear_law

    pole_width = float(r.meta["vehicle"]["magnet"]["pole_width"])
    fields = {k: trim[k] for k in ("load", "gap", "current", "k_c", "k_i", "inductance")}
    magnet = MagnetTrim(
        **fields, flux_d_gap=-trim["k_i"], lateral_stiffness=trim["lateral_stiffness"], gains=None
    )
    return linear_law(table, magnet, pole_width)


def _law_findings(table, trim: dict[str, Any], r: Result, mask: np.ndarray) -> dict[str, Any]:
    """The table's gains along the table run's samples ``mask`` (at each magnet's sensor gap,
    current and lateral offset) and the linear law's error there."""
    i = np.asarray(r.current, dtype=float)[mask]
    c = np.asarray(r.gap, dtype=float)[mask]
    y = np.asarray(r.lateral_gap, dtype=float)[mask]
    if i.size == 0:
        return {}
    e = table.evaluate(i, c, y)
    lift = np.asarray(e.lift, dtype=float)
    guidance = np.asarray(e.guidance, dtype=float)
    # The run's own linear law (seed 000 Eqs 1-2 about the trim with the U-core guidance),
    # evaluated by the core at the table run's states.
    linear = _linear_law(table, trim, r)
    lin = linear.evaluate(i, c, y)
    linear_lift = np.asarray(lin.lift, dtype=float)
    linear_guidance = np.asarray(lin.guidance, dtype=float)
    y_peak = float(np.max(np.abs(y)))
    secant = math.nan
    if y_peak > 0.0:
        g_peak = float(table.evaluate(trim["current"], trim["gap"], y_peak).guidance)
        g_linear = float(linear.evaluate(trim["current"], trim["gap"], y_peak).guidance)
        secant = g_peak / g_linear - 1.0
    return {
        "k_c_range_N_per_m": _range(-np.asarray(e.lift_d_gap, dtype=float)),
        "k_i_range_N_per_A": _range(np.asarray(e.lift_d_current, dtype=float)),
        "k_y_range_N_per_m": _range(-np.asarray(e.guidance_d_lateral, dtype=float)),
        "inductance_range_H": _range(np.asarray(e.flux_linkage_d_current, dtype=float)),
        "lift_range_N": _range(lift),
        "lift_error_max_N": float(np.max(np.abs(lift - linear_lift))),
        "guidance_max_N": float(np.max(np.abs(guidance))),
        "guidance_error_max_N": float(np.max(np.abs(guidance - linear_guidance))),
        "lateral_peak_m": y_peak,
        "guidance_secant_change": secant,
        "out_of_range_samples": int(np.count_nonzero(np.asarray(e.out_of_range))),
    }


def _difference(a: Result, b: Result, mask: np.ndarray, name: str) -> float:
    """Largest |b − a| of channel ``name`` over the samples ``mask`` (same output times)."""
    n = min(a.t.size, b.t.size, mask.size)
    m = mask[:n]
    if not np.any(m):
        return math.nan
    d = np.asarray(getattr(b, name), dtype=float)[:n][m] - np.asarray(getattr(a, name))[:n][m]
    return float(np.max(np.abs(d)))


def _chord_fit(r: Result, mask: np.ndarray, curvature: float) -> dict[str, float]:
    """Each magnet's mean lateral offset over ``mask`` fitted as a − b·x² in its distance x
    [m] from the car centre, against a straight car's chord on a curve of ``curvature``
    [1/m], whose points at x leave the rail by κx²/2 (b_chord = |κ|/2)."""
    x = np.asarray(r.meta["magnet_offsets"], dtype=float)[:, 0]
    mean = np.mean(np.asarray(r.lateral_gap, dtype=float)[mask], axis=0)
    slope, intercept = np.polyfit(x**2, mean, 1)
    fit = intercept + slope * x**2
    b_chord = 0.5 * abs(curvature)
    return {
        "b_per_m": float(-slope),
        "a_m": float(intercept),
        "rms_residual_m": float(np.sqrt(np.mean((mean - fit) ** 2))),
        "b_chord_per_m": b_chord,
        "fraction_of_chord": float(-slope / b_chord) if b_chord > 0.0 else math.nan,
    }


def _arc_curvatures(alignment: Any) -> list[float]:
    """The curvature [1/m] of each section that has a constant one (arcs), else NaN."""
    return [float(getattr(sec, "curvature", math.nan)) for sec in alignment.sections]


def _findings(
    results: dict[str, Result], settle: float, curvatures: list[float] | None = None
) -> dict[str, Any]:
    """The numbers the summary quotes (SI units, named in the keys)."""
    lin, tab = results["linear"], results["table"]
    table = _force_table(tab)
    trim = dict(tab.meta["trim"])
    knee_i, knee_k = _knee(table, trim["gap"])
    out: dict[str, Any] = {
        "trim": {k: v for k, v in trim.items() if k != "gains"},
        "supply_voltage_V": _supply(tab),
        "current_limit_A": float(
            ((tab.meta.get("vehicle") or {}).get("magnet") or {}).get("current_limit", math.nan)
        ),
        "table_top_current_A": float(table.current_range[1]),
        "knee_current_A": knee_i,
        "knee_k_i_N_per_A": knee_k,
        "sections": {},
        "start": {},
    }
    for model, r in results.items():
        early = np.asarray(r.t) < settle
        supply = out["supply_voltage_V"]
        volt = np.abs(np.asarray(r.voltage, dtype=float)[early])
        out["start"][model] = {
            "gap_max_m": float(np.max(r.gap[early])) if volt.size else math.nan,
            "current_max_A": float(np.max(r.current[early])) if volt.size else math.nan,
            "voltage_peak_V": float(volt.max()) if volt.size else math.nan,
            "supply_limited_samples": int(np.count_nonzero(np.any(volt >= 0.999 * supply, 1))),
        }
    curvatures = curvatures or []
    for k, sec in enumerate(_sections(tab)):
        start = settle if sec["name"] == "tangent" else 0.0
        mask = section_mask(tab, sec, start)
        mask_lin = section_mask(lin, sec, start)
        entry = {
            "gap_difference_max_m": _difference(lin, tab, mask, "gap"),
            "lateral_difference_max_m": _difference(lin, tab, mask, "lateral_gap"),
            "lateral_mean_per_magnet_m": {
                model: _range(np.mean(np.asarray(r.lateral_gap)[m], axis=0))
                if np.any(m)
                else (math.nan, math.nan)
                for model, r, m in (("linear", lin, mask_lin), ("table", tab, mask))
            },
            **_law_findings(table, trim, tab, mask),
        }
        kappa = curvatures[k] if k < len(curvatures) else math.nan
        if math.isfinite(kappa) and kappa != 0.0 and np.count_nonzero(mask) >= 2:
            entry["lateral_chord_fit"] = {
                model: _chord_fit(r, m, kappa)
                for model, r, m in (("linear", lin, mask_lin), ("table", tab, mask))
            }
        out["sections"][sec["name"]] = entry
    return out


# ---- the study --------------------------------------------------------------------------------
@dataclass
class VehicleComparison:
    """The linear and the table run on one guideway, their table and the numbers behind
    :meth:`summary`.

    Attributes
    ----------
    results : dict[str, Result]
        ``"linear"`` and ``"table"`` runs of :func:`~maglev.scenarios.vehicle.vehicle_curve`.
    table : pandas.DataFrame
        One row per (model, section) (columns of :func:`vehicle_section_table`).
    findings : dict
        The computed quantities the summary quotes (SI units, keys ending in the unit).
    meta : dict
        Study parameters (speed, seed, settle, the keywords passed on).
    """

    results: dict[str, Result]
    table: pd.DataFrame
    findings: dict[str, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def row(self, model: str, section: str) -> pd.Series:
        """The table's row of ``model`` in ``section`` (KeyError if absent)."""
        sel = self.table[(self.table["model"] == model) & (self.table["section"] == section)]
        if sel.empty:
            raise KeyError(f"no row with model={model!r}, section={section!r}")
        return sel.iloc[0]

    def to_dataframe(self) -> pd.DataFrame:
        """A copy of :attr:`table`."""
        return self.table.copy()

    def summary(self) -> str:
        """The table (one column per model and section), then the comparison of the two
        models and with seed 000, each difference with its reason in numbers from the
        runs."""
        return _summary(self)

    def plot(
        self,
        path: str | os.PathLike | None = None,
        *,
        lateral_path: str | os.PathLike | None = None,
        magnet: str = "bogie1_left_m1",
        dpi: float = 150.0,
    ) -> dict[str, Figure]:
        """The study's figures (:mod:`maglev.plot_vehicle`): ``"gaps"``, the vertical gap,
        coil current and span deflection under ``magnet`` against its track coordinate, and
        ``"lateral"``, its lateral gap, both models in each, sections marked.

        Parameters
        ----------
        path : str or path-like, optional
            Save the gap figure there (format from the suffix); default not saved.
        lateral_path : str or path-like, optional
            Save the lateral figure there; default, when ``path`` is given, ``path`` with
            ``-lateral`` before the suffix.
        magnet : str
            The magnet shown; default ``"bogie1_left_m1"`` (front bogie, left, front magnet).
        dpi : float
            Resolution when saving [dots per inch]; default 150.

        Returns
        -------
        dict of str to matplotlib.figure.Figure
        """
        from maglev.plot_vehicle import plot_vehicle_gaps, plot_vehicle_lateral

        if path is not None and lateral_path is None:
            p = Path(path)
            lateral_path = p.with_name(f"{p.stem}-lateral{p.suffix}")
        settle = self.meta.get("settle", SETTLE)
        return {
            "gaps": plot_vehicle_gaps(self, path, magnet=magnet, settle=settle, dpi=dpi),
            "lateral": plot_vehicle_lateral(
                self, lateral_path, magnet=magnet, settle=settle, dpi=dpi
            ),
        }

    def save(self, path: str | os.PathLike) -> dict[str, str]:
        """Save each run as netCDF to ``path`` with ``-linear``/``-table`` before the suffix
        (default ``.nc``) and the table as CSV to ``path`` with the suffix ``.csv``; returns
        the paths written by name (``"linear"``, ``"table"``, ``"table_csv"``)."""
        p = Path(path)
        suffix = p.suffix or ".nc"
        written: dict[str, str] = {}
        for model, r in self.results.items():
            target = p.with_name(f"{p.stem}-{model}{suffix}")
            r.save(target)
            written[model] = str(target)
        csv = p.with_suffix(".csv")
        self.table.to_csv(csv, index=False)
        written["table_csv"] = str(csv)
        return written


def vehicle_linear_vs_nonlinear(
    speed_kmh: float = 80.0, *, roughness_seed: int = 0, settle: float = SETTLE, **kwargs: Any
) -> VehicleComparison:
    """The EMS car over seed 000's guideway with the linear magnet law and with the force
    table: the same car, guideway, spans and roughness (one ``roughness_seed``).

    Parameters
    ----------
    speed_kmh : float
        Running speed [km/h] (> 0); default 80 (seed 000 Table 1).
    roughness_seed : int
        Seed of the rails' roughness, the same for both runs (≥ 0); default 0.
    settle : float
        Start transient [s] left out of the tangent's statistics (≥ 0); default
        :data:`SETTLE`, 1 s.
    **kwargs
        Further keywords of :func:`~maglev.scenarios.vehicle.vehicle_curve` (both runs):
        ``alignment``, ``roughness_mm`` [mm], ``spans``, ``t_end`` [s], ``vehicle``,
        ``overrides``, ``dt`` [s], … (not ``magnet_model``: the study sets it).

    Returns
    -------
    VehicleComparison
        ``results`` (``"linear"``, ``"table"``), ``table`` (one row per (model, section),
        see :func:`vehicle_section_table`), ``findings`` and ``meta``.
    """
    if "magnet_model" in kwargs:
        raise InvalidParameterError(
            f"magnet_model = {kwargs['magnet_model']!r}: set by the study (it runs both "
            "'linear' and 'table'), not as a keyword"
        )
    if roughness_seed is None:
        raise InvalidParameterError(
            "roughness_seed = None: must be an integer >= 0 (both runs need the same seed)"
        )
    settle = non_negative("settle", settle, "s")
    results = {
        model: vehicle_curve(model, speed_kmh, roughness_seed=roughness_seed, **kwargs)
        for model in STUDY_MODELS
    }
    import pandas as pd  # here, not at the top: slow to import

    table = pd.concat(
        [vehicle_section_table(r, settle=settle, model=m) for m, r in results.items()],
        ignore_index=True,
    )
    first = results["table"].meta
    meta = {
        "speed_kmh": float(speed_kmh),
        "roughness_seed": int(first["roughness_seed"]),
        "roughness_peak_m": float(first["roughness_peak"]),
        "spans": first["spans"],
        "settle": settle,
        **{k: v for k, v in kwargs.items() if k != "alignment"},
    }
    alignment = kwargs.get("alignment") or seed000_alignment()
    findings = _findings(results, settle, _arc_curvatures(alignment))
    return VehicleComparison(results, table, findings, meta)


# ---- the summary ------------------------------------------------------------------------------
def _fmt(x: Any, spec: str = ".3f") -> str:
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _status(r: Result) -> str:
    status = getattr(r, "status", None)
    return "completed" if status is None else str(status)


def _transposed(study: VehicleComparison) -> str:
    t = study.table.set_index(["model", "section"]).T
    shown = t.drop(index=["s_start_m", "s_end_m"])

    def cell(v):
        if isinstance(v, float):
            return "–" if not math.isfinite(v) else f"{v:.4g}"
        return str(v)

    return shown.map(cell).to_string()


def _summary(study: VehicleComparison) -> str:
    f, meta = study.findings, study.meta
    lin, tab = study.results["linear"], study.results["table"]
    trim = f["trim"]
    settle = meta["settle"]
    lines = [
        f"EMS car over seed 000's guideway, {MODEL_LABELS['linear']} against "
        f"{MODEL_LABELS['table']}: {meta['speed_kmh']:g} km/h, roughness "
        f"±{meta['roughness_peak_m'] * 1e3:g} mm (seed {meta['roughness_seed']}), "
        f"{meta['spans']} spans.",
        f"runs: linear law {_status(lin)} (wall {lin.wall_time:.2f} s); force table "
        f"{_status(tab)} (wall {tab.wall_time:.2f} s).",
        "Sections by the car centre's track coordinate s in [start, end); the tangent from "
        f"t = {settle:g} s (the start left out: the car starts trimmed on the spans' sag "
        "and the roughness fades in over the 20 m ahead of it).",
        "Gap: sensor air gap [mm]; lateral: sensor offset from the rail centre line [mm, left "
        "+]; std: the largest magnet's; a_w: ISO 2631-1 weighted r.m.s. of the car body (Wk "
        f"vertical, Wd lateral, k = {LATERAL_FACTOR:g} in k_a_wy) [m/s²]; Sperling W_z.",
        "",
        _transposed(study),
    ]
    start = f["start"]
    lines += [
        "",
        f"Start transient (t < {settle:g} s, not in the table): gap up to "
        f"{_fmt(start['table']['gap_max_m'] * 1e3, '.2f')} mm (table) / "
        f"{_fmt(start['linear']['gap_max_m'] * 1e3, '.2f')} mm (linear), current up to "
        f"{_fmt(start['table']['current_max_A'], '.1f')} / "
        f"{_fmt(start['linear']['current_max_A'], '.1f')} A, the coils at the "
        f"±{f['supply_voltage_V']:g} V supply in {start['table']['supply_limited_samples']} / "
        f"{start['linear']['supply_limited_samples']} samples.",
    ]
    curve = f["sections"].get("curve", {})
    try:
        rt, rl = study.row("table", "curve"), study.row("linear", "curve")
    except KeyError:
        rt = rl = None
    if rt is None or not rt["samples"] >= 2 or not rl["samples"] >= 2 or not curve:
        lines += ["", "The runs did not reach the curve: no comparison with seed 000's curve."]
    else:
        lines += ["", "Against seed 000 (Figs 8–11) and between the models, in the curve:"]
        lines += _vertical_lines(rt, rl, curve, trim)
        lines += _lateral_lines(rt, rl, curve, trim)
    lines += _saturation_lines(study)
    lines += _other_lines(study)
    return "\n".join(lines)


def _vertical_lines(rt, rl, curve, trim) -> list[str]:
    seed = SEED_000["curve_gap_max_mm"]
    c0 = trim["gap"] * 1e3
    kc0, ki0 = trim["k_c"], trim["k_i"]
    kc, ki = curve["k_c_range_N_per_m"], curve["k_i_range_N_per_A"]
    d_model = rt["gap_max_mm"] - rl["gap_max_mm"]
    excursion = max(rt["gap_max_mm"] - c0, c0 - rt["gap_min_mm"])
    return [
        f"- Vertical gap: {rt['gap_min_mm']:.3f}…{rt['gap_max_mm']:.3f} mm (table) against "
        f"{rl['gap_min_mm']:.3f}…{rl['gap_max_mm']:.3f} mm (linear): peaks "
        f"{d_model * 1e3:+.0f} µm apart, at most {curve['gap_difference_max_m'] * 1e6:.0f} µm "
        f"at the same time; seed 000 shows about {seed['table']:g} against {seed['linear']:g} "
        f"mm ({seed['table'] - seed['linear']:+.1f} mm). Here the gap stays within "
        f"{excursion:.2f} mm of the nominal {c0:g} mm (the seed's peaks lie about "
        f"{seed['table'] - c0:.0f} mm from it).",
        f"  Why so close: the linear law is the table's tangent at the trim ({trim['current']:.2f}"
        f" A, {c0:g} mm), with a constant gap stiffness k_c = {kc0 * 1e-6:.3f} MN/m and current "
        f"gain k_i = {ki0:.0f} N/A. Along the table run in the curve the table's own k_c spans "
        f"{kc[0] * 1e-6:.3f}–{kc[1] * 1e-6:.3f} MN/m ({kc[0] / kc0 - 1:+.0%}…"
        f"{kc[1] / kc0 - 1:+.0%}) and k_i {ki[0]:.0f}–{ki[1]:.0f} N/A ({ki[0] / ki0 - 1:+.0%}…"
        f"{ki[1] / ki0 - 1:+.0%}), but the linear law's lift is off the table's by at most "
        f"{curve['lift_error_max_N']:.0f} N at the states that run passed through "
        f"({curve['lift_error_max_N'] / trim['load']:.1%} of the {trim['load'] * 1e-3:.2f} kN "
        "magnet load): the same controller sees nearly the same magnet. The linear law's "
        "error grows with the square of the excursion, so a larger difference between the "
        "models, as in the seed, needs larger excursions or a linear law that is not the "
        "table's tangent at the trim.",
    ]


def _lateral_lines(rt, rl, curve, trim) -> list[str]:
    seed = SEED_000["curve_lateral_mm"]
    ky0 = trim["lateral_stiffness"]
    ky = curve["k_y_range_N_per_m"]
    lift = curve["lift_range_N"]
    y_peak = curve["lateral_peak_m"] * 1e3
    ratio = (rl["lateral_max_mm"] - rl["lateral_min_mm"]) / (
        rt["lateral_max_mm"] - rt["lateral_min_mm"]
    )
    seed_ratio = (seed["linear"][1] - seed["linear"][0]) / (seed["table"][1] - seed["table"][0])
    return [
        f"- Lateral gap: {rt['lateral_min_mm']:+.3f}…{rt['lateral_max_mm']:+.3f} mm (table) "
        f"against {rl['lateral_min_mm']:+.3f}…{rl['lateral_max_mm']:+.3f} mm (linear), at most "
        f"{curve['lateral_difference_max_m'] * 1e6:.0f} µm apart at the same time; seed 000 "
        f"shows about {seed['table'][0]:+g}…{seed['table'][1]:+g} mm against "
        f"±{seed['linear'][1]:g} mm.",
        "  Why: the linear law's guidance is seed 000's U-core form (corrected Eq 4) on the "
        f"linear lift, with stiffness 2F/(πw) = {ky0 * 1e-3:.1f} kN/m at y = 0 and the trim "
        "load, the table's own tangent there; the table's tangent "
        f"stiffness along the table run spans {ky[0] * 1e-3:.1f}–{ky[1] * 1e-3:.1f} kN/m. It "
        f"grows with the magnet's load (the table run's lifts span {lift[0] * 1e-3:.2f}–"
        f"{lift[1] * 1e-3:.2f} kN: a U-magnet's guidance scales with its lift) and falls with "
        f"|y|, weakly at these offsets (at the largest |y|, {y_peak:.2f} mm, the table's "
        f"guidance at the trim is {curve['guidance_secant_change']:+.1%} off the linear "
        "law's). The "
        f"linear law misses the table's guidance by at most {curve['guidance_error_max_N']:.0f}"
        f" N, against {curve['guidance_max_N']:.0f} N of guidance at most, so the lateral "
        f"ranges differ little: the linear one is {ratio:.2f} times the table's. The seed's "
        f"linear range is about {seed_ratio:.1f} times its nonlinear one: not what a linear "
        "law with the table's own tangent stiffness gives on this car.",
        *_chord_lines(curve),
    ]


def _chord_lines(curve) -> list[str]:
    means = curve["lateral_mean_per_magnet_m"]
    text = (
        f"  The mean lateral offset differs along the car: {means['table'][0] * 1e3:+.2f}…"
        f"{means['table'][1] * 1e3:+.2f} mm over the magnets (table), "
        f"{means['linear'][0] * 1e3:+.2f}…{means['linear'][1] * 1e3:+.2f} mm (linear)."
    )
    fit = (curve.get("lateral_chord_fit") or {}).get("table")
    if fit is None:
        return [text]
    text += (
        f" It falls with the square of the magnet's distance x from the car centre (fit a − b·x²:"
        f" b = {fit['b_per_m'] * 1e3:.3f} mm/m², residual {fit['rms_residual_m'] * 1e3:.3f} mm "
        "r.m.s.), the shape of a straight car's chord on the curve, which leaves the rail by "
        f"κx²/2 ({fit['b_chord_per_m'] * 1e3:.3f} mm/m²): the body and the straight modules, "
        "tied by the air springs, hold the magnets "
        f"{fit['fraction_of_chord']:.0%} of that chord off the rail and the guidance pulls them "
        "the rest of the way, in both models alike."
    )
    return [text]


def _saturation_lines(study: VehicleComparison) -> list[str]:
    f = study.findings
    reached = study.table[study.table["samples"] >= 2]
    if reached.empty:
        return []
    peak = {m: float(reached[reached["model"] == m]["current_max_A"].max()) for m in STUDY_MODELS}
    inductance = [
        v["inductance_range_H"]
        for v in f["sections"].values()
        if "inductance_range_H" in v and all(math.isfinite(x) for x in v["inductance_range_H"])
    ]
    l_low = min(x[0] for x in inductance) if inductance else math.nan
    below = max(peak.values()) < f["knee_current_A"]
    verdict = (
        "The currents stay below the knee: saturation does not enter."
        if below
        else "The currents pass the knee: there the table's force per ampere falls, the "
        "linear law's does not."
    )
    return [
        f"- Saturation: the peak coil current in the sections is {peak['table']:.1f} A (table) "
        f"/ {peak['linear']:.1f} A (linear). The table's ∂F/∂i at the nominal gap peaks at "
        f"{f['knee_current_A']:.1f} A ({f['knee_k_i_N_per_A']:.0f} N/A; beyond it iron "
        f"saturation lowers the force per ampere); the table ends at {f['table_top_current_A']:g}"
        f" A (the coils' current limit: {f['current_limit_A']:g} A). {verdict} The table's "
        "incremental inductance along its "
        f"run falls to {_fmt(l_low, '.3f')} H at the least (trim {f['trim']['inductance']:.3f} "
        "H, which the linear law keeps).",
    ]


def _other_lines(study: VehicleComparison) -> list[str]:
    f = study.findings
    reached = study.table[study.table["samples"] >= 2]
    if reached.empty:
        return []
    by = {m: reached[reached["model"] == m] for m in STUDY_MODELS}
    supply = f["supply_voltage_V"]
    u = {m: float(by[m]["voltage_peak_V"].max()) for m in STUDY_MODELS}
    limited = {m: float(by[m]["supply_limited_pct"].max()) for m in STUDY_MODELS}
    defl = {m: float(by[m]["deflection_max_mm"].max()) for m in STUDY_MODELS}
    start = f["start"]
    clipped = max(limited.values())
    where = (
        "never at the limit in the sections"
        if clipped == 0.0
        else f"at the limit in at most {clipped:.1f} % of a section's samples"
    )
    lines = [
        f"- Coil voltage: |u| up to {u['table']:.0f} V (table) / {u['linear']:.0f} V (linear) in "
        f"the sections, {max(u.values()) / supply:.0%} of the ±{supply:g} V supply, {where} "
        f"(in the start transient {start['table']['supply_limited_samples']} / "
        f"{start['linear']['supply_limited_samples']} samples). Both models share the chopper "
        "and its limit.",
        f"- Span deflection under the car: up to {defl['table']:.3f} mm (table) / "
        f"{defl['linear']:.3f} mm (linear): the spans carry the same car either way.",
    ]
    comfort = []
    for sec in by["table"]["section"]:
        a, b = study.row("table", sec), study.row("linear", sec)
        comfort.append(
            f"{sec} a_wz {a['a_wz_m_s2']:.3f}/{b['a_wz_m_s2']:.3f}, k·a_wy "
            f"{a['k_a_wy_m_s2']:.3f}/{b['k_a_wy_m_s2']:.3f} m/s², W_z "
            f"{a['sperling_z']:.2f}/{b['sperling_z']:.2f} (z), "
            f"{a['sperling_y']:.2f}/{b['sperling_y']:.2f} (y)"
        )
    ride = ["a_wz_m_s2", "a_wy_m_s2", "sperling_z", "sperling_y"]
    t_vals = by["table"].set_index("section")[ride]
    l_vals = by["linear"].set_index("section")[ride]
    rel = float(np.nanmax(np.abs(t_vals.to_numpy() / l_vals.to_numpy() - 1.0)))
    lines.append(
        "- Ride (table/linear): "
        + "; ".join(comfort)
        + f". The models' ride values differ by at most {rel:.2%}: the body rides on the air "
        "springs, and the two laws give nearly the same magnet forces. (Sperling's W_z depends "
        "on the record length, and the sections differ in length.)"
    )
    return lines
