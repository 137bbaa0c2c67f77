//! The monitoring model (paper section 4): an ideal, fault-free EMA.
//!
//! Single-phase equivalent motor: a SIGN block giving +-V_acm from (I_ref - I), an R-L circuit
//! with the back-EMF k_e,eq omega_M, torque G_M I saturated at T_max; one rigid body with the
//! inertias and viscous terms reduced to the motor shaft; no friction, backlash or compliance;
//! theta_U = theta_M / tau. The controller is the same `Controller` as the detailed model's,
//! built from the same `Params`. Sensors are ideal: the monitor is the expected response.
//!
//! Equivalent constants from the detailed model's parameters. With two phases conducting on
//! the flat tops and the third held at zero current, the paper's line formulation (eqs. 4-5)
//! gives I_1 = 2 I / 3 and L_LL dI_1/dt = V_dc - 2 K_e omega - R_LL I_1, that is
//! (4L/3) dI/dt = V_dc - 2 K_e omega - (4R/3) I. Hence V_acm = V_dc, R_eq = 4R/3,
//! L_eq = 4L/3, k_e,eq = G_M = 2 K_e, J_eq = J_M + J_U / tau^2, C_eq = C_M + C_U / tau^2.
//!
//! Numerics: the sign block without hysteresis chatters at the step rate. Its exact limit is
//! the Filippov sliding mode: the current follows I_ref whenever the supply can hold it, and
//! otherwise the full +-V_acm acts. Over one step with I_ref and omega held, the voltage that
//! lands the exact R-L solution on I_ref at the end of the step is computed: within +-V_acm the
//! true system reaches I_ref within the step and slides; beyond, it never reaches it and the
//! full supply acts the whole step. The monitor is then piecewise linear, and each regime is
//! advanced by its exact discretisation (matrix exponentials computed once at construction):
//! - sliding with unsaturated loops: (theta_M, omega_M) with I = I_ref(theta_M, omega_M);
//! - supply-limited (the speed limit): (I, omega_M, theta_M) under +V_acm or -V_acm;
//! - torque-saturated: (theta_M, omega_M) under +-T_max.
//!
//! The regime is chosen at the start of each step; the rare remaining case (current limited
//! below the torque limit) uses the Filippov current with semi-implicit Euler. Step means of
//! torque and reference current use the trapezoid rule. All of this makes the monitor accurate
//! at a 10 us step (test `monitor_step_is_accurate`) and fast.

use crate::controller::Controller;
use crate::ema::{advance_off_grid, check_sub_grid, grid_target, Inputs, OnGrid, Outputs, SubGrid};
use crate::error::ModelError;
use crate::params::Params;
use serde::{Deserialize, Serialize};

/// The complete dynamic state of the monitor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MonitorState {
    /// Whole internal steps taken; this state is at time steps * h + past_grid.
    pub steps: u64,
    /// Time past the grid point `steps * h` \[s\]: 0 in the grid state, in (0, h) in a
    /// preview (see `Ema`'s field of the same name).
    pub past_grid: f64,
    /// Equivalent phase current I \[A\].
    pub current: f64,
    /// theta_M \[rad\].
    pub motor_position: f64,
    /// omega_M \[rad/s\].
    pub motor_velocity: f64,
    /// Mean motor torque over the last internal step (the shortened step in a preview) \[N.m\].
    pub motor_torque: f64,
    /// Mean reference current over the last internal step (the shortened step in a preview) \[A\].
    pub current_reference: f64,
    /// Mean motor torque over the last `advance_to` interval (the `Outputs` value) \[N.m\].
    pub mean_motor_torque: f64,
    /// Mean reference current over the last `advance_to` interval (the `Outputs` value) \[A\].
    pub mean_current_reference: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct MonitorCoeffs {
    h: f64,
    v_acm: f64,
    r_eq: f64,
    decay: f64,
    /// (1 - decay) / R_eq
    gain: f64,
    /// R_eq / (1 - decay)
    inv_gain: f64,
    ke_eq: f64,
    g_m: f64,
    torque_max: f64,
    /// The largest current magnitude whose torque is below the limit: |G_M I| < T_max exactly
    /// when |I| <= this (`below_torque_limit`).
    current_below_torque_limit: f64,
    /// The largest reference magnitude of the sliding regime: |I_ref| < I_max and
    /// |G_M I_ref| < T_max exactly when |I_ref| <= this.
    sliding_reference_bound: f64,
    h_over_j: f64,
    damping: f64,
    inv_ratio: f64,
    stop_min_motor: f64,
    stop_max_motor: f64,
    hinge_stiffness: f64,
    ctrl: Controller,
    feedback: f64,
    /// The controller's unsaturated law, position term per rad of *motor* angle.
    law: crate::controller::LinearLaw,
    /// Exact discretisation of the sliding, unsaturated closed loop: (theta_M, omega_M) from
    /// (theta_M, omega_M) and from (command, load torque).
    lin_phi: [[f64; 2]; 2],
    lin_gamma: [[f64; 2]; 2],
    /// Exact discretisation of the supply-limited motor: (I, omega_M, theta_M) from itself
    /// and from (applied voltage, load torque).
    sup_phi: [[f64; 3]; 3],
    sup_gamma: [[f64; 2]; 3],
    /// Exact discretisation of the mechanics under a constant (saturated) torque:
    /// (theta_M, omega_M) from itself and from (torque, load torque).
    sat_phi: [[f64; 2]; 2],
    sat_gamma: [[f64; 2]; 2],
}

