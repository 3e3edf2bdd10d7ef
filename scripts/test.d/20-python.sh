#!/usr/bin/env bash
# The Python package: builds it (maturin, the quicker `python-ci` profile) into a virtual
# environment under target/, with numpy, gymnasium, pytest, pandas and mypy from PyPI, checks
# the type stubs against the built module (stubtest), and runs its pytest suite, which
# compares the package's results with the command-line program's.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
venv=$root/target/python-venv

if ! command -v python3 >/dev/null 2>&1; then
    echo "SKIP python: no python3 on this machine"
    exit 0
fi
if [ ! -x "$venv/bin/python" ]; then
    if ! python3 -m venv "$venv" 2>/dev/null; then
        rm -rf "$venv"
        apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null 2>&1 || true
        if ! python3 -m venv "$venv"; then
            echo "SKIP python: cannot create a virtual environment (python3-venv missing)"
            exit 0
        fi
    fi
fi
if ! "$venv/bin/pip" install -q --disable-pip-version-check maturin numpy gymnasium pytest pandas mypy==2.5.0; then
    echo "SKIP python: cannot install maturin, numpy, gymnasium, pytest, pandas, mypy from PyPI"
    exit 0
fi

# the bindings' lints (the root's clippy covers the library and the CLI only); pyo3's build
# script finds the virtual environment's interpreter on PATH
PATH=$venv/bin:$PATH cargo clippy -p muav-python --all-targets -- -D warnings
# the command-line program the results are compared with (already built by the test suite)
cargo build --profile python-ci --bin muav
# one build of the extension, installed into the virtual environment
(
    cd python
    VIRTUAL_ENV=$venv PATH=$venv/bin:$PATH maturin develop --profile python-ci
)
# the stubs (python/muav/_muav.pyi) name every class, function and parameter the module has
"$venv/bin/python" -m mypy.stubtest --ignore-disjoint-bases muav._muav
MUAV_BIN=$root/target/python-ci/muav "$venv/bin/python" -m pytest python/tests -q -p no:cacheprovider
