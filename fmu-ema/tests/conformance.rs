//! Issue 9 through the EMA's exported functions: a step too long to compute is refused at
//! once, steps end exactly at tc + hc (a run of 1e-7 s steps follows a run of 1 ms steps),
//! a forged serialised state is refused value by value, and a diverging model gives
//! fmi2Error instead of non-finite outputs.

use ema::common::*;
use ema::fmi2_exports as exports;
use ema::VR_CURRENT_A;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;

mod harness;
use harness::Slave;

fn guid() -> String {
    ema::EmaFmu::description().guid.clone()
}

fn vr_param(name: &str) -> u32 {
    VR_PARAM0 + ema_physics::PARAMS.iter().position(|p| p.name == name).unwrap() as u32
}

#[test]
fn a_huge_step_is_refused_within_milliseconds_with_the_limit() {
    let mut s = Slave::new(&guid());
    s.init();
    let t0 = std::time::Instant::now();
    assert_eq!(s.step(1e9), FMI2_ERROR);
    let took = t0.elapsed();
    let m = s.last_log();
    assert!(m.contains("at most 1e7 internal steps") || m.contains("at most 1e7 per fmi2DoStep"), "{m}");
    assert!(took < std::time::Duration::from_millis(50), "refusal took {took:?}");
    // The largest allowed step (1e7 steps of 2 us) is taken; a hair more is not.
    assert_eq!(s.step(20.0 + 1e-3), FMI2_ERROR);
    let t0 = std::time::Instant::now();
    assert_eq!(s.step(20.0), FMI2_OK, "{}", s.last_log());
    println!("1e7 internal steps in one fmi2DoStep: {:?}", t0.elapsed());
}

/// Surface position and currents after each 1 ms of a 0.05 rad step command, the run cut
/// into communication steps of `h`.
fn run_cut(h: f64, ms: usize) -> Vec<(f64, f64)> {
    let mut s = Slave::new(&guid());
    s.init();
    assert_eq!(s.set(VR_COMMAND_POSITION, 0.05), FMI2_OK);
    let per_ms = (1e-3 / h).round() as usize;
    let mut out = Vec::new();
    for _ in 0..ms {
        for _ in 0..per_ms {
            assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
        }
        out.push((s.get(VR_USER_POSITION), s.get(VR_CURRENT_A)));
    }
    out
}

#[test]
fn a_step_shorter_than_the_internal_step_moves_the_outputs() {
    let mut s = Slave::new(&guid());
    s.init();
    s.set(VR_COMMAND_POSITION, 0.05);
    assert_eq!(s.step(1e-3), FMI2_OK);
    let before = (s.get(VR_MOTOR_POSITION), s.get(VR_MOTOR_VELOCITY));
    assert_eq!(s.step(1e-7), FMI2_OK);
    let after = (s.get(VR_MOTOR_POSITION), s.get(VR_MOTOR_VELOCITY));
    assert_ne!(before, after, "a 1e-7 s step left the outputs unchanged");
    // The motor moved by about velocity * 1e-7.
    let moved = after.0 - before.0;
    assert!((moved / (before.1 * 1e-7) - 1.0).abs() < 0.05, "moved {moved:e} at {} rad/s", before.1);
}

#[test]
fn a_run_of_1e7_steps_follows_a_run_of_1_ms_steps() {
    let coarse = run_cut(1e-3, 10);
    let fine = run_cut(1e-7, 10);
    let dpos = coarse.iter().zip(&fine).map(|(a, b)| (a.0 - b.0).abs()).fold(0.0, f64::max);
    let dcur = coarse.iter().zip(&fine).map(|(a, b)| (a.1 - b.1).abs()).fold(0.0, f64::max);
    let imax = coarse.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
    println!("max |I_a| {imax:e}");
    println!("1e-7 s vs 1 ms steps over 10 ms: surface position {dpos:e} rad, phase current {dcur:e} A");
    // Issue 9's bound: the surface position within 1e-6 rad.
    assert!(dpos < 1e-6, "surface position differs by {dpos:e} rad");
    // The relay chatter makes the currents differ as much as a tiny input change does:
    // the same run with a 1e-9 N.m load (the perturbation ema-physics' README measures).
    let mut s = Slave::new(&guid());
    s.init();
    s.set(VR_COMMAND_POSITION, 0.05);
    s.set(VR_LOAD_TORQUE, 1e-9);
    let mut nudged = Vec::new();
    for _ in 0..10 {
        s.step(1e-3);
        nudged.push((s.get(VR_USER_POSITION), s.get(VR_CURRENT_A)));
    }
    let dnudge = coarse.iter().zip(&nudged).map(|(a, b)| (a.1 - b.1).abs()).fold(0.0, f64::max);
    println!("1e-9 N.m load: phase current {dnudge:e} A");
    // Measured: 0.74 A of a 20.5 A peak (3.6 %) over these 10 ms, far more than the
    // 9e-6 A a 1e-9 N.m load makes in that time: the sub-step switching instants differ.
    assert!(dcur < 0.05 * imax, "currents {dcur:e} A apart, peak {imax:e} A (1e-9 N.m load: {dnudge:e} A)");
}

