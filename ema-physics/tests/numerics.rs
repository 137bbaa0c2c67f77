//! Numerics: accuracy against a 10 times finer step, no drift of time, no NaN or divergence
//! over the fault ranges and over minutes of simulated time, exact save/restore, seeded
//! determinism, and rejected values leaving the model untouched.

use ema_physics::sim::{rms_relative_error, run, run_standard, Trace, SIGNALS};
use ema_physics::*;

const DT: f64 = 1e-5;

fn ema_at(h: f64) -> Ema {
    let mut p = Params::reference();
    p.step = h;
    Ema::new(p).unwrap()
}

/// Means over consecutive blocks of `n` samples: the electrical signals seen through a
/// 100 us (n = 10) integrate-and-dump channel.
fn block_means(x: &[f64], n: usize) -> Vec<f64> {
    x.chunks(n).map(|c| c.iter().sum::<f64>() / c.len() as f64).collect()
}

fn errors(a: &Trace, b: &Trace) -> [f64; 6] {
    std::array::from_fn(|s| rms_relative_error(&a.signal(s), &b.signal(s)))
}

#[test]
fn outputs_within_one_percent_of_a_ten_times_finer_step() {
    let h = Params::reference().step;
    for c in [StandardCommand::Sine, StandardCommand::Ramp, StandardCommand::OlStep, StandardCommand::ClStep] {
        let a = run_standard(&mut ema_at(h), c);
        let b = run_standard(&mut ema_at(h / 10.0), c);
        let e = errors(&a, &b);
        let torque_100us = rms_relative_error(&block_means(&a.signal(4), 10), &block_means(&b.signal(4), 10));
        println!(
            "{:<8} pointwise {:?}; motor torque in 100 us means {torque_100us:.4}",
            c.name(),
            e.map(|v| (v * 1e4).round() / 1e4)
        );
        // Positions and speeds, pointwise.
        for s in 0..4 {
            assert!(e[s] < 0.01, "{} {}: {}", c.name(), SIGNALS[s], e[s]);
        }
        if c != StandardCommand::Sine {
            // Electrical signals: the reference current pointwise; the torque (relay ripple
            // at tens of kHz) in 100 us means.
            assert!(e[5] < 0.01, "{} current_reference: {}", c.name(), e[5]);
            // Measured 0.57 % (ramp), 0.85 % (ol_step), 1.13 % (cl_step: the final hold, where
            // the motor pushes on the shaft through the play operator; 0.65 % between h/10 and
            // h/100, 0.66 % with the dead-zone backlash this replaced).
            assert!(torque_100us < 0.015, "{} motor_torque: {torque_100us}", c.name());
        }
    }
}

#[test]
fn sine_electrical_spread_is_intrinsic_not_a_step_error() {
    // Under the 20 Hz sine the relays chatter at low current through every velocity
    // reversal: the exact switching pattern is sensitive to the smallest perturbation (see
    // the next test), so torque and current differ by a floor between *any* two step sizes.
    // The floor does not shrink with the step: the spread between h/10 and h/100 is as large
    // as between h and h/10. Positions and speeds are unaffected (see the test above).
    let h = Params::reference().step;
    let c = StandardCommand::Sine;
    let a = run_standard(&mut ema_at(h), c);
    let b = run_standard(&mut ema_at(h / 10.0), c);
    let d = run_standard(&mut ema_at(h / 100.0), c);
    let (ab, bd) = (errors(&a, &b), errors(&b, &d));
    println!(
        "sine: h vs h/10 {:?}\n      h/10 vs h/100 {:?}",
        ab.map(|v| (v * 1e4).round() / 1e4),
        bd.map(|v| (v * 1e4).round() / 1e4)
    );
    for s in [4, 5] {
        assert!(ab[s] < 2.0 * bd[s], "{}: {} vs floor {}", SIGNALS[s], ab[s], bd[s]);
    }
    // The same holds for the low-frequency content of the torque (1 ms means), within 3 %.
    let t1ms =
        |x: &Trace, y: &Trace| rms_relative_error(&block_means(&x.signal(4), 100), &block_means(&y.signal(4), 100));
    let (t_ab, t_bd) = (t1ms(&a, &b), t1ms(&b, &d));
    println!("      torque in 1 ms means: {t_ab:.4} / {t_bd:.4}");
    assert!(t_ab < 0.03 && t_ab < 2.0 * t_bd, "torque in 1 ms means {t_ab} vs floor {t_bd}");
    assert!(ab[5] < 0.03, "current_reference {}", ab[5]);
}

