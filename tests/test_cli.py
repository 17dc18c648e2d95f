"""Tests of the `maglev` command line with the scenario replaced by a fake (no compiled core)."""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import numpy as np
import pytest
from maglev import cli
from maglev.result import Result

MAGNETS = ["front_left", "front_right", "rear_left", "rear_right"]


def fake_raw(n=11):
    """A small raw dict as the binding returns it: one body, four magnets, no stops."""
    t = np.linspace(0.0, 1.0, n)
    quat = np.zeros((n, 1, 4))
    quat[..., 0] = 1.0
    zeros3 = np.zeros((n, 1, 3))
    return {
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


@pytest.fixture
def calls(monkeypatch):
    seen: list[dict] = []

    def fake(**kwargs):
        seen.append(kwargs)
        if kwargs.get("mass") == 13.0:
            raise ValueError("mass must be >= 100 kg, got 13")
        meta = {"mass": kwargs.get("mass", 280.0)}
        return Result.from_raw(fake_raw(), MAGNETS, ["car_body"], meta)

    monkeypatch.setattr(cli, "_conveyor_liftoff", fake)
    return seen


def test_liftoff_defaults_and_summary(calls, capsys):
    assert cli.main(["liftoff"]) == 0
    assert calls == [{}]
    out = capsys.readouterr().out
    assert "front_left" in out and "real-time factor" in out


def test_liftoff_overrides_and_plot(calls, capsys, tmp_path):
    path = tmp_path / "sub" / "liftoff.png"
    argv = ["liftoff", "--mass", "300", "--dt", "1e-4", "--t-end", "5", "--method", "dopri5"]
    argv += ["--n-segments", "3", "--plot", str(path)]
    assert cli.main(argv) == 0
    assert calls == [{"mass": 300.0, "dt": 1e-4, "t_end": 5.0, "method": "dopri5", "n_segments": 3}]
    assert path.read_bytes()[:4] == b"\x89PNG"
    assert str(path) in capsys.readouterr().out


def test_bad_input_from_scenario_is_exit_2_without_traceback(calls, capsys):
    assert cli.main(["liftoff", "--mass", "13"]) == 2
    err = capsys.readouterr().err
    assert "error: mass must be >= 100 kg" in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "argv",
    [
        ["liftoff", "--mass", "-1"],
        ["liftoff", "--dt", "0"],
        ["liftoff", "--t-end", "nan"],
        ["liftoff", "--method", "euler"],
        ["liftoff", "--n-segments", "0"],
        ["fly"],
        [],
    ],
)
def test_bad_arguments_exit_2(calls, capsys, argv):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    assert calls == []
    assert "Traceback" not in capsys.readouterr().err


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.startswith("maglev ")


# ---- the whole command line: every study, --help, --json, --quiet, --save, exit codes --------
def _no_nan(token):
    raise AssertionError(f"not JSON: {token}")


def run_cli(capsys, argv):
    """``maglev argv``: (exit code, stdout, stderr); argparse's exits give their code."""
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def parse_json(out: str) -> dict:
    """The single JSON object on stdout (NaN/Infinity tokens refused)."""
    record = json.loads(out, parse_constant=_no_nan)
    assert isinstance(record, dict)
    return record


SHORT = {
    "liftoff": ["--t-end", "8.5"],
    "running": ["--t-end", "1.5"],
    "running-study": ["--stiffness", "none", "25e3", "--t-end", "1.5"],
    "curve": ["--t-end", "1.5", "--smooth", "--secondary-stiffness", "25e3"],
    "sweep": ["--stiffness", "30e3", "--no-rigid", "--t-end", "8.5"],
}
"""Short real runs of each study (well under a second each)."""


def test_top_level_help_lists_every_command(capsys):
    code, out, _ = run_cli(capsys, ["--help"])
    assert code == 0
    for command in ("liftoff", "running", "running-study", "curve", "sweep", "table"):
        assert f"    {command}" in out


def _options(command: str):
    """The options of ``command`` outside the output group: (action, group title)."""
    parser = cli._parser(command)
    sub = cli._subparser(parser, command)
    for group in sub._action_groups:
        if group.title in ("output", "options", "positional arguments"):
            continue
        yield from ((a, group.title) for a in group._group_actions)


