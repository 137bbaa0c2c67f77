//! `ema_phm._core`: the Python extension module of the `ema_phm` package. It owns only the
//! conversion between Python and the `ema_phm` library (numpy arrays, dicts, JSON for the
//! map and identification structures) and the per-thread FMU instances; every number comes
//! from the library the `ema-phm` CLI uses (runner, analysis, maps, identification), so the
//! package cannot drift from the CLI.
//!
//! - FMU runs release the GIL (`Python::detach`), so threads of one process (dask threads,
//!   a `ThreadPoolExecutor`) run FMUs in parallel; each OS thread keeps its own EMA and
//!   monitor instances (and the nominal monitor traces of the standard commands), reused
//!   from call to call as the CLI's workers reuse theirs.
//! - Errors become `ema_phm.FmuError` (a `RuntimeError`) whose message is the library's error
//!   chain, with the FMU's own log messages ("the FMU said: ...") when an FMI call failed: the
//!   module installs `ema_phm::fmu_log`'s collector as the process's `log` logger, as the CLI
//!   binary does.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::SystemTime;

use anyhow::{anyhow, Context, Result};
use ema_phm::analysis::{analyse, RunAnalysis};
use ema_phm::campaign::{default_campaign, map_scenarios, MapParam, MapResult};
use ema_phm::config::StudyConfig;
use ema_phm::correlation::correlation as corr_eq2;
use ema_phm::fault_map::FaultMap;
use ema_phm::faults::FaultKind;
use ema_phm::fmu_runner::FmuInstance;
use ema_phm::levels::{map_levels as lib_map_levels, nominal_faults as lib_nominal_faults};
use ema_phm::model_description::FmuSpec;
use ema_phm::scenario::{Scenario, StdCommand, DEFAULT_DT};
use ema_phm::spectrum::{
    amplitude_spectrum, expected_fundamental as lib_expected_fundamental, Line, Lines, LINE_NAMES,
};
use ema_phm::sweep::{monitor_traces, Pair};
use ema_phm::trace::Trace;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

// module `ema_phm`: the package re-exports it there, so a pickled error (from a dask worker)
// is found again by name
create_exception!(
    ema_phm,
    FmuError,
    PyRuntimeError,
    "A run or an analysis failed; the message carries the FMU's log messages when an FMI call failed."
);

fn fmu_error(e: anyhow::Error) -> PyErr {
    FmuError::new_err(format!("{e:#}"))
}

/// What identifies an FMU file on disk: a rebuilt archive at the same path is a new FMU
/// (instances and parsed descriptions are not reused across it).
#[derive(Clone, PartialEq, Eq, Hash)]
struct FileKey {
    path: PathBuf,
    len: u64,
    modified: Option<SystemTime>,
}

impl FileKey {
    fn of(path: &Path) -> Result<FileKey> {
        let meta = std::fs::metadata(path).with_context(|| format!("cannot open FMU {}", path.display()))?;
        let path = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        Ok(FileKey { path, len: meta.len(), modified: meta.modified().ok() })
    }
}

/// The opened pairs (parsed descriptions), shared by every thread of the process.
fn open_pair(ema: &Path, monitor: &Path) -> Result<Pair> {
    static PAIRS: OnceLock<Mutex<HashMap<(FileKey, FileKey), Pair>>> = OnceLock::new();
    let key = (FileKey::of(ema)?, FileKey::of(monitor)?);
    let pairs = PAIRS.get_or_init(Default::default);
    if let Some(p) = pairs.lock().map_err(|_| anyhow!("pair cache poisoned"))?.get(&key) {
        return Ok(p.clone());
    }
    let p = Pair::open(ema, monitor)?;
    pairs.lock().map_err(|_| anyhow!("pair cache poisoned"))?.insert(key, p.clone());
    Ok(p)
}

/// The live instances of one OS thread, by FMU file.
struct ThreadFmus {
    instances: HashMap<FileKey, FmuInstance>,
    /// nominal monitor traces of the standard commands, by (monitor file, command)
    monitor_traces: HashMap<(FileKey, StdCommand), Trace>,
}

