//! A small XML element tree with line numbers, read with quick-xml.
//!
//! OpenSim documents are a few MB at most, so the model loader reads the whole
//! file into this tree and then interprets it; every element remembers the
//! line it starts on so errors can point into the file.

use std::path::Path;

use quick_xml::Reader;
use quick_xml::events::Event;

use crate::IoError;

/// One XML element.
#[derive(Debug, Clone, Default)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Element>,
    /// Concatenated text content (not trimmed), except that pieces of only
    /// whitespace before the first other text are left out (the
    /// indentation before an element's first child is not kept; trimmed
    /// or split at whitespace, the text is the document's).
    pub text: String,
    /// 1-based line of the start tag.
    pub line: usize,
}

impl Element {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The `name` attribute, or "" when absent.
    pub fn name_attr(&self) -> &str {
        self.attr("name").unwrap_or("")
    }

    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// Trimmed text of a child element.
    pub fn child_text(&self, name: &str) -> Option<&str> {
        self.child(name).map(|c| c.text.trim())
    }

    /// `Set/objects/*` children, the way OpenSim stores lists.
    pub fn objects(&self) -> impl Iterator<Item = &Element> {
        self.child("objects").into_iter().flat_map(|o| o.children.iter())
    }

    /// Label for error messages: `Type name="x"` (line n).
    pub fn label(&self) -> String {
        match self.attr("name") {
            Some(n) if !n.is_empty() => format!("{} name=\"{}\" (line {})", self.name, n, self.line),
            _ => format!("{} (line {})", self.name, self.line),
        }
    }
}

/// A number as OpenSim writes them: plain, `1e-005`, `Inf`, `-Infinity`,
/// `NaN` (any case).
pub fn parse_number(t: &str) -> Option<f64> {
    let lower = t.to_ascii_lowercase();
    let (sign, body) = match lower.strip_prefix('-') {
        Some(b) => (-1.0, b),
        None => (1.0, lower.strip_prefix('+').unwrap_or(&lower)),
    };
    match body {
        "inf" | "infinity" => Some(sign * f64::INFINITY),
        "nan" => Some(f64::NAN),
        _ => lower.parse::<f64>().ok(),
    }
}

/// An error at element `el` inside `parent` (named `parent/el` unless they
/// are the same element).
pub fn xml_err(path: &std::path::Path, parent: &Element, el: &Element, msg: String) -> IoError {
    let element = if std::ptr::eq(parent, el) { el.label() } else { format!("{}/{}", parent.label(), el.label()) };
    IoError::Xml { path: path.to_path_buf(), element, msg }
}

fn resolve_entity(name: &str) -> Option<String> {
    match name {
        "amp" => Some("&".into()),
        "lt" => Some("<".into()),
        "gt" => Some(">".into()),
        "quot" => Some("\"".into()),
        "apos" => Some("'".into()),
        _ => {
            let code = if let Some(h) = name.strip_prefix("#x") { u32::from_str_radix(h, 16).ok()? } else { name.strip_prefix('#')?.parse().ok()? };
            char::from_u32(code).map(|c| c.to_string())
        }
    }
}

/// Deepest element nesting accepted (the document root is depth 1).
/// OpenSim models nest about 15 deep; a limit keeps the tree (and every
/// recursive walk over it, dropping it included) far from the stack limit
/// of any thread, so a hostile file is an error, not a stack overflow.
pub const MAX_DEPTH: usize = 256;

/// Parse a whole document and return its root element.
///
/// Elements nested deeper than [`MAX_DEPTH`] are an error at the line of
/// the element that crosses the limit.
pub fn parse_document(text: &str, path: &Path) -> Result<Element, IoError> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().trim_text(false);
    // The open elements, and below them the finished children of every open
    // element (`first_child[i]` = where element i's children start in
    // `done`): each element's children are moved once into a vector of
    // exactly their number when it closes.
    let mut stack: Vec<Element> = vec![Element { name: "#document".into(), ..Default::default() }];
    let mut first_child: Vec<usize> = vec![0];
    let mut done: Vec<Element> = Vec::new();
    // Incremental line counting.
    let bytes = text.as_bytes();
    let mut counted_to = 0usize;
    let mut line = 1usize;
    let mut line_at = |pos: usize| -> usize {
        let pos = pos.min(bytes.len());
        if pos > counted_to {
            line += count_newlines(&bytes[counted_to..pos]);
            counted_to = pos;
        }
        line
    };
    let xml_err = |line: usize, msg: String| IoError::Parse { path: path.to_path_buf(), line, msg };
    // Text of the innermost open element; whitespace before its first
    // other text is dropped (see [`Element::text`]).
    fn push_text(el: &mut Element, s: &str) {
        if !el.text.is_empty() || !s.trim().is_empty() {
            el.text.push_str(s);
        }
    }
    loop {
        let start_pos = reader.buffer_position() as usize;
        let ev = reader.read_event();
        let l = line_at(start_pos);
        match ev {
            Err(e) => return Err(xml_err(line_at(reader.error_position() as usize), format!("malformed XML: {e}"))),
            Ok(Event::Eof) => break,
            Ok(Event::Start(e)) => {
                if stack.len() > MAX_DEPTH {
                    return Err(too_deep(&e, l, path));
                }
                stack.push(start_element(&e, l, path)?);
                first_child.push(done.len());
            }
            Ok(Event::Empty(e)) => {
                if stack.len() > MAX_DEPTH {
                    return Err(too_deep(&e, l, path));
                }
                done.push(start_element(&e, l, path)?);
            }
            Ok(Event::End(e)) => {
                let name = e.name();
                let name: &str = name.as_ref();
                let mut el = stack.pop().expect("document root");
                let from = first_child.pop().expect("document root");
                if el.name != name || stack.is_empty() {
                    return Err(xml_err(l, format!("closing tag </{name}> does not match <{}>", el.name)));
                }
                el.children = done.drain(from..).collect();
                done.push(el);
            }
            Ok(Event::Text(t)) => {
                let s = t.xml10_content();
                push_text(stack.last_mut().expect("document root"), &s);
            }
            Ok(Event::CData(t)) => {
                let s: &str = t.as_ref();
                push_text(stack.last_mut().expect("document root"), s);
            }
            Ok(Event::GeneralRef(r)) => {
                let name: &str = r.as_ref();
                let s = resolve_entity(name).ok_or_else(|| xml_err(l, format!("unknown entity &{name};")))?;
                push_text(stack.last_mut().expect("document root"), &s);
            }
            Ok(_) => {}
        }
    }
    if stack.len() != 1 {
        let open = stack.last().map(|e| e.label()).unwrap_or_default();
        return Err(xml_err(line_at(bytes.len()), format!("file ends inside <{open}>")));
    }
    done.into_iter().next().ok_or_else(|| xml_err(1, "no root element".into()))
}

