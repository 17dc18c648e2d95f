"""The linear-against-nonlinear magnet study of the EMS car (maglev.scenarios.vehicle_study):
the section split against an independent mask, statistics against the channels, a smooth
rigid run's symmetry, the ride values of a known sine through a stand-in result, the
linear law of the findings against maglev's own, the summary, the figures and refusals.

Short runs only (a 80 m alignment, ~3 s simulated each); the full comparison is in
docs/vehicle.md."""

from __future__ import annotations

import math
from types import SimpleNamespace

import maglev
import numpy as np
import pytest
from maglev import analysis
from maglev.guideway import Alignment, Tangent
from maglev.scenarios import vehicle_curve, vehicle_linear_vs_nonlinear, vehicle_section_table
from maglev.scenarios.vehicle import START, seed000_alignment
from maglev.scenarios.vehicle_study import (
    LATERAL_FACTOR,
    SEED_000,
    VehicleComparison,
    _chord_fit,
    _law_findings,
)
from maglev.tables import ForceTable

SHORT = {"tangent": 45.0, "transition": 15.0, "arc": 20.0}
"""An 80 m version of seed 000's guideway: the car centre passes 38 m of tangent (1 s of it
the start transient), the 15 m clothoid and 13 m of curve in 3 s at 80 km/h."""

T_END = 3.0
SPEED = 80.0 / 3.6
SECTIONS = ("tangent", "clothoid", "curve")


@pytest.fixture(scope="module")
def study() -> VehicleComparison:
    return vehicle_linear_vs_nonlinear(alignment=seed000_alignment(**SHORT), t_end=T_END)


@pytest.fixture(scope="module")
def smooth():
    """One smooth run on rigid spans along a straight 80 m guideway (table magnets)."""
    return vehicle_curve(
        "table",
        alignment=Alignment([Tangent(80.0)]),
        roughness_mm=0.0,
        spans="rigid",
        t_end=T_END,
    )


def _mask(t: np.ndarray, low: float, high: float, t_min: float = 0.0) -> np.ndarray:
    """Samples whose car centre (START + v t, computed here) lies in [low, high)."""
    s = START + SPEED * t
    return (s >= low) & (s < high) & (t >= t_min)


def test_one_row_per_model_and_section_split_by_the_car_centre(study):
    t = study.table
    assert list(zip(t["model"], t["section"], strict=True)) == [
        (m, s) for m in ("linear", "table") for s in SECTIONS
    ]
    ends = np.cumsum([0.0, SHORT["tangent"], SHORT["transition"], SHORT["arc"]])
    r = study.results["table"]
    for k, name in enumerate(SECTIONS):
        row = study.row("table", name)
        assert (row["s_start_m"], row["s_end_m"]) == (ends[k], ends[k + 1])
        mask = _mask(r.t, ends[k], ends[k + 1], 1.0 if name == "tangent" else 0.0)
        assert row["samples"] == np.count_nonzero(mask) > 50
        assert row["t_start_s"] == pytest.approx(r.t[mask][0])
        assert row["t_end_s"] == pytest.approx(r.t[mask][-1])
    # The tangent starts after the 1 s transient; the sections follow each other.
    assert study.row("table", "tangent")["t_start_s"] == pytest.approx(1.0)
    assert study.row("table", "tangent")["t_end_s"] < study.row("table", "clothoid")["t_start_s"]
    # every sample after the transient is in exactly one section
    assert t[t["model"] == "table"]["samples"].sum() == np.count_nonzero(r.t >= 1.0)


def test_section_values_are_those_of_the_channels(study):
    for model in ("linear", "table"):
        r = study.results[model]
        for name, (low, high) in (("clothoid", (45.0, 60.0)), ("curve", (60.0, 80.0))):
            row, m = study.row(model, name), _mask(r.t, low, high)
            assert row["gap_max_mm"] == pytest.approx(r.gap[m].max() * 1e3, rel=1e-12)
            assert row["gap_min_mm"] == pytest.approx(r.gap[m].min() * 1e3, rel=1e-12)
            assert row["lateral_min_mm"] == pytest.approx(r.lateral_gap[m].min() * 1e3)
            assert row["current_max_A"] == pytest.approx(r.current[m].max())
            assert row["voltage_peak_V"] == pytest.approx(np.abs(r.voltage[m]).max())
            assert row["deflection_max_mm"] == pytest.approx(r.rail_deflection[m].max() * 1e3)
            std = np.std(r.gap[m], axis=0).max() * 1e3
            assert row["gap_std_mm"] == pytest.approx(std, rel=1e-9)


