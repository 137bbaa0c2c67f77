#!/usr/bin/env bash
# The health FMU's cost per simulated second against the EMA's (issue 11: at most 20 %):
# runs fmu-health's example bench_health on the maps of dist/ema_health.fmu, against the EMA's
# physics called directly and (when dist/ema.fmu is there) the EMA FMU through FMI.
# Usage: bash scripts/bench-health.sh [seconds [health.update_period]]   (needs dist/ema_health.fmu: fmu-pack first)
set -euo pipefail
cd "$(dirname "$0")/.."
fmu=dist/ema_health.fmu
[ -s "$fmu" ] || { echo "bench-health.sh: $fmu is missing: cargo run --release -p fmu-pack -- --out dist" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
unzip -q "$fmu" 'resources/*' -d "$tmp"
ema_dir=
if [ -s dist/ema.fmu ]; then
    unzip -q dist/ema.fmu -d "$tmp/ema"
    ema_dir="$tmp/ema"
fi
EMA_FMU_DIR="$ema_dir" cargo run --release -q -p fmu-health --example bench_health -- "$tmp/resources" "${1:-2}" "${2:-0.5}"
