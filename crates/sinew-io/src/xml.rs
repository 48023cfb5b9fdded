//! A small XML element tree with line numbers, read with quick-xml.
//!
//! OpenSim documents are a few MB at most, so the model loader reads the whole
//! file into this tree and then interprets it; every element remembers the
//! line it starts on so errors can point into the file.

use std::borrow::Cow;
use std::path::Path;

use quick_xml::Reader;
use quick_xml::events::Event;

use crate::IoError;

/// One XML element. Names, attribute values and text borrow from the
/// document's text where they are written verbatim (nearly always); an
/// entity, a CR line end or text in pieces makes an owned copy.
#[derive(Debug, Clone, Default)]
pub struct Element<'a> {
    pub name: Cow<'a, str>,
    pub attrs: Vec<(Cow<'a, str>, Cow<'a, str>)>,
    pub children: Vec<Element<'a>>,
    /// Concatenated text content (not trimmed), except that pieces of only
    /// whitespace before the first other text are left out (the
    /// indentation before an element's first child is not kept; trimmed
    /// or split at whitespace, the text is the document's).
    pub text: Cow<'a, str>,
    /// 1-based line of the start tag.
    pub line: usize,
}

impl<'a> Element<'a> {
    /// An element with this name and nothing else.
    pub fn new(name: impl Into<Cow<'a, str>>) -> Self {
        Element { name: name.into(), ..Default::default() }
    }

    /// The same tree, owning all its text (to keep it beyond the document).
    pub fn into_owned(self) -> Element<'static> {
        Element {
            name: Cow::Owned(self.name.into_owned()),
            attrs: self.attrs.into_iter().map(|(k, v)| (Cow::Owned(k.into_owned()), Cow::Owned(v.into_owned()))).collect(),
            children: self.children.into_iter().map(Element::into_owned).collect(),
            text: Cow::Owned(self.text.into_owned()),
            line: self.line,
        }
    }

    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_ref())
    }

    /// The `name` attribute, or "" when absent.
    pub fn name_attr(&self) -> &str {
        self.attr("name").unwrap_or("")
    }

    pub fn child(&self, name: &str) -> Option<&Element<'a>> {
        self.children.iter().find(|c| c.name == name)
    }

    pub fn children_named<'s>(&'s self, name: &'s str) -> impl Iterator<Item = &'s Element<'a>> + 's {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// Trimmed text of a child element.
    pub fn child_text(&self, name: &str) -> Option<&str> {
        self.child(name).map(|c| c.text.trim())
    }

    /// `Set/objects/*` children, the way OpenSim stores lists.
    pub fn objects(&self) -> impl Iterator<Item = &Element<'a>> {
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
pub fn xml_err(path: &std::path::Path, parent: &Element<'_>, el: &Element<'_>, msg: String) -> IoError {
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
pub fn parse_document<'a>(text: &'a str, path: &Path) -> Result<Element<'a>, IoError> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().trim_text(false);
    // The open elements, and below them the finished children of every open
    // element (`first_child[i]` = where element i's children start in
    // `done`): each element's children are moved once into a vector of
    // exactly their number when it closes.
    let mut stack: Vec<Element<'a>> = vec![Element::new("#document")];
    let mut first_child: Vec<usize> = vec![0];
    let mut done: Vec<Element<'a>> = Vec::new();
    // Elements hold their start tag's byte offset in `line` until the
    // document is read; one pass over the newlines then turns the offsets
    // (increasing in document order) into lines. Errors count their line
    // directly.
    let bytes = text.as_bytes();
    let line_at = |pos: usize| -> usize { 1 + memchr::memchr_iter(b'\n', &bytes[..pos.min(bytes.len())]).count() };
    let xml_err = |line: usize, msg: String| IoError::Parse { path: path.to_path_buf(), line, msg };
    // Text of the innermost open element; whitespace before its first
    // other text is dropped (see [`Element::text`]).
    fn push_text<'a>(el: &mut Element<'a>, s: Cow<'a, str>) {
        if !el.text.is_empty() {
            el.text.to_mut().push_str(&s);
        } else if !s.bytes().all(|b| matches!(b, b' ' | b'\t' | b'\r' | b'\n')) {
            el.text = s;
        }
    }
    loop {
        let start_pos = reader.buffer_position() as usize;
        let ev = reader.read_event();
        match ev {
            Err(e) => return Err(xml_err(line_at(reader.error_position() as usize), format!("malformed XML: {e}"))),
            Ok(Event::Eof) => break,
            Ok(Event::Start(e)) => {
                if stack.len() > MAX_DEPTH {
                    return Err(too_deep(&e, line_at(start_pos), path));
                }
                stack.push(start_element(text, &e, start_pos, path)?);
                first_child.push(done.len());
            }
            Ok(Event::Empty(e)) => {
                if stack.len() > MAX_DEPTH {
                    return Err(too_deep(&e, line_at(start_pos), path));
                }
                done.push(start_element(text, &e, start_pos, path)?);
            }
            Ok(Event::End(e)) => {
                let name = e.name();
                let name: &str = name.as_ref();
                let mut el = stack.pop().expect("document root");
                let from = first_child.pop().expect("document root");
                if el.name != name || stack.is_empty() {
                    return Err(xml_err(line_at(start_pos), format!("closing tag </{name}> does not match <{}>", el.name)));
                }
                el.children = done.drain(from..).collect();
                done.push(el);
            }
            Ok(Event::Text(t)) => {
                push_text(stack.last_mut().expect("document root"), t.xml10_content());
            }
            Ok(Event::CData(t)) => {
                let s: &str = t.as_ref();
                push_text(stack.last_mut().expect("document root"), borrowed(text, s));
            }
            Ok(Event::GeneralRef(r)) => {
                let name: &str = r.as_ref();
                let s = resolve_entity(name).ok_or_else(|| xml_err(line_at(start_pos), format!("unknown entity &{name};")))?;
                push_text(stack.last_mut().expect("document root"), Cow::Owned(s));
            }
            Ok(_) => {}
        }
    }
    if stack.len() != 1 {
        let open = stack.last().map(|e| e.label()).unwrap_or_default();
        return Err(xml_err(line_at(bytes.len()), format!("file ends inside <{open}>")));
    }
    let mut root = done.into_iter().next().ok_or_else(|| xml_err(1, "no root element".into()))?;
    offsets_to_lines(&mut root, &mut memchr::memchr_iter(b'\n', bytes).peekable(), &mut 1);
    Ok(root)
}