impl MonitorCoeffs {
    fn new(p: &Params, closed_loop: bool) -> MonitorCoeffs {
        let h = p.monitor_step;
        let r_eq = 4.0 * p.phase_resistance / 3.0;
        let l_eq = 4.0 * p.phase_inductance / 3.0;
        let decay = libm::exp(-h * r_eq / l_eq);
        let tau = p.gear_ratio;
        let ctrl = Controller::new(p);
        let fb = if closed_loop { 1.0 } else { 0.0 };
        let j = p.motor_inertia + p.user_inertia / (tau * tau);
        let c_eq = p.motor_damping + p.user_damping / (tau * tau);
        let g_m = 2.0 * p.back_emf_constant;
        let kh = p.hinge_stiffness / (tau * tau);
        // Sliding closed loop: J w' = G K_v (K_p tau (cmd - fb x / tau) - w) - C w - (load + K_h x / tau) / tau.
        let law = ctrl.linear_law(fb);
        let a_lin = [
            [0.0, 1.0, 0.0, 0.0],
            [
                -(g_m * law.per_user_position / tau + kh) / j,
                -(g_m * law.per_motor_speed + c_eq) / j,
                g_m * law.per_command / j,
                -1.0 / (tau * j),
            ],
            [0.0; 4],
            [0.0; 4],
        ];
        let e = expm(a_lin.map(|r| r.map(|v| v * h)));
        let lin_phi = [[e[0][0], e[0][1]], [e[1][0], e[1][1]]];
        let lin_gamma = [[e[0][2], e[0][3]], [e[1][2], e[1][3]]];
        // Supply-limited: L I' = V - k w - R I; J w' = G I - C w - (load + K_h x / tau) / tau; x' = w.
        let a_sup = [
            [-r_eq / l_eq, -g_m / l_eq, 0.0, 1.0 / l_eq, 0.0],
            [g_m / j, -c_eq / j, -kh / j, 0.0, -1.0 / (tau * j)],
            [0.0, 1.0, 0.0, 0.0, 0.0],
            [0.0; 5],
            [0.0; 5],
        ];
        let e = expm(a_sup.map(|r| r.map(|v| v * h)));
        let sup_phi: [[f64; 3]; 3] = std::array::from_fn(|r| [e[r][0], e[r][1], e[r][2]]);
        let sup_gamma: [[f64; 2]; 3] = std::array::from_fn(|r| [e[r][3], e[r][4]]);
        // Constant torque T: J w' = T - C w - (load + K_h x / tau) / tau; x' = w.
        let a_sat = [[0.0, 1.0, 0.0, 0.0], [-kh / j, -c_eq / j, 1.0 / j, -1.0 / (tau * j)], [0.0; 4], [0.0; 4]];
        let e = expm(a_sat.map(|r| r.map(|v| v * h)));
        let sat_phi = [[e[0][0], e[0][1]], [e[1][0], e[1][1]]];
        let sat_gamma = [[e[0][2], e[0][3]], [e[1][2], e[1][3]]];
        MonitorCoeffs {
            h,
            v_acm: p.supply_voltage,
            r_eq,
            decay,
            gain: (1.0 - decay) / r_eq,
            inv_gain: r_eq / (1.0 - decay),
            ke_eq: 2.0 * p.back_emf_constant,
            g_m: 2.0 * p.back_emf_constant,
            torque_max: p.torque_max,
            current_below_torque_limit: below_torque_limit(g_m, p.torque_max),
            sliding_reference_bound: {
                let below_current_max = next_down(p.current_max);
                let i = below_torque_limit(g_m, p.torque_max);
                if i < below_current_max {
                    i
                } else {
                    below_current_max
                }
            },
            h_over_j: h / (p.motor_inertia + p.user_inertia / (tau * tau)),
            damping: p.motor_damping + p.user_damping / (tau * tau),
            inv_ratio: 1.0 / tau,
            stop_min_motor: p.stop_min * tau,
            stop_max_motor: p.stop_max * tau,
            hinge_stiffness: p.hinge_stiffness,
            law: {
                let mut l = ctrl.linear_law(fb);
                l.per_user_position /= tau;
                l
            },
            ctrl,
            feedback: fb,
            lin_phi,
            lin_gamma,
            sup_phi,
            sup_gamma,
            sat_phi,
            sat_gamma,
        }
    }
}

/// The largest x >= 0 with fl(g x) < t (g > 0, t > 0): rounding is monotonic, so for every
/// double |i|, |fl(g i)| < t exactly when |i| <= this. It lets the inner loop test a current
/// against the torque limit without the multiplication (same decisions, bit for bit).
fn below_torque_limit(g: f64, t: f64) -> f64 {
    let mut x = t / g;
    // t / g is within an ulp or two of the bound; walk to it.
    while g * x >= t && x > 0.0 {
        x = next_down(x);
    }
    while g * next_up(x) < t {
        x = next_up(x);
    }
    x
}

/// The next double towards +infinity (finite, non-negative x; `f64::next_up` needs Rust 1.86).
fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        f64::from_bits(1)
    } else {
        f64::from_bits(x.to_bits() + 1)
    }
}

/// The next double towards zero (finite x > 0).
fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// What an internal step of the monitor holds from its grid point on (see `EmaHeld`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonitorHeld {
    pub inputs: Inputs,
    pub closed_loop: bool,
}

/// The monitoring model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(into = "SavedMonitor", from = "SavedMonitor")]
pub struct Monitor {
    params: Params,
    closed_loop: bool,
    inputs: Inputs,
    coeffs: MonitorCoeffs,
    /// The authoritative state, at the last grid point.
    state: MonitorState,
    /// The step in progress when the last `advance_to` ended between grid points.
    sub: Option<SubGrid<MonitorHeld, MonitorState>>,
}

/// What is saved of a `Monitor`: everything but the coefficients derived from it.
#[derive(Clone, Serialize, Deserialize)]
struct SavedMonitor {
    params: Params,
    closed_loop: bool,
    inputs: Inputs,
    state: MonitorState,
    sub: Option<SubGrid<MonitorHeld, MonitorState>>,
}

impl From<Monitor> for SavedMonitor {
    fn from(m: Monitor) -> SavedMonitor {
        SavedMonitor { params: m.params, closed_loop: m.closed_loop, inputs: m.inputs, state: m.state, sub: m.sub }
    }
}

impl From<SavedMonitor> for Monitor {
    /// The coefficients are rebuilt, never restored; `check_restored` then checks the values.
    fn from(s: SavedMonitor) -> Monitor {
        let coeffs = MonitorCoeffs::new(&s.params, s.closed_loop);
        Monitor { params: s.params, closed_loop: s.closed_loop, inputs: s.inputs, coeffs, state: s.state, sub: s.sub }
    }
}

impl Monitor {
    /// The monitor at rest, from the parameters it shares with the detailed model (checked).
    pub fn new(params: Params) -> Result<Monitor, ModelError> {
        params.validate()?;
        let coeffs = MonitorCoeffs::new(&params, true);
        Ok(Monitor {
            params,
            closed_loop: true,
            inputs: Inputs::default(),
            coeffs,
            state: MonitorState::default(),
            sub: None,
        })
    }

    /// The parameter set the model was built with.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Checks a model restored by serde as the setters would (see `Ema::check_restored`).
    pub fn check_restored(&self) -> Result<(), ModelError> {
        self.params.validate()?;
        self.inputs.validate()?;
        if let Some(sub) = &self.sub {
            sub.held.inputs.validate()?;
        }
        check_sub_grid(self)
    }

    /// Closes or opens the position loop (the open-loop configuration of the paper).
    pub fn set_closed_loop(&mut self, on: bool) {
        self.closed_loop = on;
        self.coeffs = MonitorCoeffs::new(&self.params, on);
    }

    /// Whether the position loop is closed.
    pub fn closed_loop(&self) -> bool {
        self.closed_loop
    }

    /// Sets the inputs (refused if not finite); held from the next grid point.
    pub fn set_inputs(&mut self, i: Inputs) -> Result<(), ModelError> {
        i.validate()?;
        self.inputs = i;
        Ok(())
    }

    /// The inputs in force.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// The internal step (`solver.monitor_step`), in seconds.
    pub fn step_size(&self) -> f64 {
        self.params.monitor_step
    }

