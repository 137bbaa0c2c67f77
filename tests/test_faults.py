"""Each fault parameter of the EMA changes its response in the physically expected direction
(paper section 5b-c), and a fault raised between two doStep calls takes effect from that step."""

import numpy as np
import pytest

from conftest import (
    COMM_STEP,
    FAULTS,
    Slave,
    band_peak,
    correlation_coefficient,
    mechanical_energy,
    rms,
    simulate,
    sine_periods,
    spectrum,
    standard_command,
    steady_ramp_window,
    window,
)

FRICTION = 4.0  # x nominal (the paper's "4 NC")
BACKLASH = 0.5e-3  # rad of total free play at the user
COIL_SHORT = 0.2  # fraction of shorted turns in one phase
ECCENTRICITY = 0.1  # static eccentricity ratio zeta


def fault_value(ema, name, wanted):
    """`wanted`, checked to lie inside the fault's declared range."""
    v = ema.var(name)
    assert float(v.min) <= wanted <= float(v.max), f"{name}={wanted} outside [{v.min}, {v.max}]"
    return wanted


# ---- friction ----------------------------------------------------------------------------


def test_friction_lowers_ramp_speed_and_raises_torque(ema):
    """More dry friction: at the speed limit the motor needs more torque, so more current,
    so less voltage is left against the back-EMF: the saturated speed drops (slightly,
    as the paper reports) and the motor torque rises."""
    cmd = standard_command("ramp")
    nom = steady_ramp_window(simulate(ema, cmd))
    flt = steady_ramp_window(simulate(ema, cmd, {"fault.friction_factor": fault_value(ema, "fault.friction_factor", FRICTION)}))
    v_n, v_f = nom["user.velocity"].mean(), flt["user.velocity"].mean()
    assert v_f < v_n * (1 - 1e-3), f"saturated speed: nominal {v_n:.5f}, 4xNC {v_f:.5f} rad/s"
    t_n, t_f = nom["motor.torque"].mean(), flt["motor.torque"].mean()
    assert t_f > 1.2 * t_n > 0, f"mean motor torque: nominal {t_n:.4f}, 4xNC {t_f:.4f} N.m"


def test_friction_raises_torque_and_current_under_sine(ema):
    """Same motion, more friction: more work dissipated by the motor over whole periods,
    higher RMS torque and higher RMS current reference."""
    cmd = standard_command("sine")
    nom = sine_periods(simulate(ema, cmd), cmd)
    flt = sine_periods(simulate(ema, cmd, {"fault.friction_factor": fault_value(ema, "fault.friction_factor", FRICTION)}), cmd)
    e_n, e_f = mechanical_energy(nom), mechanical_energy(flt)
    assert e_f > 1.5 * e_n > 0, f"motor work over the periods: nominal {e_n:.3e} J, 4xNC {e_f:.3e} J"
    for name in ("motor.torque", "control.current_reference"):
        r_n, r_f = rms(nom[name]), rms(flt[name])
        assert r_f > 1.01 * r_n, f"RMS {name}: nominal {r_n:.4g}, 4xNC {r_f:.4g}"


# ---- backlash ----------------------------------------------------------------------------


def test_backlash_adds_motor_user_position_difference(ema, gear_ratio):
    """Free play between reducer and surface: when the sine reverses, the motor crosses the
    gap alone, so the peak-to-peak of theta_M / tau - theta_U grows by at least about the
    backlash (more when the loop, closed on the surface position, hunts in the gap and the
    surface hits the gear), and grows with the backlash.

    Upper bound: the excess peak-to-peak is at most 4 times the free play. Measured 2.07 x
    (b/4) and 2.97 x (b); across b/4 .. 2b it stays within 2.1-3.1 x. A model that applied
    twice the free play gives 6.1 x and 4.4 x, so the bound catches it."""
    cmd = standard_command("sine")
    b1 = fault_value(ema, "fault.backlash", BACKLASH / 4)
    b2 = fault_value(ema, "fault.backlash", BACKLASH)

    def ptp_diff(params):
        res = sine_periods(simulate(ema, cmd, params), cmd)
        return float(np.ptp(res["motor.position"] / gear_ratio - res["user.position"]))

    p_n, p_1, p_2 = ptp_diff({}), ptp_diff({"fault.backlash": b1}), ptp_diff({"fault.backlash": b2})
    msg = f"ptp(theta_M/tau - theta_U): nominal {p_n:.3e}, backlash {b1:.1e}: {p_1:.3e}, {b2:.1e}: {p_2:.3e} rad"
    assert 0.5 * b1 < p_1 - p_n < 4.0 * b1, msg
    assert 0.5 * b2 < p_2 - p_n < 4.0 * b2, msg
    assert p_2 > p_1, msg


