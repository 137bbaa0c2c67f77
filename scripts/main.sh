#!/usr/bin/env bash
# The main job: set-up, build and package both FMUs into dist/, then run the
# standard commands of the paper on them (report/standard) and the prognostic
# study (report/study) with the ema-phm CLI.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

step() { echo; echo "==> $*"; }
fail() { echo "main.sh: ERROR: $*" >&2; exit 1; }

step "set-up (scripts/setup.sh)"
bash scripts/setup.sh

step "package the FMUs (EMA, monitor, health with its maps): cargo run --release -p fmu-pack -- --out dist"
cargo run --release -p fmu-pack -- --out dist
for f in dist/ema.fmu dist/ema_monitor.fmu dist/ema_health.fmu; do
    [ -s "$f" ] || fail "the packager did not produce $f"
done
ls -l dist/*.fmu

step "build the prognostics CLI: cargo build --release -p ema-phm"
cargo build --release -p ema-phm
PHM="${CARGO_TARGET_DIR:-target}/release/ema-phm"
[ -x "$PHM" ] || fail "$PHM was not built"

run_phm() {   # run_phm SUBCOMMAND OUTDIR: run it and check it wrote something
    local sub="$1" out="$2"
    step "$PHM $sub --out $out"
    rm -rf "$out"
    "$PHM" "$sub" --out "$out" || fail "'$PHM $sub --out $out' failed"
    if [ ! -d "$out" ] || [ -z "$(ls -A "$out")" ]; then
        fail "'$PHM $sub --out $out' exited 0 but wrote nothing to $out (is the '$sub' subcommand implemented?)"
    fi
    echo "main.sh: $out:"; ls -l "$out"
}
run_phm standard report/standard
run_phm study report/study

step "done: FMUs in dist/, reports in report/standard and report/study"
