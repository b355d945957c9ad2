//! Every writer's output reads back as the same mesh: same triangles, same
//! vertex count, positions exact for OBJ and PLY (and ASCII STL), exact in
//! `f32` for binary STL and glTF.
#![cfg(feature = "io")]

use std::path::PathBuf;

use tp_mesh::io::{
    self, read_mesh, read_mesh_as, read_mesh_bytes, write_mesh, write_mesh_to, write_mesh_with,
    Encoding, Format, ReadErrorKind, WriteError, WriteOptions,
};
use tp_mesh::{DVec3, Mesh};

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tp-io-roundtrip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn tetrahedron() -> Mesh {
    Mesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    )
    .unwrap()
}

/// An octahedron with awkward coordinates: far from the origin, tiny and
/// huge offsets, negative zero, values with no short decimal form.
fn octahedron() -> Mesh {
    let c = DVec3::new(1.0e6 + 0.1, -0.0, 1.0 / 3.0);
    let r = 2.0f64.sqrt();
    let positions = vec![
        c + DVec3::X * r,
        c - DVec3::X * r,
        c + DVec3::Y * r,
        c - DVec3::Y * r,
        c + DVec3::Z * r,
        c - DVec3::Z * (r + 1e-9),
    ];
    let triangles = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    Mesh::new(positions, triangles).unwrap()
}

/// A torus as an `n` by `m` grid of quads, each split in two.
fn torus(n: u32, m: u32) -> Mesh {
    let (big, small) = (2.0, 0.5);
    let mut positions = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let u = std::f64::consts::TAU * f64::from(i) / f64::from(n);
            let v = std::f64::consts::TAU * f64::from(j) / f64::from(m);
            let ring = big + small * v.cos();
            positions.push(DVec3::new(ring * u.cos(), ring * u.sin(), small * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m);
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    Mesh::new(positions, triangles).unwrap()
}

fn meshes() -> Vec<(&'static str, Mesh)> {
    vec![
        ("tetrahedron", tetrahedron()),
        ("octahedron", octahedron()),
        ("torus", torus(12, 8)),
    ]
}

/// How exactly a format keeps positions.
#[derive(Clone, Copy, Debug)]
enum Precision {
    Exact,
    F32,
}

/// Same triangles (as corner positions), same counts, positions to the
/// given precision.
fn assert_same(original: &Mesh, read: &Mesh, precision: Precision, what: &str) {
    assert_eq!(read.triangle_count(), original.triangle_count(), "{what}");
    assert_eq!(read.vertex_count(), original.vertex_count(), "{what}");
    for t in 0..original.triangle_count() {
        for (p, q) in original.triangle(t).iter().zip(read.triangle(t)) {
            match precision {
                Precision::Exact => assert_eq!(
                    p.to_array().map(f64::to_bits),
                    q.to_array().map(f64::to_bits),
                    "{what}: triangle {t}"
                ),
                Precision::F32 => assert_eq!(p.as_vec3(), q.as_vec3(), "{what}: triangle {t}"),
            }
        }
    }
    if let Precision::Exact = precision {
        assert_eq!(read.signed_volume(), original.signed_volume(), "{what}");
    }
}

const CASES: [(Format, Encoding, Precision, &str); 7] = [
    (Format::Obj, Encoding::Binary, Precision::Exact, "obj"),
    (Format::Stl, Encoding::Binary, Precision::F32, "stl"),
    (Format::Stl, Encoding::Ascii, Precision::Exact, "stl"),
    (Format::Ply, Encoding::Binary, Precision::Exact, "ply"),
    (Format::Ply, Encoding::Ascii, Precision::Exact, "ply"),
    (Format::Glb, Encoding::Binary, Precision::F32, "glb"),
    (Format::Gltf, Encoding::Binary, Precision::F32, "gltf"),
];

#[test]
fn every_format_round_trips_through_files() {
    for (name, mesh) in meshes() {
        for (format, encoding, precision, ext) in CASES {
            let path = temp_path(&format!("{name}-{encoding:?}.{ext}"));
            let options = WriteOptions {
                format: None,
                encoding,
            };
            write_mesh_with(&path, &mesh, &options).unwrap();
            let read = read_mesh(&path).unwrap();
            assert_same(
                &mesh,
                &read,
                precision,
                &format!("{name} {format} {encoding:?}"),
            );
            std::fs::remove_file(&path).unwrap();
        }
    }
}

#[test]
fn every_format_round_trips_through_memory() {
    for (name, mesh) in meshes() {
        for (format, encoding, precision, _) in CASES {
            let mut bytes = Vec::new();
            write_mesh_to(&mut bytes, &mesh, format, encoding).unwrap();
            let read = read_mesh_bytes(&bytes, format).unwrap();
            assert_same(
                &mesh,
                &read,
                precision,
                &format!("{name} {format} {encoding:?}"),
            );
        }
    }
}

#[test]
fn index_order_formats_keep_the_mesh_identical() {
    // PLY and glTF keep vertex order; PLY keeps every bit.
    let mesh = torus(7, 5);
    for encoding in [Encoding::Binary, Encoding::Ascii] {
        let mut bytes = Vec::new();
        write_mesh_to(&mut bytes, &mesh, Format::Ply, encoding).unwrap();
        assert_eq!(read_mesh_bytes(&bytes, Format::Ply).unwrap(), mesh);
    }
    let mut bytes = Vec::new();
    write_mesh_to(&mut bytes, &tetrahedron(), Format::Glb, Encoding::Binary).unwrap();
    assert_eq!(read_mesh_bytes(&bytes, Format::Glb).unwrap(), tetrahedron());
}

#[test]
fn stl_welds_to_the_distinct_positions() {
    // Two triangles sharing an edge, written as STL (which repeats corners).
    let mesh = Mesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)],
        vec![[0, 1, 2], [2, 1, 3]],
    )
    .unwrap();
    for encoding in [Encoding::Binary, Encoding::Ascii] {
        let mut bytes = Vec::new();
        write_mesh_to(&mut bytes, &mesh, Format::Stl, encoding).unwrap();
        let read = read_mesh_bytes(&bytes, Format::Stl).unwrap();
        assert_eq!(read, mesh, "{encoding:?}");
    }
    // Binary STL is 84 + 50 n bytes.
    let mut bytes = Vec::new();
    write_mesh_to(&mut bytes, &mesh, Format::Stl, Encoding::Binary).unwrap();
    assert_eq!(bytes.len(), 84 + 50 * 2);
    assert!(!bytes.starts_with(b"solid"));
}

