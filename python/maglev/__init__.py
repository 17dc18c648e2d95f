"""maglev: fast dynamic simulation of magnetically levitated vehicles and conveyors.

Build a model (:class:`ModelBuilder`), run it (:func:`simulate`), or start from a ready
study in :mod:`maglev.scenarios`, e.g. ``maglev.scenarios.conveyor_liftoff()``.

``import maglev`` is cheap: every name below (and each submodule such as
:mod:`maglev.analysis`) is imported on first use (PEP 562 module ``__getattr__``), so that
the command line and scripts that need one part do not pay for SciPy's signal and
statistics packages, pandas or matplotlib.
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (type checkers: True)

_SUBMODULES = ("analysis", "digital", "fitting", "guideway", "linear", "magnetics", "scenarios")
"""Submodules reachable as attributes of the package (imported on first access)."""

_NAMES: dict[str, tuple[str, ...]] = {
    "maglev._maglev": (
        "InternalError",
        "InvalidParameterError",
        "MaglevError",
        "Model",
        "ModelError",
        "__version__",
    ),
    "maglev.io": ("load",),
    "maglev.linear": (
        "Equilibrium",
        "EquilibriumError",
        "LinearModel",
        "Stability",
        "equilibrium",
        "linearise",
    ),
    "maglev.magnet": (
        "CurrentDriver",
        "EmPmLaw",
        "LawEvaluation",
        "LinearLaw",
        "PdController",
        "Sampling",
        "StateFeedbackController",
        "VoltageCoil",
    ),
    "maglev.model": (
        "AirSpring",
        "Body",
        "Bushing",
        "EndStop",
        "ExternalForce",
        "FixedJoint",
        "FreeJoint",
        "GapStop",
        "Magnet",
        "Marker",
        "ModelBuilder",
        "PrismaticJoint",
        "Rail",
        "RevoluteJoint",
        "Spring",
        "TorsionSpring",
        "TrackFrame",
        "TrackRail",
        "box_inertia",
    ),
    "maglev.result": ("Event", "Result"),
    "maglev.simulation": ("simulate",),
    "maglev.tables": ("ForceTable",),
    "maglev.warnings": ("MaglevWarning",),
}
"""Where each public name lives: ``{module: names}``; add a name here to export it."""

_WHERE = {name: module for module, names in _NAMES.items() for name in names}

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
    "FixedJoint",
    "ForceTable",
    "FreeJoint",
    "GapStop",
    "InternalError",
    "InvalidParameterError",
    "LawEvaluation",
    "LinearLaw",
    "LinearModel",
    "MaglevError",
    "MaglevWarning",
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
    "Sampling",
    "Spring",
    "Stability",
    "StateFeedbackController",
    "TorsionSpring",
    "TrackFrame",
    "TrackRail",
    "VoltageCoil",
    "__version__",
    "analysis",
    "box_inertia",
    "digital",
    "equilibrium",
    "fitting",
    "guideway",
    "linear",
    "linearise",
    "load",
    "magnetics",
    "scenarios",
    "simulate",
]
"""Every public name: those of ``_NAMES`` and the ``_SUBMODULES`` (tests/test_import.py checks)."""


def __getattr__(name: str) -> object:
    """Import a public name or a submodule on first access and cache it on the package."""
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
    elif name.startswith("__"):
        raise AttributeError(f"module 'maglev' has no attribute {name!r}")
    else:  # a submodule: those of __all__, and e.g. maglev.control or maglev.result
        try:
            value = importlib.import_module(f"maglev.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"maglev.{name}":
                raise
            raise AttributeError(f"module 'maglev' has no attribute {name!r}") from None
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


if TYPE_CHECKING:  # the eager imports, for type checkers and IDEs
    from maglev import analysis, digital, fitting, guideway, linear, magnetics, scenarios
    from maglev._maglev import (
        InternalError,
        InvalidParameterError,
        MaglevError,
        Model,
        ModelError,
        __version__,
    )
    from maglev.io import load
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
    from maglev.warnings import MaglevWarning
