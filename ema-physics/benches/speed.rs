//! Speed benchmark: simulated seconds per wall second for the detailed model (`Ema`) and the
//! monitor on each standard command, at their default internal steps, on one thread.
//!
//! Two figures per model:
//! - "model": the model alone, inputs refreshed every 1 ms (what the inner loop costs);
//! - "10us master": driven as the study does, inputs set and outputs recorded every 10 us
//!   (adds the per-call cost of `set_inputs` / `advance_to` / `outputs`).
//!
//! Each figure is the best of several repetitions, so a busy shared machine disturbs it less.
//! Run with `cargo bench -p ema-physics`.

use ema_physics::sim::{run, Model};
use ema_physics::{Ema, Inputs, Monitor, Params, StandardCommand};
use std::time::Instant;

fn model_only<M: Model>(mut make: impl FnMut() -> M, c: StandardCommand, reps: usize) -> f64 {
    let cmd = c.command();
    let dt = 1e-3;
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
    println!("{:<10} {:>8} | {:>10} {:>12} | {:>10} {:>12}", "command", "sim [s]", "Ema model", "Ema 10us", "Mon model", "Mon 10us");
    let mk_e = || Ema::new(p.clone()).unwrap();
    let mk_m = || Monitor::new(p.clone()).unwrap();
    for c in StandardCommand::ALL {
        let d = c.duration();
        let e1 = model_only(mk_e, c, 5);
        let e2 = with_master(mk_e, c, 5);
        let m1 = model_only(mk_m, c, 9);
        let m2 = with_master(mk_m, c, 9);
        println!("{:<10} {:>8.3} | {:>10.1} {:>12.1} | {:>10.1} {:>12.1}", c.name(), d, d / e1, d / e2, d / m1, d / m2);
    }
}
