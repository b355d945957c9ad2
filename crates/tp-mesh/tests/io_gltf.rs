//! glTF scenes: node transforms (composed down the hierarchy, mirrored nodes
//! flipping winding), scene selection, and external buffer files.
#![cfg(feature = "io")]

use std::f64::consts::FRAC_1_SQRT_2;
use tp_mesh::io::{read_gltf, read_mesh, read_mesh_bytes, Format, ReadErrorKind};

use tp_mesh::{DVec3, Mesh};

const TETRA_POSITIONS: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
];
const TETRA_TRIANGLES: [[u16; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

/// Positions (48 bytes) then u16 indices (24 bytes).
fn tetra_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for p in TETRA_POSITIONS {
        for x in p {
            bin.extend_from_slice(&x.to_le_bytes());
        }
    }
    for t in TETRA_TRIANGLES {
        for i in t {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    bin
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = c
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, &b)| n | u32::from(b) << (16 - 8 * i));
        for i in 0..4 {
            s.push(if i <= c.len() {
                A[(n >> (18 - 6 * i) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    s
}

/// A document around the tetrahedron mesh with the given nodes and scenes.
fn document(uri: &str, nodes: serde_json::Value, scenes: serde_json::Value) -> serde_json::Value {
    let mut doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": 72, "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 24}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}
        ]
    });
    if let serde_json::Value::Object(scenes) = scenes {
        doc.as_object_mut().unwrap().extend(scenes);
    }
    doc
}

fn data_uri() -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64(&tetra_bin())
    )
}

