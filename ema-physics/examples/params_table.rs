//! Prints the parameter table (name, unit, reference value, range, description, reason) as
//! Markdown, the form used in the crate README.
//! `cargo run -p ema-physics --release --example params_table`

fn main() {
    println!("| name | unit | reference | range | description | reason |");
    println!("|---|---|---|---|---|---|");
    for p in ema_physics::PARAMS {
        println!(
            "| `{}` | {} | {} | [{}, {}] | {} | {} |",
            p.name, p.unit, p.reference, p.min, p.max, p.description, p.reason
        );
    }
}
