#!/usr/bin/env bash
# The million-sequence conformance fuzz run (the test command runs 20 000 per FMU):
# random fmi2 call sequences against both FMU libraries, each batch in a child process.
# Usage: bash scripts/fuzz.sh [sequences per FMU, default 1000000] [first seed, default 1]
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-1000000}"
seed="${2:-1}"
cargo build --release -p fmu-ema -p fmu-monitor -p fmi2-fuzz
target="${CARGO_TARGET_DIR:-target}"
status=0
for id in ema ema_monitor; do
    guid=$(grep -o 'guid="[^"]*"' "modelDescription/generated/$id.xml" | head -1 | cut -d'"' -f2)
    "$target/release/fmi2-fuzz" run --lib "$target/release/lib$id.so" --guid "$guid" --sequences "$n" --seed "$seed" --batch 20000 || status=1
done
exit $status
