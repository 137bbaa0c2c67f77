#!/usr/bin/env bash
# One-time (idempotent) set-up of a fresh Debian 12 machine with Rust and Python 3.11:
#  - libclang-dev (needed by bindgen in the `fmi` crate used by ema-phm)
#  - the Python virtual environment .venv with tests/requirements.txt
# Re-running is cheap: each step is skipped when already done.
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
