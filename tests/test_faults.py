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
# A coil short's loops set in with a transient (the motor speed first drops by about 27 rad/s,
# then settles 12 rad/s above the reference in about 20 ms): its lines are read over the
# 40 ms from 20 ms after the fault.
N_SETTLE = 200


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
    if fault.startswith("fault.coil_short"):
        reference, faulty = reference[N_SETTLE:], faulty[N_SETTLE:]
    else:
        reference, faulty = reference[:N_AFTER], faulty[:N_AFTER]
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
        # Unequal phases: a line at f_M/3 in the motor speed [x23.3, x17.0, x15.9 the
        # reference's line for phases a, b, c, 20-60 ms after the short; over the first 40 ms
        # the onset transient leaves x17.1, x12.6, x3.0, depending on the electrical angle at
        # the onset; x14.3, x16.4, x17.3 before the shorted turns were a loop of their own].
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
        a1 = ref.run(cmd, N_SETTLE + N_AFTER)
        b1 = flt.run(cmd, N_SETTLE + N_AFTER)
    assert not np.array_equal(a1[0], b1[0]), f"{fault}={value} had no effect on the first step after it was set"
    _expect_direction(ema, fault, value, before, N_BEFORE, a1, b1)


RATES = (
    "fault.friction_rate",
    "fault.backlash_rate",
    "fault.coil_short_a_rate",
    "fault.coil_short_b_rate",
    "fault.coil_short_c_rate",
    "fault.eccentricity_rate",
)


def test_each_fault_has_a_tunable_rate_defaulting_to_zero(ema):
    """The rates follow the fault table: one per fault, tunable, start 0, its unit the fault's
    per second."""
    for fault, rate in zip(FAULTS, RATES):
        v = ema.var(rate)
        assert v.causality == "parameter" and v.variability == "tunable", rate
        assert float(v.start) == 0.0, rate
        unit = "rad/s" if fault == "fault.backlash" else "1/s"
        assert (v.unit or v.declaredType.unit) == unit, rate
        assert fault in v.description, f"{rate} names its fault"


def test_a_friction_rate_grows_the_friction_during_the_run(ema):
    """Friction 1 growing at 2.5 / s: at 2 s it is 6. Over the ramp's last 10 ms at 0.19-0.2 s
    (friction about 1.48) the torque is up on the reference run's, and below that of a run
    at friction 1.5 held from the start [measured x1.258 and x0.987]; rate 0 changes no bit."""
    cmd = standard_command("ramp")
    n = 2000  # 0.2 s
    runs = {}
    for name, params in {
        "reference": {},
        "zero_rate": {"fault.friction_rate": 0.0},
        "growing": {"fault.friction_rate": 2.5},
        "held_1.5": {"fault.friction_factor": 1.5},
    }.items():
        with Slave(ema, name) as s:
            s.init(params)
            runs[name] = s.run(cmd, n)
            if name == "growing":
                assert s.get("fault.friction_factor") == 1.0 and s.get("fault.friction_rate") == 2.5
    assert np.array_equal(runs["reference"], runs["zero_rate"])
    tq = {k: _column(r, ema, "motor.torque")[-100:].mean() for k, r in runs.items()}
    grown, held = tq["growing"] / tq["reference"], tq["growing"] / tq["held_1.5"]
    assert grown > 1.1 and held < 1.0, f"torque x{grown:.3f} on nominal, x{held:.3f} on friction 1.5"


def test_a_coil_short_circulates_a_current_that_brakes_and_heats(ema):
    """Under the ramp, a 5 % short in phase b: its loop carries a current (phase a's loop
    none), brakes the motor on average and heats [the physics measures 10.6 A RMS, -0.020 N.m
    and 11.9 W at 540 rad/s for the same short in phase a]; without a short every loop output
    stays 0. Bounds: a factor of about 2 around those figures."""
    cmd = standard_command("ramp")
    loop = ("motor.short_current_a", "motor.short_current_b", "motor.short_torque", "motor.short_heat_power")
    with Slave(ema, "short") as s:
        s.init({"fault.coil_short_b": 0.05})
        samples = []
        for _ in range(4000):  # 0.4 s, read from 0.1 s on (the speed limit)
            s.step(float(cmd.value(s.t)))
            samples.append([s.get(n) for n in loop])
        energy = s.get("motor.short_heat_energy")
    x = np.array(samples)[1000:]
    i_rms = np.sqrt((x[:, 1] ** 2).mean())
    assert np.all(x[:, 0] == 0.0), "phase a has no short, no loop"
    assert 5.0 < i_rms < 20.0, f"loop current {i_rms:.2f} A RMS"
    assert -0.04 < x[:, 2].mean() < -0.01, f"braking torque {x[:, 2].mean():.4f} N.m"
    assert 6.0 < x[:, 3].mean() < 24.0, f"heat {x[:, 3].mean():.2f} W"
    # The energy is the heat power's integral: about its mean over the run's 0.4 s.
    assert 0.5 * x[:, 3].mean() * 0.3 < energy < 2.0 * x[:, 3].mean() * 0.4, f"{energy} J"
    with Slave(ema, "healthy") as h:
        h.init()
        h.run(cmd, 400)
        names = loop + ("motor.short_current_c", "motor.short_heat_energy")
        assert all(h.get(n) == 0.0 for n in names)
