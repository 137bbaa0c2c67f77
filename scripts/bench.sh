#!/usr/bin/env bash
# Every speed figure of the README's "Performance" section, in one run (issue 12):
#
# 1. scripts/bench-physics.sh: ns and instructions per internal step of the EMA and the
#    monitor on every standard command, baseline (scripts/bench-baseline.sh) against now,
#    with the trajectory digests compared (exits 1 if one differs);
# 2. scripts/bench-fmi.sh: the FMI layer's cost per SetReal + DoStep + GetReal against a C
#    do-nothing FMU, and the real-time factors of both FMUs through the C host at 1 ms,
#    100 us and 10 us, logging off and on, baseline against now;
# 3. `ema-phm bench`: wall time of the default three-map campaign and of the study (logging
#    off, the FMUs in dist/);
# 4. with --dask, scripts/bench-dask.sh: runs per second of the Python package's campaigns
#    on 1 and 2 dask workers and a 10^4-run dispersion campaign (several minutes).
#
# Figures are printed; nothing here fails on a slow machine. About 6 min without --dask once
# the baseline is built (its first build adds about 5 min).
#
#   bash scripts/bench.sh [--dask]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
dask=no
for a in "$@"; do
    case "$a" in
        --dask) dask=yes ;;
        *) echo "bench.sh: unknown argument '$a' (expected --dask)" >&2; exit 2 ;;
    esac
done
step() { echo; echo "==> $*"; }
[ -s dist/ema.fmu ] && [ -s dist/ema_monitor.fmu ] || {
    echo "bench.sh: ERROR: dist/ema.fmu and dist/ema_monitor.fmu are missing (run scripts/main.sh or fmu-pack first)" >&2
    exit 2
}
step "physics: ns per internal step, baseline against now (scripts/bench-physics.sh)"
bash scripts/bench-physics.sh
step "FMI layer and real-time factors through the C host (scripts/bench-fmi.sh)"
bash scripts/bench-fmi.sh
step "ema-phm: default campaign and study wall times, logging off"
cargo build --release -q -p ema-phm
EMA_PHM_NO_PROGRESS=1 "${CARGO_TARGET_DIR:-target}/release/ema-phm" bench
if [ "$dask" = yes ]; then
    step "Python package on dask (scripts/bench-dask.sh)"
    bash scripts/bench-dask.sh
fi
