"""Tests of maglev.control: LQR against independent solutions, PD gains, poles, references."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from maglev import InvalidParameterError
from maglev.control import (
    PdGains,
    Reference,
    closed_loop_poles,
    corner_model,
    liftoff_reference,
    lqr,
    pd_gains_lqr,
    ramp_reference,
)

# Reference conveyor corner (docs/model.md, "The reference conveyor"): 280 kg / 4, linearised
# EM-PM law at 3 mm.
M, KC, KI = 70.0, 254246.0, 152.32
Q_REF, R_REF = (4e6, 4e2), 0.25


def are_residual(a, b, q, r, p):
    r = np.atleast_2d(r)
    return a.T @ p + p @ a - p @ b @ np.linalg.solve(r, b.T @ p) + q


def hamiltonian_riccati(a, b, q, r):
    """Stabilising ARE solution from the stable invariant subspace of the Hamiltonian."""
    n = a.shape[0]
    r = np.atleast_2d(r)
    h = np.block([[a, -b @ np.linalg.solve(r, b.T)], [-q, -a.T]])
    w, v = np.linalg.eig(h)
    stable = v[:, w.real < 0]
    assert stable.shape[1] == n
    x1, x2 = stable[:n], stable[n:]
    p = np.real(x2 @ np.linalg.inv(x1))
    return 0.5 * (p + p.T)


def random_system(rng, n, m):
    a = rng.normal(size=(n, n))
    b = rng.normal(size=(n, m))
    l_q = rng.normal(size=(n, n))
    q = l_q @ l_q.T + 0.1 * np.eye(n)
    l_r = rng.normal(size=(m, m))
    r = l_r @ l_r.T + 0.5 * np.eye(m)
    return a, b, q, r


# --------------------------------------------------------------------------------------------
# lqr
# --------------------------------------------------------------------------------------------
def test_lqr_reference_corner_residual_and_hurwitz():
    a, b = corner_model(M, KC, KI)
    q = np.diag(Q_REF)
    k, p = lqr(a, b, q, R_REF)
    assert k.shape == (1, 2) and p.shape == (2, 2)
    res = are_residual(a, b, q, R_REF, p)
    assert np.max(np.abs(res)) <= 1e-9 * np.max(np.abs(q))
    assert np.allclose(p, p.T)
    assert np.all(np.linalg.eigvalsh(p) > 0)
    assert np.all(np.linalg.eigvals(a - b @ k).real < 0)


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize(("n", "m"), [(1, 1), (2, 1), (3, 2), (5, 2)])
def test_lqr_random_systems_match_hamiltonian(seed, n, m):
    rng = np.random.default_rng(seed)
    a, b, q, r = random_system(rng, n, m)
    k, p = lqr(a, b, q, r)
    p_ham = hamiltonian_riccati(a, b, q, r)
    scale = np.max(np.abs(p_ham))
    assert np.allclose(p, p_ham, rtol=1e-7, atol=1e-9 * scale)
    assert np.max(np.abs(are_residual(a, b, q, r, p))) <= 1e-8 * max(1.0, scale**2)
    assert np.allclose(k, np.linalg.solve(r, b.T @ p_ham), rtol=1e-7, atol=1e-9 * scale)
    assert np.all(np.linalg.eigvals(a - b @ k).real < 0)


def test_lqr_scalar_closed_form():
    # ẋ = a x + b u, J = ∫ q x² + r u²: p = r (a + sqrt(a² + b² q / r)) / b².
    a, b, q, r = 2.0, 3.0, 5.0, 0.7
    k, p = lqr([[a]], [[b]], [[q]], r)
    p_exact = r * (a + math.sqrt(a * a + b * b * q / r)) / (b * b)
    assert p[0, 0] == pytest.approx(p_exact, rel=1e-12)
    assert k[0, 0] == pytest.approx(b * p_exact / r, rel=1e-12)


def test_lqr_accepts_1d_b_and_scalar_r():
    a, b = corner_model(M, KC, KI)
    k1, p1 = lqr(a, b[:, 0], np.diag(Q_REF), R_REF)
    k2, p2 = lqr(a, b, np.diag(Q_REF), [[R_REF]])
    assert np.allclose(k1, k2) and np.allclose(p1, p2)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"a": np.ones((2, 3))}, "a"),
        ({"a": [[np.nan, 1.0], [0.0, 0.0]]}, "a"),
        ({"a": [1.0, 2.0]}, "a"),
        ({"b": np.ones((3, 1))}, "b"),
        ({"b": "x"}, "b"),
        ({"q": np.ones((3, 3))}, "q"),
        ({"q": [[1.0, 2.0], [0.0, 1.0]]}, "q"),  # not symmetric
        ({"q": [[1.0, 0.0], [0.0, -1.0]]}, "q"),  # indefinite
        ({"r": [[1.0, 0.0], [0.0, 1.0]]}, "r"),  # wrong shape for one input
        ({"r": 0.0}, "r"),
        ({"r": -1.0}, "r"),
    ],
)
def test_lqr_bad_inputs_name_the_argument(kwargs, name):
    a, b = corner_model(M, KC, KI)
    args = {"a": a, "b": b, "q": np.diag(Q_REF), "r": R_REF} | kwargs
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        lqr(**args)


def test_lqr_unstabilisable_raises():
    a = np.diag([1.0, 2.0])
    b = np.array([[1.0], [0.0]])  # the unstable mode at +2 is not reachable
    with pytest.raises(ValueError, match="stabilis"):
        lqr(a, b, np.eye(2), 1.0)


# --------------------------------------------------------------------------------------------
# corner model and PD gains
# --------------------------------------------------------------------------------------------
def test_corner_model_matrices():
    a, b = corner_model(M, KC, KI)
    assert np.array_equal(a, [[0.0, 1.0], [KC / M, 0.0]])
    assert np.array_equal(b, [[0.0], [-KI / M]])
    # open loop unstable at +sqrt(k_c / m)
    assert np.max(np.linalg.eigvals(a).real) == pytest.approx(math.sqrt(KC / M))


def test_pd_gains_reference_corner():
    g = pd_gains_lqr(M, KC, KI)
    assert isinstance(g, PdGains)
    assert g.k_p == pytest.approx(6003.4, rel=1e-4)  # A/m
    assert g.k_d == pytest.approx(84.37, rel=1e-3)  # A·s/m
    assert g.k_p * 1e-3 == pytest.approx(6.0, abs=0.01)  # A/mm
    assert g.k_d * 1e-3 == pytest.approx(0.084, abs=0.001)  # A·s/mm


@pytest.mark.parametrize(
    ("m", "kc", "ki", "q", "r"),
    [(M, KC, KI, Q_REF, R_REF), (50.0, 1e5, 80.0, (1e6, 1e3), 1.0), (10.0, 0.0, 20.0, (1, 1), 2)],
)
def test_pd_gains_closed_form(m, kc, ki, q, r):
    # For A = [[0,1],[α,0]], B = [[0],[−β]], Q = diag(q1, q2), R = r the ARE solves by hand:
    # p12 = (r/β²)(α + sqrt(α² + β² q1 / r)), p22 = sqrt((r/β²)(2 p12 + q2)),
    # k_p = (β/r) p12, k_d = (β/r) p22.
    alpha, beta = kc / m, ki / m
    p12 = r / beta**2 * (alpha + math.sqrt(alpha**2 + beta**2 * q[0] / r))
    p22 = math.sqrt(r / beta**2 * (2.0 * p12 + q[1]))
    g = pd_gains_lqr(m, kc, ki, q=q, r=r)
    assert g.k_p == pytest.approx(beta / r * p12, rel=1e-9)
    assert g.k_d == pytest.approx(beta / r * p22, rel=1e-9)
    assert g.k_p > 0 and g.k_d > 0


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"mass_per_corner": 0.0}, "mass_per_corner"),
        ({"mass_per_corner": -70.0}, "mass_per_corner"),
        ({"mass_per_corner": math.inf}, "mass_per_corner"),
        ({"k_c": math.nan}, "k_c"),
        ({"k_i": 0.0}, "k_i"),
        ({"k_i": -152.0}, "k_i"),
        ({"q": (1.0,)}, "q"),
        ({"q": (1.0, -1.0)}, "q"),
        ({"r": 0.0}, "r"),
        ({"r": "big"}, "r"),
    ],
)
def test_pd_gains_bad_inputs(kwargs, name):
    args = {"mass_per_corner": M, "k_c": KC, "k_i": KI} | kwargs
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        pd_gains_lqr(**args)


def test_pd_gains_frozen():
    g = PdGains(1.0, 2.0)
    with pytest.raises(AttributeError):
        g.k_p = 3.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="k_d"):
        PdGains(1.0, math.nan)


# --------------------------------------------------------------------------------------------
# closed-loop poles
# --------------------------------------------------------------------------------------------
def test_closed_loop_poles_reference_corner_stable():
    g = pd_gains_lqr(M, KC, KI)
    poles = closed_loop_poles(M, KC, KI, g, driver_cutoff=500.0)
    assert poles.shape == (3,)
    assert np.all(poles.real < 0)


@pytest.mark.parametrize("wc", [50.0, 500.0, 5000.0])
def test_closed_loop_poles_characteristic_polynomial(wc):
    # m s³ + m ω s² + (k_i ω k_d − k_c) s + ω (k_i k_p − k_c) = 0, derived by hand.
    g = pd_gains_lqr(M, KC, KI)
    poles = closed_loop_poles(M, KC, KI, g, driver_cutoff=wc)
    coeffs = np.real(np.poly(poles))
    expected = np.array([1.0, wc, (KI * wc * g.k_d - KC) / M, wc * (KI * g.k_p - KC) / M])
    assert np.allclose(coeffs, expected, rtol=1e-9)


def test_closed_loop_poles_ideal_driver_limit():
    g = pd_gains_lqr(M, KC, KI)
    a, b = corner_model(M, KC, KI)
    ideal = closed_loop_poles(M, KC, KI, g, driver_cutoff=None)
    assert ideal.shape == (2,)
    k = np.array([[-g.k_p, -g.k_d]])
    assert np.allclose(np.sort_complex(ideal), np.sort_complex(np.linalg.eigvals(a - b @ k)))
    fast = closed_loop_poles(M, KC, KI, g, driver_cutoff=1e7)
    slow_two = fast[np.argsort(np.abs(fast))][:2]
    assert np.allclose(np.sort_complex(slow_two), np.sort_complex(ideal), rtol=1e-3)


def test_closed_loop_poles_bad_inputs():
    g = pd_gains_lqr(M, KC, KI)
    with pytest.raises(ValueError, match="driver_cutoff"):
        closed_loop_poles(M, KC, KI, g, driver_cutoff=0.0)
    with pytest.raises(ValueError, match="gains"):
        closed_loop_poles(M, KC, KI, (1.0, 2.0), driver_cutoff=500.0)  # type: ignore[arg-type]


# --------------------------------------------------------------------------------------------
# references
# --------------------------------------------------------------------------------------------
knots = st.integers(min_value=1, max_value=12).flatmap(
    lambda n: st.tuples(
        st.floats(-100.0, 100.0),
        st.lists(st.floats(1e-3, 10.0), min_size=n - 1, max_size=n - 1),
        st.lists(st.floats(-1.0, 1.0), min_size=n, max_size=n),
    )
)


def _build(k):
    t0, steps, values = k
    times = np.concatenate([[t0], t0 + np.cumsum(steps)])
    return times, np.array(values)


@given(knots, st.lists(st.floats(-1e3, 1e3), min_size=1, max_size=20))
def test_reference_reproduces_knots_and_stays_in_range(k, probe):
    times, values = _build(k)
    ref = ramp_reference(times, values)
    assert np.allclose(ref(times), values, rtol=0, atol=1e-12)
    out = ref(np.array(probe))
    assert out.shape == (len(probe),)
    assert np.all(out >= values.min() - 1e-12)
    assert np.all(out <= values.max() + 1e-12)
    # held constant outside the knots
    assert ref(times[0] - 1.0) == values[0]
    assert ref(times[-1] + 1.0) == values[-1]
    # linear between knots
    if len(times) > 1:
        mid = 0.5 * (times[:-1] + times[1:])
        assert np.allclose(ref(mid), 0.5 * (values[:-1] + values[1:]), atol=1e-9)


@given(knots, st.data())
def test_reference_rejects_non_increasing_times(k, data):
    times, values = _build(k)
    if len(times) < 2:
        times, values = np.array([0.0, 0.0]), np.array([1.0, 2.0])
    else:
        j = data.draw(st.integers(1, len(times) - 1))
        times = times.copy()
        times[j] = times[j - 1] - data.draw(st.sampled_from([0.0, 1e-3, 5.0]))
    with pytest.raises(ValueError, match="times"):
        ramp_reference(times, values)


def test_reference_validation_and_types():
    with pytest.raises(ValueError, match="same length"):
        ramp_reference([0.0, 1.0], [1.0])
    with pytest.raises(ValueError, match="times"):
        ramp_reference([], [])
    with pytest.raises(ValueError, match="values"):
        ramp_reference([0.0, 1.0], [1.0, math.nan])
    with pytest.raises(ValueError, match="times"):
        Reference(times=(1.0, 0.0), values=(0.0, 0.0))
    ref = ramp_reference([0, 2], [1, 3])
    assert ref.times == (0.0, 2.0) and ref.values == (1.0, 3.0)
    assert isinstance(ref(1.0), float) and ref(1.0) == 2.0
    assert ref(np.zeros((2, 3))).shape == (2, 3)
    assert hash(ref) == hash(ramp_reference([0.0, 2.0], [1.0, 3.0]))
    with pytest.raises(AttributeError):
        ref.times = (0.0,)  # type: ignore[misc]


def test_liftoff_reference_default_timeline():
    ref = liftoff_reference()
    samples = {
        -1.0: 5e-3,
        0.5: 5e-3,
        1.0: 5e-3,
        1.5: 4e-3,
        2.0: 3e-3,
        5.0: 3e-3,
        7.0: 3e-3,
        7.5: 4e-3,
        8.0: 5e-3,
        9.0: 5e-3,
        10.0: 5e-3,
        100.0: 5e-3,
    }
    for t, c in samples.items():
        assert ref(t) == pytest.approx(c, abs=1e-15), t
    assert ref.t_end == 10.0


def test_liftoff_reference_edges_and_errors():
    ref = liftoff_reference(t_up=(0.0, 1.0), t_down=(3.0, 4.0), t_end=4.0)
    assert ref.times == (0.0, 1.0, 3.0, 4.0)
    assert ref(0.0) == pytest.approx(5e-3)
    for kwargs, name in [
        ({"gap_landing": 0.0}, "gap_landing"),
        ({"gap_nominal": -1e-3}, "gap_nominal"),
        ({"t_up": (2.0, 1.0)}, "t_up"),
        ({"t_up": (-1.0, 1.0)}, "t_up"),
        ({"t_down": (1.5, 8.0)}, "t_down"),
        ({"t_down": (8.0, 7.0)}, "t_down"),
        ({"t_end": 7.5}, "t_end"),
        ({"t_up": (1.0,)}, "t_up"),
    ]:
        with pytest.raises(ValueError, match=name):
            liftoff_reference(**kwargs)


@pytest.mark.parametrize(
    "times, values", [(("0",), ("3e-3",)), ((0.0,), (True,)), ((b"0",), (3e-3,))]
)
def test_a_reference_of_strings_or_bools_is_refused_not_coerced(times, values):
    with pytest.raises(InvalidParameterError, match="not strings or bools"):
        Reference(times, values)
