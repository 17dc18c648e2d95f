"""A force table's provenance travels with the model into every result."""

import maglev
import numpy as np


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
