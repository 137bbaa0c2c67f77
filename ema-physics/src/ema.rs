//! The detailed EMA model (paper section 3, faults of section 5): command -> ACE -> BLDC EM
//! model -> 2-DOF mechanics with friction, backlash and stops <- aerodynamic load, sensors
//! closing the loops.
//!
//! The whole model (parameters, faults, inputs, derived coefficients and state) is one plain
//! value: `Clone` gives an exact copy, serde saves and restores it (the derived
//! coefficients are rebuilt on restore, after every restored value is checked). Time is an
//! integer step counter times the fixed step plus the part of a step already taken, so it
//! never drifts over long runs and a step can end anywhere (see `advance_to`).
//!
//! This module also owns the grid discipline both models share (`OnGrid`, `SubGrid`):
//! the discrete parts (sensor sampling and noise, controller, relays) act on the internal
//! grid only, and a call that ends between grid points shows a preview computed on a copy.

use crate::bldc::{self, CarriedElec, ElecCoeffs, ElecState};
use crate::coil_short::{ShortCoeffs, ShortState};
use crate::controller::Controller;
use crate::error::{check, ModelError};
use crate::faults::{Fault, Faults};
use crate::mechanics::{MechCoeffs, MechState};
use crate::params::Params;
use crate::sensors::{Rng, Sensors};
use serde::{Deserialize, Serialize};

/// Inputs, sampled at each grid point and held over the internal step that starts there
/// (see `Ema::advance_to`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Position command theta_c at the user \[rad\].
    pub command_position: f64,
    /// External (aerodynamic) load torque on the surface \[N.m\]; positive opposes positive motion.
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
    /// theta_U \[rad\].
    pub user_position: f64,
    /// omega_U \[rad/s\].
    pub user_velocity: f64,
    /// theta_M \[rad\].
    pub motor_position: f64,
    /// omega_M \[rad/s\].
    pub motor_velocity: f64,
    /// Electromagnetic torque T_M after saturation, mean over the last `advance_to` interval \[N.m\].
    pub motor_torque: f64,
    /// ACE reference current I_ref, mean over the last `advance_to` interval \[A\].
    pub current_reference: f64,
}

/// The complete dynamic state of the detailed model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EmaState {
    /// Whole internal steps taken; this state is at time steps * h + past_grid.
    pub steps: u64,
    /// Time past the grid point `steps * h` \[s\]: 0 in the grid state, in (0, h) in a
    /// preview (the state after a shortened step from the grid state).
    pub past_grid: f64,
    /// The motor's electrical state: phase currents, relays, supply drive.
    pub elec: ElecState,
    /// The 2-DOF mechanics: positions, velocities, stick states.
    pub mech: MechState,
    /// The sensor noise generator (part of the state, so a restored state replays the noise).
    pub rng: Rng,
    /// Mean motor torque over the last internal step (over the shortened step in a
    /// preview) \[N.m\].
    pub motor_torque: f64,
    /// Reference current of the last internal step (of the shortened step in a preview) \[A\].
    pub current_reference: f64,
    /// The shorted turns' loops: their currents and the heat released in them (all zero
    /// without a coil short).
    pub short: ShortState,
    /// Mean motor torque over the last `advance_to` interval (the `Outputs` value) \[N.m\].
    pub mean_motor_torque: f64,
    /// Mean reference current over the last `advance_to` interval (the `Outputs` value) \[A\].
    pub mean_current_reference: f64,
}

/// Everything the inner loop reads, derived from parameters, faults and configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Coeffs {
    elec: ElecCoeffs,
    /// The per-phase coil model with the shorted loops, while any phase has a short.
    short: Option<ShortCoeffs>,
    mech: MechCoeffs,
    ctrl: Controller,
    sens: Sensors,
    /// Sectors of electrical angle per rad of motor angle: 6 p / pi.
    angle_gain: f64,
    feedback: f64,
}

impl Coeffs {
    fn new(p: &Params, f: &Faults, closed_loop: bool) -> Coeffs {
        Coeffs { short: Coeffs::short_for(p, f.coil_short), ..Coeffs::without_short(p, f, closed_loop) }
    }

    /// Everything but the coil-short model (`short` None even with a short: the caller adds
    /// it), the cheap part of `new`.
    fn without_short(p: &Params, f: &Faults, closed_loop: bool) -> Coeffs {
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
            short: None,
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

    /// The coil-short model for shorts `s` at the step `p.step`, if any phase has one.
    fn short_for(p: &Params, s: [f64; 3]) -> Option<ShortCoeffs> {
        s.iter().any(|&v| v > 0.0).then(|| ShortCoeffs::new(p, s, p.step))
    }
}

/// What an internal step holds from its grid point on: the inputs and the configuration in
/// force there (sample-and-hold at the controller's clock).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EmaHeld {
    pub inputs: Inputs,
    pub faults: Faults,
    pub closed_loop: bool,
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
    /// The authoritative state, at the last grid point.
    state: EmaState,
    /// The step in progress when the last `advance_to` ended between grid points.
    sub: Option<SubGrid<EmaHeld, EmaState>>,
}

/// What is saved of an `Ema`: everything but the coefficients derived from it.
#[derive(Clone, Serialize, Deserialize)]
struct SavedEma {
    params: Params,
    faults: Faults,
    closed_loop: bool,
    inputs: Inputs,
    state: EmaState,
    sub: Option<SubGrid<EmaHeld, EmaState>>,
}

impl From<Ema> for SavedEma {
    fn from(e: Ema) -> SavedEma {
        SavedEma {
            params: e.params,
            faults: e.faults,
            closed_loop: e.closed_loop,
            inputs: e.inputs,
            state: e.state,
            sub: e.sub,
        }
    }
}

