"""Saturating magnetic-circuit model (maglev.magnetics) against closed forms, finite
differences of its own co-energy, reciprocity, seed 000's linear constants and saturation, and
the shipped force tables against a fresh generation.

Truths used here, none taken from maglev: the unsaturated U-magnet force
F = μ0 N² A i²/(4c²) (A = w·l per pole; Ni = 2cB/μ0 over the two gaps, F = 2·B²A/(2μ0)) and
its linear-iron extension written out below; seed 000's L0, k_i, k_c (Eqs 1–2 definitions);
the lateral forms of the EMS vehicle data sheet (F_y stiffness 2F0/(πw)); an independent
Legendre-transform co-energy with scipy quadrature of the B-H curve; central finite
differences; the EM-PM law K (i + i_pm)²/(c + c_pm)² of the reference conveyor. Units: SI
(m, A, N, Wb, T).
"""

from __future__ import annotations

import importlib.resources
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from maglev import EmPmLaw, InvalidParameterError
from maglev.magnetics import (
    MU0,
    BrauerBH,
    ExponentialSumBH,
    UCoreMagnet,
    empm_conveyor_magnet,
    ems_u_magnet,
    generate_table,
    load_table,
    shipped_table,
)
from scipy.integrate import quad

G = 9.80665  # m/s²
N, W, L = 450.0, 0.028, 1.46  # seed-000 class magnet (EMS vehicle data sheet)
A = W * L  # one pole face [m²]


def unsaturated(i, c, n=N, area=A):
    """μ0 N² A i²/(4c²): ideal iron, two gaps in series, no leakage effect on force."""
    return MU0 * n * n * area * i * i / (4.0 * c * c)


def linear_iron_force(m: UCoreMagnet, i, c):
    """Force at y = 0 with the iron at its initial permeability μ_i (derived by hand):
    Φ = M/(1/P_t + R_s), u = Φ/P_t, F = (u²/2)·μ0A/(2c²) with P_t = μ0A/(2c) + P_σ and
    R_s = l_fe/(μ_i A_fe) + R_pm, which gives μ0 A M² / (4 [c(1 + P_σ R_s) + μ0 A R_s/2]²)."""
    mu_i = MU0 + sum(b / h for b, h in zip(m.bh.b_k, m.bh.h_k, strict=True))
    r_s = m.iron_length / (mu_i * m.iron_area) + m.pm_reluctance
    p_sigma = m.leakage_permeance
    area = m.pole_area
    mmf = m.turns * i + m.pm_mmf
    return MU0 * area * mmf**2 / (4.0 * (c * (1.0 + p_sigma * r_s) + MU0 * area * r_s / 2.0) ** 2)


def central(f, x, h):
    return (f(x + h) - f(x - h)) / (2.0 * h)


# ---- B-H curves --------------------------------------------------------------------------------
def test_default_bh_curve_values_of_the_data_sheet():
    b = ExponentialSumBH().b([1e3, 3e3, 1e4])
    np.testing.assert_allclose(b, [1.37, 1.54, 1.75], atol=0.005)


def test_brauer_knee_is_where_the_reluctivity_reaches_one_over_mu0():
    bh = BrauerBH()
    bk = bh.b_knee
    assert bk == pytest.approx(1.96, abs=0.01)
    inner = bh.k1 * math.exp(bh.k2 * bk * bk) * (1.0 + 2.0 * bh.k2 * bk * bk) + bh.k3
    assert inner == pytest.approx(1.0 / MU0, rel=1e-10)
    # continuous value and slope across the knee; slope μ0 beyond
    db = 1e-7
    h_lo, h_hi = bh.h(bk - db), bh.h(bk + db)
    assert (h_hi - h_lo) / (2 * db) == pytest.approx(1.0 / MU0, rel=1e-5)
    assert (bh.b(3e5) - bh.b(2e5)) == pytest.approx(MU0 * 1e5, rel=1e-9)


