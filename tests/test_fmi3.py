"""The FMI 3.0 FMUs (dist/fmi3/ema.fmu, dist/fmi3/ema_monitor.fmu): fmpy's validate_fmu is
clean, they run in fmpy (simulate_fmu and FMU3Slave), every output equals the FMI 2 FMU's
bit for bit for the standard commands given the same input bits, and bad values, illegal
calls and corrupt states get fmi3Error."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import COMM_STEP, DIST, FMU_FILES, STANDARD_COMMANDS, standard_command

FMI3_FILES = {"ema": DIST / "fmi3" / "ema.fmu", "ema_monitor": DIST / "fmi3" / "ema_monitor.fmu"}
KEYS = ("ema", "ema_monitor")


def outputs_of(md) -> tuple:
    return tuple(v.name for v in md.modelVariables if v.causality == "output")


@pytest.mark.parametrize("key", KEYS)
def test_validate_fmu_reports_nothing(key):
    assert FMI3_FILES[key].is_file(), f"{FMI3_FILES[key]} missing (run fmu-pack)"
    assert validate_fmu(str(FMI3_FILES[key])) == []


@pytest.mark.parametrize("key", KEYS)
def test_description_matches_the_fmi2_one_name_for_name(key):
    md2 = read_model_description(str(FMU_FILES[key]))
    md3 = read_model_description(str(FMI3_FILES[key]))
    assert md3.fmiVersion == "3.0"
    v2 = {v.name: v for v in md2.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables if v.causality != "independent"}
    assert set(v2) == set(v3)
    for name, a in v2.items():
        b = v3[name]
        assert (a.valueReference, a.causality, a.variability, a.unit) == (b.valueReference, b.causality, b.variability, b.unit), name
        assert a.start == b.start, name
    cs = md3.coSimulation
    assert cs.providesIntermediateUpdate and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.hasEventMode
    import re
    import zipfile
    xml = zipfile.ZipFile(FMI3_FILES[key]).read("modelDescription.xml").decode()
    for name in ("command.position", "load.torque"):
        assert re.search(rf'name="{re.escape(name)}"[^>]*intermediateUpdate="true"', xml), name


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("name", sorted(STANDARD_COMMANDS))
def test_standard_commands_bit_identical_to_fmi2(key, name):
    cmd = standard_command(name)
    md2 = read_model_description(str(FMU_FILES[key]))
    outs = outputs_of(md2)
    runs = []
    for path in (FMU_FILES[key], FMI3_FILES[key]):
        runs.append(simulate_fmu(str(path), start_time=0.0, stop_time=cmd.t_end, output_interval=COMM_STEP,
                                 input=cmd.signal(0.0), start_values={"control.closed_loop": cmd.closed_loop},
                                 output=outs))
    r2, r3 = runs
    assert len(r2) == len(r3) > 100
    for o in outs:
        assert np.array_equal(r2[o].view(np.uint64), r3[o].view(np.uint64)), f"{key} {name} {o}"
    assert np.ptp(r3["user.position"]) > 0, "the actuator moves"


def _slave(key: str, logs: list):
    unzipdir = extract(str(FMI3_FILES[key]))
    md = read_model_description(unzipdir)
    s = FMU3Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="i")

    def log(env, status, category, message):
        logs.append((status, message.decode()))
    s.instantiate(logMessage=log)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return s, vr


@pytest.mark.parametrize("key", KEYS)
def test_fmu3slave_errors_are_fmi3error_with_a_message(key):
    logs: list = []
    s, vr = _slave(key, logs)
    from fmpy.fmi1 import FMICallException
    with pytest.raises(FMICallException):
        s.doStep(0.0, 1e-3)
    assert "fmi3DoStep: illegal call in state Instantiated" in logs[-1][1]
    assert logs[-1][0] == 3
    s.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        s.setFloat64([vr["command.position"]], [float("nan")])
    assert "NaN" in logs[-1][1]
    with pytest.raises(FMICallException):
        s.setInt64([vr["command.builtin"]], [9])
    assert "command.builtin = 9" in logs[-1][1]
    s.setInt64([vr["command.builtin"]], [4])
    s.exitInitializationMode()
    t = 0.0
    for _ in range(200):
        s.doStep(t, COMM_STEP)
        t += COMM_STEP
    assert s.getFloat64([vr["user.position"]])[0] > 0.0
    state = s.getFMUState()
    data = s.serializeFMUState(state)
    bad = bytearray(data)
    bad[len(bad) // 2] ^= 1
    with pytest.raises(FMICallException):
        s.deserializeFMUState(bytes(bad))
    assert "serialized FMU state" in logs[-1][1]
    s.setFMUState(s.deserializeFMUState(data))
    with pytest.raises(FMICallException):
        s.doStep(0.5, COMM_STEP)
    assert "currentCommunicationPoint = 0.5" in logs[-1][1]
    s.terminate()
    s.freeInstance()
