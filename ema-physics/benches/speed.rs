//! Speed benchmark: simulated seconds per wall second for the detailed model (`Ema`) and the
//! monitor on each standard command, at their default internal steps, on one thread.
//!
//! Three figures per model:
//! - "1ms": the model alone, inputs refreshed every 1 ms (what the inner loop costs);
//! - "10us": the model alone, inputs refreshed every 10 us (adds the per-call cost of
//!   `set_inputs` / `advance_to`);
//! - "trace": driven as the study does by `sim::run`, inputs set and all outputs recorded
//!   every 10 us (adds the master's own work: command evaluation, recording).
//!
//! Each figure is the best of several repetitions, so a busy shared machine disturbs it less.
//! Run with `cargo bench -p ema-physics`.

use ema_physics::sim::{run, Model};
use ema_physics::{Ema, Inputs, Monitor, Params, StandardCommand};
use std::time::Instant;

fn model_only<M: Model>(mut make: impl FnMut() -> M, c: StandardCommand, dt: f64, reps: usize) -> f64 {
    let cmd = c.command();
    let n = (c.duration() / dt).round() as usize;
    best_of(reps, || {
        let mut m = make();
        m.set_closed_loop(c.closed_loop());
        let t = Instant::now();
        for k in 0..n {
            m.set_inputs(Inputs { command_position: cmd.value(k as f64 * dt), load_torque: 0.0 }).unwrap();
            m.advance_to((k + 1) as f64 * dt);
        }
        std::hint::black_box(m.outputs());
        t.elapsed().as_secs_f64()
    })
}

fn with_master<M: Model>(mut make: impl FnMut() -> M, c: StandardCommand, reps: usize) -> f64 {
    best_of(reps, || {
        let mut m = make();
        m.set_closed_loop(c.closed_loop());
        let t = Instant::now();
        let tr = run(&mut m, &c.command(), 0.0, c.duration(), c.sample_interval());
        std::hint::black_box(&tr);
        t.elapsed().as_secs_f64()
    })
}

fn best_of(n: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..n).map(|_| f()).fold(f64::INFINITY, f64::min)
}

fn main() {
    let p = Params::reference();
    println!("ema-physics speed, simulated seconds per wall second (x real time), one thread");
    println!("Ema step {} s, Monitor step {} s; best of 5 (Ema) / 9 (Monitor) runs", p.step, p.monitor_step);
    println!(
        "{:<10} {:>8} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9}",
        "command", "sim [s]", "Ema 1ms", "Ema 10us", "Ema trace", "Mon 1ms", "Mon 10us", "Mon trace"
    );
    let mk_e = || Ema::new(p.clone()).unwrap();
    let mk_m = || Monitor::new(p.clone()).unwrap();
    for c in StandardCommand::ALL {
        let d = c.duration();
        let e1 = model_only(mk_e, c, 1e-3, 5);
        let e2 = model_only(mk_e, c, 1e-5, 5);
        let e3 = with_master(mk_e, c, 5);
        let m1 = model_only(mk_m, c, 1e-3, 9);
        let m2 = model_only(mk_m, c, 1e-5, 9);
        let m3 = with_master(mk_m, c, 9);
        println!(
            "{:<10} {:>8.3} | {:>9.1} {:>9.1} {:>9.1} | {:>9.1} {:>9.1} {:>9.1}",
            c.name(),
            d,
            d / e1,
            d / e2,
            d / e3,
            d / m1,
            d / m2,
            d / m3
        );
    }
}
