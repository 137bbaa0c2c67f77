//! BLDC electromagnetic model (paper section 3c): trapezoidal back-EMFs (eq. 3) with the
//! per-phase constants of eq. 6 (coil short through C_e,i, static eccentricity zeta), the
//! reference currents of Table 1, one hysteresis relay per phase giving +-V_dc/2, the
//! line-to-line R-L equations (4)-(5) and the torque sum, saturated.
//!
//! Numerics. The electrical angle is kept as `angle` in units of 30-degree sectors, in
//! [0, 12), wrapped incrementally: the sector is then its integer part, and within a sector each
//! unit trapezoid f_i is linear in the angle, so the back-EMF shapes and the Table 1 pattern are
//! table look-ups without branches. Over a step the line voltages and back-EMFs are held, and the
//! R-L lines are advanced by their exact exponential solution. A relay threshold crossing inside
//! the step is located (linear interpolation of the current error, accurate to the square of
//! h R/L) and the step split there, so the switching instants do not snap to the step grid:
//! positions and speeds then agree within 0.6 % with a 10 times finer step. The chatter
//! itself is sensitive to the smallest perturbation and only statistically reproducible (see
//! the README, "Accuracy"). Commutations take effect at step boundaries (the sector of the
//! step's start): locating them inside the step as well was tried and changed neither the
//! spread of the torque between step sizes nor anything else measurable, at a cost in speed.

use serde::{Deserialize, Serialize};

/// Plain minimum (a single `minsd`; `f64::min`'s NaN rules cost extra instructions here).
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// `f64::clamp` without its `min <= max` assertion (a compare and branch per call in the
/// inner loops; every caller passes bounds from validated parameters, -b <= b with b >= 0).
/// Same statements as the standard library's body, so the same value bit for bit,
/// NaN and signed zeros included.
#[inline(always)]
pub(crate) fn clamp(x: f64, min: f64, max: f64) -> f64 {
    let mut x = x;
    if x < min {
        x = min;
    }
    if x > max {
        x = max;
    }
    x
}

/// Unit trapezoid f_a of eq. 3 (E = 1) as a function of the angle in 30-degree sectors, x in
/// [0, 12): rises on [0,1), +1 on [1,5), falls on [5,7), -1 on [7,11), rises on [11,12).
#[cfg(test)] // the straightforward form the fast back-EMF paths are tested against
pub const fn trapezoid(x: f64) -> f64 {
    if x < 1.0 {
        x
    } else if x < 5.0 {
        1.0
    } else if x < 7.0 {
        6.0 - x
    } else if x < 11.0 {
        -1.0
    } else {
        x - 12.0
    }
}

