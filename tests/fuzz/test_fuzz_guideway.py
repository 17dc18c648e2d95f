"""Fuzz tests of the guideway functions: ``maglev.guideway.curve`` and hand-built
alignments (tangents, clothoids, arcs) evaluated along ``s``, ``balancing_cant``, the
irregularity PSDs (power law, corner, rail, German, tabulated, per-cycle), their variances,
``synthesise``, ``versine`` and ``limit_versine``; each call in a forked child (see
``fuzz_harness``).

Syntheses stay cheap (≤ 50 m, spacing ≥ 5 mm, ≤ 2000 components); unbounded sizes are the
subject of ``test_fuzz_simulate.py``'s cost tests.
"""

from __future__ import annotations

import math

import numpy as np
from fuzz_harness import check, fuzz, run_isolated
from fuzz_strategies import fuzzed, log_uniform, mostly, overrides, uniform, valid_only
from hypothesis import given
from hypothesis import strategies as st
from maglev import guideway as gw

# --------------------------------------------------------------------------------------------
# alignments
# --------------------------------------------------------------------------------------------
LENGTH = fuzzed(uniform(1.0, 500.0), edges=(1e-9, 1e6))
CANT = fuzzed(uniform(-0.3, 0.3), edges=(1.5707963267948966, -1.57, 1.5707963267948966 - 1e-9))
CURVATURE = fuzzed(uniform(-0.05, 0.05), edges=(0.0, 1e3, 1e-300))

CURVE = {
    "radius": fuzzed(log_uniform(10.0, 5000.0), edges=(1e-300, 1e-6, 1e300)),
    "transition_length": fuzzed(uniform(0.0, 200.0), edges=(1e-300, 1e6)),
    "arc_length": fuzzed(uniform(0.0, 500.0), edges=(1e-300, 1e6)),
    "direction": fuzzed(st.sampled_from(["left", "right"]), junk=("LEFT", "up", None, 1)),
    "cant": st.one_of(st.none(), CANT),
    "speed": st.one_of(st.none(), fuzzed(uniform(0.0, 100.0), edges=(1e6,))),
    "lead_in": fuzzed(uniform(0.0, 100.0)),
    "lead_out": fuzzed(uniform(0.0, 100.0)),
    "gravity": fuzzed(uniform(1.0, 20.0)),
}
CURVE_BASE = {"radius": 100.0, "transition_length": 20.0, "arc_length": 30.0}


def sample_points():
    """Where to evaluate: fractions of the length (most), or raw s values (some bad)."""
    return st.one_of(
        st.lists(uniform(0.0, 1.0), min_size=1, max_size=20).map(lambda f: ("fraction", f)),
        st.sampled_from(
            [
                ("raw", [-1e-9]),
                ("raw", [float("nan")]),
                ("raw", [float("inf")]),
                ("raw", []),
                ("raw", [[0.0, 1.0]]),
                ("raw", 0.0),
                ("raw", "0"),
                ("fraction", [1.0 + 1e-12]),
                ("fraction", [0.0, 1.0]),
            ]
        ),
    )


def _points(alignment, where):
    kind, values = where
    if kind == "fraction":
        return np.asarray(values, dtype=float) * alignment.length
    return values


def evaluate(alignment, where):
    s = _points(alignment, where)
    frame = alignment.evaluate(s)
    origins, rotations = alignment.track_frame(s)
    return {
        "length": alignment.length,
        "starts": alignment.section_starts,
        "evaluate": frame,
        "origins": origins,
        "rotations": rotations,
    }


def run_curve(example):
    kw, where = example
    return evaluate(gw.curve(**{**CURVE_BASE, **kw}), where)


def curve_names(example):
    kw, _ = example
    return set(kw) | set(CURVE_BASE) | {"s", "cant", "speed", "Clothoid", "Arc", "Tangent"}


@fuzz(examples=50)
@given(kw=overrides(CURVE, max_keys=3), where=sample_points())
def test_curve_keywords(kw, where):
    outcome = run_isolated(run_curve, (kw, where), curve_names((kw, where)))
    check(outcome, (kw, where), f"evaluate(curve(**{{**{CURVE_BASE!r}, **{kw!r}}}), {where!r})")


