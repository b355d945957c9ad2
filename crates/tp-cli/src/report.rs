//! The JSON and text reports of the commands: a mesh's topology report
//! (`tp info`, and the `mesh` of every other report) and the certificate
//! of `tp extract`, `tp boolean` and `tp csg`.

use std::collections::BTreeMap;

use anyhow::Result;
use serde::Serialize;
use tp_field::{Aabb, ComponentReport, TopologyReport};
use tp_octree::{Certificate, Criterion, LeafCounts, UncertifiedCell};

/// Prints `report` as one line of JSON. It goes through a
/// [`serde_json::Value`], whose keys are sorted, so the keys come out in
/// the same order as always.
pub fn print_json(report: &impl Serialize) -> Result<()> {
    println!("{}", serde_json::to_value(report)?);
    Ok(())
}

/// A box as its two corners.
#[derive(Serialize)]
struct BoxJson {
    min: [f64; 3],
    max: [f64; 3],
}

impl From<&Aabb> for BoxJson {
    fn from(b: &Aabb) -> Self {
        BoxJson {
            min: b.min.to_array(),
            max: b.max.to_array(),
        }
    }
}

/// The JSON of a topology report (`tp info --json`); `genus` and `volume`
/// are null unless every component is closed.
#[derive(Serialize)]
pub struct MeshJson<'a> {
    file: &'a str,
    vertices: usize,
    triangles: usize,
    edges: usize,
    components: usize,
    euler: i64,
    genus: Option<u32>,
    closed: bool,
    manifold: bool,
    oriented: bool,
    volume: Option<f64>,
    signed_volume: f64,
    area: f64,
    boundary_edges: usize,
    nonmanifold_edges: usize,
    nonmanifold_vertices: usize,
    misoriented_edges: usize,
    degenerate_triangles: usize,
    duplicate_vertices: usize,
    unreferenced_vertices: usize,
    bbox_min: Option<[f64; 3]>,
    bbox_max: Option<[f64; 3]>,
    component_reports: Vec<ComponentJson>,
}

/// One component of [`MeshJson`]; `volume` is null unless it is closed.
#[derive(Serialize)]
struct ComponentJson {
    first_triangle: u32,
    triangles: usize,
    vertices: usize,
    edges: usize,
    boundary_edges: usize,
    nonmanifold_edges: usize,
    nonmanifold_vertices: usize,
    euler: i64,
    genus: Option<u32>,
    closed: bool,
    manifold: bool,
    oriented: bool,
    volume: Option<f64>,
    area: f64,
    bbox_min: [f64; 3],
    bbox_max: [f64; 3],
}

impl<'a> MeshJson<'a> {
    /// The report of the mesh named `file`.
    pub fn new(file: &'a str, r: &TopologyReport) -> Self {
        let bounds = (!r.bounds.is_empty()).then_some(&r.bounds);
        MeshJson {
            file,
            vertices: r.vertices,
            triangles: r.triangles,
            edges: r.edges,
            components: r.components.len(),
            euler: r.euler,
            genus: r.genus,
            closed: r.closed,
            manifold: r.manifold,
            oriented: r.oriented,
            volume: r.closed.then_some(r.volume),
            signed_volume: r.volume,
            area: r.area,
            boundary_edges: r.boundary_edges,
            nonmanifold_edges: r.nonmanifold_edges,
            nonmanifold_vertices: r.nonmanifold_vertices,
            misoriented_edges: r.misoriented_edges,
            degenerate_triangles: r.degenerate_triangles,
            duplicate_vertices: r.duplicate_vertices,
            unreferenced_vertices: r.unreferenced_vertices,
            bbox_min: bounds.map(|b| b.min.to_array()),
            bbox_max: bounds.map(|b| b.max.to_array()),
            component_reports: r.components.iter().map(ComponentJson::from).collect(),
        }
    }
}

impl From<&ComponentReport> for ComponentJson {
    fn from(c: &ComponentReport) -> Self {
        ComponentJson {
            first_triangle: c.first_triangle.0,
            triangles: c.triangles,
            vertices: c.vertices,
            edges: c.edges,
            boundary_edges: c.boundary_edges,
            nonmanifold_edges: c.nonmanifold_edges,
            nonmanifold_vertices: c.nonmanifold_vertices,
            euler: c.euler,
            genus: c.genus,
            closed: c.closed,
            manifold: c.manifold,
            oriented: c.oriented,
            volume: c.closed.then_some(c.volume),
            area: c.area,
            bbox_min: c.bounds.min.to_array(),
            bbox_max: c.bounds.max.to_array(),
        }
    }
}