/// f_i = A[k][i] + B[k][i] x in sector k (phases a, b, c; f_b = f_a(x - 4), f_c = f_a(x + 4)).
const fn shape_tables() -> ([[f64; 3]; 12], [[f64; 3]; 12]) {
    // f_a's own sector coefficients.
    let aa: [f64; 12] = [0.0, 1.0, 1.0, 1.0, 1.0, 6.0, 6.0, -1.0, -1.0, -1.0, -1.0, -12.0];
    let ba: [f64; 12] = [1.0, 0.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let mut a = [[0.0; 3]; 12];
    let mut b = [[0.0; 3]; 12];
    let mut k = 0;
    while k < 12 {
        let shifts: [i32; 3] = [0, -4, 4];
        let mut i = 0;
        while i < 3 {
            // y = x + shift wrapped into [0, 12); its sector and the additive wrap offset.
            let mut ky = k as i32 + shifts[i];
            let mut off = shifts[i] as f64;
            if ky < 0 {
                ky += 12;
                off += 12.0;
            } else if ky >= 12 {
                ky -= 12;
                off -= 12.0;
            }
            let ky = ky as usize;
            a[k][i] = aa[ky] + ba[ky] * off;
            b[k][i] = ba[ky];
            i += 1;
        }
        k += 1;
    }
    (a, b)
}

const TABLES: ([[f64; 3]; 12], [[f64; 3]; 12]) = shape_tables();
/// Intercepts of the unit trapezoids per sector.
pub const SHAPE_A: [[f64; 3]; 12] = TABLES.0;
/// Slopes (per sector unit) of the unit trapezoids per sector.
pub const SHAPE_B: [[f64; 3]; 12] = TABLES.1;

/// Table 1: sign of each phase's reference current per 30-degree sector.
pub const REFERENCE_SIGNS: [[f64; 3]; 12] = [
    [0.0, -1.0, 1.0], // 0-30
    [1.0, -1.0, 0.0], // 30-60
    [1.0, -1.0, 0.0], // 60-90
    [1.0, 0.0, -1.0], // 90-120
    [1.0, 0.0, -1.0], // 120-150
    [0.0, 1.0, -1.0], // 150-180
    [0.0, 1.0, -1.0], // 180-210
    [-1.0, 1.0, 0.0], // 210-240
    [-1.0, 1.0, 0.0], // 240-270
    [-1.0, 0.0, 1.0], // 270-300
    [-1.0, 0.0, 1.0], // 300-330
    [0.0, -1.0, 1.0], // 330-360
];

/// Sector index of an angle in sector units (robust to the angle sitting exactly at 12).
#[inline(always)]
pub fn sector(angle: f64) -> usize {
    (angle as usize).min(11)
}

/// Unit back-EMF shapes (f_a, f_b, f_c) at an angle in sector units.
#[inline(always)]
#[cfg(test)] // the straightforward form the fast back-EMF paths are tested against
pub fn shapes(angle: f64) -> [f64; 3] {
    let k = sector(angle);
    let (a, b) = (&SHAPE_A[k], &SHAPE_B[k]);
    [a[0] + b[0] * angle, a[1] + b[1] * angle, a[2] + b[2] * angle]
}

/// Phase currents from the line-to-line currents (eq. 4).
#[inline(always)]
pub fn phase_currents(line: &[f64; 3]) -> [f64; 3] {
    [line[0] - line[2], line[1] - line[0], line[2] - line[1]]
}

/// Motor torque over one step: the mean drives the mechanics; the instantaneous extremes let
/// the static-friction test see the relay-ripple peaks, which a step mean would shave off by
/// an amount proportional to the step (and the break-away instant with it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTorque {
    pub mean: f64,
    pub lo: f64,
    pub hi: f64,
}

/// Electrical state: line-to-line currents I_1..I_3, relay outputs (+1/-1 for +-V_dc/2) and the
/// electrical angle in sector units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElecState {
    pub line_current: [f64; 3],
    pub relay: [f64; 3],
    /// Electrical angle in 30-degree sector units, [0, 12).
    pub angle: f64,
    /// Integer part of `angle`, tracked incrementally.
    pub sector: u8,
}

impl Default for ElecState {
    fn default() -> ElecState {
        // All relays on the same side: zero line voltages, so a model at rest stays at rest.
        ElecState { line_current: [0.0; 3], relay: [1.0; 3], angle: 0.0, sector: 0 }
    }
}

/// What a step with relay events ends with (see `ElecCoeffs::events`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct EventStep {
    pub torque: StepTorque,
    pub line_current: [f64; 3],
    pub relay: [f64; 3],
    /// `phase_currents(&line_current)`, which the event loop has computed already.
    pub phase_current: [f64; 3],
}

/// The electrical state as the detailed model's inner loop carries it from step to step, in
/// registers (a local value, never behind a reference that escapes): the `ElecState` plus two
/// values a step would otherwise recompute from it. Both are the same expressions on the same
/// operands as `ElecCoeffs::step` evaluates, so the results are the same bit for bit:
/// - the phase currents of the line currents: the previous step's end-of-step phase currents;
/// - each line's supply drive, gain ((r_i - r_i+1) V_dc/2), which changes only when a relay
///   flips (on the event path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CarriedElec {
    pub line_current: [f64; 3],
    pub relay: [f64; 3],
    pub angle: f64,
    pub sector: u8,
    /// The sector's bounds in angle units, `sector` and `sector + 1` as f64: the sector test
    /// of each step then needs no integer-to-float conversions.
    sector_start: f64,
    sector_end: f64,
    phase_current: [f64; 3],
    drive: [f64; 3],
    /// The sign bit of each relay output: for a relay at +-1, r e is e with this bit flipped
    /// in, exactly (the carried form requires relays at +-1, `relays_at_unit`).
    relay_sign: [u64; 3],
}