SECTIONS = {
    "Tangent": {"length": LENGTH, "cant": CANT},
    "Clothoid": {
        "length": LENGTH,
        "curvature_start": CURVATURE,
        "curvature_end": CURVATURE,
        "cant_start": CANT,
        "cant_end": CANT,
    },
    "Arc": {"length": LENGTH, "curvature": CURVATURE, "cant": CANT},
}
SECTION_DEFAULTS = {
    "Tangent": {"length": 10.0},
    "Clothoid": {"length": 10.0, "curvature_start": 0.0, "curvature_end": 0.01},
    "Arc": {"length": 10.0, "curvature": 0.01},
}


@st.composite
def section(draw):
    kind = draw(st.sampled_from(sorted(SECTIONS)))
    return (kind, {**SECTION_DEFAULTS[kind], **draw(overrides(SECTIONS[kind], max_keys=2))})


@st.composite
def alignment_description(draw):
    sections = draw(st.lists(section(), min_size=0, max_size=5))
    kw = draw(
        overrides(
            {
                "start_position": st.one_of(
                    st.tuples(uniform(-1e3, 1e3), uniform(-1e3, 1e3)),
                    st.sampled_from([(0.0,), (float("nan"), 0.0), (1e300, 1e300), "xy", None]),
                ),
                "start_heading": fuzzed(uniform(-7.0, 7.0), edges=(1e300,)),
            },
            max_keys=1,
        )
    )
    return sections, kw


def run_alignment(example):
    (sections, kw), where = example
    built = [getattr(gw, kind)(**fields) for kind, fields in sections]
    return evaluate(gw.Alignment(built, **kw), where)


def alignment_names(example):
    desc, _ = example
    names = {"sections", "s", "length"} | set(desc[1])
    for kind, fields in desc[0]:
        names |= {kind} | set(fields)
    return names


@fuzz(examples=50)
@given(desc=alignment_description(), where=sample_points())
def test_alignment_sections(desc, where):
    outcome = run_isolated(run_alignment, (desc, where), alignment_names((desc, where)))
    check(outcome, (desc, where), f"run_alignment({(desc, where)!r})  # test_fuzz_guideway.py")


def run_cant(kw):
    return gw.balancing_cant(**kw)


ARRAYISH = st.sampled_from([[0.01, -0.01], np.array([0.0, 1e300]), [[0.01]], [], ["a"]])


@fuzz(examples=30)
@given(
    kw=overrides(
        {
            "curvature": st.one_of(fuzzed(uniform(-0.1, 0.1), edges=(1e300,)), ARRAYISH),
            "speed": st.one_of(fuzzed(uniform(0.0, 150.0), edges=(1e200,)), ARRAYISH),
            "gravity": fuzzed(uniform(1.0, 20.0)),
        },
        min_keys=2,
        max_keys=3,
    ).filter(lambda kw: "curvature" in kw and "speed" in kw)
)
def test_balancing_cant(kw):
    outcome = run_isolated(run_cant, kw, set(kw))
    check(outcome, kw, f"balancing_cant(**{kw!r})")


# --------------------------------------------------------------------------------------------
# PSDs, synthesis, versine
# --------------------------------------------------------------------------------------------
LEVEL = fuzzed(log_uniform(1e-9, 1e-6), edges=(1e-300, 1e300))
CORNER = fuzzed(log_uniform(0.05, 20.0), edges=(1e-300, 1e300))
PSDS = {
    "PowerLawPsd": {"A": LEVEL, "n": fuzzed(uniform(0.5, 4.0), edges=(1.0, 1e3))},
    "CornerPsd": {"A": LEVEL, "omega_c": CORNER},
    "RailPsd": {"A": LEVEL, "omega_c": CORNER, "omega_r": fuzzed(log_uniform(0.01, 1.0))},
    "GermanPsd": {"A": LEVEL, "omega_c": CORNER, "omega_r": fuzzed(log_uniform(0.01, 1.0))},
}


@st.composite
def psd_description(draw):
    r = draw(st.integers(0, 9))
    if r < 7:
        kind = draw(st.sampled_from(sorted(PSDS)))
        return (kind, draw(overrides(PSDS[kind], max_keys=2)))
    if r < 8:
        n = draw(st.integers(0, 6))
        w = sorted(draw(st.lists(log_uniform(0.01, 100.0), min_size=n, max_size=n, unique=True)))
        s = draw(st.lists(fuzzed(log_uniform(1e-12, 1e-4), p_valid=90), min_size=n, max_size=n))
        return ("TabulatedPsd", {"wavenumber": w, "S": s})
    if r < 9:
        return ("CyclesPsd", {"g": draw(st.sampled_from(["flat", "negative", "nan", "shape"]))})
    return ("junk", draw(st.sampled_from([None, 1e-8, "white"])))


