"""Ready-made studies from the seed papers."""

from maglev.scenarios.conveyor import ConveyorDesign, TrackRun, conveyor_liftoff, liftoff_model
from maglev.scenarios.magnets import MagnetModelStudy, magnet_model_study
from maglev.scenarios.running import (
    RunningStudy,
    conveyor_running,
    rail_profiles,
    running_stiffness_study,
    sensor_accelerations,
    trim_to_rails,
)
from maglev.scenarios.sweep import (
    SEED_002_STIFFNESSES,
    StiffnessSweep,
    secondary_stiffness_sweep,
)
from maglev.scenarios.vehicle import vehicle_curve
from maglev.scenarios.vehicle_study import (
    VehicleComparison,
    vehicle_linear_vs_nonlinear,
    vehicle_section_table,
)

__all__ = [
    "SEED_002_STIFFNESSES",
    "ConveyorDesign",
    "RunningStudy",
    "conveyor_running",
    "rail_profiles",
    "running_stiffness_study",
    "sensor_accelerations",
    "trim_to_rails",
    "StiffnessSweep",
    "TrackRun",
    "conveyor_liftoff",
    "liftoff_model",
    "MagnetModelStudy",
    "magnet_model_study",
    "secondary_stiffness_sweep",
    "VehicleComparison",
    "vehicle_curve",
    "vehicle_linear_vs_nonlinear",
    "vehicle_section_table",
]
