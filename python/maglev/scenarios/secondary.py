"""The conveyor with a secondary suspension (seed 002 §4.2): four magnet bodies on vertical
linear guides under the car body, each with a spring and damper and end stops.

Geometry and reference values (``docs/model.md``): the total stays 280 kg — car body
158.4 kg (inertia of the uniform 1.2 × 1.0 × 0.3 m box at that mass) and four magnets of
30.4 kg (150 × 20 × 60 mm, Table I of seed 001) on prismatic joints along the car's z axis.
Each guide carries a spring of stiffness k and a damper c = 2 ζ √(k m) with m = car body
mass / 4; its end stops allow ±2 mm of travel about the spring deflection at levitated
equilibrium. The landing skids act between the car body and the rails at the corners; a
magnet touching the rail is a stop on the magnet body.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from maglev._maglev import InvalidParameterError
from maglev.model import (
    Body,
    EndStop,
    FreeJoint,
    Marker,
    ModelBuilder,
    PrismaticJoint,
    Spring,
    box_inertia,
)

if TYPE_CHECKING:
    from maglev.magnet import CurrentDriver, EmPmLaw, LinearLaw, PdController
    from maglev.scenarios.conveyor import ConveyorDesign

SPRING_LENGTH = 0.1
"""Free length of the guide springs [m] (geometry only: the force depends on deflection);
longer where a soft spring's deflection plus the guide travel would reach half of it, so the
spring never passes through zero length."""


def spring_length(design: ConveyorDesign, gravity: float) -> float:
    """Free length [m] of the guide springs: :data:`SPRING_LENGTH`, or twice the deflection
    plus travel when that is longer."""
    return max(SPRING_LENGTH, 2.0 * (spring_deflection(design, gravity) + design.guide_travel))


def spring_deflection(design: ConveyorDesign, gravity: float) -> float:
    """Static compression [m] of a guide spring carrying a quarter of the car body."""
    return design.car_mass / 4.0 * gravity / design.secondary_stiffness


def spring_damping(design: ConveyorDesign) -> float:
    """Damper coefficient [N·s/m]: ζ = c / (2 √(k m)), m = car body mass / 4."""
    m = design.car_mass / 4.0
    return 2.0 * design.secondary_damping_ratio * math.sqrt(design.secondary_stiffness * m)


def resting_pose(design: ConveyorDesign, gravity: float) -> tuple[float, float]:
    """Car body height [m] and guide travel [m] of the conveyor at rest with 0 A: the car on
    its landing skids, each magnet pressed onto its lower end stop (a fixed point of the
    static balance of skid, spring, stop, weight and permanent-magnet force)."""
    k, s_eq = design.secondary_stiffness, spring_deflection(design, gravity)
    lower = s_eq - design.guide_travel
    skid_sink, stop_sink = 0.0, 0.0
    for _ in range(100):
        travel = lower - stop_sink
        magnet_gap = design.gap_landing + skid_sink - (travel - s_eq)
        pull = design.magnet_law().force(0.0, magnet_gap)
        stop_force = max(0.0, design.magnet_mass * gravity + k * travel - pull)
        stop_sink = stop_force / design.guide_stop_stiffness
        corner_load = design.car_mass / 4.0 * gravity + stop_force - k * travel
        skid_sink = max(0.0, corner_load / design.stop_stiffness)
    if not (math.isfinite(skid_sink) and math.isfinite(stop_sink)):  # pragma: no cover
        raise InvalidParameterError(
            f"secondary_stiffness = {k} N/m, guide_stop_stiffness = "
            f"{design.guide_stop_stiffness} N/m: no resting pose on the stops found"
        )
    return -(design.gap_landing + skid_sink), lower - stop_sink


def add_suspended_conveyor(
    b: ModelBuilder,
    design: ConveyorDesign,
    corners: dict[str, tuple[float, float]],
    law: EmPmLaw | LinearLaw,
    driver: CurrentDriver,
    controller: PdController,
    body_size: tuple[float, float, float],
    gravity: float,
    parent: str | None = None,
) -> None:
    """Adds the car body ``conveyor`` (its free joint to ``parent``: the ground, or a
    track frame), the four magnet bodies ``<corner>_magnet`` with their guides, springs,
    dampers, end stops, magnets and stops to ``b``."""
    k = design.secondary_stiffness
    s_eq = spring_deflection(design, gravity)

    def sensor(name: str, x: float, y: float) -> dict:
        if design.gap_sensor == "car_body":
            return {"sensor_body": "conveyor", "sensor_position": (x, y, 0.0)}
        return {}

    damping = spring_damping(design)
    length = spring_length(design, gravity)
    z_car, travel0 = resting_pose(design, gravity)
    b.add(
        Body(
            "conveyor",
            design.car_mass,
            box_inertia(design.car_mass, body_size) if design.inertia is None else design.inertia,
            joint=FreeJoint(parent=parent, position=(0.0, 0.0, z_car)),
        )
    )
    for name, (x, y) in corners.items():
        rail = "left" if y > 0 else "right"
        magnet = f"{name}_magnet"
        # The guide's joint frame sits s_eq below the corner, so that at the levitated
        # deflection the pole face is where the rigid conveyor's would be.
        b.add(
            Body(
                magnet,
                design.magnet_mass,
                box_inertia(design.magnet_mass, design.magnet_size),
                com=(0.0, 0.0, -design.magnet_size[2] / 2.0),
                joint=PrismaticJoint(
                    axis=(0.0, 0.0, 1.0),
                    parent="conveyor",
                    position=(x, y, -s_eq),
                    initial_position=travel0,
                ),
            ),
            Marker(f"{name}_guide", body="conveyor", position=(x, y, -s_eq)),
            Marker(f"{name}_spring_top", body="conveyor", position=(x, y, -s_eq + length)),
            Marker(f"{name}_pole", body=magnet),
            Spring(
                f"{name}_spring",
                marker_i=f"{name}_pole",
                marker_j=f"{name}_spring_top",
                stiffness=k,
                damping=damping,
                free_length=length,
            ),
            EndStop(
                f"{name}_guide_stop",
                marker_i=f"{name}_pole",
                marker_j=f"{name}_guide",
                lower=s_eq - design.guide_travel,
                upper=s_eq + design.guide_travel,
                stiffness=design.guide_stop_stiffness,
                damping=design.guide_stop_damping,
            ),
            design.magnet(
                name, magnet, rail, (0.0, 0.0, 0.0), law, driver, controller, **sensor(name, x, y)
            ),
            design.gap_stop(
                f"{name}_stop", "conveyor", rail, (x, y, 0.0), design.gap_landing, None
            ),
            design.gap_stop(
                f"{name}_rail_contact", magnet, rail, (0.0, 0.0, 0.0), None, design.gap_stuck
            ),
        )