@pytest.mark.parametrize("command", ["liftoff", "running", "running-study", "curve", "sweep"])
def test_every_option_shows_its_unit_and_default(command, capsys):
    options = list(_options(command))
    assert len(options) > 20
    for action, _ in options:
        assert "(default" in action.help, action.option_strings
        if action.type is not None:  # a number: its unit in brackets
            assert re.search(r"\[[^\]]+\] \(default", action.help), action.option_strings
    code, out, _ = run_cli(capsys, [command, "--help"])
    assert code == 0
    assert "--plot FILE" in out and "--save FILE" in out and "--json" in out and "--quiet" in out


def test_help_defaults_are_the_scenarios():
    """The defaults shown are read from the signatures and ConveyorDesign."""
    import dataclasses
    import inspect

    from maglev.scenarios import (
        ConveyorDesign,
        conveyor_liftoff,
        conveyor_running,
        running_stiffness_study,
        secondary_stiffness_sweep,
    )

    def help_of(command, flag):
        for action, _ in _options(command):
            if flag in action.option_strings:
                return action.help
        raise AssertionError(flag)

    def default(function, name):
        return inspect.signature(function).parameters[name].default

    fields = {f.name: f.default for f in dataclasses.fields(ConveyorDesign)}
    assert f"[kg] (default: {fields['mass']:g})" in help_of("liftoff", "--mass")
    assert f"[A] (default: {fields['current_limit']:g})" in help_of("curve", "--current-limit")
    assert f"[s] (default: {default(conveyor_liftoff, 't_end'):g})" in help_of("liftoff", "--t-end")
    t_up = " ".join(f"{x:g}" for x in default(conveyor_liftoff, "t_up"))
    assert f"[s] (default: {t_up})" in help_of("sweep", "--t-up")
    assert f"[m/s] (default: {default(conveyor_running, 'speed'):g})" in help_of(
        "running", "--speed"
    )
    window = default(running_stiffness_study, "window_start")
    assert f"(default: {window:g})" in help_of("running-study", "--window-start")
    stiff = " ".join(f"{x:g}" for x in default(secondary_stiffness_sweep, "stiffnesses"))
    assert f"[N/m] (default: {stiff})" in help_of("sweep", "--stiffness")
    assert f"(default: {fields['coil']})" in help_of("running", "--coil")
    assert "(default: off, irregular = True)" in help_of("curve", "--smooth")
    assert "(default: 32.0)" in help_of("running", "--length")  # conveyor_running's docstring
    assert f"(default: {cli.CURVE_DEFAULTS['radius']:g})" in help_of("curve", "--radius")


def test_liftoff_prints_the_real_time_factor_once(calls, capsys):
    code, out, _ = run_cli(capsys, ["liftoff"])
    assert code == 0
    assert out.count("real-time factor") == 1


@pytest.mark.parametrize("command", list(SHORT))
def test_every_study_runs(command, capsys, tmp_path):
    plot = tmp_path / "fig" / f"{command}.png"
    code, out, err = run_cli(capsys, [command, *SHORT[command], "--plot", str(plot)])
    assert code == 0, err
    assert plot.read_bytes()[:4] == b"\x89PNG"
    assert f"figure written to {plot}" in out
    assert "Traceback" not in err
    if command in ("liftoff", "running", "curve"):
        assert out.count("real-time factor") == 1
        assert "front_left" in out
    if command in ("running", "curve"):
        assert "peak gap deviation from nominal" in out and "car-body acceleration" in out
    if command == "curve":
        assert "curve: 32 m: tangent 4 m → clothoid 6 m → arc 10 m" in out
    if command == "running-study":
        assert "no spring" in out and "25 kN/m" in out
    if command == "sweep":
        assert "30 kN/m" in out and "rigid" not in out


