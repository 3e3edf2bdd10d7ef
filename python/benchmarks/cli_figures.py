"""The command-line program's speed: every `muav bench` figure and the timed commands of
docs/performance.md and docs/lyapunov.md, as ranges over rounds.

Each round runs `muav bench --json` (medians of many calls, one thread) and then each command
below once, timing its whole process (wall clock, and CPU time of the process and its threads):

- `sweep_s`: the 40 × 40 stability map, `muav sweep --no-plots --no-report` (both cores);
- `lorenz_augmented_ms`: the Lorenz spectrum by the augmented scheme, DOP853 at 1e-7;
- `lyapunov_sine_ms`: the 23 exponents of `lyapunov-sine` over 20 s, Magnus scheme;
- `lyapunov_{hold,sine}_augmented_{1e3,1e6}_ms`: the same spectra by the augmented scheme
  with the tangent vectors at 1e-3 and 1e-6 (docs/performance.md, "The Magnus scheme on the
  vehicle");
- `sweep_6x6_{augmented,magnus}_s`: a 6 × 6 map by the augmented and the Magnus scheme;
- `sweep_through_lost_control_s`: the 40 × 40 map integrated on after a loss of control.

Needs a release build (`cargo build --release`). Writes
python/benchmarks/results/cli_figures.json (--out): the machine, its load average before and
after, and each figure's range over the rounds with the rounds' values.

    python3 python/benchmarks/cli_figures.py [--muav target/release/muav] [--rounds 5]
"""

import argparse
import json
import os
import pathlib
import resource
import shutil
import subprocess
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]

COMMANDS = {
    "sweep_s": (["sweep", "--no-plots", "--no-report"], 1.0),
    "lorenz_augmented_ms": (
        ["lyapunov", "--system", "lorenz", "--transient", "10", "--t-end", "1010", "--scheme",
         "augmented", "--rtol", "1e-7", "--atol", "1e-7",
         "--no-plots", "--no-report"],
        1e3,
    ),
    "lyapunov_sine_ms": (
        ["lyapunov", "--scenario", "lyapunov-sine", "--no-plots", "--no-report"],
        1e3,
    ),
    **{
        f"lyapunov_{s}_augmented_{tol.replace('-', '')}_ms": (
            ["lyapunov", "--scenario", f"lyapunov-{s}", "--scheme", "augmented",
             "--tangent-rtol", tol, "--no-plots", "--no-report"],
            1e3,
        )
        for s in ("hold", "sine")
        for tol in ("1e-3", "1e-6")
    },
    **{
        f"sweep_6x6_{scheme}_s": (
            ["sweep", "--x", "amplitude:0:3:6", "--y", "angular_frequency:0.5:30:6",
             "--scheme", scheme, "--no-plots", "--no-report"],
            1.0,
        )
        for scheme in ("augmented", "magnus")
    },
    "sweep_through_lost_control_s": (
        ["sweep", "--through-lost-control", "--no-plots", "--no-report"],
        1.0,
    ),
}


def machine():
    """The CPU's name and the number of cores."""
    lines = pathlib.Path("/proc/cpuinfo").read_text().splitlines()
    cpu = next((l.split(":", 1)[1].strip() for l in lines if l.startswith("model name")), "")
    return {"cpu": cpu, "cores": os.cpu_count()}


def bench(muav):
    """`muav bench --json`: its medians."""
    out = subprocess.run([muav, "bench", "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def timed(muav, args, work):
    """Wall-clock and CPU seconds of one run of `muav ARGS --out WORK/run`."""
    out = work / "run"
    shutil.rmtree(out, ignore_errors=True)
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([muav, *args, "--out", str(out)], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime - c0.ru_utime) + (c1.ru_stime - c0.ru_stime)
    return wall, cpu


def one_round(muav, work):
    """Every figure once: a dict of this round's values."""
    f = dict(bench(muav))
    for name, (args, scale) in COMMANDS.items():
        wall, cpu = timed(muav, args, work)
        f[name] = wall * scale
        f[name.rsplit("_", 1)[0] + "_cpu_" + name.rsplit("_", 1)[1]] = cpu * scale
    return f


def significant(x):
    """x to three significant digits."""
    return float(f"{x:.3g}")


def write_rounds(rounds, path, load_before):
    """Each figure's range over the rounds, with the rounds' values, the machine and its load
    average before and after, as JSON at `path`; prints the ranges."""
    figures = {
        n: {
            "min": significant(min(r[n] for r in rounds)),
            "max": significant(max(r[n] for r in rounds)),
            "runs": [r[n] for r in rounds],
        }
        for n in rounds[0]
    }
    out = {
        "rounds": len(rounds),
        "machine": machine() | {"load_average_before": load_before,
                                "load_average_after": os.getloadavg()[0]},
        "figures": figures,
    }
    pathlib.Path(path).write_text(json.dumps(out, indent=1) + "\n")
    print(f"\n{'figure':<36} {'min':>10} {'max':>10}")
    for n, r in figures.items():
        print(f"{n:<36} {r['min']:>10} {r['max']:>10}")
    print(f"wrote {path}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--muav", default=str(ROOT / "target" / "release" / "muav"))
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--out", default=str(ROOT / "python" / "benchmarks" / "results" /
                                        "cli_figures.json"))
    a = p.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix="muav-figures-"))
    load_before = os.getloadavg()[0]
    rounds = []
    for k in range(a.rounds):
        rounds.append(one_round(a.muav, work))
        print(f"round {k + 1}/{a.rounds}:",
              json.dumps({n: significant(x) for n, x in rounds[-1].items()}), flush=True)
    write_rounds(rounds, a.out, load_before)
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
