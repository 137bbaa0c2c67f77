#!/usr/bin/env bash
# The FMI layer's speed as a host sees it (issue 12), baseline build against the current one
# in the same run, on the same machine:
#
# 1. the layer's cost per fmi2SetReal + fmi2DoStep + fmi2GetReal of no work, through the C
#    host (tests/host/fmi2_host.c): the C do-nothing FMU (tools/fmi-bench/c/null_fmu.c) as
#    the floor, the layer alone over a minimal model (fmi-bench example `bare_fmu`) and the
#    layer with fmu-common's binding over an idle model (example `null_fmu`, bound as the
#    real FMUs are), each for 1 input / 1 output and for 2 inputs / 6 outputs per call;
# 2. the real-time factor of both FMUs (`ema`, `ema_monitor`) on every standard command
#    (the `command.builtin` items of the generated modelDescription, i.e.
#    StandardCommand::ALL with their durations) at 1 ms, 100 us and 10 us communication
#    steps, with logging off and with loggingOn=true (default categories), and what
#    logging on costs in %.
#
# Processor time of the stepping loop (FMI2_HOST_TIMING), each figure the fastest of
# FMI2_HOST_REPEAT runs in one process and of ROUNDS such processes, baseline and current
# alternating, so a busy machine slows a figure only if it is busy through all of them; the
# spread printed is the slowest of those process-fastest figures.
#
# The baseline is the source tree of scripts/bench-baseline.sh (f23432b unless
# $EMA_BENCH_BASELINE says otherwise), with tools/fmi-bench copied in (it did not exist
# there), built once in its own target folder under target/bench-baseline/ and rebuilt only
# when changed.
#
#   bash scripts/bench-fmi.sh            ROUNDS=3 by default (about 2-3 min once built)
#   ROUNDS=5 bash scripts/bench-fmi.sh
#   LAYER_ONLY=1 bash scripts/bench-fmi.sh   only part 1, the layer's cost per call (about 1.5 min)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
repo="$(pwd)"
target="${CARGO_TARGET_DIR:-$repo/target}"
work="$target/bench-fmi"
mkdir -p "$work"
export ROUNDS="${ROUNDS:-3}"

echo "== building the current tree (release)" >&2
cargo build --release -q -p fmu-ema -p fmu-monitor
cargo build --release -q -p fmi-bench --example null_fmu --example bare_fmu

echo "== building the baseline tree" >&2
base="$(bash scripts/bench-baseline.sh)"
src="$base/src"
mkdir -p "$src/tools/fmi-bench"
# The benchmark crate as it is now (only its library and examples are built there).
rm -rf "$src/tools/fmi-bench/src" "$src/tools/fmi-bench/examples" "$src/tools/fmi-bench/c"
cp -r tools/fmi-bench/Cargo.toml tools/fmi-bench/src tools/fmi-bench/examples tools/fmi-bench/c "$src/tools/fmi-bench/"
grep -q '"tools/fmi-bench"' "$src/Cargo.toml" || sed -i 's|^members = \[|members = [\n    "tools/fmi-bench",|' "$src/Cargo.toml"
(
    cd "$src"
    export CARGO_TARGET_DIR="$base/target"
    cargo build --release -q -p fmu-ema -p fmu-monitor
    cargo build --release -q -p fmi-bench --example null_fmu --example bare_fmu
)

echo "== C host and the C floor" >&2
gcc -O2 -Wall -Wextra -Werror -o "$work/fmi2_host" tests/host/fmi2_host.c -ldl
gcc -O2 -Wall -Wextra -shared -fPIC -o "$work/libnull_c.so" tools/fmi-bench/c/null_fmu.c

py="python3"
[ -x .venv/bin/python ] && py=".venv/bin/python"
exec "$py" - "$work" "$target/release" "$base/target/release" "$repo/modelDescription/generated" \
    "$src/modelDescription/generated" <<'EOF'
import os, re, struct, subprocess, sys
import xml.etree.ElementTree as ET

work, now_dir, base_dir, now_xml, base_xml = sys.argv[1:6]
rounds = int(os.environ["ROUNDS"])
host = os.path.join(work, "fmi2_host")


def run(lib, guid, in_vrs, out_vrs, h, n, params=(), logging=False, repeat=5):
    """Seconds of processor time of the fastest stepping loop of `repeat` runs."""
    inp = os.path.join(work, f"in{len(in_vrs)}.bin")
    with open(inp, "wb") as f:
        f.write(struct.pack(f"<{len(in_vrs)}d", *([0.0] * len(in_vrs))))
    env = dict(os.environ, FMI2_HOST_TIMING="1", FMI2_HOST_REPEAT=str(repeat), FMI2_HOST_PERIOD="1")
    env.pop("FMI2_HOST_CATEGORY", None)
    if logging:
        env["FMI2_HOST_LOGGING_ON"] = "1"
    else:
        env.pop("FMI2_HOST_LOGGING_ON", None)
    args = [host, lib, guid, ",".join(map(str, in_vrs)), ",".join(map(str, out_vrs)), repr(h), str(n), inp,
            os.path.join(work, "out.bin"), *params]
    r = subprocess.run(args, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"bench-fmi: {' '.join(args)} failed ({r.returncode}):\n{r.stderr[-2000:]}")
    m = re.search(r"steps in ([0-9.]+) s", r.stderr)
    return float(m.group(1))


def best(samples):
    return min(samples), max(samples)


