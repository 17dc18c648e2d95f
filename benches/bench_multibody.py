"""Benchmark of maglev's multibody core: the secondary-suspension lift-off and n-link chains.

Usage: ``python benches/bench_multibody.py [--quick] [--repeats N]``

Part 1 -- the conveyor with secondary suspension (car body on a free joint, four magnet
bodies on guides, k = 25 kN/m), 10 s lift-off, 100 Hz samples:

1. A tight reference of the independent NumPy model (tests/reference_secondary.py, which
   reads benches/data/conveyor_secondary.json): DOP853, rtol 1e-11, atol 1e-14, piecewise
   across the breakpoints (1, 2, 7, 8 s).
2. For each SciPy method, rtol is scanned from 1e-3 to 1e-8 (atol = rtol * 1e-3); the
   loosest rtol whose max |gap - gap_tight| over all samples and corners is <= 1 um is timed.
3. maglev ``conveyor_liftoff(secondary_stiffness=25e3)`` with RK4 at dt = 0.5 ms and 0.1 ms, and
   dopri5 at the loosest rtol (same scan) within 1 um.
4. Max gap error [um], current error [A], wall time, real-time factor and us/step of each;
   the speed ratio of the fastest maglev against the fastest SciPy configuration within 1 um
   (public call and maglev's own ``Result.wall_time``); and the cost of one maglev step of the
   secondary model against one of the rigid conveyor (``conveyor_liftoff(dt=1e-4)``).

Part 2 -- planar n-link pendulums (n = 1, 3, 10, 30, 100; tests/chain_model.py), 1 s:
maglev RK4 at dt = 0.1 ms, cost per step, per step and body, and cost(n)/cost(10)*10/n (1 for
linear scaling); SciPy RK45 at rtol 1e-8 on the NumPy chain (tests/reference_chain.py, mass
matrix in O(n^2)) for n >= 3 within a 60 s budget, the max difference of the final joint
angles and the time ratio.  maglev dopri5 at the same rtol is shown as a like-for-like row.

``--quick`` (CI smoke test, < 1 min) uses a looser tight reference (rtol 1e-9), two SciPy
methods and three tolerances, and chains up to n = 30.  Every figure printed is measured by
this run (``time.perf_counter`` and maglev's ``Result.wall_time``); nothing is hard-coded.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _benchlib as bl  # noqa: E402

bl.single_threaded_blas()  # before NumPy is imported

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import chain_model  # noqa: E402
import reference_chain as rc  # noqa: E402
import reference_secondary as rs  # noqa: E402
from _benchlib import Row, errors, median_time, timed_maglev  # noqa: E402

OUTPUT_RATE = 100.0  # output samples [Hz]
T_END = 10.0  # simulated lift-off [s]
K_SECONDARY = 25e3  # guide spring stiffness of the spec [N/m]
TIGHT = ("DOP853", 1e-11, 1e-14)
QUICK_TIGHT = ("DOP853", 1e-9, 1e-12)
RTOLS = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
METHODS = ["RK45", "DOP853", "LSODA", "BDF", "Radau"]
QUICK_RTOLS = [1e-4, 1e-6, 1e-8]
QUICK_METHODS = ["DOP853", "LSODA"]
MAGLEV_RTOLS = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]

CHAIN_SIZES = [1, 3, 10, 30, 100]
QUICK_CHAIN_SIZES = [1, 3, 10, 30]
CHAIN_SCIPY_MIN = 3  # SciPy comparison from this n up
CHAIN_T_END = 1.0  # [s]
CHAIN_DT = 1e-4  # [s]
CHAIN_RTOL = 1e-8
CHAIN_BUDGET = 60.0  # [s] per SciPy chain solve


# ---- part 1: secondary-suspension lift-off ------------------------------------------------
def spec_is_current() -> bool:
    """Whether the saved spec is what the scenario builds today (else the two sides differ)."""
    from maglev.scenarios import ConveyorDesign, liftoff_model

    current = liftoff_model(ConveyorDesign(secondary_stiffness=K_SECONDARY))[2].spec()
    return json.loads(rs.SPEC.read_text()) == json.loads(json.dumps(current))


def scipy_rows(p, t_eval, tight, methods, rtols, repeats) -> list[Row]:
    return bl.scipy_rows(
        methods,
        rtols,
        lambda method, rtol, atol, deadline: rs.solve(
            p, method, rtol, atol, t_eval=t_eval, deadline=deadline
        ),
        lambda sol: errors(sol.gap, sol.current, tight),
        lambda ce: f"current err {ce:.2e} A",
        repeats,
    )


def maglev_rows(tight: rs.Solution, repeats: int) -> tuple[list[Row], float]:
    import maglev

    def liftoff(**kw):
        return maglev.scenarios.conveyor_liftoff(
            secondary_stiffness=K_SECONDARY, t_end=T_END, output_rate=OUTPUT_RATE, **kw
        )

    rows = []
    for dt in (5e-4, 1e-4):  # 1 ms is beyond the guide end stops' RK4 bound (0.84 ms)
        wall, core, r = timed_maglev(lambda dt=dt: liftoff(dt=dt, method="rk4"), repeats)
        bl.check_grid(r, tight.t)
        ge, ce = errors(r.gap, r.current, tight)
        rows.append(
            Row("maglev rk4", f"dt={dt * 1e3:g} ms", ge, ce, wall, steps=r.n_steps, core=core)
        )
        print(f"  maglev rk4 dt={dt:g}: gap err {ge * 1e6:.4f} um, {wall * 1e3:.2f} ms", flush=True)
    found = bl.scan_maglev_dopri5(
        MAGLEV_RTOLS, lambda rtol, atol: liftoff(method="dopri5", rtol=rtol, atol=atol), tight
    )
    if found is not None:
        rtol, atol = found[:2]
        wall, core, r = timed_maglev(
            lambda: liftoff(method="dopri5", rtol=rtol, atol=atol), repeats
        )
        ge, ce = errors(r.gap, r.current, tight)
        rows.append(
            Row("maglev dopri5", f"rtol={rtol:.0e}", ge, ce, wall, steps=r.n_steps, core=core)
        )

    # Step cost of the secondary model against the rigid conveyor, both RK4 at 0.1 ms.
    _, core_sec, r_sec = timed_maglev(lambda: liftoff(dt=1e-4, method="rk4"), repeats)
    _, core_rig, r_rig = timed_maglev(
        lambda: maglev.scenarios.conveyor_liftoff(
            dt=1e-4, t_end=T_END, output_rate=OUTPUT_RATE, method="rk4"
        ),
        repeats,
    )
    per_sec = core_sec / r_sec.n_steps
    per_rig = core_rig / r_rig.n_steps
    print(
        f"  step cost RK4 dt=0.1 ms: secondary (5 bodies, {len(r_sec.state_names)} states)"
        f" {per_sec * 1e6:.3f} us, rigid (1 body, {len(r_rig.state_names)} states)"
        f" {per_rig * 1e6:.3f} us"
    )
    return rows, per_sec / per_rig


def print_table(rows: list[Row]) -> None:
    bl.print_table(
        rows,
        T_END,
        "cur err A",
        "wall = public call (maglev: conveyor_liftoff incl. gains and model build; SciPy:"
        " reference_secondary.solve); RTF = simulated s / wall s; core = maglev"
        " Result.wall_time; us/step = core / steps",
    )


def part1(args) -> None:
    print("=== 1. Conveyor with secondary suspension: lift-off, maglev vs SciPy ===")
    p = rs.load(t_end=T_END)
    print(f"model spec {rs.SPEC.name}: matches the scenario today: {spec_is_current()}")
    t_eval = rs.output_times(p, OUTPUT_RATE)
    y0 = rs.initial_state(p)
    t_rhs = median_time(lambda: [rs.rhs(1.5, y0, p, True) for _ in range(200)], 3) / 200
    print(f"reference rhs: {t_rhs * 1e6:.1f} us per call ({p.n_state} states)")
    tight = bl.solve_tight(
        lambda m, rtol, atol: rs.solve(p, m, rtol, atol, t_eval=t_eval),
        QUICK_TIGHT if args.quick else TIGHT,
    )
    print("SciPy solve_ivp on the NumPy reference model:")
    methods = QUICK_METHODS if args.quick else METHODS
    rtols = QUICK_RTOLS if args.quick else RTOLS
    rows = scipy_rows(p, t_eval, tight, methods, rtols, 1 if args.quick else args.repeats)
    print("maglev:")
    mrows, step_ratio = maglev_rows(tight, args.repeats)
    rows += mrows

    print()
    print(
        f"Secondary-suspension lift-off, {T_END:g} s simulated, {OUTPUT_RATE:g} Hz output;"
        f" errors against the tight reference; maglev wall = median of >= {args.repeats} runs"
    )
    print_table(rows)
    print()
    bl.print_speedup(rows)
    print(
        f"maglev step cost, secondary / rigid conveyor (RK4 dt = 0.1 ms, Result.wall_time /"
        f" n_steps): {step_ratio:.2f}"
    )


# ---- part 2: n-link chains ----------------------------------------------------------------
@dataclass
class ChainRow:
    n: int
    steps: int
    core: float  # maglev Result.wall_time [s] (median)
    wall: float  # maglev public simulate call [s] (median; model built beforehand)
    build: float  # model build [s]
    scipy_wall: float | None = None
    scipy_nfev: int | None = None
    scipy_err: float | None = None  # max |theta_maglev - theta_scipy| at t_end [rad]
    dopri_core: float | None = None
    dopri_steps: int | None = None
    dopri_err: float | None = None
    note: str = ""

    @property
    def per_step(self) -> float:
        return self.core / self.steps


def part2(args) -> None:
    import maglev

    print()
    print("=== 2. Planar n-link pendulums with joint torsion springs, 1 s ===")
    sizes = QUICK_CHAIN_SIZES if args.quick else CHAIN_SIZES
    rows: list[ChainRow] = []
    for n in sizes:
        theta0 = rc.initial_angles(n)
        t0 = time.perf_counter()
        model = chain_model.build(theta0)
        build = time.perf_counter() - t0

        def run(model=model, **kw):
            return maglev.simulate(model, t_end=CHAIN_T_END, output_rate=100, **kw)

        wall, core, r = timed_maglev(lambda: run(dt=CHAIN_DT, method="rk4"), args.repeats)
        row = ChainRow(n, r.n_steps, core, wall, build)
        final = chain_model.joint_angles(r, n)[-1]
        _, dcore, rd = timed_maglev(
            lambda: run(dt=1e-3, method="dopri5", rtol=CHAIN_RTOL, atol=CHAIN_RTOL * 1e-2),
            args.repeats,
        )
        row.dopri_core, row.dopri_steps = dcore, rd.n_steps
        if n >= CHAIN_SCIPY_MIN:
            try:
                sol = rc.solve(
                    rc.Chain(n),
                    CHAIN_T_END,
                    "RK45",
                    rtol=CHAIN_RTOL,
                    atol=CHAIN_RTOL * 1e-2,
                    theta0=theta0,
                    deadline=time.perf_counter() + CHAIN_BUDGET,
                )
            except TimeoutError:
                row.note = f"SciPy skipped: > {CHAIN_BUDGET:g} s"
            else:
                row.scipy_wall, row.scipy_nfev = sol.wall, sol.nfev
                row.scipy_err = float(np.abs(final - sol.y[:n]).max())
                dfinal = chain_model.joint_angles(rd, n)[-1]
                row.dopri_err = float(np.abs(dfinal - sol.y[:n]).max())
        rows.append(row)
        print(
            f"  n={n:3d}: maglev rk4 {core * 1e3:8.2f} ms core, {wall * 1e3:8.2f} ms call;"
            + (
                f" scipy RK45 {row.scipy_wall:.2f} s, nfev {row.scipy_nfev}"
                if row.scipy_wall is not None
                else f" {row.note or 'no SciPy run'}"
            ),
            flush=True,
        )

    ref = next((r for r in rows if r.n == 10), None)
    print()
    print(
        f"maglev RK4 dt = {CHAIN_DT * 1e3:g} ms, {CHAIN_T_END:g} s; SciPy RK45 rtol"
        f" {CHAIN_RTOL:g} atol {CHAIN_RTOL * 1e-2:g} on tests/reference_chain.py;"
        f" maglev wall = median of >= {args.repeats} runs"
    )
    head = (
        f"{'n':>4s} {'build ms':>8s} {'steps':>6s} {'core ms':>9s} {'us/step':>9s}"
        f" {'us/step/body':>12s} {'c(n)/c(10)*10/n':>15s} {'scipy ms':>9s} {'nfev':>6s}"
        f" {'max dtheta rad':>14s} {'scipy/core':>10s} {'scipy/call':>10s}"
        f" {'dopri5 ms':>9s} {'dp steps':>8s} {'dp dtheta':>9s} {'scipy/dp':>8s}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        rel = "" if ref is None else f"{r.per_step / ref.per_step * 10 / r.n:.3f}"
        if r.scipy_wall is not None:
            sc = (
                f" {r.scipy_wall * 1e3:9.1f} {r.scipy_nfev:6d} {r.scipy_err:14.2e}"
                f" {r.scipy_wall / r.core:10.2f} {r.scipy_wall / r.wall:10.2f}"
            )
        else:
            sc = f" {'':>9s} {'':>6s} {'':>14s} {'':>10s} {'':>10s}"
        dp_err = "" if r.dopri_err is None else f"{r.dopri_err:.1e}"
        dp_ratio = "" if r.scipy_wall is None else f"{r.scipy_wall / r.dopri_core:.1f}"
        print(
            f"{r.n:4d} {r.build * 1e3:8.2f} {r.steps:6d} {r.core * 1e3:9.3f}"
            f" {r.per_step * 1e6:9.3f} {r.per_step / r.n * 1e6:12.4f} {rel:>15s}{sc}"
            f" {r.dopri_core * 1e3:9.3f} {r.dopri_steps:8d} {dp_err:>9s} {dp_ratio:>8s}"
            + (f"  ({r.note})" if r.note else "")
        )
    print(
        "core = maglev Result.wall_time of the RK4 run; call = public maglev.simulate"
        " (model built beforehand, 'build ms'); us/step = core / steps;"
        " c(n)/c(10)*10/n = per-body step cost relative to n = 10 (1 = linear scaling);"
        " max dtheta = max |theta_maglev - theta_scipy| over the joints at t = 1 s;"
        " dopri5 = maglev dopri5 at the SciPy tolerances (core time, its angle difference"
        " and SciPy wall / dopri5 core)"
    )


def main(argv: list[str] | None = None) -> int:
    ap = bl.parser(__doc__, "smaller scans and chains (< 1 min)")
    ap.add_argument("--part", choices=["1", "2", "all"], default="all", help="which part to run")
    args = ap.parse_args(argv)
    print(f"{bl.platform_line()}, {bl.threads_and_load()}")
    if args.part in ("1", "all"):
        part1(args)
    if args.part in ("2", "all"):
        part2(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
