//! The health FMU through its exported FMI functions (the layer's checks and logging, the
//! FMU state) and, for the maps read from `resources/`, through its `Model` binding with a
//! resource location, as fmi2Instantiate hands it over.

use ema_health::fmi2_exports as exports;
use ema_health::*;
use fmi2_cs::ffi::*;
use fmi2_cs::Model;
use phm::estimate::{Axis, ErrorModel, EstimateOptions, Feature, FeatureMaps};
use phm::online::{FeatureSource, HealthMaps, CHANNELS, FAULTS};
use std::f64::consts::PI;

#[path = "../../fmu-ema/tests/harness/mod.rs"]
mod harness;
use harness::Slave;

const DT: f64 = 1e-4;

fn guid() -> String {
    HealthFmu::description().guid.clone()
}

fn set_int(s: &Slave, vr: u32, v: i32) -> fmi2Status {
    unsafe { exports::fmi2SetInteger(s.c, &vr, 1, &v) }
}

fn get_int(s: &Slave, vr: u32) -> i32 {
    let mut v = 0;
    assert_eq!(unsafe { exports::fmi2GetInteger(s.c, &vr, 1, &mut v) }, FMI2_OK);
    v
}

fn get_bool(s: &Slave, vr: u32) -> bool {
    let mut v = 0;
    assert_eq!(unsafe { exports::fmi2GetBoolean(s.c, &vr, 1, &mut v) }, FMI2_OK);
    v != 0
}

/// Signals with a C that moves: the monitor a scaled, shifted copy of the EMA, with a gain
/// that drifts over the run.
fn signals(t: f64) -> ([f64; CHANNELS], [f64; CHANNELS]) {
    let ema: [f64; CHANNELS] = std::array::from_fn(|c| (2.0 * PI * 20.0 * t + c as f64).sin() * (1.0 + c as f64));
    let mon: [f64; CHANNELS] =
        std::array::from_fn(|c| ema[c] * (0.8 + 0.1 * (3.0 * t).sin()) + 0.01 * (2.0 * PI * 37.0 * t).cos());
    (ema, mon)
}

/// An instance with health.command = none (no maps needed), initialized.
fn slave_without_maps() -> Slave {
    let s = Slave::new(&guid());
    s.enter_init();
    assert_eq!(set_int(&s, VR_HEALTH_COMMAND, 0), FMI2_OK);
    s.exit_init();
    s
}

#[test]
fn correlation_equals_the_batch_form_on_the_same_samples() {
    let mut s = slave_without_maps();
    let n = (WINDOW_DEFAULT / DT).round() as usize + 1;
    let (mut t, mut ts, mut es, mut ms) = (0.0, vec![], vec![], vec![]);
    let mut worst: f64 = 0.0;
    for k in 0..5000 {
        let (e, m) = signals(t);
        for c in 0..CHANNELS {
            assert_eq!(s.set(VR_EMA0 + c as u32, e[c]), FMI2_OK);
            assert_eq!(s.set(VR_MONITOR0 + c as u32, m[c]), FMI2_OK);
        }
        ts.push(t);
        es.push(e);
        ms.push(m);
        assert_eq!(s.step(DT), FMI2_OK, "{}", s.last_log());
        t = s.t;
        let full = k + 1 >= n;
        assert_eq!(get_bool(&s, VR_CORRELATION_VALID), full, "step {k}");
        if full {
            let k0 = ts.len() - n;
            for c in 0..CHANNELS {
                let x: Vec<f64> = es[k0..].iter().map(|r| r[c]).collect();
                let y: Vec<f64> = ms[k0..].iter().map(|r| r[c]).collect();
                let batch = phm::correlation::correlation(&x, &y, &ts[k0..]).unwrap();
                worst = worst.max((s.get(VR_C0 + c as u32) - batch).abs());
            }
        }
    }
    // measured: 3.3e-15 on C values of about 0.8 (the batch form's own rounding over 1001
    // terms); the issue asks for 1e-9
    assert!(worst < 1e-13, "worst difference {worst:e}");
    assert_eq!(get_int(&s, VR_STATE), 0, "no estimate without a command: unknown");
    assert!(!get_bool(&s, VR_ESTIMATE_VALID));
}

