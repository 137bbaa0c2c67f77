//! The per-phase coil model with shorted turns (paper section 5c: "since into short-circuited
//! coils the voltage remains the same and the resistance decreases, a high circulating current
//! arises, generating a localized heating").
//!
//! A short of fraction s in phase i splits its coil: the healthy part, (1 - s) of the turns,
//! stays in the phase circuit with R_i = (1 - s) R, L_i = (1 - s)^2 L and back-EMF constant
//! K_e (1 - s) (eq. 6's C_e,i, with its eccentricity modulation); the shorted turns, s of them,
//! form a closed loop of resistance s R + R_c (their own copper plus the contact resistance of
//! the insulation breakdown), self inductance s^2 L', back-EMF constant K_e s, magnetically
//! coupled with the healthy part by M = k s (1 - s) L' (k < 1: the leakage between the turns).
//! L' = 2/3 L is a phase's inductance as the paper's line formulation has it (three lines of
//! 2 L carry the phase currents' magnetic energy as 1/3 L |I_phase|^2, a star of L would as
//! 1/2 L |I_phase|^2): the loop couples with that inductance. Taken from L itself, three
//! shorted phases made the inductance matrix indefinite (with k above sqrt(2/3)) and the
//! currents diverged.
//! The lines keep the paper's formulation (eqs. 4-5), each with the sum of its two phases'
//! R and L; a loop acts on the two lines its phase belongs to through M. With the voltages and
//! back-EMFs held over a step, the six currents (three lines, three loops) follow a linear ODE
//! L x' = -R x + u, advanced by its exact solution x' = Phi x + Gamma u, Phi and Gamma computed
//! once per fault level (matrix exponential). The loop current gives a braking torque
//! K_e s f_i i_loop (its back-EMF power over the speed) and heat (s R + R_c) i_loop^2.
//!
//! Relay crossings are located as in `bldc` (linear interpolation of the current error over the
//! step). A flip at fraction tau adds Gamma((1 - tau) h) times the voltage change to the
//! end-of-step currents, Gamma of the remaining time read from a table of 16 fractions of the
//! step (linear in between): exact superposition for the end state, where `bldc`'s first-order
//! form (1 - tau) Gamma(h) is not, since a relay flip kicks the loop through the coupling M (by
//! up to k (1 - s) / s times the phase's change: the turns ratio) into a transient of
//! L_loop / R_loop, 8 us for a 5 % short, four steps. The step-wise quadratures of torque and
//! heat (trapezoids, split at the crossings) resolve that transient only to second order in
//! the step: the loop's power balance over a 40 ms run at 300 rad/s misses by 2.0 % at the
//! 2 us step and 0.029 % at 0.2 us (test `the_loop_heat_is_its_i2r_and_balances_its_power`).
//!
//! Only used while some phase has a short: the healthy motor keeps `bldc`'s fast path (with
//! zero shorts the two agree within rounding, test `zero_short_is_the_healthy_model`).
//!
//! Cost: a step is the six-current product (by columns, the rows in SIMD lanes) and the relay
//! search; building the coefficients (the 12 x 12 exponential on its upper half only, and its
//! 15 powers) costs some 60 steps, so the model (`ema`) rebuilds them only when the short
//! levels or the step length change: at every grid point for a growing short (any change of
//! a level moves bits of the exponentials, and the trajectories are kept bit for bit) and for
//! every shortened step of a call ending between grid points. The speed work changed no bit:
//! test `coil_short_trajectories_are_bit_for_bit_the_recorded_ones`.

// Matrix code: the loops' indices are the matrices' row and column numbers.
#![allow(clippy::needless_range_loop)]

use crate::bldc::{fmax, fmin, phase_currents, ElecCoeffs, ElecState, StepTorque, REFERENCE_SIGNS, SHAPE_A, SHAPE_B};
use crate::params::Params;
use serde::{Deserialize, Serialize};

