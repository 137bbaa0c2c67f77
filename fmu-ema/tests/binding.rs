//! The EMA binding through its exported functions: faults tunable between steps, fault
//! growth rates, fixed parameters only before initialization, the open-loop switch, state
//! restore bit for bit with faults set and growing, and the grid discipline both FMU crates
//! share (`harness::shared`).

use ema::common::*;
use ema::fmi2_exports as exports;
use ema::VR_CURRENT_A;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

mod harness;
use harness::shared::Subject;
use harness::Slave;

fn guid() -> String {
    ema::EmaFmu::description().guid.clone()
}

fn vr_param(name: &str) -> u32 {
    VR_PARAM0 + ema_physics::PARAMS.iter().position(|p| p.name == name).unwrap() as u32
}

const VR_FRICTION: u32 = VR_FAULT0;
const VR_BACKLASH: u32 = VR_FAULT0 + 1;
const VR_FRICTION_RATE: u32 = ema::VR_FAULT_RATE0;

fn outputs(s: &Slave) -> Vec<u64> {
    [
        VR_USER_POSITION,
        VR_USER_VELOCITY,
        VR_MOTOR_POSITION,
        VR_MOTOR_VELOCITY,
        VR_MOTOR_TORQUE,
        VR_CURRENT_REFERENCE,
        VR_CURRENT_A,
    ]
    .iter()
    .map(|&vr| s.get(vr).to_bits())
    .collect()
}

#[test]
fn faults_are_tunable_between_steps_and_fixed_parameters_are_not() {
    let mut s = Slave::new(&guid());
    s.enter_init();
    assert_eq!(s.set(vr_param("gear.ratio"), ema_physics::Params::reference().gear_ratio), FMI2_OK);
    s.exit_init();
    assert_eq!(s.set(VR_COMMAND_POSITION, 0.005), FMI2_OK);
    assert_eq!(s.step(0.002), FMI2_OK);
    assert_eq!(s.set(VR_FRICTION, 3.0), FMI2_OK, "{}", s.last_log());
    assert_eq!(s.get(VR_FRICTION), 3.0);
    assert_eq!(s.set(VR_BACKLASH, 2e-4), FMI2_OK);
    assert_eq!(s.set(VR_BACKLASH, 1.0), FMI2_ERROR);
    let m = s.last_log();
    assert!(m.contains("fault.backlash") && m.contains("range"), "{m}");
    assert_eq!(s.get(VR_BACKLASH), 2e-4, "a refused value is not applied");
    assert_eq!(s.set(vr_param("gear.ratio"), 10.0), FMI2_ERROR);
    assert!(s.last_log().contains("gear.ratio"));
    assert_eq!(s.set_bool(VR_CLOSED_LOOP, false), FMI2_ERROR);
    assert_eq!(s.step(0.002), FMI2_OK);
}

#[test]
fn a_fault_rate_grows_the_fault_during_the_run() {
    // The health example's case: friction 1 growing at 2.5 per second, 2 s in 1 ms steps, a
    // 20 Hz sine. The FMU's run is the physics model's with the same rate, bit for bit, and
    // that model's friction in force at 2 s is 6 (within the rounding of the time, 1e-14).
    let sine = |t: f64| 2e-3 * (2.0 * std::f64::consts::PI * 20.0 * t).sin();
    let mut s = Slave::new(&guid());
    s.enter_init();
    assert_eq!(s.set(VR_FRICTION_RATE, 2.5), FMI2_OK);
    assert_eq!(s.get(VR_FRICTION_RATE), 2.5);
    s.exit_init();
    let mut e = ema_physics::Ema::new(ema_physics::Params::reference()).unwrap();
    e.set_fault_rate(ema_physics::Fault::FrictionFactor, 2.5).unwrap();
    let mut saved = None;
    let mut at_1s = Vec::new();
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        assert_eq!(s.set(VR_COMMAND_POSITION, sine(t)), FMI2_OK);
        assert_eq!(s.step(1e-3), FMI2_OK, "{}", s.last_log());
        e.set_inputs(ema_physics::Inputs { command_position: sine(t), load_torque: 0.0 }).unwrap();
        e.advance_to((k + 1) as f64 * 1e-3);
        if k == 999 {
            saved = Some((s.get_state(), s.t));
        }
        if k >= 1000 {
            at_1s.push(outputs(&s));
        }
    }
    assert_eq!(s.get(VR_USER_POSITION).to_bits(), e.outputs().user_position.to_bits());
    assert_eq!(s.get(VR_MOTOR_TORQUE).to_bits(), e.outputs().motor_torque.to_bits());
    assert!((e.fault_level(ema_physics::Fault::FrictionFactor) - 6.0).abs() < 1e-14);
    assert_eq!((s.get(VR_FRICTION), s.get(VR_FRICTION_RATE)), (1.0, 2.5), "the parameters keep their values");
    // The state saved at 1 s carries the growth: the second second again, bit for bit.
    let (state, t0) = saved.unwrap();
    let mut b = Slave::new(&guid());
    assert_eq!(b.set_state(&state), FMI2_OK, "{}", b.last_log());
    b.t = t0;
    assert_eq!(b.get(VR_FRICTION_RATE), 2.5);
    for (i, k) in (1000..2000).enumerate() {
        b.set(VR_COMMAND_POSITION, sine(k as f64 * 1e-3));
        assert_eq!(b.step(1e-3), FMI2_OK);
        assert_eq!(outputs(&b), at_1s[i], "step {k}");
    }
    // Out of range: refused, named, not applied.
    assert_eq!(b.set(VR_FRICTION_RATE, 1e5), FMI2_ERROR);
    assert!(b.last_log().contains("fault.friction_rate"), "{}", b.last_log());
    assert_eq!(b.get(VR_FRICTION_RATE), 2.5);
    // Set during the run: counts from the model's time; rate 0 stops the growth.
    assert_eq!(b.set(VR_FRICTION_RATE, 0.0), FMI2_OK);
    assert_eq!(b.step(1e-3), FMI2_OK);
}

