"""The FMI 3.0 FMUs in two more hosts, each compared with the fmpy run of the same command:

- `fmi-sim` (the Rust `fmi` crates' simulator, crates.io, installed by scripts/setup.sh into
  .tools/bin): the standard sine (quantised, see Q) on `command.position` from an input CSV
  at each 0.1 ms point, its CSV result against fmpy's FMU3Slave given the same values at
  fmi-sim's communication points. fmi-sim writes the shortest round-trip decimal of each
  double (arrow's CSV writer), so the comparison is bit for bit.
- ecos (`ecospy`, PyPI; needs Debian's libtbb12): ecos does not handle Int64 enumerations
  (it skips `command.builtin`), so the host sets `command.position` to the standard sine
  before every 0.1 ms step and reads the outputs as doubles through ecospy; compared bit for
  bit with fmpy's FMU3Slave given the same values.

A host that is missing is a skip naming what is missing, never a pass.
"""

from __future__ import annotations

import csv
import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from conftest import COMM_STEP, DIST, REPO, standard_command

FMI3_FILES = {"ema": DIST / "fmi3" / "ema.fmu", "ema_monitor": DIST / "fmi3" / "ema_monitor.fmu"}
KEYS = ("ema", "ema_monitor")
SINE = standard_command("sine")
BUILTIN_SINE = 1  # BuiltinCommand item `sine`
N_STEPS = round(SINE.t_end / COMM_STEP)


def outputs_of(key: str) -> list[str]:
    md = read_model_description(str(FMI3_FILES[key]))
    return [v.name for v in md.modelVariables if v.causality == "output"]


