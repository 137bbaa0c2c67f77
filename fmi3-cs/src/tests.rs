//! Unit tests of the fmi3 layer through its exported C symbols, with a small test model:
//! the state table, intermediate update at the internal grid with inputs set from the
//! callback, Int64 enumerations vs Int32, the independent variable, corrupt states.

use std::ffi::{c_char, c_void, CStr};
use std::ptr::{null, null_mut};
use std::sync::OnceLock;

use model_description::{CoSimulation, DefaultExperiment, ModelDescription, Variability, Variable, LOG_CATEGORIES};

use crate::ffi::*;
use crate::{Description, Model, ModelError};

const H: f64 = 1e-3;
const VR_U: u32 = 1;
const VR_Y: u32 = 2;
const VR_N: u32 = 3;

/// y' = u on a 1 ms grid; remembers the input of every grid step.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
struct Integrator {
    u: f64,
    y: f64,
    n: i32,
    steps: u64,
    inputs: Vec<f64>,
}

impl Model for Integrator {
    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| {
            let md = ModelDescription {
                model_name: "integrator".into(),
                description: "test".into(),
                author: "t".into(),
                version: "1".into(),
                copyright: String::new(),
                license: "MIT".into(),
                generation_tool: "t".into(),
                co_simulation: CoSimulation::fmi2_cs("integrator"),
                log_categories: LOG_CATEGORIES.to_vec(),
                default_experiment: DefaultExperiment {
                    start_time: 0.0,
                    stop_time: 1.0,
                    tolerance: None,
                    step_size: H,
                },
                variables: vec![
                    Variable::real_input("u", VR_U, None, "input", 0.0),
                    Variable::real_output("y", VR_Y, None, "output"),
                    Variable::integer_parameter("n", VR_N, Variability::Fixed, "count", 1, 0, 9),
                ],
            };
            let token = md.fmi3_instantiation_token();
            Description::with_guid(md, &token)
        })
    }
    fn new() -> Self {
        Integrator { u: 0.0, y: 0.0, n: 1, steps: 0, inputs: Vec::new() }
    }
    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        match vr {
            VR_U => Ok(self.u),
            VR_Y => Ok(self.y),
            _ => Err(ModelError::new("no such Real")),
        }
    }
    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        match vr {
            VR_U => {
                self.u = v;
                Ok(())
            }
            _ => Err(ModelError::new("not settable")),
        }
    }
    fn get_integer(&self, _vr: u32) -> Result<i32, ModelError> {
        Ok(self.n)
    }
    fn set_integer(&mut self, _vr: u32, v: i32) -> Result<(), ModelError> {
        self.n = v;
        Ok(())
    }
    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        Ok(())
    }
    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError> {
        let n = (t_end / H).round() as u64;
        while self.steps < n {
            self.y += self.u * H;
            self.inputs.push(self.u);
            self.steps += 1;
        }
        Ok(())
    }
    fn internal_step(&self) -> Option<f64> {
        Some(H)
    }
}

export_fmi3!(Integrator);
use fmi3_exports::*;

thread_local! {
    // Per test thread: the layer calls the logger on the calling thread, and the tests run
    // in parallel, so a process-wide log would show one test another test's message.
    static LOG: std::cell::RefCell<Vec<String>> = const { std::cell::RefCell::new(Vec::new()) };
}

unsafe extern "C" fn logger(_env: *mut c_void, _status: fmi3Status, _cat: fmi3String, msg: fmi3String) {
    // SAFETY: the layer passes NUL-terminated text.
    let text = unsafe { CStr::from_ptr(msg) }.to_string_lossy().into_owned();
    LOG.with(|l| l.borrow_mut().push(text));
}

fn last_log() -> String {
    LOG.with(|l| l.borrow().last().cloned().unwrap_or_default())
}

/// The environment of the intermediate-update test: the instance and the times seen.
struct Env {
    instance: fmi3Instance,
    times: Vec<f64>,
}

