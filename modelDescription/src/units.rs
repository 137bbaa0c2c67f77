//! The unit table: every FMI unit name the project uses, its SI base-unit exponents and its
//! display units. `ModelDescription::check` rejects a variable whose unit is not listed, so
//! a new physical parameter with a new unit fails a test instead of producing XML with an
//! undefined unit.

/// A display unit: `value_display = factor * value_unit` (FMI 2.0, offset 0 here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnitDef {
    /// The display unit's name, as `displayUnit` and `<DisplayUnit name=..>` write it (e.g. `deg`).
    pub name: &'static str,
    /// The factor from the unit to the display unit (`180/pi` for `rad` to `deg`).
    pub factor: f64,
}

/// Exponents of the SI base units (plus rad, as FMI 2.0 keeps it separate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitDef {
    /// The FMI unit name, as the `unit` attribute writes it: products with `.`, powers as digits
    /// (`kg.m2`, `N.m/rad`); `1` for dimensionless.
    pub name: &'static str,
    /// Exponent of the kilogram.
    pub kg: i32,
    /// Exponent of the metre.
    pub m: i32,
    /// Exponent of the second.
    pub s: i32,
    /// Exponent of the ampere.
    pub a: i32,
    /// Exponent of the radian, kept apart from dimensionless 1 (so `N.m/rad` is not `N.m`).
    pub rad: i32,
    /// Its display units; the first is the one [`display_unit_for`] gives the variables.
    pub display: &'static [DisplayUnitDef],
}

impl UnitDef {
    /// Non-zero exponents as `BaseUnit` attributes, in XSD attribute order.
    pub fn exponents(&self) -> Vec<(&'static str, i32)> {
        [("kg", self.kg), ("m", self.m), ("s", self.s), ("A", self.a), ("rad", self.rad)]
            .into_iter()
            .filter(|(_, e)| *e != 0)
            .collect()
    }
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

const fn u(
    name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    a: i32,
    rad: i32,
    display: &'static [DisplayUnitDef],
) -> UnitDef {
    UnitDef { name, kg, m, s, a, rad, display }
}

/// Every unit the variables may use, with its base-unit exponents and display units. Mechanical
/// units are written as FMI names ("N.m", "kg.m2").
pub const UNITS: &[UnitDef] = &[
    // Dimensionless quantities carry the unit "1" so every parameter names its unit.
    u("1", 0, 0, 0, 0, 0, &[]),
    u("rad", 0, 0, 0, 0, 1, &[DisplayUnitDef { name: "deg", factor: DEG }]),
    u("rad/s", 0, 0, -1, 0, 1, &[DisplayUnitDef { name: "deg/s", factor: DEG }]),
    u("rad/s2", 0, 0, -2, 0, 1, &[DisplayUnitDef { name: "deg/s2", factor: DEG }]),
    u("N.m", 1, 2, -2, 0, 0, &[]),
    u("N.m/A", 1, 2, -2, -1, 0, &[]),
    u("N.m/rad", 1, 2, -2, 0, -1, &[]),
    u("N.m.s/rad", 1, 2, -1, 0, -1, &[]),
    u("kg.m2", 1, 2, 0, 0, 0, &[]),
    u("A", 0, 0, 0, 1, 0, &[]),
    u("V", 1, 2, -3, -1, 0, &[]),
    u("V/A", 1, 2, -3, -2, 0, &[]),
    u("V.s/rad", 1, 2, -2, -1, -1, &[]),
    u("V.s/A", 1, 2, -2, -2, 0, &[]),
    u("A/rad", 0, 0, 0, 1, -1, &[]),
    u("A.s/rad", 0, 0, 1, 1, -1, &[]),
    u("V/rad", 1, 2, -3, -1, -1, &[]),
    u("Ohm", 1, 2, -3, -2, 0, &[]),
    u("H", 1, 2, -2, -2, 0, &[]),
    u("s", 0, 0, 1, 0, 0, &[]),
    u("1/s", 0, 0, -1, 0, 0, &[]),
    u("Hz", 0, 0, -1, 0, 0, &[]),
    u("rad/s/A", 0, 0, -1, -1, 1, &[]),
    u("m", 0, 1, 0, 0, 0, &[]),
    u("W", 1, 2, -3, 0, 0, &[]),
    u("J", 1, 2, -2, 0, 0, &[]),
];

/// The definition of a unit name, if the table has it.
pub fn lookup(name: &str) -> Option<&'static UnitDef> {
    UNITS.iter().find(|u| u.name == name)
}

/// A display unit name, if some unit of the table declares it.
pub fn display_lookup(name: &str) -> Option<&'static DisplayUnitDef> {
    UNITS.iter().flat_map(|u| u.display.iter()).find(|d| d.name == name)
}

/// The display unit shown for a unit: degrees for angles and angular rates.
pub fn display_unit_for(unit: Option<&'static str>) -> Option<&'static str> {
    unit.and_then(lookup).and_then(|u| u.display.first()).map(|d| d.name)
}

/// Normalises a physics unit name to the FMI form: "" means no unit attribute; "1" stays
/// the dimensionless unit "1".
pub fn fmi_unit(unit: &'static str) -> Option<&'static str> {
    match unit {
        "" => None,
        u => Some(u),
    }
}
