"""Tests of the magnet parts' input checks and of force tables: every bad input is refused
by an error that names it (ForceTable knots and values, CSV files by file and line, coils,
laws, sampling, chains that do not fit); CSV and NPZ round trips; the packaged tables; and
table evaluation against SciPy's not-a-knot splines, its own knots, finite differences and
the lateral symmetry.

Units SI: A, m, N, Wb, Ω, V, H, s.
"""

from __future__ import annotations

import re
from pathlib import Path

import maglev
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from maglev import (
    CurrentDriver,
    EmPmLaw,
    ForceTable,
    InvalidParameterError,
    LinearLaw,
    ModelError,
    PdController,
    Sampling,
    StateFeedbackController,
    VoltageCoil,
)
from maglev.control import Reference
from maglev.tables import PACKAGED_TABLES
from scipy.interpolate import make_interp_spline

CURRENT = np.linspace(-2.0, 2.0, 5)
GAP = np.linspace(1e-3, 6e-3, 6)
LATERAL = np.array([0.0, 2e-3, 4e-3, 6e-3])


def lift_grid(current=CURRENT, gap=GAP) -> np.ndarray:
    """An EM-PM-like lift [N] on the grid: K (i + i_pm)² / (c + c_pm)²."""
    i, c = np.meshgrid(current, gap, indexing="ij")
    return 2.4639e-4 * (i + 9.1) ** 2 / (c + 2.4e-3) ** 2


def small_table(**kwargs) -> ForceTable:
    i, c, y = np.meshgrid(CURRENT, GAP, LATERAL, indexing="ij")
    lift = 2.4639e-4 * (i + 9.1) ** 2 / (c + 2.4e-3) ** 2 * (1.0 - 20.0 * y * y)
    arrays = {
        "current": CURRENT,
        "gap": GAP,
        "lateral": LATERAL,
        "lift": lift,
        "guidance": -lift * 30.0 * y,
        "flux_linkage": 2 * 2.4639e-4 * (i + 9.1) / (c + 2.4e-3) * (1.0 - 10.0 * y * y),
        "provenance": "synthetic EM-PM law\nwith a lateral fall-off",
    }
    arrays.update(kwargs)
    return ForceTable(**arrays)


def raises(exc, *fragments):
    """pytest.raises matching every fragment literally, in order."""
    return pytest.raises(exc, match=".*".join(re.escape(f) for f in fragments))


# --------------------------------------------------------------------------------------------
# ForceTable from arrays
# --------------------------------------------------------------------------------------------
def test_table_with_a_hole_names_the_array_and_both_shapes():
    with raises(InvalidParameterError, "ForceTable.lift", "(5, 5)", "(5, 6)", "hole"):
        ForceTable(CURRENT, GAP, lift=lift_grid()[:, :5])
    good = small_table()
    with raises(InvalidParameterError, "ForceTable.guidance", "(5, 6, 3)", "(5, 6, 4)"):
        small_table(guidance=good.guidance[:, :, :3])
    with raises(InvalidParameterError, "ForceTable.flux_linkage", "(5, 6)", "(5, 6, 4)"):
        small_table(flux_linkage=good.flux_linkage[:, :, 0])


def test_duplicate_knot_is_named_with_its_index_and_value():
    current = np.array([-2.0, -1.0, -1.0, 1.0, 2.0])
    with raises(InvalidParameterError, "ForceTable.current[2] = -1.0", "duplicate knot"):
        ForceTable(current, GAP, lift=lift_grid())
    gap = GAP.copy()
    gap[4] = gap[3]
    with raises(InvalidParameterError, f"ForceTable.gap[4] = {gap[4]}", "duplicate knot"):
        ForceTable(CURRENT, gap, lift=lift_grid())


def test_non_monotonic_knot_is_named_with_the_previous_one():
    gap = np.array([1e-3, 2e-3, 4e-3, 3e-3, 5e-3, 6e-3])
    with raises(InvalidParameterError, "ForceTable.gap[3] = 0.003", "not increasing", "0.004 m"):
        ForceTable(CURRENT, gap, lift=lift_grid())
    lateral = np.array([0.0, 4e-3, 2e-3, 6e-3])
    with raises(InvalidParameterError, "ForceTable.lateral[2]", "not increasing"):
        small_table(lateral=lateral)


