"""The command-line program's memory, as docs/reliability.md quotes it: the largest resident
set of each command below, as ranges over rounds.

- `endless_run_mb`: `muav simulate --t-end 1e9 --no-plots --no-report --max-output none`,
  stopped after --seconds (8 by default): a run's memory does not grow with its length;
- `coupling_mb`: `muav simulate --scenario coupling --no-report` (two runs, with figures).

Each command runs in a temporary directory, which is deleted after it. Writes
python/benchmarks/results/memory.json (--out): the program measured, the rounds and each
figure's range over them with the rounds' values.

    python3 python/benchmarks/memory.py [--muav target/release/muav] [--rounds 3]
"""

import argparse
import json
import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]


def peak_resident_mb(args, seconds=None):
    """The largest resident set (MB) of one run of `args`, stopped after `seconds` if given."""
    work = pathlib.Path(tempfile.mkdtemp(prefix="muav-memory-"))
    p = subprocess.Popen(args, cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if seconds is not None:
        time.sleep(seconds)
        p.send_signal(signal.SIGTERM)
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = status
    shutil.rmtree(work)
    if seconds is None and status != 0:
        raise RuntimeError(f"{args} failed with status {status}")
    return usage.ru_maxrss / 1024.0


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--muav", default=str(ROOT / "target" / "release" / "muav"))
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--seconds", type=float, default=8.0)
    p.add_argument("--out", default=str(ROOT / "python" / "benchmarks" / "results" /
                                        "memory.json"))
    a = p.parse_args()
    muav = str(pathlib.Path(a.muav).resolve())
    endless = [muav, "simulate", "--t-end", "1e9", "--no-plots", "--no-report",
               "--max-output", "none"]
    coupling = [muav, "simulate", "--scenario", "coupling", "--no-report"]
    rounds = []
    for k in range(a.rounds):
        rounds.append({"endless_run_mb": peak_resident_mb(endless, a.seconds),
                       "coupling_mb": peak_resident_mb(coupling)})
        print(f"round {k + 1}/{a.rounds}:", json.dumps(rounds[-1]), flush=True)
    figures = {n: {"min": round(min(r[n] for r in rounds), 2),
                   "max": round(max(r[n] for r in rounds), 2),
                   "runs": [r[n] for r in rounds]} for n in rounds[0]}
    out = {"muav": os.path.relpath(muav, ROOT), "rounds": a.rounds,
           "endless_run_seconds": a.seconds, "figures": figures}
    pathlib.Path(a.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
