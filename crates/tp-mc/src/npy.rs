//! Reading and writing sampled grids as numpy `.npy` files, with an
//! optional JSON sidecar for the grid's origin and spacing.
//!
//! # Format
//! `.npy` versions 1, 2 and 3 are read; little-endian `f4` and `f8` arrays
//! in C order (`fortran_order: False`) are supported. A 3-D array of shape
//! `(nz, ny, nx)` is a grid with `x` fastest, exactly the layout of
//! [`crate::Grid`]. Writing produces version 1 (version 2 if the header
//! needs it), 64-byte aligned as numpy does.
//!
//! # Sidecar
//! For `grid.npy` the sidecar is `grid.npy.json` if it exists, else
//! `grid.json`; a JSON object with optional keys `origin` (`[x, y, z]`),
//! `spacing` (a number or `[sx, sy, sz]`), `level` (a number) and `axes`
//! (`"zyx"`: shape `(nz, ny, nx)`, x fastest, the default; `"xyz"`: shape
//! `(nx, ny, nz)`, as scikit-image indexes). Other keys are ignored.
//! [`write_sidecar`] writes `grid.npy.json`.
//!
//! ```
//! use tp_mc::npy::{self, Samples};
//!
//! let values: Vec<f32> = (0..24).map(|i| i as f32).collect();
//! let mut bytes = Vec::new();
//! npy::write_npy_to(&mut bytes, &[2, 3, 4], Samples::F32(&values))?;
//! let back = npy::read_npy_bytes(&bytes)?;
//! assert_eq!(back.shape, vec![2, 3, 4]);
//! assert_eq!(back.grid_dims()?, [4, 3, 2]);
//! # Ok::<(), tp_mc::npy::NpyError>(())
//! ```

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use tp_field::DVec3;

/// Why a `.npy` file or its sidecar could not be read or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NpyError {
    /// Opening, reading or writing failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the `.npy` magic string.
    #[error("not a .npy file (missing \\x93NUMPY magic)")]
    NotNpy,
    /// A format version other than 1, 2 or 3.
    #[error("unsupported .npy format version {major}.{minor}")]
    Version {
        /// Major version.
        major: u8,
        /// Minor version.
        minor: u8,
    },
    /// The header is not the dictionary numpy writes.
    #[error("malformed .npy header: {reason}")]
    Header {
        /// What is wrong.
        reason: &'static str,
    },
    /// A dtype other than little-endian `f4` or `f8`.
    #[error("unsupported dtype '{descr}': only little-endian float32 ('<f4') and float64 ('<f8') are supported")]
    Dtype {
        /// The header's `descr`.
        descr: String,
    },
    /// A Fortran-order array.
    #[error(
        "fortran_order arrays are not supported; save a C-order array (numpy.ascontiguousarray)"
    )]
    FortranOrder,
    /// The data is shorter or longer than the shape says.
    #[error("data holds {got} bytes but shape {shape:?} of {dtype} needs {expected}")]
    Size {
        /// The array shape.
        shape: Vec<usize>,
        /// `"float32"` or `"float64"`.
        dtype: &'static str,
        /// Bytes the shape needs.
        expected: u64,
        /// Bytes present.
        got: u64,
    },
    /// The array is not 3-D where a grid is needed.
    #[error("array of shape {shape:?} is not a 3-D grid")]
    NotThreeD {
        /// The array shape.
        shape: Vec<usize>,
    },
    /// The shape does not match the data given to a writer.
    #[error("shape {shape:?} has {expected} elements but {got} values were given")]
    ShapeMismatch {
        /// The shape.
        shape: Vec<usize>,
        /// Its element count.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// The sidecar is not the documented JSON object.
    #[error("{}: {reason}", path.display())]
    Sidecar {
        /// The sidecar file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// Sample data of an array read from a `.npy` file.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    /// `float32` samples.
    F32(Vec<f32>),
    /// `float64` samples.
    F64(Vec<f64>),
}

impl Data {
    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Data::F32(v) => v.len(),
            Data::F64(v) => v.len(),
        }
    }

    /// True if there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Borrowed samples to write.
#[derive(Clone, Copy, Debug)]
pub enum Samples<'a> {
    /// `float32` samples.
    F32(&'a [f32]),
    /// `float64` samples.
    F64(&'a [f64]),
}

/// An array read from a `.npy` file.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    /// The shape, outermost axis first (numpy order).
    pub shape: Vec<usize>,
    /// The samples in C order.
    pub data: Data,
}