/// Whether every relay output is +1 or -1, as the model keeps them (they start at +1 and a
/// switch negates them); `CarriedElec` relies on it.
pub(crate) fn relays_at_unit(s: &ElecState) -> bool {
    s.relay.iter().all(|&r| r == 1.0 || r == -1.0)
}

const SIGN: u64 = 1 << 63;

#[inline(always)]
fn relay_signs(r: &[f64; 3]) -> [u64; 3] {
    [r[0].to_bits() & SIGN, r[1].to_bits() & SIGN, r[2].to_bits() & SIGN]
}

impl CarriedElec {
    #[inline(always)]
    pub fn new(c: &ElecCoeffs, s: &ElecState) -> CarriedElec {
        CarriedElec {
            line_current: s.line_current,
            relay: s.relay,
            angle: s.angle,
            sector: s.sector,
            sector_start: s.sector as f64,
            sector_end: s.sector as f64 + 1.0,
            phase_current: phase_currents(&s.line_current),
            drive: c.drive(&s.relay),
            relay_sign: relay_signs(&s.relay),
        }
    }

    #[inline(always)]
    pub fn state(&self) -> ElecState {
        ElecState { line_current: self.line_current, relay: self.relay, angle: self.angle, sector: self.sector }
    }
}

/// Electrical coefficients, with the BLDC faults folded in.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElecCoeffs {
    pub h: f64,
    pub half_vdc: f64,
    pub r_ll: f64,
    /// R_LL / L_LL.
    pub r_over_l: f64,
    /// exp(-h R_LL / L_LL).
    pub decay: f64,
    /// (1 - decay) / R_LL.
    pub gain: f64,
    pub band: f64,
    /// k_e,i without the eccentricity modulation: K_e C_e,i.
    pub ke: [f64; 3],
    pub eccentricity: f64,
    pub torque_max: f64,
}

/// An angle a little outside [0, 12) (by less than one step's advance) wrapped into it.
#[inline(always)]
fn wrap_angle(a: f64) -> f64 {
    let mut a = a;
    if a >= 12.0 {
        a -= 12.0;
    } else if a < 0.0 {
        a += 12.0;
        if a >= 12.0 {
            a = 0.0;
        }
    }
    a
}

/// `ElecCoeffs::advance_angle` on the fields of an `ElecState`.
#[inline(always)]
fn advance_sector_angle(angle: &mut f64, sector: &mut u8, d: f64) {
    let a = wrap_angle(*angle + d);
    *angle = a;
    let k = *sector as f64;
    if a < k || a >= k + 1.0 {
        *sector = self::sector(a) as u8;
    }
}

impl ElecCoeffs {
    /// Eq. 6's eccentricity factor 1 + zeta cos theta_r at an angle in sector units (exactly
    /// 1 without eccentricity).
    #[inline(always)]
    pub(crate) fn eccentricity_factor(&self, angle: f64) -> f64 {
        if self.eccentricity != 0.0 {
            1.0 + self.eccentricity * libm::cos(angle * (std::f64::consts::PI / 6.0))
        } else {
            1.0
        }
    }

    /// `saturate` for the coil-short model's step.
    #[inline(always)]
    pub(crate) fn saturate_torque(&self, mean: f64, lo: f64, hi: f64) -> StepTorque {
        self.saturate(mean, lo, hi)
    }

    /// Back-EMF constants k_e,i (eq. 6) at an angle in sector units.
    #[inline(always)]
    pub fn ke_at(&self, angle: f64) -> [f64; 3] {
        // cos is only paid for with an eccentricity fault; the branch is perfectly predicted.
        // libm's cos (not the platform's): every FMU binary computes the same bits.
        let m = if self.eccentricity != 0.0 {
            1.0 + self.eccentricity * libm::cos(angle * (std::f64::consts::PI / 6.0))
        } else {
            1.0
        };
        [self.ke[0] * m, self.ke[1] * m, self.ke[2] * m]
    }

    /// Advances the electrical angle by `d` sector units (one step moves far less than a
    /// sector, so one wrap correction suffices) and keeps the sector index in step with it.
    /// The index is only recomputed when the angle leaves its sector, a rare, well-predicted
    /// branch, which keeps the float-to-integer conversion out of the loop's critical path.
    #[inline(always)]
    pub fn advance_angle(s: &mut ElecState, d: f64) {
        advance_sector_angle(&mut s.angle, &mut s.sector, d);
    }