#[test]
fn open_loop_runs_away_where_closed_loop_settles() {
    // A 5 mrad step for 100 ms. Closed loop: the surface settles on the command (measured
    // 4.99 mrad at 50 and at 100 ms). Open loop (position feedback removed): the speed loop
    // drives at a constant speed (measured 0.749 rad/s; 32.7 then 70.2 mrad).
    let run = |closed: bool| {
        let mut s = Slave::new(&guid());
        s.enter_init();
        assert_eq!(s.set_bool(VR_CLOSED_LOOP, closed), FMI2_OK);
        s.exit_init();
        s.set(VR_COMMAND_POSITION, 0.005);
        let mut at = Vec::new();
        for i in 1..=1000 {
            assert_eq!(s.step(1e-4), FMI2_OK);
            if i == 500 || i == 1000 {
                at.push(s.get(VR_USER_POSITION));
            }
        }
        (at[0], at[1])
    };
    let (c50, c100) = run(true);
    assert!((c50 - 0.005).abs() < 1e-4 && (c100 - 0.005).abs() < 1e-4, "closed loop: {c50}, {c100} rad");
    let (o50, o100) = run(false);
    let speed = (o100 - o50) / 0.05;
    assert!(o100 > 10.0 * 0.005 && (0.6..0.9).contains(&speed), "open loop: {o50}, {o100} rad, {speed} rad/s");
}

#[test]
fn invalid_physical_parameter_combination_is_reported_at_initialization() {
    let s = Slave::new(&guid());
    s.enter_init();
    let fd = ema_physics::Params::info("motor.friction_dynamic").unwrap();
    let fs = ema_physics::Params::info("motor.friction_static").unwrap();
    // Static friction below dynamic: each value is in range, the pair is not.
    assert_eq!(s.set(vr_param(fs.name), fs.min), FMI2_OK);
    assert_eq!(s.set(vr_param(fd.name), fd.max), FMI2_OK);
    // A precondition of the table, not of the FMU: the ranges overlap, so the pair can be wrong.
    assert!(fd.max > fs.min, "the friction ranges no longer overlap: this test needs another pair");
    assert_eq!(unsafe { exports::fmi2ExitInitializationMode(s.c) }, FMI2_ERROR);
    assert!(s.last_log().contains("friction"), "{}", s.last_log());
    // Fix it and go on.
    assert_eq!(s.set(vr_param(fd.name), fd.reference), FMI2_OK);
    assert_eq!(s.set(vr_param(fs.name), fs.reference), FMI2_OK);
    s.exit_init();
}

#[test]
fn restoring_a_serialised_state_reproduces_the_run_bit_for_bit() {
    let mut a = Slave::new(&guid());
    a.init();
    a.set(VR_COMMAND_POSITION, 0.004);
    a.set(VR_FRICTION, 2.0);
    for _ in 0..20 {
        a.step(1e-4);
    }
    let saved = a.get_state();
    let t0 = a.t;
    let mut reference = Vec::new();
    for k in 0..20 {
        a.set(VR_COMMAND_POSITION, 0.004 + k as f64 * 1e-4);
        a.step(1e-4);
        reference.push(outputs(&a));
    }
    let mut b = Slave::new(&guid());
    assert_eq!(b.set_state(&saved), FMI2_OK, "{}", b.last_log());
    b.t = t0;
    let mut again = Vec::new();
    for k in 0..20 {
        b.set(VR_COMMAND_POSITION, 0.004 + k as f64 * 1e-4);
        assert_eq!(b.step(1e-4), FMI2_OK, "{}", b.last_log());
        again.push(outputs(&b));
    }
    assert_eq!(reference, again);
    // A state whose model GUID differs (here by one byte) belongs to another model and is
    // refused (a genuine monitor state into the EMA: tests/test_state.py).
    let mut foreign = saved.clone();
    let g = guid();
    let pos = foreign.windows(g.len()).position(|w| w == g.as_bytes()).unwrap();
    foreign[pos + 1] ^= 1;
    assert_eq!(b.set_state(&foreign), FMI2_ERROR);
    assert!(b.last_log().contains("belongs to model"), "{}", b.last_log());
}

fn subject(guid: &str) -> Subject<'_> {
    Subject { guid, command_vr: VR_COMMAND_POSITION, state_vrs: &STATE_VRS, command: 0.005 }
}

const STATE_VRS: [u32; 5] = [VR_USER_POSITION, VR_USER_VELOCITY, VR_MOTOR_POSITION, VR_MOTOR_VELOCITY, VR_CURRENT_A];

shared_grid_tests!(subject(&guid()));