def test_peaks_bound_the_stds_and_the_rough_run_moves(study):
    for _, row in study.table.iterrows():
        for q in ("gap", "lateral"):
            spread = row[f"{q}_max_mm"] - row[f"{q}_min_mm"]
            # a standard deviation is at most half the range, and here not zero
            assert 0.0 < row[f"{q}_std_mm"] <= 0.5 * spread + 1e-12
        assert row["gap_min_mm"] < 10.0 < row["gap_max_mm"]
        assert 0.0 < row["deflection_max_mm"] < 10.0  # interactive spans sag under the car
        assert 0.0 < row["voltage_peak_V"] <= 330.0


def test_both_models_ride_the_same_guideway_and_differ(study):
    lin, tab = study.results["linear"], study.results["table"]
    assert lin.meta["roughness_seed"] == tab.meta["roughness_seed"] == 0
    assert lin.meta["sections"] == tab.meta["sections"]
    np.testing.assert_array_equal(lin.t, tab.t)
    assert (lin.meta["magnet_model"], tab.meta["magnet_model"]) == ("linear", "table")
    # the magnet laws differ, so do the gaps and lateral offsets, by little (same plant to
    # first order)
    d_gap = np.max(np.abs(tab.gap - lin.gap))
    d_lat = np.max(np.abs(tab.lateral_gap - lin.lateral_gap))
    assert 1e-7 < d_gap < 1e-3
    assert 1e-7 < d_lat < 1e-3
    curve = study.findings["sections"]["curve"]
    m = _mask(tab.t, 60.0, 80.0)
    assert curve["gap_difference_max_m"] == pytest.approx(np.abs(tab.gap - lin.gap)[m].max())


def test_ride_values_are_finite_and_not_negative(study):
    ride = ["a_wz_m_s2", "a_wy_m_s2", "k_a_wy_m_s2", "sperling_z", "sperling_y"]
    values = study.table[ride].to_numpy()
    assert np.all(np.isfinite(values)) and np.all(values > 0.0)
    np.testing.assert_allclose(
        study.table["k_a_wy_m_s2"], LATERAL_FACTOR * study.table["a_wy_m_s2"], rtol=1e-12
    )


def test_a_smooth_rigid_tangent_has_no_lateral_motion(smooth):
    table = vehicle_section_table(smooth)
    assert table["model"].tolist() == ["table"]
    tangent = table.iloc[0]
    assert tangent["samples"] == np.count_nonzero(smooth.t >= 1.0)
    assert tangent["lateral_std_mm"] < 1e-6
    assert abs(tangent["gap_max_mm"] - 10.0) < 1e-6 and tangent["gap_std_mm"] < 1e-6
    assert tangent["deflection_max_mm"] == 0.0
    # a car at its trim on a level rigid rail: no vibration to weight
    assert tangent["a_wz_m_s2"] < 1e-9 and tangent["a_wy_m_s2"] < 1e-9


def test_the_tangent_by_the_car_centre_holds_the_front_on_the_clothoid(study):
    """The split is by the car centre: the tangent's last 5.85 m put the front magnets on
    the clothoid, where the lateral gap moves even on smooth rails."""
    r = vehicle_curve(
        "table",
        alignment=seed000_alignment(**SHORT),
        roughness_mm=0.0,
        spans="rigid",
        t_end=2.0,
    )
    front = r.meta["magnet_offsets"][:, 0].max() + 0.65  # front pole end (1.3 m magnets)
    whole = _mask(r.t, 0.0, SHORT["tangent"] - front, 1.0)
    assert np.std(r.lateral_gap[whole], axis=0).max() * 1e3 < 1e-6
    tangent = vehicle_section_table(r).iloc[0]
    assert tangent["lateral_std_mm"] > 1e-3


def _stand_in(a_z, a_y, t, s, sections):
    n = t.size
    zeros = np.zeros((n, 2))
    return SimpleNamespace(
        t=t,
        gap=zeros + 0.01,
        lateral_gap=zeros,
        current=zeros + 25.0,
        voltage=zeros + 25.0,
        rail_deflection=zeros,
        meta={
            "magnet_model": "stand-in",
            "sections": sections,
            "s": s,
            "car_body_acceleration": np.column_stack([np.zeros(n), a_y, a_z]),
        },
    )


