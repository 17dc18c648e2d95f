"""Tests that ``import maglev`` and ``maglev --help`` stay light: the slow packages (SciPy's
signal and statistics packages, pandas, matplotlib, xarray) load on first use only, and every
public name of the package still resolves (PEP 562 lazy attributes)."""

from __future__ import annotations

import json
import subprocess
import sys

import maglev
import pytest

HEAVY = ("scipy.signal", "scipy.stats", "pandas", "matplotlib", "xarray")
"""Packages that must not be imported by ``import maglev`` or ``maglev --help``."""


def loaded_after(code: str) -> set[str]:
    """The modules in sys.modules after running ``code`` in a fresh interpreter."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    return set(json.loads(out.splitlines()[-1]))


def heavy_in(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m in HEAVY or m.startswith(tuple(h + "." for h in HEAVY)))


def test_import_maglev_loads_no_heavy_package():
    modules = loaded_after("import maglev")
    assert "maglev" in modules
    assert heavy_in(modules) == []
    # nor the submodules that pull them in
    assert {"maglev.analysis", "maglev.scenarios", "maglev.plot"}.isdisjoint(modules)


def test_cli_help_loads_no_heavy_package():
    code = (
        "import contextlib, io\n"
        "from maglev.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()) as buf:\n"
        "    try:\n"
        "        main(['--help'])\n"
        "    except SystemExit as exc:\n"
        "        assert exc.code == 0, exc.code\n"
        "assert 'liftoff' in buf.getvalue()\n"
    )
    modules = loaded_after(code)
    assert "maglev.cli" in modules
    assert heavy_in(modules) == []


def test_cli_help_as_a_module_exits_0():
    run = subprocess.run(
        [sys.executable, "-m", "maglev.cli", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    for command in ("liftoff", "sweep", "running", "running-study", "curve", "table"):
        assert command in run.stdout


def test_the_scenarios_load_without_signal_pandas_or_plotting():
    """Reading a scenario's signature (as ``maglev liftoff --help`` does) needs none of them."""
    modules = loaded_after("import maglev.scenarios, maglev.guideway")
    assert "maglev.scenarios.running" in modules
    assert heavy_in(modules) == []


def test_all_is_the_lazy_table():
    assert set(maglev.__all__) == set(maglev._WHERE) | set(maglev._SUBMODULES)
    assert len(maglev.__all__) == len(set(maglev.__all__))


@pytest.mark.parametrize("name", maglev.__all__)
def test_every_public_name_resolves(name):
    value = getattr(maglev, name)
    assert value is not None
    assert name in dir(maglev)
    if name in maglev._WHERE:
        module = sys.modules[maglev._WHERE[name]]
        assert value is getattr(module, name)
    else:
        assert value is sys.modules[f"maglev.{name}"]


def test_lazy_names_in_a_fresh_interpreter():
    code = (
        "import maglev\n"
        "from maglev import linearise, ModelBuilder, simulate\n"
        "import maglev.linear\n"
        "assert linearise is maglev.linear.linearise\n"
        "assert callable(maglev.scenarios.conveyor_liftoff)\n"
        "assert callable(maglev.analysis.psd)\n"
        "assert maglev.result.Result is maglev.Result\n"
        "assert maglev.control.lqr is not None\n"
        "from maglev import *\n"
        "assert simulate is maglev.simulate and ForceTable is maglev.ForceTable\n"
    )
    modules = loaded_after(code)
    assert {"maglev.analysis", "maglev.scenarios", "maglev.control"} <= modules


def test_unknown_names_raise_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        maglev.not_a_name  # noqa: B018
    with pytest.raises(AttributeError):
        maglev.__not_a_dunder__  # noqa: B018
    assert not hasattr(maglev, "not_a_name")


def test_version_reads_the_core():
    assert maglev.__version__ == maglev._maglev.__version__
    assert json.dumps(maglev.__version__)
