"""The ema_phm Python package (python/, PyO3): the same numbers as the `ema-phm` CLI, bit for
bit, since both are the one Rust library; numpy in and out; the GIL released during runs; FMU
errors as Python exceptions with the FMU's messages.

The CLI binary is the one `cargo test --workspace --release` builds (scripts/test.sh runs it
before pytest); the package is the one scripts/setup.sh installs into .venv.
"""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

from conftest import DIST, FMU_FILES, REPO

# not importorskip: scripts/setup.sh builds and installs the package, so a missing one is an error
import ema_phm  # noqa: E402

BIN = (REPO / os.environ.get("CARGO_TARGET_DIR", "target")) / "release" / "ema-phm"
EMA, MONITOR = str(FMU_FILES["ema"]), str(FMU_FILES["ema_monitor"])


def cli(*args: str) -> dict:
    assert BIN.is_file(), f"{BIN} is missing: build it with `cargo build --release -p ema-phm`"
    env = dict(os.environ, EMA_PHM_NO_PROGRESS="1")
    out = subprocess.run([str(BIN), *args, "--ema", EMA, "--monitor", MONITOR, "--format", "json"],
                         capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def cli_maps(tmp_path_factory) -> list[dict]:
    """The CLI's default three maps (`ema-phm maps`), as it writes them in maps.json."""
    d = tmp_path_factory.mktemp("cli_maps")
    summary = cli("maps", "--out", str(d))
    maps = json.loads((d / "maps.json").read_text())
    for m, s in zip(maps, summary["maps"]):
        m["quality"] = s["quality"]
    return maps


def assert_same_map(pkg: "ema_phm.FaultMap", ref: dict):
    """Bit for bit: JSON from serde_json holds shortest round-trip decimals, so equal floats
    are equal bits."""
    assert (pkg.g1, pkg.g2, pkg.parameter) == (ref["g1"], ref["g2"], ref["parameter"])
    assert [x.hex() for x in pkg.g1_levels.tolist()] == [float(x).hex() for x in ref["g1_levels"]]
    assert [x.hex() for x in pkg.g2_levels.tolist()] == [float(x).hex() for x in ref["g2_levels"]]
    got = [[x.hex() for x in row] for row in pkg.values.tolist()]
    want = [[float(x).hex() for x in row] for row in ref["values"]]
    assert got == want, f"{pkg.parameter}: the package's values differ from the CLI's"
    assert pkg.quality == ref["quality"]


def test_default_maps_equal_the_cli_bit_for_bit(cli_maps):
    maps = ema_phm.default_maps(ema=EMA, monitor=MONITOR)
    assert len(maps) == len(cli_maps) == 3
    for m, ref in zip(maps, cli_maps):
        assert_same_map(m, ref)


def test_dask_campaign_builds_the_cli_maps_bit_for_bit(cli_maps, tmp_path):
    """The default three-map campaign through dask (embedded LocalCluster, two worker
    processes), its table turned into maps: the CLI's maps, bits and quality."""
    df = ema_phm.campaign(tmp_path / "maps.parquet", ema=EMA, monitor=MONITOR, n_workers=2, progress=False)
    assert len(df) == 8 * 6 * 3 and df.attrs["executed"] == len(df)
    for m, ref in zip(ema_phm.maps_from_table(df), cli_maps):
        assert_same_map(m, ref)


def test_identification_equals_the_cli(cli_maps, tmp_path):
    """The Fig. 18 case: measured with run_batch, identified with the package's maps, against
    `ema-phm identify` on the CLI's maps.json."""
    faults = {"fault.friction_factor": 4.0, "fault.coil_short_a": 0.04, "fault.eccentricity": 0.05}
    params = ema_phm.paper_map_parameters()
    rows = ema_phm.run_batch([(c, faults, {}) for c, _, _ in params], ema=EMA, monitor=MONITOR)
    measured = [r[f"c.{s}"] for r, (_, s, _) in zip(rows, params)]
    maps = [ema_phm.FaultMap.from_json_obj(m) for m in cli_maps]
    got = ema_phm.identify(maps, measured)

    (tmp_path / "maps.json").write_text(json.dumps([{k: v for k, v in m.items() if k != "quality"} for m in cli_maps]))
    want = cli("identify", "--friction-factor", "4", "--coil-short-a", "0.04", "--eccentricity", "0.05",
               "--maps", str(tmp_path), "--three-fault-maps", str(tmp_path / "three_fault_maps.json"))
    assert [want["measured"][label] for _, _, label in params] == measured
    # the paper's two-fault identification, under its own key since the three-fault one leads
    paper = want["paper_two_fault"]
    assert got["empty"] == want["region_empty"] == paper["region_empty"] is False
    for key, g in (("friction_factor", got["g1"]), ("coil_short", got["g2"])):
        assert {k: g[k] for k in ("low", "high", "estimate")} == paper[key]
    assert [s["dispersion"] for s in got["stages"]] == [s["dispersion"] for s in want["stages"]]
    # the three-fault keys the package does not compute: the phase and the eccentricity found
    assert want["method"] == "three-fault" and want["coil_phase"] == "a"
    assert want["eccentricity"]["low"] <= 0.05 <= want["eccentricity"]["high"]
    assert 0.0 <= want["consistency"] <= 1.0


def test_a_command_signal_in_numpy_replays_the_standard_command():
    """numpy in: the open-loop step sampled on the tool's grid and given as (time, value)
    gives the standard command's run, every output bit for bit (the table holds its value at
    each grid point); numpy out: float64 arrays on the grid."""
    cmd = next(c for c in ema_phm.standard_commands() if c["name"] == "ol_step")
    n = round(cmd["window"] / cmd["dt"])
    t = np.arange(n + 1) * cmd["dt"]
    value = np.where(t + 1e-12 >= 0.01, 0.005, 0.0)
    std = ema_phm.simulate(EMA, "ol_step", params={"fault.friction_factor": 3.0})
    sig = ema_phm.simulate(EMA, (t, value), closed_loop=False, dt=cmd["dt"], params={"fault.friction_factor": 3.0})
    assert sig.keys() == std.keys()
    for name in std:
        assert isinstance(sig[name], np.ndarray) and sig[name].dtype == np.float64
        assert np.array_equal(sig[name], std[name]), name
    assert np.array_equal(std["time"], t)
    # the closed-loop signal is another run: the loop switch reaches the FMU
    closed = ema_phm.simulate(EMA, (t, value), closed_loop=True, dt=cmd["dt"])
    assert not np.array_equal(closed["user.position"], std["user.position"])


def test_run_reduces_like_the_cli_run():
    """`ema_phm.run` against `ema-phm run --format json`: C per signal and the motor lines."""
    want = cli("run", "--command", "ramp", "--coil-short-a", "0.05")
    _, _, a = ema_phm.run("ramp", ema=EMA, monitor=MONITOR, faults={"fault.coil_short_a": 0.05})
    for sig, c in want["analysis"]["corr"]:
        assert a[f"c.{sig}"] == c, sig
    lines = want["analysis"]["motor_lines"]
    assert (a["motor_lines.f_M.freq"], a["motor_lines.f_M/3.amp"]) == (lines["fundamental"]["freq"], lines["sub3"]["amp"])
    assert a["mean_motor_speed"] == want["analysis"]["mean_motor_speed"]


def test_analysis_functions_on_synthetic_signals():
    t = np.arange(0, 0.2, 2e-5)
    x = np.sin(2 * np.pi * 50 * t)
    assert ema_phm.correlation(2 * x, x, t) == pytest.approx(0.5, rel=1e-15)  # int 2x x / int (2x)^2
    freq, amp, res = ema_phm.spectrum(3.0 * np.sin(2 * np.pi * 1000 * t), 2e-5)
    assert res == pytest.approx(5.0) and freq[np.argmax(amp)] == pytest.approx(1000.0)
    # a bin-centred sine reads its amplitude (coherent gain corrected)
    # (rel 1e-9: the FFT's rounding is ~1e-15 relative; the window's coherent gain is exact)
    assert amp.max() == pytest.approx(3.0, rel=1e-9)
    # 990 Hz and its third, 330 Hz, both on the 5 Hz bins: each reads its amplitude
    lines = ema_phm.spectral_lines(3.0 * np.sin(2 * np.pi * 990 * t) + np.sin(2 * np.pi * 330 * t), 2e-5, 1000.0)
    assert lines["f_M"]["freq"] == pytest.approx(990.0, abs=1e-6) and lines["f_M"]["amp"] == pytest.approx(3.0, rel=1e-9)
    assert lines["f_M/3"]["freq"] == pytest.approx(330.0, abs=1e-6) and lines["f_M/3"]["amp"] == pytest.approx(1.0, rel=1e-9)
    assert ema_phm.expected_fundamental(533.0) == pytest.approx(2 * 4 * 3 * 533.0 / (2 * np.pi))


def test_fmu_error_carries_the_fmus_message():
    t = np.arange(0, 0.01, 2e-5)
    value = np.zeros_like(t)
    value[100] = np.nan
    with pytest.raises(ema_phm.FmuError, match=r"the FMU said: .*command\.position = NaN rejected"):
        ema_phm.simulate(EMA, (t, value))
    with pytest.raises(ema_phm.FmuError, match=r"fault\.friction_factor"):
        ema_phm.run_batch([("sine", {"fault.friction_factor": 1e6}, {})], ema=EMA, monitor=MONITOR)
    with pytest.raises(ValueError, match="unknown command `sinus`"):
        ema_phm.run_batch([("sinus", {}, {})], ema=EMA, monitor=MONITOR)
    # the instance is usable again after the error
    assert len(ema_phm.simulate(EMA, "sine")["time"]) > 1


def test_the_gil_is_released_while_fmus_run():
    """While one thread runs a batch in Rust, the main thread keeps executing Python: with the
    GIL held it could not run a single bytecode until the call returned."""
    runs = [("ramp", {"fault.friction_factor": 1.0 + 0.1 * k}, {}) for k in range(24)]
    ema_phm.run_batch(runs[:1], ema=EMA, monitor=MONITOR)  # instances and monitor traces made
    span = {}

    def work():
        span["t0"] = time.perf_counter()
        ema_phm.run_batch(runs, ema=EMA, monitor=MONITOR)
        span["t1"] = time.perf_counter()

    th = threading.Thread(target=work)
    ticks = []
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
    th.join()
    t0, t1 = span["t0"], span["t1"]
    assert t1 - t0 > 0.05, "the batch is too short to tell"
    inside = [x for x in ticks if t0 + 0.01 < x < t1 - 0.01]
    # the main thread only gets the GIL back at switch intervals (5 ms) while the worker holds
    # it for bytecode; one call holding it throughout would leave no tick inside at all
    assert len(inside) > 1000, f"{len(inside)} Python iterations during a {t1 - t0:.3f} s batch"


def test_the_dispersion_map_example_runs(tmp_path):
    """examples/dispersion_map.py with two dispersed EMAs: it draws the maps and says how far
    the units spread."""
    import sys

    out = tmp_path / "map.png"
    p = subprocess.run([sys.executable, str(REPO / "examples" / "dispersion_map.py"), "--dist", str(DIST),
                        "--samples", "2", "--workers", "2", "--out", str(out)],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "288 runs (288 made now)" in p.stdout and f"wrote {out}" in p.stdout
    assert p.stdout.count("units span up to") == 3
    assert out.stat().st_size > 10_000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
