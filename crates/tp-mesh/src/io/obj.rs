//! Wavefront OBJ, read with `tobj` after a validating scan of our own.

use std::borrow::Cow;
use std::io::Write;

use glam::DVec3;

use super::{
    finish, par_lines, push_f64, syntax, unsupported, write_io, Format, Location, ReadError,
    ReadErrorKind, WriteError,
};
use crate::Mesh;

const F: Format = Format::Obj;

/// Reads a Wavefront OBJ mesh.
///
/// Polygons are fan-triangulated; points and lines are ignored; relative
/// (negative) indices are resolved; every object and group is concatenated
/// (a vertex used by two objects appears once in each). Within an object,
/// vertices are numbered in order of first use, and vertices no face uses
/// are dropped. `mtllib` and `usemtl` are accepted but materials are not
/// loaded. Invalid UTF-8 is replaced, not rejected.
///
/// The text is scanned before `tobj` parses it, so that errors name their
/// line (`tobj`'s do not) and so that no index reaches `tobj` that could
/// overflow its arithmetic.
///
/// # Errors
/// [`ReadErrorKind::Syntax`] for a line that does not parse,
/// [`ReadErrorKind::NonFinite`] for a NaN or infinite `v` line (used or not),
/// [`ReadErrorKind::IndexOutOfRange`] for a face index that is 0 or refers
/// past the vertices, a face with fewer than 3 vertices is
/// [`ReadErrorKind::Syntax`]; a file without faces is the empty mesh.
pub fn read_obj(bytes: &[u8]) -> Result<Mesh, ReadError> {
    let text = String::from_utf8_lossy(bytes);
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let scan = scan(text)?;
    // tobj misaligns vertex colours when only some vertices have them (and
    // then fails), and reads `l` lines of 3 or more vertices as faces;
    // neither is needed, so strip them.
    let text: Cow<'_, str> = if scan.rewrite {
        Cow::Owned(rewrite(text))
    } else {
        Cow::Borrowed(text)
    };
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| syntax(F, Location::Unknown, e.to_string()))?;

    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let offset = u32::try_from(positions.len())
            .map_err(|_| unsupported(F, "more than 2^32 vertices"))?;
        positions.extend(
            model
                .mesh
                .positions
                .chunks_exact(3)
                .map(|c| DVec3::new(c[0], c[1], c[2])),
        );
        for t in model.mesh.indices.chunks_exact(3) {
            let shifted = [t[0], t[1], t[2]].map(|i| i.checked_add(offset));
            match shifted {
                [Some(a), Some(b), Some(c)] => triangles.push([a, b, c]),
                _ => return Err(unsupported(F, "more than 2^32 vertices")),
            }
        }
    }
    finish(
        F,
        positions,
        triangles,
        |_| Location::Unknown,
        |_| Location::Unknown,
    )
}

