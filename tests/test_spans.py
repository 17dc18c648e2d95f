"""Flexible guideway spans against closed forms: static deflections (5qL⁴/384EI, FL³/48EI),
natural frequencies, Frýba's moving constant force, the gap under a deflected rail, and
the refusals of bad span rows."""

from __future__ import annotations

import math

import maglev
import numpy as np
import pytest
from maglev import (
    Body,
    FixedJoint,
    LinearLaw,
    Magnet,
    ModelBuilder,
    TrackFrame,
    TrackRail,
)
from maglev.guideway import Alignment, Spans, Tangent, prescribed_deflection

EI = 3.5e10  # N·m²
MU = 1.0e4  # kg/m
L = 25.0  # m
GAP = 0.01  # m


def _constant(force: float) -> LinearLaw:
    """A law whose force does not depend on gap or current."""
    return LinearLaw(f0=force, k_c=0.0, k_i=0.0, c0=GAP, i0=0.0)


def _builder(spans: Spans, length: float = 100.0) -> ModelBuilder:
    b = ModelBuilder()
    b.guideway = Alignment([Tangent(length)])
    b.add(spans, TrackRail("rail", spans=spans.name))
    return b


def _static(spans: Spans, loads: list[tuple[float, float, int, float]]) -> maglev.Result:
    """Constant-force magnets (centre s [m], length [m], segments, force [N]) on a fixed
    body, run until the (heavily damped) spans settle."""
    b = _builder(spans)
    b.add(Body("load", 1.0, np.eye(3), joint=FixedJoint(position=(0.0, 0.0, -GAP))))
    for k, (s, length, n, force) in enumerate(loads):
        b.add(
            Magnet(
                f"m{k}",
                "load",
                "rail",
                (s, 0.0, 0.0),
                _constant(force),
                length=length,
                n_segments=n,
            )
        )
    return maglev.simulate(b.build(), t_end=3.0, dt=1e-3)


def test_uniform_load_gives_5qL4_over_384EI():
    spans = Spans("deck", 20.0, L, 2, EI, MU, damping_ratio=0.5, modes=3)
    q = 1.0e4  # N/m over the first span, as 10 magnets of 10 segments
    loads = [(20.0 + 1.25 + 2.5 * k, 2.5, 10, q * 2.5) for k in range(10)]
    r = _static(spans, loads)
    assert r.status.completed
    mid = spans.midspan(r.state, r.state_names)[-1]
    exact = 5.0 * q * L**4 / (384.0 * EI)
    # Three modes: 4qL⁴/(π⁵EI)·(1 − 1/3⁵) = 0.99973 of the beam's value.
    assert mid[0] == pytest.approx(exact, rel=5e-4)
    assert mid[0] != pytest.approx(exact, rel=1e-5)  # the modal truncation shows
    assert mid[1] == pytest.approx(0.0, abs=1e-12)  # the unloaded span stays straight
    assert spans.uniform_load_deflection(q) == pytest.approx(exact)


def test_midspan_point_load_converges_to_FL3_over_48EI():
    force = 2.0e5
    exact = force * L**3 / (48.0 * EI)
    errors = []
    for modes in (1, 3, 8):
        spans = Spans("deck", 20.0, L, 1, EI, MU, damping_ratio=0.5, modes=modes)
        r = _static(spans, [(20.0 + L / 2, 0.0, 1, force)])
        errors.append(abs(spans.midspan(r.state, r.state_names)[-1, 0] / exact - 1.0))
    # One mode: 96/π⁴ = 0.9855 of the beam; the odd modes close the gap.
    assert errors[0] == pytest.approx(1.0 - 96.0 / math.pi**4, rel=1e-3)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 5e-4


def test_the_gap_closes_by_the_deflection_under_each_magnet():
    spans = Spans("deck", 20.0, L, 1, EI, MU, damping_ratio=0.5, modes=3)
    r = _static(spans, [(26.0, 0.0, 1, 1e5), (38.0, 0.0, 1, 5e4)])
    w = spans.deflection(r.state[-1:], r.state_names, [26.0, 38.0])[0]
    np.testing.assert_allclose(r.rail_deflection[-1], w, rtol=1e-12)
    np.testing.assert_allclose(r.gap[-1], GAP - w, rtol=0, atol=1e-15)
    # Maxwell–Betti: the influence of a unit force at a on b equals that of b on a.
    single = _static(spans, [(26.0, 0.0, 1, 1e5)])
    other = _static(spans, [(38.0, 0.0, 1, 1e5)])
    a_on_b = spans.deflection(single.state[-1:], single.state_names, [38.0])[0, 0]
    b_on_a = spans.deflection(other.state[-1:], other.state_names, [26.0])[0, 0]
    assert a_on_b == pytest.approx(b_on_a, rel=1e-6)


def test_span_frequencies_match_the_closed_form():
    spans = Spans("deck", 0.0, L, 2, EI, MU, damping_ratio=0.0, modes=3)
    b = _builder(spans, 50.0)
    b.add(Body("stand", 1.0, np.eye(3), joint=FixedJoint()))
    model = b.build()
    lin = maglev.linear.linearise(model, model.initial_state(), 0.0)
    omega = np.sort(np.abs(lin.eigenvalues.imag))[::2]  # one of each ± pair
    expected = np.repeat(2.0 * math.pi * spans.frequencies(), 2)  # two spans
    np.testing.assert_allclose(np.sort(omega), np.sort(expected), rtol=1e-6)
    # (n²π/2L²)·√(EI/μ): 4.70, 18.8, 42.3 Hz for the reference spans.
    np.testing.assert_allclose(spans.frequencies(), [4.698, 18.79, 42.28], rtol=1e-3)


