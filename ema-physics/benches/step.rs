//! Cost of one internal step, and a digest of the whole trajectory, for each standard command
//! and each model (issue 12: the inner loop at least 1.3x faster, bit for bit the same).
//!
//! Only the crate's public API is used (and only the part that existed before the speed work),
//! so `scripts/bench-physics.sh` compiles this same file against the baseline tree: old and new
//! are measured by the same code.
//!
//! Per row (command x model), one line `row <command> <model> <ns/step> <digest> <steps> <runs>`:
//! - ns per internal step: the model alone, inputs refreshed every 1 ms (what the inner loop
//!   costs; the per-call cost is spread over 500 EMA or 100 monitor steps), the best of
//!   `runs` runs (`--reps`, 3x that for the 5x cheaper monitor) so a busy shared machine
//!   disturbs it less; `steps` is the internal steps of one run;
//! - digest: a 64-bit hash of the bits of time, every `Outputs` field and the currents
//!   (EMA phase currents, monitor current) at every sample of the standard run at its
//!   sampling interval (10 us, the study's), plus the same for a run whose communication
//!   points fall between grid points (7.3 us: the shortened-step preview path) and for the
//!   timed run (1 ms: the many-steps-per-call loop).
//!
//! Models: `ema` (nominal), `ema_faults` (every fault active, noisy sensors: the eccentricity,
//! coil-short and noise paths) and `monitor`.
//!
//! `cargo bench -p ema-physics --bench step -- [--reps N] [--only COMMAND:MODEL] [--time-only]`.
//! `--time-only` skips the digests (for instruction counting under callgrind, where the
//! script subtracts a 1-rep run from a 2-rep run to get one run's instructions).

use ema_physics::sim::Model;
use ema_physics::{Ema, Fault, Inputs, Monitor, Outputs, Params, StandardCommand};
use std::time::Instant;

/// 64-bit digest of a sequence of words: FNV-1a-style multiply per word, then a final avalanche.
struct Digest(u64);

impl Digest {
    fn new() -> Digest {
        Digest(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        self.0 = (self.0 ^ w).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(29);
    }
    fn f(&mut self, x: f64) {
        self.word(x.to_bits());
    }
    fn outputs(&mut self, o: &Outputs) {
        for v in
            [o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, o.motor_torque, o.current_reference]
        {
            self.f(v);
        }
    }
    fn finish(&self) -> u64 {
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// What the benchmark needs of a model beyond `sim::Model`: its internal step and the
/// currents that `Outputs` does not carry.
trait Bench: Model {
    fn h(&self) -> f64;
    fn currents(&self, d: &mut Digest);
}

impl Bench for Ema {
    fn h(&self) -> f64 {
        self.step_size()
    }
    fn currents(&self, d: &mut Digest) {
        for i in self.phase_currents() {
            d.f(i);
        }
    }
}

impl Bench for Monitor {
    fn h(&self) -> f64 {
        self.step_size()
    }
    fn currents(&self, d: &mut Digest) {
        d.f(self.current());
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Ema,
    EmaFaults,
    Monitor,
}

impl Kind {
    const ALL: [Kind; 3] = [Kind::Ema, Kind::EmaFaults, Kind::Monitor];
    fn name(self) -> &'static str {
        match self {
            Kind::Ema => "ema",
            Kind::EmaFaults => "ema_faults",
            Kind::Monitor => "monitor",
        }
    }
}

fn faulted_params() -> Params {
    let mut p = Params::reference();
    p.position_noise = 2e-6;
    p.speed_noise = 0.05;
    p
}

fn make_faulted() -> Ema {
    let mut m = Ema::new(faulted_params()).unwrap();
    for (f, v) in [
        (Fault::FrictionFactor, 3.0),
        (Fault::Backlash, 2e-4),
        (Fault::CoilShortA, 0.15),
        (Fault::CoilShortB, 0.05),
        (Fault::Eccentricity, 0.2),
    ] {
        m.set_fault(f, v).unwrap();
    }
    m
}

/// Digest of the run at communication interval `dt` (inputs sampled at each interval's start,
/// as `sim::run` does).
fn digest_run<M: Bench>(mut m: M, c: StandardCommand, dt: f64, d: &mut Digest) {
    m.set_closed_loop(c.closed_loop());
    let cmd = c.command();
    let n = (c.duration() / dt).round() as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        m.set_inputs(Inputs { command_position: cmd.value(t), load_torque: 0.0 }).unwrap();
        m.advance_to((k + 1) as f64 * dt);
        d.f(m.time());
        d.outputs(&m.outputs());
        m.currents(d);
    }
}

/// Best wall time of `reps` runs of the model alone at a 1 ms communication step, and the
/// number of internal steps of one run.
fn time_run<M: Bench>(make: &dyn Fn() -> M, c: StandardCommand, reps: usize) -> (f64, u64) {
    let dt = 1e-3;
    let cmd = c.command();
    let n = (c.duration() / dt).round() as usize;
    let mut best = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..reps {
        let mut m = make();
        m.set_closed_loop(c.closed_loop());
        steps = (n as f64 * dt / m.h()).round() as u64;
        let t = Instant::now();
        for k in 0..n {
            m.set_inputs(Inputs { command_position: cmd.value(k as f64 * dt), load_torque: 0.0 }).unwrap();
            m.advance_to((k + 1) as f64 * dt);
        }
        std::hint::black_box(m.outputs());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, steps)
}

fn row<M: Bench>(make: &dyn Fn() -> M, c: StandardCommand, kind: Kind, reps: usize, digests: bool) {
    let digest = if digests {
        let mut d = Digest::new();
        digest_run(make(), c, c.sample_interval(), &mut d);
        digest_run(make(), c, 7.3e-6, &mut d);
        digest_run(make(), c, 1e-3, &mut d);
        format!("{:016x}", d.finish())
    } else {
        "-".to_string()
    };
    let (best, steps) = time_run(make, c, reps);
    println!("row {} {} {:.3} {} {} {}", c.name(), kind.name(), best * 1e9 / steps as f64, digest, steps, reps);
}

fn main() {
    let mut reps = 15;
    let mut only: Option<String> = None;
    let mut digests = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--reps" => reps = args.next().and_then(|v| v.parse().ok()).expect("--reps N"),
            "--only" => only = Some(args.next().expect("--only COMMAND:MODEL")),
            "--time-only" => digests = false,
            // cargo bench passes --bench to every bench binary.
            "--bench" => {}
            other => panic!("unknown argument {other}"),
        }
    }
    let p = Params::reference();
    println!("# ema-physics internal step cost: ns per step, best of {reps} runs at a 1 ms communication step");
    println!("# Ema step {} s, Monitor step {} s", p.step, p.monitor_step);
    for c in StandardCommand::ALL {
        for kind in Kind::ALL {
            if let Some(o) = &only {
                if *o != format!("{}:{}", c.name(), kind.name()) {
                    continue;
                }
            }
            match kind {
                Kind::Ema => row(&|| Ema::new(Params::reference()).unwrap(), c, kind, reps, digests),
                Kind::EmaFaults => row(&make_faulted, c, kind, reps, digests),
                // The monitor's step is 5x cheaper: more runs for the same confidence.
                Kind::Monitor => row(&|| Monitor::new(Params::reference()).unwrap(), c, kind, 3 * reps, digests),
            }
        }
    }
}
