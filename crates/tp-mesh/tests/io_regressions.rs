//! Inputs that once crashed (or would crash) a reader, each a named test
//! with the input as a byte-string literal. Fuzz crashes land here: see
//! `fuzz/README.md`.
#![cfg(feature = "io")]

use tp_mesh::io::{read_gltf, read_obj, read_ply, read_stl, Format, ReadErrorKind};

/// Asserts the reader returned an error, and that the error displays.
fn assert_error(result: Result<tp_mesh::Mesh, tp_mesh::io::ReadError>) -> ReadErrorKind {
    match result {
        Ok(m) => panic!("read {} triangles, expected an error", m.triangle_count()),
        Err(e) => {
            assert!(!e.to_string().is_empty());
            e.into_kind()
        }
    }
}

/// `gltf::Glb::from_slice` computes `length - 12` unchecked: a GLB header
/// declaring fewer than 12 bytes overflows (a panic in debug builds). We
/// split GLB containers ourselves.
#[test]
fn glb_length_below_header_size() {
    let input = b"glTF\x02\x00\x00\x00\x04\x00\x00\x00\x00\x00\x00\x00JSON";
    assert!(matches!(
        assert_error(read_gltf(input, None)),
        ReadErrorKind::Syntax { .. }
    ));
}

/// The JSON chunk of a GLB beginning with the GLB magic must not be sniffed
/// as GLB again (which would reach the same unchecked subtraction).
#[test]
fn glb_json_chunk_starting_with_magic() {
    let input = b"glTF\x02\x00\x00\x00\x20\x00\x00\x00\x0c\x00\x00\x00JSONglTF\x02\x00\x00\x00\x00\x00\x00\x00";
    assert!(matches!(
        assert_error(read_gltf(input, None)),
        ReadErrorKind::Syntax { .. }
    ));
}

/// tobj resolves a relative index as `count + index` cast to `usize` and
/// then multiplies it by 3: far out-of-range relative normal or texture
/// indices overflow (a panic in debug builds). The scan rejects them first.
#[test]
fn obj_huge_relative_normal_index() {
    let input = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//-9223372036854775807 2//1 3//1\n";
    assert!(matches!(
        assert_error(read_obj(input)),
        ReadErrorKind::Syntax { .. }
    ));
    let input = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-4611686018427387905 2/1 3/1\n";
    assert!(matches!(
        assert_error(read_obj(input)),
        ReadErrorKind::Syntax { .. }
    ));
}

/// tobj multiplies an absolute normal index by 3 unchecked.
#[test]
fn obj_huge_absolute_normal_index() {
    let input = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//9223372036854775807 2//1 3//1\n";
    assert!(matches!(
        assert_error(read_obj(input)),
        ReadErrorKind::Syntax { .. }
    ));
}

/// tobj reads `l` lines of three or more vertices as faces: a polyline
/// alone is the empty mesh, not a triangle.
#[test]
fn obj_polyline_is_not_a_face() {
    let input = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n";
    assert!(read_obj(input).unwrap().is_empty());
}

/// tobj fails when only some vertices carry colours (it indexes colours by
/// vertex); we strip them.
#[test]
fn obj_partial_vertex_colours() {
    let input = b"v 0 0 0\nv 1 0 0 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let mesh = read_obj(input).unwrap();
    assert_eq!(mesh.triangle_count(), 1);
    assert_eq!(mesh.positions()[1], tp_mesh::DVec3::X);
}

/// A PLY list count of 2^32 - 1 must not reserve 32 GiB before the data is
/// checked (ASCII: the count is only text).
#[test]
fn ply_huge_ascii_list_count() {
    let input = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n4294967295 0 1 2\n";
    assert!(matches!(
        assert_error(read_ply(input)),
        ReadErrorKind::Truncated { .. }
    ));
}

/// A binary STL whose count says 2^32 - 1 triangles: no allocation before
/// the length check.
#[test]
fn stl_huge_declared_count() {
    let mut input = vec![b' '; 80];
    input.extend_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        assert_error(read_stl(&input)),
        ReadErrorKind::Truncated { .. }
    ));
}

/// A glTF accessor count of 2^64 - 1 must not overflow the size check.
#[test]
fn gltf_huge_accessor_count() {
    let input = br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"buffers":[{"byteLength":12,"uri":"data:,%00%00%00%00%00%00%00%00%00%00%00%00"}],"bufferViews":[{"buffer":0,"byteLength":12}],"accessors":[{"bufferView":0,"componentType":5126,"count":18446744073709551615,"type":"VEC3"}]}"#;
    assert!(matches!(
        assert_error(read_gltf(input, None)),
        ReadErrorKind::Truncated { .. }
    ));
}

/// Every committed fuzz seed is a valid file its reader accepts.
#[test]
fn fuzz_seeds_are_valid() {
    let seeds = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    let mut read = 0;
    for target in ["obj", "stl", "ply", "gltf"] {
        for entry in std::fs::read_dir(seeds.join(target)).unwrap() {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            let mesh = match target {
                "obj" => read_obj(&bytes),
                "stl" => read_stl(&bytes),
                "ply" => read_ply(&bytes),
                _ => read_gltf(&bytes, None),
            };
            let mesh = mesh.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(mesh.triangle_count() > 0);
            read += 1;
        }
    }
    assert!(read >= 8, "only {read} seeds");
    let _ = Format::Obj;
}

/// Fuzz (gltf, crash-0bd89bdc): gltf-json's validation indexes the
/// accessors with a primitive's POSITION index unchecked, so an index past
/// the accessors panicked inside `validate`. We check it first.
#[test]
fn gltf_position_accessor_out_of_range() {
    let input =
        br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;
    let kind = assert_error(read_gltf(input, None));
    assert!(matches!(kind, ReadErrorKind::Syntax { .. }), "{kind}");
    let input = br#"{"asset":{"version":"2.0"},"accessors":[],"meshes":[{"primitives":[{"attributes":{"POSITION":7}}]}]}"#;
    let kind = assert_error(read_gltf(input, None));
    assert!(
        kind.to_string()
            .contains(r#"meshes[0].primitives[0].attributes["POSITION"]"#),
        "{kind}"
    );
}

/// Found in review: an ASCII PLY element without properties and a count of
/// 2^64 - 1 was skipped one (empty) instance at a time, effectively forever.
#[test]
fn ply_huge_element_without_properties() {
    let input = b"ply\nformat ascii 1.0\nelement nothing 18446744073709551615\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_eq!(read_ply(input).unwrap().triangle_count(), 1);
}