    /// Integrates to exactly `t_end` with the discrete parts on the grid and a preview
    /// between grid points, as `Ema::advance_to`.
    pub fn advance_to(&mut self, t_end: f64) {
        let h = self.params.monitor_step;
        let Some((whole, rest)) = grid_target(t_end, h) else { return };
        if (whole, rest) <= (self.state.steps, self.past_grid()) {
            return;
        }
        if self.sub.is_none() && rest == 0.0 {
            self.run_whole(whole);
            return;
        }
        advance_off_grid(self, whole, rest);
    }

    /// Time past the last grid point \[s\], in [0, h).
    pub fn past_grid(&self) -> f64 {
        self.sub.as_ref().map_or(0.0, |s| s.preview.past_grid)
    }

    /// The state at `time()`: the preview between grid points, else the grid state.
    fn now(&self) -> &MonitorState {
        self.sub.as_ref().map_or(&self.state, |s| &s.preview)
    }

    /// The coefficients of a step of length `dt` under the loop configuration `closed_loop`
    /// (the exact discretisations depend on the step).
    fn coeffs_for(&self, closed_loop: bool, dt: f64) -> MonitorCoeffs {
        let mut p = self.params.clone();
        p.monitor_step = dt;
        MonitorCoeffs::new(&p, closed_loop)
    }

    /// Whole internal steps until the step counter reaches `target` (> steps).
    fn run_whole(&mut self, target: u64) {
        let c = &self.coeffs;
        let n = target - self.state.steps;
        if n == 1 {
            // One step per call (a 10 us master): skip the loop set-up, and compute only the
            // input term of the regime the step takes.
            let s = &mut self.state;
            monitor_step(c, &Lazy::new(c, &self.inputs), s);
            s.mean_motor_torque = s.motor_torque;
            s.mean_current_reference = s.current_reference;
            return;
        }
        run_loop(c, &Held::new(c, &self.inputs), &mut self.state, n);
    }

    /// Simulated time = steps * h + the part of a step past the last grid point \[s\].
    pub fn time(&self) -> f64 {
        self.state.steps as f64 * self.params.monitor_step + self.past_grid()
    }

    /// The outputs at `time()`: the preview between grid points, else the grid state.
    pub fn outputs(&self) -> Outputs {
        let s = self.now();
        Outputs {
            user_position: s.motor_position * self.coeffs.inv_ratio,
            user_velocity: s.motor_velocity * self.coeffs.inv_ratio,
            motor_position: s.motor_position,
            motor_velocity: s.motor_velocity,
            motor_torque: s.mean_motor_torque,
            current_reference: s.mean_current_reference,
        }
    }

    /// Equivalent single-phase current \[A\].
    pub fn current(&self) -> f64 {
        self.now().current
    }

    /// The state at `time()` (the preview between grid points).
    pub fn state(&self) -> &MonitorState {
        self.now()
    }

    /// The authoritative state, at the last grid point.
    pub fn grid_state(&self) -> &MonitorState {
        &self.state
    }

    /// The step in progress, if the last `advance_to` ended between grid points.
    pub fn sub_grid(&self) -> Option<&SubGrid<MonitorHeld, MonitorState>> {
        self.sub.as_ref()
    }
}

/// `n` (> 1) whole steps under the held input terms `hd`, then the interval means. The state
/// lives in locals for the loop, carried with its reference current (`Carried`).
///
/// Structured for speed: the regime of a step is decided here, and the two regimes a standard
/// command spends nearly all its steps in (sliding, and supply-limited either way: the speed
/// limit) each run in a loop of their own (`sliding_run`, `supply_run`) that takes as many steps
/// of that regime as follow one another, with only that regime's coefficients live, testing at
/// the end of each step just the condition that keeps the next step in the regime. Any other
/// step, and any step that leaves the regime's usual path (a stop, a saturation), is the
/// general `step_carried`. Every value that reaches the state is the same operation on the same
/// operands as in `step_carried` (test `the_regime_runs_are_the_plain_step_bit_for_bit`).
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > s)`: the regime order's own test, NaN included
fn run_loop(c: &MonitorCoeffs, hd: &Held, s: &mut MonitorState, n: u64) {
    let mut cs = Carried::new(c, hd, s);
    let mut sums = Sums { tq: 0.0, ir: 0.0, last_tq: 0.0, last_ir: 0.0 };
    let mut left = n;
    while left > 0 {
        // `step_carried`'s regime decision (|v| > V_acm is v > V_acm or v < -V_acm, NaN
        // included: -V_acm is exact).
        let v_req = (cs.iref - c.decay * cs.current) * c.inv_gain + c.ke_eq * cs.motor_velocity;
        left = if !(v_req.abs() > c.v_acm) && cs.iref.abs() <= c.sliding_reference_bound {
            sliding_run(c, hd, &mut cs, &mut sums, left)
        } else if v_req > c.v_acm && cs.current.abs() <= c.current_below_torque_limit {
            supply_run::<true>(c, hd, &mut cs, &mut sums, left)
        } else if v_req < -c.v_acm && cs.current.abs() <= c.current_below_torque_limit {
            supply_run_negative(c, hd, &mut cs, &mut sums, left)
        } else {
            torque_run(c, hd, &mut cs, &mut sums, left)
        };
    }
    (s.current, s.motor_position, s.motor_velocity) = (cs.current, cs.motor_position, cs.motor_velocity);
    (s.motor_torque, s.current_reference) = (sums.last_tq, sums.last_ir);
    s.steps += n;
    // Means over the communication interval, with the same meaning as the detailed
    // model's outputs.
    let inv_n = 1.0 / n as f64;
    s.mean_motor_torque = sums.tq * inv_n;
    s.mean_current_reference = sums.ir * inv_n;
}

/// The running sums of the step means over a `run_loop`, and the last step's means.
struct Sums {
    tq: f64,
    ir: f64,
    last_tq: f64,
    last_ir: f64,
}

impl Sums {
    #[inline(always)]
    fn add(&mut self, tq: f64, ir: f64) {
        self.tq += tq;
        self.ir += ir;
        (self.last_tq, self.last_ir) = (tq, ir);
    }
}

/// One step of any regime by the general form, out of line (rare in a loop: regime changes,
/// stops, saturation transients), so that the regime runs stay small.
#[inline(never)]
fn general_step(c: &MonitorCoeffs, hd: &Held, cs: &mut Carried, sums: &mut Sums) {
    let (tq, ir) = step_carried(c, hd, cs);
    sums.add(tq, ir);
}

/// Sliding steps from `cs` (whose step `run_loop` found sliding) while the next step slides
/// too, at most `left`; returns the steps still to take.
///
/// The usual path is `step_carried`'s sliding branch and `finish::<true>` with what it cannot
/// take left out: with the end's raw reference within `sliding_reference_bound` (below I_max)
/// the saturation is the identity, and with both ends' references within it the torque mean
/// is below T_max (|I_0 + I_1| <= 2 b, and rounding is monotonic, so |fl(G_M/2 fl(I_0 + I_1))|
/// <= fl(G_M b) < T_max), so its clamp is the identity too; and the end's reference is the
/// next step's current (the sliding regime's current is the reference), so the next step's
/// |I_ref| test is this one. A step near a stop or whose end reference is beyond the bound is
/// `general_step`'s, and ends the run.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > s)`: NaN decides as in `step_carried`
fn sliding_run(c: &MonitorCoeffs, hd: &Held, cs: &mut Carried, sums: &mut Sums, mut left: u64) -> u64 {
    let [[p00, p01], [p10, p11]] = c.lin_phi;
    let [u0, u1] = hd.lin_u;
    let (raw_cmd, ax, aw) = (hd.raw_cmd, c.law.per_user_position, c.law.per_motor_speed);
    let (stop_min, stop_max, bound) = (c.stop_min_motor, c.stop_max_motor, c.sliding_reference_bound);
    let (decay, inv_gain, ke, sat) = (c.decay, c.inv_gain, c.ke_eq, c.v_acm);
    let half_g = c.g_m * 0.5;
    // The current is the run's start current on its first step, then the last end reference.
    let (mut cur, mut x, mut w, mut iref) = (cs.current, cs.motor_position, cs.motor_velocity, cs.iref);
    let (mut tq, mut ir, mut last_tq, mut last_ir) = (sums.tq, sums.ir, sums.last_tq, sums.last_ir);
    loop {
        let xn = (p00 * x + p01 * w) + u0;
        let wn = (p10 * x + p11 * w) + u1;
        let raw = raw_cmd - ax * xn - aw * wn;
        if !(xn < stop_max && xn > stop_min && raw.abs() <= bound) {
            // This step by the general form (it recomputes the same values).
            *sums = Sums { tq, ir, last_tq, last_ir };
            *cs = Carried { current: cur, motor_position: x, motor_velocity: w, iref };
            general_step(c, hd, cs, sums);
            return left - 1;
        }
        // The start and end currents are the references (`finish::<true>`): one sum for both means.
        let both = iref + raw;
        (last_tq, last_ir) = (half_g * both, 0.5 * both);
        tq += last_tq;
        ir += last_ir;
        // The carried state (current = end reference) at the end of this step.
        (cur, x, w, iref) = (raw, xn, wn, raw);
        left -= 1;
        if left == 0 {
            break;
        }
        // The next step's regime test (`step_carried`'s, its current being `iref`).
        let v_req = (iref - decay * iref) * inv_gain + ke * w;
        if v_req.abs() > sat {
            break;
        }
    }
    *sums = Sums { tq, ir, last_tq, last_ir };
    *cs = Carried { current: iref, motor_position: x, motor_velocity: w, iref };
    left
}

