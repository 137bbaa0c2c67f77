//! The one parameter table (`PARAMS`) and the `Params` value built from it.
//!
//! Each entry carries its structured FMI name, unit, description, valid range, reference value
//! and the reason for that value. The struct fields, the table, `get`/`set` and
//! `Params::reference()` are generated from the same list by one macro, so they cannot drift
//! apart. The paper prints no numbers: the reference set is the project's, documented per value
//! (see also the crate README).

use crate::error::{check, ModelError};
use serde::{Deserialize, Serialize};

/// One row of the parameter table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamInfo {
    /// Structured FMI-style name, e.g. "motor.phase_resistance".
    pub name: &'static str,
    /// FMI unit name.
    pub unit: &'static str,
    /// What the parameter is.
    pub description: &'static str,
    /// Smallest valid value.
    pub min: f64,
    /// Largest valid value.
    pub max: f64,
    /// Reference value (also the FMU start value).
    pub reference: f64,
    /// Why the reference value was chosen.
    pub reason: &'static str,
    /// Whether only whole numbers are valid (the FMUs export these as Integer).
    pub integer: bool,
    /// Which model reads the parameter; the FMU of the other model does not export it.
    pub used_by: UsedBy,
}

/// Which model reads a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UsedBy {
    /// Both models.
    Both,
    /// The detailed model only (`Ema`).
    Ema,
    /// The monitor model only (`Monitor`).
    Monitor,
}

impl UsedBy {
    /// Whether the detailed model reads it.
    pub fn ema(self) -> bool {
        self != UsedBy::Monitor
    }
    /// Whether the monitor reads it.
    pub fn monitor(self) -> bool {
        self != UsedBy::Ema
    }
}

/// The tags a table row may carry after its reason: `integer`, `ema_only`, `monitor_only`.
macro_rules! tagged {
    (integer;) => { false };
    (integer; integer $($rest:ident)*) => { true };
    (used_by;) => { UsedBy::Both };
    (used_by; ema_only $($rest:ident)*) => { UsedBy::Ema };
    (used_by; monitor_only $($rest:ident)*) => { UsedBy::Monitor };
    ($what:ident; $other:ident $($rest:ident)*) => { tagged!($what; $($rest)*) };
}

macro_rules! param_table {
    ($( $field:ident : $name:literal [$unit:literal] ($min:expr, $max:expr) = $ref:expr ;
        $desc:literal ; $reason:literal $(; $tag:ident)* )*) => {
        /// Every physical, control, sensor and solver parameter, SI units.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        pub struct Params {
            $( #[doc = $desc] #[doc = ""] #[doc = $reason] pub $field: f64, )*
        }

        /// The single parameter table: one entry per `Params` field, same order.
        pub const PARAMS: &[ParamInfo] = &[
            $( ParamInfo { name: $name, unit: $unit, description: $desc, min: $min, max: $max,
                           reference: $ref, reason: $reason,
                           integer: tagged!(integer; $($tag)*), used_by: tagged!(used_by; $($tag)*) }, )*
        ];

        impl Params {
            /// The calibrated reference set.
            pub fn reference() -> Params {
                Params { $( $field: $ref, )* }
            }
            /// Value of the parameter named `name` (structured FMI name).
            pub fn get(&self, name: &str) -> Option<f64> {
                match name { $( $name => Some(self.$field), )* _ => None }
            }
            fn slot(&mut self, name: &str) -> Option<&mut f64> {
                match name { $( $name => Some(&mut self.$field), )* _ => None }
            }
            fn values(&self) -> Vec<f64> {
                vec![ $( self.$field, )* ]
            }
        }
    };
}

