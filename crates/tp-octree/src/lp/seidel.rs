//! Seidel's randomized incremental algorithm for the margin LP, on a
//! rescaled copy of the problem (see the module docs of [`crate::lp`] for
//! its tolerances).

use super::{LpError, MarginStatus, MAX_ABS, MIN_NORMAL};

/// Feasibility tolerance in the rescaled units (box half-extent 1).
const TOL: f64 = 1e-13;

/// Relative cancellation threshold used when eliminating a variable.
const CANCEL: f64 = 1e-12;

/// Maximum number of LP variables (3 coordinates and the margin).
const MAXV: usize = 4;

/// Dimension-independent result (unused coordinates are 0).
#[derive(Clone, Copy, Debug)]
pub(super) struct Solution {
    pub(super) point: [f64; 3],
    pub(super) delta: f64,
    pub(super) status: MarginStatus,
    pub(super) ignored: usize,
}

/// A constraint `g . y <= h` of the internal LP (first `k` entries used).
#[derive(Clone, Copy, Debug)]
struct Row {
    g: [f64; MAXV],
    h: f64,
}

/// Lexicographic objectives: maximize `obj[0] . y`, then `obj[1] . y`, ...
/// A full basis makes the optimum unique, which Seidel's algorithm needs.
type Objectives = [[f64; MAXV]; MAXV];

fn in_range(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_ABS
}

/// Validates, rescales, solves and recomputes the margin for `d` in {2, 3}.
pub(super) fn solve_margin(
    d: usize,
    n: usize,
    fetch: impl Fn(usize) -> ([f64; 3], f64),
    lo: [f64; 3],
    hi: [f64; 3],
) -> Result<Solution, LpError> {
    for axis in 0..d {
        if !in_range(lo[axis]) || !in_range(hi[axis]) {
            return Err(LpError::BoxOutOfRange { axis });
        }
        if lo[axis] > hi[axis] {
            return Err(LpError::InvertedBox {
                axis,
                lo: lo[axis],
                hi: hi[axis],
            });
        }
    }
    for index in 0..n {
        let (a, b) = fetch(index);
        if !in_range(b) || a[..d].iter().any(|&v| !in_range(v)) {
            return Err(LpError::ConstraintOutOfRange { index });
        }
    }

    // Rescale: x = c + s * x', box [-r, r] with max r = 1.
    let mut c = [0.0; 3];
    let mut r = [0.0; 3];
    for q in 0..d {
        c[q] = 0.5 * lo[q] + 0.5 * hi[q];
        r[q] = (0.5 * hi[q] - 0.5 * lo[q]).max(0.0);
    }
    let s = r[..d].iter().fold(0.0f64, |m, &v| m.max(v)).max(MIN_NORMAL);
    for rq in &mut r[..d] {
        *rq = (*rq / s).min(1.0);
    }

    let k = d + 1; // variables: x'_0 .. x'_{d-1}, margin delta' at index d
    let mut rows: Vec<Row> = Vec::with_capacity(k * (n + 2 * k));
    let mut ignored = 0;
    let (mut min_hi, mut min_lo) = (f64::INFINITY, f64::INFINITY);
    for i in 0..n {
        let (a, b) = fetch(i);
        let m = a[..d].iter().fold(0.0f64, |m, &v| m.max(v.abs()));
        if m < MIN_NORMAL {
            ignored += 1;
            continue;
        }
        let mut u = [0.0; 3];
        for q in 0..d {
            u[q] = a[q] / m;
        }
        let len = u[..d].iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut g = [0.0; MAXV];
        let mut h = b / m / len;
        let mut spread = 0.0;
        for q in 0..d {
            g[q] = u[q] / len;
            h -= g[q] * c[q];
            spread += g[q].abs() * r[q];
        }
        h /= s;
        g[d] = 1.0;
        // Over the box, the margin this constraint allows is in
        // [h - spread, h + spread].
        min_hi = min_hi.min(h + spread);
        min_lo = min_lo.min(h - spread);
        rows.push(Row { g, h });
    }

    if rows.is_empty() {
        return Ok(Solution {
            point: c,
            delta: f64::INFINITY,
            status: MarginStatus::Unconstrained,
            ignored,
        });
    }

    // The optimal margin lies in [min_lo, min_hi]; widen by 1 so that neither
    // window bound is ever binding, and recentre the margin axis on it.
    let dmid = 0.5 * (min_lo + min_hi);
    let dhalf = 0.5 * (min_hi - min_lo) + 1.0;
    for row in &mut rows {
        row.h -= dmid;
    }
    let mut blo = [0.0; MAXV];
    let mut bhi = [0.0; MAXV];
    for q in 0..d {
        blo[q] = -r[q];
        bhi[q] = r[q];
    }
    blo[d] = -dhalf;
    bhi[d] = dhalf;

    // Maximize the margin, then x'_0, x'_1, ... to make the optimum unique.
    let mut obj: Objectives = [[0.0; MAXV]; MAXV];
    obj[0][d] = 1.0;
    for q in 0..d {
        obj[q + 1][q] = 1.0;
    }

    shuffle(&mut rows);
    let end = rows.len();
    let y = seidel(k, &mut rows, 0, end, &blo, &bhi, &obj);

    let mut point = c;
    let finite = y[..d].iter().all(|v| v.is_finite());
    if finite {
        for q in 0..d {
            point[q] = (c[q] + s * y[q]).max(lo[q]).min(hi[q]);
        }
    }

    // Recompute the margin from the caller's constraints.
    let mut delta = f64::INFINITY;
    for i in 0..n {
        let (a, b) = fetch(i);
        if a[..d].iter().all(|v| v.abs() < MIN_NORMAL) {
            continue;
        }
        let mut dot = 0.0;
        let mut len2 = 0.0;
        for q in 0..d {
            dot += a[q] * point[q];
            len2 += a[q] * a[q];
        }
        delta = delta.min((b - dot) / len2.sqrt());
    }
    let status = if delta >= 0.0 {
        MarginStatus::Feasible
    } else {
        MarginStatus::Infeasible
    };
    Ok(Solution {
        point,
        delta,
        status,
        ignored,
    })
}

