"""Warnings about a run's results, one category tree rooted at :class:`MaglevWarning`.

A :class:`maglev.Result` keeps the text of every warning issued for it in
``Result.warnings``; :func:`maglev.simulate` issues them with :func:`warnings.warn`, so
``warnings.simplefilter("error", maglev.MaglevWarning)`` turns them into exceptions and
``"ignore"`` silences them.

=================================  =======================================================
category                           issued when
=================================  =======================================================
:class:`IncompleteRunWarning`      the run stopped before ``t_end`` (see ``Result.status``)
:class:`SaturationWarning`         a controller's command sat at its limit for longer than
                                   :data:`SATURATION_THRESHOLD` of its on-time
:class:`StopPenetrationWarning`    a stop was pressed in beyond
                                   :data:`PENETRATION_FRACTION` of its free travel
:class:`NoLiftoffWarning`          a magnet never lifted off its landing stops although its
                                   controller was on
:class:`StepSizeWarning`           ``dt`` is past :data:`STEP_MARGIN` of RK4's stability
                                   bound for the fastest linear mode
:class:`EventChatterWarning`       a stop changed contact more than :data:`CHATTER_CHANGES`
                                   times
:class:`TableRangeWarning`         a force-table lookup left the table (``table_range``
                                   events) and was clamped to its edge
:class:`IgnoredParameterWarning`   a parameter was given that the configuration ignores
=================================  =======================================================
"""

from __future__ import annotations

__all__ = [
    "CHATTER_CHANGES",
    "PENETRATION_FRACTION",
    "SATURATION_THRESHOLD",
    "STEP_MARGIN",
    "EventChatterWarning",
    "IgnoredParameterWarning",
    "IncompleteRunWarning",
    "MaglevWarning",
    "NoLiftoffWarning",
    "SaturationWarning",
    "StepSizeWarning",
    "StopPenetrationWarning",
    "TableRangeWarning",
]

#: Longest uninterrupted stretch at the command limit, as a fraction of the controller's
#: on-time, before :class:`SaturationWarning` (and at least 0.1 s).
SATURATION_THRESHOLD = 0.2
#: Stop penetration, as a fraction of the stop's free travel (stuck to landing gap), before
#: :class:`StopPenetrationWarning`.
PENETRATION_FRACTION = 0.5
#: Fraction of RK4's stability bound for the fastest linear mode (``stable_step``, e.g.
#: 2.79/|λ| for a real mode) beyond which :class:`StepSizeWarning` is issued: closer to the
#: edge RK4 damps that mode wrongly (past it, :func:`maglev.simulate` refuses the step).
STEP_MARGIN = 0.8
#: Contact changes of one stop before :class:`EventChatterWarning`.
CHATTER_CHANGES = 20


class MaglevWarning(UserWarning):
    """Root of every warning issued by maglev."""


class IncompleteRunWarning(MaglevWarning):
    """The run stopped before its end time: collision, instability, step limit, …"""


class SaturationWarning(MaglevWarning):
    """A controller's command sat at its limit for long: the loop was open meanwhile."""


class StopPenetrationWarning(MaglevWarning):
    """A stop was pressed in far beyond a physical fraction of its travel."""


class NoLiftoffWarning(MaglevWarning):
    """A magnet never lifted off although its controller was on."""


class StepSizeWarning(MaglevWarning):
    """The step is large for the model's fastest linear mode: results may be inaccurate."""


class EventChatterWarning(MaglevWarning):
    """A contact switched back and forth many times (often a step too large)."""


class TableRangeWarning(MaglevWarning):
    """A force-table lookup left the table and was clamped to its edge."""


class IgnoredParameterWarning(MaglevWarning):
    """A parameter was given that the chosen configuration does not use."""
