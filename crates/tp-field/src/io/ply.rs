//! Stanford PLY: ASCII, binary little endian and binary big endian.

use std::io::Write;

use glam::DVec3;

use super::{
    finish, fmt_f64, syntax, tokens, truncated, write_io, Encoding, Format, Location, ReadError,
    ReadErrorKind, WriteError,
};
use crate::Mesh;

const F: Format = Format::Ply;

/// A scalar property type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"int64" => Scalar::I64,
            b"uint64" => Scalar::U64,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// A number read from the body.
#[derive(Clone, Copy, Debug)]
enum Num {
    Int(i64),
    Float(f64),
}

impl Num {
    fn as_f64(self) -> f64 {
        match self {
            Num::Int(i) => i as f64,
            Num::Float(x) => x,
        }
    }

    /// The value as an integer, if it is one.
    fn as_int(self) -> Option<i64> {
        match self {
            Num::Int(i) => Some(i),
            Num::Float(x) if x.fract() == 0.0 && x.abs() < 9.0e18 => Some(x as i64),
            Num::Float(_) => None,
        }
    }
}

#[derive(Clone, Debug)]
enum PropertyType {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    ty: PropertyType,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
    /// The header line that declares it.
    line: usize,
}

impl Element {
    fn find(&self, names: &[&str]) -> Option<usize> {
        self.properties
            .iter()
            .position(|p| names.contains(&p.name.as_str()))
    }

    /// Bytes of one binary instance if it has no lists, else the least it
    /// can take.
    fn min_size(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p.ty {
                PropertyType::Scalar(s) => s.size(),
                PropertyType::List { count, .. } => count.size(),
            })
            .sum()
    }

    fn has_lists(&self) -> bool {
        self.properties
            .iter()
            .any(|p| matches!(p.ty, PropertyType::List { .. }))
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Body {
    Ascii,
    Little,
    Big,
}

struct Header {
    body: Body,
    elements: Vec<Element>,
    /// Byte offset of the body.
    body_start: usize,
    /// Number of header lines (the body's first line is one more).
    lines: usize,
}

fn expect_word<'a>(w: Option<&'a [u8]>, line: usize, what: &str) -> Result<&'a [u8], ReadError> {
    w.ok_or_else(|| syntax(F, Location::Line(line), format!("expected {what}")))
}

fn parse_header(bytes: &[u8]) -> Result<Header, ReadError> {
    let mut body = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut names = std::collections::HashSet::new();
    let mut offset = 0;
    let mut line_no = 0;
    loop {
        if offset >= bytes.len() {
            return Err(truncated(
                F,
                Location::Line(line_no.max(1)),
                "file ends inside the header (no end_header)",
            ));
        }
        let end = bytes[offset..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| offset + p);
        let raw = &bytes[offset..end];
        let line = raw.strip_suffix(b"\r").unwrap_or(raw);
        offset = (end + 1).min(bytes.len());
        line_no += 1;
        let at = Location::Line(line_no);
        let mut words = tokens(line);
        if line_no == 1 {
            if line.trim_ascii() != b"ply" {
                return Err(syntax(F, at, "not a ply file: expected \"ply\" on line 1"));
            }
            continue;
        }
        let Some(keyword) = words.next() else {
            continue;
        };
        let word = |w, what| expect_word(w, line_no, what);
        let text = |w: &[u8]| String::from_utf8_lossy(w).into_owned();
        match keyword {
            b"format" => {
                body = Some(match word(words.next(), "a format")? {
                    b"ascii" => Body::Ascii,
                    b"binary_little_endian" => Body::Little,
                    b"binary_big_endian" => Body::Big,
                    other => {
                        return Err(syntax(F, at, format!("unknown format \"{}\"", text(other))))
                    }
                });
            }
            b"comment" | b"obj_info" => {}
            b"element" => {
                let name = text(word(words.next(), "an element name")?);
                let count = word(words.next(), "an element count")?;
                let count = std::str::from_utf8(count)
                    .ok()
                    .and_then(|c| c.parse::<u64>().ok())
                    .ok_or_else(|| {
                        syntax(
                            F,
                            Location::Line(line_no),
                            format!("bad element count \"{}\"", text(count)),
                        )
                    })?;
                if !names.insert(name.clone()) {
                    return Err(syntax(
                        F,
                        at,
                        format!("element \"{name}\" is declared twice"),
                    ));
                }
                elements.push(Element {
                    name,
                    count,
                    properties: Vec::new(),
                    line: line_no,
                });
            }
            b"property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(syntax(F, at, "property before any element"));
                };
                let scalar = |w: &[u8]| {
                    Scalar::parse(w).ok_or_else(|| {
                        syntax(
                            F,
                            Location::Line(line_no),
                            format!("unknown property type \"{}\"", text(w)),
                        )
                    })
                };
                let first = word(words.next(), "a property type")?;
                let ty = if first == b"list" {
                    let count = scalar(word(words.next(), "a list count type")?)?;
                    let item = scalar(word(words.next(), "a list item type")?)?;
                    PropertyType::List { count, item }
                } else {
                    PropertyType::Scalar(scalar(first)?)
                };
                let name = text(word(words.next(), "a property name")?);
                element.properties.push(Property { name, ty });
            }
            b"end_header" => break,
            other => {
                return Err(syntax(
                    F,
                    at,
                    format!("unknown header keyword \"{}\"", text(other)),
                ))
            }
        }
    }
    let body =
        body.ok_or_else(|| syntax(F, Location::Line(line_no), "header has no format line"))?;
    Ok(Header {
        body,
        elements,
        body_start: offset,
        lines: line_no,
    })
}

