//! The errors of the applications and of loading their operands.

use tp_field::io::ReadError;
use tp_field::scene::SceneError;
use tp_field::{CsgError, SdfError};
use tp_octree::OctreeError;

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
    /// An offset or Minkowski sum that cannot be built.
    #[error(transparent)]
    Offset(#[from] crate::OffsetError),
}

/// Why an operand could not be loaded ([`crate::Solid::load`],
/// [`crate::load_mesh`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// `@NAME` names no built-in mesh (see [`tp_field::shapes::NAMES`]).
    #[error("unknown built-in mesh '@{name}'")]
    UnknownMesh {
        /// The name after `@`.
        name: String,
    },
    /// The mesh file could not be read (the error names it).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A bad scene file (syntax, parameters, unreadable mesh files).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The mesh has no triangle of non-zero area.
    #[error("{label}")]
    Sdf {
        /// The operand as given (its path or `@NAME`).
        label: String,
        /// The cause.
        source: SdfError,
    },
}

/// A word that names no [`crate::Op`] (the accepted words are
/// [`crate::Op::WORDS`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown operation '{word}' (union, intersection or difference)")]
pub struct ParseOpError {
    /// The word given.
    pub word: String,
}