unsafe extern "C" fn on_intermediate(
    env: *mut c_void,
    t: f64,
    set: u8,
    _get: u8,
    _finished: u8,
    _early: u8,
    _req: *mut u8,
    _rt: *mut f64,
) {
    // SAFETY: the test passes a live `Env` as the environment.
    let env = unsafe { &mut *(env as *mut Env) };
    env.times.push(t);
    assert_eq!(set, 1);
    let u = t * 1000.0;
    // SAFETY: a live instance; one value.
    assert_eq!(unsafe { fmi3SetFloat64(env.instance, &VR_U, 1, &u, 1) }, FMI3_OK);
}

fn token() -> std::ffi::CString {
    std::ffi::CString::new(Integrator::description().guid.clone()).unwrap()
}

unsafe fn instantiate(env: *mut c_void, iu: fmi3IntermediateUpdateCallback) -> fmi3Instance {
    let t = token();
    // SAFETY: valid strings and callbacks.
    unsafe {
        fmi3InstantiateCoSimulation(c"i".as_ptr(), t.as_ptr(), null(), 0, 0, 0, 0, null(), 0, env, Some(logger), iu)
    }
}

unsafe fn step(c: fmi3Instance, t: f64, h: f64) -> fmi3Status {
    let (mut a, mut b, mut e, mut last) = (9u8, 9u8, 9u8, 0.0);
    // SAFETY: valid out-pointers.
    unsafe { fmi3DoStep(c, t, h, 0, &mut a, &mut b, &mut e, &mut last) }
}

#[test]
fn intermediate_update_at_each_internal_step_sets_inputs() {
    // The environment is reached only through this raw pointer (the callback writes through
    // it too), so no Rust reference to it is alive while the FMU calls back; freed at the end.
    let envp: *mut Env = Box::into_raw(Box::new(Env { instance: null_mut(), times: Vec::new() }));
    // SAFETY: the layer's calling conventions, all pointers live.
    unsafe {
        let c = instantiate(envp.cast(), Some(on_intermediate));
        assert!(!c.is_null());
        (*envp).instance = c;
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), FMI3_OK);
        assert_eq!(fmi3ExitInitializationMode(c), FMI3_OK);
        assert_eq!(step(c, 0.0, 0.01), FMI3_OK);
        // Nine grid points inside (0, 10 ms): 1 ms .. 9 ms.
        let env = Box::from_raw(envp);
        assert_eq!(env.times.len(), 9);
        for (k, t) in env.times.iter().enumerate() {
            assert!((t - (k + 1) as f64 * H).abs() < 1e-12, "{t}");
        }
        let mut inputs = Vec::new();
        let p = fmi_layer_common::registry::lookup(c.addr(), Integrator::description().tag).unwrap();
        inputs.extend((*(p as *const crate::api::Instance<Integrator>)).model().inputs.iter().copied());
        // The first grid step runs with the start value, each later one with the value set at its start.
        let expected: Vec<f64> = (0..10).map(|k| k as f64 * H * 1000.0).collect();
        for (a, b) in inputs.iter().zip(&expected) {
            assert!((a - b).abs() < 1e-9, "{inputs:?}");
        }
        // Inside the callback's state only inputs are settable; outside it, the state is StepMode again.
        assert_eq!(fmi3SetInt32(c, &VR_N, 1, &3, 1), FMI3_ERROR);
        assert!(last_log().contains("cannot be set in state StepMode"), "{}", last_log());
        fmi3FreeInstance(c);
    }
}

#[test]
fn a_null_step_output_is_refused_before_the_step_is_taken() {
    // SAFETY: the layer's calling conventions; the NULL out-pointers are the point of the test.
    unsafe {
        let c = instantiate(null_mut(), None);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), FMI3_OK);
        assert_eq!(fmi3ExitInitializationMode(c), FMI3_OK);
        let (mut a, mut b, mut e, mut last) = (9u8, 9u8, 9u8, 0.0);
        assert_eq!(fmi3DoStep(c, 0.0, 0.5, 0, &mut a, &mut b, null_mut(), &mut last), FMI3_ERROR);
        assert!(last_log().contains("earlyReturn is NULL"), "{}", last_log());
        assert_eq!(fmi3DoStep(c, 0.0, 0.5, 0, &mut a, &mut b, &mut e, null_mut()), FMI3_ERROR);
        assert!(last_log().contains("lastSuccessfulTime is NULL"), "{}", last_log());
        // Nothing moved: the same step from 0 is taken again (had the model advanced, 0 would
        // be refused as the wrong communication point) and ends at 0.5.
        assert_eq!(step(c, 0.0, 0.5), FMI3_OK, "{}", last_log());
        let mut t = 9.0;
        assert_eq!(fmi3GetFloat64(c, &0, 1, &mut t, 1), FMI3_OK);
        assert_eq!(t, 0.5);
        fmi3FreeInstance(c);
    }
}