@settings(max_examples=100, deadline=None)
@given(h=st.floats(min_value=-2e5, max_value=2e5, allow_nan=False))
def test_bh_curves_invert_and_are_odd_and_increasing(h):
    for bh in (ExponentialSumBH(), BrauerBH()):
        b = bh.b(h)
        assert bh.h(b) == pytest.approx(h, rel=1e-10, abs=1e-9)
        assert bh.b(-h) == -b
        assert bh.b(h + 1.0 + abs(h) * 1e-3) > b


def test_bh_curve_bad_parameters_name_them():
    with pytest.raises(ValueError, match="b_k"):
        ExponentialSumBH(b_k=(1.0, 0.5))
    with pytest.raises(ValueError, match=r"h_k\[1\]"):
        ExponentialSumBH(h_k=(100.0, -1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="k2"):
        BrauerBH(k2=0.0)
    with pytest.raises(TypeError, match="bh"):
        UCoreMagnet(bh="steel")


# ---- unsaturated limits -------------------------------------------------------------------------
@pytest.mark.parametrize("c", [6e-3, 10e-3, 14e-3])
def test_low_current_force_is_the_linear_iron_closed_form(c):
    m = ems_u_magnet()
    i = np.array([1e-3, 1e-2])  # H ≲ 1 A/m: the curve is linear to 1e-5 there
    np.testing.assert_allclose(m.forces(i, c)[0], linear_iron_force(m, i, c), rtol=1e-5)


@pytest.mark.parametrize("c", [6e-3, 10e-3, 14e-3])
def test_low_current_force_is_the_ideal_u_magnet_closed_form(c):
    """Against μ0N²Ai²/(4c²): the iron (μ_r ≈ 7670, 0.4 m, 0.957 of the pole area) adds
    l_fe A/(μ_r A_fe) ≈ 0.055 mm to the two gaps' 2c, and carries the leakage flux too, so at
    c = 6 mm the force is 1.0 % low (0.6 % at 10 mm); with a vanishing iron path the closed
    form is exact."""
    i = 0.01
    m = ems_u_magnet()
    rel = m.forces(i, c)[0] / unsaturated(i, c) - 1.0
    assert -0.012 < rel < 0.0
    ideal = ems_u_magnet(iron_length=1e-12)
    assert ideal.forces(i, c)[0] == pytest.approx(unsaturated(i, c), rel=1e-9)
    assert ideal.unsaturated_lift(i, c) == pytest.approx(unsaturated(i, c), rel=1e-14)


def test_u_magnet_closed_form_factor_from_the_two_gap_circuit():
    """Ni = 2cB/μ0 across the two gaps and F = 2·B²A/(2μ0) (two poles) is μ0N²Ai²/(4c²)."""
    i, c = 0.01, 10e-3
    b = MU0 * N * i / (2.0 * c)
    ideal = ems_u_magnet(iron_length=1e-12, leakage_ratio=0.0)
    s = ideal.solve(i, c)
    assert s.gap_flux_density == pytest.approx(b, rel=1e-9)
    assert s.lift == pytest.approx(2.0 * b * b * A / (2.0 * MU0), rel=1e-9)


def test_seed000_linear_constants_at_its_operating_point():
    """Seed 000 Eqs 1–2 define L0 = μ0N²A/(2c0), k_i = μ0N²A i0/(2c0²), k_c = μ0N²A i0²/(2c0³)
    (A = one pole face; these are the tangents of μ0N²Ai²/(4c²)). At its operating point
    (16 kN: i0 = 25 A, c0 = 10 mm) the circuit is 1–2.5 % below them: the iron runs at 0.88 T
    and its reluctance and saturation take that share of the mmf. The seed's L0 has no leakage:
    the coil also links the leakage flux, L = L0·(1 + 0.2) less the iron's share."""
    i0, c0 = 25.0, 10e-3
    m = ems_u_magnet()
    op = m.linearise(i0, c0)
    l0 = MU0 * N * N * A / (2.0 * c0)
    k_i = MU0 * N * N * A * i0 / (2.0 * c0**2)
    k_c = MU0 * N * N * A * i0**2 / (2.0 * c0**3)
    assert op.lift == pytest.approx(unsaturated(i0, c0), rel=0.015)
    assert op.k_i == pytest.approx(k_i, rel=0.025)
    assert op.k_c == pytest.approx(k_c, rel=0.03)
    assert op.inductance == pytest.approx(l0 * (1.0 + m.leakage_ratio), rel=0.025)
    # Eq 2's back-EMF coefficient k_c/k_i = i0/c0 is −(∂ψ/∂c)/L for a leak-free magnet only:
    # with the leakage permeance in the inductance it is smaller by 1/(1 + leakage ratio).
    assert k_c / k_i == pytest.approx(i0 / c0, rel=1e-12)
    back_emf = -op.dpsi_dc / op.inductance
    assert back_emf == pytest.approx(i0 / c0 / (1.0 + m.leakage_ratio), rel=0.01)
    leak_free = ems_u_magnet(leakage_ratio=0.0, iron_length=1e-12).linearise(1e-2, c0)
    assert -leak_free.dpsi_dc / leak_free.inductance == pytest.approx(1e-2 / c0, rel=1e-9)
    assert leak_free.k_c / leak_free.k_i == pytest.approx(1e-2 / c0, rel=1e-9)
    assert leak_free.inductance == pytest.approx(l0, rel=1e-9)


def test_flank_fringing_against_its_closed_form_and_the_seed_eq4_term():
    """P_fringe = 2(μ0 l/π) ln(1 + π h/c) per pole adds 2hc/(w(c + πh)) to the unsaturated
    lift; for tall flanks (h ≫ c) that is the 2c/(πw) of seed 000 Eq 4."""
    i, c = 0.01, 10e-3
    for h in (5e-3, 50e-3, 10.0):
        m = ems_u_magnet(fringe_height=h, iron_length=1e-12)
        expected = unsaturated(i, c) * (1.0 + 2.0 * h * c / (W * (c + math.pi * h)))
        assert m.forces(i, c)[0] == pytest.approx(expected, rel=1e-9)
    tall = ems_u_magnet(fringe_height=1e3, iron_length=1e-12)
    ratio = tall.forces(i, c)[0] / unsaturated(i, c)
    assert ratio == pytest.approx(1.0 + 2.0 * c / (math.pi * W), rel=1e-6)


def test_empm_circuit_with_linear_iron_is_the_empm_law():
    """A PM (mmf F_pm, reluctance R_pm) in series: K = μ0N²A/4, i_pm = F_pm/N,
    c_pm = h_m A/(2 μ_rec A_pm) — the law of seed 001 Eq 1."""
    m = empm_conveyor_magnet(iron_length=1e-12)
    k = MU0 * 500.0**2 * 0.150 * 0.020 / 4.0
    i_pm = m.pm_remanence * 5e-3 / (MU0 * 1.05) / 500.0
    c_pm = 5e-3 / (2.0 * 1.05)
    law = EmPmLaw(k=k, i_pm=i_pm, c_pm=c_pm)
    i = np.array([-4.0, -1.0, 0.0, 0.05, 2.0])[:, None]
    c = np.array([1e-3, 3e-3, 5e-3])[None, :]
    # with a vanishing iron path the B-H curve drops out: the circuit is linear
    np.testing.assert_allclose(m.forces(i, c)[0], law.force(i, c), rtol=1e-9)
    assert m.pm_current == pytest.approx(i_pm, rel=1e-12)


def test_empm_conveyor_anchor_285_kgf_at_zero_current_and_3_mm():
    m = empm_conveyor_magnet()
    assert 4.0 * m.forces(0.0, 3e-3)[0] / G == pytest.approx(285.4, abs=0.1)
    # i_pm ≈ 9.3 A and c_pm ≈ 2.4 mm: the PM's calibrated remanence and its thickness
    assert m.pm_current == pytest.approx(9.3, abs=0.05)
    # the seeds' +4 A at 5 mm lifts a 280 kg corner share; −4 A at 1 mm releases it
    assert m.forces(4.0, 5e-3)[0] > 280.0 / 4.0 * G
    assert m.forces(-4.0, 1e-3)[0] < 280.0 / 4.0 * G


# ---- saturation ---------------------------------------------------------------------------------
def test_saturation_of_the_seed000_magnet_60_kN_at_55_A_10_mm():
    m = ems_u_magnet()
    f = m.forces(55.0, 10e-3)[0]
    assert f == pytest.approx(60e3, rel=0.05)
    assert f == pytest.approx(60e3, rel=0.002)  # calibrated (iron area 0.957·w·l)
    # well below the unsaturated 78.7 kN, and its current gain a fraction of 2F/i
    assert f < 0.8 * unsaturated(55.0, 10e-3)
    op = m.linearise(55.0, 10e-3)
    assert op.k_i < 0.5 * 2.0 * f / 55.0
    assert m.solve(55.0, 10e-3).iron_flux_density == pytest.approx(1.7, abs=0.05)


# ---- one co-energy: forces, flux linkage, reciprocity -------------------------------------------
POINTS = [  # (i [A], c [m], y [m]): linear, nominal, saturated, far offset
    (5.0, 8e-3, 15e-3),
    (25.0, 10e-3, 5e-3),
    (40.0, 14e-3, 2.5e-3),
    (55.0, 6e-3, 10e-3),
]


def legendre_coenergy(m: UCoreMagnet, i, c, y):
    """W′ = M Φ − W with M = N i + F_pm and the stored energy
    W = Φ²(1/P_t + R_pm)/2 + l_fe A_fe ∫0^B H dB (scipy quadrature of the B-H curve)."""
    s = m.solve(i, c, y)
    phi = float(s.flux)
    b = float(s.iron_flux_density)
    p_t = phi / float(s.air_mmf)
    iron = quad(lambda x: float(m.bh.h(x)), 0.0, b, epsabs=0.0, epsrel=1e-13, limit=200)[0]
    w = phi * phi * (1.0 / p_t + m.pm_reluctance) / 2.0 + m.iron_length * m.iron_area * iron
    return (m.turns * i + m.pm_mmf) * phi - w


@pytest.mark.parametrize(("i", "c", "y"), POINTS)
def test_quadrature_coenergy_equals_the_legendre_transform(i, c, y):
    m = ems_u_magnet()
    assert m.coenergy(i, c, y) == pytest.approx(legendre_coenergy(m, i, c, y), rel=1e-9)


@pytest.mark.parametrize(("i", "c", "y"), POINTS)
def test_forces_and_flux_linkage_are_derivatives_of_the_coenergy(i, c, y):
    """F_z = −∂W′/∂c, F_y = ∂W′/∂y, ψ = ∂W′/∂i by central differences of the quadrature
    co-energy; h = 1 µm (0.4 A for i): truncation (h/c)² ≲ 1e-7, measured ≤ 3e-8."""
    m = ems_u_magnet()
    h = 1e-6
    fz, fy = m.forces(i, c, y)
    assert -central(lambda x: m.coenergy(i, x, y), c, h) == pytest.approx(fz, rel=1e-7)
    assert central(lambda x: m.coenergy(i, c, x), y, h) == pytest.approx(fy, rel=1e-7)
    psi = central(lambda x: m.coenergy(x, c, y), i, 1e-3)
    assert psi == pytest.approx(m.flux_linkage(i, c, y), rel=1e-7)


@pytest.mark.parametrize(("i", "c", "y"), POINTS)
@pytest.mark.parametrize("bh", [ExponentialSumBH(), BrauerBH()], ids=["expsum", "brauer"])
def test_reciprocity_of_lift_guidance_and_flux_linkage(i, c, y, bh):
    """∂F_y/∂c = −∂F_z/∂y and ∂F_z/∂i = −∂ψ/∂c, ∂F_y/∂i = ∂ψ/∂y, by central differences of the
    computed forces and flux linkage (none of the model's analytic tangents is used).

    Tolerance 1e-6 relative. Measured with h = 1 µm: ≤ 6e-8 on the default curve and 3.7e-7
    on Brauer's at 1.85 T (55 A, 6 mm), where exp(k2 B²) bends sharply; both fall 100× for a
    10× smaller h, so they are the differences' truncation error, not an inconsistency. With
    the h = 0.3 µm used here that is ≤ 4e-8; round-off (16 ulp of F over 2h) is ~1e-9. A
    force pair not from one co-energy misses by far more (see the next test)."""
    m = ems_u_magnet(bh=bh)
    h, hi = 3e-7, 1e-3

    def fz(i_, c_, y_):
        return m.forces(i_, c_, y_)[0]

    def fy(i_, c_, y_):
        return m.forces(i_, c_, y_)[1]

    def psi(i_, c_, y_):
        return m.flux_linkage(i_, c_, y_)

    dfy_dc = central(lambda x: fy(i, x, y), c, h)
    dfz_dy = central(lambda x: fz(i, c, x), y, h)
    assert dfy_dc == pytest.approx(-dfz_dy, rel=1e-6)
    dfz_di = central(lambda x: fz(x, c, y), i, hi)
    dpsi_dc = central(lambda x: psi(i, x, y), c, h)
    assert dfz_di == pytest.approx(-dpsi_dc, rel=1e-6)
    dfy_di = central(lambda x: fy(x, c, y), i, hi)
    dpsi_dy = central(lambda x: psi(i, c, x), y, h)
    assert dfy_di == pytest.approx(dpsi_dy, rel=1e-6)
    # and the analytic tangent agrees with all of them
    op = m.linearise(i, c, y)
    assert op.dfz_dy == pytest.approx(dfz_dy, rel=1e-6)
    assert op.k_i == pytest.approx(dfz_di, rel=1e-6)
    assert op.dpsi_dc == pytest.approx(dpsi_dc, rel=1e-6)
    assert op.dpsi_dy == pytest.approx(dpsi_dy, rel=1e-6)
    assert op.k_c == pytest.approx(-central(lambda x: fz(i, x, y), c, h), rel=1e-6)
    assert op.k_y == pytest.approx(-central(lambda x: fy(i, c, x), y, h), rel=1e-6)
    assert op.inductance == pytest.approx(central(lambda x: psi(x, c, y), i, hi), rel=1e-6)


def test_reciprocity_check_detects_forces_not_from_one_coenergy():
    """Negative control: guidance from the unsaturated F0 of the data sheet's lateral forms with
    the circuit's saturating lift misses reciprocity by 1 % (linear range, the iron's
    reluctance) to 3 % at nominal load and 14× at 55 A, 6 mm — far beyond the 1e-6 above."""
    m = ems_u_magnet()

    def guidance_unsaturated(i, c, y):
        return -m.unsaturated_lift(i, c) * 2.0 * c / (math.pi * W) * np.arctan(y / c)

    for i, c, y in POINTS:
        dfy_dc = central(lambda x, i=i, y=y: guidance_unsaturated(i, x, y), c, 3e-7)
        dfz_dy = central(lambda x, i=i, c=c: m.forces(i, c, x)[0], y, 3e-7)
        assert abs(dfy_dc + dfz_dy) > 5e-3 * abs(dfz_dy)


def test_reciprocity_with_pm_leakage_and_fringing():
    m = empm_conveyor_magnet(leakage_ratio=0.3, fringe_height=5e-3)
    i, c, y, h = 6.0, 1.5e-3, 4e-3, 1e-7
    dfy_dc = central(lambda x: m.forces(i, x, y)[1], c, h)
    dfz_dy = central(lambda x: m.forces(i, c, x)[0], y, h)
    assert dfy_dc == pytest.approx(-dfz_dy, rel=1e-6)
    assert m.coenergy(i, c, y) == pytest.approx(legendre_coenergy(m, i, c, y), rel=1e-9)
    assert -central(lambda x: m.coenergy(i, x, y), c, h) == pytest.approx(
        m.forces(i, c, y)[0], rel=1e-6
    )


# ---- lateral offset ----------------------------------------------------------------------------
@settings(max_examples=60, deadline=None)
@given(
    i=st.floats(min_value=0.5, max_value=55.0),
    c=st.floats(min_value=6e-3, max_value=14e-3),
    y=st.floats(min_value=1e-5, max_value=15e-3),
)
def test_guidance_is_odd_and_restoring_lift_even_and_falling(i, c, y):
    m = ems_u_magnet()
    fz, fy = m.forces(i, c, np.array([-y, 0.0, y, 1.05 * y]))
    assert fy[1] == 0.0
    assert fy[0] == pytest.approx(-fy[2], rel=1e-12)
    assert fy[2] < 0.0  # restoring: pushes the magnet back towards y = 0
    assert fz[0] == pytest.approx(fz[2], rel=1e-12)
    assert fz[1] > fz[2] > fz[3]


@pytest.mark.parametrize("i", [0.01, 25.0, 55.0])
def test_guidance_stiffness_at_zero_offset_is_2F0_over_pi_w(i):
    """Data sheet: k_y = 2F0/(πw) at y = 0. Exact at any saturation in this circuit (∂P/∂y = 0
    at y = 0, so the flux does not change to first order); unsaturated F0 = μ0N²Ai²/(4c²)."""
    c = 10e-3
    m = ems_u_magnet()
    f0 = m.forces(i, c)[0]
    k_fd = -central(lambda x: m.forces(i, c, x)[1], 0.0, 1e-6)
    assert k_fd == pytest.approx(2.0 * f0 / (math.pi * W), rel=1e-7)
    assert m.linearise(i, c).k_y == pytest.approx(2.0 * f0 / (math.pi * W), rel=1e-12)
    if i < 1.0:
        assert k_fd == pytest.approx(2.0 * unsaturated(i, c) / (math.pi * W), rel=0.01)


def test_unsaturated_lateral_forms_of_the_data_sheet():
    """F_z = F0[1 − (2y/(πw))·atan(y/c)], F_y = −F0·(2c/(πw))·atan(y/c) (ideal iron)."""
    m = ems_u_magnet(iron_length=1e-12)
    i, c = 0.01, 8e-3
    y = np.linspace(-15e-3, 15e-3, 13)
    f0 = unsaturated(i, c)
    fz, fy = m.forces(i, c, y)
    np.testing.assert_allclose(fz, f0 * (1 - 2 * y / (math.pi * W) * np.arctan(y / c)), rtol=1e-9)
    np.testing.assert_allclose(
        fy, -f0 * 2 * c / (math.pi * W) * np.arctan(y / c), rtol=1e-9, atol=1e-12 * f0
    )


# ---- monotonicity (hypothesis) -----------------------------------------------------------------
@settings(max_examples=80, deadline=None)
@given(
    i=st.floats(min_value=0.01, max_value=60.0),
    di=st.floats(min_value=0.01, max_value=20.0),
    c=st.floats(min_value=3e-3, max_value=20e-3),
    dc=st.floats(min_value=1e-5, max_value=5e-3),
    y=st.floats(min_value=0.0, max_value=15e-3),
)
def test_lift_and_flux_rise_with_current_and_fall_with_gap(i, di, c, dc, y):
    m = ems_u_magnet()
    f = m.forces(np.array([i, i + di, i]), np.array([c, c, c + dc]), y)[0]
    psi = m.flux_linkage(np.array([i, i + di, i]), np.array([c, c, c + dc]), y)
    assert f[1] > f[0] > f[2] > 0.0
    assert psi[1] > psi[0] > psi[2] > 0.0


@settings(max_examples=60, deadline=None)
@given(
    i=st.floats(min_value=-9.0, max_value=10.0),
    di=st.floats(min_value=0.01, max_value=5.0),
    c=st.floats(min_value=0.5e-3, max_value=8e-3),
    dc=st.floats(min_value=1e-5, max_value=2e-3),
)
def test_empm_lift_rises_with_current_above_the_pm_cancelling_current(i, di, c, dc):
    m = empm_conveyor_magnet()
    f = m.forces(np.array([i, i + di, i]), np.array([c, c, c + dc]))[0]
    assert f[1] > f[0]
    assert f[2] < f[0]


# ---- tables ------------------------------------------------------------------------------------
def test_generate_table_keys_shapes_and_provenance():
    m = ems_u_magnet()
    i = np.array([0.0, 20.0, 40.0])
    c = np.array([6e-3, 10e-3])
    y = np.array([0.0, 5e-3, 10e-3, 15e-3])
    t = generate_table(m, current=i, gap=c, lateral=y)
    assert set(t) == {"current", "gap", "lateral", "lift", "guidance", "flux_linkage", "provenance"}
    assert t["lift"].shape == t["guidance"].shape == t["flux_linkage"].shape == (3, 2, 4)
    fz, fy = m.forces(20.0, 10e-3, 5e-3)
    assert t["lift"][1, 1, 1] == fz and t["guidance"][1, 1, 1] == fy
    assert t["provenance"].startswith("generated by maglev.magnetics")
    for text in ("turns=450.0", "iron_area=", "ExponentialSumBH(h_k=(101.2", "lateral 0..15 mm"):
        assert text in t["provenance"]
    flat = generate_table(m, current=i, gap=c)
    assert flat["lateral"] is None and flat["guidance"] is None
    assert flat["lift"].shape == (3, 2)
    np.testing.assert_array_equal(flat["lift"], t["lift"][:, :, 0])


@pytest.mark.parametrize("name", ["ems_u_magnet", "empm_conveyor"])
def test_shipped_tables_equal_a_fresh_generation(name):
    path = importlib.resources.files("maglev") / "data" / f"{name}.npz"
    assert path.is_file()
    with np.load(path, allow_pickle=False) as z:
        keys = set(z.files)
        assert z["provenance"].shape == ()
    shipped = load_table(name)
    fresh = shipped_table(name)
    assert shipped["provenance"] == fresh["provenance"]
    for key in ("current", "gap", "lateral", "lift", "guidance", "flux_linkage"):
        if fresh[key] is None:
            assert key not in keys and shipped[key] is None
        else:
            np.testing.assert_allclose(shipped[key], fresh[key], rtol=1e-12, atol=0.0)


def test_shipped_tables_cover_the_seed_grids():
    ems = load_table("ems_u_magnet")
    assert ems["current"][[0, -1]].tolist() == [0.0, 55.0]
    np.testing.assert_allclose(ems["gap"][[0, -1]], [6e-3, 14e-3])
    np.testing.assert_allclose(ems["lateral"][[0, -1]], [0.0, 15e-3])
    k_i = int(np.flatnonzero(ems["current"] == 55.0)[0])
    k_c = int(np.argmin(np.abs(ems["gap"] - 10e-3)))
    assert ems["lift"][k_i, k_c, 0] == pytest.approx(60e3, rel=0.05)
    assert np.all(ems["guidance"][:, :, 0] == 0.0) and np.all(ems["guidance"][1:, :, 1:] < 0.0)
    conv = load_table("empm_conveyor")
    assert conv["current"][[0, -1]].tolist() == [-10.0, 10.0]
    np.testing.assert_allclose(conv["gap"][[0, -1]], [0.5e-3, 8e-3])
    assert conv["lateral"] is None and conv["guidance"] is None


# ---- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"current": 1.0, "gap": 0.0}, "gap"),
        ({"current": 1.0, "gap": -1e-3}, "gap"),
        ({"current": float("nan"), "gap": 1e-2}, "current"),
        ({"current": 1.0, "gap": 1e-2, "lateral": 0.03}, "lateral"),
        ({"current": 1.0, "gap": [1e-2, float("inf")]}, "gap"),
    ],
)
def test_bad_operating_points_name_the_argument(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name):
        ems_u_magnet().solve(**kwargs)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("turns", 0.0),
        ("pole_width", -1.0),
        ("iron_length", float("nan")),
        ("iron_area", 0.0),
        ("leakage_ratio", -0.1),
        ("fringe_height", -1e-3),
        ("pm_recoil_permeability", 0.5),
    ],
)
def test_bad_magnet_parameters_name_them(field, value):
    with pytest.raises(ValueError, match=field):
        UCoreMagnet(**{field: value})


def test_bad_table_requests_name_the_argument():
    m = ems_u_magnet()
    with pytest.raises(ValueError, match="gap"):
        generate_table(m, current=[0.0, 1.0], gap=[1e-2, 5e-3])
    with pytest.raises(ValueError, match="current"):
        generate_table(m, current=[1.0], gap=[5e-3, 1e-2])
    with pytest.raises(TypeError, match="magnet"):
        generate_table("magnet", current=[0.0, 1.0], gap=[5e-3, 1e-2])
    with pytest.raises(ValueError, match="name"):
        load_table("nonexistent")
    with pytest.raises(ValueError, match="nodes"):
        m.coenergy(1.0, 1e-2, nodes=1)