/// A serialised state with every occurrence of `from`'s bytes replaced by `to`'s and the
/// checksum recomputed, as anyone can.
fn forge(state: &[u8], from: f64, to: f64) -> Vec<u8> {
    let mut b = state.to_vec();
    let (f, t) = (from.to_le_bytes(), to.to_le_bytes());
    let body = b.len() - 8;
    let mut hits = 0;
    let mut i = 0;
    while i + 8 <= body {
        if b[i..i + 8] == f {
            b[i..i + 8].copy_from_slice(&t);
            hits += 1;
            i += 8;
        } else {
            i += 1;
        }
    }
    assert!(hits > 0, "{from} not found in the state");
    let sum = fmi2_cs::serial::checksum(&b[..body]);
    b[body..].copy_from_slice(&sum);
    b
}

#[test]
fn a_forged_state_is_refused_value_by_value() {
    let mut a = Slave::new(&guid());
    a.enter_init();
    // Distinctive values, so their bytes are found in the state.
    assert_eq!(a.set(vr_param("solver.step"), 2.5e-6), FMI2_OK);
    assert_eq!(a.set(vr_param("supply.voltage"), 47.5), FMI2_OK);
    a.exit_init();
    a.set(VR_COMMAND_POSITION, 0.01);
    a.step(1e-3);
    let state = a.get_state();
    let b = Slave::new(&guid());
    assert_eq!(b.set_state(&state), FMI2_OK, "{}", b.last_log());
    for (from, to, want) in [
        (2.5e-6, 1e-15, "solver.step"),
        (2.5e-6, -1.0, "solver.step"),
        (47.5, f64::NAN, "not finite"),
        (47.5, 1e6, "supply.voltage"),
    ] {
        assert_eq!(b.set_state(&forge(&state, from, to)), FMI2_ERROR, "{from} -> {to} accepted");
        assert!(b.last_log().contains(want), "{want}: {}", b.last_log());
    }
    // Another build's layout hash: refused, not misread.
    let mut other = state.clone();
    other[10] ^= 0x40;
    let body = other.len() - 8;
    let sum = fmi2_cs::serial::checksum(&other[..body]);
    other[body..].copy_from_slice(&sum);
    assert_eq!(b.set_state(&other), FMI2_ERROR);
    assert!(b.last_log().contains("another build"), "{}", b.last_log());
}

#[test]
fn a_diverging_step_is_an_error_not_a_non_finite_output() {
    // Parameters each within range whose combination makes the explicit mechanics
    // unstable at the largest step: a stiff transmission between tiny inertias.
    let mut s = Slave::new(&guid());
    s.enter_init();
    for (name, v) in [("solver.step", 5e-6), ("transmission.stiffness", 1e9), ("user.inertia", 1e-6), ("motor.inertia", 1e-9), ("transmission.damping", 1e5), ("user.damping", 1e5)] {
        assert_eq!(s.set(vr_param(name), v), FMI2_OK, "{name}");
    }
    s.exit_init();
    s.set(VR_COMMAND_POSITION, 0.01);
    let mut status = FMI2_OK;
    let mut k = 0;
    while status == FMI2_OK && k < 1000 {
        status = s.step(1e-3);
        k += 1;
    }
    println!("diverged after {k} steps: {}", s.last_log());
    assert_eq!(status, FMI2_ERROR);
    assert!(s.last_log().contains("non-finite output"), "{}", s.last_log());
    assert_eq!(unsafe { exports::fmi2Reset(s.c) }, FMI2_OK);
}
