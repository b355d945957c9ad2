//! glTF 2.0: `.gltf` (JSON) and `.glb` (binary container).
//!
//! The JSON is parsed and validated by the `gltf` crate; the GLB container,
//! the buffers and the accessors are read here, with every offset checked,
//! because the crate's own readers assume valid data (and may panic or
//! overflow on hostile input).

use std::borrow::Cow;
use std::io::Write;
use std::path::Path;

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::buffer::Source;
use ::gltf::mesh::{Mode, Semantic};
use ::gltf::scene::Transform;
use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::{
    base64, build, finish, syntax, truncated, unsupported, write_io, Format, Location, ReadError,
    ReadErrorKind, WriteError,
};
use crate::{Mesh, MeshError};

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Reads a glTF 2.0 mesh from `.gltf` JSON or `.glb` bytes (told apart by
/// the GLB magic).
///
/// Reads every triangle primitive reachable from the default scene (else
/// scene 0, else every root node), with node transforms composed in `f64`;
/// a mirroring node reverses its triangles so they stay outward.
/// `TRIANGLE_STRIP` and `TRIANGLE_FAN` primitives become triangle lists,
/// dropping the degenerate joining triangles; points and lines are skipped.
/// Each primitive keeps its own vertices. External buffer files are read
/// relative to `base_dir`; without one they are
/// [`ReadErrorKind::Unsupported`].
///
/// # Errors
/// [`ReadErrorKind::Syntax`] for invalid JSON or glTF,
/// [`ReadErrorKind::Truncated`] for short GLB chunks or buffers,
/// [`ReadErrorKind::Unsupported`] for sparse accessors, non-float positions,
/// required extensions and external buffers without `base_dir`,
/// and [`ReadErrorKind::Io`] for an unreadable buffer file; without
/// triangles, the empty mesh.
pub fn read_gltf(bytes: &[u8], base_dir: Option<&Path>) -> Result<Mesh, ReadError> {
    let (f, json, blob) = if bytes.starts_with(GLB_MAGIC) {
        let (json, blob) = split_glb(bytes)?;
        (Format::Glb, json, blob)
    } else {
        (Format::Gltf, bytes, None)
    };
    // Writers pad the JSON chunk with spaces; some wrongly use NULs.
    let json = json
        .iter()
        .rposition(|&b| b != 0 && !b.is_ascii_whitespace())
        .map_or(&json[..0], |last| &json[..=last]);
    let root: ::gltf::json::Root = ::gltf::json::deserialize::from_slice(json).map_err(|e| {
        let message = e.to_string();
        let message = match message.rfind(" at line ") {
            Some(p) => message[..p].to_owned(),
            None => message,
        };
        syntax(
            f,
            Location::Line(e.line()),
            format!("invalid json: {message}"),
        )
    })?;
    let document = validate(f, root)?;
    let mut reader = Reader {
        f,
        blob,
        base_dir,
        buffers: vec![None; document.buffers().len()],
    };
    reader.read(&document)
}

/// Validates the JSON as `gltf::Document::from_json` does, except that
/// missing accessor bounds (`min`, `max`), which many exporters omit and we
/// do not use, are forgiven.
fn validate(f: Format, root: ::gltf::json::Root) -> Result<::gltf::Document, ReadError> {
    use ::gltf::json::validation::{Checked, Error as V, Validate};
    // gltf-json's own validation indexes the accessors with every POSITION
    // attribute unchecked (and panics when it is out of range): check first.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions));
            if position.is_some_and(|a| a.value() >= root.accessors.len()) {
                return Err(syntax(
                    f,
                    Location::Element(format!(
                        "meshes[{m}].primitives[{p}].attributes[\"POSITION\"]"
                    )),
                    "invalid gltf: index out of range",
                ));
            }
        }
    }
    let mut first = None;
    root.validate(&root, ::gltf::json::Path::new, &mut |path, error| {
        if first.is_some() {
            return;
        }
        let path = path().to_string();
        let bounds = path.ends_with(".min") || path.ends_with(".max");
        if !(bounds && matches!(error, V::Missing)) {
            first = Some((path, error));
        }
    });
    let Some((path, error)) = first else {
        return Ok(::gltf::Document::from_json_without_validation(root));
    };
    let what = match error {
        V::IndexOutOfBounds => "index out of range",
        V::Invalid => "invalid value",
        V::Missing => "missing",
        V::Oversize => "size exceeds system limits",
        V::Unsupported => return Err(unsupported(f, format!("required extension {path}"))),
    };
    Err(syntax(
        f,
        Location::Element(path),
        format!("invalid gltf: {what}"),
    ))
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

