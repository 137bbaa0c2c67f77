//! Tests against the packaged FMUs (dist/ema.fmu, dist/ema_monitor.fmu, or the folder in
//! EMA_DIST). They fail, not skip, when the FMUs are missing: CI packages them first.

use std::sync::OnceLock;

use ema_phm::analysis::analyse;
use ema_phm::config::StudyConfig;
use ema_phm::faults::FaultKind;
use ema_phm::fmu_runner::FmuInstance;
use ema_phm::levels;
use ema_phm::precursors::Quantity as Q;
use ema_phm::results::StudyResults;
use ema_phm::scenario::StdCommand;
use ema_phm::signals::{COMMON_OUTPUTS, CURRENT_REFERENCE, MOTOR_TORQUE, USER_VELOCITY};
use ema_phm::spectrum::LineId as L;
use ema_phm::study;
use ema_phm::trend::Trend;

mod common;
use common::{bin, cli, pair, three_fault_cache};

fn study() -> &'static StudyResults {
    static S: OnceLock<StudyResults> = OnceLock::new();
    S.get_or_init(|| study::run_study(&pair(), &StudyConfig::default()).expect("study"))
}

#[test]
fn ranges_come_from_the_fmu() {
    let p = pair();
    let (lo, hi) = p.ema.range("fault.coil_short_a").unwrap();
    assert!(lo.is_finite() && hi.is_finite() && hi > lo);
    let e = p.ema.check_value("fault.coil_short_a", hi + 0.1).unwrap_err().to_string();
    assert!(e.contains(&format!("[{lo}, {hi}]")) && e.contains("fault.coil_short_a"), "{e}");
    assert!(p.ema.check_value("fault.coil_short_a", 0.5 * (lo + hi)).is_ok());
}