impl Array {
    /// Grid dimensions `[nx, ny, nz]` of a 3-D array of shape `(nz, ny, nx)`.
    ///
    /// # Errors
    /// [`NpyError::NotThreeD`] if the array is not 3-D.
    pub fn grid_dims(&self) -> Result<[usize; 3], NpyError> {
        match self.shape[..] {
            [nz, ny, nx] => Ok([nx, ny, nz]),
            _ => Err(NpyError::NotThreeD {
                shape: self.shape.clone(),
            }),
        }
    }
}

const MAGIC: &[u8] = b"\x93NUMPY";

struct Header {
    shape: Vec<usize>,
    f64: bool,
    data_offset: usize,
}

fn parse_header(bytes: &[u8]) -> Result<Header, NpyError> {
    if bytes.len() < 8 || &bytes[..6] != MAGIC {
        return Err(NpyError::NotNpy);
    }
    let (major, minor) = (bytes[6], bytes[7]);
    let (len, start): (usize, usize) = match major {
        1 => {
            if bytes.len() < 10 {
                return Err(NpyError::Header {
                    reason: "truncated header length",
                });
            }
            (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10)
        }
        2 | 3 => {
            if bytes.len() < 12 {
                return Err(NpyError::Header {
                    reason: "truncated header length",
                });
            }
            (
                u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
                12,
            )
        }
        _ => return Err(NpyError::Version { major, minor }),
    };
    let end = start
        .checked_add(len)
        .filter(|&e| e <= bytes.len())
        .ok_or(NpyError::Header {
            reason: "header longer than the file",
        })?;
    let text = std::str::from_utf8(&bytes[start..end]).map_err(|_| NpyError::Header {
        reason: "header is not text",
    })?;
    let descr = dict_value(text, "descr").ok_or(NpyError::Header {
        reason: "no 'descr' key",
    })?;
    let descr = descr
        .trim()
        .strip_prefix(['\'', '"'])
        .and_then(|d| d.strip_suffix(['\'', '"']))
        .ok_or(NpyError::Header {
            reason: "'descr' is not a string",
        })?;
    let f64 = match descr {
        "<f4" => false,
        "<f8" => true,
        other => {
            return Err(NpyError::Dtype {
                descr: other.to_string(),
            })
        }
    };
    let fortran = dict_value(text, "fortran_order").ok_or(NpyError::Header {
        reason: "no 'fortran_order' key",
    })?;
    match fortran.trim() {
        "False" => {}
        "True" => return Err(NpyError::FortranOrder),
        _ => {
            return Err(NpyError::Header {
                reason: "'fortran_order' is not True or False",
            })
        }
    }
    let shape = dict_value(text, "shape").ok_or(NpyError::Header {
        reason: "no 'shape' key",
    })?;
    let inner = shape
        .trim()
        .strip_prefix('(')
        .and_then(|s| s.strip_suffix(')'))
        .ok_or(NpyError::Header {
            reason: "'shape' is not a tuple",
        })?;
    let mut dims = Vec::new();
    for part in inner.split(',') {
        let p = part.trim();
        if p.is_empty() {
            continue;
        }
        dims.push(p.parse::<usize>().map_err(|_| NpyError::Header {
            reason: "'shape' holds a non-integer",
        })?);
    }
    Ok(Header {
        shape: dims,
        f64,
        data_offset: end,
    })
}

/// The raw text of `key`'s value in a Python dict literal (up to the next
/// top-level comma or the closing brace).
fn dict_value<'t>(text: &'t str, key: &str) -> Option<&'t str> {
    let pat1 = format!("'{key}'");
    let pat2 = format!("\"{key}\"");
    let pos = text.find(&pat1).or_else(|| text.find(&pat2))?;
    let rest = &text[pos + pat1.len()..];
    let rest = rest.trim_start().strip_prefix(':')?;
    let mut depth = 0i32;
    for (i, ch) in rest.char_indices() {
        match ch {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' | '}' if depth == 0 => return Some(&rest[..i]),
            _ => {}
        }
    }
    None
}

fn expected_bytes(shape: &[usize], f64: bool) -> Option<u64> {
    shape
        .iter()
        .try_fold(1u64, |a, &d| a.checked_mul(d as u64))?
        .checked_mul(if f64 { 8 } else { 4 })
}

