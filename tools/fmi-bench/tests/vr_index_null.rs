//! The value-reference index of the do-nothing model's table answers what the linear search it replaced
//! answers (`common::index_agrees_with_the_search`).

mod common;

#[test]
fn index_agrees_with_the_search_on_every_value_reference() {
    common::index_agrees_with_the_search::<fmi_bench::NullFmu>();
}
