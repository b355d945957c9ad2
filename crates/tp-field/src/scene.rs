//! Scene files: a CSG tree over primitives and meshes in JSON or TOML.
//!
//! The format is documented, node by node with examples, in
//! `docs/scene-format.md`. Nodes are externally tagged:
//!
//! ```
//! use tp_field::{scene::Scene, DVec3};
//!
//! let scene = Scene::from_json_str(r#"{"difference": [
//!     {"box": {"size": [2, 2, 2]}},
//!     {"transform": {"translate": [0, 0, 1], "node": {"cylinder": {"radius": 0.5, "height": 3}}}}
//! ]}"#, None)?;
//! let field = scene.build()?;
//! assert!(field.value(DVec3::new(0.9, 0.9, 0.0)) < 0.0);  // in the box
//! assert!(field.value(DVec3::ZERO) > 0.0);                // in the drilled hole
//! # Ok::<(), tp_field::scene::SceneError>(())
//! ```

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::{
    Capsule, Complement, Cone, Cuboid, Cylinder, Difference, Ellipsoid, Field, Intersection,
    Offset, Plane, Poly3, Polynomial, Quadric, Similarity, Sphere, Torus, Transformed, Union,
    Warning,
};

/// A rotation by `degrees` about `axis` (right-handed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotate {
    /// The axis (need not be unit length; must not be zero).
    pub axis: [f64; 3],
    /// The angle in degrees.
    pub degrees: f64,
}

/// A placement: scale first, then rotate, then translate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformNode {
    /// Translation (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translate: Option<[f64; 3]>,
    /// Rotation (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate: Option<Rotate>,
    /// Uniform scale (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// The node placed.
    pub node: Box<Node>,
}

/// A node of the scene tree. Primitives are centred at the origin, with
/// axis z where they have one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[allow(missing_docs)] // each variant is documented in docs/scene-format.md
pub enum Node {
    Sphere {
        radius: f64,
    },
    Box {
        size: [f64; 3],
    },
    Cylinder {
        radius: f64,
        height: f64,
    },
    Cone {
        radius: f64,
        height: f64,
    },
    Capsule {
        radius: f64,
        height: f64,
    },
    Torus {
        major: f64,
        minor: f64,
    },
    Ellipsoid {
        radii: [f64; 3],
    },
    Plane {
        normal: [f64; 3],
        offset: f64,
    },
    Quadric {
        a: [[f64; 3]; 3],
        #[serde(default)]
        b: [f64; 3],
        #[serde(default)]
        c: f64,
    },
    Polynomial {
        terms: Vec<[f64; 4]>,
    },
    Mesh {
        path: PathBuf,
    },
    Union(Vec<Node>),
    Intersection(Vec<Node>),
    Difference(Vec<Node>),
    Complement(Box<Node>),
    Transform(TransformNode),
    Offset {
        distance: f64,
        node: Box<Node>,
    },
}

/// What went wrong with a scene; every variant names the file (when there
/// is one) and the node path, e.g. `difference[1].transform.node`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The scene file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not valid JSON or TOML, or not a scene (unknown node, missing or
    /// unknown field, wrong type).
    #[error(
        "{}line {line}, column {column}: {message}{}",
        file_prefix(file),
        at(node)
    )]
    Syntax {
        /// The scene file, if read from one.
        file: Option<PathBuf>,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Path of the node being read, if known.
        node: String,
        /// The parser's message.
        message: String,
    },
    /// A node with impossible parameters.
    #[error("{}{node}: {message}", file_prefix(file))]
    Invalid {
        /// The scene file, if read from one.
        file: Option<PathBuf>,
        /// Path of the bad node.
        node: String,
        /// What is wrong.
        message: String,
    },
    /// A mesh node's file could not be read.
    #[error("{}{node}: {source}", file_prefix(file))]
    Mesh {
        /// The scene file, if read from one.
        file: Option<PathBuf>,
        /// Path of the mesh node.
        node: String,
        /// The reader's error (it names the mesh file).
        source: Box<crate::io::ReadError>,
    },
}

fn file_prefix(file: &Option<PathBuf>) -> String {
    file.as_ref()
        .map(|f| format!("{}: ", f.display()))
        .unwrap_or_default()
}

