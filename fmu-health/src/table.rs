//! The health FMU's variable table and documentation sections: the single source of the
//! XML, the GUID and `documentation/index.html`.
//!
//! Compiled twice: into the library, and by `build.rs`, which derives the GUID from it and
//! compiles the GUID into the binary as a constant (`crate::GUID`).

use crate::common::*;
use ema_physics::StandardCommand;
use model_description::html::DocSection;
use model_description::{
    Dependencies, EnumerationItem, EnumerationType, Initial, Kind, ModelDescription, Variability, Variable,
};

/// The modelIdentifier (also the archive's and the library's name).
pub const MODEL_IDENTIFIER: &str = "ema_health";

/// The signals of each actuator FMU the health function reads, in `phm::online::SIGNALS`
/// order: their units.
pub const SIGNAL_UNITS: [&str; 6] = ["rad", "rad/s", "rad", "rad/s", "N.m", "A"];
/// The same signals' names (`phm::online::SIGNALS`; a test checks they agree).
pub const SIGNAL_NAMES: [&str; 6] =
    ["user.position", "user.velocity", "motor.position", "motor.velocity", "motor.torque", "control.current_reference"];

/// `command.position`, the command flown.
pub const VR_COMMAND: u32 = 1;
/// `ema.<signal>`: `VR_EMA0 + channel`.
pub const VR_EMA0: u32 = 10;
/// `monitor.<signal>`: `VR_MONITOR0 + channel`.
pub const VR_MONITOR0: u32 = 20;
/// `correlation.<signal>`: `VR_C0 + channel`.
pub const VR_C0: u32 = 30;
/// `line.fm.frequency`.
pub const VR_LINE_FREQUENCY: u32 = 40;
/// `line.fm.amplitude`, `line.fm3.amplitude`, `line.fm6.amplitude`: `VR_LINE_AMP0 + k`.
pub const VR_LINE_AMP0: u32 = 41;
/// `estimate.<fault>.value/.low/.high`: `VR_ESTIMATE0 + 3 fault + (0 value, 1 low, 2 high)`.
pub const VR_ESTIMATE0: u32 = 50;
/// `estimate.consistency`.
pub const VR_CONSISTENCY: u32 = 59;
/// `correlation.valid` (Boolean).
pub const VR_CORRELATION_VALID: u32 = 60;
/// `line.valid` (Boolean).
pub const VR_LINE_VALID: u32 = 61;
/// `estimate.valid` (Boolean).
pub const VR_ESTIMATE_VALID: u32 = 62;
/// `health.state` (Enumeration `HealthState`).
pub const VR_STATE: u32 = 63;
/// `estimate.count` (Integer).
pub const VR_ESTIMATE_COUNT: u32 = 64;
/// `health.window`.
pub const VR_WINDOW: u32 = 100;
/// `health.update_period`.
pub const VR_UPDATE_PERIOD: u32 = 101;
/// `health.command` (Enumeration `HealthCommand`).
pub const VR_HEALTH_COMMAND: u32 = 102;
/// `health.command_wired` (Boolean).
pub const VR_COMMAND_WIRED: u32 = 103;
/// `motor.pole_pairs` (Integer).
pub const VR_POLE_PAIRS: u32 = 104;
/// thresholds `health.<fault>.degraded` / `.fault`: `VR_THRESHOLD0 + 2 fault + (0, 1)`.
pub const VR_THRESHOLD0: u32 = 110;

/// The faults reported, in `phm::online::FAULTS` order: output name, unit, range, the
/// default degraded and fault thresholds.
pub const FAULT_ROWS: [(&str, &str, f64, f64, f64, f64); 3] = [
    ("friction_factor", "1", 0.0, 10.0, 2.0, 4.0),
    ("coil_short", "1", 0.0, 0.3, 0.02, 0.05),
    ("eccentricity", "1", 0.0, 0.3, 0.02, 0.05),
];

/// The precursor lines' output names, in `phm::online::PRECURSORS` order.
pub const LINE_NAMES: [(&str, &str); 3] =
    [("fm", "f_M (commutation)"), ("fm3", "f_M/3 (coil short)"), ("fm6", "f_M/6 (eccentricity)")];

/// Default of `health.window` (s): two periods of the standard sine.
pub const WINDOW_DEFAULT: f64 = 0.1;
/// Half a second between estimates: an estimate (`phm::estimate` at the maps' search
/// resolution, 9) costs about 0.3 ms, so two per second add about a twentieth of the EMA's
/// run time to the health FMU's per-step cost (`scripts/bench-health.sh`: about a sixth in
/// all); a fault growing over seconds is still followed window by window.
pub const UPDATE_PERIOD_DEFAULT: f64 = 0.5;

