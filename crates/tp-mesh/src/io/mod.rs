//! Mesh readers and writers: Wavefront OBJ, STL (ASCII and binary), PLY
//! (ASCII and binary) and glTF 2.0 (`.gltf` and `.glb`).
//!
//! ```
//! use tp_mesh::io::{self, Encoding, Format};
//! use tp_mesh::{DVec3, Mesh};
//!
//! let tetra = Mesh::new(
//!     vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
//!     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
//! )?;
//! let mut bytes = Vec::new();
//! io::write_mesh_to(&mut bytes, &tetra, Format::Ply, Encoding::Binary)?;
//! let back = io::read_mesh_bytes(&bytes, Format::Ply)?;
//! assert_eq!(back, tetra);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # What is guaranteed
//! - Readers never panic on malformed input, and check every count and
//!   length a file declares against the bytes actually present before
//!   allocating for it. Every failure is a [`ReadError`] naming the file,
//!   the format and, where the format has them, the line (text formats, PLY
//!   headers), the byte (binary STL, GLB chunks) or the element
//!   (`"face 17"`, `"mesh 0 primitive 1 accessor 3"`).
//! - A mesh that is read has finite coordinates, in-range indices and at
//!   least one triangle; NaN or infinite coordinates, out-of-range indices
//!   and files without triangles are errors, not repaired.
//! - Writers round-trip: OBJ and PLY keep every `f64` bit for bit; STL and
//!   glTF store `f32`, so positions come back rounded to `f32`.
//!
//! # What each reader does
//! - **OBJ** (via `tobj`): polygons are fan-triangulated, points and lines
//!   ignored, relative (negative) indices resolved, all objects and groups
//!   concatenated. Vertices are numbered in order of first use within each
//!   object; vertices no face uses are dropped. Materials are not loaded.
//! - **STL**: binary iff the file is exactly `84 + 50 n` bytes for the count
//!   `n` in its header, otherwise ASCII if it starts with `solid`.
//!   Bitwise-identical corners (with `-0.0 == 0.0`) are welded into one
//!   vertex, numbered by first occurrence.
//! - **PLY**: ASCII, binary little and big endian; any numeric property
//!   types; `vertex` elements with `x`, `y`, `z` and `face` elements with a
//!   `vertex_indices` (or `vertex_index`) list; polygons fan-triangulated;
//!   every other element and property skipped.
//! - **glTF / GLB**: the default scene (else scene 0, else every root node),
//!   node transforms composed in `f64`, mirroring nodes flipping winding;
//!   triangle lists, strips and fans; points and lines skipped; buffers from
//!   the GLB binary chunk, `data:` URIs or files beside the `.gltf`. Each
//!   primitive keeps its own vertices (no welding). Sparse accessors,
//!   quantized positions and compression extensions are
//!   [`ReadErrorKind::Unsupported`].
//!
//! # Writers
//! OBJ writes `v x y z` and 1-based `f a b c`; STL and PLY write binary by
//! default ([`Encoding`]); glTF writes one mesh, one node and one scene, as a
//! `.glb` with a binary chunk or a `.gltf` with the buffer embedded as a
//! base64 `data:` URI.

use std::fmt;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use glam::DVec3;

use crate::{Mesh, MeshError};

mod base64;
mod gltf;
mod obj;
mod ply;
mod stl;

pub use self::gltf::read_gltf;
pub use self::obj::read_obj;
pub use self::ply::read_ply;
pub use self::stl::read_stl;

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// STL, ASCII or binary (`.stl`).
    Stl,
    /// Stanford PLY, ASCII or binary (`.ply`).
    Ply,
    /// glTF 2.0 JSON (`.gltf`).
    Gltf,
    /// glTF 2.0 binary container (`.glb`).
    Glb,
}

impl Format {
    /// Every format, in a fixed order.
    pub const ALL: [Format; 5] = [
        Format::Obj,
        Format::Stl,
        Format::Ply,
        Format::Gltf,
        Format::Glb,
    ];