/// Reads a PLY mesh: ASCII, binary little or big endian.
///
/// Uses the `x`, `y`, `z` properties of the `vertex` element (any numeric
/// type) and the `vertex_indices` (or `vertex_index`) list of the `face`
/// element; polygons are fan-triangulated. Other elements and properties are
/// skipped.
///
/// # Errors
/// [`ReadErrorKind::Syntax`] naming the line for a malformed header or ASCII
/// body, [`ReadErrorKind::Truncated`] when the body ends early,
/// [`ReadErrorKind::NonFinite`], [`ReadErrorKind::IndexOutOfRange`],
/// [`ReadErrorKind::Syntax`] for faces with fewer than 3 vertices, and
/// [`ReadErrorKind::Empty`] without faces.
pub fn read_ply(bytes: &[u8]) -> Result<Mesh, ReadError> {
    let header = parse_header(bytes)?;
    let vertex_element = header.elements.iter().find(|e| e.name == "vertex");
    let vertex_count = vertex_element.map_or(0, |e| e.count);
    let mut xyz = None;
    if let Some(e) = vertex_element {
        let mut ids = [0; 3];
        for (id, name) in ids.iter_mut().zip(["x", "y", "z"]) {
            *id = e.find(&[name]).ok_or_else(|| {
                syntax(
                    F,
                    Location::Line(e.line),
                    format!("vertex element has no \"{name}\" property"),
                )
            })?;
            if !matches!(e.properties[*id].ty, PropertyType::Scalar(_)) {
                return Err(syntax(
                    F,
                    Location::Line(e.line),
                    format!("vertex property \"{name}\" is a list"),
                ));
            }
        }
        xyz = Some(ids);
    }
    let mut indices = None;
    if let Some(e) = header.elements.iter().find(|e| e.name == "face") {
        let id = e.find(&["vertex_indices", "vertex_index"]).ok_or_else(|| {
            syntax(
                F,
                Location::Line(e.line),
                "face element has no \"vertex_indices\" list",
            )
        })?;
        if !matches!(e.properties[id].ty, PropertyType::List { .. }) {
            return Err(syntax(
                F,
                Location::Line(e.line),
                "face property \"vertex_indices\" is not a list",
            ));
        }
        indices = Some(id);
    }
    let body = &bytes[header.body_start..];
    let mut source = match header.body {
        Body::Ascii => Source::Ascii(AsciiBody::new(body, header.lines)),
        Body::Little => Source::Binary(BinaryBody {
            bytes: body,
            pos: 0,
            big: false,
        }),
        Body::Big => Source::Binary(BinaryBody {
            bytes: body,
            pos: 0,
            big: true,
        }),
    };

    let mut positions = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut values = Vec::new();
    for element in &header.elements {
        let is_vertex = element.name == "vertex";
        let is_face = element.name == "face";
        if !is_vertex && !is_face {
            source.skip(element)?;
            continue;
        }
        // Each instance takes at least one byte: never reserve more than
        // the body could hold.
        let cap = (element
            .count
            .min((body.len() / element.min_size().max(1)) as u64)) as usize;
        if is_vertex {
            positions.reserve(cap);
        } else {
            triangles.reserve(cap);
        }
        for i in 0..element.count {
            let mut list = Vec::new();
            values.clear();
            for (p, property) in element.properties.iter().enumerate() {
                match property.ty {
                    PropertyType::Scalar(s) => values.push(source.scalar(s, element, i)?),
                    PropertyType::List { count, item } => {
                        let n = source.scalar(count, element, i)?;
                        let n = n.as_int().filter(|&n| n >= 0).ok_or_else(|| {
                            syntax(
                                F,
                                source.location(element, i),
                                format!("bad list length {}", n.as_f64()),
                            )
                        })?;
                        let keep = is_face && Some(p) == indices;
                        source.list(n as u64, item, element, i, keep.then_some(&mut list))?;
                        values.push(Num::Int(n));
                    }
                }
            }
            if is_vertex {
                let [x, y, z] = xyz.unwrap_or([0; 3]);
                let p = DVec3::new(values[x].as_f64(), values[y].as_f64(), values[z].as_f64());
                if !p.is_finite() {
                    return Err(ReadError::new(
                        Some(F),
                        ReadErrorKind::NonFinite {
                            vertex: u32::try_from(i).unwrap_or(u32::MAX),
                            location: source.location(element, i),
                        },
                    ));
                }
                positions.push(p);
            } else {
                let face = u32::try_from(i).unwrap_or(u32::MAX);
                if list.len() < 3 {
                    return Err(syntax(
                        F,
                        source.location(element, i),
                        format!("face {i} has {} vertices, need at least 3", list.len()),
                    ));
                }
                let mut ids = Vec::with_capacity(list.len());
                for &v in &list {
                    match u32::try_from(v) {
                        Ok(id) if u64::from(id) < vertex_count => ids.push(id),
                        _ => {
                            return Err(ReadError::new(
                                Some(F),
                                ReadErrorKind::IndexOutOfRange {
                                    face,
                                    index: v,
                                    vertex_count: vertex_count as usize,
                                    location: source.location(element, i),
                                },
                            ))
                        }
                    }
                }
                for k in 1..ids.len() - 1 {
                    triangles.push([ids[0], ids[k], ids[k + 1]]);
                }
            }
        }
    }
    finish(
        F,
        positions,
        triangles,
        |v| Location::Element(format!("vertex {v}")),
        |_| Location::Unknown,
    )
}

