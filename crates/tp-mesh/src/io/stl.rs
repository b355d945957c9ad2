//! STL, ASCII and binary.

use std::collections::HashMap;
use std::io::Write;

use glam::DVec3;

use super::{
    finish, fmt_f64, lines, parse_f64, syntax, tokens, truncated, write_io, Encoding, Format,
    Location, ReadError, ReadErrorKind, WriteError,
};
use crate::Mesh;

const F: Format = Format::Stl;
const HEADER: usize = 84;
const RECORD: usize = 50;

/// Reads an STL mesh, ASCII or binary.
///
/// The file is binary iff it is exactly `84 + 50 n` bytes long for the
/// triangle count `n` in its header (binary headers may begin with `solid`
/// too); otherwise it is ASCII if it begins with `solid`. Corners with
/// bitwise-identical coordinates (`-0.0` counting as `0.0`) become one
/// vertex, numbered in order of first occurrence. Facet normals are ignored.
///
/// # Errors
/// [`ReadErrorKind::Truncated`] for a binary file shorter than its count
/// says, [`ReadErrorKind::Syntax`] naming the line for malformed ASCII,
/// and [`ReadErrorKind::NonFinite`] for NaN or infinite coordinates;
/// without facets, the empty mesh.
pub fn read_stl(bytes: &[u8]) -> Result<Mesh, ReadError> {
    let len = bytes.len();
    let declared =
        (len >= HEADER).then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]));
    let expected = declared.map(|n| HEADER as u64 + RECORD as u64 * u64::from(n));
    if expected == Some(len as u64) {
        return read_binary(bytes);
    }
    let text = bytes
        .strip_prefix(b"\xef\xbb\xbf")
        .unwrap_or(bytes)
        .trim_ascii_start();
    let solid = text.len() >= 5 && text[..5].eq_ignore_ascii_case(b"solid");
    // ASCII STL never holds a NUL byte; a binary header may begin with
    // "solid" all the same.
    if solid && !bytes.contains(&0) {
        return read_ascii(bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes));
    }
    match expected {
        None => Err(truncated(
            F,
            Location::Byte(len as u64),
            format!("a binary stl header needs {HEADER} bytes, the file has {len}"),
        )),
        Some(expected) => {
            let n = declared.unwrap_or(0);
            let message = format!(
                "binary stl declares {n} triangle{} ({expected} bytes) but the file has {len} bytes",
                if n == 1 { "" } else { "s" }
            );
            if (len as u64) < expected {
                Err(truncated(F, Location::Byte(len as u64), message))
            } else {
                Err(syntax(F, Location::Byte(expected), message))
            }
        }
    }
}

/// Welds bitwise-identical positions into shared vertices.
#[derive(Default)]
struct Welder {
    index: HashMap<[u64; 3], u32>,
    positions: Vec<DVec3>,
}

impl Welder {
    /// The vertex for `p`, which must be finite.
    fn vertex(&mut self, p: DVec3) -> Result<u32, ReadError> {
        // Adding 0.0 turns -0.0 into 0.0, so both weld.
        let key = [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ];
        if let Some(&v) = self.index.get(&key) {
            return Ok(v);
        }
        let v = u32::try_from(self.positions.len()).map_err(|_| {
            ReadError::new(
                Some(F),
                ReadErrorKind::Unsupported {
                    feature: "more than 2^32 distinct vertices".into(),
                },
            )
        })?;
        self.index.insert(key, v);
        self.positions.push(p);
        Ok(v)
    }

    /// The number the next new vertex would get.
    fn next(&self) -> u32 {
        u32::try_from(self.positions.len()).unwrap_or(u32::MAX)
    }
}

fn read_binary(bytes: &[u8]) -> Result<Mesh, ReadError> {
    // The caller checked that the length is exactly 84 + 50 n.
    let n = (bytes.len() - HEADER) / RECORD;
    let mut welder = Welder::default();
    let mut triangles = Vec::with_capacity(n);
    for (t, record) in bytes[HEADER..].chunks_exact(RECORD).enumerate() {
        let mut tri = [0u32; 3];
        for (k, corner) in tri.iter_mut().enumerate() {
            let at = 12 + 12 * k;
            let c = |i: usize| {
                let o = at + 4 * i;
                f64::from(f32::from_le_bytes([
                    record[o],
                    record[o + 1],
                    record[o + 2],
                    record[o + 3],
                ]))
            };
            let p = DVec3::new(c(0), c(1), c(2));
            if !p.is_finite() {
                return Err(ReadError::new(
                    Some(F),
                    ReadErrorKind::NonFinite {
                        vertex: welder.next(),
                        location: Location::Byte((HEADER + RECORD * t + at) as u64),
                    },
                ));
            }
            *corner = welder.vertex(p)?;
        }
        triangles.push(tri);
    }
    finish(
        F,
        welder.positions,
        triangles,
        |_| Location::Unknown,
        |t| Location::Byte((HEADER + RECORD * t as usize) as u64),
    )
}