thread_local! {
    static FMUS: RefCell<ThreadFmus> =
        RefCell::new(ThreadFmus { instances: HashMap::new(), monitor_traces: HashMap::new() });
}

/// Run `f` on this thread's instance of the FMU `spec` (created on first use).
fn with_instance<T>(spec: &Arc<FmuSpec>, f: impl FnOnce(&mut FmuInstance) -> Result<T>) -> Result<T> {
    let key = FileKey::of(&spec.path)?;
    FMUS.with(|cell| {
        let mut fmus = cell.borrow_mut();
        if !fmus.instances.contains_key(&key) {
            fmus.instances.retain(|k, _| k.path != key.path);
            let inst = FmuInstance::new(spec.clone())?;
            fmus.instances.insert(key.clone(), inst);
        }
        f(fmus.instances.get_mut(&key).expect("inserted above"))
    })
}

/// The nominal monitor trace of a standard command, computed once per thread.
fn monitor_trace(pair: &Pair, cmd: StdCommand) -> Result<Trace> {
    let key = (FileKey::of(&pair.monitor.path)?, cmd);
    if let Some(t) = FMUS.with(|c| c.borrow().monitor_traces.get(&key).cloned()) {
        return Ok(t);
    }
    let outs = pair.monitor_outputs();
    let tr = with_instance(&pair.monitor, |m| m.simulate(&cmd.scenario(), &[], &outs))?;
    FMUS.with(|c| c.borrow_mut().monitor_traces.insert(key, tr.clone()));
    Ok(tr)
}

fn std_command(name: &str) -> PyResult<StdCommand> {
    StdCommand::from_name(name).ok_or_else(|| {
        let known = StdCommand::ALL.map(|c| c.name()).join(", ");
        PyValueError::new_err(format!("unknown command `{name}` ({known})"))
    })
}

fn fault_kind(key: &str) -> PyResult<FaultKind> {
    FaultKind::ALL.into_iter().find(|f| f.key() == key || f.var() == key).ok_or_else(|| {
        let known = FaultKind::ALL.map(|f| f.key()).join(", ");
        PyValueError::new_err(format!("unknown fault `{key}` ({known}, or their FMU variable names)"))
    })
}

/// The scenario of a call: a standard command by name, or a command signal (time, value).
fn scenario_of(
    command: Option<&str>,
    signal: Option<(Vec<f64>, Vec<f64>)>,
    closed_loop: bool,
    dt: f64,
) -> PyResult<Scenario> {
    match (command, signal) {
        (Some(c), None) => Ok(std_command(c)?.scenario()),
        (None, Some((time, value))) => {
            if time.len() != value.len() || time.len() < 2 {
                return Err(PyValueError::new_err(format!(
                    "a command signal needs time and value of one length >= 2 (got {} and {})",
                    time.len(),
                    value.len()
                )));
            }
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(PyValueError::new_err(format!("dt must be > 0 (got {dt})")));
            }
            let t0 = time[0];
            Ok(Scenario::from_table("signal", time.iter().map(|t| t - t0).collect(), value, closed_loop, dt))
        }
        _ => Err(PyValueError::new_err("give either a standard command or a command signal (time, value)")),
    }
}

fn trace_dict<'py>(py: Python<'py>, tr: Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", PyArray1::from_vec(py, tr.time))?;
    for (n, c) in tr.names.into_iter().zip(tr.columns) {
        d.set_item(n, PyArray1::from_vec(py, c))?;
    }
    Ok(d)
}

