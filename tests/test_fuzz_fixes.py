"""Inputs the fuzzing pass over the magnet parts found badly handled, now refused by name
(or handled), so they stay fixed."""

import maglev
import numpy as np
import pytest
from maglev import ForceTable, InvalidParameterError
from maglev.control import Reference

SHORT = {"t_up": (0.05, 0.15), "t_down": (0.4, 0.5), "t_end": 0.6}


def test_a_sample_period_too_short_for_the_run_is_refused_not_run():
    for period in (1e-9, 1e-18, 1e-300):
        with pytest.raises(InvalidParameterError, match="sample_period"):
            maglev.scenarios.conveyor_liftoff(sample_period=period, **SHORT)


def test_a_subnormal_quantum_is_refused():
    with pytest.raises(InvalidParameterError, match="quantum"):
        maglev.scenarios.conveyor_liftoff(sample_period=1e-3, gap_quantum=5e-324, **SHORT)


@pytest.mark.parametrize(
    "option", [{"sample_delay": True}, {"sensor_noise": 1e-6}, {"gap_quantum": 1e-6}]
)
def test_digital_options_without_a_sample_period_are_refused(option):
    with pytest.raises(InvalidParameterError, match="sample_period"):
        maglev.scenarios.conveyor_liftoff(**option, **SHORT)


def test_numpy_scalars_are_accepted():
    r = maglev.scenarios.conveyor_liftoff(
        coil="voltage",
        supply_voltage=np.float64(48.0),
        coil_resistance=np.float64(2.0),
        n_segments=np.int64(3),
        **SHORT,
    )
    assert r.t[-1] == pytest.approx(0.6)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), "6000", None])
def test_controller_gains_are_checked_by_name(bad):
    with pytest.raises((InvalidParameterError, TypeError), match="k_p"):
        maglev.PdController(bad, 84.4, -0.0865, Reference((0.0,), (3e-3,)))
    with pytest.raises((InvalidParameterError, TypeError), match="k_gap"):
        maglev.StateFeedbackController(bad, 1.0, 1.0, 0.0, 0.0, Reference((0.0,), (3e-3,)))


def test_magnet_parts_of_the_wrong_type_are_named():
    law = maglev.EmPmLaw()
    for kwargs, field in (
        ({"law": "empm"}, "law"),
        ({"law": law, "driver": None}, "driver"),
        ({"law": law, "controller": "pd"}, "controller"),
    ):
        with pytest.raises(TypeError, match=f"magnets\\[m\\].{field}"):
            maglev.Magnet("m", "car", "rail", (0.0, 0.0, 0.0), **kwargs)
    with pytest.raises(InvalidParameterError, match="initial_current"):
        maglev.Magnet("m", "car", "rail", (0.0, 0.0, 0.0), law, initial_current=float("nan"))


def test_knots_too_close_for_the_spline_are_refused():
    lift = np.ones((3, 4))
    for current in ([0.0, 1e-300, 1.0], [0.0, 1.0, 1.0 + 2.2e-16], [0.0, 1e300, 2e300]):
        with pytest.raises(InvalidParameterError, match="ForceTable.current"):
            ForceTable(current, [1e-3, 2e-3, 3e-3, 4e-3], lift=lift)


def test_unreadable_table_files_are_named(tmp_path):
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    with pytest.raises(InvalidParameterError, match="empty.npz"):
        ForceTable.from_npz(empty)
    binary = tmp_path / "binary.csv"
    binary.write_bytes(bytes(range(256)))
    with pytest.raises(InvalidParameterError, match="binary.csv"):
        ForceTable.from_csv(binary)
    with pytest.raises(TypeError, match="force_table = 3: must be the name of a packaged table"):
        ForceTable.load(3)


def test_a_voltage_coil_past_its_current_limit_returns_to_it():
    with pytest.warns(maglev.warnings.MaglevWarning) as caught:
        r = maglev.scenarios.conveyor_liftoff(coil="voltage", current_limit=0.05, dt=1e-4)
    # 50 mA cannot lift the conveyor: it says so.
    assert {type(w.message) for w in caught} == {
        maglev.warnings.SaturationWarning,
        maglev.warnings.NoLiftoffWarning,
    }
    assert all(r.diagnostics["never_lifted"])
    # One step's overshoot at most, then back to the limit (not held above it).
    assert np.max(np.abs(r.current)) < 0.05 * 1.05
    late = r.current[r.t > 5.0]
    assert np.all(np.abs(late) <= 0.05 + 1e-9)
