//! Boolean boundary evaluation through the certified octree.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use tp_field::scene::{Scene, SceneError};
use tp_field::{
    CsgError, Difference, Field, Intersection, Mesh, MeshSdf, ScalarField, SdfError, Union,
};
use tp_octree::{Eps, Extraction, OctreeError, Options};

/// A Boolean operation on two solids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// Points in either.
    Union,
    /// Points in both.
    Intersection,
    /// Points in the first and not in the second.
    Difference,
}

impl Op {
    /// The CSG field of `a op b` (min/max of the operands' fields).
    ///
    /// # Errors
    /// [`CsgError`] if the node cannot be formed.
    pub fn apply(self, a: Field, b: Field) -> Result<Field, CsgError> {
        Ok(match self {
            Op::Union => Arc::new(Union::new(vec![a, b])?),
            Op::Intersection => Arc::new(Intersection::new(vec![a, b])?),
            Op::Difference => Arc::new(Difference::new(a, vec![b])?),
        })
    }
}

impl std::str::FromStr for Op {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "union" | "or" => Ok(Op::Union),
            "intersection" | "and" => Ok(Op::Intersection),
            "difference" | "minus" | "subtract" => Ok(Op::Difference),
            _ => Err(format!(
                "unknown operation '{s}' (union, intersection or difference)"
            )),
        }
    }
}

/// One operand of [`boolean`]: a triangle mesh (through its signed
/// distance; meshes that are not closed oriented manifolds, or that
/// self-intersect, get the winding-number sign and a warning) or any field
/// (a primitive, a transformed primitive, a CSG tree).
#[derive(Clone)]
pub enum Operand {
    /// A triangle mesh.
    Mesh(Mesh),
    /// A scalar field, negative inside.
    Field(Field),
}

impl std::fmt::Debug for Operand {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Operand::Mesh(m) => write!(f, "Mesh({} triangles)", m.triangle_count()),
            Operand::Field(_) => write!(f, "Field"),
        }
    }
}

/// Settings of [`boolean`] and [`evaluate`]; start from a preset.
#[derive(Clone, Copy)]
pub struct BooleanConfig<'a> {
    /// Hausdorff tolerance (the largest surface cell).
    pub eps: Eps,
    /// Deepest level the criteria may refine to (default: the `eps` level
    /// plus [`tp_octree::DEFAULT_EXTRA_DEPTH`]).
    pub max_depth: Option<u32>,
    /// Cell budget (an error instead of exhausting memory).
    pub max_cells: usize,
    /// Worker threads (`None`: rayon's global pool); the output does not
    /// depend on it.
    pub threads: Option<usize>,
    /// Cancellation flag, checked between levels and cells.
    pub cancel: Option<&'a AtomicBool>,
    /// Progress callback (fraction done).
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl std::fmt::Debug for BooleanConfig<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BooleanConfig")
            .field("eps", &self.eps)
            .field("max_depth", &self.max_depth)
            .field("max_cells", &self.max_cells)
            .field("threads", &self.threads)
            .finish_non_exhaustive()
    }
}

impl BooleanConfig<'_> {
    fn with_eps(r: f64) -> Self {
        BooleanConfig {
            eps: Eps::Relative(r),
            max_depth: None,
            max_cells: Options::default().max_cells,
            threads: None,
            cancel: None,
            progress: None,
        }
    }

    /// A quick look: `eps` 1/64 of the diagonal.
    #[must_use]
    pub fn fast() -> Self {
        Self::with_eps(1.0 / 64.0)
    }

    /// The default: `eps` 1/256 of the diagonal.
    #[must_use]
    pub fn balanced() -> Self {
        Self::with_eps(1.0 / 256.0)
    }

    /// Fine output: `eps` 1/1024 of the diagonal.
    #[must_use]
    pub fn precise() -> Self {
        Self::with_eps(1.0 / 1024.0)
    }
}

impl Default for BooleanConfig<'_> {
    fn default() -> Self {
        Self::balanced()
    }
}

/// What can go wrong in a Boolean evaluation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BooleanError {
    /// A mesh operand has no triangle of non-zero area.
    #[error("operand {operand}: {source}")]
    Sdf {
        /// 0 for the first operand, 1 for the second.
        operand: usize,
        /// The cause.
        source: SdfError,
    },
    /// A bad scene (syntax, parameters, unreadable mesh files).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The CSG node could not be formed.
    #[error(transparent)]
    Csg(#[from] CsgError),
    /// Impossible parameters, the cell budget, cancellation.
    #[error(transparent)]
    Octree(#[from] OctreeError),
}

fn field_of(
    operand: &Operand,
    index: usize,
    warnings: &mut Vec<String>,
) -> Result<Field, BooleanError> {
    match operand {
        Operand::Field(f) => Ok(f.clone()),
        Operand::Mesh(m) => {
            let sdf = MeshSdf::new(m).map_err(|source| BooleanError::Sdf {
                operand: index,
                source,
            })?;
            if let Some(w) = sdf.warning() {
                warnings.push(format!("operand {index}: {w}"));
            }
            Ok(Arc::new(sdf))
        }
    }
}

/// The boundary of `a op b`, extracted by the certified octree: the mesh
/// and its certificate (whose `warnings` name operands that are not closed
/// manifolds).
///
/// # Errors
/// [`BooleanError`]: an empty mesh operand, or the octree's errors
/// (impossible `eps` or depth, cell budget, cancellation).
pub fn boolean(
    a: &Operand,
    b: &Operand,
    op: Op,
    config: &BooleanConfig<'_>,
) -> Result<Extraction, BooleanError> {
    let mut warnings = Vec::new();
    let fa = field_of(a, 0, &mut warnings)?;
    let fb = field_of(b, 1, &mut warnings)?;
    let field = op.apply(fa, fb)?;
    evaluate_field(&*field, warnings, config)
}

/// The boundary of the CSG tree of a scene (meshes, primitives, Booleans,
/// transforms; [`tp_field::scene`]), with the certificate; the warnings of
/// its mesh nodes go into the certificate.
///
/// # Errors
/// [`BooleanError::Scene`] for a bad scene, else as [`boolean`].
pub fn evaluate(scene: &Scene, config: &BooleanConfig<'_>) -> Result<Extraction, BooleanError> {
    let (field, warnings) = scene.build_with_warnings()?;
    evaluate_field(&*field, warnings, config)
}

/// The certified extraction of any field, with `warnings` about its inputs
/// recorded in the certificate.
///
/// # Errors
/// As [`tp_octree::extract`].
pub fn evaluate_field(
    field: &dyn ScalarField,
    warnings: Vec<String>,
    config: &BooleanConfig<'_>,
) -> Result<Extraction, BooleanError> {
    let options = Options {
        eps: config.eps,
        max_depth: config.max_depth,
        max_cells: config.max_cells,
        threads: config.threads,
        cancel: config.cancel,
        progress: config.progress,
        ..Options::default()
    };
    let mut out = tp_octree::extract(field, &options)?;
    out.certificate.warnings = warnings;
    Ok(out)
}
