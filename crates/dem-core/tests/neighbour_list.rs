//! The Verlet list against a brute-force search: every pair within r_i + r_j + skin
//! (minimum image on the periodic axes) and no other, in slot order, for a polydisperse
//! packing in a box periodic along x and y, at the first build and after the grains have moved.

use std::collections::BTreeSet;

mod common;

use common::Rng;
use dem_core::{Domain, System, Vec3};

const R_MAX: f64 = 0.002;

fn packing() -> (System, Vec<f64>) {
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let spacing = 2.05 * R_MAX;
    let (nx, ny, nz) = (7usize, 6usize, 5usize);
    let (mut position, mut radius, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                let jitter = |rng: &mut Rng| 0.04 * R_MAX * (rng.uniform() - 0.5);
                position.push(Vec3::new(
                    (x as f64 + 0.5) * spacing + jitter(&mut rng),
                    (y as f64 + 0.5) * spacing + jitter(&mut rng),
                    (z as f64 + 1.0) * spacing + jitter(&mut rng),
                ));
                radius.push(R_MAX * (0.85 + 0.15 * rng.uniform()));
                velocity.push(Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * 0.3);
            }
        }
    }
    let n = position.len();
    let hi = Vec3::new(nx as f64 * spacing, ny as f64 * spacing, (nz as f64 + 1.0) * spacing);
    let domain = Domain { lo: Vec3::zeros(), hi, periodic: [true, true, false] };
    let mut cfg = common::grains(position, velocity, vec![Vec3::zeros(); n], radius.clone(), domain, common::STEEL_STEEL);
    cfg.dt = 1e-6;
    cfg.skin = Some(0.2 * R_MAX);
    let system = System::new(cfg).unwrap();
    (system, radius)
}

/// Pairs of grains by tag, each as (smaller, larger).
type TagPairs = BTreeSet<(u32, u32)>;

/// (pairs of the list, pairs of the brute-force search), both as ordered tag pairs.
fn both_lists(system: &System, radius_by_tag: &[f64]) -> (TagPairs, TagPairs) {
    let snap = system.snapshot();
    let tag = &snap.tag;
    let ordered = |a: u32, b: u32| (a.min(b), a.max(b));
    // The pair pass sums in list order: by the first slot, then the second, each pair once.
    assert!(snap.pairs.iter().all(|p| p[0] < p[1]), "a pair's first slot is the lower");
    assert!(snap.pairs.windows(2).all(|w| w[0] < w[1]), "the list is sorted by slots");
    let listed = snap.pairs.iter().map(|p| ordered(tag[p[0] as usize], tag[p[1] as usize])).collect();
    let mut brute = BTreeSet::new();
    let (x, n) = (&snap.reference, snap.reference.len());
    for i in 0..n {
        for j in i + 1..n {
            let d = system.domain().minimum_image(x[i] - x[j]);
            let cut = radius_by_tag[tag[i] as usize] + radius_by_tag[tag[j] as usize] + system.skin();
            if d.norm() < cut {
                brute.insert(ordered(tag[i], tag[j]));
            }
        }
    }
    (listed, brute)
}

#[test]
fn verlet_list_holds_exactly_the_pairs_within_the_cut_off() {
    let (mut system, radius) = packing();
    let (listed, brute) = both_lists(&system, &radius);
    assert!(brute.len() > 200, "the packing should have many close pairs, has {}", brute.len());
    assert_eq!(listed, brute);
    // Grains cross the periodic faces and the list is rebuilt several times.
    let builds = system.neighbour_builds();
    system.run(3000).unwrap();
    assert!(system.neighbour_builds() > builds + 2);
    let (listed, brute) = both_lists(&system, &radius);
    assert_eq!(listed, brute);
}
