#!/usr/bin/env python3
"""Compare the results of two muav programs, value by value, over the built-in scenarios.

    python3 scripts/compare-builds.py OLD_MUAV NEW_MUAV [SCENARIO ...]

Each scenario is simulated by both programs (no plots, no report). Every time-series column
present in both outputs must be bitwise identical (columns renamed with the per-rotor
naming, such as w1 -> w_1, are mapped), and so must every summary.json value present in
both, apart from the wall time. Lyapunov spectra of the paper's two hover scenarios (closed
loop, 20 s) and of the open-loop plant (5 s) must be identical files. Prints one line per
comparison and exits 1 when anything differs; values that differ by design can be named
with --expect KEY (repeatable) and are then reported without failing.
"""
import argparse
import csv
import json
import pathlib
import subprocess
import sys
import tempfile

RENAMED = {f"w{i}": f"w_{i}" for i in range(1, 13)}
SPECTRA = [
    ("lyapunov-hold", ["--t-end", "20"]),
    ("lyapunov-sine", ["--t-end", "20"]),
    ("lyapunov-hold", ["--plant", "--t-end", "5"]),
]


def run(muav, args, out):
    """Runs `muav ARGS --out OUT` and fails loudly when the program does."""
    cmd = [muav, *args, "--no-plots", "--no-report", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr.strip()}")


def columns(path):
    """The CSV file's columns as lists of the written strings (exact, no parsing)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [row[i] for row in rows[1:]] for i, name in enumerate(rows[0])}


def flat(value, prefix=""):
    """A JSON value as dotted keys."""
    if isinstance(value, dict):
        return {k: v for key, item in value.items() for k, v in flat(item, f"{prefix}{key}.").items()}
    if isinstance(value, list):
        return {k: v for i, item in enumerate(value) for k, v in flat(item, f"{prefix}{i}.").items()}
    return {prefix[:-1]: value}


def scenario_differences(old, new):
    """(compared values, differing names) of one scenario's two output folders."""
    compared, differ = 0, []
    for csv_file in sorted(p.name for p in old.glob("timeseries*.csv")):
        a, b = columns(old / csv_file), columns(new / csv_file)
        for name, values in a.items():
            other = RENAMED.get(name, name) if RENAMED.get(name, name) in b else name
            if other not in b:
                continue
            compared += 1
            if b[other] != values:
                differ.append(f"{csv_file}:{name}")
    a = flat(json.loads((old / "summary.json").read_text()))
    b = flat(json.loads((new / "summary.json").read_text()))
    for key in a.keys() & b.keys() - {"wall_time_s"}:
        compared += 1
        if a[key] != b[key]:
            differ.append(f"summary.json:{key}")
    return compared, differ


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("scenarios", nargs="*")
    ap.add_argument("--expect", action="append", default=[], help="a value that differs by design")
    a = ap.parse_args()
    names = a.scenarios or subprocess.run(
        [a.old, "scenarios"], capture_output=True, text=True, check=True
    ).stdout.split("\n")
    names = [line.split()[0] for line in names if line.strip()]
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for name in names:
            run(a.old, ["simulate", "--scenario", name], tmp / "old" / name)
            run(a.new, ["simulate", "--scenario", name], tmp / "new" / name)
            compared, differ = scenario_differences(tmp / "old" / name, tmp / "new" / name)
            unexpected = [d for d in differ if d.split(":", 1)[1] not in a.expect]
            failed |= bool(unexpected)
            print(f"{name}: {compared} values compared, differ: {', '.join(differ) or 'none'}")
        for i, (name, flags) in enumerate(SPECTRA):
            for side, muav in (("old", a.old), ("new", a.new)):
                run(muav, ["lyapunov", "--scenario", name, *flags], tmp / f"ly-{side}-{i}")
            same = (tmp / f"ly-old-{i}/spectrum.json").read_bytes() == (
                tmp / f"ly-new-{i}/spectrum.json"
            ).read_bytes()
            failed |= not same
            print(f"lyapunov {name} {' '.join(flags)}: spectrum.json {'identical' if same else 'DIFFERS'}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
