//! The paper's findings checked one by one against the study's numbers: one function per
//! finding (grouped by command in the submodules), each giving the paper's claim, what this
//! implementation finds, whether they agree and why.

use std::fmt::Write as _;

use crate::results::{Finding, StudyResults};

mod bldc;
mod maps;
mod ramp;
mod sine;

/// Check the paper's findings on the study's numbers, in report order.
pub fn findings(r: &StudyResults) -> Vec<Finding> {
    let checks: [fn(&StudyResults, &mut Vec<Finding>); 18] = [
        ramp::f1_nominal_fundamental,
        ramp::f2_fundamental_vs_friction,
        ramp::f2c_multiples_vs_friction,
        ramp::f3_backlash_invisible_to_fft,
        ramp::f4_torque_c_vs_friction,
        ramp::f5_current_reference_c_is_one,
        ramp::f6_kinematic_c_vs_friction,
        sine::f7_sine_torque_and_current_only,
        sine::f7b_sine_backlash_like_friction,
        sine::f8_sine_command_frequency_prevails,
        bldc::f9_coil_short_sub_harmonics,
        bldc::f10_eccentricity_sub_harmonics,
        sine::f11_sine_current_vs_coil_short,
        bldc::f12_ramp_only_torque_for_bldc,
        bldc::f16_ol_step_bldc_too_small,
        maps::f13_default_maps,
        maps::f14_pair_search,
        maps::f15_fig18,
    ];
    let mut out = Vec::new();
    for check in checks {
        check(r, &mut out);
    }
    out
}

/// Findings table as plain text for the terminal.
pub fn findings_text(r: &StudyResults) -> String {
    let mut s = String::new();
    for f in &r.findings {
        let a = match f.agrees {
            Some(true) => "agrees",
            Some(false) => "DISAGREES",
            None => "n/a",
        };
        let _ = writeln!(s, "{:<5} {:<10} {}\n      -> {}", f.id, a, f.paper, f.this_implementation);
    }
    s
}