/// Signed volume of triangles `range` by the divergence theorem.
fn volume(mesh: &Mesh, range: std::ops::Range<usize>) -> f64 {
    range
        .map(|t| {
            let [a, b, c] = mesh.triangle(t);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

fn tetra_points() -> Vec<DVec3> {
    TETRA_POSITIONS
        .iter()
        .map(|p| DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .collect()
}

#[test]
fn instances_are_transformed_and_mirrors_keep_outward_winding() {
    let nodes = serde_json::json!([
        {"mesh": 0, "translation": [10, 0, 0]},
        {"mesh": 0, "translation": [0, 5, 0], "scale": [-1, 1, 1]},
        // A parent moving its child, which scales by 2 and rotates 90
        // degrees about z.
        {"translation": [0, 0, 20], "children": [3]},
        {"mesh": 0, "scale": [2, 2, 2], "rotation": [0, 0, FRAC_1_SQRT_2, FRAC_1_SQRT_2]},
        // Column-major matrix: a translation by (3, 4, 5).
        {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 3, 4, 5, 1]}
    ]);
    let doc = document(
        &data_uri(),
        nodes,
        serde_json::json!({"scene": 0, "scenes": [{"nodes": [0, 1, 2, 4]}]}),
    );
    let mesh = read_gltf(doc.to_string().as_bytes(), None).unwrap();
    assert_eq!(mesh.triangle_count(), 16);
    assert_eq!(mesh.vertex_count(), 16);

    let p = tetra_points();
    let rot = |v: DVec3| DVec3::new(-v.y, v.x, v.z);
    let expected: [Vec<DVec3>; 4] = [
        p.iter().map(|&v| v + DVec3::new(10.0, 0.0, 0.0)).collect(),
        p.iter()
            .map(|&v| DVec3::new(-v.x, v.y + 5.0, v.z))
            .collect(),
        p.iter()
            .map(|&v| rot(2.0 * v) + DVec3::new(0.0, 0.0, 20.0))
            .collect(),
        p.iter().map(|&v| v + DVec3::new(3.0, 4.0, 5.0)).collect(),
    ];
    for (k, want) in expected.iter().enumerate() {
        for (i, w) in want.iter().enumerate() {
            let got = mesh.positions()[4 * k + i];
            assert!(
                (got - *w).length() < 1e-6,
                "instance {k} vertex {i}: {got} != {w}"
            );
        }
        let v = volume(&mesh, 4 * k..4 * k + 4);
        let scale = if k == 2 { 8.0 } else { 1.0 };
        assert!((v - scale / 6.0).abs() < 1e-6, "instance {k}: volume {v}");
    }
    // The mirrored instance's triangles are reversed.
    assert_eq!(mesh.triangles()[4], [4, 5, 6]);
    assert_eq!(mesh.triangles()[0], [0, 2, 1]);
    assert!((mesh.signed_volume() - 11.0 / 6.0).abs() < 1e-6);
}

#[test]
fn scene_selection() {
    let nodes =
        serde_json::json!([{"mesh": 0}, {"mesh": 0, "translation": [1, 0, 0]}, {"children": [1]}]);
    let read = |scenes| {
        let doc = document(&data_uri(), nodes.clone(), scenes);
        read_gltf(doc.to_string().as_bytes(), None).unwrap()
    };
    // The default scene.
    let m = read(serde_json::json!({"scene": 1, "scenes": [{"nodes": [0]}, {"nodes": [2]}]}));
    assert_eq!(m.triangle_count(), 4);
    assert_eq!(m.positions()[1], DVec3::new(2.0, 0.0, 0.0));
    // No default: scene 0.
    let m = read(serde_json::json!({"scenes": [{"nodes": [0]}, {"nodes": [2]}]}));
    assert_eq!(m.positions()[1], DVec3::X);
    // No scenes: every root node (0 and 2, not 2's child 1 again).
    let m = read(serde_json::json!({}));
    assert_eq!(m.triangle_count(), 8);
}

#[test]
fn external_buffers_resolve_beside_the_gltf() {
    let dir = std::env::temp_dir().join(format!("tp-io-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tetra data.bin"), tetra_bin()).unwrap();
    let nodes = serde_json::json!([{"mesh": 0}]);
    let doc = document("tetra%20data.bin", nodes.clone(), serde_json::json!({}));
    let path = dir.join("tetra.gltf");
    std::fs::write(&path, doc.to_string()).unwrap();
    let m = read_mesh(&path).unwrap();
    assert_eq!(m.positions(), tetra_points().as_slice());
    assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-12);

    // From bytes there is no directory.
    let err = read_mesh_bytes(&std::fs::read(&path).unwrap(), Format::Gltf).unwrap_err();
    assert!(
        matches!(err.kind(), ReadErrorKind::Unsupported { .. }),
        "{err}"
    );

    // A missing buffer file is an I/O error naming it, on the .gltf's path.
    let doc = document("missing.bin", nodes, serde_json::json!({}));
    std::fs::write(&path, doc.to_string()).unwrap();
    let err = read_mesh(&path).unwrap_err();
    assert!(matches!(err.kind(), ReadErrorKind::Io(_)), "{err}");
    assert_eq!(err.path(), Some(path.as_path()));
    let source = std::error::Error::source(&err).unwrap().to_string();
    assert!(source.contains("missing.bin"), "{source}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gltf_crate_reads_what_we_write() {
    // Independent check of our GLB writer: the gltf crate's own accessor
    // reader sees the same positions and indices.
    let mesh = Mesh::new(
        tetra_points(),
        TETRA_TRIANGLES.iter().map(|t| t.map(u32::from)).collect(),
    )
    .unwrap();
    let mut bytes = Vec::new();
    tp_mesh::io::write_mesh_to(
        &mut bytes,
        &mesh,
        Format::Glb,
        tp_mesh::io::Encoding::Binary,
    )
    .unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = gltf.blob.clone().unwrap();
    let primitive = gltf.meshes().next().unwrap().primitives().next().unwrap();
    let reader = primitive.reader(|_| Some(&blob[..]));
    let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    assert_eq!(positions, TETRA_POSITIONS.to_vec());
    let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
    assert_eq!(indices, vec![0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
}