    /// The line voltages' part of the end-of-step line currents: gain ((r_i - r_i+1) V_dc/2).
    #[inline(always)]
    fn drive(&self, r: &[f64; 3]) -> [f64; 3] {
        [
            self.gain * ((r[0] - r[1]) * self.half_vdc),
            self.gain * ((r[1] - r[2]) * self.half_vdc),
            self.gain * ((r[2] - r[0]) * self.half_vdc),
        ]
    }

    /// Advances the electrical state by one step at motor speed `w` with reference current
    /// amplitude `iref`; returns the saturated motor torque: its mean over the step and the
    /// range of its instantaneous value within the step. `noise` is the noise of the three
    /// phase-current measurements, held over the step: relay i compares I_ref,i with
    /// I_i + noise_i, i.e. I_ref,i - noise_i with I_i (zero noise: the reference exactly, since
    /// x - 0.0 is x bit for bit).
    ///
    /// The common step (no relay threshold crossed) is straight-line code; a step with a
    /// crossing goes to the out-of-line event path.
    #[inline(always)]
    pub fn step(&self, s: &mut ElecState, w: f64, iref: f64, noise: &[f64; 3]) -> StepTorque {
        // The sector is tracked with the angle (see `advance_angle`), so the table rows are
        // known before the angle itself: only one multiply-add per phase depends on it.
        let k = s.sector as usize;
        let (sa, sb) = (&SHAPE_A[k], &SHAPE_B[k]);
        let x = s.angle;
        let f = [sa[0] + sb[0] * x, sa[1] + sb[1] * x, sa[2] + sb[2] * x];
        let ke = self.ke_at(x);
        let kf = [ke[0] * f[0], ke[1] * f[1], ke[2] * f[2]];
        let sg = &REFERENCE_SIGNS[k];
        let ir = [sg[0] * iref - noise[0], sg[1] * iref - noise[1], sg[2] * iref - noise[2]];
        let ku = [kf[0] - kf[1], kf[1] - kf[2], kf[2] - kf[0]];
        let el = [ku[0] * w, ku[1] * w, ku[2] * w];
        let line = s.line_current;
        let r = s.relay;
        // End-of-step line currents without the back-EMF, then with it.
        let base = [
            self.decay * line[0] + self.gain * ((r[0] - r[1]) * self.half_vdc),
            self.decay * line[1] + self.gain * ((r[1] - r[2]) * self.half_vdc),
            self.decay * line[2] + self.gain * ((r[2] - r[0]) * self.half_vdc),
        ];
        let end = [base[0] - self.gain * el[0], base[1] - self.gain * el[1], base[2] - self.gain * el[2]];
        let p0 = phase_currents(&line);
        let p1 = phase_currents(&end);
        // A relay at +1 must switch when its error falls below -band, at -1 when it rises above
        // +band: r (I_ref - I) < -band in both cases.
        let m = fmin(fmin(r[0] * (ir[0] - p1[0]), r[1] * (ir[1] - p1[1])), r[2] * (ir[2] - p1[2]));
        if m >= -self.band {
            s.line_current = end;
            let t0 = kf[0] * p0[0] + kf[1] * p0[1] + kf[2] * p0[2];
            let t1 = kf[0] * p1[0] + kf[1] * p1[1] + kf[2] * p1[2];
            return self.saturate(0.5 * (t0 + t1), fmin(t0, t1), fmax(t0, t1));
        }
        self.step_with_events(s, &kf, &ir, &end)
    }

