use ema_physics::sim::*;
use ema_physics::*;
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let (he, hm) = (args[0], args[1]);
    for c in StandardCommand::ALL {
        let mut p = Params::reference();
        p.step = he; p.monitor_step = hm;
        if let Ok(v) = std::env::var("SQ") { p.speed_quantum = v.parse().unwrap(); p.position_quantum = 0.0; }
        if let Ok(v) = std::env::var("BAND") { p.hysteresis = v.parse().unwrap(); }
        if let Ok(v) = std::env::var("FF") { p.motor_friction_dynamic *= v.parse::<f64>().unwrap(); p.motor_friction_static *= v.parse::<f64>().unwrap(); p.user_friction_dynamic *= v.parse::<f64>().unwrap(); p.user_friction_static *= v.parse::<f64>().unwrap();}
        let mut pf = p.clone(); pf.step = he / 10.0; pf.monitor_step = hm / 10.0;
        let mk = |p: &Params| { let mut e = Ema::new(p.clone()).unwrap(); if let Ok(v) = std::env::var("BL") { e.set_fault(Fault::Backlash, v.parse().unwrap()).unwrap(); } e };
        let a = run_standard(&mut mk(&p), c);
        let b = run_standard(&mut mk(&pf), c);
        let am = run_standard(&mut Monitor::new(p.clone()).unwrap(), c);
        let bm = run_standard(&mut Monitor::new(pf.clone()).unwrap(), c);
        print!("{:<9} EMA:", c.name());
        for s in 0..6 { print!(" {:.4}", rms_relative_error(&a.signal(s), &b.signal(s))); }
        print!(" | MON:");
        for s in 0..6 { print!(" {:.4}", rms_relative_error(&am.signal(s), &bm.signal(s))); }
        println!();
        let ma = |x: Vec<f64>, w: usize| -> Vec<f64> { (0..x.len()).map(|k| { let a = k.saturating_sub(w-1); x[a..=k].iter().sum::<f64>() / (k - a + 1) as f64 }).collect() };
        for w in [10usize, 50, 100] {
            print!("   MA{:<4}  EMA:", w);
            for s in 0..6 { print!(" {:.4}", rms_relative_error(&ma(a.signal(s), w), &ma(b.signal(s), w))); }
            println!();
        }
    }
}