fn out(name: &str, vr: u32, unit: &'static str, description: &str) -> Variable {
    output(name, vr, unit, description)
}

/// A Boolean or Enumeration output, computed (no start value), no direct feedthrough.
fn discrete_output(name: &str, vr: u32, description: &str, kind: Kind) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        description: description.into(),
        causality: model_description::Causality::Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        kind,
        dependencies: Dependencies::none(),
    }
}

/// The Enumeration type of `health.state`.
pub fn health_state_type() -> EnumerationType {
    let item = |name: &str, value, description: &str| EnumerationItem {
        name: name.into(),
        value,
        description: description.into(),
    };
    EnumerationType {
        name: "HealthState".into(),
        description: "Health state of the actuator from the fault estimates".into(),
        items: vec![
            item("unknown", 0, "no valid estimate yet"),
            item("nominal", 1, "no fault's interval at or above its degraded threshold, and the maps explain the signals"),
            item(
                "degraded",
                2,
                "a fault's interval (its lower end) at or above its degraded threshold, none at its fault threshold; or \
                 signals the maps cannot explain (consistency below the maps' threshold)",
            ),
            item("fault", 3, "a fault's interval (its lower end) at or above its fault threshold"),
        ],
    }
}

/// The Enumeration type of `health.command`: the items of `command.builtin`, same values.
pub fn health_command_type() -> EnumerationType {
    let mut items = vec![EnumerationItem {
        name: "none".into(),
        value: BUILTIN_NONE,
        description: "no command named: C and lines only, no fault estimate".into(),
    }];
    items.extend(StandardCommand::ALL.iter().zip(1..).map(|(&c, value)| EnumerationItem {
        name: c.name().into(),
        value,
        description: standard_command_summary(c),
    }));
    EnumerationType {
        name: "HealthCommand".into(),
        description: "The periodic command the actuator flies, whose maps the estimate reads (values as \
                      command.builtin)"
            .into(),
        items,
    }
}

fn inputs() -> Vec<Variable> {
    let mut v = vec![Variable::real_input(
        "command.position",
        VR_COMMAND,
        Some("rad"),
        "Position command the actuator flies (checked against health.command when health.command_wired)",
        0.0,
    )];
    for (k, (name, unit)) in SIGNAL_NAMES.iter().zip(SIGNAL_UNITS).enumerate() {
        v.push(Variable::real_input(
            &format!("ema.{name}"),
            VR_EMA0 + k as u32,
            Some(unit),
            &format!("The EMA's output {name}"),
            0.0,
        ));
    }
    for (k, (name, unit)) in SIGNAL_NAMES.iter().zip(SIGNAL_UNITS).enumerate() {
        v.push(Variable::real_input(
            &format!("monitor.{name}"),
            VR_MONITOR0 + k as u32,
            Some(unit),
            &format!("The monitor's output {name}"),
            0.0,
        ));
    }
    v
}

fn outputs() -> Vec<Variable> {
    let mut v: Vec<Variable> = SIGNAL_NAMES
        .iter()
        .enumerate()
        .map(|(k, name)| {
            out(
                &format!("correlation.{name}"),
                VR_C0 + k as u32,
                "1",
                &format!("C of eq. 2 of {name} (EMA against monitor) over the sliding window; 0 while undefined"),
            )
        })
        .collect();
    v.push(out("line.fm.frequency", VR_LINE_FREQUENCY, "Hz", "f_M = 2 p n f_wM from the window's mean motor speed"));
    for (k, (name, what)) in LINE_NAMES.iter().enumerate() {
        v.push(out(
            &format!("line.{name}.amplitude"),
            VR_LINE_AMP0 + k as u32,
            "rad/s",
            &format!("Amplitude of the line {what} of the EMA's motor velocity over the window (Goertzel, Hann)"),
        ));
    }
    for (f, (name, unit, ..)) in FAULT_ROWS.iter().enumerate() {
        for (j, part) in ["value", "low", "high"].iter().enumerate() {
            v.push(out(
                &format!("estimate.{name}.{part}"),
                VR_ESTIMATE0 + 3 * f as u32 + j as u32,
                unit,
                &format!("Fault estimate of {name}: {part} of the last valid estimate (0 before the first)"),
            ));
        }
    }
    v.push(out(
        "estimate.consistency",
        VR_CONSISTENCY,
        "1",
        "Consistency figure P(chi^2 >= chi^2_min) of the last valid estimate: small when the maps cannot explain it",
    ));
    v.extend(discrete_outputs());
    v
}

