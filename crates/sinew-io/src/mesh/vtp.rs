//! VTK XML PolyData (`.vtp`): `Points` and the `Polys` and `Strips` cells
//! of every `Piece`; `Verts` and `Lines` are not surfaces and are skipped.
//!
//! Data arrays may be `ascii`, `binary` (base64 inside the element) or
//! `appended` (in the `AppendedData` section, `raw` or `base64` encoded),
//! each uncompressed or zlib-compressed (`compressor="vtkZLibDataCompressor"`),
//! with `UInt32` or `UInt64` headers and either byte order — the layouts
//! VTK's `vtkXMLPolyDataWriter` produces (VTK file-format documentation,
//! "XML File Formats"; binary data is a header — the byte count, or for
//! compressed data the block count, block size, last block size and each
//! block's compressed size — followed by the data; inline base64 encodes the
//! header and the data either together or each on its own, both read here).

use std::io::Read;
use std::path::Path;

use base64::Engine;

use super::{TriMesh, parse_err};
use crate::IoError;
use crate::xml::{Element, parse_document};

#[derive(Clone, Copy, PartialEq)]
enum Order {
    Little,
    Big,
}

/// File-wide settings of the binary layout.
struct Layout<'a> {
    order: Order,
    header_bytes: usize,
    compressed: bool,
    /// The `AppendedData` section: raw bytes, or base64 text, after `_`.
    appended: Option<Appended<'a>>,
}

enum Appended<'a> {
    Raw(&'a [u8]),
    Base64(String),
}

