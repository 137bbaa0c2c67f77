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
//! The EMA's physics called directly is the smaller denominator; given the EMA FMU's unpacked
//! folder (`EMA_FMU_DIR`, which `scripts/bench-health.sh` sets), the EMA FMU is also timed
//! through its own FMI functions (dlopen of `binaries/linux64/ema.so`, the sine set on
//! `command.position` at each 1e-4 s step, every Real output read), the fairer denominator:
//! what the EMA costs a master at the same communication step. Both ratios are printed.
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

/// The EMA FMU's FMI functions, from its shared library.
struct EmaFmu {
    guid: String,
    uri: String,
    outputs: Vec<u32>,
    instantiate: unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component,
    setup: unsafe extern "C" fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status,
    enter: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    exit: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    set_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
    get_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
    do_step: unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status,
    free: unsafe extern "C" fn(fmi2Component),
}

extern "C" {
    fn dlopen(filename: *const std::ffi::c_char, flag: std::ffi::c_int) -> *mut std::ffi::c_void;
    fn dlsym(handle: *mut std::ffi::c_void, symbol: *const std::ffi::c_char) -> *mut std::ffi::c_void;
}

/// The value of attribute `name` in an XML tag's text.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    tag[start..].split('"').next()
}

/// The function `name` of the library `h`, as the function pointer type `F`.
///
/// # Safety
/// `h` a handle from dlopen; `F` the symbol's function pointer type.
unsafe fn symbol<F: Copy>(h: *mut std::ffi::c_void, name: &str) -> F {
    assert_eq!(std::mem::size_of::<F>(), std::mem::size_of::<*mut std::ffi::c_void>());
    let n = std::ffi::CString::new(name).expect("no NUL");
    // SAFETY: the caller's contract.
    let p = unsafe { dlsym(h, n.as_ptr()) };
    assert!(!p.is_null(), "{name} not in the EMA FMU");
    // SAFETY: a function pointer of the symbol's type (the caller's contract), of the size checked
    unsafe { std::mem::transmute_copy::<*mut std::ffi::c_void, F>(&p) }
}

impl EmaFmu {
    /// Loads the EMA FMU unpacked in `dir`: its library, GUID and Real outputs.
    fn load(dir: &str) -> EmaFmu {
        let xml = std::fs::read_to_string(format!("{dir}/modelDescription.xml")).expect("modelDescription.xml");
        let guid = attribute(&xml, "guid").expect("guid").to_string();
        // every Real output: a ScalarVariable with causality "output" whose type element is Real
        let outputs = xml
            .split("<ScalarVariable")
            .skip(1)
            .filter(|v| {
                attribute(v, "causality") == Some("output")
                    && v.split("</ScalarVariable>").next().is_some_and(|b| b.contains("<Real"))
            })
            .map(|v| attribute(v, "valueReference").expect("valueReference").parse().expect("a number"))
            .collect();
        let lib = std::ffi::CString::new(format!("{dir}/binaries/linux64/ema.so")).expect("no NUL");
        // SAFETY: dlopen / dlsym of a C library with valid strings; the symbols are the FMI
        // 2.0 functions of the types declared (fmi2Functions.h).
        unsafe {
            // RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND: the library's own fmi2 symbols, not this
            // program's (it links the health FMU's)
            let h = dlopen(lib.as_ptr(), 2 | 8);
            assert!(!h.is_null(), "dlopen {lib:?}");
            EmaFmu {
                guid,
                uri: format!("file://{}/resources", std::fs::canonicalize(dir).expect("EMA FMU dir").display()),
                outputs,
                instantiate: symbol(h, "fmi2Instantiate"),
                setup: symbol(h, "fmi2SetupExperiment"),
                enter: symbol(h, "fmi2EnterInitializationMode"),
                exit: symbol(h, "fmi2ExitInitializationMode"),
                set_real: symbol(h, "fmi2SetReal"),
                get_real: symbol(h, "fmi2GetReal"),
                do_step: symbol(h, "fmi2DoStep"),
                free: symbol(h, "fmi2FreeInstance"),
            }
        }
    }

    /// The sine through the EMA FMU for `n` steps of `DT`: the time.
    fn run(&self, n: usize) -> f64 {
        let cb = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let cmd = StandardCommand::Sine.command();
        let guid = std::ffi::CString::new(self.guid.as_str()).expect("no NUL");
        let uri = std::ffi::CString::new(self.uri.as_str()).expect("no NUL");
        let mut r = vec![0.0; self.outputs.len()];
        const VR_COMMAND_POSITION: u32 = 1;
        // SAFETY: the FMI 2.0 calling conventions: valid strings and arrays of the stated sizes.
        unsafe {
            let c = (self.instantiate)(c"ema".as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), uri.as_ptr(), &cb, 0, 0);
            assert!(!c.is_null());
            assert_eq!((self.setup)(c, 0, 0.0, 0.0, 0, 0.0), FMI2_OK);
            assert_eq!((self.enter)(c), FMI2_OK);
            assert_eq!((self.exit)(c), FMI2_OK);
            let t0 = Instant::now();
            let mut t = 0.0;
            for _ in 0..n {
                let u = cmd.value(t);
                assert_eq!((self.set_real)(c, &VR_COMMAND_POSITION, 1, &u), FMI2_OK);
                assert_eq!((self.do_step)(c, t, DT, 1), FMI2_OK);
                t += DT;
                assert_eq!((self.get_real)(c, self.outputs.as_ptr(), self.outputs.len(), r.as_mut_ptr()), FMI2_OK);
            }
            let elapsed = t0.elapsed().as_secs_f64();
            (self.free)(c);
            elapsed
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = args.next().expect("usage: bench_health <resources dir> [seconds]");
    let seconds: f64 = args.next().map(|s| s.parse().expect("seconds")).unwrap_or(2.0);
    let update: f64 = args.next().map(|s| s.parse().expect("update period")).unwrap_or(UPDATE_PERIOD_DEFAULT);
    let n = (seconds / DT).round() as usize;
    let uri = format!("file://{}", std::fs::canonicalize(&dir).expect("resources dir").display());
    let ema_fmu = std::env::var("EMA_FMU_DIR").ok().filter(|d| !d.is_empty()).map(|d| EmaFmu::load(&d));
    let (mut best_ema, mut best_mon, mut best_health, mut estimates) = (f64::INFINITY, f64::INFINITY, f64::INFINITY, 0);
    let mut best_ema_fmu = f64::INFINITY;
    for _ in 0..ROUNDS {
        if let Some(e) = &ema_fmu {
            best_ema_fmu = best_ema_fmu.min(e.run(n));
        }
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
    let per_step = |x: f64| 1e9 * x / n as f64;
    println!(
        "health per step  {:8.1} ns (SetReal 12 + DoStep + GetReal 25 + GetBoolean 3 + GetInteger 2)",
        per_step(best_health)
    );
    println!("health / EMA physics {:8.1} %", 100.0 * best_health / best_ema);
    if ema_fmu.is_some() {
        println!(
            "EMA FMU (FMI)    {:8.3} ms per simulated second (SetReal 1 + DoStep + GetReal {} per step)",
            per_s(best_ema_fmu),
            ema_fmu.as_ref().map_or(0, |e| e.outputs.len())
        );
        println!("health / EMA FMU {:8.1} %", 100.0 * best_health / best_ema_fmu);
    }
}
