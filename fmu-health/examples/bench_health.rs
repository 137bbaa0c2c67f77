//! The health FMU's cost per simulated second against the EMA's (issue 11: at most 20 %).
//!
//! The EMA and the monitor run the standard sine with their physics called directly
//! (`ema_physics`, no FMI layer: the EMA FMU costs that plus its layer, so the ratio printed
//! is an upper bound of the health FMU's cost relative to the EMA FMU); their outputs at each
//! 1e-4 s communication point are then fed to the health FMU through its exported FMI
//! functions, as a master would: fmi2SetReal of the 12 inputs, fmi2DoStep, fmi2GetReal /
//! GetBoolean / GetInteger of every output. The maps are read from the resources folder
//! given as the first argument (the archive's `resources/`). Best of `ROUNDS` rounds.
//!
//! `cargo run --release -p fmu-health --example bench_health -- <resources dir> [seconds [update period]]`

use std::time::Instant;

use ema_health::fmi2_exports as f;
use ema_health::*;
use ema_physics::{Ema, Inputs, Monitor, Params, StandardCommand};
use fmi2_cs::ffi::*;

const DT: f64 = 1e-4;
const ROUNDS: usize = 5;

type Rows = Vec<[f64; 6]>;

fn row(o: ema_physics::Outputs) -> [f64; 6] {
    [o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque, o.current_reference]
}

/// The sine through a model's physics for `n` steps: its rows at t_0..t_n, and the time.
fn physics<M: ema_physics::sim::Model>(mut m: M, n: usize) -> (Rows, f64) {
    let cmd = StandardCommand::Sine.command();
    let mut rows = vec![[0.0; 6]];
    rows.reserve(n);
    let t0 = Instant::now();
    for k in 0..n {
        let t = k as f64 * DT;
        m.set_inputs(Inputs { command_position: cmd.value(t), load_torque: 0.0 }).expect("finite");
        m.advance_to(t + DT);
        rows.push(row(m.outputs()));
    }
    (rows, t0.elapsed().as_secs_f64())
}

/// The health FMU over the recorded rows, through FMI: the time, and the estimates made.
fn health(uri: &str, update_period: f64, ema: &Rows, mon: &Rows) -> (f64, i32) {
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let guid = std::ffi::CString::new(GUID).expect("no NUL");
    let uri = std::ffi::CString::new(uri).expect("no NUL");
    let inputs: Vec<u32> = (0..6).map(|c| VR_EMA0 + c).chain((0..6).map(|c| VR_MONITOR0 + c)).collect();
    // every Real output of the table
    let reals: Vec<u32> = model_description()
        .variables
        .iter()
        .filter(|v| v.causality == model_description::Causality::Output)
        .filter(|v| v.base_type() == model_description::BaseType::Real)
        .map(|v| v.value_reference)
        .collect();
    let bools = [VR_CORRELATION_VALID, VR_LINE_VALID, VR_ESTIMATE_VALID];
    let ints = [VR_STATE, VR_ESTIMATE_COUNT];
    let (mut r, mut b, mut i) = (vec![0.0; reals.len()], [0; 3], [0; 2]);
    // SAFETY: the FMI 2.0 calling conventions: valid strings and arrays of the stated sizes.
    unsafe {
        let c = f::fmi2Instantiate(c"bench".as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), uri.as_ptr(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(f::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
        assert_eq!(f::fmi2EnterInitializationMode(c), FMI2_OK);
        assert_eq!(f::fmi2SetReal(c, &VR_UPDATE_PERIOD, 1, &update_period), FMI2_OK);
        assert_eq!(f::fmi2ExitInitializationMode(c), FMI2_OK, "the maps in the resources folder");
        let t0 = Instant::now();
        let mut t = 0.0;
        for (e, m) in ema.iter().zip(mon) {
            let v: [f64; 12] = std::array::from_fn(|k| if k < 6 { e[k] } else { m[k - 6] });
            assert_eq!(f::fmi2SetReal(c, inputs.as_ptr(), 12, v.as_ptr()), FMI2_OK);
            assert_eq!(f::fmi2DoStep(c, t, DT, 1), FMI2_OK);
            t += DT;
            assert_eq!(f::fmi2GetReal(c, reals.as_ptr(), reals.len(), r.as_mut_ptr()), FMI2_OK);
            assert_eq!(f::fmi2GetBoolean(c, bools.as_ptr(), 3, b.as_mut_ptr()), FMI2_OK);
            assert_eq!(f::fmi2GetInteger(c, ints.as_ptr(), 2, i.as_mut_ptr()), FMI2_OK);
        }
        let elapsed = t0.elapsed().as_secs_f64();
        f::fmi2FreeInstance(c);
        (elapsed, i[1])
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = args.next().expect("usage: bench_health <resources dir> [seconds]");
    let seconds: f64 = args.next().map(|s| s.parse().expect("seconds")).unwrap_or(2.0);
    let update: f64 = args.next().map(|s| s.parse().expect("update period")).unwrap_or(UPDATE_PERIOD_DEFAULT);
    let n = (seconds / DT).round() as usize;
    let uri = format!("file://{}", std::fs::canonicalize(&dir).expect("resources dir").display());
    let (mut best_ema, mut best_mon, mut best_health, mut estimates) = (f64::INFINITY, f64::INFINITY, f64::INFINITY, 0);
    for _ in 0..ROUNDS {
        let (ema, te) = physics(Ema::new(Params::reference()).expect("reference parameters"), n);
        let (mon, tm) = physics(Monitor::new(Params::reference()).expect("reference parameters"), n);
        let (th, count) = health(&uri, update, &ema, &mon);
        (best_ema, best_mon, best_health, estimates) = (best_ema.min(te), best_mon.min(tm), best_health.min(th), count);
    }
    let per_s = |x: f64| 1e3 * x / seconds;
    println!("simulated {seconds} s of the standard sine at a {DT:e} s step, health.update_period {update} s, best of {ROUNDS}");
    println!("EMA physics      {:8.3} ms per simulated second", per_s(best_ema));
    println!("monitor physics  {:8.3} ms per simulated second", per_s(best_mon));
    println!("health FMU (FMI) {:8.3} ms per simulated second ({estimates} estimates)", per_s(best_health));
    println!("health / EMA     {:8.1} %", 100.0 * best_health / best_ema);
}
