//! Issue 9 through the EMA's exported functions: a step too long to compute is refused at
//! once, steps end exactly at tc + hc (a run of 1e-7 s steps gives the bits of a run of 1 ms
//! steps at every ms, the discrete parts acting on the internal grid only), a state saved
//! between grid points continues bit for bit, a forged serialised state is refused value by
//! value, and a diverging model gives fmi2Error instead of non-finite outputs.

use ema::common::*;
use ema::fmi2_exports as exports;
use ema::{VR_CURRENT_A, VR_CURRENT_B, VR_CURRENT_C};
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

/// Positions, velocities and phase currents after each 1 ms of a 0.05 rad step command,
/// the run cut into communication steps of `h`.
fn run_cut(h: f64, ms: usize) -> Vec<Vec<f64>> {
    let mut s = Slave::new(&guid());
    s.init();
    assert_eq!(s.set(VR_COMMAND_POSITION, 0.05), FMI2_OK);
    let per_ms = (1e-3 / h).round() as usize;
    let mut out = Vec::new();
    for _ in 0..ms {
        for _ in 0..per_ms {
            assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
        }
        out.push(state_outputs(&s));
    }
    out
}

fn state_outputs(s: &Slave) -> Vec<f64> {
    [VR_USER_POSITION, VR_USER_VELOCITY, VR_MOTOR_POSITION, VR_MOTOR_VELOCITY, VR_CURRENT_A, VR_CURRENT_B, VR_CURRENT_C]
        .map(|vr| s.get(vr))
        .to_vec()
}

fn bits(v: &[Vec<f64>]) -> Vec<Vec<u64>> {
    v.iter().map(|x| x.iter().map(|y| y.to_bits()).collect()).collect()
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
fn a_run_of_1e7_steps_gives_the_bits_of_a_run_of_1_ms_steps() {
    // With the command held, the state at a grid point does not depend on the cut: each
    // internal step is the full step from the grid state, the 1e-7 s calls between grid
    // points only show previews. (Issue 9 asked for 1e-6 rad in position.)
    let coarse = run_cut(1e-3, 40);
    let fine = run_cut(1e-7, 40);
    let imax = coarse.iter().map(|x| x[4].abs()).fold(0.0, f64::max);
    assert!(imax > 10.0, "peak phase current {imax} A: the step command must drive the motor");
    assert_eq!(bits(&fine), bits(&coarse), "1e-7 s steps vs 1 ms steps over 40 ms");
}

#[test]
fn a_state_saved_between_grid_points_continues_bit_for_bit() {
    let mut a = Slave::new(&guid());
    a.init();
    a.set(VR_COMMAND_POSITION, 0.05);
    a.step(1e-3);
    a.step(7e-7);
    // Set between grid points: held from the next one, and saved with the state.
    a.set(VR_COMMAND_POSITION, 0.02);
    let shown = a.get(VR_USER_POSITION);
    let saved = a.get_state();
    let t0 = a.t;
    let go_on = |s: &mut Slave| {
        (0..300)
            .map(|k| {
                assert_eq!(s.step(if k % 3 == 0 { 1.3e-6 } else { 4e-7 }), FMI2_OK, "{}", s.last_log());
                let mut v = state_outputs(s);
                v.extend([s.get(VR_MOTOR_TORQUE), s.get(VR_CURRENT_REFERENCE)]);
                v
            })
            .collect::<Vec<_>>()
    };
    let reference = go_on(&mut a);
    let mut b = Slave::new(&guid());
    assert_eq!(b.set_state(&saved), FMI2_OK, "{}", b.last_log());
    b.t = t0;
    assert_eq!(b.get(VR_USER_POSITION).to_bits(), shown.to_bits());
    assert_eq!(bits(&go_on(&mut b)), bits(&reference));
    // The preview is checked against the step it must be: a surface position moved by a
    // nanoradian is refused, not shown or continued from.
    let forged = forge(&saved, shown, shown + 1e-9);
    assert_eq!(b.set_state(&forged), FMI2_ERROR);
    assert!(b.last_log().contains("state.preview"), "{}", b.last_log());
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
    for (name, v) in [
        ("solver.step", 5e-6),
        ("transmission.stiffness", 1e9),
        ("user.inertia", 1e-6),
        ("motor.inertia", 1e-9),
        ("transmission.damping", 1e5),
        ("user.damping", 1e5),
    ] {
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