/// Splits a GLB container into its JSON chunk and optional BIN chunk.
fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), ReadError> {
    const F: Format = Format::Glb;
    let len = bytes.len();
    if len < 12 {
        return Err(truncated(
            F,
            Location::Byte(len as u64),
            format!("a glb header needs 12 bytes, the file has {len}"),
        ));
    }
    let version = u32_at(bytes, 4);
    if version != 2 {
        return Err(unsupported(F, format!("glb version {version}")));
    }
    let length = u32_at(bytes, 8) as usize;
    if length < 12 {
        return Err(syntax(
            F,
            Location::Byte(8),
            format!("glb length {length} is shorter than its header"),
        ));
    }
    if length > len {
        return Err(truncated(
            F,
            Location::Byte(len as u64),
            format!("glb header declares {length} bytes, the file has {len}"),
        ));
    }
    let data = &bytes[..length];
    let mut pos = 12;
    let (mut json, mut bin) = (None, None);
    let mut chunk = 0;
    while pos < length {
        if length - pos < 8 {
            return Err(truncated(
                F,
                Location::Byte(pos as u64),
                format!(
                    "glb chunk {chunk} header needs 8 bytes, {} remain",
                    length - pos
                ),
            ));
        }
        let chunk_len = u32_at(data, pos) as usize;
        let kind = u32_at(data, pos + 4);
        let start = pos + 8;
        if chunk_len > length - start {
            return Err(truncated(
                F,
                Location::Byte(start as u64),
                format!(
                    "glb chunk {chunk} declares {chunk_len} bytes, {} remain",
                    length - start
                ),
            ));
        }
        let content = &data[start..start + chunk_len];
        match (chunk, kind) {
            (0, CHUNK_JSON) => json = Some(content),
            (0, _) => {
                return Err(syntax(
                    F,
                    Location::Byte(pos as u64 + 4),
                    "the first glb chunk is not json",
                ))
            }
            (1, CHUNK_BIN) => bin = Some(content),
            // Unknown chunks must be ignored.
            _ => {}
        }
        pos = start + chunk_len;
        chunk += 1;
    }
    let json = json.ok_or_else(|| truncated(F, Location::Byte(12), "glb has no json chunk"))?;
    Ok((json, bin))
}

struct Reader<'a> {
    f: Format,
    blob: Option<&'a [u8]>,
    base_dir: Option<&'a Path>,
    buffers: Vec<Option<Cow<'a, [u8]>>>,
}

/// Lowercase name of a component type.
fn type_name(t: DataType) -> &'static str {
    match t {
        DataType::I8 => "byte",
        DataType::U8 => "unsigned byte",
        DataType::I16 => "short",
        DataType::U16 => "unsigned short",
        DataType::U32 => "unsigned int",
        DataType::F32 => "float",
    }
}

fn percent_decode(s: &str) -> Option<Vec<u8>> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Some(out)
}

impl<'a> Reader<'a> {
    /// The bytes of a buffer, loaded on first use.
    fn buffer(&mut self, buffer: &::gltf::Buffer<'_>) -> Result<&[u8], ReadError> {
        let i = buffer.index();
        if self.buffers[i].is_none() {
            let data = self.load(buffer)?;
            let need = buffer.length();
            if data.len() < need {
                return Err(truncated(
                    self.f,
                    Location::Element(format!("buffer {i}")),
                    format!(
                        "buffer {i} has {} bytes, its byteLength is {need}",
                        data.len()
                    ),
                ));
            }
            let data = match data {
                Cow::Borrowed(d) => Cow::Borrowed(&d[..need]),
                Cow::Owned(mut d) => {
                    d.truncate(need);
                    Cow::Owned(d)
                }
            };
            self.buffers[i] = Some(data);
        }
        Ok(self.buffers[i].as_deref().unwrap_or_default())
    }