/// Supply-limited steps at +V_acm (`POS`) or -V_acm from `cs` (whose step `run_loop` found
/// in that regime) while the next step is in it too, at most `left`; returns the steps still
/// to take. The usual path is `supply_limited` and `finish::<false>` without the stops; a
/// step whose current reaches the torque limit or whose end is at a stop is `general_step`'s,
/// and ends the run.
///
/// A run starts from a current within `current_below_torque_limit` (`run_loop` sends any
/// other start to `torque_run`): with both ends' currents within that bound the torque mean is below
/// T_max (as in `sliding_run`), so its clamp is the identity. A run whose reference is held at
/// the limit of the supply's sign (+I_max at +V_acm: the speed limit, where a standard command
/// spends its supply-limited steps) is `HELD`: the end reference is that limit as long as the
/// raw reference is beyond it, which is then the only test, and the reference mean a constant.
#[inline(always)]
fn supply_run<const POS: bool>(c: &MonitorCoeffs, hd: &Held, cs: &mut Carried, sums: &mut Sums, left: u64) -> u64 {
    let held = if POS { c.ctrl.current_max } else { -c.ctrl.current_max };
    if cs.iref == held {
        supply_steps::<POS, true>(c, hd, cs, sums, left)
    } else {
        supply_steps_unheld::<POS>(c, hd, cs, sums, left)
    }
}

/// `supply_steps` with the reference not held, out of line (rare in the standard commands:
/// their supply-limited steps are at the speed limit, with the reference at I_max).
#[inline(never)]
fn supply_steps_unheld<const POS: bool>(
    c: &MonitorCoeffs,
    hd: &Held,
    cs: &mut Carried,
    sums: &mut Sums,
    left: u64,
) -> u64 {
    supply_steps::<POS, false>(c, hd, cs, sums, left)
}

/// `supply_run` at -V_acm, out of line: no standard command reaches it, and inlined its
/// coefficients would be loaded at every call with the others'.
#[inline(never)]
fn supply_run_negative(c: &MonitorCoeffs, hd: &Held, cs: &mut Carried, sums: &mut Sums, left: u64) -> u64 {
    supply_run::<false>(c, hd, cs, sums, left)
}

/// `supply_run`'s loop; `HELD`: the reference is held at the limit of the supply's sign.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > s)`: NaN decides as in `step_carried`
fn supply_steps<const POS: bool, const HELD: bool>(
    c: &MonitorCoeffs,
    hd: &Held,
    cs: &mut Carried,
    sums: &mut Sums,
    mut left: u64,
) -> u64 {
    let [[p00, p01, p02], [p10, p11, p12], [p20, p21, p22]] = c.sup_phi;
    let [u0, u1, u2] = if POS { hd.sup_pos } else { hd.sup_neg };
    let (raw_cmd, ax, aw) = (hd.raw_cmd, c.law.per_user_position, c.law.per_motor_speed);
    let (stop_min, stop_max, limit) = (c.stop_min_motor, c.stop_max_motor, c.current_below_torque_limit);
    let (decay, inv_gain, ke, sat) = (c.decay, c.inv_gain, c.ke_eq, c.v_acm);
    let half_g = c.g_m * 0.5;
    let ctrl = &c.ctrl;
    let held = if POS { ctrl.current_max } else { -ctrl.current_max };
    // `finish`'s reference mean with both ends at the held limit.
    let held_mean = 0.5 * (held + held);
    let (mut z, mut x, mut w, mut iref) = (cs.current, cs.motor_position, cs.motor_velocity, cs.iref);
    let (mut tq, mut ir, mut last_tq, mut last_ir) = (sums.tq, sums.ir, sums.last_tq, sums.last_ir);
    loop {
        // `supply_limited`'s rows, as trees.
        let i = (p00 * z + p01 * w) + (p02 * x + u0);
        let wn = (p10 * z + p11 * w) + (p12 * x + u1);
        let xn = (p20 * z + p21 * w) + (p22 * x + u2);
        let raw = raw_cmd - ax * xn - aw * wn;
        // Held: `saturate(raw)` is the held limit when raw is at or beyond it.
        let stays_held = !HELD || if POS { raw >= held } else { raw <= held };
        if !(i.abs() <= limit && xn < stop_max && xn > stop_min && stays_held) {
            *sums = Sums { tq, ir, last_tq, last_ir };
            *cs = Carried { current: z, motor_position: x, motor_velocity: w, iref };
            general_step(c, hd, cs, sums);
            return left - 1;
        }
        let iref_end = if HELD { held } else { ctrl.saturate(raw) };
        last_tq = half_g * (z + i);
        last_ir = if HELD { held_mean } else { 0.5 * (iref + iref_end) };
        tq += last_tq;
        ir += last_ir;
        (z, x, w, iref) = (i, xn, wn, iref_end);
        left -= 1;
        if left == 0 {
            break;
        }
        // The next step's regime test: `step_carried` takes this regime when v_req is beyond
        // +V_acm (then not sliding), or below -V_acm and not beyond +V_acm (V_acm > 0).
        let v_req = (iref - decay * z) * inv_gain + ke * w;
        if POS && !(v_req > sat) || !POS && !(v_req < -sat) {
            break;
        }
    }
    *sums = Sums { tq, ir, last_tq, last_ir };
    *cs = Carried { current: z, motor_position: x, motor_velocity: w, iref };
    left
}

