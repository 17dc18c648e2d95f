"""Regenerates the figures in docs/ from the scenarios (run: python docs/make_figures.py)."""

from pathlib import Path

import maglev

DOCS = Path(__file__).resolve().parent

if __name__ == "__main__":
    maglev.scenarios.conveyor_liftoff().plot(DOCS / "liftoff.png")
    sweep = maglev.scenarios.secondary_stiffness_sweep(dt=1e-4)
    sweep.plot_locus(DOCS / "eigenvalue_locus.png")
    study = maglev.scenarios.running_stiffness_study()
    study.plot(DOCS / "running_fig15.png")
    print(study.table.to_string())
    print(sweep.table.drop(columns=["critical_mode"]).to_string())
    curve = maglev.guideway.curve(30.0, 6.0, 10.0, speed=3.0, lead_in=4.0, lead_out=6.0)
    runs = {
        label: maglev.scenarios.conveyor_running(
            alignment=curve, secondary_stiffness=k, irregular=False
        )
        for label, k in (("rigid", None), ("secondary 25 kN/m", 25e3))
    }
    maglev.plot.plot_curve_passage(curve, runs, DOCS / "curve_passage.png")
    print(f"wrote the figures in {DOCS}")
