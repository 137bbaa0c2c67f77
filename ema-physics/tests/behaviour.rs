//! Nominal behaviours of the paper's section 5a, the fault effects of sections 5b-5c, the
//! monitor's tracking, numerical accuracy, long runs, state save/restore and error handling.
//! Simulated durations are kept short (the standard commands last 0.15-0.5 s) so the whole
//! suite runs in seconds in release.

use ema_physics::sim::{dft_amplitude, peak_frequency, rms_relative_error, run, run_standard, Trace};
use ema_physics::*;

const DT: f64 = 1e-5;

fn ema() -> Ema {
    Ema::new(Params::reference()).unwrap()
}

fn ema_with(faults: &[(Fault, f64)]) -> Ema {
    let mut e = ema();
    for &(f, v) in faults {
        e.set_fault(f, v).unwrap();
    }
    e
}

fn window(x: &[f64], t0: f64, t1: f64) -> &[f64] {
    &x[(t0 / DT) as usize..((t1 / DT) as usize).min(x.len())]
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The paper's correlation coefficient C = int(x_T x_M) / int(x_T^2).
fn correlation(xt: &[f64], xm: &[f64]) -> f64 {
    let n = xt.len().min(xm.len());
    let a: f64 = (0..n).map(|k| xt[k] * xm[k]).sum();
    let b: f64 = (0..n).map(|k| xt[k] * xt[k]).sum();
    a / b
}

/// Motor-velocity spectrum fundamental under the high-slope ramp, over the saturated-speed
/// window 0.1-0.4 s (3.3 Hz resolution), searched around 2 kHz.
fn ramp_fundamental(tr: &Trace) -> (f64, f64) {
    let w = tr.signal(3);
    peak_frequency(window(&w, 0.1, 0.4), DT, 1500.0, 2600.0, 0.5)
}

#[test]
fn calibration_ramp_fundamental_is_2040_hz() {
    let tr = run_standard(&mut ema(), StandardCommand::Ramp);
    let (f, amp) = ramp_fundamental(&tr);
    let w = mean(window(&tr.signal(3), 0.1, 0.4));
    let f_model = 2.0 * 4.0 * 3.0 * w / (2.0 * std::f64::consts::PI);
    println!(
        "ramp: fundamental {f:.1} Hz (amplitude {amp:.4} rad/s), mean \
        speed {w:.2} rad/s -> 2 p n f_wM = {f_model:.1} Hz"
    );
    assert!((f / 2040.0 - 1.0).abs() < 0.03, "fundamental {f} Hz");
    assert!((f / f_model - 1.0).abs() < 0.01, "eq. 7: f_M = 2 p n f_wM ({f} vs {f_model})");
}

#[test]
fn ramp_runs_at_the_speed_limit_with_saturated_current() {
    let p = Params::reference();
    let tr = run_standard(&mut ema(), StandardCommand::Ramp);
    let ws = tr.signal(3);
    let w = window(&ws, 0.1, 0.4);
    let m = mean(w);
    let sd = (w.iter().map(|v| (v - m).powi(2)).sum::<f64>() / w.len() as f64).sqrt();
    let no_load = p.supply_voltage / (2.0 * p.back_emf_constant);
    assert!(m > 0.9 * no_load && m < no_load, "speed limit {m} vs V_dc / 2K_e = {no_load}");
    assert!(sd < 0.01 * m, "steady: ripple {sd}");
    // The reference current is saturated the whole time (so C of I_ref is 1 under the ramp).
    assert!(window(&tr.signal(5), 0.1, 0.4).iter().all(|i| (*i - p.current_max).abs() < 1e-9));
    // The surface falls behind the 10 rad/s command ever more and stays off its stop.
    let (t1, t2) = (10_000, 39_000);
    let cmd = StandardCommand::Ramp.command();
    let e1 = cmd.value(tr.t[t1]) - tr.y[t1].user_position;
    let e2 = cmd.value(tr.t[t2]) - tr.y[t2].user_position;
    assert!(e2 > e1 && e1 > 0.0);
    assert!(tr.y.last().unwrap().user_position < p.stop_max - 0.05);
}

#[test]
fn no_load_speed_is_supply_over_line_back_emf_constant() {
    let mut p = Params::reference();
    p.motor_damping = 0.0;
    p.user_damping = 0.0;
    let mut e = Ema::new(p.clone()).unwrap();
    e.set_fault(Fault::FrictionFactor, 0.0).unwrap();
    e.set_closed_loop(false);
    let tr = run(&mut e, &Command::Step { amplitude: 0.02, start: 0.0 }, 0.0, 0.25, DT);
    let w = mean(window(&tr.signal(3), 0.15, 0.25));
    let no_load = p.supply_voltage / (2.0 * p.back_emf_constant);
    println!("no-load speed {w:.2} rad/s, V_dc / (2 K_e) = {no_load:.2}");
    // Commutation dips keep it slightly below the ideal value.
    assert!((w / no_load - 1.0).abs() < 0.03, "{w} vs {no_load}");
}

#[test]
fn closed_loop_step_transient_saturations_and_friction_error() {
    let p = Params::reference();
    let tr = run_standard(&mut ema(), StandardCommand::ClStep);
    let target = 0.05;
    let x = tr.signal(0);
    let peak = x.iter().cloned().fold(f64::MIN, f64::max);
    let overshoot = (peak - target) / target;
    let iref = tr.signal(5);
    let w = tr.signal(3);
    let wmax = w.iter().cloned().fold(f64::MIN, f64::max);
    let last = tr.y.last().unwrap();
    let err = target - last.user_position;
    println!("cl_step: overshoot {:.2} %, max speed {wmax:.1} rad/s, final error {err:.3e} rad", 100.0 * overshoot);
    // Transient with a moderate overshoot, then settled at rest.
    assert!(overshoot > 0.0 && overshoot < 0.2);
    assert!(window(&tr.signal(1), 0.17, 0.2).iter().all(|v| *v == 0.0), "stuck by friction at the end");
    // Saturations: reference current at +-I_max and the speed limit during the travel.
    assert!(iref.iter().any(|i| (*i - p.current_max).abs() < 1e-9));
    assert!(iref.iter().any(|i| (*i + p.current_max).abs() < 1e-9));
    assert!(wmax > 0.9 * p.supply_voltage / (2.0 * p.back_emf_constant));
    // Friction position error: not zero, and within what the static friction plus the relay
    // band can hold against the loop gain.
    let tmax_user = p.torque_max * p.gear_ratio;
    let t_static = p.motor_friction_static * p.torque_max + p.user_friction_static * tmax_user / p.gear_ratio;
    let gain = p.speed_gain * p.position_gain * p.gear_ratio;
    let bound = (t_static / (2.0 * p.back_emf_constant) + p.hysteresis) / gain + Fault::Backlash.nominal();
    assert!(err.abs() > 0.0 && err.abs() < bound, "error {err} vs bound {bound}");
}

#[test]
fn stick_slip_under_the_very_low_slope_ramp() {
    let tr = run_standard(&mut ema(), StandardCommand::SlowRamp);
    let u = tr.signal(1);
    // Slip events: maximal runs of non-zero user velocity.
    let mut slips = Vec::new();
    let mut start = None;
    for (k, v) in u.iter().enumerate() {
        match (start, *v != 0.0) {
            (None, true) => start = Some(k),
            (Some(s), false) => {
                slips.push((s, k));
                start = None;
            }
            _ => {}
        }
    }
    println!(
        "slow ramp: {} slips: {:?}",
        slips.len(),
        slips.iter().map(|(a, b)| (tr.t[*a], (b - a) as f64 * DT)).collect::<Vec<_>>()
    );
    assert!(slips.len() >= 4, "repeated stick-slip");
    // Stuck (exactly zero speed) between slips for much longer than the slips last.
    for pair in slips.windows(2) {
        let stuck = (pair[1].0 - pair[0].1) as f64 * DT;
        let slip = (pair[0].1 - pair[0].0) as f64 * DT;
        assert!(stuck > 5.0 * slip, "stick {stuck} s vs slip {slip} s");
    }
    // The frictionless monitor follows the same ramp smoothly.
    let tm = run_standard(&mut Monitor::new(Params::reference()).unwrap(), StandardCommand::SlowRamp);
    assert!(window(&tm.signal(1), 0.05, 0.5).iter().all(|v| *v > 0.0));
}

/// Smallest closed-loop step command that moves the surface at all within 0.1 s.
fn incipient_motion(friction: f64) -> f64 {
    let moves = |a: f64| {
        let mut e = ema_with(&[(Fault::FrictionFactor, friction)]);
        let tr = run(&mut e, &Command::Step { amplitude: a, start: 0.0 }, 0.0, 0.1, 1e-4);
        tr.y.iter().any(|o| o.user_position != 0.0)
    };
    let (mut lo, mut hi) = (0.0, 2e-4);
    assert!(moves(hi));
    for _ in 0..14 {
        let mid = 0.5 * (lo + hi);
        if moves(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[test]
fn incipient_motion_resolution() {
    let nominal = incipient_motion(1.0);
    let worn = incipient_motion(4.0);
    println!("incipient-motion resolution: {nominal:.3e} rad nominal, {worn:.3e} rad at 4 x friction");
    // Half the nominal free play must be taken up first; then the static friction sets it.
    assert!(nominal > 0.5 * Fault::Backlash.nominal() && nominal < 1e-4);
    assert!(worn > 1.5 * nominal, "more friction, coarser resolution");
}

#[test]
fn friction_lowers_speed_and_raises_torque_under_the_ramp() {
    let mon = run_standard(&mut Monitor::new(Params::reference()).unwrap(), StandardCommand::Ramp);
    let tm = window(&mon.signal(4), 0.05, 0.4).to_vec();
    let mut prev: Option<(f64, f64, f64, f64)> = None;
    for ff in [1.0, 4.0, 10.0] {
        let tr = run_standard(&mut ema_with(&[(Fault::FrictionFactor, ff)]), StandardCommand::Ramp);
        let w = mean(window(&tr.signal(3), 0.1, 0.4));
        let ts = tr.signal(4);
        let t = window(&ts, 0.05, 0.4);
        let c = correlation(t, &tm);
        let (f, a) = ramp_fundamental(&tr);
        println!(
            "friction x{ff}: speed {w:.2} rad/s, fundamental {f:.1} Hz \
            amplitude {a:.4} rad/s, mean torque {:.4} N.m, C(torque) {c:.4}",
            mean(t)
        );
        if let Some((w0, t0, c0, a0)) = prev {
            assert!(w < w0, "speed (and the fundamental) falls with friction");
            assert!(mean(t) > t0, "torque rises with friction");
            assert!(c < c0, "C of motor torque falls monotonically");
            assert!(a > a0, "the fundamental's amplitude rises with friction");
        }
        prev = Some((w, mean(t), c, a));
    }
}

#[test]
fn coil_short_raises_current_for_the_same_torque() {
    // Hold position against a load torque, friction and backlash removed so the equilibrium
    // is unique: the same torque needs more current with shorted turns.
    let hold = |short: f64| {
        let mut e = ema_with(&[(Fault::FrictionFactor, 0.0), (Fault::Backlash, 0.0)]);
        for f in [Fault::CoilShortA, Fault::CoilShortB, Fault::CoilShortC] {
            e.set_fault(f, short).unwrap();
        }
        let tr = run(&mut e, &Command::Constant { value: 0.0 }, 300.0, 0.1, DT);
        (mean(window(&tr.signal(4), 0.05, 0.1)), mean(window(&tr.signal(5), 0.05, 0.1)))
    };
    let (t0, i0) = hold(0.0);
    let (t1, i1) = hold(0.2);
    println!("holding 300 N.m: nominal {t0:.4} N.m at {i0:.3} A; 20 % shorted turns {t1:.4} N.m at {i1:.3} A");
    assert!((t1 / t0 - 1.0).abs() < 0.02, "same torque");
    assert!((i1 / i0 - 1.0 / 0.8).abs() < 0.05, "current up by 1 / C_e");
}

fn line_ratio(fault: Fault, level: f64, divisor: f64) -> f64 {
    // f_M from the run's own mean speed (eq. 7): a fault shifts the speed limit a little,
    // and the line must be read at its own frequency.
    let amp = |e: &mut Ema| {
        let tr = run_standard(e, StandardCommand::Ramp);
        let w = tr.signal(3);
        let w = window(&w, 0.1, 0.4);
        let f = 24.0 * mean(w) / (2.0 * std::f64::consts::PI);
        (dft_amplitude(w, DT, f / divisor), dft_amplitude(w, DT, f))
    };
    let (a0, _) = amp(&mut ema());
    let (a1, f1) = amp(&mut ema_with(&[(fault, level)]));
    println!(
        "{} = {level}: line at f_M/{divisor} from {a0:.2e} to {a1:.2e} rad/s (fundamental {f1:.2e})",
        fault.name()
    );
    a1 / a0
}

#[test]
fn coil_short_brings_the_f_m_over_3_line() {
    assert!(line_ratio(Fault::CoilShortA, 0.05, 3.0) > 100.0);
    assert!(line_ratio(Fault::CoilShortA, 0.05, 1.5) > 100.0, "and the 2 f_M / 3 line");
}

#[test]
fn eccentricity_brings_the_f_m_over_6_line() {
    assert!(line_ratio(Fault::Eccentricity, 0.05, 6.0) > 100.0);
    assert!(line_ratio(Fault::Eccentricity, 0.05, 2.0) > 10.0, "and the f_M / 2 line");
}

/// The motor's travel (at the user side) from its reversal to the surface's first move back,
/// on a closed-loop step from +0.01 rad back to -0.01 rad (at 0.15 s, the surface then at
/// rest), sampled at the internal step.
/// Also the motor speed at that moment.
fn lost_motion_at_reversal(backlash: f64) -> (f64, f64) {
    let mut e = ema_with(&[(Fault::Backlash, backlash)]);
    let (ratio, h) = (e.params().gear_ratio, e.step_size());
    let mut x_max = f64::MIN;
    for k in 1..=(0.3 / h) as usize {
        let t = k as f64 * h;
        let command = if t < 0.15 { 0.01 } else { -0.01 };
        e.set_inputs(Inputs { command_position: command, load_torque: 0.0 }).unwrap();
        e.advance_to(t);
        let o = e.outputs();
        let x = o.motor_position / ratio;
        if t < 0.15 {
            continue;
        }
        // The motor may creep inside the free play before the command reverses (it is free
        // there): the travel counts from its furthest point since.
        x_max = x_max.max(x);
        if o.user_velocity < 0.0 {
            return (x_max - x, o.motor_velocity);
        }
    }
    panic!("the surface never moved back (backlash {backlash})")
}

#[test]
fn a_reversal_loses_the_free_play_at_the_surface() {
    // The surface rests (stuck by friction) at +0.01 rad when the command reverses: the motor
    // turns back through the free play before the shaft's input end moves, then unloads and
    // reverses the shaft's twist until the surface breaks away. The twist part is the same
    // with and without free play, so the difference of the two travels is the lost motion.
    let (base, _) = lost_motion_at_reversal(0.0);
    let p = Params::reference();
    for b in [2e-4, 5e-4, 1e-3] {
        let (travel, wm) = lost_motion_at_reversal(b);
        let lost = travel - base;
        // The motor crosses the free play at speed: on pick-up the shaft's damping,
        // C_tr omega_M / tau, adds to its twist, so the surface moves C_tr omega_M / (tau K_tr)
        // early (measured 9.3e-6 to 1.0e-5 rad); bounded here with the speed when the surface
        // moves (82 to 183 rad/s), above the speed at pick-up, plus one internal step of travel.
        let bound = (p.transmission_damping / p.transmission_stiffness + p.step) * wm.abs() / p.gear_ratio;
        println!(
            "backlash {b:e}: lost motion {lost:e} rad (twist part {base:e}), motor at {wm} rad/s, bound {bound:e}"
        );
        assert!((lost - b).abs() <= bound, "lost motion {lost} vs free play {b}");
    }
}

#[test]
fn backlash_lags_the_surface_by_half_the_free_play_at_constant_speed() {
    // Constant-speed open-loop run: the surface trails the motor (at the user side) by half
    // the free play plus the transmission deflection.
    let b = 1e-3;
    let mut e = ema_with(&[(Fault::Backlash, b)]);
    let p = e.params().clone();
    e.set_closed_loop(false);
    let mut lag = Vec::new();
    for k in 1..=2000 {
        e.set_inputs(Inputs { command_position: 0.005, load_torque: 0.0 }).unwrap();
        e.advance_to(k as f64 * 1e-4);
        if k > 1000 {
            let o = e.outputs();
            lag.push(
                o.motor_position / p.gear_ratio - o.user_position - e.transmission_torque() / p.transmission_stiffness,
            );
        }
    }
    let m = mean(&lag);
    assert!((m / (0.5 * b) - 1.0).abs() < 0.02, "lag beyond deflection {m} vs b/2");
}

#[test]
fn monitor_tracks_the_detailed_model_in_nominal_conditions() {
    // Stated tolerances (RMS difference over RMS of the EMA signal): positions within 5 %,
    // motor speed within 10 %. Torque and current differ by the nominal friction, which the
    // monitor lacks by design; their correlation coefficients stay above 0.8.
    for c in [StandardCommand::Sine, StandardCommand::Ramp, StandardCommand::OlStep, StandardCommand::ClStep] {
        let te = run_standard(&mut ema(), c);
        let tm = run_standard(&mut Monitor::new(Params::reference()).unwrap(), c);
        let d: Vec<f64> = (0..6).map(|s| rms_relative_error(&tm.signal(s), &te.signal(s))).collect();
        let ct = correlation(&te.signal(4), &tm.signal(4));
        println!(
            "{}: monitor vs EMA {:?}, C(torque) {ct:.3}",
            c.name(),
            d.iter().map(|v| (v * 1e3).round() / 1e3).collect::<Vec<_>>()
        );
        assert!(d[0] < 0.05 && d[2] < 0.05, "{} positions", c.name());
        assert!(d[3] < 0.10, "{} motor speed", c.name());
        assert!(ct > 0.8, "{} torque correlation", c.name());
    }
}

#[test]
fn monitor_step_is_accurate() {
    // The monitor at its 10 us step against a 1 us step: every output within 1 %.
    for c in StandardCommand::ALL {
        let mut pf = Params::reference();
        pf.monitor_step /= 10.0;
        let a = run_standard(&mut Monitor::new(Params::reference()).unwrap(), c);
        let b = run_standard(&mut Monitor::new(pf).unwrap(), c);
        for s in 0..6 {
            let e = rms_relative_error(&a.signal(s), &b.signal(s));
            assert!(e < 0.01, "{} {}: {e}", c.name(), ema_physics::sim::SIGNALS[s]);
        }
    }
}

#[test]
fn readme_lists_every_parameter_with_its_reference_value() {
    let readme = include_str!("../README.md");
    for p in PARAMS {
        let row = format!("| `{}` | {} | {} |", p.name, p.unit, p.reference);
        assert!(readme.contains(&row), "README row for {}: {row}", p.name);
    }
}

#[test]
fn sensor_offset_and_hinge_stiffness_act_as_expected() {
    // A transducer offset shifts the closed-loop equilibrium by minus the offset.
    let mut p = Params::reference();
    p.position_offset = 2e-3;
    let mut e = Ema::new(p).unwrap();
    run(&mut e, &Command::Constant { value: 0.0 }, 0.0, 0.1, 1e-4);
    assert!((e.outputs().user_position + 2e-3).abs() < 5e-5, "{}", e.outputs().user_position);
    // A hinge-moment stiffness must be held by the motor: T ~ K_h theta / tau.
    let mut p = Params::reference();
    p.hinge_stiffness = 2000.0;
    let mut e = Ema::new(p.clone()).unwrap();
    e.set_fault(Fault::FrictionFactor, 0.0).unwrap();
    let tr = run(&mut e, &Command::Constant { value: 0.05 }, 0.0, 0.15, DT);
    let t = mean(window(&tr.signal(4), 0.1, 0.15));
    let expect = p.hinge_stiffness * tr.y.last().unwrap().user_position / p.gear_ratio;
    assert!((t / expect - 1.0).abs() < 0.05, "{t} vs {expect}");
}
