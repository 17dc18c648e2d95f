"""The Python API of the curved guideway: sections, alignments, ``curve()``, the track frame
and track rails in the model builder.

Truths used here, none taken from maglev: the JSON spec written out by hand (the sections of
``docs/track.md``, "Alignment"); the balancing cant ``−atan(κ v²/g)`` and the heading change
``κ_end·L/2`` of a clothoid from κ = 0; a circular arc of radius R from the origin heading
+x, ``x = R sin(s/R)``, ``y = R (1 − cos(s/R))``; a clothoid from κ = 0 as Fresnel integrals
(``scipy.special.fresnel``): with ``A = √(L/κ_end)`` and ``a = A√π``, ``x = a C(s/a)``,
``y = a S(s/a)``, ``ψ = s²/(2A²)``; the track frame ``Rz(ψ)·Rx(φ)`` written out here.
Units: SI (m, rad, 1/m).
"""

from __future__ import annotations

import json
import math
import pickle

import maglev
import matplotlib
import numpy as np
import pytest
from maglev import Body, FreeJoint, ModelBuilder, Rail, TrackFrame, TrackRail
from maglev.guideway import Alignment, Arc, Clothoid, Profile, Tangent, balancing_cant, curve

matplotlib.use("Agg")

G = 9.80665  # m/s²

needs_binding = pytest.mark.skipif(
    not hasattr(maglev._maglev, "Alignment"),
    reason="the compiled core has no Alignment binding yet (rebuild with maturin develop)",
)


def seed_curve() -> Alignment:
    """Seed 000's curve: 370 m tangent, 60 m clothoid, R = 800 m, cant 4° (left curve)."""
    cant = -math.radians(4.0)
    return Alignment(
        [
            Tangent(370.0),
            Clothoid(60.0, 0.0, 1 / 800, 0.0, cant),
            Arc(100.0, 1 / 800, cant),
            Clothoid(60.0, 1 / 800, 0.0, cant, 0.0),
            Tangent(50.0),
        ]
    )


# ---- sections: spec dicts -------------------------------------------------------------------
def test_section_specs_have_the_spec_keys():
    assert Tangent(20.0).spec() == {"type": "tangent", "length": 20.0, "cant": 0.0}
    assert Tangent(20.0, cant=0.01).spec() == {"type": "tangent", "length": 20.0, "cant": 0.01}
    assert Clothoid(15.0, 0.0, 0.02, 0.0, -0.0183).spec() == {
        "type": "clothoid",
        "length": 15.0,
        "curvature_start": 0.0,
        "curvature_end": 0.02,
        "cant_start": 0.0,
        "cant_end": -0.0183,
    }
    assert Clothoid(15.0, 0.0, 0.02).spec()["cant_start"] == 0.0
    assert Clothoid(15.0, 0.0, 0.02).spec()["cant_end"] == 0.0
    assert Arc(30.0, 0.02, -0.0183).spec() == {
        "type": "arc",
        "length": 30.0,
        "curvature": 0.02,
        "cant": -0.0183,
    }
    assert Arc(30.0, -0.02).spec()["cant"] == 0.0


def test_section_values_are_floats_and_sections_are_frozen():
    t = Tangent(np.int64(5))
    assert isinstance(t.length, float) and t.length == 5.0
    assert json.dumps(t.spec())  # plain JSON types
    with pytest.raises(AttributeError):
        t.length = 3.0  # type: ignore[misc]


def test_alignment_spec_matches_the_guideway_object_of_the_spec():
    a = Alignment(
        [
            Tangent(20.0),
            Clothoid(15.0, 0.0, 0.02, 0.0, -0.0183),
            Arc(30.0, 0.02, -0.0183),
        ],
        start_position=(1.0, -2.0),
        start_heading=0.5,
    )
    expected = {
        "start_position": [1.0, -2.0],
        "start_heading": 0.5,
        "sections": [
            {"type": "tangent", "length": 20.0, "cant": 0.0},
            {
                "type": "clothoid",
                "length": 15.0,
                "curvature_start": 0.0,
                "curvature_end": 0.02,
                "cant_start": 0.0,
                "cant_end": -0.0183,
            },
            {"type": "arc", "length": 30.0, "curvature": 0.02, "cant": -0.0183},
        ],
    }
    assert a.spec() == expected
    assert json.loads(a.to_json()) == expected
    assert isinstance(a.sections, tuple)
    assert a.length == 65.0
    assert a.section_starts == [0.0, 20.0, 35.0]


