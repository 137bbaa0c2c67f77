#!/usr/bin/env bash
# The FMI layers' tests (fmi-layer-common, fmi2-cs, fmi3-cs) under Miri (undefined behaviour, aliasing, leaks). The C test
# logger is replaced by a Rust variadic one under Miri, which cannot run C; the 10^7-step
# host test is skipped (too slow interpreted).
set -euo pipefail
cd "$(dirname "$0")/.."
rustup component add --toolchain nightly miri rust-src >/dev/null 2>&1 || true
cargo +nightly miri setup >/dev/null
MIRIFLAGS="${MIRIFLAGS:-}" cargo +nightly miri test -p fmi-layer-common -p fmi2-cs -p fmi3-cs "$@"
