#!/usr/bin/env bash
# Benchmark of the ema_phm package's campaigns on dask (python/bench/bench_dask.py): runs/s of
# the Rust runner alone, of one campaign on 1 and on 2 dask workers, and a 10^4-run +-5 %
# dispersion campaign with the scheduler's and each worker's peak memory. Needs the FMUs in
# dist/ (or $EMA_DIST) and the package in .venv (scripts/setup.sh). Extra arguments go to the
# script (--samples, --big-samples, --batch-size).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
for f in "${EMA_DIST:-dist}/ema.fmu" "${EMA_DIST:-dist}/ema_monitor.fmu"; do
    [ -s "$f" ] || { echo "bench-dask.sh: $f is missing: cargo run --release -p fmu-pack -- --out dist" >&2; exit 1; }
done
.venv/bin/python -c 'import ema_phm' 2>/dev/null || { echo "bench-dask.sh: ema_phm is not in .venv: bash scripts/setup.sh" >&2; exit 1; }
uptime
exec .venv/bin/python python/bench/bench_dask.py "$@"
