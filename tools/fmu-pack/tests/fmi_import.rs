//! A second importer: the `fmi` crate (0.8) loads the packaged FMUs and steps them, saves
//! and restores the FMU state through its serialisation, and sees the error paths.

mod common;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiStatus};

fn open(id: &str) -> Fmi2Import {
    let (out, _) = common::packaged();
    let path = out.join(format!("{id}.fmu"));
    assert!(path.is_file(), "{} missing", path.display());
    fmi::import::from_path(&path).unwrap_or_else(|e| panic!("fmi cannot open {}: {e}", path.display()))
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import.model_description().model_variable_by_name(name).unwrap_or_else(|_| panic!("no {name}")).value_reference
}

/// Runs a step command of `amp` rad for `n` steps of `h` and returns the user position after
/// each step.
fn run(import: &Fmi2Import, amp: f64, n: usize, h: f64) -> Vec<f64> {
    let mut inst = import.instantiate_cs("run", false, true).expect("fmi2Instantiate");
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let (cmd, pos) = (vr(import, "command.position"), vr(import, "user.position"));
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        inst.set_real(&[cmd], &[amp]).unwrap();
        inst.do_step(i as f64 * h, h, true).unwrap();
        let mut v = [0.0];
        inst.get_real(&[pos], &mut v).unwrap();
        out.push(v[0]);
    }
    inst.terminate().unwrap();
    out
}

#[test]
fn both_fmus_step_and_follow_a_small_step_command() {
    for id in ["ema", "ema_monitor"] {
        let import = open(id);
        let md = import.model_description();
        assert_eq!(md.co_simulation.as_ref().unwrap().model_identifier, id);
        let y = run(&import, 0.005, 300, 1e-4);
        let last = *y.last().unwrap();
        assert!(y.iter().all(|v| v.is_finite()));
        assert!((last - 0.005).abs() < 0.002, "{id}: user.position {last} after 30 ms, command 0.005");
    }
}

#[test]
fn ema_state_serialisation_round_trip_reproduces_the_run() {
    let import = open("ema");
    let mut inst = import.instantiate_cs("state", false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    let fric = vr(&import, "fault.friction_factor");
    inst.set_real(&[fric], &[2.0]).unwrap();
    inst.exit_initialization_mode().unwrap();
    let (cmd, mv) = (vr(&import, "command.position"), vr(&import, "motor.velocity"));
    let h = 1e-4;
    inst.set_real(&[cmd], &[0.01]).unwrap();
    for i in 0..100 {
        inst.do_step(i as f64 * h, h, true).unwrap();
    }
    let s = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&s).unwrap();
    let mut reference = Vec::new();
    for i in 100..200 {
        inst.do_step(i as f64 * h, h, true).unwrap();
        let mut v = [0.0];
        inst.get_real(&[mv], &mut v).unwrap();
        reference.push(v[0].to_bits());
    }
    // Restore in a fresh instance from the bytes; a tunable fault changed mid-run is part
    // of the state.
    let mut other = import.instantiate_cs("other", false, true).unwrap();
    let s2 = other.deserialize_fmu_state(&bytes).unwrap();
    other.set_fmu_state(&s2).ok().expect("fmi2SetFMUstate");
    let mut again = Vec::new();
    for i in 100..200 {
        other.do_step(i as f64 * h, h, true).unwrap();
        let mut v = [0.0];
        other.get_real(&[mv], &mut v).unwrap();
        again.push(v[0].to_bits());
    }
    assert_eq!(reference, again);
    // Corrupt bytes are refused.
    let mut bad = bytes.clone();
    let k = bad.len() / 2;
    bad[k] ^= 0x55;
    assert!(other.deserialize_fmu_state(&bad).is_err());
}

#[test]
fn errors_are_reported_and_leave_the_instance_usable() {
    let import = open("ema");
    let mut inst = import.instantiate_cs("errors", false, true).unwrap();
    // A step before initialization is illegal.
    assert!(inst.do_step(0.0, 1e-4, true).is_err());
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    let backlash = vr(&import, "fault.backlash");
    assert!(inst.set_real(&[backlash], &[f64::NAN]).is_err());
    assert!(inst.set_real(&[backlash], &[1.0]).is_err(), "out of range");
    assert!(inst.set_real(&[999_999], &[1.0]).is_err(), "unknown value reference");
    inst.exit_initialization_mode().unwrap();
    assert!(inst.do_step(0.0, 0.0, true).is_err());
    assert!(inst.do_step(0.5, 1e-4, true).is_err(), "wrong communication point");
    inst.do_step(0.0, 1e-4, true).unwrap();
    inst.reset().unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.do_step(0.0, 1e-4, true).unwrap();
}

#[test]
fn both_fmus_in_several_threads_give_the_sequential_results() {
    let sequential: Vec<Vec<u64>> = ["ema", "ema_monitor"]
        .iter()
        .map(|id| run(&open(id), 0.002, 100, 1e-4).iter().map(|v| v.to_bits()).collect())
        .collect();
    let handles: Vec<_> = (0..4)
        .map(|k| {
            std::thread::spawn(move || {
                let id = if k % 2 == 0 { "ema" } else { "ema_monitor" };
                let import = open(id);
                run(&import, 0.002, 100, 1e-4).iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
            })
        })
        .collect();
    for (k, h) in handles.into_iter().enumerate() {
        assert_eq!(h.join().unwrap(), sequential[k % 2], "thread {k}");
    }
}