def test_nan_is_named_with_its_grid_index():
    lift = lift_grid()
    lift[2, 3] = np.nan
    with raises(InvalidParameterError, "ForceTable.lift[2, 3] = nan", "finite [N]"):
        ForceTable(CURRENT, GAP, lift=lift)
    with raises(InvalidParameterError, "ForceTable.current[1] = inf", "finite [A]"):
        ForceTable([-2.0, np.inf, 0.0, 1.0, 2.0], GAP, lift=lift_grid())
    flux = small_table().flux_linkage.copy()
    flux[0, 1, 2] = np.nan
    with raises(InvalidParameterError, "ForceTable.flux_linkage[0, 1, 2] = nan", "[Wb]"):
        small_table(flux_linkage=flux)


def test_other_malformed_tables_are_named():
    with raises(InvalidParameterError, "ForceTable.lift", "missing"):
        ForceTable(CURRENT, GAP)
    with raises(InvalidParameterError, "ForceTable.guidance", "lateral axis"):
        ForceTable(CURRENT, GAP, lift=lift_grid(), guidance=lift_grid())
    with raises(InvalidParameterError, "ForceTable.gap", "at least 2 knots"):
        ForceTable(CURRENT, [3e-3], lift=lift_grid()[:, :1])
    with raises(InvalidParameterError, "ForceTable.current", "real numbers [A]"):
        ForceTable(["a", "b"], GAP, lift=lift_grid()[:2])


# --------------------------------------------------------------------------------------------
# ForceTable from CSV: file, line, column
# --------------------------------------------------------------------------------------------
@pytest.fixture
def csv_lines(tmp_path) -> list[str]:
    """The small 2-D table as CSV lines: 2 provenance lines, the header on line 3, grid
    rows (current-major) from line 4 on."""
    path = tmp_path / "table.csv"
    ForceTable(CURRENT, GAP, lift=lift_grid(), provenance="made\nfor tests").to_csv(path)
    return path.read_text().splitlines()


def write(tmp_path: Path, name: str, lines: list[str]) -> Path:
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def test_csv_layout_is_as_documented(csv_lines):
    assert csv_lines[:3] == ["# made", "# for tests", "current,gap,lift"]
    assert len(csv_lines) == 3 + CURRENT.size * GAP.size
    assert csv_lines[3].split(",")[:2] == [repr(float(CURRENT[0])), repr(float(GAP[0]))]


def test_csv_with_a_missing_grid_point_names_the_file_and_the_point(tmp_path, csv_lines):
    # line 3 + 1 + (1 · 6 + 4) holds current = -1.0, gap = GAP[4]
    index = 3 + 1 * GAP.size + 4
    assert csv_lines[index].startswith(f"{float(CURRENT[1])!r},{float(GAP[4])!r},")
    path = write(tmp_path, "missing.csv", csv_lines[:index] + csv_lines[index + 1 :])
    with raises(
        InvalidParameterError,
        str(path),
        "not complete",
        "1 of 30 points missing",
        f"current = {CURRENT[1]}, gap = {GAP[4]}",
    ):
        ForceTable.from_csv(path)


def test_csv_with_a_duplicate_row_names_both_lines(tmp_path, csv_lines):
    row = 3 + 7  # 0-based index of file line 11
    path = write(tmp_path, "duplicate.csv", [*csv_lines, csv_lines[row]])
    last = len(csv_lines) + 1
    with raises(
        InvalidParameterError, f"{path}, line {last}", "duplicate grid point", "first on line 11"
    ):
        ForceTable.from_csv(path)