/// What the scan learnt.
struct Scan {
    /// Some `v` line carries a colour or there is an `l` line.
    rewrite: bool,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Attribute {
    Position,
    Texture,
    Normal,
}

/// A face index that refers past the elements declared so far; `tobj`
/// accepts it if the element is declared before the object ends.
struct Forward {
    line: usize,
    face: u32,
    attribute: Attribute,
    written: i64,
    resolved: u64,
}

#[derive(Default)]
struct Counts {
    v: u64,
    vt: u64,
    vn: u64,
}

impl Counts {
    fn of(&self, a: Attribute) -> u64 {
        match a {
            Attribute::Position => self.v,
            Attribute::Texture => self.vt,
            Attribute::Normal => self.vn,
        }
    }
}

fn index_error(line: usize, face: u32, index: i64, vertex_count: u64) -> ReadError {
    ReadError::new(
        Some(F),
        ReadErrorKind::IndexOutOfRange {
            face,
            index,
            vertex_count: vertex_count as usize,
            location: Location::Line(line),
        },
    )
}

fn attribute_error(line: usize, a: Attribute, index: i64, count: u64) -> ReadError {
    let what = match a {
        Attribute::Texture => "texture coordinate",
        Attribute::Normal => "normal",
        Attribute::Position => "vertex",
    };
    syntax(
        F,
        Location::Line(line),
        format!("{what} index {index} is out of range ({count} declared)"),
    )
}

/// Checks forward references when `tobj` would: at the end of an object.
fn flush(forward: &mut Vec<Forward>, counts: &Counts) -> Result<(), ReadError> {
    for f in forward.drain(..) {
        let count = counts.of(f.attribute);
        if f.resolved < count {
            continue;
        }
        match f.attribute {
            Attribute::Position => return Err(index_error(f.line, f.face, f.written, count)),
            // Without any texture coordinates (normals), tobj ignores their
            // indices.
            _ if count == 0 => {}
            a => return Err(attribute_error(f.line, a, f.written, count)),
        }
    }
    Ok(())
}

/// Validates the text the way `tobj` parses it, naming lines.
fn scan(text: &str) -> Result<Scan, ReadError> {
    let mut counts = Counts::default();
    let mut faces = 0u32;
    let mut forward = Vec::new();
    let mut rewrite = false;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        let at = || Location::Line(line_no);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for x in &mut c {
                    let w = words
                        .next()
                        .ok_or_else(|| syntax(F, at(), "expected 3 coordinates after \"v\""))?;
                    *x = w
                        .parse()
                        .map_err(|_| syntax(F, at(), format!("bad coordinate \"{w}\"")))?;
                }
                let rest: Vec<&str> = words.collect();
                match rest.len() {
                    0 => {}
                    1 => {
                        let w: f64 = rest[0].parse().map_err(|_| {
                            syntax(F, at(), format!("bad w coordinate \"{}\"", rest[0]))
                        })?;
                        if w == 0.0 {
                            return Err(syntax(F, at(), "w coordinate is zero"));
                        }
                        for x in &mut c {
                            *x /= w;
                        }
                    }
                    3 => rewrite = true,
                    n => {
                        return Err(syntax(
                            F,
                            at(),
                            format!(
                            "expected 3 coordinates and an optional w or colour, found {} values",
                            n + 3
                        ),
                        ))
                    }
                }
                if !c.iter().all(|x| x.is_finite()) {
                    return Err(ReadError::new(
                        Some(F),
                        ReadErrorKind::NonFinite {
                            vertex: u32::try_from(counts.v).unwrap_or(u32::MAX),
                            location: at(),
                        },
                    ));
                }
                counts.v += 1;
            }
            Some(keyword @ ("vt" | "vn")) => {
                let n = if keyword == "vt" { 2 } else { 3 };
                for _ in 0..n {
                    match words.next().map(str::parse::<f64>) {
                        Some(Ok(_)) => {}
                        _ => {
                            return Err(syntax(
                                F,
                                at(),
                                format!("expected {n} numbers after \"{keyword}\""),
                            ))
                        }
                    }
                }
                if keyword == "vt" {
                    counts.vt += 1;
                } else {
                    counts.vn += 1;
                }
            }
            Some(keyword @ ("f" | "l")) => {
                let is_face = keyword == "f";
                rewrite |= !is_face;
                let mut corners = 0usize;
                for token in words {
                    corners += 1;
                    let mut has_vertex = false;
                    for (k, piece) in token.split('/').enumerate() {
                        if piece.is_empty() {
                            continue;
                        }
                        let attribute = match k {
                            0 => Attribute::Position,
                            1 => Attribute::Texture,
                            2 => Attribute::Normal,
                            _ => {
                                return Err(syntax(
                                    F,
                                    at(),
                                    format!("bad face vertex \"{token}\" (more than v/vt/vn)"),
                                ))
                            }
                        };
                        let written: i64 = piece.parse().map_err(|_| {
                            let whole = if piece == token {
                                String::new()
                            } else {
                                format!(" in \"{token}\"")
                            };
                            syntax(F, at(), format!("bad index \"{piece}\"{whole}"))
                        })?;
                        has_vertex |= attribute == Attribute::Position;
                        if !is_face {
                            // tobj ignores lines; only their syntax matters.
                            continue;
                        }
                        let count = counts.of(attribute);
                        let resolved = if written < 0 {
                            i128::from(count) + i128::from(written)
                        } else {
                            i128::from(written) - 1
                        };
                        if written == 0 && attribute != Attribute::Position {
                            // tobj reads index 0 as "no texture coordinate
                            // (normal)".
                            continue;
                        }
                        if resolved < 0 {
                            return Err(match attribute {
                                Attribute::Position => index_error(line_no, faces, written, count),
                                a => attribute_error(line_no, a, written, count),
                            });
                        }
                        let resolved = resolved as u64;
                        if resolved >= count {
                            forward.push(Forward {
                                line: line_no,
                                face: faces,
                                attribute,
                                written,
                                resolved,
                            });
                        }
                    }
                    if !has_vertex {
                        return Err(syntax(
                            F,
                            at(),
                            format!("face vertex \"{token}\" has no vertex index"),
                        ));
                    }
                }
                if is_face {
                    if corners < 3 {
                        return Err(syntax(
                            F,
                            at(),
                            format!("face has {corners} vertices, need at least 3"),
                        ));
                    }
                    faces = faces.saturating_add(1);
                }
            }
            Some("o" | "g") => flush(&mut forward, &counts)?,
            Some("usemtl") => {
                // As tobj reads the name.
                let name = line.split_once(' ').unwrap_or_default().1.trim();
                if name.is_empty() {
                    return Err(syntax(F, at(), "usemtl without a material name"));
                }
            }
            _ => {}
        }
    }
    flush(&mut forward, &counts)?;
    Ok(Scan { rewrite })
}

