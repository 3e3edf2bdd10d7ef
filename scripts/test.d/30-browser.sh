#!/usr/bin/env bash
# Browser tests of the HTML reports: writes the three kinds of report.html with the optimised test
# binary and opens each in headless Chromium (Debian's package, through playwright-core),
# with the network cut off. Installs Chromium (apt) and playwright-core (npm, into
# target/browser-tests/) when missing; skips with a message when it cannot.
set -euo pipefail
cd "$(dirname "$0")/../.."
work=target/browser-tests
mkdir -p "$work"

skip() {
    echo "browser tests skipped: $1"
    echo "0 passed, 0 failed, 1 skipped"
    exit 0
}

if ! command -v chromium >/dev/null; then
    echo "installing chromium (apt)"
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; } ||
        skip "chromium is not installed and apt-get could not install it"
fi
command -v node >/dev/null || skip "node is not installed"
if [ ! -d "$work/node_modules/playwright-core" ]; then
    echo "installing playwright-core (npm)"
    (cd "$work" && { [ -f package.json ] || npm init -y >/dev/null; } &&
        npm install --no-audit --no-fund --silent playwright-core@1.66.0) ||
        skip "npm could not install playwright-core"
fi

cargo build --profile python-ci --quiet
muav=target/python-ci/muav
rm -rf "$work/out"
"$muav" simulate --out "$work/out/simulate" --no-plots >/dev/null
"$muav" lyapunov --out "$work/out/lyapunov" --no-plots >/dev/null
"$muav" sweep --x amplitude:0:3:8 --y angular_frequency:0.5:30:8 --t-end 5 \
    --out "$work/out/sweep" --no-plots >/dev/null

REPORTS="$PWD/$work/out" SHOTS="$PWD/$work" NODE_PATH="$PWD/$work/node_modules" \
    node --test --test-concurrency=1 scripts/browser/reports.test.mjs
