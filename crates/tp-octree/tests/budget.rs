//! The cap on refinement below failing cells works per unresolved region:
//! a region that fails at every level (a near contact over a whole face)
//! is stopped and reported, and the other regions still refine until they
//! certify.

mod common;

use common::{ball, rotated_box};
use tp_field::{DQuat, DVec3, Union};
use tp_octree::{extract, Eps, Options};

#[test]
fn a_runaway_region_does_not_stop_the_others() {
    // Two unit cubes 1e-12 apart: E fails across their facing sides at
    // every level (the gap is below what the cells can resolve), so that
    // region grows fourfold per level until the cap stops it.
    let runaway = [
        rotated_box(DVec3::ZERO, DVec3::ONE, DQuat::IDENTITY),
        rotated_box(
            DVec3::new(1.0 + 1e-12, 0.0, 0.0),
            DVec3::ONE,
            DQuat::IDENTITY,
        ),
    ];
    // Two balls 2e-6 apart, resolved some levels below the eps level.
    let balls = [
        ball(DVec3::new(0.0, 2.5, 0.0), 0.5),
        ball(DVec3::new(1.000_002, 2.5, 0.0), 0.5),
    ];
    let options = Options {
        eps: Eps::Relative(1.0 / 64.0),
        ..Options::default()
    };
    let f = Union::new([runaway.clone(), balls.clone()].concat()).unwrap();
    let out = extract(&f, &options).unwrap();
    let cert = &out.certificate;
    assert!(!cert.certified);
    assert!(cert.leaves.uncertified > 10_000, "{:?}", cert.leaves);
    // Every uncertified cell is at the cubes' contact...
    for c in &cert.uncertified {
        let m = c.bounds.center();
        assert!((m.x - 0.5).abs() < 0.01 && m.y < 1.0, "{c:?}");
    }
    // ...and the balls came out as two spheres.
    let near_balls: Vec<_> = cert
        .topology
        .components
        .iter()
        .filter(|c| c.bounds.min.y > 1.5)
        .collect();
    assert_eq!(near_balls.len(), 2, "{:?}", cert.topology.components);
    assert!(near_balls.iter().all(|c| c.genus == Some(0) && c.closed));
    // The balls alone certify with cells below the eps level, deeper than
    // the level where the cap stops the runaway region: without regions,
    // their failing cells there would have been reported too.
    let alone = extract(&Union::new(balls.to_vec()).unwrap(), &options).unwrap();
    assert!(alone.certificate.certified);
    let deepest = |h: &[usize]| h.iter().rposition(|&n| n > 0).unwrap();
    let stopped_at = cert.uncertified.iter().map(|c| c.level).max().unwrap() as usize;
    assert!(deepest(&cert.depth_histogram) > stopped_at);
}

/// A memory budget stops a build that would pass it with
/// [`OctreeError::MemoryBudget`], not as a user's cancel; the same build
/// without the budget goes on (checked on a coarser eps, to stay quick).
#[test]
fn a_memory_budget_stops_the_build() {
    use tp_field::exec::Exec;
    use tp_octree::{Octree, OctreeError};
    let f = ball(DVec3::ZERO, 1.0);
    let Some(now) = tp_field::memory::resident_bytes() else {
        eprintln!("skipped: no resident size on this system");
        return;
    };
    // A ball at 1/20000 needs over 10^8 cells, gigabytes: 64 MiB more than
    // the process holds now is far too little.
    let options = Options {
        eps: Eps::Relative(1.0 / 20_000.0),
        max_cells: usize::MAX,
        exec: Exec::new().with_memory_budget(now + (64 << 20)),
        ..Options::default()
    };
    match Octree::build(&f, &options) {
        Err(OctreeError::MemoryBudget(m)) => {
            assert_eq!(m.budget, now + (64 << 20));
            assert!(m.used > m.budget);
        }
        other => panic!("{:?}", other.map(|t| t.leaves().len())),
    }
    assert!(!options.exec.cancel_token().is_cancelled());
    let fits = Options {
        eps: Eps::Relative(1.0 / 64.0),
        exec: Exec::new().with_memory_budget(now + (64 << 20)),
        ..Options::default()
    };
    assert!(extract(&f, &fits).unwrap().certificate.certified);
}