/// States of the linear system: line currents I_1..I_3, then loop currents of phases a, b, c.
const N: usize = 6;
type Mat = [[f64; N]; N];
/// Fractions of the step tabulated for a relay flip inside it.
const PARTS: usize = 16;

/// The shorted loops' coefficients: the exact step of the six currents and what the torque and
/// heat need.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShortCoeffs {
    /// Transition Phi of the six currents over one step with the drives held, by columns
    /// (`phi_cols[j][i]` is Phi's row i, column j; the tests read it by rows, `phi()`): the step's
    /// matrix-vector product then runs down the columns, the six rows side by side (SIMD
    /// lanes), each row's sum in the order of the row-wise form, so bit for bit the same.
    /// Stored once, by columns only (the model is copied with the coefficients).
    phi_cols: Mat,
    /// Response Gamma of the six currents to the drives held over one step, by columns.
    gamma_cols: Mat,
    /// Response to drives held over the last k/16 of the step, k = 0..16, by columns
    /// (`tail_cols[k][j][i]` is row i, column j; `add_gamma_tail`): a relay flip reads two columns.
    tail_cols: [Mat; PARTS + 1],
    /// Back-EMF constant of each phase's shorted turns, K_e s_i (before eccentricity).
    pub ke_loop: [f64; 3],
    /// Resistance of each loop, s_i R + R_c (0 for a phase without a short) \[Ohm\].
    pub r_loop: [f64; 3],
    /// Self inductance of each loop s_i^2 L' \[H\].
    pub l_loop: [f64; 3],
    /// Mutual inductance M_i = k s_i (1 - s_i) L' between loop i and its phase's healthy part.
    pub m_loop: [f64; 3],
}

/// The loops' state and what they did over the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShortState {
    /// Circulating current in each phase's shorted turns \[A\].
    pub loop_current: [f64; 3],
    /// Heat released in the shorts since the start \[J\].
    pub heat_energy: f64,
}

impl ShortCoeffs {
    /// The coefficients for shorts `s` (fractions per phase, at least one > 0) at step `h`.
    pub fn new(p: &Params, s: [f64; 3], h: f64) -> ShortCoeffs {
        let (mut out, aug) = ShortCoeffs::loops(p, s, h);
        let e1 = expm_half(&aug);
        let mut e = e1;
        for k in 1..=PARTS {
            if k > 1 {
                e = mul_half(&e, &e1, true);
            }
            for i in 0..N {
                for j in 0..N {
                    out.tail_cols[k][j][i] = e[i][N + j];
                }
            }
        }
        for i in 0..N {
            for j in 0..N {
                out.phi_cols[j][i] = e[i][j];
                out.gamma_cols[j][i] = e[i][N + j];
            }
        }
        out
    }