#[test]
fn cli_errors_are_clear() {
    let out = bin().args(["run", "--ema", "/nonexistent/ema.fmu"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("FMU not found") && err.contains("/nonexistent/ema.fmu"), "{err}");

    let err = cli(&["run", "--command", "ramp", "--friction-factor", "1e6"]).unwrap_err();
    assert!(err.contains("fault.friction_factor") && err.contains("outside the FMU's range"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "time,command.position\n0,0\n0.1,oops\n").unwrap();
    let err = cli(&["run", "--command-csv", bad.to_str().unwrap()]).unwrap_err();
    assert!(err.contains("not a number") && err.contains("oops"), "{err}");

    let missing = dir.path().join("missing.csv");
    std::fs::write(&missing, "time,x\n0,0\n0.1,1\n").unwrap();
    let err = cli(&["run", "--command-csv", missing.to_str().unwrap()]).unwrap_err();
    assert!(err.contains("no column `command.position`"), "{err}");
}

#[test]
fn ema_against_itself_gives_c_one_and_runs_are_deterministic() {
    let p = pair();
    let sc = StdCommand::Sine.scenario();
    let outs = p.ema_outputs();
    let mut a = FmuInstance::new(p.ema.clone()).unwrap();
    let t1 = a.simulate(&sc, &[("fault.friction_factor".into(), 3.0)], &outs).unwrap();
    // reuse of the same instance after reset must give the same run
    let t2 = a.simulate(&sc, &[("fault.friction_factor".into(), 3.0)], &outs).unwrap();
    // bit for bit: a reset instance must repeat the run exactly
    assert_eq!(t1.time, t2.time);
    assert_eq!(t1.columns, t2.columns);
    let r = analyse(&sc, &[], &t1, &t2, p.motor).unwrap();
    for s in COMMON_OUTPUTS {
        assert!((r.c(s) - 1.0).abs() < 1e-12, "{s}: {}", r.c(s));
    }
    assert_eq!(t1.len(), sc.steps() + 1);
}

#[test]
fn study_findings_hold() {
    let r = study();
    // every finding is evaluated and explained
    assert!(r.findings.len() >= 20);
    for f in &r.findings {
        assert!(f.agrees.is_some() && !f.why.is_empty(), "{f:?}");
    }
    // the findings whose numbers this test checks below must also be judged to agree (F3: since
    // the play operator, the backlash leaves the ramp's lines alone)
    let agrees = |id: &str| r.findings.iter().find(|f| f.id == id).unwrap_or_else(|| panic!("no finding {id}")).agrees;
    for id in ["F1", "F2b", "F3", "F4", "F5", "F9b", "F10b", "F11", "F15"] {
        assert_eq!(agrees(id), Some(true), "{id}");
    }
    // and those the per-phase coil model makes disagree with the paper are pinned as such, with
    // the model named among the causes of their change: F9a (f_M/3 not monotonic in the short),
    // F13 (the ramp's user-velocity map crosses), F14a (so friction x coil short loses a map)
    for id in ["F9a", "F13", "F14a"] {
        assert_eq!(agrees(id), Some(false), "{id}");
        let c = r.changes.iter().find(|c| c.id == id).unwrap_or_else(|| panic!("{id} not among the changes"));
        assert!(c.why.iter().any(|w| w.starts_with("model: the coil_short sweep")), "{id}: {:?}", c.why);
    }
    // the four that hold by construction are listed as such, not as agreements
    let verdict = |id: &str| r.findings.iter().find(|f| f.id == id).unwrap().verdict();
    for id in ["F1", "F5", "F9b", "F10b"] {
        assert_eq!(verdict(id), "by construction", "{id}");
    }
    // each finding is also checked over the FMU's whole range; each change has its causes
    assert!(r.findings.iter().all(|f| f.full_range.is_some()));
    assert!(r.changes.iter().all(|c| !c.why.is_empty() && c.before != c.after), "{:?}", r.changes);
    // the numerical noise floor: 10 reruns under each map command; the ramp's C of the
    // saturated current reference is the same to the bit in every rerun (threshold 0), the
    // others spread
    assert_eq!(r.noise_floor.reruns, 10);
    assert_eq!(r.noise_floor.threshold(Ramp, Q::C(CURRENT_REFERENCE)), 0.0);
    assert!(r.noise_floor.threshold(Sine, Q::C(MOTOR_TORQUE)) > 2e-5, "below the previous fixed tolerance");
    let sn = r.sensor_noise.as_ref().expect("the default study repeats its parts with sensor noise");
    assert!(sn.maps.len() == 3 && sn.c_trends > 0 && sn.floor.reruns == 10);
    let t = |f, c, q: Q| r.trend(f, c, q).unwrap_or_else(|| panic!("no trend {q}"));
    use FaultKind::*;
    use StdCommand::*;
    // nominal ramp fundamental near 2040 Hz, falling slightly with friction, amplitude rising
    let ff = t(Friction, Ramp, Q::FundamentalFreq);
    assert!((ff.values[0] - 2040.0).abs() < 0.05 * 2040.0, "{:?}", ff.values);
    assert!(ff.values.last().unwrap() < &ff.values[0] && ff.values.last().unwrap() > &(0.85 * ff.values[0]));
    assert_eq!(t(Friction, Ramp, Q::motor(L::Fundamental)).trend, Trend::Increasing);
    // backlash invisible to the FFT
    assert!(t(Backlash, Ramp, Q::FundamentalFreq).relative_span < 0.01);
    assert!(t(Backlash, Ramp, Q::motor(L::Fundamental)).relative_span < 0.1);
    // ramp: C motor torque falls with friction, C reference current stays 1
    assert_eq!(t(Friction, Ramp, Q::C(MOTOR_TORQUE)).trend, Trend::Decreasing);
    assert!(t(Friction, Ramp, Q::C(CURRENT_REFERENCE)).values.iter().all(|v| (v - 1.0).abs() < 1e-3));
    // sine: motor torque and reference current fall with friction
    assert_eq!(t(Friction, Sine, Q::C(MOTOR_TORQUE)).trend, Trend::Decreasing);
    assert_eq!(t(Friction, Sine, Q::C(CURRENT_REFERENCE)).trend, Trend::Decreasing);
    // coil short: f_M/3 rises above its nominal at every short (measured: 7.8e-5 nominal, at
    // least 0.03 from 0.01 on, 400 times), though not monotonically with the per-phase coil
    // model (0.083 at 0.03, 0.057 at 0.04), and dominates above 0.02
    let s3 = t(CoilShort, Ramp, Q::motor(L::Sub3));
    assert_eq!(s3.trend, Trend::NonMonotonic, "{:?}", s3.values);
    assert!(s3.values[1..].iter().all(|v| *v > 100.0 * s3.values[0]), "{:?}", s3.values);
    for (k, lv) in s3.levels.iter().enumerate().filter(|(_, l)| **l > 0.02) {
        for o in [L::Sub6, L::Sub2, L::Sub23] {
            let v = t(CoilShort, Ramp, Q::motor(o)).values[k];
            assert!(s3.values[k] > v, "coil {lv}: f_M/3 {} <= {o:?} {v}", s3.values[k]);
        }
    }
    // eccentricity: f_M/6 rises and dominates above 1 %
    let s6 = t(Eccentricity, Ramp, Q::motor(L::Sub6));
    assert_eq!(s6.trend, Trend::Increasing);
    for (k, lv) in s6.levels.iter().enumerate().filter(|(_, l)| **l > 0.01) {
        for o in [L::Sub3, L::Sub2, L::Sub23] {
            let v = t(Eccentricity, Ramp, Q::motor(o)).values[k];
            assert!(s6.values[k] > v, "eccentricity {lv}: f_M/6 {} <= {o:?} {v}", s6.values[k]);
        }
    }
    // sine: C reference current falls with coil short
    assert_eq!(t(CoilShort, Sine, Q::C(CURRENT_REFERENCE)).trend, Trend::Decreasing);
    // of the paper's three maps, the sine's and the open-loop step's do not intersect; the
    // ramp's user-velocity map does with the per-phase coil model, by far more than the noise
    // (measured: by 0.0062, 6.8 % of its spread, 260 times the noise threshold 2.4e-5)
    for m in &r.default_maps {
        let ramp_velocity = m.param.command == Ramp && m.param.signal == USER_VELOCITY;
        assert_eq!(m.quality.non_intersecting, !ramp_velocity, "{}", m.param.label());
        if ramp_velocity {
            let noise = r.noise_floor.threshold(Ramp, Q::C(USER_VELOCITY));
            let depth = m.map.crossing_depth();
            assert!(depth > 50.0 * noise && depth > 0.02 * m.quality.spread, "crossing {depth} vs noise {noise}");
        }
    }
    // Fig. 18 case identified within intervals that contain it
    let f = r.fig18.as_ref().unwrap();
    assert!(!f.identification.empty);
    assert!(f.friction_in_interval && f.coil_in_interval, "{:?} {:?}", f.identification.g1, f.identification.g2);
    assert!((f.identification.g1.estimate - 4.0).abs() < 0.5);
    // the report folder is written
    let dir = tempfile::tempdir().unwrap();
    ema_phm::report::write_study(r, dir.path()).unwrap();
    for name in [
        "report.md",
        "study.json",
        "single_fault.csv",
        "trends.csv",
        "fault_maps.csv",
        "findings.csv",
        "changes.csv",
        "figures/map_1.svg",
        "figures/identified_region.svg",
    ] {
        assert!(dir.path().join(name).is_file(), "{name} missing");
    }
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("| F15 |") && md.contains("findings agree") && md.contains("hold by construction"));
    assert!(md.contains("## Findings changed against the previous study") && md.contains("## Noise"));
}

/// The paper's two-fault identification and the three-fault one of `identify --json`, from an
/// FMU run and from recorded CSV signals (which hold only the paper's signals: the two-fault
/// result alone). The three-fault result of the Fig. 18 case is the study's, to the bit: same
/// maps, same noise seed.
#[test]
fn identify_json_from_fmu_run_and_from_csv() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    let maps = maps.to_str().unwrap();
    cli(&["maps", "--out", maps]).unwrap();
    let cache = three_fault_cache();
    let case = ["--friction-factor", "4", "--coil-short", "0.04", "--eccentricity", "0.05"];
    let mut args = vec!["identify", "--json", "--maps", maps, "--three-fault-maps", &cache];
    args.extend(case);
    let v: serde_json::Value = serde_json::from_str(&cli(&args).unwrap()).expect("one JSON object on stdout");
    let within = |o: &serde_json::Value, truth: f64, key: &str| {
        let (lo, hi, est) = (o["low"].as_f64().unwrap(), o["high"].as_f64().unwrap(), o["estimate"].as_f64().unwrap());
        assert!(lo <= est && est <= hi, "{key}: {o}");
        assert!(lo <= truth && truth <= hi, "{key}: {o} does not contain {truth}");
    };
    within(&v["paper_two_fault"]["friction_factor"], 4.0, "paper friction");
    within(&v["paper_two_fault"]["coil_short"], 0.04, "paper coil short");
    for (key, truth) in [("friction_factor", 4.0), ("coil_short", 0.04), ("eccentricity", 0.05)] {
        within(&v[key], truth, key);
    }
    assert_eq!((v["method"].as_str(), v["coil_phase"].as_str()), (Some("three-fault"), Some("a")), "{v}");
    let study_case = &study().three_fault.as_ref().unwrap().fig18;
    assert_eq!(v["coil_short"]["estimate"].as_f64(), Some(study_case.coil_short.estimate));
    assert_eq!(v["consistency"].as_f64(), Some(study_case.best.consistency));
    // a cached second call reads the maps and gives the same result
    let w: serde_json::Value = serde_json::from_str(&cli(&args).unwrap()).unwrap();
    assert_eq!(w["three_fault"]["maps"], "read from the cache file");
    assert_eq!(w["eccentricity"], v["eccentricity"]);

    // the same case recorded as CSV gives the same two-fault identification
    let p = pair();
    let nominal = levels::nominal_faults(&p).unwrap();
    let faults = levels::fault_set(
        &nominal,
        &[(FaultKind::Friction, 4.0), (FaultKind::CoilShort, 0.04), (FaultKind::Eccentricity, 0.05)],
    );
    let mut ema = FmuInstance::new(p.ema.clone()).unwrap();
    let mut paths = Vec::new();
    for c in [StdCommand::Sine, StdCommand::OlStep, StdCommand::Ramp] {
        let tr = ema.simulate(&c.scenario(), &faults, &p.ema_outputs()).unwrap();
        let path = dir.path().join(format!("{}.csv", c.name()));
        tr.write_csv(&path).unwrap();
        paths.push(path.to_str().unwrap().to_string());
    }
    let out = cli(&[
        "identify",
        "--json",
        "--maps",
        maps,
        "--measured-sine",
        &paths[0],
        "--measured-ol-step",
        &paths[1],
        "--measured-ramp",
        &paths[2],
    ])
    .unwrap();
    let w: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(w["method"], "paper two-fault");
    assert!(w["eccentricity"].is_null() && w["three_fault_unavailable"].is_string(), "{w}");
    for key in ["friction_factor", "coil_short"] {
        for f in ["low", "high", "estimate"] {
            let (a, b) = (v["paper_two_fault"][key][f].as_f64().unwrap(), w[key][f].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-3 * a.abs().max(1e-2), "{key}.{f}: FMU run {a}, CSV {b}");
        }
    }
}

