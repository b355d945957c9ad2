//! Stanford PLY: ASCII, binary little endian and binary big endian.

use std::io::Write;

use glam::DVec3;

use super::{
    finish, fmt_f64, syntax, write_io, Encoding, Format, Location, ReadError, ReadErrorKind,
    WriteError,
};
use crate::Mesh;

mod body;
mod header;

use body::{AsciiBody, BinaryBody, Source};
use header::{parse_header, Body, Num, PropertyType};

const F: Format = Format::Ply;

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
/// and [`ReadErrorKind::Syntax`] for faces with fewer than 3 vertices;
/// without faces, the empty mesh.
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
