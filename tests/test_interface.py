"""The packaged FMUs are valid FMI 2.0 Co-Simulation FMUs with the documented interface
(docs/architecture.md, "FMU interface")."""

import math

import pytest
from fmpy.validation import validate_fmu

from conftest import COMMON_OUTPUTS, EMA_ONLY_OUTPUTS, FAULTS, load_fmu

UNITS = {
    "command.position": "rad",
    "load.torque": "N.m",
    "user.position": "rad",
    "user.velocity": "rad/s",
    "motor.position": "rad",
    "motor.velocity": "rad/s",
    "motor.torque": "N.m",
    "control.current_reference": "A",
    "motor.current_a": "A",
    "motor.current_b": "A",
    "motor.current_c": "A",
    "motor.current": "A",
    "fault.backlash": "rad",
}


def unit_of(v):
    if v.unit:
        return v.unit
    return v.declaredType.unit if v.declaredType is not None else None


@pytest.mark.parametrize("key", ["ema", "ema_monitor"])
def test_validate_fmu_reports_nothing(key):
    fmu = load_fmu(key)
    problems = validate_fmu(str(fmu.path))
    assert problems == [], f"fmpy validate_fmu({fmu.path.name}): {problems}"


def test_model_identifiers_and_capabilities(model):
    md = model.md
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None, "not a Co-Simulation FMU"
    assert md.coSimulation.modelIdentifier == model.key
    assert md.variableNamingConvention == "structured"
    assert md.coSimulation.canGetAndSetFMUstate, "canGetAndSetFMUstate must be true"
    assert md.coSimulation.canSerializeFMUstate, "canSerializeFMUstate must be true"


def test_guids_differ(ema, monitor):
    assert ema.md.guid != monitor.md.guid


def test_interface_variables(model):
    expect = {"command.position": ("input", "Real"), "load.torque": ("input", "Real"),
              "control.closed_loop": ("parameter", "Boolean")}
    for name in model.outputs:
        expect[name] = ("output", "Real")
    if model.key == "ema":
        for name in FAULTS:
            expect[name] = ("parameter", "Real")
    for name, (causality, typ) in expect.items():
        v = model.var(name)
        assert (v.causality, v.type) == (causality, typ), f"{name}: {v.causality} {v.type}"
        if name in UNITS:
            assert unit_of(v) == UNITS[name], f"{name}: unit {unit_of(v)!r}, expected {UNITS[name]!r}"
    # the closed-loop switch defaults to true
    assert model.var("control.closed_loop").start in (True, "true", 1)


def test_monitor_has_no_faults_nor_phase_currents(monitor):
    for name in FAULTS + EMA_ONLY_OUTPUTS:
        assert name not in monitor.variables, f"the monitor should not have {name}"
    for name in COMMON_OUTPUTS:
        assert name in monitor.variables


def test_fault_parameters_tunable_with_nominal_start(ema):
    for name in FAULTS:
        v = ema.var(name)
        assert v.variability == "tunable", f"{name} must be tunable (set between steps)"
        assert v.min is not None and v.max is not None, f"{name} must declare its range"
        lo, hi, start = float(v.min), float(v.max), float(v.start)
        assert lo <= start <= hi, f"{name}: start {start} outside [{lo}, {hi}]"
        assert hi > lo
    assert float(ema.var("fault.friction_factor").start) == 1.0, "nominal friction = 1 x NC"
    assert 0.0 <= float(ema.var("fault.backlash").start) <= 1e-4, "nominal: at most a small backlash"
    for name in FAULTS[2:]:
        assert float(ema.var(name).start) == 0.0, f"{name}: nominal is no fault"


def test_physical_parameters_documented(model):
    params = [v for v in model.real_parameters() if not v.name.startswith("fault.")]
    assert len(params) >= 20, f"only {len(params)} Real parameters exported"
    names = {v.name for v in params}
    for required in ("gear.ratio", "motor.pole_pairs", "supply.voltage"):
        assert required in names, f"{required} is not exported"
    for v in params:
        assert v.description, f"{v.name} has no description"
        assert unit_of(v), f"{v.name} has no unit"
        assert v.min is not None and v.max is not None, f"{v.name} has no range"
        assert v.start is not None and float(v.min) <= float(v.start) <= float(v.max), v.name
        assert math.isfinite(float(v.start))


def test_pole_pairs_as_in_the_paper(model):
    assert model.start("motor.pole_pairs") == 4.0
