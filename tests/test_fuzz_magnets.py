"""Fuzz regression tests of the magnet inputs: force tables (arrays, CSV, NPZ, packaged),
force laws, coils, controllers, sampling, the conveyor lift-off switches, maglev.digital and
the CLI's magnet options.

Every case here passed when it was written: a bad input raises InvalidParameterError
(a maglev.MaglevError, also a ValueError), TypeError or ValueError naming the parameter, and
a run that leaves its force table says so with ``table_range`` events. Hypothesis runs
derandomized with few examples, so the file stays fast (< 30 s) and reproducible.

Units SI: A, m, N, Wb, Ω, V, H, s.
"""

from __future__ import annotations

import re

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
    MaglevError,
    ModelError,
    PdController,
    Sampling,
    StateFeedbackController,
    VoltageCoil,
    cli,
    digital,
)
from maglev.control import Reference
from maglev.scenarios.conveyor import ConveyorDesign
from run_checks import run_and_check

FUZZ = settings(max_examples=25, deadline=None, derandomize=True, database=None)

CURRENT = np.linspace(-2.0, 2.0, 5)
GAP = np.linspace(1e-3, 6e-3, 6)
LATERAL = np.array([0.0, 2e-3, 4e-3])

#: A short lift-off: control on at 50 ms, up by 150 ms, down from 400 ms, off at 500 ms.
SHORT = {"t_up": (0.05, 0.15), "t_down": (0.4, 0.5), "t_end": 0.6}

NON_FINITE = [float("nan"), float("inf"), float("-inf")]
NOT_NUMBERS = ["1", None, True, [1.0], 1 + 0j]


def lift_grid(current=CURRENT, gap=GAP) -> np.ndarray:
    i, c = np.meshgrid(current, gap, indexing="ij")
    return 2.4639e-4 * (i + 9.1) ** 2 / (c + 2.4e-3) ** 2


def raises(exc, *fragments):
    """pytest.raises matching every fragment literally, in order."""
    return pytest.raises(exc, match=".*".join(re.escape(f) for f in fragments))


def kinds(result) -> set[str]:
    return {e.kind for e in result.events}


# --------------------------------------------------------------------------------------------
# ForceTable knots and grids
# --------------------------------------------------------------------------------------------
@FUZZ
@given(
    axis=st.sampled_from(["current", "gap"]),
    where=st.integers(0, 4),
    bad=st.sampled_from(NON_FINITE),
)
def test_a_non_finite_knot_is_named_with_its_index(axis, where, bad):
    knots = {"current": CURRENT.copy(), "gap": GAP.copy()}
    knots[axis][where] = bad
    with raises(InvalidParameterError, f"ForceTable.{axis}[{where}]", "must be finite"):
        ForceTable(knots["current"], knots["gap"], lift=lift_grid())


@FUZZ
@given(axis=st.sampled_from(["current", "gap"]), where=st.integers(1, 4))
def test_duplicate_and_decreasing_knots_are_named_with_their_index(axis, where):
    for kind, fix in (("a duplicate knot", lambda k: k[where - 1]), ("not increasing", None)):
        knots = {"current": CURRENT.copy(), "gap": GAP.copy()}
        k = knots[axis]
        k[where] = k[where - 1] if fix else k[where - 1] - 1e-4
        with raises(InvalidParameterError, f"ForceTable.{axis}[{where}]", kind):
            ForceTable(knots["current"], knots["gap"], lift=lift_grid())


BAD_AXES = [[], [1.0], 1.0, [[0.0, 1.0]], None, np.zeros((2, 2))]


@pytest.mark.parametrize(
    ("axis", "knots"),
    [
        (axis, knots)
        for axis in ("current", "gap", "lateral")
        for knots in BAD_AXES
        if not (axis == "lateral" and knots is None)  # None: a table without a lateral axis
    ],
    ids=repr,
)
def test_empty_one_knot_and_non_1d_axes_are_refused_by_name(axis, knots):
    arrays = {"current": CURRENT, "gap": GAP, "lateral": LATERAL}
    arrays[axis] = knots
    with raises(InvalidParameterError, f"ForceTable.{axis}", "at least 2 knots"):
        ForceTable(**arrays, lift=np.ones((5, 6, 3)))


@FUZZ
@given(
    name=st.sampled_from(["lift", "flux_linkage"]),
    i=st.integers(0, 4),
    c=st.integers(0, 5),
    bad=st.sampled_from(NON_FINITE),
)
def test_a_non_finite_grid_value_is_named_with_its_index(name, i, c, bad):
    grids = {"lift": lift_grid(), "flux_linkage": lift_grid() * 1e-3}
    grids[name][i, c] = bad
    with raises(InvalidParameterError, f"ForceTable.{name}[{i}, {c}]", "must be finite"):
        ForceTable(CURRENT, GAP, **grids)


@pytest.mark.parametrize(
    ("lift", "shape"),
    [
        (lift_grid().T, "(6, 5)"),
        (lift_grid()[:, :5], "(5, 5)"),
        (lift_grid()[..., None], "(5, 6, 1)"),
        (lift_grid().ravel(), "(30,)"),
        ([], "(0,)"),
    ],
)
def test_a_grid_of_the_wrong_shape_names_both_shapes(lift, shape):
    with raises(InvalidParameterError, "ForceTable.lift", shape, "(5, 6)"):
        ForceTable(CURRENT, GAP, lift=lift)


