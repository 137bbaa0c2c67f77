"""The packaged FMUs are valid FMI 2.0 Co-Simulation FMUs with the documented interface
(docs/architecture.md, "FMU interface")."""

import html
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import (BUILTIN_COMMAND, COMMON_OUTPUTS, EMA_ONLY_OUTPUTS, FAULTS, INPUTS, INTEGER_PARAMETERS, REPO,
                      SOLVER_STEP, STANDARD_COMMANDS, Slave, load_fmu)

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
              "control.closed_loop": ("parameter", "Boolean"), BUILTIN_COMMAND: ("parameter", "Enumeration")}
    for name in INTEGER_PARAMETERS:
        expect[name] = ("parameter", "Integer")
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
    for required in ("gear.ratio", "supply.voltage"):
        assert required in names, f"{required} is not exported"
    for v in params:
        assert v.description, f"{v.name} has no description"
        assert unit_of(v), f"{v.name} has no unit"
        assert v.min is not None and v.max is not None, f"{v.name} has no range"
        assert v.start is not None and float(v.min) <= float(v.start) <= float(v.max), v.name
        assert math.isfinite(float(v.start))


def test_pole_pairs_as_in_the_paper(model):
    assert model.start("motor.pole_pairs") == 4.0


def test_integer_parameters_declare_a_range_that_fits_an_fmi2_integer(model):
    for name in INTEGER_PARAMETERS:
        v = model.var(name)
        assert (v.causality, v.variability, v.type) == ("parameter", "fixed", "Integer"), name
        lo, hi, start = int(v.min), int(v.max), int(v.start)
        assert -2**31 <= lo <= start <= hi <= 2**31 - 1, f"{name}: [{lo}, {hi}] start {start}"
    assert (int(model.var("sensor.noise_seed").min), int(model.var("sensor.noise_seed").max)) == (0, 2**31 - 1)
    assert (int(model.var("motor.pole_pairs").min), int(model.var("motor.pole_pairs").max)) == (1, 16)


@pytest.mark.parametrize("name, value", [("motor.pole_pairs", 0), ("motor.pole_pairs", 17), ("sensor.noise_seed", -1)])
def test_integer_parameter_out_of_range_is_refused_with_a_message(model, name, value):
    """fmi2SetInteger outside [min, max] gives fmi2Error and a log message that names the
    variable, the value and its range; the value is not applied."""
    v = model.var(name)
    with Slave(model, "logged", capture_log=True) as s:
        s.s.setupExperiment(startTime=0.0)
        s.s.enterInitializationMode()
        with pytest.raises(Exception):
            s.set(name, value)
        messages = " | ".join(m for _, _, m in s.log)
        assert f"{name} = {value}" in messages and f"[{v.min}, {v.max}]" in messages, messages
        assert s.get(name) == int(v.start), "a refused value is not applied"


def test_builtin_command_is_an_enumeration_of_the_standard_commands(model):
    v = model.var(BUILTIN_COMMAND)
    assert (v.causality, v.variability, v.type) == ("parameter", "fixed", "Enumeration")
    items = [(i.name, int(i.value)) for i in v.declaredType.items]
    assert items == [("none", 0)] + [(name, k + 1) for k, name in enumerate(STANDARD_COMMANDS)]
    assert int(v.start) == 0, "default: no built-in command"
    assert "ignored" in v.description and "ol_step" in v.description


def test_builtin_command_that_is_no_item_is_refused_with_a_message(model):
    with Slave(model, "logged", capture_log=True) as s:
        s.s.setupExperiment(startTime=0.0)
        s.s.enterInitializationMode()
        with pytest.raises(Exception):
            s.set(BUILTIN_COMMAND, 6)
        messages = " | ".join(m for _, _, m in s.log)
        assert f"{BUILTIN_COMMAND} = 6" in messages and "0 none, 1 sine" in messages, messages
        assert s.get(BUILTIN_COMMAND) == 0


def test_one_solver_parameter_per_fmu(model):
    solver = [v.name for v in model.md.modelVariables if v.name.startswith("solver.")]
    assert solver == [SOLVER_STEP[model.key]]


def test_internal_step_described_alike_in_xml_and_html(model):
    """The XML description of the internal step is the HTML's, and it says what happens to a
    communication step that is not a multiple of it."""
    desc = model.var(SOLVER_STEP[model.key]).description
    assert "not a multiple" in desc and "shortened last internal step" in desc and "tc + hc" in desc, desc
    page = html.unescape((Path(model.unzipdir) / "documentation" / "index.html").read_text())
    assert desc in page
    assert "whole steps" not in page, "the HTML must not contradict the description"


def test_model_structure_declares_no_direct_feedthrough(model):
    """Every output is in <Outputs> and <InitialUnknowns> with empty dependencies and
    dependenciesKind (fmpy gives [] for an empty attribute, None for a missing one)."""
    for unknowns in (model.md.outputs, model.md.initialUnknowns):
        assert sorted(u.variable.name for u in unknowns) == sorted(model.all_outputs)
        for u in unknowns:
            assert u.dependencies == [] and u.dependenciesKind == [], u.variable.name


def test_outputs_do_not_change_when_inputs_are_set_after_a_step(model):
    """What the empty dependencies claim: at a communication point the outputs do not depend
    on the inputs; a new input acts only through the next step."""
    cmd = STANDARD_COMMANDS["cl_step"]
    with Slave(model) as s:
        s.init()
        s.run(cmd, 150)  # 5 ms into the step transient: every output is moving
        before = s.get_outputs()
        assert np.all(before != 0.0), dict(zip(model.outputs, before))
        for name, value in zip(INPUTS, (0.3, -50.0)):
            s.set(name, value)
        assert np.array_equal(s.get_outputs(), before)
        s.step()
        assert not np.array_equal(s.get_outputs(), before)


def test_description_header_names_copyright_and_the_generation_tool_version(model):
    version = tomllib.loads((REPO / "Cargo.toml").read_text())["workspace"]["package"]["version"]
    md = model.md
    assert md.copyright and "EMA prognostics" in md.copyright
    assert md.generationTool and re.search(rf"\b{re.escape(version)}\b", md.generationTool), md.generationTool
    assert md.version == version
