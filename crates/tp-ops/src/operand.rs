//! Operands: a solid's field with the label and warnings that go with it,
//! loaded from a mesh file, a built-in `@NAME` mesh or a scene file.

use std::path::Path;
use std::sync::Arc;

use tp_field::io::{self, Format};
use tp_field::scene::{Scene, SceneError};
use tp_field::{shapes, Field, Mesh, MeshSdf, SdfError, Warning};

use crate::LoadError;

/// One operand of [`boolean`](crate::boolean): a triangle mesh (through its
/// signed distance; meshes that are not closed oriented manifolds, or that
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

/// A solid ready for the octree: its field (negative inside), the label
/// that names it in errors, and the warnings about it (mesh operands that
/// are not closed manifolds), which go into the certificate.
///
/// ```
/// use tp_ops::Solid;
///
/// let torus = Solid::load("@torus")?;
/// assert_eq!(torus.label, "@torus");
/// assert!(torus.warnings.is_empty());
/// let tube = Solid::load("@open-cylinder")?;
/// assert!(tube.warnings[0].to_string().starts_with("@open-cylinder: mesh is not a closed"));
/// # Ok::<(), tp_ops::LoadError>(())
/// ```
#[derive(Clone)]
pub struct Solid {
    /// The field, negative inside.
    pub field: Field,
    /// The name of the solid in errors and warnings (its path, `@NAME`).
    pub label: String,
    /// Warnings about the input that do not stop the evaluation.
    pub warnings: Vec<Warning>,
}

impl std::fmt::Debug for Solid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid")
            .field("label", &self.label)
            .field("warnings", &self.warnings)
            .finish_non_exhaustive()
    }
}

impl Solid {
    /// Loads `input`: `@NAME` for a built-in mesh ([`shapes::NAMES`]), a
    /// scene file (`.json`, `.toml`; [`tp_field::scene`]), or any other
    /// path as a mesh file (format by extension). A mesh becomes its signed
    /// distance; `input` is the label.
    ///
    /// # Errors
    /// [`LoadError`]: an unknown built-in name, an unreadable mesh or
    /// scene, a bad scene, a mesh without a triangle of non-zero area.
    pub fn load(input: &str) -> Result<Solid, LoadError> {
        if !input.starts_with('@') && is_scene(Path::new(input)) {
            return Ok(Solid::from_scene(&Scene::from_path(input)?, input)?);
        }
        let mesh = load_mesh(input, None)?;
        Solid::from_mesh(&mesh, input).map_err(|source| LoadError::Sdf {
            label: input.to_string(),
            source,
        })
    }

    /// The signed distance of `mesh`, repaired exactly first (vertices at
    /// equal positions merged, triangles of zero area dropped;
    /// `Mesh::repaired`), with a warning `"{label}: ..."` for the repair
    /// and when it is not a closed oriented manifold or self-intersects
    /// (its sign then comes from the winding number); a closed manifold
    /// wound inside out (negative volume) is turned round, with a warning.
    ///
    /// # Errors
    /// [`SdfError`] if the mesh has no triangle of non-zero area.
    pub fn from_mesh(mesh: &Mesh, label: impl Into<String>) -> Result<Solid, SdfError> {
        let label = label.into();
        // Exported meshes often repeat vertices and carry slivers of zero
        // area: repaired exactly first, so the solid is the one meant.
        let repaired = mesh.repaired();
        let mut warnings = Vec::new();
        let mesh = match &repaired {
            Some(r) => {
                warnings.push(
                    Warning::Repaired {
                        merged_vertices: r.merged_vertices,
                        dropped_triangles: r.dropped_triangles,
                    }
                    .about(label.clone()),
                );
                &r.mesh
            }
            None => mesh,
        };
        let mut sdf = MeshSdf::new(mesh)?;
        // A closed manifold wound inside out bounds the infinite outside:
        // turned the right way round, with a warning.
        if sdf.warning().is_none() && mesh.signed_volume() < 0.0 {
            let mut turned = mesh.clone();
            turned.flip();
            sdf = MeshSdf::new(&turned)?;
            warnings.push(Warning::InsideOut.about(label.clone()));
        }
        warnings.extend(sdf.warning().map(|w| w.clone().about(label.clone())));
        Ok(Solid {
            field: Arc::new(sdf),
            label,
            warnings,
        })
    }

    /// A field as it is, without warnings.
    pub fn from_field(field: Field, label: impl Into<String>) -> Solid {
        Solid {
            field,
            label: label.into(),
            warnings: Vec::new(),
        }
    }

    /// The field of a scene's CSG tree, with the warnings of its mesh nodes
    /// ([`Scene::build_with_warnings`]).
    ///
    /// # Errors
    /// As [`Scene::build`].
    pub fn from_scene(scene: &Scene, label: impl Into<String>) -> Result<Solid, SceneError> {
        let (field, warnings) = scene.build_with_warnings()?;
        Ok(Solid {
            field,
            label: label.into(),
            warnings,
        })
    }
}

/// A mesh from `input`: `@NAME` for a built-in mesh, else a mesh file read
/// as `format` (default: by extension).
///
/// # Errors
/// [`LoadError::UnknownMesh`], [`LoadError::Read`].
pub fn load_mesh(input: &str, format: Option<Format>) -> Result<Mesh, LoadError> {
    if let Some(name) = input.strip_prefix('@') {
        return shapes::named(name).ok_or_else(|| LoadError::UnknownMesh {
            name: name.to_string(),
        });
    }
    Ok(match format {
        Some(f) => io::read_mesh_as(input, f)?,
        None => io::read_mesh(input)?,
    })
}

/// A scene file by its extension (`.json`, `.toml`, any case).
fn is_scene(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json") || e.eq_ignore_ascii_case("toml"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use tp_field::ScalarField as _;

    #[test]
    fn load_reads_builtins_scenes_and_names_the_bad_ones() {
        let e = Solid::load("@nope").unwrap_err();
        assert!(matches!(e, LoadError::UnknownMesh { ref name } if name == "nope"));
        assert_eq!(e.to_string(), "unknown built-in mesh '@nope'");
        assert!(matches!(
            Solid::load("no-such-file.obj"),
            Err(LoadError::Read(_))
        ));

        let dir = std::env::temp_dir().join(format!("tp-ops-operand-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scene = dir.join("ball.JSON");
        std::fs::write(&scene, r#"{"sphere": {"radius": 1}}"#).unwrap();
        let path = scene.to_str().unwrap();
        let ball = Solid::load(path).unwrap();
        assert_eq!(ball.label, path);
        assert!(ball.field.value(tp_field::DVec3::ZERO) < 0.0);
        std::fs::write(&scene, r#"{"sphere": {"radius": -1}}"#).unwrap();
        assert!(matches!(Solid::load(path), Err(LoadError::Scene(_))));
        std::fs::remove_dir_all(&dir).unwrap();

        let mesh = load_mesh("@cube", None).unwrap();
        assert_eq!(mesh.triangle_count(), 12);
    }
}