def test_alignment_defaults_and_round_trips():
    a = seed_curve()
    spec = a.spec()
    assert spec["start_position"] == [0.0, 0.0]
    assert spec["start_heading"] == 0.0
    assert Alignment.from_json(a.to_json()) == a
    assert Alignment.from_spec(spec) == a
    # omitted cants and start take their defaults, as in the core
    short = {"sections": [{"type": "arc", "length": 10.0, "curvature": 0.1}]}
    assert Alignment.from_spec(short) == Alignment([Arc(10.0, 0.1)])
    assert pickle.loads(pickle.dumps(a)) == a
    assert hash(a) == hash(Alignment.from_json(a.to_json()))


# ---- validation -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("make", "name"),
    [
        (
            lambda: Tangent(0.0),
            r"Tangent\.length = 0\.0: must be finite and >= 1e-06 m and <= 100000 m",
        ),
        (lambda: Tangent(-1.0), r"Tangent\.length"),
        (lambda: Tangent(math.inf), r"Tangent\.length"),
        (lambda: Tangent(math.nan), r"Tangent\.length"),
        (lambda: Tangent("10"), r"Tangent\.length"),
        (lambda: Tangent(10.0, cant=math.pi / 2), r"Tangent\.cant .*\(−π/2, π/2\) rad"),
        (lambda: Tangent(10.0, cant=math.nan), r"Tangent\.cant"),
        (lambda: Clothoid(-5.0, 0.0, 0.01), r"Clothoid\.length"),
        (lambda: Clothoid(5.0, math.nan, 0.01), r"Clothoid\.curvature_start .*1/m"),
        (lambda: Clothoid(5.0, 0.0, math.inf), r"Clothoid\.curvature_end"),
        (lambda: Clothoid(5.0, 0.0, 0.01, cant_start=-2.0), r"Clothoid\.cant_start"),
        (lambda: Clothoid(5.0, 0.0, 0.01, cant_end=1.6), r"Clothoid\.cant_end"),
        (lambda: Clothoid(100.0, 0.0, 2.0), r"Clothoid\.curvature_end .* 100\.0 rad"),
        (lambda: Arc(0.0, 0.01), r"Arc\.length"),
        (lambda: Arc(10.0, math.nan), r"Arc\.curvature .*finite"),
        (lambda: Arc(10.0, 0.01, cant=-1.6), r"Arc\.cant"),
        (lambda: Alignment([]), r"Alignment\.sections .*at least one"),
        (lambda: Alignment(Tangent(1.0)), r"Alignment\.sections"),
        (lambda: Alignment([Tangent(1.0), "arc"]), r"Alignment\.sections\[1\]"),
        (lambda: Alignment([Tangent(1.0)], start_position=(0.0,)), r"start_position"),
        (
            lambda: Alignment([Tangent(1.0)], start_position=(0.0, math.nan)),
            r"Alignment\.start_position\[1\]",
        ),
        (
            lambda: Alignment([Tangent(1.0)], start_heading=math.inf),
            r"Alignment\.start_heading .*rad",
        ),
        (
            lambda: Alignment.from_spec({"sections": [{"type": "spiral", "length": 1.0}]}),
            r"sections\[0\]\.type",
        ),
    ],
)
def test_bad_sections_and_alignments_name_the_parameter(make, name):
    with pytest.raises(maglev.InvalidParameterError, match=name):
        make()


def test_validation_errors_are_value_errors():
    with pytest.raises(ValueError, match="length"):
        Arc(-1.0, 0.0)