def test_csv_with_a_non_number_names_file_line_and_column(tmp_path, csv_lines):
    lines = list(csv_lines)
    current, _, lift = lines[12].split(",")
    lines[12] = f"{current},three mm,{lift}"
    path = write(tmp_path, "text.csv", lines)
    with raises(InvalidParameterError, f"{path}, line 13, column 'gap'", "'three mm'", "number"):
        ForceTable.from_csv(path)
    lines[12] = f"{current},0.003,nan"
    path = write(tmp_path, "nan.csv", lines)
    with raises(InvalidParameterError, f"{path}, line 13, column 'lift'", "finite [N]"):
        ForceTable.from_csv(path)
    lines[12] = f"{current},0.003"
    path = write(tmp_path, "short.csv", lines)
    with raises(InvalidParameterError, f"{path}, line 13", "2 values for 3 columns"):
        ForceTable.from_csv(path)


def test_csv_header_problems_are_named(tmp_path, csv_lines):
    path = write(tmp_path, "unknown.csv", ["current,gap,lift,torque", "0,0.003,1,2"])
    with raises(InvalidParameterError, str(path), "unknown columns ['torque']"):
        ForceTable.from_csv(path)
    path = write(tmp_path, "nolift.csv", ["current,gap", "0,0.003"])
    with raises(InvalidParameterError, str(path), "missing column 'lift'"):
        ForceTable.from_csv(path)
    path = write(tmp_path, "empty.csv", ["# only a comment"])
    with raises(InvalidParameterError, str(path), "no header"):
        ForceTable.from_csv(path)


# --------------------------------------------------------------------------------------------
# round trips and the packaged tables
# --------------------------------------------------------------------------------------------
def assert_same_table(a: ForceTable, b: ForceTable) -> None:
    for name in ("current", "gap", "lateral", "lift", "guidance", "flux_linkage"):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            np.testing.assert_array_equal(x, y, err_msg=name)
    assert a.provenance == b.provenance


@pytest.mark.parametrize("which", ["small", "small_2d", *PACKAGED_TABLES])
def test_csv_and_npz_round_trips_are_exact(tmp_path, which):
    if which == "small":
        table = small_table()
    elif which == "small_2d":
        table = ForceTable(CURRENT, GAP, lift=lift_grid())
    else:
        table = ForceTable.packaged(which)
    table.to_csv(tmp_path / "t.csv")
    assert_same_table(ForceTable.from_csv(tmp_path / "t.csv"), table)
    table.to_npz(tmp_path / "t.npz")
    assert_same_table(ForceTable.from_npz(tmp_path / "t.npz"), table)


def test_csv_rows_may_come_in_any_order(tmp_path, csv_lines):
    rows = csv_lines[3:]
    order = np.random.default_rng(3).permutation(len(rows))
    path = write(tmp_path, "shuffled.csv", csv_lines[:3] + [rows[k] for k in order])
    in_order = write(tmp_path, "in_order.csv", csv_lines)
    assert_same_table(ForceTable.from_csv(path), ForceTable.from_csv(in_order))


def test_npz_without_lift_names_the_missing_arrays(tmp_path):
    np.savez(tmp_path / "t.npz", current=CURRENT, gap=GAP)
    with raises(InvalidParameterError, "missing arrays ['lift']"):
        ForceTable.from_npz(tmp_path / "t.npz")


def test_packaged_tables_load_with_their_axes_and_provenance():
    u = ForceTable.packaged("ems_u_magnet")
    assert u.shape == (23, 17, 13) and u.guidance is not None and u.flux_linkage is not None
    assert u.lateral[0] == 0.0 and u.lateral_range == (-u.lateral[-1], u.lateral[-1])
    e = ForceTable.packaged("empm_conveyor")
    assert e.shape == (41, 31) and e.lateral is None and e.guidance is None
    assert e.current_range == (-10.0, 10.0) and e.has_flux
    for t in (u, e):
        assert t.provenance.startswith("generated by maglev.magnetics")
    with raises(InvalidParameterError, "nonexistent"):
        ForceTable.packaged("nonexistent")


