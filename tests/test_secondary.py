"""The conveyor with secondary suspension (seed 002): geometry, rest and levitated states,
the guide springs' load, the linearised car-body bounce, and the stiffness sweep."""

import math

import maglev
import numpy as np
import pytest
from maglev import linear
from maglev.scenarios import ConveyorDesign, liftoff_model, secondary_stiffness_sweep

G = 9.80665
K = 25.0e3


@pytest.fixture(scope="module")
def run():
    return maglev.scenarios.conveyor_liftoff(secondary_stiffness=K, dt=1e-4, output_rate=1000)


@pytest.fixture(scope="module")
def design():
    return ConveyorDesign(secondary_stiffness=K)


def window(r, t0, t1):
    return (r.t >= t0) & (r.t <= t1)


def test_masses_add_up_to_the_rigid_conveyor(design):
    _, _, builder = liftoff_model(design)
    masses = {b["name"]: b["mass"] for b in builder.spec()["bodies"]}
    assert masses["conveyor"] == pytest.approx(158.4)
    assert [masses[f"{c}_magnet"] for c in ("front_left", "rear_right")] == [30.4, 30.4]
    assert sum(masses.values()) == pytest.approx(280.0)


def test_damper_follows_the_damping_ratio_definition(design):
    _, _, builder = liftoff_model(design)
    springs = [e for e in builder.spec()["elements"] if e["type"] == "spring"]
    assert len(springs) == 4
    expected = 2 * 0.3 * math.sqrt(K * 158.4 / 4)
    assert all(s["damping"] == pytest.approx(expected, rel=1e-12) for s in springs)


def test_at_rest_before_liftoff(run, design):
    sel = window(run, 0.2, 0.95)
    names = run.state_names
    s_eq = design.car_mass / 4 * G / K
    travel = run.state[sel][:, [names.index(f"{c}_magnet.s") for c in ("front_left",)]]
    # The magnets hang on their lower guide stops, 2 mm below the levitated deflection.
    assert np.all(np.abs(travel - (s_eq - 2e-3)) < 1e-4)
    # The car body rests on its skids: corner height 5 mm below the rails plus the sink.
    z = run.position[sel, 2]
    assert np.all((z < -5e-3) & (z > -5.1e-3))
    assert np.all(np.abs(run.current[sel]) < 1e-12)


def test_levitated_hold(run, design):
    sel = window(run, 3.0, 6.5)
    assert np.all(np.abs(run.gap[sel] - 3e-3) < 10e-6), np.abs(run.gap[sel] - 3e-3).max()
    assert np.allclose(run.current[sel], design.equilibrium_current, atol=1e-4)
    # Each spring carries a quarter of the car body: tension −k s = −m_car g / 4.
    names = run.element_names
    spring_z = run.element_force[sel][:, names.index("front_left_spring"), 2]
    assert np.allclose(spring_z, -design.car_mass / 4 * G, rtol=1e-4)
    # And the end stops are free.
    stop = run.element_force[sel][:, names.index("front_left_guide_stop"), :]
    assert np.all(np.abs(stop) < 1e-9)


def test_lands_and_rests_on_the_skids(run):
    sel = window(run, 9.5, 10.0)
    assert np.all(np.abs(run.velocity[sel]) < 1e-6)
    skids = [k for k, n in enumerate(run.stop_names) if n.endswith("_stop")]
    assert len(skids) == 4
    assert np.all(run.stop_force[sel][:, skids] > 0.0)
    kinds = {e.kind for e in run.events}
    assert {"liftoff", "touchdown"} <= kinds
    assert not kinds & {"rail_contact", "collision", "unstable"}


def test_car_bounce_eigenvalue_close_to_the_spring_mass_closed_form(design):
    # With the magnets held by their stiff gap loops, a car corner (m = m_car/4) bounces on
    # its spring and damper: λ = −ζ ω ± j ω √(1 − ζ²), ω = √(k/m). The magnet's own
    # compliance under control lowers it slightly: agree within 5 %.
    model, _, _ = liftoff_model(design)
    eq = linear.equilibrium(model, design.levitated_state(model), t=4.5)
    critical = linear.linearise(model, eq.y, t=4.5).verdict().critical
    omega = math.sqrt(K / (design.car_mass / 4))
    zeta = design.secondary_damping_ratio
    expected = complex(-zeta * omega, omega * math.sqrt(1 - zeta**2))
    lam = complex(critical.eigenvalue.real, abs(critical.eigenvalue.imag))
    assert abs(lam - expected) / abs(expected) < 0.05, (lam, expected)
    assert "conveyor.dz" in critical.positions


def test_car_body_gap_sensors_destabilise_the_loop():
    # Non-collocated sensing: the controller sees the car, not the magnet it drives.
    d = ConveyorDesign(secondary_stiffness=K, gap_sensor="car_body")
    model, _, _ = liftoff_model(d)
    eq = linear.equilibrium(model, d.levitated_state(model), t=4.5)
    verdict = linear.linearise(model, eq.y, t=4.5).verdict()
    assert not verdict.stable and verdict.max_real > 10.0


def test_sweep_table_and_locus(tmp_path):
    sweep = secondary_stiffness_sweep([22.5e3, 32.5e3], dt=5e-4)
    t = sweep.table
    assert list(t["label"]) == ["rigid", "22.5 kN/m", "32.5 kN/m"]
    assert t["levitated"].all() and t["linear_stable"].all()
    # Softer springs: a less damped car bounce (the critical eigenvalue moves right).
    assert t["max_real_per_s"].iloc[1] > t["max_real_per_s"].iloc[2]
    assert (t["gap_worst_dev_um"] < 250.0).all()
    sweep.plot_locus(tmp_path / "locus.png")
    assert (tmp_path / "locus.png").stat().st_size > 10_000


def test_bad_secondary_parameters():
    with pytest.raises(maglev.InvalidParameterError, match="secondary_stiffness"):
        ConveyorDesign(secondary_stiffness=-1.0)
    with pytest.raises(maglev.InvalidParameterError, match="magnet_mass"):
        ConveyorDesign(secondary_stiffness=K, magnet_mass=80.0)
    with pytest.raises(maglev.InvalidParameterError, match="gap_sensor"):
        ConveyorDesign(secondary_stiffness=K, gap_sensor="wheel")


def test_cli_sweep_prints_the_table(tmp_path, capsys):
    from maglev.cli import main

    assert (
        main(["sweep", "--stiffness", "30000", "--dt", "0.0005", "--plot", str(tmp_path / "l.png")])
        == 0
    )
    out = capsys.readouterr().out
    assert "30 kN/m" in out and "rigid" in out and (tmp_path / "l.png").exists()