impl From<SavedEma> for Ema {
    /// The coefficients are rebuilt, never restored; `check_restored` then checks the values.
    fn from(s: SavedEma) -> Ema {
        let coeffs = Coeffs::new(&s.params, &s.faults, s.closed_loop);
        Ema {
            params: s.params,
            faults: s.faults,
            closed_loop: s.closed_loop,
            inputs: s.inputs,
            coeffs,
            state: s.state,
            sub: s.sub,
        }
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
            short: ShortState::default(),
            mean_motor_torque: 0.0,
            mean_current_reference: 0.0,
        };
        Ok(Ema { params, faults, closed_loop: true, inputs: Inputs::default(), coeffs, state, sub: None })
    }

    /// The parameter set the model was built with.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Checks a model restored by serde as the setters would check each value: parameters
    /// (ranges and relations), fault levels and inputs (those held by a step in progress
    /// too), and the sub-grid data (see `check_sub_grid`). (Non-finite state values are the
    /// caller's check: serde can walk them.)
    pub fn check_restored(&self) -> Result<(), ModelError> {
        self.params.validate()?;
        check_faults(&self.faults)?;
        self.inputs.validate()?;
        if let Some(sub) = &self.sub {
            check_faults(&sub.held.faults)?;
            sub.held.inputs.validate()?;
        }
        check_sub_grid(self)
    }

    /// The fault levels set, their growth rates and when they were set (the levels in force:
    /// `fault_level`).
    pub fn faults(&self) -> &Faults {
        &self.faults
    }

    /// Sets a fault level; allowed between steps (faults grow during a run). Like an input it
    /// acts from the next grid point (`advance_to`), and its growth, at its rate, counts from
    /// there. On error the model is unchanged.
    pub fn set_fault(&mut self, f: Fault, v: f64) -> Result<(), ModelError> {
        self.faults.set(f, v)?;
        self.faults.set_since(f, self.effect_time());
        self.refresh();
        Ok(())
    }

    /// Sets a fault's growth rate (per simulated second) from the next grid point on: the
    /// level in force there becomes the level set, so the level stays continuous. On error
    /// nothing changes.
    pub fn set_fault_rate(&mut self, f: Fault, rate: f64) -> Result<(), ModelError> {
        let mut trial = self.faults.clone();
        trial.anchor(f, self.effect_time());
        trial.set_rate(f, rate)?;
        self.faults = trial;
        self.refresh();
        Ok(())
    }

    /// Sets every fault level and rate at once, acting (and growing) from the next grid
    /// point; all are checked before any is applied.
    pub fn set_faults(&mut self, faults: &Faults) -> Result<(), ModelError> {
        let mut trial = self.faults.clone();
        let now = self.effect_time();
        for f in Fault::ALL {
            trial.set(f, faults.get(f))?;
            trial.set_rate(f, faults.rate(f))?;
            trial.set_since(f, now);
        }
        self.faults = trial;
        self.refresh();
        Ok(())
    }

    /// The level of fault `f` in force over the internal step from the last grid point
    /// (the level set plus its growth, see `Faults::level_at`).
    pub fn fault_level(&self, f: Fault) -> f64 {
        self.faults.level_at(f, self.grid_time())
    }

    /// The time of the last grid point \[s\].
    fn grid_time(&self) -> f64 {
        self.state.steps as f64 * self.params.step
    }

    /// The grid point from which a value set now acts: now on a grid point, else the next one.
    fn effect_time(&self) -> f64 {
        let k = self.state.steps + u64::from(self.sub.is_some());
        k as f64 * self.params.step
    }

    /// Closed loop (true) or the open-loop configuration (position feedback removed).
    pub fn set_closed_loop(&mut self, on: bool) {
        self.closed_loop = on;
        self.refresh();
    }

    /// Whether the position loop is closed (false: the open-loop configuration of the paper).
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

    /// The inputs in force (held from the next grid point when set between grid points).
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// Fixed internal step h \[s\].
    pub fn step_size(&self) -> f64 {
        self.params.step
    }

    /// Integrates to exactly `t_end` (when it is later than `time()`). The discrete parts
    /// (sensor sampling and noise, controller, relays) act on the grid k h only: each
    /// internal step is the full step from the grid state under the inputs and faults in
    /// force at its start, so inputs set between grid points take effect from the next grid
    /// point, and the state at a grid point does not depend on how the calls cut the run.
    /// A call that ends between grid points (at k h + r) leaves the grid state at k h and
    /// shows a preview: the step shortened to r, taken on a copy. A `t_end` within
    /// `GRID_SNAP` steps of a grid point is that grid point, so communication points that
    /// are multiples of h run whole steps only, as they always did.
    pub fn advance_to(&mut self, t_end: f64) {
        let h = self.params.step;
        let Some((whole, rest)) = grid_target(t_end, h) else { return };
        if (whole, rest) <= (self.state.steps, self.past_grid()) {
            return;
        }
        if self.sub.is_none() && rest == 0.0 {
            self.whole_steps(whole);
            return;
        }
        advance_off_grid(self, whole, rest);
    }

    /// Simulated time = steps * h + the part of a step past the last grid point \[s\].
    pub fn time(&self) -> f64 {
        self.state.steps as f64 * self.params.step + self.past_grid()
    }

    /// Time past the last grid point \[s\], in [0, h).
    pub fn past_grid(&self) -> f64 {
        self.sub.as_ref().map_or(0.0, |s| s.preview.past_grid)
    }

    /// The state at `time()`: the preview between grid points, else the grid state.
    fn now(&self) -> &EmaState {
        self.sub.as_ref().map_or(&self.state, |s| &s.preview)
    }

    /// The outputs at `time()`: the preview between grid points, else the grid state.
    pub fn outputs(&self) -> Outputs {
        let s = self.now();
        let m = &s.mech;
        Outputs {
            user_position: m.user_position,
            user_velocity: m.user_velocity,
            motor_position: m.motor_position,
            motor_velocity: m.motor_velocity,
            motor_torque: s.mean_motor_torque,
            current_reference: s.mean_current_reference,
        }
    }

    /// Phase currents I_a, I_b, I_c \[A\].
    pub fn phase_currents(&self) -> [f64; 3] {
        bldc::phase_currents(&self.now().elec.line_current)
    }

    /// The dynamic state at `time()` (the preview between grid points; read-only:
    /// save/restore the whole `Ema` value).
    pub fn state(&self) -> &EmaState {
        self.now()
    }

    /// The authoritative state, at the last grid point.
    pub fn grid_state(&self) -> &EmaState {
        &self.state
    }

    /// The step in progress, if the last `advance_to` ended between grid points.
    pub fn sub_grid(&self) -> Option<&SubGrid<EmaHeld, EmaState>> {
        self.sub.as_ref()
    }

    /// Circulating current in each phase's shorted turns \[A\] (0 for a phase without a
    /// short).
    pub fn short_currents(&self) -> [f64; 3] {
        self.now().short.loop_current
    }

    /// Braking torque of the shorted loops at the motor shaft, in the current state \[N.m\]
    /// (part of the motor torque): sum of K_e s_i f_i(theta_r) (eccentricity included) times
    /// the loop currents.
    pub fn short_torque(&self) -> f64 {
        let s = self.now();
        self.coeffs.short.map_or(0.0, |c| {
            let x = s.elec.angle;
            c.loop_torque(&s.short.loop_current, x, self.coeffs.elec.eccentricity_factor(x))
        })
    }

    /// Heat power released in the shorted loops, sum of (s_i R + R_c) i_i^2, in the current
    /// state \[W\].
    pub fn short_heat_power(&self) -> f64 {
        self.coeffs.short.map_or(0.0, |c| c.heat_power(&self.now().short.loop_current))
    }

    /// Heat released in the shorted loops since the start \[J\].
    pub fn short_heat_energy(&self) -> f64 {
        self.now().short.heat_energy
    }

    /// Transmission reaction torque T_reaz at the user side \[N.m\] in the current state.
    pub fn transmission_torque(&self) -> f64 {
        self.coeffs.mech.reaction(&self.now().mech)
    }

    /// Electrical angle theta_r in [0, 2 pi) \[rad\].
    pub fn electrical_angle(&self) -> f64 {
        self.now().elec.angle * (std::f64::consts::PI / 6.0)
    }

    /// The coefficients of a step from the grid state held under `held`, of length `dt`,
    /// with the fault levels in force at the grid point.
    fn held_coeffs(&self, held: &EmaHeld, dt: f64) -> Coeffs {
        let mut p = self.params.clone();
        p.step = dt;
        Coeffs::new(&p, &held.faults.at(self.grid_time()), held.closed_loop)
    }
}