fn at(node: &str) -> String {
    if node.is_empty() || node == "." {
        String::new()
    } else {
        format!(" (at {node})")
    }
}

/// A parsed scene: its tree and the directory mesh paths are relative to.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The root node.
    pub root: Node,
    /// Directory that relative mesh paths start from.
    pub base_dir: PathBuf,
    /// The file it came from, if any.
    pub file: Option<PathBuf>,
}

/// How deep operations may nest in a scene (JSON, TOML; each node is two levels of
/// the parser's nesting): the limits of serde_json (128) and of the TOML
/// parser's inline tables, which keep deep input from overflowing the
/// stack. A long chain of unions is one `union` node with many children.
pub const MAX_NESTING: (usize, usize) = (62, 39);

/// A parser's message and node path, said plainly when the input nests too
/// deep: the limit, the advice, and only the start of the path.
fn plain_syntax(message: String, node: String, toml: bool) -> (String, String) {
    let deep =
        message.contains("recursion limit exceeded") || message.contains("max recursion depth");
    if !deep {
        return (message, node);
    }
    let limit = if toml { MAX_NESTING.1 } else { MAX_NESTING.0 };
    let format = if toml { "TOML" } else { "JSON" };
    let short: Vec<&str> = node.split('.').take(3).collect();
    let node = if short.len() < node.split('.').count() {
        format!("{}...", short.join("."))
    } else {
        node
    };
    (
        format!(
            "the scene nests operations deeper than {limit} levels, the limit for {format} scenes; \
             union and intersection take any number of children, so write a long chain \
             of them as one node"
        ),
        node,
    )
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

impl Scene {
    /// Reads a scene file: `.toml` as TOML, anything else as JSON.
    ///
    /// # Errors
    /// [`SceneError::Io`] or [`SceneError::Syntax`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_owned(),
            source,
        })?;
        let toml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        let mut scene = if toml {
            Self::from_toml_str(&text, Some(path))?
        } else {
            Self::from_json_str(&text, Some(path))?
        };
        scene.base_dir = path.parent().map(Path::to_owned).unwrap_or_default();
        Ok(scene)
    }

    /// Parses JSON; `file` only labels errors and sets the mesh directory.
    ///
    /// # Errors
    /// [`SceneError::Syntax`] with line, column and node path.
    pub fn from_json_str(text: &str, file: Option<&Path>) -> Result<Scene, SceneError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let root: Node = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let node = e.path().to_string();
            let inner = e.into_inner();
            let (message, node) = plain_syntax(inner.to_string(), node, false);
            SceneError::Syntax {
                file: file.map(Path::to_owned),
                line: inner.line(),
                column: inner.column().max(1),
                node,
                message,
            }
        })?;
        de.end().map_err(|inner| SceneError::Syntax {
            file: file.map(Path::to_owned),
            line: inner.line(),
            column: inner.column().max(1),
            node: String::new(),
            message: inner.to_string(),
        })?;
        Ok(Self::new(root, file))
    }

    /// Parses TOML; `file` only labels errors and sets the mesh directory.
    ///
    /// # Errors
    /// [`SceneError::Syntax`] with line, column and node path.
    pub fn from_toml_str(text: &str, file: Option<&Path>) -> Result<Scene, SceneError> {
        let syntax = |e: toml::de::Error, node: String| {
            let (line, column) = e.span().map_or((1, 1), |s| line_col(text, s.start));
            let (message, node) = plain_syntax(e.message().to_string(), node, true);
            SceneError::Syntax {
                file: file.map(Path::to_owned),
                line,
                column,
                node,
                message,
            }
        };
        let de = toml::Deserializer::parse(text).map_err(|e| syntax(e, String::new()))?;
        let root: Node = serde_path_to_error::deserialize(de).map_err(|e| {
            let node = e.path().to_string();
            syntax(e.into_inner(), node)
        })?;
        Ok(Self::new(root, file))
    }

    fn new(root: Node, file: Option<&Path>) -> Scene {
        Scene {
            root,
            base_dir: file
                .and_then(Path::parent)
                .map(Path::to_owned)
                .unwrap_or_default(),
            file: file.map(Path::to_owned),
        }
    }

    /// Checks every node's parameters and builds the field.
    ///
    /// # Errors
    /// [`SceneError::Invalid`] naming the first bad node, or an error from a
    /// mesh node.
    pub fn build(&self) -> Result<Field, SceneError> {
        self.build_with_warnings().map(|(field, _)| field)
    }

    /// [`Scene::build`], also returning the warnings of its mesh nodes
    /// (meshes that are not closed oriented manifolds, or self-intersect,
    /// get the winding-number sign), each prefixed with the node path and
    /// the mesh file.
    ///
    /// # Errors
    /// As [`Scene::build`].
    pub fn build_with_warnings(&self) -> Result<(Field, Vec<Warning>), SceneError> {
        let warnings = std::cell::RefCell::new(Vec::new());
        let field = self.build_node(&self.root, "", &warnings)?;
        Ok((field, warnings.into_inner()))
    }

    fn invalid(&self, node: &str, message: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            file: self.file.clone(),
            node: node.to_owned(),
            message: message.into(),
        }
    }

    fn positive(&self, node: &str, name: &str, x: f64) -> Result<f64, SceneError> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(node, format!("{name} must be finite and positive, got {x}")))
        }
    }

    fn finite(&self, node: &str, name: &str, v: &[f64]) -> Result<(), SceneError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(self.invalid(node, format!("{name} must be finite")))
        }
    }

    fn build_node(
        &self,
        node: &Node,
        path: &str,
        warn: &std::cell::RefCell<Vec<Warning>>,
    ) -> Result<Field, SceneError> {
        let join = |name: &str| {
            if path.is_empty() {
                name.to_owned()
            } else {
                format!("{path}.{name}")
            }
        };
        let children = |name: &str, nodes: &[Node]| -> Result<Vec<Field>, SceneError> {
            let here = join(name);
            if nodes.is_empty() {
                return Err(self.invalid(&here, "needs at least one operand"));
            }
            nodes
                .iter()
                .enumerate()
                .map(|(i, n)| self.build_node(n, &format!("{here}[{i}]"), warn))
                .collect()
        };
        Ok(match node {
            Node::Sphere { radius } => {
                let p = join("sphere");
                Arc::new(Sphere {
                    radius: self.positive(&p, "radius", *radius)?,
                })
            }
            Node::Box { size } => {
                let p = join("box");
                for (k, s) in size.iter().enumerate() {
                    self.positive(&p, ["size[0]", "size[1]", "size[2]"][k], *s)?;
                }
                Arc::new(Cuboid {
                    size: DVec3::from_array(*size),
                })
            }
            Node::Cylinder { radius, height } => {
                let p = join("cylinder");
                Arc::new(Cylinder {
                    radius: self.positive(&p, "radius", *radius)?,
                    height: self.positive(&p, "height", *height)?,
                })
            }
            Node::Cone { radius, height } => {
                let p = join("cone");
                Arc::new(Cone {
                    radius: self.positive(&p, "radius", *radius)?,
                    height: self.positive(&p, "height", *height)?,
                })
            }
            Node::Capsule { radius, height } => {
                let p = join("capsule");
                let radius = self.positive(&p, "radius", *radius)?;
                if !(height.is_finite() && *height >= 0.0) {
                    return Err(self.invalid(
                        &p,
                        format!("height must be finite and non-negative, got {height}"),
                    ));
                }
                // Between a ball (height 0) and a capsule there is a range
                // where the two caps are too close for any test to tell
                // apart: refused, not silently uncertifiable.
                if *height > 0.0 && *height < 1e-9 * radius {
                    return Err(self.invalid(
                        &p,
                        format!(
                            "height {height} is below 1e-9 of the radius {radius}: \
                             use height 0 (a ball) or a sphere"
                        ),
                    ));
                }
                Arc::new(Capsule {
                    radius,
                    height: *height,
                })
            }
            Node::Torus { major, minor } => {
                let p = join("torus");
                Arc::new(Torus {
                    major: self.positive(&p, "major", *major)?,
                    minor: self.positive(&p, "minor", *minor)?,
                })
            }
            Node::Ellipsoid { radii } => {
                let p = join("ellipsoid");
                for r in radii {
                    self.positive(&p, "radii", *r)?;
                }
                Arc::new(Ellipsoid {
                    radii: DVec3::from_array(*radii),
                })
            }
            Node::Plane { normal, offset } => {
                let p = join("plane");
                self.finite(&p, "normal", normal)?;
                self.finite(&p, "offset", &[*offset])?;
                let n = DVec3::from_array(*normal);
                if !(n.length() > 0.0 && n.length().is_finite()) {
                    return Err(self.invalid(&p, "normal must not be zero"));
                }
                Arc::new(Plane {
                    normal: n,
                    offset: *offset,
                })
            }
            Node::Quadric { a, b, c } => {
                let p = join("quadric");
                self.finite(&p, "a", a.as_flattened())?;
                self.finite(&p, "b", b)?;
                self.finite(&p, "c", &[*c])?;
                Arc::new(Quadric::new(*a, DVec3::from_array(*b), *c))
            }
            Node::Polynomial { terms } => {
                let p = join("polynomial");
                let mut t = Vec::with_capacity(terms.len());
                for (i, [c, ex, ey, ez]) in terms.iter().enumerate() {
                    let e = [*ex, *ey, *ez];
                    if !e.iter().all(|x| *x >= 0.0 && x.fract() == 0.0 && *x <= 4.0) {
                        return Err(self.invalid(
                            &p,
                            format!("terms[{i}]: exponents must be whole numbers 0..=4"),
                        ));
                    }
                    t.push((*c, e.map(|x| x as u32)));
                }
                let poly = Poly3::new(t).map_err(|e| self.invalid(&p, e.to_string()))?;
                Arc::new(Polynomial { poly })
            }
            Node::Mesh { path: file } => return self.mesh(&join("mesh"), file, warn),
            Node::Union(nodes) => Arc::new(
                Union::new(children("union", nodes)?)
                    .map_err(|e| self.invalid(path, e.to_string()))?,
            ),
            Node::Intersection(nodes) => Arc::new(
                Intersection::new(children("intersection", nodes)?)
                    .map_err(|e| self.invalid(path, e.to_string()))?,
            ),
            Node::Difference(nodes) => {
                let mut c = children("difference", nodes)?;
                let first = c.remove(0);
                Arc::new(Difference::new(first, c).map_err(|e| self.invalid(path, e.to_string()))?)
            }
            Node::Complement(n) => Arc::new(Complement {
                node: self.build_node(n, &join("complement"), warn)?,
            }),
            Node::Transform(t) => {
                let p = join("transform");
                let mut sim = Similarity::default();
                if let Some(v) = t.translate {
                    self.finite(&p, "translate", &v)?;
                    sim.translation = DVec3::from_array(v);
                }
                if let Some(r) = &t.rotate {
                    self.finite(&p, "rotate", &[r.axis[0], r.axis[1], r.axis[2], r.degrees])?;
                    let axis = DVec3::from_array(r.axis);
                    if axis.length() <= 0.0 || axis.length().is_nan() {
                        return Err(self.invalid(&p, "rotate.axis must not be zero"));
                    }
                    sim.rotation = DQuat::from_axis_angle(axis.normalize(), r.degrees.to_radians());
                }
                if let Some(s) = t.scale {
                    sim.scale = self.positive(&p, "scale", s)?;
                }
                let child = self.build_node(&t.node, &format!("{p}.node"), warn)?;
                Arc::new(Transformed::new(child, sim).map_err(|e| self.invalid(&p, e.to_string()))?)
            }
            Node::Offset { distance, node } => {
                let p = join("offset");
                self.finite(&p, "distance", &[*distance])?;
                Arc::new(Offset {
                    node: self.build_node(node, &format!("{p}.node"), warn)?,
                    distance: *distance,
                })
            }
        })
    }

    fn mesh(
        &self,
        node: &str,
        file: &Path,
        warn: &std::cell::RefCell<Vec<Warning>>,
    ) -> Result<Field, SceneError> {
        let full = self.base_dir.join(file);
        let mesh = crate::io::read_mesh(&full).map_err(|source| SceneError::Mesh {
            file: self.file.clone(),
            node: node.to_owned(),
            source: Box::new(source),
        })?;
        let sdf = crate::MeshSdf::new(&mesh)
            .map_err(|e| self.invalid(node, format!("{}: {e}", full.display())))?;
        if let Some(w) = sdf.warning() {
            let at = if node.is_empty() { "mesh" } else { node };
            warn.borrow_mut()
                .push(w.clone().about(format!("{at} ({})", full.display())));
        }
        Ok(Arc::new(sdf))
    }
}