    /// The format a path's extension names (case-insensitive), if any.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Format> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(Format::from_extension)
    }

    /// The format an extension names (case-insensitive, with or without the
    /// leading dot), if any.
    #[must_use]
    pub fn from_extension(ext: &str) -> Option<Format> {
        let ext = ext.strip_prefix('.').unwrap_or(ext);
        Format::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(ext))
    }

    /// The lowercase name, which is also the usual extension: `"obj"`,
    /// `"stl"`, `"ply"`, `"gltf"` or `"glb"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Stl => "stl",
            Format::Ply => "ply",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A string that names no [`Format`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown mesh format \"{name}\" (expected obj, stl, ply, gltf or glb)")]
pub struct ParseFormatError {
    /// The string that was parsed.
    pub name: String,
}

impl FromStr for Format {
    type Err = ParseFormatError;

    /// Parses `"obj"`, `"stl"`, `"ply"`, `"gltf"` or `"glb"`
    /// (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Format::from_extension(s).ok_or_else(|| ParseFormatError { name: s.to_owned() })
    }
}

/// Text or binary, for the formats that have both (STL and PLY). The other
/// formats ignore it: OBJ is always text, and glTF's encoding is chosen by
/// [`Format::Gltf`] or [`Format::Glb`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// Binary (little endian for PLY). The default: smaller, exact and fast.
    #[default]
    Binary,
    /// Human-readable text.
    Ascii,
}

/// How [`write_mesh_with`] writes a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// The format; `None` chooses it by the path's extension.
    pub format: Option<Format>,
    /// Binary or ASCII, for STL and PLY.
    pub encoding: Encoding,
}

/// Where in a file a [`ReadError`] was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Location {
    /// A 1-based line of a text format (or of a PLY header).
    Line(usize),
    /// A 0-based byte offset into a binary file.
    Byte(u64),
    /// A named element, e.g. `"face 17"` or `"mesh 0 primitive 1 accessor 3"`.
    Element(String),
    /// Not known.
    Unknown,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Element(e) => f.write_str(e),
            Location::Unknown => Ok(()),
        }
    }
}

/// Displays a location followed by `": "`, or nothing when it is unknown.
struct At<'a>(&'a Location);

impl fmt::Display for At<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Location::Unknown => Ok(()),
            l => write!(f, "{l}: "),
        }
    }
}

/// What went wrong reading a mesh.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadErrorKind {
    /// The file is missing or cannot be read (also a missing glTF buffer
    /// file).
    #[error("cannot read file")]
    Io(#[source] std::io::Error),
    /// The extension names no known format.
    #[error("{}", unknown_format_message(.extension.as_deref()))]
    UnknownFormat {
        /// The extension, if the path has one.
        extension: Option<String>,
    },
    /// Malformed text, header, JSON or structure.
    #[error("{}{message}", At(.location))]
    Syntax {
        /// Where.
        location: Location,
        /// What is wrong, lowercase.
        message: String,
    },
    /// The file ends early: binary STL or PLY data, GLB chunks, glTF buffers
    /// shorter than what refers to them.
    #[error("{}truncated: {message}", At(.location))]
    Truncated {
        /// Where the missing data should be.
        location: Location,
        /// What is missing, lowercase.
        message: String,
    },
    /// A coordinate is NaN or infinite.
    #[error("{}vertex {vertex} has a non-finite coordinate", At(.location))]
    NonFinite {
        /// The vertex, numbered as in the file (0-based; for STL, the number
        /// the welded vertex would get; for glTF, within the primitive).
        vertex: u32,
        /// Where.
        location: Location,
    },
    /// A face refers to a vertex that does not exist.
    #[error(
        "{}face {face} refers to vertex {index}, but there are {vertex_count} vertices",
        At(.location)
    )]
    IndexOutOfRange {
        /// The face, 0-based in file order (for glTF, the triangle within the
        /// primitive).
        face: u32,
        /// The index as written: 1-based and possibly negative (relative) for
        /// OBJ, 0-based elsewhere.
        index: i64,
        /// How many vertices there were to refer to.
        vertex_count: usize,
        /// Where.
        location: Location,
    },
    /// A valid feature this reader does not handle.
    #[error("unsupported: {feature}")]
    Unsupported {
        /// What, lowercase.
        feature: String,
    },
}

