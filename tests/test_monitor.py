"""The monitor (the paper's ideal, single-phase-equivalent model) follows the nominal EMA.

Stated tolerances (nominal EMA = x_T, monitor = x_M, paper eq. 2 for C):
- sine:       user position  C within 1 +- 0.10, RMS difference < 20 % of the EMA's RMS;
- CL step:    user position  C within 1 +- 0.05, final positions within 5 % of the step;
- ramp:       saturated user speed within 5 %, user velocity C within 1 +- 0.05.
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
    assert c == pytest.approx(1.0, abs=0.10), f"C(user.position) = {c:.4f}"
    diff = rms(x_t - x_m) / rms(x_t)
    assert diff < 0.20, f"RMS difference {100 * diff:.1f} % of the EMA's RMS"


def test_monitor_follows_ema_closed_loop_step(ema, monitor):
    cmd, e, m = pair(ema, monitor, "cl_step")
    c = correlation_coefficient(e["user.position"], m["user.position"])
    assert c == pytest.approx(1.0, abs=0.05), f"C(user.position) = {c:.4f}"
    d_end = abs(e["user.position"][-1] - m["user.position"][-1])
    assert d_end < 0.05 * cmd.amplitude, f"final positions differ by {d_end:.2e} rad"


def test_monitor_follows_ema_ramp(ema, monitor):
    _, e, m = pair(ema, monitor, "ramp")
    v_e = steady_ramp_window(e)["user.velocity"].mean()
    v_m = steady_ramp_window(m)["user.velocity"].mean()
    assert v_m == pytest.approx(v_e, rel=0.05), f"saturated speed: EMA {v_e:.4f}, monitor {v_m:.4f} rad/s"
    c = correlation_coefficient(e["user.velocity"], m["user.velocity"])
    assert c == pytest.approx(1.0, abs=0.05), f"C(user.velocity) = {c:.4f}"

