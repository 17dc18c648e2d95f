"""Benchmark of the lift-off with force table and voltage coil: maglev vs SciPy, and its cost.

Usage: ``python benches/bench_magnets.py [--quick] [--repeats N] [--pairs N]``

The run: ``conveyor_liftoff(force_law="table", coil="voltage")`` (the packaged
``empm_conveyor`` table, bicubic splines of lift and flux linkage; voltage-driven coils
behind 48 V choppers under the LQR state-feedback controller), 10 s, 100 Hz samples.

1. A tight reference of the independent NumPy model (tests/reference_magnets.py, reading
   the spec of the model ``liftoff_model`` builds; the table by SciPy's
   ``RectBivariateSpline``): DOP853, rtol 1e-11, atol 1e-14, piecewise across the
   breakpoints; cross-checked against maglev dopri5 at rtol 1e-11.
2. For each SciPy method, rtol is scanned from 1e-2 down to 1e-10 (atol = rtol * 1e-3); the
   loosest rtol whose max |gap - gap_tight| over all samples and corners is <= 1 um is
   timed (median of ``--repeats``).
3. maglev RK4 at dt = 1 ms and 0.1 ms and dopri5 at the loosest rtol (same scan) within
   1 um, through the public calls ``liftoff_model`` + ``simulate`` (what
   ``conveyor_liftoff`` does: design, LQR, table load and model build included; maglev's own
   integration time is ``Result.wall_time``).
4. Max gap error [um], current error [A] (and for maglev the voltage error [V]) against the
   tight reference, wall time, real-time factor, us/step, and the speed ratio of the fastest
   maglev against the fastest SciPy configuration within 1 um.

Then the cost target of the issue, always on the full 10 s run: maglev's table + voltage
coil against the analytic EM-PM law + ideal current driver at the same RK4 step (1 ms and
0.1 ms, 100 Hz output), both models built once and run by ``maglev.simulate``,
alternating, median of ``--pairs`` pairs of ``Result.wall_time`` (the core's integration
time) and of their ratio (target <= 1.3x); also table + ideal driver and analytic law +
voltage coil, to attribute the cost.

``--quick`` (smoke test, < 1 min) compares with SciPy over the first 3 s only (control on,
lift-off, hold), with a looser tight reference (DOP853 rtol 1e-10), two methods and three
tolerances, and fewer pairs.  Every figure printed is measured by this run
(``time.perf_counter`` and ``Result.wall_time``); nothing is hard-coded.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _benchlib as bl  # noqa: E402

bl.single_threaded_blas()  # before NumPy is imported

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import reference_magnets as rfm  # noqa: E402
from _benchlib import Row, errors, max_abs_diff, median_time, timed_maglev  # noqa: E402

OUTPUT_RATE = 100.0  # output samples [Hz]
T_END = 10.0  # simulated time [s]
QUICK_T_END = 3.0  # SciPy comparison span of --quick [s]
DESIGN = {"force_law": "table", "coil": "voltage"}
TIGHT = ("DOP853", 1e-11, 1e-14)
QUICK_TIGHT = ("DOP853", 1e-10, 1e-13)
RTOLS = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
METHODS = ["RK45", "DOP853", "LSODA", "BDF", "Radau"]
QUICK_RTOLS = [1e-2, 1e-3, 1e-5]
QUICK_METHODS = ["RK45", "LSODA"]
#: The variants of the cost comparison, against the analytic law + ideal driver.
VARIANTS = {
    "table + voltage coil": DESIGN,
    "table + ideal driver": {"force_law": "table"},
    "analytic + voltage coil": {"coil": "voltage"},
}


def liftoff(t_end: float, **integrator):
    """What ``conveyor_liftoff(**DESIGN)`` does (design, LQR, table, model build, run), over
    ``t_end`` [s] of the 10 s lift-off (``conveyor_liftoff`` itself runs to the reference's
    end, >= 8 s)."""
    import maglev

    design = maglev.scenarios.ConveyorDesign(**DESIGN)
    model, _, _ = maglev.scenarios.liftoff_model(design)
    return maglev.simulate(model, t_end=t_end, output_rate=OUTPUT_RATE, **integrator)


def maglev_rows(t_end: float, tight: rfm.Solution, rtols, repeats: int) -> list[Row]:
    def run(**kw):
        return liftoff(t_end, **kw)

    rows = []
    for dt in (1e-3, 1e-4):
        wall, core, r = timed_maglev(lambda dt=dt: run(dt=dt, method="rk4"), repeats)
        bl.check_grid(r, tight.t)
        ge, ce = errors(r.gap, r.current, tight)
        ve = max_abs_diff(r.voltage, tight.voltage)
        rows.append(
            Row("maglev rk4", f"dt={dt * 1e3:g} ms", ge, ce, wall, steps=int(r.n_steps), core=core)
        )
        print(
            f"  maglev rk4 dt={dt:g}: gap err {ge * 1e6:.4f} um, current err {ce:.2e} A,"
            f" voltage err {ve:.2e} V, {wall * 1e3:.2f} ms",
            flush=True,
        )
    found = bl.scan_maglev_dopri5(
        rtols, lambda rtol, atol: run(method="dopri5", rtol=rtol, atol=atol), tight
    )
    if found is not None:
        rtol, atol, ge, ce, steps = found
        wall, core, r = timed_maglev(lambda: run(method="dopri5", rtol=rtol, atol=atol), repeats)
        ve = max_abs_diff(r.voltage, tight.voltage)
        print(f"  maglev dopri5 rtol={rtol:.0e}: voltage err {ve:.2e} V, {wall * 1e3:.2f} ms")
        rows.append(Row("maglev dopri5", f"rtol={rtol:.0e}", ge, ce, wall, steps=steps, core=core))
    return rows


def cross_check(t_end: float, tight: rfm.Solution) -> None:
    """maglev dopri5 at rtol 1e-11 against the tight reference: the models' agreement."""
    r = liftoff(t_end, method="dopri5", rtol=1e-11, atol=1e-14)
    bl.check_grid(r, tight.t)
    ge, ce = errors(r.gap, r.current, tight)
    ve = max_abs_diff(r.voltage, tight.voltage)
    print(
        f"cross-check maglev dopri5 rtol=1e-11 vs tight reference: gap {ge:.2e} m,"
        f" current {ce:.2e} A, voltage {ve:.2e} V"
    )


