//! Tests of the health function on synthetic signals and maps.

use super::*;
use crate::estimate::{Axis, Feature};
use std::f64::consts::PI;

/// Synthetic maps: C of channel k is linear in the three faults, with its own slopes.
fn maps(window_samples: usize, dt: f64) -> HealthMaps {
    let axes = vec![
        Axis { name: FAULTS[0].into(), levels: vec![1.0, 2.0, 4.0, 6.0, 8.0] },
        Axis { name: FAULTS[1].into(), levels: vec![0.0, 0.05, 0.1] },
        Axis { name: FAULTS[2].into(), levels: vec![0.0, 0.05, 0.1] },
    ];
    let probe = FeatureMaps::new(axes.clone(), vec![]).unwrap();
    let features = (0..CHANNELS)
        .map(|k| Feature {
            name: format!("C {}", SIGNALS[k]),
            values: (0..probe.nodes()).map(|i| truth_c(k, &probe.node(i))).collect(),
        })
        .collect();
    let maps = FeatureMaps::new(axes, features).unwrap();
    let nf = CHANNELS;
    HealthMaps {
        command: "sine".into(),
        sample_period: dt,
        window_samples,
        settle: 0.05,
        sources: (0..CHANNELS).map(FeatureSource::Correlation).collect(),
        maps,
        errors: ErrorModel { noise: vec![1e-3; nf], interpolation: vec![0.0; nf], unmodelled: vec![0.0; nf] },
        options: EstimateOptions { resolution: 21, ..EstimateOptions::default() },
    }
}

fn truth_c(k: usize, x: &[f64]) -> f64 {
    let slopes = [
        [-0.02, 0.5, 0.1],
        [-0.03, -0.2, 0.3],
        [0.01, 0.4, -0.2],
        [-0.01, 0.1, 0.6],
        [0.05, -0.3, 0.1],
        [0.04, 0.2, 0.2],
    ];
    1.0 + slopes[k].iter().zip(x).map(|(s, v)| s * v).sum::<f64>()
}

fn config(window_samples: usize) -> HealthConfig {
    HealthConfig {
        window_samples,
        update_samples: 100,
        pole_pairs: 4.0,
        command: Some("sine".into()),
        thresholds: Thresholds { degraded: [2.0, 0.02, 0.02], fault: [4.0, 0.05, 0.05] },
    }
}

/// Runs `steps` samples at `dt` whose C equal the maps at `x(t)`.
fn run(h: &mut HealthMonitor, steps: usize, dt: f64, x: impl Fn(f64) -> [f64; 3]) {
    let k0 = h.window().last_time().map_or(0, |t| (t / dt).round() as usize + 1);
    for k in k0..k0 + steps {
        let t = k as f64 * dt;
        let s = (2.0 * PI * 20.0 * t).sin() + 0.5;
        let ema = [s; CHANNELS];
        let xs = x(t);
        let mon: [f64; CHANNELS] = std::array::from_fn(|c| truth_c(c, &xs) * s);
        h.push(t, ema, mon, true).unwrap();
    }
}

#[test]
fn estimates_the_faults_behind_the_signals_and_classes_them() {
    let (n, dt) = (1001, 1e-4);
    let mut h = HealthMonitor::new(config(n), Some(maps(n, dt))).unwrap();
    run(&mut h, 1000, dt, |_| [3.0, 0.03, 0.01]);
    assert!(!h.outputs().correlation_valid && !h.outputs().estimate_valid, "window not full yet");
    assert_eq!(h.outputs().state, HealthState::Unknown);
    let mut h2 = h.clone();
    run(&mut h, 3000, dt, |_| [3.0, 0.03, 0.01]);
    let o = h.outputs();
    assert!(o.correlation_valid && o.estimate_valid && o.estimates > 0, "{o:?}");
    for (f, truth) in o.faults.iter().zip([3.0, 0.03, 0.01]) {
        assert!(f.low <= truth && truth <= f.high, "{f:?} vs {truth}");
    }
    // the maps are exact for these signals: only the search grid's spacing leaves a misfit,
    // and the case is consistent (above the maps' threshold)
    assert!(o.consistency >= 0.01, "{}", o.consistency);
    assert_eq!(o.state, HealthState::Degraded, "the friction interval (about 3) lies above 2");
    // the estimate follows a friction that grows during the run
    run(&mut h2, 20_000, dt, |t| [1.0 + 2.5 * t, 0.0, 0.0]);
    let f = h2.outputs().faults[0];
    // the window's C mixes the last 0.1 s of friction (slope 2.5 per s): within 0.25 of the end's
    let end = 1.0 + 2.5 * 2.0;
    assert!((f.estimate - end).abs() < 0.3, "{f:?} vs {end}");
    assert_eq!(h2.outputs().state, HealthState::Fault);
}

