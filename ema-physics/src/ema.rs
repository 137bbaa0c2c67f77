//! The detailed EMA model (paper section 3, faults of section 5): command -> ACE -> BLDC EM
//! model -> 2-DOF mechanics with friction, backlash and stops <- aerodynamic load, sensors
//! closing the loops.
//!
//! The whole model (parameters, faults, inputs, derived coefficients and state) is one plain
//! value: `Clone` gives an exact copy, serde saves and restores it (the derived
//! coefficients are rebuilt on restore, after every restored value is checked). Time is an
//! integer step counter times the fixed step plus the part of a step already taken, so it
//! never drifts over long runs and a step can end anywhere (see `advance_to`).

use crate::bldc::{self, ElecCoeffs, ElecState};
use crate::controller::Controller;
use crate::error::{check, ModelError};
use crate::faults::{Fault, Faults};
use crate::mechanics::{MechCoeffs, MechState};
use crate::params::Params;
use crate::sensors::{Rng, Sensors};
use serde::{Deserialize, Serialize};

/// Inputs, held constant over each `advance_to` interval.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Position command theta_c at the user [rad].
    pub command_position: f64,
    /// External (aerodynamic) load torque on the surface [N.m]; positive opposes positive motion.
    pub load_torque: f64,
}

impl Inputs {
    #[inline]
    pub(crate) fn validate(&self) -> Result<(), ModelError> {
        // Fast path for the per-call case: both finite (the range is every finite value).
        if self.command_position.is_finite() && self.load_torque.is_finite() {
            return Ok(());
        }
        check("command.position", self.command_position, -f64::MAX, f64::MAX)?;
        check("load.torque", self.load_torque, -f64::MAX, f64::MAX)
    }
}

/// The signals both models have, with the same meaning.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// theta_U [rad].
    pub user_position: f64,
    /// omega_U [rad/s].
    pub user_velocity: f64,
    /// theta_M [rad].
    pub motor_position: f64,
    /// omega_M [rad/s].
    pub motor_velocity: f64,
    /// Electromagnetic torque T_M after saturation, mean over the last `advance_to` interval [N.m].
    pub motor_torque: f64,
    /// ACE reference current I_ref, mean over the last `advance_to` interval [A].
    pub current_reference: f64,
}

/// The complete dynamic state of the detailed model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EmaState {
    /// Whole internal steps taken; time = steps * h + past_grid.
    pub steps: u64,
    /// Time already integrated past the grid point `steps * h`, in [0, h) [s]: nonzero only
    /// after an `advance_to` that ended between grid points.
    pub past_grid: f64,
    pub elec: ElecState,
    pub mech: MechState,
    pub rng: Rng,
    /// Motor torque of the last internal step [N.m].
    pub motor_torque: f64,
    /// Reference current of the last internal step [A].
    pub current_reference: f64,
    /// Mean motor torque over the last `advance_to` interval (the `Outputs` value) [N.m].
    pub mean_motor_torque: f64,
    /// Mean reference current over the last `advance_to` interval (the `Outputs` value) [A].
    pub mean_current_reference: f64,
}

/// Everything the inner loop reads, derived from parameters, faults and configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Coeffs {
    elec: ElecCoeffs,
    mech: MechCoeffs,
    ctrl: Controller,
    sens: Sensors,
    /// Sectors of electrical angle per rad of motor angle: 6 p / pi.
    angle_gain: f64,
    feedback: f64,
}