/// The `OnGrid` items that only name the model's `state` and `sub` fields.
macro_rules! on_grid_fields {
    ($held:ty, $state:ty) => {
        type Held = $held;
        type State = $state;
        fn grid(&self) -> &$state {
            &self.state
        }
        fn grid_mut(&mut self) -> &mut $state {
            &mut self.state
        }
        fn sub(&self) -> Option<&SubGrid<$held, $state>> {
            self.sub.as_ref()
        }
        fn sub_mut(&mut self) -> &mut Option<SubGrid<$held, $state>> {
            &mut self.sub
        }
    };
}
pub(crate) use on_grid_fields;

impl OnGrid for Ema {
    on_grid_fields!(EmaHeld, EmaState);
    fn h(&self) -> f64 {
        self.params.step
    }
    fn held_now(&self) -> EmaHeld {
        EmaHeld { inputs: self.inputs, faults: self.faults.clone(), closed_loop: self.closed_loop }
    }
    fn full_step(&mut self, held: &EmaHeld) {
        let target = self.state.steps + 1;
        if held.faults.growing() {
            let (p, f, closed) = (&self.params, &held.faults, held.closed_loop);
            let known = (&self.coeffs, self.faults.coil_short);
            return run_steps_growing(p, f, closed, &held.inputs, &mut self.state, target, known);
        }
        // The held configuration is today's unless a fault or the loop switch changed
        // since the step's grid point.
        let own;
        let c = if held.faults == self.faults && held.closed_loop == self.closed_loop {
            &self.coeffs
        } else {
            own = self.held_coeffs(held, self.params.step);
            &own
        };
        run_steps(c, &held.inputs, &mut self.state, target);
    }
    fn whole_steps(&mut self, target: u64) {
        if self.faults.growing() {
            let (p, f, closed) = (&self.params, &self.faults, self.closed_loop);
            let known = (&self.coeffs, self.faults.coil_short);
            return run_steps_growing(p, f, closed, &self.inputs, &mut self.state, target, known);
        }
        run_steps(&self.coeffs, &self.inputs, &mut self.state, target);
    }
    fn preview(&self, r: f64, held: &EmaHeld) -> EmaState {
        let mut s = self.state;
        let (tq, ir) = step(&self.held_coeffs(held, r), &held.inputs, &mut s);
        (s.past_grid, s.motor_torque, s.current_reference) = (r, tq, ir);
        s
    }
}

/// `GridState` for a state type with the fields both models' states share.
macro_rules! grid_state {
    ($t:ty) => {
        impl $crate::ema::GridState for $t {
            fn steps(&self) -> u64 {
                self.steps
            }
            fn past_grid(&self) -> f64 {
                self.past_grid
            }
            fn step_means(&self) -> [f64; 2] {
                [self.motor_torque, self.current_reference]
            }
            fn interval_means(&self) -> [f64; 2] {
                [self.mean_motor_torque, self.mean_current_reference]
            }
            fn set_interval_means(&mut self, m: [f64; 2]) {
                [self.mean_motor_torque, self.mean_current_reference] = m;
            }
        }
    };
}
pub(crate) use grid_state;
grid_state!(EmaState);

/// Every fault level and rate within its range, every time it was set finite.
fn check_faults(f: &Faults) -> Result<(), ModelError> {
    let mut trial = Faults::nominal();
    for k in Fault::ALL {
        trial.set(k, f.get(k))?;
        trial.set_rate(k, f.rate(k))?;
        check("state.faults.since", f.since(k), -f64::MAX, f64::MAX)?;
    }
    Ok(())
}

/// A step in progress: the last `advance_to` ended between grid points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubGrid<H, S> {
    /// What the step holds from its grid point on.
    pub held: H,
    /// The state at the end of the call, `past_grid` after the grid point: the grid state
    /// advanced by the step shortened to `past_grid`, on a copy. Its step means are those
    /// of that shortened step; its interval means are the outputs.
    pub preview: S,
}

/// What the grid discipline reads and writes of a model state.
pub(crate) trait GridState: Copy + PartialEq {
    fn steps(&self) -> u64;
    fn past_grid(&self) -> f64;
    /// Means of motor torque and reference current over the last (shortened) step.
    fn step_means(&self) -> [f64; 2];
    /// Their means over the last `advance_to` interval.
    fn interval_means(&self) -> [f64; 2];
    fn set_interval_means(&mut self, m: [f64; 2]);
}

