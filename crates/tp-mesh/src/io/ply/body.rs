//! Reading a PLY body, ASCII or binary, instance by instance.

use super::header::{Element, Num, PropertyType, Scalar};
use super::F;
use crate::io::{syntax, truncated, Location, ReadError};

/// The body being read.
pub(super) enum Source<'a> {
    Ascii(AsciiBody<'a>),
    Binary(BinaryBody<'a>),
}

impl Source<'_> {
    /// Where instance `i` of `element` is (for ASCII, the line just read).
    pub(super) fn location(&self, element: &Element, i: u64) -> Location {
        match self {
            Source::Ascii(a) => Location::Line(a.line),
            Source::Binary(_) => Location::Element(format!("{} {i}", element.name)),
        }
    }

    pub(super) fn scalar(
        &mut self,
        s: Scalar,
        element: &Element,
        i: u64,
    ) -> Result<Num, ReadError> {
        match self {
            Source::Ascii(a) => a.scalar(s, element, i),
            Source::Binary(b) => b.scalar(s, element, i),
        }
    }

    /// Reads `n` list items, keeping them as integers in `keep`.
    pub(super) fn list(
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
    pub(super) fn remaining(&self) -> usize {
        match self {
            Source::Ascii(a) => a.bytes.len() - a.pos,
            Source::Binary(b) => b.bytes.len() - b.pos,
        }
    }

    /// Skips every instance of an element the mesh does not use.
    pub(super) fn skip(&mut self, element: &Element) -> Result<(), ReadError> {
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

pub(super) struct AsciiBody<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
    /// Line of the last token read.
    pub(super) line: usize,
}

impl<'a> AsciiBody<'a> {
    pub(super) fn new(bytes: &'a [u8], header_lines: usize) -> Self {
        AsciiBody {
            bytes,
            pos: 0,
            line: header_lines + 1,
        }
    }

    pub(super) fn token(&mut self) -> Option<&'a [u8]> {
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

    pub(super) fn scalar(
        &mut self,
        s: Scalar,
        element: &Element,
        i: u64,
    ) -> Result<Num, ReadError> {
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

pub(super) struct BinaryBody<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
    pub(super) big: bool,
}

impl BinaryBody<'_> {
    pub(super) fn truncated(&self, element: &Element, i: u64) -> ReadError {
        truncated(
            F,
            Location::Element(format!("{} {i}", element.name)),
            format!("file ends inside {} {i} of {}", element.name, element.count),
        )
    }

    pub(super) fn scalar(
        &mut self,
        s: Scalar,
        element: &Element,
        i: u64,
    ) -> Result<Num, ReadError> {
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