#[test]
fn state_table_types_and_time() {
    // SAFETY: the layer's calling conventions, all pointers live.
    unsafe {
        let c = instantiate(null_mut(), None);
        assert_eq!(step(c, 0.0, 0.1), FMI3_ERROR);
        assert!(
            last_log().contains("fmi3DoStep: illegal call in state Instantiated; allowed only in StepMode"),
            "{}",
            last_log()
        );
        let mut n64 = 0i64;
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 2.0, 0, 0.0), FMI3_OK);
        assert_eq!(fmi3GetInt64(c, &VR_N, 1, &mut n64, 1), FMI3_ERROR);
        assert!(last_log().contains("is the Int32 n, not Int64"), "{}", last_log());
        let mut n = 0i32;
        assert_eq!(fmi3GetInt32(c, &VR_N, 1, &mut n, 2), FMI3_ERROR, "nValues differs");
        assert_eq!(fmi3GetInt32(c, &VR_N, 1, &mut n, 1), FMI3_OK);
        assert_eq!(fmi3SetInt32(c, &VR_N, 1, &10, 1), FMI3_ERROR);
        assert!(last_log().contains("outside its range"), "{}", last_log());
        let nan = f64::NAN;
        assert_eq!(fmi3SetFloat64(c, &VR_U, 1, &nan, 1), FMI3_ERROR);
        assert_eq!(fmi3ExitInitializationMode(c), FMI3_OK);
        assert_eq!(step(c, 2.0, 0.5), FMI3_OK);
        let mut t = 0.0;
        assert_eq!(fmi3GetFloat64(c, &0, 1, &mut t, 1), FMI3_OK);
        assert_eq!(t, 2.5);
        let mut f = 0.0f32;
        assert_eq!(fmi3GetFloat32(c, &VR_U, 1, &mut f, 1), FMI3_ERROR);
        assert!(last_log().contains("not Float32"), "{}", last_log());
        assert_eq!(fmi3EnterEventMode(c), FMI3_ERROR);
        assert!(last_log().contains("no event mode"), "{}", last_log());
        // FMU state: a corrupt serialisation is refused with a message.
        let mut s: fmi3FMUState = null_mut();
        assert_eq!(fmi3GetFMUState(c, &mut s), FMI3_OK);
        let mut size = 0usize;
        assert_eq!(fmi3SerializedFMUStateSize(c, s, &mut size), FMI3_OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), size), FMI3_OK);
        let mut s2: fmi3FMUState = null_mut();
        assert_eq!(fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut s2), FMI3_OK);
        bytes[size / 2] ^= 1;
        let mut s3: fmi3FMUState = null_mut();
        assert_eq!(fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut s3), FMI3_ERROR);
        assert!(last_log().contains("fmi3DeserializeFMUState: serialized FMU state"), "{}", last_log());
        assert_eq!(fmi3SetFMUState(c, s2), FMI3_OK);
        assert_eq!(fmi3FreeFMUState(c, &mut s), FMI3_OK);
        assert_eq!(fmi3FreeFMUState(c, &mut s2), FMI3_OK);
        assert_eq!(fmi3Terminate(c), FMI3_OK);
        fmi3FreeInstance(c);
        assert!(fmi3InstantiateModelExchange(c"m".as_ptr(), null(), null(), 0, 0, null_mut(), Some(logger)).is_null());
        assert!(last_log().contains("only Co-Simulation"));
        let bad = c"{wrong}";
        let x = fmi3InstantiateCoSimulation(
            c"i".as_ptr(),
            bad.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            Some(logger),
            None,
        );
        assert!(x.is_null());
        assert!(last_log().contains("instantiationToken {wrong} does not match"), "{}", last_log());
        let _ = CStr::from_ptr(fmi3GetVersion() as *const c_char);
    }
}