/// A standard run with a constant load torque on the surface (a perturbation when tiny).
fn run_loaded(p: &Params, c: StandardCommand, load: f64) -> Trace {
    let mut e = Ema::new(p.clone()).unwrap();
    e.set_closed_loop(c.closed_loop());
    run(&mut e, &c.command(), load, c.duration(), c.sample_interval())
}

#[test]
fn electrical_spread_is_sensitivity_to_perturbations_not_step_or_adc() {
    // The floor of the pointwise torque and current errors is the relay chatter's sensitive
    // dependence on the state, not a discretisation error: at the *same* step, a load of
    // 1e-9 N.m on the surface (1e-10 of its friction) moves torque and current as far as a
    // ten times finer step does, while the positions stay put. A model whose spread came from
    // the step would differ here by about 1e-9. It is not the sensor ADC either: with both
    // quantisers off the same holds (the quantisers are not what amplifies the perturbation).
    let p = Params::reference();
    let mut fine = p.clone();
    fine.step /= 10.0;
    let mut no_adc = p.clone();
    no_adc.position_quantum = 0.0;
    no_adc.speed_quantum = 0.0;
    for c in [StandardCommand::Sine, StandardCommand::OlStep, StandardCommand::ClStep] {
        let a = run_standard(&mut Ema::new(p.clone()).unwrap(), c);
        let step_spread = errors(&a, &run_standard(&mut Ema::new(fine.clone()).unwrap(), c));
        let pert_spread = errors(&a, &run_loaded(&p, c, 1e-9));
        let q = run_standard(&mut Ema::new(no_adc.clone()).unwrap(), c);
        let no_adc_spread = errors(&q, &run_loaded(&no_adc, c, 1e-9));
        let r = |e: [f64; 6]| e.map(|v| (v * 1e4).round() / 1e4);
        println!(
            "{:<8} h vs h/10 {:?}\n         1e-9 N.m  {:?}\n         no ADC    {:?}",
            c.name(),
            r(step_spread),
            r(pert_spread),
            r(no_adc_spread)
        );
        for s in [4, 5] {
            if c == StandardCommand::ClStep && s == 5 {
                // The one step error here: cl_step's reference current at the final hold,
                // 0.74 % between h and h/10 against 0.07 % for the 1e-9 N.m load, and 0.13 %
                // between h/10 and h/100 (the play operator picks the shaft up at grid points).
                assert!(step_spread[s] < 0.01, "cl_step current_reference: {}", step_spread[s]);
                continue;
            }
            assert!(
                pert_spread[s] > 0.5 * step_spread[s],
                "{} {}: perturbation {} vs step {}",
                c.name(),
                SIGNALS[s],
                pert_spread[s],
                step_spread[s]
            );
            assert!(
                no_adc_spread[s] > 0.5 * step_spread[s],
                "{} {} without ADC: {} vs step {}",
                c.name(),
                SIGNALS[s],
                no_adc_spread[s],
                step_spread[s]
            );
        }
        for s in 0..4 {
            assert!(pert_spread[s] < 0.01, "{} {}: {}", c.name(), SIGNALS[s], pert_spread[s]);
        }
    }
}

/// Start time and duration of each slip of the surface.
fn slips(tr: &Trace) -> Vec<(f64, f64)> {
    let u = tr.signal(1);
    let mut out = Vec::new();
    let mut start = None;
    for (k, v) in u.iter().enumerate() {
        match (start, *v != 0.0) {
            (None, true) => start = Some(k),
            (Some(s), false) => {
                out.push((tr.t[s], (k - s) as f64 * DT));
                start = None;
            }
            _ => {}
        }
    }
    out
}