    /// The loops' constants (the matrices still zero) and the upper half of the augmented
    /// generator whose exponential gives the matrices for a sixteenth of the step.
    fn loops(p: &Params, s: [f64; 3], h: f64) -> (ShortCoeffs, Half) {
        let (r, l) = (p.phase_resistance, p.phase_inductance);
        // The phase's inductance in the line formulation (see the module comment).
        let l_eff = 2.0 / 3.0 * l;
        let rp: [f64; 3] = std::array::from_fn(|i| (1.0 - s[i]) * r);
        let lp: [f64; 3] = std::array::from_fn(|i| (1.0 - s[i]) * (1.0 - s[i]) * l);
        let mut lm = [[0.0; N]; N];
        let mut rm = [[0.0; N]; N];
        let mut out = ShortCoeffs {
            phi_cols: [[0.0; N]; N],
            gamma_cols: [[0.0; N]; N],
            tail_cols: [[[0.0; N]; N]; PARTS + 1],
            ke_loop: std::array::from_fn(|i| p.back_emf_constant * s[i]),
            r_loop: [0.0; 3],
            l_loop: [0.0; 3],
            m_loop: [0.0; 3],
        };
        for k in 0..3 {
            let j = (k + 1) % 3;
            lm[k][k] = lp[k] + lp[j];
            rm[k][k] = rp[k] + rp[j];
            let q = 3 + k;
            if s[k] > 0.0 {
                let m = p.short_coupling * s[k] * (1.0 - s[k]) * l_eff;
                out.r_loop[k] = s[k] * r + p.short_contact_resistance;
                out.l_loop[k] = s[k] * s[k] * l_eff;
                out.m_loop[k] = m;
                lm[q][q] = out.l_loop[k];
                rm[q][q] = out.r_loop[k];
                // Phase k enters line k with + and line k - 1 with -.
                let prev = (k + 2) % 3;
                for (line, sign) in [(k, 1.0), (prev, -1.0)] {
                    lm[line][q] = sign * m;
                    lm[q][line] = sign * m;
                }
            } else {
                // No loop: a decoupled unit state with no drive, so its current stays 0.
                lm[q][q] = 1.0;
                rm[q][q] = 1.0;
            }
        }
        let b = invert(&lm);
        // exp of [[-B R d, B d], [0, 0]] for d = h / 16: Phi(d) in the upper left, Gamma(d) in
        // the upper right; its k-th power is the same for k d.
        let d = h / PARTS as f64;
        let mut aug = [[0.0; 2 * N]; N];
        for i in 0..N {
            for j in 0..N {
                aug[i][j] = -d * (0..N).map(|k| b[i][k] * rm[k][j]).sum::<f64>();
                aug[i][N + j] = d * b[i][j];
            }
        }
        (out, aug)
    }

    /// The transition of the six currents over one step with the drives held, Phi.
    #[cfg(test)]
    pub fn phi(&self) -> Mat {
        std::array::from_fn(|i| std::array::from_fn(|j| self.phi_cols[j][i]))
    }

    /// The response of the six currents to the drives held over one step, Gamma.
    #[cfg(test)]
    pub fn gamma(&self) -> Mat {
        std::array::from_fn(|i| std::array::from_fn(|j| self.gamma_cols[j][i]))
    }

    /// Adds `dv` times the difference of columns `j` and `l` of Gamma over the last fraction
    /// `rest` (in [0, 1]) of the step, interpolated linearly in the table, to `x`: a relay
    /// flip's voltage change on two lines. The table position is found once for all rows.
    fn add_gamma_tail(&self, x: &mut [f64; N], rest: f64, dv: f64, j: usize, l: usize) {
        let t = rest.clamp(0.0, 1.0) * PARTS as f64;
        let k = (t as usize).min(PARTS - 1);
        let f = t - k as f64;
        let (a, b) = (&self.tail_cols[k], &self.tail_cols[k + 1]);
        for i in 0..N {
            let gj = a[j][i] + f * (b[j][i] - a[j][i]);
            let gl = a[l][i] + f * (b[l][i] - a[l][i]);
            x[i] += dv * (gj - gl);
        }
    }

    /// Heat power of the loops at currents `i` \[W\].
    pub fn heat_power(&self, i: &[f64; 3]) -> f64 {
        (0..3).map(|k| self.r_loop[k] * i[k] * i[k]).sum()
    }

    /// The loops' torque at loop currents `i`, angle `x` (sector units), eccentricity factor `m`.
    pub fn loop_torque(&self, i: &[f64; 3], x: f64, m: f64) -> f64 {
        let k = crate::bldc::sector(x);
        (0..3).map(|j| self.ke_loop[j] * m * (SHAPE_A[k][j] + SHAPE_B[k][j] * x) * i[j]).sum()
    }

