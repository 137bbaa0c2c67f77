//! The four progressive faults of the paper (friction, backlash, coil short per phase, static
//! eccentricity): the one fault table, from which the FMU's fault parameters, their growth
//! rates, the modelDescription and the docs follow. Each level is a plain number that may
//! change between steps, and each may grow by itself at a set rate, so a fault progresses
//! during one co-simulation: level(t) = level set + rate * (t - time it was set), clamped to
//! the fault's range. Every value is checked against its documented range before it is
//! accepted.

use crate::error::{check, ModelError};
use serde::{Deserialize, Serialize};

/// One fault parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Fault {
    /// `fault.friction_factor`: dry friction as a multiple of nominal.
    FrictionFactor,
    /// `fault.backlash`: free play of the transmission \[rad\].
    Backlash,
    /// `fault.coil_short_a`: shorted fraction of phase a's turns.
    CoilShortA,
    /// `fault.coil_short_b`: shorted fraction of phase b's turns.
    CoilShortB,
    /// `fault.coil_short_c`: shorted fraction of phase c's turns.
    CoilShortC,
    /// `fault.eccentricity`: rotor static eccentricity ratio.
    Eccentricity,
}

impl Fault {
    /// Every fault, in the order of the FMU's variables.
    pub const ALL: [Fault; 6] = [
        Fault::FrictionFactor,
        Fault::Backlash,
        Fault::CoilShortA,
        Fault::CoilShortB,
        Fault::CoilShortC,
        Fault::Eccentricity,
    ];

    /// The FMU variable name ("fault.friction_factor", ...).
    pub fn name(self) -> &'static str {
        match self {
            Fault::FrictionFactor => "fault.friction_factor",
            Fault::Backlash => "fault.backlash",
            Fault::CoilShortA => "fault.coil_short_a",
            Fault::CoilShortB => "fault.coil_short_b",
            Fault::CoilShortC => "fault.coil_short_c",
            Fault::Eccentricity => "fault.eccentricity",
        }
    }

    /// The index of the fault in `Fault::ALL`.
    pub fn index(self) -> usize {
        Fault::ALL.iter().position(|&g| g == self).expect("every fault is in ALL")
    }

    /// The FMU variable name of the fault's growth rate ("fault.friction_rate", ...).
    pub fn rate_name(self) -> &'static str {
        match self {
            Fault::FrictionFactor => "fault.friction_rate",
            Fault::Backlash => "fault.backlash_rate",
            Fault::CoilShortA => "fault.coil_short_a_rate",
            Fault::CoilShortB => "fault.coil_short_b_rate",
            Fault::CoilShortC => "fault.coil_short_c_rate",
            Fault::Eccentricity => "fault.eccentricity_rate",
        }
    }

    /// The FMI unit name of the growth rate: the fault's unit per second.
    pub fn rate_unit(self) -> &'static str {
        match self {
            Fault::Backlash => "rad/s",
            _ => "1/s",
        }
    }

    /// What the growth rate is, for the FMU's description.
    pub fn rate_description(self) -> String {
        format!(
            "Growth of {} per simulated second: from the time the level (or this rate) is set, \
             the level in force is the level set + rate * time since, clamped to [{}, {}]; 0 = constant",
            self.name(),
            self.range().0,
            self.range().1
        )
    }

    /// Valid range of the growth rate (inclusive): either way, at most the whole range of the
    /// fault per millisecond (faster is no longer a progressive fault).
    pub fn rate_range(self) -> (f64, f64) {
        let (lo, hi) = self.range();
        let max = (hi - lo) * 1e3;
        (-max, max)
    }

    /// The FMI unit name.
    pub fn unit(self) -> &'static str {
        match self {
            Fault::Backlash => "rad",
            _ => "1",
        }
    }

    /// What the fault is, for the FMU's description.
    pub fn description(self) -> &'static str {
        match self {
            Fault::FrictionFactor => {
                "Dry friction (static and dynamic, motor and user) as a multiple \
                of the nominal friction (1 = nominal, the paper's NC)"
            }
            Fault::Backlash => "Total free play of the transmission downstream of the reducer, at the user side",
            Fault::CoilShortA => "Fraction of shorted turns in phase a (C_e,a = 1 - value)",
            Fault::CoilShortB => "Fraction of shorted turns in phase b (C_e,b = 1 - value)",
            Fault::CoilShortC => "Fraction of shorted turns in phase c (C_e,c = 1 - value)",
            Fault::Eccentricity => "Static rotor eccentricity ratio zeta: k_e,i scaled by (1 + zeta cos theta_r)",
        }
    }

    /// Valid range (inclusive).
    pub fn range(self) -> (f64, f64) {
        match self {
            Fault::FrictionFactor => (0.0, 10.0),
            Fault::Backlash => (0.0, 1e-3),
            Fault::CoilShortA | Fault::CoilShortB | Fault::CoilShortC => (0.0, 0.3),
            Fault::Eccentricity => (0.0, 0.3),
        }
    }

    /// Value in the paper's nominal conditions: nominal friction and a small backlash, no
    /// coil short, no eccentricity.
    pub fn nominal(self) -> f64 {
        match self {
            Fault::FrictionFactor => 1.0,
            Fault::Backlash => 1e-5,
            _ => 0.0,
        }
    }

    /// The fault named `name` ("fault.backlash" ...).
    pub fn from_name(name: &str) -> Option<Fault> {
        Fault::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// The level set of every fault, its growth rate and when it was set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Faults {
    pub(crate) friction_factor: f64,
    pub(crate) backlash: f64,
    pub(crate) coil_short: [f64; 3],
    pub(crate) eccentricity: f64,
    /// Growth per simulated second, in `Fault::ALL` order.
    pub(crate) rate: [f64; 6],
    /// The model time each level (or its rate) was last set \[s\], in `Fault::ALL` order.
    pub(crate) since: [f64; 6],
}

