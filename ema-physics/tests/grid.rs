//! The grid discipline of `advance_to`: sensors, noise, controller and relays act on the
//! internal grid only, so the state at a grid point does not depend on how the calls cut
//! the run; inputs and faults set between grid points take effect from the next one; a call
//! ending between grid points shows a preview of the step in progress, computed on a copy,
//! that saves, restores and is checked like the rest of the model.

use ema_physics::sim::Model;
use ema_physics::*;

/// What a comparison reads of a model: positions, velocities and currents (the state
/// outputs; the interval means are compared separately, they depend on the interval).
trait Probe: Model + Clone {
    fn make(p: Params) -> Self;
    fn step(&self) -> f64;
    fn probe(&self) -> Vec<f64>;
}

/// `make` and `step` of `Probe` for a model with `new` and `step_size`.
macro_rules! probe_basics {
    ($t:ty) => {
        fn make(p: Params) -> $t {
            <$t>::new(p).unwrap()
        }
        fn step(&self) -> f64 {
            self.step_size()
        }
    };
}

impl Probe for Ema {
    probe_basics!(Ema);
    fn probe(&self) -> Vec<f64> {
        let o = self.outputs();
        let mut v = vec![o.user_position, o.user_velocity, o.motor_position, o.motor_velocity];
        v.extend(self.phase_currents());
        v
    }
}

