"""Bad input is refused with fmi2Error (fmpy raises FMICallException), and the instance can
still be reset, re-initialised, stepped and freed afterwards.

A bad parameter value may be refused either by fmi2SetReal or, at the latest, by
fmi2ExitInitializationMode; a bad input either by fmi2SetReal or by the next fmi2DoStep."""

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import COMM_STEP, FAULTS, INPUTS, Slave


def bad_values(v):
    """NaN, +-infinity, and values beyond each end of the declared range."""
    out = [math.nan, math.inf, -math.inf]
    if v.min is not None and v.max is not None:
        lo, hi = float(v.min), float(v.max)
        span = hi - lo
        out += [lo - 0.5 * span - 1.0, hi + 0.5 * span + 1.0]
    return out


def raises_fmi_error(fn) -> bool:
    try:
        fn()
    except FMICallException:
        return True
    return False


def recovers(s: Slave):
    """After an error: fmi2Reset, initialise again and take a step; outputs are finite."""
    s.s.reset()
    s.init()
    s.step(0.0)
    out = s.get_outputs()
    assert np.all(np.isfinite(out)), f"outputs after reset and re-initialisation: {out}"


def test_bad_parameter_values_refused(model):
    """Every Real parameter (physical and fault) refuses NaN, +-inf and out-of-range values
    (for ranges starting at 0 this includes negative values) before initialisation."""
    not_refused = []
    with Slave(model) as s:
        for v in model.real_parameters():
            for bad in bad_values(v):
                def attempt(name=v.name, value=bad):
                    s.set(name, value)
                    s.init()  # setupExperiment, enter/exitInitializationMode
                if not raises_fmi_error(attempt):
                    not_refused.append((v.name, bad))
                s.s.reset()
        recovers(s)
    assert not not_refused, f"accepted bad parameter values: {not_refused}"


def test_bad_fault_values_refused_between_steps(ema):
    """The tunable fault parameters refuse bad values in step mode too (NaN, inf, out of
    range, e.g. negative backlash), and the instance recovers by reset."""
    not_refused = []
    with Slave(ema) as s:
        s.init()
        s.step(0.0)
        for name in FAULTS:
            for bad in bad_values(ema.var(name)):
                if not raises_fmi_error(lambda: (s.set(name, bad), s.step(0.0))):
                    not_refused.append((name, bad))
                recovers(s)
    assert not not_refused, f"accepted bad fault values between steps: {not_refused}"


def test_bad_inputs_refused(model):
    """command.position and load.torque refuse NaN and +-inf (and values beyond their
    declared range, where they declare one) in step mode; the instance recovers by reset."""
    not_refused = []
    with Slave(model) as s:
        s.init()
        for name in INPUTS:
            for bad in bad_values(model.var(name)):
                if not raises_fmi_error(lambda: (s.set(name, bad), s.step())):
                    not_refused.append((name, bad))
                recovers(s)
    assert not not_refused, f"accepted bad inputs: {not_refused}"


def test_bad_input_refused_in_initialization_mode(model):
    with Slave(model) as s:
        s.s.setupExperiment(startTime=0.0)
        s.s.enterInitializationMode()
        assert raises_fmi_error(lambda: (s.set("command.position", math.nan), s.s.exitInitializationMode()))
        recovers(s)


# ---- illegal call sequences ----------------------------------------------------------------


def _initialised(s):
    s.init()


def _stepped(s):
    s.init()
    s.step(0.0)


def _fixed_parameter(model):
    return next(v for v in model.real_parameters() if v.variability == "fixed")


def _output_vr(s):
    return s.fmu.vr("user.position")