fn size_error(shape: &[usize], f64: bool, got: u64) -> NpyError {
    NpyError::Size {
        shape: shape.to_vec(),
        dtype: if f64 { "float64" } else { "float32" },
        expected: expected_bytes(shape, f64).unwrap_or(u64::MAX),
        got,
    }
}

fn decode(shape: Vec<usize>, f64: bool, data: &[u8]) -> Result<Array, NpyError> {
    let need = expected_bytes(&shape, f64);
    if need != Some(data.len() as u64) {
        return Err(size_error(&shape, f64, data.len() as u64));
    }
    let data = if f64 {
        Data::F64(
            data.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
                .collect(),
        )
    } else {
        Data::F32(
            data.chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap_or([0; 4])))
                .collect(),
        )
    };
    Ok(Array { shape, data })
}

/// Reads a `.npy` array from memory.
///
/// # Errors
/// [`NpyError`] naming what is malformed: magic, version, header, dtype,
/// order, or a data size that does not match the shape.
pub fn read_npy_bytes(bytes: &[u8]) -> Result<Array, NpyError> {
    let h = parse_header(bytes)?;
    decode(h.shape, h.f64, &bytes[h.data_offset..])
}

/// Reads a `.npy` file, streaming the samples (peak memory is the array
/// plus a small buffer).
///
/// # Errors
/// [`NpyError::Io`] if the file cannot be read, otherwise as
/// [`read_npy_bytes`].
pub fn read_npy(path: impl AsRef<Path>) -> Result<Array, NpyError> {
    let path = path.as_ref();
    let io = |source| NpyError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = File::open(path).map_err(io)?;
    let file_len = file.metadata().map_err(io)?.len();
    // The header is at most a few kilobytes in practice; read up to 64 KiB.
    let mut head = Vec::new();
    (&mut file).take(65536).read_to_end(&mut head).map_err(io)?;
    let h = parse_header(&head)?;
    let got = file_len.saturating_sub(h.data_offset as u64);
    let need = expected_bytes(&h.shape, h.f64);
    if need != Some(got) {
        return Err(size_error(&h.shape, h.f64, got));
    }
    let count = (got / if h.f64 { 8 } else { 4 }) as usize;
    let mut pending: Vec<u8> = head[h.data_offset..].to_vec();
    let mut buf = vec![0u8; 1 << 20];
    macro_rules! stream {
        ($t:ty, $n:expr, $variant:ident) => {{
            let mut out: Vec<$t> = Vec::with_capacity(count);
            loop {
                let whole = pending.len() / $n * $n;
                out.extend(
                    pending[..whole]
                        .chunks_exact($n)
                        .map(|c| <$t>::from_le_bytes(c.try_into().unwrap_or([0; $n]))),
                );
                pending.drain(..whole);
                if out.len() >= count {
                    break;
                }
                let r = file.read(&mut buf).map_err(io)?;
                if r == 0 {
                    break;
                }
                pending.extend_from_slice(&buf[..r]);
            }
            if out.len() != count {
                return Err(size_error(&h.shape, h.f64, (out.len() * $n) as u64));
            }
            out.truncate(count);
            Data::$variant(out)
        }};
    }
    let data = if h.f64 {
        stream!(f64, 8, F64)
    } else {
        stream!(f32, 4, F32)
    };
    Ok(Array {
        shape: h.shape,
        data,
    })
}

/// Writes a C-order little-endian `.npy` array to `writer`.
///
/// # Errors
/// [`NpyError::ShapeMismatch`] if the shape's element count differs from
/// the number of samples; [`NpyError::Io`] (with an empty path) if writing
/// fails.
pub fn write_npy_to(
    writer: &mut dyn Write,
    shape: &[usize],
    samples: Samples<'_>,
) -> Result<(), NpyError> {
    let n = match samples {
        Samples::F32(v) => v.len(),
        Samples::F64(v) => v.len(),
    };
    let expected = shape.iter().product::<usize>();
    if expected != n {
        return Err(NpyError::ShapeMismatch {
            shape: shape.to_vec(),
            expected,
            got: n,
        });
    }
    let descr = match samples {
        Samples::F32(_) => "<f4",
        Samples::F64(_) => "<f8",
    };
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let tuple = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {tuple}, }}");
    let v1 = dict.len() + 11 < 65536;
    let prefix = if v1 { 10 } else { 12 };
    let total = (prefix + dict.len() + 1).div_ceil(64) * 64;
    dict.push_str(&" ".repeat(total - prefix - dict.len() - 1));
    dict.push('\n');
    let io = |source| NpyError::Io {
        path: PathBuf::new(),
        source,
    };
    let mut w = BufWriter::new(writer);
    w.write_all(MAGIC).map_err(io)?;
    if v1 {
        w.write_all(&[1, 0]).map_err(io)?;
        w.write_all(&(dict.len() as u16).to_le_bytes())
            .map_err(io)?;
    } else {
        w.write_all(&[2, 0]).map_err(io)?;
        w.write_all(&(dict.len() as u32).to_le_bytes())
            .map_err(io)?;
    }
    w.write_all(dict.as_bytes()).map_err(io)?;
    match samples {
        Samples::F32(v) => {
            for x in v {
                w.write_all(&x.to_le_bytes()).map_err(io)?;
            }
        }
        Samples::F64(v) => {
            for x in v {
                w.write_all(&x.to_le_bytes()).map_err(io)?;
            }
        }
    }
    w.flush().map_err(io)
}