/// The flat record of one run's analysis: `c.<signal>`, `mean_motor_speed`, and for the
/// motor and user velocities each line's `freq` and `amp` (NaN where not found).
fn analysis_row(a: &RunAnalysis) -> Vec<(String, f64)> {
    let mut row: Vec<(String, f64)> = a.corr.iter().map(|(s, c)| (format!("c.{s}"), *c)).collect();
    row.push(("mean_motor_speed".into(), a.mean_motor_speed));
    let line = |row: &mut Vec<(String, f64)>, name: String, l: Option<Line>| {
        row.push((format!("{name}.freq"), l.map(|l| l.freq).unwrap_or(f64::NAN)));
        row.push((format!("{name}.amp"), l.map(|l| l.amp).unwrap_or(f64::NAN)));
    };
    for (side, lines, dominant) in
        [("motor", &a.motor_lines, a.motor_dominant), ("user", &a.user_lines, a.user_dominant)]
    {
        for (k, (name, _)) in LINE_NAMES.iter().enumerate() {
            line(&mut row, format!("{side}_lines.{name}"), lines.as_ref().map(|l: &Lines| l.all()[k]));
        }
        line(&mut row, format!("{side}_dominant"), dominant);
    }
    row
}

fn row_dict<'py>(py: Python<'py>, row: Vec<(String, f64)>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in row {
        d.set_item(k, v)?;
    }
    Ok(d)
}

fn slice(a: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
    Ok(a.as_array().to_vec())
}

fn to_json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(format!("cannot serialise: {e}")))
}

/// Run one FMU (EMA or monitor) under a standard command or a command signal; returns the
/// outputs as numpy arrays on the scenario's grid, with `time`.
#[pyfunction]
#[pyo3(signature = (
    fmu, command=None, time=None, value=None, closed_loop=true, dt=DEFAULT_DT, params=Vec::new(), outputs=None
))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    fmu: PathBuf,
    command: Option<&str>,
    time: Option<PyReadonlyArray1<'py, f64>>,
    value: Option<PyReadonlyArray1<'py, f64>>,
    closed_loop: bool,
    dt: f64,
    params: Vec<(String, f64)>,
    outputs: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let signal = match (time, value) {
        (Some(t), Some(v)) => Some((slice(&t)?, slice(&v)?)),
        (None, None) => None,
        _ => return Err(PyValueError::new_err("a command signal needs both time and value")),
    };
    let sc = scenario_of(command, signal, closed_loop, dt)?;
    let tr = py
        .detach(|| -> Result<Trace> {
            let spec = open_spec(&fmu)?;
            let outs = match outputs {
                Some(o) => o,
                None => {
                    let mut o: Vec<String> = ema_phm::signals::COMMON_OUTPUTS.iter().map(|s| s.to_string()).collect();
                    o.extend(ema_phm::signals::CURRENTS.iter().filter(|c| spec.has(c)).map(|s| s.to_string()));
                    o
                }
            };
            with_instance(&spec, |inst| inst.simulate(&sc, &params, &outs))
        })
        .map_err(fmu_error)?;
    trace_dict(py, tr)
}

/// Parsed descriptions of single FMUs, shared by every thread of the process.
fn open_spec(path: &Path) -> Result<Arc<FmuSpec>> {
    static SPECS: OnceLock<Mutex<HashMap<FileKey, Arc<FmuSpec>>>> = OnceLock::new();
    let key = FileKey::of(path)?;
    let specs = SPECS.get_or_init(Default::default);
    if let Some(s) = specs.lock().map_err(|_| anyhow!("description cache poisoned"))?.get(&key) {
        return Ok(s.clone());
    }
    let s = Arc::new(FmuSpec::open(path)?);
    specs.lock().map_err(|_| anyhow!("description cache poisoned"))?.insert(key, s.clone());
    Ok(s)
}

