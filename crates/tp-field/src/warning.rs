//! What a user should know about an input that was accepted: the
//! [`Warning`]s that fields record and certificates carry, formatted by
//! whoever shows them (the CLI prints their `Display`).

use std::fmt;

use crate::SignMethod;

/// A fact about an accepted input that changes what the result means.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Warning {
    /// The mesh is not a closed oriented manifold, so it bounds no solid by
    /// itself: its sign comes from `sign` (the generalized winding number
    /// unless pseudonormals were forced).
    NotClosedManifold {
        /// Edges with one triangle.
        boundary_edges: usize,
        /// Edges with more than two triangles.
        nonmanifold_edges: usize,
        /// Edges whose two triangles run the same way.
        misoriented_edges: usize,
        /// Triangles of zero area.
        degenerate_triangles: usize,
        /// Where the sign comes from.
        sign: SignMethod,
    },
    /// The mesh is a closed oriented manifold that intersects itself: its
    /// sign comes from the generalized winding number.
    SelfIntersecting {
        /// Pairs of triangles that intersect.
        pairs: usize,
        /// The first pair (triangle ids, lower first).
        example: [u32; 2],
    },
    /// The mesh is a closed oriented manifold whose shells do not nest as a
    /// solid's: somewhere its winding number is not 0 or 1 (a shell inside
    /// another of the same orientation, a shell wound inside out among
    /// outward ones). Its sign comes from the generalized winding number:
    /// the solid is where that number is at least 1/2.
    NestedShells {
        /// The first triangle of the shell where it was found.
        shell: u32,
        /// The first triangle of a shell that contains it, if any.
        container: Option<u32>,
        /// The winding number inside or just outside that shell.
        winding: i64,
    },
    /// The mesh was repaired exactly before use (`Mesh::repaired`):
    /// vertices at equal positions merged, triangles of zero area dropped.
    Repaired {
        /// Vertices merged into an earlier one at the same position.
        merged_vertices: usize,
        /// Triangles dropped (collapsed by the merge or of zero area).
        dropped_triangles: usize,
    },
    /// The mesh is a closed manifold wound inside out (its triangles
    /// counter-clockwise seen from inside): its triangles were flipped.
    InsideOut,
    /// An offset of a field not known to be the exact distance to its
    /// surface (a primitive's or a CSG tree's min/max field, which
    /// underestimates it near edges): its level set may not be the solid
    /// grown or shrunk by that distance, and it has no surface access, so
    /// the result is not certified.
    NotADistance,
    /// An offset or Minkowski sum of a solid that is not a mesh, certified
    /// through a certified mesh of it: the bound includes the mesh's, and
    /// the topology certified is that of the mesh's result, which may
    /// differ from the solid's own where parts of the result come within
    /// the mesh's bound of each other.
    ThroughMesh,
    /// Two convex parts of a Minkowski tool have faces in one plane only
    /// up to rounding (a tool of parts that share a plane, turned): their
    /// sums' faces nearly coincide, which the octree cannot tell apart,
    /// so the sum is unlikely to certify.
    NearlyCoplanarParts {
        /// The two parts (in the order of the tool's components).
        parts: [usize; 2],
    },
    /// A warning about one input of several: `input` names it (a path,
    /// `@NAME`, a scene node and its file).
    About {
        /// The input.
        input: String,
        /// What is to be known about it.
        warning: Box<Warning>,
    },
}

impl Warning {
    /// This warning, said of `input`.
    #[must_use]
    pub fn about(self, input: impl Into<String>) -> Warning {
        Warning::About {
            input: input.into(),
            warning: Box::new(self),
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::NotClosedManifold {
                boundary_edges,
                nonmanifold_edges,
                misoriented_edges,
                degenerate_triangles,
                sign,
            } => write!(
                f,
                "mesh is not a closed oriented manifold ({boundary_edges} boundary, \
                 {nonmanifold_edges} non-manifold, {misoriented_edges} misoriented edges, \
                 {degenerate_triangles} degenerate triangles): sign from the {}",
                match sign {
                    SignMethod::WindingNumber => "generalized winding number",
                    SignMethod::Pseudonormal => "pseudonormals, as requested (may be wrong)",
                }
            ),
            Warning::SelfIntersecting { pairs, example } => write!(
                f,
                "mesh self-intersects ({pairs} triangle pairs, e.g. triangles {} and {}): \
                 sign from the generalized winding number",
                example[0], example[1]
            ),
            Warning::NestedShells {
                shell,
                container,
                winding,
            } => {
                write!(f, "mesh shells do not nest as a solid's (winding number {winding} at the shell of triangle {shell}")?;
                if let Some(c) = container {
                    write!(f, ", inside the shell of triangle {c}")?;
                }
                write!(f, "): sign from the generalized winding number")
            }
            Warning::Repaired {
                merged_vertices,
                dropped_triangles,
            } => write!(
                f,
                "mesh repaired: {merged_vertices} vertices at the position of another merged, \
                 {dropped_triangles} triangles of zero area dropped"
            ),
            Warning::InsideOut => write!(
                f,
                "mesh is inside out (negative volume): its triangles were flipped"
            ),
            Warning::NotADistance => write!(
                f,
                "its field is not known to be the exact distance to its surface (a mesh's is), \
                 so the offset's level set may not be the solid grown or shrunk by the \
                 distance, and it is not certified; offset a mesh of it instead"
            ),
            Warning::ThroughMesh => write!(
                f,
                "not a mesh, so the result is computed and certified through a certified mesh \
                 of it, within half the tolerance (the bound includes the mesh's; the topology \
                 is the mesh's result's, which may differ where parts of it come closer than \
                 that)"
            ),
            Warning::NearlyCoplanarParts { parts } => write!(
                f,
                "parts {} and {} of the tool have faces in one plane only up to rounding, so \
                 their sums' faces nearly coincide and the result is unlikely to certify; give \
                 the parts where those faces are exactly planar (axis-aligned) or so that they \
                 share no plane",
                parts[0], parts[1]
            ),
            Warning::About { input, warning } => write!(f, "{input}: {warning}"),
        }
    }
}
