use ema_physics::*;
use std::time::Instant;
fn main() {
    let mut p = Params::reference();
    if let Ok(v) = std::env::var("H") { p.step = v.parse().unwrap(); }
    if let Ok(v) = std::env::var("HM") { p.monitor_step = v.parse().unwrap(); }
    let dt: f64 = std::env::var("DT").map(|v| v.parse().unwrap()).unwrap_or(1e-4);
    for c in StandardCommand::ALL {
        let cmd = c.command();
        let n = (c.duration() / dt).round() as usize;
        let mut te = f64::INFINITY; let mut tm = f64::INFINITY;
        for _ in 0..5 {
            let mut e = Ema::new(p.clone()).unwrap(); e.set_closed_loop(c.closed_loop());
            let t = Instant::now();
            for k in 0..n { e.set_inputs(Inputs{command_position: cmd.value(k as f64*dt), load_torque:0.0}).unwrap(); e.advance_to((k+1) as f64*dt); }
            te = te.min(t.elapsed().as_secs_f64());
            std::hint::black_box(e.outputs());
            let mut m = Monitor::new(p.clone()).unwrap(); m.set_closed_loop(c.closed_loop());
            let t = Instant::now();
            for k in 0..n { m.set_inputs(Inputs{command_position: cmd.value(k as f64*dt), load_torque:0.0}).unwrap(); m.advance_to((k+1) as f64*dt); }
            tm = tm.min(t.elapsed().as_secs_f64());
            std::hint::black_box(m.outputs());
        }
        println!("{:<9}: ema {:6.1}x ({:5.1} ns/step), mon {:7.1}x ({:5.1} ns/step)", c.name(), c.duration()/te, te/c.duration()*1e9*p.step, c.duration()/tm, tm/c.duration()*p.monitor_step*1e9);
    }
}
