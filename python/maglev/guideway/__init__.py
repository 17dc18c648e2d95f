"""Guideway models: the curved alignment (tangents, clothoids, arcs, cant) and rail
irregularity profiles, their PSD forms, synthesis and versine bounds.

See :mod:`maglev.guideway.alignment`, :mod:`maglev.guideway.irregularity` and
``docs/guideway.md``.
"""

from maglev.guideway.alignment import (
    Alignment,
    Arc,
    Clothoid,
    Section,
    Tangent,
    balancing_cant,
    curve,
)
from maglev.guideway.irregularity import (
    DEFAULT_A,
    DEFAULT_BAND,
    DEFAULT_CHORD,
    DEFAULT_SPACING,
    DEFAULT_VERSINE_BOUND,
    CornerPsd,
    CyclesPsd,
    GermanPsd,
    PowerLawPsd,
    Profile,
    RailPsd,
    TabulatedPsd,
    VersineLimit,
    band_variance,
    limit_versine,
    synthesise,
    versine,
    versine_gain,
    versine_variance,
)
from maglev.guideway.spans import Spans, prescribed_deflection

__all__ = [
    "DEFAULT_A",
    "DEFAULT_BAND",
    "DEFAULT_CHORD",
    "DEFAULT_SPACING",
    "DEFAULT_VERSINE_BOUND",
    "Alignment",
    "Arc",
    "Clothoid",
    "CornerPsd",
    "CyclesPsd",
    "GermanPsd",
    "PowerLawPsd",
    "Profile",
    "RailPsd",
    "Section",
    "Spans",
    "TabulatedPsd",
    "Tangent",
    "VersineLimit",
    "balancing_cant",
    "band_variance",
    "curve",
    "limit_versine",
    "prescribed_deflection",
    "synthesise",
    "versine",
    "versine_gain",
    "versine_variance",
]