#[test]
fn write_mesh_picks_the_format_by_extension_and_options_override_it() {
    let mesh = tetrahedron();
    let path = temp_path("by-extension.PLY");
    write_mesh(&path, &mesh).unwrap();
    assert!(std::fs::read(&path)
        .unwrap()
        .starts_with(b"ply\nformat binary_little_endian"));
    assert_eq!(read_mesh(&path).unwrap(), mesh);
    std::fs::remove_file(&path).unwrap();

    let path = temp_path("override.mesh");
    let options = WriteOptions {
        format: Some(Format::Stl),
        encoding: Encoding::Ascii,
    };
    write_mesh_with(&path, &mesh, &options).unwrap();
    assert!(std::fs::read(&path).unwrap().starts_with(b"solid"));
    let err = read_mesh(&path).unwrap_err();
    assert!(
        matches!(err.kind(), ReadErrorKind::UnknownFormat { extension: Some(e) } if e == "mesh")
    );
    assert_eq!(
        read_mesh_as(&path, Format::Stl).unwrap().triangle_count(),
        4
    );
    std::fs::remove_file(&path).unwrap();

    let err = write_mesh(temp_path("unknown.xyz"), &mesh).unwrap_err();
    assert!(matches!(err, WriteError::UnknownFormat { .. }), "{err}");
    assert!(!temp_path("unknown.xyz").exists());
}

#[test]
fn writers_reject_coordinates_beyond_f32() {
    let mesh = Mesh::new(
        vec![DVec3::ZERO, DVec3::X * 1e300, DVec3::Y],
        vec![[0, 1, 2]],
    )
    .unwrap();
    for format in [Format::Stl, Format::Glb, Format::Gltf] {
        let err = write_mesh_to(&mut Vec::new(), &mesh, format, Encoding::Binary).unwrap_err();
        assert!(
            matches!(err, WriteError::Unsupported { .. }),
            "{format}: {err}"
        );
    }
    // The f64 formats keep them.
    for format in [Format::Obj, Format::Ply] {
        let mut bytes = Vec::new();
        write_mesh_to(&mut bytes, &mesh, format, Encoding::Binary).unwrap();
        assert_eq!(read_mesh_bytes(&bytes, format).unwrap(), mesh);
    }
}

#[test]
fn empty_meshes_write_and_read_back() {
    let empty = Mesh::empty();
    for (format, encoding, _, _) in CASES {
        let mut bytes = Vec::new();
        write_mesh_to(&mut bytes, &empty, format, encoding).unwrap();
        let back = read_mesh_bytes(&bytes, format)
            .unwrap_or_else(|e| panic!("{format} {encoding:?}: {e}"));
        assert!(back.is_empty(), "{format} {encoding:?}");
    }
}

#[test]
fn write_errors_name_the_path() {
    let path = temp_path("no-such-dir/x.obj");
    let err = write_mesh(&path, &tetrahedron()).unwrap_err();
    assert!(
        matches!(&err, WriteError::Io { path: Some(p), .. } if p == &path),
        "{err}"
    );
    assert!(err.to_string().contains("x.obj"), "{err}");
    assert!(std::error::Error::source(&err).is_some());
    // `io` is usable as a module path too.
    let _ = io::Format::Obj;
}