fn unknown_format_message(extension: Option<&str>) -> String {
    match extension {
        Some(e) => {
            format!("unknown mesh format \"{e}\" (expected obj, stl, ply, gltf or glb)")
        }
        None => "no file extension to tell the mesh format (expected obj, stl, ply, gltf or glb)"
            .to_owned(),
    }
}

/// A mesh could not be read: what went wrong, and in which file and format.
///
/// Its `Display` reads like `part.obj: obj: line 12: expected 3
/// coordinates`; for [`ReadErrorKind::Io`] the operating system's reason is
/// the error's [`source`](std::error::Error::source).
#[derive(Debug)]
pub struct ReadError {
    path: Option<PathBuf>,
    format: Option<Format>,
    kind: ReadErrorKind,
}

impl ReadError {
    /// An error of `kind` found reading `format`, without a path.
    #[must_use]
    pub fn new(format: Option<Format>, kind: ReadErrorKind) -> Self {
        ReadError {
            path: None,
            format,
            kind,
        }
    }

    /// The same error, naming `path`.
    #[must_use]
    pub fn with_path(mut self, path: impl Into<PathBuf>) -> Self {
        self.path = Some(path.into());
        self
    }

    /// What went wrong.
    #[must_use]
    pub fn kind(&self) -> &ReadErrorKind {
        &self.kind
    }

    /// What went wrong, by value.
    #[must_use]
    pub fn into_kind(self) -> ReadErrorKind {
        self.kind
    }

    /// The file, when the mesh was read from one.
    #[must_use]
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// The format being read, when known.
    #[must_use]
    pub fn format(&self) -> Option<Format> {
        self.format
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(p) = &self.path {
            write!(f, "{}: ", p.display())?;
        }
        if let Some(format) = self.format {
            if !matches!(self.kind, ReadErrorKind::Io(_)) {
                write!(f, "{format}: ")?;
            }
        }
        write!(f, "{}", self.kind)
    }
}

impl std::error::Error for ReadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        // The kind's message is part of ours; its source (if any) is next.
        std::error::Error::source(&self.kind)
    }
}

/// A mesh could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// Creating or writing the file (or the writer) failed; the operating
    /// system's reason is the source.
    #[error("{}", io_write_message(.path.as_deref()))]
    Io {
        /// The file, when writing to one.
        path: Option<PathBuf>,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The path's extension names no known format and none was given.
    #[error("{}: {}", .path.display(), unknown_format_message(.extension.as_deref()))]
    UnknownFormat {
        /// The path.
        path: PathBuf,
        /// Its extension, if it has one.
        extension: Option<String>,
    },
    /// The format cannot hold this mesh, e.g. a coordinate outside the `f32`
    /// range for STL or glTF.
    #[error("{format}: {reason}")]
    Unsupported {
        /// The format.
        format: Format,
        /// Why, lowercase.
        reason: String,
    },
    /// The mesh is too large for the format (e.g. a GLB over 4 GiB).
    #[error("{format}: the mesh needs {size} bytes, more than the format can address")]
    TooLarge {
        /// The format.
        format: Format,
        /// The size it would need, in bytes.
        size: u64,
    },
}

fn io_write_message(path: Option<&Path>) -> String {
    match path {
        Some(p) => format!("{}: cannot write file", p.display()),
        None => "cannot write mesh".to_owned(),
    }
}

/// Reads a mesh, choosing the format by the path's extension.
///
/// # Errors
/// [`ReadErrorKind::UnknownFormat`] for an unknown extension,
/// [`ReadErrorKind::Io`] if the file cannot be read, and any error of the
/// format's reader; every error names the path.
pub fn read_mesh(path: impl AsRef<Path>) -> Result<Mesh, ReadError> {
    let path = path.as_ref();
    regular_file(path, None)?;
    let Some(format) = Format::from_path(path) else {
        let extension = path.extension().map(|e| e.to_string_lossy().into_owned());
        return Err(
            ReadError::new(None, ReadErrorKind::UnknownFormat { extension }).with_path(path),
        );
    };
    read_mesh_as(path, format)
}

