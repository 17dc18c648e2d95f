"""EM-PM magnet law of seed 001 Eq 1 against closed forms, finite differences and the seed anchors.

Truths used here, none taken from maglev: the closed-form equilibrium current
i0 = sqrt(m g / 4 · (c0 + c_pm)² / K) − i_pm, central finite differences of F(i, c), the
seed's anchor points (285.4 kgf at 0 A / 3 mm, +4 A at 5 mm lifts a corner, −4 A at 1 mm
releases it), the Taylor expansion of F about (i0, c0), and the static rest on stiff landing
stops. Units: SI (m, s, kg, N, A) unless a name says ``_mm``/``_um``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from maglev import EmPmLaw
from maglev.scenarios import ConveyorDesign, conveyor_liftoff, liftoff_model

# Reference magnet and conveyor (docs/model.md, "The reference conveyor"), written out
# independently.
K = 2.4639e-4  # N·m²/A²
I_PM = 9.1  # A
C_PM = 2.4e-3  # m
G = 9.80665  # m/s²
MASS = 280.0  # kg
C0 = 3e-3  # nominal gap [m]
C_LAND = 5e-3  # landing-stop gap [m]
K_STOP = 1.0e7  # stop stiffness per corner [N/m]
HOLD = (3.0, 6.5)  # levitated hold window of the lift-off [s]


def force(i, c):
    """Seed 001 Eq 1 for one whole magnet [N]."""
    return K * (i + I_PM) ** 2 / (c + C_PM) ** 2


def i_equilibrium(mass: float, gap: float = C0) -> float:
    """Current [A] at which one of four magnets carries a quarter of ``mass`` at ``gap``."""
    return math.sqrt(mass * G / 4.0 * (gap + C_PM) ** 2 / K) - I_PM


def window(r, t0: float, t1: float) -> np.ndarray:
    return (r.t >= t0) & (r.t <= t1)


@pytest.fixture(scope="module")
def run_empm():
    return conveyor_liftoff()


@pytest.fixture(scope="module")
def run_linear():
    return conveyor_liftoff(force_law="linear")


# ---- equilibrium current ----------------------------------------------------------------------
@pytest.mark.parametrize("mass", [280.0, 100.0, 200.0, 300.0, 400.0])
def test_equilibrium_current_closed_form(mass):
    expected = i_equilibrium(mass)
    # The closed form does carry the corner (sanity of the oracle itself).
    assert force(expected, C0) == pytest.approx(mass * G / 4.0, rel=1e-12)
    assert EmPmLaw().equilibrium_current(mass * G / 4.0, C0) == pytest.approx(expected, abs=1e-12)
    assert ConveyorDesign(mass=mass).equilibrium_current == pytest.approx(expected, abs=1e-12)


def test_equilibrium_current_reference_value():
    # 280 kg at 3 mm needs slightly less than the PM alone gives: a small negative current.
    i0 = ConveyorDesign().equilibrium_current
    assert i0 == pytest.approx(i_equilibrium(MASS), abs=1e-12)
    assert -0.2 < i0 < 0.0, i0


def test_simulated_levitation_current_is_equilibrium(run_empm):
    r = run_empm
    sel = window(r, *HOLD)
    mean = r.current[sel].mean(axis=0)
    expected = i_equilibrium(MASS)
    assert np.all(np.abs(mean - expected) < 1e-3), (
        f"mean levitated current {mean} A vs closed form {expected:.6f} A"
    )


# ---- gains against finite differences -----------------------------------------------------------
@settings(max_examples=200, deadline=None)
@given(
    i=st.floats(min_value=-8.0, max_value=8.0, allow_nan=False),
    c=st.floats(min_value=0.5e-3, max_value=8e-3, allow_nan=False),
)
def test_gains_match_central_differences(i, c):
    law = EmPmLaw()
    f, k_c, k_i = law.gains(i, c)
    hc = 1e-4 * (c + C_PM)  # truncation error ~ 2 (hc/b)² = 2e-8 relative
    hi = 1e-3  # F is quadratic in i: central difference is exact up to round-off
    k_c_fd = -(law.force(i, c + hc) - law.force(i, c - hc)) / (2.0 * hc)
    k_i_fd = (law.force(i + hi, c) - law.force(i - hi, c)) / (2.0 * hi)
    assert f == pytest.approx(force(i, c), rel=1e-12)
    assert k_c > 0.0 and k_i > 0.0  # sign conventions: k_c = −∂F/∂c, k_i = ∂F/∂i
    assert k_c == pytest.approx(k_c_fd, rel=1e-6)
    assert k_i == pytest.approx(k_i_fd, rel=1e-6)


# ---- seed anchor points -------------------------------------------------------------------------
def test_anchor_four_magnets_at_zero_current_carry_285_4_kgf():
    kgf = 4.0 * EmPmLaw().force(0.0, 3e-3) / G
    assert kgf == pytest.approx(285.4, abs=0.1)


def test_anchor_core_force_at_zero_current_carries_285_4_kgf():
    """The same anchor through the core's segmented magnets: a level body at 3 mm, 0 A,
    no control; the vertical acceleration gives the total magnet force."""
    model, _, _ = liftoff_model()
    ix = {name: k for k, name in enumerate(model.state_names)}
    y = np.array(model.initial_state(), dtype=float)
    y[ix["conveyor.z"]] = -3e-3  # all four gaps 3 mm, all stops free
    ydot = model.derivative(0.5, y, mode_time=0.5)
    total = MASS * (ydot[ix["conveyor.vz"]] + G)
    assert total / G == pytest.approx(285.4, abs=0.1)
    assert total == pytest.approx(4.0 * force(0.0, 3e-3), rel=1e-9)


def test_anchor_plus_4_a_at_5_mm_lifts_a_corner():
    corner_weight = MASS / 4.0 * G
    f = EmPmLaw().force(4.0, 5e-3)
    assert f > corner_weight, f"{f:.1f} N at +4 A, 5 mm vs corner weight {corner_weight:.1f} N"
    assert f == pytest.approx(force(4.0, 5e-3), rel=1e-12)


def test_anchor_minus_4_a_at_1_mm_releases_a_corner():
    corner_weight = MASS / 4.0 * G
    f = EmPmLaw().force(-4.0, 1e-3)
    assert f < corner_weight, f"{f:.1f} N at −4 A, 1 mm vs corner weight {corner_weight:.1f} N"
    assert f == pytest.approx(force(-4.0, 1e-3), rel=1e-12)


# ---- linearised vs nonlinear law ----------------------------------------------------------------
def test_linearised_law_is_the_taylor_expansion():
    i0 = i_equilibrium(MASS)
    lin = EmPmLaw().linearised(i0, C0)
    b0 = C0 + C_PM
    f0 = force(i0, C0)
    assert lin.force(i0, C0) == pytest.approx(f0, rel=1e-12)
    assert lin.k_c == pytest.approx(2.0 * f0 / b0, rel=1e-12)
    assert lin.k_i == pytest.approx(2.0 * K * (i0 + I_PM) / b0**2, rel=1e-12)


def test_linear_and_nonlinear_agree_for_small_excursions():
    i0 = i_equilibrium(MASS)
    law = EmPmLaw()
    lin = law.linearised(i0, C0)
    dc, di = np.meshgrid(np.linspace(-10e-6, 10e-6, 21), np.linspace(-10e-3, 10e-3, 21))
    f_nl = law.force(i0 + di, C0 + dc)
    f_lin = lin.force(i0 + di, C0 + dc)
    rel = np.abs(f_lin - f_nl) / f_nl
    assert rel.max() < 1e-3, f"max relative difference {rel.max():.3e}"
    # Second-order Taylor remainder bound: 3 (Δc/b)² + 4 |Δc Δi|/(b (i+i_pm)) + (Δi/(i+i_pm))².
    b0, a0 = C0 + C_PM, i0 + I_PM
    bound = 3 * (10e-6 / b0) ** 2 + 4 * 10e-6 * 10e-3 / (b0 * a0) + (10e-3 / a0) ** 2
    assert rel.max() < 1.5 * bound, f"max relative difference {rel.max():.3e}, bound {bound:.3e}"


@pytest.mark.parametrize("dc", [2e-3, -2e-3])
def test_linear_and_nonlinear_differ_for_large_excursions(dc):
    i0 = i_equilibrium(MASS)
    law = EmPmLaw()
    lin = law.linearised(i0, C0)
    f_nl = law.force(i0, C0 + dc)
    f_lin = lin.force(i0, C0 + dc)
    rel = abs(f_lin - f_nl) / f_nl
    assert rel > 0.10, f"Δc = {dc * 1e3:+.0f} mm: F_nl {f_nl:.1f} N, F_lin {f_lin:.1f} N"
    # Closed form: F_nl/F0 = (b0/(b0+Δc))², F_lin/F0 = 1 − 2 Δc/b0.
    b0 = C0 + C_PM
    expected = abs((1 - 2 * dc / b0) - (b0 / (b0 + dc)) ** 2) / (b0 / (b0 + dc)) ** 2
    assert rel == pytest.approx(expected, rel=1e-9)


# ---- linear vs nonlinear law in the closed loop --------------------------------------------------
def test_closed_loop_laws_agree_while_levitated(run_empm, run_linear):
    sel = window(run_empm, *HOLD)
    diff = np.abs(run_linear.gap[sel] - run_empm.gap[sel]).max()
    assert diff < 1e-6, f"levitated gaps differ by {diff * 1e6:.3g} um"


def rest_deflection_empm() -> float:
    """Static sink of a corner on its landing stop at 0 A [m]: k δ = m g/4 − F(0, c_land + δ)."""
    from scipy.optimize import brentq

    w = MASS * G / 4.0
    return brentq(lambda d: K_STOP * d - (w - force(0.0, C_LAND + d)), 0.0, 1e-3, xtol=1e-15)


def rest_deflection_linear() -> float:
    """The same sink with the tangent law about (i0, 3 mm): linear in δ, solved directly."""
    i0 = i_equilibrium(MASS)
    b0 = C0 + C_PM
    f0 = force(i0, C0)  # = m g / 4
    k_c = 2.0 * f0 / b0
    k_i = 2.0 * K * (i0 + I_PM) / b0**2
    # k δ = f0 − [f0 − k_c (c_land + δ − c0) + k_i (0 − i0)]
    return (k_c * (C_LAND - C0) + k_i * i0) / (K_STOP - k_c)


def test_closed_loop_laws_differ_on_the_stops(run_empm, run_linear):
    """Resting on the stops at 0 A (t < 1 s and the start of the ramp) the tangent law,
    extrapolated 2 mm from its operating point, underestimates the PM force by ~190 N per
    corner, so the stops sink further: a difference of ~19 µm that the closed form predicts."""
    sel = window(run_empm, 0.2, 1.0)
    g_nl = run_empm.gap[sel]
    g_lin = run_linear.gap[sel]
    exp_nl = C_LAND + rest_deflection_empm()
    exp_lin = C_LAND + rest_deflection_linear()
    assert np.abs(g_nl - exp_nl).max() < 1e-9, f"{g_nl.max() * 1e3:.7f} vs {exp_nl * 1e3:.7f} mm"
    assert np.abs(g_lin - exp_lin).max() < 1e-9, (
        f"{g_lin.max() * 1e3:.7f} vs {exp_lin * 1e3:.7f} mm"
    )
    ramp = window(run_empm, 1.0, 3.0)
    diff = np.abs(run_linear.gap[ramp] - run_empm.gap[ramp]).max()
    assert diff > 10e-6, f"gaps differ by only {diff * 1e6:.3f} um over 1–3 s"
    assert diff == pytest.approx(exp_lin - exp_nl, rel=1e-3), (
        f"max gap difference over 1–3 s {diff * 1e6:.3f} um, "
        f"closed form on the stops {(exp_lin - exp_nl) * 1e6:.3f} um"
    )


def test_closed_loop_laws_in_flight_during_the_ramp(run_empm, run_linear):
    """In flight the two laws differ only while the magnet force departs from the weight.

    At constant force F = m g/4 the EM-PM law's current is *linear* in the gap,
    i = sqrt(F/K)(c + c_pm) − i_pm, and so is the tangent law's iso-force line, with the same
    slope k_c/k_i = (i0 + i_pm)/(c0 + c_pm): on the constant-velocity part of the ramp both
    laws ask for the same current and the gaps coincide. They differ during the lift-off
    transient right after leaving the stops (accelerating, F ≠ m g).
    """
    lifted = min(e.time for e in run_empm.events if e.kind == "liftoff")
    transient = window(run_empm, lifted, lifted + 0.2)
    steady = window(run_empm, 1.6, 1.95)
    d_transient = np.abs(run_linear.gap[transient] - run_empm.gap[transient]).max()
    d_steady = np.abs(run_linear.gap[steady] - run_empm.gap[steady]).max()
    assert d_transient > 1e-6, f"lift-off transient: gaps differ by {d_transient * 1e6:.3f} um"
    assert d_steady < 1e-8, f"constant-velocity ramp: gaps differ by {d_steady * 1e6:.3g} um"
    # The iso-force line itself: at constant velocity F = m g/4, so the current is the closed
    # form at each gap (whatever the controller's gains and the driver's lag).
    i_iso = math.sqrt(MASS * G / 4.0 / K) * (run_empm.gap[steady] + C_PM) - I_PM
    i_sim = run_empm.current[steady]
    assert np.abs(i_sim - i_iso).max() < 1e-6, f"{np.abs(i_sim - i_iso).max():.3e} A"