impl Default for Faults {
    fn default() -> Faults {
        Faults::nominal()
    }
}

impl Faults {
    /// The paper's nominal conditions.
    pub fn nominal() -> Faults {
        Faults {
            friction_factor: Fault::FrictionFactor.nominal(),
            backlash: Fault::Backlash.nominal(),
            coil_short: [0.0; 3],
            eccentricity: 0.0,
            rate: [0.0; 6],
            since: [0.0; 6],
        }
    }

    /// The growth rate of fault `f` (per simulated second).
    pub fn rate(&self, f: Fault) -> f64 {
        self.rate[f.index()]
    }

    /// The model time at which fault `f`'s level (or rate) was last set \[s\].
    pub fn since(&self, f: Fault) -> f64 {
        self.since[f.index()]
    }

    /// Whether any fault grows (a non-zero rate).
    pub fn growing(&self) -> bool {
        self.rate.iter().any(|&r| r != 0.0)
    }

    /// The level of fault `f` in force at model time `t`: the level set plus its growth since,
    /// clamped to the range (exactly the level set when the rate is 0).
    pub fn level_at(&self, f: Fault, t: f64) -> f64 {
        let k = f.index();
        let (v, r) = (self.get(f), self.rate[k]);
        if r == 0.0 {
            return v;
        }
        let (lo, hi) = f.range();
        crate::bldc::clamp(v + r * (t - self.since[k]).max(0.0), lo, hi)
    }

    /// Every level in force at model time `t`, as the levels of a fault set that does not
    /// grow (what the model's coefficients are built from).
    pub fn at(&self, t: f64) -> Faults {
        let mut now = Faults { rate: [0.0; 6], since: [t; 6], ..self.clone() };
        for f in Fault::ALL {
            now.put(f, self.level_at(f, t));
        }
        now
    }

    /// Sets growth rate `f` after checking it is finite and in range; on error nothing changes.
    /// (The model re-anchors the level at its time first: `Ema::set_fault_rate`.)
    pub fn set_rate(&mut self, f: Fault, v: f64) -> Result<(), ModelError> {
        let (lo, hi) = f.rate_range();
        check(f.rate_name(), v, lo, hi)?;
        self.rate[f.index()] = v;
        Ok(())
    }

    /// Restarts the growth of `f` at model time `t`: its level set becomes the level in force
    /// then, so the level stays continuous when its rate changes.
    pub(crate) fn anchor(&mut self, f: Fault, t: f64) {
        let v = self.level_at(f, t);
        self.put(f, v);
        self.since[f.index()] = t;
    }

    /// Marks every level as set at model time `t`.
    pub(crate) fn set_since(&mut self, f: Fault, t: f64) {
        self.since[f.index()] = t;
    }

    fn put(&mut self, f: Fault, v: f64) {
        match f {
            Fault::FrictionFactor => self.friction_factor = v,
            Fault::Backlash => self.backlash = v,
            Fault::CoilShortA => self.coil_short[0] = v,
            Fault::CoilShortB => self.coil_short[1] = v,
            Fault::CoilShortC => self.coil_short[2] = v,
            Fault::Eccentricity => self.eccentricity = v,
        }
    }

    /// The level of fault `f`.
    pub fn get(&self, f: Fault) -> f64 {
        match f {
            Fault::FrictionFactor => self.friction_factor,
            Fault::Backlash => self.backlash,
            Fault::CoilShortA => self.coil_short[0],
            Fault::CoilShortB => self.coil_short[1],
            Fault::CoilShortC => self.coil_short[2],
            Fault::Eccentricity => self.eccentricity,
        }
    }