def test_ride_values_of_known_sines_through_a_stand_in_result():
    """Sines of 4 Hz vertical and 1 Hz lateral on the body: the table's a_w is |W(f)| A/√2
    (Wk, Wd; ×1.4 for k·a_wy) and Sperling's W_z is 0.896 (b³ F(f)/f)^(1/10), b in cm/s²."""
    fs, a_z, f_z, a_y, f_y = 200.0, 0.3, 4.0, 0.2, 1.0
    t = np.arange(0.0, 40.0, 1.0 / fs)
    s = 5.0 * t  # the second section holds t in [20, 40): 20 s, whole periods of both
    sections = [{"name": "tangent", "start": 0.0, "end": 100.0}]
    sections.append({"name": "curve", "start": 100.0, "end": 200.0})
    r = _stand_in(
        a_z * np.sin(2 * np.pi * f_z * t), a_y * np.sin(2 * np.pi * f_y * t), t, s, sections
    )
    row = vehicle_section_table(r, settle=1.0).iloc[1]
    assert row["samples"] == 4000 and row["t_start_s"] == pytest.approx(20.0)
    wk = analysis.iso2631_weight_magnitude("k", f_z)
    wd = analysis.iso2631_weight_magnitude("d", f_y)
    assert row["a_wz_m_s2"] == pytest.approx(wk * a_z / math.sqrt(2.0), rel=5e-3)
    assert row["a_wy_m_s2"] == pytest.approx(wd * a_y / math.sqrt(2.0), rel=5e-3)
    assert row["k_a_wy_m_s2"] == pytest.approx(1.4 * wd * a_y / math.sqrt(2.0), rel=5e-3)
    b_z, b_y = a_z * 100.0, a_y * 100.0  # cm/s²
    sperling_z = 0.896 * (b_z**3 * 0.325 * f_z**2 / f_z) ** 0.1  # F = 0.325 f² below 5.9 Hz
    sperling_y = 0.896 * (b_y**3 * 0.8 * f_y**2 / f_y) ** 0.1  # F = 0.8 f² below 5.4 Hz
    assert row["sperling_z"] == pytest.approx(sperling_z, rel=1e-9)
    assert row["sperling_y"] == pytest.approx(sperling_y, rel=1e-9)
    # the tangent drops its first second (settle), the stand-in's constant gap has no spread
    tangent = vehicle_section_table(r, settle=1.0).iloc[0]
    assert tangent["t_start_s"] == pytest.approx(1.0) and tangent["samples"] == 3800
    assert tangent["gap_std_mm"] == 0.0 and tangent["gap_max_mm"] == pytest.approx(10.0)


def test_a_section_not_reached_has_no_values():
    t = np.arange(0.0, 2.0, 0.01)
    sections = [{"name": "tangent", "start": 0.0, "end": 100.0}]
    sections.append({"name": "curve", "start": 100.0, "end": 200.0})
    r = _stand_in(np.zeros(t.size), np.zeros(t.size), t, 10.0 * t, sections)
    row = vehicle_section_table(r).iloc[1]
    assert row["samples"] == 0 and math.isnan(row["gap_max_mm"]) and math.isnan(row["a_wz_m_s2"])


def test_the_findings_linear_law_is_maglevs(study):
    """The linear law's lift and guidance errors of the findings, against the error of the
    vehicle's linear law (maglev's LinearLaw: the table's tangent, seed 000 Eqs 1-2, with the
    U-core guidance of Eqs 3-4) at the same states."""
    from maglev.vehicles.ems import MagnetTrim, linear_law

    r = study.results["table"]
    trim = r.meta["trim"]
    table = ForceTable.packaged("ems_u_magnet")
    fields = {k: trim[k] for k in ("load", "gap", "current", "k_c", "k_i", "inductance")}
    magnet = MagnetTrim(**fields, flux_d_gap=0.0, lateral_stiffness=0.0, gains=None)
    law = linear_law(table, magnet, r.meta["vehicle"]["magnet"]["pole_width"])
    assert law.pole_width == pytest.approx(0.028)
    mask = _mask(r.t, 60.0, 80.0)
    found = _law_findings(table, trim, r, mask)
    i, c, y = r.current[mask], r.gap[mask], r.lateral_gap[mask]
    e, lin = table.evaluate(i, c, y), law.evaluate(i, c, y)
    assert found["lift_error_max_N"] == pytest.approx(
        np.max(np.abs(np.asarray(e.lift) - lin.lift)), rel=1e-6, abs=1e-6
    )
    assert found["guidance_error_max_N"] == pytest.approx(
        np.max(np.abs(np.asarray(e.guidance) - lin.guidance)), rel=1e-6, abs=1e-6
    )
    # the linear law is the tangent: small but not zero errors along a rough run
    assert 0.0 < found["lift_error_max_N"] < 0.05 * trim["load"]
    k_y = found["k_y_range_N_per_m"]
    assert k_y[0] < trim["lateral_stiffness"] < k_y[1]
    # the saturation knee lies inside the table's current range, above the trim current
    assert trim["current"] < study.findings["knee_current_A"] < 55.0