@pytest.mark.parametrize("lift", ["abc", {"a": 1}, [[object()] * 6] * 5], ids=repr)
def test_non_numeric_grids_are_refused_by_name(lift):
    with raises(InvalidParameterError, "ForceTable.lift", "real numbers"):
        ForceTable(CURRENT, GAP, lift=lift)


def test_missing_lift_guidance_without_lateral_and_a_bad_provenance_are_named():
    with raises(InvalidParameterError, "ForceTable.lift", "missing"):
        ForceTable(CURRENT, GAP)
    with raises(InvalidParameterError, "ForceTable.guidance", "lateral axis"):
        ForceTable(CURRENT, GAP, lift=lift_grid(), guidance=lift_grid())
    with pytest.raises(TypeError, match="ForceTable.provenance"):
        ForceTable(CURRENT, GAP, lift=lift_grid(), provenance=3)
    with raises(InvalidParameterError, "law.gap[0]", ">= 0"):
        ForceTable(CURRENT, GAP - 1e-2, lift=lift_grid())


def test_guidance_not_odd_at_zero_offset_is_refused_by_name():
    ones = np.ones((2, 2, 2))
    with raises(InvalidParameterError, "law.guidance[0]", "lateral offset 0"):
        ForceTable([0.0, 1.0], [1e-3, 2e-3], lateral=[0.0, 1e-3], lift=ones, guidance=ones)


@FUZZ
@given(
    lift=st.lists(
        st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False), min_size=4, max_size=4
    ),
    u=st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)),
)
def test_two_knot_axes_interpolate_bilinearly_inside_and_reproduce_the_knots(lift, u):
    """With 2 knots per axis the not-a-knot spline is the bilinear interpolant."""
    grid = np.array(lift).reshape(2, 2)
    table = ForceTable([0.0, 1.0], [1e-3, 2e-3], lift=grid)
    i, c = u[0], 1e-3 + u[1] * 1e-3
    want = (
        grid[0, 0] * (1 - u[0]) * (1 - u[1])
        + grid[1, 0] * u[0] * (1 - u[1])
        + grid[0, 1] * (1 - u[0]) * u[1]
        + grid[1, 1] * u[0] * u[1]
    )
    got = table.evaluate(i, c)
    assert float(got.lift) == pytest.approx(want, abs=1e-9 * (1.0 + np.abs(grid).max()))
    assert int(got.clamped) == 0
    knots = table.evaluate([0.0, 1.0, 0.0, 1.0], [1e-3, 1e-3, 2e-3, 2e-3])
    np.testing.assert_allclose(knots.lift, grid.T.ravel(), atol=1e-9 * (1 + np.abs(grid).max()))


def test_evaluation_outside_the_grid_is_clamped_and_flagged_per_axis():
    table = ForceTable.packaged("ems_u_magnet")
    (i0, i1), (c0, c1), (y0, y1) = table.current_range, table.gap_range, table.lateral_range
    e = table.evaluate(
        [i1 + 1.0, (i0 + i1) / 2, (i0 + i1) / 2, i0 - 1.0, (i0 + i1) / 2],
        [(c0 + c1) / 2, c1 + 1e-3, (c0 + c1) / 2, c0 - 1e-3, (c0 + c1) / 2],
        [0.0, 0.0, y1 + 1e-3, y0 - 1e-3, 0.0],
    )
    assert e.clamped.tolist() == [1, 2, 4, 7, 0]
    assert np.all(np.isfinite(e.lift))
    assert e.out_of_range.tolist() == [True, True, True, True, False]


@pytest.mark.parametrize(
    "law",
    [
        ForceTable.packaged("empm_conveyor"),
        EmPmLaw(),
        EmPmLaw(pole_width=0.02),
        LinearLaw(700.0, 4e5, 80.0, 3e-3, 0.0, inductance=0.05),
    ],
    ids=["table", "empm", "empm_pole_width", "linear"],
)
def test_law_evaluation_broadcasts_takes_numpy_scalars_and_names_bad_shapes(law):
    assert law.evaluate([], []).lift.shape == (0,)
    assert law.evaluate(np.zeros((0, 3)), 3e-3).lift.shape == (0, 3)
    assert law.evaluate(np.zeros((2, 1)), np.full(3, 3e-3)).lift.shape == (2, 3)
    f = law.force(np.int64(1), np.float64(3e-3), np.float32(0.0))
    assert isinstance(f, float) and np.isfinite(f)
    assert f == pytest.approx(law.force(1.0, 3e-3))
    with pytest.raises(ValueError, match="broadcast"):
        law.evaluate([1.0, 2.0, 3.0], [1e-3, 2e-3])
    with pytest.raises(ValueError):
        law.evaluate("a", 3e-3)
    with pytest.raises(TypeError):
        law.evaluate([object()], 3e-3)
    with pytest.raises(TypeError):
        law.gains([0.0, 1.0], 3e-3)


