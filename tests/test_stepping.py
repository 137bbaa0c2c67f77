"""Communication steps and electrical consistency.

- The FMUs declare canHandleVariableCommunicationStepSize: the mechanical state at a given
  time does not depend on how the importer cut the run into communication steps (the command
  is held constant here). The discrete parts act on the internal grid only and a step ending
  between grid points shows a preview, so even steps of 1e-7 s, far below the internal step,
  give the bits of the uniform run at the points both share, currents included.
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


def state_outputs(fmu):
    return MECHANICAL + (("motor.current_a", "motor.current_b", "motor.current_c") if fmu.key == "ema" else ("motor.current",))


def test_sub_grid_steps_give_the_bits_of_the_uniform_run(model):
    names = state_outputs(model)
    n_points = 20  # 2 ms of COMM_STEP
    uniform = {}
    with Slave(model) as s:
        s.init()
        s.set("command.position", COMMAND)
        for n in range(1, n_points + 1):
            s.step()
            uniform[n] = [s.get(k) for k in names]
    fine_step = 1e-7
    per_point = round(COMM_STEP / fine_step)
    with Slave(model) as s:
        s.init()
        s.set("command.position", COMMAND)
        t = 0.0
        for n in range(1, n_points + 1):
            for _ in range(per_point):
                s.s.doStep(currentCommunicationPoint=t, communicationStepSize=fine_step)
                t += fine_step  # as a host accumulates its time
            fine = [s.get(k) for k in names]
            assert fine == uniform[n], f"t = {n * COMM_STEP:.4f} s: 1e-7 s steps differ from {COMM_STEP} s steps"
    assert abs(uniform[n_points][3]) > 1.0, "the motor must be running: the comparison would be vacuous"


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