    /// `step` on the carried state form (see `CarriedElec`): the same values bit for bit, with
    /// the phase currents at the start and the supply drive taken from the previous step rather
    /// than recomputed, and, for `ECCENTRIC = false` (no eccentricity fault), the k_e,i used as
    /// they are (`ke_at` multiplies them by exactly 1.0). Kept as the same sequence of
    /// statements as `step` so the two read side by side; a test runs both on random states.
    #[inline(always)]
    pub(crate) fn step_carried<const ECCENTRIC: bool>(
        &self,
        s: &mut CarriedElec,
        w: f64,
        iref: f64,
        noise: &[f64; 3],
    ) -> StepTorque {
        let k = s.sector as usize;
        let (sa, sb) = (&SHAPE_A[k], &SHAPE_B[k]);
        let x = s.angle;
        let f = [sa[0] + sb[0] * x, sa[1] + sb[1] * x, sa[2] + sb[2] * x];
        let ke = if ECCENTRIC { self.ke_at(x) } else { self.ke };
        let kf = [ke[0] * f[0], ke[1] * f[1], ke[2] * f[2]];
        let sg = &REFERENCE_SIGNS[k];
        let ir = [sg[0] * iref - noise[0], sg[1] * iref - noise[1], sg[2] * iref - noise[2]];
        let ku = [kf[0] - kf[1], kf[1] - kf[2], kf[2] - kf[0]];
        let el = [ku[0] * w, ku[1] * w, ku[2] * w];
        let line = s.line_current;
        let r = s.relay;
        let d = s.drive;
        let base = [self.decay * line[0] + d[0], self.decay * line[1] + d[1], self.decay * line[2] + d[2]];
        let end = [base[0] - self.gain * el[0], base[1] - self.gain * el[1], base[2] - self.gain * el[2]];
        let p0 = s.phase_current;
        let p1 = phase_currents(&end);
        // `step`'s test, fmin(fmin(m_a, m_b), m_c) >= -band with m_i = r_i (I_ref,i - I_i), on a
        // shorter dependency chain: this branch is mispredicted whenever a relay switches, and
        // then costs the time to its condition. m_i is the error with the relay's sign bit
        // flipped in (exactly r_i times it, for r_i = +-1), and the minimum's test is one test
        // per phase: the same decision for every value but NaN (a broken state; then the event
        // path runs and finds no crossing in that phase).
        let flip = |v: f64, sign: u64| f64::from_bits(v.to_bits() ^ sign);
        let rs = s.relay_sign;
        let m = [flip(ir[0] - p1[0], rs[0]), flip(ir[1] - p1[1], rs[1]), flip(ir[2] - p1[2], rs[2])];
        let band = -self.band;
        if m[0] >= band && m[1] >= band && m[2] >= band {
            s.line_current = end;
            s.phase_current = p1;
            let t0 = kf[0] * p0[0] + kf[1] * p0[1] + kf[2] * p0[2];
            let t1 = kf[0] * p1[0] + kf[1] * p1[1] + kf[2] * p1[2];
            return self.saturate(0.5 * (t0 + t1), fmin(t0, t1), fmax(t0, t1));
        }
        let e = self.events_inline(&line, &r, &kf, &ir, &end);
        s.line_current = e.line_current;
        s.relay = e.relay;
        s.phase_current = e.phase_current;
        s.drive = self.drive(&e.relay);
        s.relay_sign = relay_signs(&e.relay);
        e.torque
    }

    /// `advance_angle` on the carried state form.
    #[inline(always)]
    pub(crate) fn advance_carried_angle(s: &mut CarriedElec, d: f64) {
        let a = wrap_angle(s.angle + d);
        s.angle = a;
        if a < s.sector_start || a >= s.sector_end {
            s.sector = sector(a) as u8;
            (s.sector_start, s.sector_end) = (s.sector as f64, s.sector as f64 + 1.0);
        }
    }

    /// A step in which at least one relay switches (the `ElecState` form of `events`).
    #[cold]
    #[inline(never)]
    fn step_with_events(&self, s: &mut ElecState, kf: &[f64; 3], ir: &[f64; 3], end: &[f64; 3]) -> StepTorque {
        let e = self.events(&s.line_current, &s.relay, kf, ir, end);
        s.line_current = e.line_current;
        s.relay = e.relay;
        e.torque
    }

