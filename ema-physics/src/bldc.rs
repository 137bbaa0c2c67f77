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
//! that is what keeps the outputs nearly independent of the step size.

use serde::{Deserialize, Serialize};

/// Unit trapezoid f_a of eq. 3 (E = 1) as a function of the angle in 30-degree sectors, x in
/// [0, 12): rises on [0,1), +1 on [1,5), falls on [5,7), -1 on [7,11), rises on [11,12).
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
    [0.0, -1.0, 1.0],  // 0-30
    [1.0, -1.0, 0.0],  // 30-60
    [1.0, -1.0, 0.0],  // 60-90
    [1.0, 0.0, -1.0],  // 90-120
    [1.0, 0.0, -1.0],  // 120-150
    [0.0, 1.0, -1.0],  // 150-180
    [0.0, 1.0, -1.0],  // 180-210
    [-1.0, 1.0, 0.0],  // 210-240
    [-1.0, 1.0, 0.0],  // 240-270
    [-1.0, 0.0, 1.0],  // 270-300
    [-1.0, 0.0, 1.0],  // 300-330
    [0.0, -1.0, 1.0],  // 330-360
];

/// Sector index of an angle in sector units (robust to the angle sitting exactly at 12).
#[inline(always)]
pub fn sector(angle: f64) -> usize {
    (angle as usize).min(11)
}

/// Unit back-EMF shapes (f_a, f_b, f_c) at an angle in sector units.
#[inline(always)]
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

/// Electrical state: line-to-line currents I_1..I_3, relay outputs (+1/-1 for +-V_dc/2) and the
/// electrical angle in sector units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElecState {
    pub line_current: [f64; 3],
    pub relay: [f64; 3],
    pub angle: f64,
}

impl Default for ElecState {
    fn default() -> ElecState {
        // All relays on the same side: zero line voltages, so a model at rest stays at rest.
        ElecState { line_current: [0.0; 3], relay: [1.0; 3], angle: 0.0 }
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

impl ElecCoeffs {
    /// Back-EMF constants k_e,i (eq. 6) at an angle in sector units.
    #[inline(always)]
    pub fn ke_at(&self, angle: f64) -> [f64; 3] {
        // cos is only paid for with an eccentricity fault; the branch is perfectly predicted.
        let m = if self.eccentricity != 0.0 {
            1.0 + self.eccentricity * (angle * (std::f64::consts::PI / 6.0)).cos()
        } else {
            1.0
        };
        [self.ke[0] * m, self.ke[1] * m, self.ke[2] * m]
    }

    /// Advances the electrical state by one step at motor speed `w` with reference current
    /// amplitude `iref`; returns the step-averaged, saturated motor torque.
    #[inline(always)]
    pub fn step(&self, s: &mut ElecState, w: f64, iref: f64) -> f64 {
        let k = sector(s.angle);
        let f = shapes(s.angle);
        let ke = self.ke_at(s.angle);
        let kf = [ke[0] * f[0], ke[1] * f[1], ke[2] * f[2]];
        let sg = &REFERENCE_SIGNS[k];
        let ir = [sg[0] * iref, sg[1] * iref, sg[2] * iref];
        let e = [kf[0] * w, kf[1] * w, kf[2] * w];
        let el = [e[0] - e[1], e[1] - e[2], e[2] - e[0]];

        let mut line = s.line_current;
        let mut relay = s.relay;
        let mut rem = 1.0f64;
        let mut tq = 0.0;
        const MAX_EVENTS: usize = 6;
        for iter in 0..=MAX_EVENTS {
            let v = [relay[0] * self.half_vdc, relay[1] * self.half_vdc, relay[2] * self.half_vdc];
            let u = [v[0] - v[1] - el[0], v[1] - v[2] - el[1], v[2] - v[0] - el[2]];
            let (a, g) = if rem == 1.0 {
                (self.decay, self.gain)
            } else {
                let a = (-self.r_over_l * self.h * rem).exp();
                (a, (1.0 - a) / self.r_ll)
            };
            let end = [a * line[0] + g * u[0], a * line[1] + g * u[1], a * line[2] + g * u[2]];
            let p0 = phase_currents(&line);
            let p1 = phase_currents(&end);
            let mut first = f64::INFINITY;
            let mut who = 3usize;
            if iter < MAX_EVENTS {
                for i in 0..3 {
                    // Relay at +1 switches when the error falls below -band, at -1 when it
                    // rises above +band.
                    let thr = -relay[i] * self.band;
                    let e1 = ir[i] - p1[i];
                    if relay[i] * (e1 - thr) < 0.0 {
                        let e0 = ir[i] - p0[i];
                        let frac = if relay[i] * (e0 - thr) <= 0.0 { 0.0 } else { (e0 - thr) / (e0 - e1) };
                        if frac < first {
                            first = frac;
                            who = i;
                        }
                    }
                }
            }
            if who == 3 {
                tq += rem * 0.5 * (kf[0] * (p0[0] + p1[0]) + kf[1] * (p0[1] + p1[1]) + kf[2] * (p0[2] + p1[2]));
                line = end;
                break;
            }
            let dt = first * rem;
            let a = (-self.r_over_l * self.h * dt).exp();
            let g = (1.0 - a) / self.r_ll;
            let mid = [a * line[0] + g * u[0], a * line[1] + g * u[1], a * line[2] + g * u[2]];
            let pm = phase_currents(&mid);
            tq += dt * 0.5 * (kf[0] * (p0[0] + pm[0]) + kf[1] * (p0[1] + pm[1]) + kf[2] * (p0[2] + pm[2]));
            line = mid;
            relay[who] = -relay[who];
            rem -= dt;
        }
        s.line_current = line;
        s.relay = relay;
        tq.clamp(-self.torque_max, self.torque_max)
    }
}
