#!/usr/bin/env bash
# The physics inner loop against the baseline (issue 12): ns per internal step of the EMA and
# the monitor on every standard command, old and new measured by the same code in the same
# session, and whether every output is the same bit for bit.
#
# The model itself changed after the baseline: from commit db263d5 the backlash is a play
# operator, from 2c56fd1 a coil short has its own loop (and faults may grow at a rate, b78add8).
# Trajectories of the current tree therefore differ from the baseline's where those parts act
# (every row: the nominal backlash is 1e-5 rad), and the script reports that the model changed
# since the baseline, naming the commit, rather than claiming equality or failing; it still
# times both. A digest that differs on a row where the models agree would need a baseline after
# the model change (EMA_BENCH_BASELINE=<rev>).
#
#   scripts/bench-physics.sh [--rounds N] [--reps N] [--no-instructions]
#
# The benchmark `ema-physics/benches/step.rs` uses only the public API that the baseline
# already had, so it is copied into the baseline tree (scripts/bench-baseline.sh, commit
# f23432b unless EMA_BENCH_BASELINE says otherwise) and built there with its own target
# directory. The two binaries then run alternately, row by row, N rounds (a busy shared
# machine then disturbs both alike); each row keeps the best ns/step over the rounds (each
# round is itself the best of --reps runs, 3x that for the monitor). With valgrind installed, the instructions per step are
# counted too (load-independent): callgrind's total of a 2-run process minus a 1-run one,
# over the steps of one run.
#
# Prints a table: command, model, baseline ns/step, new ns/step, speed-up, [instructions per
# step old and new,] digest (equal, or "model changed" since the baseline). Exits 2 on a usage
# or build error, otherwise 0.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
rounds=10
reps=5
instructions=auto
while [ $# -gt 0 ]; do
    case "$1" in
        --rounds) rounds="$2"; shift 2 ;;
        --reps) reps="$2"; shift 2 ;;
        --no-instructions) instructions=no; shift ;;
        *) echo "bench-physics.sh: unknown argument $1" >&2; exit 2 ;;
    esac
done
if [ "$instructions" = auto ]; then
    if command -v valgrind >/dev/null; then instructions=yes; else instructions=no; fi
fi

base="$(bash scripts/bench-baseline.sh)"
cp ema-physics/benches/step.rs "$base/src/ema-physics/benches/step.rs"
if ! grep -q '^name = "step"' "$base/src/ema-physics/Cargo.toml"; then
    printf '\n[[bench]]\nname = "step"\nharness = false\n' >>"$base/src/ema-physics/Cargo.toml"
fi

# Builds the step benchmark of the tree in $1 with target directory $2; prints the binary.
build() {
    local json
    json="$(cd "$1" && CARGO_TARGET_DIR="$2" cargo bench -p ema-physics --bench step --no-run \
        --message-format=json 2>/dev/null)" || {
        echo "bench-physics.sh: ERROR: building the benchmark in $1 failed:" >&2
        (cd "$1" && CARGO_TARGET_DIR="$2" cargo bench -p ema-physics --bench step --no-run) >&2 || true
        exit 2
    }
    grep '"executable":"[^"]*step-' <<<"$json" | tail -1 | sed 's/.*"executable":"\([^"]*\)".*/\1/'
}
echo "building the baseline ($base/src) and the current tree..." >&2
old="$(build "$base/src" "$base/target")"
new="$(build "$PWD" "${CARGO_TARGET_DIR:-$PWD/target}")"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# Digests from one pass of each; then the timing, row by row, old and new alternately, so the
# two see the same load (the machine is shared: a neighbour's build moves both alike).
"$old" --reps 1 | grep '^row' >"$tmp/old.digest"
"$new" --reps 1 | grep '^row' >"$tmp/new.digest"
for r in $(seq 1 "$rounds"); do
    echo "round $r/$rounds" >&2
    while read -r _ cmd model _; do
        "$old" --reps "$reps" --time-only --only "$cmd:$model" | grep '^row' >>"$tmp/old.time"
        "$new" --reps "$reps" --time-only --only "$cmd:$model" | grep '^row' >>"$tmp/new.time"
    done <"$tmp/old.digest"
done

# Instructions per step: callgrind's count of a process timing 2 runs minus one timing 1.
count() { # binary row-selector -> instructions per step
    local bin="$1" sel="$2" a b steps runs
    a="$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" --reps 1 --time-only --only "$sel" 2>&1 |
        sed -n 's/.*Collected : \([0-9]*\).*/\1/p')"
    read -r steps runs < <(valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" "$bin" --reps 2 --time-only \
        --only "$sel" 2>"$tmp/cg.err" | awk '/^row/{print $6, $7}')
    b="$(sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$tmp/cg.err")"
    # --reps 2 times twice as many runs as --reps 1: the difference is runs/2 runs.
    awk -v a="$a" -v b="$b" -v s="$steps" -v r="$runs" 'BEGIN { printf "%.0f", (b - a) / (s * r / 2) }'
}

printf '%-10s %-11s %12s %12s %8s' command model "old ns/step" "new ns/step" speed-up
[ "$instructions" = yes ] && printf ' %10s %10s' "old instr" "new instr"
printf ' %s\n' "digest"
changed=0
while read -r _ cmd model _; do
    best() { awk -v c="$cmd" -v m="$model" '$2==c && $3==m {print $4}' "$tmp/$1.time" | sort -g | head -1; }
    digest() { awk -v c="$cmd" -v m="$model" '$2==c && $3==m {print $5}' "$tmp/$1.digest" | sort -u; }
    o="$(best old)"
    n="$(best new)"
    if [ "$(digest old)" = "$(digest new)" ] && [ "$(digest old | wc -l)" = 1 ]; then same=equal; else
        same="model changed"
        changed=1
    fi
    printf '%-10s %-11s %12.2f %12.2f %7.2fx' "$cmd" "$model" "$o" "$n" "$(awk -v o="$o" -v n="$n" 'BEGIN{print o/n}')"
    if [ "$instructions" = yes ]; then
        printf ' %10s %10s' "$(count "$old" "$cmd:$model")" "$(count "$new" "$cmd:$model")"
    fi
    printf ' %s\n' "$same"
done <"$tmp/old.digest"
if [ "$changed" != 0 ]; then
    base_rev="${EMA_BENCH_BASELINE:-f23432b}"
    echo "bench-physics.sh: the model changed since the baseline $base_rev (play-operator backlash from db263d5," \
        "coil-short loops from 2c56fd1): trajectories differ from the baseline's by design; timings compare" \
        "the same commands and faults" >&2
fi
exit 0
