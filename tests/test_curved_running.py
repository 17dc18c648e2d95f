"""The conveyor riding a track frame over curved guideways: the same run as coasting on
straight rails when the alignment is straight, the loads of a canted arc in closed form,
and the twist a cant ramp forces on a rigid four-corner vehicle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from maglev import InvalidParameterError
from maglev.guideway import Alignment, Arc, Clothoid, Tangent, balancing_cant, curve
from maglev.scenarios import ConveyorDesign, conveyor_running
from maglev.scenarios.conveyor import CORNERS, RAIL_Y

GRAVITY = 9.80665
SPEED = 3.0


def test_a_straight_alignment_reproduces_the_coasting_run():
    """Same rails, same profiles: the track frame (no guidance force) changes only the
    coordinates, not the motion."""
    straight = conveyor_running(length=20.0, t_end=4.0)
    tracked = conveyor_running(
        alignment=Alignment([Tangent(20.0)]), t_end=4.0, guidance_stiffness=0.0
    )
    assert not straight.events and not tracked.events
    gap_error = np.abs(tracked.gap - straight.gap).max()
    position_error = np.abs(tracked.position - straight.position).max()
    assert gap_error < 1e-11, gap_error
    assert position_error < 1e-10, position_error
    # Not vacuous: the rails are rough.
    assert np.ptp(straight.gap) > 1e-4


@pytest.mark.parametrize("design", ["rigid", "balanced"])
def test_loads_on_a_canted_arc_match_the_closed_form(design):
    """At relative rest on an arc of curvature κ with cant φ, the car needs the force
    m (g cos φ − v²κ sin φ) along the canted up axis (the magnets) and m (g sin φ + v²κ cos φ)
    along the left axis (the guidance): at the balancing cant m √(g² + (v²κ)²) and 0."""
    kappa = 1.0 / 25.0
    cant = balancing_cant(kappa, SPEED) if design == "balanced" else 0.0
    alignment = Alignment([Arc(40.0, kappa, cant)])
    r = conveyor_running(alignment=alignment, irregular=False, t_end=8.0)
    mass = ConveyorDesign().mass
    steady = r.t > 6.0
    magnets = r.force[steady].sum(axis=1)
    guidance = r.element_force[steady, r.element_names.index("guidance")]
    # The bushing's force on the car, in world axes; into the canted left axis.
    heading = SPEED * r.t[steady] * kappa
    left = np.stack(
        [-np.sin(heading) * math.cos(cant), np.cos(heading) * math.cos(cant),
         np.full_like(heading, math.sin(cant))], axis=1,
    )  # fmt: skip
    lateral = np.einsum("ij,ij->i", guidance, left)
    a_c = SPEED**2 * kappa
    up_load = mass * (GRAVITY * math.cos(cant) - a_c * math.sin(cant))
    left_load = mass * (GRAVITY * math.sin(cant) + a_c * math.cos(cant))
    assert np.abs(magnets / up_load - 1.0).max() < 1e-6, (magnets.min(), up_load)
    assert np.abs(lateral - left_load).max() < 1e-3 * mass * GRAVITY, (lateral, left_load)
    if design == "balanced":
        assert up_load == pytest.approx(mass * math.hypot(GRAVITY, a_c), rel=1e-12)
        assert abs(left_load) < 1e-12
    else:
        assert left_load == pytest.approx(mass * a_c, rel=1e-12)


def test_a_cant_ramp_twists_the_rigid_conveyor_by_a_quarter_of_the_track_twist():
    """Along a clothoid whose cant ramps at φ', the rails twist by w = φ'·Δx·Δy over the
    magnets' base (Δx = 1 m, Δy = 0.8 m). A rigid car on four equally stiff corners can
    follow heave, roll and pitch but not twist: each corner takes w/4, with the diagonal
    sign pattern. The secondary suspension absorbs it."""
    alignment = curve(30.0, 6.0, 10.0, speed=SPEED, lead_in=4.0, lead_out=8.0)
    clothoid = alignment.sections[1]
    assert isinstance(clothoid, Clothoid)
    cant_rate = (clothoid.cant_end - clothoid.cant_start) / clothoid.length
    xs = [x for x, _ in CORNERS.values()]
    twist = abs(cant_rate) * (max(xs) - min(xs)) * 2.0 * RAIL_Y
    # Mid-clothoid, all corners on the ramp: the frame at s = 7 m (t = 2 s).
    rigid = conveyor_running(alignment=alignment, irregular=False, t_end=2.5)
    k = np.searchsorted(rigid.t, 2.0)
    dev = dict(zip(CORNERS, rigid.gap[k] - 3e-3, strict=True))
    pattern = {"front_left": -1, "front_right": 1, "rear_left": 1, "rear_right": -1}
    sign = np.sign(cant_rate) * -1.0
    share = sum(sign * pattern[c] * dev[c] for c in CORNERS) / 4.0
    assert share == pytest.approx(twist / 4.0, rel=2e-3), (share, twist / 4.0, dev)
    assert twist / 4.0 > 1e-3  # more than the ±1 mm allowance: a real finding
    suspended = conveyor_running(
        alignment=alignment, irregular=False, t_end=2.5, secondary_stiffness=25e3
    )
    assert np.abs(suspended.gap[k] - 3e-3).max() < 0.05 * twist / 4.0


def test_curved_runs_reject_conflicting_lengths_and_leave_the_guideway_with_an_event():
    alignment = Alignment([Tangent(5.0), Arc(5.0, 0.05)])
    with pytest.raises(InvalidParameterError, match="length"):
        conveyor_running(alignment=alignment, length=10.0)
    with pytest.raises(InvalidParameterError, match="t_end"):
        conveyor_running(alignment=alignment, t_end=10.0)
    r = conveyor_running(alignment=alignment, irregular=False)
    assert not r.events
    assert r.t[-1] == pytest.approx(math.floor((10.0 - 1.6) / SPEED * 100) / 100)
