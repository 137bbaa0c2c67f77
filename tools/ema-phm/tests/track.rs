//! `ema-phm track` against the packaged FMUs (dist/, or EMA_DIST; missing FMUs fail the test):
//! the issue's targets on 20 histories, the files the CLI writes, its refusals of bad input.

use std::path::PathBuf;
use std::sync::OnceLock;

use ema_phm::campaign::map_scenarios;
use ema_phm::multi_fault::{build_maps, MultiFaultConfig, MultiFaultMaps};
use ema_phm::sweep::monitor_traces;
use ema_phm::trace::Trace;
use ema_phm::track::{run_track, TrackConfig, TARGET_COVERAGE, TARGET_MEDIAN_ERROR};

mod common;
use common::{bin, fmus, pair};

/// The monitor runs and the three-fault maps (built once, ~2400 runs), and the maps saved
/// where the CLI tests can read them.
fn setup() -> &'static (Vec<Trace>, MultiFaultMaps, PathBuf, tempfile::TempDir) {
    static S: OnceLock<(Vec<Trace>, MultiFaultMaps, PathBuf, tempfile::TempDir)> = OnceLock::new();
    S.get_or_init(|| {
        let p = pair();
        let monitors = monitor_traces(&p, &map_scenarios()).expect("monitor runs");
        let maps = build_maps(&p, &monitors, &MultiFaultConfig::default()).expect("maps");
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("maps.json");
        std::fs::write(&file, serde_json::to_string(&maps).unwrap()).unwrap();
        (monitors, maps, file, dir)
    })
}

/// The issue's figures: 20 histories (the three laws in turn), every flight to the end of
/// life, at half of life the median RUL error at most 15 % of the true RUL and the truth in
/// the 90 % band in at least 80 % of them. The identification's search runs at resolution 21
/// (multi_fault's default 41 costs five times as much per flight: about 0.18 s against 0.035 s
/// of CPU) to keep the test near a minute on two shared cores.
#[test]
fn twenty_histories_meet_the_issue_targets() {
    let (monitors, maps, _, _) = setup();
    let mut cfg = TrackConfig { histories: 20, seed: 2026, ..TrackConfig::default() };
    cfg.identify.resolution = 21;
    let r = run_track(&pair(), monitors, maps, &cfg).expect("track");
    let all = &r.figures[0];
    eprintln!("{:#?} in {:.1} s", r.figures, r.seconds);
    assert_eq!(all.histories, 20, "every history flown to half of its life");
    assert!(all.median_error <= TARGET_MEDIAN_ERROR, "median RUL error {}", all.median_error);
    assert!(all.coverage >= TARGET_COVERAGE, "coverage {}", all.coverage);
    assert!(r.targets_met);
    for h in &r.histories {
        // the true RUL after the flight at half of life is the other half, +- one flight
        let a = h.at_life.unwrap();
        assert!((a.true_rul - 0.5 * h.end_of_life).abs() <= 1.0, "{a:?} of {}", h.end_of_life);
        // flown to the end of life: the last flight at or past the threshold
        assert!(h.flights.last().unwrap().truth >= cfg.threshold);
    }
}

#[test]
fn the_cli_writes_its_files() {
    let (_, _, maps, _) = setup();
    let (e, m) = fmus();
    let out = tempfile::tempdir().unwrap();
    let run = bin()
        .args(["track", "--law", "random-walk", "--flights", "6", "--resolution", "11", "--format", "json"])
        .arg("--ema")
        .arg(&e)
        .arg("--monitor")
        .arg(&m)
        .arg("--maps")
        .arg(maps)
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON object on stdout");
    assert_eq!(v["runs"], 18, "six flights of three runs");
    for f in ["track.csv", "track.json", "precursor.svg", "rul.svg", "rul_vs_truth.svg"] {
        let p = out.path().join(f);
        assert!(p.metadata().map(|m| m.len() > 100).unwrap_or(false), "{} missing or empty", p.display());
    }
    let csv = std::fs::read_to_string(out.path().join("track.csv")).unwrap();
    let mut lines = csv.lines();
    let head = lines.next().unwrap();
    for col in ["flight", "truth", "estimate", "low", "high", "rul", "rul_low", "rul_high", "true_rul"] {
        assert!(head.split(',').any(|c| c == col), "column {col} missing from {head}");
    }
    // flights 0..5; the random walk's RUL from its third flight on
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 6);
    assert!(rows[1].split(',').nth(7).unwrap().is_empty() && !rows[2].split(',').nth(7).unwrap().is_empty());
}

fn fails(args: &[&str], expect: &[&str]) {
    let (e, m) = fmus();
    let out = bin().arg("track").args(args).arg("--ema").arg(&e).arg("--monitor").arg(&m).output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&out.stderr);
    for s in expect {
        assert!(err.contains(s), "{args:?}: `{s}` not in {err}");
    }
}

#[test]
fn the_cli_refuses_bad_input() {
    fails(&["--threshold", "0.5"], &["threshold 0.5", "above the start level 1"]);
    fails(&["--flights", "0"], &["--flights 0", "at least one flight"]);
    fails(&["--histories", "0"], &["--histories"]);
    let (_, _, maps, _) = setup();
    let maps = maps.to_str().unwrap();
    fails(&["--threshold", "9", "--maps", maps], &["threshold 9", "maps' friction range"]);
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("maps.json");
    std::fs::write(&bad, "{}").unwrap();
    fails(&["--maps", bad.to_str().unwrap()], &["not a maps.json"]);
}
