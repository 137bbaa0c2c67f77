//! Test bodies both FMU crates run on their own exported functions: what the grid discipline
//! of `fmu-common` promises every model (any communication steps give the same states; a
//! state saved anywhere, on or between grid points, continues bit for bit; threads do not
//! share instances). Each crate calls them with its GUID, a command and its state outputs,
//! so the promise is tested once and for both.

use fmi2_cs::ffi::*;

use super::Slave;

/// What a crate hands to the shared tests.
pub struct Subject<'a> {
    pub guid: &'a str,
    /// Value reference of `command.position`.
    pub command_vr: u32,
    /// The instantaneous outputs (positions, velocities, currents): the means of
    /// `motor.torque` and `control.current_reference` are over the last communication step,
    /// so they differ between step sequences by definition.
    pub state_vrs: &'a [u32],
    /// A step command [rad] that moves the surface within 40 ms.
    pub command: f64,
}

impl Subject<'_> {
    fn slave(&self) -> Slave {
        let s = Slave::new(self.guid);
        s.init();
        assert_eq!(s.set(self.command_vr, self.command), FMI2_OK, "{}", s.last_log());
        s
    }

    fn states(&self, s: &Slave) -> Vec<u64> {
        self.state_vrs.iter().map(|&vr| s.get(vr).to_bits()).collect()
    }

    /// The states after running `steps`.
    fn run(&self, steps: &[f64]) -> Vec<u64> {
        let mut s = self.slave();
        for &h in steps {
            assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
        }
        self.states(&s)
    }
}

/// One 4 ms step, forty 0.1 ms steps and four uneven ones (none a multiple of the internal
/// step) end in the same states, bit for bit.
pub fn communication_steps_do_not_change_the_trajectory(x: &Subject) {
    let one = x.run(&[0.004]);
    assert_eq!(one, x.run(&[1e-4; 40]));
    assert_eq!(one, x.run(&[0.0013, 0.00007, 0.00063, 0.002]));
    assert_ne!(one, x.run(&[0.003]), "precondition: the states still move after 3 ms");
}

/// Steps of 1e-7 s, far below the internal step (EMA 2 us, monitor 10 us), give the bits of
/// 1 ms steps at every millisecond for 40 ms: the discrete parts act on the internal grid
/// only, and the outputs between grid points are previews that do not feed back.
pub fn sub_grid_steps_give_the_bits_of_1_ms_steps(x: &Subject) {
    let run = |h: f64| {
        let mut s = x.slave();
        let per_ms = (1e-3 / h).round() as usize;
        (0..40)
            .map(|_| {
                for _ in 0..per_ms {
                    assert_eq!(s.step(h), FMI2_OK, "{}", s.last_log());
                }
                x.states(&s)
            })
            .collect::<Vec<_>>()
    };
    let coarse = run(1e-3);
    assert_ne!(coarse[0], coarse[39], "precondition: the step command must move the actuator");
    assert_eq!(run(1e-7), coarse);
}

/// A state saved after a step ending between grid points, with an input set after it,
/// restored into a new instance, continues bit for bit under uneven steps.
pub fn a_state_saved_between_grid_points_continues_bit_for_bit(x: &Subject) {
    let mut a = x.slave();
    a.step(1e-3);
    a.step(3.3e-6);
    assert_eq!(a.set(x.command_vr, 0.4 * x.command), FMI2_OK);
    let saved = a.get_state();
    let t0 = a.t;
    let go_on = |s: &mut Slave| {
        (0..200)
            .map(|k| {
                assert_eq!(s.step(if k % 4 == 0 { 1.7e-5 } else { 2.1e-6 }), FMI2_OK, "{}", s.last_log());
                x.states(s)
            })
            .collect::<Vec<_>>()
    };
    let reference = go_on(&mut a);
    let mut b = Slave::new(x.guid);
    assert_eq!(b.set_state(&saved), FMI2_OK, "{}", b.last_log());
    b.t = t0;
    assert_eq!(go_on(&mut b), reference);
}

/// Instances in four threads give what each gives alone.
pub fn instances_in_threads_are_independent(x: &Subject) {
    let run = |amp: f64| {
        let mut s = Slave::new(x.guid);
        s.init();
        assert_eq!(s.set(x.command_vr, amp), FMI2_OK);
        for _ in 0..30 {
            assert_eq!(s.step(1e-4), FMI2_OK);
        }
        x.states(&s)
    };
    let (small, large) = (0.25 * x.command, x.command);
    let solo = [run(small), run(large)];
    assert_ne!(solo[0], solo[1], "precondition: the two commands give different runs");
    let res: Vec<_> = std::thread::scope(|sc| {
        let hs: Vec<_> = [small, large, small, large].iter().map(|&a| sc.spawn(move || run(a))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(res, [solo[0].clone(), solo[1].clone(), solo[0].clone(), solo[1].clone()]);
}

/// The shared tests as `#[test]` functions of the including crate, each on `$subject` (an
/// expression giving a [`Subject`]): written once for both FMU crates.
#[macro_export]
macro_rules! shared_grid_tests {
    ($subject:expr) => {
        #[test]
        fn communication_steps_do_not_change_the_trajectory() {
            harness::shared::communication_steps_do_not_change_the_trajectory(&$subject);
        }

        #[test]
        fn sub_grid_steps_give_the_bits_of_1_ms_steps() {
            harness::shared::sub_grid_steps_give_the_bits_of_1_ms_steps(&$subject);
        }

        #[test]
        fn a_state_saved_between_grid_points_continues_bit_for_bit() {
            harness::shared::a_state_saved_between_grid_points_continues_bit_for_bit(&$subject);
        }

        #[test]
        fn instances_in_threads_are_independent() {
            harness::shared::instances_in_threads_are_independent(&$subject);
        }
    };
}