@pytest.mark.parametrize("force", [-10.0, float("nan")])
@pytest.mark.parametrize("name", ["empm", "table"])
def test_equilibrium_current_outside_the_law_is_a_value_error(name, force):
    law = EmPmLaw() if name == "empm" else ForceTable.packaged("empm_conveyor")
    with pytest.raises(ValueError, match="no current of|force = nan: must be finite"):
        law.equilibrium_current(force, 3e-3)
    table = ForceTable.packaged("empm_conveyor")
    for bad in (1e12, 0.0):
        with pytest.raises(ValueError, match="outside the law's range"):
            table.equilibrium_current(bad, 3e-3)
    with pytest.raises(ValueError, match="c_pm"):
        EmPmLaw().equilibrium_current(686.0, -3e-3)


# --------------------------------------------------------------------------------------------
# force-table files
# --------------------------------------------------------------------------------------------
def write(path, text):
    path.write_text(text)
    return path


GOOD_2X2 = "current,gap,lift\n0,1e-3,1\n1,1e-3,2\n0,2e-3,3\n1,2e-3,4\n"


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("", ("no header row",)),
        ("# only provenance\n", ("no header row",)),
        ("current,gap,lift\n", ("ForceTable.current", "at least 2 knots")),
        ("current,gap,lift\n0,1e-3,1\n", ("ForceTable.current", "at least 2 knots")),
        ("current,lift\n0,1\n1,2\n", ("missing column 'gap'",)),
        ("current,gap,lift,foo\n0,1e-3,1,2\n", ("unknown columns ['foo']",)),
        ("current,gap,lift\n0,1e-3\n", ("line 2", "2 values for 3 columns")),
        ("current,gap,lift\n0,1e-3,abc\n", ("line 2", "column 'lift'", "not a number")),
        ("current,gap,lift\n0,1e-3,nan\n", ("line 2", "column 'lift'", "must be finite")),
        ("current,gap,lift\n0,1e-3,1e400\n", ("line 2", "column 'lift'", "must be finite")),
        ("current,gap,lift\n0,1e-3,1\n1,1e-3,1\n0,2e-3,1\n", ("not complete", "1 of 4")),
        (GOOD_2X2 + "0,1e-3,5\n", ("line 6", "duplicate grid point", "first on line 2")),
        ("current,gap,lift\n1,1e-3,1\n0,1e-3,1\n1,2e-3,1\n0,2e-3,inf\n", ("line 5",)),
    ],
)
def test_bad_csv_tables_name_the_file_and_line(tmp_path, text, fragments):
    path = write(tmp_path / "t.csv", text)
    with raises(InvalidParameterError, *fragments):
        ForceTable.from_csv(path)
    with raises(InvalidParameterError, *fragments):
        ForceTable.load(str(path))


def test_csv_rows_in_any_order_and_provenance_lines(tmp_path):
    path = write(tmp_path / "t.csv", "# measured\n# twice\n" + GOOD_2X2)
    t = ForceTable.load(path)
    assert t.shape == (2, 2) and t.provenance == "measured\ntwice"
    np.testing.assert_array_equal(t.lift, [[1.0, 3.0], [2.0, 4.0]])


def test_bad_npz_tables_are_named(tmp_path):
    t = ForceTable.packaged("empm_conveyor")
    p = tmp_path / "a.npz"
    np.savez(p, current=t.current, gap=t.gap)
    with raises(InvalidParameterError, "a.npz", "missing arrays ['lift']"):
        ForceTable.from_npz(p)
    np.savez(p, current=t.current, gap=t.gap, lift=t.lift.ravel())
    with raises(InvalidParameterError, "ForceTable.lift", "(1271,)", "(41, 31)"):
        ForceTable.load(p)
    np.savez(p, current=t.current[::-1], gap=t.gap, lift=t.lift)
    with raises(InvalidParameterError, "ForceTable.current[1]", "not increasing"):
        ForceTable.load(p)


@pytest.mark.parametrize(
    ("source", "fragment"),
    [
        ("nope", "not a packaged table"),
        ("EMPM_CONVEYOR", "not a packaged table"),
        ("", "not a packaged table"),
        ("/etc/hostname", "not a packaged table"),
        ("/nonexistent/none.csv", "no such file"),
        ("/nonexistent/none.npz", "no such file"),
    ],
)
def test_load_names_a_bad_source(source, fragment):
    with raises(InvalidParameterError, "force_table = ", fragment):
        ForceTable.load(source)


def test_load_of_a_directory_named_like_a_table_is_no_such_file(tmp_path):
    (tmp_path / "d.npz").mkdir()
    with raises(InvalidParameterError, "no such file"):
        ForceTable.load(tmp_path / "d.npz")


@pytest.mark.parametrize("name", ["x", "", ["x"], "ems_u_magnet.npz"], ids=repr)
def test_packaged_names_the_allowed_tables(name):
    with raises(InvalidParameterError, "force_table", "ems_u_magnet, empm_conveyor"):
        ForceTable.packaged(name)


