"""The standard commands of the paper (section 6) on both FMUs, driven through the
`command.position` input from an fmpy input signal, with assertions on the physics:
tracking (sine), saturation speed (high-slope ramp), the open-loop response (OL step)
and settling (closed-loop step); and the same commands built in (`command.builtin`), run
stand-alone with nothing connected."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import (
    BUILTIN_COMMAND,
    CLOSED_LOOP,
    COMM_STEP,
    STANDARD_COMMANDS,
    F_M_TARGET,
    PHASES,
    POLE_PAIRS,
    band_peak,
    harmonic,
    rms,
    simulate,
    sine_periods,
    spectrum,
    standard_command,
    steady_ramp_window,
    window,
)


def test_command_reaches_the_input(model):
    """The input signal arrives on command.position as built (sanity check of the harness):
    fmpy sets the input at the start of each step and records after it, so the value
    read back at t is the command of the previous communication point."""
    for name in ("sine", "ramp", "cl_step"):
        cmd = standard_command(name)
        res = simulate(model, cmd)
        t_set = np.maximum(res["time"] - COMM_STEP, 0.0)
        np.testing.assert_allclose(res["command.position"], cmd.value(t_set), atol=1e-9)


# ---- sine: 20 Hz, 1 mrad, closed loop ---------------------------------------------------


def test_sine_tracking(model, gear_ratio):
    """After one period of transient, the surface follows the 20 Hz, 1 mrad sine:
    amplitude within 0.5..1.5 of the command, lagging by 0..90 degrees, with little
    content other than the command frequency; the motor drives it through the gear."""
    cmd = standard_command("sine")
    res = sine_periods(simulate(model, cmd), cmd)
    t = res["time"]
    a_cmd, ph_cmd = harmonic(t, res["command.position"], cmd.freq)
    a_u, ph_u = harmonic(t, res["user.position"], cmd.freq)
    ratio = a_u / a_cmd
    lag = math.degrees((ph_cmd - ph_u) % (2 * math.pi))
    assert 0.5 <= ratio <= 1.5, f"amplitude ratio user/command = {ratio:.3f}"
    assert 0.0 <= lag <= 90.0, f"phase lag = {lag:.1f} deg"

    fitted = a_u * np.sin(2 * np.pi * cmd.freq * t + ph_u)
    residual = res["user.position"] - fitted
    residual = residual - residual.mean()
    assert rms(residual) < 0.25 * a_u / math.sqrt(2), (
        f"non-sinusoidal content {rms(residual):.2e} rad vs amplitude {a_u:.2e} rad")

    # the motor is the source: motor.position / gear ratio follows the surface
    a_m, _ = harmonic(t, res["motor.position"] / gear_ratio, cmd.freq)
    assert a_m == pytest.approx(a_u, rel=0.2), f"motor/ratio amplitude {a_m:.3e} vs user {a_u:.3e}"
    # velocity is the derivative of position: amplitude w * A
    a_v, _ = harmonic(t, res["user.velocity"], cmd.freq)
    assert a_v == pytest.approx(2 * np.pi * cmd.freq * a_u, rel=0.1)


# ---- high-slope ramp: 10 rad/s, closed loop ---------------------------------------------


def test_ramp_saturation_speed(model, gear_ratio):
    """10 rad/s is far beyond the actuator's speed limit: the surface moves at a constant
    saturated speed, well below the command slope; motor speed = gear ratio x surface speed;
    the controller demands its maximum current; the tracking error keeps growing."""
    cmd = standard_command("ramp")
    res = simulate(model, cmd)
    st = steady_ramp_window(res)
    v_u = st["user.velocity"]
    v_mean = float(v_u.mean())
    assert 0.0 < v_mean < 0.5 * cmd.amplitude, f"saturated user speed {v_mean:.3f} rad/s"
    assert np.std(v_u) < 0.05 * v_mean, f"speed not steady: std {np.std(v_u):.3g} mean {v_mean:.3g}"
    w_m = float(st["motor.velocity"].mean())
    assert w_m == pytest.approx(gear_ratio * v_mean, rel=0.01), "motor speed != ratio x user speed"
    # the speed limit: calibrated to f_M = 2 p n f_wM ~ 2040 Hz, i.e. w_M ~ 534 rad/s (+-10 %)
    w_target = 2 * np.pi * F_M_TARGET / (2 * POLE_PAIRS * PHASES)
    assert w_m == pytest.approx(w_target, rel=0.10), f"motor speed limit {w_m:.1f} rad/s"
    # the position demand is unreachable: the current reference sits at its limit
    i_max = model.start("control.current_max")
    i_ref = st["control.current_reference"]
    assert np.mean(np.abs(i_ref)) >= 0.95 * i_max, (
        f"mean |I_ref| {np.mean(np.abs(i_ref)):.2f} A, limit {i_max} A")
    err = st["command.position"] - st["user.position"]
    assert err[-1] > err[0] > 0.0, "the tracking error must grow under the saturated ramp"


def test_ramp_motor_velocity_fundamental(ema):
    """Spectrum of the motor velocity at the speed limit: the fundamental f_M sits at
    2 p n f_wM (paper eq. 7, p = 4, n = 3) and at about 2040 Hz (the paper's value, +-10 %)."""
    res = steady_ramp_window(simulate(ema, standard_command("ramp")))
    f, a = spectrum(res["motor.velocity"])
    f_m, _ = band_peak(f, a, 1000.0, 4500.0)
    f_wm = float(res["motor.velocity"].mean()) / (2 * np.pi)
    assert f_m / f_wm == pytest.approx(2 * POLE_PAIRS * PHASES, rel=0.05), (
        f"f_M = {f_m:.0f} Hz, f_wM = {f_wm:.1f} Hz, ratio {f_m / f_wm:.2f}")
    assert f_m == pytest.approx(F_M_TARGET, rel=0.10), f"f_M = {f_m:.0f} Hz"


# ---- open-loop step: 5 mrad, position feedback removed -----------------------------------


def test_open_loop_step_is_a_velocity_regime(model):
    """With control.closed_loop = false the position loop is open: the step becomes a
    constant speed demand, so the surface moves at a steady speed in the command's direction
    and never settles (unlike the closed-loop step of the same size)."""
    cmd = standard_command("ol_step")
    res = simulate(model, cmd)
    before = window(res, 0.0, cmd.t_start - 1e-4)
    assert np.max(np.abs(before["user.position"])) < 1e-5, "moved before the step"
    late = window(res, cmd.t_start + 0.6 * (cmd.t_end - cmd.t_start))
    v = late["user.velocity"]
    assert v.mean() > 0.0, "moves against the command"
    assert np.std(v) < 0.1 * v.mean(), f"speed not steady: std {np.std(v):.3g}, mean {v.mean():.3g}"
    assert np.all(np.diff(late["user.position"]) >= -1e-9), "position not monotonic"
    travelled = late["user.position"][-1] - late["user.position"][0]
    assert travelled > 0.2 * cmd.amplitude, f"travelled only {travelled:.2e} rad"

    closed = window(simulate(model, cmd.replace(closed_loop=True)), late["time"][0])
    assert v.mean() > 10 * np.mean(np.abs(closed["user.velocity"])), (
        "the open-loop response must keep moving where the closed loop has settled")


def test_open_loop_step_is_symmetric(model):
    """A negative open-loop step gives the mirror response (friction is symmetric)."""
    cmd = standard_command("ol_step")
    pos = window(simulate(model, cmd), 0.05)
    neg = window(simulate(model, cmd.replace(amplitude=-cmd.amplitude)), 0.05)
    v_pos, v_neg = pos["user.velocity"].mean(), neg["user.velocity"].mean()
    assert v_neg == pytest.approx(-v_pos, rel=0.05), f"+step {v_pos:.4f} rad/s, -step {v_neg:.4f} rad/s"


# ---- closed-loop step: 5 mrad --------------------------------------------------------------


def test_closed_loop_step_settles(model):
    """The closed-loop step is at rest before the command, rises to 90 % within 80 ms (most
    of the 50 mrad at the ~1.07 rad/s speed limit),
    overshoots by less than 30 %, and settles within 5 % of the command (the friction
    dead zone allows a small steady error) with the surface at rest."""
    cmd = standard_command("cl_step")
    res = simulate(model, cmd)
    a = cmd.amplitude
    before = window(res, 0.0, cmd.t_start - 1e-4)
    assert np.max(np.abs(before["user.position"])) < 1e-5, "moved before the step"
    after = window(res, cmd.t_start)
    x = after["user.position"]
    t90 = after["time"][np.argmax(x >= 0.9 * a)] - cmd.t_start
    assert np.any(x >= 0.9 * a) and t90 <= 0.08, f"rise time to 90 %: {t90:.4f} s"
    overshoot = (x.max() - a) / a
    assert overshoot < 0.30, f"overshoot {100 * overshoot:.1f} %"
    tail = window(res, cmd.t_start + 0.7 * (cmd.t_end - cmd.t_start))
    err = np.max(np.abs(tail["user.position"] - a))
    assert err < 0.05 * a, f"not settled: max error {err:.2e} rad over the last 30 %"
    assert np.max(np.abs(tail["user.velocity"])) < 0.01, "surface still moving at the end"


def test_closed_loop_step_holds_a_load(model, gear_ratio):
    """An aerodynamic load on the surface (positive opposes positive motion): once settled,
    the motor holds it with T_M = T_load / tau (within the static-friction band) and the
    position droops in the load's direction (proportional position loop)."""
    cmd = standard_command("cl_step")
    load = 300.0  # N.m at the surface
    t_max = model.start("motor.torque_max")
    band = (model.start("motor.friction_static") + model.start("user.friction_static")) * t_max
    settled = {}
    for sign in (+1, -1):
        w = window(simulate(model, cmd, load_torque=sign * load), cmd.t_start + 0.7 * (cmd.t_end - cmd.t_start))
        t_m = float(w["motor.torque"].mean())
        assert abs(t_m - sign * load / gear_ratio) < band + 0.02 * load / gear_ratio, (
            f"load {sign * load} N.m: motor torque {t_m:.4f} N.m, expected {sign * load / gear_ratio:.4f}")
        settled[sign] = float(w["user.position"].mean())
        assert abs(settled[sign] - cmd.amplitude) < 0.05 * cmd.amplitude
    assert settled[+1] < settled[-1], f"droop: +load {settled[+1]:.6f} rad, -load {settled[-1]:.6f} rad"


# ---- very-low-slope ramp: stick-slip ------------------------------------------------------


def test_slow_ramp_stick_slip(ema):
    """At 2e-4 rad/s the dry friction of the EMA makes the surface stick (at rest most of
    the time) and slip (bursts well above the command slope), while following the ramp on
    average (paper section 5a, Fig. 12)."""
    cmd = standard_command("slow_ramp")
    res = simulate(ema, cmd)
    late = window(res, 0.1)
    v = late["user.velocity"]
    stuck = float(np.mean(np.abs(v) < 0.01 * cmd.amplitude))
    assert stuck > 0.3, f"at rest only {100 * stuck:.0f} % of the time"
    assert v.max() > 5 * cmd.amplitude, f"no slip burst: max velocity {v.max():.2e} rad/s"
    err = abs(res["user.position"][-1] - res["command.position"][-1])
    assert err < 0.2 * res["command.position"][-1], f"does not follow the ramp: error {err:.2e} rad"


def test_slow_ramp_monitor_moves_smoothly(monitor):
    """The monitor has no friction: it follows the slow ramp smoothly, no stick-slip."""
    cmd = standard_command("slow_ramp")
    v = window(simulate(monitor, cmd), 0.25)["user.velocity"]
    assert np.all(np.abs(v - cmd.amplitude) < 0.1 * cmd.amplitude), (
        f"monitor velocity in [{v.min():.3e}, {v.max():.3e}] rad/s, slope {cmd.amplitude:.1e}")


# ---- the same commands built in: a stand-alone run with nothing connected --------------------


def run_standalone(fmu, cmd, input_signal=None) -> np.ndarray:
    """fmpy simulate_fmu with only `command.builtin` set (no input, control.closed_loop left at
    its default), as a GUI user would run the FMU."""
    return simulate_fmu(fmu.unzipdir, model_description=fmu.md, start_time=0.0, stop_time=cmd.t_end,
                        output_interval=COMM_STEP, input=input_signal,
                        start_values={BUILTIN_COMMAND: fmu.builtin_value(cmd.name)}, output=fmu.outputs)


def test_without_a_builtin_command_a_standalone_run_stays_at_rest(model):
    """What command.builtin fixes: with no input wired and none selected, nothing moves."""
    res = simulate_fmu(model.unzipdir, model_description=model.md, start_time=0.0, stop_time=0.05,
                       output_interval=COMM_STEP, output=model.outputs)
    assert all(np.all(res[o] == 0.0) for o in model.outputs)


@pytest.mark.parametrize("name", list(STANDARD_COMMANDS))
def test_builtin_command_moves_the_actuator_as_the_input_command_does(model, name):
    """A stand-alone run of each built-in command moves the surface and follows the run with
    the same command supplied through command.position (and control.closed_loop set as the
    command needs: the built-in ol_step brings the open loop itself).

    Tolerance: the model's own sensitivity to a last-digit change of the command, measured in
    the test by a second wired run with every command sample moved by one ulp
    (np.nextafter): the built-in command computes its samples with libm (the same bits on
    every platform) and fmpy's signal with numpy, so they differ in the last digit, and the
    EMA's relay chatter amplifies that exactly as it amplifies the nudge. Measured (relative
    to the peak): EMA sine 4.2e-3 against a nudge sensitivity of 4.6e-3; ol_step 7.6e-6
    against 8.2e-6; slow_ramp 2.6e-6 against 2.4e-6; ramp and cl_step, and every monitor run,
    equal to rounding (<= 3e-16). The bound is twice the nudge sensitivity plus 1e-12 of the
    peak; a wrong amplitude, start time or loop setting is off by far more."""
    cmd = standard_command(name)
    alone = run_standalone(model, cmd)
    wired = simulate(model, cmd)
    assert len(alone) == len(wired)
    peak = np.max(np.abs(wired["user.position"]))
    assert np.max(np.abs(alone["user.position"])) > 0.9 * peak > 0.0, "the surface moves"
    nudged_signal = cmd.signal()
    nudged_signal["command.position"] = np.nextafter(nudged_signal["command.position"], np.inf)
    nudged = simulate_fmu(model.unzipdir, model_description=model.md, start_time=0.0, stop_time=cmd.t_end,
                          output_interval=COMM_STEP, input=nudged_signal,
                          start_values={CLOSED_LOOP: cmd.closed_loop}, output=model.outputs)
    for o in ("user.position", "motor.position"):
        scale = np.max(np.abs(wired[o]))
        noise = np.max(np.abs(nudged[o] - wired[o]))
        np.testing.assert_allclose(alone[o], wired[o], rtol=0, atol=2.0 * noise + 1e-12 * scale, err_msg=o)


def test_builtin_command_ignores_the_input_command(ema):
    """With a built-in command selected, a signal on command.position changes nothing."""
    cmd = standard_command("ramp")
    other = standard_command("sine").replace(t_end=cmd.t_end).signal()
    alone = run_standalone(ema, cmd)
    with_signal = run_standalone(ema, cmd, input_signal=other)
    for o in ema.outputs:
        assert np.array_equal(alone[o], with_signal[o]), o