/// Run the EMA (with `faults` and `params`) and the nominal monitor on the same command, and
/// reduce the pair as the CLI's `run` does. Returns `(ema_trace, monitor_trace, analysis)`.
#[pyfunction]
#[pyo3(signature = (
    ema, monitor, command=None, time=None, value=None, closed_loop=true, dt=DEFAULT_DT, faults=Vec::new(),
    params=Vec::new()
))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    ema: PathBuf,
    monitor: PathBuf,
    command: Option<&str>,
    time: Option<PyReadonlyArray1<'py, f64>>,
    value: Option<PyReadonlyArray1<'py, f64>>,
    closed_loop: bool,
    dt: f64,
    faults: Vec<(String, f64)>,
    params: Vec<(String, f64)>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let signal = match (time, value) {
        (Some(t), Some(v)) => Some((slice(&t)?, slice(&v)?)),
        (None, None) => None,
        _ => return Err(PyValueError::new_err("a command signal needs both time and value")),
    };
    let sc = scenario_of(command, signal, closed_loop, dt)?;
    let (e, m, a) = py
        .detach(|| -> Result<(Trace, Trace, RunAnalysis)> {
            let pair = open_pair(&ema, &monitor)?;
            let mut set = faults.clone();
            set.extend(params.iter().cloned());
            let e = with_instance(&pair.ema, |i| i.simulate(&sc, &set, &pair.ema_outputs()))?;
            let m = with_instance(&pair.monitor, |i| i.simulate(&sc, &[], &pair.monitor_outputs()))?;
            let a = analyse(&sc, &faults, &e, &m, pair.motor)?;
            Ok((e, m, a))
        })
        .map_err(fmu_error)?;
    Ok((trace_dict(py, e)?, trace_dict(py, m)?, row_dict(py, analysis_row(&a))?))
}

/// One run of a batch: a standard command, the fault levels and the physical parameters
/// set on the EMA (the monitor stays nominal: it is the ideal model the EMA is compared with).
type BatchRun = (String, Vec<(String, f64)>, Vec<(String, f64)>);

/// A batch of EMA runs against the nominal monitor, each reduced as the CLI's campaign
/// reduces a run (`ema_phm::analysis::analyse`); one flat record per run (see
/// `analysis_row`), in order. This is the task of a dask campaign: the whole batch runs in
/// Rust with the GIL released.
#[pyfunction]
fn run_batch<'py>(
    py: Python<'py>,
    ema: PathBuf,
    monitor: PathBuf,
    runs: Vec<BatchRun>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let cmds: Vec<StdCommand> = runs.iter().map(|r| std_command(&r.0)).collect::<PyResult<_>>()?;
    let rows = py
        .detach(|| -> Result<Vec<Vec<(String, f64)>>> {
            let pair = open_pair(&ema, &monitor)?;
            let outs = pair.ema_outputs();
            let mut rows = Vec::with_capacity(runs.len());
            for (k, ((_, faults, params), cmd)) in runs.iter().zip(&cmds).enumerate() {
                let sc = cmd.scenario();
                let mon = monitor_trace(&pair, *cmd)?;
                let mut set = faults.clone();
                set.extend(params.iter().cloned());
                let a = with_instance(&pair.ema, |i| i.simulate(&sc, &set, &outs))
                    .and_then(|tr| analyse(&sc, faults, &tr, &mon, pair.motor))
                    .with_context(|| format!("run {k} of the batch ({} with {set:?})", cmd.name()))?;
                rows.push(analysis_row(&a));
            }
            Ok(rows)
        })
        .map_err(fmu_error)?;
    rows.into_iter().map(|r| row_dict(py, r)).collect()
}

/// The CLI's default three-map campaign (`ema-phm maps`): the same library call, on all
/// cores (rayon). Returns the JSON of the maps with their parameter and quality
/// (`[{"param", "map", "quality"}]`), the paper's three maps in order.
#[pyfunction]
#[pyo3(signature = (ema, monitor, friction_levels=8, coil_levels=6))]
fn default_maps(
    py: Python<'_>,
    ema: PathBuf,
    monitor: PathBuf,
    friction_levels: usize,
    coil_levels: usize,
) -> PyResult<String> {
    let maps = py
        .detach(|| -> Result<Vec<MapResult>> {
            let pair = open_pair(&ema, &monitor)?;
            let cfg = StudyConfig { map_g1_levels: friction_levels, map_g2_levels: coil_levels, ..Default::default() };
            let monitors = monitor_traces(&pair, &map_scenarios())?;
            Ok(default_campaign(&pair, &monitors, &cfg)?.default_maps)
        })
        .map_err(fmu_error)?;
    to_json(&maps)
}