# ---- balancing cant and curve() -------------------------------------------------------------
def test_balancing_cant_is_minus_atan_of_the_lateral_acceleration_over_g():
    v = 80 / 3.6
    assert balancing_cant(1 / 800, v) == pytest.approx(-math.atan(v * v / 800 / G), rel=1e-15)
    assert balancing_cant(-1 / 800, v) == pytest.approx(math.atan(v * v / 800 / G), rel=1e-15)
    assert balancing_cant(0.01, 0.0) == 0.0
    assert balancing_cant(0.01, 10.0, gravity=1.0) == pytest.approx(-math.atan(1.0))
    k = np.array([0.0, 0.01, -0.01])
    np.testing.assert_allclose(balancing_cant(k, 10.0), -np.arctan(k * 100 / G), rtol=1e-15)
    with pytest.raises(maglev.InvalidParameterError, match="gravity"):
        balancing_cant(0.01, 10.0, gravity=0.0)
    with pytest.raises(maglev.InvalidParameterError, match="speed"):
        balancing_cant(0.01, math.nan)


def test_curve_builds_tangent_clothoid_arc_clothoid_tangent():
    cant = -math.radians(4.0)
    a = curve(800.0, 60.0, 100.0, cant=cant, lead_in=370.0, lead_out=50.0)
    assert a == seed_curve()
    assert a.length == pytest.approx(370 + 60 + 100 + 60 + 50)
    assert a.section_starts == pytest.approx([0, 370, 430, 530, 590])
    kinds = [type(sec) for sec in a.sections]
    assert kinds == [Tangent, Clothoid, Arc, Clothoid, Tangent]
    entry, arc, exit_ = a.sections[1:4]
    assert (entry.curvature_start, entry.curvature_end) == (0.0, 1 / 800)
    assert (entry.cant_start, entry.cant_end) == (0.0, cant)
    assert (arc.curvature, arc.cant, arc.length) == (1 / 800, cant, 100.0)
    assert (exit_.curvature_start, exit_.curvature_end) == (1 / 800, 0.0)
    assert (exit_.cant_start, exit_.cant_end) == (cant, 0.0)
    assert a.sections[0].cant == 0.0 and a.sections[-1].cant == 0.0


def test_curve_direction_signs_and_default_cant():
    v = 80 / 3.6
    left = curve(800.0, 60.0, 100.0, speed=v)
    right = curve(800.0, 60.0, 100.0, speed=v, direction="right")
    phi = -math.atan(v * v / (800 * G))  # independent of balancing_cant
    assert phi < 0
    assert left.sections[1].curvature == pytest.approx(1 / 800)
    assert left.sections[1].cant == pytest.approx(phi, rel=1e-14)
    assert right.sections[1].curvature == pytest.approx(-1 / 800)
    assert right.sections[1].cant == pytest.approx(-phi, rel=1e-14)
    assert [type(s) for s in left.sections] == [Clothoid, Arc, Clothoid]  # no lead tangents
    flat = curve(300.0, 20.0, 10.0)
    assert all(s.spec().get("cant", 0.0) == 0.0 for s in flat.sections)
    assert flat.sections[0].cant_end == 0.0
    no_transition = curve(300.0, 0.0, 10.0, cant=-0.05)
    assert no_transition.sections == (Arc(10.0, 1 / 300, -0.05),)
    spiral = curve(300.0, 20.0, 0.0)
    assert [type(s) for s in spiral.sections] == [Clothoid, Clothoid]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"radius": 0.0}, "radius"),
        ({"radius": -5.0}, "radius"),
        ({"transition_length": -1.0}, "transition_length"),
        ({"arc_length": math.nan}, "arc_length"),
        ({"transition_length": 0.0, "arc_length": 0.0}, "at least one"),
        ({"lead_in": -1.0}, "lead_in"),
        ({"lead_out": math.inf}, "lead_out"),
        ({"direction": "up"}, "direction"),
        ({"cant": 2.0}, r"cant .*\(−π/2, π/2\)"),
        ({"cant": 0.05, "speed": 10.0}, "not both"),
        ({"speed": -3.0}, "speed"),
        ({"speed": 10.0, "gravity": 0.0}, "gravity"),
    ],
)
def test_curve_rejects_bad_arguments(kwargs, name):
    args = {"radius": 300.0, "transition_length": 20.0, "arc_length": 30.0} | kwargs
    with pytest.raises(maglev.InvalidParameterError, match=name):
        curve(**args)