@pytest.mark.parametrize("command", list(SHORT))
def test_json_is_one_valid_object(command, capsys):
    code, out, err = run_cli(capsys, [command, *SHORT[command], "--json"])
    assert code == 0, err
    record = parse_json(out)
    assert record["command"] == command
    assert record["completed"] is True
    runs = record["cases"] if "cases" in record else [record]
    for run in runs:
        assert run["real_time_factor"] > 1.0
        assert run["summary"]["duration_s"] > 1.0
        magnets = run["summary"]["magnets"]
        assert set(magnets) == set(MAGNETS)
        assert all(2e-3 < m["gap_mean_m"] < 4e-3 for m in magnets.values())
        assert isinstance(run["events"], list)
        assert isinstance(run["meta"], dict) and "scenario" in run["meta"]
    if "cases" in record:
        assert len(record["table"]) == len(record["cases"])
    if command == "liftoff":
        kinds = {e["kind"] for e in record["events"]}
        assert {"liftoff", "touchdown"} <= kinds
        assert record["meta"]["design"]["mass"] == 280.0
    if command == "running-study":
        assert record["table"][0]["stiffness_N_per_m"] is None  # NaN → null
    if command in ("running", "curve"):
        assert set(record["summary"]["acceleration_std_m_per_s2"]) == {
            f"sensor{k}" for k in range(1, 5)
        }


@pytest.mark.parametrize("command", list(SHORT))
def test_quiet_prints_nothing(command, capsys, tmp_path):
    plot = tmp_path / "q.png"
    code, out, err = run_cli(capsys, [command, *SHORT[command], "--quiet", "--plot", str(plot)])
    assert code == 0, err
    assert out == "" and err == ""
    assert plot.exists()


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["running", "--speed", "0"], "--speed: must be finite and > 0"),
        (["running", "--irregularity-seed", "-1"], "--irregularity-seed: must be >= 0"),
        (["running-study", "--stiffness", "soft"], "--stiffness: expected a number"),
        (["curve", "--direction", "up"], "invalid choice"),
        (["curve", "--radius", "abc"], "--radius: expected a number"),
        (["sweep", "--window", "3"], "expected 2 arguments"),
        (["sweep", "--secondary-stiffness", "3e4"], "unrecognized arguments"),
        (["liftoff", "--lqr-q", "1"], "expected 2 arguments"),
        (["liftoff", "--bogus"], "unrecognized arguments"),
    ],
)
def test_bad_options_exit_2_naming_the_option(argv, fragment, capsys):
    code, _, err = run_cli(capsys, argv)
    assert code == 2
    assert fragment in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["running", "--t-end", "100"], "t_end = 100.0 s"),
        (["running", "--length", "1"], "length = 1.0 m"),
        (["curve", "--transition-length", "0", "--arc-length", "0"], "transition_length = 0"),
        (["liftoff", "--sensor-noise", "1e-6"], "sensor_noise = 1e-06"),
    ],
)
def test_bad_input_from_the_scenario_exits_2_with_the_option(argv, fragment, capsys):
    code, out, err = run_cli(capsys, argv)
    assert code == 2
    assert fragment in err and "Traceback" not in err
    assert out == ""


def test_the_error_names_the_command_line_option(capsys):
    code, _, err = run_cli(capsys, ["running", "--t-end", "100"])
    assert code == 2
    assert err.strip().endswith("(option --t-end)")


@pytest.mark.parametrize("command", ["liftoff", "running", "running-study", "curve", "sweep"])
@pytest.mark.parametrize("name", ["out.xyz", "out", "figure.png.bak"])
def test_plot_with_an_unknown_format_is_refused_before_the_run(command, name, capsys, monkeypatch):
    import maglev.scenarios

    def refuse(*args, **kwargs):
        raise AssertionError("the run started")

    def refusing(original):
        return functools.wraps(original)(lambda *args, **kwargs: refuse())

    for scenario in (
        "conveyor_liftoff",
        "conveyor_running",
        "running_stiffness_study",
        "secondary_stiffness_sweep",
    ):  # wrapped: the parser reads the defaults from the signatures
        original = getattr(maglev.scenarios, scenario)
        monkeypatch.setattr(maglev.scenarios, scenario, refusing(original))
    monkeypatch.setattr(cli, "_conveyor_liftoff", refuse)
    code, out, err = run_cli(capsys, [command, "--plot", name])
    assert code == 2
    assert "argument --plot" in err and "figure format must be one of" in err
    assert out == ""