ILLEGAL = {
    # name: (prepare, illegal call, what the layer's log message must say)
    "doStep before initialization": (
        lambda s: None, lambda s: s.s.doStep(0.0, COMM_STEP),
        "fmi2DoStep: illegal call in state Instantiated; allowed only in StepComplete"),
    "doStep after setupExperiment only": (
        lambda s: s.s.setupExperiment(startTime=0.0), lambda s: s.s.doStep(0.0, COMM_STEP),
        "fmi2DoStep: illegal call in state Instantiated; allowed only in StepComplete"),
    "doStep in initialization mode": (
        lambda s: (s.s.setupExperiment(startTime=0.0), s.s.enterInitializationMode()),
        lambda s: s.s.doStep(0.0, COMM_STEP),
        "fmi2DoStep: illegal call in state InitializationMode; allowed only in StepComplete"),
    "exitInitializationMode without enter": (
        lambda s: s.s.setupExperiment(startTime=0.0), lambda s: s.s.exitInitializationMode(),
        "fmi2ExitInitializationMode: illegal call in state Instantiated; allowed only in InitializationMode"),
    "enterInitializationMode twice": (
        lambda s: (s.s.setupExperiment(startTime=0.0), s.s.enterInitializationMode()),
        lambda s: s.s.enterInitializationMode(),
        "fmi2EnterInitializationMode: illegal call in state InitializationMode; allowed only in Instantiated"),
    "wrong currentCommunicationPoint (ahead)": (
        _stepped, lambda s: s.s.doStep(s.t + 0.5, COMM_STEP),
        "fmi2DoStep: currentCommunicationPoint = 0.5001, expected 0.0001"),
    "wrong currentCommunicationPoint (behind)": (
        _stepped, lambda s: s.s.doStep(0.0, COMM_STEP), "fmi2DoStep: currentCommunicationPoint = 0, expected 0.0001"),
    "step size zero": (
        _initialised, lambda s: s.s.doStep(0.0, 0.0), "fmi2DoStep: communicationStepSize = 0, expected a finite value > 0"),
    "step size negative": (
        _initialised, lambda s: s.s.doStep(0.0, -COMM_STEP),
        "fmi2DoStep: communicationStepSize = -0.0001, expected a finite value > 0"),
    "step size NaN": (
        _initialised, lambda s: s.s.doStep(0.0, math.nan),
        "fmi2DoStep: communicationStepSize = NaN, expected a finite value > 0"),
    "step size infinite": (
        _initialised, lambda s: s.s.doStep(0.0, math.inf),
        "fmi2DoStep: communicationStepSize = inf, expected a finite value > 0"),
    "set a fixed parameter after initialization": (
        _initialised, lambda s: s.set(_fixed_parameter(s.fmu).name, float(_fixed_parameter(s.fmu).start)),
        "(parameter fixed) cannot be set in state StepComplete; settable only in Instantiated|InitializationMode"),
    "set an output": (
        _initialised, lambda s: s.s.setReal([_output_vr(s)], [0.0]),
        "fmi2SetReal: variable user.position (output continuous) cannot be set in state StepComplete"),
    "get an unknown value reference": (
        _initialised, lambda s: s.s.getReal([10_000_000]),
        "fmi2GetReal: unknown value reference 10000000 (no Real variable has it)"),
    "doStep after terminate": (
        lambda s: (_stepped(s), s.s.terminate()), lambda s: s.s.doStep(s.t, COMM_STEP),
        "fmi2DoStep: illegal call in state Terminated; allowed only in StepComplete"),
}


@pytest.mark.parametrize("case", list(ILLEGAL))
def test_illegal_call_sequence_refused(model, case):
    """Refused, and refused by the layer for the reason the case is about (its log message
    names the function, the state or value, and what was expected), so that a broken state
    table cannot hide behind another error; the instance then still recovers."""
    prepare, illegal, expected = ILLEGAL[case]
    with Slave(model, f"illegal-{model.key}", capture_log=True) as s:
        prepare(s)
        s.log.clear()
        assert raises_fmi_error(lambda: illegal(s)), f"{case}: accepted"
        errors = [m for st, cat, m in s.log if cat == "logStatusError"]
        assert errors and expected in errors[-1], f"{case}: logged {errors}"
        recovers(s)
