"""Least-squares force-law fits (maglev.fitting) on synthetic tables of known parameters, with
seeded noise, and on the shipped EM-PM conveyor table.

Truths used here: the parameters that generated each synthetic table; a Monte Carlo of
independent noisy tables (seeded numpy Generator) for the standard errors; the reference
conveyor law K = 2.4639e-4 N·m²/A², i_pm = 9.1 A, c_pm = 2.4 mm (docs/model.md). Units: SI.
"""

from __future__ import annotations

import numpy as np
import pytest
from maglev import EmPmLaw, LinearLaw
from maglev.fitting import fit_empm, fit_ems, fit_linear
from maglev.magnetics import MU0, ems_u_magnet, load_table

EMPM = np.array([2.4639e-4, 9.1, 2.4e-3])  # K [N·m²/A²], i_pm [A], c_pm [m]
I_AXIS = np.linspace(-5.0, 5.0, 11)  # A
C_AXIS = np.linspace(1e-3, 8e-3, 15)  # m
SIGMA = 5.0  # N, noise of the synthetic forces (≈ 1 % of the 700 N corner load)


def empm_table(p=EMPM):
    return p[0] * (I_AXIS[:, None] + p[1]) ** 2 / (C_AXIS[None, :] + p[2]) ** 2


# ---- EM-PM law ---------------------------------------------------------------------------------
def test_empm_noise_free_table_is_recovered_exactly():
    r = fit_empm(I_AXIS, C_AXIS, empm_table())
    np.testing.assert_allclose(r.values, EMPM, rtol=1e-9)
    assert r.rms < 1e-8
    law = r.law()
    assert isinstance(law, EmPmLaw)
    assert law.k == pytest.approx(EMPM[0], rel=1e-9)


def test_empm_noisy_table_within_three_standard_errors():
    rng = np.random.default_rng(20240611)
    f = empm_table() + rng.normal(0.0, SIGMA, (I_AXIS.size, C_AXIS.size))
    r = fit_empm(I_AXIS, C_AXIS, f)
    z = (r.values - EMPM) / r.stderr
    assert np.all(np.abs(z) < 3.0), r.summary()
    assert r.rms == pytest.approx(SIGMA, rel=0.15)
    assert r.dof == I_AXIS.size * C_AXIS.size - 3
    assert r.residuals.shape == (I_AXIS.size * C_AXIS.size,)
    assert r.covariance.shape == (3, 3)
    np.testing.assert_allclose(np.sqrt(np.diag(r.covariance)), r.stderr)
    assert set(r.parameters) == {"k", "i_pm", "c_pm"}


def test_empm_standard_errors_match_the_monte_carlo_spread():
    """20 independent noisy tables: the spread of the estimates vs the mean reported standard
    error. For 20 samples the sample s.d. scatters by ≈ 16 %; factor 1.5 either way."""
    rng = np.random.default_rng(7)
    est, se = [], []
    for _ in range(20):
        f = empm_table() + rng.normal(0.0, SIGMA, (I_AXIS.size, C_AXIS.size))
        r = fit_empm(I_AXIS, C_AXIS, f)
        est.append(r.values)
        se.append(r.stderr)
    ratio = np.std(est, axis=0, ddof=1) / np.mean(se, axis=0)
    assert np.all((ratio > 1 / 1.5) & (ratio < 1.5)), ratio
    # and the mean estimate is unbiased to within its own standard error (of 20 fits)
    bias = (np.mean(est, axis=0) - EMPM) / (np.mean(se, axis=0) / np.sqrt(20))
    assert np.all(np.abs(bias) < 3.0), bias


