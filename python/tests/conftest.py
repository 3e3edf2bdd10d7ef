"""Shared fixtures: the command-line program the Python results are compared with."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cli() -> str:
    explicit = os.environ.get("MUAV_BIN")
    if explicit:
        return explicit
    for profile in ("release", "python-ci", "debug"):
        p = ROOT / "target" / profile / "muav"
        if p.exists():
            return str(p)
    found = shutil.which("muav")
    if found:
        return found
    pytest.skip("the muav command-line program is not built (cargo build --release)")


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI: ``cli(*args)`` -> CompletedProcess (text, not checked)."""
    exe = _cli()

    def run(*args, cwd=None):
        return subprocess.run(
            [exe, *map(str, args)], capture_output=True, text=True, cwd=cwd
        )

    return run


@pytest.fixture(scope="session")
def root():
    return ROOT