CYCLES = {
    "flat": lambda f: np.full_like(f, 1e-8),
    "negative": lambda f: -np.ones_like(f),
    "nan": lambda f: np.full_like(f, np.nan),
    "shape": lambda f: np.ones(3),
}


def make_psd(desc):
    kind, kw = desc
    if kind == "junk":
        return kw
    if kind == "CyclesPsd":
        return gw.CyclesPsd(CYCLES[kw["g"]])
    return getattr(gw, kind)(**kw)


BAND = st.one_of(
    st.tuples(log_uniform(0.05, 5.0), log_uniform(5.0, 100.0)),
    st.sampled_from(
        [(0.0, 1.0), (1.0, 1.0), (2.0, 1.0), (float("nan"), 1.0), (1e-300, 1.0), (0.1,), None]
    ),
)
WAVENUMBERS = st.one_of(
    st.lists(log_uniform(0.01, 100.0), min_size=1, max_size=8),
    st.sampled_from([0.0, 1.0, [0.0], [-1.0], [float("nan")], [1e300], [[1.0, 2.0]], "x"]),
)


def run_psd(example):
    desc, w, band, chord = example
    psd = make_psd(desc)
    out = {"S": np.asarray(psd(w), dtype=float) if callable(psd) else None}
    if hasattr(psd, "variance"):
        out["variance"] = psd.variance(band)
    out["band_variance"] = gw.band_variance(psd, band)
    out["versine_variance"] = gw.versine_variance(psd, chord, band)
    return out


def psd_names(example):
    desc = example[0]
    names = {"wavenumber", "band", "omega_min", "omega_max", "chord", "psd", "g", "S"}
    return names | (set(desc[1]) if isinstance(desc[1], dict) else set())


@fuzz(examples=50)
@given(
    desc=psd_description(),
    w=WAVENUMBERS,
    band=BAND,
    chord=fuzzed(uniform(0.2, 5.0), generic=False, edges=(0.0, -1.0, 1e6)),
)
def test_psd_evaluation_and_variances(desc, w, band, chord):
    outcome = run_isolated(run_psd, (desc, w, band, chord), psd_names((desc, w, band, chord)))
    check(outcome, (desc, w, band, chord), f"run_psd({(desc, w, band, chord)!r})")


SYNTHESIS = {
    "spacing": fuzzed(uniform(0.005, 0.05), edges=(0.1, 1.0), generic=False),
    "band": BAND,
    "seed": fuzzed(st.integers(0, 2**32), edges=(-1, 2**70, 1.5)),
    "n_components": st.one_of(
        st.none(), fuzzed(st.integers(1, 2000), edges=(0, -1, 1.5), generic=False)
    ),
    "method": fuzzed(st.sampled_from(["cosines", "ifft"]), junk=("fft", None)),
    "jitter": fuzzed(st.booleans(), junk=(None, 0, "no")),
    "start": fuzzed(uniform(-100.0, 100.0), edges=(1e300,)),
}
SYNTHESIS_BASE = {"length": 20.0, "seed": 1}


@st.composite
def synthesis_example(draw):
    kw = draw(overrides(SYNTHESIS, max_keys=3))
    if draw(st.booleans()):
        kw["length"] = draw(fuzzed(uniform(0.05, 50.0), edges=(0.0, -1.0), generic=False))
    limit = draw(
        overrides(
            {
                "bound": fuzzed(log_uniform(1e-5, 1e-2)),
                "chord": fuzzed(uniform(0.05, 5.0), generic=False, edges=(0.0, 1e3)),
                "method": fuzzed(st.sampled_from(["scale", "reject"]), junk=("clip", None)),
                "to_bound": fuzzed(st.booleans(), junk=(None, "yes")),
                "max_attempts": fuzzed(st.integers(1, 5), edges=(0, -1, 2.5), generic=False),
            },
            max_keys=2,
        )
    )
    return draw(psd_description()), kw, limit