#[test]
fn standard_writes_csv_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let table = cli(&["standard", "--out", dir.path().to_str().unwrap()]).unwrap();
    for c in ["sine", "ramp", "ol_step", "cl_step"] {
        assert!(table.contains(c), "{table}");
        assert!(dir.path().join(format!("ema_{c}.csv")).is_file());
        assert!(dir.path().join(format!("monitor_{c}.csv")).is_file());
        assert!(dir.path().join(format!("{c}_user_position.svg")).is_file());
    }
}

/// The three-fault identification of the study (issue 10, beyond the paper), with the stated
/// sensor noise, on 20 random off-grid cases, against the targets: coverage 95 %,
/// point-estimate error 5 % of the range for friction and coil short, 10 % for eccentricity,
/// the phase of every short above 0.02. Every missed target is listed in one failure. Measured
/// (validation seed 2026): coverage 100 %, errors 0.5 %, 1.6 % and 1.5 %, phase 11 of 11; seed
/// 7: 100 %, 0.6 %, 1.2 %, 1.1 %, 15 of 15. Without the current-sensor noise the ramp's features
/// jump with the short (mode locking) and the coil short misses by 6.8 % and the phase in 1 of 11.
#[test]
fn three_fault_identification_holds_its_figures() {
    let t = study().three_fault.as_ref().expect("the default study runs the three-fault phase");
    let v = &t.validation;
    assert_eq!(v.cases.len(), 20);
    assert!(v.noise.position > 0.0 && v.noise.speed > 0.0 && v.noise.current > 0.0, "validated with noise");
    assert!(v.phase_cases >= 5, "{} cases with a short above 0.02", v.phase_cases);
    let mut missed = Vec::new();
    let mut target = |ok: bool, what: String| {
        if !ok {
            missed.push(what);
        }
    };
    target(v.coverage >= 0.95, format!("truth inside the intervals in {:.0} % of cases", 100.0 * v.coverage));
    target(v.max_error_friction <= 0.05, format!("friction error {:.3} of the range", v.max_error_friction));
    target(v.max_error_coil <= 0.05, format!("coil error {:.3} of the range", v.max_error_coil));
    target(
        v.max_error_eccentricity <= 0.10,
        format!("eccentricity error {:.3} of the range", v.max_error_eccentricity),
    );
    target(v.phase_right == v.phase_cases, format!("phase right in {} of {}", v.phase_right, v.phase_cases));
    // the Fig. 18 case, where the paper's two-fault maps leave the coil short at [0, 0.042]
    let f = &t.fig18;
    target(f.coil_phase == "a", format!("Fig. 18 case read in phase {}", f.coil_phase));
    target(
        f.friction.contains(4.0) && f.coil_short.contains(0.04) && f.eccentricity.contains(0.05),
        format!("Fig. 18 case outside its intervals: {f:?}"),
    );
    target(
        // the validation's coil-short target, 5 % of the range, on this case (measured 0.0398)
        (f.coil_short.estimate - 0.04).abs() <= 0.005,
        format!("Fig. 18 coil short {:.4} (truth 0.04)", f.coil_short.estimate),
    );
    target(f.best.consistent, format!("Fig. 18 case flagged inconsistent: {:?}", f.best.consistency));
    assert!(missed.is_empty(), "targets missed: {}", missed.join("; "));
}