/// Torque-saturated steps (the Filippov current's torque at or beyond +-T_max: the
/// acceleration and braking of a large step) from `cs` while they follow one another, at most
/// `left`; returns the steps still to take. Each step makes `step_carried`'s whole regime
/// decision, inline: a step of another regime ends the run before it is taken (`run_loop`
/// dispatches it), except the first, which is then `general_step`'s (so every call takes a
/// step). Neither the supply-limited nor the sliding test is shortened here: they decide
/// whether the step is this regime at all.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > s)`: the regime order's own test, NaN included
fn torque_run(c: &MonitorCoeffs, hd: &Held, cs: &mut Carried, sums: &mut Sums, mut left: u64) -> u64 {
    let sp = &c.sup_phi;
    let [[q00, q01], [q10, q11]] = c.sat_phi;
    let (raw_cmd, ax, aw) = (hd.raw_cmd, c.law.per_user_position, c.law.per_motor_speed);
    let (stop_min, stop_max, limit) = (c.stop_min_motor, c.stop_max_motor, c.current_below_torque_limit);
    let (decay, inv_gain, gain, ke, sat) = (c.decay, c.inv_gain, c.gain, c.ke_eq, c.v_acm);
    let (tmax, g_m, half_g, bound) = (c.torque_max, c.g_m, c.g_m * 0.5, c.sliding_reference_bound);
    let ctrl = &c.ctrl;
    let (mut z, mut x, mut w, mut iref) = (cs.current, cs.motor_position, cs.motor_velocity, cs.iref);
    let (mut tq, mut ir, mut last_tq, mut last_ir) = (sums.tq, sums.ir, sums.last_tq, sums.last_ir);
    let mut first = true;
    loop {
        // Whether this step is of another regime (or at a stop): then it is not taken here.
        let other = 'step: {
            let emf = ke * w;
            let v_req = (iref - decay * z) * inv_gain + emf;
            // `step_carried`'s order: sliding, then supply-limited unless its current reaches
            // the torque limit, then the transients.
            if !(v_req > sat) && !(v_req < -sat) && iref.abs() <= bound {
                break 'step true;
            }
            if v_req > sat {
                let u = &hd.sup_pos;
                if ((sp[0][0] * z + sp[0][1] * w) + (sp[0][2] * x + u[0])).abs() <= limit {
                    break 'step true;
                }
            } else if v_req < -sat {
                let u = &hd.sup_neg;
                if ((sp[0][0] * z + sp[0][1] * w) + (sp[0][2] * x + u[0])).abs() <= limit {
                    break 'step true;
                }
            }
            let v = crate::bldc::clamp(v_req, -sat, sat);
            let i = decay * z + gain * (v - emf);
            let t = g_m * i;
            let u = if t >= tmax {
                &hd.sat_pos
            } else if t <= -tmax {
                &hd.sat_neg
            } else {
                break 'step true; // the current-limited transient (semi-implicit Euler)
            };
            let xn = (q00 * x + q01 * w) + u[0];
            let wn = (q10 * x + q11 * w) + u[1];
            if !(xn < stop_max && xn > stop_min) {
                break 'step true;
            }
            let iref_end = ctrl.saturate(raw_cmd - ax * xn - aw * wn);
            last_tq = crate::bldc::clamp(half_g * (z + i), -tmax, tmax);
            last_ir = 0.5 * (iref + iref_end);
            tq += last_tq;
            ir += last_ir;
            (z, x, w, iref) = (i, xn, wn, iref_end);
            false
        };
        if other {
            *sums = Sums { tq, ir, last_tq, last_ir };
            *cs = Carried { current: z, motor_position: x, motor_velocity: w, iref };
            if first {
                general_step(c, hd, cs, sums);
                return left - 1;
            }
            return left;
        }
        first = false;
        left -= 1;
        if left == 0 {
            break;
        }
    }
    *sums = Sums { tq, ir, last_tq, last_ir };
    *cs = Carried { current: z, motor_position: x, motor_velocity: w, iref };
    left
}

impl OnGrid for Monitor {
    crate::ema::on_grid_fields!(MonitorHeld, MonitorState);
    fn h(&self) -> f64 {
        self.params.monitor_step
    }
    fn held_now(&self) -> MonitorHeld {
        MonitorHeld { inputs: self.inputs, closed_loop: self.closed_loop }
    }
    fn full_step(&mut self, held: &MonitorHeld) {
        let own;
        let c = if held.closed_loop == self.closed_loop {
            &self.coeffs
        } else {
            own = self.coeffs_for(held.closed_loop, self.params.monitor_step);
            &own
        };
        // As `run_whole` takes a single step, so the grid state is the same bit for bit.
        let s = &mut self.state;
        monitor_step(c, &Lazy::new(c, &held.inputs), s);
        s.mean_motor_torque = s.motor_torque;
        s.mean_current_reference = s.current_reference;
    }
    fn whole_steps(&mut self, target: u64) {
        self.run_whole(target);
    }
    fn preview(&self, r: f64, held: &MonitorHeld) -> MonitorState {
        let c = self.coeffs_for(held.closed_loop, r);
        let mut s = self.state;
        monitor_step(&c, &Lazy::new(&c, &held.inputs), &mut s);
        (s.steps, s.past_grid) = (self.state.steps, r);
        s
    }
}

crate::ema::grid_state!(MonitorState);

