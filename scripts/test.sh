#!/usr/bin/env bash
# Every test, Rust and Python: set-up, package the FMUs, cargo test, pytest.
# Exits non-zero if any step or any test fails.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# Each step's wall time is printed when the next begins, and the total at the end.
step_name=""
step_start=$SECONDS
step_done() { [ -z "$step_name" ] || echo "test.sh: ${step_name%%:*} took $((SECONDS - step_start)) s"; }
step() { step_done; step_name="$*"; step_start=$SECONDS; echo; echo "==> $*"; }

step "set-up (scripts/setup.sh)"
bash scripts/setup.sh

step "package the FMUs (EMA, monitor, health with its maps): cargo run --release -p fmu-pack -- --out dist"
cargo run --release -p fmu-pack -- --out dist
for f in dist/ema.fmu dist/ema_monitor.fmu dist/ema_health.fmu; do
    [ -s "$f" ] || { echo "test.sh: ERROR: the packager did not produce $f" >&2; exit 1; }
done

# Time limits well inside CI's 90 minutes, so that a hang fails instead of eating the budget
# (the first release build takes a few minutes on 2 cores; pytest takes seconds).
rc=0
step "Rust tests: cargo test --workspace --release --no-fail-fast"
timeout 45m cargo test --workspace --release --no-fail-fast || rc=$?

# Lint gates, warnings as errors (release profile, so they reuse the test build).
step "format: cargo fmt --all -- --check"
cargo fmt --all -- --check || rc=$?
step "lint: cargo clippy --workspace --all-targets --release -- -D warnings"
timeout 20m cargo clippy --workspace --all-targets --release -- -D warnings || rc=$?
step "docs: cargo doc --workspace --no-deps --release with RUSTDOCFLAGS=-D warnings"
RUSTDOCFLAGS="-D warnings" timeout 20m cargo doc --workspace --no-deps --release || rc=$?

step "Python tests: .venv/bin/python -m pytest tests -q"
timeout 20m .venv/bin/python -m pytest tests -q || rc=$?

step_done
echo "test.sh: total $((SECONDS / 60)) min $((SECONDS % 60)) s"
if [ "$rc" -ne 0 ]; then
    echo "test.sh: FAILED (exit $rc)" >&2
fi
exit "$rc"