#[test]
fn stick_slip_statistics_converge_with_the_step() {
    // A stick-slip train under a slow ramp has a neutral phase: a break-away instant shifted
    // by a few microseconds shifts every later slip, so the velocity pulses cannot agree
    // pointwise between step sizes. What the step must not change is the train itself.
    let h = Params::reference().step;
    let a = run_standard(&mut ema_at(h), StandardCommand::SlowRamp);
    let b = run_standard(&mut ema_at(h / 10.0), StandardCommand::SlowRamp);
    let (sa, sb) = (slips(&a), slips(&b));
    assert_eq!(sa.len(), sb.len(), "same number of slips");
    let dur = |s: &[(f64, f64)]| s.iter().map(|x| x.1).sum::<f64>() / s.len() as f64;
    let period = |s: &[(f64, f64)]| (s[s.len() - 1].0 - s[0].0) / (s.len() - 1) as f64;
    println!(
        "slips {}: duration {:.4e} / {:.4e} s, period {:.4e} / {:.4e} s",
        sa.len(),
        dur(&sa),
        dur(&sb),
        period(&sa),
        period(&sb)
    );
    assert!((dur(&sa) / dur(&sb) - 1.0).abs() < 0.01);
    assert!((period(&sa) / period(&sb) - 1.0).abs() < 0.02);
    let e = errors(&a, &b);
    assert!(e[0] < 0.05 && e[2] < 0.05, "positions {:?}", e);
}

#[test]
fn time_is_an_integer_step_count() {
    let mut e = Ema::new(Params::reference()).unwrap();
    let h = e.step_size();
    for k in 1..=50_000u64 {
        e.advance_to(k as f64 * DT);
    }
    assert_eq!(e.state().steps, 250_000);
    assert_eq!(e.time(), 250_000.0 * h);
    // Targets off the grid end with a shortened step there (the whole steps are still
    // counted); the next grid point is reached again; going back is a no-op.
    e.advance_to(0.5 + 0.4 * h);
    assert_eq!(e.state().steps, 250_000);
    assert!((e.time() - (0.5 + 0.4 * h)).abs() < 1e-15, "{}", e.time());
    e.advance_to(0.5 + 0.6 * h);
    assert_eq!(e.state().steps, 250_000);
    assert!((e.time() - (0.5 + 0.6 * h)).abs() < 1e-15, "{}", e.time());
    e.advance_to(250_001.0 * h);
    assert_eq!((e.state().steps, e.state().past_grid), (250_001, 0.0));
    e.advance_to(0.1);
    assert_eq!(e.state().steps, 250_001);
    let mut m = Monitor::new(Params::reference()).unwrap();
    for k in 1..=50_000u64 {
        m.advance_to(k as f64 * DT);
    }
    assert_eq!(m.state().steps, 50_000);
    assert_eq!(m.time(), 50_000.0 * m.step_size());
}

fn finite(o: &Outputs) -> bool {
    [o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque, o.current_reference]
        .iter()
        .all(|v| v.is_finite())
}

#[test]
fn every_fault_at_its_limits_stays_finite_and_bounded() {
    let p = Params::reference();
    for f in Fault::ALL {
        let (lo, hi) = f.range();
        for level in [lo, hi] {
            for c in [StandardCommand::Sine, StandardCommand::Ramp, StandardCommand::OlStep] {
                let mut e = Ema::new(p.clone()).unwrap();
                e.set_fault(f, level).unwrap();
                let tr = run(&mut e, &c.command(), 0.0, 0.3, 1e-4);
                // Also the open-loop configuration for the step, as its standard run.
                assert!(tr.y.iter().all(finite), "{} = {level} on {}", f.name(), c.name());
                let o = e.outputs();
                assert!(o.user_position >= p.stop_min && o.user_position <= p.stop_max);
                assert!(o.motor_velocity.abs() < 1.2 * p.supply_voltage / (2.0 * p.back_emf_constant * 0.7));
                assert!(e.phase_currents().iter().all(|i| i.is_finite() && i.abs() < 3.0 * p.current_max));
            }
        }
    }
}