def test_conveyor_table_holds_the_levitated_corner_near_the_analytic_law():
    """The generated EM-PM table carries a 70 kg corner at 3 mm with a current within 1 A
    of the analytic law's −0.087 A (the generator adds saturation and leakage)."""
    weight = 70.0 * 9.80665
    i_table = ForceTable.packaged("empm_conveyor").equilibrium_current(weight, 3e-3)
    i_law = EmPmLaw().equilibrium_current(weight, 3e-3)
    assert i_law == pytest.approx(-0.0865, abs=1e-3)
    assert abs(i_table - i_law) < 1.0


# --------------------------------------------------------------------------------------------
# evaluation: knots, SciPy's not-a-knot splines, finite differences, symmetry
# --------------------------------------------------------------------------------------------
def full_lateral(table: ForceTable):
    """The lateral axis and grids after the symmetric extension (lift, flux even; guidance
    odd), built here independently of the core."""
    y = np.concatenate([-table.lateral[:0:-1], table.lateral])

    def mirror(a, sign):
        return np.concatenate([sign * a[:, :, :0:-1], a], axis=2)

    return y, mirror(table.lift, 1.0), mirror(table.guidance, -1.0), mirror(table.flux_linkage, 1.0)


@pytest.mark.parametrize("name", PACKAGED_TABLES)
def test_evaluation_reproduces_the_knots(name):
    t = ForceTable.packaged(name)
    if t.lateral is None:
        i, c = np.meshgrid(t.current, t.gap, indexing="ij")
        e = t.evaluate(i, c)
        grids = {"lift": t.lift, "flux_linkage": t.flux_linkage}
    else:
        y_full, lift, guidance, flux = full_lateral(t)
        i, c, y = np.meshgrid(t.current, t.gap, y_full, indexing="ij")
        e = t.evaluate(i, c, y)
        grids = {"lift": lift, "guidance": guidance, "flux_linkage": flux}
    assert not np.any(e.out_of_range)
    for key, grid in grids.items():
        scale = np.abs(grid).max()
        np.testing.assert_allclose(getattr(e, key), grid, rtol=1e-9, atol=1e-12 * scale)


def _nak(knots, values, x):
    """SciPy's 1-D not-a-knot cubic interpolation along axis 0."""
    return make_interp_spline(knots, values, k=3, axis=0)(x)


@settings(max_examples=40, deadline=None)
@given(u=st.tuples(*[st.floats(0.0, 1.0)] * 3))
def test_evaluation_is_the_tensor_product_not_a_knot_spline(u):
    """The core's surfaces are the tensor products of 1-D not-a-knot cubic splines: SciPy's
    make_interp_spline applied axis by axis gives the same values (to 1e-9 of the scale)."""
    e2 = ForceTable.packaged("empm_conveyor")
    i = e2.current[0] + u[0] * (e2.current[-1] - e2.current[0])
    c = e2.gap[0] + u[1] * (e2.gap[-1] - e2.gap[0])
    got = e2.evaluate(i, c)
    for key in ("lift", "flux_linkage"):
        grid = getattr(e2, key)
        ref = _nak(e2.gap, _nak(e2.current, grid, i), c)
        assert float(getattr(got, key)) == pytest.approx(ref, abs=1e-9 * np.abs(grid).max())
    t = ForceTable.packaged("ems_u_magnet")
    y_full, lift, guidance, flux = full_lateral(t)
    i = t.current[0] + u[0] * (t.current[-1] - t.current[0])
    c = t.gap[0] + u[1] * (t.gap[-1] - t.gap[0])
    y = y_full[0] + u[2] * (y_full[-1] - y_full[0])
    got = t.evaluate(i, c, y)
    for key, grid in (("lift", lift), ("guidance", guidance), ("flux_linkage", flux)):
        ref = _nak(y_full, _nak(t.gap, _nak(t.current, grid, i), c), y)
        assert float(getattr(got, key)) == pytest.approx(ref, abs=1e-9 * np.abs(grid).max())


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(PACKAGED_TABLES), u=st.tuples(*[st.floats(0.02, 0.98)] * 3))
def test_partials_match_central_differences_of_the_evaluation(name, u):
    """Each first partial is the central difference of evaluate with a step of 1e-5 of the
    axis range: the surfaces are piecewise cubic and C2, so the difference is exact to
    O(h²) ≈ 1e-10 of the scale plus round-off; asserted to 1e-6 of the largest partial."""
    t = ForceTable.packaged(name)
    axes = [("current", t.current_range), ("gap", t.gap_range)]
    if t.lateral is not None:
        axes.append(("lateral", t.lateral_range))
    point = [lo + f * (hi - lo) for (_, (lo, hi)), f in zip(axes, u, strict=False)]
    while len(point) < 3:
        point.append(0.0)
    base = t.evaluate(*point)
    quantities = ["lift", "flux_linkage"] + (["guidance"] if t.guidance is not None else [])
    for k, (axis, (lo, hi)) in enumerate(axes):
        h = 1e-5 * (hi - lo)
        up, down = list(point), list(point)
        up[k] += h
        down[k] -= h
        ep, em = t.evaluate(*up), t.evaluate(*down)
        for q in quantities:
            fd = (float(getattr(ep, q)) - float(getattr(em, q))) / (2 * h)
            partial = float(getattr(base, f"{q}_d_{axis}"))
            scale = np.abs(getattr(t, q)).max() / (hi - lo)
            assert partial == pytest.approx(fd, abs=1e-6 * scale), (q, axis)


