//! The tool takes FMI 3.0 FMUs wherever it takes FMI 2.0 ones (issue 8): dist/fmi3/*.fmu hold
//! the same model and variable tables behind the other FMI version, so every run must give the
//! FMI 2 run's bits exactly, and an FMU error must reach the message with the FMI 3 names.

use std::sync::Arc;

use ema_phm::fmu_runner::FmuInstance;
use ema_phm::model_description::{FmiVersion, FmuSpec};
use ema_phm::scenario::StdCommand;
use ema_phm::sweep::Pair;

mod common;
use common::{bin, dist, fmus};

fn fmi3_fmus() -> (std::path::PathBuf, std::path::PathBuf) {
    let d = dist().join("fmi3");
    let (e, m) = (d.join("ema.fmu"), d.join("ema_monitor.fmu"));
    assert!(e.is_file() && m.is_file(), "the FMI 3 FMUs are missing: expected {} (fmu-pack writes them)", e.display());
    (e, m)
}

fn pairs() -> (Pair, Pair) {
    ema_phm::fmu_log::install();
    let ((e2, m2), (e3, m3)) = (fmus(), fmi3_fmus());
    (Pair::open(&e2, &m2).unwrap(), Pair::open(&e3, &m3).unwrap())
}

#[test]
fn the_fmi3_archives_are_read_as_fmi3() {
    let (p2, p3) = pairs();
    assert_eq!((p2.ema.fmi_version, p2.monitor.fmi_version), (FmiVersion::V2, FmiVersion::V2));
    assert_eq!((p3.ema.fmi_version, p3.monitor.fmi_version), (FmiVersion::V3, FmiVersion::V3));
    assert_eq!(p3.ema.model_identifier, "ema_fmi3");
    // one variable table behind both versions: same names, value references and ranges
    let mut names: Vec<_> = p2.ema.vars.keys().filter(|n| n.as_str() != "time").collect();
    names.sort();
    for n in names {
        let (a, b) = (&p2.ema.vars[n], p3.ema.var(n).unwrap());
        assert_eq!((a.vr, a.min, a.max, a.start, &a.causality), (b.vr, b.min, b.max, b.start, &b.causality), "{n}");
    }
}

/// Every standard command, on both models, with faults on the EMA: the traces are equal bit for
/// bit (the FMUs compute in the same Rust code; only the FMI calls around it differ).
#[test]
fn every_standard_command_gives_the_fmi2_bits() {
    let (p2, p3) = pairs();
    let faults = [("fault.friction_factor".to_string(), 3.0), ("fault.coil_short_b".to_string(), 0.04)];
    for (spec2, spec3, params, outs) in
        [(&p2.ema, &p3.ema, &faults[..], p2.ema_outputs()), (&p2.monitor, &p3.monitor, &[][..], p2.monitor_outputs())]
    {
        let (mut i2, mut i3) = (FmuInstance::new(spec2.clone()).unwrap(), FmuInstance::new(spec3.clone()).unwrap());
        for c in StdCommand::ALL {
            let sc = c.scenario();
            let (t2, t3) = (i2.simulate(&sc, params, &outs).unwrap(), i3.simulate(&sc, params, &outs).unwrap());
            assert_eq!(t3.len(), sc.steps() + 1);
            assert_eq!(t2.time, t3.time, "{} {}", spec2.model_name, c.name());
            for (j, (a, b)) in t2.columns.iter().zip(&t3.columns).enumerate() {
                let differ = a.iter().zip(b).position(|(x, y)| x.to_bits() != y.to_bits());
                assert_eq!(differ, None, "{} {} {}: first differing sample", spec2.model_name, c.name(), outs[j]);
            }
        }
    }
}

#[test]
fn the_cli_gives_the_same_report_on_fmi3_fmus() {
    let ((e2, m2), (e3, m3)) = (fmus(), fmi3_fmus());
    let run = |e: &std::path::Path, m: &std::path::Path| {
        let out = bin()
            .args(["run", "--command", "sine", "--friction-factor", "2.5", "--format", "json", "--ema"])
            .arg(e)
            .arg("--monitor")
            .arg(m)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        out.stdout
    };
    let v2 = run(&e2, &m2);
    assert!(!v2.is_empty());
    assert_eq!(v2, run(&e3, &m3), "FMI 3 pair");
    assert_eq!(v2, run(&e3, &m2), "FMI 3 EMA with the FMI 2 monitor");
}

#[test]
fn fmu_errors_are_reported_with_the_fmi3_names() {
    ema_phm::fmu_log::install();
    let (e3, _) = fmi3_fmus();
    let spec = Arc::new(FmuSpec::open(&e3).unwrap());
    // a step longer than the FMU's limit (10^7 internal steps) is refused by the FMU itself
    let mut sc = StdCommand::ClStep.scenario();
    sc.dt = 30.0;
    sc.duration = 30.0;
    let mut ema = FmuInstance::new(spec.clone()).unwrap();
    let e = ema.simulate(&sc, &[], &["user.position".to_string()]).unwrap_err().to_string();
    assert!(e.contains("fmi3DoStep") && e.contains("the FMU said") && e.contains("internal steps"), "{e}");
    // the instance is usable again after the refusal
    let ok = ema.simulate(&StdCommand::ClStep.scenario(), &[], &["user.position".to_string()]);
    assert!(ok.is_ok(), "{:?}", ok.err());
}