# --------------------------------------------------------------------------------------------
# laws, coils, sampling: constructor checks
# --------------------------------------------------------------------------------------------
PART_FIELDS = [
    (CurrentDriver, {}, "cutoff", "driver_cutoff", "positive"),
    (CurrentDriver, {}, "current_limit", "current_limit", "positive"),
    (VoltageCoil, {"resistance": 2.0, "supply_voltage": 48.0}, "resistance", None, "positive"),
    (VoltageCoil, {"resistance": 2.0, "supply_voltage": 48.0}, "supply_voltage", None, "positive"),
    (VoltageCoil, {"resistance": 2.0, "supply_voltage": 48.0}, "current_limit", None, "positive"),
    (
        VoltageCoil,
        {"resistance": 2.0, "supply_voltage": 48.0},
        "current_loop_gain",
        None,
        "positive",
    ),
    (EmPmLaw, {}, "k", None, "positive"),
    (EmPmLaw, {}, "i_pm", None, "finite"),
    (EmPmLaw, {}, "c_pm", None, "non_negative"),
    (EmPmLaw, {}, "pole_width", None, "positive"),
    (EmPmLaw, {}, "leakage_inductance", None, "non_negative"),
    *[
        (
            LinearLaw,
            {"f0": 700.0, "k_c": 4e5, "k_i": 80.0, "c0": 3e-3, "i0": 0.0},
            f,
            None,
            "finite",
        )
        for f in ("f0", "k_c", "k_i", "c0", "i0")
    ],
    *[
        (
            LinearLaw,
            {"f0": 700.0, "k_c": 4e5, "k_i": 80.0, "c0": 3e-3, "i0": 0.0},
            f,
            None,
            "non_negative",
        )
        for f in ("inductance", "lateral_stiffness")
    ],
    (Sampling, {"period": 1e-3}, "period", "sample_period", "positive"),
    (Sampling, {"period": 1e-3}, "noise_std", None, "non_negative"),
    (Sampling, {"period": 1e-3}, "quantum", None, "non_negative"),
]


def bad_values(kind: str):
    values = [*NON_FINITE, *NOT_NUMBERS]
    if kind in ("positive", "non_negative"):
        values += [-1.0, -1e-300, -1e308]
    if kind == "positive":
        values += [0.0, -0.0]
    return values


@FUZZ
@given(data=st.data())
def test_part_constructors_refuse_bad_values_by_name(data):
    cls, base, field, shown, kind = data.draw(st.sampled_from(PART_FIELDS))
    value = data.draw(st.sampled_from(bad_values(kind)))
    with raises(InvalidParameterError, f"{shown or field} = "):
        cls(**{**base, field: value})


@FUZZ
@given(
    data=st.data(),
    value=st.one_of(
        st.floats(1e-300, 1e300),
        st.floats(1e-300, 1e300).map(np.float64),
        st.integers(1, 10**6).map(np.int64),
    ),
)
def test_part_constructors_accept_numpy_scalars_or_refuse_them_by_range(data, value):
    """Any magnitude: accepted as given within the field's physical range, else refused by
    name with that range (``<= …`` or ``within ±…``)."""
    cls, base, field, shown, _ = data.draw(st.sampled_from(PART_FIELDS))
    try:
        part = cls(**{**base, field: value})
    except InvalidParameterError as exc:
        assert f"{shown or field} = " in str(exc), str(exc)
        assert "<=" in str(exc) or "within ±" in str(exc), str(exc)
        assert value > 1.0  # only a value above the range is refused
    else:
        assert getattr(part, field) == value


@pytest.mark.parametrize("delay", [1, 0, 1.0, "yes", None, np.int64(1)], ids=repr)
def test_sampling_delay_must_be_a_bool(delay):
    with pytest.raises(TypeError, match="delay"):
        Sampling(1e-3, delay=delay)
    assert Sampling(1e-3, delay=np.bool_(True)).spec()["delay"] is True


@pytest.mark.parametrize("seed", [1.0, "1", True, np.float64(2.0)], ids=repr)
def test_sampling_seed_must_be_an_integer(seed):
    with pytest.raises(TypeError, match="seed"):
        Sampling(1e-3, seed=seed)


@pytest.mark.parametrize("seed", [-1, 2**64, -(2**70)])
def test_sampling_seed_must_fit_64_bits(seed):
    with raises(InvalidParameterError, "seed", "2**64"):
        Sampling(1e-3, seed=seed)
    assert Sampling(1e-3, seed=np.uint64(2**64 - 1)).spec()["seed"] == 2**64 - 1


# --------------------------------------------------------------------------------------------
# models with magnets: what the core refuses by name
# --------------------------------------------------------------------------------------------
REF = Reference((0.0,), (3e-3,))
EQ_CURRENT = -0.0865


def corner(law, driver, controller, **magnet) -> maglev.Model:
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
            "m",
            "corner",
            "rail",
            (0.0, 0.0, 0.0),
            law,
            driver=driver,
            controller=controller,
            **magnet,
        ),
    )
    return b.build()


def pd(**kwargs) -> PdController:
    args = {"k_p": 6003.0, "k_d": 84.4, "i_bias": EQ_CURRENT, "reference": REF}
    return PdController(**{**args, **kwargs})


def state_feedback(**kwargs) -> StateFeedbackController:
    args = {
        "k_gap": -9.757e4,
        "k_gap_rate": -1.4e3,
        "k_current": 27.9,
        "u_bias": 2.0 * EQ_CURRENT,
        "i_bias": EQ_CURRENT,
        "reference": REF,
    }
    return StateFeedbackController(**{**args, **kwargs})