# ---- model builder: track frame, track rails, guideway --------------------------------------
def test_track_frame_spec_is_a_massless_body_on_a_track_joint():
    spec = TrackFrame(start=1.0, speed=3.0).spec()
    assert spec == {
        "name": "track",
        "mass": 0.0,
        "com": [0.0, 0.0, 0.0],
        "inertia": [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
        "joint": {
            "type": "track",
            "parent": None,
            "s0": 1.0,
            "speed": 3.0,
            "acceleration": 0.0,
        },
    }
    f = TrackFrame("carrier", start=2.0, speed=3.0, acceleration=0.5)
    assert f.spec()["name"] == "carrier"
    assert f.spec()["joint"]["acceleration"] == 0.5
    assert f.position(2.0) == pytest.approx(2.0 + 6.0 + 1.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"start": math.nan}, r"bodies\[track\]\.start .*m"),
        ({"speed": math.inf}, r"bodies\[track\]\.speed .*m/s"),
        ({"acceleration": "fast"}, r"bodies\[track\]\.acceleration"),
        ({"name": ""}, r"TrackFrame\.name"),
    ],
)
def test_track_frame_rejects_non_finite_motion(kwargs, name):
    with pytest.raises(maglev.InvalidParameterError, match=name):
        TrackFrame(**kwargs)


def test_track_frame_is_not_a_joint_of_a_body():
    with pytest.raises(maglev.ModelError, match=r"bodies\[car\]\.joint"):
        Body("car", 1.0, (1.0, 1.0, 1.0), joint=TrackFrame()).spec()  # type: ignore[arg-type]


def test_track_rail_spec_has_the_track_key_and_profiles():
    assert TrackRail("left", lateral=0.3).spec() == {
        "name": "left",
        "track": {"lateral": 0.3, "height": 0.0, "roll": 0.0},
    }
    s = np.arange(8) * 0.05
    vertical = Profile(s, 1e-3 * np.sin(s))
    lateral = Profile(s, 2e-3 * np.cos(s))
    spec = TrackRail(
        "guide",
        lateral=-0.4,
        height=0.02,
        roll=math.pi / 2,
        vertical_profile=vertical,
        lateral_profile=lateral,
    ).spec()
    assert spec["track"] == {"lateral": -0.4, "height": 0.02, "roll": math.pi / 2}
    assert spec["vertical_profile"]["s0"] == 0.0
    assert spec["vertical_profile"]["spacing"] == pytest.approx(0.05)
    np.testing.assert_allclose(spec["vertical_profile"]["values"], 1e-3 * np.sin(s))
    np.testing.assert_allclose(spec["lateral_profile"]["values"], 2e-3 * np.cos(s))
    for key in ("origin", "orientation", "body"):
        assert key not in spec  # left at the core's defaults
    with pytest.raises(maglev.InvalidParameterError, match=r"rails\[guide\]\.lateral_profile"):
        TrackRail("guide", lateral_profile=[1.0, 2.0]).spec()


@pytest.mark.parametrize("attr", ["lateral", "height", "roll"])
def test_track_rail_rejects_non_finite_placement(attr):
    with pytest.raises(maglev.InvalidParameterError, match=rf"rails\[left\]\.{attr}"):
        TrackRail("left", **{attr: math.nan})


def vehicle_builder(guideway: Alignment | None) -> ModelBuilder:
    b = ModelBuilder(guideway=guideway)
    b.add(
        TrackFrame(start=1.0, speed=3.0),
        Body("car", 100.0, (10.0, 20.0, 25.0), joint=FreeJoint(parent="track")),
        TrackRail("left", lateral=0.4),
        TrackRail("right", lateral=-0.4),
        Rail("straight"),
    )
    return b


def test_builder_spec_holds_guideway_track_body_and_track_rails():
    a = seed_curve()
    spec = vehicle_builder(a).spec()
    assert spec["guideway"] == a.spec()
    assert spec["bodies"][0] == TrackFrame(start=1.0, speed=3.0).spec()
    assert spec["bodies"][1]["joint"]["parent"] == "track"
    assert [r["name"] for r in spec["rails"]] == ["left", "right", "straight"]
    assert spec["rails"][0]["track"] == {"lateral": 0.4, "height": 0.0, "roll": 0.0}
    assert "track" not in spec["rails"][2]
    assert json.loads(vehicle_builder(a).to_json()) == spec