/// Parse a `.vtp` file's bytes.
pub fn parse_vtp(bytes: &[u8], path: &Path) -> Result<TriMesh, IoError> {
    // An AppendedData section may hold raw binary, which is not XML text:
    // parse the part before it as the document and keep the data aside.
    let (xml_text, appended_section) = match find(bytes, b"<AppendedData") {
        Some(at) => {
            let head = std::str::from_utf8(&bytes[..at])
                .map_err(|e| IoError::Invalid { path: path.to_path_buf(), msg: format!("header before <AppendedData> is not UTF-8: {e}") })?;
            (format!("{head}</VTKFile>"), Some(&bytes[at..]))
        }
        None => (
            std::str::from_utf8(bytes)
                .map_err(|e| IoError::Invalid { path: path.to_path_buf(), msg: format!("not UTF-8 text and no <AppendedData> section: {e}") })?
                .to_string(),
            None,
        ),
    };
    let doc = parse_document(&xml_text, path)?;
    let root = &doc;
    if root.name != "VTKFile" {
        return Err(IoError::Invalid { path: path.to_path_buf(), msg: format!("root element <{}>: expected <VTKFile> (a VTK XML file)", root.name) });
    }
    let err = |el: &Element, msg: String| IoError::Xml { path: path.to_path_buf(), element: el.label(), msg };
    if root.attr("type") != Some("PolyData") {
        return Err(err(root, format!("type=\"{}\": expected PolyData", root.attr("type").unwrap_or(""))));
    }
    let order = match root.attr("byte_order").unwrap_or("LittleEndian") {
        "LittleEndian" => Order::Little,
        "BigEndian" => Order::Big,
        o => {
            return Err(err(root, format!("byte_order=\"{o}\": expected LittleEndian or BigEndian")));
        }
    };
    let header_bytes = match root.attr("header_type").unwrap_or("UInt32") {
        "UInt32" => 4,
        "UInt64" => 8,
        h => {
            return Err(err(root, format!("header_type=\"{h}\": expected UInt32 or UInt64")));
        }
    };
    let compressed = match root.attr("compressor").unwrap_or("") {
        "" => false,
        "vtkZLibDataCompressor" => true,
        c => {
            return Err(err(root, format!("compressor=\"{c}\": only vtkZLibDataCompressor (zlib) is supported")));
        }
    };
    let appended = match appended_section {
        None => None,
        Some(sec) => {
            let tag_end = find(sec, b">").ok_or_else(|| parse_err(path, 0, "<AppendedData> start tag is not closed"))?;
            let tag = String::from_utf8_lossy(&sec[..tag_end]).into_owned();
            let body = &sec[tag_end + 1..];
            let start = find(body, b"_").ok_or_else(|| parse_err(path, 0, "<AppendedData> has no '_' before its data"))? + 1;
            let end = rfind(body, b"</AppendedData>").ok_or_else(|| parse_err(path, 0, "<AppendedData> is not closed"))?;
            let data = &body[start..end.max(start)];
            if tag.contains("encoding=\"raw\"") {
                Some(Appended::Raw(data))
            } else if tag.contains("encoding=\"base64\"") {
                Some(Appended::Base64(String::from_utf8_lossy(data).chars().filter(|c| !c.is_whitespace()).collect()))
            } else {
                return Err(parse_err(path, 0, format!("{tag}>: expected encoding=\"raw\" or \"base64\"")));
            }
        }
    };
    let layout = Layout { order, header_bytes, compressed, appended };
    let poly = root.child("PolyData").ok_or_else(|| err(root, "no <PolyData> element".into()))?;
    let mut mesh = TriMesh::default();
    for piece in poly.children_named("Piece") {
        let base = mesh.positions.len() as u32;
        let points = piece.child("Points").and_then(|p| p.child("DataArray")).ok_or_else(|| err(piece, "no <Points><DataArray> element".into()))?;
        let ncomp = points.attr("NumberOfComponents").unwrap_or("3");
        if ncomp != "3" {
            return Err(err(points, format!("NumberOfComponents=\"{ncomp}\": points need 3")));
        }
        let xyz = read_array(points, &layout, path)?;
        if xyz.len() % 3 != 0 {
            return Err(err(points, format!("{} values: not a whole number of 3D points", xyz.len())));
        }
        let n_points = xyz.len() / 3;
        if let Some(expected) = piece.attr("NumberOfPoints").and_then(|v| v.trim().parse::<usize>().ok())
            && expected != n_points
        {
            return Err(err(points, format!("{n_points} points but the piece says NumberOfPoints=\"{expected}\"")));
        }
        mesh.positions.extend(xyz.chunks_exact(3).map(|p| [p[0] as f32, p[1] as f32, p[2] as f32]));
        for (cell, strips) in [("Polys", false), ("Strips", true)] {
            let Some(c) = piece.child(cell) else { continue };
            let array = |name: &str| c.children_named("DataArray").find(|d| d.attr("Name") == Some(name));
            let (Some(conn_el), Some(off_el)) = (array("connectivity"), array("offsets")) else {
                if c.children_named("DataArray").next().is_none() {
                    continue;
                }
                return Err(err(c, "expected DataArrays named connectivity and offsets".into()));
            };
            let conn = read_array(conn_el, &layout, path)?;
            let offsets = read_array(off_el, &layout, path)?;
            let mut start = 0usize;
            let mut poly: Vec<u32> = Vec::new();
            for &o in &offsets {
                let end = o as usize;
                if end < start || end > conn.len() {
                    return Err(err(off_el, format!("offset {end} outside the {} connectivity entries (or decreasing)", conn.len())));
                }
                poly.clear();
                for &v in &conn[start..end] {
                    if v < 0.0 || v as usize >= n_points {
                        return Err(err(conn_el, format!("point index {v} outside the piece's {n_points} points")));
                    }
                    poly.push(base + v as u32);
                }
                if strips {
                    for k in 2..poly.len() {
                        // Alternate the winding so every triangle faces the same way.
                        let t = if k % 2 == 0 { [poly[k - 2], poly[k - 1], poly[k]] } else { [poly[k - 1], poly[k - 2], poly[k]] };
                        mesh.triangles.push(t);
                    }
                } else {
                    mesh.push_polygon(&poly);
                }
                start = end;
            }
        }
    }
    mesh.validate(path)
}

