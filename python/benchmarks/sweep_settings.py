"""The settings of a stability map's cells against a tight reference map: how often λ1 changes
sign and how far it moves, per setting, as docs/performance.md quotes them.

Runs the default 40 × 40 map of `muav sweep` (`lyapunov-sine`) once as the reference, the
augmented scheme with the state at 1e-7 and the tangent vectors at 1e-5, then once per setting
below, and compares each map's λ1 with the reference's, cell by cell:

- `sign_changes`: the cells where λ1 has the other sign, and `sign_change_max_abs`, the largest
  |λ1| of either map among them;
- over the cells whose reference λ1 is below −0.05 (stable, away from the boundary): the
  median |Δλ1| (`stable_median`), how many move by more than 1e-3 (`stable_over_1e3`) and the
  largest move (`stable_max`).

Cells without an exponent in either map are left out (`compared` counts the rest). Every map
ends a cell where the vehicle loses control (the sweep's default). Writes
python/benchmarks/results/sweep_settings.json (--out). The maps are deterministic, so any
build gives the same file; a release build takes a few minutes in all.

    python3 python/benchmarks/sweep_settings.py [--muav target/release/muav]
"""

import argparse
import csv
import json
import math
import pathlib
import shutil
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]

REFERENCE = ["--scheme", "augmented", "--rtol", "1e-7", "--tangent-rtol", "1e-5"]

SETTINGS = {
    "augmented_state_1e-5": ["--scheme", "augmented", "--rtol", "1e-5", "--tangent-rtol", "1e-5"],
    "jacobian_free_state_1e-5": ["--rtol", "1e-5", "--tangent-rtol", "1e-3"],
    "jacobian_free_state_2e-5": ["--rtol", "2e-5", "--tangent-rtol", "1e-3"],
    "jacobian_free_state_2e-5_tangent_2e-3": ["--rtol", "2e-5", "--tangent-rtol", "2e-3"],
    "jacobian_free_state_3e-5": ["--rtol", "3e-5", "--tangent-rtol", "1e-3"],
    "jacobian_free_state_5e-5": ["--rtol", "5e-5", "--tangent-rtol", "1e-3"],
    "jacobian_free_state_1e-4": ["--rtol", "1e-4", "--tangent-rtol", "1e-3"],
    "jacobian_free_state_2e-4": ["--rtol", "2e-4", "--tangent-rtol", "1e-3"],
}


def sweep(muav, args, out):
    """λ1 of every cell of the default map with the settings `args`: {(i, j): λ1 or None}."""
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([muav, "sweep", *args, "--no-plots", "--no-report", "--out", str(out)],
                   check=True, capture_output=True)
    with open(out / "sweep.csv", newline="") as f:
        return {(r["i"], r["j"]): float(r["lambda1"]) if r["lambda1"] else None
                for r in csv.DictReader(f)}


def median(v):
    """The median of the non-empty list v."""
    s = sorted(v)
    return 0.5 * (s[(len(s) - 1) // 2] + s[len(s) // 2])


def compare(cells, reference):
    """Sign changes and moves of λ1 of the map `cells` against `reference`."""
    pairs = [(reference[c], cells[c]) for c in reference
             if reference[c] is not None and cells.get(c) is not None
             and math.isfinite(reference[c]) and math.isfinite(cells[c])]
    flips = [(r, x) for r, x in pairs if (r > 0) != (x > 0)]
    moves = [abs(x - r) for r, x in pairs if r < -0.05]
    return {
        "compared": len(pairs),
        "sign_changes": len(flips),
        "sign_change_max_abs": max((max(abs(r), abs(x)) for r, x in flips), default=0.0),
        "stable_cells": len(moves),
        "stable_median": median(moves),
        "stable_over_1e3": sum(m > 1e-3 for m in moves),
        "stable_max": max(moves),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--muav", default=str(ROOT / "target" / "release" / "muav"))
    p.add_argument("--out", default=str(ROOT / "python" / "benchmarks" / "results" /
                                        "sweep_settings.json"))
    a = p.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix="muav-sweep-settings-"))
    reference = sweep(a.muav, REFERENCE, work / "reference")
    out = {"reference": {"args": REFERENCE,
                         "cells": len(reference),
                         "with_exponent": sum(v is not None for v in reference.values())},
           "settings": {}}
    for name, args in SETTINGS.items():
        out["settings"][name] = {"args": args} | compare(sweep(a.muav, args, work / name),
                                                          reference)
        print(name, json.dumps(out["settings"][name]), flush=True)
    pathlib.Path(a.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {a.out}")
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
