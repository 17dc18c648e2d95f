"""Test-suite options: ``--fuzz-long`` runs the fuzz suite (tests/fuzz) in its long profile
(also ``MAGLEV_FUZZ_LONG=1``)."""

import os


def pytest_addoption(parser):
    parser.addoption(
        "--fuzz-long",
        action="store_true",
        default=False,
        help="fuzz suite: long profile (thousands of random examples; see tests/fuzz)",
    )


def pytest_configure(config):
    config.addinivalue_line("markers", "fuzz: fork-isolated hypothesis fuzz test (tests/fuzz)")
    if config.getoption("--fuzz-long"):
        os.environ["MAGLEV_FUZZ_LONG"] = "1"
