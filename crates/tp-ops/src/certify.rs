//! The step every application ends with: the certified extraction of a
//! solid's field, its warnings recorded in the certificate.

use tp_field::ScalarField;
use tp_octree::Extraction;

use tp_octree::Options;

use crate::{BooleanError, Solid};

/// The certified extraction of `solid`, its warnings in the certificate.
///
/// # Errors
/// As [`tp_octree::extract`].
pub fn certify(solid: Solid, config: &Options) -> Result<Extraction, BooleanError> {
    evaluate_field(&*solid.field, solid.warnings, config)
}

/// The certified extraction of any field, with `warnings` about its inputs
/// recorded in the certificate.
///
/// # Errors
/// As [`tp_octree::extract`].
pub fn evaluate_field(
    field: &dyn ScalarField,
    warnings: Vec<tp_field::Warning>,
    config: &Options,
) -> Result<Extraction, BooleanError> {
    let mut out = tp_octree::extract(field, config)?;
    out.certificate.warnings = warnings;
    Ok(out)
}
