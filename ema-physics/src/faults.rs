//! The four progressive faults of the paper (friction, backlash, coil short per phase, static
//! eccentricity). Each is a plain number that may change between steps, since faults grow during
//! a run; every value is checked against its documented range before it is accepted.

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

/// The current level of every fault.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Faults {
    pub(crate) friction_factor: f64,
    pub(crate) backlash: f64,
    pub(crate) coil_short: [f64; 3],
    pub(crate) eccentricity: f64,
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
        match f {
            Fault::FrictionFactor => self.friction_factor = v,
            Fault::Backlash => self.backlash = v,
            Fault::CoilShortA => self.coil_short[0] = v,
            Fault::CoilShortB => self.coil_short[1] = v,
            Fault::CoilShortC => self.coil_short[2] = v,
            Fault::Eccentricity => self.eccentricity = v,
        }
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
    }
}