def cost_ratios(pairs: int) -> None:
    """Core time per RK4 step of each variant against the analytic law + ideal driver, in
    alternating pairs, at dt = 1 ms and 0.1 ms over the full 10 s run."""
    import maglev

    def build(design: dict):
        model, _, _ = maglev.scenarios.liftoff_model(maglev.scenarios.ConveyorDesign(**design))
        return model

    base = build({})
    variants = {name: build(d) for name, d in VARIANTS.items()}
    print(
        f"Cost of the magnet models, {T_END:g} s RK4 runs, core time (Result.wall_time),"
        f" median of {pairs} alternating pairs against analytic + ideal driver"
        " (target: table + voltage coil <= 1.3x):"
    )
    for dt in (1e-3, 1e-4):
        steps = round(T_END / dt)

        def run(model, dt=dt):
            r = maglev.simulate(model, t_end=T_END, dt=dt, method="rk4", output_rate=OUTPUT_RATE)
            return float(r.wall_time)

        run(base)  # warm-up
        for name, model in variants.items():
            run(model)
            b, v, ratio = [], [], []
            for _ in range(pairs):
                tb = run(base)
                tv = run(model)
                b.append(tb)
                v.append(tv)
                ratio.append(tv / tb)
            q = statistics.quantiles(ratio, n=4) if len(ratio) >= 2 else [ratio[0]] * 3
            per_step = statistics.median(v) / steps * 1e6
            print(
                f"  dt={dt * 1e3:<3g} ms  {name:24s} {per_step:7.3f} us/step"
                f"  analytic + ideal driver {statistics.median(b) / steps * 1e6:7.3f} us/step"
                f"  ratio {statistics.median(ratio):.2f}x (quartiles {q[0]:.2f}-{q[2]:.2f})",
                flush=True,
            )


def main(argv: list[str] | None = None) -> int:
    ap = bl.parser(__doc__, f"SciPy over {QUICK_T_END:g} s, fewer methods/tolerances (< 1 min)")
    ap.add_argument("--pairs", type=int, default=None, help="alternating pairs (default 15, 5)")
    args = ap.parse_args(argv)
    quick = args.quick
    methods = QUICK_METHODS if quick else METHODS
    rtols = QUICK_RTOLS if quick else RTOLS
    t_end = QUICK_T_END if quick else T_END
    pairs = args.pairs or (5 if quick else 15)

    import maglev

    print(f"{bl.platform_line()}, {bl.threads_and_load()}")
    _, _, builder = maglev.scenarios.liftoff_model(maglev.scenarios.ConveyorDesign(**DESIGN))
    m = rfm.from_spec(builder.spec(), t_end=t_end)
    t_eval = np.arange(round(t_end * OUTPUT_RATE) + 1) / OUTPUT_RATE
    y = m.y0.copy()
    y[rfm.rm.CUR] = 1.0
    t_rhs = median_time(lambda: [rfm.rhs(1.5, y, m) for _ in range(200)], 3) / 200
    print(f"reference rhs (table + voltage coil): {t_rhs * 1e6:.1f} us per call")

    def solve(method, rtol, atol, deadline=None):
        return rfm.solve(m, method, rtol, atol, t_eval=t_eval, deadline=deadline)

    tight = bl.solve_tight(solve, QUICK_TIGHT if quick else TIGHT)
    cross_check(t_end, tight)

    def measure(sol):
        if not np.all(np.isfinite(sol.gap)):
            return None
        return errors(sol.gap, sol.current, tight)

    print("SciPy solve_ivp on the NumPy reference model:")
    rows = bl.scipy_rows(
        methods, rtols, solve, measure, lambda ce: f"current err {ce:.2e} A", args.repeats
    )
    print("maglev (liftoff_model + simulate, force_law='table', coil='voltage'):")
    rows += maglev_rows(t_end, tight, rtols, args.repeats)

    print()
    print(
        f"Lift-off, table + voltage coil, {t_end:g} s simulated, {OUTPUT_RATE:g} Hz output;"
        f" errors against the tight reference; wall = median of >= {args.repeats} runs"
    )
    bl.print_table(
        rows,
        t_end,
        "cur err A",
        "wall = public calls (maglev: design, LQR, table, model build and run, as"
        " conveyor_liftoff;"
        " SciPy: reference_magnets.solve); RTF = simulated s / wall s; core = maglev"
        " Result.wall_time; us/step = core / steps",
    )
    print()
    bl.print_speedup(rows, scipy_digits=1, maglev_digits=2)
    print()
    cost_ratios(pairs)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