/// Values of one `DataArray` as f64 (exact for every VTK integer type used
/// for indices and for Float32/Float64).
fn read_array(el: &Element, layout: &Layout, path: &Path) -> Result<Vec<f64>, IoError> {
    let err = |msg: String| IoError::Xml { path: path.to_path_buf(), element: el.label(), msg };
    let ty = el.attr("type").unwrap_or("");
    let size = match ty {
        "Int8" | "UInt8" => 1,
        "Int16" | "UInt16" => 2,
        "Int32" | "UInt32" | "Float32" => 4,
        "Int64" | "UInt64" | "Float64" => 8,
        _ => {
            return Err(err(format!("type=\"{ty}\": expected a VTK number type (Int8 … UInt64, Float32, Float64)")));
        }
    };
    let format = el.attr("format").unwrap_or("ascii");
    let bytes = match format {
        "ascii" => {
            return el
                .text
                .split_whitespace()
                .enumerate()
                .map(|(i, t)| t.parse::<f64>().map_err(|_| err(format!("value {} ('{t}') is not a number", i + 1))))
                .collect();
        }
        "binary" => {
            let s: String = el.text.chars().filter(|c| !c.is_whitespace()).collect();
            decode_base64_block(&s, layout).map_err(&err)?
        }
        "appended" => {
            let offset: usize =
                el.attr("offset").and_then(|o| o.trim().parse().ok()).ok_or_else(|| err("format=\"appended\" without a numeric offset".into()))?;
            match &layout.appended {
                None => {
                    return Err(err("format=\"appended\" but the file has no <AppendedData> section".into()));
                }
                Some(Appended::Raw(data)) => {
                    let at = data.get(offset..).ok_or_else(|| err(format!("offset {offset} beyond the {} bytes of appended data", data.len())))?;
                    decode_raw_block(at, layout).map_err(&err)?
                }
                Some(Appended::Base64(text)) => {
                    let at = text.get(offset..).ok_or_else(|| err(format!("offset {offset} beyond the {} characters of appended data", text.len())))?;
                    decode_base64_block(at, layout).map_err(&err)?
                }
            }
        }
        f => {
            return Err(err(format!("format=\"{f}\": expected ascii, binary or appended")));
        }
    };
    if bytes.len() % size != 0 {
        return Err(err(format!("{} bytes of data: not a whole number of {ty} values", bytes.len())));
    }
    Ok(bytes.chunks_exact(size).map(|c| number(ty, c, layout.order)).collect())
}

fn number(ty: &str, c: &[u8], order: Order) -> f64 {
    macro_rules! conv {
        ($t:ty) => {{
            let a = c.try_into().expect("chunk size matches the type");
            (if order == Order::Little { <$t>::from_le_bytes(a) } else { <$t>::from_be_bytes(a) }) as f64
        }};
    }
    match ty {
        "Int8" => conv!(i8),
        "UInt8" => conv!(u8),
        "Int16" => conv!(i16),
        "UInt16" => conv!(u16),
        "Int32" => conv!(i32),
        "UInt32" => conv!(u32),
        "Float32" => conv!(f32),
        "Int64" => conv!(i64),
        "UInt64" => conv!(u64),
        _ => conv!(f64),
    }
}

fn header_word(bytes: &[u8], k: usize, layout: &Layout) -> Result<usize, String> {
    let w = layout.header_bytes;
    let c = bytes.get(k * w..(k + 1) * w).ok_or("binary data ends inside its header")?;
    let v = if w == 4 {
        u64::from(if layout.order == Order::Little {
            u32::from_le_bytes(c.try_into().expect("4 bytes"))
        } else {
            u32::from_be_bytes(c.try_into().expect("4 bytes"))
        })
    } else if layout.order == Order::Little {
        u64::from_le_bytes(c.try_into().expect("8 bytes"))
    } else {
        u64::from_be_bytes(c.try_into().expect("8 bytes"))
    };
    usize::try_from(v).map_err(|_| format!("header value {v} too large"))
}

