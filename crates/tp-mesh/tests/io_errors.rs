//! Malformed input, per reader: each case must give the right
//! [`ReadErrorKind`] and, where the format has lines, name the line.
#![cfg(feature = "io")]

use tp_mesh::io::{
    read_gltf, read_mesh, read_mesh_bytes, read_obj, read_ply, read_stl, Format, Location,
    ReadError, ReadErrorKind,
};

/// One malformed input: its reader's result must match `kind` and its
/// message must contain `says`.
struct Case {
    name: &'static str,
    result: Result<tp_mesh::Mesh, ReadError>,
    kind: fn(&ReadErrorKind) -> bool,
    says: &'static str,
}

macro_rules! case {
    ($name:expr, $result:expr, $pattern:pat if $guard:expr, $says:expr) => {
        Case {
            name: $name,
            result: $result,
            kind: |k| matches!(k, $pattern if $guard),
            says: $says,
        }
    };
    ($name:expr, $result:expr, $pattern:pat, $says:expr) => {
        Case {
            name: $name,
            result: $result,
            kind: |k| matches!(k, $pattern),
            says: $says,
        }
    };
}

fn check(cases: Vec<Case>) {
    for case in cases {
        let err = match case.result {
            Ok(m) => panic!(
                "{}: read {} triangles, expected an error",
                case.name,
                m.triangle_count()
            ),
            Err(e) => e,
        };
        let message = err.to_string();
        assert!(
            (case.kind)(err.kind()),
            "{}: wrong kind: {message} ({err:?})",
            case.name
        );
        assert!(
            message.contains(case.says),
            "{}: \"{message}\" does not say \"{}\"",
            case.name,
            case.says
        );
        let kind = err.kind().to_string();
        assert!(
            !kind.starts_with(char::is_uppercase),
            "{}: {kind}",
            case.name
        );
        assert!(!message.ends_with('.'), "{}: {message}", case.name);
    }
}

