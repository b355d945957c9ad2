//! The field's samples at lattice points: the sharded maps that hold them
//! and the sampling of a level's corners.

use rayon::prelude::*;
use rustc_hash::FxHashMap;
use tp_field::{DVec3, ScalarField};

use super::classify::Classified;
use super::lattice::{morton, Corner, GroupSlot, PointKey};
use super::Octree;
use crate::criteria;

/// The field's samples by lattice point, in maps by a hash of
/// the key, so that a batch of new samples is inserted in parallel.
#[derive(Clone)]
pub(super) struct Samples {
    shards: Vec<FxHashMap<PointKey, f64>>,
}

impl Default for Samples {
    fn default() -> Self {
        Samples {
            shards: vec![FxHashMap::default(); 1 << Samples::BITS],
        }
    }
}

impl Samples {
    const BITS: u32 = 6;

    #[inline]
    fn shard(k: PointKey) -> usize {
        (k.bits().wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - Samples::BITS)) as usize
    }

    #[inline]
    pub(super) fn get(&self, k: PointKey) -> Option<f64> {
        self.shards[Samples::shard(k)].get(&k).copied()
    }

    pub(super) fn contains_key(&self, k: PointKey) -> bool {
        self.shards[Samples::shard(k)].contains_key(&k)
    }

    pub(super) fn len(&self) -> usize {
        self.shards.iter().map(FxHashMap::len).sum()
    }

    /// Inserts the derived signs of `results` ([`Octree::classify_group`]):
    /// a point not held yet gets its value; a point held keeps its value,
    /// which must have the same sign. Returns false if some sign differs.
    /// (All derived values of a point are equal when their signs are, so
    /// the order of insertion does not matter.)
    pub(super) fn insert_derived(&mut self, results: &[Classified]) -> bool {
        let n = self.shards.len();
        let buckets: Vec<Vec<Vec<(PointKey, f64)>>> = results
            .par_chunks(64)
            .map(|run| {
                let mut b = vec![Vec::with_capacity(32); n];
                for &(k, v) in run.iter().flat_map(Classified::derived) {
                    b[Samples::shard(k)].push((k, v));
                }
                b
            })
            .collect();
        self.shards
            .par_iter_mut()
            .enumerate()
            .map(|(i, map)| {
                map.reserve(buckets.iter().map(|b| b[i].len()).sum::<usize>() / 2);
                let mut agree = true;
                for &(k, v) in buckets.iter().flat_map(|b| &b[i]) {
                    let held = *map.entry(k).or_insert(v);
                    agree &= (held < 0.0) == (v < 0.0);
                }
                agree
            })
            .reduce(|| true, |a, b| a && b)
    }

    /// Removes the derived signs (the values of magnitude
    /// [`criteria::SIGN_ONLY`]).
    pub(super) fn remove_derived(&mut self) {
        self.shards
            .par_iter_mut()
            .for_each(|map| map.retain(|_, v| v.abs() != criteria::SIGN_ONLY));
    }

    /// Inserts (or overwrites) the samples of `batch`, in parallel for
    /// large batches.
    pub(super) fn insert_all(&mut self, batch: &[(PointKey, f64)]) {
        if batch.len() < 4096 {
            for &(k, v) in batch {
                self.shards[Samples::shard(k)].insert(k, v);
            }
            return;
        }
        let mut by_shard: Vec<Vec<(PointKey, f64)>> = vec![Vec::new(); self.shards.len()];
        for &(k, v) in batch {
            by_shard[Samples::shard(k)].push((k, v));
        }
        self.shards
            .par_iter_mut()
            .zip(by_shard)
            .for_each(|(map, part)| map.extend(part));
    }
}