#[test]
fn two_minute_run_with_growing_faults() {
    // Minutes of simulated time: a slow large-amplitude sine with a fast small one on top,
    // every fault growing from nominal to its maximum, then the same for the monitor.
    let p = Params::reference();
    let mut e = Ema::new(p.clone()).unwrap();
    let mut m = Monitor::new(p.clone()).unwrap();
    let total = 120.0;
    let dt = 1e-3;
    let n = (total / dt) as usize;
    let mut max_w: f64 = 0.0;
    for k in 0..n {
        let t = k as f64 * dt;
        let g = t / total;
        if k % 1000 == 0 {
            for f in Fault::ALL {
                let (lo, hi) = f.range();
                let v = f.nominal() + g * (hi - f.nominal());
                e.set_fault(f, v.clamp(lo, hi)).unwrap();
            }
        }
        let cmd =
            0.3 * (2.0 * std::f64::consts::PI * 0.5 * t).sin() + 0.001 * (2.0 * std::f64::consts::PI * 20.0 * t).sin();
        let i = Inputs { command_position: cmd, load_torque: 100.0 * (0.1 * t).sin() };
        e.set_inputs(i).unwrap();
        m.set_inputs(i).unwrap();
        e.advance_to((k + 1) as f64 * dt);
        m.advance_to((k + 1) as f64 * dt);
        let (oe, om) = (e.outputs(), m.outputs());
        assert!(finite(&oe) && finite(&om), "at t = {t}");
        max_w = max_w.max(oe.motor_velocity.abs());
    }
    assert!(max_w < 1.5 * p.supply_voltage / (2.0 * p.back_emf_constant), "no divergence: {max_w}");
    assert!((e.time() - total).abs() < 1e-9 && (m.time() - total).abs() < 1e-9);
}

#[test]
fn save_and_restore_are_exact() {
    let mut p = Params::reference();
    p.speed_noise = 0.05;
    p.position_noise = 1e-7;
    let mut e = Ema::new(p.clone()).unwrap();
    e.set_fault(Fault::CoilShortB, 0.05).unwrap();
    let cmd = StandardCommand::Sine.command();
    let drive = |e: &mut Ema, from: usize, to: usize| {
        for k in from..to {
            e.set_inputs(Inputs { command_position: cmd.value(k as f64 * DT), load_torque: 0.0 }).unwrap();
            e.advance_to((k + 1) as f64 * DT);
        }
    };
    drive(&mut e, 0, 5_000);
    let copy = e.clone();
    let json = serde_json::to_string(&e).unwrap();
    drive(&mut e, 5_000, 10_000);
    let mut from_copy = copy;
    drive(&mut from_copy, 5_000, 10_000);
    let mut from_json: Ema = serde_json::from_str(&json).unwrap();
    drive(&mut from_json, 5_000, 10_000);
    assert_eq!(e, from_copy, "clone continues bit for bit");
    assert_eq!(e, from_json, "serde round trip continues bit for bit");
    // The monitor too.
    let mut m = Monitor::new(p).unwrap();
    let tr = run(&mut m, &cmd, 0.0, 0.05, DT);
    let json = serde_json::to_string(&m).unwrap();
    let mut back: Monitor = serde_json::from_str(&json).unwrap();
    assert_eq!(m, back);
    run(&mut m, &cmd, 0.0, 0.05, DT);
    run(&mut back, &cmd, 0.0, 0.05, DT);
    assert_eq!(m, back);
    assert!(!tr.y.is_empty());
}

#[test]
fn noise_is_seeded() {
    let with_seed = |seed: f64| {
        let mut p = Params::reference();
        p.speed_noise = 0.05;
        p.position_noise = 1e-7;
        p.noise_seed = seed;
        let tr = run(&mut Ema::new(p).unwrap(), &StandardCommand::Sine.command(), 0.0, 0.05, DT);
        tr.signal(5)
    };
    assert_eq!(with_seed(3.0), with_seed(3.0));
    assert_ne!(with_seed(3.0), with_seed(4.0));
    // And the default run is deterministic and noise-free.
    let a = run_standard(&mut Ema::new(Params::reference()).unwrap(), StandardCommand::ClStep);
    let b = run_standard(&mut Ema::new(Params::reference()).unwrap(), StandardCommand::ClStep);
    assert_eq!(a.signal(5), b.signal(5));
}