/// The levels of a fault on a map, as the CLI takes them from the FMU's description
/// (nominal .. min(max, cap)).
#[pyfunction]
fn map_levels<'py>(
    py: Python<'py>,
    ema: PathBuf,
    monitor: PathBuf,
    fault: &str,
    n: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let f = fault_kind(fault)?;
    let pair = open_pair(&ema, &monitor).map_err(fmu_error)?;
    Ok(PyArray1::from_vec(py, lib_map_levels(&pair, f, n).map_err(fmu_error)?))
}

/// The nominal value of every study fault, as the FMU declares it: `[(variable, value)]`.
#[pyfunction]
fn nominal_faults(ema: PathBuf, monitor: PathBuf) -> PyResult<Vec<(String, f64)>> {
    let pair = open_pair(&ema, &monitor).map_err(fmu_error)?;
    Ok(lib_nominal_faults(&pair).map_err(fmu_error)?.into_iter().map(|(f, v)| (f.var().to_string(), v)).collect())
}

/// The paper's three map parameters: `[(command, signal, label)]`.
#[pyfunction]
fn paper_map_parameters() -> Vec<(String, String, String)> {
    MapParam::paper_default().iter().map(|p| (p.command.name().to_string(), p.signal.clone(), p.label())).collect()
}

/// A fault map as Python passes it: `(g1, g1_levels, g2, g2_levels, parameter, values)`,
/// `values[j][i]` at (g1_levels\[i\], g2_levels\[j\]). Native floats, not JSON: serde_json's
/// default float parsing is not correctly rounded (one ulp off on some values), and a map
/// must reach the library with its exact bits.
type MapArgs = (String, Vec<f64>, String, Vec<f64>, String, Vec<Vec<f64>>);

fn fault_map((g1, g1_levels, g2, g2_levels, parameter, values): MapArgs) -> FaultMap {
    FaultMap { g1, g1_levels, g2, g2_levels, parameter, values }
}

/// The quality of a map (the checks `ema-phm maps` prints); returns the JSON of its
/// `MapQuality`.
#[pyfunction]
#[pyo3(signature = (map, min_sensitivity=None))]
fn map_quality(map: MapArgs, min_sensitivity: Option<f64>) -> PyResult<String> {
    to_json(&fault_map(map).quality(min_sensitivity.unwrap_or(StudyConfig::default().min_map_sensitivity)))
}

/// Identification (paper section 6) from maps and one measured parameter per map; returns
/// the JSON of the `Identification`.
#[pyfunction]
#[pyo3(signature = (maps, measured, resolution=None))]
fn identify(maps: Vec<MapArgs>, measured: Vec<f64>, resolution: Option<usize>) -> PyResult<String> {
    let maps: Vec<FaultMap> = maps.into_iter().map(fault_map).collect();
    let res = resolution.unwrap_or(StudyConfig::default().identify_resolution);
    let id = ema_phm::identify::identify(&maps, &measured, res).map_err(|e| PyValueError::new_err(e.to_string()))?;
    to_json(&id)
}

/// C of eq. 2 (trapezoidal rule) of an EMA signal against the monitor's on grid `t`.
#[pyfunction]
fn correlation(
    x_t: PyReadonlyArray1<'_, f64>,
    x_m: PyReadonlyArray1<'_, f64>,
    t: PyReadonlyArray1<'_, f64>,
) -> PyResult<f64> {
    corr_eq2(&slice(&x_t)?, &slice(&x_m)?, &slice(&t)?).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// `(freq, amp, resolution)` of a spectrum.
type SpectrumArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, f64);
/// `(name, expected, freq, amp)` of a spectral line.
type LineRow = (String, f64, f64, f64);
/// `(name, unit, reference, min, max, integer, ema, monitor)` of a physical parameter.
type ParamRow = (String, String, f64, f64, f64, bool, bool, bool);

