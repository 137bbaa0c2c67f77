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
//! lands the exact R-L solution on I_ref at the end of the step is computed and clamped to
//! +-V_acm: unclamped, the true system reaches I_ref within the step and slides; clamped, it
//! never reaches it and the full supply acts the whole step. Both cases are exact, the scheme is
//! branch-free, and the monitor becomes a smooth system that runs at a 10 us step.

use crate::controller::Controller;
use crate::ema::{Inputs, Outputs};
use crate::error::ModelError;
use crate::params::Params;
use serde::{Deserialize, Serialize};

/// The complete dynamic state of the monitor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MonitorState {
    pub steps: u64,
    /// Equivalent phase current I [A].
    pub current: f64,
    pub motor_position: f64,
    pub motor_velocity: f64,
    /// Motor torque of the last internal step [N.m].
    pub motor_torque: f64,
    /// Reference current of the last internal step [A].
    pub current_reference: f64,
    /// Mean motor torque over the last `advance_to` interval (the `Outputs` value) [N.m].
    pub mean_motor_torque: f64,
    /// Mean reference current over the last `advance_to` interval (the `Outputs` value) [A].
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
    h_over_j: f64,
    damping: f64,
    inv_ratio: f64,
    stop_min_motor: f64,
    stop_max_motor: f64,
    hinge_stiffness: f64,
    ctrl: Controller,
    feedback: f64,
}

impl MonitorCoeffs {
    fn new(p: &Params, closed_loop: bool) -> MonitorCoeffs {
        let h = p.monitor_step;
        let r_eq = 4.0 * p.phase_resistance / 3.0;
        let l_eq = 4.0 * p.phase_inductance / 3.0;
        let decay = (-h * r_eq / l_eq).exp();
        let tau = p.gear_ratio;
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
            h_over_j: h / (p.motor_inertia + p.user_inertia / (tau * tau)),
            damping: p.motor_damping + p.user_damping / (tau * tau),
            inv_ratio: 1.0 / tau,
            stop_min_motor: p.stop_min * tau,
            stop_max_motor: p.stop_max * tau,
            hinge_stiffness: p.hinge_stiffness,
            ctrl: Controller::new(p),
            feedback: if closed_loop { 1.0 } else { 0.0 },
        }
    }
}

/// The monitoring model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Monitor {
    params: Params,
    closed_loop: bool,
    inputs: Inputs,
    coeffs: MonitorCoeffs,
    state: MonitorState,
}

impl Monitor {
    pub fn new(params: Params) -> Result<Monitor, ModelError> {
        params.validate()?;
        let coeffs = MonitorCoeffs::new(&params, true);
        Ok(Monitor { params, closed_loop: true, inputs: Inputs::default(), coeffs, state: MonitorState::default() })
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    pub fn set_closed_loop(&mut self, on: bool) {
        self.closed_loop = on;
        self.coeffs = MonitorCoeffs::new(&self.params, on);
    }

    pub fn closed_loop(&self) -> bool {
        self.closed_loop
    }

    pub fn set_inputs(&mut self, i: Inputs) -> Result<(), ModelError> {
        i.validate()?;
        self.inputs = i;
        Ok(())
    }

    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    pub fn step_size(&self) -> f64 {
        self.params.monitor_step
    }

    /// Runs whole internal steps until the step counter reaches round(t_end / h).
    pub fn advance_to(&mut self, t_end: f64) {
        if !t_end.is_finite() {
            return;
        }
        let target = (t_end / self.params.monitor_step).round().max(0.0) as u64;
        let c = self.coeffs;
        let inp = self.inputs;
        let mut s = self.state;
        if s.steps >= target {
            return;
        }
        let n = target - s.steps;
        let (mut tq, mut ir) = (0.0, 0.0);
        while s.steps < target {
            monitor_step(&c, &inp, &mut s);
            tq += s.motor_torque;
            ir += s.current_reference;
        }
        // Integrate-and-dump over the communication interval: the relay chatter of the
        // electrical signals is averaged the way a sampled torque/current channel with
        // anti-aliasing would see it; positions and speeds stay instantaneous.
        s.mean_motor_torque = tq / n as f64;
        s.mean_current_reference = ir / n as f64;
        self.state = s;
    }

    pub fn time(&self) -> f64 {
        self.state.steps as f64 * self.params.monitor_step
    }

    pub fn outputs(&self) -> Outputs {
        let s = &self.state;
        Outputs {
            user_position: s.motor_position * self.coeffs.inv_ratio,
            user_velocity: s.motor_velocity * self.coeffs.inv_ratio,
            motor_position: s.motor_position,
            motor_velocity: s.motor_velocity,
            motor_torque: s.mean_motor_torque,
            current_reference: s.mean_current_reference,
        }
    }

    /// Equivalent single-phase current [A].
    pub fn current(&self) -> f64 {
        self.state.current
    }

    pub fn state(&self) -> &MonitorState {
        &self.state
    }
}

#[inline(always)]
fn monitor_step(c: &MonitorCoeffs, inp: &Inputs, s: &mut MonitorState) {
    let w = s.motor_velocity;
    let iref = c.ctrl.reference_current(inp.command_position, s.motor_position * c.inv_ratio, w, c.feedback);
    let emf = c.ke_eq * w;
    // Voltage that lands the exact R-L solution on I_ref at the end of the step (Filippov).
    let v_req = (iref - c.decay * s.current) * c.inv_gain + emf;
    let v = v_req.clamp(-c.v_acm, c.v_acm);
    let i = c.decay * s.current + c.gain * (v - emf);
    let tm = (c.g_m * i).clamp(-c.torque_max, c.torque_max);
    let load = (inp.load_torque + c.hinge_stiffness * s.motor_position * c.inv_ratio) * c.inv_ratio;
    let mut wn = w + c.h_over_j * (tm - c.damping * w - load);
    let mut x = s.motor_position + wn * c.h;
    if x >= c.stop_max_motor {
        x = c.stop_max_motor;
        wn = wn.min(0.0);
    } else if x <= c.stop_min_motor {
        x = c.stop_min_motor;
        wn = wn.max(0.0);
    }
    s.current = i;
    s.motor_velocity = wn;
    s.motor_position = x;
    s.motor_torque = tm;
    s.current_reference = iref;
    s.steps += 1;
}