@pytest.mark.parametrize("off_time", [-1.0, 0.0])
def test_off_time_not_after_on_time_is_named(off_time):
    with raises(InvalidParameterError, "magnets[m].controller.off_time", "> on_time"):
        corner(EmPmLaw(), CurrentDriver(), pd(off_time=off_time))
    with raises(InvalidParameterError, "magnets[m].controller.off_time", "> on_time"):
        corner(
            EmPmLaw(leakage_inductance=0.01),
            VoltageCoil(2.0, 48.0),
            state_feedback(off_time=off_time),
        )


def test_bad_magnet_geometry_is_named():
    with raises(InvalidParameterError, "magnets[m].n_segments", ">= 1"):
        corner(EmPmLaw(), CurrentDriver(), pd(), n_segments=0)
    with raises(InvalidParameterError, "magnets[m].length", ">= 0"):
        corner(EmPmLaw(), CurrentDriver(), pd(), length=-0.1)
    with raises(InvalidParameterError, "magnets[m].axis", "non-zero"):
        corner(EmPmLaw(), CurrentDriver(), pd(), axis=(0.0, 0.0, 0.0))


def test_bad_references_are_refused():
    with raises(InvalidParameterError, "finite"):
        corner(EmPmLaw(), CurrentDriver(), pd(reference=Reference((0.0,), (float("nan"),))))
    with raises(InvalidParameterError, "strictly increasing"):
        corner(EmPmLaw(), CurrentDriver(), pd(reference=Reference((0.0, 0.0), (3e-3, 4e-3))))
    with raises(InvalidParameterError, "must not be empty"):
        corner(EmPmLaw(), CurrentDriver(), pd(reference=Reference((), ())))


def test_coil_and_controller_that_do_not_fit_are_model_errors():
    with raises(ModelError, "magnets[m].coil.current_loop_gain", "missing"):
        corner(EmPmLaw(), VoltageCoil(2.0, 48.0), pd())
    with raises(ModelError, "magnets[m].controller", "voltage coil"):
        corner(EmPmLaw(), CurrentDriver(), state_feedback())
    with raises(ModelError, "magnets[m].law", "flux linkage"):
        corner(
            LinearLaw(686.5, 2.54e5, 152.3, 3e-3, EQ_CURRENT),
            VoltageCoil(2.0, 48.0),
            state_feedback(),
        )


@FUZZ
@given(
    gain=st.sampled_from(["k_p", "k_d", "i_bias", "on_time"]),
    sign=st.sampled_from([1.0, -1.0]),
)
def test_huge_finite_pd_settings_end_in_an_event_not_garbage(gain, sign):
    """The largest accepted gains or bias (1e12, 1e5 A) saturate the command; the corner
    runs onto its rail (or off it) and the run says so with a terminal event, or stays
    finite. Beyond the physical range (1e300) they are refused by name."""
    largest = {"k_p": 1e12, "k_d": 1e12, "i_bias": 1e5, "on_time": 1e9}[gain]
    with raises(InvalidParameterError, f"{gain} = "):
        pd(**{gain: sign * 1e300})
    model = corner(EmPmLaw(), CurrentDriver(), pd(**{gain: sign * largest}))
    try:
        r = run_and_check(maglev.simulate, model, t_end=0.2)
    except InvalidParameterError as exc:  # too stiff for the fixed step: refused by name
        assert "dt = " in str(exc)
        return
    assert np.all(np.isfinite(r.gap)) or kinds(r) & {"collision", "unstable"}
    if not kinds(r) & {"collision", "unstable"}:
        assert r.t[-1] == pytest.approx(0.2)


@pytest.mark.parametrize("current", [1e308, -1e308])
def test_a_huge_initial_current_is_refused_by_name(current):
    # Outside the physical range (|i| <= 1e5 A): refused before the run (it used to run and
    # end "unstable").
    with raises(InvalidParameterError, "magnets[m].initial_current", "within ±100000 A"):
        corner(EmPmLaw(), CurrentDriver(), pd(), initial_current=current)


# --------------------------------------------------------------------------------------------
# sampling in the time loop
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("period", [0.2000001, 1.0, 1e300])
def test_a_sample_period_longer_than_the_run_is_named(period):
    model = corner(EmPmLaw(), CurrentDriver(), pd(sampling=Sampling(period)))
    with raises(InvalidParameterError, "sample_period", "<= t_end = 0.2"):
        run_and_check(maglev.simulate, model, t_end=0.2)


@pytest.mark.parametrize("period", [1e-4, 3.3e-4, 1e-3, 7e-3])
@pytest.mark.parametrize("delay", [False, True])
@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_sampled_corner_runs_finish_and_hold_the_gap(period, delay, method):
    model = corner(EmPmLaw(), CurrentDriver(), pd(sampling=Sampling(period, delay=delay)))
    r = run_and_check(maglev.simulate, model, t_end=0.1, method=method)
    assert r.t[-1] == pytest.approx(0.1)
    assert np.all(np.isfinite(r.gap))
    if period <= 1e-3:
        assert abs(r.gap[-1, 0] - 3e-3) < 1e-4


def test_a_nanosecond_sample_period_over_a_short_run_finishes():
    """T = 1 ns over 5 µs is 5000 samples: bounded work. (Over a normal run length a tiny
    period is not bounded in practice: see the fuzz report.)"""
    r = run_and_check(
        maglev.scenarios.conveyor_liftoff,
        sample_period=1e-9,
        t_up=(1e-6, 2e-6),
        t_down=(3e-6, 4e-6),
        t_end=5e-6,
        dt=1e-6,
        output_rate=1e6,
    )
    assert r.n_steps == 5000
    assert np.all(np.isfinite(r.gap))


