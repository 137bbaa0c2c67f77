#!/usr/bin/env bash
# Mutation testing (issue 13): cargo-mutants changes the code of a crate one mutation at a
# time (a sign, an operator, a returned value, a deleted statement...) and runs its tests; a
# mutant the tests do not catch ("missed") is a behaviour no test pins down. Run on the
# physics (ema-physics) and the FMI 2 layer (fmi2-cs, with fmi-layer-common it builds on),
# the crates whose behaviour the FMUs ship.
#
#   bash scripts/mutants.sh [CRATE ...]        default: ema-physics fmi2-cs fmi-layer-common
#   MUTANTS_ARGS="--file ema-physics/src/friction.rs" bash scripts/mutants.sh ema-physics
#
# Installs cargo-mutants (pinned) into .tools/ once. Long: every mutant is a build and a test
# run (a few thousand CPU-seconds per crate on this machine); not part of the test command.
# Results: mutants.out/<crate>/ (caught.txt, missed.txt, timeout.txt, unviable.txt), and a
# summary line per crate.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
MUTANTS_VERSION=27.1.0
crates=("$@")
[ ${#crates[@]} -gt 0 ] || crates=(ema-physics fmi2-cs fmi-layer-common)
if ! .tools/bin/cargo-mutants mutants --version 2>/dev/null | grep -q "$MUTANTS_VERSION"; then
    echo "mutants.sh: cargo install cargo-mutants $MUTANTS_VERSION into .tools"
    cargo install --locked --quiet --root .tools cargo-mutants --version "$MUTANTS_VERSION"
fi
export PATH="$PWD/.tools/bin:$PATH"
mkdir -p mutants.out
for c in "${crates[@]}"; do
    # the shared layer is exercised through the two FMI layers built on it: run their tests too
    tests=()
    [ "$c" = fmi-layer-common ] && tests=(--test-package fmi-layer-common,fmi2-cs,fmi3-cs)
    echo "==> cargo mutants -p $c ${tests[*]:-}"
    # --in-place would touch the work tree; the default copies the tree to a temp folder
    # shellcheck disable=SC2086  # MUTANTS_ARGS: extra options, e.g. "--file src/friction.rs"
    cargo mutants --package "$c" "${tests[@]}" --jobs 2 --timeout-multiplier 3 --output "mutants.out/$c" \
        ${MUTANTS_ARGS:-} || true   # exits non-zero when a mutant is missed
    d="mutants.out/$c/mutants.out"
    count() { [ -f "$d/$1.txt" ] && wc -l <"$d/$1.txt" || echo 0; }
    echo "mutants.sh: $c: caught $(count caught), missed $(count missed), timeout $(count timeout), unviable $(count unviable)"
done