def test_table_plot_formats_are_checked_too(capsys):
    code, _, err = run_cli(capsys, ["table", "ems_u_magnet", "--curves", "c.docx"])
    assert code == 2 and "figure format" in err


def test_figure_formats_are_matplotlibs():
    from matplotlib.figure import Figure

    supported = set(Figure().canvas.get_supported_filetypes())
    assert cli.FIGURE_FORMATS <= supported


class _Stopped(Result):
    """A result whose run stopped early (as Result.status will report it)."""

    @property
    def status(self):
        from types import SimpleNamespace

        return SimpleNamespace(
            kind="collision",
            time=0.5,
            element="front_left_stop",
            message="the magnet hit the rail",
            completed=False,
        )


@pytest.fixture
def stopped(monkeypatch):
    def fake(**kwargs):
        result = Result.from_raw(fake_raw(), MAGNETS, ["car_body"], {"mass": 280.0})
        result.__class__ = _Stopped
        return result

    monkeypatch.setattr(cli, "_conveyor_liftoff", fake)


def test_a_run_that_did_not_complete_exits_3_after_its_status(stopped, capsys):
    code, out, err = run_cli(capsys, ["liftoff"])
    assert code == cli.EXIT_INCOMPLETE == 3
    assert "front_left" in out  # the summary is still printed
    assert "did not complete: collision at t = 0.5 s (front_left_stop)" in err
    assert "the magnet hit the rail" in err


def test_json_of_a_run_that_did_not_complete(stopped, capsys):
    code, out, err = run_cli(capsys, ["liftoff", "--json"])
    assert code == 3
    record = parse_json(out)
    assert record["completed"] is False
    assert record["status"] == {
        "kind": "collision",
        "time_s": 0.5,
        "element": "front_left_stop",
        "message": "the magnet hit the rail",
        "completed": False,
    }
    assert "collision" in err


def test_json_without_samples_has_no_nan(monkeypatch, capsys):
    def fake(**kwargs):
        raw = fake_raw(n=1)
        raw["wall_time"] = 0.0
        return Result.from_raw(raw, MAGNETS, ["car_body"], {"ratio": float("nan")})

    monkeypatch.setattr(cli, "_conveyor_liftoff", fake)
    code, out, _ = run_cli(capsys, ["liftoff", "--json"])
    assert code == 0
    record = parse_json(out)
    assert record["real_time_factor"] is None  # nan: nothing simulated
    assert record["meta"]["ratio"] is None


def test_save_is_refused_before_the_run_without_result_save(calls, capsys, monkeypatch, tmp_path):
    monkeypatch.delattr(Result, "save", raising=False)
    code, _, err = run_cli(capsys, ["liftoff", "--save", str(tmp_path / "r.nc")])
    assert code == 2
    assert "--save" in err and "Result.save" in err
    assert calls == []


needs_save = pytest.mark.skipif(not hasattr(Result, "save"), reason="Result.save not there yet")


@needs_save
def test_save_writes_a_result_that_loads_back(capsys, tmp_path):
    import maglev

    path = tmp_path / "runs" / "running.nc"
    code, out, err = run_cli(capsys, ["running", "--t-end", "1.5", "--save", str(path)])
    assert code == 0, err
    assert f"result written to {path}" in out
    loaded = maglev.load(path)
    assert loaded.t[-1] == pytest.approx(1.5)
    assert loaded.meta["speed"] == 3.0


@needs_save
def test_a_study_saves_one_file_per_case(capsys, tmp_path):
    path = tmp_path / "study.nc"
    argv = ["running-study", *SHORT["running-study"], "--save", str(path), "--json"]
    argv += ["--csv", str(tmp_path / "study.csv")]
    code, out, err = run_cli(capsys, argv)
    assert code == 0, err
    files = parse_json(out)["files"]
    assert sorted(Path(p).name for p in files["save"].values()) == [
        "study-25_kN_m.nc",
        "study-no_spring.nc",
    ]
    assert all(Path(p).exists() for p in files["save"].values())
    assert (tmp_path / "study.csv").read_text().startswith("label,")


