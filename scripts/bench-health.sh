#!/usr/bin/env bash
# The health FMU's cost per simulated second against the EMA's (issue 11: at most 20 %):
# runs fmu-health's example bench_health on the maps of dist/ema_health.fmu.
# Usage: bash scripts/bench-health.sh [seconds [health.update_period]]   (needs dist/ema_health.fmu: fmu-pack first)
set -euo pipefail
cd "$(dirname "$0")/.."
fmu=dist/ema_health.fmu
[ -s "$fmu" ] || { echo "bench-health.sh: $fmu is missing: cargo run --release -p fmu-pack -- --out dist" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
unzip -q "$fmu" 'resources/*' -d "$tmp"
cargo run --release -q -p fmu-health --example bench_health -- "$tmp/resources" "${1:-2}" "${2:-0.5}"
