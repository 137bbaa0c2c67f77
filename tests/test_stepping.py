"""Communication steps and electrical consistency.

- The FMUs declare canHandleVariableCommunicationStepSize: the mechanical state at a given
  time does not depend on how the importer cut the run into communication steps (the models
  take whole internal steps; the command is held constant here).
- Phase currents of the EMA sum to zero (star connection, paper eqs. 4-5), and with a
  settled load the motor torque is 2 K_e I (two conducting phases on the flat part of their
  trapezoid); the monitor's single-phase equivalent has the same torque constant.
"""

import numpy as np
import pytest

from conftest import COMM_STEP, Slave, simulate, standard_command, window

MECHANICAL = ("user.position", "user.velocity", "motor.position", "motor.velocity")
COMMAND = 0.02  # rad, held constant from t = 0


def mechanical_at(fmu, steps_in_units):
    """Run with communication steps of the given lengths (in units of COMM_STEP);
    returns {time index: mechanical outputs} after each step."""
    out = {}
    with Slave(fmu) as s:
        s.init()
        s.set("command.position", COMMAND)
        n = 0
        for k in steps_in_units:
            s.s.doStep(currentCommunicationPoint=n * COMM_STEP, communicationStepSize=k * COMM_STEP)
            n += k
            out[n] = np.array([s.get(name) for name in MECHANICAL])
    return out


def test_variable_communication_steps_give_the_same_motion(model):
    uniform = mechanical_at(model, [1] * 600)
    varied = mechanical_at(model, [1, 2, 5, 10, 3, 7, 20, 1, 50, 1] * 6)
    assert max(varied) == 600
    for n, y in varied.items():
        np.testing.assert_allclose(y, uniform[n], rtol=1e-9, atol=1e-12,
                                   err_msg=f"t = {n * COMM_STEP:.4f} s: depends on the communication steps")
    assert abs(uniform[600][0] - COMMAND) < 0.1 * COMMAND, "the run must have moved to the command"


def test_one_long_step_equals_many_short_ones(model):
    short = mechanical_at(model, [1] * 500)
    long = mechanical_at(model, [500])
    np.testing.assert_allclose(long[500], short[500], rtol=1e-9, atol=1e-12)


def test_phase_currents_sum_to_zero(ema):
    res = simulate(ema, standard_command("sine"))
    total = res["motor.current_a"] + res["motor.current_b"] + res["motor.current_c"]
    peak = np.max(np.abs(res["motor.current_a"]))
    assert peak > 0.1, "no current flowed: the check would be vacuous"
    assert np.max(np.abs(total)) < 1e-9 * max(1.0, peak)


def test_torque_constant_under_a_held_load(model):
    """Surface held at the step command against 300 N.m: T_M = 2 K_e x (conducting current)."""
    cmd = standard_command("cl_step")
    w = window(simulate(model, cmd, load_torque=300.0), cmd.t_start + 0.7 * (cmd.t_end - cmd.t_start))
    if model.key == "ema":
        i = np.max(np.abs(np.vstack([w["motor.current_a"], w["motor.current_b"], w["motor.current_c"]])), axis=0)
    else:
        i = np.abs(w["motor.current"])
    k_t = float(w["motor.torque"].mean() / i.mean())
    k_ref = 2 * model.start("motor.back_emf_constant")
    assert k_t == pytest.approx(k_ref, rel=0.05), f"torque constant {k_t:.4f} N.m/A, 2 K_e = {k_ref:.4f}"