@pytest.mark.skipif(
    not hasattr(Result.from_raw(fake_raw(), MAGNETS, ["car_body"], {}), "status"),
    reason="Result.status not there yet",
)
def test_json_status_of_a_real_run(capsys):
    code, out, _ = run_cli(capsys, ["liftoff", "--t-end", "8.5", "--json"])
    assert code == 0
    status = parse_json(out)["status"]
    assert status["kind"] == "completed" and status["completed"] is True
    assert status["time_s"] == pytest.approx(8.5)


def test_sweep_csv(capsys, tmp_path):
    csv = tmp_path / "t" / "sweep.csv"
    code, out, err = run_cli(capsys, ["sweep", *SHORT["sweep"], "--csv", str(csv)])
    assert code == 0, err
    lines = csv.read_text().splitlines()
    assert lines[0].startswith("label,stiffness_N_per_m,levitated")
    assert len(lines) == 2 and lines[1].startswith("30 kN/m,30000.0,True")


def test_curve_options_reach_the_alignment(capsys):
    argv = ["curve", "--radius", "50", "--transition-length", "4", "--arc-length", "5"]
    argv += ["--lead-in", "3", "--lead-out", "3", "--direction", "right", "--cant", "0.02"]
    argv += ["--t-end", "1", "--smooth", "--json"]
    code, out, err = run_cli(capsys, argv)
    assert code == 0, err
    summary = parse_json(out)["summary"]
    assert summary["alignment_length_m"] == pytest.approx(3 + 4 + 5 + 4 + 3)
    assert summary["max_curvature_per_m"] == pytest.approx(1 / 50)
    assert summary["max_cant_rad"] == pytest.approx(0.02)


def test_options_given_are_all_that_is_passed(monkeypatch, capsys):
    import maglev.scenarios

    seen = []

    @functools.wraps(maglev.scenarios.conveyor_running)
    def fake(**kwargs):
        seen.append(kwargs)
        raise ValueError("stop here")

    monkeypatch.setattr(maglev.scenarios, "conveyor_running", fake)
    argv = ["running", "--speed", "2", "--smooth", "--lqr-q", "1e6", "100", "--coil", "voltage"]
    code, _, err = run_cli(capsys, argv)
    assert code == 2 and "stop here" in err
    assert seen == [{"speed": 2.0, "irregular": False, "lqr_q": (1e6, 100.0), "coil": "voltage"}]


def test_other_warnings_of_a_run_are_one_line_on_stderr(monkeypatch, capsys):
    import warnings

    def fake(**kwargs):
        warnings.warn("an odd setting", UserWarning, stacklevel=1)
        warnings.warn("an odd setting", UserWarning, stacklevel=1)
        return Result.from_raw(fake_raw(), MAGNETS, ["car_body"], {})

    monkeypatch.setattr(cli, "_conveyor_liftoff", fake)
    code, out, err = run_cli(capsys, ["liftoff", "--quiet"])
    assert code == 0 and out == ""
    assert err == "maglev liftoff: warning: UserWarning: an odd setting\n"


@pytest.mark.skipif(
    not hasattr(Result.from_raw(fake_raw(), MAGNETS, ["car_body"], {}), "status"),
    reason="Result.status not there yet",
)
def test_a_real_run_that_stops_early_exits_3_with_its_status_once(capsys):
    code, out, err = run_cli(capsys, ["liftoff", "--sample-period", "0.05"])
    assert code == 3
    assert "collision" in out  # the summary's status line
    lines = err.splitlines()
    assert len(lines) == 1, err  # no Python warning with its source line
    assert lines[0].startswith("maglev liftoff: the run did not complete: collision at t = ")
    code, out, err = run_cli(capsys, ["liftoff", "--sample-period", "0.05", "--json"])
    assert code == 3
    record = parse_json(out)
    assert record["status"]["kind"] == "collision" and record["completed"] is False
    assert record["status"]["time_s"] < 10.0