/// Fisher-Yates with SplitMix64, seeded by a constant and the row count.
fn shuffle(rows: &mut [Row]) {
    let mut state =
        0x9E37_79B9_7F4A_7C15u64 ^ (rows.len() as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    for i in (1..rows.len()).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        rows.swap(i, j);
    }
}

fn dot(k: usize, a: &[f64; MAXV], b: &[f64; MAXV]) -> f64 {
    (0..k).map(|q| a[q] * b[q]).sum()
}

/// `x - f * y`, snapped to zero when it is within cancellation noise.
fn cancel(x: f64, fy: f64) -> f64 {
    let v = x - fy;
    if v.abs() <= CANCEL * (x.abs() + fy.abs()) {
        0.0
    } else {
        v
    }
}

/// Removes entry `p` of the first `k` entries.
fn drop_index(a: &[f64; MAXV], p: usize, k: usize) -> [f64; MAXV] {
    let mut out = [0.0; MAXV];
    let mut j = 0;
    for (q, &v) in a.iter().enumerate().take(k) {
        if q != p {
            out[j] = v;
            j += 1;
        }
    }
    out
}

/// `a - f * pivot` without entry `p` (of the first `k`), with cancellation
/// noise snapped to zero.
fn eliminate(a: &[f64; MAXV], f: f64, pivot: &[f64; MAXV], p: usize, k: usize) -> [f64; MAXV] {
    let mut out = [0.0; MAXV];
    let mut j = 0;
    for (q, (&x, &y)) in a.iter().zip(pivot).enumerate().take(k) {
        if q != p {
            out[j] = cancel(x, f * y);
            j += 1;
        }
    }
    out
}

/// Restricts `row` to the plane `pivot.g . y = pivot.h` by eliminating
/// `y_p`. The restricted row's slack equals the original row's slack at the
/// lifted point, so tolerances keep their meaning at every level.
fn reduce(row: &Row, pivot: &Row, p: usize, k: usize) -> Row {
    let f = row.g[p] / pivot.g[p];
    Row {
        g: eliminate(&row.g, f, &pivot.g, p, k),
        h: row.h - f * pivot.h,
    }
}

/// Lifts a point of the restricted problem back onto the pivot plane.
fn lift(w: &[f64; MAXV], pivot: &Row, p: usize, k: usize) -> [f64; MAXV] {
    let mut v = [0.0; MAXV];
    let mut j = 0;
    let mut rest = pivot.h;
    for (q, (vq, &gq)) in v.iter_mut().zip(&pivot.g).enumerate().take(k) {
        if q != p {
            *vq = w[j];
            rest -= gq * w[j];
            j += 1;
        }
    }
    v[p] = rest / pivot.g[p];
    v
}