@settings(max_examples=40, deadline=None)
@given(u=st.tuples(*[st.floats(0.0, 1.0)] * 3))
def test_u_magnet_guidance_is_odd_and_lift_even_in_the_lateral_offset(u):
    t = ForceTable.packaged("ems_u_magnet")
    i = t.current[0] + u[0] * (t.current[-1] - t.current[0])
    c = t.gap[0] + u[1] * (t.gap[-1] - t.gap[0])
    y = u[2] * t.lateral[-1]
    plus, minus, centre = t.evaluate(i, c, y), t.evaluate(i, c, -y), t.evaluate(i, c, 0.0)
    scale = np.abs(t.lift).max()
    assert float(minus.lift) == pytest.approx(float(plus.lift), abs=1e-12 * scale)
    assert float(minus.flux_linkage) == pytest.approx(float(plus.flux_linkage), rel=1e-12)
    assert float(minus.guidance) == pytest.approx(-float(plus.guidance), abs=1e-12 * scale)
    slope = scale / t.lateral[-1]  # N/m, the scale of a lateral partial
    assert float(minus.lift_d_lateral) == pytest.approx(
        -float(plus.lift_d_lateral), rel=1e-9, abs=1e-12 * slope
    )
    assert float(minus.guidance_d_lateral) == pytest.approx(
        float(plus.guidance_d_lateral), rel=1e-9, abs=1e-12 * slope
    )
    assert float(centre.guidance) == 0.0
    assert abs(float(centre.lift_d_lateral)) <= 1e-12 * slope


def test_u_magnet_guidance_restores_where_it_carries():
    """Off centre the generated U-magnet pulls back towards the rail (guidance < 0 for an
    offset > 0) at every knot where it carries weight (lift > 1 % of the largest)."""
    t = ForceTable.packaged("ems_u_magnet")
    carrying = t.lift[:, :, 1:] > 0.01 * t.lift.max()
    assert carrying.sum() > 100
    assert np.all(t.guidance[:, :, 1:][carrying] < 0.0)


# --------------------------------------------------------------------------------------------
# coils, laws, sampling
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"resistance": -1.0, "supply_voltage": 48.0}, "resistance = -1.0"),
        ({"resistance": 0.0, "supply_voltage": 48.0}, "resistance = 0.0"),
        ({"resistance": 2.0, "supply_voltage": 0.0}, "supply_voltage = 0.0"),
        ({"resistance": 2.0, "supply_voltage": -48.0}, "supply_voltage = -48.0"),
        ({"resistance": 2.0, "supply_voltage": 48.0, "current_limit": 0.0}, "current_limit"),
        ({"resistance": 2.0, "supply_voltage": 48.0, "current_loop_gain": -5.0}, "loop_gain"),
        ({"resistance": float("nan"), "supply_voltage": 48.0}, "resistance = nan"),
    ],
)
def test_voltage_coil_refuses_non_positive_values_by_name(kwargs, name):
    with raises(InvalidParameterError, name, "> 0"):
        VoltageCoil(**kwargs)


