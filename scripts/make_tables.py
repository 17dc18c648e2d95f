"""Regenerate the force tables shipped in python/maglev/data/ from maglev.magnetics.

Run from the repository root: ``.venv/bin/python scripts/make_tables.py``. The output is
deterministic (same magnets, same grids, fixed archive times): rerunning it without a model
change rewrites identical files. Prints each table's shape and a few anchor values.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from maglev import magnetics

DATA = Path(__file__).resolve().parents[1] / "python" / "maglev" / "data"


def main() -> None:
    DATA.mkdir(parents=True, exist_ok=True)
    for name in ("ems_u_magnet", "empm_conveyor"):
        table = magnetics.shipped_table(name)
        path = DATA / f"{name}.npz"
        magnetics.save_table(path, table)
        lift = table["lift"]
        print(f"{path.relative_to(DATA.parents[2])}: lift {lift.shape}, max {np.max(lift):.1f} N")
    ems = magnetics.load_table("ems_u_magnet")
    i = int(np.argmin(np.abs(ems["current"] - 55.0)))
    c = int(np.argmin(np.abs(ems["gap"] - 10e-3)))
    print(f"ems_u_magnet: F(55 A, 10 mm, y = 0) = {ems['lift'][i, c, 0] / 1e3:.2f} kN")


if __name__ == "__main__":
    main()
