//! Prints the accuracy table of the README: RMS error relative to the RMS signal of each
//! output at the default internal step against a 10 times finer step, for the detailed model
//! and the monitor on each standard command.
//! `cargo run -p ema-physics --release --example accuracy`

use ema_physics::sim::{rms_relative_error, run_standard, SIGNALS};
use ema_physics::*;

fn main() {
    let p = Params::reference();
    let mut pf = p.clone();
    pf.step /= 10.0;
    pf.monitor_step /= 10.0;
    println!("RMS relative error, default step vs 10 x finer (EMA h = {} s, monitor h = {} s)", p.step, p.monitor_step);
    println!("{:<10} {:<8} {}", "command", "model", SIGNALS.map(|s| format!("{s:>18}")).join(""));
    for c in StandardCommand::ALL {
        let a = run_standard(&mut Ema::new(p.clone()).unwrap(), c);
        let b = run_standard(&mut Ema::new(pf.clone()).unwrap(), c);
        let row: Vec<String> =
            (0..6).map(|s| format!("{:>17.3}%", 100.0 * rms_relative_error(&a.signal(s), &b.signal(s)))).collect();
        println!("{:<10} {:<8} {}", c.name(), "ema", row.join(""));
        let a = run_standard(&mut Monitor::new(p.clone()).unwrap(), c);
        let b = run_standard(&mut Monitor::new(pf.clone()).unwrap(), c);
        let row: Vec<String> =
            (0..6).map(|s| format!("{:>17.3}%", 100.0 * rms_relative_error(&a.signal(s), &b.signal(s)))).collect();
        println!("{:<10} {:<8} {}", "", "monitor", row.join(""));
    }
}
