"""The paper's prognostic indicators, computed here from fmpy runs of both FMUs: the
correlation coefficient C (eq. 2, x_T = EMA, x_M = monitor) and the motor-velocity
spectrum move monotonically with the fault level (paper sections 5b-c), which is what makes
them usable for fault maps."""

import numpy as np

from conftest import (
    band_peak,
    correlation_coefficient,
    simulate,
    sine_periods,
    spectrum,
    standard_command,
    steady_ramp_window,
)

FRICTION_LEVELS = (1.0, 2.0, 4.0, 8.0)  # x nominal
COIL_LEVELS = (0.0, 0.05, 0.1, 0.2)  # shorted fraction of phase a


def strictly_decreasing(xs):
    return all(b < a for a, b in zip(xs, xs[1:]))


def c_sine(ema, monitor, name, params):
    cmd = standard_command("sine")
    e = sine_periods(simulate(ema, cmd, params), cmd)
    m = sine_periods(simulate(monitor, cmd), cmd)
    return correlation_coefficient(e[name], m[name])


def test_friction_lowers_torque_and_current_correlation_under_sine(ema, monitor):
    """Sine: C of motor torque and of current reference decrease monotonically with friction
    (the higher torque needed to follow the command)."""
    for name in ("motor.torque", "control.current_reference"):
        cs = [c_sine(ema, monitor, name, {"fault.friction_factor": f}) for f in FRICTION_LEVELS]
        assert strictly_decreasing(cs), f"C({name}) at friction {FRICTION_LEVELS}: {np.round(cs, 4)}"
        assert cs[0] - cs[-1] > 0.1, f"C({name}) hardly moves: {np.round(cs, 4)}"


def test_coil_short_lowers_current_reference_correlation_under_sine(ema, monitor):
    """Sine: C of the current reference decreases monotonically with the coil short."""
    cs = [c_sine(ema, monitor, "control.current_reference", {"fault.coil_short_a": k}) for k in COIL_LEVELS]
    assert strictly_decreasing(cs), f"C(current reference) at coil short {COIL_LEVELS}: {np.round(cs, 4)}"


def test_friction_trends_under_ramp(ema, monitor):
    """High-slope ramp: C of the motor torque decreases monotonically with friction; the
    motor-velocity fundamental f_M slightly decreases (lower speed) while its amplitude
    increases (paper 5b, item 1)."""
    cmd = standard_command("ramp")
    m = steady_ramp_window(simulate(monitor, cmd))
    cs, fs, amps = [], [], []
    for f in FRICTION_LEVELS:
        e = steady_ramp_window(simulate(ema, cmd, {"fault.friction_factor": f}))
        cs.append(correlation_coefficient(e["motor.torque"], m["motor.torque"]))
        freq, amp = spectrum(e["motor.velocity"])
        f_m, a_m = band_peak(freq, amp, 1000.0, 4500.0)
        fs.append(f_m)
        amps.append(a_m)
    assert strictly_decreasing(cs), f"C(motor.torque) at friction {FRICTION_LEVELS}: {np.round(cs, 4)}"
    assert strictly_decreasing(fs), f"f_M at friction {FRICTION_LEVELS}: {np.round(fs, 1)} Hz"
    assert fs[-1] > 0.85 * fs[0], f"f_M should decrease only slightly: {np.round(fs, 1)} Hz"
    assert strictly_decreasing([-a for a in amps]), f"f_M amplitude at friction {FRICTION_LEVELS}: {amps}"
