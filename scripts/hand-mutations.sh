#!/usr/bin/env bash
# Hand mutations (issue 13): the faults a reviewer would plant on purpose, each applied to
# the source in turn, the FMUs rebuilt and packaged (native platform only), and the tests
# that should see it run. A mutation is "caught" when at least one of those tests fails;
# the script names every failing test. cargo-mutants (scripts/mutants.sh) plants thousands
# of small syntactic mutants; these are the few semantic ones a real bug would look like.
#
#   bash scripts/hand-mutations.sh [ID ...]      default: every mutation below
#
# Runs on this checkout's work tree and restores each file afterwards (git checkout), so it
# refuses to start when a file it mutates has uncommitted changes. First a clean run of the
# same tests (they must pass, or "caught" would mean nothing). About 5-10 min per mutation
# on 2 cores. Not part of the test command; results in hand-mutations.out/summary.txt.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
OUT=$ROOT/hand-mutations.out
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
PY=$ROOT/.venv/bin/python

# id ~ file ~ perl substitution (must match exactly once) ~ Rust packages ~ pytest files ~ what it models
MUTATIONS=(
"monitor_2r~ema-physics/src/monitor.rs~s/let r_eq = 4\.0 \* p\.phase_resistance \/ 3\.0;/let r_eq = 2.0 * p.phase_resistance;/\
~ema-physics fmu-monitor~tests/test_monitor.py tests/test_standard_commands.py\
~the monitor's equivalent resistance 2R instead of 4R/3"
"backlash_doubled~ema-physics/src/ema.rs~s/half_backlash: 0\.5 \* f\.backlash,/half_backlash: f.backlash,/\
~ema-physics fmu-ema~tests/test_faults.py\
~the backlash twice the set free play"
"state_table_open~fmi-layer-common/src/call.rs~s/if L::bit\(inst\.state\) & mask == 0 \{/if false \&\& L::bit(inst.state) \& mask == 0 {/\
~fmi2-cs fmi3-cs fmi-layer-common fmi2-fuzz~tests/test_bad_input.py tests/test_state.py\
~the state table opened: every call allowed in every state"
"finite_check_removed~fmu-common/src/lib.rs~s/if !values\.iter\(\)\.fold\(true, \|all, x\| all & x\.is_finite\(\)\) \{/if false {/\
~fmu-common fmu-ema fmu-monitor~tests/test_bad_input.py\
~the check that refuses non-finite outputs removed"
)

selected=("$@")
want() { [ ${#selected[@]} -eq 0 ] && return 0; local s; for s in "${selected[@]}"; do [ "$s" = "$1" ] && return 0; done; return 1; }

mkdir -p "$OUT"
: >"$OUT/summary.txt"
say() { echo "$*" | tee -a "$OUT/summary.txt"; }

# run_tests LABEL "RUST PACKAGES" "PYTEST FILES": prints the failing tests, returns their count
run_tests() {
    local label=$1 pkgs=$2 pys=$3 log=$OUT/$1 failed=0 args=() p
    for p in $pkgs; do args+=(-p "$p"); done
    dist=$(mktemp -d)
    if ! nice cargo run --quiet --release -p fmu-pack -- --out "$dist" --platforms native >"$log.pack.log" 2>&1; then
        echo "  packaging failed (see $log.pack.log): counted as caught by the build"
        rm -rf "$dist"
        return 1
    fi
    nice cargo test --release --no-fail-fast "${args[@]}" >"$log.cargo.log" 2>&1 || true
    # a crate that no longer compiles is caught by the compiler, not by a test: say so
    if grep -q "^error: could not compile" "$log.cargo.log"; then echo "  does not compile"; failed=$((failed + 1)); fi
    while read -r t; do echo "  failed: rust $t"; failed=$((failed + 1)); done \
        < <(grep -E "^test .* \.\.\. FAILED$" "$log.cargo.log" | sed -E 's/^test (.*) \.\.\. FAILED$/\1/')
    # shellcheck disable=SC2086  # pys: a list of files
    EMA_DIST=$dist "$PY" -m pytest -q -p no:cacheprovider $pys >"$log.pytest.log" 2>&1 || true
    while read -r t; do echo "  failed: pytest $t"; failed=$((failed + 1)); done \
        < <(grep -E "^FAILED " "$log.pytest.log" | sed -E 's/^FAILED ([^ ]*).*/\1/')
    rm -rf "$dist"
    return "$failed"
}

for m in "${MUTATIONS[@]}"; do
    IFS='~' read -r id file subst pkgs pys what <<<"$m"
    want "$id" || continue
    if ! git diff --quiet -- "$file"; then
        echo "hand-mutations.sh: $file has uncommitted changes; commit or stash them first" >&2
        exit 2
    fi
done

say "hand mutations at $(git rev-parse --short HEAD), $(date -u +%FT%TZ)"
for m in "${MUTATIONS[@]}"; do
    IFS='~' read -r id file subst pkgs pys what <<<"$m"
    want "$id" || continue
    say ""
    say "== $id: $what ($file)"
    if run_tests "$id.clean" "$pkgs" "$pys" >"$OUT/$id.clean.txt"; then
        say "  clean run: the tests pass"
    else
        say "  clean run FAILED, so this mutation cannot be judged:"; sed 's/^/  /' "$OUT/$id.clean.txt" | tee -a "$OUT/summary.txt"
        continue
    fi
    trap 'git checkout -- "$file"' EXIT
    n=$(perl -ne "\$n++ if $(echo "$subst" | sed -E 's#^s/(.*)/.*/$#m/\1/#'); END { print \$n+0 }" "$file")
    if [ "$n" != 1 ]; then
        say "  the pattern matches $n times in $file (the code moved): update this script"
        trap - EXIT
        exit 1
    fi
    perl -pi -e "$subst" "$file"
    set +e
    run_tests "$id" "$pkgs" "$pys" >"$OUT/$id.txt"
    fails=$?
    set -e
    git checkout -- "$file"
    trap - EXIT
    if [ "$fails" -gt 0 ]; then
        say "  CAUGHT by $fails:"; tee -a "$OUT/summary.txt" <"$OUT/$id.txt"
    else
        say "  MISSED: every listed test still passes"
    fi
done
say ""
say "logs in $OUT"