/// What `advance_off_grid` and `check_sub_grid` need of a model.
pub(crate) trait OnGrid {
    type Held: Clone;
    type State: GridState;
    fn h(&self) -> f64;
    /// The state at the last grid point.
    fn grid(&self) -> &Self::State;
    fn grid_mut(&mut self) -> &mut Self::State;
    fn sub(&self) -> Option<&SubGrid<Self::Held, Self::State>>;
    fn sub_mut(&mut self) -> &mut Option<SubGrid<Self::Held, Self::State>>;
    /// What a step starting now holds: the current inputs and configuration.
    fn held_now(&self) -> Self::Held;
    /// The full step from the grid state under `held`, to the next grid point.
    fn full_step(&mut self, held: &Self::Held);
    /// Whole steps under the current inputs to grid point `target`, setting the grid
    /// state's interval means to theirs.
    fn whole_steps(&mut self, target: u64);
    /// The grid state advanced by the step shortened to `r` (0 < r < h) under `held`.
    fn preview(&self, r: f64, held: &Self::Held) -> Self::State;
}

/// The part of `advance_to` that starts or ends between grid points: the full step from
/// the grid state if the call crosses the next grid point (never from the preview), whole
/// steps, then a preview if it ends off the grid. The interval means come from integrals
/// counted from each step's grid point, I(x) = x * (mean of the step shortened to x), so
/// the calls cutting one step share its integral exactly as the full step has it.
#[inline(never)]
pub(crate) fn advance_off_grid<M: OnGrid>(m: &mut M, whole: u64, rest: f64) {
    let h = m.h();
    // Integrals in units of h times the value, and the interval's length in steps.
    let mut sum = [0.0; 2];
    let mut add = |w: f64, v: [f64; 2]| {
        sum[0] += w * v[0];
        sum[1] += w * v[1];
    };
    let mut len = 0.0;
    if let Some(sub) = m.sub_mut().take() {
        let r0 = sub.preview.past_grid();
        add(-r0 / h, sub.preview.step_means());
        if whole == m.grid().steps() {
            let mut p = m.preview(rest, &sub.held);
            add(rest / h, p.step_means());
            p.set_interval_means(means(sum, (rest - r0) / h));
            *m.sub_mut() = Some(SubGrid { held: sub.held, preview: p });
            return;
        }
        m.full_step(&sub.held);
        add(1.0, m.grid().step_means());
        len += (h - r0) / h;
    }
    let steps = m.grid().steps();
    if whole > steps {
        let n = (whole - steps) as f64;
        m.whole_steps(whole);
        add(n, m.grid().interval_means());
        len += n;
    }
    if rest > 0.0 {
        let held = m.held_now();
        let mut p = m.preview(rest, &held);
        add(rest / h, p.step_means());
        p.set_interval_means(means(sum, len + rest / h));
        *m.sub_mut() = Some(SubGrid { held, preview: p });
    } else {
        m.grid_mut().set_interval_means(means(sum, len));
    }
}

fn means(sum: [f64; 2], len: f64) -> [f64; 2] {
    [sum[0] / len, sum[1] / len]
}

/// Checks restored sub-grid data: the grid state on its grid point, a preview at a time
/// in (0, h) past it, and that preview exactly the one the grid state and the held values
/// give, so a forged preview is neither shown nor continued from. (The held values
/// themselves are the caller's check, before this one runs a step with them.)
pub(crate) fn check_sub_grid<M: OnGrid>(m: &M) -> Result<(), ModelError> {
    let g = m.grid().past_grid();
    if g != 0.0 {
        return Err(ModelError::out_of_range("state.past_grid (of the grid state)", g, 0.0, 0.0));
    }
    let Some(sub) = m.sub() else { return Ok(()) };
    let r = sub.preview.past_grid();
    check_past_grid(r, m.h())?;
    if r == 0.0 {
        return Err(ModelError::out_of_range("state.past_grid (of a preview)", r, f64::MIN_POSITIVE, m.h()));
    }
    let mut again = m.preview(r, &sub.held);
    again.set_interval_means(sub.preview.interval_means());
    if again != sub.preview {
        let [a, b] = [sub.preview.step_means()[0], again.step_means()[0]];
        return Err(ModelError::out_of_range(
            "state.preview (not the shortened step from the saved grid state; its motor torque)",
            a,
            b,
            b,
        ));
    }
    Ok(())
}

/// Whole steps until `s.steps == target` (> `s.steps`), then the interval means.
///
/// Monomorphised on whether the eccentricity fault is active (the one fault that costs a libm
/// call per step) and whether sensor noise is on: without them the loop carries neither the
/// call, nor the noise draws, nor their tests.
///
/// The carried loop requires the relays at +-1, as the model keeps them; a restored state
/// with other relay values runs the plain loop.
#[inline(never)]
fn run_steps(c: &Coeffs, inp: &Inputs, s: &mut EmaState, target: u64) {
    if c.short.is_some() || !bldc::relays_at_unit(&s.elec) {
        return run_steps_plain(c, inp, s, target);
    }
    // A short that healed leaves no loop: its current stops (the fast loop has none).
    s.short.loop_current = [0.0; 3];
    match (c.elec.eccentricity != 0.0, c.sens.noisy()) {
        (false, false) => run_steps_carried::<false, false>(c, inp, s, target),
        (false, true) => run_steps_carried::<false, true>(c, inp, s, target),
        (true, false) => run_steps_carried::<true, false>(c, inp, s, target),
        (true, true) => run_steps_carried::<true, true>(c, inp, s, target),
    }
}

