"""Benchmark of the EMS urban car: maglev's vehicle_curve run, and maglev against the NumPy/SciPy
reference on a straight track.

Usage: ``.venv/bin/python benches/bench_vehicle.py [--quick] [--repeats N] [--machine NAME]``

1. ``maglev.scenarios.vehicle_curve`` with the table and the linear magnet law: the whole run
   of seed 000's guideway (370 m tangent, 60 m clothoid, R = 800 m arc; 5 mm roughness,
   interactive 25 m spans, 80 km/h; 25.51 s simulated), RK4 at 1 ms, 200 Hz output.  Table
   and linear runs alternate; medians of ``--repeats`` each: wall time of the public call
   (roughness synthesis, build and run), maglev's own ``Result.wall_time``, real-time
   factors, us per step, and the linear/table speed ratio.
2. The same car with the linear law on a straight, level 80 m tangent at 80 km/h with
   independent random vertical profiles of 1 mm peak on both rails (the model of
   ``tests/test_against_reference_vehicle.py``, case (b)), 3 s simulated: maglev RK4 1 ms
   against the independent NumPy model (``tests/reference_vehicle.py``) integrated by its
   own RK4 at the same 1 ms, and maglev dopri5 against SciPy ``solve_ivp`` RK45, both at
   rtol 1e-6 (atol 1e-9).  Every configuration's max sensor-gap error against a tight maglev
   dopri5 run (rtol 1e-11; the test checks it against SciPy), the max gap difference of the
   two RK4 runs, wall times (medians of alternating runs) and the speed ratios.

The whole bench takes about 30 s on the 2-core dev box; ``--quick`` (smoke test, ~5 s):
5 s of the curve run, 1 s of the straight run, one repeat.  Prints only; every figure is
measured by this run (``time.perf_counter`` and ``Result.wall_time``).
"""

from __future__ import annotations

import statistics
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _benchlib as bl  # noqa: E402

bl.single_threaded_blas()  # before NumPy is imported

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import reference_vehicle as rv  # noqa: E402

DT = 1e-3  # RK4 step [s]
OUTPUT_RATE = 200.0  # [Hz]
STRAIGHT_T_END = 3.0  # [s]
QUICK_CURVE_T_END = 5.0  # [s]
QUICK_STRAIGHT_T_END = 1.0  # [s]
ADAPTIVE_RTOL = 1e-6
EVERY = int(round(1.0 / (DT * OUTPUT_RATE)))  # RK4 steps per output sample
TIGHT_RTOL = 1e-11


def curve_run(magnet_model: str, t_end: float | None):
    """``vehicle_curve(magnet_model)`` (RK4 1 ms, 200 Hz) and its wall time [s]."""
    import maglev
    from maglev.scenarios.vehicle import vehicle_curve

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", maglev.MaglevWarning)
        r = vehicle_curve(magnet_model, t_end=t_end, dt=DT, output_rate=OUTPUT_RATE)
    wall = time.perf_counter() - t0
    if not r.status.completed:
        raise RuntimeError(f"vehicle_curve({magnet_model!r}) did not complete: {r.status}")
    return r, wall


def curve_part(args) -> None:
    t_end = QUICK_CURVE_T_END if args.quick else None
    print("=== 1. vehicle_curve, seed 000's guideway, RK4 1 ms, 200 Hz output ===")
    curve_run("linear", 0.05)  # first use: the packaged table, the core's caches
    walls = {"table": [], "linear": []}
    cores = {"table": [], "linear": []}
    steps, simulated = {}, {}
    for _ in range(args.repeats):
        for model in ("table", "linear"):
            r, wall = curve_run(model, t_end)
            walls[model].append(wall)
            cores[model].append(float(r.wall_time))
            steps[model], simulated[model] = int(r.n_steps), float(r.t[-1])
    head = (
        f"{'magnets':8s} {'simulated s':>11s} {'steps':>6s} {'call s':>8s} {'RTF call':>9s}"
        f" {'core s':>8s} {'RTF core':>9s} {'us/step':>8s}"
    )
    print(head)
    print("-" * len(head))
    med = {}
    for model in ("table", "linear"):
        w, c = statistics.median(walls[model]), statistics.median(cores[model])
        med[model] = (w, c)
        print(
            f"{model:8s} {simulated[model]:11.2f} {steps[model]:6d} {w:8.3f}"
            f" {simulated[model] / w:9.1f} {c:8.3f} {simulated[model] / c:9.1f}"
            f" {c / steps[model] * 1e6:8.2f}"
        )
    print(
        f"medians of {args.repeats} alternating runs each (call: min..max"
        f" table {min(walls['table']):.3f}..{max(walls['table']):.3f} s,"
        f" linear {min(walls['linear']):.3f}..{max(walls['linear']):.3f} s)"
    )
    print(
        f"linear/table speed ratio: {med['table'][0] / med['linear'][0]:.2f}x (public call),"
        f" {med['table'][1] / med['linear'][1]:.2f}x (core)"
    )
    print()