def test_linear_law_refuses_a_negative_inductance_and_stiffness_by_name():
    args = {"f0": 686.5, "k_c": 2.54e5, "k_i": 152.3, "c0": 3e-3, "i0": -0.0865}
    with raises(InvalidParameterError, "inductance = -0.1", ">= 0 H"):
        LinearLaw(**args, inductance=-0.1)
    with raises(InvalidParameterError, "lateral_stiffness = -1.0", ">= 0"):
        LinearLaw(**args, lateral_stiffness=-1.0)
    with raises(InvalidParameterError, "k_c = inf", "finite"):
        LinearLaw(**{**args, "k_c": float("inf")})
    assert not LinearLaw(**args).has_flux
    assert LinearLaw(**args, inductance=0.09).has_flux


@pytest.mark.parametrize("period", [0.0, -1e-3, float("nan"), float("inf")])
def test_sampling_refuses_a_non_positive_period_by_name(period):
    with raises(InvalidParameterError, "sample_period", "> 0"):
        Sampling(period)


def test_sampling_refuses_other_bad_settings_by_name():
    with raises(InvalidParameterError, "noise_std = -1e-06", ">= 0"):
        Sampling(1e-3, noise_std=-1e-6)
    with raises(InvalidParameterError, "quantum = -1e-06", ">= 0"):
        Sampling(1e-3, quantum=-1e-6)
    with raises(InvalidParameterError, "seed = -1"):
        Sampling(1e-3, seed=-1)
    with raises(InvalidParameterError, "seed", "2**64"):
        Sampling(1e-3, seed=2**64)
    with pytest.raises(TypeError, match="delay"):
        Sampling(1e-3, delay=1)
    with pytest.raises(TypeError, match="seed"):
        Sampling(1e-3, seed=1.5)
    assert Sampling(1e-3, seed=2**64 - 1).spec()["seed"] == 2**64 - 1


# --------------------------------------------------------------------------------------------
# chains that do not fit, and a sample period longer than the run
# --------------------------------------------------------------------------------------------
REF = Reference((0.0,), (3e-3,))
EQ_CURRENT = -0.0865


def corner(law, driver, controller) -> maglev.Model:
    """One 70 kg corner on a vertical guide under a rail at 3 mm, one magnet."""
    b = maglev.ModelBuilder()
    b.add(
        maglev.Rail("rail"),
        maglev.Body(
            "corner",
            70.0,
            np.eye(3),
            joint=maglev.PrismaticJoint((0.0, 0.0, 1.0), initial_position=-3e-3),
        ),
        maglev.Magnet(
            "m", "corner", "rail", (0.0, 0.0, 0.0), law, driver=driver, controller=controller
        ),
    )
    return b.build()


def pd(sampling=None) -> PdController:
    return PdController(6003.0, 84.4, EQ_CURRENT, REF, sampling=sampling)


def state_feedback() -> StateFeedbackController:
    return StateFeedbackController(-9.757e4, -1.4e3, 27.9, 2.0 * EQ_CURRENT, EQ_CURRENT, REF)


def test_voltage_coil_on_a_law_without_flux_linkage_is_a_model_error():
    lin = LinearLaw(686.5, 2.54e5, 152.3, 3e-3, EQ_CURRENT)  # no inductance
    with raises(ModelError, "magnets[m].law", "flux linkage"):
        corner(lin, VoltageCoil(2.0, 48.0), state_feedback())
    table = ForceTable.packaged("empm_conveyor")
    no_flux = ForceTable(table.current, table.gap, lift=table.lift)
    with raises(ModelError, "magnets[m].law", "flux linkage"):
        corner(no_flux, VoltageCoil(2.0, 48.0), state_feedback())
    corner(table, VoltageCoil(2.0, 48.0), state_feedback())  # with its flux it builds


