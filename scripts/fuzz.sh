#!/usr/bin/env bash
# The million-sequence conformance fuzz run (the test command runs 20 000 per library):
# random fmi2 call sequences against both FMI 2 FMU libraries and random fmi3 call sequences
# against both FMI 3 ones, each batch in a child process.
# Usage: bash scripts/fuzz.sh [sequences per library, default 1000000] [first seed, default 1]
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-1000000}"
seed="${2:-1}"
cargo build --release -p fmu-ema -p fmu-monitor -p fmu-ema-fmi3 -p fmu-monitor-fmi3 -p fmi2-fuzz
target="${CARGO_TARGET_DIR:-target}"
attr() { grep -o "$2=\"[^\"]*\"" "modelDescription/generated/$1" | head -1 | cut -d'"' -f2; }
status=0
for id in ema ema_monitor; do
    "$target/release/fmi2-fuzz" run --fmi 2 --lib "$target/release/lib$id.so" --guid "$(attr "$id.xml" guid)" \
        --sequences "$n" --seed "$seed" --batch 20000 || status=1
    "$target/release/fmi2-fuzz" run --fmi 3 --lib "$target/release/lib${id}_fmi3.so" --guid "$(attr "$id.fmi3.xml" instantiationToken)" \
        --sequences "$n" --seed "$seed" --batch 20000 || status=1
done
exit $status