def fmpy_run(key: str, builtin: int | None = None, commands=None) -> np.ndarray:
    """FMU3Slave, N_STEPS steps of COMM_STEP: row k = the outputs at (k+1) COMM_STEP.
    `builtin` selects a built-in command; `commands[k]` is set on command.position before step k."""
    assert FMI3_FILES[key].is_file(), f"{FMI3_FILES[key]} missing (run fmu-pack)"
    unzipdir = extract(str(FMI3_FILES[key]))
    md = read_model_description(unzipdir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ref")
    s.instantiate()
    if builtin is not None:
        s.setInt64([vr["command.builtin"]], [builtin])
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    outs = [vr[o] for o in outputs_of(key)]
    rows, t = [], 0.0
    for k in range(N_STEPS):
        if commands is not None:
            s.setFloat64([vr["command.position"]], [commands[k]])
        s.doStep(t, COMM_STEP)
        t += COMM_STEP
        rows.append(s.getFloat64(outs))
    s.terminate()
    s.freeInstance()
    return np.array(rows)


def assert_bit_identical(key: str, host: str, got: np.ndarray, ref: np.ndarray):
    assert got.shape == ref.shape, (got.shape, ref.shape)
    for j, o in enumerate(outputs_of(key)):
        assert np.array_equal(got[:, j].view(np.uint64), ref[:, j].view(np.uint64)), \
            f"{host} {key} {o}: max |diff| {np.max(np.abs(got[:, j] - ref[:, j]))}"
    assert np.ptp(ref[:, outputs_of(key).index("user.position")]) > 1e-4, "the actuator moves"


# --------------------------------------------------------------------------------------
# fmi-sim
# --------------------------------------------------------------------------------------

FMI_SIM = REPO / ".tools" / "bin" / "fmi-sim"


def fmi_sim() -> Path:
    if FMI_SIM.is_file():
        return FMI_SIM
    found = shutil.which("fmi-sim")
    if found is None:
        pytest.skip(f"fmi-sim not installed ({FMI_SIM} missing and none on PATH; scripts/setup.sh installs it with cargo install)")
    return Path(found)


# fmi-sim 0.7.0 reads the description with fmi-schema 0.8.0, which lacks parts of the FMI 3.0
# schema that these FMUs use: its <BaseUnit> has attributes `a` and `k` where the standard
# writes `A` (ampere) and `K`, and its <Float64> has no `unit` / `displayUnit`. The test then
# gives fmi-sim a copy whose description has the base units in its spelling and no unit
# attributes (every other byte of the archive, the binaries included, unchanged); it also
# skips Enumeration variables, so the command is the input command.position from a CSV file.
FMI_SCHEMA_GAPS = ('unknown field "A" in element "BaseUnit"', 'unknown field "unit" in element "FmiFloat64"')
Q = 2.0 ** -30  # rad: the sine quantised to multiples of Q, so fmi-sim's linear interpolation
# at a knot, v0 + 1.0 * (v1 - v0), is exact and the FMU gets the CSV's values bit for bit


def for_fmi_schema_0_8(fmu: Path, dest: Path) -> Path:
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                text = re.sub(r"<BaseUnit\b[^>]*>", lambda m: re.sub(r'\b([AK])="', lambda a: a.group(1).lower() + '="', m.group(0)), text)
                text = re.sub(r'\s(unit|displayUnit)="[^"]*"', "", text)
                data = text.encode()
            zout.writestr(item, data)
    return dest


def quantised_sine() -> list[float]:
    return [round(float(SINE.value(k * COMM_STEP)) / Q) * Q for k in range(N_STEPS + 1)]


def run_fmi_sim(model: Path, inputs: Path, out: Path) -> subprocess.CompletedProcess:
    cmd = [str(fmi_sim()), "--model", str(model), "--input-file", str(inputs), "--output-file", str(out),
           "co-simulation", "-s", "0", "-f", repr(N_STEPS * COMM_STEP),
           "--step", repr(COMM_STEP), "--output-interval", repr(COMM_STEP), "-n", "0"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def fmpy_run_as_fmi_sim(key: str, commands: list[float]) -> np.ndarray:
    """fmpy's FMU3Slave with fmi-sim's communication points: t_n = n h, steps t_{n+1} - t_n."""
    unzipdir = extract(str(FMI3_FILES[key]))
    md = read_model_description(unzipdir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ref")
    s.instantiate()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    outs = [vr[o] for o in outputs_of(key)]
    rows = []
    for n in range(N_STEPS):
        s.setFloat64([vr["command.position"]], [commands[n]])
        t0, t1 = 0.0 + n * COMM_STEP, 0.0 + (n + 1) * COMM_STEP
        s.doStep(t0, t1 - t0)
        rows.append(s.getFloat64(outs))
    s.terminate()
    s.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("key", KEYS)
def test_fmi_sim_sine_bit_identical_to_fmpy(key, tmp_path):
    commands = quantised_sine()
    inputs = tmp_path / "in.csv"
    with inputs.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "command.position"])
        for k, v in enumerate(commands):
            w.writerow([repr(0.0 + k * COMM_STEP), repr(v)])
    out = tmp_path / "out.csv"
    p = run_fmi_sim(FMI3_FILES[key], inputs, out)
    if p.returncode != 0 and any(g in p.stderr for g in FMI_SCHEMA_GAPS):
        p = run_fmi_sim(for_fmi_schema_0_8(FMI3_FILES[key], tmp_path / f"{key}.fmu"), inputs, out)
    assert p.returncode == 0, f"{p.args}\n{p.stdout}\n{p.stderr}"
    with out.open() as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    names = outputs_of(key)
    missing = [n for n in names if n not in header]
    assert not missing, f"fmi-sim's CSV lacks {missing}: {header}"
    times = np.array([float(r[header.index("time")]) for r in data])
    assert len(times) == N_STEPS + 1 and times[0] == 0.0, (len(times), times[:3])
    # row 0 is the start point; row n the outputs after step n
    got = np.array([[float(r[header.index(n)]) for n in names] for r in data[1:]])
    ref = fmpy_run_as_fmi_sim(key, commands)
    assert_bit_identical(key, "fmi-sim", got, ref)


# --------------------------------------------------------------------------------------
# ecos
# --------------------------------------------------------------------------------------


def ecospy():
    try:
        import ecospy as e
    except ImportError as err:
        pytest.skip(f"ecospy not importable ({err}); tests/requirements.txt pins it, scripts/setup.sh installs it")
    except OSError as err:  # its libecosc.so needs libtbb12
        pytest.skip(f"ecospy's library does not load ({err}); scripts/setup.sh installs Debian's libtbb12")
    return e


@pytest.mark.parametrize("key", KEYS)
def test_ecos_sine_bit_identical_to_fmpy(key):
    e = ecospy()
    commands = [float(SINE.value(k * COMM_STEP)) for k in range(N_STEPS)]
    names = outputs_of(key)
    rows = []
    with e.EcosSimulationStructure() as ss:
        ss.add_model(key, str(FMI3_FILES[key]))
        with e.EcosSimulation(structure=ss, step_size=COMM_STEP) as sim:
            sim.init()
            for k in range(N_STEPS):
                sim.set_real(f"{key}::command.position", commands[k])
                sim.step()
                rows.append([sim.get_real(f"{key}::{n}") for n in names])
            assert abs(sim.get_time() - N_STEPS * COMM_STEP) < 1e-9
            sim.terminate()
    ref = fmpy_run(key, commands=commands)
    assert_bit_identical(key, "ecos", np.array(rows), ref)