param_table! {
    supply_voltage: "supply.voltage" ["V"] (1.0, 1000.0) = 48.0;
        "DC bus voltage V_dc of the power drive electronics; each phase relay applies +-V_dc/2";
        "28 V DC aircraft bus boosted to a 48 V actuator bus, as in the project reference notes"
    phase_resistance: "motor.phase_resistance" ["Ohm"] (1e-4, 100.0) = 0.1;
        "Phase winding resistance R (line-to-line R_LL = 2 R)";
        "typical for a 1-2 N.m class BLDC motor; electrical time constant L/R = 5 ms"
    phase_inductance: "motor.phase_inductance" ["H"] (1e-6, 1.0) = 0.5e-3;
        "Phase winding inductance L (line-to-line L_LL = 2 L)";
        "with L_LL = 1 mH and 48 V a 1 A hysteresis band takes tens of \
            microseconds to cross, so the PWM ripple stays in the tens of \
            kHz"
    back_emf_constant: "motor.back_emf_constant" ["V.s/rad"] (1e-4, 10.0) = 0.0443;
        "Per-phase back-EMF constant K_e (flat top of the trapezoid per rad/s of shaft speed); torque constant 2 K_e";
        "calibrated so that the nominal high-slope-ramp speed limit \
            gives a motor-velocity fundamental f_M = 24 f_wM of 2040 Hz \
            (paper section 5b)"
    pole_pairs: "motor.pole_pairs" ["1"] (1.0, 16.0) = 4.0;
        "Number of pole pairs p; electrical angle theta_r = p theta_M";
        "p = 4 as stated in the paper (eq. 7)"; integer
    torque_max: "motor.torque_max" ["N.m"] (1e-3, 1000.0) = 1.7;
        "Saturation of the electromagnetic motor torque T_max; friction levels are fractions of it";
        "slightly below 2 K_e I_max so that torque saturation is reached \
            at full current, as in the paper's saturation block"
    motor_inertia: "motor.inertia" ["kg.m2"] (1e-9, 1.0) = 5e-5;
        "Inertia J_M of rotor plus gear train, at the motor shaft";
        "rotor of a 1-2 N.m BLDC motor plus the first reduction stages"
    motor_damping: "motor.damping" ["N.m.s/rad"] (0.0, 1.0) = 1e-5;
        "Viscous damping C_M at the motor shaft (bearings, windage, gear churning)";
        "about 0.3 % of T_max at the speed limit: viscous losses are small against dry friction"
    motor_friction_dynamic: "motor.friction_dynamic" ["1"] (0.0, 0.5) = 0.012;
        "Nominal dynamic (Coulomb) friction of motor and gears, as a \
            fraction of T_max (the paper's CFR); scaled by \
            fault.friction_factor";
        "1.2 % of T_max: nominal friction of the order of 1-2 % of \
            T_max, so friction_factor up to 10 stays well below T_max but \
            is clearly visible"
    motor_friction_static: "motor.friction_static" ["1"] (0.0, 0.5) = 0.02;
        "Nominal static (break-away) friction of motor and gears, as a fraction of T_max; must be >= the dynamic one";
        "static about 1.7 times dynamic: the gap drives stick-slip at very low speeds"
    gear_ratio: "gear.ratio" ["1"] (1.0, 10000.0) = 500.0;
        "Reduction ratio tau = theta_M / theta_U";
        "high-ratio reducer plus screw typical of flight-control EMAs: \
            534 rad/s at the motor gives about 1.07 rad/s at the surface"
    transmission_stiffness: "transmission.stiffness" ["N.m/rad"] (1e2, 1e9) = 1e6;
        "Torsional stiffness K_tr of the transmission downstream of the reducer, at the user side";
        "puts the user-on-transmission mode at about 160 Hz, well above the 20 Hz sine and the position-loop bandwidth"
    transmission_damping: "transmission.damping" ["N.m.s/rad"] (0.0, 1e5) = 100.0;
        "Structural damping C_tr of the transmission shaft, between the backlash output and the surface, \
            at the user side";
        "about 5 % of critical for the transmission mode: keeps the \
            commutation ripple from ringing the surface unrealistically"
    user_inertia: "user.inertia" ["kg.m2"] (1e-6, 1e3) = 1.0;
        "Inertia J_U of the control surface about its hinge";
        "primary flight-control surface of a light aircraft or a small surface of a transport aircraft"
    user_damping: "user.damping" ["N.m.s/rad"] (0.0, 1e5) = 10.0;
        "Viscous damping C_U of the surface (hinge bearings, aerodynamic damping)";
        "about 1.3 % of T_max (referred to the motor) at the speed \
            limit: the surface adds a load comparable to the nominal \
            friction"
    user_friction_dynamic: "user.friction_dynamic" ["1"] (0.0, 0.5) = 0.008;
        "Nominal dynamic friction of hinge and screw, as a fraction of \
            the maximum torque at the user (T_max times gear.ratio); scaled \
            by fault.friction_factor";
        "0.8 % of tau T_max (6.8 N.m): the user side carries part of the total nominal friction"
    user_friction_static: "user.friction_static" ["1"] (0.0, 0.5) = 0.014;
        "Nominal static friction of hinge and screw, as a fraction of tau T_max; must be >= the dynamic one";
        "static about 1.7 times dynamic, like the motor side"
    stop_min: "user.stop_min" ["rad"] (-10.0, 10.0) = -0.5;
        "Lower hard stop of the surface (must be < user.stop_max)";
        "+-0.5 rad (about +-29 deg) of travel: the 0.4 s high-slope ramp stays off the stop"
    stop_max: "user.stop_max" ["rad"] (-10.0, 10.0) = 0.5;
        "Upper hard stop of the surface";
        "symmetric travel"
    hinge_stiffness: "load.hinge_stiffness" ["N.m/rad"] (0.0, 1e6) = 0.0;
        "Aerodynamic hinge-moment stiffness: adds K_h theta_U to the load torque";
        "off by default: the standard commands are run unloaded, as in the paper's fault study"
    position_gain: "control.position_gain" ["1/s"] (0.0, 1e4) = 150.0;
        "Outer position loop gain K_p: user speed reference per rad of position error (times gear.ratio at the motor)";
        "about 24 Hz position bandwidth: follows the 20 Hz sine with moderate lag, well below the transmission mode"
    speed_gain: "control.speed_gain" ["A.s/rad"] (0.0, 1e3) = 0.9;
        "Inner speed loop gain K_v: reference current per rad/s of motor speed error";
        "about 1500 rad/s speed-loop bandwidth with the reduced inertia, ten times the position loop"
    current_max: "control.current_max" ["A"] (0.01, 1000.0) = 20.0;
        "Saturation I_max of the reference current";
        "drive current rating; 2 K_e I_max is just above T_max"
    hysteresis: "pwm.hysteresis" ["A"] (1e-3, 100.0) = 0.5;
        "Half-width of each phase relay's hysteresis band: switch to \
            +V_dc/2 when I_ref,i - I_i > band, to -V_dc/2 when < -band";
        "a 1 A band: current ripple of a few % of I_max at switching rates of tens of kHz"
    position_quantum: "sensor.position_quantum" ["rad"] (0.0, 1e-2) = 1e-9;
        "ADC quantisation step of the user position transducer (0 disables quantisation)";
        "30-bit class over the travel: neither dominates the friction \
            position error (micro-radians) nor makes the stick-slip timing \
            jump (one level over the slow-ramp slope is 5 us)"
    speed_quantum: "sensor.speed_quantum" ["rad/s"] (0.0, 10.0) = 1e-3;
        "ADC quantisation step of the motor speed sensor (0 disables quantisation)";
        "far below the speed-loop error at any relevant current"
    position_noise: "sensor.position_noise" ["rad"] (0.0, 1e-2) = 0.0;
        "Amplitude of the uniform electrical noise on the position signal";
        "0 by default so that the standard runs are exactly deterministic and comparable with the monitor"
    speed_noise: "sensor.speed_noise" ["rad/s"] (0.0, 100.0) = 0.0;
        "Amplitude of the uniform electrical noise on the speed signal";
        "0 by default, as for the position noise"
    position_offset: "sensor.position_offset" ["rad"] (-0.1, 0.1) = 0.0;
        "Electrical offset of the position transducer";
        "0 by default: a calibrated transducer"
    noise_seed: "sensor.noise_seed" ["1"] (0.0, 2147483647.0) = 1.0;
        "Seed of the noise generator; the same seed gives the same run";
        "any fixed value; 1 is the documented default; the range is that \
            of an FMI 2 Integer (32-bit signed), so every seed can be set \
            through fmi2SetInteger"; integer
    step: "solver.step" ["s"] (1e-8, 5e-6) = 2e-6;
        "Internal step h of the detailed model: each communication step \
            is integrated with steps of h; a communication step that is not \
            a multiple of h ends with a shortened last internal step, so \
            the outputs are the state at exactly tc + hc. Sensors, \
            controller and relays act at the grid points k h only, inputs \
            set between grid points take effect from the next one (sample \
            and hold), and the shortened step is a preview from the last \
            grid point, so the state at a grid point does not depend on how \
            the communication steps cut the run";
        "relay switchings are located inside the step, so 2 us (a tenth \
            of the 20 us it takes the current to cross the 1 A band) keeps \
            the positions and speeds within 1 % of a 10 times finer step \
            while running about 50 times faster than real time"; ema_only
    monitor_step: "solver.monitor_step" ["s"] (1e-7, 1e-4) = 1e-5;
        "Internal step of the monitor model: each communication step is \
            integrated with steps of this size; a communication step that \
            is not a multiple of it ends with a shortened last internal \
            step, so the outputs are the state at exactly tc + hc. The \
            controller acts at the grid points only, inputs set between \
            grid points take effect from the next one (sample and hold), \
            and the shortened step is a preview from the last grid point, \
            so the state at a grid point does not depend on how the \
            communication steps cut the run";
        "the monitor's current loop is treated exactly (Filippov sliding \
            mode), so only the mechanics and the controller limit the step"; monitor_only
    short_contact_resistance: "motor.short_contact_resistance" ["Ohm"] (1e-6, 100.0) = 0.1;
        "Contact resistance R_c of a turn-to-turn short (the insulation breakdown): a phase's shorted turns \
            form a loop of resistance s R + R_c";
        "an incipient fault's contact of the order of the winding resistance: under the high-slope ramp \
            (540 rad/s) a 5 % short then circulates 10.6 A RMS, of the order of the phase current, heats \
            by 11.9 W and brakes by 0.020 N.m; a bolted short (R_c -> 0) would circulate hundreds of \
            amperes"; ema_only
    short_coupling: "motor.short_coupling" ["1"] (0.0, 0.999) = 0.95;
        "Magnetic coupling coefficient k between a phase's shorted turns and its healthy turns: mutual \
            inductance M = k s (1 - s) L' with L' = 2/3 L, the phase inductance of the line formulation";
        "turns of one coil share its slots: about 5 % leakage between them"; ema_only
    current_noise: "sensor.current_noise" ["A"] (0.0, 10.0) = 0.0;
        "Amplitude of the uniform electrical noise on each phase-current measurement the hysteresis \
            relays compare with the reference, drawn afresh for each phase at every internal step";
        "0 by default, as for the position noise. Without it the relay of the phase whose reference is \
            zero chatters in a pattern locked to the commutation, and at the speed limit the locked \
            pattern, hence the speed and every ramp feature, jumps between discrete modes as a fault \
            changes (README, \"Three faults at once\")"; ema_only
}

