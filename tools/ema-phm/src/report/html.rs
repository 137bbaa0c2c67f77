//! The HTML page of a report: the Markdown this crate writes (headings, lists, tables with
//! escaped pipes, images, code blocks, paragraphs, `code` and **bold**) rendered as one
//! standalone page. Hand-written because it must keep the committed reports' HTML unchanged
//! and covers only what the report writers emit.

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Inline markdown of our own reports: `code`, **bold**, images.
fn html_inline(s: &str) -> String {
    let mut out = String::new();
    let e = html_escape(s);
    let mut code = false;
    let mut bold = false;
    let mut rest = e.as_str();
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('`') {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = r;
        } else if let Some(r) = rest.strip_prefix("**") {
            out.push_str(if bold { "</b>" } else { "<b>" });
            bold = !bold;
            rest = r;
        } else if let Some(r) = rest.strip_prefix("\\|") {
            out.push('|');
            rest = r;
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// Split a markdown table row on unescaped pipes.
fn table_cells(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|').trim_end_matches('|');
    let mut cells = Vec::new();
    let mut cur = String::new();
    let mut prev = ' ';
    for c in inner.chars() {
        if c == '|' && prev != '\\' {
            cells.push(cur.trim().to_string());
            cur.clear();
        } else {
            cur.push(c);
        }
        prev = c;
    }
    cells.push(cur.trim().to_string());
    cells
}

/// The page's style sheet (a table-heavy report: compact cells, images scaled to the page).
const STYLE: &str = concat!(
    "body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}",
    "table{border-collapse:collapse;font-size:0.85em}",
    "td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top}",
    "img{max-width:100%}code{background:#f3f3f3}",
    "pre{background:#f3f3f3;padding:0.5em;overflow-x:auto}",
);

/// Render the markdown this module writes (headings, lists, tables, images, code blocks,
/// paragraphs) as a standalone HTML page.
pub fn markdown_to_html(md: &str, title: &str) -> String {
    let mut h = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\n",
        html_escape(title)
    );
    let mut in_table = false;
    let mut in_list = false;
    let mut in_code = false;
    let mut header_row = false;
    for line in md.lines() {
        if line.starts_with("```") {
            h.push_str(if in_code { "</pre>\n" } else { "<pre>" });
            in_code = !in_code;
            continue;
        }
        if in_code {
            h.push_str(&html_escape(line));
            h.push('\n');
            continue;
        }
        let is_table = line.starts_with('|');
        if in_table && !is_table {
            h.push_str("</table>\n");
            in_table = false;
        }
        let is_list = line.starts_with("- ");
        if in_list && !is_list {
            h.push_str("</ul>\n");
            in_list = false;
        }
        if is_table {
            let cells = table_cells(line);
            if cells.iter().all(|c| c.chars().all(|ch| ch == '-' || ch == ':') && !c.is_empty()) {
                continue;
            }
            if !in_table {
                h.push_str("<table>\n");
                in_table = true;
                header_row = true;
            }
            let tag = if header_row { "th" } else { "td" };
            header_row = false;
            h.push_str("<tr>");
            for c in cells {
                h.push_str(&format!("<{tag}>{}</{tag}>", html_inline(&c)));
            }
            h.push_str("</tr>\n");
        } else if let Some(t) = line.strip_prefix("### ") {
            h.push_str(&format!("<h3>{}</h3>\n", html_inline(t)));
        } else if let Some(t) = line.strip_prefix("## ") {
            h.push_str(&format!("<h2>{}</h2>\n", html_inline(t)));
        } else if let Some(t) = line.strip_prefix("# ") {
            h.push_str(&format!("<h1>{}</h1>\n", html_inline(t)));
        } else if let Some(t) = line.strip_prefix("- ") {
            if !in_list {
                h.push_str("<ul>\n");
                in_list = true;
            }
            h.push_str(&format!("<li>{}</li>\n", html_inline(t)));
        } else if line.starts_with("![") {
            if let (Some(a), Some(b)) = (line.find("]("), line.rfind(')')) {
                let alt = &line[2..a];
                let src = &line[a + 2..b];
                h.push_str(&format!("<img src=\"{}\" alt=\"{}\">\n", html_escape(src), html_escape(alt)));
            }
        } else if !line.trim().is_empty() {
            h.push_str(&format!("<p>{}</p>\n", html_inline(line)));
        }
    }
    if in_table {
        h.push_str("</table>\n");
    }
    if in_list {
        h.push_str("</ul>\n");
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_of_our_markdown() {
        let md =
            "# T\n\n- a `x`\n\n| a | b \\| c |\n|---|---|\n| 1 | **2** |\n\n![f](figures/f.svg)\n```\nA < B\n```\n";
        let h = markdown_to_html(md, "t");
        assert!(h.contains("<h1>T</h1>") && h.contains("<li>a <code>x</code></li>"));
        assert!(h.contains("<th>b | c</th>") && h.contains("<td><b>2</b></td>"));
        assert!(h.contains("<img src=\"figures/f.svg\"") && h.contains("A &lt; B"));
    }
}