# --------------------------------------------------------------------------------------------
# the conveyor lift-off switches
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("force_law", ["empm", "linear", "table"])
@pytest.mark.parametrize(
    ("coil", "voltage_control"),
    [("current", "state_feedback"), ("voltage", "state_feedback"), ("voltage", "pd")],
)
def test_every_switch_combination_lifts_off_and_lands(force_law, coil, voltage_control):
    r = run_and_check(
        maglev.scenarios.conveyor_liftoff,
        force_law=force_law,
        coil=coil,
        voltage_control=voltage_control,
        **SHORT,
    )
    assert {"liftoff", "touchdown"} <= kinds(r)
    assert "table_range" not in kinds(r)
    hold = (r.t > 0.3) & (r.t < 0.4)
    np.testing.assert_allclose(r.gap[hold], 3e-3, atol=5e-6)


@pytest.mark.parametrize("name", ["force_law", "coil", "voltage_control"])
@pytest.mark.parametrize("value", ["EMPM", "", None, 1, "state-feedback"], ids=repr)
def test_bad_switch_values_are_named(name, value):
    with raises(InvalidParameterError, f"{name} = {value!r}", "must be one of"):
        run_and_check(
            maglev.scenarios.conveyor_liftoff, **{"coil": "voltage", name: value}, **SHORT
        )


def test_unknown_scenario_parameters_are_named():
    with raises(InvalidParameterError, "unknown conveyor_liftoff parameter", "supply_volts"):
        run_and_check(maglev.scenarios.conveyor_liftoff, supply_volts=48.0, **SHORT)


SCENARIO_NUMBERS = [
    ("sample_period", "sample_period", "positive", {}),
    # the scenario's own names (no longer the Sampling fields noise_std, quantum)
    ("sensor_noise", "sensor_noise", "non_negative", {"sample_period": 1e-3}),
    ("gap_quantum", "gap_quantum", "non_negative", {"sample_period": 1e-3}),
    ("supply_voltage", "supply_voltage", "positive", {"coil": "voltage"}),
    ("coil_resistance", "coil_resistance", "positive", {"coil": "voltage"}),
    ("current_limit", "current_limit", "positive", {}),
    ("driver_cutoff", "driver_cutoff", "positive", {}),
    ("mass", "mass", "positive", {}),
]


@FUZZ
@given(data=st.data())
def test_bad_scenario_numbers_are_named(data):
    name, shown, kind, extra = data.draw(st.sampled_from(SCENARIO_NUMBERS))
    value = data.draw(st.sampled_from([v for v in bad_values(kind) if v is not None]))
    with raises(InvalidParameterError, f"{shown} = "):
        run_and_check(maglev.scenarios.conveyor_liftoff, **{**extra, name: value}, **SHORT)


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"t_end": float("nan")}, "t_end = nan"),
        ({"t_end": float("inf")}, "t_end = inf"),
        ({"t_end": -1.0}, "t_end = -1 s: must be >= the end of the landing ramp"),
        ({"dt": 0.0}, "dt = 0.0"),
        ({"dt": float("nan")}, "dt = nan"),
        ({"dt": -1e-3}, "dt = -0.001"),
        ({"dt": 1e-12}, "dt = 1e-12: must be >= t_end / max_steps = 6e-08 s"),
        ({"method": "euler"}, "method = 'euler'"),
        ({"output_rate": 0.0}, "output_rate = 0.0"),
        ({"output_rate": 1e12}, "output_rate = 1000000000000.0 Hz"),
        ({"t_up": (0.2, 0.1)}, "t_up = (0.2, 0.1) s: the lift-off ramp must"),
        ({"t_up": (float("nan"), 0.1)}, "must be finite"),
        ({"sample_period": 0.7}, "sample_period = 0.7"),
        ({"sample_period": "1e-3"}, "sample_period = '1e-3'"),
        ({"sample_period": True}, "sample_period = True"),
        ({"sample_period": 1e-3, "noise_seed": -1}, "seed = -1"),
        ({"sample_period": 1e-3, "noise_seed": 2**64}, "seed = 18446744073709551616"),
        ({"gap_nominal": 5e-3}, "gaps: must satisfy"),
        ({"gap_nominal": float("nan")}, "gap_nominal = nan"),
        (
            {"coil": "voltage", "voltage_control": "pd", "driver_cutoff": 1.0},
            "voltage_control = 'pd'",
        ),
    ],
    ids=repr,
)
def test_bad_run_settings_are_named(kwargs, fragment):
    with raises(InvalidParameterError, fragment):
        run_and_check(maglev.scenarios.conveyor_liftoff, **{**SHORT, **kwargs})