/// Writes a `.npy` file (see [`write_npy_to`]).
///
/// # Errors
/// As [`write_npy_to`], with the path in [`NpyError::Io`].
pub fn write_npy(
    path: impl AsRef<Path>,
    shape: &[usize],
    samples: Samples<'_>,
) -> Result<(), NpyError> {
    let path = path.as_ref();
    let with_path = |e: NpyError| match e {
        NpyError::Io { source, .. } => NpyError::Io {
            path: path.to_path_buf(),
            source,
        },
        other => other,
    };
    let mut f = File::create(path).map_err(|source| NpyError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    write_npy_to(&mut f, shape, samples).map_err(with_path)
}

/// Grid geometry from a sidecar file; every key is optional.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GridMeta {
    /// Position of sample `(0, 0, 0)`.
    pub origin: Option<DVec3>,
    /// Sample spacing per axis.
    pub spacing: Option<DVec3>,
    /// Iso level.
    pub level: Option<f64>,
    /// How the array's axes map to x, y, z.
    pub axes: Option<AxisOrder>,
}

/// How a 3-D array's axes map to x, y, z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisOrder {
    /// Shape `(nz, ny, nx)`: the last axis is x (x fastest in memory).
    Zyx,
    /// Shape `(nx, ny, nz)`: the first axis is x (numpy's
    /// `meshgrid(..., indexing="ij")`, scikit-image).
    Xyz,
}

impl AxisOrder {
    /// Its name in the sidecar: `"zyx"` or `"xyz"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            AxisOrder::Zyx => "zyx",
            AxisOrder::Xyz => "xyz",
        }
    }
}

/// The sidecar path of `npy`: `<file>.json` if it exists, else
/// `<stem>.json` if that exists.
#[must_use]
pub fn sidecar_path(npy: &Path) -> Option<PathBuf> {
    let mut full = npy.as_os_str().to_owned();
    full.push(".json");
    let full = PathBuf::from(full);
    if full.is_file() {
        return Some(full);
    }
    let stem = npy.with_extension("json");
    stem.is_file().then_some(stem)
}

/// Reads the sidecar of `npy` if there is one.
///
/// # Errors
/// [`NpyError::Io`] if it cannot be read, [`NpyError::Sidecar`] if it is
/// not a JSON object with the documented keys.
pub fn read_sidecar(npy: impl AsRef<Path>) -> Result<Option<GridMeta>, NpyError> {
    let Some(path) = sidecar_path(npy.as_ref()) else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(&path).map_err(|source| NpyError::Io {
        path: path.clone(),
        source,
    })?;
    let bad = |reason: String| NpyError::Sidecar {
        path: path.clone(),
        reason,
    };
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("invalid json: {e}")))?;
    let obj = v
        .as_object()
        .ok_or_else(|| bad("not a json object".into()))?;
    let vec3 = |key: &str, allow_scalar: bool| -> Result<Option<DVec3>, NpyError> {
        match obj.get(key) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(serde_json::Value::Number(n)) if allow_scalar => {
                Ok(Some(DVec3::splat(n.as_f64().unwrap_or(f64::NAN))))
            }
            Some(serde_json::Value::Array(a)) if a.len() == 3 => {
                let c: Option<Vec<f64>> = a.iter().map(serde_json::Value::as_f64).collect();
                c.map(|c| Some(DVec3::new(c[0], c[1], c[2])))
                    .ok_or_else(|| bad(format!("'{key}' must hold three numbers")))
            }
            Some(_) => Err(bad(format!(
                "'{key}' must be {}three numbers",
                if allow_scalar { "a number or " } else { "" }
            ))),
        }
    };
    let origin = vec3("origin", false)?;
    let spacing = vec3("spacing", true)?;
    let level = match obj.get("level") {
        None | Some(serde_json::Value::Null) => None,
        Some(l) => Some(
            l.as_f64()
                .ok_or_else(|| bad("'level' must be a number".into()))?,
        ),
    };
    let axes = match obj.get("axes") {
        None | Some(serde_json::Value::Null) => None,
        Some(serde_json::Value::String(a)) if a == "zyx" => Some(AxisOrder::Zyx),
        Some(serde_json::Value::String(a)) if a == "xyz" => Some(AxisOrder::Xyz),
        Some(other) => {
            return Err(bad(format!(
                "'axes' must be \"zyx\" or \"xyz\", got {other}"
            )))
        }
    };
    Ok(Some(GridMeta {
        origin,
        spacing,
        level,
        axes,
    }))
}

