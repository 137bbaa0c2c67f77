#!/usr/bin/env bash
# One-time (idempotent) set-up of a fresh Debian 12 machine with Rust and Python 3.11:
#  - libclang-dev (needed by bindgen in the `fmi` crate used by ema-phm)
#  - the cross toolchains of the FMU platforms: Rust standard libraries (rustup), MinGW-w64
#    (win64), the aarch64 cross gcc and its libc (the ARM test host), wine and qemu-user (to
#    run the win64 and ARM binaries in the tests), zig and cargo-zigbuild (PyPI, in .venv)
#  - the FMI 3 test hosts: libtbb12 (for ecospy) and fmi-sim (cargo install into .tools)
#  - the Python virtual environment .venv with tests/requirements.txt
#  - the ema_phm Python package (python/, built with maturin) installed into .venv
# Re-running is cheap: each step is skipped when already done. A cross toolchain that cannot
# be had is reported (which one, and why) without failing the set-up: the packager builds
# the other platforms and the tests report the missing one as skipped with the reason.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

fail() { echo "setup.sh: ERROR: $*" >&2; exit 1; }

# --- Debian packages ---------------------------------------------------------
APT_LOG=/tmp/setup-apt.log
APT_UPDATED=""
apt_install() {   # apt_install PACKAGE...: apt-get update (once) and install, quietly
    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null 2>&1 || fail "$* missing and we are not root (no sudo)"
        sudo="sudo"
    fi
    echo "setup.sh: installing $*"
    export DEBIAN_FRONTEND=noninteractive
    if [ -z "$APT_UPDATED" ]; then
        $sudo apt-get update -qq >>"$APT_LOG" 2>&1 \
            || { tail -20 "$APT_LOG" >&2; fail "apt-get update failed (log: $APT_LOG)"; }
        APT_UPDATED=1
    fi
    $sudo apt-get install -y -qq "$@" >>"$APT_LOG" 2>&1 \
        || { tail -20 "$APT_LOG" >&2; fail "apt-get install $* failed (log: $APT_LOG)"; }
}

# the `fmi` crate (used by ema-phm) runs bindgen, which needs libclang
dpkg -s libclang-dev >/dev/null 2>&1 || apt_install libclang-dev

# --- cross toolchains (optional: a failure is reported, not fatal) -----------
MISSING=()
warn_missing() { echo "setup.sh: WARNING: $1" >&2; MISSING+=("$1"); }
CROSS_DEBS=(mingw-w64 gcc-aarch64-linux-gnu libc6-dev-arm64-cross wine wine64 qemu-user)
need_debs=()
for p in "${CROSS_DEBS[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || need_debs+=("$p"); done
if [ "${#need_debs[@]}" -gt 0 ]; then
    ( apt_install "${need_debs[@]}" ) || warn_missing "Debian packages ${need_debs[*]} could not be installed (see $APT_LOG): the platforms and tests that need them are skipped"
fi
RUST_TARGETS=(x86_64-pc-windows-gnu aarch64-unknown-linux-gnu x86_64-apple-darwin aarch64-apple-darwin)
if command -v rustup >/dev/null 2>&1; then
    installed="$(rustup target list --installed 2>/dev/null || true)"
    for t in "${RUST_TARGETS[@]}"; do
        if ! grep -qx "$t" <<<"$installed"; then
            echo "setup.sh: rustup target add $t"
            rustup target add "$t" >/tmp/setup-rustup.log 2>&1 \
                || warn_missing "rustup target add $t failed ($(tail -1 /tmp/setup-rustup.log)): its platform is skipped"
        fi
    done
else
    warn_missing "rustup not found: the cross targets' standard libraries cannot be added; only linux64 is built"
fi

# --- FMI 3 test hosts (optional: a failure is reported, not fatal) -----------
# ecos (ecospy, pinned in tests/requirements.txt) loads Debian's libtbb12; fmi-sim (crates.io,
# the Rust `fmi` crates' simulator) is built into .tools/bin once, its build kept in
# $FMI_SIM_BUILD_DIR so that a fresh clone on the same machine only re-links. Built unoptimised
# (--debug): 1 min 44 s on 2 cores against 4 min 41 s optimised (it compiles arrow), and its
# tests take 3.7 s instead of 2.6 s. tests/test_fmi3_hosts.py skips a host that is missing,
# saying why.
dpkg -s libtbb12 >/dev/null 2>&1 \
    || ( apt_install libtbb12 ) || warn_missing "libtbb12 could not be installed (see $APT_LOG): the ecos tests are skipped"