    fn load(&self, buffer: &::gltf::Buffer<'_>) -> Result<Cow<'a, [u8]>, ReadError> {
        let i = buffer.index();
        let at = || Location::Element(format!("buffer {i}"));
        let uri = match buffer.source() {
            Source::Bin => {
                return self.blob.map(Cow::Borrowed).ok_or_else(|| {
                    syntax(
                        self.f,
                        at(),
                        format!("buffer {i} has no uri and there is no glb binary chunk"),
                    )
                })
            }
            Source::Uri(uri) => uri,
        };
        if let Some(rest) = uri.strip_prefix("data:") {
            let Some((header, payload)) = rest.split_once(',') else {
                return Err(syntax(self.f, at(), "data uri without a comma"));
            };
            let decoded = if header.ends_with(";base64") {
                base64::decode(payload.as_bytes()).map_err(|p| {
                    syntax(
                        self.f,
                        at(),
                        format!("invalid base64 at offset {p} of the data uri"),
                    )
                })?
            } else {
                percent_decode(payload)
                    .ok_or_else(|| syntax(self.f, at(), "invalid percent-encoding in data uri"))?
            };
            return Ok(Cow::Owned(decoded));
        }
        let scheme = uri.find(':').is_some_and(|c| !uri[..c].contains('/'));
        if scheme || uri.starts_with('/') {
            return Err(unsupported(
                self.f,
                format!(
                    "buffer {i} uri \"{uri}\" (only relative file names and data uris are read)"
                ),
            ));
        }
        let Some(dir) = self.base_dir else {
            return Err(unsupported(
                self.f,
                format!(
                    "external buffer \"{uri}\" (reading from bytes, there is no directory to find it in)"
                ),
            ));
        };
        let name = percent_decode(uri)
            .and_then(|b| String::from_utf8(b).ok())
            .ok_or_else(|| {
                syntax(
                    self.f,
                    at(),
                    format!("invalid percent-encoding in \"{uri}\""),
                )
            })?;
        let path = dir.join(name);
        std::fs::read(&path).map(Cow::Owned).map_err(|e| {
            let e =
                std::io::Error::new(e.kind(), format!("buffer {i} file {}: {e}", path.display()));
            ReadError::new(Some(self.f), ReadErrorKind::Io(e))
        })
    }

    /// The bytes of every element of an accessor, after checking that it is
    /// of a type `check` accepts.
    fn elements(
        &mut self,
        accessor: &::gltf::Accessor<'_>,
        at: &str,
        check: impl Fn(DataType, Dimensions) -> Result<usize, String>,
    ) -> Result<Vec<&[u8]>, ReadError> {
        let f = self.f;
        let loc = || Location::Element(at.to_owned());
        let size = check(accessor.data_type(), accessor.dimensions())
            .map_err(|m| unsupported(f, format!("{at}: {m}")))?;
        if accessor.sparse().is_some() {
            return Err(unsupported(f, format!("{at}: sparse accessors")));
        }
        let Some(view) = accessor.view() else {
            return Err(unsupported(
                f,
                format!("{at}: accessor without a buffer view"),
            ));
        };
        let count = accessor.count();
        if count == 0 {
            return Ok(Vec::new());
        }
        let stride = view.stride().unwrap_or(size);
        if stride < size {
            return Err(syntax(
                f,
                loc(),
                format!("byte stride {stride} is smaller than the element size {size}"),
            ));
        }
        let v = view.index();
        let (view_start, view_len) = (view.offset(), view.length());
        let start = accessor.offset();
        let need = stride
            .checked_mul(count - 1)
            .and_then(|n| n.checked_add(size))
            .and_then(|n| n.checked_add(start));
        let need = match need {
            Some(n) if n <= view_len => n,
            _ => {
                return Err(truncated(
                    f,
                    loc(),
                    format!(
                        "{count} elements from byte {start} with stride {stride} do not fit buffer view {v} of {view_len} bytes"
                    ),
                ))
            }
        };
        let b = view.buffer().index();
        let buffer = self.buffer(&view.buffer())?;
        let view_bytes = view_start
            .checked_add(view_len)
            .and_then(|end| buffer.get(view_start..end))
            .ok_or_else(|| {
                truncated(
                    f,
                    Location::Element(format!("buffer view {v}")),
                    format!(
                        "buffer view {v} needs {view_len} bytes from byte {view_start} of buffer {b}, which has {}",
                        buffer.len()
                    ),
                )
            })?;
        let data = &view_bytes[start..need];
        Ok((0..count)
            .map(|i| &data[i * stride..i * stride + size])
            .collect())
    }

    fn positions(
        &mut self,
        accessor: &::gltf::Accessor<'_>,
        at: &str,
    ) -> Result<Vec<DVec3>, ReadError> {
        let elements = self.elements(accessor, at, |t, d| match (t, d) {
            (DataType::F32, Dimensions::Vec3) => Ok(12),
            (t, Dimensions::Vec3) => Err(format!("{} positions", type_name(t))),
            _ => Err("POSITION is not a vec3".into()),
        })?;
        Ok(elements
            .iter()
            .map(|e| {
                let c =
                    |k: usize| f64::from(f32::from_le_bytes([e[k], e[k + 1], e[k + 2], e[k + 3]]));
                DVec3::new(c(0), c(4), c(8))
            })
            .collect())
    }

    fn indices(
        &mut self,
        accessor: &::gltf::Accessor<'_>,
        at: &str,
    ) -> Result<Vec<u32>, ReadError> {
        let size = match (accessor.data_type(), accessor.dimensions()) {
            (DataType::U8, Dimensions::Scalar) => 1,
            (DataType::U16, Dimensions::Scalar) => 2,
            (DataType::U32, Dimensions::Scalar) => 4,
            (t, d) => {
                // Invalid glTF, not a feature we lack.
                return Err(syntax(
                    self.f,
                    Location::Element(at.to_owned()),
                    format!("invalid index type: {} {d:?}", type_name(t)).to_lowercase(),
                ));
            }
        };
        let elements = self.elements(accessor, at, |_, _| Ok(size))?;
        Ok(elements
            .iter()
            .map(|e| match e.len() {
                1 => u32::from(e[0]),
                2 => u32::from(u16::from_le_bytes([e[0], e[1]])),
                _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
            })
            .collect())
    }

    /// The triangles of every primitive of a mesh, untransformed.
    fn mesh(&mut self, mesh: &::gltf::Mesh<'_>) -> Result<Mesh, ReadError> {
        let m = mesh.index();
        let mut out = Mesh::empty();
        for primitive in mesh.primitives() {
            let p = primitive.index();
            let here = format!("mesh {m} primitive {p}");
            let mode = primitive.mode();
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                continue;
            }
            let Some(pos) = primitive.get(&Semantic::Positions) else {
                return Err(unsupported(
                    self.f,
                    format!("{here} has no POSITION attribute"),
                ));
            };
            let pos_at = format!("{here} accessor {}", pos.index());
            let positions = self.positions(&pos, &pos_at)?;
            let indices = match primitive.indices() {
                Some(a) => self.indices(&a, &format!("{here} accessor {}", a.index()))?,
                None => {
                    let n = u32::try_from(positions.len())
                        .map_err(|_| unsupported(self.f, "more than 2^32 vertices"))?;
                    (0..n).collect()
                }
            };
            let n = indices.len();
            let mut triangles = Vec::with_capacity(n / 3 + 1);
            match mode {
                Mode::Triangles => {
                    if n % 3 != 0 {
                        return Err(syntax(
                            self.f,
                            Location::Element(here),
                            format!("{n} triangle indices are not a multiple of 3"),
                        ));
                    }
                    triangles.extend(indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]));
                }
                Mode::TriangleStrip => {
                    for i in 0..n.saturating_sub(2) {
                        let t = if i % 2 == 0 {
                            [indices[i], indices[i + 1], indices[i + 2]]
                        } else {
                            [indices[i], indices[i + 2], indices[i + 1]]
                        };
                        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                            triangles.push(t);
                        }
                    }
                }
                _ => {
                    for i in 1..n.saturating_sub(1) {
                        let t = [indices[i], indices[i + 1], indices[0]];
                        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                            triangles.push(t);
                        }
                    }
                }
            }
            let part = build(
                self.f,
                positions,
                triangles,
                |_| Location::Element(pos_at.clone()),
                |_| Location::Element(here.clone()),
            )?;
            out.append(&part)
                .map_err(|_| unsupported(self.f, "more than 2^32 vertices"))?;
        }
        Ok(out)
    }

    fn read(&mut self, document: &::gltf::Document) -> Result<Mesh, ReadError> {
        let f = self.f;
        let node_count = document.nodes().len();
        let roots: Vec<::gltf::Node<'_>> = match document
            .default_scene()
            .or_else(|| document.scenes().next())
        {
            Some(scene) => scene.nodes().collect(),
            None => {
                let mut is_child = vec![false; node_count];
                for node in document.nodes() {
                    for child in node.children() {
                        is_child[child.index()] = true;
                    }
                }
                document.nodes().filter(|n| !is_child[n.index()]).collect()
            }
        };
        let mut meshes: Vec<Option<Mesh>> = vec![None; document.meshes().len()];
        let mut seen = vec![false; node_count];
        let mut out = Mesh::empty();
        let mut stack: Vec<(::gltf::Node<'_>, DAffine3)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DAffine3::IDENTITY))
            .collect();
        while let Some((node, parent)) = stack.pop() {
            let i = node.index();
            let at = || Location::Element(format!("node {i}"));
            if std::mem::replace(&mut seen[i], true) {
                return Err(syntax(
                    f,
                    at(),
                    format!("node {i} is reached twice (the node hierarchy must be a tree)"),
                ));
            }
            let local = transform(node.transform())
                .ok_or_else(|| syntax(f, at(), format!("node {i} has an invalid transform")))?;
            let world = parent * local;
            if let Some(mesh) = node.mesh() {
                let m = mesh.index();
                if meshes[m].is_none() {
                    meshes[m] = Some(self.mesh(&mesh)?);
                }
                let local_mesh = meshes[m].as_ref().map_or_else(Mesh::empty, Clone::clone);
                if !local_mesh.is_empty() {
                    let placed = local_mesh.transformed(&world).map_err(|e| match e {
                        MeshError::NonFinite { vertex, .. } => ReadError::new(
                            Some(f),
                            ReadErrorKind::NonFinite {
                                vertex: vertex.0,
                                location: at(),
                            },
                        ),
                        other => unsupported(f, other.to_string()),
                    })?;
                    out.append(&placed)
                        .map_err(|_| unsupported(f, "more than 2^32 vertices"))?;
                }
            }
            let children: Vec<_> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world)));
        }
        let (positions, triangles) = out.into_parts();
        finish(
            f,
            positions,
            triangles,
            |_| Location::Unknown,
            |_| Location::Unknown,
        )
    }
}