/// Amplitude spectrum (Hann window, coherent gain corrected): `(freq, amp, resolution)`.
#[pyfunction]
fn spectrum<'py>(py: Python<'py>, x: PyReadonlyArray1<'py, f64>, dt: f64) -> PyResult<SpectrumArrays<'py>> {
    let x = slice(&x)?;
    if x.len() < 4 || dt.is_nan() || dt <= 0.0 {
        return Err(PyValueError::new_err("a spectrum needs at least 4 samples and dt > 0"));
    }
    let s = amplitude_spectrum(&x, dt);
    Ok((PyArray1::from_vec(py, s.freq), PyArray1::from_vec(py, s.amp), s.resolution))
}

/// The seven precursor lines of a signal (fundamental searched within +-8 % of `f_guess`):
/// `{name: (expected, freq, amp)}`, or None if no fundamental is found.
#[pyfunction]
fn spectral_lines(x: PyReadonlyArray1<'_, f64>, dt: f64, f_guess: f64) -> PyResult<Option<Vec<LineRow>>> {
    let x = slice(&x)?;
    if x.len() < 4 || dt.is_nan() || dt <= 0.0 {
        return Err(PyValueError::new_err("a spectrum needs at least 4 samples and dt > 0"));
    }
    let s = amplitude_spectrum(&x, dt);
    Ok(s.lines(f_guess).map(|l| {
        LINE_NAMES.iter().zip(l.all()).map(|((n, _), l)| (n.to_string(), l.expected, l.freq, l.amp)).collect()
    }))
}

/// f_M = 2 p n f_wM (eq. 7) from the mean motor speed (rad/s).
#[pyfunction]
#[pyo3(signature = (mean_motor_speed, pole_pairs=4.0, phases=3.0))]
fn expected_fundamental(mean_motor_speed: f64, pole_pairs: f64, phases: f64) -> f64 {
    lib_expected_fundamental(mean_motor_speed, pole_pairs, phases)
}

/// The standard commands as the tool runs them: `[(name, window s, closed_loop, dt s, steady_from s)]`.
#[pyfunction]
fn standard_commands() -> Vec<(String, f64, bool, f64, f64)> {
    StdCommand::ALL
        .iter()
        .map(|c| {
            let s = c.scenario();
            (s.name, s.duration, s.closed_loop, s.dt, s.steady_from)
        })
        .collect()
}

/// The faults of the study: `[(key, FMU variable, label)]`.
#[pyfunction]
fn study_faults() -> Vec<(String, String, String)> {
    FaultKind::ALL.iter().map(|f| (f.key().to_string(), f.var().to_string(), f.label().to_string())).collect()
}

/// Every physical parameter of `ema_physics::PARAMS`:
/// `[(name, unit, reference, min, max, integer, ema, monitor)]`.
#[pyfunction]
fn physical_parameters() -> Vec<ParamRow> {
    ema_physics::PARAMS
        .iter()
        .map(|p| {
            (
                p.name.to_string(),
                p.unit.to_string(),
                p.reference,
                p.min,
                p.max,
                p.integer,
                p.used_by.ema(),
                p.used_by.monitor(),
            )
        })
        .collect()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // the extension is the application here: it keeps the FMUs' messages for the errors
    ema_phm::fmu_log::install();
    m.add("FmuError", m.py().get_type::<FmuError>())?;
    m.add("DEFAULT_DT", DEFAULT_DT)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(run_batch, m)?)?;
    m.add_function(wrap_pyfunction!(default_maps, m)?)?;
    m.add_function(wrap_pyfunction!(map_levels, m)?)?;
    m.add_function(wrap_pyfunction!(nominal_faults, m)?)?;
    m.add_function(wrap_pyfunction!(paper_map_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(map_quality, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(correlation, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(spectral_lines, m)?)?;
    m.add_function(wrap_pyfunction!(expected_fundamental, m)?)?;
    m.add_function(wrap_pyfunction!(standard_commands, m)?)?;
    m.add_function(wrap_pyfunction!(physical_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(study_faults, m)?)?;
    Ok(())
}