def test_builder_spec_has_no_guideway_key_without_one():
    b = ModelBuilder().add(Body("car", 1.0, (1.0, 1.0, 1.0)))
    assert "guideway" not in b.spec()
    with pytest.raises(maglev.InvalidParameterError, match="guideway"):
        ModelBuilder(guideway={"sections": []}).spec()  # type: ignore[arg-type]


def test_track_elements_need_a_guideway_to_build():
    with pytest.raises(maglev.ModelError, match=r"bodies\[track\].*guideway"):
        vehicle_builder(None).build()
    b = ModelBuilder().add(Body("car", 1.0, (1.0, 1.0, 1.0)), TrackRail("left"))
    with pytest.raises(maglev.ModelError, match=r"rails\[left\].*guideway"):
        b.build()


def test_add_rejects_other_things():
    with pytest.raises(TypeError, match="Alignment"):
        ModelBuilder().add(seed_curve())  # type: ignore[arg-type]


# ---- evaluation through the core ------------------------------------------------------------
@needs_binding
def test_evaluate_returns_the_named_columns():
    a = seed_curve()
    df = a.evaluate([0.0, 100.0, 450.0])
    assert list(df.columns) == [
        "s",
        "x",
        "y",
        "heading",
        "curvature",
        "curvature_rate",
        "cant",
        "cant_rate",
    ]
    assert len(df) == 3
    np.testing.assert_array_equal(df["s"], [0.0, 100.0, 450.0])
    assert len(a.evaluate(5.0)) == 1
    assert a.length == pytest.approx(a.compiled().length)
    assert a.section_starts == pytest.approx(a.compiled().section_starts)
    assert a.compiled() is a.compiled()  # built once