/// The body being read.
enum Source<'a> {
    Ascii(AsciiBody<'a>),
    Binary(BinaryBody<'a>),
}

impl Source<'_> {
    /// Where instance `i` of `element` is (for ASCII, the line just read).
    fn location(&self, element: &Element, i: u64) -> Location {
        match self {
            Source::Ascii(a) => Location::Line(a.line),
            Source::Binary(_) => Location::Element(format!("{} {i}", element.name)),
        }
    }

    fn scalar(&mut self, s: Scalar, element: &Element, i: u64) -> Result<Num, ReadError> {
        match self {
            Source::Ascii(a) => a.scalar(s, element, i),
            Source::Binary(b) => b.scalar(s, element, i),
        }
    }

    /// Reads `n` list items, keeping them as integers in `keep`.
    fn list(
        &mut self,
        n: u64,
        item: Scalar,
        element: &Element,
        i: u64,
        keep: Option<&mut Vec<i64>>,
    ) -> Result<(), ReadError> {
        if let Source::Binary(b) = self {
            // Check the whole list fits before reading (or reserving) it.
            let need = n.checked_mul(item.size() as u64);
            if need.is_none_or(|need| need > (b.bytes.len() - b.pos) as u64) {
                return Err(b.truncated(element, i));
            }
        }
        match keep {
            Some(out) => {
                // Each item takes at least one byte (two in ASCII).
                out.reserve(n.min(self.remaining() as u64) as usize);
                for _ in 0..n {
                    let v = self.scalar(item, element, i)?;
                    let v = v.as_int().ok_or_else(|| {
                        syntax(
                            F,
                            self.location(element, i),
                            format!("vertex index {} is not an integer", v.as_f64()),
                        )
                    })?;
                    out.push(v);
                }
            }
            None => match self {
                Source::Binary(b) => b.pos += n as usize * item.size(),
                Source::Ascii(_) => {
                    for _ in 0..n {
                        self.scalar(item, element, i)?;
                    }
                }
            },
        }
        Ok(())
    }

    /// Bytes left in the body.
    fn remaining(&self) -> usize {
        match self {
            Source::Ascii(a) => a.bytes.len() - a.pos,
            Source::Binary(b) => b.bytes.len() - b.pos,
        }
    }

    /// Skips every instance of an element the mesh does not use.
    fn skip(&mut self, element: &Element) -> Result<(), ReadError> {
        if element.properties.is_empty() {
            // Instances without properties take no space (and a huge count
            // of them must not be counted through).
            return Ok(());
        }
        if let Source::Binary(b) = self {
            if !element.has_lists() {
                let size = element.min_size() as u64;
                let left = (b.bytes.len() - b.pos) as u64;
                match element.count.checked_mul(size) {
                    Some(total) if total <= left => {
                        b.pos += total as usize;
                        return Ok(());
                    }
                    _ => return Err(b.truncated(element, left / size.max(1))),
                }
            }
        }
        for i in 0..element.count {
            for property in &element.properties {
                match property.ty {
                    PropertyType::Scalar(s) => {
                        self.scalar(s, element, i)?;
                    }
                    PropertyType::List { count, item } => {
                        let n = self.scalar(count, element, i)?;
                        let n = n.as_int().filter(|&n| n >= 0).ok_or_else(|| {
                            syntax(
                                F,
                                self.location(element, i),
                                format!("bad list length {}", n.as_f64()),
                            )
                        })?;
                        self.list(n as u64, item, element, i, None)?;
                    }
                }
            }
        }
        Ok(())
    }
}

