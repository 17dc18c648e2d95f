"""Vehicles built from parameter files: the EMS urban car of seed 000 (issue #10).

:func:`load_vehicle` reads a vehicle's TOML parameter file (default: the packaged
:data:`DEFAULT_VEHICLE_FILE`) into checked :class:`VehicleParams`; ``build_vehicle`` and
``EmsVehicle`` (in :mod:`maglev.vehicles.ems`) turn them into a model. Every name is imported
on first use (PEP 562 module ``__getattr__``), so ``import maglev.vehicles`` stays cheap.
"""

from __future__ import annotations

import importlib

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (type checkers: True)

_NAMES: dict[str, tuple[str, ...]] = {
    "maglev.vehicles.params": ("DEFAULT_VEHICLE_FILE", "VehicleParams", "load_vehicle"),
    "maglev.vehicles.ems": ("EmsVehicle", "build_vehicle"),
}
"""The module that defines each public name."""

_WHERE = {name: module for module, names in _NAMES.items() for name in names}

__all__ = ["DEFAULT_VEHICLE_FILE", "EmsVehicle", "VehicleParams", "build_vehicle", "load_vehicle"]

if TYPE_CHECKING:  # the eager imports, for type checkers and IDEs
    from maglev.vehicles.ems import EmsVehicle, build_vehicle
    from maglev.vehicles.params import DEFAULT_VEHICLE_FILE, VehicleParams, load_vehicle


def __getattr__(name: str):
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'maglev.vehicles' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