/// The uncertified cells listed in the JSON report (all are counted).
const LISTED_CELLS: usize = 1000;

/// The JSON of a certified extraction: the certificate, the time taken
/// and the output mesh's report.
#[derive(Serialize)]
pub struct CertificateJson<'a> {
    certified: bool,
    uncertified_cells: usize,
    uncertified_by_criterion: BTreeMap<&'static str, usize>,
    uncertified: Vec<CellJson>,
    hausdorff_bound: f64,
    eps: f64,
    leaf_cells: usize,
    leaves: LeavesJson,
    depth_histogram: &'a [usize],
    max_depth: u32,
    max_depth_reached: u32,
    domain: BoxJson,
    samples: usize,
    patch_failures: usize,
    features: FeaturesJson,
    problems: &'a [String],
    /// The warnings as the user reads them.
    warnings: Vec<String>,
    seconds: f64,
    mesh: MeshJson<'a>,
}

/// An uncertified cell of [`CertificateJson`].
#[derive(Serialize)]
struct CellJson {
    min: [f64; 3],
    max: [f64; 3],
    level: u32,
    criterion: &'static str,
}

/// [`tp_octree::FeatureCounts`] in [`CertificateJson`].
#[derive(Serialize)]
struct FeaturesJson {
    vertices: usize,
    face_points: usize,
    fallbacks: usize,
}

/// [`LeafCounts`] in [`CertificateJson`].
#[derive(Serialize)]
struct LeavesJson {
    empty: usize,
    no_surface: usize,
    surface: usize,
    flat: usize,
    uncertified: usize,
}

impl<'a> CertificateJson<'a> {
    /// The report of certificate `c`, found in `seconds`, its mesh written
    /// to `file`.
    pub fn new(c: &'a Certificate, seconds: f64, file: &'a str) -> Self {
        let cell = |u: &UncertifiedCell| CellJson {
            min: u.bounds.min.to_array(),
            max: u.bounds.max.to_array(),
            level: u.level,
            criterion: u.criterion.name(),
        };
        let &LeafCounts {
            empty,
            no_surface,
            surface,
            flat,
            uncertified,
        } = &c.leaves;
        CertificateJson {
            certified: c.certified,
            uncertified_cells: c.uncertified.len(),
            uncertified_by_criterion: Criterion::ALL
                .iter()
                .map(|&k| (k.name(), c.uncertified_by(k)))
                .collect(),
            uncertified: c.uncertified.iter().take(LISTED_CELLS).map(cell).collect(),
            hausdorff_bound: c.hausdorff_bound,
            eps: c.eps,
            leaf_cells: c.leaves.total(),
            leaves: LeavesJson {
                empty,
                no_surface,
                surface,
                flat,
                uncertified,
            },
            depth_histogram: &c.depth_histogram,
            max_depth: c.max_depth,
            max_depth_reached: c.max_depth_reached,
            domain: BoxJson::from(&c.domain),
            samples: c.samples,
            patch_failures: c.patch_failures,
            features: FeaturesJson {
                vertices: c.features.vertices,
                face_points: c.features.face_points,
                fallbacks: c.features.fallbacks,
            },
            problems: &c.problems,
            warnings: c.warnings.iter().map(ToString::to_string).collect(),
            seconds,
            mesh: MeshJson::new(file, &c.topology),
        }
    }
}

/// The JSON of `tp extract --uniform` (nothing certified).
#[derive(Serialize)]
pub struct UniformJson<'a> {
    certified: bool,
    method: &'static str,
    grid: [usize; 3],
    spacing: f64,
    seconds: f64,
    mesh: MeshJson<'a>,
}

impl<'a> UniformJson<'a> {
    /// The report of a `grid` of `spacing`, extracted in `seconds`, its
    /// mesh (with report `r`) written to `file`.
    pub fn new(
        grid: [usize; 3],
        spacing: f64,
        seconds: f64,
        file: &'a str,
        r: &TopologyReport,
    ) -> Self {
        UniformJson {
            certified: false,
            method: "uniform",
            grid,
            spacing,
            seconds,
            mesh: MeshJson::new(file, r),
        }
    }
}

/// `yes` or `no`.
pub fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The report as a readable table under the input's name (the table is
/// [`TopologyReport::table`]).
pub fn table(input: &str, r: &TopologyReport, max_components: usize) -> String {
    format!("{input}\n{}", r.table(max_components))
}
