//! Speed benchmark: simulated seconds per wall second for the detailed model and the monitor
//! on each standard command, at their default internal steps, on one thread.
//! Run with `cargo bench -p ema-physics`.

use ema_physics::sim::run_standard;
use ema_physics::{Ema, Monitor, Params, StandardCommand};
use std::time::Instant;

fn main() {
    let p = Params::reference();
    println!("ema-physics speed: simulated seconds per wall second (h_ema = {} s, h_monitor = {} s)", p.step, p.monitor_step);
    println!("{:<10} {:>12} {:>14} {:>14}", "command", "sim time [s]", "Ema [x RT]", "Monitor [x RT]");
    for c in StandardCommand::ALL {
        let ema = best_of(3, || {
            let mut m = Ema::new(p.clone()).unwrap();
            let t = Instant::now();
            let tr = run_standard(&mut m, c);
            std::hint::black_box(&tr);
            t.elapsed().as_secs_f64()
        });
        let mon = best_of(5, || {
            let mut m = Monitor::new(p.clone()).unwrap();
            let t = Instant::now();
            let tr = run_standard(&mut m, c);
            std::hint::black_box(&tr);
            t.elapsed().as_secs_f64()
        });
        let d = c.duration();
        println!("{:<10} {:>12.3} {:>14.1} {:>14.1}", c.name(), d, d / ema, d / mon);
    }
}

fn best_of(n: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..n).map(|_| f()).fold(f64::INFINITY, f64::min)
}
