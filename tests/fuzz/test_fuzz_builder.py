"""Fuzz tests of the model builder: small models of bodies on joints (free, fixed, prismatic,
revolute), markers, force elements (Spring, Bushing, AirSpring, TorsionSpring, EndStop,
ExternalForce), a rail with a magnet and a gap stop, built through ``maglev.ModelBuilder``
and run for at most 0.3 s, each in a forked child (see ``fuzz_harness``).

A model is drawn as plain data (class name and keywords) and built in the child, so that a
constructor's refusal is an outcome like any other.
"""

from __future__ import annotations

import maglev
import numpy as np
from fuzz_harness import check, fuzz, run_isolated
from fuzz_strategies import (
    fuzzed,
    fuzzed_vector,
    log_uniform,
    mostly,
    overrides,
    uniform,
    valid_only,
)
from hypothesis import given
from hypothesis import strategies as st

# --------------------------------------------------------------------------------------------
# strategies
# --------------------------------------------------------------------------------------------
QUATERNION = mostly(
    st.tuples(*[uniform(-1.0, 1.0)] * 4).filter(lambda q: sum(c * c for c in q) > 0.01),
    st.sampled_from(
        [
            (1.0, 0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0, 0.0),
            (1e-13, 0.0, 0.0, 0.0),
            (float("nan"), 0.0, 0.0, 0.0),
            (1e300, 1e300, 0.0, 0.0),
            (1.0, 0.0, 0.0),
            "identity",
        ]
    ),
)
AXIS = mostly(
    st.sampled_from([(1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.6, 0.8)]),
    st.one_of(
        fuzzed_vector(3, -1.0, 1.0, p_valid=0),
        st.sampled_from([(0.0, 0.0, 0.0), (1e-13, 0.0, 0.0)]),
    ),
)
POSITION = fuzzed_vector(3, -1.0, 1.0, p_valid=90)
RATE = fuzzed_vector(3, -5.0, 5.0, p_valid=90)

JOINTS = {
    "FreeJoint": {
        "position": POSITION,
        "orientation": QUATERNION,
        "angular_velocity": RATE,
        "velocity": RATE,
        "frame_position": POSITION,
        "frame_orientation": QUATERNION,
    },
    "FixedJoint": {"position": POSITION, "orientation": QUATERNION},
    "PrismaticJoint": {
        "position": POSITION,
        "orientation": QUATERNION,
        "initial_position": fuzzed(uniform(-1.0, 1.0), p_valid=90),
        "initial_velocity": fuzzed(uniform(-5.0, 5.0), p_valid=90),
    },
    "RevoluteJoint": {
        "position": POSITION,
        "orientation": QUATERNION,
        "initial_angle": fuzzed(uniform(-3.0, 3.0), p_valid=90),
        "initial_rate": fuzzed(uniform(-5.0, 5.0), p_valid=90),
    },
}


@st.composite
def joint(draw, parent):
    kind = draw(st.sampled_from(sorted(JOINTS)))
    kw = draw(overrides(JOINTS[kind], max_keys=2))
    if kind in ("PrismaticJoint", "RevoluteJoint"):
        kw["axis"] = draw(AXIS)
    kw["parent"] = draw(mostly(st.just(parent), st.sampled_from(["nope", "car", ""])))
    return (kind, kw)