    /// One step of the shorted motor: like `ElecCoeffs::step` (`noise` as there), with the
    /// loops. Returns the saturated motor torque (phases and loops) and advances the loops' heat.
    pub fn step(
        &self,
        c: &ElecCoeffs,
        s: &mut ElecState,
        sh: &mut ShortState,
        w: f64,
        iref: f64,
        noise: &[f64; 3],
    ) -> StepTorque {
        let k = s.sector as usize;
        let x = s.angle;
        let f: [f64; 3] = std::array::from_fn(|i| SHAPE_A[k][i] + SHAPE_B[k][i] * x);
        let m = c.eccentricity_factor(x);
        let kf: [f64; 3] = std::array::from_fn(|i| c.ke[i] * m * f[i]);
        let kl: [f64; 3] = std::array::from_fn(|i| self.ke_loop[i] * m * f[i]);
        let sg = &REFERENCE_SIGNS[k];
        let ir = [sg[0] * iref - noise[0], sg[1] * iref - noise[1], sg[2] * iref - noise[2]];
        let r = s.relay;
        let v = c.half_vdc;
        let mut u = [0.0; N];
        for j in 0..3 {
            let n = (j + 1) % 3;
            u[j] = (r[j] - r[n]) * v - (kf[j] - kf[n]) * w;
            u[3 + j] = -kl[j] * w;
        }
        let x0 = [
            s.line_current[0],
            s.line_current[1],
            s.line_current[2],
            sh.loop_current[0],
            sh.loop_current[1],
            sh.loop_current[2],
        ];
        // x1 = Phi x0 + Gamma u, column by column: each row's terms are added in the order
        // j = 0..5 onto -0.0, as `Iterator::sum` of the row does (the row-wise form it was).
        let mut x1 = [-0.0; N];
        for j in 0..N {
            let (p, g) = (&self.phi_cols[j], &self.gamma_cols[j]);
            for i in 0..N {
                x1[i] += p[i] * x0[j] + g[i] * u[j];
            }
        }
        let inst = |x: &[f64; N]| {
            let p = phase_currents(&[x[0], x[1], x[2]]);
            (0..3).map(|i| kf[i] * p[i] + kl[i] * x[3 + i]).sum::<f64>()
        };
        let heat = |x: &[f64; N]| self.heat_power(&[x[3], x[4], x[5]]);
        let mut relay = r;
        let mut start = x0;
        let (mut t_start, mut q_start) = (inst(&start), heat(&start));
        let (mut lo, mut hi) = (t_start, t_start);
        let (mut tq, mut q, mut tau0) = (0.0, 0.0, 0.0f64);
        for _ in 0..6 {
            let (p0, p1) = (phase_currents(&[start[0], start[1], start[2]]), phase_currents(&[x1[0], x1[1], x1[2]]));
            let (mut first, mut who) = (f64::INFINITY, 3usize);
            for i in 0..3 {
                let thr = -relay[i] * c.band;
                let e1 = ir[i] - p1[i];
                if relay[i] * (e1 - thr) < 0.0 {
                    let e0 = ir[i] - p0[i];
                    let fr = if relay[i] * (e0 - thr) <= 0.0 { 0.0 } else { (e0 - thr) / (e0 - e1) };
                    if fr < first {
                        (first, who) = (fr, i);
                    }
                }
            }
            if who == 3 {
                break;
            }
            let mid: [f64; N] = std::array::from_fn(|j| start[j] + first * (x1[j] - start[j]));
            let tau_c = tau0 + first * (1.0 - tau0);
            let (t_mid, q_mid) = (inst(&mid), heat(&mid));
            tq += (tau_c - tau0) * 0.5 * (t_start + t_mid);
            q += (tau_c - tau0) * 0.5 * (q_start + q_mid);
            (lo, hi) = (fmin(lo, t_mid), fmax(hi, t_mid));
            // The phase voltage changes by -2 r V_dc/2: line `who` by that, line `who - 1` by
            // minus that, over the rest of the step.
            let dv = -relay[who] * 2.0 * v;
            relay[who] = -relay[who];
            let prev = (who + 2) % 3;
            self.add_gamma_tail(&mut x1, 1.0 - tau_c, dv, who, prev);
            (start, t_start, q_start, tau0) = (mid, t_mid, q_mid, tau_c);
        }
        let (t_end, q_end) = (inst(&x1), heat(&x1));
        tq += (1.0 - tau0) * 0.5 * (t_start + t_end);
        q += (1.0 - tau0) * 0.5 * (q_start + q_end);
        (lo, hi) = (fmin(lo, t_end), fmax(hi, t_end));
        s.line_current = [x1[0], x1[1], x1[2]];
        s.relay = relay;
        sh.loop_current = [x1[3], x1[4], x1[5]];
        sh.heat_energy += q * c.h;
        c.saturate_torque(tq, lo, hi)
    }
}