impl Default for Params {
    fn default() -> Params {
        Params::reference()
    }
}

impl Params {
    /// Checks every value against its range and the cross-parameter constraints.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (info, v) in PARAMS.iter().zip(self.values()) {
            check(info.name, v, info.min, info.max)?;
        }
        self.validate_relations()
    }

    fn validate_relations(&self) -> Result<(), ModelError> {
        let lim = |name: &str| PARAMS.iter().find(|p| p.name == name).copied().expect("known name");
        for (info, v) in PARAMS.iter().zip(self.values()).filter(|(info, _)| info.integer) {
            if v.fract() != 0.0 {
                return Err(ModelError::out_of_range(info.name, v, info.min, info.max));
            }
        }
        // Static friction below dynamic would make a sliding body accelerate through a stop.
        check("motor.friction_static", self.motor_friction_static, self.motor_friction_dynamic, 0.5)?;
        check("user.friction_static", self.user_friction_static, self.user_friction_dynamic, 0.5)?;
        let mx = lim("user.stop_max");
        check("user.stop_max", self.stop_max, self.stop_min + 1e-6, mx.max)?;
        Ok(())
    }

    /// Sets one parameter by name after checking range, finiteness and the cross-parameter
    /// constraints; on error `self` is unchanged.
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), ModelError> {
        let info = PARAMS.iter().find(|p| p.name == name).ok_or_else(|| ModelError::unknown(name, v))?;
        check(name, v, info.min, info.max)?;
        let mut trial = self.clone();
        *trial.slot(name).expect("table and struct agree") = v;
        trial.validate_relations()?;
        *self = trial;
        Ok(())
    }

    /// The row of `PARAMS` named `name`.
    pub fn info(name: &str) -> Option<&'static ParamInfo> {
        PARAMS.iter().find(|p| p.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_complete_unique_and_consistent() {
        let p = Params::reference();
        p.validate().expect("reference set is valid");
        let mut names: Vec<&str> = PARAMS.iter().map(|i| i.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), PARAMS.len(), "unique names");
        for info in PARAMS {
            assert_eq!(p.get(info.name), Some(info.reference), "{}", info.name);
            assert!(info.min <= info.reference && info.reference <= info.max, "{} in range", info.name);
            assert!(!info.unit.is_empty() && !info.description.is_empty() && !info.reason.is_empty());
            assert!(info.name.contains('.'), "structured name {}", info.name);
        }
        assert_eq!(p.get("no.such"), None);
    }

    #[test]
    fn set_checks_range_and_finiteness_and_leaves_value_on_error() {
        let mut p = Params::reference();
        for bad in [f64::NAN, f64::INFINITY, -1.0, 1e9] {
            let e = p.set("motor.phase_resistance", bad).unwrap_err();
            let msg = e.to_string();
            assert!(msg.contains("motor.phase_resistance"), "{msg}");
            assert!(msg.contains(&format!("{bad}")), "{msg}");
            assert!(msg.contains("1e-4") && msg.contains("1e2"), "range in message: {msg}");
            assert_eq!(p, Params::reference());
        }
        p.set("motor.phase_resistance", 0.2).unwrap();
        assert_eq!(p.phase_resistance, 0.2);
        assert!(p.set("no.such", 1.0).unwrap_err().to_string().contains("no.such"));
    }

    #[test]
    fn cross_parameter_constraints() {
        let mut p = Params::reference();
        // Static friction below dynamic is refused.
        assert!(p.set("motor.friction_static", 0.001).is_err());
        assert!(p.set("user.stop_min", 0.6).is_err());
        assert!(p.set("motor.pole_pairs", 3.5).is_err());
        assert!(p.set("sensor.noise_seed", 7.25).is_err());
        assert_eq!(p, Params::reference());
        p.set("motor.pole_pairs", 2.0).unwrap();
    }

    #[test]
    fn tags_integer_rows_and_the_one_solver_step_of_each_model() {
        let tagged = |f: fn(&ParamInfo) -> bool| PARAMS.iter().filter(|p| f(p)).map(|p| p.name).collect::<Vec<_>>();
        assert_eq!(tagged(|p| p.integer), ["motor.pole_pairs", "sensor.noise_seed"]);
        assert_eq!(tagged(|p| p.name.starts_with("solver.") && p.used_by.ema()), ["solver.step"]);
        assert_eq!(tagged(|p| p.name.starts_with("solver.") && p.used_by.monitor()), ["solver.monitor_step"]);
        for p in PARAMS.iter().filter(|p| p.integer) {
            // Whole-number bounds that an FMI 2 Integer (i32) holds exactly.
            for x in [p.min, p.max, p.reference] {
                assert!(x.fract() == 0.0 && x >= i32::MIN as f64 && x <= i32::MAX as f64, "{}: {x}", p.name);
            }
        }
    }
}