# --- 1. the layer's cost per SetReal + DoStep + GetReal ------------------------------------
N = 2_000_000
layer_libs = [
    ("C do-nothing FMU (floor)", os.path.join(work, "libnull_c.so"), "{c-floor}"),
    ("layer, minimal model: baseline", os.path.join(base_dir, "examples/libbare_fmu.so"), "{fmi-bench-bare-fmu-1}"),
    ("layer, minimal model: now", os.path.join(now_dir, "examples/libbare_fmu.so"), "{fmi-bench-bare-fmu-1}"),
    ("layer + fmu-common binding: baseline", os.path.join(base_dir, "examples/libnull_fmu.so"), "{fmi-bench-null-fmu-1}"),
    ("layer + fmu-common binding: now", os.path.join(now_dir, "examples/libnull_fmu.so"), "{fmi-bench-null-fmu-1}"),
]
shapes = [("1 in / 1 out", [1], [10]), ("2 in / 6 out", [1, 2], [10, 11, 12, 13, 14, 15])]
samples = {}
for _ in range(rounds):
    for name, lib, guid in layer_libs:
        for shape, ins, outs in shapes:
            samples.setdefault((name, shape), []).append(1e9 * run(lib, guid, ins, outs, 1e-3, N) / N)
print(f"FMI layer: ns per fmi2SetReal + fmi2DoStep + fmi2GetReal, no work ({N} steps of 1 ms; fastest of 5 runs "
      f"per process, best / slowest of {rounds} processes)")
print(f"  {'':40s} " + "  ".join(f"{s:>18s}" for s, _, _ in shapes) + "   above the floor (best)")
floor = {shape: min(samples[(layer_libs[0][0], shape)]) for shape, _, _ in shapes}
for name, _, _ in layer_libs:
    cells = []
    for shape, _, _ in shapes:
        lo, hi = best(samples[(name, shape)])
        cells.append(f"{lo:8.1f} ({hi:6.1f})")
    above = " / ".join(f"{min(samples[(name, shape)]) - floor[shape]:.1f}" for shape, _, _ in shapes)
    print(f"  {name:40s} " + "  ".join(f"{c:>18s}" for c in cells) + f"   {above}")
print()


if os.environ.get("LAYER_ONLY"):
    sys.exit(0)


# --- 2. real-time factors of the FMUs ------------------------------------------------------
_tables = {}


def table(xml):
    if xml in _tables:
        return _tables[xml]
    root = ET.parse(xml).getroot()
    guid = root.get("guid")
    vrs = {v.get("name"): int(v.get("valueReference")) for v in root.iter("ScalarVariable")}
    outs = [int(v.get("valueReference")) for v in root.iter("ScalarVariable") if v.get("causality") == "output"]
    commands = []
    for t in root.iter("SimpleType"):
        if t.get("name") == "BuiltinCommand":
            for item in t.iter("Item"):
                d = re.search(r"duration ([0-9.eE+-]+) s", item.get("description", ""))
                if d:
                    commands.append((item.get("name"), int(item.get("value")), float(d.group(1))))
    _tables[xml] = (guid, vrs, outs, commands)
    return _tables[xml]


steps = [(1e-3, "1 ms"), (1e-4, "100 us"), (1e-5, "10 us")]
fmus = ["ema", "ema_monitor"]
builds = {"base": (base_dir, base_xml), "now": (now_dir, now_xml)}
_, _, _, commands = table(os.path.join(now_xml, "ema.xml"))
secs = {}
for _ in range(rounds):
    for fmu in fmus:
        for cname, cvalue, duration in commands:
            for h, _ in steps:
                n = int(round(duration / h))
                for logging in (False, True):
                    for b, (bdir, bxml) in builds.items():
                        guid, vrs, outs, cmds = table(os.path.join(bxml, f"{fmu}.xml"))
                        assert (cname, cvalue) in [(c[0], c[1]) for c in cmds], f"{b}: {fmu} lacks {cname}"
                        ins = [vrs["command.position"], vrs["load.torque"]]
                        lib = os.path.join(bdir, f"lib{fmu}.so")
                        s = run(lib, guid, ins, outs, h, n, [f"i:{vrs['command.builtin']}={cvalue}"], logging)
                        secs.setdefault((fmu, cname, h, logging, b), []).append(s)

print("Real-time factor (simulated / processor time) through the C host, the command built in "
      "(command.builtin), all outputs read every step;")
print(f"fastest of 5 runs per process and of {rounds} processes; 'log +%': loggingOn=true (default "
      "categories) against logging off")
hdr = f"  {'FMU':12s} {'command':10s} {'step':>6s} | {'off: base':>10s} {'now':>9s} {'x':>5s} | " \
      f"{'on: base':>10s} {'now':>9s} | {'log +%: base':>12s} {'now':>6s}"
print(hdr)
print("  " + "-" * (len(hdr) - 2))
for fmu in fmus:
    for cname, _, duration in commands:
        for h, hname in steps:
            t = {(lg, b): min(secs[(fmu, cname, h, lg, b)]) for lg in (False, True) for b in builds}
            rtf = {k: duration / v for k, v in t.items()}
            over = {b: 100.0 * (t[(True, b)] - t[(False, b)]) / t[(False, b)] for b in builds}
            print(f"  {fmu:12s} {cname:10s} {hname:>6s} | {rtf[(False, 'base')]:10.0f} {rtf[(False, 'now')]:9.0f} "
                  f"{rtf[(False, 'now')] / rtf[(False, 'base')]:5.2f} | {rtf[(True, 'base')]:10.0f} "
                  f"{rtf[(True, 'now')]:9.0f} | {over['base']:12.1f} {over['now']:6.1f}")
EOF
