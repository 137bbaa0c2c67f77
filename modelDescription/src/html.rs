//! The FMU's `documentation/index.html`, generated from the same description as the XML:
//! every variable with unit, range and meaning, the items of each Enumeration type, plus sections the FMU crate
//! adds (faults, standard commands). Deterministic text, so the archive stays byte-identical.

use crate::{Causality, Kind, ModelDescription};

/// An extra documentation section: a title, an introduction and a two-column table.
#[derive(Debug, Clone, PartialEq)]
pub struct DocSection {
    /// The `<h2>` heading.
    pub title: String,
    /// A paragraph under the heading, before the table.
    pub intro: String,
    /// The table's rows, as (name, meaning); the name is shown as code. Both are escaped for HTML.
    pub rows: Vec<(String, String)>,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn num(v: Option<f64>) -> String {
    v.map(|x| format!("{x:?}")).unwrap_or_default()
}

/// Renders the documentation page.
pub fn render(md: &ModelDescription, sections: &[DocSection]) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", esc(&md.model_name)));
    h.push_str(concat!(
        "<style>",
        "body{font-family:sans-serif;max-width:72em;margin:auto}",
        "table{border-collapse:collapse}",
        "td,th{border:1px solid #999;padding:2px 6px;text-align:left}",
        "</style>\n"
    ));
    h.push_str("</head>\n<body>\n");
    h.push_str(&format!("<h1>{}</h1>\n<p>{}</p>\n", esc(&md.model_name), esc(&md.description)));
    h.push_str(&format!(
        "<p>FMI 2.0 Co-Simulation, modelIdentifier <code>{}</code>, GUID <code>{}</code>, version {}.</p>\n",
        esc(&md.co_simulation.model_identifier),
        esc(&md.guid()),
        esc(&md.version)
    ));
    let de = &md.default_experiment;
    h.push_str(&format!(
        "<p>Default experiment: start {:?} s, stop {:?} s, step {:?} s.</p>\n",
        de.start_time, de.stop_time, de.step_size
    ));
    for (title, pick) in
        [("Inputs", Causality::Input), ("Outputs", Causality::Output), ("Parameters", Causality::Parameter)]
    {
        h.push_str(&format!(
            "<h2>{title}</h2>\n<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>variability</th><th>unit</th>\
             <th>start</th><th>min</th><th>max</th><th>description</th></tr>\n"
        ));
        for v in md.variables.iter().filter(|v| v.causality == pick) {
            let (ty, unit, start, min, max) = match &v.kind {
                Kind::Real { unit, start, min, max, .. } => {
                    ("Real", unit.unwrap_or("1").to_string(), num(*start), num(*min), num(*max))
                }
                Kind::Integer { start, min, max } => (
                    "Integer",
                    String::new(),
                    start.map(|x| x.to_string()).unwrap_or_default(),
                    min.map(|x| x.to_string()).unwrap_or_default(),
                    max.map(|x| x.to_string()).unwrap_or_default(),
                ),
                Kind::Boolean { start } => (
                    "Boolean",
                    String::new(),
                    start.map(|x| x.to_string()).unwrap_or_default(),
                    String::new(),
                    String::new(),
                ),
                Kind::String { start } => {
                    ("String", String::new(), start.clone().unwrap_or_default(), String::new(), String::new())
                }
                Kind::Enumeration { declared_type, start } => (
                    "Enumeration",
                    String::new(),
                    start
                        .map(|x| match declared_type.item(x) {
                            Some(i) => format!("{x} ({})", i.name),
                            None => x.to_string(),
                        })
                        .unwrap_or_default(),
                    String::new(),
                    String::new(),
                ),
            };
            h.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                 <td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                esc(&v.name),
                v.value_reference,
                ty,
                v.variability.as_str(),
                esc(&unit),
                esc(&start),
                esc(&min),
                esc(&max),
                esc(&v.description)
            ));
        }
        h.push_str("</table>\n");
    }
    for t in md.declared_types() {
        h.push_str(&format!(
            "<h2>Type {}</h2>\n<p>{}</p>\n<table>\n<tr><th>value</th><th>item</th><th>description</th></tr>\n",
            esc(&t.name),
            esc(&t.description)
        ));
        for i in &t.items {
            h.push_str(&format!(
                "<tr><td>{}</td><td><code>{}</code></td><td>{}</td></tr>\n",
                i.value,
                esc(&i.name),
                esc(&i.description)
            ));
        }
        h.push_str("</table>\n");
    }
    for s in sections {
        h.push_str(&format!("<h2>{}</h2>\n<p>{}</p>\n<table>\n", esc(&s.title), esc(&s.intro)));
        for (a, b) in &s.rows {
            h.push_str(&format!("<tr><td><code>{}</code></td><td>{}</td></tr>\n", esc(a), esc(b)));
        }
        h.push_str("</table>\n");
    }
    h.push_str("</body>\n</html>\n");
    h
}
