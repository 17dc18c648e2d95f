"""Regression tests of the fuzz findings F3-F10 (tests/fuzz, issue #9 item 4): each
reproducer is now refused with an InvalidParameterError naming the user's parameter, or
returns a finite, bounded value, and issues no NumPy/SciPy warning (pytest runs with
filterwarnings = error, so a stray RuntimeWarning fails these tests by itself)."""

from __future__ import annotations

import math
import re

import maglev
import numpy as np
import pytest
from maglev import InvalidParameterError
from maglev import guideway as gw
from maglev.guideway import balancing_cant
from maglev.guideway.irregularity import MAX_CHORD, MAX_VERSINE_BOUND
from maglev.scenarios import ConveyorDesign
from maglev.tables import ForceTable

G = 9.80665


def refused(call, name: str, *fragments: str) -> str:
    """The message of the InvalidParameterError that ``call()`` raises; it must start with
    ``name = `` or ``name[`` (the standard format) and contain each fragment."""
    with pytest.raises(InvalidParameterError) as info:
        call()
    message = str(info.value)
    assert re.match(rf"{re.escape(name)}(\[\d+\])? = ", message), message
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return message


# ---- F3: balancing_cant's array path --------------------------------------------------------
@pytest.mark.parametrize(
    ("curvature", "speed", "name"),
    [
        (["a"], 10.0, "curvature"),
        ({}, 10.0, "curvature"),
        (None, 1.0, "curvature"),
        (1 + 0j, True, "curvature"),
        (0.01, True, "speed"),
        ([0.01, -0.01], [], "speed"),
        ([1.0, [2.0]], 1.0, "curvature"),
        (0.0547, np.array([0.0, 1e300]), "speed[1]"),
    ],
)
def test_f3_balancing_cant_refuses_bad_arguments_by_name(curvature, speed, name):
    refused(lambda: balancing_cant(curvature, speed), name)


def test_f3_balancing_cant_bounds_speed_and_gravity_up_front():
    refused(lambda: balancing_cant([0.01, -0.01], 101.0, gravity=5e-324), "gravity", "0.1")
    refused(lambda: balancing_cant(0.01, 1e3 + 1.0), "speed", "1000")
    # in range, the array path is the scalar formula element by element
    k = np.array([1 / 800, -1 / 800, 0.0])
    np.testing.assert_allclose(balancing_cant(k, 1e3, gravity=0.1), -np.arctan(k * 1e7), rtol=1e-15)
    assert balancing_cant(1 / 800, np.int64(20)) == pytest.approx(-math.atan(400 / 800 / G))
    assert isinstance(balancing_cant(np.array(0.01), 10.0), float)


def test_f3_a_curvature_beyond_the_float_range_of_k_v2_gives_the_limit_without_a_warning():
    phi = balancing_cant(np.array([1.7e308, -1.7e308, 0.01]), 100.0)
    assert phi[0] == -math.pi / 2 and phi[1] == math.pi / 2
    assert phi[2] == pytest.approx(-math.atan(0.01 * 1e4 / G), rel=1e-15)


# ---- F4: a psd that is not callable -------------------------------------------------------
def test_f4_variances_refuse_a_psd_that_is_not_callable():
    refused(lambda: gw.band_variance(None, (1.0, 5.0)), "psd", "callable")
    refused(lambda: gw.versine_variance(1e-8, 1.0, (1.0, 5.0)), "psd", "callable")
    refused(lambda: gw.band_variance(lambda w: math.nan, (1.0, 5.0)), "psd", "finite")


# ---- F5: corner PSDs at extreme corners and wavenumbers -------------------------------------
@pytest.mark.parametrize("form", [gw.CornerPsd, gw.GermanPsd, gw.RailPsd])
@pytest.mark.parametrize("omega_c", [1e300, 1e-300, 2e6])
def test_f5_corner_wavenumbers_are_bounded_by_name(form, omega_c):
    refused(lambda: form(A=1e-9, omega_c=omega_c), "omega_c", "1e+06 rad/m")


@pytest.mark.parametrize("form", [gw.CornerPsd, gw.GermanPsd, gw.RailPsd])
def test_f5_corner_levels_are_bounded_by_name(form):
    refused(lambda: form(A=1e300), "A", "<= 1 m·rad")