struct AsciiBody<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// Line of the last token read.
    line: usize,
}

impl<'a> AsciiBody<'a> {
    fn new(bytes: &'a [u8], header_lines: usize) -> Self {
        AsciiBody {
            bytes,
            pos: 0,
            line: header_lines + 1,
        }
    }

    fn token(&mut self) -> Option<&'a [u8]> {
        while let Some(&b) = self.bytes.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start).then(|| &self.bytes[start..self.pos])
    }

    fn scalar(&mut self, s: Scalar, element: &Element, i: u64) -> Result<Num, ReadError> {
        let Some(token) = self.token() else {
            return Err(truncated(
                F,
                Location::Line(self.line),
                format!("file ends inside {} {i} of {}", element.name, element.count),
            ));
        };
        let text = std::str::from_utf8(token).ok();
        let num = if s.is_float() {
            text.and_then(|t| t.parse::<f64>().ok()).map(Num::Float)
        } else {
            text.and_then(|t| t.parse::<i64>().ok()).map(Num::Int)
        };
        num.ok_or_else(|| {
            syntax(
                F,
                Location::Line(self.line),
                format!(
                    "bad {} value \"{}\" in {} {i}",
                    if s.is_float() { "float" } else { "integer" },
                    String::from_utf8_lossy(token),
                    element.name
                ),
            )
        })
    }
}

struct BinaryBody<'a> {
    bytes: &'a [u8],
    pos: usize,
    big: bool,
}

impl BinaryBody<'_> {
    fn truncated(&self, element: &Element, i: u64) -> ReadError {
        truncated(
            F,
            Location::Element(format!("{} {i}", element.name)),
            format!("file ends inside {} {i} of {}", element.name, element.count),
        )
    }

    fn scalar(&mut self, s: Scalar, element: &Element, i: u64) -> Result<Num, ReadError> {
        let size = s.size();
        let Some(raw) = self.bytes.get(self.pos..self.pos + size) else {
            return Err(self.truncated(element, i));
        };
        self.pos += size;
        let mut b = [0u8; 8];
        b[..size].copy_from_slice(raw);
        if self.big {
            b[..size].reverse();
        }
        // `b` now holds the value little endian.
        Ok(match s {
            Scalar::I8 => Num::Int(i64::from(b[0] as i8)),
            Scalar::U8 => Num::Int(i64::from(b[0])),
            Scalar::I16 => Num::Int(i64::from(i16::from_le_bytes([b[0], b[1]]))),
            Scalar::U16 => Num::Int(i64::from(u16::from_le_bytes([b[0], b[1]]))),
            Scalar::I32 => Num::Int(i64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]]))),
            Scalar::U32 => Num::Int(i64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))),
            Scalar::I64 => Num::Int(i64::from_le_bytes(b)),
            Scalar::U64 => Num::Int(i64::try_from(u64::from_le_bytes(b)).unwrap_or(i64::MAX)),
            Scalar::F32 => Num::Float(f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))),
            Scalar::F64 => Num::Float(f64::from_le_bytes(b)),
        })
    }
}

