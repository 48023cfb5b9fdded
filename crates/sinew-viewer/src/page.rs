//! One self-contained HTML page: the view (canvas, controls, charts), the
//! report's sections, the scenes as JSON and the page's own script and
//! style, inlined (no network, opens from disk).

use std::fmt::Write as _;

use crate::encode::EncodedScene;

/// The page's script (WebGL renderer, charts, links, sortable tables).
pub const SCRIPT: &str = include_str!("../assets/viewer.js");
/// The page's style sheet.
pub const STYLE: &str = include_str!("../assets/viewer.css");

/// HTML-escape text.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A titled block of HTML.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Section {
    /// Anchor (`id` attribute); may be empty.
    pub id: String,
    pub title: String,
    pub html: String,
}

/// A whole page.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Page {
    pub title: String,
    /// Under the title (e.g. the study file and version).
    pub intro_html: String,
    /// Sections before the view (e.g. quality flags).
    pub before: Vec<Section>,
    /// The trials that can be viewed, the first shown at load.
    pub scenes: Vec<EncodedScene>,
    /// Trials too large to embed, viewed on their own pages: (title, href).
    pub linked_views: Vec<(String, String)>,
    /// Sections after the view (figures, tables).
    pub after: Vec<Section>,
}

fn section(h: &mut String, s: &Section) {
    let id = if s.id.is_empty() { String::new() } else { format!(" id=\"{}\"", esc(&s.id)) };
    let _ = write!(h, "<section{id}>");
    if !s.title.is_empty() {
        let _ = write!(h, "<h2>{}</h2>", esc(&s.title));
    }
    h.push_str(&s.html);
    h.push_str("</section>\n");
}

impl Page {
    /// The page as one HTML document.
    pub fn render(&self) -> String {
        let mut h = String::with_capacity(64 * 1024);
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width,initial-scale=1\"><title>{}</title><style>{STYLE}</style></head><body>\n",
            esc(&self.title)
        );
        let _ = writeln!(h, "<header><h1>{}</h1>{}</header>", esc(&self.title), self.intro_html);
        for s in &self.before {
            section(&mut h, s);
        }
        if !self.scenes.is_empty() {
            h.push_str("<section id=\"view\"><h2>3D view</h2>");
            h.push_str(
                "<div class=\"sw-controls\"><label>trial <select id=\"sw-scene\"></select></label>\
                 <button id=\"sw-play\" type=\"button\">▶ play</button>\
                 <input id=\"sw-slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" step=\"1\" aria-label=\"frame\">\
                 <span id=\"sw-frame\"></span>\
                 <label>speed <select id=\"sw-speed\"><option value=\"0.25\">¼×</option><option value=\"0.5\">½×</option><option value=\"1\" selected>1×</option><option value=\"2\">2×</option></select></label></div>\
                 <div class=\"sw-controls\"><label><input type=\"checkbox\" id=\"sw-show-bones\" checked> bodies</label>\
                 <label><input type=\"checkbox\" id=\"sw-show-markers\" checked> markers</label>\
                 <label><input type=\"checkbox\" id=\"sw-show-muscles\" checked> muscles</label>\
                 <label><input type=\"checkbox\" id=\"sw-show-forces\" checked> ground reactions</label>\
                 <label><input type=\"checkbox\" id=\"sw-follow\" checked> follow</label>\
                 <button id=\"sw-reset\" type=\"button\">reset camera</button>\
                 <span class=\"sw-key\"><b style=\"background:#338cff\"></b>experimental marker<b style=\"background:#f259a6\"></b>model marker (line: error)\
                 <b style=\"background:#2e38d4\"></b>muscle inactive<b style=\"background:#fa0d14\"></b>fully active<b style=\"background:#1aa64d\"></b>ground reaction</span></div>",
            );
            h.push_str("<div id=\"sw-viewer\"><div class=\"sw-view\"><canvas id=\"sw-canvas\"></canvas><p class=\"muted\">Drag to orbit, shift-drag or right-drag to pan, wheel to zoom; click a chart to jump to its time.</p><p id=\"sw-notes\" class=\"muted\"></p></div><div class=\"sw-curves\" id=\"sw-curves\"></div></div>");
            if !self.linked_views.is_empty() {
                h.push_str("<p>More trials, each on its own page: ");
                let links: Vec<String> = self.linked_views.iter().map(|(t, href)| format!("<a href=\"{}\">{}</a>", esc(href), esc(t))).collect();
                h.push_str(&links.join(", "));
                h.push_str("</p>");
            }
            h.push_str("</section>\n");
        }
        for s in &self.after {
            section(&mut h, s);
        }
        // The scenes as one JSON array; `</` cannot appear inside a script
        // element, and `<\/` is the same JSON.
        h.reserve(self.scenes.iter().map(|s| s.json.len() + 1).sum::<usize>() + SCRIPT.len() + 128);
        h.push_str("<script type=\"application/json\" id=\"sw-data\">[");
        for (k, s) in self.scenes.iter().enumerate() {
            if k > 0 {
                h.push(',');
            }
            push_script_safe(&mut h, &s.json);
        }
        let _ = write!(h, "]</script>\n<script>{SCRIPT}</script>\n</body></html>\n");
        h
    }
}

/// `json` with every `</` written `<\/`.
fn push_script_safe(h: &mut String, json: &str) {
    let mut rest = json;
    while let Some(k) = rest.find("</") {
        h.push_str(&rest[..k]);
        h.push_str("<\\/");
        rest = &rest[k + 2..];
    }
    h.push_str(rest);
}

/// A page with the view of one scene and nothing else.
pub fn viewer_page(title: &str, scene: EncodedScene) -> String {
    Page { title: title.to_string(), scenes: vec![scene], ..Default::default() }.render()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded scenes are one JSON array, and a `</` in a scene's text
    /// (a trial named `a</script>`) cannot end the script element.
    #[test]
    fn scenes_are_one_array_that_cannot_close_the_script() {
        let scene = |id: &str| EncodedScene { id: id.into(), title: id.into(), json: format!("{{\"id\":\"{id}\"}}") };
        let page = Page { title: "t".into(), scenes: vec![scene("a</script>"), scene("b")], ..Default::default() };
        let html = page.render();
        let start = html.find("id=\"sw-data\">").unwrap() + "id=\"sw-data\">".len();
        let end = start + html[start..].find("</script>").unwrap();
        let data = &html[start..end];
        assert_eq!(data, "[{\"id\":\"a<\\/script>\"},{\"id\":\"b\"}]");
        let v: serde_json::Value = serde_json::from_str(data).unwrap();
        assert_eq!(v[0]["id"], "a</script>", "`<\\/` is the same JSON string");
    }
}