def test_f5_psds_are_finite_at_huge_wavenumbers_without_a_warning():
    for psd in (gw.CornerPsd(), gw.GermanPsd(), gw.RailPsd(), gw.PowerLawPsd()):
        s = psd(np.array([1e300, 1e154, 1.0]))
        assert np.all(np.isfinite(s)) and s[0] == 0.0 and s[2] > 0.0
    # the smallest corner keeps S(0) = A/Ω_c² finite (was inf from Ω_c² = 0)
    assert gw.CornerPsd(A=1.9e-8, omega_c=1e-6)(0.0) == pytest.approx(1.9e4, rel=1e-12)
    assert math.isfinite(gw.GermanPsd(A=1.0, omega_c=1e6, omega_r=1e-6).variance((1e-300, 1e300)))


# ---- F6: TabulatedPsd's arrays ---------------------------------------------------------------
@pytest.mark.parametrize(
    ("wavenumber", "S", "name"),
    [
        ([0.01, 1.26, 1.78], [1e-5, 1e-6, [1.0]], "S"),
        ([0.01, 1.26, 1.78], [1e-5, 1e-6, 1 + 0j], "S"),
        ([0.01, 1.26, 1.78], [1e-5, 1e-6, "1"], "S"),
        ([True, 1.26], [1e-5, 1e-6], "wavenumber"),
        ([0.01, 1.26, 1.26], [1e-5, 1e-6, 1e-6], "wavenumber[2]"),
        ([0.01, -1.0], [1e-5, 1e-6], "wavenumber[1]"),
        ([0.01, 1.26], [1e-5, 0.0], "S[1]"),
    ],
)
def test_f6_tabulated_psd_refuses_bad_tables_by_name(wavenumber, S, name):
    refused(lambda: gw.TabulatedPsd(wavenumber, S), name)


def test_f6_from_cycles_names_f_and_g():
    refused(lambda: gw.TabulatedPsd.from_cycles([0.01, [1.0]], [1e-5, 1e-6]), "f")
    refused(lambda: gw.TabulatedPsd.from_cycles([0.01, 1e308], [1e-5, 1e-6]), "f")
    refused(lambda: gw.TabulatedPsd.from_cycles([0.01, 1.0], [1e-5, "x"]), "G")


# ---- F7: versine_variance's cost and accuracy --------------------------------------------------
def test_f7_versine_variance_bounds_the_chord_and_the_band_by_name():
    rail = gw.RailPsd(A=1.76e-8)
    refused(lambda: gw.versine_variance(rail, 1e6, (4.2, 79.4)), "chord", f"{MAX_CHORD:g} m")
    refused(lambda: gw.versine_variance(rail, 1.0, (4.2, 1e300)), "band omega_max", "1e+06")


@pytest.mark.parametrize("chord", [0.01, 1.0, 10.0, 100.0, MAX_CHORD])
def test_f7_versine_variance_matches_a_fine_trapezoid_for_short_and_long_chords(chord):
    # the weight has (79.4 - 4.2) C / 4π periods in the band: up to 6000 at C = 1 km
    rail, band = gw.RailPsd(A=1.76e-8), (4.2, 79.4)
    w = np.linspace(*band, 4_000_001)
    reference = np.trapezoid(rail(w) * (1.0 - np.cos(0.5 * w * chord)) ** 2, w)
    assert gw.versine_variance(rail, chord, band) == pytest.approx(reference, rel=1e-6)


def test_f7_a_long_chord_tends_to_three_halves_of_the_band_variance():
    rail, band = gw.RailPsd(A=1.76e-8), (4.2, 79.4)
    long = gw.versine_variance(rail, MAX_CHORD, band)
    assert long == pytest.approx(1.5 * rail.variance(band), rel=2e-3)


# ---- F8: limit_versine ---------------------------------------------------------------------------
def test_f8a_a_huge_bound_is_refused_by_name():
    p = gw.synthesise(gw.PowerLawPsd(A=1e-9), 3.86, seed=307)
    refused(
        lambda: gw.limit_versine(p, bound=1.7976931348623157e308, to_bound=True),
        "bound",
        f"<= {MAX_VERSINE_BOUND:g} m",
    )
    refused(lambda: gw.limit_versine(p, to_bound="yes"), "to_bound")