@needs_binding
@pytest.mark.parametrize(("radius", "cant"), [(50.0, -0.1), (800.0, 0.0), (-120.0, 0.07)])
def test_arc_matches_the_circle(radius, cant):
    length = 2.5 * abs(radius)  # beyond a quarter turn
    a = Alignment([Arc(length, 1 / radius, cant)])
    s = np.linspace(0.0, length, 41)
    df = a.evaluate(s)
    np.testing.assert_allclose(df["x"], radius * np.sin(s / radius), rtol=0, atol=1e-9 * length)
    np.testing.assert_allclose(
        df["y"], radius * (1 - np.cos(s / radius)), rtol=0, atol=1e-9 * length
    )
    np.testing.assert_allclose(df["heading"], s / radius, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(df["curvature"], 1 / radius, rtol=1e-15)
    np.testing.assert_allclose(df["cant"], cant, rtol=1e-15)
    np.testing.assert_array_equal(df["curvature_rate"], 0.0)
    np.testing.assert_array_equal(df["cant_rate"], 0.0)


@needs_binding
@pytest.mark.parametrize(("length", "kappa_end"), [(60.0, 1 / 800), (75.0, 0.125)])
def test_clothoid_from_zero_curvature_matches_the_fresnel_integrals(length, kappa_end):
    from scipy.special import fresnel

    cant_end = -0.07
    a = Alignment([Clothoid(length, 0.0, kappa_end, 0.0, cant_end)])
    s = np.linspace(0.0, length, 31)
    df = a.evaluate(s)
    big_a = math.sqrt(length / kappa_end)  # clothoid parameter A, κ = s / A²
    scale = big_a * math.sqrt(math.pi)
    fs, fc = fresnel(s / scale)  # scipy returns (S, C)
    np.testing.assert_allclose(df["x"], scale * fc, rtol=0, atol=1e-9)
    np.testing.assert_allclose(df["y"], scale * fs, rtol=0, atol=1e-9)
    np.testing.assert_allclose(df["heading"], s**2 / (2 * big_a**2), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(df["curvature"], s * kappa_end / length, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(df["curvature_rate"], kappa_end / length, rtol=1e-12)
    np.testing.assert_allclose(df["cant"], cant_end * s / length, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(df["cant_rate"], cant_end / length, rtol=1e-12)


@needs_binding
def test_curve_is_continuous_at_the_joints_and_turns_by_kappa_times_length():
    a = curve(300.0, 40.0, 70.0, speed=15.0, lead_in=20.0, lead_out=10.0)
    joints = np.asarray(a.section_starts[1:])
    eps = 1e-7
    before = a.evaluate(joints - eps)
    after = a.evaluate(joints)
    # position and heading are continuous (within what eps changes them)
    np.testing.assert_allclose(after["x"], before["x"], rtol=0, atol=2 * eps)
    np.testing.assert_allclose(after["y"], before["y"], rtol=0, atol=2 * eps)
    np.testing.assert_allclose(after["heading"], before["heading"], rtol=0, atol=1e-9)
    # so are curvature and cant: the clothoids ramp them
    np.testing.assert_allclose(after["curvature"], before["curvature"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(after["cant"], before["cant"], rtol=0, atol=1e-8)
    end = a.evaluate(a.length)
    assert end["heading"].iloc[0] == pytest.approx((40.0 + 70.0) / 300.0, rel=1e-12)
    assert end["curvature"].iloc[0] == 0.0
    assert end["cant"].iloc[0] == pytest.approx(0.0, abs=1e-15)
    mid = a.evaluate(20.0 + 40.0 + 35.0)
    assert mid["cant"].iloc[0] == pytest.approx(-math.atan(15.0**2 / (300.0 * G)), rel=1e-12)
    # mirror symmetry: the chord between the curve's ends points along its mean heading
    start_pt = a.evaluate(20.0)
    end_pt = a.evaluate(a.length - 10.0)
    across = (40.0 + 70.0) / 300.0 / 2 + math.pi / 2  # normal to the mean heading
    n = np.array([math.cos(across), math.sin(across)])
    p0 = np.array([start_pt["x"].iloc[0], start_pt["y"].iloc[0]])
    p1 = np.array([end_pt["x"].iloc[0], end_pt["y"].iloc[0]])
    assert np.dot(p1 - p0, n) == pytest.approx(0.0, abs=1e-9)


@needs_binding
def test_track_frame_is_rz_heading_times_rx_cant():
    a = Alignment([Arc(40.0, 0.02, -0.1)], start_position=(3.0, 4.0), start_heading=0.3)
    s = np.array([0.0, 10.0, 40.0])
    origins, rotations = a.track_frame(s)
    df = a.evaluate(s)
    assert origins.shape == (3, 3) and rotations.shape == (3, 3, 3)
    np.testing.assert_allclose(origins[:, 0], df["x"], rtol=1e-15)
    np.testing.assert_allclose(origins[:, 1], df["y"], rtol=1e-15)
    np.testing.assert_array_equal(origins[:, 2], 0.0)
    for k, (psi, phi) in enumerate(zip(df["heading"], df["cant"], strict=True)):
        rz = np.array(
            [[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]]
        )
        rx = np.array(
            [[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]]
        )
        np.testing.assert_allclose(rotations[k], rz @ rx, rtol=0, atol=1e-14)
    # negative cant on a left curve lowers the left (inner) side: y_t points down-left
    assert rotations[0][2, 1] < 0


@needs_binding
@pytest.mark.parametrize("s", [-1e-6, 40.0 + 1e-6, math.nan])
def test_evaluate_rejects_coordinates_off_the_alignment(s):
    a = Alignment([Arc(40.0, 0.02)])
    with pytest.raises(maglev.InvalidParameterError):
        a.evaluate([0.0, s])


@needs_binding
def test_plot_draws_the_plan_view():
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    a = seed_curve()
    ax = Figure().subplots()
    assert a.plot(ax) is ax
    line, joints = ax.get_lines()
    assert len(joints.get_xdata()) == len(a.sections) + 1
    np.testing.assert_allclose(joints.get_xdata()[0], 0.0)
    assert ax.get_xlabel() == "x [m]"
    ax2 = a.plot()
    assert ax2 is not None
    plt.close(ax2.figure)


@needs_binding
def test_builder_with_a_guideway_builds_a_model():
    model = vehicle_builder(seed_curve()).build()
    assert "car" in model.body_names
    layout = {j["body"]: j for j in model.joint_layout}
    assert layout["car"]["parent"] == "track"
    assert layout["car"]["nq"] == 7