    /// A step in which at least one relay switches: the step is split at each located
    /// threshold crossing, in time order. Takes the step's start (line currents and relays)
    /// and returns its end by value, so the caller's state can stay in registers
    /// (`CarriedElec`).
    ///
    /// Within one step the exact R-L solution is linear in time to a relative 1e-8 (h R/L is
    /// about 4e-4 at the reference step), so the crossing instants come from linear
    /// interpolation, and a relay flip at fraction tau of the step shifts the end-of-step line
    /// currents by (1 - tau) times the full-step response to the voltage change. No libm call
    /// and one division per crossing phase.
    #[cold]
    #[inline(never)]
    pub(crate) fn events(
        &self,
        line_current: &[f64; 3],
        relay: &[f64; 3],
        kf: &[f64; 3],
        ir: &[f64; 3],
        end: &[f64; 3],
    ) -> EventStep {
        self.events_inline(line_current, relay, kf, ir, end)
    }

    /// `events`, inlined into the detailed model's loop: there a call would make the compiler
    /// save and restore every live floating-point register (none survives a call on x86-64),
    /// the whole carried state, on each of the many steps with a relay flip.
    #[inline(always)]
    pub(crate) fn events_inline(
        &self,
        line_current: &[f64; 3],
        relay: &[f64; 3],
        kf: &[f64; 3],
        ir: &[f64; 3],
        end: &[f64; 3],
    ) -> EventStep {
        let inst = |p: &[f64; 3]| kf[0] * p[0] + kf[1] * p[1] + kf[2] * p[2];
        let mut start = *line_current;
        let mut end = *end;
        let mut relay = *relay;
        let mut p_start = phase_currents(&start);
        // End-of-step phase currents, recomputed after each flip; the last ones give the end
        // torque.
        let mut p_end = phase_currents(&end);
        let mut t_start = inst(&p_start);
        let (mut lo, mut hi) = (t_start, t_start);
        let mut tau0 = 0.0f64;
        let mut tq = 0.0;
        const MAX_EVENTS: usize = 6;
        for _ in 0..MAX_EVENTS {
            let mut first = f64::INFINITY;
            let mut who = 3usize;
            for i in 0..3 {
                // Relay at +1 switches when the error falls below -band, at -1 when it rises
                // above +band.
                let thr = -relay[i] * self.band;
                let e1 = ir[i] - p_end[i];
                if relay[i] * (e1 - thr) < 0.0 {
                    let e0 = ir[i] - p_start[i];
                    // Already beyond the threshold at the start (I_ref jumped at a sector
                    // change, or the previous flip): switch at once.
                    let f = if relay[i] * (e0 - thr) <= 0.0 { 0.0 } else { (e0 - thr) / (e0 - e1) };
                    if f < first {
                        first = f;
                        who = i;
                    }
                }
            }
            if who == 3 {
                break;
            }
            let mid: [f64; 3] = std::array::from_fn(|j| start[j] + first * (end[j] - start[j]));
            let tau_c = tau0 + first * (1.0 - tau0);
            let p_mid = phase_currents(&mid);
            let t_mid = inst(&p_mid);
            tq += (tau_c - tau0) * 0.5 * (t_start + t_mid);
            lo = fmin(lo, t_mid);
            hi = fmax(hi, t_mid);
            // Flip: the phase voltage changes by -2 r V_dc/2, i.e. the two lines touching the
            // phase change by -+ r V_dc.
            let dv = -relay[who] * 2.0 * self.half_vdc;
            relay[who] = -relay[who];
            let k = (1.0 - tau_c) * self.gain * dv;
            // Line j is (phase j) - (phase j+1): phase `who` enters line `who` with + and line
            // `who - 1` with -.
            end[who] += k;
            end[(who + 2) % 3] -= k;
            start = mid;
            p_start = p_mid;
            t_start = t_mid;
            tau0 = tau_c;
            p_end = phase_currents(&end);
        }
        let t_end = inst(&p_end);
        tq += (1.0 - tau0) * 0.5 * (t_start + t_end);
        lo = fmin(lo, t_end);
        hi = fmax(hi, t_end);
        EventStep { torque: self.saturate(tq, lo, hi), line_current: end, relay, phase_current: p_end }
    }