/// Reads a mesh in the given format, whatever the path's extension.
///
/// # Errors
/// [`ReadErrorKind::Io`] if the file cannot be read, and any error of the
/// format's reader; every error names the path.
pub fn read_mesh_as(path: impl AsRef<Path>, format: Format) -> Result<Mesh, ReadError> {
    let path = path.as_ref();
    regular_file(path, Some(format))?;
    let bytes = fs::read(path)
        .map_err(|e| ReadError::new(Some(format), ReadErrorKind::Io(e)).with_path(path))?;
    let base_dir = match path.parent() {
        Some(p) if p.as_os_str().is_empty() => Some(Path::new(".")),
        other => other,
    };
    read_bytes(&bytes, format, base_dir).map_err(|e| e.with_path(path))
}

/// Refuses a path that is not a regular file (through links): a directory,
/// or a device or pipe (`/dev/zero`), which a reader would read without
/// end. A missing file passes here and fails when read.
fn regular_file(path: &Path, format: Option<Format>) -> Result<(), ReadError> {
    let Ok(meta) = fs::metadata(path) else {
        return Ok(());
    };
    let reason = if meta.is_dir() {
        "is a directory"
    } else if !meta.is_file() {
        "not a regular file (a device or a pipe)"
    } else {
        return Ok(());
    };
    let e = std::io::Error::other(reason);
    Err(ReadError::new(format, ReadErrorKind::Io(e)).with_path(path))
}

/// Reads a mesh from bytes in memory. A glTF that refers to external buffer
/// files is [`ReadErrorKind::Unsupported`] here (there is no directory to
/// find them in); use [`read_mesh`] or [`read_gltf`] with a base directory.
///
/// # Errors
/// Any error of the format's reader.
pub fn read_mesh_bytes(bytes: &[u8], format: Format) -> Result<Mesh, ReadError> {
    read_bytes(bytes, format, None)
}

fn read_bytes(bytes: &[u8], format: Format, base_dir: Option<&Path>) -> Result<Mesh, ReadError> {
    let result = match format {
        Format::Obj => read_obj(bytes),
        Format::Stl => read_stl(bytes),
        Format::Ply => read_ply(bytes),
        Format::Gltf | Format::Glb => read_gltf(bytes, base_dir),
    };
    // A `.gltf` holding GLB bytes (or the reverse) is read all the same;
    // name the format the caller asked for.
    result.map_err(|mut e| {
        e.format = Some(format);
        e
    })
}

/// Writes a mesh, choosing the format by the path's extension; STL and PLY
/// are written binary.
///
/// # Errors
/// [`WriteError::UnknownFormat`] for an unknown extension,
/// [`WriteError::Io`] if the file cannot be written, and
/// [`WriteError::Unsupported`] or [`WriteError::TooLarge`] if the format
/// cannot hold the mesh.
pub fn write_mesh(path: impl AsRef<Path>, mesh: &Mesh) -> Result<(), WriteError> {
    write_mesh_with(path, mesh, &WriteOptions::default())
}

/// Writes a mesh with explicit options.
///
/// # Errors
/// As [`write_mesh`].
pub fn write_mesh_with(
    path: impl AsRef<Path>,
    mesh: &Mesh,
    options: &WriteOptions,
) -> Result<(), WriteError> {
    let path = path.as_ref();
    let format = match options.format.or_else(|| Format::from_path(path)) {
        Some(f) => f,
        None => {
            return Err(WriteError::UnknownFormat {
                path: path.to_owned(),
                extension: path.extension().map(|e| e.to_string_lossy().into_owned()),
            })
        }
    };
    // Encode first, so a mesh the format cannot hold leaves no file behind.
    let mut bytes = Vec::new();
    write_mesh_to(&mut bytes, mesh, format, options.encoding)?;
    fs::write(path, &bytes).map_err(|source| WriteError::Io {
        path: Some(path.to_owned()),
        source,
    })
}

/// Writes a mesh to any writer. `encoding` matters for STL and PLY only.
///
/// # Errors
/// [`WriteError::Io`] (without a path) if the writer fails, and
/// [`WriteError::Unsupported`] or [`WriteError::TooLarge`] if the format
/// cannot hold the mesh.
pub fn write_mesh_to(
    writer: &mut dyn Write,
    mesh: &Mesh,
    format: Format,
    encoding: Encoding,
) -> Result<(), WriteError> {
    let mut writer = BufWriter::new(writer);
    match format {
        Format::Obj => obj::write(&mut writer, mesh),
        Format::Stl => stl::write(&mut writer, mesh, encoding),
        Format::Ply => ply::write(&mut writer, mesh, encoding),
        Format::Gltf => gltf::write(&mut writer, mesh, false),
        Format::Glb => gltf::write(&mut writer, mesh, true),
    }?;
    writer
        .flush()
        .map_err(|source| WriteError::Io { path: None, source })
}

