#!/usr/bin/env bash
# Exports the source tree of a baseline commit (the build the speed figures are compared
# against, issue 12: "keep the old build to compare") into target/bench-baseline/<rev>/src,
# once, and prints that folder. The benchmark scripts build it there with their own
# CARGO_TARGET_DIR, so the old and the new build run in the same session on the same machine.
#
#   scripts/bench-baseline.sh [REV]     REV defaults to $EMA_BENCH_BASELINE or f23432b,
#                                       the last commit before the speed work
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
rev="${1:-${EMA_BENCH_BASELINE:-f23432b}}"
full="$(git rev-parse --verify --quiet "$rev^{commit}")" || {
    echo "bench-baseline.sh: ERROR: '$rev' is not a commit of this repository" >&2
    exit 2
}
dir="target/bench-baseline/${full:0:12}"
if [ ! -f "$dir/src/Cargo.toml" ]; then
    rm -rf "$dir/src"
    mkdir -p "$dir/src"
    git archive "$full" | tar -x -C "$dir/src"
fi
realpath "$dir"