@pytest.mark.parametrize("delay", [1, "yes"])
def test_scenario_sample_delay_must_be_a_bool(delay):
    with pytest.raises(TypeError, match="delay"):
        run_and_check(
            maglev.scenarios.conveyor_liftoff, sample_period=1e-3, sample_delay=delay, **SHORT
        )
    with pytest.raises(TypeError, match="seed"):
        run_and_check(
            maglev.scenarios.conveyor_liftoff, sample_period=1e-3, noise_seed=1.0, **SHORT
        )


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        ({"sample_period": 1e-3}, {"liftoff", "touchdown"}),
        ({"sample_period": np.float64(1e-3), "sample_delay": True}, {"liftoff", "touchdown"}),
        (
            {"sample_period": 2e-4, "sensor_noise": 1e-6, "noise_seed": np.int64(5)},
            {"liftoff", "touchdown"},
        ),
        ({"sample_period": 1e-3, "coil": "voltage"}, {"liftoff", "touchdown"}),
        (
            {
                "sample_period": 1e-3,
                "coil": "voltage",
                "voltage_control": "pd",
                "sample_delay": True,
            },
            {"liftoff", "touchdown"},
        ),
        (
            {"sample_period": 2e-4, "force_law": "table", "sample_delay": True},
            {"liftoff", "touchdown"},
        ),
        ({"sample_period": 0.05}, {"collision"}),
        ({"sample_period": 0.3}, {"collision"}),
        ({"sample_period": 5e-3, "sample_delay": True}, {"rail_contact"}),
        ({"sample_period": 1e-3, "sensor_noise": 1e-2}, {"rail_contact"}),
        ({"mass": 1e-3}, {"unstable"}),
        ({"coil": "voltage", "supply_voltage": 1e6}, {"liftoff", "touchdown"}),
        ({"current_limit": 1e5}, {"liftoff", "touchdown"}),
    ],
    ids=repr,
)
def test_sampled_and_extreme_runs_report_what_happened(kwargs, expected):
    r = run_and_check(maglev.scenarios.conveyor_liftoff, **{**SHORT, **kwargs})
    assert expected <= kinds(r)
    if kinds(r) & {"collision", "unstable"}:
        assert r.t[-1] < SHORT["t_end"]
    else:
        assert r.t[-1] == pytest.approx(SHORT["t_end"])
        assert np.all(np.isfinite(r.gap))


# --------------------------------------------------------------------------------------------
# tables the run leaves, tables that cannot carry the conveyor
# --------------------------------------------------------------------------------------------
EMPM = ForceTable.packaged("empm_conveyor")


def sub_table(current=slice(None), gap=slice(None), flux=True) -> ForceTable:
    return ForceTable(
        EMPM.current[current],
        EMPM.gap[gap],
        lift=EMPM.lift[current][:, gap],
        flux_linkage=EMPM.flux_linkage[current][:, gap] if flux else None,
        provenance="a slice of empm_conveyor",
    )


def test_a_table_ending_below_the_landing_gap_reports_table_range_on_the_gap():
    r = run_and_check(
        maglev.scenarios.conveyor_liftoff,
        force_law="table",
        force_table=sub_table(gap=EMPM.gap <= 4e-3),
        **SHORT,
    )
    ranges = [e for e in r.events if e.kind == "table_range"]
    assert {"liftoff", "touchdown"} <= kinds(r)
    assert {e.element for e in ranges} >= {"front_left.gap", "rear_right.gap"}
    assert ranges[0].time == 0.0


def test_a_table_too_narrow_in_current_reports_table_range_on_the_current():
    r = run_and_check(
        maglev.scenarios.conveyor_liftoff,
        force_law="table",
        force_table=sub_table(current=np.abs(EMPM.current) <= 1.0),
        **SHORT,
    )
    elements = {e.element for e in r.events if e.kind == "table_range"}
    assert "front_left.current" in elements


@pytest.mark.parametrize("coil", ["current", "voltage"])
def test_a_two_by_two_table_runs_and_reports_what_happened(coil):
    r = run_and_check(
        maglev.scenarios.conveyor_liftoff,
        force_law="table",
        force_table=sub_table([0, -1], [0, -1]),
        coil=coil,
        **SHORT,
    )
    assert kinds(r) & {"table_range", "unstable", "rail_contact"}


@pytest.mark.parametrize(
    "table",
    [
        sub_table(gap=EMPM.gap >= 3.5e-3),
        sub_table(current=EMPM.current >= 0.0),
        ForceTable(EMPM.current, EMPM.gap, lift=np.zeros_like(EMPM.lift)),
        ForceTable(EMPM.current, EMPM.gap, lift=-EMPM.lift),
        ForceTable(EMPM.current, EMPM.gap, lift=np.full_like(EMPM.lift, 500.0)),
        "ems_u_magnet",
    ],
    ids=["gap_from_3.5mm", "current_from_0", "zero", "negative", "constant", "ems_u_magnet"],
)
def test_a_table_that_cannot_carry_the_corner_at_the_nominal_gap_says_so(table):
    with raises(ValueError, "no current of ForceTable gives", "gap = 0.003 m", "outside"):
        run_and_check(
            maglev.scenarios.conveyor_liftoff, force_law="table", force_table=table, **SHORT
        )


def test_a_voltage_coil_needs_a_table_with_a_usable_flux_linkage():
    with raises(InvalidParameterError, "coil = 'voltage'", "no flux linkage"):
        run_and_check(
            maglev.scenarios.conveyor_liftoff,
            force_law="table",
            force_table=sub_table(flux=False),
            coil="voltage",
            **SHORT,
        )
    # A flux linkage that does not rise with current (zero or negative incremental
    # inductance) is refused when the table is built.
    for flux in (np.zeros_like(EMPM.lift), -EMPM.flux_linkage):
        with raises(InvalidParameterError, "flux_linkage", "incremental inductance"):
            ForceTable(EMPM.current, EMPM.gap, lift=EMPM.lift, flux_linkage=flux)