/// The loop of `run_steps`. For speed the whole state lives in locals for the duration of the
/// loop (the electrical part in its carried form, `CarriedElec`) and is written back once:
/// through `&mut EmaState` the compiler kept storing and reloading every field each step,
/// because the out-of-line relay-event path could see it (that path is now inlined here as
/// well: a call saves and restores every live floating-point register). Each step is
/// `step`'s sequence, bit for bit (test `the_carried_loop_is_the_plain_step_bit_for_bit`).
#[inline(always)]
fn run_steps_carried<const ECCENTRIC: bool, const NOISY: bool>(
    c: &Coeffs,
    inp: &Inputs,
    s: &mut EmaState,
    target: u64,
) {
    let n = target - s.steps;
    let (mut tq, mut ir) = (0.0, 0.0);
    let (mut last_tq, mut last_ir) = (0.0, 0.0);
    let mut elec = CarriedElec::new(&c.elec, &s.elec);
    let mut mech = s.mech;
    let mut rng = s.rng;
    let (command, load) = (inp.command_position, inp.load_torque);
    for _ in 0..n {
        // `step`, on the locals.
        let pos = c.sens.position_with::<NOISY>(mech.user_position, &mut rng);
        let spd = c.sens.speed_with::<NOISY>(mech.motor_velocity, &mut rng);
        let iref = c.ctrl.reference_current(command, pos, spd, c.feedback);
        let noise = c.sens.current_noise_with::<NOISY>(&mut rng);
        let w0 = mech.motor_velocity;
        let tm = c.elec.step_carried::<ECCENTRIC>(&mut elec, w0, iref, &noise);
        c.mech.step(&mut mech, tm, load);
        ElecCoeffs::advance_carried_angle(&mut elec, c.angle_gain * w0 * c.mech.h);
        (last_tq, last_ir) = (tm.mean, iref);
        tq += last_tq;
        ir += last_ir;
    }
    s.elec = elec.state();
    s.mech = mech;
    s.rng = rng;
    end_interval(s, target, n, (tq, ir), (last_tq, last_ir));
}

/// Ends a run of `n` whole steps at step `target`: the last step's torque and reference
/// current, and their means over the run from the sums. Integrate-and-dump over the
/// communication interval: the relay chatter of the electrical signals is averaged the way a
/// sampled torque/current channel with anti-aliasing would see it; positions and speeds stay
/// instantaneous.
#[inline(always)]
fn end_interval(s: &mut EmaState, target: u64, n: u64, (tq, ir): (f64, f64), (last_tq, last_ir): (f64, f64)) {
    s.steps = target;
    s.motor_torque = last_tq;
    s.current_reference = last_ir;
    let inv_n = 1.0 / n as f64;
    s.mean_motor_torque = tq * inv_n;
    s.mean_current_reference = ir * inv_n;
}

/// `run_steps` in the straightforward form, `step` on the state in place (as before the state
/// was carried in locals): the fallback for relays not at +-1 and the fast loop's reference in
/// the tests.
#[inline(never)]
fn run_steps_plain(c: &Coeffs, inp: &Inputs, s: &mut EmaState, target: u64) {
    let n = target - s.steps;
    let (mut tq, mut ir) = (0.0, 0.0);
    let (mut last_tq, mut last_ir) = (0.0, 0.0);
    for _ in 0..n {
        (last_tq, last_ir) = step(c, inp, s);
        tq += last_tq;
        ir += last_ir;
    }
    end_interval(s, target, n, (tq, ir), (last_tq, last_ir));
}

/// `run_steps` while a fault grows: each step's coefficients from the fault levels in force at
/// its grid point (sample and hold, as for the inputs), then the plain step. Rebuilding the
/// coefficients costs about as much as the step; growing faults are the rarer case, and with
/// every rate at 0 this loop is never entered (the fast loop's bits stay today's).
///
/// The coil-short model (its matrix exponentials: 5.4 us, some 60 steps) is rebuilt only when
/// the short levels change, to the bit: `known` is a set of coefficients and the short levels
/// its coil-short model was built for (the model's own, for the levels set), reused while the
/// levels in force are those, as are the last ones built. A growing short changes its level
/// at every grid point, so it still rebuilds at every step (any change of a level moves bits
/// of the exponentials); a short that does not grow while another fault does, or that
/// reached the end of its range, is built once.
#[inline(never)]
fn run_steps_growing(
    p: &Params,
    f: &Faults,
    closed: bool,
    inp: &Inputs,
    s: &mut EmaState,
    target: u64,
    known: (&Coeffs, [f64; 3]),
) {
    let n = target - s.steps;
    let (mut tq, mut ir) = (0.0, 0.0);
    let (mut last_tq, mut last_ir) = (0.0, 0.0);
    let bits = |v: [f64; 3]| v.map(f64::to_bits);
    let (mut c, mut levels) = (*known.0, bits(known.1));
    for k in s.steps..target {
        let now = f.at(k as f64 * p.step);
        if bits(now.coil_short) != levels {
            c.short = Coeffs::short_for(p, now.coil_short);
            levels = bits(now.coil_short);
        }
        // Everything else from the levels in force (cheap), without copying the loops' model.
        let Coeffs { elec, short: _, mech, ctrl, sens, angle_gain, feedback } = Coeffs::without_short(p, &now, closed);
        (c.elec, c.mech, c.ctrl, c.sens, c.angle_gain, c.feedback) = (elec, mech, ctrl, sens, angle_gain, feedback);
        (last_tq, last_ir) = step(&c, inp, s);
        tq += last_tq;
        ir += last_ir;
    }
    end_interval(s, target, n, (tq, ir), (last_tq, last_ir));
}

