"""A force table's provenance travels into results; a voltage coil at the table's edge."""

import maglev
import numpy as np
import pytest


def test_results_carry_the_tables_provenance():
    law = maglev.EmPmLaw()
    current = np.linspace(-10.0, 10.0, 21)
    gap = np.linspace(0.5e-3, 8e-3, 31)
    i, c = np.meshgrid(current, gap, indexing="ij")
    e = law.evaluate(i, c)
    table = maglev.ForceTable(
        current,
        gap,
        lift=e.lift,
        flux_linkage=e.flux_linkage,
        provenance="sampled from the analytic EM-PM law (test)",
    )
    r = maglev.scenarios.conveyor_liftoff(force_law="table", force_table=table)
    assert set(r.meta["force_tables"]) == set(r.magnet_names)
    assert all(p == table.provenance for p in r.meta["force_tables"].values())
    assert r.meta["design"]["force_table_provenance"] == table.provenance
    plain = maglev.scenarios.conveyor_liftoff()
    assert "force_tables" not in plain.meta


def test_a_voltage_coil_at_the_tables_current_edge_keeps_its_inductance():
    # 650 kg needs the full 10 A current limit, the packaged table's last current knot: the
    # lookup clamps (a table_range event), and the coil keeps the edge's incremental
    # inductance rather than dividing by a zero slope (which ended the run "unstable").
    with pytest.warns(maglev.warnings.TableRangeWarning):
        r = maglev.scenarios.conveyor_liftoff(
            force_law="table", coil="voltage", mass=650.0, dt=1e-4, output_rate=100.0
        )
    kinds = {e.kind for e in r.events}
    assert "unstable" not in kinds
    assert {e.element for e in r.events if e.kind == "table_range"} >= {
        f"{m}.current" for m in r.magnet_names
    }
    assert r.t[-1] == 10.0
    assert np.all(np.isfinite(r.current))
    assert r.current.max() <= 10.0 + 1e-3