/// The sidecar [`write_sidecar`] writes for `npy`: `<file>.json`.
#[must_use]
pub fn sidecar_path_for(npy: &Path) -> PathBuf {
    let mut p = npy.as_os_str().to_owned();
    p.push(".json");
    PathBuf::from(p)
}

/// The sidecar's text for a grid's origin, spacing and axis order.
#[must_use]
pub fn sidecar_text(origin: DVec3, spacing: DVec3, axes: AxisOrder) -> String {
    serde_json::json!({
        "origin": [origin.x, origin.y, origin.z],
        "spacing": [spacing.x, spacing.y, spacing.z],
        "axes": axes.name(),
    })
    .to_string()
}

/// Writes `<file>.json` next to `npy` with the grid's origin and spacing
/// (axes `"zyx"`).
///
/// # Errors
/// [`NpyError::Io`] if the file cannot be written.
pub fn write_sidecar(npy: impl AsRef<Path>, origin: DVec3, spacing: DVec3) -> Result<(), NpyError> {
    let path = sidecar_path_for(npy.as_ref());
    std::fs::write(&path, sidecar_text(origin, spacing, AxisOrder::Zyx))
        .map_err(|source| NpyError::Io { path, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_f64_and_errors() {
        let v: Vec<f64> = (0..60).map(|i| i as f64 * 0.5 - 3.0).collect();
        let mut b = Vec::new();
        write_npy_to(&mut b, &[3, 4, 5], Samples::F64(&v)).unwrap();
        assert_eq!((b.len() - v.len() * 8) % 64, 0);
        let a = read_npy_bytes(&b).unwrap();
        assert_eq!(a.data, Data::F64(v.clone()));
        assert_eq!(a.grid_dims().unwrap(), [5, 4, 3]);
        // Truncated.
        let e = read_npy_bytes(&b[..b.len() - 3]).unwrap_err();
        assert!(matches!(e, NpyError::Size { .. }), "{e}");
        // Wrong dtype.
        let mut t = b.clone();
        let at = t.windows(3).position(|w| w == b"<f8").unwrap();
        t[at + 1] = b'i';
        let e = read_npy_bytes(&t).unwrap_err();
        assert!(e.to_string().contains("'<i8'"), "{e}");
        // Not npy.
        assert!(matches!(read_npy_bytes(b"hello"), Err(NpyError::NotNpy)));
        // Not 3-D.
        let mut b2 = Vec::new();
        write_npy_to(&mut b2, &[60], Samples::F64(&v)).unwrap();
        let a = read_npy_bytes(&b2).unwrap();
        assert!(matches!(a.grid_dims(), Err(NpyError::NotThreeD { .. })));
        // Shape mismatch on write.
        assert!(write_npy_to(&mut Vec::new(), &[2, 2], Samples::F64(&v)).is_err());
    }

    #[test]
    fn version_two_header_is_read() {
        let dict = "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1, 2), }\n";
        let mut b = b"\x93NUMPY\x02\x00".to_vec();
        b.extend_from_slice(&(dict.len() as u32).to_le_bytes());
        b.extend_from_slice(dict.as_bytes());
        b.extend_from_slice(&1.5f32.to_le_bytes());
        b.extend_from_slice(&(-2.0f32).to_le_bytes());
        let a = read_npy_bytes(&b).unwrap();
        assert_eq!(a.data, Data::F32(vec![1.5, -2.0]));
    }
}