/// Converts an I/O error while encoding into a [`WriteError`].
fn write_io(source: std::io::Error) -> WriteError {
    WriteError::Io { path: None, source }
}

/// Shortest text for `x` that parses back to exactly `x`.
fn fmt_f64(x: f64) -> String {
    let mut s = String::new();
    push_f64(&mut s, x, &mut String::new());
    s
}

/// Appends `x` to `out` in its shortest round-tripping form, plain or
/// scientific (the shorter; `scratch` holds the other).
fn push_f64(out: &mut String, x: f64, scratch: &mut String) {
    use std::fmt::Write as _;
    let start = out.len();
    let _ = write!(out, "{x}");
    // Both forms carry the same significant digits: the scientific one is
    // shorter only where the plain one pads them with zeros, leading
    // (`0.00`) or trailing (an integer ending in `00`).
    let plain = out[start..].trim_start_matches('-');
    if !(plain.starts_with("0.00") || (!plain.contains('.') && plain.ends_with("00"))) {
        return;
    }
    scratch.clear();
    let _ = write!(scratch, "{x:e}");
    if scratch.len() < out.len() - start {
        out.truncate(start);
        out.push_str(scratch);
    }
}

/// The text of `items` in order, each appended by `line`, formatted in
/// parallel chunks: the same bytes as one sequential pass.
fn par_lines<T: Sync>(
    items: &[T],
    line: impl Fn(&mut String, &mut String, &T) + Sync,
) -> Vec<String> {
    use rayon::prelude::*;
    items
        .par_chunks(8192)
        .map(|chunk| {
            let (mut s, mut scratch) = (String::with_capacity(40 * chunk.len()), String::new());
            for item in chunk {
                line(&mut s, &mut scratch, item);
            }
            s
        })
        .collect()
}

/// Builds a mesh with [`Mesh::new`], mapping its errors to
/// [`ReadErrorKind`] with the locations the reader can give.
fn build(
    format: Format,
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    vertex_location: impl Fn(u32) -> Location,
    face_location: impl Fn(u32) -> Location,
) -> Result<Mesh, ReadError> {
    Mesh::new(positions, triangles).map_err(|e| {
        let kind = match e {
            MeshError::NonFinite { vertex, .. } => ReadErrorKind::NonFinite {
                vertex: vertex.0,
                location: vertex_location(vertex.0),
            },
            MeshError::IndexOutOfRange {
                triangle,
                index,
                vertex_count,
            } => ReadErrorKind::IndexOutOfRange {
                face: triangle.0,
                index: i64::from(index),
                vertex_count,
                location: face_location(triangle.0),
            },
            other => ReadErrorKind::Unsupported {
                feature: other.to_string(),
            },
        };
        ReadError::new(Some(format), kind)
    })
}

/// [`build`]. A file without triangles is the empty mesh (a valid answer,
/// as the certified empty result of a Boolean is): commands that need a
/// surface say so themselves.
fn finish(
    format: Format,
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    vertex_location: impl Fn(u32) -> Location,
    face_location: impl Fn(u32) -> Location,
) -> Result<Mesh, ReadError> {
    build(format, positions, triangles, vertex_location, face_location)
}

/// Shorthand for a [`ReadErrorKind::Syntax`] error.
fn syntax(format: Format, location: Location, message: impl Into<String>) -> ReadError {
    ReadError::new(
        Some(format),
        ReadErrorKind::Syntax {
            location,
            message: message.into(),
        },
    )
}

/// Shorthand for a [`ReadErrorKind::Truncated`] error.
fn truncated(format: Format, location: Location, message: impl Into<String>) -> ReadError {
    ReadError::new(
        Some(format),
        ReadErrorKind::Truncated {
            location,
            message: message.into(),
        },
    )
}

