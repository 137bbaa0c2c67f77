"""The monitor (the paper's ideal, single-phase-equivalent model) follows the nominal EMA.

Each bound sits at about twice the measured model-to-model difference (nominal EMA = x_T,
monitor = x_M, paper eq. 2 for C; both models are deterministic, so the figures repeat to
the bit), so a change to either model that moves them by as much again fails:
- sine:     user position C 0.9882 (|1 - C| < 0.02), RMS difference 3.41 % (< 5 %);
- CL step:  user position C 1.0054 (|1 - C| < 0.01), final positions 2.7e-5 of the step
            apart (< 1e-4); motor torque C 0.9980 (|1 - C| < 0.004);
- ramp:     saturated user speed 1.53 % above the EMA's (< 2.5 %), user velocity C 1.0175
            (|1 - C| < 0.03).
The motor-torque C of the step is the one figure that sees the monitor's electrical model:
its equivalent resistance 1.5 x too large gives |1 - C| = 0.0071, 0.75 x gives 0.0052 (the
positions and speeds move by less than 0.2 % either way, as the current loop hides R).
"""

import pytest

from conftest import (
    correlation_coefficient,
    rms,
    simulate,
    sine_periods,
    standard_command,
    steady_ramp_window,
)


def pair(ema, monitor, name):
    cmd = standard_command(name)
    return cmd, simulate(ema, cmd), simulate(monitor, cmd)


def test_monitor_follows_ema_sine(ema, monitor):
    cmd, e, m = pair(ema, monitor, "sine")
    e, m = sine_periods(e, cmd), sine_periods(m, cmd)
    x_t, x_m = e["user.position"], m["user.position"]
    c = correlation_coefficient(x_t, x_m)
    assert c == pytest.approx(1.0, abs=0.02), f"C(user.position) = {c:.4f}"
    diff = rms(x_t - x_m) / rms(x_t)
    assert diff < 0.05, f"RMS difference {100 * diff:.2f} % of the EMA's RMS"


def test_monitor_follows_ema_closed_loop_step(ema, monitor):
    cmd, e, m = pair(ema, monitor, "cl_step")
    c = correlation_coefficient(e["user.position"], m["user.position"])
    assert c == pytest.approx(1.0, abs=0.01), f"C(user.position) = {c:.4f}"
    d_end = abs(e["user.position"][-1] - m["user.position"][-1])
    assert d_end < 1e-4 * cmd.amplitude, f"final positions differ by {d_end:.2e} rad"
    c_t = correlation_coefficient(e["motor.torque"], m["motor.torque"])
    assert c_t == pytest.approx(1.0, abs=0.004), f"C(motor.torque) = {c_t:.4f}"


def test_monitor_follows_ema_ramp(ema, monitor):
    _, e, m = pair(ema, monitor, "ramp")
    v_e = steady_ramp_window(e)["user.velocity"].mean()
    v_m = steady_ramp_window(m)["user.velocity"].mean()
    assert v_m == pytest.approx(v_e, rel=0.025), f"saturated speed: EMA {v_e:.4f}, monitor {v_m:.4f} rad/s"
    c = correlation_coefficient(e["user.velocity"], m["user.velocity"])
    assert c == pytest.approx(1.0, abs=0.03), f"C(user.velocity) = {c:.4f}"