/// Gauss-Jordan inverse with partial pivoting of a symmetric positive definite matrix (the
/// inductance matrix: never singular, the loops' leakage k < 1 keeps it definite).
fn invert(a: &Mat) -> Mat {
    let mut m = *a;
    let mut inv = [[0.0; N]; N];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..N {
        let piv = (col..N).max_by(|&x, &y| m[x][col].abs().total_cmp(&m[y][col].abs())).expect("rows left");
        m.swap(col, piv);
        inv.swap(col, piv);
        let d = m[col][col];
        for j in 0..N {
            m[col][j] /= d;
            inv[col][j] /= d;
        }
        for r in 0..N {
            if r != col {
                let f = m[r][col];
                if f != 0.0 {
                    for j in 0..N {
                        m[r][j] -= f * m[col][j];
                        inv[r][j] -= f * inv[col][j];
                    }
                }
            }
        }
    }
    inv
}

/// The upper half (rows 0..6) of a 12 x 12 matrix [[P, G], [0, D]] whose lower half is known:
/// D = 0 for the augmented generator and its powers, D = I for their exponentials (exactly:
/// the series of a zero block is 1 and 0 to the bit). The lower rows are never stored or
/// multiplied: half the work of the full product, with the same bits (see `mul_half`).
type Half = [[f64; 2 * N]; N];

/// The upper half of A B, A = [[P, G], [0, *]], B = [[P', G'], [0, D]] with D = I if `unit`
/// else 0: [P P', P G' + G D]. Each entry sums its terms in the order k = 0..11 onto +0.0
/// as the full 12 x 12 product does; the terms that product adds through B's zero lower-left
/// block and D's zeros are all +-0 (the entries are finite), and adding +-0 to a sum that started at +0.0 changes no
/// bit (such a sum is never -0.0), so leaving them out is exact, and D = I's one term is G.
fn mul_half(a: &Half, b: &Half, unit: bool) -> Half {
    let mut c = [[0.0; 2 * N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik == 0.0 {
                continue; // as the full product: a zero row entry adds nothing
            }
            for j in 0..2 * N {
                c[i][j] += aik * b[k][j];
            }
        }
        if unit {
            for j in N..2 * N {
                c[i][j] += a[i][j];
            }
        }
    }
    c
}