def straight_part(args) -> None:
    import maglev
    import test_against_reference_vehicle as tv

    t_end = QUICK_STRAIGHT_T_END if args.quick else STRAIGHT_T_END
    if rv.N_STATE != 133:
        raise RuntimeError("unexpected reference layout")
    case = tv.make_case(profiles=True, perturbation=())
    t_eval = np.arange(int(round(t_end * OUTPUT_RATE)) + 1) / OUTPUT_RATE
    print(
        f"=== 2. straight 80 m tangent, 80 km/h, random 1 mm profiles on both rails, linear"
        f" magnets, {t_end:g} s ==="
    )

    def maglev_run(method: str, **kw):
        return maglev.simulate(
            case.model,
            t_end=t_end,
            dt=DT,
            output_rate=OUTPUT_RATE,
            method=method,
            y0=case.y0m,
            **kw,
        )

    t0 = time.perf_counter()
    tight = maglev_run("dopri5", rtol=TIGHT_RTOL, atol=TIGHT_RTOL * 1e-3)
    print(
        f"tight: maglev dopri5 rtol {TIGHT_RTOL:g}: {time.perf_counter() - t0:.2f} s,"
        f" {tight.n_steps} steps; gap excursion"
        f" {np.max(np.abs(tight.gap - case.car.c_ref)) * 1e6:.1f} um"
    )
    t0 = time.perf_counter()
    n = 300
    for _ in range(n):
        rv.rhs(0.5, case.y0, case.car)
    print(
        f"reference rhs: {(time.perf_counter() - t0) / n * 1e6:.0f} us per call"
        f" ({rv.N_STATE} states)"
    )
    configs = {
        "maglev rk4 1 ms": lambda: maglev_run("rk4"),
        "numpy rk4 1 ms": lambda: rv.rk4(case.car, case.y0, t_end, DT, EVERY),
        f"maglev dopri5 {ADAPTIVE_RTOL:g}": lambda: maglev_run(
            "dopri5", rtol=ADAPTIVE_RTOL, atol=ADAPTIVE_RTOL * 1e-3
        ),
        f"scipy RK45 {ADAPTIVE_RTOL:g}": lambda: rv.solve(
            case.car, case.y0, t_end, t_eval, "RK45", ADAPTIVE_RTOL, ADAPTIVE_RTOL * 1e-3
        ),
    }
    walls = {name: [] for name in configs}
    last = {}
    for _ in range(args.repeats):
        for name, run in configs.items():
            t0 = time.perf_counter()
            last[name] = run()
            walls[name].append(time.perf_counter() - t0)
    head = (
        f"{'configuration':20s} {'gap err um':>11s} {'wall s':>8s} {'RTF':>7s}"
        f" {'steps/nfev':>10s} {'core s':>8s}"
    )
    print(head)
    print("-" * len(head))
    med = {}
    for name, res in last.items():
        med[name] = statistics.median(walls[name])
        err = float(np.max(np.abs(np.asarray(res.gap) - tight.gap)))
        count = res.nfev if isinstance(res, rv.Solution) else res.n_steps
        core = f"{float(res.wall_time):8.4f}" if hasattr(res, "wall_time") else f"{'':8s}"
        print(
            f"{name:20s} {err * 1e6:11.3e} {med[name]:8.3f} {t_end / med[name]:7.1f}"
            f" {count:10d} {core}"
        )
    print(
        f"medians of {args.repeats} alternating runs; gap err = max |gap - gap_tight| over the"
        " samples and the 16 sensors; wall = maglev.simulate / reference_vehicle.rk4 /"
        " reference_vehicle.solve; steps for maglev, rhs calls for SciPy"
    )
    rk4_diff = float(
        np.max(np.abs(np.asarray(last["maglev rk4 1 ms"].gap) - last["numpy rk4 1 ms"].gap))
    )
    print(
        f"max gap difference maglev rk4 vs numpy rk4 (both 1 ms): {rk4_diff:.3e} m"
        " (the same scheme on different coordinates: maglev steps body-axes velocities, the"
        " reference world velocities, so their truncation errors part where bodies rotate)"
    )
    names = list(configs)
    print(
        f"speed ratio, same RK4 at 1 ms: maglev is {med[names[1]] / med[names[0]]:.0f}x"
        f" faster than NumPy; adaptive at rtol {ADAPTIVE_RTOL:g}: maglev dopri5 is"
        f" {med[names[3]] / med[names[2]]:.0f}x faster than SciPy RK45"
    )
    print()


def main(argv: list[str] | None = None) -> int:
    ap = bl.parser(__doc__, "5 s curve run, 1 s straight run, one repeat (~5 s)")
    ap.add_argument(
        "--machine", default="2-core dev box", help="name of the machine for the header"
    )
    args = ap.parse_args(argv)
    if args.quick:
        args.repeats = 1
    print(f"machine: {args.machine}; {bl.platform_line()}, {bl.threads_and_load()}")
    curve_part(args)
    straight_part(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