/// exp(M) for a small square matrix: scaling and squaring with a 20-term Taylor series
/// (used once per construction to discretise the monitor's linear regimes exactly).
fn expm<const N: usize>(m: [[f64; N]; N]) -> [[f64; N]; N] {
    let norm = m.iter().map(|r| r.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut sq = 0;
    let mut scale = 1.0;
    while norm * scale > 0.5 {
        scale *= 0.5;
        sq += 1;
    }
    let a: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| m[i][j] * scale));
    let mul = |x: &[[f64; N]; N], y: &[[f64; N]; N]| -> [[f64; N]; N] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..N).map(|k| x[i][k] * y[k][j]).sum()))
    };
    let mut result: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    let mut term = result;
    for k in 1..=20 {
        term = mul(&term, &a);
        let inv = 1.0 / k as f64;
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v *= inv;
            }
        }
        for i in 0..N {
            for j in 0..N {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..sq {
        result = mul(&result, &result);
    }
    result
}

/// Input terms held over one `advance_to` interval, computed once per call rather than once
/// per step.
struct Held {
    /// K_v K_p tau theta_c: the command part of the raw reference current.
    raw_cmd: f64,
    /// Gamma u of the linear regime for (theta_M, omega_M).
    lin_u: [f64; 2],
    /// Gamma u of the supply-limited regime at +V_acm and at -V_acm.
    sup_pos: [f64; 3],
    sup_neg: [f64; 3],
    /// Gamma u of the saturated-torque regime at +T_max and at -T_max.
    sat_pos: [f64; 2],
    sat_neg: [f64; 2],
    load: f64,
}

impl Held {
    fn new(c: &MonitorCoeffs, inp: &Inputs) -> Held {
        let lz = Lazy::new(c, inp);
        Held {
            raw_cmd: lz.raw_cmd,
            lin_u: lz.lin_u(),
            sup_pos: lz.sup_pos(),
            sup_neg: lz.sup_neg(),
            sat_pos: lz.sat_pos(),
            sat_neg: lz.sat_neg(),
            load: lz.load,
        }
    }
}

/// The input terms of one step, as `monitor_step` asks for them.
trait Terms {
    fn raw_cmd(&self) -> f64;
    fn load(&self) -> f64;
    fn lin_u(&self) -> [f64; 2];
    fn sup_pos(&self) -> [f64; 3];
    fn sup_neg(&self) -> [f64; 3];
    fn sat_pos(&self) -> [f64; 2];
    fn sat_neg(&self) -> [f64; 2];
}

impl Terms for Held {
    #[inline(always)]
    fn raw_cmd(&self) -> f64 {
        self.raw_cmd
    }
    #[inline(always)]
    fn load(&self) -> f64 {
        self.load
    }
    #[inline(always)]
    fn lin_u(&self) -> [f64; 2] {
        self.lin_u
    }
    #[inline(always)]
    fn sup_pos(&self) -> [f64; 3] {
        self.sup_pos
    }
    #[inline(always)]
    fn sup_neg(&self) -> [f64; 3] {
        self.sup_neg
    }
    #[inline(always)]
    fn sat_pos(&self) -> [f64; 2] {
        self.sat_pos
    }
    #[inline(always)]
    fn sat_neg(&self) -> [f64; 2] {
        self.sat_neg
    }
}

/// The same terms computed on demand (same expressions, so the same values bit for bit):
/// with one step per `advance_to` (a 10 us master) only the regime the step takes pays for
/// its input term.
struct Lazy<'a> {
    c: &'a MonitorCoeffs,
    cmd: f64,
    load: f64,
    raw_cmd: f64,
}

impl<'a> Lazy<'a> {
    #[inline(always)]
    fn new(c: &'a MonitorCoeffs, inp: &Inputs) -> Lazy<'a> {
        let (cmd, load) = (inp.command_position, inp.load_torque);
        Lazy { c, cmd, load, raw_cmd: c.law.per_command * cmd }
    }
}

impl Terms for Lazy<'_> {
    #[inline(always)]
    fn raw_cmd(&self) -> f64 {
        self.raw_cmd
    }
    #[inline(always)]
    fn load(&self) -> f64 {
        self.load
    }
    #[inline(always)]
    fn lin_u(&self) -> [f64; 2] {
        let (g, cmd, load) = (&self.c.lin_gamma, self.cmd, self.load);
        [g[0][0] * cmd + g[0][1] * load, g[1][0] * cmd + g[1][1] * load]
    }
    #[inline(always)]
    fn sup_pos(&self) -> [f64; 3] {
        let (c, q) = (self.c, &self.c.sup_gamma);
        std::array::from_fn(|r| q[r][0] * c.v_acm + q[r][1] * self.load)
    }
    #[inline(always)]
    fn sup_neg(&self) -> [f64; 3] {
        let (c, q) = (self.c, &self.c.sup_gamma);
        std::array::from_fn(|r| -q[r][0] * c.v_acm + q[r][1] * self.load)
    }
    #[inline(always)]
    fn sat_pos(&self) -> [f64; 2] {
        let c = self.c;
        std::array::from_fn(|r| c.sat_gamma[r][0] * c.torque_max + c.sat_gamma[r][1] * self.load)
    }
    #[inline(always)]
    fn sat_neg(&self) -> [f64; 2] {
        let c = self.c;
        std::array::from_fn(|r| -c.sat_gamma[r][0] * c.torque_max + c.sat_gamma[r][1] * self.load)
    }
}

/// Supply-limited step (full +-V_acm; the speed limit): linear in (I, omega_M, theta_M) and
/// advanced exactly; `None` when the torque would saturate (then the Euler path applies).
/// Returns (current at start, current at end, omega_M, theta_M).
#[inline(always)]
fn supply_limited(c: &MonitorCoeffs, z: f64, w: f64, x: f64, u: &[f64; 3]) -> Option<(f64, f64, f64, f64)> {
    let p = &c.sup_phi;
    // Sums grouped as trees: the loop is latency-bound.
    let row = |r: usize| (p[r][0] * z + p[r][1] * w) + (p[r][2] * x + u[r]);
    let i = row(0);
    // |G_M i| < T_max, on |i| alone (see `below_torque_limit`).
    if i.abs() <= c.current_below_torque_limit {
        Some((z, i, row(1), row(2)))
    } else {
        None
    }
}

#[cold]
#[inline(never)]
fn supply_limited_negative(c: &MonitorCoeffs, z: f64, w: f64, x: f64, u: &[f64; 3]) -> Option<(f64, f64, f64, f64)> {
    supply_limited(c, z, w, x, u)
}

/// The monitor's state as `run_whole`'s loop carries it from step to step, in locals: the
/// continuous state plus the reference current of that state. Each step computes the
/// reference at its end anyway (for the trapezoid mean), and with the inputs held over the
/// loop that is, expression for expression, the next step's reference at its start: carrying
/// it saves the next step computing it again (the same bits; test
/// `the_carried_loop_is_the_plain_step_bit_for_bit`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Carried {
    current: f64,
    motor_position: f64,
    motor_velocity: f64,
    /// The reference current I_ref of this state (saturated at +-I_max).
    iref: f64,
}

impl Carried {
    #[inline(always)]
    fn new<H: Terms>(c: &MonitorCoeffs, hd: &H, s: &MonitorState) -> Carried {
        let raw = raw_reference(c, hd, s.motor_position, s.motor_velocity);
        Carried {
            current: s.current,
            motor_position: s.motor_position,
            motor_velocity: s.motor_velocity,
            iref: c.ctrl.saturate(raw),
        }
    }
}

/// The unsaturated reference current at motor angle `x` and speed `w`.
#[inline(always)]
fn raw_reference<H: Terms>(c: &MonitorCoeffs, hd: &H, x: f64, w: f64) -> f64 {
    hd.raw_cmd() - c.law.per_user_position * x - c.law.per_motor_speed * w
}

