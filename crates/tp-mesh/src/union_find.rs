//! Disjoint sets over `0..n` whose representative is always the smallest
//! member, so that results do not depend on the order of the unions: the
//! [`UnionFind`] type, and [`find`] and [`union`] on a caller's own parent
//! array (a fixed-size `[u8; N]` in a hot loop, with no allocation).

/// An index type of a parent array: `u8`, `u16` or `u32`.
pub trait SetIndex: Copy + Ord {
    /// The index as `usize`.
    fn at(self) -> usize;
}

macro_rules! set_index {
    ($($t:ty),*) => {$(
        impl SetIndex for $t {
            #[inline]
            fn at(self) -> usize {
                self as usize
            }
        }
    )*};
}
set_index!(u8, u16, u32);

/// The smallest element of `x`'s class in the parent array `parent` (each
/// element's parent, a root its own), halving the paths it walks.
#[inline]
pub fn find<T: SetIndex>(parent: &mut [T], mut x: T) -> T {
    while parent[x.at()] != x {
        let p = parent[x.at()];
        parent[x.at()] = parent[p.at()];
        x = p;
    }
    x
}

/// Joins the classes of `a` and `b` in `parent` under the smaller root;
/// returns whether they were apart.
#[inline]
pub fn union<T: SetIndex>(parent: &mut [T], a: T, b: T) -> bool {
    let (ra, rb) = (find(parent, a), find(parent, b));
    match ra.cmp(&rb) {
        std::cmp::Ordering::Less => parent[rb.at()] = ra,
        std::cmp::Ordering::Greater => parent[ra.at()] = rb,
        std::cmp::Ordering::Equal => return false,
    }
    true
}

/// Union-find with path halving; the root of every class is its smallest
/// element.
///
/// ```
/// use tp_mesh::UnionFind;
///
/// let mut sets = UnionFind::new(5);
/// sets.union(3, 1);
/// sets.union(4, 3);
/// assert_eq!((sets.find(4), sets.find(2)), (1, 2));
/// ```
#[derive(Clone, Debug, Default)]
pub struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    /// `n` singletons.
    #[must_use]
    pub fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
        }
    }

    /// Makes it `n` singletons again, keeping the buffer.
    pub fn reset(&mut self, n: usize) {
        self.parent.clear();
        self.parent.extend(0..n as u32);
    }

    /// The number of elements.
    #[must_use]
    pub fn len(&self) -> usize {
        self.parent.len()
    }

    /// Whether there are no elements.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// The smallest element of `x`'s class.
    pub fn find(&mut self, x: u32) -> u32 {
        find(&mut self.parent, x)
    }

    /// Joins the classes of `a` and `b`; returns whether they were apart.
    pub fn union(&mut self, a: u32, b: u32) -> bool {
        union(&mut self.parent, a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_are_the_smallest_members_whatever_the_order() {
        // Brute force: classes as sets, merged by hand.
        let pairs = [(7u32, 2u32), (5, 9), (2, 9), (0, 0), (8, 6), (6, 3)];
        let mut sets = UnionFind::new(10);
        let mut class: Vec<u32> = (0..10).collect();
        for &(a, b) in &pairs {
            let (ca, cb) = (class[a as usize], class[b as usize]);
            let merged = sets.union(a, b);
            assert_eq!(merged, ca != cb);
            let lo = ca.min(cb);
            for c in &mut class {
                if *c == ca || *c == cb {
                    *c = lo;
                }
            }
        }
        for x in 0..10 {
            let smallest = (0..10).find(|&y| class[y as usize] == class[x as usize]);
            assert_eq!(Some(sets.find(x)), smallest);
        }
        sets.reset(3);
        assert_eq!((sets.len(), sets.find(2)), (3, 2));
        // The same on a caller's byte array.
        let mut parent: [u8; 10] = std::array::from_fn(|i| i as u8);
        for &(a, b) in &pairs {
            union(&mut parent, a as u8, b as u8);
        }
        for x in 0..10u8 {
            let smallest = (0..10).find(|&y| class[y as usize] == class[x as usize]);
            assert_eq!(Some(u32::from(find(&mut parent, x))), smallest);
        }
    }
}