fn stl_binary(triangles: &[[[f32; 3]; 3]], declared: u32) -> Vec<u8> {
    let mut b = vec![b' '; 80];
    b.extend_from_slice(&declared.to_le_bytes());
    for t in triangles {
        b.extend_from_slice(&[0u8; 12]);
        for p in t {
            for x in p {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

fn stl_ascii(vertices: &str) -> Vec<u8> {
    format!("solid t\nfacet normal 0 0 1\nouter loop\n{vertices}endloop\nendfacet\nendsolid t\n")
        .into_bytes()
}

#[test]
fn stl_errors() {
    let mut nan = TRI;
    nan[1][2] = f32::NAN;
    check(vec![
        case!(
            "truncated binary",
            read_stl(&stl_binary(&[TRI], 2)[..]),
            ReadErrorKind::Truncated { location: Location::Byte(134), .. },
            "byte 134: truncated: binary stl declares 2 triangles (184 bytes) but the file has 134 bytes"
        ),
        case!(
            "short header",
            read_stl(&[0u8; 40]),
            ReadErrorKind::Truncated { .. },
            "header needs 84 bytes"
        ),
        case!(
            "trailing bytes",
            read_stl(&[&stl_binary(&[TRI], 1)[..], b"xx"].concat()),
            ReadErrorKind::Syntax { location: Location::Byte(134), .. },
            "byte 134"
        ),
        case!(
            "bad float",
            read_stl(&stl_ascii("vertex 0 0 0\nvertex 1 0x 0\nvertex 0 1 0\n")),
            ReadErrorKind::Syntax { location: Location::Line(5), .. },
            "stl: line 5: bad coordinate \"0x\""
        ),
        case!(
            "two coordinates",
            read_stl(&stl_ascii("vertex 0 0 0\nvertex 1 0\nvertex 0 1 0\n")),
            ReadErrorKind::Syntax { location: Location::Line(5), .. },
            "line 5: expected 3 coordinates"
        ),
        case!(
            "facet with 2 vertices",
            read_stl(&stl_ascii("vertex 0 0 0\nvertex 1 0 0\n")),
            ReadErrorKind::Syntax { location: Location::Line(6), .. },
            "line 6: facet has 2 vertices, expected 3"
        ),
        case!(
            "facet with 4 vertices",
            read_stl(&stl_ascii("vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nvertex 1 1 0\n")),
            ReadErrorKind::Syntax { location: Location::Line(7), .. },
            "line 7: facet has more than 3 vertices"
        ),
        case!(
            "ascii nan",
            read_stl(&stl_ascii("vertex 0 0 0\nvertex NaN 0 0\nvertex 0 1 0\n")),
            ReadErrorKind::NonFinite { vertex: 1, location: Location::Line(5) },
            "line 5: vertex 1 has a non-finite coordinate"
        ),
        case!(
            "ascii inf",
            read_stl(&stl_ascii("vertex 0 0 0\nvertex 1 0 0\nvertex 0 1e999 0\n")),
            ReadErrorKind::NonFinite { vertex: 2, location: Location::Line(6) },
            "line 6"
        ),
        case!(
            "binary nan",
            read_stl(&stl_binary(&[TRI, nan], 2)),
            ReadErrorKind::NonFinite { vertex: 3, location: Location::Byte(158) },
            "byte 158"
        ),
        case!(
            "unexpected keyword",
            read_stl(b"solid t\nfacet normal 0 0 1\nloop\n"),
            ReadErrorKind::Syntax { location: Location::Line(3), .. },
            "line 3: expected \"outer loop\", found \"loop\""
        ),
        case!(
            "ends inside a facet",
            read_stl(b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
            ReadErrorKind::Truncated { location: Location::Line(4), .. },
            "file ends inside a facet"
        ),
    ]);
}

#[test]
fn obj_errors() {
    const V3: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let obj = |s: String| read_obj(s.as_bytes());
    check(vec![
        case!(
            "nan vertex",
            obj(format!("{V3}v 1 nan 0\nf 1 2 4\n")),
            ReadErrorKind::NonFinite {
                vertex: 3,
                location: Location::Line(4)
            },
            "obj: line 4: vertex 3 has a non-finite coordinate"
        ),
        case!(
            "unused inf vertex",
            obj(format!("v inf 0 0\n{V3}f 2 3 4\n")),
            ReadErrorKind::NonFinite {
                vertex: 0,
                location: Location::Line(1)
            },
            "line 1"
        ),
        case!(
            "w makes it infinite",
            obj(format!("{V3}v 1e300 0 0 1e-300\nf 1 2 3\n")),
            ReadErrorKind::NonFinite {
                vertex: 3,
                location: Location::Line(4)
            },
            "line 4"
        ),
        case!(
            "index out of range",
            obj(format!("{V3}f 1 2 3\nf 1 2 4\n")),
            ReadErrorKind::IndexOutOfRange {
                face: 1,
                index: 4,
                vertex_count: 3,
                location: Location::Line(5)
            },
            "line 5: face 1 refers to vertex 4, but there are 3 vertices"
        ),
        case!(
            "index 0",
            obj(format!("{V3}f 0 1 2\n")),
            ReadErrorKind::IndexOutOfRange {
                face: 0,
                index: 0,
                location: Location::Line(4),
                ..
            },
            "line 4: face 0 refers to vertex 0"
        ),
        case!(
            "relative index too far back",
            obj(format!("{V3}f -1 -2 -4\n")),
            ReadErrorKind::IndexOutOfRange {
                index: -4,
                location: Location::Line(4),
                ..
            },
            "line 4"
        ),
        case!(
            "texture index out of range",
            obj(format!("{V3}vt 0 0\nf 1/1 2/2 3/1\n")),
            ReadErrorKind::Syntax {
                location: Location::Line(5),
                ..
            },
            "line 5: texture coordinate index 2 is out of range (1 declared)"
        ),
        case!(
            "huge relative normal index",
            obj(format!(
                "{V3}vn 0 0 1\nf 1//-9223372036854775808 2//1 3//1\n"
            )),
            ReadErrorKind::Syntax {
                location: Location::Line(5),
                ..
            },
            "normal index"
        ),
        case!(
            "bad coordinate",
            obj(format!("v 0 0 0\nv 1 x 0\n{V3}f 1 2 3\n")),
            ReadErrorKind::Syntax {
                location: Location::Line(2),
                ..
            },
            "obj: line 2: bad coordinate \"x\""
        ),
        case!(
            "two coordinates",
            obj("v 0 0\n".into()),
            ReadErrorKind::Syntax {
                location: Location::Line(1),
                ..
            },
            "line 1: expected 3 coordinates"
        ),
        case!(
            "bad index",
            obj(format!("{V3}f 1 2 three\n")),
            ReadErrorKind::Syntax {
                location: Location::Line(4),
                ..
            },
            "line 4: bad index \"three\""
        ),
        case!(
            "face with 2 vertices",
            obj(format!("{V3}f 1 2\n")),
            ReadErrorKind::Syntax {
                location: Location::Line(4),
                ..
            },
            "line 4: face has 2 vertices, need at least 3"
        ),
        case!(
            "too many slashes",
            obj(format!("{V3}f 1/1/1/1 2 3\n")),
            ReadErrorKind::Syntax {
                location: Location::Line(4),
                ..
            },
            "line 4"
        ),
        case!(
            "usemtl without name",
            obj(format!("{V3}usemtl\nf 1 2 3\n")),
            ReadErrorKind::Syntax {
                location: Location::Line(4),
                ..
            },
            "line 4"
        ),
    ]);
}

const PLY_HEAD: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                        property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

fn ply_binary(vertices: &[[f32; 3]], face: &[i32]) -> Vec<u8> {
    let mut b = PLY_HEAD
        .replace("ascii", "binary_little_endian")
        .into_bytes();
    for v in vertices {
        for x in v {
            b.extend_from_slice(&x.to_le_bytes());
        }
    }
    b.push(face.len() as u8);
    for i in face {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

#[test]
fn ply_errors() {
    let ply = |body: &str| read_ply(format!("{PLY_HEAD}{body}").as_bytes());
    let good = ply_binary(&TRI, &[0, 1, 2]);
    check(vec![
        case!(
            "not ply",
            read_ply(b"plyx\nformat ascii 1.0\nend_header\n"),
            ReadErrorKind::Syntax {
                location: Location::Line(1),
                ..
            },
            "line 1"
        ),
        case!(
            "header garbage",
            read_ply(
                PLY_HEAD
                    .replace("property float y", "propertee float y")
                    .as_bytes()
            ),
            ReadErrorKind::Syntax {
                location: Location::Line(5),
                ..
            },
            "ply: line 5: unknown header keyword \"propertee\""
        ),
        case!(
            "unknown type",
            read_ply(PLY_HEAD.replace("float z", "flaot z").as_bytes()),
            ReadErrorKind::Syntax {
                location: Location::Line(6),
                ..
            },
            "line 6: unknown property type \"flaot\""
        ),
        case!(
            "bad count",
            read_ply(PLY_HEAD.replace("vertex 3", "vertex three").as_bytes()),
            ReadErrorKind::Syntax {
                location: Location::Line(3),
                ..
            },
            "line 3: bad element count"
        ),
        case!(
            "no format",
            read_ply(PLY_HEAD.replace("format ascii 1.0\n", "").as_bytes()),
            ReadErrorKind::Syntax { .. },
            "no format"
        ),
        case!(
            "missing end_header",
            read_ply(PLY_HEAD.replace("end_header\n", "").as_bytes()),
            ReadErrorKind::Truncated {
                location: Location::Line(8),
                ..
            },
            "ply: line 8: truncated: file ends inside the header (no end_header)"
        ),
        case!(
            "missing x",
            read_ply(
                PLY_HEAD
                    .replace("property float x\n", "property float w\n")
                    .as_bytes()
            ),
            ReadErrorKind::Syntax {
                location: Location::Line(3),
                ..
            },
            "vertex element has no \"x\" property"
        ),
        case!(
            "truncated binary body",
            read_ply(&good[..good.len() - 3]),
            ReadErrorKind::Truncated { location: Location::Element(e), .. } if e == "face 0",
            "face 0: truncated"
        ),
        case!(
            "truncated binary vertices",
            read_ply(&good[..PLY_HEAD.len() + 15 + 20]),
            ReadErrorKind::Truncated { location: Location::Element(e), .. } if e == "vertex 1",
            "vertex 1: truncated: file ends inside vertex 1 of 3"
        ),
        case!(
            "truncated ascii body",
            ply("0 0 0\n1 0 0\n"),
            ReadErrorKind::Truncated {
                location: Location::Line(12),
                ..
            },
            "line 12: truncated: file ends inside vertex 2 of 3"
        ),
        case!(
            "bad ascii value",
            ply("0 0 0\n1 0 0\n0 one 0\n3 0 1 2\n"),
            ReadErrorKind::Syntax {
                location: Location::Line(12),
                ..
            },
            "line 12: bad float value \"one\" in vertex 2"
        ),
        case!(
            "ascii nan",
            ply("0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"),
            ReadErrorKind::NonFinite {
                vertex: 1,
                location: Location::Line(11)
            },
            "line 11: vertex 1"
        ),
        case!(
            "binary inf",
            read_ply(&ply_binary(&[TRI[0], TRI[1], [0.0, f32::INFINITY, 0.0]], &[0, 1, 2])),
            ReadErrorKind::NonFinite { vertex: 2, location: Location::Element(e) } if e == "vertex 2",
            "vertex 2: vertex 2 has a non-finite coordinate"
        ),
        case!(
            "face index out of range",
            ply("0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
            ReadErrorKind::IndexOutOfRange {
                face: 0,
                index: 3,
                vertex_count: 3,
                location: Location::Line(13)
            },
            "line 13: face 0 refers to vertex 3, but there are 3 vertices"
        ),
        case!(
            "negative face index",
            read_ply(&ply_binary(&TRI, &[0, -1, 2])),
            ReadErrorKind::IndexOutOfRange {
                index: -1,
                location: Location::Element(_),
                ..
            },
            "face 0"
        ),
        case!(
            "face with 2 vertices",
            ply("0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
            ReadErrorKind::Syntax {
                location: Location::Line(13),
                ..
            },
            "line 13: face 0 has 2 vertices, need at least 3"
        ),
    ]);
}

/// A glTF with one triangle in a data-URI buffer; `edit` changes the JSON.
fn gltf_json(edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let mut bin = Vec::new();
    for p in TRI {
        for x in p {
            bin.extend_from_slice(&x.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let mut json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": 42, "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 6}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ]
    });
    edit(&mut json);
    serde_json::to_vec_pretty(&json).unwrap()
}

/// Standard padded base64, written independently of the reader's.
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

fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
    let mut json = json.to_vec();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut out = b"glTF".to_vec();
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if let Some(bin) = bin {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(bin);
    }
    let len = out.len() as u32;
    out[8..12].copy_from_slice(&len.to_le_bytes());
    out
}

#[test]
fn gltf_errors() {
    let gltf = |edit: fn(&mut serde_json::Value)| read_gltf(&gltf_json(edit), None);
    assert_eq!(gltf(|_| {}).unwrap().triangle_count(), 1);
    let good_glb = glb(&gltf_json(|_| {}), None);
    assert_eq!(read_gltf(&good_glb, None).unwrap().triangle_count(), 1);
    check(vec![
        case!(
            "invalid json",
            read_gltf(b"{\n  \"asset\": {\"version\": \"2.0\"},\n  oops\n}", None),
            ReadErrorKind::Syntax {
                location: Location::Line(3),
                ..
            },
            "gltf: line 3: invalid json"
        ),
        case!(
            "not json at all",
            read_mesh_bytes(b"solid", Format::Gltf),
            ReadErrorKind::Syntax {
                location: Location::Line(1),
                ..
            },
            "gltf: line 1"
        ),
        case!(
            "invalid reference",
            gltf(|j| j["meshes"][0]["primitives"][0]["indices"] = 7.into()),
            ReadErrorKind::Syntax {
                location: Location::Element(_),
                ..
            },
            "indices: invalid gltf: index out of range"
        ),
        case!(
            "glb truncated",
            read_gltf(&good_glb[..good_glb.len() - 10], None),
            ReadErrorKind::Truncated { .. },
            "glb: "
        ),
        case!(
            "glb chunk longer than file",
            read_gltf(
                &{
                    let mut g = good_glb.clone();
                    g[12] = 0xff;
                    g
                },
                None
            ),
            ReadErrorKind::Truncated {
                location: Location::Byte(20),
                ..
            },
            "byte 20: truncated: glb chunk 0 declares"
        ),
        case!(
            "glb header only",
            read_gltf(b"glTF\x02\0\0\0", None),
            ReadErrorKind::Truncated { .. },
            "glb header needs 12 bytes"
        ),
        case!(
            "glb version 1",
            read_gltf(b"glTF\x01\0\0\0\x0c\0\0\0", None),
            ReadErrorKind::Unsupported { .. },
            "glb version 1"
        ),
        case!(
            "glb bin chunk missing",
            read_gltf(&glb(&gltf_json(|j| j["buffers"][0] = serde_json::json!({"byteLength": 42})), None), None),
            ReadErrorKind::Syntax { location: Location::Element(e), .. } if e == "buffer 0",
            "no glb binary chunk"
        ),
        case!(
            "glb bin chunk shorter than buffer",
            read_gltf(&glb(&gltf_json(|j| j["buffers"][0] = serde_json::json!({"byteLength": 42})), Some(&[0; 40])), None),
            ReadErrorKind::Truncated { location: Location::Element(e), .. } if e == "buffer 0",
            "buffer 0 has 40 bytes, its byteLength is 42"
        ),
        case!(
            "buffer shorter than accessor",
            gltf(|j| j["accessors"][0]["count"] = 4.into()),
            ReadErrorKind::Truncated { location: Location::Element(e), .. } if e == "mesh 0 primitive 0 accessor 0",
            "mesh 0 primitive 0 accessor 0: truncated: 4 elements"
        ),
        case!(
            "view beyond buffer",
            gltf(|j| j["bufferViews"][1]["byteOffset"] = 40.into()),
            ReadErrorKind::Truncated { location: Location::Element(e), .. } if e == "buffer view 1",
            "buffer view 1"
        ),
        case!(
            "data uri shorter than byte length",
            gltf(|j| j["buffers"][0]["byteLength"] = 400.into()),
            ReadErrorKind::Truncated { .. },
            "buffer 0 has 42 bytes"
        ),
        case!(
            "bad base64",
            gltf(|j| j["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAA*".into()),
            ReadErrorKind::Syntax { .. },
            "invalid base64"
        ),
        case!(
            "external uri from bytes",
            gltf(|j| j["buffers"][0]["uri"] = "triangle.bin".into()),
            ReadErrorKind::Unsupported { .. },
            "external buffer \"triangle.bin\""
        ),
        case!(
            "remote uri",
            read_gltf(
                &gltf_json(|j| j["buffers"][0]["uri"] = "https://example.invalid/a.bin".into()),
                Some(std::path::Path::new("."))
            ),
            ReadErrorKind::Unsupported { .. },
            "only relative file names"
        ),
        case!(
            "sparse accessor",
            gltf(|j| j["accessors"][0]["sparse"] = serde_json::json!({
                "count": 1,
                "indices": {"bufferView": 1, "componentType": 5123},
                "values": {"bufferView": 0}
            })),
            ReadErrorKind::Unsupported { .. },
            "sparse accessors"
        ),
        case!(
            "integer positions",
            gltf(|j| j["accessors"][0]["componentType"] = 5123.into()),
            ReadErrorKind::Unsupported { .. },
            "unsigned short positions"
        ),
        case!(
            "float indices",
            gltf(|j| j["accessors"][1]["componentType"] = 5126.into()),
            ReadErrorKind::Syntax { .. },
            "invalid index type"
        ),
        case!(
            "required extension",
            gltf(|j| j["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"])),
            ReadErrorKind::Unsupported { .. },
            "required extension"
        ),
        case!(
            "node cycle",
            gltf(|j| j["nodes"] = serde_json::json!([{"mesh": 0, "children": [1]}, {"children": [0]}])),
            ReadErrorKind::Syntax { location: Location::Element(e), .. } if e == "node 0",
            "node 0 is reached twice"
        ),
        case!(
            "zero quaternion",
            gltf(|j| j["nodes"][0]["rotation"] = serde_json::json!([0, 0, 0, 0])),
            ReadErrorKind::Syntax { location: Location::Element(e), .. } if e == "node 0",
            "node 0 has an invalid transform"
        ),
        case!(
            "index count not a multiple of 3",
            gltf(|j| j["accessors"][1]["count"] = 2.into()),
            ReadErrorKind::Syntax { .. },
            "2 triangle indices are not a multiple of 3"
        ),
    ]);
}

#[test]
fn index_beyond_positions_names_the_primitive() {
    let bytes = gltf_json(|j| {
        // Read the indices from the bytes of position 1, (1.0, 0.0, 0.0):
        // the u16 0x3f80 is far out of range.
        j["bufferViews"][1] = serde_json::json!({"buffer": 0, "byteOffset": 12, "byteLength": 6});
    });
    let err = read_gltf(&bytes, None).unwrap_err();
    assert!(
        matches!(err.kind(), ReadErrorKind::IndexOutOfRange { vertex_count: 3, location: Location::Element(e), .. } if e == "mesh 0 primitive 0"),
        "{err}"
    );
}

#[test]
fn path_errors() {
    let dir = std::env::temp_dir().join(format!("tp-io-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let unknown = dir.join("part.xyz");
    std::fs::write(&unknown, b"v 0 0 0\n").unwrap();
    let missing = dir.join("missing.obj");
    let no_ext = dir.join("README");
    let bad = dir.join("part.obj");
    std::fs::write(&bad, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0\n").unwrap();
    check(vec![
        case!(
            "unknown extension",
            read_mesh(&unknown),
            ReadErrorKind::UnknownFormat { extension: Some(e) } if e == "xyz",
            "part.xyz: unknown mesh format \"xyz\""
        ),
        case!(
            "no extension",
            read_mesh(&no_ext),
            ReadErrorKind::UnknownFormat { extension: None },
            "no file extension"
        ),
        case!(
            "missing file",
            read_mesh(&missing),
            ReadErrorKind::Io(_),
            "missing.obj: cannot read file"
        ),
        case!(
            "error names path, format and line",
            read_mesh(&bad),
            ReadErrorKind::Syntax {
                location: Location::Line(4),
                ..
            },
            "part.obj: obj: line 4: expected 3 coordinates after \"v\""
        ),
    ]);
    let err = read_mesh(&missing).unwrap_err();
    assert_eq!(err.path(), Some(missing.as_path()));
    assert_eq!(err.format(), Some(Format::Obj));
    let source = std::error::Error::source(&err).expect("io errors keep their source");
    assert!(source.downcast_ref::<std::io::Error>().is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A directory, or a device that never ends (a link to `/dev/zero` named
/// like a mesh), is refused at once with the reason, not read.
#[test]
fn paths_that_are_no_regular_files_are_refused() {
    let dir = std::env::temp_dir().join(format!("tp-io-nonregular-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("folder.obj")).unwrap();
    let mut cases = vec![
        (dir.join("folder.obj"), "is a directory"),
        (dir.clone(), "is a directory"),
    ];
    #[cfg(unix)]
    {
        let link = dir.join("zero.stl");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        cases.push((link, "not a regular file"));
    }
    for (path, want) in cases {
        let t0 = std::time::Instant::now();
        let err = read_mesh(&path).unwrap_err();
        assert!(
            matches!(err.kind(), ReadErrorKind::Io(_)),
            "{path:?}: {err}"
        );
        let text = format!("{err}: {}", std::error::Error::source(&err).unwrap());
        assert!(text.contains(want), "{path:?}: {text}");
        assert!(t0.elapsed().as_secs_f64() < 2.0, "{path:?} was read");
        let forced = tp_mesh::io::read_mesh_as(&path, Format::Obj).unwrap_err();
        assert!(
            matches!(forced.kind(), ReadErrorKind::Io(_)),
            "{path:?}: {forced}"
        );
    }
}

/// A well-formed file without triangles is the empty mesh, in every
/// format (a certified empty Boolean result is written so, and read back).
#[test]
fn files_without_triangles_are_the_empty_mesh() {
    const V3: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let obj = |s: String| read_obj(s.as_bytes());
    let gltf = |edit: fn(&mut serde_json::Value)| read_gltf(&gltf_json(edit), None);
    let cases: Vec<(&str, Result<tp_mesh::Mesh, ReadError>)> = vec![
        ("empty binary", read_stl(&stl_binary(&[], 0))),
        ("empty ascii", read_stl(b"solid t\nendsolid t\n")),
        ("no faces", obj(V3.into())),
        ("only lines", obj(format!("{V3}l 1 2 3\n"))),
        ("empty file", obj(String::new())),
        ("no faces", read_ply(format!("{}0 0 0\n1 0 0\n0 1 0\n", PLY_HEAD.replace("face 1", "face 0")).as_bytes())),
        ("no face element", read_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\nproperty double z\nend_header\n0 0 0\n")),
        ("no meshes", read_gltf(br#"{"asset": {"version": "2.0"}}"#, None)),
        ("only points", gltf(|j| j["meshes"][0]["primitives"][0]["mode"] = 0.into())),
        ("empty glb", read_gltf(&glb(br#"{"asset": {"version": "2.0"}}"#, None), None)),
    ];
    for (name, result) in cases {
        let mesh = result.unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(mesh.is_empty(), "{name}");
    }
}