def _fryba(t, x, force, speed, modes):
    """Frýba's closed form for a constant force entering an undamped simply supported beam
    at x = 0, t = 0: w = w0 Σ 1/(n²(n²−α²))·[sin(nωt) − (α/n) sin(ω_n t)]·sin(nπx/L), with
    w0 = 2FL³/(π⁴EI), ω = πv/L, α = ω/ω_1."""
    omega1 = (math.pi / L) ** 2 * math.sqrt(EI / MU)
    w = math.pi * speed / L
    alpha = w / omega1
    w0 = 2.0 * force * L**3 / (math.pi**4 * EI)
    total = np.zeros_like(t)
    for n in range(1, modes + 1):
        total += (
            (np.sin(n * w * t) - alpha / n * np.sin(n**2 * omega1 * t))
            / (n**2 * (n**2 - alpha**2))
            * math.sin(n * math.pi * x / L)
        )
    return w0 * total


@pytest.mark.parametrize("speed", [22.2, 60.0])
def test_a_constant_force_crossing_a_span_follows_fryba(speed):
    force = 1.0e5
    spans = Spans("deck", 30.0, L, 1, EI, MU, damping_ratio=0.0, modes=5)
    b = _builder(spans, 100.0)
    b.add(
        TrackFrame("track", start=30.0, speed=speed),
        Body("load", 1.0, np.eye(3), joint=FixedJoint(parent="track", position=(0, 0, -GAP))),
        Magnet("m", "load", "rail", (0.0, 0.0, 0.0), _constant(force), length=0.0, n_segments=1),
    )
    crossing = L / speed
    r = maglev.simulate(b.build(), t_end=math.floor(crossing * 1e3) / 1e3, dt=1e-4, output_rate=1e3)
    assert r.status.completed
    mid = spans.midspan(r.state, r.state_names)[:, 0]
    exact = _fryba(r.t, L / 2, force, speed, modes=5)
    assert np.max(np.abs(mid - exact)) < 1e-4 * np.max(np.abs(exact))
    # The truncated series is the beam's to better than 0.5 % of the peak.
    full = _fryba(r.t, L / 2, force, speed, modes=60)
    assert np.max(np.abs(mid - full)) < 5e-3 * np.max(np.abs(full))
    # The dynamic amplification over the static midspan deflection grows with speed.
    static = force * L**3 / (48.0 * EI)
    assert np.max(mid) > static if speed > 50.0 else np.max(mid) < 1.1 * static


def test_prescribed_deflection_is_a_half_sine_per_span():
    s = np.array([0.0, 10.0, 22.5, 35.0, 47.5, 60.0, 80.0])
    w = prescribed_deflection(s, first_support=10.0, length=25.0, amplitude=0.012, count=2)
    np.testing.assert_allclose(w, [0.0, 0.0, 0.012, 0.0, 0.012, 0.0, 0.0], atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"length": -1.0}, r"guideway\.spans\[deck\]\.length = -1\.0: must be"),
        ({"count": 0}, r"\.count = 0: must be an integer >= 1"),
        ({"modes": 9}, r"\.modes = 9: must be an integer >= 1 and <= 8"),
        ({"damping_ratio": 1.0}, r"\.damping_ratio = 1\.0: must be"),
        ({"bending_stiffness": float("nan")}, r"\.bending_stiffness = nan: must be"),
        ({"count": 2.0}, r"\.count = 2\.0: must be an integer"),
    ],
)
def test_bad_span_rows_are_refused_by_name(kwargs, match):
    args = {
        "name": "deck",
        "first_support": 0.0,
        "length": L,
        "count": 2,
        "bending_stiffness": EI,
        "mass_per_length": MU,
    } | kwargs
    with pytest.raises(maglev.InvalidParameterError, match=match):
        Spans(**args)


def test_spans_off_the_alignment_or_unknown_are_refused_by_the_core():
    b = _builder(Spans("deck", 0.0, L, 5, EI, MU), 100.0)
    b.add(Body("stand", 1.0, np.eye(3), joint=FixedJoint()))
    with pytest.raises(maglev.InvalidParameterError, match=r"spans\[deck\]\.count = 5.*alignment"):
        b.build()
    b = _builder(Spans("deck", -5.0, L, 2, EI, MU), 100.0)
    b.add(Body("stand", 1.0, np.eye(3), joint=FixedJoint()))
    with pytest.raises(maglev.InvalidParameterError, match=r"spans\[deck\]\.first_support = -5"):
        b.build()
    b = _builder(Spans("deck", 0.0, L, 2, EI, MU), 100.0)
    b.rails[0] = TrackRail("rail", spans="decks")
    b.add(Body("stand", 1.0, np.eye(3), joint=FixedJoint()))
    with pytest.raises(maglev.ModelError, match=r'rails\[rail\]\.track\.spans.*"decks"'):
        b.build()
    b = ModelBuilder()
    b.add(Spans("deck", 0.0, L, 2, EI, MU), Body("stand", 1.0, np.eye(3), joint=FixedJoint()))
    with pytest.raises(maglev.InvalidParameterError, match=r"ModelBuilder\.guideway = None"):
        b.build()
