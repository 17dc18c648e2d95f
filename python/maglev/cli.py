"""The ``maglev`` command line: run a ready scenario (summary, figure) or show a force table.

Examples::

    maglev liftoff --plot out/liftoff.png
    maglev liftoff --mass 300 --method dopri5 --t-end 10
    maglev liftoff --force-table empm_conveyor --coil voltage --sample-period 2e-4
    maglev table ems_u_magnet --plot out/surface.png --curves out/curves.png
    maglev --version
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

__all__ = ["main"]


def _version() -> str:
    """The installed package version, without importing the compiled core."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("maglev")
    except PackageNotFoundError:  # running from a source tree that was not installed
        return "unknown (not installed)"


def _positive_float(unit: str):
    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number [{unit}], got {text!r}") from None
        if not math.isfinite(x) or x <= 0.0:
            raise argparse.ArgumentTypeError(f"must be finite and > 0 [{unit}], got {text!r}")
        return x

    return parse


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return n


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="maglev",
        description="Dynamic simulation of magnetically levitated vehicles and conveyors.",
    )
    parser.add_argument("--version", action="version", version=f"maglev {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    lift = sub.add_parser(
        "liftoff",
        help="lift-off and landing of the reference EM-PM conveyor (seeds 001/002)",
        description=(
            "Run the conveyor lift-off experiment: control on at 1 s, the gap reference ramps "
            "5 → 3 mm over 1–2 s, holds, ramps back over 7–8 s, control off at 8 s. Prints a "
            "summary and the real-time factor. Options left out keep the scenario's defaults."
        ),
    )
    lift.add_argument("--plot", metavar="FILE", type=Path, help="save the gap/current figure")
    lift.add_argument(
        "--mass", metavar="KG", type=_positive_float("kg"), help="total levitated mass [kg]"
    )
    lift.add_argument(
        "--dt", metavar="S", type=_positive_float("s"), help="integrator (initial) step [s]"
    )
    lift.add_argument("--t-end", metavar="S", type=_positive_float("s"), help="end of the run [s]")
    lift.add_argument(
        "--method", choices=("rk4", "dopri5"), help="integrator: fixed-step RK4 or adaptive"
    )
    lift.add_argument(
        "--n-segments", metavar="N", type=_positive_int, help="segments per pole face"
    )
    lift.add_argument(
        "--secondary-stiffness",
        metavar="N_PER_M",
        type=_positive_float("N/m"),
        help="guide spring stiffness per corner: the conveyor with secondary suspension",
    )
    lift.add_argument(
        "--secondary-damping-ratio",
        metavar="ZETA",
        type=_positive_float(""),
        help="damping ratio of the guide dampers (default 0.3)",
    )
    lift.add_argument(
        "--force-law",
        choices=("linear", "empm", "table"),
        help="magnet force law: the EM-PM law's linearisation, the EM-PM law (default), or a "
        "force table (--force-table, default empm_conveyor)",
    )
    lift.add_argument(
        "--force-table",
        metavar="NAME_OR_PATH",
        help="force table: a packaged name (ems_u_magnet, empm_conveyor) or a .csv/.npz file; "
        "implies --force-law table",
    )
    lift.add_argument(
        "--coil",
        choices=("current", "voltage"),
        help="ideal current driver under the PD controller (default) or voltage-driven coil "
        "under the LQR state-feedback controller",
    )
    lift.add_argument(
        "--sample-period",
        metavar="S",
        type=_positive_float("s"),
        help="digital controllers sampled at this period [s] (default: continuous)",
    )
    lift.add_argument(
        "--sample-delay",
        action="store_true",
        help="one-sample computational delay of the digital controllers (needs --sample-period)",
    )
    lift.set_defaults(func=_cmd_liftoff)

    table = sub.add_parser(
        "table",
        help="show a force table: provenance, grid and ranges",
        description=(
            "Print a force table's provenance, its grid (knots, spacing) and the ranges of its "
            "lift, guidance and flux linkage; optionally plot the lift surface F(current, gap) "
            "and the lift against current at fixed gaps (lateral offset 0)."
        ),
    )
    table.add_argument(
        "source",
        metavar="NAME_OR_PATH",
        help="a packaged table (ems_u_magnet, empm_conveyor) or a .csv/.npz file",
    )
    table.add_argument("--plot", metavar="FILE", type=Path, help="save the lift surface figure")
    table.add_argument(
        "--curves", metavar="FILE", type=Path, help="save the lift-against-current figure"
    )
    table.add_argument(
        "--gaps",
        metavar="MM",
        type=_positive_float("mm"),
        nargs="+",
        help="gaps of --curves [mm] (default: four knots spread over the gap range)",
    )
    table.set_defaults(func=_cmd_table)

    sweep = sub.add_parser(
        "sweep",
        help="secondary-suspension stiffness sweep of the lift-off (seed 002)",
        description=(
            "Run the lift-off for the rigid conveyor and each guide stiffness, linearise each "
            "about the levitated equilibrium and print whether it levitated stably, the "
            "critical eigenvalue and the gap and current statistics."
        ),
    )
    sweep.add_argument(
        "--stiffness",
        metavar="N_PER_M",
        type=_positive_float("N/m"),
        nargs="+",
        help="guide stiffnesses [N/m] (default 22.5e3 25e3 27.5e3 30e3 32.5e3)",
    )
    sweep.add_argument("--plot", metavar="FILE", type=Path, help="save the eigenvalue locus")
    sweep.add_argument(
        "--dt", metavar="S", type=_positive_float("s"), help="RK4 step [s] (default 1e-3)"
    )
    sweep.set_defaults(func=_cmd_sweep)
    return parser


