"""maglev: fast dynamic simulation of magnetically levitated vehicles and conveyors.

Build a model (:class:`ModelBuilder`), run it (:func:`simulate`), or start from a ready
study in :mod:`maglev.scenarios`, e.g. ``maglev.scenarios.conveyor_liftoff()``.
"""

from maglev import analysis, guideway, linear, scenarios
from maglev._maglev import (
    InternalError,
    InvalidParameterError,
    MaglevError,
    Model,
    ModelError,
    __version__,
)
from maglev.linear import (
    Equilibrium,
    EquilibriumError,
    LinearModel,
    Stability,
    equilibrium,
    linearise,
)
from maglev.magnet import (
    CurrentDriver,
    EmPmLaw,
    LawEvaluation,
    LinearLaw,
    PdController,
    Sampling,
    StateFeedbackController,
    VoltageCoil,
)
from maglev.model import (
    AirSpring,
    Body,
    Bushing,
    EndStop,
    ExternalForce,
    FixedJoint,
    FreeJoint,
    GapStop,
    Magnet,
    Marker,
    ModelBuilder,
    PrismaticJoint,
    Rail,
    RevoluteJoint,
    Spring,
    TorsionSpring,
    TrackFrame,
    TrackRail,
    box_inertia,
)
from maglev.result import Event, Result
from maglev.simulation import simulate
from maglev.tables import ForceTable

__all__ = [
    "AirSpring",
    "Body",
    "Bushing",
    "CurrentDriver",
    "EmPmLaw",
    "EndStop",
    "Equilibrium",
    "EquilibriumError",
    "Event",
    "ExternalForce",
    "ForceTable",
    "LawEvaluation",
    "Sampling",
    "StateFeedbackController",
    "VoltageCoil",
    "FixedJoint",
    "FreeJoint",
    "GapStop",
    "InternalError",
    "InvalidParameterError",
    "LinearLaw",
    "LinearModel",
    "MaglevError",
    "Magnet",
    "Marker",
    "Model",
    "ModelBuilder",
    "ModelError",
    "PdController",
    "PrismaticJoint",
    "Rail",
    "Result",
    "RevoluteJoint",
    "Spring",
    "Stability",
    "TorsionSpring",
    "TrackFrame",
    "TrackRail",
    "__version__",
    "box_inertia",
    "equilibrium",
    "linear",
    "linearise",
    "analysis",
    "guideway",
    "scenarios",
    "simulate",
]