impl Octree {
    /// Evaluates the field once at every corner of `cells` not sampled
    /// yet, in parallel, in a fixed order; `owners[i]` is the index in
    /// `fields` of the field cell `i` is evaluated with (all equal to the
    /// whole field on their cells; a corner shared by cells with different
    /// ones is evaluated with the last in `fields`).
    pub(super) fn sample_corners(
        &mut self,
        fields: &[&dyn ScalarField],
        cells: &[[u32; 3]],
        owners: &[u32],
        s: u32,
    ) {
        // The corners with their Morton codes, each run of siblings'
        // shared corners listed once (27 lattice points for eight cells),
        // then sorted by code and deduplicated: evaluated in Morton order,
        // runs of consecutive points are compact blocks, which fields with
        // coherent batches (mesh distances in packets of eight) exploit.
        let high = !(2 * s - 1);
        let keys: Vec<(u64, PointKey, u32)> = cells
            .par_chunks(1024)
            .zip(owners.par_chunks(1024))
            .flat_map_iter(|(run, ids)| {
                let mut out = Vec::with_capacity(run.len() * 4);
                let mut i = 0;
                while i < run.len() {
                    let parent = run[i].map(|x| x & high);
                    let id = ids[i];
                    let mut mask = 0u32;
                    while i < run.len() && run[i].map(|x| x & high) == parent && ids[i] == id {
                        let o: [u32; 3] = std::array::from_fn(|k| (run[i][k] - parent[k]) / s);
                        for c in Corner::ALL {
                            let d = c.offset();
                            mask |= 1
                                << GroupSlot::new([o[0] + d[0], o[1] + d[1], o[2] + d[2]]).index();
                        }
                        i += 1;
                    }
                    while mask != 0 {
                        let b = mask.trailing_zeros();
                        mask &= mask - 1;
                        let p = GroupSlot::from_index(b as usize).point(parent, s);
                        out.push((morton(p), PointKey::new(p), id));
                    }
                }
                out
            })
            .collect();
        self.sample_keys(fields, keys, s);
    }

    /// Evaluates the field at the lattice points `keys` (Morton code, key,
    /// index in `fields` of the field to use) not sampled yet, in
    /// parallel, in Morton order; a point listed with several fields is
    /// evaluated with the last in `fields`. `s` is the lattice size of the
    /// cells they are corners of.
    pub(super) fn sample_keys(
        &mut self,
        fields: &[&dyn ScalarField],
        mut keys: Vec<(u64, PointKey, u32)>,
        s: u32,
    ) {
        keys.par_sort_unstable_by_key(|k| (k.0, u32::MAX - k.2));
        keys.dedup_by_key(|k| k.0);
        let keys: Vec<(u64, PointKey, u32)> = keys
            .into_par_iter()
            .filter(|k| !self.corners.contains_key(k.1))
            .collect();
        let points: Vec<DVec3> = keys
            .par_iter()
            .map(|&(_, k, _)| self.point(k.point()))
            .collect();
        let mut values = vec![0.0; points.len()];
        // Batches of up to 256 consecutive points of one field.
        let mut batches: Vec<(u32, usize, &mut [f64])> = Vec::with_capacity(keys.len() / 256 + 1);
        let (mut rest, mut a) = (values.as_mut_slice(), 0);
        while a < keys.len() {
            let id = keys[a].2;
            let mut z = a + 1;
            while z < keys.len() && z - a < 256 && keys[z].2 == id {
                z += 1;
            }
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(z - a);
            batches.push((id, a, head));
            rest = tail;
            a = z;
        }
        batches
            .into_par_iter()
            .for_each(|(id, a, out)| fields[id as usize].values(&points[a..a + out.len()], out));
        let sampled: Vec<(PointKey, f64)> = keys
            .iter()
            .zip(values)
            .map(|(&(_, k, _), v)| (k, v))
            .collect();
        if self.below_eps(s) {
            self.deep.extend(sampled.iter().copied());
        }
        self.corners.insert_all(&sampled);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustc_hash::FxHashSet;

    /// The sharded samples hold what one map holds after the same batches
    /// (small ones inserted one by one, large ones in parallel), later
    /// values overwriting earlier ones.
    #[test]
    fn samples_hold_what_one_map_holds() {
        let mut rng = tp_field::testing::Rng::new(5);
        let (mut samples, mut map) = (Samples::default(), FxHashMap::default());
        for n in [10, 5000, 3, 20000, 4095, 4096] {
            let batch: Vec<(PointKey, f64)> = (0..n)
                .map(|_| {
                    let p = [0; 3].map(|_: u32| (rng.f64() * 64.0) as u32);
                    (PointKey::new(p), rng.f64())
                })
                .collect();
            // Within a batch keys are distinct, as the octree's are.
            let mut seen = FxHashSet::default();
            let batch: Vec<_> = batch.into_iter().filter(|e| seen.insert(e.0)).collect();
            samples.insert_all(&batch);
            map.extend(batch.iter().copied());
            assert_eq!(samples.len(), map.len());
        }
        assert!(map.iter().all(|(&k, &v)| samples.get(k) == Some(v)));
        assert!(samples.shards.iter().filter(|s| !s.is_empty()).count() > 32);
        assert_eq!(samples.get(PointKey::new([100, 0, 0])), None);
        assert!(!samples.contains_key(PointKey::new([100, 0, 0])));
    }
}