    #[inline(always)]
    fn saturate(&self, mean: f64, lo: f64, hi: f64) -> StepTorque {
        let t = self.torque_max;
        // The mean lies between the extremes, so one test on them covers all three.
        if lo >= -t && hi <= t {
            StepTorque { mean, lo, hi }
        } else {
            StepTorque { mean: fmin(fmax(mean, -t), t), lo: fmin(fmax(lo, -t), t), hi: fmin(fmax(hi, -t), t) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's eq. 3 for e_b and e_c (E = 1), with the misprinted last segment of e_b
    /// corrected to -E, as functions of theta in rad.
    fn paper_eb(th: f64) -> f64 {
        let pi = std::f64::consts::PI;
        if th < pi / 2.0 {
            -1.0
        } else if th < 5.0 * pi / 6.0 {
            6.0 / pi * th - 4.0
        } else if th < 9.0 * pi / 6.0 {
            1.0
        } else if th < 11.0 * pi / 6.0 {
            -6.0 / pi * th + 10.0
        } else {
            -1.0
        }
    }
    fn paper_ec(th: f64) -> f64 {
        let pi = std::f64::consts::PI;
        if th < pi / 6.0 {
            1.0
        } else if th < pi / 2.0 {
            -6.0 / pi * th + 2.0
        } else if th < 7.0 * pi / 6.0 {
            -1.0
        } else if th < 9.0 * pi / 6.0 {
            6.0 / pi * th - 8.0
        } else {
            1.0
        }
    }

    #[test]
    fn trapezoid_matches_eq3_for_all_phases() {
        let n = 12_000;
        for k in 0..n {
            let x = 12.0 * (k as f64 + 0.5) / n as f64;
            let th = x * std::f64::consts::PI / 6.0;
            let f = shapes(x);
            assert!((f[0] - trapezoid(x)).abs() < 1e-12, "f_a at {x}");
            assert!((f[1] - paper_eb(th)).abs() < 1e-9, "f_b at {x}: {} vs {}", f[1], paper_eb(th));
            assert!((f[2] - paper_ec(th)).abs() < 1e-9, "f_c at {x}: {} vs {}", f[2], paper_ec(th));
            // Balanced set: the three shapes are 120 degrees apart.
            assert!((f[1] - trapezoid((x + 8.0) % 12.0)).abs() < 1e-9);
        }
        // Flat tops, slopes and continuity at the breakpoints.
        assert_eq!(trapezoid(0.0), 0.0);
        assert_eq!(trapezoid(3.0), 1.0);
        assert_eq!(trapezoid(9.0), -1.0);
        assert!((trapezoid(6.0)).abs() < 1e-15);
        for b in [1.0f64, 5.0, 7.0, 11.0] {
            assert!((trapezoid(b - 1e-9) - trapezoid(b)).abs() < 1e-8, "continuity at {b}");
        }
    }

    #[test]
    fn table1_sectors_conduct_on_flat_tops() {
        for (k, &s) in REFERENCE_SIGNS.iter().enumerate() {
            assert_eq!(s.iter().sum::<f64>(), 0.0, "sector {k}: currents balance");
            assert_eq!(s.iter().filter(|v| **v == 0.0).count(), 1, "sector {k}: one phase off");
            for x in [k as f64 + 0.01, k as f64 + 0.5, k as f64 + 0.99] {
                let f = shapes(x);
                for i in 0..3 {
                    if s[i] != 0.0 {
                        assert!(
                            (s[i] * f[i] - 1.0).abs() < 1e-12,
                            "sector {k} phase {i}: on the flat top of the right sign"
                        );
                    }
                }
            }
        }
        // Table 1 rows as printed (degrees -> sector).
        assert_eq!(REFERENCE_SIGNS[0], [0.0, -1.0, 1.0]);
        assert_eq!(REFERENCE_SIGNS[1], [1.0, -1.0, 0.0]);
        assert_eq!(REFERENCE_SIGNS[4], [1.0, 0.0, -1.0]);
        assert_eq!(REFERENCE_SIGNS[6], [0.0, 1.0, -1.0]);
        assert_eq!(REFERENCE_SIGNS[8], [-1.0, 1.0, 0.0]);
        assert_eq!(REFERENCE_SIGNS[10], [-1.0, 0.0, 1.0]);
        assert_eq!(REFERENCE_SIGNS[11], [0.0, -1.0, 1.0]);
    }

    fn coeffs(h: f64) -> ElecCoeffs {
        let r_ll = 0.2;
        let l_ll = 1e-3;
        let decay = libm::exp(-h * r_ll / l_ll);
        ElecCoeffs {
            h,
            half_vdc: 24.0,
            r_ll,
            r_over_l: r_ll / l_ll,
            decay,
            gain: (1.0 - decay) / r_ll,
            band: 0.5,
            ke: [0.0443; 3],
            eccentricity: 0.0,
            torque_max: 1.7,
        }
    }

    /// Locked rotor at 2.5 sectors (75 electrical degrees): a and b conduct.
    fn locked(iref: f64, steps: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
        let c = coeffs(1e-6);
        let mut s = ElecState { angle: 2.5, sector: 2, ..ElecState::default() };
        let mut cur = Vec::new();
        let mut tq = Vec::new();
        for _ in 0..steps {
            let t = c.step(&mut s, 0.0, iref, &[0.0; 3]);
            cur.push(phase_currents(&s.line_current));
            tq.push(t.mean);
        }
        (cur, tq)
    }

    #[test]
    fn torque_constant_is_twice_ke() {
        let (_, tq) = locked(8.0, 20_000);
        let mean = tq[10_000..].iter().sum::<f64>() / 10_000.0;
        let expect = 2.0 * 0.0443 * 8.0;
        assert!((mean / expect - 1.0).abs() < 0.02, "mean torque {mean} vs 2 K_e I = {expect}");
    }

    #[test]
    fn relay_keeps_current_in_its_hysteresis_band() {
        let (cur, _) = locked(8.0, 20_000);
        let ia: Vec<f64> = cur[5_000..].iter().map(|c| c[0]).collect();
        let (lo, hi) = ia.iter().fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
        // Band +-0.5 A around 8 A; the crossing is located inside the step, so the current
        // never overshoots the threshold by more than rounding.
        assert!(hi <= 8.5 + 1e-6 && lo >= 7.5 - 1e-6, "I_a in [{lo}, {hi}]");
        assert!(hi - lo > 0.9, "the relay uses its whole band: {}", hi - lo);
        // Phase b carries the opposite current; phase c is held near zero on average.
        let ib = cur[5_000..].iter().map(|c| c[1]).sum::<f64>() / ia.len() as f64;
        let ic = cur[5_000..].iter().map(|c| c[2]).sum::<f64>() / ia.len() as f64;
        assert!((ib + 8.0).abs() < 0.5, "I_b mean {ib}");
        assert!(ic.abs() < 0.5, "I_c mean {ic}");
    }

    #[test]
    fn event_location_makes_switching_step_independent() {
        // Same locked-rotor run at 1 us and 0.25 us: the number of switchings in 10 ms agrees.
        let count = |h: f64| {
            let c = coeffs(h);
            let mut s = ElecState { angle: 2.5, sector: 2, ..ElecState::default() };
            let mut n = 0;
            let steps = (0.01 / h) as usize;
            let mut prev = s.relay;
            for _ in 0..steps {
                c.step(&mut s, 0.0, 8.0, &[0.0; 3]);
                n += (0..3).filter(|&i| s.relay[i] != prev[i]).count();
                prev = s.relay;
            }
            n as f64
        };
        let (a, b) = (count(1e-6), count(0.25e-6));
        assert!((a / b - 1.0).abs() < 0.05, "switchings {a} vs {b}");
    }

    #[test]
    fn angle_wraps_and_tracks_sector() {
        let mut s = ElecState::default();
        for _ in 0..10_000 {
            ElecCoeffs::advance_angle(&mut s, 0.0037);
            assert!(s.angle >= 0.0 && s.angle < 12.0);
            assert_eq!(s.sector as usize, sector(s.angle));
        }
        for _ in 0..20_000 {
            ElecCoeffs::advance_angle(&mut s, -0.0041);
            assert!(s.angle >= 0.0 && s.angle < 12.0);
            assert_eq!(s.sector as usize, sector(s.angle));
        }
    }

    #[test]
    fn eccentricity_modulates_ke_with_electrical_angle() {
        let mut c = coeffs(1e-6);
        c.eccentricity = 0.2;
        assert!((c.ke_at(0.0)[0] - 0.0443 * 1.2).abs() < 1e-12);
        assert!((c.ke_at(6.0)[1] - 0.0443 * 0.8).abs() < 1e-12);
        assert!((c.ke_at(3.0)[2] - 0.0443).abs() < 1e-12);
    }
}