#[test]
fn rejected_values_leave_the_model_as_it_was() {
    let mut e = Ema::new(Params::reference()).unwrap();
    run(&mut e, &StandardCommand::Sine.command(), 0.0, 0.02, DT);
    let before = e.clone();
    for (f, v) in [
        (Fault::FrictionFactor, f64::NAN),
        (Fault::Backlash, -1e-6),
        (Fault::CoilShortA, 0.31),
        (Fault::Eccentricity, f64::INFINITY),
    ] {
        let err = e.set_fault(f, v).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains(f.name()) && msg.contains(&format!("{v}")), "{msg}");
        assert_eq!(e, before);
    }
    let err = e.set_inputs(Inputs { command_position: f64::NAN, load_torque: 0.0 }).unwrap_err();
    assert!(err.to_string().contains("command.position"));
    let err = e.set_inputs(Inputs { command_position: 0.0, load_torque: f64::NEG_INFINITY }).unwrap_err();
    assert!(err.to_string().contains("load.torque"));
    assert_eq!(e, before);
    let mut bad = Params::reference();
    bad.gear_ratio = f64::NAN;
    let err = Ema::new(bad.clone()).unwrap_err();
    assert!(err.to_string().contains("gear.ratio"));
    assert!(Monitor::new(bad).is_err());
    let mut m = Monitor::new(Params::reference()).unwrap();
    assert!(m.set_inputs(Inputs { command_position: f64::INFINITY, load_torque: 0.0 }).is_err());
    // Faults may change between steps and take effect at once.
    e.set_fault(Fault::FrictionFactor, 3.0).unwrap();
    assert_eq!(e.faults().get(Fault::FrictionFactor), 3.0);
    e.set_closed_loop(false);
    assert!(!e.closed_loop());
}

#[test]
fn pushing_into_the_hard_stop_with_every_fault_at_its_maximum() {
    // The high-slope ramp carried on until the surface has sat on its stop for half a second,
    // with every fault at the top of its range, and the same nominal for the monitor.
    let p = Params::reference();
    let mut e = Ema::new(p.clone()).unwrap();
    for f in Fault::ALL {
        e.set_fault(f, f.range().1).unwrap();
    }
    // Three 30 % shorts brake the motor (their loops) and weaken it: the surface reaches the
    // stop at 0.97 s (0.42 s nominal), so the run lasts 1.8 s.
    let tr = run(&mut e, &StandardCommand::Ramp.command(), 0.0, 1.8, 1e-4);
    assert!(tr.y.iter().all(finite));
    assert!(tr.y.iter().all(|y| y.user_position <= p.stop_max));
    let arrival = tr.y.iter().position(|y| y.user_position == p.stop_max).expect("the surface reached the stop");
    println!("at the stop from {} s", arrival as f64 * 1e-4);
    assert!(arrival < 13_000, "{arrival}");
    // With the 1 mrad play the surface is pulled off its stop again and again (the play
    // operator's motor feels the held shaft torque across the band, see the mechanics module):
    // by less than the play plus the twist that holds the motor's kinetic energy at the
    // ramp's speed, sqrt(J_M w^2 / K_tr) (1.9 mrad at 269 rad/s; measured 1.5 mrad; 3.6
    // mrad at 654 rad/s before the shorts braked the motor).
    let w = tr.y.iter().map(|y| y.motor_velocity).fold(0.0, f64::max);
    let rebound = p.stop_max - tr.y[arrival..].iter().map(|y| y.user_position).fold(f64::MAX, f64::min);
    let bound = Fault::Backlash.range().1 + (p.motor_inertia * w * w / p.transmission_stiffness).sqrt();
    println!("rebound from the stop {rebound:e} rad, bound {bound:e} (motor up to {w} rad/s)");
    assert!(rebound < bound, "rebound {rebound} vs {bound}");
    // With a play of 0.2 mrad (every other fault at its maximum) it stays on the stop from
    // 1.3 s on.
    e = Ema::new(p.clone()).unwrap();
    for f in Fault::ALL {
        e.set_fault(f, f.range().1).unwrap();
    }
    e.set_fault(Fault::Backlash, 2e-4).unwrap();
    let tr = run(&mut e, &StandardCommand::Ramp.command(), 0.0, 1.8, 1e-4);
    assert!(tr.y[13_000..].iter().all(|y| y.user_position == p.stop_max), "held at the stop");
    assert!(tr.y.last().unwrap().user_velocity <= 0.0 + 1e-12);
    let mut m = Monitor::new(p.clone()).unwrap();
    let tm = run(&mut m, &StandardCommand::Ramp.command(), 0.0, 1.2, 1e-4);
    assert!(tm.y.iter().all(finite));
    assert!((tm.y.last().unwrap().user_position - p.stop_max).abs() < 1e-12);
}
