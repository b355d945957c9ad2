//! Round trips and validation of the glTF writer.

use super::*;

fn tetra() -> Mesh {
    Mesh::new(
        vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    )
    .unwrap()
}

#[test]
fn glb_and_gltf_round_trip_and_validate() {
    for binary in [true, false] {
        let mut bytes = Vec::new();
        write(&mut bytes, &tetra(), binary).unwrap();
        if binary {
            assert_eq!(bytes.len() % 4, 0);
            assert_eq!(u32_at(&bytes, 8) as usize, bytes.len());
        }
        // The gltf crate (with validation) accepts what we write.
        let g = ::gltf::Gltf::from_slice(&bytes).unwrap();
        assert_eq!(g.blob.is_some(), binary);
        let acc = g.accessors().next().unwrap();
        assert_eq!(acc.min(), Some(serde_json::json!([0.0, 0.0, 0.0])));
        assert_eq!(acc.max(), Some(serde_json::json!([1.0, 1.0, 1.0])));
        assert_eq!(read_gltf(&bytes, None).unwrap(), tetra());
    }
}

#[test]
fn strips_and_fans_become_triangles() {
    // A unit square as a strip 0 1 2 3 and as a fan 0 1 2 3.
    let square = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let mut bin = Vec::new();
    for p in square {
        for x in p {
            bin.extend_from_slice(&x.to_le_bytes());
        }
    }
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&bin)
    );
    for (mode, expect) in [
        (5, vec![[0, 1, 2], [1, 3, 2]]),
        (6, vec![[1, 2, 0], [2, 3, 0]]),
        (0, vec![]),
    ] {
        let json = serde_json::json!({
            "asset": {"version": "2.0"},
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": mode}]}],
            "nodes": [{"mesh": 0}],
            "buffers": [{"byteLength": 48, "uri": uri}],
            "bufferViews": [{"buffer": 0, "byteLength": 48}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}],
        });
        let r = read_gltf(json.to_string().as_bytes(), None);
        if expect.is_empty() {
            assert!(r.unwrap().is_empty());
        } else {
            assert_eq!(r.unwrap().triangles(), expect.as_slice());
        }
    }
}
