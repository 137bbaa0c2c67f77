use ema_physics::sim::*;
use ema_physics::*;
fn main() {
    let h: f64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let mut p = Params::reference(); p.step = h;
    let c = StandardCommand::SlowRamp;
    let tr = run_standard(&mut Ema::new(p).unwrap(), c);
    let u = tr.signal(1); let x = tr.signal(0); let wm = tr.signal(3);
    let mut moving = false; let mut t0 = 0.0;
    for k in 0..u.len() {
        let m = u[k] != 0.0;
        if m && !moving { t0 = tr.t[k]; }
        if !m && moving { println!("slip {:.5}..{:.5} ({:.1} us) x={:.3e} max wm {:.3}", t0, tr.t[k], (tr.t[k]-t0)*1e6, x[k], wm.iter().skip(((t0-1e-5)/1e-5) as usize).take(((tr.t[k]-t0)/1e-5) as usize + 2).fold(0.0f64, |a, &b| a.max(b.abs()))); }
        moving = m;
    }
}
