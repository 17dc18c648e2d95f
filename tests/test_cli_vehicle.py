"""Tests of `maglev vehicle`: the EMS car on seed 000's guideway from the command line (short
real runs, a stand-in scenario for what reaches it), its JSON, files and exit codes."""

from __future__ import annotations

import maglev
import maglev.scenarios
import pytest
from maglev import cli
from test_cli import parse_json, run_cli

SHORT = ["--t-end", "1.2"]
"""1.2 s of the default guideway: the tangent only (~0.3 s of wall time per model)."""


def test_help_lists_the_command_and_its_options_with_units_and_defaults(capsys):
    code, out, _ = run_cli(capsys, ["--help"])
    assert code == 0 and "    vehicle" in out
    code, out, _ = run_cli(capsys, ["vehicle", "--help"])
    assert code == 0 and "--set KEY=VALUE" in out and "--speed KMH" in out
    sub = cli._subparser(cli._parser("vehicle"), "vehicle")
    helps = {a.option_strings[0]: a.help for a in sub._actions if a.option_strings}
    expected = {
        "--model": "(default: both)",
        "--speed": "[km/h] (default: 80)",
        "--seed": "(default: 0)",
        "--spans": "(default: interactive)",
        "--roughness": "[mm] (default: 5)",
        "--t-end": "[s] (default: when the front magnets reach the end of the guideway)",
        "--vehicle": "(default: the packaged EMS urban car)",
        "--set": "(default: none)",
    }
    for flag, text in expected.items():
        assert text in helps[flag], flag
    for flag in ("--plot", "--save", "--json", "--quiet"):
        assert flag in helps


def test_both_models_print_the_comparison(capsys):
    code, out, err = run_cli(capsys, ["vehicle", *SHORT])
    assert code == 0, err
    assert "linear law against force table" in out
    assert "did not reach the curve" in out  # 1.2 s: the tangent only
    assert "sperling_z" in out


def test_both_models_json(capsys, tmp_path):
    plot = tmp_path / "fig.png"
    code, out, err = run_cli(
        capsys, ["vehicle", *SHORT, "--json", "--plot", str(plot), "--save", str(tmp_path / "r.nc")]
    )
    assert code == 0, err
    record = parse_json(out)
    assert set(record) == {"command", "completed", "table", "findings", "cases", "meta", "files"}
    assert record["command"] == "vehicle" and record["completed"] is True
    assert [(row["model"], row["section"]) for row in record["table"]] == [
        (m, s) for m in ("linear", "table") for s in ("tangent", "clothoid", "curve")
    ]
    tangent = record["table"][0]
    assert tangent["samples"] == 41 and tangent["gap_max_mm"] > 10.0  # 1.0-1.2 s at 200 Hz
    assert record["table"][1]["gap_max_mm"] is None  # not reached: null, not NaN
    assert [c["label"] for c in record["cases"]] == ["linear", "table"]
    assert all(c["status"]["kind"] == "completed" for c in record["cases"])
    assert record["meta"]["t_end"] == 1.2 and record["meta"]["roughness_seed"] == 0
    assert 30.0 < record["findings"]["knee_current_A"] < 55.0
    files = record["files"]
    assert files["plot"] == str(plot)
    assert files["plot_lateral"] == str(tmp_path / "fig-lateral.png")
    assert (tmp_path / "fig-lateral.png").read_bytes()[:4] == b"\x89PNG"
    back = maglev.load(files["save"]["table"])
    assert back.meta["magnet_model"] == "table" and back.t[-1] == pytest.approx(1.2)


def test_one_model_prints_its_summary_and_per_section_peaks(capsys, tmp_path):
    argv = ["vehicle", "--model", "linear", *SHORT, "--spans", "rigid", "--roughness", "0"]
    code, out, err = run_cli(capsys, [*argv, "--plot", str(tmp_path / "one.png")])
    assert code == 0, err
    assert out.startswith("status: completed")
    assert "per section (car centre's s in [start, end); the tangent from t = 1 s):" in out
    assert "lateral_std_mm" in out and "bogie1_left_m1" in out
    assert (tmp_path / "one-lateral.png").exists()
    code, out, err = run_cli(capsys, [*argv, "--json"])
    assert code == 0, err
    record = parse_json(out)
    sections = record["summary"]["sections"]
    assert [s["section"] for s in sections] == ["tangent", "clothoid", "curve"]
    assert sections[0]["model"] == "linear"
    assert abs(sections[0]["lateral_max_mm"]) < 1e-6  # smooth, rigid, straight: no sway
    assert record["meta"]["magnet_model"] == "linear" and record["meta"]["spans"] == "rigid"