@pytest.mark.parametrize(("n", "seed"), [(2.0, 307), (1000.0, 1), (1000.0, 15), (4.0, 3)])
def test_f8b_the_scaled_versine_never_exceeds_the_bound(n, seed):
    # the versine's own rounding (cancellation in z - (z- + z+)/2) defeated the old fixed
    # 4-ulp margin: with n = 1000 (seeds 1, 15) and n = 4 (seed 3) at chord 0.33 m the
    # rescaled maximum came out a few ulp above the bound
    p = gw.synthesise(gw.PowerLawPsd(A=1e-9, n=n), 3.86, seed=seed)
    for chord in (3.85, 1.0, 0.33):
        r = gw.limit_versine(p, chord=chord, to_bound=True)
        v = gw.versine(r.profile, chord)
        assert r.max_versine == np.nanmax(np.abs(v)) <= r.bound == 2e-3
        assert r.max_versine == pytest.approx(r.bound, rel=1e-12)


def test_f8c_a_chord_without_a_versine_point_is_refused_by_name():
    # the finding's reproducer: 164 samples, so no sample at the midpoint; the longest chord
    # with a versine point is 1.62 m (was max_versine = nan, scale = 1, the bound not applied)
    p = gw.synthesise(gw.PowerLawPsd(), 1.63, seed=1)
    refused(lambda: gw.limit_versine(p, bound=1e-5, chord=1.63), "chord", "<= 1.62 m")
    refused(lambda: gw.limit_versine(p, bound=1e-5, chord=1.625), "chord", "<= 1.62 m")
    refused(lambda: gw.limit_versine(p, bound=1e-5, chord=p.length), "chord", "length")
    short = gw.synthesise(gw.PowerLawPsd(), 0.05, spacing=0.005, band=(1.0, 100.0), seed=1)
    refused(lambda: gw.limit_versine(short, bound=1e-5, chord=0.05), "chord", "length")
    ok = gw.limit_versine(p, bound=1e-9, chord=1.62)
    assert math.isfinite(ok.max_versine) and ok.max_versine <= 1e-9 and ok.scale < 1.0


# ---- F9: the force-table name ------------------------------------------------------------------
def test_f9_an_unknown_force_table_is_named_force_table():
    refused(
        lambda: ConveyorDesign(force_law="table", force_table="no_such_table"),
        "force_table",
        "'no_such_table'",
        "empm_conveyor",
    )
    refused(lambda: ForceTable.load("/nonexistent/x.npz"), "force_table", "no such file")
    refused(lambda: ForceTable.load(3.0), "force_table")
    refused(lambda: ForceTable.load("nope", name="source"), "source", "not a packaged table")


# ---- F10: synthesise's start -----------------------------------------------------------------
def test_f10_synthesise_bounds_start_by_name():
    psd = gw.PowerLawPsd()
    refused(lambda: gw.synthesise(psd, 20.0, seed=1, start=1e300), "start", "1e+09 m")
    refused(lambda: gw.synthesise(psd, 20.0, seed=1, start=1e8), "start", "spacing")
    p = gw.synthesise(psd, 20.0, seed=1, start=1e4)  # 1e6 spacings: still resolved
    q = gw.synthesise(psd, 20.0, seed=1)
    assert p.is_uniform and p.s[0] == 1e4
    np.testing.assert_array_equal(p.z, q.z)


def test_f11_a_dopri5_run_that_cannot_fit_max_steps_is_refused_up_front():
    """F11: ``max_step=1e-300`` (or 1e-9 over 1000 s) spent the whole step budget (~10 s)
    before stopping as ``step_limit``; the budget it needs is known up front."""
    model = maglev.scenarios.liftoff_model()[0]
    with pytest.raises(maglev.InvalidParameterError, match=r"^max_step = 1e-09: must be >= t_end"):
        maglev.simulate(model, t_end=0.5, dt=1e-3, method="dopri5", max_step=1e-9)
    with pytest.raises(maglev.InvalidParameterError, match=r"^rtol = 1e-300: must be >= 1e-13"):
        maglev.simulate(model, t_end=0.5, method="dopri5", rtol=1e-300)
