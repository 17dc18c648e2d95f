"""Compare maglev's magnet chain (force table, voltage coil, controllers) with the NumPy reference.

The reference (``tests/reference_magnets.py``) reads every parameter from the spec of the
model that ``maglev.scenarios.liftoff_model`` builds, interpolates the force table with
SciPy's ``RectBivariateSpline`` and is integrated with SciPy DOP853 at rtol 1e-10,
atol 1e-13, piecewise between the breakpoints.  maglev runs the same model with dopri5 at
rtol 1e-10 (agreement of the models: sensor gaps within 1 nm, currents within 1e-5 A,
coil voltages within 1 mV at every 100 Hz sample; measured 2e-12 m, 2e-7 A, 4e-6 V for
the table + voltage coil lift-off, at most 1.1e-10 m, 4.5e-7 A, 9e-6 V over the cases;
mostly the reference's own integration error: maglev at rtol 1e-11 against the reference
at 1e-12 agree to 2e-14 m) and with RK4 at dt = 0.1 ms (gaps within 0.1 um; measured
1.3e-8 to 2.5e-8 m; 8e-8 m under the current limit).  Cases: table + voltage coil (state
feedback), table + current driver (PD), analytic EM-PM law + voltage coil, table + voltage
coil under PD through the chopper's inner current loop, the chopper clipping at a 6.9 V
supply and holding a 3.35 A current limit, and a tilted start that rocks on the stops
(segment gaps, rates and back-EMFs all differ).

Also: the reference's spline equals maglev's table (values and partials to round-off), and
a table sampled from the analytic EM-PM law reproduces the analytic lift-off within 1 um
(issue requirement) with the current driver and with the voltage coil.
Units: m, s, A, V.
"""

from __future__ import annotations

import maglev
import numpy as np
import pytest
import reference_magnets as rfm

OUTPUT_RATE = 100.0  # Hz
T_END = 10.0  # s
REF_TOL = (1e-10, 1e-13)  # reference DOP853 rtol, atol
TIGHT = {"method": "dopri5", "rtol": 1e-10, "atol": 1e-13}
RK4 = {"method": "rk4", "dt": 1e-4}
TIGHT_TOL = (1e-9, 1e-5, 1e-3)  # gap [m], current [A], voltage [V]
RK4_TOL = (1e-7, 2e-3, 0.1)  # measured worst over the smooth cases: 2.5e-8 m, 5.6e-4 A, 0.041 V

CASES = {
    "table_voltage": {"force_law": "table", "coil": "voltage"},
    "table_current": {"force_law": "table"},
    "empm_voltage": {"coil": "voltage"},
    "table_voltage_pd": {"force_law": "table", "coil": "voltage", "voltage_control": "pd"},
    # Peak voltage 7.04 V and current 3.37 A without limits: both engage.
    "chopper": {
        "force_law": "table",
        "coil": "voltage",
        "supply_voltage": 6.9,
        "current_limit": 3.35,
    },
}
#: Simulated time [s] of a case (the chopper's limits act during the lift-off).
CASE_T_END = {"chopper": 3.0}
#: RK4 tolerances of a case: the current limit's hold makes the rate discontinuous in the
#: state, which costs RK4 its order (measured 8.2e-8 m, 3.4e-4 A, 2.2e-4 V).
CASE_RK4_TOL = {"chopper": (3e-7, 2e-3, 0.1)}