/// The text with the colour of every `v x y z r g b` line and every `l`
/// line removed (leaving the line count as it was).
fn rewrite(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.len() == 7 && words[0] == "v" {
            out.push_str(&words[..4].join(" "));
        } else if words.first() == Some(&"l") {
            // An empty line.
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

pub(super) fn write(w: &mut dyn Write, mesh: &Mesh) -> Result<(), WriteError> {
    (|| {
        use std::fmt::Write as _;
        writeln!(w, "# written by tp")?;
        let vertices = par_lines(mesh.positions(), |s, scratch, p| {
            s.push('v');
            for x in p.to_array() {
                s.push(' ');
                push_f64(s, x, scratch);
            }
            s.push('\n');
        });
        let faces = par_lines(mesh.triangles(), |s, _, t| {
            let [a, b, c] = t.map(|i| u64::from(i) + 1);
            let _ = writeln!(s, "f {a} {b} {c}");
        });
        for chunk in vertices.iter().chain(&faces) {
            w.write_all(chunk.as_bytes())?;
        }
        Ok(())
    })()
    .map_err(write_io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_indices_quads_and_objects() {
        let text = "# square and triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                    o a\nf -4 -3 -2 -1\no b\nv 0 0 1\nf 1 2 -1\n";
        let m = read_obj(text.as_bytes()).unwrap();
        assert_eq!(m.triangle_count(), 3);
        // Object b reuses vertices 1 and 2 as its own copies.
        assert_eq!(m.vertex_count(), 4 + 3);
        assert_eq!(m.triangle(2), [DVec3::ZERO, DVec3::X, DVec3::Z]);
    }

    #[test]
    fn colours_w_and_texture_indices() {
        let text = "v 0 0 0 1 0 0\nv 2 0 0 2\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3//1\n";
        let m = read_obj(text.as_bytes()).unwrap();
        assert_eq!(m.triangle(0), [DVec3::ZERO, DVec3::X, DVec3::Y]);
    }

    #[test]
    fn forward_reference_within_an_object_is_accepted() {
        let text = "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
        assert_eq!(read_obj(text.as_bytes()).unwrap().triangle_count(), 1);
        let text = "o a\nf 1 2 3\no b\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
        let err = read_obj(text.as_bytes()).unwrap_err();
        assert!(
            matches!(
                err.kind(),
                ReadErrorKind::IndexOutOfRange {
                    location: Location::Line(2),
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn bom_and_mtllib_are_harmless() {
        let text = "\u{feff}mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
        assert_eq!(read_obj(text.as_bytes()).unwrap().triangle_count(), 1);
    }
}