/// One step from the plain state (`Carried` built from it, then `step_carried`).
#[inline(always)]
fn monitor_step<H: Terms>(c: &MonitorCoeffs, hd: &H, s: &mut MonitorState) {
    let mut cs = Carried::new(c, hd, s);
    let (tq, ir) = step_carried(c, hd, &mut cs);
    s.motor_torque = tq;
    s.current_reference = ir;
    s.current = cs.current;
    s.motor_velocity = cs.motor_velocity;
    s.motor_position = cs.motor_position;
    s.steps += 1;
}

/// One step on the carried state; returns the step means of motor torque and reference current.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > s)`: the regime order's own test, NaN included
fn step_carried<H: Terms>(c: &MonitorCoeffs, hd: &H, cs: &mut Carried) -> (f64, f64) {
    let w = cs.motor_velocity;
    let x = cs.motor_position;
    let current = cs.current;
    let iref = cs.iref;
    let emf = c.ke_eq * w;
    // Voltage that lands the exact R-L solution on I_ref at the end of the step (Filippov).
    let v_req = (iref - c.decay * current) * c.inv_gain + emf;
    let sat = c.v_acm;
    // The regimes in the order: +V_acm, -V_acm, sliding, saturation transients. The common
    // one, sliding, is tested first (the same decision: neither supply limit, in the negated
    // form, so that a NaN decides as before) and has its own copy of the step's end (`finish`),
    // so the loop's usual path is straight-line code without the other regimes' merges.
    if !(v_req > sat) && !(v_req < -sat) && iref.abs() <= c.sliding_reference_bound {
        // The last test is |raw| < I_max (|I_ref| < I_max is: a saturated reference is exactly
        // +-I_max) and |G_M I_ref| < T_max, as one comparison (`sliding_reference_bound`).
        // Sliding with the loops unsaturated: a linear system in (theta_M, omega_M), advanced
        // by its exact discretisation; the current is the reference at the end of the step.
        let p = &c.lin_phi;
        let u = hd.lin_u();
        let xn = (p[0][0] * x + p[0][1] * w) + u[0];
        let wn = (p[1][0] * x + p[1][1] * w) + u[1];
        return finish::<true, H>(c, hd, cs, iref, 0.0, wn, xn);
    }
    // The applied voltage is a constant on each supply-limited path (two branches rather
    // than a sign select), so the state update does not wait for the sign test.
    let r = if v_req > sat {
        supply_limited(c, current, w, x, &hd.sup_pos())
    } else if v_req < -sat {
        supply_limited_negative(c, current, w, x, &hd.sup_neg())
    } else {
        None
    };
    let (i0, i, wn, xn) = match r {
        Some(v) => v,
        None => {
            // Saturation transients: Filippov current (exact for the held speed). With the
            // torque saturated the mechanics see a constant torque, a linear system advanced
            // exactly; otherwise (current limit below the torque limit) semi-implicit Euler.
            let v = crate::bldc::clamp(v_req, -c.v_acm, c.v_acm);
            let i = c.decay * current + c.gain * (v - emf);
            let t = c.g_m * i;
            let p = &c.sat_phi;
            if t >= c.torque_max {
                let u = &hd.sat_pos();
                (current, i, (p[1][0] * x + p[1][1] * w) + u[1], (p[0][0] * x + p[0][1] * w) + u[0])
            } else if t <= -c.torque_max {
                let u = &hd.sat_neg();
                (current, i, (p[1][0] * x + p[1][1] * w) + u[1], (p[0][0] * x + p[0][1] * w) + u[0])
            } else {
                let ld = (hd.load() + c.hinge_stiffness * x * c.inv_ratio) * c.inv_ratio;
                let wn = w + c.h_over_j * (t - c.damping * w - ld);
                (current, i, wn, x + wn * c.h)
            }
        }
    };
    finish::<false, H>(c, hd, cs, i0, i, wn, xn)
}

