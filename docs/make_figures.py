"""Regenerates the figures in docs/ from the scenarios (run: python docs/make_figures.py;
``python docs/make_figures.py magnets`` makes only the magnet figures)."""

import sys
from pathlib import Path

import maglev

DOCS = Path(__file__).resolve().parent


def magnet_figures(docs: Path = DOCS) -> None:
    """Seed 000 Figs 5–6 from the shipped EMS table, and the magnet-model study."""
    from maglev import magnetics, plot
    from maglev.tables import ForceTable

    table = ForceTable.packaged("ems_u_magnet")
    plot.plot_force_surface(table, docs / "force_surface.png")
    plot.plot_force_vs_current(
        table, path=docs / "force_vs_current.png", magnet=magnetics.ems_u_magnet()
    )
    study = maglev.scenarios.magnet_model_study()
    study.plot(docs / "magnet_models.png")
    print(study.summary())


if __name__ == "__main__":
    if sys.argv[1:] == ["magnets"]:
        magnet_figures()
        sys.exit(0)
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
    magnet_figures()
    print(f"wrote the figures in {DOCS}")