/// Where the ASCII parser is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum State {
    /// Before `solid` or after `endsolid`.
    Outside,
    /// Inside `solid`, between facets.
    Solid,
    /// After `facet`, before `outer loop`.
    Facet,
    /// Inside `outer loop`, with this many vertices so far.
    Loop(usize),
    /// After `endloop`, before `endfacet`.
    EndLoop,
}

fn read_ascii(bytes: &[u8]) -> Result<Mesh, ReadError> {
    let mut welder = Welder::default();
    let mut triangles = Vec::new();
    let mut state = State::Outside;
    let mut corners = [0u32; 3];
    let mut last_line = 0;
    for (line_no, line) in lines(bytes) {
        last_line = line_no;
        let mut words = tokens(line);
        let Some(keyword) = words.next() else {
            continue;
        };
        let is = |k: &str| keyword.eq_ignore_ascii_case(k.as_bytes());
        let at = Location::Line(line_no);
        let unexpected = |expected: &str| {
            syntax(
                F,
                Location::Line(line_no),
                format!(
                    "expected {expected}, found \"{}\"",
                    String::from_utf8_lossy(keyword)
                ),
            )
        };
        state = match state {
            State::Outside if is("solid") => State::Solid,
            State::Outside => return Err(unexpected("\"solid\"")),
            State::Solid if is("facet") => State::Facet,
            State::Solid if is("endsolid") => State::Outside,
            State::Solid => return Err(unexpected("\"facet\" or \"endsolid\"")),
            State::Facet if is("outer") => {
                match words.next() {
                    Some(w) if w.eq_ignore_ascii_case(b"loop") => {}
                    _ => return Err(syntax(F, at, "expected \"outer loop\"")),
                }
                State::Loop(0)
            }
            State::Facet => return Err(unexpected("\"outer loop\"")),
            State::Loop(k) if is("vertex") => {
                let mut c = [0.0; 3];
                for x in &mut c {
                    *x = match words.next() {
                        Some(w) => parse_f64(w).ok_or_else(|| {
                            syntax(
                                F,
                                Location::Line(line_no),
                                format!("bad coordinate \"{}\"", String::from_utf8_lossy(w)),
                            )
                        })?,
                        None => {
                            return Err(syntax(F, at, "expected 3 coordinates after \"vertex\""))
                        }
                    };
                }
                if words.next().is_some() {
                    return Err(syntax(F, at, "expected 3 coordinates after \"vertex\""));
                }
                if k == 3 {
                    return Err(syntax(F, at, "facet has more than 3 vertices"));
                }
                let p = DVec3::from_array(c);
                if !p.is_finite() {
                    return Err(ReadError::new(
                        Some(F),
                        ReadErrorKind::NonFinite {
                            vertex: welder.next(),
                            location: at,
                        },
                    ));
                }
                corners[k] = welder.vertex(p)?;
                State::Loop(k + 1)
            }
            State::Loop(k) if is("endloop") => {
                if k != 3 {
                    return Err(syntax(F, at, format!("facet has {k} vertices, expected 3")));
                }
                triangles.push(corners);
                State::EndLoop
            }
            State::Loop(_) => return Err(unexpected("\"vertex\" or \"endloop\"")),
            State::EndLoop if is("endfacet") => State::Solid,
            State::EndLoop => return Err(unexpected("\"endfacet\"")),
        };
    }
    // A missing `endsolid` is forgiven; a missing end of facet is not.
    if !matches!(state, State::Outside | State::Solid) {
        return Err(truncated(
            F,
            Location::Line(last_line),
            "file ends inside a facet",
        ));
    }
    finish(
        F,
        welder.positions,
        triangles,
        |_| Location::Unknown,
        |_| Location::Unknown,
    )
}

/// The unit normal `(b - a) x (c - a)`, zero for a degenerate triangle.
fn normal([a, b, c]: [DVec3; 3]) -> DVec3 {
    (b - a).cross(c - a).try_normalize().unwrap_or(DVec3::ZERO)
}