impl Coeffs {
    fn new(p: &Params, f: &Faults, closed_loop: bool) -> Coeffs {
        let h = p.step;
        let r_ll = 2.0 * p.phase_resistance;
        let l_ll = 2.0 * p.phase_inductance;
        let decay = libm::exp(-h * r_ll / l_ll);
        let ff = f.friction_factor;
        let user_tmax = p.torque_max * p.gear_ratio;
        Coeffs {
            elec: ElecCoeffs {
                h,
                half_vdc: 0.5 * p.supply_voltage,
                r_ll,
                r_over_l: r_ll / l_ll,
                decay,
                gain: (1.0 - decay) / r_ll,
                band: p.hysteresis,
                ke: [
                    p.back_emf_constant * (1.0 - f.coil_short[0]),
                    p.back_emf_constant * (1.0 - f.coil_short[1]),
                    p.back_emf_constant * (1.0 - f.coil_short[2]),
                ],
                eccentricity: f.eccentricity,
                torque_max: p.torque_max,
            },
            mech: MechCoeffs {
                h,
                inv_ratio: 1.0 / p.gear_ratio,
                motor_h_over_j: h / p.motor_inertia,
                motor_damping: p.motor_damping,
                motor_fs: ff * p.motor_friction_static * p.torque_max,
                motor_fd: ff * p.motor_friction_dynamic * p.torque_max,
                user_h_over_j: h / p.user_inertia,
                user_damping: p.user_damping,
                user_fs: ff * p.user_friction_static * user_tmax,
                user_fd: ff * p.user_friction_dynamic * user_tmax,
                stiffness: p.transmission_stiffness,
                transmission_damping: p.transmission_damping,
                half_backlash: 0.5 * f.backlash,
                stop_min: p.stop_min,
                stop_max: p.stop_max,
                hinge_stiffness: p.hinge_stiffness,
            },
            ctrl: Controller::new(p),
            sens: Sensors::new(p),
            angle_gain: 6.0 * p.pole_pairs / std::f64::consts::PI,
            feedback: if closed_loop { 1.0 } else { 0.0 },
        }
    }
}

/// The detailed EMA model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(into = "SavedEma", from = "SavedEma")]
pub struct Ema {
    params: Params,
    faults: Faults,
    closed_loop: bool,
    inputs: Inputs,
    coeffs: Coeffs,
    state: EmaState,
}

/// What is saved of an `Ema`: everything but the coefficients derived from it.
#[derive(Clone, Serialize, Deserialize)]
struct SavedEma {
    params: Params,
    faults: Faults,
    closed_loop: bool,
    inputs: Inputs,
    state: EmaState,
}

impl From<Ema> for SavedEma {
    fn from(e: Ema) -> SavedEma {
        SavedEma { params: e.params, faults: e.faults, closed_loop: e.closed_loop, inputs: e.inputs, state: e.state }
    }
}

impl From<SavedEma> for Ema {
    /// The coefficients are rebuilt, never restored; `check_restored` then checks the values.
    fn from(s: SavedEma) -> Ema {
        let coeffs = Coeffs::new(&s.params, &s.faults, s.closed_loop);
        Ema { params: s.params, faults: s.faults, closed_loop: s.closed_loop, inputs: s.inputs, coeffs, state: s.state }
    }
}