def test_empm_scattered_points_and_sigma_weights():
    rng = np.random.default_rng(3)
    i = rng.uniform(-5.0, 5.0, 200)
    c = rng.uniform(1e-3, 8e-3, 200)
    f0 = EMPM[0] * (i + EMPM[1]) ** 2 / (c + EMPM[2]) ** 2
    sigma = 0.01 * f0  # 1 % relative noise: weights matter
    f = f0 + rng.normal(0.0, 1.0, 200) * sigma
    r = fit_empm(i, c, f, sigma=sigma)
    assert np.all(np.abs((r.values - EMPM) / r.stderr) < 3.0), r.summary()
    r_start = fit_empm(i, c, f, sigma=sigma, initial=(2e-4, 8.0, 2e-3))
    np.testing.assert_allclose(r_start.values, r.values, rtol=1e-7)


def test_packaged_empm_conveyor_table_recovers_the_reference_law():
    """The circuit (calibrated to 285.4 kgf at 0 A, 3 mm) is the reference law with linear
    iron; over the seeds' ±5 A at 1–8 mm the fit is within 5 % of K, i_pm and c_pm. Measured:
    K = 2.364e-4 (−4.1 %: the reference K exceeds μ0N²A/4 = 2.356e-4, which no PM and iron
    in series can), i_pm = 9.40 A (+3.3 %), c_pm = 2.46 mm (+2.6 %), rms 5 N. Over the whole
    table the saturation at small gaps and high currents bends the fit (K 2.52e-4, i_pm
    10.6 A, c_pm 3.07 mm, rms 114 N)."""
    t = load_table("empm_conveyor")
    keep_i = np.abs(t["current"]) <= 5.0
    keep_c = t["gap"] >= 1e-3
    r = fit_empm(t["current"][keep_i], t["gap"][keep_c], t["lift"][np.ix_(keep_i, keep_c)])
    np.testing.assert_allclose(r.values, EMPM, rtol=0.05)
    assert r.k == pytest.approx(MU0 * 500**2 * 0.003 / 4.0, rel=0.01)
    assert r.rms < 10.0
    whole = fit_empm(t["current"], t["gap"], t["lift"])
    assert whole.rms > 10.0 * r.rms  # the law's form, not noise, limits the whole-table fit
    assert whole.i_pm > r.i_pm and whole.c_pm > r.c_pm


# ---- EMS law -----------------------------------------------------------------------------------
def test_ems_law_without_and_with_offset():
    i = np.linspace(5.0, 30.0, 6)
    c = np.linspace(6e-3, 14e-3, 9)
    k, c0 = 4.07e-3, 0.3e-3
    rng = np.random.default_rng(11)
    exact = k * (i[:, None] / c[None, :]) ** 2
    noisy = exact + rng.normal(0.0, 20.0, exact.shape)
    r = fit_ems(i, c, noisy)
    assert abs(r.k - k) < 3.0 * r.stderr[0] and r.c0 == 0.0
    assert r.rms == pytest.approx(20.0, rel=0.25)
    shifted = k * i[:, None] ** 2 / (c[None, :] + c0) ** 2 + rng.normal(0.0, 20.0, exact.shape)
    r = fit_ems(i, c, shifted, offset=True)
    assert np.all(np.abs((r.values - [k, c0]) / r.stderr) < 3.0), r.summary()
    law = r.law()
    assert law.i_pm == 0.0 and law.c_pm == pytest.approx(r.c0)


def test_ems_fit_of_the_unsaturated_seed000_range():
    """Below 20 A the seed-000 magnet follows k i²/(c + c0)² with k ≈ μ0N²A/4 and c0 the
    iron's equivalent gap ≈ l_fe A/(2 μ_r A_fe) ≈ 0.03 mm (plus the first signs of saturation)."""
    t = load_table("ems_u_magnet")
    keep = (t["current"] > 0.0) & (t["current"] <= 20.0)
    r = fit_ems(t["current"][keep], t["gap"], t["lift"][keep, :, 0], offset=True)
    k_ideal = MU0 * 450.0**2 * 0.028 * 1.46 / 4.0
    assert r.k == pytest.approx(k_ideal, rel=0.02)
    assert 0.0 < r.c0 < 0.2e-3
    assert r.rms < 0.01 * np.max(t["lift"][keep, :, 0])