@pytest.mark.parametrize("source", ["nope", "nope.csv", "/nonexistent/x.npz", "EMPM_CONVEYOR"])
def test_scenario_names_a_bad_force_table_source(source):
    with raises(InvalidParameterError, f"force_table = {source!r}"):
        run_and_check(
            maglev.scenarios.conveyor_liftoff, force_law="table", force_table=source, **SHORT
        )


def test_scenario_reads_a_csv_table(tmp_path):
    path = tmp_path / "t.csv"
    sub_table([0, 10, 20, 30, 40], slice(None, None, 5)).to_csv(path)
    r = run_and_check(
        maglev.scenarios.conveyor_liftoff, force_law="table", force_table=str(path), **SHORT
    )
    assert {"liftoff", "touchdown"} <= kinds(r)


# --------------------------------------------------------------------------------------------
# maglev.digital
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("period", "fragment"),
    [
        (0.0, "period = 0.0"),
        (-1e-3, "period = -0.001"),
        (float("nan"), "period = nan"),
        (float("inf"), "period = inf"),
        ("1e-3", "period = '1e-3'"),
        (None, "period: missing"),
    ],
    ids=repr,
)
def test_digital_names_a_bad_period(period, fragment):
    with raises(InvalidParameterError, fragment):
        digital.sampled_loop(ConveyorDesign(), period=period)


def test_digital_refuses_bad_loops_delays_and_noise():
    with pytest.raises(TypeError, match="delay"):
        digital.sampled_loop(ConveyorDesign(), period=1e-3, delay=1)
    with raises(InvalidParameterError, "expected a CornerLoop or a ConveyorDesign"):
        digital.critical_period("x")
    with raises(InvalidParameterError, "noise_std = -1.0"):
        digital.conveyor_gap_std(ConveyorDesign(sample_period=1e-3), -1.0)
    with raises(InvalidParameterError, "unstable"):
        digital.conveyor_gap_std(ConveyorDesign(sample_period=0.05), 1e-6)
    with raises(InvalidParameterError, "a and b must be finite"):
        digital.zoh(np.array([[np.nan]]), np.array([[1.0]]), 1e-3)
    with raises(InvalidParameterError, "must be square"):
        digital.zoh(np.eye(2), np.ones((3, 1)), 1e-3)


@pytest.mark.parametrize("period", [np.float64(1e-3), 1e-3, np.int64(1) * 1e-3])
def test_digital_takes_numpy_periods_and_matches_the_critical_period(period):
    loop = digital.sampled_loop(ConveyorDesign(), period=period)
    assert loop.spectral_radius < 1.0
    t_star = digital.critical_period(ConveyorDesign())
    assert digital.sampled_loop(ConveyorDesign(), period=0.99 * t_star).spectral_radius < 1.0
    assert digital.sampled_loop(ConveyorDesign(), period=1.01 * t_star).spectral_radius > 1.0


# --------------------------------------------------------------------------------------------
# the CLI
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["liftoff", "--sample-period", "0"], "--sample-period: must be finite and > 0"),
        (["liftoff", "--sample-period", "-1"], "--sample-period: must be finite and > 0"),
        (["liftoff", "--sample-period", "nan"], "--sample-period: must be finite and > 0"),
        (["liftoff", "--sample-period", "abc"], "--sample-period: expected a number"),
        (["liftoff", "--sample-period", "100"], "sample_period"),
        (["liftoff", "--sample-delay", "--t-end", "9"], "--sample-delay needs --sample-period"),
        (["liftoff", "--force-table", "nope"], "force_table = 'nope'"),
        (["liftoff", "--force-table", "/nonexistent/x.npz"], "no such file"),
        (["liftoff", "--force-law", "bogus"], "invalid choice"),
        (["liftoff", "--coil", "bogus"], "invalid choice"),
        (["liftoff", "--t-end", "1"], "t_end = 1 s: must be >= the end of the landing ramp"),
        (["table", "nope"], "force_table = 'nope'"),
        (["table", "/nonexistent/x.csv"], "no such file"),
        (["table", "empm_conveyor", "--gaps", "0"], "--gaps: must be finite and > 0"),
    ],
    ids=lambda a: " ".join(a) if isinstance(a, list) else None,
)
def test_cli_names_bad_magnet_options_with_exit_code_2(argv, fragment, capsys):
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert fragment in err
    assert "Traceback" not in err


def test_cli_table_with_gaps_outside_the_table_is_named(tmp_path, capsys):
    code = cli.main(
        ["table", "empm_conveyor", "--gaps", "100", "--curves", str(tmp_path / "c.png")]
    )
    assert code == 2
    assert "outside the table's gap range" in capsys.readouterr().err


def test_errors_are_maglev_errors_and_value_errors():
    """InvalidParameterError is both, so callers can catch either."""
    assert issubclass(InvalidParameterError, MaglevError)
    assert issubclass(InvalidParameterError, ValueError)
