//! Boolean boundary evaluation: the field of `a op b` (or of a scene's CSG
//! tree), certified by the octree.

use std::sync::Arc;

use tp_field::scene::Scene;
use tp_field::{CsgError, Difference, Field, Intersection, Union};
use tp_octree::Extraction;

use tp_octree::Options;

use crate::{certify, BooleanError, Operand, ParseOpError, Solid};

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
    /// The words [`str::parse`] accepts (any case), with their operation.
    pub const WORDS: &'static [(&'static str, Op)] = &[
        ("union", Op::Union),
        ("or", Op::Union),
        ("intersection", Op::Intersection),
        ("and", Op::Intersection),
        ("difference", Op::Difference),
        ("minus", Op::Difference),
        ("subtract", Op::Difference),
    ];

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

    /// The solid `a op b`: labelled `"{a} {op:?} {b}"`, with the warnings
    /// of both.
    ///
    /// # Errors
    /// As [`Op::apply`].
    pub fn combine(self, a: &Solid, b: &Solid) -> Result<Solid, CsgError> {
        Ok(Solid {
            field: self.apply(a.field.clone(), b.field.clone())?,
            label: format!("{} {self:?} {}", a.label, b.label),
            warnings: a.warnings.iter().chain(&b.warnings).cloned().collect(),
        })
    }
}

impl std::str::FromStr for Op {
    type Err = ParseOpError;
    fn from_str(s: &str) -> Result<Self, ParseOpError> {
        Op::WORDS
            .iter()
            .find(|(word, _)| word.eq_ignore_ascii_case(s))
            .map(|&(_, op)| op)
            .ok_or_else(|| ParseOpError {
                word: s.to_string(),
            })
    }
}

/// An operand as a solid labelled `operand {index}`.
fn solid_of(operand: &Operand, index: usize) -> Result<Solid, BooleanError> {
    let label = format!("operand {index}");
    match operand {
        Operand::Field(f) => Ok(Solid::from_field(f.clone(), label)),
        Operand::Mesh(m) => Solid::from_mesh(m, label).map_err(|source| BooleanError::Sdf {
            operand: index,
            source,
        }),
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
    config: &Options,
) -> Result<Extraction, BooleanError> {
    let solid = op.combine(&solid_of(a, 0)?, &solid_of(b, 1)?)?;
    certify(solid, config)
}

/// The boundary of the CSG tree of a scene (meshes, primitives, Booleans,
/// transforms; [`tp_field::scene`]), with the certificate; the warnings of
/// its mesh nodes go into the certificate.
///
/// # Errors
/// [`BooleanError::Scene`] for a bad scene, else as [`boolean`].
pub fn evaluate(scene: &Scene, config: &Options) -> Result<Extraction, BooleanError> {
    certify(Solid::from_scene(scene, "scene")?, config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn op_words_parse_in_any_case() {
        for &(word, op) in Op::WORDS {
            assert_eq!(word.parse::<Op>(), Ok(op));
            assert_eq!(word.to_uppercase().parse::<Op>(), Ok(op));
        }
        let e = "xor".parse::<Op>().unwrap_err();
        assert_eq!(e.word, "xor");
        assert_eq!(
            e.to_string(),
            "unknown operation 'xor' (union, intersection or difference)"
        );
    }
}
