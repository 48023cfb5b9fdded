//! Tables whose columns sort on a click (numbers by value, text
//! alphabetically; the page's script does the sorting).

use std::fmt::Write as _;

use crate::page::esc;

/// One cell: the text shown, a number to sort by, and an optional link.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cell {
    pub text: String,
    pub value: Option<f64>,
    pub href: Option<String>,
}

impl Cell {
    pub fn text(t: impl Into<String>) -> Self {
        Self { text: t.into(), ..Default::default() }
    }

    /// A number shown with `decimals` decimals (empty when not finite).
    pub fn number(v: f64, decimals: usize) -> Self {
        if v.is_finite() { Self { text: format!("{v:.decimals$}"), value: Some(v), href: None } } else { Self::default() }
    }

    pub fn link(mut self, href: impl Into<String>) -> Self {
        self.href = Some(href.into());
        self
    }
}

/// A sortable table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SortableTable {
    pub id: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl SortableTable {
    pub fn to_html(&self) -> String {
        let mut h = String::new();
        let id = if self.id.is_empty() { String::new() } else { format!(" id=\"{}\"", esc(&self.id)) };
        let _ = write!(h, "<div class=\"tablewrap\"><table class=\"sortable\"{id}><thead><tr>");
        for c in &self.header {
            let _ = write!(h, "<th>{}</th>", esc(c));
        }
        h.push_str("</tr></thead><tbody>");
        for r in &self.rows {
            h.push_str("<tr>");
            for c in r {
                let body = match &c.href {
                    Some(href) => format!("<a href=\"{}\">{}</a>", esc(href), esc(&c.text)),
                    None => esc(&c.text),
                };
                match c.value {
                    Some(v) => {
                        let _ = write!(h, "<td class=\"n\" data-v=\"{v}\">{body}</td>");
                    }
                    None => {
                        let _ = write!(h, "<td>{body}</td>");
                    }
                }
            }
            h.push_str("</tr>");
        }
        h.push_str("</tbody></table></div>");
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_carry_sort_values_and_escape_text() {
        let t = SortableTable {
            id: "t".into(),
            header: vec!["job".into(), "RMS (N)".into()],
            rows: vec![vec![Cell::text("a<b"), Cell::number(12.345, 1)], vec![Cell::text("c").link("#view=c&t=1"), Cell::number(f64::NAN, 1)]],
        };
        let h = t.to_html();
        assert_eq!(
            h,
            "<div class=\"tablewrap\"><table class=\"sortable\" id=\"t\"><thead><tr><th>job</th><th>RMS (N)</th></tr></thead><tbody><tr><td>a&lt;b</td><td class=\"n\" data-v=\"12.345\">12.3</td></tr><tr><td><a href=\"#view=c&amp;t=1\">c</a></td><td></td></tr></tbody></table></div>"
        );
    }
}