#[test]
fn no_estimate_for_another_command_window_or_sampling() {
    let (n, dt) = (1001, 1e-4);
    type Change = Box<dyn Fn(&mut HealthConfig, &mut HealthMaps)>;
    let cases: [(&str, Change); 3] = [
        ("another command", Box::new(|c, _| c.command = Some("ramp".into()))),
        ("another window", Box::new(|_, m| m.window_samples = 2001)),
        ("another sample period", Box::new(|_, m| m.sample_period = 2e-4)),
    ];
    for (what, change) in cases {
        let (mut c, mut m) = (config(n), maps(n, dt));
        change(&mut c, &mut m);
        let mut h = HealthMonitor::new(c, Some(m)).unwrap();
        run(&mut h, 4000, dt, |_| [3.0, 0.03, 0.01]);
        assert!(h.outputs().correlation_valid, "{what}: C still runs");
        assert!(!h.outputs().estimate_valid && h.outputs().estimates == 0, "{what}");
    }
    // an irregular interval keeps the estimate off until it has left the window
    let mut h = HealthMonitor::new(config(n), Some(maps(n, dt))).unwrap();
    run(&mut h, 3000, dt, |_| [3.0, 0.03, 0.01]);
    let before = h.outputs().estimates;
    h.push(0.30005, [1.0; CHANNELS], [1.0; CHANNELS], true).unwrap();
    for k in 1..1000 {
        let t = 0.30005 + k as f64 * dt;
        h.push(t, [1.0; CHANNELS], [1.0; CHANNELS], true).unwrap();
        assert!(!h.outputs().estimate_valid, "sample {k}");
    }
    assert_eq!(h.outputs().estimates, before);
    // a sample the host marks off the command does the same
    let mut h = HealthMonitor::new(config(n), Some(maps(n, dt))).unwrap();
    run(&mut h, 3000, dt, |_| [3.0, 0.03, 0.01]);
    assert!(h.outputs().estimate_valid);
    h.push(3000.0 * dt, [1.0; CHANNELS], [1.0; CHANNELS], false).unwrap();
    assert!(!h.outputs().estimate_valid);
    let before = h.outputs().estimates;
    run(&mut h, 999, dt, |_| [3.0, 0.03, 0.01]);
    assert_eq!(h.outputs().estimates, before, "the off-command sample is still in the window");
    run(&mut h, 200, dt, |_| [3.0, 0.03, 0.01]);
    assert!(h.outputs().estimate_valid && h.outputs().estimates > before);
}

#[test]
fn lines_of_a_steady_speed() {
    let (n, dt) = (2001, 1e-4);
    let mut c = config(n);
    c.command = None;
    let mut h = HealthMonitor::new(c, None).unwrap();
    let w = 2040.0 / 24.0 * 2.0 * PI;
    for k in 0..n {
        let t = k as f64 * dt;
        let v = w + 3.0 * (2.0 * PI * 2040.0 * t).sin() + 0.2 * (2.0 * PI * 680.0 * t).sin();
        let row = [0.0, 0.0, 0.0, v, 0.0, 0.0];
        h.push(t, row, row, true).unwrap();
    }
    // one update happens once the window has been full for update_samples samples
    for k in n..n + 100 {
        let t = k as f64 * dt;
        let v = w + 3.0 * (2.0 * PI * 2040.0 * t).sin() + 0.2 * (2.0 * PI * 680.0 * t).sin();
        h.push(t, [0.0, 0.0, 0.0, v, 0.0, 0.0], [0.0, 0.0, 0.0, v, 0.0, 0.0], true).unwrap();
    }
    let o = h.outputs();
    assert!(o.lines_valid, "{o:?}");
    assert!((o.line_frequency - 2040.0).abs() < 0.1, "{}", o.line_frequency);
    // a 5 Hz resolution window: the lines read at the tracked frequency, Hann leakage below 1 %
    assert!((o.line_amplitude[0] - 3.0).abs() < 0.03 && (o.line_amplitude[1] - 0.2).abs() < 0.002, "{o:?}");
    assert!(o.line_amplitude[2] < 0.01, "no eccentricity line: {o:?}");
    assert!(!o.correlation_valid, "C of zero signals is undefined");
}

#[test]
fn classify_by_thresholds() {
    let t = Thresholds { degraded: [2.0, 0.02, 0.02], fault: [4.0, 0.05, 0.05] };
    assert_eq!(t.classify(&[1.0, 0.0, 0.0], true), HealthState::Nominal);
    assert_eq!(t.classify(&[1.0, 0.0, 0.0], false), HealthState::Degraded);
    assert_eq!(t.classify(&[2.0, 0.0, 0.0], true), HealthState::Degraded);
    assert_eq!(t.classify(&[1.0, 0.0, 0.06], true), HealthState::Fault);
}