impl Ema {
    /// A model at rest at zero position, nominal faults, closed loop, zero inputs.
    pub fn new(params: Params) -> Result<Ema, ModelError> {
        params.validate()?;
        let faults = Faults::nominal();
        let coeffs = Coeffs::new(&params, &faults, true);
        let state = EmaState {
            steps: 0,
            past_grid: 0.0,
            elec: ElecState::default(),
            mech: MechState::default(),
            rng: Rng::new(params.noise_seed as u64),
            motor_torque: 0.0,
            current_reference: 0.0,
            mean_motor_torque: 0.0,
            mean_current_reference: 0.0,
        };
        Ok(Ema { params, faults, closed_loop: true, inputs: Inputs::default(), coeffs, state })
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Checks a model restored by serde as the setters would check each value: parameters
    /// (ranges and relations), fault levels, inputs, the time past the grid. (Non-finite
    /// state values are the caller's check: serde can walk them.)
    pub fn check_restored(&self) -> Result<(), ModelError> {
        self.params.validate()?;
        let mut faults = Faults::nominal();
        for f in Fault::ALL {
            faults.set(f, self.faults.get(f))?;
        }
        self.inputs.validate()?;
        check_past_grid(self.state.past_grid, self.params.step)
    }

    pub fn faults(&self) -> &Faults {
        &self.faults
    }

    /// Sets a fault level; allowed between steps (faults grow during a run). On error the
    /// model is unchanged.
    pub fn set_fault(&mut self, f: Fault, v: f64) -> Result<(), ModelError> {
        self.faults.set(f, v)?;
        self.refresh();
        Ok(())
    }

    /// Sets every fault at once; all are checked before any is applied.
    pub fn set_faults(&mut self, faults: &Faults) -> Result<(), ModelError> {
        let mut trial = self.faults.clone();
        for f in Fault::ALL {
            trial.set(f, faults.get(f))?;
        }
        self.faults = trial;
        self.refresh();
        Ok(())
    }

    /// Closed loop (true) or the open-loop configuration (position feedback removed).
    pub fn set_closed_loop(&mut self, on: bool) {
        self.closed_loop = on;
        self.refresh();
    }

    pub fn closed_loop(&self) -> bool {
        self.closed_loop
    }

    fn refresh(&mut self) {
        self.coeffs = Coeffs::new(&self.params, &self.faults, self.closed_loop);
    }

    /// Sets the inputs held over the next interval; rejects non-finite values.
    pub fn set_inputs(&mut self, i: Inputs) -> Result<(), ModelError> {
        i.validate()?;
        self.inputs = i;
        Ok(())
    }

    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// Fixed internal step h [s].
    pub fn step_size(&self) -> f64 {
        self.params.step
    }

    /// Integrates to exactly `t_end` (when it is later than `time()`): a shortened step up
    /// to the next grid point if the last call ended between grid points, whole steps,
    /// then a shortened last step if `t_end` is between grid points. A `t_end` within
    /// `GRID_SNAP` steps of a grid point is that grid point, so communication points that
    /// are multiples of h run whole steps only, as they always did.
    pub fn advance_to(&mut self, t_end: f64) {
        let h = self.params.step;
        let Some((whole, rest)) = grid_target(t_end, h) else { return };
        let s = &mut self.state;
        if (whole, rest) <= (s.steps, s.past_grid) {
            return;
        }
        if s.past_grid == 0.0 && rest == 0.0 {
            run_steps(&self.coeffs, &self.inputs, s, whole);
            return;
        }
        // Sub-steps weigh into the interval means by their length.
        let (mut tq, mut ir, mut weight) = (0.0, 0.0, 0.0);
        let partial = |s: &mut EmaState, dt: f64, tq: &mut f64, ir: &mut f64, weight: &mut f64| {
            let mut p = self.params.clone();
            p.step = dt;
            let c = Coeffs::new(&p, &self.faults, self.closed_loop);
            let (t, i) = step(&c, &self.inputs, s);
            let w = dt / h;
            (*tq, *ir, *weight) = (*tq + w * t, *ir + w * i, *weight + w);
            s.motor_torque = t;
            s.current_reference = i;
        };
        if s.steps == whole {
            partial(s, rest - s.past_grid, &mut tq, &mut ir, &mut weight);
            s.past_grid = rest;
        } else {
            if s.past_grid > 0.0 {
                partial(s, h - s.past_grid, &mut tq, &mut ir, &mut weight);
                s.steps += 1;
                s.past_grid = 0.0;
            }
            if whole > s.steps {
                let n = (whole - s.steps) as f64;
                run_steps(&self.coeffs, &self.inputs, s, whole);
                (tq, ir, weight) = (tq + n * s.mean_motor_torque, ir + n * s.mean_current_reference, weight + n);
            }
            if rest > 0.0 {
                partial(s, rest, &mut tq, &mut ir, &mut weight);
                s.past_grid = rest;
            }
        }
        s.mean_motor_torque = tq / weight;
        s.mean_current_reference = ir / weight;
    }

    /// Simulated time = steps * h + the part of a step past the last grid point [s].
    pub fn time(&self) -> f64 {
        self.state.steps as f64 * self.params.step + self.state.past_grid
    }

    pub fn outputs(&self) -> Outputs {
        let m = &self.state.mech;
        Outputs {
            user_position: m.user_position,
            user_velocity: m.user_velocity,
            motor_position: m.motor_position,
            motor_velocity: m.motor_velocity,
            motor_torque: self.state.mean_motor_torque,
            current_reference: self.state.mean_current_reference,
        }
    }

    /// Phase currents I_a, I_b, I_c [A].
    pub fn phase_currents(&self) -> [f64; 3] {
        bldc::phase_currents(&self.state.elec.line_current)
    }

    /// The dynamic state (read-only; save/restore the whole `Ema` value).
    pub fn state(&self) -> &EmaState {
        &self.state
    }

    /// Transmission reaction torque T_reaz at the user side [N.m] in the current state.
    pub fn transmission_torque(&self) -> f64 {
        self.coeffs.mech.reaction(&self.state.mech)
    }

    /// Electrical angle theta_r in [0, 2 pi) [rad].
    pub fn electrical_angle(&self) -> f64 {
        self.state.elec.angle * (std::f64::consts::PI / 6.0)
    }
}

/// Whole steps until `s.steps == target` (> `s.steps`), then the interval means. The state is
/// updated in place through a reference that aliases nothing else (no copy of the state in and
/// out per call, which cost two `memcpy` calls per `advance_to`).
#[inline(never)]
fn run_steps(c: &Coeffs, inp: &Inputs, s: &mut EmaState, target: u64) {
    let n = target - s.steps;
    let (mut tq, mut ir) = (0.0, 0.0);
    let (mut last_tq, mut last_ir) = (0.0, 0.0);
    // The step counter and the last step's values are written once per call, not per step.
    for _ in 0..n {
        (last_tq, last_ir) = step(c, inp, s);
        tq += last_tq;
        ir += last_ir;
    }
    s.steps = target;
    s.motor_torque = last_tq;
    s.current_reference = last_ir;
    // Integrate-and-dump over the communication interval: the relay chatter of the
    // electrical signals is averaged the way a sampled torque/current channel with
    // anti-aliasing would see it; positions and speeds stay instantaneous.
    let inv_n = 1.0 / n as f64;
    s.mean_motor_torque = tq * inv_n;
    s.mean_current_reference = ir * inv_n;
}

/// One internal step: sensors, ACE, BLDC, mechanics, angle. Returns the step's mean motor
/// torque and its reference current; the caller advances the step counter.
#[inline(always)]
fn step(c: &Coeffs, inp: &Inputs, s: &mut EmaState) -> (f64, f64) {
    let pos = c.sens.position(s.mech.user_position, &mut s.rng);
    let spd = c.sens.speed(s.mech.motor_velocity, &mut s.rng);
    let iref = c.ctrl.reference_current(inp.command_position, pos, spd, c.feedback);
    let w0 = s.mech.motor_velocity;
    let tm = c.elec.step(&mut s.elec, w0, iref);
    c.mech.step(&mut s.mech, tm, inp.load_torque);
    // The electrical angle advances with the speed at the start of the step (the motor
    // position uses the end speed): the angle for the next step is then ready while this
    // step's mechanics are still being computed. The two never drift apart: the difference
    // of the sums is (w_end - w_start) h.
    ElecCoeffs::advance_angle(&mut s.elec, c.angle_gain * w0 * c.mech.h);
    (tm.mean, iref)
}

/// The time past the last grid point is in [0, h).
pub(crate) fn check_past_grid(past_grid: f64, h: f64) -> Result<(), ModelError> {
    check("state.past_grid", past_grid, 0.0, h)?;
    if past_grid == h {
        return Err(ModelError::out_of_range("state.past_grid", past_grid, 0.0, h));
    }
    Ok(())
}

/// How close to a grid point (in internal steps, plus a few ulps of t_end / h) a time is
/// taken to be on it: far below anything physical (2e-12 s at the EMA's 2 us), far above
/// the rounding of a time summed from communication steps.
pub const GRID_SNAP: f64 = 1e-6;

/// `t_end` as whole internal steps and the time past that grid point, or None for a time
/// that is not finite. Negative times give the start.
#[inline]
pub(crate) fn grid_target(t_end: f64, h: f64) -> Option<(u64, f64)> {
    if !t_end.is_finite() {
        return None;
    }
    let q = t_end / h;
    if q <= 0.0 {
        return Some((0, 0.0));
    }
    // The cast form avoids a libm `round` call on every `advance_to`.
    let nearest = (q + 0.5) as u64;
    if (q - nearest as f64).abs() <= GRID_SNAP + 8.0 * f64::EPSILON * q {
        return Some((nearest, 0.0));
    }
    let whole = q as u64;
    let rest = t_end - whole as f64 * h;
    // Rounding can put the rest a hair outside [0, h): then it is a grid point after all.
    if rest <= 0.0 {
        Some((whole, 0.0))
    } else if rest >= h {
        Some((whole + 1, 0.0))
    } else {
        Some((whole, rest))
    }
}