/// Header length in bytes and the data length it announces (compressed
/// size for compressed data), from the header's bytes.
fn header_extent(header_start: &[u8], layout: &Layout) -> Result<(usize, usize), String> {
    if layout.compressed {
        let nb = header_word(header_start, 0, layout)?;
        if nb > 1 << 24 {
            return Err(format!("compressed header announces {nb} blocks"));
        }
        let hb = (3 + nb) * layout.header_bytes;
        let mut total = 0usize;
        for k in 0..nb {
            total = total.saturating_add(header_word(header_start, 3 + k, layout)?);
        }
        Ok((hb, total))
    } else {
        Ok((layout.header_bytes, header_word(header_start, 0, layout)?))
    }
}

/// The uncompressed data of a block: header followed by data bytes.
fn finish_block(header: &[u8], data: &[u8], layout: &Layout) -> Result<Vec<u8>, String> {
    if !layout.compressed {
        let n = header_word(header, 0, layout)?;
        return data.get(..n).map(<[u8]>::to_vec).ok_or_else(|| format!("header announces {n} bytes but {} follow", data.len()));
    }
    let nb = header_word(header, 0, layout)?;
    let block = header_word(header, 1, layout)?;
    let last = header_word(header, 2, layout)?;
    let mut out = Vec::new();
    let mut at = 0usize;
    for k in 0..nb {
        let csize = header_word(header, 3 + k, layout)?;
        let chunk = data.get(at..at + csize).ok_or_else(|| format!("compressed block {k} ({csize} bytes) runs past the data"))?;
        let expected = if k + 1 == nb && last != 0 { last } else { block };
        let mut buf = Vec::with_capacity(expected);
        flate2::read::ZlibDecoder::new(chunk).read_to_end(&mut buf).map_err(|e| format!("compressed block {k}: {e}"))?;
        if buf.len() != expected {
            return Err(format!("compressed block {k} inflates to {} bytes, header says {expected}", buf.len()));
        }
        out.extend_from_slice(&buf);
        at += csize;
    }
    Ok(out)
}

fn decode_raw_block(at: &[u8], layout: &Layout) -> Result<Vec<u8>, String> {
    let (hb, len) = header_extent(at, layout)?;
    let header = at.get(..hb).ok_or("binary data ends inside its header")?;
    let data = at.get(hb..hb.saturating_add(len)).ok_or_else(|| format!("header announces {len} bytes past the end of the data"))?;
    finish_block(header, data, layout)
}

fn b64(s: &str) -> Result<Vec<u8>, String> {
    base64::engine::general_purpose::STANDARD.decode(s).map_err(|e| format!("bad base64 data: {e}"))
}

/// Decode a base64 block starting at `s` (whitespace removed). VTK encodes
/// the header and the data either as one base64 stream or as two; when the
/// header's byte count is not a multiple of 3 the two differ, and a separate
/// header ends in `=` padding.
fn decode_base64_block(s: &str, layout: &Layout) -> Result<Vec<u8>, String> {
    let chars = |n: usize| n.div_ceil(3) * 4;
    let slice = |a: usize, b: usize| s.get(a..b).ok_or_else(|| format!("base64 data ends after {} characters, {b} needed", s.len()));
    let ws = layout.header_bytes;
    let hb = if layout.compressed {
        // The first three words (12 or 24 bytes, a multiple of 3) read the
        // same in both encodings; the block count comes first.
        let lead = b64(slice(0, chars(3 * ws))?)?;
        (3 + header_word(&lead, 0, layout)?) * ws
    } else {
        ws
    };
    let hc = chars(hb);
    if hb % 3 != 0 && slice(0, hc)?.ends_with('=') {
        let header = b64(slice(0, hc)?)?;
        let (_, len) = header_extent(&header, layout)?;
        let data = b64(slice(hc, hc + chars(len))?)?;
        finish_block(&header, &data, layout)
    } else {
        let head = b64(slice(0, hc)?)?;
        let (_, len) = header_extent(&head, layout)?;
        let all = b64(slice(0, chars(hb + len))?)?;
        finish_block(&all[..hb.min(all.len())], &all[hb.min(all.len())..], layout)
    }
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

fn rfind(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).rposition(|w| w == needle)
}
