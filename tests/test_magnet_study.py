"""Tests of the magnet-model study (analytic EM-PM law vs force table, current driver vs
voltage coil) and of the force-table figures: physics of the runs, the computed explanation,
and that the figures are written."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import maglev  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from maglev import magnetics, plot  # noqa: E402
from maglev.scenarios import ConveyorDesign, magnet_model_study  # noqa: E402
from maglev.scenarios.magnets import MAGNET_MODEL_VARIANTS, required_voltage  # noqa: E402
from maglev.tables import ForceTable  # noqa: E402

PNG = b"\x89PNG"


@pytest.fixture(scope="module")
def study():
    return magnet_model_study(dt=1e-3)


def test_every_variant_lifts_off_levitates_at_3_mm_and_lands(study):
    tab = study.table
    assert [tuple(x) for x in tab[["force_law", "coil"]].to_numpy()] == list(MAGNET_MODEL_VARIANTS)
    assert tab["lifted_and_landed"].all()
    assert (tab["failures"] == 0).all()
    # lifted after control on (1 s), before the end of the ramp; landed on the landing ramp
    assert tab["liftoff_s"].between(1.0, 2.0).all()
    assert tab["touchdown_s"].between(7.0, 8.1).all()
    assert np.allclose(tab["gap_mean_mm"], 3.0, atol=1e-3)
    assert (tab["gap_worst_dev_um"] < 1.0).all()
    assert tab["settled_s"].between(1.5, 3.0).all()
    for case in study.cases:
        r = case.result
        assert r.gap[-1].min() > 4.9e-3  # back on the skids at the end


def test_levitated_currents_are_the_designs_equilibrium_currents(study):
    for case in study.cases:
        design = ConveyorDesign(force_law=case.force_law, coil=case.coil)
        row = study.table[study.table.label == case.label].iloc[0]
        assert row.equilibrium_current_A == pytest.approx(design.equilibrium_current, abs=1e-12)
        assert row.current_mean_A == pytest.approx(design.equilibrium_current, abs=1e-5)
    law = study.findings["laws"]
    # the table and the analytic law differ, a little, in i0 and more at the landing gap
    assert 1e-3 < abs(law["table"]["i0_A"] - law["empm"]["i0_A"]) < 5e-3
    assert law["table"]["i_lift_A"] - law["empm"]["i_lift_A"] > 0.05


def test_voltage_within_supply_and_reproduced_from_the_law(study):
    supply = study.findings["supply_voltage_V"]
    for case in study.cases:
        row = study.table[study.table.label == case.label].iloc[0]
        if case.coil == "current":
            assert np.all(case.result.voltage == 0.0)
            assert np.isnan(row.voltage_peak_V)
            continue
        u = case.result.voltage
        assert np.abs(u).max() <= supply
        # the lift-off needs R·i_lift plus a little inductive voltage
        r_i = case.design.coil_resistance * study.findings["laws"][case.force_law]["i_lift_A"]
        assert r_i < row.voltage_peak_V < 1.2 * r_i
        # R i + dψ/dt from the law along the run is the applied voltage (away from impacts)
        err = np.abs(case.required_voltage - u)
        assert np.percentile(err, 99) < 0.01


def test_the_explanation_predicts_the_measured_timing(study):
    ctl = study.findings["controllers"]
    tab = study.table
    for (law, coil), c in ctl.items():
        row = tab[(tab.force_law == law) & (tab.coil == coil)].iloc[0]
        assert c["liftoff_predicted_s"] == pytest.approx(row.liftoff_s, abs=0.01)
        assert c["climb_rate_m_per_s"] == pytest.approx(c["climb_rate_predicted_m_per_s"], rel=0.01)
        assert c["touchdown_predicted_s"] == pytest.approx(row.touchdown_s, abs=0.04)
    cur, vol = ctl[("empm", "current")], ctl[("empm", "voltage")]
    # the voltage coil's lift-off is late because of its lower static current per gap error,
    # not because of its (closed-loop) electrical lag
    assert vol["static_gain_A_per_m"] < 0.7 * cur["static_gain_A_per_m"]
    delay = (
        tab[(tab.force_law == "empm") & (tab.coil == "voltage")].liftoff_s.iloc[0]
        - tab[(tab.force_law == "empm") & (tab.coil == "current")].liftoff_s.iloc[0]
    )
    assert delay > 0.1
    assert abs(vol["current_loop_time_constant_s"] - cur["current_loop_time_constant_s"]) < 1e-3
    open_loop = study.findings["laws"]["empm"]["open_loop_time_constant_landing_s"]
    assert open_loop > 10 * vol["current_loop_time_constant_s"]


def test_fit_of_the_table_and_summary_quote_computed_numbers(study):
    ref = ConveyorDesign().law
    assert -0.05 < study.fit.k / ref.k - 1.0 < -0.03
    assert study.fit.i_pm > ref.i_pm and study.fit.c_pm > ref.c_pm
    text = study.summary()
    assert f"K = {study.fit.k:.4e}" in text
    law = study.findings["laws"]
    assert f"{law['table']['i_lift_A']:.3f} vs {law['empm']['i_lift_A']:.3f} A" in text
    assert "never at the limit" in text
    assert "Force law (table vs EM-PM law, both on the current driver)" in text
    assert "Coil (voltage coil vs ideal current driver, both with the EM-PM law)" in text


def test_two_variant_study_still_explains_and_a_lower_supply_clips():
    s = magnet_model_study([("empm", "current"), ("table", "voltage")], t_end=9.0)
    assert len(s.cases) == 2
    assert "the coils differ too" in s.summary()
    # R·i_lift = 6.5 V: a 6.8 V supply lifts with the chopper briefly at its limit …
    # (briefly: no SaturationWarning, which needs a fifth of the on-time at the limit)
    low = magnet_model_study([("empm", "current"), ("empm", "voltage")], supply_voltage=6.8)
    row = low.table[low.table.coil == "voltage"].iloc[0]
    assert row.lifted_and_landed
    assert row.voltage_peak_V == pytest.approx(6.8)
    assert "at the limit for" in low.summary()
    # … a 5 V supply drives at most 2.5 A and cannot lift the conveyor
    with pytest.warns(maglev.warnings.MaglevWarning) as caught:
        none = magnet_model_study([("empm", "current"), ("empm", "voltage")], supply_voltage=5.0)
    assert {type(w.message) for w in caught} == {
        maglev.warnings.SaturationWarning,
        maglev.warnings.NoLiftoffWarning,
    }
    row = none.table[none.table.coil == "voltage"].iloc[0]
    assert not row.lifted_and_landed and np.isnan(row.liftoff_s)
    assert row.current_peak_A == pytest.approx(2.5, abs=1e-3)
    assert "supply/R = 5 V / 2 Ω = 2.5 A cannot reach it" in none.summary()


def test_bad_variants_are_named():
    with pytest.raises(maglev.InvalidParameterError, match="variants"):
        magnet_model_study([("empm", "chopper")])
    with pytest.raises(maglev.InvalidParameterError, match="duplicate"):
        magnet_model_study([("empm", "current"), ("empm", "current")])
    with pytest.raises(maglev.InvalidParameterError, match="coil"):
        magnet_model_study(coil="voltage")


def test_required_voltage_needs_flux():
    law = maglev.LinearLaw(f0=686.5, k_c=2.5e5, k_i=150.0, c0=3e-3, i0=0.0)
    r = maglev.scenarios.conveyor_liftoff(t_up=(0.01, 0.02), t_down=(0.03, 0.04), t_end=0.05)
    with pytest.raises(maglev.InvalidParameterError, match="flux"):
        required_voltage(law, r, 2.0)


def test_study_figure_is_written(study, tmp_path):
    path = tmp_path / "magnet_models.png"
    fig = study.plot(path)
    assert path.read_bytes()[:4] == PNG
    assert len(fig.axes) == 8  # gap, current, voltage, law difference × lift-off, landing


@pytest.fixture(scope="module")
def ems():
    return ForceTable.packaged("ems_u_magnet")


def test_force_surface_figure(ems, tmp_path):
    path = tmp_path / "surface.png"
    fig = plot.plot_force_surface(ems, path)
    assert path.read_bytes()[:4] == PNG
    assert fig.axes[0].name == "3d"
    # the surface spans the table's range: 0 A gives no force, 55 A at 6 mm the most
    z = fig.axes[0].get_zlim()
    assert z[0] <= 0.0 and z[1] >= ems.force(55.0, 6e-3) * 1e-3 * 0.95


def test_force_vs_current_figure_draws_table_and_closed_form(ems, tmp_path):
    path = tmp_path / "curves.png"
    magnet = magnetics.ems_u_magnet()
    fig = plot.plot_force_vs_current(ems, path=path, magnet=magnet)
    assert path.read_bytes()[:4] == PNG
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    table_10 = lines["10 mm, table"]
    closed_10 = lines["10 mm, unsaturated"]
    i = np.asarray(closed_10.get_xdata())
    expected = magnet.unsaturated_lift(i, 10e-3) * 1e-3
    assert np.allclose(closed_10.get_ydata(), expected, rtol=1e-12)
    # seed 000's anchors: saturation near 60 kN at 55 A, 10 mm; the closed form says 78.7 kN
    f = np.asarray(table_10.get_ydata())
    assert f[-1] == pytest.approx(60.0, rel=0.01)
    assert expected[-1] == pytest.approx(78.7, rel=0.01)
    assert {"6 mm, table", "8 mm, table", "12 mm, table"} <= set(lines)
    with pytest.raises(ValueError, match="gap range"):
        plot.plot_force_vs_current(ems, gaps=(4e-3,))


def test_a_table_without_flux_runs_on_the_current_driver():
    full = ForceTable.packaged("empm_conveyor")
    lift_only = ForceTable(full.current, full.gap, lift=full.lift, provenance="lift only")
    s = magnet_model_study([("empm", "current"), ("table", "current")], force_table=lift_only)
    row = s.table[s.table.force_law == "table"].iloc[0]
    assert row.lifted_and_landed
    assert np.isnan(row.required_voltage_peak_V)
    assert "Force law (table vs EM-PM law, both on the current driver)" in s.summary()
    assert "the generated magnet was calibrated there" not in s.summary()  # not generated
    with pytest.raises(maglev.InvalidParameterError, match="flux"):
        magnet_model_study([("table", "voltage")], force_table=lift_only)
    with pytest.raises(maglev.InvalidParameterError, match="settle_band"):
        magnet_model_study(settle_band=0.0)
