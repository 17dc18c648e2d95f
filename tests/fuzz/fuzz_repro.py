"""Re-run fuzz findings: one example of a fuzz test, or every finding of a long-profile log.

Usage (from the repository root)::

    .venv/bin/python tests/fuzz/fuzz_repro.py TEST "EXAMPLE"          # forked, its outcome
    .venv/bin/python tests/fuzz/fuzz_repro.py TEST "EXAMPLE" --inline # in-process, traceback
    .venv/bin/python tests/fuzz/fuzz_repro.py --log FINDINGS.jsonl    # every logged finding

``TEST`` is a fuzz test's name (e.g. ``test_curve_keywords``), ``EXAMPLE`` the example's
repr as the failure message or the log shows it (``nan``, ``inf``, ``np.float64(…)`` and
``array([…])`` are understood). A log is written by the long profile with
``MAGLEV_FUZZ_LOG=FILE``; ``--log`` prints, per finding, its logged outcome and what the
current tree does with it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402
from fuzz_harness import run_isolated  # noqa: E402

NAMESPACE = {
    "nan": math.nan,
    "inf": math.inf,
    "np": np,
    "array": np.array,
    "float64": np.float64,
    "int64": np.int64,
}


def registry() -> dict:
    """Test name → (callable, names function), from every fuzz test module's ``REPRO``."""
    out = {}
    for module in (
        "test_fuzz_builder",
        "test_fuzz_guideway",
        "test_fuzz_scenarios",
        "test_fuzz_simulate",
        "test_fuzz_vehicle",
    ):
        out.update(__import__(module).REPRO)
    return out


def parse(text: str):
    """The example from its repr."""
    return eval(text, dict(NAMESPACE))  # noqa: S307 - a repr this suite printed


def run(test: str, example, *, inline: bool = False, timeout: float | None = None):
    fn, names = registry()[test]
    if inline:
        try:
            value = fn(example)
        except BaseException:  # noqa: BLE001 - show whatever it was
            traceback.print_exc()
            return None
        print(repr(value)[:2000])
        return None
    return run_isolated(fn, example, names(example), timeout=timeout)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("test", nargs="?")
    parser.add_argument("example", nargs="?")
    parser.add_argument("--inline", action="store_true", help="run in this process")
    parser.add_argument("--log", help="re-run every finding of this JSONL log")
    parser.add_argument("--timeout", type=float, default=None, help="seconds per example")
    args = parser.parse_args(argv)
    if args.log:
        failed = 0
        with open(args.log) as f:
            records = [json.loads(line) for line in f if line.strip()]
        for k, r in enumerate(x for x in records if "signature" in x):
            try:
                example = parse(r["example"])
            except Exception as exc:  # noqa: BLE001
                print(f"[{k}] {r['test']}: example not parsable ({exc})")
                continue
            outcome = run(r["test"], example, timeout=args.timeout)
            failed += outcome.failed
            state = "STILL" if outcome.failed else "fixed"
            print(f"[{k}] {state} {r['test']}: was {r['kind']}: {r['detail'][:150]}")
            print(f"     now {outcome.kind}: {outcome.detail[:200]}")
            print(f"     example: {r['example'][:400]}")
        return 1 if failed else 0
    if not (args.test and args.example):
        parser.error("give TEST and EXAMPLE, or --log")
    outcome = run(args.test, parse(args.example), inline=args.inline, timeout=args.timeout)
    if outcome is not None:
        print(outcome.describe())
        return 1 if outcome.failed else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