impl Probe for Monitor {
    probe_basics!(Monitor);
    fn probe(&self) -> Vec<f64> {
        let o = self.outputs();
        vec![o.user_position, o.user_velocity, o.motor_position, o.motor_velocity, self.current()]
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Noise on both sensors, so the generator's draws are part of what must not change.
fn noisy() -> Params {
    let mut p = Params::reference();
    p.position_noise = 1e-6;
    p.speed_noise = 0.05;
    p
}

/// Drives `m` through calls ending at `ends` (increasing), the command `cmd` sampled at
/// each call's start as a master does; returns the probe and the interval means after
/// each call.
fn drive<M: Probe>(m: &mut M, ends: &[f64], cmd: &dyn Fn(f64) -> f64) -> Vec<(Vec<f64>, [f64; 2])> {
    let mut t = m.time();
    ends.iter()
        .map(|&te| {
            m.set_inputs(Inputs { command_position: cmd(t), load_torque: 30.0 }).unwrap();
            m.advance_to(te);
            t = te;
            let o = m.outputs();
            (m.probe(), [o.motor_torque, o.current_reference])
        })
        .collect()
}

/// Ends of `n` ms, each ms cut into `per` equal calls; the last call of each ms ends at
/// exactly (ms + 1) 1e-3, the time the 1 ms run computes.
fn cut(n: usize, per: usize) -> Vec<f64> {
    (0..n)
        .flat_map(|ms| {
            (1..=per).map(move |j| {
                if j == per {
                    (ms + 1) as f64 * 1e-3
                } else {
                    ms as f64 * 1e-3 + j as f64 * (1e-3 / per as f64)
                }
            })
        })
        .collect()
}

/// Ends of `n` ms, each ms cut at 40 pseudo-random points (some closer than a grid step,
/// some many steps apart).
fn ragged(n: usize) -> Vec<f64> {
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut out = Vec::new();
    for ms in 0..n {
        let mut pts: Vec<f64> = (0..40)
            .map(|_| {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (x >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect();
        pts.sort_by(f64::total_cmp);
        out.extend(pts.into_iter().map(|f| ms as f64 * 1e-3 + f * 1e-3));
        out.push((ms + 1) as f64 * 1e-3);
    }
    out
}

const STEP_CMD: f64 = 0.05;

fn check_cut_is_bit_identical<M: Probe>(p: Params, what: &str) {
    let ms = 40;
    let cmd = |_t: f64| STEP_CMD;
    let coarse = drive(&mut M::make(p.clone()), &cut(ms, 1), &cmd);
    let peak = coarse.iter().map(|(v, _)| v[4].abs()).fold(0.0, f64::max);
    assert!(peak > 1.0, "{what}: {peak} A peak current, the step must drive the motor");
    for (name, ends) in [("1e-7 s", cut(ms, 10_000)), ("ragged", ragged(ms))] {
        let fine = drive(&mut M::make(p.clone()), &ends, &cmd);
        let at_ms: Vec<_> = ends
            .iter()
            .zip(&fine)
            .filter(|(t, _)| (**t * 1e3 - (**t * 1e3).round()).abs() < 1e-9)
            .map(|(_, y)| y)
            .collect();
        assert_eq!(at_ms.len(), ms);
        for (k, (a, b)) in coarse.iter().zip(at_ms).enumerate() {
            assert_eq!(bits(&a.0), bits(&b.0), "{what}, {name} calls: state outputs differ at {} ms", k + 1);
        }
    }
}

#[test]
fn a_constant_command_cut_anywhere_gives_the_same_bits_at_every_ms() {
    check_cut_is_bit_identical::<Ema>(Params::reference(), "Ema");
    check_cut_is_bit_identical::<Ema>(noisy(), "Ema with sensor noise");
    check_cut_is_bit_identical::<Monitor>(Params::reference(), "Monitor");
}

/// The interval means of the cut run integrate to those of the 1 ms run: the calls that cut
/// one internal step share its integral.
fn check_means_integrate<M: Probe>(what: &str, tol: f64) {
    let cmd = |_t: f64| STEP_CMD;
    let coarse = drive(&mut M::make(Params::reference()), &cut(20, 1), &cmd);
    let ends = ragged(20);
    let fine = drive(&mut M::make(Params::reference()), &ends, &cmd);
    let (mut acc, mut t0, mut k) = ([0.0; 2], 0.0, 0);
    let mut worst: f64 = 0.0;
    for (&te, (_, m)) in ends.iter().zip(&fine) {
        acc[0] += m[0] * (te - t0);
        acc[1] += m[1] * (te - t0);
        t0 = te;
        if (te * 1e3 - (te * 1e3).round()).abs() < 1e-9 {
            for (s, a) in acc.iter().enumerate() {
                let scale = coarse.iter().map(|c| c.1[s].abs()).fold(0.0, f64::max);
                worst = worst.max((a / 1e-3 - coarse[k].1[s]).abs() / scale);
            }
            (acc, k) = ([0.0; 2], k + 1);
        }
    }
    println!("{what}: ragged-call means over each ms vs the 1 ms means: {worst:.2e} of the peak");
    assert!(worst < tol, "{what}: {worst:e}");
}

#[test]
fn interval_means_of_cut_calls_integrate_to_the_whole_steps_means() {
    // Measured 8.6e-15 (Ema) and 2.7e-15 (Monitor) of the peak: rounding of the sums.
    check_means_integrate::<Ema>("Ema", 1e-13);
    check_means_integrate::<Monitor>("Monitor", 1e-13);
}

#[test]
fn a_sampled_sine_differs_from_the_1_ms_run_only_by_its_sampling() {
    let sine = StandardCommand::Sine.command();
    let cmd = |t: f64| sine.value(t);
    let h = Params::reference().step;
    let ms = 60;
    // 1e-7 s calls: every 20th call starts on a grid point, and the command sampled there
    // is what the step from that grid point holds, so the run is the 2 us run with the
    // command sampled at each grid point, to the bit (times computed the same way).
    let fine_ends: Vec<f64> = (1..=ms * 10_000).map(|j| j as f64 * 1e-7).collect();
    let fine = drive(&mut Ema::make(Params::reference()), &fine_ends, &cmd);
    let grid_ends: Vec<f64> = (1..=ms * 500).map(|j| (j * 20) as f64 * 1e-7).collect();
    let grid = drive(&mut Ema::make(Params::reference()), &grid_ends, &cmd);
    for (k, g) in grid.iter().enumerate() {
        assert_eq!(bits(&fine[20 * k + 19].0), bits(&g.0), "at grid point {}", k + 1);
    }
    assert!((grid_ends[0] - h).abs() < 1e-18);
    // Against the 1 ms run (command held 1 ms): the difference is the input's sampling.
    let coarse = drive(&mut Ema::make(Params::reference()), &cut(ms, 1), &cmd);
    let (mut dpos, mut dcur, mut peak, mut amp) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (k, c) in coarse.iter().enumerate() {
        let f = &fine[10_000 * (k + 1) - 1].0;
        dpos = dpos.max((f[0] - c.0[0]).abs());
        dcur = dcur.max((f[4] - c.0[4]).abs());
        peak = peak.max(c.0[4].abs());
        amp = amp.max(c.0[0].abs());
    }
    println!(
        "sine, 1e-7 s calls vs 1 ms calls over {ms} ms: surface position \
        {dpos:.3e} rad (of {amp:.3e}), phase current {dcur:.3e} A (of \
        {peak:.3e})"
    );
    // Measured 6.2e-5 rad (of 8.2e-4) and 3.4 A (of 4.2 A): the 1 ms hold lags the command by
    // up to 1 ms, in which the 20 Hz sine of 1e-3 rad moves by up to 2 pi 20 1e-3 1e-3 =
    // 1.26e-4 rad; the loop's response to that sampling difference is the bound.
    assert!(dpos < 1.26e-4, "{dpos:e}");
    assert!(dpos > 1e-6, "the 1 ms hold must make a difference, else the test shows nothing");
}

/// From a model on a grid point, the preview at r past it against the grid state and the
/// next grid state: the fraction of the step's change it shows, per output.
fn fractions<M: Probe>(grid: &M, r: f64) -> Vec<f64> {
    let h = grid.step();
    let t = grid.time();
    let mut next = grid.clone();
    next.advance_to(t + h);
    let mut p = grid.clone();
    p.advance_to(t + r);
    let (g, n, p) = (grid.probe(), next.probe(), p.probe());
    (0..g.len()).filter(|&i| n[i] != g[i]).map(|i| (p[i] - g[i]) / (n[i] - g[i])).collect()
}

fn check_previews<M: Probe>(what: &str, frac_tol: f64) {
    let mut m = M::make(Params::reference());
    m.set_inputs(Inputs { command_position: STEP_CMD, load_torque: 30.0 }).unwrap();
    // Mid-transient, motor running: every output moves within a step.
    m.advance_to(5e-3);
    let h = m.step();
    let mut worst: f64 = 0.0;
    for x in [1e-4, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0 - 1e-4] {
        let f = fractions(&m, x * h);
        assert!(!f.is_empty());
        for v in f {
            worst = worst.max((v - x).abs());
        }
    }
    println!("{what}: previews show r/h of the step's change within {worst:.2e}");
    assert!(worst < frac_tol, "{what}: {worst:e}");
    // A preview reached through other previews is the one computed directly: each is the
    // shortened step from the same grid state, and none moved it.
    let t = m.time();
    let mut direct = m.clone();
    direct.advance_to(t + 0.7 * h);
    let mut stepped = m.clone();
    for x in [0.1, 0.3, 0.55, 0.7] {
        stepped.advance_to(t + x * h);
    }
    assert_eq!(bits(&stepped.probe()), bits(&direct.probe()), "{what}");
    // Going back, or to the same time, changes nothing.
    let before = stepped.clone();
    stepped.advance_to(t + 0.2 * h);
    stepped.advance_to(t + 0.7 * h);
    assert_eq!(bits(&stepped.probe()), bits(&before.probe()), "{what}");
}

#[test]
fn a_preview_shows_the_state_at_tc_plus_hc() {
    // Measured 1.07e-4 (Ema) and 2.56e-4 (Monitor), bounded at twice that: the shortened
    // step is the step's scheme at a shorter length, not an interpolant of the full step,
    // so its second-order terms (semi-implicit Euler, the R-L decay, h R / L ~ 4e-4 for
    // the EMA) bend the fraction away from r/h. (The limits r = 0 and r = h themselves,
    // the grid state and the full step bit for bit, are tested in `ema::tests`.)
    check_previews::<Ema>("Ema", 2e-4);
    check_previews::<Monitor>("Monitor", 5e-4);
}

#[test]
fn inputs_and_faults_set_between_grid_points_act_from_the_next_grid_point() {
    let h = Params::reference().step;
    let mut base = Ema::new(noisy()).unwrap();
    base.set_inputs(Inputs { command_position: STEP_CMD, load_torque: 0.0 }).unwrap();
    base.advance_to(2e-3);
    let t = base.time();
    let new_inputs = Inputs { command_position: -STEP_CMD, load_torque: 100.0 };
    // A: the change at t + 0.3 h, the call then crossing t + h. B: the change at t + h.
    let mut a = base.clone();
    a.advance_to(t + 0.3 * h);
    a.set_inputs(new_inputs).unwrap();
    a.set_fault(Fault::FrictionFactor, 5.0).unwrap();
    a.advance_to(t + 0.8 * h);
    assert_eq!(
        bits(&a.probe()),
        bits(&{
            let mut d = base.clone();
            d.advance_to(t + 0.8 * h);
            d.probe()
        }),
        "the preview still holds what was in force at the grid point"
    );
    a.advance_to(t + h);
    let mut b = base.clone();
    b.advance_to(t + h);
    b.set_inputs(new_inputs).unwrap();
    b.set_fault(Fault::FrictionFactor, 5.0).unwrap();
    assert_eq!(bits(&a.probe()), bits(&b.probe()));
    for k in 2..=50 {
        a.advance_to(t + k as f64 * h);
        b.advance_to(t + k as f64 * h);
    }
    assert_eq!(a, b, "the whole model, generator and means included");
    // The monitor holds its inputs the same way.
    let mut base = Monitor::new(Params::reference()).unwrap();
    base.set_inputs(Inputs { command_position: STEP_CMD, load_torque: 0.0 }).unwrap();
    base.advance_to(2e-3);
    let hm = base.step_size();
    let mut a = base.clone();
    a.advance_to(2e-3 + 0.5 * hm);
    a.set_inputs(new_inputs).unwrap();
    let mut b = base;
    b.advance_to(2e-3 + hm);
    b.set_inputs(new_inputs).unwrap();
    for k in 3..=4 {
        a.advance_to(2e-3 + k as f64 * hm);
        b.advance_to(2e-3 + k as f64 * hm);
    }
    assert_eq!(a, b);
}

/// A model mid-transient between grid points, after a call that crossed grid points.
fn between_grid_points() -> Ema {
    let mut e = Ema::new(noisy()).unwrap();
    e.set_fault(Fault::Eccentricity, 0.1).unwrap();
    e.set_inputs(Inputs { command_position: STEP_CMD, load_torque: 10.0 }).unwrap();
    e.advance_to(3e-3 + 0.37 * e.step_size());
    e.set_inputs(Inputs { command_position: 0.0, load_torque: 10.0 }).unwrap();
    e.advance_to(3e-3 + 0.61 * e.step_size());
    e
}

#[test]
fn a_state_saved_between_grid_points_continues_bit_for_bit() {
    let e = between_grid_points();
    assert!(e.sub_grid().is_some() && e.past_grid() > 0.0);
    let json = serde_json::to_string(&e).unwrap();
    let back: Ema = serde_json::from_str(&json).unwrap();
    back.check_restored().unwrap();
    assert_eq!(back, e);
    let ends: Vec<f64> = (1..200).map(|k| 3e-3 + k as f64 * 0.7e-6).collect();
    let cmd = |t: f64| if t > 3.1e-3 { 0.02 } else { 0.0 };
    let (mut x, mut y) = (e, back);
    assert_eq!(drive(&mut x, &ends, &cmd), drive(&mut y, &ends, &cmd));
    assert_eq!(x, y);
    // The monitor.
    let mut m = Monitor::new(Params::reference()).unwrap();
    m.set_inputs(Inputs { command_position: STEP_CMD, load_torque: 0.0 }).unwrap();
    m.advance_to(3e-3 + 0.4 * m.step_size());
    let mut back: Monitor = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    back.check_restored().unwrap();
    let ends: Vec<f64> = (1..100).map(|k| 3e-3 + k as f64 * 3.3e-6).collect();
    assert_eq!(drive(&mut m, &ends, &cmd), drive(&mut back, &ends, &cmd));
}

/// `e` saved, with `edit` applied to its JSON, restored and checked.
fn restored_with(e: &Ema, edit: impl FnOnce(&mut serde_json::Value)) -> Result<(), ModelError> {
    let mut v = serde_json::to_value(e).unwrap();
    edit(&mut v);
    let back: Ema = serde_json::from_value(v).unwrap();
    back.check_restored()
}

#[test]
fn forged_sub_grid_data_is_refused() {
    let e = between_grid_points();
    let h = e.step_size();
    let r = e.past_grid();
    restored_with(&e, |_| {}).unwrap();
    type Edit<'a> = Box<dyn Fn(&mut serde_json::Value) + 'a>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "preview position",
            Box::new(|v| v["sub"]["preview"]["mech"]["user_position"] = (e.outputs().user_position + 1e-9).into()),
            "state.preview",
        ),
        ("preview current", Box::new(|v| v["sub"]["preview"]["elec"]["line_current"][0] = 3.0.into()), "state.preview"),
        ("preview generator", Box::new(|v| v["sub"]["preview"]["rng"] = v["state"]["rng"].clone()), "state.preview"),
        (
            "preview time, another r",
            Box::new(move |v| v["sub"]["preview"]["past_grid"] = (0.5 * r).into()),
            "state.preview",
        ),
        ("preview time 0", Box::new(|v| v["sub"]["preview"]["past_grid"] = 0.0.into()), "state.past_grid"),
        ("preview time h", Box::new(move |v| v["sub"]["preview"]["past_grid"] = h.into()), "state.past_grid"),
        ("preview time < 0", Box::new(|v| v["sub"]["preview"]["past_grid"] = (-1e-7).into()), "state.past_grid"),
        ("preview steps", Box::new(|v| v["sub"]["preview"]["steps"] = 7.into()), "state.preview"),
        ("grid state off the grid", Box::new(|v| v["state"]["past_grid"] = 1e-7.into()), "state.past_grid"),
        (
            "held fault",
            Box::new(|v| v["sub"]["held"]["faults"]["friction_factor"] = 11.0.into()),
            "fault.friction_factor",
        ),
        (
            "held input, another value",
            Box::new(|v| v["sub"]["held"]["inputs"]["command_position"] = (-0.5).into()),
            "state.preview",
        ),
    ];
    for (what, edit, want) in cases {
        let err = restored_with(&e, edit).expect_err(what).to_string();
        assert!(err.contains(want), "{what}: {err}");
    }
}