def test_quiet_prints_nothing(capsys):
    code, out, _ = run_cli(capsys, ["vehicle", "--model", "table", *SHORT, "--quiet"])
    assert code == 0 and out == ""


@pytest.fixture
def seen(monkeypatch):
    """The scenario replaced by one that records its arguments and refuses to run."""
    calls: list[tuple] = []

    def stand_in(*args, **kwargs):
        calls.append((args, kwargs))
        raise maglev.InvalidParameterError("t_end = 9.0 s: must be <= 1 s (stand-in)")

    monkeypatch.setattr(maglev.scenarios, "vehicle_curve", stand_in)
    monkeypatch.setattr(maglev.scenarios, "vehicle_linear_vs_nonlinear", stand_in)
    return calls


def test_options_reach_the_scenario(seen, capsys, tmp_path):
    car = tmp_path / "car.toml"
    car.write_text("")  # only its existence is checked here
    argv = ["vehicle", "--model", "table", "--speed", "60", "--seed", "7", "--spans", "prescribed"]
    argv += ["--roughness", "2.5", "--t-end", "9", "--vehicle", str(car)]
    argv += ["--set", "car.n_bogies=5", "control.q=[1e8, 1e3, 1.0]", "--set", "car.name=tram"]
    code, _, err = run_cli(capsys, argv)
    assert code == 2 and "(option --t-end)" in err
    ((args, kwargs),) = seen
    assert args == ("table", 60.0)
    assert kwargs == {
        "roughness_seed": 7,
        "spans": "prescribed",
        "roughness_mm": 2.5,
        "t_end": 9.0,
        "vehicle": car,
        "overrides": {"car.n_bogies": 5, "control.q": [1e8, 1e3, 1.0], "car.name": "tram"},
    }
    seen.clear()
    code, _, _ = run_cli(capsys, ["vehicle"])
    assert code == 2 and seen == [((), {})]  # both: only the options given are passed


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--model", "both2"], "invalid choice: 'both2'"),
        (["--speed", "-5"], "must be finite and > 0 [km/h]"),
        (["--seed", "-1"], "must be >= 0"),
        (["--roughness", "x"], "expected a number [mm]"),
        (["--spans", "soft"], "invalid choice: 'soft'"),
        (["--plot", "fig.xyz"], "the figure format must be one of"),
        (["--set", "car.n_bogies"], "--set 'car.n_bogies': must be KEY=VALUE"),
        (["--vehicle", "no/such/car.toml"], "--vehicle no/such/car.toml: no such file"),
    ],
)
def test_bad_options_exit_2_before_any_run(argv, fragment, capsys, seen):
    code, out, err = run_cli(capsys, ["vehicle", *argv])
    assert code == 2 and fragment in err and out == ""
    assert seen == []
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["--speed", "700"], "speed_kmh = 700.0: must be finite and > 0 km/h and <= 600 km/h"),
        (["--t-end", "100"], "t_end = 100.0 s: the car's front would leave the 580 m guideway"),
        (["--set", "car.n_bogies=0"], "car.n_bogies = 0: must be an integer >= 1"),
        (["--set", "car.nbogies=3"], "did you mean car.n_bogies?"),
    ],
)
def test_bad_input_from_the_scenario_exits_2_naming_it(argv, fragment, capsys):
    code, out, err = run_cli(capsys, ["vehicle", "--model", "table", *argv])
    assert code == 2 and fragment in err and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err


def test_a_run_that_does_not_complete_exits_3_with_its_status(capsys):
    """A current limit just above the 24.9 A trim: the coils cannot hold the car, which
    stops early (it swings onto the rails or falls away past the 1 m divergence bound)."""
    argv = ["vehicle", "--model", "table", "--t-end", "1", "--set", "magnet.current_limit=25"]
    code, out, err = run_cli(capsys, [*argv, "--json"])
    assert code == 3
    record = parse_json(out)
    kind = record["status"]["kind"]
    assert record["completed"] is False and kind in ("unstable", "collision")
    assert f"maglev vehicle: the run did not complete: {kind} at t = " in err
