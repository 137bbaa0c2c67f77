//! The lookup from value reference to variable that every get and set call makes, once per
//! value: a table per base type built with the [`Description`](crate::Description), so the
//! lookup is one bounds-checked load instead of a walk through the variable list (the
//! models' tables hold some fifty variables, the parameters last).
//!
//! Value references of these models are small and nearly dense (inputs 1.., outputs 10..,
//! switches 100.., faults 200.., parameters 1000 + index), so a table indexed by the value
//! reference itself serves them; a model whose value references are sparse (the largest far
//! above the count) gets sorted pairs searched by bisection instead. Either answers exactly
//! what the linear search answers, the first variable of that base type with that value
//! reference ([`VrIndex::search`], which the tests compare it with).

use model_description::{BaseType, Causality, Variability, Variable};

const TYPES: [BaseType; 4] = [BaseType::Real, BaseType::Integer, BaseType::Boolean, BaseType::String];

/// The direct table's largest affordable length beyond the variable count: 4 bytes a slot,
/// so at most about 16 KiB of empty slots per base type.
const SLACK: usize = 4096;

fn type_slot(ty: BaseType) -> usize {
    match ty {
        BaseType::Real => 0,
        BaseType::Integer => 1,
        BaseType::Boolean => 2,
        BaseType::String => 3,
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Table {
    /// The entry of value reference `vr` at index `vr`; [`Entry::NONE`] where none is.
    Direct(Vec<Entry>),
    /// (value reference, entry), sorted by value reference, first variable kept.
    Sorted(Vec<(u32, Entry)>),
}

/// A variable as the get and set functions see it: where its row is, and what the set
/// functions check (kept in the table itself, so that finding a value reference and
/// checking a value that passes is one load from the table, never the variable's row with
/// its names, descriptions and units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// [`Variable::real_range`]: min and max of a Real, infinite where not given.
    pub lo: f64,
    /// [`Variable::real_range`]: the inclusive upper bound (infinite where not given).
    pub hi: f64,
    /// Position of the variable in the variable list.
    pub position: u32,
    /// The variable's causality, which with its variability decides where it may be set.
    pub causality: Causality,
    /// The variable's variability.
    pub variability: Variability,
    /// [`crate::set_class`] of causality and variability: the index into the layer's
    /// [`crate::Layer::SET_MASKS`].
    pub class: u8,
}

impl Entry {
    /// A direct table's slot that no variable has.
    const NONE: Entry = Entry {
        lo: 0.0,
        hi: 0.0,
        position: u32::MAX,
        causality: Causality::Local,
        variability: Variability::Constant,
        class: crate::set_class(Causality::Local, Variability::Constant) as u8,
    };

    fn of(position: usize, v: &Variable) -> Entry {
        let (lo, hi) = v.real_range();
        let class = crate::set_class(v.causality, v.variability) as u8;
        Entry { lo, hi, position: position as u32, causality: v.causality, variability: v.variability, class }
    }
}

/// Value reference to variable, per base type.
#[derive(Debug, Clone, PartialEq)]
pub struct VrIndex {
    tables: [Table; 4],
}

impl VrIndex {
    /// Builds the index of a variable list: per base type, a table indexed by the value
    /// reference when the largest is below the variable count plus 4096, sorted pairs
    /// searched by bisection otherwise. Of several variables of one base type with the same
    /// value reference the first is found, as by [`VrIndex::search`] (the table check,
    /// `ModelDescription::check`, refuses such tables anyway). Panics on a list of
    /// `u32::MAX` variables or more.
    pub fn new(variables: &[Variable]) -> VrIndex {
        assert!(variables.len() < u32::MAX as usize, "a variable list longer than a value reference can count");
        let tables = TYPES.map(|ty| {
            let mut pairs: Vec<(u32, Entry)> = Vec::new();
            for (pos, v) in variables.iter().enumerate().filter(|(_, v)| v.base_type() == ty) {
                pairs.push((v.value_reference, Entry::of(pos, v)));
            }
            // Stable: among equal value references the first variable stays first.
            pairs.sort_by_key(|&(vr, _)| vr);
            pairs.dedup_by_key(|&mut (vr, _)| vr);
            let max = pairs.last().map_or(0, |&(vr, _)| vr as usize);
            if max < pairs.len() + SLACK {
                let mut direct = vec![Entry::NONE; if pairs.is_empty() { 0 } else { max + 1 }];
                for &(vr, e) in &pairs {
                    direct[vr as usize] = e;
                }
                Table::Direct(direct)
            } else {
                Table::Sorted(pairs)
            }
        });
        VrIndex { tables }
    }

    /// The entry of the first variable of base type `ty` with this value reference.
    #[inline]
    pub fn lookup(&self, vr: u32, ty: BaseType) -> Option<&Entry> {
        match &self.tables[type_slot(ty)] {
            Table::Direct(t) => t.get(vr as usize).filter(|e| e.position != u32::MAX),
            Table::Sorted(t) => t.binary_search_by_key(&vr, |&(r, _)| r).ok().map(|i| &t[i].1),
        }
    }

    /// Position in the variable list of the first variable of base type `ty` with this
    /// value reference.
    #[inline]
    pub fn position(&self, vr: u32, ty: BaseType) -> Option<usize> {
        self.lookup(vr, ty).map(|e| e.position as usize)
    }

    /// Whether the table of `ty` is the direct one (for the tests of both kinds).
    pub fn is_direct(&self, ty: BaseType) -> bool {
        matches!(self.tables[type_slot(ty)], Table::Direct(_))
    }

    /// The linear search the index replaces: the reference it is tested against.
    pub fn search(variables: &[Variable], vr: u32, ty: BaseType) -> Option<usize> {
        variables.iter().position(|v| v.value_reference == vr && v.base_type() == ty)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Variability;

    fn real(vr: u32) -> Variable {
        Variable::real_input(&format!("r{vr}"), vr, None, "", 0.0)
    }

    fn boolean(vr: u32) -> Variable {
        Variable::boolean_parameter(&format!("b{vr}"), vr, Variability::Fixed, "", false)
    }

    fn integer(vr: u32) -> Variable {
        Variable::integer_parameter(&format!("i{vr}"), vr, Variability::Fixed, "", 0, 0, 1)
    }

    /// Every value reference of the variables, their neighbours and the extremes, in every
    /// base type: the index answers what the search answers.
    fn agrees(vars: &[Variable]) -> VrIndex {
        let index = VrIndex::new(vars);
        let mut probes: Vec<u32> = vec![0, 1, u32::MAX, u32::MAX - 1];
        for v in vars {
            let r = v.value_reference;
            probes.extend([r, r.wrapping_add(1), r.wrapping_sub(1)]);
        }
        for &vr in &probes {
            for ty in TYPES {
                assert_eq!(index.position(vr, ty), VrIndex::search(vars, vr, ty), "vr {vr}, {}", ty.as_str());
            }
        }
        index
    }

    #[test]
    fn dense_references_get_the_direct_table_and_agree_with_the_search() {
        let vars = vec![real(1), real(2), real(10), boolean(100), integer(101), real(1000), integer(1001)];
        let index = agrees(&vars);
        assert!(index.is_direct(BaseType::Real) && index.is_direct(BaseType::String));
        assert_eq!(index.position(1000, BaseType::Real), Some(5));
        assert_eq!(index.position(1000, BaseType::Integer), None, "a Real is not an Integer");
        assert_eq!(index.position(3, BaseType::Real), None, "a gap");
    }

    #[test]
    fn sparse_references_get_the_sorted_table_and_agree_with_the_search() {
        let vars = vec![real(u32::MAX), real(7), real(3_000_000_000), integer(1 << 20), real(0)];
        let index = agrees(&vars);
        assert!(!index.is_direct(BaseType::Real) && !index.is_direct(BaseType::Integer));
        assert_eq!(index.position(u32::MAX, BaseType::Real), Some(0));
    }

    #[test]
    fn a_repeated_reference_finds_the_first_variable_like_the_search() {
        let vars = vec![real(5), boolean(5), real(5), real(u32::MAX), real(u32::MAX)];
        let index = agrees(&vars);
        assert_eq!(index.position(5, BaseType::Real), Some(0));
        assert_eq!(index.position(5, BaseType::Boolean), Some(1));
        assert_eq!(index.position(u32::MAX, BaseType::Real), Some(3));
    }

    /// Each pair has its own class, within the table's length.
    #[test]
    fn set_classes_are_distinct_and_fit_the_table() {
        let mut seen = [false; crate::SET_CLASSES];
        for c in crate::CAUSALITIES {
            for v in crate::VARIABILITIES {
                let k = crate::set_class(c, v);
                assert!(k < crate::SET_CLASSES && !seen[k], "{c:?} {v:?}");
                seen[k] = true;
            }
        }
    }

    #[test]
    fn no_variables_no_answers() {
        let index = agrees(&[]);
        assert_eq!(index.position(0, BaseType::Real), None);
    }
}
