//! The health binding: the variables of `table.rs` over `phm::online::HealthMonitor`, bound
//! to the generic layer as a `Model`. The window is built at the first step, whose size
//! fixes the samples per window; the maps are read at the end of initialization.

use std::sync::OnceLock;

use crate::common::{builtin_command_of, check_finite_outputs, BUILTIN_NONE};
use crate::resources::load_maps;
use crate::table::*;
use crate::GUID;
use ema_physics::StandardCommand;
use fmi_layer_common::{Description, Model, ModelError};
use phm::online::{
    FaultReading, HealthConfig, HealthMaps, HealthMonitor, HealthOutputs, HealthState, Thresholds, CHANNELS,
};

/// Relative tolerance between the first communication step and the maps' sample period: a
/// host computing the step as a difference of times is a few ulps off.
const SAME_STEP: f64 = 1e-6;

/// The slot of `inputs` of an input's value reference (command.position, ema.*, monitor.*).
#[inline(always)]
fn input_index(vr: u32) -> Option<usize> {
    match vr {
        VR_COMMAND => Some(0),
        VR_EMA0..=15 => Some(1 + (vr - VR_EMA0) as usize),
        VR_MONITOR0..=25 => Some(1 + CHANNELS + (vr - VR_MONITOR0) as usize),
        _ => None,
    }
}

/// The refusal of a value reference that is no variable of the type (out of the get paths).
#[cold]
#[inline(never)]
fn no_variable(kind: &str, vr: u32) -> ModelError {
    ModelError(format!("no {kind} variable with value reference {vr}"))
}

/// The parameters as the importer set them.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Params {
    window: f64,
    update_period: f64,
    command: i32,
    command_wired: bool,
    pole_pairs: i32,
    /// degraded, fault per fault of `FAULT_ROWS`
    thresholds: [f64; 6],
}

impl Default for Params {
    fn default() -> Self {
        Params {
            window: WINDOW_DEFAULT,
            update_period: UPDATE_PERIOD_DEFAULT,
            command: 1,
            command_wired: false,
            pole_pairs: 4,
            thresholds: std::array::from_fn(|i| if i % 2 == 0 { FAULT_ROWS[i / 2].4 } else { FAULT_ROWS[i / 2].5 }),
        }
    }
}

impl Params {
    fn thresholds(&self) -> Result<Thresholds, ModelError> {
        let t = Thresholds {
            degraded: std::array::from_fn(|f| self.thresholds[2 * f]),
            fault: std::array::from_fn(|f| self.thresholds[2 * f + 1]),
        };
        for (f, row) in FAULT_ROWS.iter().enumerate() {
            if t.degraded[f] > t.fault[f] {
                return Err(ModelError(format!(
                    "health.{0}.degraded = {1} is above health.{0}.fault = {2}; expected degraded <= fault",
                    row.0, t.degraded[f], t.fault[f]
                )));
            }
        }
        Ok(t)
    }

    fn command(&self) -> Option<StandardCommand> {
        builtin_command_of(self.command).ok().flatten()
    }
}

/// The binding.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct HealthFmu {
    params: Params,
    /// command.position, ema.*, monitor.*
    inputs: [f64; 1 + 2 * CHANNELS],
    resource_location: Option<String>,
    initialized: bool,
    /// the maps read at initialization, until the first step moves them into the monitor
    maps: Option<HealthMaps>,
    monitor: Option<HealthMonitor>,
    /// the end of the last step: the time of the next sample
    last_t: f64,
    /// the Real outputs by value reference - `VR_C0`, refreshed at each step (and after a
    /// restore): a get of an output is then one load, where the match over the outputs'
    /// fields cost as much per value as the layer's own checks
    #[serde(skip, default = "rest_reals")]
    reals: [f64; REALS],
}

/// Slots of `HealthFmu::reals`: value references `VR_C0..=VR_CONSISTENCY`.
const REALS: usize = (VR_CONSISTENCY - VR_C0 + 1) as usize;

fn rest_reals() -> [f64; REALS] {
    [0.0; REALS]
}

impl HealthFmu {
    /// The outputs (the rest values before the first step). A reference: every get call
    /// reads it, and a copy per value read was half the cost of a step with 25 outputs. The
    /// rest values are a constant, not a once-cell checked at every read.
    #[inline(always)]
    fn outputs(&self) -> &HealthOutputs {
        static REST: HealthOutputs = HealthOutputs {
            correlation: [0.0; CHANNELS],
            correlation_valid: false,
            line_frequency: 0.0,
            line_amplitude: [0.0; 3],
            lines_valid: false,
            faults: [FaultReading { estimate: 0.0, low: 0.0, high: 0.0 }; 3],
            consistency: 0.0,
            estimate_valid: false,
            state: HealthState::Unknown,
            estimates: 0,
        };
        self.monitor.as_ref().map_or(&REST, |m| m.outputs())
    }