#[test]
fn bad_values_are_refused_with_a_message() {
    let s = Slave::new(&guid());
    s.enter_init();
    assert_eq!(s.set(VR_EMA0, f64::NAN), FMI2_ERROR);
    assert!(s.last_log().contains("ema.user.position"), "{}", s.last_log());
    assert_eq!(s.set(VR_WINDOW, 50.0), FMI2_ERROR);
    assert!(s.last_log().contains("health.window"), "{}", s.last_log());
    assert_eq!(set_int(&s, VR_HEALTH_COMMAND, 9), FMI2_ERROR);
    let log = s.last_log();
    assert!(log.contains("fmi2SetInteger") && log.contains("health.command = 9") && log.contains("1 sine"), "{log}");
    // the sine's maps are needed, and a NULL resource location has none
    assert_eq!(unsafe { exports::fmi2ExitInitializationMode(s.c) }, FMI2_ERROR);
    let log = s.last_log();
    assert!(log.contains("fmi2ExitInitializationMode") && log.contains("fmuResourceLocation"), "{log}");
    // thresholds in the wrong order are refused when leaving initialization
    assert_eq!(set_int(&s, VR_HEALTH_COMMAND, 0), FMI2_OK);
    assert_eq!(s.set(VR_THRESHOLD0, 5.0), FMI2_OK);
    assert_eq!(unsafe { exports::fmi2ExitInitializationMode(s.c) }, FMI2_ERROR);
    assert!(s.last_log().contains("health.friction_factor.degraded = 5"), "{}", s.last_log());
    assert_eq!(s.set(VR_THRESHOLD0, 2.0), FMI2_OK);
    s.exit_init();
    // tunable after initialization, with the same check
    assert_eq!(s.set(VR_THRESHOLD0 + 1, 1.0), FMI2_ERROR);
    assert!(s.last_log().contains("expected degraded <= fault"), "{}", s.last_log());
    assert_eq!(s.set(VR_THRESHOLD0 + 1, 6.0), FMI2_OK);
    assert_eq!(s.set(VR_WINDOW, 0.2), FMI2_ERROR, "fixed parameter after initialization");
}

#[test]
fn fmu_state_restores_the_window_bit_for_bit() {
    let mut s = slave_without_maps();
    let drive = |s: &mut Slave, steps: usize| -> Vec<u64> {
        let mut out = Vec::new();
        for _ in 0..steps {
            let (e, m) = signals(s.t);
            for c in 0..CHANNELS {
                s.set(VR_EMA0 + c as u32, e[c]);
                s.set(VR_MONITOR0 + c as u32, m[c]);
            }
            assert_eq!(s.step(DT), FMI2_OK);
            out.extend((0..CHANNELS as u32).map(|c| s.get(VR_C0 + c).to_bits()));
        }
        out
    };
    drive(&mut s, 1500);
    let saved = s.get_state();
    let t = s.t;
    let first = drive(&mut s, 700);
    assert_eq!(s.set_state(&saved), FMI2_OK, "{}", s.last_log());
    s.t = t;
    assert_eq!(drive(&mut s, 700), first);
}

