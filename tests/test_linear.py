"""Trim, linearisation and stability verdict (maglev.linear) against closed forms.

Truths used here, none taken from maglev: the static deflection m g / k and the eigenvalues
±j√(k/m) (undamped) and −d/2m ± j√(k/m − (d/2m)²) (damped) of a mass on a spring; the
characteristic polynomial of a PD-controlled EM-PM magnet with a first-order current driver,
derived below; the decoupled heave, pitch and roll loops of the rigid conveyor with its modal
masses; the closed-form equilibrium current of seed 001 Eq 1; invariance of the spectrum
under a yaw of the conveyor (nothing in the model depends on yaw). Units: SI.

Magnet on a spring, derivation (upward displacement z of the magnet body, gap c = c0 − z,
so Δc = −z; the EM-PM force F(i, c) pulls up; the spring pushes down by k z more):

    m z̈   = −k_c Δc + k_i Δi − k z   ⇒   m Δc̈ = (k_c − k) Δc − k_i Δi,
    i_ref = i_bias + k_P Δc + k_D Δċ,     dΔi/dt = ω_c (k_P Δc + k_D Δċ − Δi).

Laplace: (m s² − (k_c − k)) (s + ω_c) + ω_c k_i (k_P + k_D s) = 0, i.e.

    m s³ + m ω_c s² + (ω_c k_i k_D − (k_c − k)) s + ω_c (k_i k_P − (k_c − k)) = 0.
"""

from __future__ import annotations

import math

import maglev
import numpy as np
import pytest
from maglev import (
    Body,
    CurrentDriver,
    EmPmLaw,
    FreeJoint,
    Magnet,
    Marker,
    ModelBuilder,
    PdController,
    PrismaticJoint,
    Rail,
    Spring,
)
from maglev.control import ramp_reference
from maglev.linear import equilibrium, linearise, minimal_names, to_minimal, to_state
from maglev.scenarios import liftoff_model
from maglev.scenarios.conveyor import ConveyorDesign
from scipy.optimize import linear_sum_assignment

G = 9.80665  # m/s²
K, I_PM, C_PM = 2.4639e-4, 9.1, 2.4e-3  # EM-PM law of the reference magnet (docs/model.md)


def match(actual, expected, rel: float) -> None:
    """Each expected root has its own eigenvalue within ``rel`` (relative, optimal pairing)."""
    actual = np.asarray(actual, dtype=complex)
    expected = np.asarray(expected, dtype=complex)
    assert actual.size == expected.size, (actual, expected)
    cost = np.abs(actual[:, None] - expected[None, :]) / np.abs(expected)[None, :]
    rows, cols = linear_sum_assignment(cost)
    worst = float(np.max(cost[rows, cols]))
    assert worst < rel, f"worst relative mismatch {worst:.3g}\n{actual}\n{expected}"