# ---- linear law --------------------------------------------------------------------------------
def test_linear_law_recovers_the_tangent_of_the_circuit():
    """Points within ±0.5 A, ±20 µm of (25 A, 10 mm) on the circuit: the plane is the exact
    tangent up to the curvature's share — f0 is high by the mean of ½·∂²F/∂i²·Δi² ≈ 3 N
    (2e-4), the slopes are within 0.2 %."""
    m = ems_u_magnet()
    i0, c0 = 25.0, 10e-3
    i = i0 + np.linspace(-0.5, 0.5, 5)
    c = c0 + np.linspace(-20e-6, 20e-6, 5)
    f = m.forces(i[:, None], c[None, :])[0]
    r = fit_linear(i, c, f, current0=i0, gap0=c0)
    op = m.linearise(i0, c0)
    assert r.f0 == pytest.approx(op.lift, rel=5e-4)
    assert r.k_c == pytest.approx(op.k_c, rel=2e-3)
    assert r.k_i == pytest.approx(op.k_i, rel=2e-3)
    law = r.law()
    assert isinstance(law, LinearLaw) and law.c0 == c0 and law.i0 == i0


def test_linear_law_noisy_within_three_standard_errors():
    rng = np.random.default_rng(5)
    i0, c0 = 25.0, 10e-3
    f0, k_c, k_i = 16e3, 3.2e6, 1.3e3
    i = rng.uniform(20.0, 30.0, 60)
    c = rng.uniform(9e-3, 11e-3, 60)
    f = f0 - k_c * (c - c0) + k_i * (i - i0) + rng.normal(0.0, 50.0, 60)
    r = fit_linear(i, c, f, current0=i0, gap0=c0)
    assert np.all(np.abs((r.values - [f0, k_c, k_i]) / r.stderr) < 3.0), r.summary()


# ---- bad input ---------------------------------------------------------------------------------
@pytest.mark.parametrize("fit", [fit_empm, fit_ems])
def test_mismatched_shapes_name_the_argument(fit):
    with pytest.raises(ValueError, match="force"):
        fit(I_AXIS, C_AXIS, np.ones((3, 4)))
    with pytest.raises(ValueError, match="gap"):
        fit(np.ones(5), np.ones(6) * 1e-3, np.ones(5))


@pytest.mark.parametrize("name", ["current", "gap", "force"])
def test_nan_names_the_argument(name):
    args = {"current": I_AXIS.copy(), "gap": C_AXIS.copy(), "force": empm_table()}
    args[name].flat[3] = np.nan
    with pytest.raises(ValueError, match=name):
        fit_empm(args["current"], args["gap"], args["force"])


def test_too_few_points_and_bad_options_name_the_argument():
    with pytest.raises(ValueError, match="force.*at least 4"):
        fit_empm([1.0, 2.0, 3.0], [1e-3, 2e-3, 3e-3], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="force.*at least 3"):
        fit_ems([1.0, 2.0], [1e-3, 2e-3], [1.0, 2.0], offset=True)
    with pytest.raises(ValueError, match="gap"):
        fit_ems([1.0, 2.0, 3.0], [1e-3, 0.0, 3e-3], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="sigma"):
        fit_empm(I_AXIS, C_AXIS, empm_table(), sigma=np.ones(4))
    with pytest.raises(ValueError, match="sigma"):
        fit_empm(I_AXIS, C_AXIS, empm_table(), sigma=0.0)
    with pytest.raises(ValueError, match="gap0"):
        fit_linear(I_AXIS, C_AXIS, empm_table(), current0=0.0, gap0=0.0)
    with pytest.raises(TypeError, match="offset"):
        fit_ems(I_AXIS, C_AXIS, empm_table(), offset=1)
    with pytest.raises(ValueError, match="every parameter"):
        fit_empm(np.full(10, 2.0), np.full(10, 3e-3), np.full(10, 700.0))