/// Synthetic maps in a temporary resources folder: C of channel k linear in the faults.
fn resources_with_maps(n: usize, tag: &str) -> std::path::PathBuf {
    let axes: Vec<Axis> = FAULTS
        .iter()
        .zip([vec![1.0, 4.0, 8.0], vec![0.0, 0.1], vec![0.0, 0.1]])
        .map(|(n, l)| Axis { name: n.to_string(), levels: l })
        .collect();
    let probe = FeatureMaps::new(axes.clone(), vec![]).unwrap();
    let features = (0..CHANNELS)
        .map(|k| Feature {
            name: format!("C{k}"),
            values: (0..probe.nodes()).map(|i| truth(k, &probe.node(i))).collect(),
        })
        .collect();
    let maps = HealthMaps {
        command: "sine".into(),
        sample_period: DT,
        window_samples: n,
        settle: 0.05,
        sources: (0..CHANNELS).map(FeatureSource::Correlation).collect(),
        maps: FeatureMaps::new(axes, features).unwrap(),
        errors: ErrorModel {
            noise: vec![1e-3; CHANNELS],
            interpolation: vec![0.0; CHANNELS],
            unmodelled: vec![0.0; 6],
        },
        options: EstimateOptions { resolution: 21, ..Default::default() },
    };
    let dir = std::env::temp_dir().join(format!("ema-health-test-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(resources::MAPS_FILE), serde_json::to_string(&maps).unwrap()).unwrap();
    dir
}

fn truth(k: usize, x: &[f64]) -> f64 {
    1.0 + 0.05 * (k as f64 + 1.0) * (x[0] - 1.0) * if k.is_multiple_of(2) { -1.0 } else { 0.5 } + (k as f64) * x[1]
        - x[2]
}

#[test]
fn the_estimate_reads_the_maps_in_resources() {
    let n = (WINDOW_DEFAULT / DT).round() as usize + 1;
    let dir = resources_with_maps(n, "estimate");
    let uri = format!("file://{}", dir.display());
    let mut m = HealthFmu::new();
    m.set_resource_location(Some(&uri));
    m.set_real(VR_UPDATE_PERIOD, 0.1).unwrap();
    m.exit_initialization().unwrap();
    let x = [5.0, 0.04, 0.03];
    let mut t = 0.0;
    for k in 0..3000 {
        let s = (2.0 * PI * 20.0 * t).sin() + 0.2;
        for c in 0..CHANNELS {
            m.set_real(VR_EMA0 + c as u32, s).unwrap();
            m.set_real(VR_MONITOR0 + c as u32, truth(c, &x) * s).unwrap();
        }
        t = (k + 1) as f64 * DT;
        m.do_step(t).unwrap();
    }
    assert!(m.get_boolean(VR_ESTIMATE_VALID).unwrap());
    for f in 0..3 {
        let value = m.get_real(VR_ESTIMATE0 + 3 * f).unwrap();
        let (low, high) =
            (m.get_real(VR_ESTIMATE0 + 3 * f + 1).unwrap(), m.get_real(VR_ESTIMATE0 + 3 * f + 2).unwrap());
        assert!(
            low <= x[f as usize] && x[f as usize] <= high && low <= value && value <= high,
            "{f}: {low} {value} {high}"
        );
    }
    assert_eq!(m.get_integer(VR_STATE).unwrap(), 3, "friction 5 >= 4: fault");
    // a step other than the maps' is refused at the first step, with what the maps need
    let mut m = HealthFmu::new();
    m.set_resource_location(Some(&uri));
    m.exit_initialization().unwrap();
    let e = m.do_step(2e-4).unwrap_err().0;
    assert!(e.contains("need a step of 1e-4 s and 1001 samples"), "{e}");
    // maps for another command than health.command are refused at initialization
    let mut m = HealthFmu::new();
    m.set_resource_location(Some(&uri));
    m.set_integer(VR_HEALTH_COMMAND, 2).unwrap();
    let e = m.exit_initialization().unwrap_err().0;
    assert!(e.contains("health.command = 2 (ramp), but the maps in resources/ are for sine"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_wired_command_must_be_the_named_one() {
    let n = (WINDOW_DEFAULT / DT).round() as usize + 1;
    let dir = resources_with_maps(n, "wired");
    let uri = format!("file://{}", dir.display());
    let sine = ema_physics::StandardCommand::Sine.command();
    // the same signals, with command.position the sine, then the sine's double
    for (gain, estimates) in [(1.0, true), (2.0, false)] {
        let mut m = HealthFmu::new();
        m.set_resource_location(Some(&uri));
        m.set_boolean(VR_COMMAND_WIRED, true).unwrap();
        m.set_real(VR_UPDATE_PERIOD, 0.1).unwrap();
        m.exit_initialization().unwrap();
        for k in 0..3000 {
            let t = k as f64 * DT;
            let s = (2.0 * PI * 20.0 * t).sin() + 0.2;
            m.set_real(VR_COMMAND, gain * sine.value(t)).unwrap();
            for c in 0..CHANNELS {
                m.set_real(VR_EMA0 + c as u32, s).unwrap();
                m.set_real(VR_MONITOR0 + c as u32, truth(c, &[2.0, 0.0, 0.0]) * s).unwrap();
            }
            m.do_step((k + 1) as f64 * DT).unwrap();
        }
        assert_eq!(m.get_boolean(VR_ESTIMATE_VALID).unwrap(), estimates, "command gain {gain}");
        assert_eq!(m.get_integer(VR_ESTIMATE_COUNT).unwrap() > 0, estimates, "command gain {gain}");
    }
    std::fs::remove_dir_all(dir).ok();
}

/// The online estimate against the offline pipeline on the same samples: the EMA (friction 3,
/// a coil short in phase a) and the monitor on the standard sine, recorded; at each update of
/// the health FMU, C of each channel by `phm::correlation` over the last window of the recorded
/// samples and `phm::estimate::estimate` on the maps read back from `resources/`. C agrees to
/// its rounding (measured 4.8e-15 elsewhere), so the estimates must agree to the grid search's
/// own tolerance: the same node is chosen, and the intervals are the same.
#[test]
fn the_estimate_equals_the_offline_pipeline_on_the_same_samples() {
    use ema_physics::{Ema, Fault, Inputs, Monitor, Params, StandardCommand};
    let n = (WINDOW_DEFAULT / DT).round() as usize + 1;
    let dir = resources_with_maps(n, "offline");
    let maps: HealthMaps =
        serde_json::from_str(&std::fs::read_to_string(dir.join(resources::MAPS_FILE)).unwrap()).unwrap();
    let uri = format!("file://{}", dir.display());
    let mut h = HealthFmu::new();
    h.set_resource_location(Some(&uri));
    h.set_real(VR_UPDATE_PERIOD, 0.02).unwrap();
    h.exit_initialization().unwrap();
    let mut ema = Ema::new(Params::reference()).unwrap();
    ema.set_fault(Fault::FrictionFactor, 3.0).unwrap();
    ema.set_fault(Fault::CoilShortA, 0.03).unwrap();
    let mut monitor = Monitor::new(Params::reference()).unwrap();
    let cmd = StandardCommand::Sine.command();
    let row = |o: ema_physics::Outputs| {
        [o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque, o.current_reference]
    };
    let (mut times, mut e_rows, mut m_rows) = (vec![0.0], vec![row(ema.outputs())], vec![row(monitor.outputs())]);
    let (mut compared, mut count) = (0, 0);
    for c in 0..CHANNELS {
        h.set_real(VR_EMA0 + c as u32, e_rows[0][c]).unwrap();
        h.set_real(VR_MONITOR0 + c as u32, m_rows[0][c]).unwrap();
    }
    for k in 0..8000 {
        let t = k as f64 * DT;
        let u = Inputs { command_position: cmd.value(t), load_torque: 0.0 };
        ema.set_inputs(u).unwrap();
        monitor.set_inputs(u).unwrap();
        ema.advance_to(t + DT);
        monitor.advance_to(t + DT);
        let (e, m) = (row(ema.outputs()), row(monitor.outputs()));
        times.push((k + 1) as f64 * DT);
        e_rows.push(e);
        m_rows.push(m);
        for c in 0..CHANNELS {
            h.set_real(VR_EMA0 + c as u32, e[c]).unwrap();
            h.set_real(VR_MONITOR0 + c as u32, m[c]).unwrap();
        }
        h.do_step(times[k + 1]).unwrap();
        let now = h.get_integer(VR_ESTIMATE_COUNT).unwrap();
        if now == count {
            continue;
        }
        count = now;
        let lo = times.len() - n;
        let measured: Vec<f64> = (0..CHANNELS)
            .map(|c| {
                let x: Vec<f64> = e_rows[lo..].iter().map(|r| r[c]).collect();
                let y: Vec<f64> = m_rows[lo..].iter().map(|r| r[c]).collect();
                phm::correlation::correlation(&x, &y, &times[lo..]).unwrap()
            })
            .collect();
        let offline = phm::estimate::estimate(&maps.maps, &measured, &maps.errors, &maps.options).unwrap();
        for (f, r) in offline.faults.iter().enumerate().take(3) {
            let online = [0, 1, 2].map(|j| h.get_real(VR_ESTIMATE0 + 3 * f as u32 + j).unwrap());
            let want = [r.estimate, r.low, r.high];
            for j in 0..3 {
                assert!(
                    (online[j] - want[j]).abs() <= 1e-12 * want[j].abs().max(1.0),
                    "t {}: {online:?} vs {want:?}",
                    times[k + 1]
                );
            }
        }
        let consistency = h.get_real(VR_CONSISTENCY).unwrap();
        assert!((consistency - offline.consistency).abs() <= 1e-9, "{consistency} vs {}", offline.consistency);
        compared += 1;
    }
    assert!(compared >= 20, "only {compared} estimates compared");
    std::fs::remove_dir_all(dir).ok();
}