    /// Builds the window at the first step, of size `h`.
    fn build_monitor(&mut self, h: f64) -> Result<HealthMonitor, ModelError> {
        let p = &self.params;
        let window_samples = (p.window / h).round() as usize + 1;
        if let Some(m) = &self.maps {
            let step_ok = (h - m.sample_period).abs() <= SAME_STEP * m.sample_period;
            if !step_ok || window_samples != m.window_samples {
                return Err(ModelError(format!(
                    "communication step {h:e} s and health.window = {} s give {window_samples} samples; the maps \
                     for {} need a step of {:e} s and {} samples (health.window = {} s)",
                    p.window,
                    m.command,
                    m.sample_period,
                    m.window_samples,
                    (m.window_samples - 1) as f64 * m.sample_period
                )));
            }
        }
        let config = HealthConfig {
            window_samples,
            update_samples: ((p.update_period / h).round() as usize).max(1),
            pole_pairs: f64::from(p.pole_pairs),
            command: p.command().map(|c| c.name().to_string()),
            thresholds: p.thresholds()?,
        };
        HealthMonitor::new(config, self.maps.take()).map_err(ModelError)
    }

    /// Whether command.position follows the named command at `t` (always, unless wired).
    fn on_command(&self, t: f64) -> bool {
        let (Some(c), true) = (self.params.command(), self.params.command_wired) else { return true };
        let expected = c.command().value(t);
        let scale = match c.command() {
            ema_physics::Command::Sine { amplitude, .. } | ema_physics::Command::Step { amplitude, .. } => amplitude,
            ema_physics::Command::Ramp { slope, .. } => slope,
            ema_physics::Command::Constant { value } => value,
        };
        (self.inputs[0] - expected).abs() <= 1e-6 * expected.abs().max(scale.abs())
    }

    /// The Real inputs and parameters for `get_real`, apart from its fast path.
    #[inline(never)]
    fn get_real_other(&self, vr: u32) -> Result<f64, ModelError> {
        let p = &self.params;
        match vr {
            VR_COMMAND => Ok(self.inputs[0]),
            VR_EMA0..=15 => Ok(self.inputs[1 + (vr - VR_EMA0) as usize]),
            VR_MONITOR0..=25 => Ok(self.inputs[1 + CHANNELS + (vr - VR_MONITOR0) as usize]),
            VR_WINDOW => Ok(p.window),
            VR_UPDATE_PERIOD => Ok(p.update_period),
            VR_THRESHOLD0..=115 => Ok(p.thresholds[(vr - VR_THRESHOLD0) as usize]),
            _ => self.real_output(vr).ok_or_else(|| ModelError(format!("no Real variable with value reference {vr}"))),
        }
    }

    /// The Real parameters (and inputs) for `set_real`, apart from its fast path.
    #[inline(never)]
    fn set_real_parameter(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        match vr {
            VR_COMMAND => self.inputs[0] = v,
            VR_EMA0..=15 => self.inputs[1 + (vr - VR_EMA0) as usize] = v,
            VR_MONITOR0..=25 => self.inputs[1 + CHANNELS + (vr - VR_MONITOR0) as usize] = v,
            VR_WINDOW => self.params.window = v,
            VR_UPDATE_PERIOD => self.params.update_period = v,
            VR_THRESHOLD0..=115 => {
                let mut p = self.params.clone();
                p.thresholds[(vr - VR_THRESHOLD0) as usize] = v;
                if self.initialized {
                    // tunable: checked and applied at once (value not applied on refusal)
                    let t = p.thresholds()?;
                    if let Some(m) = &mut self.monitor {
                        m.set_thresholds(t);
                    }
                }
                self.params = p;
            }
            _ => return Err(ModelError(format!("value reference {vr} is not settable"))),
        }
        Ok(())
    }

