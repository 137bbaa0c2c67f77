use ema_physics::sim::*;
use ema_physics::*;
fn main() {
    let p = Params::reference();
    for c in StandardCommand::ALL {
        let mut e = Ema::new(p.clone()).unwrap();
        let t0 = std::time::Instant::now();
        let tr = run_standard(&mut e, c);
        let el = t0.elapsed().as_secs_f64();
        let mut m = Monitor::new(p.clone()).unwrap();
        let tm = run_standard(&mut m, c);
        println!("== {} wall {:.3}s ({:.1}x RT)", c.name(), el, c.duration()/el);
        let n = tr.t.len();
        for k in (0..n).step_by(n / 10).chain([n - 1]) {
            let o = tr.y[k]; let q = tm.y[k];
            println!("t={:.4} cmd={:.5} | uP={:.6} uV={:.4} mV={:.2} T={:.3} I={:.2} | mon uP={:.6} mV={:.2} T={:.3} I={:.2}",
              tr.t[k], c.command().value(tr.t[k]), o.user_position, o.user_velocity, o.motor_velocity, o.motor_torque, o.current_reference,
              q.user_position, q.motor_velocity, q.motor_torque, q.current_reference);
        }
        for s in 0..6 { print!("{}:{:.3} ", SIGNALS[s], rms_relative_error(&tr.signal(s), &tm.signal(s))); }
        println!();
        if c == StandardCommand::Ramp {
            let w = tr.signal(3);
            let k0 = (0.08 / 1e-5) as usize;
            let win = &w[k0..];
            let mean = win.iter().sum::<f64>() / win.len() as f64;
            let (f, a) = peak_frequency(win, 1e-5, 1500.0, 2600.0, 1.0);
            println!("ramp mean w {:.2} -> 24 f_w = {:.1} Hz; FFT peak {:.1} Hz amp {:.3}", mean, 24.0*mean/(2.0*std::f64::consts::PI), f, a);
        }
    }
}