    /// Sets one fault after checking it is finite and in range; on error nothing changes.
    pub fn set(&mut self, f: Fault, v: f64) -> Result<(), ModelError> {
        let (lo, hi) = f.range();
        check(f.name(), v, lo, hi)?;
        self.put(f, v);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_ranges_and_nominal() {
        let names: Vec<&str> = Fault::ALL.iter().map(|f| f.name()).collect();
        assert_eq!(
            names,
            [
                "fault.friction_factor",
                "fault.backlash",
                "fault.coil_short_a",
                "fault.coil_short_b",
                "fault.coil_short_c",
                "fault.eccentricity"
            ]
        );
        let n = Faults::nominal();
        for f in Fault::ALL {
            let (lo, hi) = f.range();
            assert!(lo <= f.nominal() && f.nominal() <= hi);
            assert_eq!(n.get(f), f.nominal());
            assert_eq!(Fault::from_name(f.name()), Some(f));
            assert!(!f.description().is_empty() && !f.unit().is_empty());
        }
        assert_eq!(Fault::Backlash.unit(), "rad");
    }

    #[test]
    fn set_rejects_out_of_range_and_keeps_value() {
        let mut f = Faults::nominal();
        for (fault, bad) in [
            (Fault::FrictionFactor, -0.1),
            (Fault::Backlash, 2e-3),
            (Fault::CoilShortB, f64::NAN),
            (Fault::Eccentricity, f64::INFINITY),
        ] {
            let e = f.set(fault, bad).unwrap_err();
            assert_eq!(e.name(), fault.name());
            assert!(e.to_string().contains(fault.name()));
            assert_eq!(e.range(), fault.range());
            assert_eq!(f, Faults::nominal());
        }
        f.set(Fault::CoilShortC, 0.2).unwrap();
        assert_eq!(f.get(Fault::CoilShortC), 0.2);
        let e = f.set_rate(Fault::Eccentricity, f64::NAN).unwrap_err();
        assert_eq!(e.name(), "fault.eccentricity_rate");
        assert!(f.set_rate(Fault::Backlash, 1.01).is_err(), "above the whole range per ms");
        assert_eq!(f.rate(Fault::Backlash), 0.0);
    }

    #[test]
    fn rate_names_units_and_ranges() {
        let names: Vec<&str> = Fault::ALL.iter().map(|f| f.rate_name()).collect();
        assert_eq!(
            names,
            [
                "fault.friction_rate",
                "fault.backlash_rate",
                "fault.coil_short_a_rate",
                "fault.coil_short_b_rate",
                "fault.coil_short_c_rate",
                "fault.eccentricity_rate"
            ]
        );
        assert_eq!(Fault::Backlash.rate_unit(), "rad/s");
        assert_eq!(Fault::FrictionFactor.rate_unit(), "1/s");
        assert_eq!(Fault::FrictionFactor.rate_range(), (-1e4, 1e4));
        assert!(Fault::CoilShortA.rate_description().contains("clamped to [0, 0.3]"));
        for (k, f) in Fault::ALL.into_iter().enumerate() {
            assert_eq!(f.index(), k);
        }
    }

    #[test]
    fn a_level_grows_at_its_rate_from_when_it_was_set_and_clamps_at_the_range() {
        let mut f = Faults::nominal();
        f.set(Fault::FrictionFactor, 1.0).unwrap();
        f.set_rate(Fault::FrictionFactor, 2.5).unwrap();
        // The health example's case: 1 + 2.5 / s over 2 s is 6.
        assert_eq!(f.level_at(Fault::FrictionFactor, 2.0), 6.0);
        assert_eq!(f.level_at(Fault::FrictionFactor, 0.0), 1.0);
        // Clamped at the top of the range (10) from 3.6 s on.
        assert_eq!(f.level_at(Fault::FrictionFactor, 3.6), 10.0);
        assert_eq!(f.level_at(Fault::FrictionFactor, 100.0), 10.0);
        // ... and at the bottom when it shrinks; before it was set it is the level set.
        f.set_rate(Fault::CoilShortB, -0.1).unwrap();
        f.set(Fault::CoilShortB, 0.05).unwrap();
        f.set_since(Fault::CoilShortB, 1.0);
        assert!((f.level_at(Fault::CoilShortB, 1.2) - 0.03).abs() < 1e-15);
        assert_eq!(f.level_at(Fault::CoilShortB, 2.0), 0.0);
        assert_eq!(f.level_at(Fault::CoilShortB, 0.5), 0.05);
        // Re-anchoring keeps the level continuous.
        f.anchor(Fault::FrictionFactor, 1.0);
        assert_eq!((f.get(Fault::FrictionFactor), f.since(Fault::FrictionFactor)), (3.5, 1.0));
        assert_eq!(f.level_at(Fault::FrictionFactor, 2.0), 6.0);
        let now = f.at(2.0);
        assert!(!now.growing() && now.get(Fault::FrictionFactor) == 6.0 && now.get(Fault::CoilShortB) == 0.0);
        // Rate 0: exactly the level set, at any time.
        let n = Faults::nominal();
        assert!(!n.growing());
        for f in Fault::ALL {
            assert_eq!(n.level_at(f, 1e9).to_bits(), f.nominal().to_bits());
        }
    }
}