/// The lexicographically best vertex of the box (the box is separable, so
/// each coordinate follows the first objective that cares about it).
fn box_vertex(k: usize, lo: &[f64; MAXV], hi: &[f64; MAXV], obj: &Objectives) -> [f64; MAXV] {
    let mut v = [0.0; MAXV];
    for q in 0..k {
        v[q] = match obj.iter().map(|o| o[q]).find(|&c| c != 0.0) {
            Some(c) if c > 0.0 => hi[q],
            Some(_) => lo[q],
            None => 0.5 * (lo[q] + hi[q]),
        };
    }
    v
}

/// Seidel's algorithm on `rows[start..end]` within the box `[lo, hi]` of
/// the first `k` variables. Rows pushed past `end` are scratch for the
/// recursion and are removed again before returning.
fn seidel(
    k: usize,
    rows: &mut Vec<Row>,
    start: usize,
    end: usize,
    lo: &[f64; MAXV],
    hi: &[f64; MAXV],
    obj: &Objectives,
) -> [f64; MAXV] {
    if k == 1 {
        return solve_1d(&rows[start..end], lo[0], hi[0], obj);
    }
    let mut v = box_vertex(k, lo, hi, obj);
    for i in start..end {
        let row = rows[i];
        if dot(k, &row.g, &v) - row.h <= TOL {
            continue;
        }
        // A row that no point of the box satisfies can only come from
        // rounding in a subproblem (the top problem is always feasible):
        // skip it rather than project onto a meaningless plane.
        let mut best = -row.h;
        for q in 0..k {
            best += (row.g[q] * lo[q]).min(row.g[q] * hi[q]);
        }
        if best > TOL {
            continue;
        }
        // The new optimum lies on this row's plane: eliminate the variable
        // with the largest coefficient and solve on the plane.
        let mut p = 0;
        for q in 1..k {
            if row.g[q].abs() > row.g[p].abs() {
                p = q;
            }
        }
        rows.truncate(end);
        let mut e = [0.0; MAXV];
        e[p] = 1.0;
        rows.push(reduce(&Row { g: e, h: hi[p] }, &row, p, k));
        e[p] = -1.0;
        rows.push(reduce(&Row { g: e, h: -lo[p] }, &row, p, k));
        for m in start..i {
            let earlier = rows[m];
            rows.push(reduce(&earlier, &row, p, k));
        }
        let mut sub_obj: Objectives = [[0.0; MAXV]; MAXV];
        for (o, so) in obj.iter().zip(sub_obj.iter_mut()) {
            *so = eliminate(o, o[p] / row.g[p], &row.g, p, k);
        }
        let sub_end = rows.len();
        let w = seidel(
            k - 1,
            rows,
            end,
            sub_end,
            &drop_index(lo, p, k),
            &drop_index(hi, p, k),
            &sub_obj,
        );
        rows.truncate(end);
        v = lift(&w, &row, p, k);
    }
    v
}

/// The one-variable base case: intersect the intervals, then follow the
/// first objective with a nonzero coefficient. An empty intersection (only
/// possible through rounding) falls back to its midpoint, clamped to the box.
fn solve_1d(rows: &[Row], lo: f64, hi: f64, obj: &Objectives) -> [f64; MAXV] {
    let (mut l, mut u) = (lo, hi);
    for row in rows {
        let g = row.g[0];
        if g > 0.0 {
            u = u.min(row.h / g);
        } else if g < 0.0 {
            l = l.max(row.h / g);
        }
    }
    let t = if l <= u {
        match obj.iter().map(|o| o[0]).find(|&c| c != 0.0) {
            Some(c) if c > 0.0 => u,
            Some(_) => l,
            None => 0.5 * (l + u),
        }
    } else {
        match (l.is_finite(), u.is_finite()) {
            (true, true) => 0.5 * (l + u),
            (true, false) => l,
            (false, true) => u,
            (false, false) => 0.5 * (lo + hi),
        }
        .max(lo)
        .min(hi)
    };
    let mut v = [0.0; MAXV];
    v[0] = t;
    v
}

#[cfg(test)]
mod tests;