/// One internal step: sensors, ACE, BLDC, mechanics, angle. Returns the step's mean motor
/// torque and its reference current; the caller advances the step counter.
#[inline(always)]
fn step(c: &Coeffs, inp: &Inputs, s: &mut EmaState) -> (f64, f64) {
    let pos = c.sens.position(s.mech.user_position, &mut s.rng);
    let spd = c.sens.speed(s.mech.motor_velocity, &mut s.rng);
    let iref = c.ctrl.reference_current(inp.command_position, pos, spd, c.feedback);
    let noise = c.sens.current_noise(&mut s.rng);
    let w0 = s.mech.motor_velocity;
    let tm = match &c.short {
        None => {
            // No short (or it healed): no loop.
            s.short.loop_current = [0.0; 3];
            c.elec.step(&mut s.elec, w0, iref, &noise)
        }
        Some(sc) => sc.step(&c.elec, &mut s.elec, &mut s.short, w0, iref, &noise),
    };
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

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // per-phase and matrix indices
mod tests {
    use super::*;
    use crate::monitor::Monitor;

    /// Per step of `spun`: see there.
    type SpunStep = (f64, f64, f64, [f64; 5]);

    /// The preview's limits: at r = h it is the full step from the grid state, at r = 0
    /// (`at_zero`) the grid state, both bit for bit (step counter, time past the grid and
    /// interval means aside). `advance_to` never asks for these two (they are grid points),
    /// which is why they are checked here.
    fn check_limits<M: OnGrid + Clone>(mut m: M, what: &str, at_zero: bool)
    where
        M::State: Serialize,
    {
        let h = m.h();
        let held = m.held_now();
        let grid = *m.grid();
        let mut at_h = m.preview(h, &held);
        let mut at_0 = m.preview(0.0, &held);
        m.full_step(&held);
        let mut next = *m.grid();
        for s in [&mut at_h, &mut at_0, &mut next] {
            s.set_interval_means([0.0; 2]);
        }
        let mut g = grid;
        g.set_interval_means([0.0; 2]);
        assert_eq!(strip(at_h), strip(next), "{what}: preview at r = h");
        // The r = 0 step moves nothing continuous; the step means and the generator are
        // those of a step that did not take place.
        if at_zero {
            assert_eq!(continuous(&strip(at_0)), continuous(&strip(g)), "{what}: preview at r = 0");
        }
    }

    /// A state with its step counter and time past the grid cleared.
    fn strip<S: GridState + serde::Serialize>(s: S) -> serde_json::Value {
        let mut v = serde_json::to_value(s).unwrap();
        v["steps"] = 0.into();
        v["past_grid"] = 0.0.into();
        v
    }

    /// The continuous part of a state: positions, velocities, currents.
    fn continuous(v: &serde_json::Value) -> serde_json::Value {
        let mut v = v.clone();
        for k in ["rng", "motor_torque", "current_reference", "mean_motor_torque", "mean_current_reference"] {
            v.as_object_mut().unwrap().remove(k);
        }
        if let Some(e) = v.get_mut("elec") {
            e.as_object_mut().unwrap().remove("relay");
        }
        if let Some(m) = v.get_mut("mech") {
            let m = m.as_object_mut().unwrap();
            m.remove("motor_stuck");
            m.remove("user_stuck");
        }
        v
    }

    /// A model mid-transient, on a grid point.
    fn started<M: crate::sim::Model>(mut m: M) -> M {
        m.set_inputs(Inputs { command_position: 0.05, load_torque: 30.0 }).unwrap();
        m.advance_to(5e-3);
        m
    }

    /// Every bit of a state (`{:?}` prints each f64 exactly, -0.0 apart from 0.0).
    fn bits(s: &EmaState) -> String {
        format!("{s:?}")
    }

    /// A random state around the operating range: line currents within the current limit,
    /// either relay position, any electrical angle, moving or stuck bodies near each other
    /// (the backlash's output engaged or held, anywhere around the motor at the user side).
    fn random_state(r: &mut Rng, p: &Params) -> EmaState {
        let mut u = |scale: f64| scale * r.symmetric();
        let angle = 6.0 + u(6.0);
        let user = u(0.3);
        let mut s = EmaState {
            steps: 0,
            past_grid: 0.0,
            elec: ElecState {
                line_current: [u(20.0), u(20.0), u(20.0)],
                relay: [1.0f64.copysign(u(1.0)), 1.0f64.copysign(u(1.0)), 1.0f64.copysign(u(1.0))],
                angle,
                sector: bldc::sector(angle) as u8,
            },
            mech: MechState {
                motor_position: (user + u(2e-4)) * p.gear_ratio,
                motor_velocity: u(600.0),
                motor_stuck: u(1.0) > 0.5,
                user_position: user,
                user_velocity: u(1.2),
                user_stuck: u(1.0) > 0.5,
                backlash_position: user + u(1e-4),
                backlash_engaged: u(1.0) > 0.0,
            },
            rng: Rng::new(7),
            motor_torque: 0.0,
            current_reference: 0.0,
            short: ShortState { loop_current: [u(5.0), u(5.0), u(5.0)], heat_energy: 0.0 },
            mean_motor_torque: 0.0,
            mean_current_reference: 0.0,
        };
        if s.mech.motor_stuck {
            s.mech.motor_velocity = 0.0;
        }
        if s.mech.user_stuck {
            s.mech.user_velocity = 0.0;
        }
        s
    }

    #[test]
    fn the_carried_loop_is_the_plain_step_bit_for_bit() {
        // Nominal; every fault with noisy sensors (the eccentric loop and the noise draws);
        // open loop; each from random states for 1 to 600 steps under random inputs.
        let mut noisy = Params::reference();
        noisy.position_noise = 2e-6;
        noisy.speed_noise = 0.05;
        let mut faulty = Faults::nominal();
        for (f, v) in [
            (Fault::FrictionFactor, 3.0),
            (Fault::Backlash, 2e-4),
            (Fault::CoilShortA, 0.15),
            (Fault::CoilShortC, 0.05),
            (Fault::Eccentricity, 0.2),
        ] {
            faulty.set(f, v).unwrap();
        }
        // Current-sensor noise too, without a short (a short runs the plain loop): the carried
        // eccentric loop's current-noise draws.
        let mut noisy_currents = noisy.clone();
        noisy_currents.current_noise = 0.2;
        let mut eccentric = Faults::nominal();
        eccentric.set(Fault::Eccentricity, 0.1).unwrap();
        let cases = [
            (Params::reference(), Faults::nominal(), true),
            (noisy, faulty, true),
            (noisy_currents, eccentric, true),
            (Params::reference(), Faults::nominal(), false),
        ];
        let mut r = Rng::new(2024);
        let (mut steps, mut events) = (0u64, 0u64);
        for (p, f, closed) in &cases {
            let c = Coeffs::new(p, f, *closed);
            for _ in 0..400 {
                let start = random_state(&mut r, p);
                let inp = Inputs { command_position: 0.06 * r.symmetric(), load_torque: 200.0 * r.symmetric() };
                let n = 1 + (r.next_u64() % 600);
                let (mut fast, mut plain) = (start, start);
                run_steps(&c, &inp, &mut fast, n);
                run_steps_plain(&c, &inp, &mut plain, n);
                assert_eq!(bits(&fast), bits(&plain), "from {start:?} under {inp:?}, {n} steps");
                steps += n;
                events += (0..3).filter(|&i| fast.elec.relay[i] != start.elec.relay[i]).count() as u64;
            }
        }
        // The comparison covered the relay-event path, not only the common step.
        assert!(steps > 300_000 && events > 500, "{steps} steps, {events} relays changed");
    }

    /// The sine with a 20 Hz, 2 mrad command and a load, `n` steps of the plain loop, from rest:
    /// the positions, speeds and line currents of every step.
    fn trajectory(c: &Coeffs, n: u64) -> Vec<[f64; 7]> {
        let mut s = Ema::new(Params::reference()).unwrap().state;
        let mut out = Vec::new();
        for k in 0..n {
            let t = k as f64 * c.mech.h;
            let inp = Inputs { command_position: 2e-3 * (125.66 * t).sin(), load_torque: 30.0 };
            run_steps_plain(c, &inp, &mut s, k + 1);
            let (m, l) = (s.mech, s.elec.line_current);
            out.push([m.user_position, m.user_velocity, m.motor_position, m.motor_velocity, l[0], l[1], l[2]]);
        }
        out
    }

    #[test]
    fn zero_short_is_the_healthy_model() {
        // The coil-short model forced on with no short (its loops decoupled, their currents 0)
        // against bldc's healthy step. Its transition is a Taylor matrix exponential, not
        // libm's exp, so the bits may differ: one step from 20 000 random states differs by
        // rounding only where no relay flips (measured: 1.1e-14 relative in the line currents,
        // 2.1e-16 in the motor speed; with a flip see below, 4.8e-6 A); over a run the relay
        // chatter amplifies any such difference as it does a 1e-9 N.m load
        // (ema-physics/README.md, "Accuracy"), so the run is compared the way that spread is:
        // positions within 1 % RMS (measured 1.1e-4 and 9.4e-5 over 50 ms).
        let p = Params::reference();
        let healthy = Coeffs::new(&p, &Faults::nominal(), true);
        let mut forced = healthy;
        forced.short = Some(ShortCoeffs::new(&p, [0.0; 3], p.step));
        let mut r = Rng::new(99);
        let (mut worst, mut worst_event) = ([0.0f64; 4], 0.0f64);
        for _ in 0..20_000 {
            let start = random_state(&mut r, &p);
            let start = EmaState { short: ShortState::default(), ..start };
            let inp = Inputs { command_position: 0.06 * r.symmetric(), load_torque: 200.0 * r.symmetric() };
            let (mut a, mut b) = (start, start);
            run_steps_plain(&healthy, &inp, &mut a, 1);
            run_steps_plain(&forced, &inp, &mut b, 1);
            if a.elec.relay != b.elec.relay {
                continue; // a crossing within rounding of its threshold: not comparable
            }
            let d = |x: f64, y: f64| (x - y).abs() / x.abs().max(1.0);
            if a.elec.relay != start.elec.relay {
                // A relay flip: bldc shifts the rest of the step by its first-order response
                // (1 - tau) Gamma(h), this model by Gamma((1 - tau) h); they differ by about
                // tau (1 - tau) h R_LL / (2 L_LL) of the 0.1 A kick, at most 5e-6 A.
                for i in 0..3 {
                    worst_event = worst_event.max((a.elec.line_current[i] - b.elec.line_current[i]).abs());
                }
                continue;
            }
            for i in 0..3 {
                worst[i] = worst[i].max(d(a.elec.line_current[i], b.elec.line_current[i]));
            }
            worst[3] = worst[3].max(d(a.mech.motor_velocity, b.mech.motor_velocity));
            assert_eq!(b.short.loop_current, [0.0; 3]);
        }
        println!(
            "one step, largest relative differences (lines, motor speed): {worst:?}; with a flip {worst_event:e} A"
        );
        assert!(worst.iter().all(|&w| w < 1e-13), "{worst:?}");
        assert!(worst_event < 1e-5, "{worst_event}");
        let (a, b) = (trajectory(&healthy, 25_000), trajectory(&forced, 25_000));
        for i in [0, 2] {
            let (x, y): (Vec<f64>, Vec<f64>) = a.iter().zip(&b).map(|(u, v)| (u[i], v[i])).unzip();
            let e = crate::sim::rms_relative_error(&y, &x);
            println!("run, signal {i}: RMS relative difference {e:e}");
            assert!(e < 0.01, "signal {i}: {e}");
        }
        // The decoupled loops' own transition: exp(-h) to rounding, no coupling; the lines'
        // exact decay and gain as bldc has them.
        let sc = forced.short.unwrap();
        let (phi, gamma) = (sc.phi(), sc.gamma());
        assert!((phi[3][3] - (-p.step).exp()).abs() < 1e-15 && phi[3][0] == 0.0 && gamma[0][3] == 0.0);
        assert!((phi[0][0] - healthy.elec.decay).abs() < 1e-15);
        assert!((gamma[0][0] - healthy.elec.gain).abs() < 1e-13 * healthy.elec.gain);
    }

    /// A model with a short of `s` in phase a, turning at a held speed `w` with no current
    /// asked: `n` electrical steps, the loop current and the heat of each.
    /// Per step: loop current and phase a current at its start, the loop's back-EMF, then at
    /// its end loop current, phase a current, heat so far, loop torque, and 1 if a relay
    /// switched in the step.
    fn spun(s: f64, w: f64, n: usize) -> (Coeffs, Vec<SpunStep>) {
        spun_at(s, w, n, Params::reference().step)
    }

    fn spun_at(s: f64, w: f64, n: usize, h: f64) -> (Coeffs, Vec<SpunStep>) {
        let mut p = Params::reference();
        p.step = h;
        let mut f = Faults::nominal();
        f.set(Fault::CoilShortA, s).unwrap();
        let c = Coeffs::new(&p, &f, true);
        let sc = c.short.unwrap();
        let (mut e, mut sh) = (ElecState::default(), ShortState::default());
        let mut out = Vec::new();
        for _ in 0..n {
            let before = (sh.loop_current[0], phase_currents_of(&e)[0]);
            let x = e.angle;
            let ef = sc.ke_loop[0] * (bldc::SHAPE_A[bldc::sector(x)][0] + bldc::SHAPE_B[bldc::sector(x)][0] * x) * w;
            let relays = e.relay;
            sc.step(&c.elec, &mut e, &mut sh, w, 0.0, &[0.0; 3]);
            let tl = sc.loop_torque(&sh.loop_current, e.angle, 1.0);
            let event = if e.relay != relays { 1.0 } else { 0.0 };
            ElecCoeffs::advance_angle(&mut e, c.angle_gain * w * c.mech.h);
            out.push((
                before.0,
                before.1,
                ef,
                [sh.loop_current[0], phase_currents_of(&e)[0], sh.heat_energy, tl, event],
            ));
        }
        (c, out)
    }

    fn phase_currents_of(e: &ElecState) -> [f64; 3] {
        bldc::phase_currents(&e.line_current)
    }

    #[test]
    fn a_short_circulates_a_current_growing_with_speed() {
        // Spun at 100, 200, 400 rad/s with no current asked, a 5 % short in phase a. The
        // relays chatter the phases around zero, and through the coupling M that chatter
        // drives the loop too (about 4.5 A RMS already at 100 rad/s); the part the speed
        // drives is the one in phase with the loop's back-EMF, which brakes: its mean torque
        // grows as the speed (back-EMF ~ w, the loop's reactance s^2 L w_el below its 0.105
        // Ohm up to about 900 rad/s), and so does the current's RMS.
        let run = |w: f64| {
            let (_, out) = spun(0.05, w, 20_000);
            let n = out.len() as f64;
            let rms = (out.iter().map(|o| o.3[0] * o.3[0]).sum::<f64>() / n).sqrt();
            (rms, out.iter().map(|o| o.3[3]).sum::<f64>() / n)
        };
        let r: Vec<(f64, f64)> = [100.0, 200.0, 400.0].iter().map(|&w| run(w)).collect();
        println!("loop current RMS and mean loop torque at 100, 200, 400 rad/s: {r:?}");
        for k in 0..2 {
            assert!(r[k + 1].0 > r[k].0, "the current grows with speed: {r:?}");
            let ratio = r[k + 1].1 / r[k].1;
            assert!(r[k].1 < 0.0 && (1.6..2.4).contains(&ratio), "braking torque ~ w: {r:?}");
        }
        // No short, no loop.
        assert!(Coeffs::new(&Params::reference(), &Faults::nominal(), true).short.is_none());
    }

    #[test]
    fn the_loop_heat_is_its_i2r_and_balances_its_power() {
        let (c, out) = spun(0.05, 300.0, 20_000);
        let sc = c.short.unwrap();
        let h = c.mech.h;
        let r = sc.r_loop[0];
        assert!((r - (0.05 * 0.1 + 0.1)).abs() < 1e-15, "loop resistance s R + R_c: {r}");
        assert_eq!(sc.heat_power(&[2.0, 0.0, 0.0]), r * 4.0);
        // Heat: in every step without a relay switch the heat grows by the step's trapezoid of
        // (s R + R_c) i^2 (a switch splits the step at its crossing).
        let (mut prev, mut quiet, mut events) = (0.0, 0, 0);
        for o in &out {
            let dq = o.3[2] - prev;
            prev = o.3[2];
            if o.3[4] == 0.0 {
                let expect = r * 0.5 * (o.0 * o.0 + o.3[0] * o.3[0]) * h;
                // To rounding: of the step's sum, and of the running total the step is read from.
                let tol = 1e-14 * expect + 4.0 * f64::EPSILON * o.3[2];
                assert!((dq - expect).abs() <= tol, "{dq} vs {expect}");
                quiet += 1;
            } else {
                events += 1;
            }
        }
        assert!(quiet > 1000 && events > 100, "{quiet} quiet steps, {events} with a switch");
        // Power balance of the loop over 40 ms: what its back-EMF and the transformer coupling
        // give it, -int (e_f + M dI_a/dt) i dt, is its heat plus the change of its magnetic
        // energy 1/2 L i^2. The step-wise quadratures resolve the loop's 8 us transients to
        // second order in the step: measured misses 2.0 % at 2 us, 0.029 % at 0.2 us; checked
        // at 0.2 us within 0.5 %, and shrinking with the step (at least tenfold).
        let miss = |h: f64| {
            let n = (0.04 / h) as usize;
            let (c, out) = spun_at(0.05, 300.0, n, h);
            let sc = c.short.unwrap();
            let heat = out.last().unwrap().3[2];
            let (m, l) = (sc.m_loop[0], sc.l_loop[0]);
            let given: f64 = out.iter().map(|o| -(o.2 * h + m * (o.3[1] - o.1)) * 0.5 * (o.0 + o.3[0])).sum();
            let last = out.last().unwrap().3;
            let stored = 0.5 * l * last[0] * last[0];
            println!("h {h:e}: given {given:e} J, heat {heat:e} J, stored {stored:e} J");
            assert!(heat > 0.0);
            (given - heat - stored) / heat
        };
        let (coarse, fine) = (miss(2e-6), miss(2e-7));
        println!("loop power balance misses: {coarse:e} at 2 us, {fine:e} at 0.2 us");
        assert!(fine.abs() < 0.005 && fine.abs() < 0.1 * coarse.abs(), "{coarse} {fine}");
    }

    #[test]
    fn a_short_lowers_the_phase_resistance() {
        // At rest, a DC voltage on line a-b: the line current settles at V / (R_a + R_b) with
        // R_a = (1 - s) R, the loop's current decaying to 0 (no flux change at DC).
        let p = Params::reference();
        let s = 0.2;
        let sc = ShortCoeffs::new(&p, [s, 0.0, 0.0], p.step);
        let (phi, gamma) = (sc.phi(), sc.gamma());
        let mut x = [0.0; 6];
        let u = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        // 150 ms: 33 time constants of the line (L_ab / R_ab = 4.6 ms).
        for _ in 0..75_000 {
            let mut y = [0.0; 6];
            for i in 0..6 {
                y[i] = (0..6).map(|j| phi[i][j] * x[j] + gamma[i][j] * u[j]).sum();
            }
            x = y;
        }
        let r_eff = 1.0 / x[0];
        println!("R_ab with a 0.2 short in a: {r_eff} Ohm (healthy {})", 2.0 * p.phase_resistance);
        assert!((r_eff - (2.0 - s) * p.phase_resistance).abs() < 1e-6, "{r_eff}");
        assert!(x[3].abs() < 1e-6, "loop current at DC {}", x[3]);
    }

    #[test]
    fn a_preview_at_r_h_is_the_full_step_and_at_r_0_the_grid_state() {
        let mut p = Params::reference();
        p.position_noise = 1e-6;
        p.speed_noise = 0.05;
        check_limits(started(Ema::new(p.clone()).unwrap()), "Ema", true);
        // Not at r = 0: the monitor's Filippov voltage divides by 1 - exp(-r R / L), which
        // an `advance_to` (r > 1e-6 h) never makes zero.
        check_limits(started(Monitor::new(p).unwrap()), "Monitor", false);
    }
}
