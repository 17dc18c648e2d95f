"""Properties of the core's track lookups (hypothesis): a point placed at known coordinates
in the cross-section of a random alignment, at a random track coordinate, is found there —
its gap against a rail at a random lateral offset, height and face roll is the one placed."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from maglev import Body, EmPmLaw, FixedJoint, Magnet, ModelBuilder, TrackRail
from maglev.guideway import Alignment, Arc, Clothoid, Tangent

curvatures = st.floats(-0.05, 0.05)
cants = st.floats(-0.1, 0.1)


@st.composite
def alignments(draw) -> Alignment:
    """Three sections of 8–40 m: any of tangent, arc, clothoid, with cant."""
    sections = []
    for _ in range(3):
        length = draw(st.floats(8.0, 40.0))
        kind = draw(st.sampled_from(["tangent", "arc", "clothoid"]))
        if kind == "tangent":
            sections.append(Tangent(length, draw(cants)))
        elif kind == "arc":
            sections.append(Arc(length, draw(curvatures), draw(cants)))
        else:
            sections.append(
                Clothoid(length, draw(curvatures), draw(curvatures), draw(cants), draw(cants))
            )
    return Alignment(
        sections,
        start_position=(draw(st.floats(-50, 50)), draw(st.floats(-50, 50))),
        start_heading=draw(st.floats(-math.pi, math.pi)),
    )


def probe_gap(alignment: Alignment, point, rail: TrackRail) -> float:
    """The core's sensor gap of a magnet centred at world ``point`` (a body welded there,
    no track frame: the lookup starts from the nearest centre-line sample)."""
    builder = ModelBuilder(gravity=(0.0, 0.0, 0.0), guideway=alignment)
    builder.add(
        Body("probe", 1.0, (1.0, 1.0, 1.0), joint=FixedJoint(position=tuple(point))),
        rail,
        Magnet("m", "probe", rail.name, (0.0, 0.0, 0.0), EmPmLaw(), length=0.0, n_segments=1),
    )
    model = builder.build()
    raw = model.simulate(t_end=1e-6, dt=1e-6, output_dt=1e-6, method="rk4")
    return float(np.asarray(raw["gap"])[0, 0])


@settings(max_examples=40, deadline=None)
@given(
    alignment=alignments(),
    where=st.floats(0.05, 0.95),
    lateral=st.floats(-1.0, 1.0),
    height=st.floats(-0.3, 0.3),
    roll=st.floats(-math.pi, math.pi),
    gap=st.floats(1e-3, 2e-2),
    along_face=st.floats(-0.2, 0.2),
)
def test_a_point_placed_in_a_cross_section_is_found_there(
    alignment, where, lateral, height, roll, gap, along_face
):
    s = where * alignment.length
    origins, rotations = alignment.track_frame(np.array([s]))
    origin, rotation = origins[0], rotations[0]
    # In the cross-section (track y, z): the face point (d, h), the normal (−sin θ, cos θ),
    # the face direction (cos θ, sin θ); the point sits `gap` before the face.
    normal = np.array([-math.sin(roll), math.cos(roll)])
    face = np.array([math.cos(roll), math.sin(roll)])
    local = np.array([lateral, height]) - gap * normal + along_face * face
    point = origin + rotation @ np.array([0.0, local[0], local[1]])
    rail = TrackRail("rail", lateral=lateral, height=height, roll=roll)
    got = probe_gap(alignment, point, rail)
    assert abs(got - gap) < 1e-11, (got, gap, s)


def test_the_probe_is_a_real_lookup():
    """Sanity: moving the probe along the face normal changes its gap by the same amount."""
    alignment = Alignment([Arc(30.0, 0.04, -0.05)])
    rail = TrackRail("rail", lateral=0.3, roll=0.0)
    origins, rotations = alignment.track_frame(np.array([12.0]))
    up = rotations[0][:, 2]
    base = origins[0] + rotations[0] @ np.array([0.0, 0.3, -0.004])
    assert abs(probe_gap(alignment, base, rail) - 0.004) < 1e-12
    assert abs(probe_gap(alignment, base - 0.002 * up, rail) - 0.006) < 1e-12


def test_a_rail_frame_is_where_the_core_measures_the_gap():
    """A probe 3 mm before the face point P(s) along the normal of TrackRail.frame, on a
    clothoid with a cant ramp and both profiles on an oblique face, reads a 3 mm gap."""
    from maglev.guideway import Profile

    alignment = Alignment([Tangent(5.0), Clothoid(20.0, 0.0, 0.04, 0.0, -0.08)])
    grid = np.linspace(0.0, 25.0, 501)
    rail = TrackRail(
        "rail",
        lateral=0.4,
        height=0.05,
        roll=0.3,
        vertical_profile=Profile(grid, 1e-3 * np.sin(grid * 2.1)),
        lateral_profile=Profile(grid, 2e-3 * np.cos(grid * 1.3)),
    )
    for s in (3.0, 11.7, 19.2):
        points, frames = rail.frame(alignment, [s])
        normal = frames[0][:, 2]
        got = probe_gap(alignment, points[0] - 0.003 * normal, rail)
        assert abs(got - 0.003) < 1e-12, (s, got)