pub(super) fn write(w: &mut dyn Write, mesh: &Mesh, encoding: Encoding) -> Result<(), WriteError> {
    match encoding {
        Encoding::Binary => write_binary(w, mesh),
        Encoding::Ascii => write_ascii(w, mesh).map_err(write_io),
    }
}

fn write_binary(w: &mut dyn Write, mesh: &Mesh) -> Result<(), WriteError> {
    if let Some(p) = mesh.positions().iter().find(|p| !p.as_vec3().is_finite()) {
        return Err(WriteError::Unsupported {
            format: F,
            reason: format!("binary stl stores f32, which cannot hold the position {p}"),
        });
    }
    let n = u32::try_from(mesh.triangle_count()).map_err(|_| WriteError::TooLarge {
        format: F,
        size: HEADER as u64 + RECORD as u64 * mesh.triangle_count() as u64,
    })?;
    let mut header = [b' '; 80];
    let title = b"binary STL written by tp";
    header[..title.len()].copy_from_slice(title);
    (|| {
        w.write_all(&header)?;
        w.write_all(&n.to_le_bytes())?;
        let mut record = [0u8; RECORD];
        for tri in mesh.triangle_positions() {
            let vectors = [normal(tri), tri[0], tri[1], tri[2]];
            for (i, v) in vectors.iter().enumerate() {
                for (j, x) in v.as_vec3().to_array().iter().enumerate() {
                    let o = 12 * i + 4 * j;
                    record[o..o + 4].copy_from_slice(&x.to_le_bytes());
                }
            }
            w.write_all(&record)?;
        }
        Ok(())
    })()
    .map_err(write_io)
}

fn write_ascii(w: &mut dyn Write, mesh: &Mesh) -> std::io::Result<()> {
    let v = |p: DVec3| format!("{} {} {}", fmt_f64(p.x), fmt_f64(p.y), fmt_f64(p.z));
    writeln!(w, "solid tp")?;
    for tri in mesh.triangle_positions() {
        writeln!(w, "  facet normal {}", v(normal(tri)))?;
        writeln!(w, "    outer loop")?;
        for p in tri {
            writeln!(w, "      vertex {}", v(p))?;
        }
        writeln!(w, "    endloop")?;
        writeln!(w, "  endfacet")?;
    }
    writeln!(w, "endsolid tp")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welds_negative_zero_and_keeps_first_occurrence_order() {
        let text = b"solid t
facet normal 0 0 1
outer loop
vertex 1 0 0
vertex 0 1 0
vertex -0 0 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0 1 0
vertex 1 1 0
endloop
endfacet
endsolid t
";
        let m = read_stl(text).unwrap();
        assert_eq!(m.vertex_count(), 4);
        assert_eq!(m.triangles(), &[[0, 1, 2], [2, 1, 3]]);
        assert_eq!(m.positions()[0], DVec3::X);
    }

    #[test]
    fn binary_header_may_start_with_solid() {
        let mesh = Mesh::new(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]).unwrap();
        let mut bytes = Vec::new();
        write_binary(&mut bytes, &mesh).unwrap();
        bytes[..5].copy_from_slice(b"solid");
        assert_eq!(bytes.len(), 134);
        let back = read_stl(&bytes).unwrap();
        assert_eq!(back, mesh);
    }

    #[test]
    fn solid_header_with_nul_is_a_broken_binary() {
        let mut bytes = vec![0u8; 84 + 25];
        bytes[..5].copy_from_slice(b"solid");
        bytes[80] = 1;
        let err = read_stl(&bytes).unwrap_err();
        assert!(
            matches!(err.kind(), ReadErrorKind::Truncated { .. }),
            "{err}"
        );
        assert_eq!(
            err.to_string(),
            "stl: byte 109: truncated: binary stl declares 1 triangle (134 bytes) but the file has 109 bytes"
        );
    }

    #[test]
    fn utf8_bom_before_solid() {
        let text = b"\xef\xbb\xbfsolid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        assert_eq!(read_stl(text).unwrap().triangle_count(), 1);
    }

    #[test]
    fn missing_endsolid_is_forgiven() {
        let text = b"solid\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
        assert_eq!(read_stl(text).unwrap().triangle_count(), 1);
        let text = b"solid\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\n";
        let err = read_stl(text).unwrap_err();
        assert!(matches!(
            err.kind(),
            ReadErrorKind::Truncated {
                location: Location::Line(4),
                ..
            }
        ));
    }
}