INERTIA = mostly(
    st.tuples(uniform(0.1, 10.0), uniform(0.1, 10.0), uniform(0.1, 10.0)).filter(
        lambda d: d[0] + d[1] >= d[2] and d[1] + d[2] >= d[0] and d[0] + d[2] >= d[1]
    ),
    st.sampled_from(
        [
            [[2.0, 0.1, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 3.0]],
            (1.0, 1.0, 5.0),
            (0.0, 0.0, 0.0),
            (-1.0, 1.0, 1.0),
            [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            (float("nan"), 1.0, 1.0),
            (1.0, 1.0),
            np.eye(4).tolist(),
            "box",
            1e300,
        ]
    ),
)


@st.composite
def body(draw, name, parent):
    kw = {
        "name": name,
        "mass": draw(fuzzed(log_uniform(0.1, 1000.0), edges=(0.0, -1.0, 1e8), p_valid=90)),
        "inertia": draw(INERTIA),
        "joint": draw(joint(parent)),
    }
    if draw(st.booleans()):
        kw["com"] = draw(POSITION)
    return kw


STIFFNESS = fuzzed(log_uniform(1.0, 1e5), edges=(0.0, -1.0), p_valid=85)
DAMPING = fuzzed(uniform(0.0, 100.0), edges=(-1.0,), p_valid=85)
SMALL = fuzzed(uniform(-1.0, 1.0), p_valid=85)


def six(lo, hi):
    return mostly(
        st.tuples(*[uniform(lo, hi)] * 6),
        st.one_of(fuzzed_vector(6, lo, hi, p_valid=0), st.just((1.0,) * 5)),
        p_valid=85,
    )


ELEMENTS = {
    "Spring": {
        "stiffness": STIFFNESS,
        "free_length": fuzzed(uniform(0.0, 2.0), p_valid=75),
        "damping": DAMPING,
        "preload": SMALL,
    },
    "Bushing": {
        "stiffness": six(0.0, 1e4),
        "damping": six(0.0, 100.0),
        "offset": six(-0.1, 0.1),
        "preload": six(-10.0, 10.0),
    },
    "AirSpring": {
        "vertical_stiffness": STIFFNESS,
        "vertical_damping": DAMPING,
        "lateral_stiffness": STIFFNESS,
        "lateral_damping": DAMPING,
        "free_height": SMALL,
        "preload": fuzzed(uniform(-100.0, 100.0)),
    },
    "TorsionSpring": {
        "stiffness": STIFFNESS,
        "damping": DAMPING,
        "free_angle": SMALL,
        "preload": SMALL,
    },
    "EndStop": {
        "stiffness": STIFFNESS,
        "lower": st.one_of(st.none(), SMALL),
        "upper": st.one_of(st.none(), SMALL),
        "damping": DAMPING,
    },
    "ExternalForce": {
        "force": fuzzed_vector(3, -100.0, 100.0),
        "moment": fuzzed_vector(3, -10, 10),
    },
}
REQUIRED = {"Spring": ("stiffness", "free_length"), "Bushing": ("stiffness",)}
REQUIRED |= {"AirSpring": ("vertical_stiffness",), "TorsionSpring": ("stiffness",)}
REQUIRED |= {"EndStop": ("stiffness",), "ExternalForce": ()}


@st.composite
def element(draw, k, markers):
    kind = draw(st.sampled_from(sorted(ELEMENTS)))
    fields = ELEMENTS[kind]
    kw = draw(overrides(fields, max_keys=3))
    for name in REQUIRED[kind]:
        kw.setdefault(name, draw(fields[name]))
    kw["name"] = draw(mostly(st.just(f"e{k}"), st.sampled_from(["e0", "", "car", 7])))
    marker = mostly(st.sampled_from(markers), st.sampled_from(["nope", None]))
    kw["marker_i"] = draw(marker)
    if kind != "ExternalForce":
        others = [m for m in markers if m != kw["marker_i"]] or markers
        kw["marker_j"] = draw(
            mostly(st.sampled_from(others), st.sampled_from(["nope", kw["marker_i"]]))
        )
    return (kind, kw)


@st.composite
def magnet_part(draw):
    """A rail over the car, a magnet and a gap stop on it, as keyword dicts."""
    rail = {"name": "r", "origin": (0.0, 0.0, draw(uniform(0.001, 0.02)))}
    if draw(st.integers(0, 4)) == 0:
        rail["orientation"] = draw(QUATERNION)
    if draw(st.integers(0, 3)) == 0:
        n = draw(mostly(st.sampled_from([4, 50]), st.sampled_from([0, 2, 3])))
        spacing = draw(fuzzed(uniform(0.01, 0.5), p_valid=80))
        amp = draw(fuzzed(uniform(0.0, 1e-3), p_valid=80))
        rail["vertical_profile"] = ("Profile", n, spacing, amp)
    magnet = draw(
        overrides(
            {
                "length": fuzzed(uniform(0.0, 0.3)),
                "n_segments": fuzzed(st.integers(1, 5), edges=(0, -1, 2.0)),
                "initial_current": fuzzed(uniform(-5.0, 5.0)),
                "axis": AXIS,
                "position": POSITION,
            },
            max_keys=2,
        )
    )
    magnet.setdefault("position", (0.0, 0.0, 0.0))
    driver = draw(
        overrides(
            {"cutoff": fuzzed(log_uniform(10.0, 2000.0)), "current_limit": fuzzed(uniform(1, 20))},
            max_keys=1,
        )
    )
    stop = draw(
        overrides(
            {
                "landing_gap": st.one_of(st.none(), fuzzed(uniform(0.0, 0.02))),
                "stuck_gap": st.one_of(st.none(), fuzzed(uniform(0.0, 0.005))),
                "stiffness": fuzzed(log_uniform(1e3, 1e7), edges=(0.0, -1.0)),
                "damping": fuzzed(uniform(0.0, 1e3), edges=(-1.0,)),
            },
            max_keys=2,
        )
    )
    stop.setdefault("landing_gap", 0.01)
    return {"rail": rail, "magnet": magnet, "driver": driver, "stop": stop}


@st.composite
def model_description(draw):
    """A model as plain data; half of them valid in every field (``valid_only``)."""
    with valid_only(draw(st.booleans())):
        return _model_description(draw)


def _model_description(draw):
    desc = {"bodies": [draw(body("car", None))]}
    markers = ["mc", "mg"]
    if draw(st.booleans()):
        desc["bodies"].append(draw(body("arm", "car")))
        markers.append("ma")
    desc["markers"] = [
        {"name": "mc", "body": "car", "position": draw(POSITION)},
        {"name": "mg", "body": None, "position": (0.0, 0.0, -1.0)},
    ]
    if "ma" in markers:
        desc["markers"].append({"name": "ma", "body": "arm", "position": draw(POSITION)})
    if draw(mostly(st.just(False), st.just(True), p_valid=95)):
        desc["markers"].append({"name": "mx", "body": "nope"})
    n = draw(st.integers(0, 3))
    desc["elements"] = [draw(element(k, markers)) for k in range(n)]
    if draw(st.integers(0, 2)) == 0:
        desc["magnet"] = draw(magnet_part())
        car = desc["bodies"][0]
        if car["joint"][0] == "FreeJoint" and draw(st.integers(0, 9)) > 0:
            # the car under the rail: a positive gap at the start
            jkw = {k: v for k, v in car["joint"][1].items() if "position" not in k}
            car["joint"] = ("FreeJoint", jkw)
    if draw(st.integers(0, 4)) == 0:
        desc["gravity"] = draw(fuzzed_vector(3, -20.0, 20.0))
    desc["run"] = {
        "t_end": draw(uniform(0.05, 0.3)),
        "dt": draw(st.sampled_from([5e-4, 1e-3, 2e-3])),
        "method": draw(st.sampled_from(["rk4", "dopri5"])),
    }
    return desc


# --------------------------------------------------------------------------------------------
# building and running (in the child)
# --------------------------------------------------------------------------------------------
def _profile(n, spacing, amp):
    """A profile of ``n`` points from s = -5 m at ``spacing`` (junk spacing: junk points)."""
    try:
        s = -5.0 + float(spacing) * np.arange(n)
        z = float(amp) * np.sin(s)
    except (TypeError, ValueError):
        s, z = [spacing] * n, [amp] * n
    return maglev.guideway.Profile(s, z)


def build_model(desc: dict) -> maglev.Model:
    b = maglev.ModelBuilder()
    if "gravity" in desc:
        b.gravity = desc["gravity"]
    for kw in desc["bodies"]:
        kind, jkw = kw["joint"]
        b.add(maglev.Body(**{**kw, "joint": getattr(maglev, kind)(**jkw)}))
    for kw in desc["markers"]:
        b.add(maglev.Marker(**kw))
    for kind, kw in desc["elements"]:
        b.add(getattr(maglev, kind)(**kw))
    part = desc.get("magnet")
    if part:
        rail = dict(part["rail"])
        if "vertical_profile" in rail:
            rail["vertical_profile"] = _profile(*rail["vertical_profile"][1:])
        b.add(maglev.Rail(**rail))
        b.add(
            maglev.Magnet(
                "mag",
                "car",
                "r",
                law=maglev.EmPmLaw(),
                driver=maglev.CurrentDriver(**part["driver"]),
                **part["magnet"],
            ),
            maglev.GapStop("stop", "car", "r", (0.0, 0.0, 0.0), **part["stop"]),
        )
    return b.build()


def build_and_run(desc: dict):
    model = build_model(desc)
    y0 = model.initial_state()
    dy = np.asarray(model.derivative(0.0, y0))
    if not np.all(np.isfinite(dy)):
        return {"derivative at t = 0": dy}  # a non-finite outcome
    return maglev.simulate(model, **desc["run"])


def names(desc: dict) -> set[str]:
    out = {"gravity", "bodies", "markers", "elements", "rails", "magnets", "stops", "inertia"}
    out |= {"mass", "joint", "parent", "mag", "r", "stop", "mc", "mg", "ma", "mx"}
    for kw in desc["bodies"]:
        out |= set(kw) | {kw["name"], kw["joint"][0]} | set(kw["joint"][1])
    for kind, kw in desc["elements"]:
        out |= set(kw) | {kind, str(kw["name"])}
    for kw in desc["markers"]:
        out |= set(kw)
    part = desc.get("magnet")
    if part:
        out |= set(part["rail"]) | set(part["magnet"]) | set(part["stop"])
        out |= {"driver_cutoff", "cutoff", "current_limit", "vertical_profile", "s", "z"}
    return out


@fuzz(examples=90)
@given(desc=model_description())
def test_builder_models(desc):
    outcome = run_isolated(build_and_run, desc, names(desc))
    check(outcome, desc, f"build_and_run({desc!r})  # tests/fuzz/test_fuzz_builder.py")


#: Test name → (callable, names of an example), for ``fuzz_repro.py``.
REPRO = {"test_builder_models": (build_and_run, names)}
