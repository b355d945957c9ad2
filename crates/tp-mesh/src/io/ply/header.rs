//! The PLY header: elements, properties and their scalar types.

use super::F;
use crate::io::{syntax, tokens, truncated, Location, ReadError};

/// A scalar property type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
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
    pub(super) fn parse(name: &[u8]) -> Option<Scalar> {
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

    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    pub(super) fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// A number read from the body.
#[derive(Clone, Copy, Debug)]
pub(super) enum Num {
    Int(i64),
    Float(f64),
}

impl Num {
    pub(super) fn as_f64(self) -> f64 {
        match self {
            Num::Int(i) => i as f64,
            Num::Float(x) => x,
        }
    }

    /// The value as an integer, if it is one.
    pub(super) fn as_int(self) -> Option<i64> {
        match self {
            Num::Int(i) => Some(i),
            Num::Float(x) if x.fract() == 0.0 && x.abs() < 9.0e18 => Some(x as i64),
            Num::Float(_) => None,
        }
    }
}

#[derive(Clone, Debug)]
pub(super) enum PropertyType {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Clone, Debug)]
pub(super) struct Property {
    pub(super) name: String,
    pub(super) ty: PropertyType,
}

#[derive(Clone, Debug)]
pub(super) struct Element {
    pub(super) name: String,
    pub(super) count: u64,
    pub(super) properties: Vec<Property>,
    /// The header line that declares it.
    pub(super) line: usize,
}

impl Element {
    pub(super) fn find(&self, names: &[&str]) -> Option<usize> {
        self.properties
            .iter()
            .position(|p| names.contains(&p.name.as_str()))
    }

    /// Bytes of one binary instance if it has no lists, else the least it
    /// can take.
    pub(super) fn min_size(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p.ty {
                PropertyType::Scalar(s) => s.size(),
                PropertyType::List { count, .. } => count.size(),
            })
            .sum()
    }

    pub(super) fn has_lists(&self) -> bool {
        self.properties
            .iter()
            .any(|p| matches!(p.ty, PropertyType::List { .. }))
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Body {
    Ascii,
    Little,
    Big,
}

pub(super) struct Header {
    pub(super) body: Body,
    pub(super) elements: Vec<Element>,
    /// Byte offset of the body.
    pub(super) body_start: usize,
    /// Number of header lines (the body's first line is one more).
    pub(super) lines: usize,
}

pub(super) fn expect_word<'a>(
    w: Option<&'a [u8]>,
    line: usize,
    what: &str,
) -> Result<&'a [u8], ReadError> {
    w.ok_or_else(|| syntax(F, Location::Line(line), format!("expected {what}")))
}

pub(super) fn parse_header(bytes: &[u8]) -> Result<Header, ReadError> {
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
