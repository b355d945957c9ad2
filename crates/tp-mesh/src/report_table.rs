//! The topology report as a readable table (what `tp info` prints).

use std::fmt;

use crate::{Sig, TopologyReport};

/// A [`TopologyReport`] shown as an aligned table of its counts, then one
/// row per component (at most `max_components`) when there are several.
///
/// ```
/// use tp_mesh::shapes;
///
/// let text = shapes::two_cubes().report().table(10).to_string();
/// assert!(text.contains("components            2"));
/// assert!(text.contains("genus                 0"));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ReportTable<'a> {
    report: &'a TopologyReport,
    max_components: usize,
}

impl TopologyReport {
    /// The report as a table listing at most `max_components` components.
    #[must_use]
    pub fn table(&self, max_components: usize) -> ReportTable<'_> {
        ReportTable {
            report: self,
            max_components,
        }
    }
}

/// The table of [`TopologyReport::table`] with up to 12 component rows.
impl fmt::Display for TopologyReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.table(12).fmt(f)
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

impl fmt::Display for ReportTable<'_> {
    fn fmt(&self, s: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (r, max_components) = (self.report, self.max_components);
        let genus = r.genus.map_or_else(|| "-".to_string(), |g| g.to_string());
        let row = |s: &mut fmt::Formatter<'_>, k: &str, v: String| writeln!(s, "  {k:<22}{v}");
        row(
            s,
            "vertices",
            format!(
                "{} (unreferenced {}, duplicate {})",
                r.vertices, r.unreferenced_vertices, r.duplicate_vertices
            ),
        )?;
        row(
            s,
            "triangles",
            format!("{} (degenerate {})", r.triangles, r.degenerate_triangles),
        )?;
        row(
            s,
            "edges",
            format!(
                "{} (boundary {}, non-manifold {}, misoriented {})",
                r.edges, r.boundary_edges, r.nonmanifold_edges, r.misoriented_edges
            ),
        )?;
        row(
            s,
            "non-manifold vertices",
            r.nonmanifold_vertices.to_string(),
        )?;
        row(s, "components", r.components.len().to_string())?;
        row(s, "euler characteristic", r.euler.to_string())?;
        row(s, "genus", genus)?;
        row(s, "closed", yes(r.closed).into())?;
        row(s, "manifold", yes(r.manifold).into())?;
        row(s, "oriented", yes(r.oriented).into())?;
        row(
            s,
            "volume",
            if r.closed {
                Sig(r.volume).to_string()
            } else {
                format!("- (open; signed sum {})", Sig(r.volume))
            },
        )?;
        row(s, "area", Sig(r.area).to_string())?;
        if !r.bounds.is_empty() {
            let (a, b) = (r.bounds.min, r.bounds.max);
            row(
                s,
                "bounds",
                format!(
                    "[{}, {}, {}] .. [{}, {}, {}]",
                    Sig(a.x),
                    Sig(a.y),
                    Sig(a.z),
                    Sig(b.x),
                    Sig(b.y),
                    Sig(b.z)
                ),
            )?;
        }
        if r.components.len() > 1 {
            writeln!(
                s,
                "  {:>9} {:>10} {:>9} {:>7} {:>6} {:>7} {:>9} {:>14}",
                "component",
                "triangles",
                "vertices",
                "euler",
                "genus",
                "closed",
                "manifold",
                "volume"
            )?;
            for (i, c) in r.components.iter().enumerate().take(max_components) {
                let g = c.genus.map_or_else(|| "-".to_string(), |g| g.to_string());
                let v = if c.closed {
                    Sig(c.volume).to_string()
                } else {
                    "-".into()
                };
                writeln!(
                    s,
                    "  {i:>9} {:>10} {:>9} {:>7} {g:>6} {:>7} {:>9} {v:>14}",
                    c.triangles,
                    c.vertices,
                    c.euler,
                    yes(c.closed),
                    yes(c.manifold)
                )?;
            }
            if r.components.len() > max_components {
                writeln!(
                    s,
                    "  ... {} more components (--max-components N)",
                    r.components.len() - max_components
                )?;
            }
        }
        Ok(())
    }
}