def _cmd_sweep(args: argparse.Namespace) -> int:
    from maglev.scenarios import SEED_002_STIFFNESSES, secondary_stiffness_sweep

    result = secondary_stiffness_sweep(
        args.stiffness or SEED_002_STIFFNESSES, **({"dt": args.dt} if args.dt else {})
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
    print(result.table[columns].to_string(index=False))
    if args.plot is not None:
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        result.plot_locus(args.plot)
        print(f"figure written to {args.plot}")
    return 0


def _conveyor_liftoff(**overrides):
    """Run maglev.scenarios.conveyor_liftoff (imported here: it needs the compiled core)."""
    from maglev.scenarios import conveyor_liftoff

    return conveyor_liftoff(**overrides)


def _load_table(source: str):
    """A ForceTable from a packaged name or a .csv/.npz path."""
    from maglev.tables import ForceTable

    return ForceTable.load(source)


def _table_overrides(args: argparse.Namespace) -> dict:
    """The force law, table, coil and sampling options as conveyor_liftoff overrides."""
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
    if args.coil is not None:
        out["coil"] = args.coil
    if args.sample_delay and args.sample_period is None:
        raise ValueError("--sample-delay needs --sample-period")
    if args.sample_period is not None:
        out["sample_period"] = args.sample_period
        if args.sample_delay:
            out["sample_delay"] = True
    return out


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


def _cmd_liftoff(args: argparse.Namespace) -> int:
    overrides = {
        key: getattr(args, key)
        for key in (
            "mass",
            "dt",
            "t_end",
            "method",
            "n_segments",
            "secondary_stiffness",
            "secondary_damping_ratio",
        )
        if getattr(args, key) is not None
    }
    overrides.update(_table_overrides(args))
    result = _conveyor_liftoff(**overrides)
    print(result.summary())
    voltage = _voltage_line(result, overrides.get("coil"))
    if voltage is not None:
        print(voltage)
    rtf = result.real_time_factor
    print(
        f"real-time factor: {rtf:.4g} ({result.duration:.6g} s simulated in "
        f"{result.wall_time * 1e3:.4g} ms of wall time)"
    )
    if args.plot is not None:
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        result.plot(args.plot)
        print(f"figure written to {args.plot}")
    return 0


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
        args.plot.parent.mkdir(parents=True, exist_ok=True)
        plot.plot_force_surface(table, args.plot)
        print(f"figure written to {args.plot}")
    if args.curves is not None:
        gaps = [g * 1e-3 for g in args.gaps] if args.gaps else _default_gaps(table.gap)
        # the unsaturated closed form μ0N²Ai²/(4c²) is that of the EMS magnet (no PM)
        magnet = magnetics.ems_u_magnet() if args.source == "ems_u_magnet" else None
        args.curves.parent.mkdir(parents=True, exist_ok=True)
        plot.plot_force_vs_current(table, gaps, args.curves, magnet=magnet)
        print(f"figure written to {args.curves}")
    return 0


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


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``); return the exit code.

    Exit codes: 0 success; 1 the compiled core is missing; 2 bad usage or bad input
    (``ValueError`` or ``maglev.MaglevError``, reported in one line on stderr, no traceback).
    """
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ImportError as exc:
        if "_maglev" not in str(exc):
            raise
        print(
            f"maglev {args.command}: error: the compiled core is not available ({exc}); "
            "build it with `maturin develop --release` (or run scripts/demo.sh)",
            file=sys.stderr,
        )
        return 1
    except Exception as exc:
        if isinstance(exc, _user_errors()):
            print(f"maglev {args.command}: error: {exc}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