class Case:
    """A case: maglev's model, the reference built from its spec, and the reference solution."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.t_end = CASE_T_END.get(name, T_END)
        self.design = maglev.scenarios.ConveyorDesign(**CASES[name])
        self.model, _, builder = maglev.scenarios.liftoff_model(self.design)
        self.spec = builder.spec()
        self.ref_model = rfm.from_spec(self.spec, t_end=self.t_end)
        self.t_eval = np.arange(round(self.t_end * OUTPUT_RATE) + 1) / OUTPUT_RATE
        self.ref = rfm.solve(self.ref_model, "DOP853", *REF_TOL, t_eval=self.t_eval)

    def run(self, y0=None, **integrator):
        return maglev.simulate(
            self.model, t_end=self.t_end, output_rate=OUTPUT_RATE, y0=y0, **integrator
        )


@pytest.fixture(scope="module", params=list(CASES))
def case(request) -> Case:
    return Case(request.param)


def _check(r, ref: rfm.Solution, tol: tuple[float, float, float]) -> None:
    assert not [e for e in r.events if e.kind in ("unstable", "collision", "table_range")]
    np.testing.assert_allclose(np.asarray(r.t), ref.t, rtol=0, atol=1e-9)
    for what, got, want, limit in (
        ("gap", r.gap, ref.gap, tol[0]),
        ("current", r.current, ref.current, tol[1]),
        ("voltage", r.voltage, ref.voltage, tol[2]),
    ):
        err = np.abs(np.asarray(got) - want)
        k, j = np.unravel_index(np.argmax(err), err.shape)
        assert err.max() <= limit, (
            f"max {what} error {err.max():.3e} at t = {ref.t[k]:.2f} s, magnet {j}"
        )


# ---- the reference's law against maglev's -------------------------------------------------


def test_rectbivariatespline_equals_maglev_table():
    """FITPACK's interpolating spline (not-a-knot knots) is maglev's C2 not-a-knot bicubic:
    values and partials agree to round-off (measured 1e-15 of the largest value, 4e-14 of
    the largest partial), inside, on the knots, and clamped outside."""
    table = maglev.ForceTable.packaged("empm_conveyor")
    law = rfm.TableLaw(table.current, table.gap, table.lift, table.flux_linkage)
    rng = np.random.default_rng(7)
    i = np.concatenate(
        [rng.uniform(-10, 10, 20000), np.repeat(table.current, table.gap.size), [-10.5, 11.0]]
    )
    c = np.concatenate(
        [rng.uniform(5e-4, 8e-3, 20000), np.tile(table.gap, table.current.size), [3e-3, 9e-3]]
    )
    got = law.evaluate(i, c)
    want = table.evaluate(i, c)
    for name, value in got.items():
        if name == "clamped":
            np.testing.assert_array_equal(value, want.clamped)
            continue
        expected = getattr(want, name)
        scale = np.abs(expected).max()
        assert np.abs(value - expected).max() <= 1e-12 * scale, name
    # On the knots both interpolate the data.
    n = table.current.size * table.gap.size
    knots = slice(20000, 20000 + n)
    np.testing.assert_allclose(got["lift"][knots], table.lift.ravel(), rtol=1e-12, atol=1e-9)
    # Outside: clamped to the edge, no partial along the clamped axis.
    assert got["clamped"][-2] == 1 and got["clamped"][-1] == 3
    assert got["lift_d_current"][-2] == 0.0 and got["lift_d_gap"][-2] != 0.0
    assert got["flux_linkage_d_current"][-1] == 0.0 and got["flux_linkage_d_gap"][-1] == 0.0


def test_reference_reads_the_spec():
    """Resting height from the reference's own spline matches the spec's initial pose (which
    maglev's design computed from its law); the gains are the spec's."""
    c = maglev.scenarios.ConveyorDesign(force_law="table", coil="voltage")
    model, _, builder = maglev.scenarios.liftoff_model(c)
    m = rfm.from_spec(builder.spec())
    assert rfm.resting_height(m) == pytest.approx(m.y0[2], abs=1e-12)
    assert m.y0[2] == pytest.approx(c.resting_height(), abs=0)
    g = c.voltage_gains
    np.testing.assert_array_equal(m.k_gap, g.k_gap)
    np.testing.assert_array_equal(m.k_current, g.k_current)
    np.testing.assert_array_equal(m.i_bias, c.equilibrium_current)
    assert model.state_names[-4:] == [f"{n}.current" for n in model.magnet_names]


# ---- the lift-offs --------------------------------------------------------------------------


def test_dopri5_tight_matches_reference(case):
    r = case.run(**TIGHT)
    _check(r, case.ref, TIGHT_TOL)


def test_rk4_matches_reference(case):
    r = case.run(**RK4)
    _check(r, case.ref, CASE_RK4_TOL.get(case.name, RK4_TOL))


def test_cases_do_what_they_say(case):
    """On the reference's solution: every case lifts off to 3 mm; the voltage coils'
    voltages are non-zero; the chopper case clips at the supply and holds at the limit."""
    ref, m = case.ref, case.ref_model
    assert np.abs(ref.gap[(ref.t >= 2.5) & (ref.t <= 3.0)] - 3e-3).max() < 2e-5
    if m.coil == "voltage":
        assert np.abs(ref.voltage).max() > 1.0
    if case.name == "chopper":
        assert np.isclose(np.abs(ref.voltage), m.supply_voltage, rtol=0, atol=1e-9).any()
        assert (ref.current >= m.current_limit - 1e-6).sum() >= 4 * 2  # held >= 20 ms
    if case.name == "table_voltage_pd":
        assert m.command == "current" and (m.loop_gain > 0).all()


def _quaternion(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """[w, x, y, z] of R = Rz(yaw) Ry(pitch) Rx(roll), angles in rad."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array(
        [
            cy * cp * cr + sy * sp * sr,
            cy * cp * sr - sy * sp * cr,
            cy * sp * cr + sy * cp * sr,
            sy * cp * cr - cy * sp * sr,
        ]
    )