/// Number of `\n` in `b` (counted 64 bytes at a time into byte-wide sums,
/// which the compiler vectorises).
fn count_newlines(b: &[u8]) -> usize {
    let mut chunks = b.chunks_exact(64);
    let mut n = 0usize;
    for c in &mut chunks {
        n += c.iter().map(|&x| u8::from(x == b'\n')).sum::<u8>() as usize;
    }
    n + chunks.remainder().iter().filter(|&&x| x == b'\n').count()
}

fn too_deep(e: &quick_xml::events::BytesStart<'_>, line: usize, path: &Path) -> IoError {
    let name = e.name().as_ref().to_string();
    IoError::Parse {
        path: path.to_path_buf(),
        line,
        msg: format!("<{name}> is nested more than {MAX_DEPTH} elements deep; OpenSim files nest far less (a corrupt or hostile file?)"),
    }
}

fn start_element(e: &quick_xml::events::BytesStart<'_>, line: usize, path: &Path) -> Result<Element, IoError> {
    let name = e.name().as_ref().to_string();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| IoError::Parse { path: path.to_path_buf(), line, msg: format!("bad attribute in <{name}>: {err}") })?;
        let key = a.key.as_ref().to_string();
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|err| IoError::Parse { path: path.to_path_buf(), line, msg: format!("bad attribute value in <{name}>: {err}") })?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element { name, attrs, children: Vec::new(), text: String::new(), line })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_lines_and_entities() {
        let t = "<?xml version=\"1.0\"?>\n<A x=\"1\">\n  <B name=\"b\">a &amp; b</B>\n  <C/>\n</A>\n";
        let root = parse_document(t, Path::new("t.xml")).unwrap();
        assert_eq!(root.name, "A");
        assert_eq!(root.attr("x"), Some("1"));
        let b = root.child("B").unwrap();
        assert_eq!(b.text, "a & b");
        assert_eq!(b.line, 3);
        assert_eq!(root.child("C").unwrap().line, 4);
    }

    #[test]
    fn newlines_are_counted_across_chunk_boundaries() {
        for len in [0, 1, 63, 64, 65, 200] {
            let b: Vec<u8> = (0..len).map(|i| if i % 3 == 0 { b'\n' } else { b'x' }).collect();
            assert_eq!(count_newlines(&b), b.iter().filter(|x| **x == b'\n').count(), "{len}");
        }
        assert_eq!(count_newlines(&[b'\n'; 64]), 64);
    }

    #[test]
    fn leading_whitespace_pieces_are_dropped_and_the_rest_kept() {
        let t = "<A>\n  <B> 1 2 </B>\n  <C> &amp; x</C>\n  <D>a<E/> <F/>b</D>\n</A>";
        let root = parse_document(t, Path::new("t.xml")).unwrap();
        assert_eq!(root.text, "");
        assert_eq!(root.child("B").unwrap().text, " 1 2 ");
        assert_eq!(root.child("C").unwrap().text, "& x");
        assert_eq!(root.child("D").unwrap().text, "a b");
        assert_eq!(root.children.len(), 3);
        assert_eq!(root.child("D").unwrap().children.len(), 2);
    }

    #[test]
    fn mismatched_and_truncated_are_errors_with_lines() {
        let e = parse_document("<A>\n<B>\n</A>", Path::new("t.xml")).unwrap_err();
        assert!(matches!(e, IoError::Parse { line: 3, .. }), "{e}");
        let e = parse_document("<A>\n<B>", Path::new("t.xml")).unwrap_err();
        assert!(matches!(e, IoError::Parse { .. }), "{e}");
    }
}
