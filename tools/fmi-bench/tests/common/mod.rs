//! The check the three value-reference index tests share. They stay three test binaries
//! because each FMU crate exports the same fmi2 symbols, so two cannot link into one.

use fmi_layer_common::vr_index::VrIndex;
use fmi_layer_common::Model;
use model_description::BaseType;

/// The index of `M`'s table answers what the linear search it replaced answers: every value
/// reference from 0 to past the largest, and the extremes, in every base type (so each
/// variable, each gap, each type mismatch and each unknown one).
pub fn index_agrees_with_the_search<M: Model>() {
    let d = M::description();
    let vars = d.variables();
    let max = vars.iter().map(|v| v.value_reference).max().expect("variables");
    let types = [BaseType::Real, BaseType::Integer, BaseType::Boolean, BaseType::String];
    assert!(d.index().is_direct(BaseType::Real), "these value references are dense");
    let mut found = 0;
    for vr in (0..=max + 2).chain([u32::MAX - 1, u32::MAX]) {
        for ty in types {
            let expected = VrIndex::search(vars, vr, ty);
            assert_eq!(d.index().position(vr, ty), expected, "vr {vr}, {}", ty.as_str());
            let by_description = d.variable(vr, ty).map(|v| v as *const _);
            assert_eq!(by_description, expected.map(|p| &vars[p] as *const _), "vr {vr}, {}", ty.as_str());
            found += usize::from(expected.is_some());
        }
    }
    assert_eq!(found, vars.len(), "every variable is found under its own type");
}