pub(super) fn write(w: &mut dyn Write, mesh: &Mesh, encoding: Encoding) -> Result<(), WriteError> {
    if mesh.vertex_count() > i32::MAX as usize {
        return Err(WriteError::Unsupported {
            format: F,
            reason: format!(
                "{} vertices exceed the int range of ply vertex indices",
                mesh.vertex_count()
            ),
        });
    }
    let format = match encoding {
        Encoding::Binary => "binary_little_endian",
        Encoding::Ascii => "ascii",
    };
    (|| {
        write!(
            w,
            "ply\nformat {format} 1.0\ncomment written by tp\n\
             element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
             element face {}\nproperty list uchar int vertex_indices\nend_header\n",
            mesh.vertex_count(),
            mesh.triangle_count()
        )?;
        match encoding {
            Encoding::Ascii => {
                for p in mesh.positions() {
                    writeln!(w, "{} {} {}", fmt_f64(p.x), fmt_f64(p.y), fmt_f64(p.z))?;
                }
                for [a, b, c] in mesh.triangles() {
                    writeln!(w, "3 {a} {b} {c}")?;
                }
            }
            Encoding::Binary => {
                for p in mesh.positions() {
                    let mut rec = [0u8; 24];
                    for (k, x) in p.to_array().iter().enumerate() {
                        rec[8 * k..8 * k + 8].copy_from_slice(&x.to_le_bytes());
                    }
                    w.write_all(&rec)?;
                }
                for t in mesh.triangles() {
                    let mut rec = [3u8; 13];
                    for (k, &v) in t.iter().enumerate() {
                        // Checked above: every index fits an i32.
                        rec[1 + 4 * k..5 + 4 * k].copy_from_slice(&(v as i32).to_le_bytes());
                    }
                    w.write_all(&rec)?;
                }
            }
        }
        Ok(())
    })()
    .map_err(write_io)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRA: &str = "ply
format ascii 1.0
comment a tetrahedron with an extra element and property
element vertex 4
property float x
property float y
property float z
property uchar red
element edge 1
property int vertex1
property int vertex2
element face 4
property uchar flags
property list uchar int vertex_indices
end_header
0 0 0 255
1 0 0 0
0 1 0 0
0 0 1 0
0 1
0 3 0 2 1
0 3 0 1 3
0 3 0 3 2
0 3 1 2 3
";

    fn to_binary(big: bool) -> Vec<u8> {
        let header = TETRA.split("end_header\n").next().unwrap().replace(
            "ascii",
            if big {
                "binary_big_endian"
            } else {
                "binary_little_endian"
            },
        );
        let mut out = format!("{header}end_header\n").into_bytes();
        let put = |out: &mut Vec<u8>, b: &[u8]| {
            let mut b = b.to_vec();
            if big {
                b.reverse();
            }
            out.extend_from_slice(&b);
        };
        let v = [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]];
        for p in v {
            for x in p {
                put(&mut out, &(x as f32).to_le_bytes());
            }
            out.push(7);
        }
        put(&mut out, &0i32.to_le_bytes());
        put(&mut out, &1i32.to_le_bytes());
        for f in [[0i32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
            out.push(0);
            out.push(3);
            for i in f {
                put(&mut out, &i.to_le_bytes());
            }
        }
        out
    }

    #[test]
    fn reads_ascii_and_both_binaries_alike() {
        let a = read_ply(TETRA.as_bytes()).unwrap();
        assert_eq!(a.triangles(), &[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]);
        assert!((a.signed_volume() - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(read_ply(&to_binary(false)).unwrap(), a);
        assert_eq!(read_ply(&to_binary(true)).unwrap(), a);
    }

    #[test]
    fn fan_triangulates_polygons() {
        let text = "ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty double x\r\nproperty double y\r\n\
                    property double z\r\nelement face 1\r\nproperty list uchar uint vertex_index\r\nend_header\r\n\
                    0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n4 0 1 2 3\r\n";
        let m = read_ply(text.as_bytes()).unwrap();
        assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn huge_declared_counts_fail_without_allocating() {
        let text = "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\n\
                    property float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0";
        let err = read_ply(text.as_bytes()).unwrap_err();
        assert!(
            matches!(err.kind(), ReadErrorKind::Truncated { .. }),
            "{err}"
        );
        let text = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n\
                    property float x\nproperty float y\nproperty float z\nelement face 1\n\
                    property list uint int vertex_indices\nend_header\n";
        let mut bytes = text.as_bytes().to_vec();
        bytes.extend_from_slice(&[0u8; 36]);
        bytes.extend_from_slice(&u32::MAX.to_le_bytes());
        let err = read_ply(&bytes).unwrap_err();
        assert!(
            matches!(err.kind(), ReadErrorKind::Truncated { .. }),
            "{err}"
        );
        assert_eq!(
            err.to_string(),
            "ply: face 0: truncated: file ends inside face 0 of 1"
        );
    }
}
