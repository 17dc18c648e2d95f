"""Test helper: run a simulation while recording maglev's run warnings, and check that they
agree with the result (a run that stopped early says so by warning, and every warning issued
is kept in ``Result.warnings``)."""

from __future__ import annotations

import warnings

from maglev.warnings import IncompleteRunWarning, MaglevWarning


def run_and_check(run, *args, **kwargs):
    """``run(*args, **kwargs)`` with MaglevWarnings recorded (other warnings still fail the
    test); returns the result with the recorded categories in ``result.caught``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MaglevWarning)
        result = run(*args, **kwargs)
    ours = [w for w in caught if issubclass(w.category, MaglevWarning)]
    categories = {w.category for w in ours}
    assert (IncompleteRunWarning in categories) == (not result.status.completed), (
        result.status,
        categories,
    )
    assert {str(w.message) for w in ours} == set(result.warnings)
    result.caught = categories
    return result
