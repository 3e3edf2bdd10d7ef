#!/usr/bin/env bash
# Every test of the project: formatting, lints and the API docs (warnings denied: a broken or
# ambiguous doc link fails), the Rust test suite, then each stage in
# scripts/test.d/ in name order (each stage installs what it needs and says what it skips).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo fmt --all -- --check
cargo clippy --all-targets -- -D warnings
# the library without its default features (no command-line program, no figures)
cargo clippy --no-default-features --lib -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps
# the optimised test build without link-time optimisation: fat LTO of every test binary costs
# more time than the tests take
cargo test --profile python-ci
for stage in scripts/test.d/*.sh; do
    [ -e "$stage" ] || continue
    echo "== ${stage#scripts/test.d/}"
    bash "$stage"
done
