"""Regenerates the saved models the cargo benchmarks run (benches/data/*.json) from the
Python scenarios; run it after changing a scenario's defaults."""

import json
from pathlib import Path

from maglev.guideway import curve
from maglev.scenarios import ConveyorDesign, TrackRun, liftoff_model, rail_profiles
from maglev.scenarios.running import START_X, running_model

DATA = Path(__file__).resolve().parent / "data"

MODELS = {
    "conveyor_liftoff.json": ConveyorDesign(),
    "conveyor_secondary.json": ConveyorDesign(secondary_stiffness=25.0e3),
    # The magnet-model variants of benches/magnet_models.rs.
    "conveyor_table_voltage.json": ConveyorDesign(force_law="table", coil="voltage"),
    "conveyor_table_current.json": ConveyorDesign(force_law="table"),
    "conveyor_empm_voltage.json": ConveyorDesign(coil="voltage"),
    "conveyor_table_voltage_sampled.json": ConveyorDesign(
        force_law="table", coil="voltage", sample_period=2e-4, sample_delay=True
    ),
}


#: The curved guideway of the curved benchmark: 4 m tangent, 6 m transition to R = 30 m
#: with the balancing cant at 3 m/s, 10 m arc, 6 m transition, 6 m tangent (32 m).
CURVE = curve(30.0, 6.0, 10.0, speed=3.0, lead_in=4.0, lead_out=6.0)


def running_case(flat: bool = False, curved: bool = False) -> dict:
    """The 3 m/s run over 30 m with secondary suspension (25 kN/m, irregularity seed 0):
    ``{"spec": …, "y0": […], "t_end": …}`` (``flat``: the same without rail profiles;
    ``curved``: riding a track frame over :data:`CURVE`)."""
    design = ConveyorDesign(secondary_stiffness=25.0e3)
    profiles = None if flat else rail_profiles(32.0, seed=0)
    track = TrackRun(CURVE, START_X, 3.0) if curved else None
    _, builder, y0, _ = running_model(design, profiles, 3.0, track)
    return {"spec": builder.spec(), "y0": y0.tolist(), "t_end": 30.0 / 3.0}


def vehicle_case(magnet_model: str, **overrides) -> dict:
    """The EMS car's whole curve run of ``maglev.scenarios.vehicle_curve`` (seed 000's
    guideway at 80 km/h, roughness seed 0, interactive spans): ``{"spec", "y0", "t_end"}``."""
    from maglev.scenarios.vehicle import vehicle_curve_setup

    setup = vehicle_curve_setup(magnet_model, overrides=overrides or None)
    spec = json.loads(setup.model.spec)
    return {"spec": spec, "y0": setup.y0.tolist(), "t_end": setup.t_end}


def specs() -> dict[str, dict]:
    """Every saved model, by file name."""
    out = {name: liftoff_model(design)[2].spec() for name, design in MODELS.items()}
    out["conveyor_running.json"] = running_case()
    out["conveyor_running_flat.json"] = running_case(flat=True)
    out["conveyor_running_curve.json"] = running_case(curved=True)
    out["vehicle_curve_table.json"] = vehicle_case("table")
    out["vehicle_curve_linear.json"] = vehicle_case("linear")
    out["vehicle_curve_table_5_bogies.json"] = vehicle_case("table", **{"car.n_bogies": 5})
    return out


if __name__ == "__main__":
    for name, spec in specs().items():
        (DATA / name).write_text(
            json.dumps(spec, indent=None if "running" in name or "vehicle" in name else 1) + "\n"
        )
        print(f"wrote {DATA / name}")