FMI_SIM_VERSION=0.7.0
fmi_sim_version="$(.tools/bin/fmi-sim --version 2>&1 || true)"   # (it prints its version as an error)
if ! grep -q "fmi-sim $FMI_SIM_VERSION\$" <<<"$fmi_sim_version"; then
    echo "setup.sh: cargo install fmi-sim $FMI_SIM_VERSION into .tools (log: /tmp/setup-fmi-sim.log)"
    cargo install fmi-sim --locked --debug --version "$FMI_SIM_VERSION" --root .tools \
        --target-dir "${FMI_SIM_BUILD_DIR:-$HOME/.cache/ema-fmi-sim-build}" >/tmp/setup-fmi-sim.log 2>&1 \
        || warn_missing "cargo install fmi-sim failed ($(tail -1 /tmp/setup-fmi-sim.log)): the fmi-sim tests are skipped"
fi

# --- Python virtual environment ---------------------------------------------
REQ=tests/requirements.txt
VENV=.venv
STAMP="$VENV/.requirements.sha256"
[ -f "$REQ" ] || fail "$REQ not found"
want="$(sha256sum "$REQ" | cut -d' ' -f1)"

if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c 'import sys' >/dev/null 2>&1; then
    echo "setup.sh: creating $VENV"
    rm -rf "$VENV"
    if ! python3 -m venv "$VENV" >/tmp/setup-venv.log 2>&1; then
        # Debian's own python3 needs python3-venv for ensurepip
        rm -rf "$VENV"
        apt_install python3-venv
        python3 -m venv "$VENV" || fail "python3 -m venv failed (log: /tmp/setup-venv.log)"
    fi
fi

if [ "$(cat "$STAMP" 2>/dev/null || true)" != "$want" ]; then
    echo "setup.sh: installing Python requirements from $REQ into $VENV"
    rm -f "$STAMP"
    "$VENV/bin/python" -m pip install -q -r "$REQ" >/tmp/setup-pip.log 2>&1 \
        || { tail -30 /tmp/setup-pip.log >&2; fail "pip install -r $REQ failed (log: /tmp/setup-pip.log)"; }
    "$VENV/bin/python" -c 'import fmpy, libcosimpy, numpy, pytest' \
        || fail "the installed Python packages do not import"
    echo "$want" > "$STAMP"
fi

BUILD_REQ=scripts/requirements-build.txt
BUILD_STAMP="$VENV/.requirements-build.sha256"
want_build="$(sha256sum "$BUILD_REQ" | cut -d' ' -f1)"
if [ "$(cat "$BUILD_STAMP" 2>/dev/null || true)" != "$want_build" ]; then
    echo "setup.sh: installing the build tools from $BUILD_REQ into $VENV"
    if "$VENV/bin/python" -m pip install -q -r "$BUILD_REQ" >/tmp/setup-pip-build.log 2>&1; then
        echo "$want_build" > "$BUILD_STAMP"
    else
        warn_missing "pip install -r $BUILD_REQ failed ($(tail -1 /tmp/setup-pip-build.log)): linux64 is built without the old-glibc baseline, darwin64 and aarch64-linux are skipped"
    fi
fi

# --- the ema_phm Python package (python/, PyO3 + maturin) ---------------------
# Built in release into the workspace's target/ (so it shares the ema-phm build with cargo),
# then installed into .venv; cargo makes a rebuild of unchanged sources a no-op (a few
# seconds) and the install replaces the package, so re-running stays cheap and picks up changes.
PY_PKG_LOG=/tmp/setup-ema-phm-py.log
# A failure is reported, not fatal, so that the rest of the set-up (and the other tests) go
# on; the old package is removed and tests/test_python_package.py, test_dask_campaign.py
# then fail on the import.
build_ema_phm_py() {
    [ -x "$VENV/bin/maturin" ] || { echo "maturin is missing from $VENV (see /tmp/setup-pip-build.log)"; return 1; }
    rm -f target/wheels/ema_phm-*.whl
    ( cd python && "../$VENV/bin/maturin" build --release --out ../target/wheels ) || return 1
    "$VENV/bin/python" -m pip install -q --no-deps --force-reinstall target/wheels/ema_phm-*.whl || return 1
    "$VENV/bin/python" -c 'import ema_phm'
}
echo "setup.sh: building the ema_phm Python package (python/; log: $PY_PKG_LOG)"
build_ema_phm_py >"$PY_PKG_LOG" 2>&1 \
    || { tail -30 "$PY_PKG_LOG" >&2
         # no stale package may stand in for the sources that did not build
         "$VENV/bin/python" -m pip uninstall -y -q ema_phm >>"$PY_PKG_LOG" 2>&1 || true
         warn_missing "the ema_phm Python package did not build or install (log: $PY_PKG_LOG): its tests fail on the import"; }

if [ "${#MISSING[@]}" -gt 0 ]; then
    echo "setup.sh: done, with ${#MISSING[@]} toolchain(s) missing:" >&2
    printf '  - %s\n' "${MISSING[@]}" >&2
fi