# ---- coil short ---------------------------------------------------------------------------


@pytest.mark.parametrize("phase", ["a", "b", "c"])
def test_coil_short_raises_current_for_same_torque(ema, phase):
    """Shorted turns lower that phase's back-EMF constant, hence its torque constant: the
    same motion needs more current per unit torque, and the current reference changes
    (its correlation coefficient against the nominal run moves away from 1)."""
    cmd = standard_command("sine")
    name = f"fault.coil_short_{phase}"
    nom = sine_periods(simulate(ema, cmd), cmd)
    flt = sine_periods(simulate(ema, cmd, {name: fault_value(ema, name, COIL_SHORT)}), cmd)
    k_n = rms(nom["control.current_reference"]) / rms(nom["motor.torque"])
    k_f = rms(flt["control.current_reference"]) / rms(flt["motor.torque"])
    assert k_f > 1.02 * k_n, f"RMS current/torque: nominal {k_n:.3f}, {name}={COIL_SHORT}: {k_f:.3f} A/(N.m)"
    c = correlation_coefficient(flt["control.current_reference"], nom["control.current_reference"])
    assert abs(1.0 - c) > 0.01, f"current-reference correlation coefficient C = {c:.4f}"


def test_coil_short_adds_third_harmonic_line(ema):
    """Under the ramp, a coil short makes the phases unequal: a line at f_M / 3 appears in
    the motor-velocity spectrum (paper Fig. 13)."""
    cmd = standard_command("ramp")
    f, a_n = spectrum(steady_ramp_window(simulate(ema, cmd))["motor.velocity"])
    f_m, _ = band_peak(f, a_n, 1000.0, 4500.0)
    flt = steady_ramp_window(simulate(ema, cmd, {"fault.coil_short_a": fault_value(ema, "fault.coil_short_a", 0.1)}))
    f2, a_f = spectrum(flt["motor.velocity"])
    lo, hi = f_m / 3 * 0.95, f_m / 3 * 1.05
    _, line_n = band_peak(f, a_n, lo, hi)
    _, line_f = band_peak(f2, a_f, lo, hi)
    assert line_f > 3 * line_n, f"f_M/3 line: nominal {line_n:.3g}, coil short {line_f:.3g} rad/s"


# ---- eccentricity ------------------------------------------------------------------------


def test_eccentricity_adds_fm6_line(ema):
    """Static eccentricity modulates the back-EMF constants with the electrical angle:
    under the ramp a line at f_M / 6 (~340 Hz) appears in the motor-velocity spectrum and
    is the dominant sub-harmonic (paper Fig. 14)."""
    cmd = standard_command("ramp")
    f, a_n = spectrum(steady_ramp_window(simulate(ema, cmd))["motor.velocity"])
    f_m, _ = band_peak(f, a_n, 1000.0, 4500.0)
    flt = steady_ramp_window(simulate(ema, cmd, {"fault.eccentricity": fault_value(ema, "fault.eccentricity", ECCENTRICITY)}))
    f2, a_f = spectrum(flt["motor.velocity"])
    lo, hi = f_m / 6 * 0.95, f_m / 6 * 1.05
    _, line_n = band_peak(f, a_n, lo, hi)
    _, line_f = band_peak(f2, a_f, lo, hi)
    assert line_f > 3 * line_n, f"f_M/6 line: nominal {line_n:.3g}, zeta={ECCENTRICITY}: {line_f:.3g} rad/s"
    f_dom, _ = band_peak(f2, a_f, f_m / 12, 0.4 * f_m)
    assert f_dom == pytest.approx(f_m / 6, rel=0.05), (
        f"dominant sub-harmonic at {f_dom:.0f} Hz, f_M/6 = {f_m / 6:.0f} Hz")


# ---- a fault raised in the middle of a run ----------------------------------------------