def run_synthesis(example):
    desc, kw, limit = example
    psd = make_psd(desc)
    kw = {**SYNTHESIS_BASE, **kw}
    profile = gw.synthesise(psd, **kw)
    out = {"z": profile.z, "spacing": profile.spacing, "versine": None, "limited": None}
    chord = limit.get("chord", 1.0)
    v = gw.versine(profile, chord)
    out["versine_max"] = float(np.nanmax(np.abs(v))) if np.any(np.isfinite(v)) else 0.0
    reject = limit.get("method") == "reject"
    bounded = gw.limit_versine(
        psd if reject else profile,
        **{k: kw[k] for k in ("length", "spacing", "seed") if k in kw and reject},
        **limit,
    )
    out["limited"] = {
        "z": bounded.profile.z,
        "scale": bounded.scale,
        "max_versine": bounded.max_versine,
    }
    if math.isfinite(bounded.max_versine) and bounded.max_versine > bounded.bound:
        raise AssertionError(f"max_versine {bounded.max_versine} > bound {bounded.bound}")
    resampled = profile.resampled(2.0 * profile.spacing)
    out["resampled"] = resampled.z
    out["at"] = profile.at(profile.s[0] + 0.5 * profile.length)
    return out


def synthesis_names(example):
    desc, kw, limit = example
    names = set(kw) | set(limit) | set(SYNTHESIS_BASE) | {"psd", "band", "omega_min", "omega_max"}
    names |= set(desc[1]) if isinstance(desc[1], dict) else set()
    return names | {"spacing", "source", "wavenumber", "g", "S", "bound", "chord", "seed"}


@fuzz(examples=50)
@given(example=synthesis_example())
def test_synthesise_and_limit_versine(example):
    outcome = run_isolated(run_synthesis, example, synthesis_names(example))
    check(outcome, example, f"run_synthesis({example!r})  # test_fuzz_guideway.py")


PROFILE_POINTS = mostly(
    st.one_of(
        st.integers(4, 60).map(lambda n: ("uniform", n)),
        st.lists(uniform(0.0, 10.0), min_size=4, max_size=12, unique=True).map(
            lambda s: ("given", sorted(s))
        ),
    ),
    st.one_of(
        st.lists(uniform(0.0, 10.0), min_size=0, max_size=12).map(lambda s: ("given", s)),
        st.sampled_from(
            [
                ("given", [0.0, 1.0, 1.0, 2.0]),
                ("given", [0.0, float("nan"), 2.0, 3.0]),
                ("given", [0.0, 1.0, 2.0]),
                ("x", "s"),
            ]
        ),
    ),
    p_valid=80,
)


@st.composite
def profile_example(draw):
    """Points, a scale factor, a resampling spacing [m] and a chord (a multiple of the
    profile's spacing, or a raw value [m]); half the examples valid in every field."""
    with valid_only(draw(st.booleans())):
        where = draw(PROFILE_POINTS)
        scale = draw(fuzzed(uniform(-10.0, 10.0), edges=(1e300,)))
        spacing = draw(fuzzed(uniform(0.05, 1.0), generic=False, edges=(0.0, 1e3)))
        chord = draw(
            mostly(
                uniform(2.0, 6.0).map(lambda k: ("spacings", k)),
                fuzzed(uniform(0.2, 3.0), generic=False, edges=(0.0, 1e3), p_valid=0).map(
                    lambda c: ("raw", c)
                ),
                p_valid=70,
            )
        )
    return where, scale, spacing, chord


def run_profile(example):
    where, scale, spacing, chord = example
    kind, value = where
    if kind == "uniform":
        s = np.linspace(0.0, 5.0, value)
    else:
        s = value
    z = np.sin(np.asarray(s, dtype=float)) * 1e-3 if kind != "x" else "z"
    p = gw.Profile(s, z)
    how, c = chord
    c = min(c * p.spacing, p.length) if how == "spacings" else c
    return {
        "spec": p.spec() if p.is_uniform else None,
        "scaled": p.scaled(scale).z,
        "resampled": p.resampled(spacing).z,
        "versine": np.nan_to_num(gw.versine(p, c), nan=0.0),
    }


def profile_names(example):
    return {"s", "z", "factor", "spacing", "chord", "profile"}


@fuzz(examples=40)
@given(example=profile_example())
def test_profile_methods(example):
    outcome = run_isolated(run_profile, example, profile_names(example))
    check(outcome, example, f"run_profile({example!r})  # test_fuzz_guideway.py")


#: Test name → (callable, names of an example), for ``fuzz_repro.py``.
REPRO = {
    "test_curve_keywords": (run_curve, curve_names),
    "test_alignment_sections": (run_alignment, alignment_names),
    "test_balancing_cant": (run_cant, set),
    "test_psd_evaluation_and_variances": (run_psd, psd_names),
    "test_synthesise_and_limit_versine": (run_synthesis, synthesis_names),
    "test_profile_methods": (run_profile, profile_names),
}
