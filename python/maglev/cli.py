"""The ``maglev`` command line: run a ready study (summary, figure, saved result, JSON) or
show a force table.

Examples::

    maglev liftoff --plot out/liftoff.png
    maglev liftoff --mass 300 --method dopri5 --t-end 10 --save out/liftoff.nc
    maglev liftoff --force-table empm_conveyor --coil voltage --sample-period 2e-4
    maglev running --speed 3 --secondary-stiffness 25e3 --irregularity-seed 7 --json
    maglev running-study --stiffness none 25e3 --plot out/fig15.png
    maglev curve --secondary-stiffness 25e3 --smooth --plot out/curve.png
    maglev sweep --stiffness 22.5e3 30e3 --plot out/locus.png
    maglev vehicle --plot out/vehicle.png
    maglev vehicle --model table --spans rigid --roughness 0 --t-end 5 --json
    maglev table ems_u_magnet --plot out/surface.png --curves out/curves.png
    maglev --version

Every run command takes ``--plot FILE`` (format from the suffix, checked before the run),
``--save FILE`` (netCDF, :meth:`maglev.Result.save`; a study writes one file per case),
``--quiet`` (no human summary) and ``--json`` (one JSON object on stdout). Each option's
unit and default are in ``maglev COMMAND --help``; the defaults are read from the
scenario's signature and :class:`maglev.scenarios.ConveyorDesign`, so they are the
library's. Only the options given are passed on.

Exit codes: 0 success; 1 the compiled core is missing; 2 bad usage or bad input (one line on
stderr naming the parameter, no traceback); 3 a run did not complete (its status is printed
on stderr); 130 interrupted.

Importing this module is cheap (standard library only): a command's options are built, and
the scenarios imported, only for the command that is run or asked for ``--help``.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["EXIT_INCOMPLETE", "EXIT_NO_CORE", "EXIT_USAGE", "FIGURE_FORMATS", "main"]

EXIT_NO_CORE = 1
"""Exit code when the compiled core cannot be imported."""

EXIT_USAGE = 2
"""Exit code for bad usage or bad input (argparse's own code)."""

EXIT_INCOMPLETE = 3
"""Exit code when a run did not complete (``not result.status.completed``)."""

FIGURE_FORMATS = frozenset(
    {"png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp", "pgf"}
    | {"raw", "rgba"}
)
"""File suffixes ``--plot`` accepts: matplotlib's Agg, PDF, SVG, PS and PGF formats (fixed
here so that a bad suffix is refused before the run without importing matplotlib)."""

RIGID_WORDS = ("none", "rigid", "no-spring")
"""Words ``running-study --stiffness`` takes for the conveyor without a guide spring."""

CURVE_DEFAULTS = {
    "radius": 30.0,
    "transition_length": 6.0,
    "arc_length": 10.0,
    "lead_in": 4.0,
    "lead_out": 6.0,
}
"""The curve of ``maglev curve`` when not given: that of the README's curve passage
(R = 30 m, 6 m clothoids, 10 m arc, 4 m and 6 m tangents; 32 m in all). These are the
command's own defaults: :func:`maglev.guideway.curve` requires the first three."""


# ---- argument types ---------------------------------------------------------------------------
def _number(text: str, unit: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number [{unit}], got {text!r}") from None
    return x


def _positive_float(unit: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        x = _number(text, unit)
        if not math.isfinite(x) or x <= 0.0:
            raise argparse.ArgumentTypeError(f"must be finite and > 0 [{unit}], got {text!r}")
        return x

    return parse


def _non_negative_float(unit: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        x = _number(text, unit)
        if not math.isfinite(x) or x < 0.0:
            raise argparse.ArgumentTypeError(f"must be finite and >= 0 [{unit}], got {text!r}")
        return x

    return parse


def _finite_float(unit: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        x = _number(text, unit)
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"must be finite [{unit}], got {text!r}")
        return x

    return parse


def _integer(low: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if n < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}, got {text!r}")
        return n

    return parse


_positive_int = _integer(1)


def _stiffness_or_rigid(text: str) -> float | None:
    """A guide stiffness [N/m], or None for one of :data:`RIGID_WORDS`."""
    if text.strip().lower() in RIGID_WORDS:
        return None
    return _positive_float("N/m")(text)


def _figure_path(text: str) -> Path:
    """A figure path whose suffix matplotlib can write (refused at parse time otherwise)."""
    path = Path(text)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in FIGURE_FORMATS:
        known = ", ".join(sorted(FIGURE_FORMATS))
        shown = f"suffix '.{suffix}'" if suffix else "no suffix"
        raise argparse.ArgumentTypeError(
            f"{text!r} has {shown}: the figure format must be one of {known}"
        )
    return path


# ---- option tables ----------------------------------------------------------------------------
@dataclass(frozen=True)
class _Param:
    """One scenario parameter as a command-line option ``--name-with-dashes``.

    ``unit`` is shown in brackets ("-" for dimensionless, "" for none: choices, switches);
    the default is read from the scenario's signature or :class:`ConveyorDesign` unless
    ``default_text`` describes it; ``when`` says when the default applies.
    """

    name: str
    unit: str
    text: str
    parse: Callable[[str], Any] | None = None
    nargs: int | str | None = None
    choices: tuple[str, ...] | None = None
    const: Any = None
    option: str | None = None
    default_text: str | None = None

    when: str | None = None

    @property
    def flag(self) -> str:
        return self.option or "--" + self.name.replace("_", "-")


def _p(name, unit, text, kind="positive", **kw) -> _Param:
    parse = {
        "positive": _positive_float(unit),
        "non_negative": _non_negative_float(unit),
        "finite": _finite_float(unit),
        "count": _positive_int,
        "seed": _integer(0),
        "choice": None,
        "flag": None,
    }[kind]
    if kind in ("choice", "flag"):  # words and switches have no unit
        unit = ""
    return _Param(name, unit, text, parse=parse, **kw)


_DT = _p("dt", "s", "integrator step (RK4), first step (dopri5)")
_OUTPUT_RATE = _p(
    "output_rate",
    "Hz",
    "output samples per second",
    default_text="none: maglev.simulate's, 1 kHz or every step for dt > 1 ms",
)
_METHOD = _p(
    "method", "-", "integrator: fixed-step RK4 or adaptive", "choice", choices=("rk4", "dopri5")
)
_RTOL = _p("rtol", "-", "relative tolerance of dopri5")
_ATOL = _p("atol", "-", "absolute tolerance of dopri5 (state units)")

LIFTOFF_RUN = (
    _DT,
    _p("t_end", "s", "end of the run (>= the end of --t-down)"),
    _OUTPUT_RATE,
    _METHOD,
    _RTOL,
    _ATOL,
    _p("t_up", "s", "lift-off ramp: start, end (control on at the start)", "non_negative", nargs=2),
    _p("t_down", "s", "landing ramp: start, end (control off at the end)", "non_negative", nargs=2),
)
"""The run options of :func:`maglev.scenarios.conveyor_liftoff`."""

DESIGN = (
    _p("mass", "kg", "total levitated mass"),
    _p("gap_nominal", "m", "levitated gap"),
    _p("gap_landing", "m", "gap on the landing stops"),
    _p("gap_stuck", "m", "gap where a magnet touches the rail"),
    _p("n_segments", "-", "pole-face segments per magnet", "count"),
    _p("pole_length", "m", "pole-face length"),
    _p("current_limit", "A", "command limit ±i_max"),
    _p("driver_cutoff", "rad/s", "current driver cut-off ω_c"),
    _p("lqr_q", "1/m², s²/m²", "LQR state weights on Δc and Δċ (PD gains)", nargs=2),
    _p("lqr_r", "1/A²", "LQR input weight on Δi (PD gains)"),
    _p("stop_stiffness", "N/m", "landing/stuck stop stiffness per corner"),
    _p("stop_damping", "N·s/m", "stop damping per corner", "non_negative"),
)
"""The conveyor's options (fields of :class:`ConveyorDesign`)."""

MAGNET = (
    _p(
        "force_law",
        "-",
        "magnet force law: the EM-PM law's linearisation, the EM-PM law, or a force table "
        "(--force-table)",
        "choice",
        choices=("linear", "empm", "table"),
    ),
    _p(
        "force_table",
        "-",
        "force table: a packaged name (ems_u_magnet, empm_conveyor) or a .csv/.npz file; "
        "implies --force-law table",
        "choice",
        when="with --force-law table",
    ),
    _p(
        "coil",
        "-",
        "ideal current driver under the PD controller, or voltage-driven coil under the LQR "
        "state-feedback controller",
        "choice",
        choices=("current", "voltage"),
    ),
    _p("coil_resistance", "Ω", "resistance of the voltage coil"),
    _p("supply_voltage", "V", "chopper supply voltage of the voltage coil"),
    _p(
        "lqr_q_voltage",
        "1/m², s²/m², 1/A²",
        "LQR state weights of the voltage controller on Δc, Δċ, Δi",
        nargs=3,
    ),
    _p("lqr_r_voltage", "1/V²", "LQR input weight on Δu"),
    _p(
        "voltage_control",
        "-",
        "with --coil voltage: LQR state feedback, or the PD controller around the chopper's "
        "current loop",
        "choice",
        choices=("state_feedback", "pd"),
    ),
    _p(
        "sample_period",
        "s",
        "digital controllers sampled at this period (zero-order hold)",
        default_text="none: continuous",
    ),
    _p(
        "sample_delay",
        "-",
        "one-sample computational delay of the digital controllers (needs --sample-period)",
        "flag",
        const=True,
    ),
    _p("sensor_noise", "m", "gap sensor noise std of the digital controllers", "non_negative"),
    _p(
        "gap_quantum",
        "m",
        "gap sensor quantisation step of the digital controllers",
        "non_negative",
    ),
    _p("noise_seed", "-", "seed of the sensor noise", "seed"),
)
"""The magnet chain's options (fields of :class:`ConveyorDesign`)."""

SECONDARY_STIFFNESS = _p(
    "secondary_stiffness",
    "N/m",
    "guide spring stiffness per corner: the conveyor with secondary suspension",
    default_text="none: the rigid conveyor",
)
SECONDARY_DAMPING = _p(
    "secondary_damping_ratio", "-", "damping ratio ζ of the guide dampers", "non_negative"
)
SECONDARY_DETAILS = (
    _p("magnet_mass", "kg", "mass of one magnet body (with a secondary suspension)"),
    _p("guide_travel", "m", "end-stop travel of a guide about its levitated deflection"),
    _p("guide_stop_stiffness", "N/m", "guide end-stop stiffness"),
    _p("guide_stop_damping", "N·s/m", "guide end-stop damping", "non_negative"),
    _p(
        "gap_sensor",
        "-",
        "with a secondary suspension: gap sensors on the magnets or on the car body",
        "choice",
        choices=("magnet", "car_body"),
    ),
)
"""The secondary suspension's details (fields of :class:`ConveyorDesign`)."""

RUNNING_RUN = (
    _p("speed", "m/s", "running speed"),
    _p("irregularity_seed", "-", "seed of the rail profiles (same seed, same rails)", "seed"),
    _p(
        "t_end",
        "s",
        "end of the run",
        default_text="until the front poles reach the end of the guideway",
    ),
    _p("versine_bound", "m", "allowable chord versine of the rail profiles"),
    _p("chord", "m", "chord of the versine bound"),
    _p(
        "irregular",
        "-",
        "smooth rails: no irregularity, the guideway's geometry only",
        "flag",
        const=False,
        option="--smooth",
    ),
    _DT,
    _OUTPUT_RATE,
    _METHOD,
    _RTOL,
    _ATOL,
)
"""The run options of :func:`maglev.scenarios.conveyor_running` (without the guideway)."""

STRAIGHT = (_p("length", "m", "guideway length of the straight run"),)

CURVE = (
    _p("radius", "m", "radius of the arc"),
    _p("transition_length", "m", "length of each clothoid (0: none)", "non_negative"),
    _p("arc_length", "m", "length of the arc (0: clothoids only)", "non_negative"),
    _p("direction", "-", "turning direction", "choice", choices=("left", "right")),
    _p(
        "cant",
        "rad",
        "cant on the arc (positive raises the left side)",
        "finite",
        default_text="the balancing cant at --speed",
    ),
    _p("lead_in", "m", "straight tangent before the curve", "non_negative"),
    _p("lead_out", "m", "straight tangent after the curve", "non_negative"),
    _p("gravity", "m/s²", "gravitational acceleration for the balancing cant"),
    _p("guidance_stiffness", "N/m", "idealised lateral guidance to the track frame"),
    _p("guidance_damping_ratio", "-", "damping ratio of that guidance", "non_negative"),
)
"""The curve options: :func:`maglev.guideway.curve` and the track frame's guidance."""

SWEEP = (
    _p(
        "stiffnesses",
        "N/m",
        "guide stiffnesses of the sweep",
        nargs="+",
        option="--stiffness",
    ),
    _p("damping_ratio", "-", "damping ratio ζ of the guide dampers", "non_negative"),
    _p(
        "include_rigid",
        "-",
        "leave out the rigid conveyor (the first row)",
        "flag",
        const=False,
        option="--no-rigid",
    ),
    _p("gap_tolerance", "m", "levitated stably: every corner gap within this of nominal"),
    _p(
        "window",
        "s",
        "statistics window: start, end",
        "non_negative",
        nargs=2,
        default_text="1 s after the lift-off ramp to the landing ramp",
    ),
)
"""The options of :func:`maglev.scenarios.secondary_stiffness_sweep`."""

RUNNING_STUDY = (
    _Param(
        "stiffnesses",
        "N/m",
        f"guide stiffnesses of the study ({'/'.join(RIGID_WORDS)}: no spring)",
        parse=_stiffness_or_rigid,
        nargs="+",
        option="--stiffness",
    ),
    _p("damping_ratio", "-", "damping ratio ζ of the guide dampers", "non_negative"),
    _p("window_start", "s", "statistics from this time to the end", "non_negative"),
)
"""The options of :func:`maglev.scenarios.running_stiffness_study`."""

VEHICLE_MODELS = ("linear", "table", "both")
"""Words ``maglev vehicle --model`` takes: one magnet model, or both (the comparison)."""

VEHICLE = (
    _p("speed_kmh", "km/h", "running speed", option="--speed"),
    _p(
        "roughness_seed",
        "-",
        "seed of the rails' roughness (both models run on the same rails)",
        "seed",
        option="--seed",
    ),
    _p(
        "spans",
        "-",
        "guideway spans: modal states loaded by the magnets, a prescribed sag, or rigid",
        "choice",
        choices=("interactive", "prescribed", "rigid"),
    ),
    _p(
        "roughness_mm",
        "mm",
        "peak roughness of each rail (0: smooth)",
        "non_negative",
        option="--roughness",
    ),
    _p(
        "t_end",
        "s",
        "end of the run",
        default_text="when the front magnets reach the end of the guideway",
    ),
)
"""The options of ``maglev vehicle`` passed to :func:`maglev.scenarios.vehicle_curve` (and
:func:`maglev.scenarios.vehicle_linear_vs_nonlinear`)."""


# ---- defaults ---------------------------------------------------------------------------------
def _signature_defaults(*sources: Any) -> dict[str, Any]:
    """Defaults of the keyword parameters of functions and fields of dataclasses (the first
    source naming a parameter wins)."""
    import dataclasses
    import inspect

    out: dict[str, Any] = {}
    for source in reversed(sources):
        if isinstance(source, dict):
            out.update(source)
        elif dataclasses.is_dataclass(source):
            for f in dataclasses.fields(source):
                if f.default is not dataclasses.MISSING:
                    out[f.name] = f.default
        else:
            for name, p in inspect.signature(source).parameters.items():
                if p.default is not inspect.Parameter.empty:
                    out[name] = p.default
    return out


def _documented_default(function: Callable, name: str) -> str | None:
    """The default a numpydoc docstring states for ``name`` ("name : type, default X"), for
    parameters whose signature default is None but that stand for a value."""
    import re

    match = re.search(
        rf"^\s*{re.escape(name)} : [^\n]*default ([^\s,)]+)", function.__doc__ or "", re.M
    )
    return match.group(1) if match else None


def _show(value: Any) -> str:
    """A default as shown in ``--help``."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple | list):
        return " ".join(_show(v) for v in value)
    return str(value)


def _add(group, params: Sequence[_Param], defaults: dict[str, Any]) -> None:
    """Add ``params`` to an argparse group, each help ending in its unit and default."""
    for p in params:
        if p.default_text is not None:
            shown = p.default_text
        elif p.const is not None:  # a switch, off by default: the scenario's value holds
            shown = f"off, {p.name} = {defaults[p.name]}"
        else:
            shown = _show(defaults[p.name])
        unit = f" [{p.unit}]" if p.unit else ""
        when = f" {p.when}" if p.when else ""
        text = f"{p.text}{unit} (default{when}: {shown})".replace("%", "%%")
        kw: dict[str, Any] = {"dest": p.name, "default": None, "help": text}
        if p.const is not None:
            group.add_argument(p.flag, action="store_const", const=p.const, **kw)
            continue
        if p.choices is not None:
            kw["choices"] = p.choices
        elif p.parse is not None:
            kw["type"] = p.parse
        if p.nargs is not None:
            kw["nargs"] = p.nargs
        kw["metavar"] = _metavar(p)
        group.add_argument(p.flag, **kw)


def _metavar(p: _Param) -> str | tuple[str, ...] | None:
    if p.choices is not None:
        return None
    if p.name == "force_table":
        return "NAME_OR_PATH"
    word = {
        "s": "S",
        "kg": "KG",
        "m": "M",
        "A": "A",
        "Hz": "HZ",
        "N/m": "N_PER_M",
        "m/s": "M_PER_S",
        "rad": "RAD",
        "rad/s": "RAD_PER_S",
        "V": "V",
        "Ω": "OHM",
        "N·s/m": "N_S_PER_M",
        "m/s²": "M_PER_S2",
        "km/h": "KMH",
        "mm": "MM",
    }.get(p.unit, "X")
    if p.parse in (_positive_int,) or p.name in (
        "noise_seed",
        "irregularity_seed",
        "roughness_seed",
    ):
        word = "N"
    if isinstance(p.nargs, int) and p.nargs > 1:
        return tuple([word] * p.nargs)
    return word


def _overrides(args: argparse.Namespace, params: Sequence[_Param]) -> dict[str, Any]:
    """The options given (not None) as scenario keyword arguments."""
    out: dict[str, Any] = {}
    for p in params:
        value = getattr(args, p.name, None)
        if value is None:
            continue
        out[p.name] = tuple(value) if isinstance(p.nargs, int) else value
    return out


# ---- the parser -------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Command:
    name: str
    help: str
    description: str
    build: Callable[[argparse.ArgumentParser], None]


def _outputs(p: argparse.ArgumentParser, plot: str | None, *, study: bool = False) -> None:
    g = p.add_argument_group("output")
    if plot is not None:
        g.add_argument(
            "--plot",
            metavar="FILE",
            type=_figure_path,
            help=f"save {plot} (format from the suffix: {', '.join(sorted(FIGURE_FORMATS))})",
        )
    g.add_argument(
        "--save",
        metavar="FILE",
        type=Path,
        help=(
            "save each case's result as netCDF to FILE with the case label before the suffix"
            if study
            else "save the result as netCDF (maglev.Result.save; read back with maglev.load)"
        ),
    )
    if study:
        g.add_argument("--csv", metavar="FILE", type=Path, help="save the study's table as CSV")
    g.add_argument("--quiet", action="store_true", help="print no human summary")
    g.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object on stdout (status, summary numbers, events, real-time "
        "factor, meta scalars) instead of the summary",
    )


def _build_liftoff(p: argparse.ArgumentParser) -> None:
    from maglev.scenarios import ConveyorDesign, conveyor_liftoff

    defaults = _signature_defaults(conveyor_liftoff, ConveyorDesign)
    _add(p.add_argument_group("run"), LIFTOFF_RUN, defaults)
    _add(p.add_argument_group("conveyor"), DESIGN, defaults)
    _add(p.add_argument_group("magnet model"), MAGNET, defaults)
    secondary = (SECONDARY_STIFFNESS, SECONDARY_DAMPING, *SECONDARY_DETAILS)
    _add(p.add_argument_group("secondary suspension"), secondary, defaults)
    _outputs(p, "the gap/current figure")
    p.set_defaults(func=_cmd_liftoff)


def _build_running(p: argparse.ArgumentParser, *, curve: bool = False) -> None:
    from maglev.guideway import curve as make_curve
    from maglev.scenarios import ConveyorDesign, conveyor_running

    defaults = _signature_defaults(CURVE_DEFAULTS, conveyor_running, make_curve, ConveyorDesign)
    defaults["length"] = _documented_default(conveyor_running, "length")
    run = RUNNING_RUN if curve else (*RUNNING_RUN[:3], *STRAIGHT, *RUNNING_RUN[3:])
    _add(p.add_argument_group("run"), run, defaults)
    if curve:
        _add(p.add_argument_group("curve"), CURVE, defaults)
    _add(p.add_argument_group("conveyor"), DESIGN, defaults)
    _add(p.add_argument_group("magnet model"), MAGNET, defaults)
    secondary = (SECONDARY_STIFFNESS, SECONDARY_DAMPING, *SECONDARY_DETAILS)
    _add(p.add_argument_group("secondary suspension"), secondary, defaults)
    if curve:
        _outputs(p, "the curve-passage figure (plan, curvature and cant, corner gaps)")
        p.set_defaults(func=_cmd_curve)
    else:
        _outputs(p, "the gap/current figure")
        p.set_defaults(func=_cmd_running)


def _build_sweep(p: argparse.ArgumentParser) -> None:
    from maglev.scenarios import ConveyorDesign, conveyor_liftoff, secondary_stiffness_sweep

    defaults = _signature_defaults(secondary_stiffness_sweep, conveyor_liftoff, ConveyorDesign)
    _add(p.add_argument_group("sweep"), SWEEP, defaults)
    _add(p.add_argument_group("run"), LIFTOFF_RUN, defaults)
    _add(p.add_argument_group("conveyor"), DESIGN, defaults)
    _add(p.add_argument_group("magnet model"), MAGNET, defaults)
    _add(p.add_argument_group("secondary suspension"), SECONDARY_DETAILS, defaults)
    _outputs(p, "the eigenvalue locus", study=True)
    p.set_defaults(func=_cmd_sweep)


def _build_running_study(p: argparse.ArgumentParser) -> None:
    from maglev.scenarios import ConveyorDesign, conveyor_running, running_stiffness_study

    defaults = _signature_defaults(running_stiffness_study, conveyor_running, ConveyorDesign)
    defaults["length"] = _documented_default(conveyor_running, "length")
    _add(p.add_argument_group("study"), RUNNING_STUDY, defaults)
    _add(p.add_argument_group("run"), (*RUNNING_RUN[:3], *STRAIGHT, *RUNNING_RUN[3:]), defaults)
    _add(p.add_argument_group("conveyor"), DESIGN, defaults)
    _add(p.add_argument_group("magnet model"), MAGNET, defaults)
    _add(p.add_argument_group("secondary suspension"), SECONDARY_DETAILS, defaults)
    _outputs(p, "the gap and acceleration bars (seed 002 Fig. 15)", study=True)
    p.set_defaults(func=_cmd_running_study)


def _build_vehicle(p: argparse.ArgumentParser) -> None:
    from maglev.scenarios.vehicle import vehicle_curve_setup

    defaults = _signature_defaults(vehicle_curve_setup)
    g = p.add_argument_group("run")
    g.add_argument(
        "--model",
        dest="model",
        choices=VEHICLE_MODELS,
        default=None,
        help="magnet model: the linear law (seed 000 Eqs 1-2 about the trim), the force "
        "table, or both on the same guideway with the comparison (default: both)",
    )
    _add(g, VEHICLE, defaults)
    car = p.add_argument_group("vehicle")
    car.add_argument(
        "--vehicle",
        metavar="FILE",
        type=Path,
        default=None,
        help="vehicle parameter file (TOML, docs/vehicle_parameters.md) (default: the "
        "packaged EMS urban car)",
    )
    car.add_argument(
        "--set",
        metavar="KEY=VALUE",
        dest="set",
        nargs="+",
        action="extend",
        default=None,
        help="override vehicle parameters by dotted key, values in TOML syntax, e.g. --set "
        "car.n_bogies=5 control.r=2e-3 (default: none)",
    )
    _outputs(
        p,
        "the gap/current/deflection figure of the front left magnet; the lateral-gap "
        "figure goes to FILE with -lateral before the suffix",
    )
    p.set_defaults(func=_cmd_vehicle)


def _build_table(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "source",
        metavar="NAME_OR_PATH",
        help="a packaged table (ems_u_magnet, empm_conveyor) or a .csv/.npz file",
    )
    p.add_argument("--plot", metavar="FILE", type=_figure_path, help="save the lift surface figure")
    p.add_argument(
        "--curves", metavar="FILE", type=_figure_path, help="save the lift-against-current figure"
    )
    p.add_argument(
        "--gaps",
        metavar="MM",
        type=_positive_float("mm"),
        nargs="+",
        help="gaps of --curves [mm] (default: four knots spread over the gap range)",
    )
    p.set_defaults(func=_cmd_table)


COMMANDS = (
    _Command(
        "liftoff",
        "lift-off and landing of the reference EM-PM conveyor (seeds 001/002)",
        "Run the conveyor lift-off experiment: control on at the start of --t-up, the gap "
        "reference ramps from the landing gap to the nominal gap over --t-up, holds, ramps "
        "back over --t-down, control off at its end. Prints a summary with the real-time "
        "factor. Options left out keep the scenario's defaults.",
        _build_liftoff,
    ),
    _Command(
        "running",
        "the conveyor running at constant speed over the irregular guiderail",
        "Run the levitated conveyor at --speed along straight rails, each with its own random "
        "vertical profile (PSD-based, versine-bounded, one seed); prints the summary, the "
        "peak gap deviation against the ±1 mm allowance and the car-body acceleration at the "
        "four sensors against the 1 m/s² specification.",
        _build_running,
    ),
    _Command(
        "running-study",
        "seed 002's stiffness study over the irregular rail (Figs 13-15)",
        "Run the conveyor over the irregular rail for each guide stiffness and print the "
        "standard deviation and peak of the gap and of the car-body acceleration at sensor 1 "
        "over [--window-start, end], with pass/fail against ±1 mm and 1 m/s².",
        _build_running_study,
    ),
    _Command(
        "curve",
        "a curve passage: clothoid, canted arc, clothoid (maglev.guideway.curve)",
        "Run the conveyor through a curve (by default the README's: R = 30 m, 6 m clothoids, "
        "10 m arc, 4 m and 6 m tangents, balancing cant at --speed) on its track frame; "
        "prints the summary, the peak corner gap deviation against ±1 mm and the car-body "
        "accelerations.",
        lambda p: _build_running(p, curve=True),
    ),
    _Command(
        "sweep",
        "secondary-suspension stiffness sweep of the lift-off (seed 002)",
        "Run the lift-off for the rigid conveyor and each guide stiffness, linearise each "
        "about the levitated equilibrium and print whether it levitated stably, the "
        "critical eigenvalue and the gap and current statistics.",
        _build_sweep,
    ),
    _Command(
        "vehicle",
        "the EMS car of seed 000 on its curved, rough, flexible guideway: linear vs table magnets",
        "Run the EMS urban car over seed 000's guideway (370 m tangent, 60 m clothoid, "
        "R = 800 m curve with 4° cant, ±5 mm roughness, 25 m spans) with the linear magnet "
        "law, the force table, or both on the same rails (--model both, the default: the "
        "comparison per section with seed 000's figures). A single model prints its run "
        "summary and its per-section peaks.",
        _build_vehicle,
    ),
    _Command(
        "table",
        "show a force table: provenance, grid and ranges",
        "Print a force table's provenance, its grid (knots, spacing) and the ranges of its "
        "lift, guidance and flux linkage; optionally plot the lift surface F(current, gap) "
        "and the lift against current at fixed gaps (lateral offset 0).",
        _build_table,
    ),
)
"""The subcommands, in the order ``maglev --help`` lists them."""


def _version() -> str:
    """The installed package version, without importing the compiled core."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("maglev")
    except PackageNotFoundError:  # running from a source tree that was not installed
        return "unknown (not installed)"


class _VersionAction(argparse.Action):
    """``--version``: print the installed version (looked up only when asked) and exit."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, **kwargs):
        kwargs.setdefault("help", "show the installed version and exit")
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"maglev {_version()}")
        parser.exit()


def _command_of(argv: Sequence[str]) -> str | None:
    """The subcommand named in ``argv`` (its first word that is not an option), if any."""
    for word in argv:
        if not word.startswith("-"):
            return word
    return None


def _parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only ``command``'s options are built (they import the scenarios)."""
    parser = argparse.ArgumentParser(
        prog="maglev",
        description="Dynamic simulation of magnetically levitated vehicles and conveyors.",
        epilog="Run 'maglev COMMAND --help' for a command's options, units and defaults. Exit "
        "codes: 0 success, 1 compiled core missing, 2 bad usage or input, 3 a run did not "
        "complete.",
    )
    parser.add_argument("--version", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for c in COMMANDS:
        p = sub.add_parser(
            c.name,
            help=c.help,
            description=c.description,
            usage=None if c.name == "table" else f"maglev {c.name} [options]",
        )
        if c.name == command:
            c.build(p)
    return parser


# ---- output -----------------------------------------------------------------------------------
def _finite_or_none(x: float) -> float | None:
    return x if math.isfinite(x) else None


def _jsonable(obj: Any) -> Any:
    """``obj`` with NumPy values as Python ones and non-finite floats as None (JSON null)."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, float):
        return _finite_or_none(obj)
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    if isinstance(obj, Path):
        return str(obj)
    return str(obj)


def _scalars(meta: dict[str, Any], depth: int = 1) -> dict[str, Any]:
    """The scalar entries of ``meta`` (numbers, strings, flags, short tuples of numbers), and
    those of its dicts down to ``depth`` levels; arrays and objects are left out."""
    import numbers

    import numpy as np

    out: dict[str, Any] = {}
    for key, value in meta.items():
        if isinstance(value, np.generic):
            value = value.item()
        if value is None or isinstance(value, bool | numbers.Number | str):
            out[str(key)] = value
        elif isinstance(value, tuple | list) and len(value) <= 8:
            if all(isinstance(v, bool | numbers.Number | str) for v in value):
                out[str(key)] = list(value)
        elif isinstance(value, dict) and depth > 0:
            inner = _scalars(value, depth - 1)
            if inner:
                out[str(key)] = inner
    return out


def _status_dict(result) -> dict[str, Any] | None:
    status = getattr(result, "status", None)
    if status is None:
        return None
    return {
        "kind": status.kind,
        "time_s": status.time,
        "element": status.element,
        "message": status.message,
        "completed": bool(status.completed),
    }


def _completed(result) -> bool:
    """Whether the run completed (True while ``Result.status`` is not available)."""
    status = getattr(result, "status", None)
    return True if status is None else bool(status.completed)


def _status_line(result) -> str:
    status = result.status
    where = f" ({status.element})" if status.element else ""
    message = f": {status.message}" if status.message else ""
    return f"{status.kind} at t = {status.time:.6g} s{where}{message}"


def _run_summary(result) -> dict[str, Any]:
    """The numbers of :meth:`Result.summary` (SI units, named in the keys)."""
    import numpy as np

    out: dict[str, Any] = {
        "duration_s": result.duration,
        "samples": int(result.t.size),
        "n_steps": int(result.n_steps),
        "n_rejected": int(result.n_rejected),
        "wall_time_s": float(result.wall_time),
    }
    if result.t.size == 0 or not result.magnet_names:
        return out
    w0, w1 = result._window(None)
    sel = (result.t >= w0) & (result.t <= w1)
    if not np.any(sel):
        sel = np.zeros(result.t.size, dtype=bool)
        sel[-1] = True
        w0 = w1 = float(result.t[-1])
    out["window_s"] = [w0, w1]
    magnets = {}
    for j, name in enumerate(result.magnet_names):
        g, i = result.gap[:, j], result.current[:, j]
        magnets[name] = {
            "gap_final_m": float(g[-1]),
            "gap_mean_m": float(np.mean(g[sel])),
            "gap_min_m": float(np.min(g)),
            "current_mean_A": float(np.mean(i[sel])),
            "current_max_abs_A": float(np.max(np.abs(i))),
        }
    out["magnets"] = magnets
    return out


def _run_record(result) -> dict[str, Any]:
    """Everything ``--json`` prints about one run, before :func:`_jsonable`."""
    record: dict[str, Any] = {
        "status": _status_dict(result),
        "completed": _completed(result),
        "summary": _run_summary(result),
        "events": [{"time_s": e.time, "kind": e.kind, "element": e.element} for e in result.events],
        "real_time_factor": result.real_time_factor,
        "meta": _scalars(result.meta),
    }
    warnings_ = getattr(result, "warnings", None)
    if warnings_ is not None:
        record["warnings"] = [str(w) for w in warnings_]
    diagnostics = getattr(result, "diagnostics", None)
    if diagnostics is not None:
        record["diagnostics"] = dict(diagnostics)
    return record


def _print_json(record: dict[str, Any]) -> None:
    import json

    print(json.dumps(_jsonable(record), allow_nan=False))


def _figure_dir(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _say(args: argparse.Namespace, text: str) -> None:
    """Human output: on stdout unless --quiet or --json."""
    if not (getattr(args, "quiet", False) or getattr(args, "json", False)):
        print(text)


def _check_save(args: argparse.Namespace) -> None:
    """Refuse ``--save`` before the run if this maglev cannot save results."""
    if getattr(args, "save", None) is None:
        return
    from maglev.result import Result

    if not hasattr(Result, "save"):
        raise _UsageError("--save: this maglev has no Result.save (saving results needs it)")


class _UsageError(ValueError):
    """Bad command-line input found after parsing (reported like argparse's, exit 2)."""


def _voltage_line(result, coil: str | None) -> str | None:
    """One line with the coil-voltage range of a voltage-driven run (None otherwise)."""
    design = result.meta.get("design") or {}
    if (coil or design.get("coil")) != "voltage":
        return None
    u = result.voltage
    if u.size == 0:
        return "coil voltage: no samples"
    line = f"coil voltage: {float(u.min()):.4g} … {float(u.max()):.4g} V"
    supply = design.get("supply_voltage")
    if supply:
        at_limit = int((abs(u) >= 0.999 * supply).any(axis=1).sum())
        line += f" (supply ±{supply:g} V, {abs(u).max() / supply:.0%} used"
        line += f", at the limit in {at_limit} samples)" if at_limit else ")"
    return line


def _running_numbers(result) -> dict[str, Any]:
    """Peak gap deviation from nominal [m] per corner and car-body acceleration std and peak
    [m/s²] per sensor, from ``window_start`` (that of running_stiffness_study) on."""
    import numpy as np

    from maglev.scenarios import running_stiffness_study
    from maglev.scenarios.running import ACCELERATION_SPEC, GAP_ALLOWANCE

    start = _signature_defaults(running_stiffness_study)["window_start"]
    sel = result.t >= start
    if np.count_nonzero(sel) < 2:  # a run shorter than that: all of it
        sel = np.ones(result.t.size, dtype=bool)
        start = float(result.t[0]) if result.t.size else 0.0
    nominal = (result.meta.get("design") or {}).get("gap_nominal", 3e-3)
    out: dict[str, Any] = {"window_start_s": float(start)}
    if result.t.size:
        dev = np.max(np.abs(result.gap[sel] - nominal), axis=0)
        out["gap_peak_deviation_m"] = dict(zip(result.magnet_names, dev.tolist(), strict=True))
        out["gap_allowance_m"] = GAP_ALLOWANCE
        out["gap_within_allowance"] = bool(np.max(dev) <= GAP_ALLOWANCE)
    acc = result.meta.get("sensor_acceleration")
    if acc is not None and np.size(acc):
        a = np.asarray(acc)[sel]
        names = [f"sensor{k + 1}" for k in range(a.shape[1])]
        out["acceleration_std_m_per_s2"] = dict(zip(names, np.std(a, axis=0).tolist(), strict=True))
        peaks = np.max(np.abs(a), axis=0)
        out["acceleration_peak_m_per_s2"] = dict(zip(names, peaks.tolist(), strict=True))
        out["acceleration_spec_m_per_s2"] = ACCELERATION_SPEC
        out["acceleration_within_spec"] = bool(np.max(peaks) <= ACCELERATION_SPEC)
    return out


def _running_lines(numbers: dict[str, Any]) -> list[str]:
    lines = []
    start = numbers["window_start_s"]
    if "gap_peak_deviation_m" in numbers:
        dev = numbers["gap_peak_deviation_m"]
        verdict = "within" if numbers["gap_within_allowance"] else "OUTSIDE"
        lines.append(
            f"peak gap deviation from nominal (t >= {start:g} s): "
            + ", ".join(f"{k} {v * 1e3:.3f}" for k, v in dev.items())
            + f" mm ({verdict} ±{numbers['gap_allowance_m'] * 1e3:g} mm)"
        )
    if "acceleration_std_m_per_s2" in numbers:
        std = numbers["acceleration_std_m_per_s2"].values()
        peak = numbers["acceleration_peak_m_per_s2"].values()
        verdict = "within" if numbers["acceleration_within_spec"] else "OUTSIDE"
        lines.append(
            "car-body acceleration at sensors 1-4 [m/s²]: std "
            + " ".join(f"{v:.3g}" for v in std)
            + ", peak "
            + " ".join(f"{v:.3g}" for v in peak)
            + f" ({verdict} {numbers['acceleration_spec_m_per_s2']:g} m/s²)"
        )
    return lines


def _finish_run(args: argparse.Namespace, result, extra_lines=(), extra=None, plot=None) -> int:
    """Print, plot and save one run; the exit code from its status."""
    _say(args, result.summary())
    for line in extra_lines:
        if line is not None:
            _say(args, line)
    files: dict[str, str] = {}
    if args.plot is not None and plot is not None:
        plot(_figure_dir(args.plot))
        files["plot"] = str(args.plot)
        _say(args, f"figure written to {args.plot}")
    if args.save is not None:
        result.save(_figure_dir(args.save))
        files["save"] = str(args.save)
        _say(args, f"result written to {args.save}")
    if args.json:
        record = {"command": args.command, **_run_record(result)}
        if extra:
            record["summary"].update(extra)
        record["files"] = files
        _print_json(record)
    if not _completed(result):
        print(
            f"maglev {args.command}: the run did not complete: {_status_line(result)}",
            file=sys.stderr,
        )
        return EXIT_INCOMPLETE
    return 0


# ---- the commands -----------------------------------------------------------------------------
def _conveyor_liftoff(**overrides):
    """Run maglev.scenarios.conveyor_liftoff (imported here: it needs the compiled core)."""
    from maglev.scenarios import conveyor_liftoff

    return conveyor_liftoff(**overrides)


def _load_table(source: str):
    """A ForceTable from a packaged name or a .csv/.npz path."""
    from maglev.tables import ForceTable

    return ForceTable.load(source)


def _table_overrides(args: argparse.Namespace) -> dict:
    """The force law, table, coil and sampling options as scenario overrides."""
    from maglev.tables import PACKAGED_TABLES

    out: dict = {}
    if args.force_table is not None:
        if args.force_law not in (None, "table"):
            raise ValueError(
                f"--force-table needs --force-law table, got --force-law {args.force_law}"
            )
        out["force_law"] = "table"
        source = args.force_table
        out["force_table"] = source if source in PACKAGED_TABLES else _load_table(source)
    elif args.force_law is not None:
        out["force_law"] = args.force_law
    if args.sample_delay and args.sample_period is None:
        raise ValueError("--sample-delay needs --sample-period")
    return out


def _design_overrides(args: argparse.Namespace, *groups: Sequence[_Param]) -> dict[str, Any]:
    """The conveyor and magnet options given, with the force table resolved."""
    params = [p for g in groups for p in g if p.name not in ("force_law", "force_table")]
    out = _overrides(args, params)
    out.update(_table_overrides(args))
    return out


def _cmd_liftoff(args: argparse.Namespace) -> int:
    _check_save(args)
    overrides = _overrides(args, LIFTOFF_RUN)
    secondary = (SECONDARY_STIFFNESS, SECONDARY_DAMPING, *SECONDARY_DETAILS)
    overrides.update(_design_overrides(args, DESIGN, MAGNET, secondary))
    result = _conveyor_liftoff(**overrides)
    voltage = _voltage_line(result, overrides.get("coil"))
    extra = None
    if voltage is not None and result.voltage.size:
        extra = {
            "voltage_min_V": float(result.voltage.min()),
            "voltage_max_V": float(result.voltage.max()),
        }
    return _finish_run(args, result, [voltage], extra, plot=result.plot)


def _running_overrides(args: argparse.Namespace, run: Sequence[_Param]) -> dict[str, Any]:
    overrides = _overrides(args, run)
    secondary = (SECONDARY_STIFFNESS, SECONDARY_DAMPING, *SECONDARY_DETAILS)
    overrides.update(_design_overrides(args, DESIGN, MAGNET, secondary))
    return overrides


def _cmd_running(args: argparse.Namespace) -> int:
    from maglev.scenarios import conveyor_running

    _check_save(args)
    result = conveyor_running(**_running_overrides(args, (*RUNNING_RUN, *STRAIGHT)))
    numbers = _running_numbers(result)
    return _finish_run(args, result, _running_lines(numbers), numbers, plot=result.plot)


def _curve_of(args: argparse.Namespace):
    """The alignment of ``maglev curve``: :func:`maglev.guideway.curve` with the options
    given, :data:`CURVE_DEFAULTS` and, without --cant, the balancing cant at --speed."""
    from maglev.guideway import curve
    from maglev.scenarios import conveyor_running

    given = _overrides(args, CURVE)
    given.pop("guidance_stiffness", None)
    given.pop("guidance_damping_ratio", None)
    shape = {**CURVE_DEFAULTS, **given}
    if "cant" not in shape:
        speed = (
            args.speed if args.speed is not None else _signature_defaults(conveyor_running)["speed"]
        )
        shape["speed"] = speed
    radius, transition, arc = (shape.pop(k) for k in ("radius", "transition_length", "arc_length"))
    return curve(radius, transition, arc, **shape)


def _section_values(alignment, name: str) -> list[float]:
    """Every value of ``name`` (curvature [1/m] or cant [rad]) at the alignment's sections'
    ends (``name``, ``name_start``, ``name_end``), with 0 for none."""
    values = [0.0]
    for section in alignment.sections:
        for key in (name, f"{name}_start", f"{name}_end"):
            value = getattr(section, key, None)
            if value is not None:
                values.append(float(value))
    return values


def _curve_line(alignment) -> str:
    """One line describing the curve: length, sections, peak curvature and cant."""
    kinds = " → ".join(f"{type(s).__name__.lower()} {s.length:g} m" for s in alignment.sections)
    kappa = max(_section_values(alignment, "curvature"), key=abs)
    cant = max(_section_values(alignment, "cant"), key=abs)
    radius = f"R = {1.0 / abs(kappa):.4g} m" if kappa else "straight"
    return (
        f"curve: {alignment.length:g} m: {kinds}; {radius}, cant {cant:.4g} rad "
        f"({math.degrees(cant):.3g}°)"
    )


def _cmd_curve(args: argparse.Namespace) -> int:
    from maglev.plot import plot_curve_passage
    from maglev.scenarios import conveyor_running

    _check_save(args)
    alignment = _curve_of(args)
    overrides = _running_overrides(args, RUNNING_RUN)
    overrides.update(
        _overrides(args, [p for p in CURVE if p.name.startswith("guidance_")]), alignment=alignment
    )
    result = conveyor_running(**overrides)
    numbers = _running_numbers(result)
    label = result.meta.get("title", "run")
    geometry = {
        "alignment_length_m": alignment.length,
        "max_curvature_per_m": max(abs(k) for k in _section_values(alignment, "curvature")),
        "max_cant_rad": max(_section_values(alignment, "cant"), key=abs),
    }
    return _finish_run(
        args,
        result,
        [_curve_line(alignment), *_running_lines(numbers)],
        {**numbers, **geometry},
        plot=lambda path: plot_curve_passage(alignment, {label: result}, path),
    )


def _study_files(args: argparse.Namespace, results: dict[str, Any]) -> dict[str, Any]:
    """Save each case (``--save``) as ``<stem>-<label><suffix>``; the paths written."""
    import re

    written: dict[str, str] = {}
    if args.save is None:
        return written
    path = _figure_dir(args.save)
    suffix = path.suffix or ".nc"
    for label, result in results.items():
        slug = re.sub(r"[^A-Za-z0-9.]+", "_", label).strip("_")
        target = path.with_name(f"{path.stem}-{slug}{suffix}")
        result.save(target)
        written[label] = str(target)
    return written


def _finish_study(
    args: argparse.Namespace, table, results: dict[str, Any], columns, plot, meta=None
) -> int:
    """Print, plot and save a study (one row and one result per case); the exit code."""
    _say(args, table[columns].to_string(index=False))
    files: dict[str, Any] = {}
    if args.plot is not None:
        plot(_figure_dir(args.plot))
        files["plot"] = str(args.plot)
        _say(args, f"figure written to {args.plot}")
    if args.csv is not None:
        table.to_csv(_figure_dir(args.csv), index=False)
        files["csv"] = str(args.csv)
        _say(args, f"table written to {args.csv}")
    saved = _study_files(args, results)
    if saved:
        files["save"] = saved
        _say(args, "results written to " + ", ".join(saved.values()))
    incomplete = {label: r for label, r in results.items() if not _completed(r)}
    if args.json:
        cases = [{"label": label, **_run_record(r)} for label, r in results.items()]
        record = {
            "command": args.command,
            "completed": not incomplete,
            "table": table.to_dict(orient="records"),
            "cases": cases,
            "meta": _scalars(meta or {}),
            "files": files,
        }
        _print_json(record)
    for label, r in incomplete.items():
        print(
            f"maglev {args.command}: case {label!r} did not complete: {_status_line(r)}",
            file=sys.stderr,
        )
    return EXIT_INCOMPLETE if incomplete else 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from maglev.scenarios import secondary_stiffness_sweep

    _check_save(args)
    options = _overrides(args, SWEEP)
    stiffnesses = options.pop("stiffnesses", None)
    options.update(_overrides(args, LIFTOFF_RUN))
    options.update(_design_overrides(args, DESIGN, MAGNET, SECONDARY_DETAILS))
    sweep = (
        secondary_stiffness_sweep(**options)
        if stiffnesses is None
        else secondary_stiffness_sweep(stiffnesses, **options)
    )
    columns = [
        "label",
        "levitated",
        "linear_stable",
        "max_real_per_s",
        "critical_frequency_Hz",
        "gap_mean_mm",
        "gap_std_um",
        "current_max_abs_A",
        "critical_mode",
    ]
    results = {case.label: case.result for case in sweep.cases}
    return _finish_study(args, sweep.table, results, columns, sweep.plot_locus, sweep.meta)


def _cmd_running_study(args: argparse.Namespace) -> int:
    from maglev.scenarios import running_stiffness_study

    _check_save(args)
    options = _overrides(args, RUNNING_STUDY)
    stiffnesses = options.pop("stiffnesses", None)
    options.update(_overrides(args, (*RUNNING_RUN, *STRAIGHT)))
    options.update(_design_overrides(args, DESIGN, MAGNET, SECONDARY_DETAILS))
    study = (
        running_stiffness_study(**options)
        if stiffnesses is None
        else running_stiffness_study(stiffnesses, **options)
    )
    columns = list(study.table.columns)
    meta = {"window_s": list(study.window), **options}
    return _finish_study(args, study.table, study.results, columns, study.plot, meta)


def _vehicle_overrides(items: Sequence[str] | None) -> dict[str, Any]:
    """``--set key=value`` as dotted-key overrides; a value is read as TOML (``5``,
    ``2e-3``, ``[1e8, 1e3, 1.0]``, ``"name"``), else kept as the string given."""
    import tomllib

    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise _UsageError(f"--set {item!r}: must be KEY=VALUE, e.g. car.n_bogies=5")
        try:
            value = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        out[key] = value
    return out


def _vehicle_options(args: argparse.Namespace) -> dict[str, Any]:
    options = _overrides(args, VEHICLE)
    if args.vehicle is not None:
        if not args.vehicle.is_file():
            raise _UsageError(f"--vehicle {args.vehicle}: no such file")
        options["vehicle"] = args.vehicle
    overrides = _vehicle_overrides(args.set)
    if overrides:
        options["overrides"] = overrides
    return options


def _with_suffix_tag(path: Path, tag: str) -> Path:
    return path.with_name(f"{path.stem}-{tag}{path.suffix}")


def _cmd_vehicle(args: argparse.Namespace) -> int:
    from maglev.plot_vehicle import plot_vehicle_gaps, plot_vehicle_lateral
    from maglev.scenarios import (
        vehicle_curve,
        vehicle_linear_vs_nonlinear,
        vehicle_section_table,
    )
    from maglev.scenarios.vehicle_study import SETTLE

    _check_save(args)
    options = _vehicle_options(args)
    model = args.model or "both"
    if model != "both":
        args.single_run = True  # its summary lists the run's warnings
        speed = options.pop("speed_kmh", None)
        result = (
            vehicle_curve(model, **options)
            if speed is None
            else vehicle_curve(model, speed, **options)
        )
        table = vehicle_section_table(result)
        shown = table.drop(columns=["model", "s_start_m", "s_end_m"]).set_index("section").T
        text = f"per section (car centre's s in [start, end); the tangent from t = {SETTLE:g} s):\n"
        text += shown.to_string(float_format=lambda x: f"{x:.4g}")

        def plot(path: Path) -> None:
            plot_vehicle_gaps(result, path)
            lateral = _with_suffix_tag(path, "lateral")
            plot_vehicle_lateral(result, lateral)
            _say(args, f"figure written to {lateral}")

        extra = {"sections": table.to_dict(orient="records")}
        return _finish_run(args, result, [text], extra, plot=plot)
    study = vehicle_linear_vs_nonlinear(**options)
    _say(args, study.summary())
    files: dict[str, Any] = {}
    if args.plot is not None:
        lateral = _with_suffix_tag(args.plot, "lateral")
        study.plot(_figure_dir(args.plot), lateral_path=lateral)
        files["plot"] = str(args.plot)
        files["plot_lateral"] = str(lateral)
        _say(args, f"figures written to {args.plot}, {lateral}")
    saved = _study_files(args, study.results)
    if saved:
        files["save"] = saved
        _say(args, "results written to " + ", ".join(saved.values()))
    incomplete = {m: r for m, r in study.results.items() if not _completed(r)}
    if args.json:
        record = {
            "command": args.command,
            "completed": not incomplete,
            "table": study.table.to_dict(orient="records"),
            "findings": study.findings,
            "cases": [{"label": m, **_run_record(r)} for m, r in study.results.items()],
            "meta": _scalars(study.meta),
            "files": files,
        }
        _print_json(record)
    for m, r in incomplete.items():
        print(
            f"maglev {args.command}: the {m} run did not complete: {_status_line(r)}",
            file=sys.stderr,
        )
    return EXIT_INCOMPLETE if incomplete else 0


def _describe_table(table, source: str) -> str:
    """Provenance, grid and value ranges of a force table, as printed by ``maglev table``."""
    import textwrap

    import numpy as np

    def axis(name: str, knots, unit: str, scale: float) -> str:
        k = np.asarray(knots) / scale
        steps = np.diff(k)
        uniform = np.allclose(steps, steps[0], rtol=1e-9, atol=0.0)
        spacing = (
            f"step {steps[0]:g}" if uniform else f"graded, steps {steps.min():g}…{steps.max():g}"
        )
        return f"  {name:<9} {k[0]:g} … {k[-1]:g} {unit}, {k.size} knots ({spacing} {unit})"

    lines = [f"force table {source}: {table!r}", "provenance:"]
    for line in (table.provenance or "(none)").splitlines():
        lines += textwrap.wrap(line, 98, initial_indent="  ", subsequent_indent="  ") or [""]
    lines.append("grid:")
    lines.append(axis("current", table.current, "A", 1.0))
    lines.append(axis("gap", table.gap, "mm", 1e-3))
    if table.lateral is not None:
        lines.append(axis("lateral", table.lateral, "mm", 1e-3))
        low, high = table.lateral_range
        if table.lateral[0] == 0.0:
            lines.append(
                f"            mirrored: {low * 1e3:g} … {high * 1e3:g} mm "
                "(lift, flux linkage even; guidance odd)"
            )
    lines.append("values:")
    for name, unit in (("lift", "N"), ("guidance", "N"), ("flux_linkage", "Wb")):
        v = getattr(table, name)
        if v is None:
            lines.append(f"  {name:<13} none")
        else:
            low, high = float(v.min()) + 0.0, float(v.max()) + 0.0  # + 0.0: no "-0"
            lines.append(f"  {name:<13} {low:.6g} … {high:.6g} {unit} (on the stored knots)")
    return "\n".join(lines)


def _default_gaps(gap) -> list[float]:
    """Four gap knots [m] spread over the table's gap range (its first knot and three more)."""
    import numpy as np

    targets = np.linspace(gap[0], gap[-1], 5)[:-1]
    return sorted({float(gap[int(np.argmin(np.abs(gap - x)))]) for x in targets})


def _cmd_table(args: argparse.Namespace) -> int:
    from maglev import magnetics, plot

    table = _load_table(args.source)
    print(_describe_table(table, args.source))
    if args.plot is not None:
        plot.plot_force_surface(table, _figure_dir(args.plot))
        print(f"figure written to {args.plot}")
    if args.curves is not None:
        gaps = [g * 1e-3 for g in args.gaps] if args.gaps else _default_gaps(table.gap)
        # the unsaturated closed form μ0N²Ai²/(4c²) is that of the EMS magnet (no PM)
        magnet = magnetics.ems_u_magnet() if args.source == "ems_u_magnet" else None
        plot.plot_force_vs_current(table, gaps, _figure_dir(args.curves), magnet=magnet)
        print(f"figure written to {args.curves}")
    return 0


# ---- entry point ------------------------------------------------------------------------------
def _user_errors() -> tuple[type[BaseException], ...]:
    """Exceptions that mean bad input: reported in one line, exit code 2."""
    errors: list[type[BaseException]] = [ValueError]
    try:
        from maglev import MaglevError
    except ImportError:
        pass
    else:
        errors.append(MaglevError)
    return tuple(errors)


def _option_hint(message: str, parser: argparse.ArgumentParser, command: str) -> str:
    """``message`` with the command-line option of the parameter it names, if it has one
    (messages read ``"name = value: …"``)."""
    head = message.split(" = ", 1)[0].split(":", 1)[0].strip()
    if not head.isidentifier():
        return message
    for action in _subparser(parser, command)._actions:
        if action.dest == head and action.option_strings:
            return f"{message} (option {action.option_strings[0]})"
    return message


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices[command]
    return parser  # pragma: no cover


def _no_core(command: str | None, exc: ImportError) -> int:
    print(
        f"maglev {command or ''}: error: the compiled core is not available ({exc}); "
        "build it with `maturin develop --release` (or run scripts/demo.sh)",
        file=sys.stderr,
    )
    return EXIT_NO_CORE


SINGLE_RUNS = ("liftoff", "running", "curve")
"""Commands that run once: their summary (and JSON) lists the run's warnings."""


def _run(args: argparse.Namespace) -> int:
    """Run the command; the warnings issued meanwhile are reported in one line each on
    stderr, except those the output already shows (a single run's summary or JSON lists
    ``Result.warnings``; an incomplete run's status is printed anyway)."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            return args.func(args)
        finally:
            _report_warnings(args, caught)


def _report_warnings(args: argparse.Namespace, caught) -> None:
    quiet, json_ = getattr(args, "quiet", False), getattr(args, "json", False)
    single = args.command in SINGLE_RUNS or getattr(args, "single_run", False)
    shown = json_ or (single and not quiet)
    seen = set()
    for w in caught:
        names = {c.__name__ for c in w.category.__mro__}
        if "IncompleteRunWarning" in names or ("MaglevWarning" in names and shown):
            continue
        key = (w.category.__name__, str(w.message))
        if key not in seen:
            seen.add(key)
            print(f"maglev {args.command}: warning: {key[0]}: {key[1]}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    Exit codes: 0 success; 1 the compiled core is missing; 2 bad usage or bad input
    (``ValueError`` or ``maglev.MaglevError``, reported in one line on stderr naming the
    parameter, no traceback); 3 a run did not complete (``not result.status.completed``; the
    status is printed on stderr); 130 interrupted (Ctrl-C).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    command = _command_of(argv)
    try:
        parser = _parser(command if command in {c.name for c in COMMANDS} else None)
        args = parser.parse_args(argv)
    except ImportError as exc:
        if "_maglev" not in str(exc):
            raise
        return _no_core(command, exc)
    except KeyboardInterrupt:
        print(f"maglev {command or ''}: interrupted".replace("  ", " "), file=sys.stderr)
        return 130
    try:
        return _run(args)
    except ImportError as exc:
        if "_maglev" not in str(exc):
            raise
        return _no_core(args.command, exc)
    except KeyboardInterrupt:
        print(f"maglev {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of stdout went away (e.g. `| head`)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except Exception as exc:
        if isinstance(exc, _user_errors()):
            message = _option_hint(str(exc), parser, args.command)
            print(f"maglev {args.command}: error: {message}", file=sys.stderr)
            return EXIT_USAGE
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
