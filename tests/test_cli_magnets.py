"""Tests of the command line's magnet options (`maglev liftoff --force-law/--force-table/--coil/
--sample-period/--sample-delay`) and of `maglev table`."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from maglev import cli  # noqa: E402
from maglev.result import Result  # noqa: E402
from maglev.tables import ForceTable  # noqa: E402

MAGNETS = ["front_left", "front_right", "rear_left", "rear_right"]
PNG = b"\x89PNG"


def fake_raw(n=11, voltage=None):
    """A small raw dict as the binding returns it: one body, four magnets, no stops."""
    t = np.linspace(0.0, 1.0, n)
    quat = np.zeros((n, 1, 4))
    quat[..., 0] = 1.0
    zeros3 = np.zeros((n, 1, 3))
    raw = {
        "t": t,
        "gap": np.full((n, 4), 3e-3),
        "gap_rate": np.zeros((n, 4)),
        "current": np.zeros((n, 4)),
        "current_ref": np.zeros((n, 4)),
        "force": np.full((n, 4), 686.7),
        "body_position": zeros3,
        "body_quaternion": quat,
        "body_velocity": zeros3,
        "body_angular_velocity": zeros3,
        "body_acceleration": zeros3,
        "stop_force": np.zeros((n, 0)),
        "events": [],
        "n_steps": 100,
        "n_rejected": 0,
        "wall_time": 0.001,
    }
    if voltage is not None:
        raw["voltage"] = np.tile(np.linspace(voltage[0], voltage[1], n)[:, None], (1, 4))
    return raw


@pytest.fixture
def calls(monkeypatch):
    seen: list[dict] = []

    def fake(**kwargs):
        seen.append(kwargs)
        coil = kwargs.get("coil", "current")
        meta = {"design": {"coil": coil, "supply_voltage": 48.0}}
        voltage = (-0.5, 7.2) if coil == "voltage" else None
        return Result.from_raw(fake_raw(voltage=voltage), MAGNETS, ["car_body"], meta)

    monkeypatch.setattr(cli, "_conveyor_liftoff", fake)
    return seen


def test_force_law_coil_and_sampling_options(calls, capsys):
    argv = ["liftoff", "--force-law", "table", "--coil", "voltage"]
    argv += ["--sample-period", "2e-4", "--sample-delay"]
    assert cli.main(argv) == 0
    assert calls == [
        {"force_law": "table", "coil": "voltage", "sample_period": 2e-4, "sample_delay": True}
    ]
    out = capsys.readouterr().out
    assert "coil voltage: -0.5 … 7.2 V (supply ±48 V, 15% used)" in out


def test_current_driver_prints_no_voltage(calls, capsys):
    assert cli.main(["liftoff", "--force-law", "linear", "--sample-period", "1e-3"]) == 0
    assert calls == [{"force_law": "linear", "sample_period": 1e-3}]
    assert "coil voltage" not in capsys.readouterr().out


def test_packaged_force_table_implies_table_law(calls):
    assert cli.main(["liftoff", "--force-table", "empm_conveyor"]) == 0
    assert calls == [{"force_law": "table", "force_table": "empm_conveyor"}]


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_force_table_from_a_file(calls, tmp_path, suffix):
    packaged = ForceTable.packaged("empm_conveyor")
    path = tmp_path / f"magnet{suffix}"
    packaged.to_csv(path) if suffix == ".csv" else packaged.to_npz(path)
    argv = ["liftoff", "--force-law", "table", "--force-table", str(path), "--coil", "voltage"]
    assert cli.main(argv) == 0
    (kwargs,) = calls
    table = kwargs["force_table"]
    assert isinstance(table, ForceTable)
    assert table.shape == packaged.shape
    assert np.allclose(table.lift, packaged.lift, rtol=1e-15, atol=0.0)
    assert kwargs["force_law"] == "table" and kwargs["coil"] == "voltage"


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--force-law", "empm", "--force-table", "empm_conveyor"], "needs --force-law table"),
        (["--sample-delay"], "--sample-delay needs --sample-period"),
        (["--force-table", "missing.npz"], "no such file"),
        (["--force-table", "magnet.txt"], "nor a .csv or .npz file"),
    ],
)
def test_bad_magnet_options_are_exit_2(calls, capsys, argv, message):
    assert cli.main(["liftoff", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert calls == []


@pytest.mark.parametrize(
    "argv",
    [
        ["--force-law", "spline"],
        ["--coil", "chopper"],
        ["--sample-period", "0"],
        ["--sample-period", "-1e-3"],
    ],
)
def test_bad_magnet_arguments_exit_2(calls, argv):
    with pytest.raises(SystemExit) as exc:
        cli.main(["liftoff", *argv])
    assert exc.value.code == 2
    assert calls == []


def test_real_voltage_coil_run_prints_its_voltage_range(capsys):
    argv = ["liftoff", "--force-table", "empm_conveyor", "--coil", "voltage", "--t-end", "8.5"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("coil voltage:"))
    low, high = (float(x) for x in line.split(":")[1].split("V")[0].split("…"))
    assert -2.0 < low < 0.0 < 6.5 < high < 48.0  # R·i_lift = 6.65 V plus L di/dt
    assert "supply ±48 V" in line


def test_table_command_prints_provenance_grid_and_ranges(capsys, tmp_path):
    surface, curves = tmp_path / "a" / "surface.png", tmp_path / "b" / "curves.png"
    argv = ["table", "ems_u_magnet", "--plot", str(surface), "--curves", str(curves)]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "generated by maglev.magnetics" in out
    assert "current   0 … 55 A, 23 knots (step 2.5 A)" in out
    assert "gap       6 … 14 mm, 17 knots (step 0.5 mm)" in out
    assert "lateral   0 … 15 mm, 13 knots (step 1.25 mm)" in out
    assert "mirrored: -15 … 15 mm" in out
    lift = ForceTable.packaged("ems_u_magnet").lift
    assert f"lift          0 … {lift.max():.6g} N" in out
    assert surface.read_bytes()[:4] == PNG and curves.read_bytes()[:4] == PNG


def test_table_command_on_a_graded_csv(capsys, tmp_path):
    current = np.array([-5.0, 0.0, 5.0])
    gap = np.array([1e-3, 2e-3, 4e-3, 8e-3])
    lift = 2.4639e-4 * (current[:, None] + 9.1) ** 2 / (gap[None, :] + 2.4e-3) ** 2
    path = tmp_path / "graded.csv"
    ForceTable(current, gap, lift=lift, provenance="hand-made\nsecond line").to_csv(path)
    curves = tmp_path / "curves.png"
    assert cli.main(["table", str(path), "--curves", str(curves), "--gaps", "2", "4"]) == 0
    out = capsys.readouterr().out
    assert "  hand-made\n  second line" in out
    assert "gap       1 … 8 mm, 4 knots (graded, steps 1…4 mm)" in out
    assert "guidance      none" in out and "flux_linkage  none" in out
    assert curves.read_bytes()[:4] == PNG


def test_default_gaps_are_knots_spread_over_the_range():
    gap = ForceTable.packaged("ems_u_magnet").gap
    assert cli._default_gaps(gap) == pytest.approx([6e-3, 8e-3, 10e-3, 12e-3])


def test_table_command_bad_source_and_gap(capsys):
    assert cli.main(["table", "nope"]) == 2
    assert "not a packaged table" in capsys.readouterr().err
    assert cli.main(["table", "empm_conveyor", "--curves", "x.png", "--gaps", "20"]) == 2
    assert "outside the table's gap range" in capsys.readouterr().err