def test_the_chord_fit_recovers_a_parabola_and_the_curve_lies_inside_the_chord(study):
    x = np.array([5.2, 3.8, 2.2, 0.8, -0.8, -2.2, -3.8, -5.2])
    t = np.arange(5.0)
    lateral = np.tile(1e-3 - 2e-4 * x**2, (t.size, 1))
    r = SimpleNamespace(lateral_gap=lateral, meta={"magnet_offsets": np.column_stack([x, x])})
    fit = _chord_fit(r, np.ones(t.size, dtype=bool), 1.0 / 800.0)
    assert fit["b_per_m"] == pytest.approx(2e-4) and fit["a_m"] == pytest.approx(1e-3)
    assert fit["rms_residual_m"] < 1e-15
    assert fit["fraction_of_chord"] == pytest.approx(2e-4 / (0.5 / 800.0))
    # on the short curve the magnets sit between the rail and a straight car's chord
    real = study.findings["sections"]["curve"]["lateral_chord_fit"]["table"]
    assert 0.0 < real["fraction_of_chord"] < 1.0


def test_the_summary_quotes_the_table_and_the_seed(study):
    text = study.summary()
    curve = study.row("table", "curve")
    assert f"{curve['gap_max_mm']:.3f}" in text
    assert f"{study.row('linear', 'curve')['lateral_max_mm']:+.3f}" in text
    seed = SEED_000
    assert f"about {seed['curve_gap_max_mm']['table']:g} against " in text
    assert f"{seed['curve_gap_max_mm']['linear']:g} mm" in text
    assert "2F/(πw) = 362.3 kN/m" in text  # the table's tangent at the trim
    assert "saturation does not enter" in text  # currents ~28 A, the knee ~38 A
    assert "tangent" in text and "clothoid" in text


def test_the_summary_of_runs_that_miss_the_curve():
    st = vehicle_linear_vs_nonlinear(alignment=seed000_alignment(**SHORT), t_end=1.2)
    assert st.table["samples"].tolist()[1:3] == [0, 0]
    assert "did not reach the curve" in st.summary()


def test_the_figures(study, tmp_path):
    figs = study.plot(tmp_path / "v.png")
    assert set(figs) == {"gaps", "lateral"}
    gap, cur, defl = figs["gaps"].axes
    assert gap.get_ylabel() == "vertical air gap [mm]"
    assert cur.get_ylabel() == "coil current [A]"
    assert defl.get_ylabel() == "span deflection [mm]"
    assert defl.get_xlabel() == "track coordinate of bogie1_left_m1 [m]"
    labels = [line.get_label() for line in gap.get_lines()]
    assert labels[:2] == ["linear law", "force table (nonlinear)"]
    assert {"tangent", "clothoid", "curve"} <= {t.get_text() for t in gap.texts}
    (lat,) = figs["lateral"].axes
    assert lat.get_ylabel() == "lateral air gap [mm]"
    # the plotted curve is the magnet's channel against its own track coordinate
    x, y = lat.get_lines()[1].get_data()
    r = study.results["table"]
    np.testing.assert_allclose(x, r.meta["s"] + r.meta["magnet_offsets"][0, 0])
    np.testing.assert_allclose(y, r.lateral_gap[:, 0] * 1e3)
    for name in ("v.png", "v-lateral.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


def test_save_writes_both_runs_and_the_table(study, tmp_path):
    written = study.save(tmp_path / "cmp.nc")
    assert set(written) == {"linear", "table", "table_csv"}
    back = maglev.load(written["table"])
    np.testing.assert_array_equal(back.gap, study.results["table"].gap)
    assert (tmp_path / "cmp.csv").read_text().startswith("model,section,")


def test_refusals(study):
    with pytest.raises(maglev.InvalidParameterError, match="magnet_model = 'table': set by"):
        vehicle_linear_vs_nonlinear(magnet_model="table")
    with pytest.raises(maglev.InvalidParameterError, match="roughness_seed = None"):
        vehicle_linear_vs_nonlinear(roughness_seed=None)
    with pytest.raises(maglev.InvalidParameterError, match=r"settle = -1\.0: must be"):
        vehicle_section_table(study.results["table"], settle=-1.0)
    bare = SimpleNamespace(t=np.zeros(3), meta={})
    with pytest.raises(maglev.InvalidParameterError, match="meta\\['sections'\\]"):
        vehicle_section_table(bare)
    with pytest.raises(maglev.InvalidParameterError, match="magnet = 'nose': must be a magnet"):
        study.plot(magnet="nose")
    with pytest.raises(KeyError):
        study.row("table", "station")