fn discrete_outputs() -> Vec<Variable> {
    let boolean = Kind::Boolean { start: None };
    vec![
        discrete_output(
            "correlation.valid",
            VR_CORRELATION_VALID,
            "The window is full and every C is defined",
            boolean.clone(),
        ),
        discrete_output(
            "line.valid",
            VR_LINE_VALID,
            "The lines were read at a steady motor speed on a full, uniformly sampled window",
            boolean.clone(),
        ),
        discrete_output(
            "estimate.valid",
            VR_ESTIMATE_VALID,
            "The estimate outputs are from the current window: the command is the maps', the window full, uniform, of \
             the maps' length and sampling, past their settling time",
            boolean,
        ),
        discrete_output(
            "health.state",
            VR_STATE,
            "Health state of the last valid estimate",
            Kind::Enumeration { declared_type: health_state_type(), start: None },
        ),
        discrete_output(
            "estimate.count",
            VR_ESTIMATE_COUNT,
            "Number of estimates made so far",
            Kind::Integer { min: None, max: None, start: None },
        ),
    ]
}

fn parameters() -> Vec<Variable> {
    let mut v = vec![
        Variable::real_parameter(
            "health.window",
            VR_WINDOW,
            Variability::Fixed,
            Some("s"),
            "Length of the sliding window; it holds round(window / step) + 1 samples of the first communication step; \
             the estimate needs the maps' window (a whole number of the command's periods)",
            WINDOW_DEFAULT,
            1e-3,
            10.0,
        ),
        Variable::real_parameter(
            "health.update_period",
            VR_UPDATE_PERIOD,
            Variability::Fixed,
            Some("s"),
            "Time between two updates of the lines and the fault estimate (C is updated every step)",
            UPDATE_PERIOD_DEFAULT,
            1e-4,
            100.0,
        ),
        Variable::enumeration_parameter(
            "health.command",
            VR_HEALTH_COMMAND,
            Variability::Fixed,
            "The periodic command the actuator flies; the maps in resources/ must be for it. none: no estimate",
            health_command_type(),
            1,
        ),
        Variable::boolean_parameter(
            "health.command_wired",
            VR_COMMAND_WIRED,
            Variability::Fixed,
            "true: command.position is wired, and an estimate also needs it to follow health.command over the window \
             (to 1e-6 of the command's amplitude); false: the host's word is taken (e.g. the EMA runs command.builtin)",
            false,
        ),
        Variable::integer_parameter(
            "motor.pole_pairs",
            VR_POLE_PAIRS,
            Variability::Fixed,
            "Pole pairs p of the motor, for f_M = 2 p n f_wM (n = 3 phases)",
            4,
            1,
            16,
        ),
    ];
    for (f, (name, unit, min, max, degraded, fault)) in FAULT_ROWS.iter().enumerate() {
        for (j, (level, start)) in [("degraded", degraded), ("fault", fault)].iter().enumerate() {
            v.push(Variable::real_parameter(
                &format!("health.{name}.{level}"),
                VR_THRESHOLD0 + 2 * f as u32 + j as u32,
                Variability::Tunable,
                Some(unit),
                &format!("Threshold of {name}: an interval whose lower end is at or above it is {level}"),
                **start,
                *min,
                *max,
            ));
        }
    }
    v
}

/// The health FMU's model description: the single source of the XML, the GUID and the docs.
pub fn model_description() -> ModelDescription {
    let mut vars = inputs();
    vars.extend(outputs());
    vars.extend(parameters());
    description(
        MODEL_IDENTIFIER,
        "Online health monitor of the electromechanical actuator: correlation coefficients of EMA against monitor \
         over a sliding window, precursor lines of the motor speed, fault estimates with intervals from the fault \
         maps in resources/, and a health state",
        vars,
    )
}

/// The documentation sections beyond the variable tables.
pub fn doc_sections() -> Vec<DocSection> {
    vec![
        DocSection {
            title: "Health function".into(),
            intro: "Wire the EMA's and the monitor's outputs to ema.* and monitor.* and step the three FMUs with one \
                    communication step. Each step takes the inputs as the sample at its start. The fault maps in \
                    resources/health_maps.json (written by ema-phm maps --health) were built for one periodic \
                    command, sample period and window; the estimate is made only while the window matches them \
                    (estimate.valid)."
                .into(),
            rows: vec![
                ("maps".into(), "resources/health_maps.json".into()),
                (
                    "estimate".into(),
                    "phm::estimate on the maps: point, 95 % joint-region intervals, consistency".into(),
                ),
            ],
        },
        standard_commands_section(),
        usage_section(),
    ]
}

/// The `documentation/index.html` text.
pub fn documentation_html() -> String {
    model_description::html::render(&model_description(), &doc_sections())
}
