"""Fuzz suite setup: every test under tests/fuzz carries the ``fuzz`` marker; the profile
(fast by default, long with ``--fuzz-long`` or ``MAGLEV_FUZZ_LONG=1``) is read by
``fuzz_harness``."""

from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config, items):
    for item in items:
        if Path(item.path).resolve().is_relative_to(HERE):
            item.add_marker(pytest.mark.fuzz)
