//! Scenes and comparisons shared by the kernel's contract tests (`tests/*.rs`).

#![allow(dead_code)] // each test binary uses its own part of this module

use dem_core::contact::ContactHistory;
use dem_core::{
    ContactParams, Domain, Drive, LeverArm, PairTable, Plane, Shape, Snapshot, SystemConfig, Vec3, Wall,
};

/// Tiny deterministic generator (xorshift), uniform in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-a, a) on each axis.
    pub fn vector(&mut self, a: f64) -> Vec3 {
        Vec3::new(self.uniform() - 0.5, self.uniform() - 0.5, self.uniform() - 0.5) * (2.0 * a)
    }
}

/// Thesis steel grain (d = 4 mm) and its table A.1 contacts.
pub const R: f64 = 0.002;
pub const RHO: f64 = 8000.0;
pub const STEEL_STEEL: ContactParams =
    ContactParams { kn: 153e6, kt: 190e6, gamma_n: 3.1e4, gamma_t: 9.3e3, mu: 0.5, alpha_n: 0.0, clip_attraction: false };
pub const STEEL_WALL: ContactParams =
    ContactParams { kn: 617e5, kt: 725e5, gamma_n: 1.2e7, gamma_t: 1.0e5, mu: 0.5, alpha_n: 0.0, clip_attraction: false };
/// 0.2 t_ray of the steel grain (eq. 2.6), the default step.
pub const DT: f64 = 0.2 * 6.7467e-5;

pub fn sphere_mass(r: f64) -> f64 {
    RHO * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// A configuration of free grains with one contact law and no walls, no gravity, no drive;
/// callers add what their scene needs.
pub fn grains(position: Vec<Vec3>, velocity: Vec<Vec3>, omega: Vec<Vec3>, radius: Vec<f64>, domain: Domain,
              params: ContactParams) -> SystemConfig {
    let mass = radius.iter().map(|&r| sphere_mass(r)).collect();
    let table = PairTable::new(1, vec![params]).unwrap();
    SystemConfig { omega, ..SystemConfig::grains(position, velocity, radius, mass, table, domain, DT) }
}

/// A heap like that of tests/test_core_determinism.py: `nx x ny x nz` frictional steel grains
/// (radii 0.9-1 R) on a jittered cubic lattice of spacing 2.05 R with random velocities
/// (0.3 m/s), under gravity, over a floor vibrated at Gamma = 30, 200 Hz, periodic in x and y.
pub fn heap(nx: usize, ny: usize, nz: usize, threads: usize) -> SystemConfig {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let spacing = 2.05 * R;
    let (mut position, mut velocity, mut omega, mut radius) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for x in 0..nx {
        for y in 0..ny {
            for z in 0..nz {
                let site = Vec3::new(x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5) * spacing;
                position.push(site + rng.vector(0.02 * R));
                velocity.push(rng.vector(0.3));
                omega.push(Vec3::zeros());
                radius.push(R * (0.9 + 0.1 * rng.uniform()));
            }
        }
    }
    let hi = Vec3::new(nx as f64 * spacing, ny as f64 * spacing, 0.2);
    let domain = Domain { lo: Vec3::new(0.0, 0.0, -0.001), hi, periodic: [true, true, false] };
    let mut cfg = grains(position, velocity, omega, radius, domain, STEEL_STEEL);
    let (gamma, f) = (30.0, 200.0);
    let w = 2.0 * std::f64::consts::PI * f;
    cfg.drive = Drive::Sine { amplitude: gamma * 9.81 / (w * w), frequency: f, phase: 0.0, direction: Vec3::z() };
    cfg.walls = vec![Wall {
        shape: Shape::Plane(Plane::new(Vec3::zeros(), Vec3::z())),
        params: STEEL_WALL,
        tangential: true,
        arm: LeverArm::ContactPoint,
        driven: true,
    }];
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    cfg.threads = threads;
    cfg
}

/// Bit patterns of every float of a snapshot, so that equality is bitwise (0.0 and -0.0
/// differ, as two NaNs with the same payload do not).
fn bits(s: &Snapshot) -> Vec<u64> {
    let vectors = [&s.position, &s.velocity, &s.omega, &s.force, &s.torque, &s.damping, &s.reference];
    let mut out: Vec<u64> = vectors.iter().flat_map(|v| v.iter().flat_map(|x| x.iter().map(|c| c.to_bits()))).collect();
    let history = |h: &ContactHistory| h.shear.iter().copied().chain([h.normal_force, h.damping]).map(f64::to_bits).collect::<Vec<_>>();
    out.extend(s.history.iter().flat_map(history));
    out.extend(s.wall_history.iter().flatten().flat_map(history));
    out.extend(s.clumps.iter().flatten().map(|c| c.to_bits()));
    out.extend(s.lid.iter().flatten().map(|c| c.to_bits()));
    out
}

/// Two snapshots are the same state, bit for bit (internal order, pairs, tags, clocks included).
pub fn assert_bitwise(a: &Snapshot, b: &Snapshot, what: &str) {
    assert_eq!((a.step, a.builds), (b.step, b.builds), "{what}: step or neighbour builds differ");
    assert_eq!(a.tag, b.tag, "{what}: internal order differs");
    assert_eq!(a.image, b.image, "{what}: periodic images differ");
    assert_eq!(a.pairs, b.pairs, "{what}: neighbour lists differ");
    assert!(bits(a) == bits(b), "{what}: states differ");
    assert_eq!(a, b, "{what}");
}