/// The end of a step from its regime's result: the stops, the reference at the end, the step
/// means; the new carried state. `SLIDING`: the end current is the end reference (before the
/// stops), and `i` is not used.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn finish<const SLIDING: bool, H: Terms>(
    c: &MonitorCoeffs,
    hd: &H,
    cs: &mut Carried,
    i0: f64,
    i: f64,
    wn: f64,
    xn: f64,
) -> (f64, f64) {
    let ctrl = &c.ctrl;
    let (mut wn, mut xn) = (wn, xn);
    let iref = cs.iref;
    // The reference at the end of the step, before the stops: the sliding regime's current.
    let mut iref_end = ctrl.saturate(raw_reference(c, hd, xn, wn));
    let i = if SLIDING { iref_end } else { i };
    if xn >= c.stop_max_motor {
        xn = c.stop_max_motor;
        wn = wn.min(0.0);
        iref_end = ctrl.saturate(raw_reference(c, hd, xn, wn));
    } else if xn <= c.stop_min_motor {
        xn = c.stop_min_motor;
        wn = wn.max(0.0);
        iref_end = ctrl.saturate(raw_reference(c, hd, xn, wn));
    }
    // Step means by the trapezoid rule (second order on the smooth monitor), so the interval
    // means do not lag by half a step.
    let torque = crate::bldc::clamp(c.g_m * 0.5 * (i0 + i), -c.torque_max, c.torque_max);
    let current_reference = 0.5 * (iref + iref_end);
    *cs = Carried { current: i, motor_position: xn, motor_velocity: wn, iref: iref_end };
    (torque, current_reference)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::Rng;

    /// The monitor's step as it was before the carried form (commit f23432b, verbatim): the
    /// straightforward form the fast loop must equal bit for bit.
    fn plain_step<H: Terms>(c: &MonitorCoeffs, hd: &H, s: &mut MonitorState) {
        let w = s.motor_velocity;
        let x = s.motor_position;
        let ctrl = &c.ctrl;
        let raw = hd.raw_cmd() - c.law.per_user_position * x - c.law.per_motor_speed * w;
        let iref = ctrl.saturate(raw);
        let emf = c.ke_eq * w;
        // Voltage that lands the exact R-L solution on I_ref at the end of the step (Filippov).
        let v_req = (iref - c.decay * s.current) * c.inv_gain + emf;
        let sat = c.v_acm;
        // The applied voltage is a constant on each supply-limited path (two branches rather
        // than a sign select), so the state update does not wait for the sign test.
        let r = if v_req > sat {
            supply_limited(c, s.current, w, x, &hd.sup_pos())
        } else if v_req < -sat {
            supply_limited_negative(c, s.current, w, x, &hd.sup_neg())
        } else if raw.abs() < ctrl.current_max && (c.g_m * iref).abs() < c.torque_max {
            // Sliding with the loops unsaturated: a linear system in (theta_M, omega_M), advanced
            // by its exact discretisation; the current is the reference at the end of the step.
            let p = &c.lin_phi;
            let u = hd.lin_u();
            let xn = (p[0][0] * x + p[0][1] * w) + u[0];
            let wn = (p[1][0] * x + p[1][1] * w) + u[1];
            let r = hd.raw_cmd() - c.law.per_user_position * xn - c.law.per_motor_speed * wn;
            Some((iref, ctrl.saturate(r), wn, xn))
        } else {
            None
        };
        let (i0, i, mut wn, mut xn) = match r {
            Some(v) => v,
            None => {
                // Saturation transients: Filippov current (exact for the held speed). With the
                // torque saturated the mechanics see a constant torque, a linear system advanced
                // exactly; otherwise (current limit below the torque limit) semi-implicit Euler.
                let v = crate::bldc::clamp(v_req, -c.v_acm, c.v_acm);
                let i = c.decay * s.current + c.gain * (v - emf);
                let t = c.g_m * i;
                let p = &c.sat_phi;
                if t >= c.torque_max {
                    let u = &hd.sat_pos();
                    (s.current, i, (p[1][0] * x + p[1][1] * w) + u[1], (p[0][0] * x + p[0][1] * w) + u[0])
                } else if t <= -c.torque_max {
                    let u = &hd.sat_neg();
                    (s.current, i, (p[1][0] * x + p[1][1] * w) + u[1], (p[0][0] * x + p[0][1] * w) + u[0])
                } else {
                    let ld = (hd.load() + c.hinge_stiffness * x * c.inv_ratio) * c.inv_ratio;
                    let wn = w + c.h_over_j * (t - c.damping * w - ld);
                    (s.current, i, wn, x + wn * c.h)
                }
            }
        };
        if xn >= c.stop_max_motor {
            xn = c.stop_max_motor;
            wn = wn.min(0.0);
        } else if xn <= c.stop_min_motor {
            xn = c.stop_min_motor;
            wn = wn.max(0.0);
        }
        // Step means by the trapezoid rule (second order on the smooth monitor), so the interval
        // means do not lag by half a step.
        let iref_end = ctrl.saturate(hd.raw_cmd() - c.law.per_user_position * xn - c.law.per_motor_speed * wn);
        s.motor_torque = crate::bldc::clamp(c.g_m * 0.5 * (i0 + i), -c.torque_max, c.torque_max);
        s.current_reference = 0.5 * (iref + iref_end);
        s.current = i;
        s.motor_velocity = wn;
        s.motor_position = xn;
        s.steps += 1;
    }

    #[test]
    fn the_torque_limit_bound_decides_as_the_product() {
        // Around the bound and everywhere else, the reference parameters and others.
        let p = Params::reference();
        let mut r = Rng::new(5);
        for (g, t) in [(2.0 * p.back_emf_constant, p.torque_max), (0.0886, 1.7), (3.0, 0.1), (1e-3, 7.0), (0.7, 0.7)] {
            let b = below_torque_limit(g, t);
            assert!((g * b).abs() < t && (g * next_up(b)).abs() >= t, "the bound {b} for g {g}, t {t}");
            for k in 0..100_000 {
                let i = match k % 3 {
                    0 => f64::from_bits(b.to_bits().wrapping_add(r.next_u64() % 64).wrapping_sub(32)),
                    1 => 2.0 * b * r.symmetric(),
                    _ => -f64::from_bits(b.to_bits() + (r.next_u64() % 8)),
                };
                assert_eq!(i.abs() <= b, (g * i).abs() < t, "|{g} x {i}| < {t}");
            }
        }
        // The sliding bound: both limits in one test.
        let c = Monitor::new(p.clone()).unwrap().coeffs;
        let u = c.sliding_reference_bound;
        for i in [u, next_up(u), -u, -next_up(u), p.current_max, 0.0, f64::NAN] {
            let both = i.abs() < p.current_max && (c.g_m * i).abs() < c.torque_max;
            assert_eq!(i.abs() <= u, both, "I_ref {i}");
        }
    }

    #[test]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > s)`: the regime order's own test
    fn the_carried_loop_is_the_plain_step_bit_for_bit() {
        // Random states in every regime: sliding, supply-limited either way (speeds up to and
        // beyond the speed limit), torque-saturated and current-limited transients, the stops;
        // each run for 1 to 300 steps under random inputs, closed and open loop.
        let p = Params::reference();
        let mut r = Rng::new(99);
        let mut regimes = [0u32; 2];
        let mut runs = [0u64; 4];
        for closed in [true, false] {
            let mut m = Monitor::new(p.clone()).unwrap();
            m.set_closed_loop(closed);
            let c = m.coeffs;
            let stop = c.stop_max_motor;
            for k in 0..4000 {
                let mut u = |scale: f64| scale * r.symmetric();
                // One run in four starts next to a stop, commanded to it (slowly: sliding into
                // the stop), the others anywhere.
                let near = k % 4 == 0;
                let x = if near { stop.copysign(u(1.0)) - u(0.05) } else { u(stop) };
                let start = MonitorState {
                    current: u(30.0),
                    motor_position: x,
                    motor_velocity: if near { u(5.0) } else { u(700.0) },
                    ..MonitorState::default()
                };
                let command_position = if near { x * c.inv_ratio + u(2e-4) } else { u(0.6) };
                let inp = Inputs { command_position, load_torque: u(300.0) };
                let n = 1 + (r.next_u64() % 300);
                m.state = start;
                m.inputs = inp;
                m.run_whole(n);
                let hd = Held::new(&c, &inp);
                let mut s = start;
                let (mut tq, mut ir) = (0.0, 0.0);
                let mut prev = usize::MAX;
                for _ in 0..n {
                    // Steps that continue a regime run (`sliding_run`, `supply_run` either way)
                    // past its first step, counted by the regime of the plain step's state.
                    let cs = Carried::new(&c, &hd, &s);
                    let v = (cs.iref - c.decay * cs.current) * c.inv_gain + c.ke_eq * cs.motor_velocity;
                    let regime = if !(v.abs() > c.v_acm) && cs.iref.abs() <= c.sliding_reference_bound {
                        0
                    } else if v > c.v_acm {
                        1
                    } else if v < -c.v_acm {
                        2
                    } else {
                        3
                    };
                    if regime == prev {
                        runs[regime] += 1;
                    }
                    prev = regime;
                    plain_step(&c, &hd, &mut s);
                    tq += s.motor_torque;
                    ir += s.current_reference;
                }
                // The means as `run_whole` has always formed them.
                let inv_n = 1.0 / n as f64;
                s.mean_motor_torque = tq * inv_n;
                s.mean_current_reference = ir * inv_n;
                assert_eq!(format!("{:?}", m.state), format!("{s:?}"), "from {start:?} under {inp:?}, {n} steps");
                regimes[usize::from(s.motor_position.abs() == stop)] += 1;
            }
        }
        assert!(regimes[1] > 100, "runs that ended on a stop: {}", regimes[1]);
        // Each regime run of `run_loop` taken for many steps in a row.
        assert!(runs.iter().all(|&k| k > 10_000), "steps continuing a run of the same regime: {runs:?}");
    }
}
