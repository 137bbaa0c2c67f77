"""FMU state: get/set replays identically, serialized state round-trips (also into a fresh
instance), corrupt serialized state is refused, and two instances in one process are
independent."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import Slave, run_slave, standard_command

N1 = 400  # steps before saving the state
N2 = 400  # steps after


def faulty_params(fmu):
    """A few faults for the EMA (so the state must carry them), none for the monitor."""
    if fmu.key == "ema":
        return {"fault.friction_factor": 3.0, "fault.eccentricity": 0.05, "fault.backlash": 2e-4}
    return {}


def assert_moving(out):
    assert np.ptp(out[:, 0]) > 0, "the run did not move: the comparison would be vacuous"


def test_get_set_state_replays_identically(model):
    cmd = standard_command("sine")
    with Slave(model) as s:
        s.init(faulty_params(model))
        s.run(cmd, N1)
        saved = s.save()
        a = s.run(cmd, N2)
        s.restore(saved)
        b = s.run(cmd, N2)
        s.restore(saved)
        c = s.run(cmd, N2)
        s.s.freeFMUstate(saved[0])
    assert_moving(a)
    assert np.array_equal(a, b), f"replay differs, max |diff| {np.max(np.abs(a - b)):.3e}"
    assert np.array_equal(a, c), "second replay differs"


def test_state_restores_fault_values(ema):
    """Tunable fault parameters are part of the state: a fault set after saving is undone
    by restoring."""
    cmd = standard_command("ramp")
    with Slave(ema) as s:
        s.init()
        s.run(cmd, N1)
        saved = s.save()
        a = s.run(cmd, N2)
        s.restore(saved)
        s.set("fault.friction_factor", 4.0)
        b = s.run(cmd, N2)
        s.restore(saved)
        assert s.get("fault.friction_factor") == 1.0
        c = s.run(cmd, N2)
    assert not np.array_equal(a, b), "the fault set after saving had no effect"
    assert np.array_equal(a, c), "restoring the state did not restore the fault value"


def test_serialized_state_round_trips(model):
    cmd = standard_command("sine")
    params = faulty_params(model)
    with Slave(model, "first") as s:
        s.init(params)
        s.run(cmd, N1)
        state = s.s.getFMUstate()
        blob = s.s.serializeFMUstate(state)
        a = s.run(cmd, N2)
        # deserialize into the same instance
        state2 = s.s.deSerializeFMUstate(blob)
        s.restore((state2, N1))
        b = s.run(cmd, N2)
    assert isinstance(blob, bytes) and len(blob) > 0
    assert np.array_equal(a, b), "same-instance deserialized state replays differently"

    # ... and into a fresh instance initialised with default (nominal) parameters
    with Slave(model, "second") as fresh:
        fresh.init()
        fresh.restore((fresh.s.deSerializeFMUstate(blob), N1))
        c = fresh.run(cmd, N2)
        blob2 = fresh.s.serializeFMUstate(fresh.s.getFMUstate())
    assert_moving(a)
    assert np.array_equal(a, c), "a fresh instance restored from the serialized state runs differently"
    assert len(blob2) > 0


def test_state_saved_between_grid_points_replays_identically(model):
    """A state taken between internal grid points carries the step in progress (its held
    inputs and the preview shown): restored, in place or serialised into a fresh instance,
    the continuation is the same bit for bit."""
    steps = [3.3e-6 if k % 3 == 0 else 7e-7 for k in range(300)]

    def go_on(s, t):
        out = []
        for h in steps:
            s.s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
            out.append(s.get_outputs())
        return np.array(out)

    with Slave(model, "first") as s:
        s.init(faulty_params(model))
        s.set("command.position", 0.02)
        t = 0.0
        for h in (1e-3, 7e-7):
            s.s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t += h
        s.set("command.position", -0.01)  # held from the next grid point
        shown = s.get_outputs()
        state = s.s.getFMUstate()
        blob = s.s.serializeFMUstate(state)
        a = go_on(s, t)
        s.s.setFMUstate(state)
        assert np.array_equal(s.get_outputs(), shown)
        b = go_on(s, t)
    with Slave(model, "second") as fresh:
        fresh.init()
        fresh.s.setFMUstate(fresh.s.deSerializeFMUstate(blob))
        c = go_on(fresh, t)
    motor = a[:, list(model.outputs).index("motor.position")]
    assert np.ptp(motor) > 0, "the motor did not move: the comparison would be vacuous"
    assert np.array_equal(a, b), "restored state between grid points replays differently"
    assert np.array_equal(a, c), "serialised state between grid points runs differently in a fresh instance"


@pytest.mark.parametrize("corrupt", ["garbage", "truncated", "empty"])
def test_corrupt_serialized_state_refused(model, corrupt):
    with Slave(model) as s:
        s.init()
        s.run(standard_command("sine"), 10)
        blob = s.s.serializeFMUstate(s.s.getFMUstate())
        bad = {"garbage": bytes(range(256)) * 4, "truncated": blob[: len(blob) // 2], "empty": b""}[corrupt]
        with pytest.raises(FMICallException):
            s.s.deSerializeFMUstate(bad)
        s.s.reset()
        s.init()
        s.step(0.0)
        assert np.all(np.isfinite(s.get_outputs()))


def test_two_instances_are_independent(model):
    """Two instances with different commands and parameters, stepped alternately in one
    process, give exactly what each gives alone."""
    sine, ramp = standard_command("sine"), standard_command("ramp")
    pa, pb = {}, faulty_params(model)
    alone_a = run_slave(model, sine, N1, pa)
    alone_b = run_slave(model, ramp, N1, pb)
    assert not np.array_equal(alone_a, alone_b)
    with Slave(model, "a") as a, Slave(model, "b") as b:
        a.init(pa)
        b.init(pb)
        out_a = np.empty_like(alone_a)
        out_b = np.empty_like(alone_b)
        for i in range(N1):
            a.step(float(sine.value(a.t)))
            b.step(float(ramp.value(b.t)))
            out_a[i] = a.get_outputs()
            out_b[i] = b.get_outputs()
    assert np.array_equal(out_a, alone_a), "instance a was disturbed by instance b"
    assert np.array_equal(out_b, alone_b), "instance b was disturbed by instance a"


@pytest.mark.parametrize("source_key", ["ema", "ema_monitor"])
def test_a_state_of_the_other_model_is_refused(ema, monitor, source_key):
    """A serialized state of the monitor given to the EMA (and the reverse) is refused with the
    message that names both models, and the refusing instance goes on running."""
    source, target = (ema, monitor) if source_key == "ema" else (monitor, ema)
    with Slave(source, "source") as s:
        s.init()
        s.run(standard_command("sine"), 10)
        blob = s.s.serializeFMUstate(s.s.getFMUstate())
    with Slave(target, "target", capture_log=True) as t:
        t.init()
        t.run(standard_command("sine"), 10)
        with pytest.raises(FMICallException):
            t.s.deSerializeFMUstate(blob)
        messages = [m for _, _, m in t.log]
        assert any("belongs to model" in m for m in messages), messages
        t.step(0.0)
        assert np.all(np.isfinite(t.get_outputs()))