    /// Refreshes `reals` from the outputs.
    fn refresh_reals(&mut self) {
        let o = self.outputs();
        let mut r = [0.0; REALS];
        let at = |vr: u32| (vr - VR_C0) as usize;
        r[..CHANNELS].copy_from_slice(&o.correlation);
        r[at(VR_LINE_FREQUENCY)] = o.line_frequency;
        r[at(VR_LINE_AMP0)..at(VR_LINE_AMP0) + 3].copy_from_slice(&o.line_amplitude);
        for (f, x) in o.faults.iter().enumerate() {
            r[at(VR_ESTIMATE0) + 3 * f..at(VR_ESTIMATE0) + 3 * f + 3].copy_from_slice(&[x.estimate, x.low, x.high]);
        }
        r[at(VR_CONSISTENCY)] = o.consistency;
        self.reals = r;
    }

    /// A Real output, by one range test and one jump: what every step's GetReal of the 25
    /// outputs runs through.
    #[inline(always)]
    fn real_output(&self, vr: u32) -> Option<f64> {
        let o = self.outputs();
        Some(match vr {
            VR_C0..=35 => o.correlation[(vr - VR_C0) as usize],
            VR_LINE_FREQUENCY => o.line_frequency,
            41..=43 => o.line_amplitude[(vr - VR_LINE_AMP0) as usize],
            VR_ESTIMATE0..=58 => {
                let (f, part) = (((vr - VR_ESTIMATE0) / 3) as usize, (vr - VR_ESTIMATE0) % 3);
                let r = &o.faults[f];
                [r.estimate, r.low, r.high][part as usize]
            }
            VR_CONSISTENCY => o.consistency,
            _ => return None,
        })
    }
}

impl Model for HealthFmu {
    /// 2: the window keeps each interval's trapezoids (`phm::online::sliding`).
    const STATE_SCHEMA: &'static str = "2";