MID_RUN = {  # fault -> value raised at T_FAULT
    "fault.friction_factor": FRICTION,
    "fault.backlash": BACKLASH,
    "fault.coil_short_a": COIL_SHORT,
    "fault.coil_short_b": COIL_SHORT,
    "fault.coil_short_c": COIL_SHORT,
    "fault.eccentricity": ECCENTRICITY,
}
N_BEFORE = 300  # steps before the fault (30 ms: the ramp has reached the speed limit)
N_AFTER = 400  # 40 ms after it: 25 Hz resolution, enough to separate f_M/6, f_M/3, f_M


def _column(rows, fmu, name):
    return rows[:, list(fmu.outputs).index(name)]


def _subharmonic(fmu, rows, divisor):
    """Amplitude of the motor-velocity line at f_M / divisor (f_M found in the same rows)."""
    f, a = spectrum(_column(rows, fmu, "motor.velocity"))
    f_m, _ = band_peak(f, a, 1000.0, 4500.0)
    return band_peak(f, a, f_m / divisor * 0.95, f_m / divisor * 1.05)[1]


def _expect_direction(fmu, fault, value, before, after, reference, faulty):
    """The fault's effect on the 40 ms after it was raised, against the same steps of the
    reference run, in the direction the physics gives. The margins are below the measured
    effects (in brackets) and far above numerical noise (identical runs are bit-equal)."""
    col = lambda rows, n: _column(rows, fmu, n)
    if fault == "fault.friction_factor":
        # More dry friction at the speed limit: more torque, a little less speed
        # [torque x1.83, surface speed x0.984].
        t = col(faulty, "motor.torque").mean() / col(reference, "motor.torque").mean()
        v = col(faulty, "user.velocity").mean() / col(reference, "user.velocity").mean()
        assert t > 1.3 and v < 0.995, f"friction x{value}: torque x{t:.3f}, speed x{v:.5f}"
    elif fault == "fault.backlash":
        # The motor runs ahead until it takes up the wider play: theta_M/tau - theta_U grows
        # by half the added free play [0.96 of it over the last 10 ms]; twice the play
        # would give about 2.
        g = fmu.start("gear.ratio")
        sep = lambda rows: (col(rows, "motor.position") / g - col(rows, "user.position"))[-100:].mean()
        grown = (sep(faulty) - sep(reference)) / ((value - before) / 2)
        assert 0.5 < grown < 1.25, f"separation grew by {grown:.3f} x half the added play"
    elif fault.startswith("fault.coil_short"):
        # Unequal phases: a line at f_M/3 in the motor speed [x14.3, x16.4, x17.3 the
        # reference's line for phases a, b, c].
        r = _subharmonic(fmu, faulty, 3) / _subharmonic(fmu, reference, 3)
        assert r > 5, f"{fault}: f_M/3 line x{r:.1f}"
    elif fault == "fault.eccentricity":
        # Back-EMF modulated with the electrical angle: a line at f_M/6 [x28.7].
        r = _subharmonic(fmu, faulty, 6) / _subharmonic(fmu, reference, 6)
        assert r > 10, f"eccentricity: f_M/6 line x{r:.1f}"
    else:
        raise AssertionError(f"no expected direction for {fault}")


@pytest.mark.parametrize("fault", FAULTS)
def test_fault_raised_mid_run_takes_effect_from_that_step(ema, fault):
    """Two instances run the same ramp; in one, the fault parameter is set between two
    doStep calls.  Outputs are identical up to that point, differ from the very next step
    on, and move the way that fault moves them; the fault value reads back."""
    cmd = standard_command("ramp")
    value = fault_value(ema, fault, MID_RUN[fault])
    with Slave(ema, "reference") as ref, Slave(ema, "faulty") as flt:
        ref.init()
        flt.init()
        a0 = ref.run(cmd, N_BEFORE)
        b0 = flt.run(cmd, N_BEFORE)
        assert np.array_equal(a0, b0), "two identical runs differ before the fault"
        before = flt.get(fault)
        flt.set(fault, value)
        assert flt.get(fault) == value
        a1 = ref.run(cmd, N_AFTER)
        b1 = flt.run(cmd, N_AFTER)
    assert not np.array_equal(a1[0], b1[0]), f"{fault}={value} had no effect on the first step after it was set"
    _expect_direction(ema, fault, value, before, N_BEFORE, a1, b1)