/// Shorthand for a [`ReadErrorKind::Unsupported`] error.
fn unsupported(format: Format, feature: impl Into<String>) -> ReadError {
    ReadError::new(
        Some(format),
        ReadErrorKind::Unsupported {
            feature: feature.into(),
        },
    )
}

/// Lines of a byte buffer, split at `\n` with a trailing `\r` removed,
/// numbered from 1.
fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let body = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    let empty = bytes.is_empty();
    body.split(|&b| b == b'\n')
        .filter(move |_| !empty)
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix(b"\r").unwrap_or(l)))
}

/// Whitespace-separated tokens of a line.
fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(u8::is_ascii_whitespace)
        .filter(|t| !t.is_empty())
}

/// Parses a token as `f64` (Rust syntax, which accepts `nan` and `inf`).
fn parse_f64(token: &[u8]) -> Option<f64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_names_and_extensions() {
        for f in Format::ALL {
            assert_eq!(Format::from_extension(f.name()), Some(f));
            assert_eq!(f.name().parse::<Format>(), Ok(f));
            assert_eq!(f.to_string(), f.name());
        }
        assert_eq!(Format::from_path(Path::new("a/b.OBJ")), Some(Format::Obj));
        assert_eq!(Format::from_path(Path::new("x.Glb")), Some(Format::Glb));
        assert_eq!(Format::from_extension(".ply"), Some(Format::Ply));
        assert_eq!(Format::from_path(Path::new("noext")), None);
        assert_eq!(Format::from_path(Path::new("a.3mf")), None);
        let err = "fbx".parse::<Format>().unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown mesh format \"fbx\" (expected obj, stl, ply, gltf or glb)"
        );
    }

    #[test]
    fn location_display() {
        assert_eq!(Location::Line(12).to_string(), "line 12");
        assert_eq!(Location::Byte(84).to_string(), "byte 84");
        assert_eq!(
            Location::Element("mesh 0 primitive 1".into()).to_string(),
            "mesh 0 primitive 1"
        );
        assert_eq!(Location::Unknown.to_string(), "");
    }

    #[test]
    fn read_error_display() {
        let e =
            syntax(Format::Obj, Location::Line(12), "expected 3 coordinates").with_path("part.obj");
        assert_eq!(
            e.to_string(),
            "part.obj: obj: line 12: expected 3 coordinates"
        );
        let e = syntax(Format::Ply, Location::Unknown, "bad");
        assert_eq!(e.to_string(), "ply: bad");
    }

    #[test]
    fn shortest_float_text_round_trips() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            -2.5e-300,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            123456.789,
            1.0 / 3.0,
        ] {
            let s = fmt_f64(x);
            let y: f64 = s.parse().unwrap();
            assert_eq!(x.to_bits(), y.to_bits(), "{x} -> {s}");
        }
        assert_eq!(fmt_f64(1.0), "1");
        assert_eq!(fmt_f64(1e300), "1e300");
        // The shorter of both forms, whichever is skipped: values of every
        // scale, with and without zeros among their digits.
        let mut rng = crate::testing::Rng::new(5);
        for _ in 0..20_000 {
            let e = (rng.f64() * 80.0 - 40.0).round();
            let m = if rng.f64() < 0.5 {
                rng.f64()
            } else {
                (rng.f64() * 1e4).round()
            };
            let x = m * 10f64.powf(e) * if rng.f64() < 0.5 { -1.0 } else { 1.0 };
            let (plain, sci) = (format!("{x}"), format!("{x:e}"));
            let want = if sci.len() < plain.len() { sci } else { plain };
            assert_eq!(fmt_f64(x), want, "{x}");
        }
    }

    #[test]
    fn line_splitting() {
        let l: Vec<_> = lines(b"a\r\nb\n\nc").collect();
        assert_eq!(
            l,
            vec![
                (1, &b"a"[..]),
                (2, &b"b"[..]),
                (3, &b""[..]),
                (4, &b"c"[..])
            ]
        );
        assert_eq!(lines(b"a\n").count(), 1);
        assert_eq!(lines(b"").count(), 0);
        let t: Vec<_> = tokens(b"  v 1\t2  ").collect();
        assert_eq!(t, vec![&b"v"[..], b"1", b"2"]);
    }
}