def test_tilted_start_matches_reference():
    """Table + voltage coil, COM 3.5 mm below the rails, tilted 1 mrad roll, 1 mrad pitch,
    5 mrad yaw, currents at the trim, control on from t = 0 with the reference ramping
    5 -> 3 mm over 0..1 s: the corners hit the stops unevenly and rock before lifting off,
    so every segment has its own gap, rate and back-EMF.  0..3 s."""
    t_end = 3.0
    design = maglev.scenarios.ConveyorDesign(force_law="table", coil="voltage")
    model, _, builder = maglev.scenarios.liftoff_model(design, t_up=(0.0, 1.0))
    m = rfm.from_spec(builder.spec(), t_end=t_end)
    q = _quaternion(1e-3, 1e-3, 5e-3)
    y0 = m.y0.copy()
    y0[2] = -3.5e-3
    y0[6:10] = q
    y0[13:17] = design.equilibrium_current
    t_eval = np.arange(round(t_end * OUTPUT_RATE) + 1) / OUTPUT_RATE
    ref = rfm.solve(m, "DOP853", *REF_TOL, t_eval=t_eval, y0=y0)
    assert np.ptp(ref.gap[:2], axis=1).min() > 1e-3  # really asymmetric at first [m]

    index = {name: k for k, name in enumerate(model.state_names)}
    ym = np.array(model.initial_state(), dtype=float)
    ym[index["conveyor.z"]] = y0[2]
    for k, c in enumerate("wxyz"):
        ym[index[f"conveyor.q{c}"]] = q[k]
    for name in model.magnet_names:
        ym[index[f"{name}.current"]] = design.equilibrium_current
    r = maglev.simulate(model, t_end=t_end, output_rate=OUTPUT_RATE, y0=ym, **TIGHT)
    np.testing.assert_allclose(np.asarray(r.gap)[0], [3.6e-3, 4.4e-3, 2.6e-3, 3.4e-3], atol=1e-5)
    # Measured 1.0e-10 m, 1.3e-6 A, 1.4e-4 V (the rocking on the stiff stops).
    _check(r, ref, (1e-9, 2e-5, 2e-3))


# ---- a table sampled from the analytic law ----------------------------------------------


def _sampled_empm_table() -> maglev.ForceTable:
    """The analytic EM-PM law sampled on current -10..10 A (0.5 A) x gap 0.5..8 mm (0.1 mm)."""
    law = maglev.EmPmLaw()
    current = np.linspace(-10.0, 10.0, 41)
    gap = np.linspace(0.5e-3, 8e-3, 76)
    e = law.evaluate(current[:, None], gap[None, :])
    return maglev.ForceTable(
        current, gap, lift=e.lift, flux_linkage=e.flux_linkage, provenance="EmPmLaw() sampled"
    )


@pytest.mark.parametrize("coil", ["current", "voltage"])
def test_sampled_analytic_table_reproduces_analytic_liftoff(coil):
    """Issue requirement: within 1 um of the analytic closed-loop lift-off (the table's own
    trim current and gains included), same integrator on both sides.  Measured on this grid
    8e-11 m (current driver) and 3.5e-10 m (voltage coil), at RK4 1 ms, 0.1 ms and dopri5
    alike; on the packaged table's coarser 0.5 A x 0.25 mm grid 3.2e-9 m and 1.4e-8 m."""
    table = _sampled_empm_table()
    kw = {"output_rate": 1000.0, "method": "rk4", "dt": 1e-3, "coil": coil}
    analytic = maglev.scenarios.conveyor_liftoff(**kw)
    sampled = maglev.scenarios.conveyor_liftoff(force_law="table", force_table=table, **kw)
    gap_diff = np.abs(np.asarray(sampled.gap) - np.asarray(analytic.gap)).max()
    assert gap_diff <= 1e-6
    assert np.abs(np.asarray(sampled.current) - np.asarray(analytic.current)).max() <= 1e-4  # A
    # And the run did lift off and land.
    assert np.asarray(analytic.gap)[(np.asarray(analytic.t) > 4.0)].min() < 3.1e-3