/// Replace each element's start-tag byte offset (in `line`) by its 1-based
/// line, walking the tree in document order (pre-order, offsets
/// increasing) against the newlines' positions.
fn offsets_to_lines(el: &mut Element<'_>, newlines: &mut std::iter::Peekable<memchr::Memchr<'_>>, line: &mut usize) {
    while newlines.next_if(|&n| n < el.line).is_some() {
        *line += 1;
    }
    el.line = *line;
    for c in &mut el.children {
        offsets_to_lines(c, newlines, line);
    }
}

/// `part` as a slice of the document's `text` when it is one (the reader
/// hands out pieces of its input), else a copy.
fn borrowed<'a>(text: &'a str, part: &str) -> Cow<'a, str> {
    let start = (part.as_ptr() as usize).wrapping_sub(text.as_ptr() as usize);
    match start.checked_add(part.len()).and_then(|end| text.get(start..end)) {
        Some(s) if s.as_ptr() == part.as_ptr() => Cow::Borrowed(s),
        _ => Cow::Owned(part.to_string()),
    }
}

fn too_deep(e: &quick_xml::events::BytesStart<'_>, line: usize, path: &Path) -> IoError {
    let name = e.name().as_ref().to_string();
    IoError::Parse {
        path: path.to_path_buf(),
        line,
        msg: format!("<{name}> is nested more than {MAX_DEPTH} elements deep; OpenSim files nest far less (a corrupt or hostile file?)"),
    }
}

/// The element of start tag `e` at byte `offset`, which its `line` holds
/// until [`offsets_to_lines`]; an error names the offset's line.
fn start_element<'a>(text: &'a str, e: &quick_xml::events::BytesStart<'_>, offset: usize, path: &Path) -> Result<Element<'a>, IoError> {
    let name = borrowed(text, e.name().as_ref());
    let line = || 1 + memchr::memchr_iter(b'\n', &text.as_bytes()[..offset.min(text.len())]).count();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| IoError::Parse { path: path.to_path_buf(), line: line(), msg: format!("bad attribute in <{name}>: {err}") })?;
        let key = borrowed(text, a.key.as_ref());
        let value = match a.normalized_value(quick_xml::XmlVersion::Implicit1_0).map_err(|err| IoError::Parse {
            path: path.to_path_buf(),
            line: line(),
            msg: format!("bad attribute value in <{name}>: {err}"),
        })? {
            Cow::Borrowed(v) => borrowed(text, v),
            Cow::Owned(v) => Cow::Owned(v),
        };
        attrs.push((key, value));
    }
    Ok(Element { name, attrs, children: Vec::new(), text: Cow::Borrowed(""), line: offset })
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
    fn nested_lines_borrowed_text_and_owned_copies() {
        let t = "<A>\r\n<B a=\"x&amp;y\" b='q'><C/><D>\n\n1 2</D></B>\n<E><![CDATA[<z>]]></E>\n\n<F>p\r\nq</F></A>";
        let root = parse_document(t, Path::new("t.xml")).unwrap();
        let b = root.child("B").unwrap();
        let lines: Vec<usize> =
            [b, b.child("C").unwrap(), b.child("D").unwrap(), root.child("E").unwrap(), root.child("F").unwrap()].iter().map(|e| e.line).collect();
        assert_eq!(lines, [2, 2, 2, 5, 7]);
        assert_eq!(root.line, 1);
        // Verbatim pieces borrow from the text; entities and CR line ends are copies.
        assert!(matches!(b.name, Cow::Borrowed(_)) && matches!(b.attrs[1].1, Cow::Borrowed("q")));
        assert_eq!(b.attr("a"), Some("x&y"));
        assert_eq!(b.child("D").unwrap().text, "\n\n1 2");
        assert!(matches!(b.child("D").unwrap().text, Cow::Borrowed(_)));
        assert_eq!(root.child("E").unwrap().text, "<z>");
        assert_eq!(root.child("F").unwrap().text, "p\nq");
        let owned = root.clone().into_owned();
        assert_eq!(owned.child("F").unwrap().text, "p\nq");
        assert_eq!(owned.child("B").unwrap().child("D").unwrap().line, 2);
    }

    #[test]
    fn mismatched_and_truncated_are_errors_with_lines() {
        let e = parse_document("<A>\n<B>\n</A>", Path::new("t.xml")).unwrap_err();
        assert!(matches!(e, IoError::Parse { line: 3, .. }), "{e}");
        let e = parse_document("<A>\n<B>", Path::new("t.xml")).unwrap_err();
        assert!(matches!(e, IoError::Parse { .. }), "{e}");
    }
}