/// A node's local transform in `f64`, if it is finite and affine.
fn transform(t: Transform) -> Option<DAffine3> {
    let a = match t {
        Transform::Matrix { matrix: m } => {
            let col =
                |c: usize| DVec3::new(f64::from(m[c][0]), f64::from(m[c][1]), f64::from(m[c][2]));
            DAffine3::from_mat3_translation(DMat3::from_cols(col(0), col(1), col(2)), col(3))
        }
        Transform::Decomposed {
            translation: t,
            rotation: r,
            scale: s,
        } => {
            let q = DQuat::from_xyzw(
                f64::from(r[0]),
                f64::from(r[1]),
                f64::from(r[2]),
                f64::from(r[3]),
            );
            let len = q.length();
            if !(len.is_finite() && len > 0.0) {
                return None;
            }
            DAffine3::from_scale_rotation_translation(
                DVec3::new(f64::from(s[0]), f64::from(s[1]), f64::from(s[2])),
                q / len,
                DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2])),
            )
        }
    };
    a.is_finite().then_some(a)
}

/// Writes one mesh, node and scene as GLB (`binary`) or as `.gltf` JSON with
/// the buffer in a base64 `data:` URI.
pub(super) fn write(w: &mut dyn Write, mesh: &Mesh, binary: bool) -> Result<(), WriteError> {
    use serde_json::json;
    let f = if binary { Format::Glb } else { Format::Gltf };
    let positions: Vec<[f32; 3]> = mesh
        .positions()
        .iter()
        .map(|p| p.as_vec3().to_array())
        .collect();
    if let Some(i) = positions
        .iter()
        .position(|p| !p.iter().all(|x| x.is_finite()))
    {
        return Err(WriteError::Unsupported {
            format: f,
            reason: format!(
                "gltf stores f32, which cannot hold the position {}",
                mesh.positions()[i]
            ),
        });
    }
    let nv = positions.len();
    let nt = mesh.triangle_count();
    let pos_bytes = 12 * nv as u64;
    let idx_bytes = 12 * nt as u64;
    let bin_len = pos_bytes + idx_bytes;
    // GLB lengths are u32; keep .gltf within the same bounds.
    if bin_len + 4096 > u64::from(u32::MAX) {
        return Err(WriteError::TooLarge {
            format: f,
            size: bin_len,
        });
    }
    // An empty mesh is a document without scenes (gltf-json wants every
    // scene to have nodes).
    let mut doc = json!({ "asset": { "version": "2.0", "generator": "tp" } });
    let mut bin = Vec::new();
    if nt > 0 {
        bin.reserve(bin_len as usize);
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in &positions {
            for k in 0..3 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
                bin.extend_from_slice(&p[k].to_le_bytes());
            }
        }
        for t in mesh.triangles() {
            for i in t {
                bin.extend_from_slice(&i.to_le_bytes());
            }
        }
        let mut buffer = json!({ "byteLength": bin_len });
        if !binary {
            buffer["uri"] = json!(format!(
                "data:application/octet-stream;base64,{}",
                base64::encode(&bin)
            ));
        }
        let extra = json!({
            "scene": 0,
            "scenes": [{ "nodes": [0] }],
            "nodes": [{ "mesh": 0 }],
            "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "mode": 4 }] }],
            "buffers": [buffer],
            "bufferViews": [
                { "buffer": 0, "byteOffset": 0, "byteLength": pos_bytes, "target": 34962 },
                { "buffer": 0, "byteOffset": pos_bytes, "byteLength": idx_bytes, "target": 34963 },
            ],
            "accessors": [
                { "bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3",
                  "min": min, "max": max },
                { "bufferView": 1, "componentType": 5125, "count": 3 * nt, "type": "SCALAR" },
            ],
        });
        if let (Some(doc), serde_json::Value::Object(extra)) = (doc.as_object_mut(), extra) {
            doc.extend(extra);
        }
    }
    let result = if binary {
        let mut json = serde_json::to_vec(&doc).unwrap_or_default();
        while json.len() % 4 != 0 {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
        let total = u32::try_from(total).map_err(|_| WriteError::TooLarge {
            format: f,
            size: total as u64,
        })?;
        (|| {
            w.write_all(GLB_MAGIC)?;
            w.write_all(&2u32.to_le_bytes())?;
            w.write_all(&total.to_le_bytes())?;
            w.write_all(&(json.len() as u32).to_le_bytes())?;
            w.write_all(&CHUNK_JSON.to_le_bytes())?;
            w.write_all(&json)?;
            if !bin.is_empty() {
                // 12 bytes per vertex and per triangle: already 4-aligned.
                w.write_all(&(bin.len() as u32).to_le_bytes())?;
                w.write_all(&CHUNK_BIN.to_le_bytes())?;
                w.write_all(&bin)?;
            }
            Ok(())
        })()
    } else {
        serde_json::to_writer_pretty(&mut *w, &doc)
            .map_err(std::io::Error::other)
            .and_then(|()| writeln!(w))
    };
    result.map_err(write_io)
}

#[cfg(test)]
mod tests;
