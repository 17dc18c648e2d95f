"""Regenerates the figures in docs/ from the scenarios (run: python docs/make_figures.py;
``python docs/make_figures.py magnets`` makes only the magnet figures,
``python docs/make_figures.py vehicle`` only the EMS car's).

Each figure is made by the same call as the README's tour shows, with the same parameters,
so that the figure and the text agree: ``liftoff.png`` is
``conveyor_liftoff(mass=280.0).plot(...)``, ``curve_passage.png`` the 30 m curve at 3 m/s on
smooth rails, rigid and with 25 kN/m guide springs.
"""

import sys
from pathlib import Path

import maglev
import numpy as np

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


def vehicle_figures(docs: Path = DOCS) -> None:
    """Seed 000 Figs 8–11 of the EMS car: the default linear-against-table comparison
    (``vehicle_linear_vs_nonlinear()``, as docs/vehicle.md shows it)."""
    study = maglev.scenarios.vehicle_linear_vs_nonlinear()
    study.plot(docs / "vehicle_gaps.png", lateral_path=docs / "vehicle_lateral.png")
    print(study.summary())


if __name__ == "__main__":
    if sys.argv[1:] == ["magnets"]:
        magnet_figures()
        sys.exit(0)
    if sys.argv[1:] == ["vehicle"]:
        vehicle_figures()
        sys.exit(0)
    maglev.scenarios.conveyor_liftoff(mass=280.0).plot(DOCS / "liftoff.png")
    sweep = maglev.scenarios.secondary_stiffness_sweep()  # as the tour (the locus is dt-free)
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
    for label, r in runs.items():
        deviation = (r.gap - r.meta["design"]["gap_nominal"]) * 1e3
        status = getattr(r, "status", None)
        print(
            f"curve, {label}: gap − nominal {np.nanmin(deviation):+.2f} … "
            f"{np.nanmax(deviation):+.2f} mm, "
            f"ended at {r.t[-1]:.3f} s of {r.meta['t_end']:.3f} s"
            + ("" if status is None else f" ({status.kind})")
        )
    magnet_figures()
    vehicle_figures()
    print(f"wrote the figures in {DOCS}")