    fn description() -> &'static Description {
        static D: OnceLock<Description> = OnceLock::new();
        D.get_or_init(|| Description::with_guid(model_description(), GUID))
    }

    fn new() -> Self {
        HealthFmu {
            params: Params::default(),
            inputs: [0.0; 1 + 2 * CHANNELS],
            resource_location: None,
            initialized: false,
            maps: None,
            monitor: None,
            last_t: 0.0,
            reals: rest_reals(),
        }
    }

    fn set_resource_location(&mut self, location: Option<&str>) {
        self.resource_location = location.map(str::to_string);
    }

    fn get_real(&self, vr: u32) -> Result<f64, ModelError> {
        // the outputs first, one load each: the values a master reads at every step
        if let VR_C0..=35 | VR_LINE_FREQUENCY..=43 | VR_ESTIMATE0..=VR_CONSISTENCY = vr {
            return Ok(self.reals[(vr - VR_C0) as usize]);
        }
        self.get_real_other(vr)
    }

    fn set_real(&mut self, vr: u32, v: f64) -> Result<(), ModelError> {
        // the inputs first, without the parameters' frame: the values a master sets at
        // every step
        if let Some(k) = input_index(vr) {
            self.inputs[k] = v;
            return Ok(());
        }
        self.set_real_parameter(vr, v)
    }

    fn get_boolean(&self, vr: u32) -> Result<bool, ModelError> {
        let o = self.outputs();
        match vr {
            VR_CORRELATION_VALID => Ok(o.correlation_valid),
            VR_LINE_VALID => Ok(o.lines_valid),
            VR_ESTIMATE_VALID => Ok(o.estimate_valid),
            VR_COMMAND_WIRED => Ok(self.params.command_wired),
            _ => Err(no_variable("Boolean", vr)),
        }
    }

    fn set_boolean(&mut self, vr: u32, v: bool) -> Result<(), ModelError> {
        match vr {
            VR_COMMAND_WIRED => {
                self.params.command_wired = v;
                Ok(())
            }
            _ => Err(ModelError(format!("no Boolean variable with value reference {vr}"))),
        }
    }

    fn get_integer(&self, vr: u32) -> Result<i32, ModelError> {
        match vr {
            VR_STATE => Ok(self.outputs().state as i32),
            VR_ESTIMATE_COUNT => Ok(i32::try_from(self.outputs().estimates).unwrap_or(i32::MAX)),
            VR_HEALTH_COMMAND => Ok(self.params.command),
            VR_POLE_PAIRS => Ok(self.params.pole_pairs),
            _ => Err(no_variable("Integer", vr)),
        }
    }

    fn set_integer(&mut self, vr: u32, v: i32) -> Result<(), ModelError> {
        match vr {
            VR_HEALTH_COMMAND => {
                // the layer checks Integer ranges, not Enumeration items
                builtin_command_of(v).map_err(|_| {
                    ModelError(format!(
                        "health.command = {v} is not one of its items ({}) (value not applied)",
                        health_command_type().item_list()
                    ))
                })?;
                self.params.command = v;
            }
            VR_POLE_PAIRS => self.params.pole_pairs = v,
            _ => return Err(ModelError(format!("no Integer variable with value reference {vr}"))),
        }
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), ModelError> {
        self.params.thresholds()?;
        let maps = match self.params.command() {
            None => None,
            Some(c) => {
                let m = load_maps(self.resource_location.as_deref())?;
                if m.command != c.name() {
                    return Err(ModelError(format!(
                        "health.command = {} ({}), but the maps in resources/ are for {}",
                        self.params.command,
                        c.name(),
                        m.command
                    )));
                }
                Some(m)
            }
        };
        self.maps = maps;
        self.monitor = None;
        self.last_t = 0.0;
        self.reals = rest_reals();
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, t_end: f64) -> Result<(), ModelError> {
        let t = self.last_t;
        if self.monitor.is_none() {
            self.monitor = Some(self.build_monitor(t_end - t)?);
        }
        let on_command = self.on_command(t);
        let ema: [f64; CHANNELS] = std::array::from_fn(|c| self.inputs[1 + c]);
        let mon: [f64; CHANNELS] = std::array::from_fn(|c| self.inputs[1 + CHANNELS + c]);
        let m = self.monitor.as_mut().ok_or_else(|| ModelError("health window not built".into()))?;
        m.push(t, ema, mon, on_command).map_err(|e| ModelError(e.to_string()))?;
        self.last_t = t_end;
        self.refresh_reals();
        let o = self.outputs();
        let f = &o.faults;
        check_finite_outputs(&o.correlation)?;
        check_finite_outputs(&[o.line_frequency, o.line_amplitude[0], o.line_amplitude[1], o.line_amplitude[2]])?;
        check_finite_outputs(&[f[0].estimate, f[0].low, f[0].high, f[1].estimate, f[1].low, f[1].high])?;
        check_finite_outputs(&[f[2].estimate, f[2].low, f[2].high, o.consistency])
    }

    fn check_restored(&mut self) -> Result<(), ModelError> {
        self.refresh_reals();
        if let Some(m) = &self.monitor {
            m.check().map_err(ModelError)?;
            let c = m.config();
            let p = &self.params;
            if c.thresholds != p.thresholds()?
                || c.pole_pairs != f64::from(p.pole_pairs)
                || c.command != p.command().map(|c| c.name().to_string())
            {
                return Err(ModelError("the health window's configuration differs from the parameters".into()));
            }
        }
        if !(self.last_t.is_finite() && self.last_t >= 0.0) || (self.monitor.is_some() && !self.initialized) {
            return Err(ModelError("restored health state inconsistent (time or initialization)".into()));
        }
        if self.params.command != BUILTIN_NONE && self.params.command().is_none() {
            return Err(ModelError(format!("health.command = {} is no item", self.params.command)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table `get_real` reads equals the outputs' fields at every step, and is rebuilt
    /// after a serialised state is restored.
    #[test]
    fn real_outputs_are_the_monitors_at_every_step() {
        let mut m = HealthFmu::new();
        m.set_integer(VR_HEALTH_COMMAND, BUILTIN_NONE).unwrap();
        m.set_real(VR_UPDATE_PERIOD, 0.01).unwrap();
        m.exit_initialization().unwrap();
        let outputs: Vec<u32> =
            (VR_C0..=35).chain(VR_LINE_FREQUENCY..=43).chain(VR_ESTIMATE0..=VR_CONSISTENCY).collect();
        let dt = 1e-4;
        for k in 0..2500 {
            let t = k as f64 * dt;
            for c in 0..CHANNELS as u32 {
                let a = 50.0 * (c as f64 + 1.0) + (2.0 * std::f64::consts::PI * 150.0 * t + f64::from(c)).sin();
                m.set_real(VR_EMA0 + c, a).unwrap();
                m.set_real(VR_MONITOR0 + c, 0.9 * a + 0.01 * (7.0 * t).cos()).unwrap();
            }
            m.do_step(t + dt).unwrap();
            for &vr in &outputs {
                assert_eq!(m.get_real(vr).unwrap().to_bits(), m.real_output(vr).unwrap().to_bits(), "vr {vr}");
            }
        }
        assert!(m.outputs().lines_valid && m.get_real(VR_LINE_FREQUENCY).unwrap() > 0.0);
        let mut restored: HealthFmu = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        restored.check_restored().unwrap();
        for &vr in &outputs {
            assert_eq!(restored.get_real(vr).unwrap().to_bits(), m.get_real(vr).unwrap().to_bits(), "vr {vr}");
        }
    }
}