/// Matrix exponential of [[X, Y], [0, 0]] (upper half given, the result's lower half is
/// [0, I]) by scaling and squaring with an 18-term Taylor series: after scaling the norm is
/// at most 1/2, where the series' truncation (2^-18 / 18!) is far below rounding. The full
/// 12 x 12 form's sequence of operations on the upper half, so the same bits (test
/// `the_half_exponential_is_the_full_one_bit_for_bit`).
fn expm_half(a: &Half) -> Half {
    // The lower rows' sums are 0: the maximum over the upper ones is the whole norm.
    let norm = a.iter().map(|r| r.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut sq = 0;
    let mut scale = 1.0;
    while norm * scale > 0.5 {
        scale *= 0.5;
        sq += 1;
    }
    let mut x = *a;
    for row in x.iter_mut() {
        for v in row.iter_mut() {
            *v *= scale;
        }
    }
    // e and the first term are the identity (lower half [0, I]).
    let mut e = [[0.0; 2 * N]; N];
    for i in 0..N {
        e[i][i] = 1.0;
    }
    let mut term = e;
    for n in 1..=18 {
        // The identity's D = I does not reach the upper half: `unit` is B's (x's: 0).
        term = mul_half(&term, &x, false);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v /= n as f64;
            }
        }
        for i in 0..N {
            for j in 0..2 * N {
                e[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..sq {
        e = mul_half(&e, &e, true);
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Ema, Fault, Inputs};
    use std::hash::{Hash, Hasher};

    /// A digest of the bits of a run's every output and state (loops included) at every
    /// communication point, `dt` apart (7.3 us: ends between grid points, the preview path).
    fn digest(faults: &[(Fault, f64)], rates: &[(Fault, f64)], noisy: bool, dt: f64, n: usize) -> u64 {
        let mut p = Params::reference();
        if noisy {
            p.position_noise = 1e-6;
            p.speed_noise = 0.05;
        }
        let mut e = Ema::new(p).unwrap();
        for &(f, v) in faults {
            e.set_fault(f, v).unwrap();
        }
        for &(f, r) in rates {
            e.set_fault_rate(f, r).unwrap();
        }
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for k in 1..=n {
            let t = k as f64 * dt;
            e.set_inputs(Inputs { command_position: 0.02 * (60.0 * t).sin(), load_torque: 500.0 }).unwrap();
            e.advance_to(t);
            let o = e.outputs();
            let st = e.state();
            let words = [
                e.time(),
                o.user_position,
                o.user_velocity,
                o.motor_position,
                o.motor_velocity,
                o.motor_torque,
                o.current_reference,
                e.short_torque(),
                e.short_heat_power(),
                e.short_heat_energy(),
            ];
            let more = st.elec.line_current.iter().chain(&st.short.loop_current).chain(&st.elec.relay);
            for w in words.iter().chain(more).chain([st.elec.angle, st.motor_torque].iter()) {
                w.to_bits().hash(&mut h);
            }
        }
        h.finish()
    }

    /// A run: name, fault levels, their rates, noisy sensors, communication step, points.
    type Case = (&'static str, Vec<(Fault, f64)>, Vec<(Fault, f64)>, bool, f64, usize);

    /// The coil-short trajectories bit for bit as recorded before the coil-short step was made
    /// fast (commit e0a3974): the speed work changes no bit.
    #[test]
    fn coil_short_trajectories_are_bit_for_bit_the_recorded_ones() {
        use Fault::*;
        let ecc = (Eccentricity, 0.3);
        let cases: [Case; 8] = [
            ("one phase", vec![(CoilShortA, 0.05)], vec![], false, 1e-5, 3000),
            ("one phase, off grid", vec![(CoilShortB, 0.1)], vec![], false, 7.3e-6, 3000),
            (
                "two phases, eccentric, noisy",
                vec![(CoilShortA, 0.05), (CoilShortC, 0.15), ecc],
                vec![],
                true,
                1e-5,
                3000,
            ),
            (
                "three phases, every fault, noisy, off grid",
                vec![
                    (CoilShortA, 0.1),
                    (CoilShortB, 0.2),
                    (CoilShortC, 0.3),
                    ecc,
                    (FrictionFactor, 3.0),
                    (Backlash, 2e-4),
                ],
                vec![],
                true,
                7.3e-6,
                3000,
            ),
            ("growing short", vec![(CoilShortA, 0.02)], vec![(CoilShortA, 2.0)], false, 1e-5, 1500),
            (
                "growing shorts, eccentric, noisy, off grid",
                vec![(CoilShortA, 0.02), (CoilShortB, 0.1), ecc],
                vec![(CoilShortA, 2.0), (CoilShortB, 1.0)],
                true,
                7.3e-6,
                1500,
            ),
            (
                "fixed short, growing eccentricity and friction",
                vec![(CoilShortC, 0.1), (Eccentricity, 0.1)],
                vec![(Eccentricity, 2.0), (FrictionFactor, 20.0)],
                true,
                1e-5,
                3000,
            ),
            ("short clamped at its maximum", vec![(CoilShortA, 0.25)], vec![(CoilShortA, 50.0)], false, 1e-5, 1500),
        ];
        let mut got = vec![];
        for (name, f, r, noisy, dt, n) in &cases {
            let d = digest(f, r, *noisy, *dt, *n);
            println!("{name}: {d:#018x}");
            got.push(d);
        }
        let recorded: [u64; 8] = [
            0x6d7587ec11e974a1,
            0x3e42597b4fef2926,
            0xeeae82619f9d1924,
            0xc05cd404114d36f4,
            0x5deb323438df8723,
            0x1580c9a55603fe0c,
            0x480aaed0405b88ee,
            0x01bc33dd1f9a6a95,
        ];
        assert_eq!(got, recorded);
    }

    // The full 12 x 12 forms the half ones replaced (as of e0a3974), as their reference.
    type Big = [[f64; 2 * N]; 2 * N];

    fn mul(a: &Big, b: &Big) -> Big {
        let mut c = [[0.0; 2 * N]; 2 * N];
        for i in 0..2 * N {
            for k in 0..2 * N {
                if a[i][k] != 0.0 {
                    for j in 0..2 * N {
                        c[i][j] += a[i][k] * b[k][j];
                    }
                }
            }
        }
        c
    }

    /// Matrix exponential by scaling and squaring with an 18-term Taylor series: after scaling the
    /// norm is at most 1/2, where the series' truncation (2^-18 / 18!) is far below rounding.
    fn expm(a: &Big) -> Big {
        let norm = a.iter().map(|r| r.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
        let mut sq = 0;
        let mut scale = 1.0;
        while norm * scale > 0.5 {
            scale *= 0.5;
            sq += 1;
        }
        let mut x = *a;
        for row in x.iter_mut() {
            for v in row.iter_mut() {
                *v *= scale;
            }
        }
        let mut e = [[0.0; 2 * N]; 2 * N];
        let mut term = [[0.0; 2 * N]; 2 * N];
        for i in 0..2 * N {
            e[i][i] = 1.0;
            term[i][i] = 1.0;
        }
        for n in 1..=18 {
            term = mul(&term, &x);
            for row in term.iter_mut() {
                for v in row.iter_mut() {
                    *v /= n as f64;
                }
            }
            for i in 0..2 * N {
                for j in 0..2 * N {
                    e[i][j] += term[i][j];
                }
            }
        }
        for _ in 0..sq {
            e = mul(&e, &e);
        }
        e
    }

    fn full(h: &Half, unit: bool) -> Big {
        let mut m = [[0.0; 2 * N]; 2 * N];
        m[..N].copy_from_slice(h);
        if unit {
            for i in N..2 * N {
                m[i][i] = 1.0;
            }
        }
        m
    }

    #[test]
    fn the_half_exponential_is_the_full_one_bit_for_bit() {
        // The generators of short combinations up to the range's end, at h and at shortened
        // steps (the preview), their exponentials and their products.
        let p = Params::reference();
        let mut cases = 0;
        for sa in [0.0, 0.01, 0.05, 0.17, 0.3] {
            for (sb, sc) in [(0.0, 0.0), (0.02, 0.0), (0.3, 0.11), (0.0, 0.25)] {
                for h in [p.step, 0.37 * p.step, 1e-3 * p.step] {
                    if sa + sb + sc == 0.0 {
                        continue;
                    }
                    let (_, g) = ShortCoeffs::loops(&p, [sa, sb, sc], h);
                    let (e_half, e_full) = (expm_half(&g), expm(&full(&g, false)));
                    let (p_half, p_full) = (mul_half(&e_half, &e_half, true), mul(&e_full, &e_full));
                    for i in 0..2 * N {
                        for j in 0..2 * N {
                            let (eh, ph) = if i < N {
                                (e_half[i][j], p_half[i][j])
                            } else {
                                (full(&e_half, true)[i][j], full(&p_half, true)[i][j])
                            };
                            assert_eq!(eh.to_bits(), e_full[i][j].to_bits(), "exp ({i}, {j})");
                            assert_eq!(ph.to_bits(), p_full[i][j].to_bits(), "square ({i}, {j})");
                        }
                    }
                    cases += 1;
                }
            }
        }
        assert!(cases > 50);
    }
}