def test_pd_under_a_voltage_coil_needs_a_current_loop_gain():
    with raises(ModelError, "magnets[m].coil.current_loop_gain", "missing"):
        corner(EmPmLaw(), VoltageCoil(2.0, 48.0), pd())
    corner(EmPmLaw(), VoltageCoil(2.0, 48.0, current_loop_gain=40.0), pd())


def test_state_feedback_on_a_current_driver_is_a_model_error():
    with raises(ModelError, "magnets[m].controller", "voltage coil"):
        corner(EmPmLaw(), CurrentDriver(), state_feedback())


def test_sample_period_longer_than_the_run_is_refused_by_name():
    model = corner(EmPmLaw(), CurrentDriver(), pd(Sampling(0.2)))
    with raises(InvalidParameterError, "sample_period", "0.2", "t_end = 0.1"):
        maglev.simulate(model, t_end=0.1)
    # T = t_end is accepted: sampled at 0 and at the end (the corner, unheld for 0.2 s,
    # drifts onto its rail meanwhile; that is an event, not an error)
    with pytest.warns(maglev.warnings.IncompleteRunWarning, match="collision"):
        r = maglev.simulate(model, t_end=0.2, dt=1e-3)
    assert r.t[0] == 0.0 and r.t.size > 1
    assert r.status.kind == "collision" and r.status.time < 0.2


def test_sampled_states_are_declared_and_held_between_samples():
    """A sampled PD declares its held command (and with a delay the pending one) as
    states of kind "held"; between samples the command is constant."""
    model = corner(EmPmLaw(), CurrentDriver(), pd(Sampling(5e-3, delay=True)))
    names = list(model.state_names)
    kinds = dict(zip(names, model.state_kinds, strict=True))
    assert kinds["m.held_command"] == "held" and kinds["m.pending_command"] == "held"
    assert list(model.sample_periods) == [5e-3]
    r = maglev.simulate(model, t_end=0.05, dt=1e-3)
    held = r.current_ref[:, 0]
    k = np.floor(r.t / 5e-3 + 1e-9).astype(int)  # the sample interval of each output
    for j in np.unique(k):
        np.testing.assert_array_equal(held[k == j], held[k == j][0])
    assert len(np.unique(held)) > 3


def test_linear_law_with_u_core_guidance_follows_seed_000_eqs_3_4():
    """Lift F·[1 − (2y/(πw)) atan(y/c)] and guidance −F·(2c/(πw)) atan(y/c) on the linear
    lift F (seed 000 Eqs 3–4 in their consistent form), from the core."""
    import math

    law = LinearLaw(1.6e4, 3.15e6, 1270.0, 0.01, 24.9, inductance=0.6, pole_width=0.028)
    i, c, y = 26.0, 0.0095, 2.0e-3
    f = 1.6e4 - 3.15e6 * (c - 0.01) + 1270.0 * (i - 24.9)
    k = 2.0 / (math.pi * 0.028)
    e = law.evaluate(i, c, y)
    assert float(e.lift) == pytest.approx(f * (1.0 - k * y * math.atan(y / c)), rel=1e-12)
    assert float(e.guidance) == pytest.approx(-f * k * c * math.atan(y / c), rel=1e-12)
    assert float(law.evaluate(i, c, 0.0).guidance) == 0.0
    assert float(law.evaluate(24.9, 0.01, 0.0).guidance_d_lateral) == pytest.approx(-1.6e4 * k)
    with pytest.raises(maglev.InvalidParameterError, match=r"lateral_stiffness = 1000\.0"):
        LinearLaw(1.6e4, 3.15e6, 1270.0, 0.01, 24.9, lateral_stiffness=1e3, pole_width=0.028)
    with pytest.raises(maglev.InvalidParameterError, match=r"pole_width = -0\.028"):
        LinearLaw(1.6e4, 3.15e6, 1270.0, 0.01, 24.9, pole_width=-0.028)