def quaternion(axis, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.array([math.cos(angle / 2), *(math.sin(angle / 2) * a)])


# ---- mass on a spring ------------------------------------------------------------------------
def spring_mass(mass: float, k: float, damping: float = 0.0) -> maglev.Model:
    """A mass on a vertical guide hanging from a ground anchor 1 m above it; the spring's
    free length is 1 m, so it is unloaded at s = 0 (the free position)."""
    return (
        ModelBuilder(gravity=(0.0, 0.0, -G))
        .add(
            Body("mass", mass, [0.1, 0.1, 0.1], joint=PrismaticJoint((0.0, 0.0, 1.0))),
            Marker("anchor", None, (0.0, 0.0, 1.0)),
            Marker("hook", "mass"),
            Spring("spring", "hook", "anchor", k, 1.0, damping=damping),
        )
        .build()
    )


def test_spring_mass_equilibrium_is_m_g_over_k_below_the_free_position():
    mass, k = 2.0, 800.0
    model = spring_mass(mass, k)
    eq = equilibrium(model, model.initial_state(), 0.0)
    assert eq.success and eq.residual < 1e-10
    assert model.state_names == ["mass.s", "mass.s_rate"]
    assert eq.y[0] == pytest.approx(-mass * G / k, rel=1e-12)
    assert eq.y[1] == 0.0


def test_spring_mass_eigenvalues_are_plus_minus_j_omega():
    mass, k = 2.0, 800.0
    model = spring_mass(mass, k)
    lin = linearise(model, equilibrium(model, model.initial_state(), 0.0).y, 0.0)
    assert lin.names == ["mass.ds", "mass.s_rate"]
    omega = math.sqrt(k / mass)
    match(lin.eigenvalues, [1j * omega, -1j * omega], rel=1e-7)
    np.testing.assert_allclose(lin.a, [[0.0, 1.0], [-k / mass, 0.0]], rtol=1e-7, atol=1e-9)
    verdict = lin.verdict()
    assert not verdict.stable and verdict.marginal and verdict.n_neutral == 0


def test_damped_spring_mass_eigenvalues_are_the_closed_form_pair():
    mass, k, d = 2.0, 800.0, 8.0  # ζ = d / (2 √(k m)) = 0.1
    model = spring_mass(mass, k, d)
    lin = linearise(model, equilibrium(model, model.initial_state(), 0.0).y, 0.0)
    sigma = d / (2 * mass)
    omega_d = math.sqrt(k / mass - sigma**2)
    match(lin.eigenvalues, [-sigma + 1j * omega_d, -sigma - 1j * omega_d], rel=1e-7)
    verdict = lin.verdict()
    assert verdict.stable and verdict.max_real == pytest.approx(-sigma, rel=1e-7)


# ---- magnet on a spring ------------------------------------------------------------------------
M_MAG = 70.0  # kg
K_SPRING = 2.0e4  # N/m
C0 = 3e-3  # m
STRETCH = 1e-3  # spring extension at c0 [m]: it pulls the magnet down by K_SPRING · STRETCH
OMEGA_C = 500.0  # rad/s
K_P, K_D = 6000.0, 80.0  # A/m, A·s/m
ANCHOR = 0.5  # ground marker this far below the magnet's guide origin [m]


def magnet_on_spring(k_p: float = K_P, k_d: float = K_D) -> tuple[maglev.Model, float]:
    """A magnet body on a vertical guide under a rail face at z = 0 (pole face at the body
    origin, so the gap is −s), with a spring to the ground stretched by STRETCH at c0; the
    PD controller's feed-forward current is the equilibrium current at c0."""
    f_needed = M_MAG * G + K_SPRING * STRETCH
    i_eq = math.sqrt(f_needed / K) * (C0 + C_PM) - I_PM
    free_length = (ANCHOR - C0) - STRETCH  # length at s = −c0 is ANCHOR − c0
    controller = PdController(
        k_p=k_p, k_d=k_d, i_bias=i_eq, reference=ramp_reference([0.0], [C0]), on_time=0.0
    )
    model = (
        ModelBuilder(gravity=(0.0, 0.0, -G))
        .add(
            Body(
                "magnet",
                M_MAG,
                [1.0, 1.0, 1.0],
                joint=PrismaticJoint((0.0, 0.0, 1.0), initial_position=-C0 - 0.4e-3),
            ),
            Rail("rail"),
            Magnet(
                "coil",
                "magnet",
                "rail",
                (0.0, 0.0, 0.0),
                EmPmLaw(K, I_PM, C_PM),
                n_segments=1,
                driver=CurrentDriver(OMEGA_C, 10.0),
                controller=controller,
            ),
            Marker("ground", None, (0.0, 0.0, -ANCHOR)),
            Marker("magnet_foot", "magnet"),
            Spring("suspension", "magnet_foot", "ground", K_SPRING, free_length),
        )
        .build()
    )
    return model, i_eq


def corner_polynomial(mass, k_c, k_i, k_p, k_d, k, omega_c) -> np.ndarray:
    return np.roots(
        [mass, mass * omega_c, omega_c * k_i * k_d - (k_c - k), omega_c * (k_i * k_p - (k_c - k))]
    )


def empm_gains(i: float, c: float) -> tuple[float, float]:
    """k_c = −∂F/∂c and k_i = ∂F/∂i of seed 001 Eq 1, written out."""
    f = K * (i + I_PM) ** 2 / (c + C_PM) ** 2
    return 2 * f / (c + C_PM), 2 * K * (i + I_PM) / (c + C_PM) ** 2


def test_magnet_on_spring_trims_at_c0_with_the_equilibrium_current():
    model, i_eq = magnet_on_spring()
    assert model.state_names == ["magnet.s", "magnet.s_rate", "coil.current"]
    eq = equilibrium(model, model.initial_state(), 1.0)  # the guess is 0.4 mm low, at 0 A
    assert eq.y[0] == pytest.approx(-C0, abs=1e-12)
    assert eq.y[2] == pytest.approx(i_eq, abs=1e-9)


def test_magnet_on_spring_eigenvalues_match_the_characteristic_polynomial():
    model, i_eq = magnet_on_spring()
    eq = equilibrium(model, model.initial_state(), 1.0)
    lin = linearise(model, eq.y, 1.0)
    assert lin.names == ["magnet.ds", "magnet.s_rate", "coil.current"]
    k_c, k_i = empm_gains(i_eq, C0)
    expected = corner_polynomial(M_MAG, k_c, k_i, K_P, K_D, K_SPRING, OMEGA_C)
    match(lin.eigenvalues, expected, rel=1e-5)
    verdict = lin.verdict()
    assert verdict.stable and verdict.n_neutral == 0
    assert verdict.max_real == pytest.approx(max(expected.real), rel=1e-5)


def test_open_loop_magnet_is_unstable_with_the_closed_form_divergence_rate():
    """With k_P = k_D = 0 the polynomial factors as (s + ω_c)(m s² − (k_c − k))."""
    model, i_eq = magnet_on_spring(k_p=0.0, k_d=0.0)
    eq = equilibrium(model, model.initial_state(), 1.0)
    assert eq.y[0] == pytest.approx(-C0, abs=1e-12)  # an (unstable) equilibrium still
    lin = linearise(model, eq.y, 1.0)
    k_c, _ = empm_gains(i_eq, C0)
    rate = math.sqrt((k_c - K_SPRING) / M_MAG)
    match(lin.eigenvalues, [rate, -rate, -OMEGA_C], rel=1e-6)
    verdict = lin.verdict()
    assert not verdict.stable and not verdict.marginal
    assert verdict.max_real == pytest.approx(rate, rel=1e-6)
    assert verdict.critical is not None
    # The divergent mode moves the magnet, not the (decoupled) current.
    assert set(verdict.critical.names[:2]) == {"magnet.ds", "magnet.s_rate"}
    assert verdict.critical.positions == ("magnet.ds",)
    assert "UNSTABLE" in str(verdict)


# ---- the rigid conveyor ---------------------------------------------------------------------
MASS, BOX = 280.0, (1.2, 1.0, 0.3)  # kg, m
A_X, B_Y = 0.5, 0.4  # magnet offsets from the centre of mass [m]
POLE = 0.15  # m
CORNERS = [(A_X, B_Y), (A_X, -B_Y), (-A_X, B_Y), (-A_X, -B_Y)]


def trimmed_conveyor(n_segments: int, yaw: float = 0.0, xy=(0.0, 0.0)):
    model, _, builder = liftoff_model(ConveyorDesign(n_segments=n_segments))
    guess = model.initial_state()  # on the landing stops; lift it near the nominal gap
    guess[0:3] = [xy[0], xy[1], -3.4e-3]
    guess[3:7] = quaternion((0, 0, 1), yaw)
    eq = equilibrium(model, guess, 4.0, mode_time=4.0)
    return model, builder, eq


def closed_form_i0() -> float:
    return math.sqrt(MASS * G / 4 * (C0 + C_PM) ** 2 / K) - I_PM


@pytest.mark.parametrize("n_segments", [1, 3])
def test_conveyor_trims_at_the_nominal_gap_and_current(n_segments):
    model, _, eq = trimmed_conveyor(n_segments)
    y = eq.y
    w, x, yq, z = y[3:7]
    rot = np.array(
        [
            [1 - 2 * (yq * yq + z * z), 2 * (x * yq - w * z), 2 * (x * z + w * yq)],
            [2 * (x * yq + w * z), 1 - 2 * (x * x + z * z), 2 * (yq * z - w * x)],
            [2 * (x * z - w * yq), 2 * (yq * z + w * x), 1 - 2 * (x * x + yq * yq)],
        ]
    )
    for cx, cy in CORNERS:
        for dx in (-POLE / 2, 0.0, POLE / 2):  # pole centre and ends: a level pole face
            gap = -(y[2] + rot[2] @ np.array([cx + dx, cy, 0.0]))  # rails at z = 0
            assert gap == pytest.approx(C0, abs=1e-9)
    currents = y[-4:]
    np.testing.assert_allclose(currents, closed_form_i0(), rtol=0, atol=1e-9)
    assert model.state_names[-4:] == [
        "front_left.current",
        "front_right.current",
        "rear_left.current",
        "rear_right.current",
    ]


def conveyor_expected_poles(builder, n_segments: int) -> np.ndarray:
    """The ten non-neutral poles: heave, pitch and roll loops (3 each) and the current-only
    'warp' pattern (+, −, −, +) that makes no net force or moment, at −ω_c.

    Each of the N segments of a pole carries K/N at its centre x_i + d_k, so the pitch
    stiffness of a corner is Σ_k (k_c/N)(x_i + d_k)² = k_c (a² + σ²), σ² = mean d_k², while
    the control moment is k_i a Δi (sensor and current per magnet): per corner, the pitch
    loop is the corner polynomial with m → I_yy/(4 a²) and k_c → k_c (1 + σ²/a²). Heave and
    roll are unaffected (Σ d_k = 0; segments all at the same y)."""
    ctrl = builder.magnets[0].controller
    k_p, k_d = ctrl.k_p, ctrl.k_d
    i0 = closed_form_i0()
    k_c, k_i = empm_gains(i0, C0)
    a, b, c = BOX
    i_xx = MASS / 12 * (b * b + c * c)
    i_yy = MASS / 12 * (a * a + c * c)
    d = np.array([-POLE / 2 + (k + 0.5) * POLE / n_segments for k in range(n_segments)])
    sigma2 = float(np.mean(d**2))
    heave = corner_polynomial(MASS / 4, k_c, k_i, k_p, k_d, 0.0, OMEGA_C)
    pitch = corner_polynomial(
        i_yy / (4 * A_X**2), k_c * (1 + sigma2 / A_X**2), k_i, k_p, k_d, 0.0, OMEGA_C
    )
    roll = corner_polynomial(i_xx / (4 * B_Y**2), k_c, k_i, k_p, k_d, 0.0, OMEGA_C)
    return np.concatenate([heave, pitch, roll, [-OMEGA_C]])


@pytest.mark.parametrize("n_segments", [1, 3])
def test_conveyor_poles_are_the_modal_corner_loops(n_segments):
    model, builder, eq = trimmed_conveyor(n_segments)
    lin = linearise(model, eq.y, 4.0, mode_time=4.0)
    assert len(lin.names) == 16 and lin.names[:6] == [
        "conveyor.dx",
        "conveyor.dy",
        "conveyor.dz",
        "conveyor.dθx",
        "conveyor.dθy",
        "conveyor.dθz",
    ]
    verdict = lin.verdict()
    assert verdict.stable
    assert verdict.n_neutral == 6  # x, y, yaw and their rates
    neutral = np.abs(lin.eigenvalues) < 1e-6 * verdict.scale
    match(lin.eigenvalues[~neutral], conveyor_expected_poles(builder, n_segments), rel=1e-5)
    if n_segments == 3:
        # The segment correction is real: without it the pitch poles would miss.
        wrong = conveyor_expected_poles(builder, 1)
        with pytest.raises(AssertionError):
            match(lin.eigenvalues[~neutral], wrong, rel=1e-5)


def test_conveyor_eigenvectors_are_eigenvectors_and_name_the_critical_mode():
    model, builder, eq = trimmed_conveyor(3)
    lin = linearise(model, eq.y, 4.0, mode_time=4.0)
    residual = lin.a @ lin.eigenvectors - lin.eigenvectors * lin.eigenvalues
    assert np.max(np.abs(residual)) < 1e-9 * np.linalg.norm(lin.a)
    np.testing.assert_allclose(np.linalg.norm(lin.eigenvectors, axis=0), 1.0, rtol=1e-12)
    verdict = lin.verdict()
    # The least damped pole is the real pitch pole; its mode is pitch and the antisymmetric
    # (front vs rear) currents, nothing of x, y or yaw.
    pitch_real = min(conveyor_expected_poles(builder, 3)[3:6], key=lambda p: abs(p.real))
    assert verdict.critical.eigenvalue == pytest.approx(pitch_real, rel=1e-5)
    k = int(np.argmin(np.abs(lin.eigenvalues - pitch_real)))
    vec = np.abs(lin.eigenvectors[:, k])
    for name in ("conveyor.dx", "conveyor.dy", "conveyor.dθz", "conveyor.dz", "conveyor.dθx"):
        assert vec[lin.index(name)] < 1e-9, name
    assert vec[lin.index("conveyor.wy")] > 1e-2
    assert verdict.critical.positions == ("conveyor.dθy",)
    assert verdict.critical.damping_ratio == pytest.approx(1.0)  # a real pole
    assert set(verdict.critical.names) <= {
        "front_left.current",
        "front_right.current",
        "rear_left.current",
        "rear_right.current",
    }


def test_conveyor_spectrum_does_not_depend_on_yaw_or_position():
    model, _, level = trimmed_conveyor(3)
    _, _, turned = trimmed_conveyor(3, yaw=0.7, xy=(2.0, -0.3))
    # The neutral coordinates stay where the guess put them.
    np.testing.assert_allclose(turned.y[:2], [2.0, -0.3], atol=1e-12)
    np.testing.assert_allclose(turned.y[3:7], quaternion((0, 0, 1), 0.7), atol=1e-12)
    a = linearise(model, level.y, 4.0, mode_time=4.0).eigenvalues
    b = linearise(model, turned.y, 4.0, mode_time=4.0).eigenvalues
    keep = np.abs(a) > 1e-3
    match(b[np.abs(b) > 1e-3], a[keep], rel=1e-6)


# ---- coordinates and errors ------------------------------------------------------------------
def test_minimal_coordinates_round_trip():
    model, _, eq = trimmed_conveyor(3)
    rng = np.random.default_rng(7)
    z = rng.normal(size=16) * np.r_[np.full(3, 1e-3), np.full(3, 0.2), np.ones(6), np.ones(4)]
    y = to_state(model, eq.y, z)
    assert np.linalg.norm(y[3:7]) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(to_minimal(model, eq.y, y), z, rtol=0, atol=1e-13)
    assert minimal_names(model)[12:] == model.state_names[13:]


def test_linearise_refuses_a_moving_state():
    model, _, eq = trimmed_conveyor(3)
    y = eq.y.copy()
    y[model.state_names.index("conveyor.vz")] = 0.01
    with pytest.raises(maglev.InvalidParameterError, match="conveyor.vz"):
        linearise(model, y, 4.0, mode_time=4.0)


def test_equilibrium_reports_when_there_is_none():
    model = ModelBuilder().add(Body("stone", 1.0, [1, 1, 1], joint=FreeJoint())).build()
    with pytest.raises(maglev.MaglevError, match="stone.vz"):
        equilibrium(model, model.initial_state(), 0.0)
    res = equilibrium(model, model.initial_state(), 0.0, check=False)
    assert not res.success and res.residual == pytest.approx(G, rel=1e-9)


def test_equilibrium_holds_coordinates_that_are_not_free():
    model, i_eq = magnet_on_spring()
    guess = model.initial_state()
    guess[2] = 1.5
    eq = equilibrium(model, guess, 1.0, free=["magnet.ds"], check=False)
    assert eq.y[2] == 1.5  # the current stayed at the guess
    with pytest.raises(maglev.InvalidParameterError, match="nonsense"):
        equilibrium(model, guess, 1.0, free=["nonsense"])
