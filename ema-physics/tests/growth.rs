//! Faults that grow during a run (`Ema::set_fault_rate`): level(t) = level set + rate * time
//! since it was set, clamped to the fault's range, sampled at each grid point like the inputs;
//! a rate of 0 leaves every trajectory as it was; a saved state carries the growth.

use ema_physics::*;

/// Positions, velocities and phase currents, bit for bit.
fn probe(e: &Ema) -> Vec<u64> {
    let o = e.outputs();
    let mut v = vec![o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque];
    v.extend(e.phase_currents());
    v.iter().map(|x| x.to_bits()).collect()
}

fn sine(t: f64) -> Inputs {
    Inputs { command_position: 2e-3 * (2.0 * std::f64::consts::PI * 20.0 * t).sin(), load_torque: 40.0 }
}

#[test]
fn friction_at_2_5_per_second_from_1_reaches_6_after_2_s() {
    let mut e = Ema::new(Params::reference()).unwrap();
    e.set_fault(Fault::FrictionFactor, 1.0).unwrap();
    e.set_fault_rate(Fault::FrictionFactor, 2.5).unwrap();
    for k in 1..=2000 {
        e.set_inputs(sine(k as f64 * 1e-3)).unwrap();
        e.advance_to(k as f64 * 1e-3);
        if k == 1000 {
            // 1 + 2.5 t at the last grid point; t = 1000 ms is 500 000 steps of 2 us, summed
            // within 1 ulp of 1 s.
            assert!((e.fault_level(Fault::FrictionFactor) - 3.5).abs() < 1e-14);
        }
    }
    let level = e.fault_level(Fault::FrictionFactor);
    println!("friction after 2 s: {level:.17}");
    assert!((level - 6.0).abs() < 1e-14, "{level}");
    // The level set and the rate stay what was set (the FMU parameters' values).
    assert_eq!((e.faults().get(Fault::FrictionFactor), e.faults().rate(Fault::FrictionFactor)), (1.0, 2.5));
}

#[test]
fn a_growing_fault_is_the_level_set_by_hand_at_every_grid_point() {
    // Four faults growing at once (one shrinking, one into its upper bound) against a model
    // whose levels are set by hand before each internal step, rates 0: every step the same.
    let p = Params::reference();
    let h = p.step;
    let rates = [
        (Fault::FrictionFactor, 1.0, 400.0),
        (Fault::Backlash, 1e-5, 0.5),
        (Fault::CoilShortB, 0.02, 50.0),
        (Fault::Eccentricity, 0.1, -20.0),
    ];
    let mut grow = Ema::new(p.clone()).unwrap();
    for (f, v, r) in rates {
        grow.set_fault(f, v).unwrap();
        grow.set_fault_rate(f, r).unwrap();
    }
    let mut hand = Ema::new(p).unwrap();
    let n = 6000;
    for k in 0..n {
        let t = k as f64 * h;
        for (f, v, r) in rates {
            let (lo, hi) = f.range();
            hand.set_fault(f, (v + r * t).clamp(lo, hi)).unwrap();
        }
        let inp = sine(t);
        grow.set_inputs(inp).unwrap();
        hand.set_inputs(inp).unwrap();
        grow.advance_to(t + h);
        hand.advance_to(t + h);
        assert_eq!(probe(&grow), probe(&hand), "step {k}");
    }
    // The coil short reached its 0.3 bound (at 5.6 ms) and stayed there; the eccentricity
    // shrank to 0 at 5 ms.
    assert_eq!(grow.fault_level(Fault::CoilShortB), 0.3);
    assert_eq!(grow.fault_level(Fault::Eccentricity), 0.0);
    assert!(grow.outputs().user_position.abs() > 1e-4, "it moved");
}

#[test]
fn rate_zero_changes_no_bit() {
    let mut a = Ema::new(Params::reference()).unwrap();
    let mut b = a.clone();
    a.set_fault(Fault::FrictionFactor, 3.0).unwrap();
    b.set_fault(Fault::FrictionFactor, 3.0).unwrap();
    for f in Fault::ALL {
        b.set_fault_rate(f, 0.0).unwrap();
    }
    for k in 1..=300 {
        let t = k as f64 * 7.3e-5; // between grid points too
        a.set_inputs(sine(t)).unwrap();
        b.set_inputs(sine(t)).unwrap();
        a.advance_to(t);
        b.advance_to(t);
        assert_eq!(probe(&a), probe(&b), "call {k}");
    }
}

#[test]
fn a_saved_state_keeps_the_growth() {
    let mut e = Ema::new(Params::reference()).unwrap();
    e.set_fault(Fault::FrictionFactor, 1.0).unwrap();
    e.set_fault_rate(Fault::FrictionFactor, 2.5).unwrap();
    e.set_fault_rate(Fault::CoilShortA, 0.02).unwrap();
    let run = |e: &mut Ema, from: usize, to: usize| {
        for k in from..=to {
            // Between grid points, so the saved state holds a step in progress too.
            let t = k as f64 * 1.1e-4;
            e.set_inputs(sine(t)).unwrap();
            e.advance_to(t);
        }
    };
    run(&mut e, 1, 4000);
    let saved = serde_json::to_string(&e).unwrap();
    run(&mut e, 4001, 9000);
    let mut back: Ema = serde_json::from_str(&saved).unwrap();
    back.check_restored().unwrap();
    run(&mut back, 4001, 9000);
    assert_eq!(probe(&back), probe(&e));
    assert_eq!(back.fault_level(Fault::FrictionFactor).to_bits(), e.fault_level(Fault::FrictionFactor).to_bits());
    assert!(e.fault_level(Fault::FrictionFactor) > 3.4, "it grew: {}", e.fault_level(Fault::FrictionFactor));
    // A rate out of its range in a saved state is refused on restore.
    let mut v: serde_json::Value = serde_json::from_str(&saved).unwrap();
    v["faults"]["rate"][0] = 1e9.into();
    let forged: Ema = serde_json::from_value(v).unwrap();
    assert!(forged.check_restored().unwrap_err().to_string().contains("fault.friction_rate"));
}

#[test]
fn a_rate_change_keeps_the_level_continuous() {
    let mut e = Ema::new(Params::reference()).unwrap();
    e.set_fault_rate(Fault::Eccentricity, 0.1).unwrap();
    e.advance_to(0.5);
    let at_half = e.fault_level(Fault::Eccentricity);
    e.set_fault_rate(Fault::Eccentricity, -0.05).unwrap();
    assert!((at_half - 0.05).abs() < 1e-15 && e.fault_level(Fault::Eccentricity) == at_half);
    e.advance_to(1.0);
    assert!((e.fault_level(Fault::Eccentricity) - 0.025).abs() < 1e-15);
    assert!(e.set_fault_rate(Fault::Eccentricity, f64::INFINITY).is_err());
    assert_eq!(e.faults().rate(Fault::Eccentricity), -0.05, "unchanged after a refusal");
}
