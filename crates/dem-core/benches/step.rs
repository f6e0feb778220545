//! Force + integration steps, throughput in particle-steps, with the default rules and
//! thesis table A.1 parameters (steel spheres, d = 4 mm), on 1 and 2 threads:
//! - `dense_box_step`: a periodic box, FCC at volume fraction 0.6 with Gaussian velocities
//!   of 0.5 m/s (a dense fluid, few lasting contacts); `edge_correction`: the same, on/off;
//! - `settled_bed`: grains poured onto a plate at rest in a box periodic in x and y and
//!   settled (about 5 contacts per grain, printed), 2600 and 20000 grains;
//! - `vibrated_cylinder`: 2600 grains settled in the thesis' cone-based cylinder (90 mm,
//!   the cone at 15.8 degrees), then vibrated at 200 Hz, Gamma = 39.8 (the thesis' scene).

use std::f64::consts::PI;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dem_core::wall::{Cone, Cylinder, LeverArm, Plane, Shape, Wall};
use dem_core::{ContactParams, Domain, PairTable, System, SystemConfig, Vec3};

const RADIUS: f64 = 0.002;
const STEPS: u64 = 50;
/// Table A.1's time step, s.
const DT: f64 = 1.35e-5;

/// Tiny deterministic generator (xorshift) for the benchmark's velocities.
fn normal_pair(state: &mut u64) -> f64 {
    let mut uniform = || {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (u, v) = (uniform().max(1e-300), uniform());
    (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
}

const STEEL: ContactParams = ContactParams { kn: 153e6, kt: 190e6, gamma_n: 3.1e4, gamma_t: 9.3e3, mu: 0.5, alpha_n: 0.0, clip_attraction: false };
/// Table A.1's steel-plexiglass wall.
const WALL: ContactParams = ContactParams { kn: 61.7e6, kt: 72.5e6, gamma_n: 1.2e7, gamma_t: 1e5, mu: 0.5, alpha_n: 0.0, clip_attraction: false };

/// `cells^3` FCC cells of side `a`, `4 cells^3` sites.
fn fcc(cells: usize, a: f64) -> Vec<Vec3> {
    let basis = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]];
    let mut position = Vec::new();
    for x in 0..cells {
        for y in 0..cells {
            for z in 0..cells {
                for b in basis {
                    position.push(Vec3::new(x as f64 + b[0] + 0.25, y as f64 + b[1] + 0.25, z as f64 + b[2] + 0.25) * a);
                }
            }
        }
    }
    position
}

/// Steel grains at `position` with `velocity`, in `domain`, with `walls`, default rules.
fn steel_system(position: Vec<Vec3>, velocity: Vec<Vec3>, domain: Domain, walls: Vec<Wall>, gravity: Vec3, threads: usize, edge_correction: bool) -> System {
    let n = position.len();
    let (radius, mass) = (vec![RADIUS; n], vec![8000.0 * 4.0 / 3.0 * PI * RADIUS.powi(3); n]);
    let table = PairTable::new(1, vec![STEEL]).unwrap();
    System::new(SystemConfig {
        walls,
        gravity,
        skin: Some(0.2 * RADIUS),
        threads,
        max_initial_overlap: 0.05,
        edge_correction,
        ..SystemConfig::grains(position, velocity, radius, mass, table, domain, DT)
    })
    .unwrap()
}

fn dense_box(cells: usize, threads: usize, edge_correction: bool) -> System {
    let a = (16.0 / 3.0 * PI * RADIUS.powi(3) / 0.6).cbrt();
    let position = fcc(cells, a);
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let velocity = (0..position.len()).map(|_| Vec3::new(normal_pair(&mut seed), normal_pair(&mut seed), normal_pair(&mut seed)) * 0.5).collect();
    let l = cells as f64 * a;
    let domain = Domain { lo: Vec3::zeros(), hi: Vec3::new(l, l, l), periodic: [true; 3] };
    steel_system(position, velocity, domain, vec![], Vec3::zeros(), threads, edge_correction)
}

/// A settled bed: grains dropped from a loose square lattice (`cells` x `cells` sites a
/// layer, 2.2 R apart, periodic in x and y) onto a plate at rest, settled for 0.8 s.
fn settled_bed(cells: usize, n: usize, threads: usize) -> System {
    let spacing = 2.2 * RADIUS;
    let side = cells as f64 * spacing;
    let position: Vec<Vec3> = (0..n)
        .map(|k| {
            let (layer, site) = (k / (cells * cells), k % (cells * cells));
            let shift = 0.3 * RADIUS * (layer % 2) as f64;
            Vec3::new((site % cells) as f64 * spacing + shift + RADIUS, (site / cells) as f64 * spacing + RADIUS, RADIUS * 1.1 + layer as f64 * spacing)
        })
        .collect();
    let plate = Wall { shape: Shape::Plane(Plane::new(Vec3::zeros(), Vec3::z())), params: WALL, tangential: true, arm: LeverArm::ContactPoint, driven: false };
    let top = position.iter().map(|x| x.z).fold(0.0, f64::max) + 0.01;
    let domain = Domain { lo: Vec3::new(0.0, 0.0, -0.01), hi: Vec3::new(side, side, top), periodic: [true, true, false] };
    settle(steel_system(position, vec![Vec3::zeros(); n], domain, vec![plate], Vec3::new(0.0, 0.0, -9.81), threads, true), 0.8)
}

/// `seconds` at rest: the dropped grains come to rest in a packing.
fn settle(mut system: System, seconds: f64) -> System {
    system.run((seconds / DT).round() as u64).unwrap();
    system
}

/// 2600 grains in the thesis' cone-based cylinder (radius 45 mm, cone height 12.73 mm),
/// dropped from a loose square lattice and settled for 0.4 s at rest.
fn settled_cylinder(threads: usize) -> System {
    let (radius, cone_height) = (0.045, 0.012_732_650_285_163_908);
    let slope = f64::atan2(cone_height, radius);
    let spacing = 2.2 * RADIUS;
    let mut position = Vec::new();
    let mut layer = 0;
    while position.len() < 2600 {
        let z = cone_height + RADIUS + 0.001 + layer as f64 * spacing;
        let k = (radius / spacing) as i32;
        for ix in -k..=k {
            for iy in -k..=k {
                let (x, y) = (ix as f64 * spacing + 0.3 * RADIUS * (layer % 2) as f64, iy as f64 * spacing);
                if (x * x + y * y).sqrt() < radius - 1.2 * RADIUS && position.len() < 2600 {
                    position.push(Vec3::new(x, y, z));
                }
            }
        }
        layer += 1;
    }
    let wall = |shape| Wall { shape, params: WALL, tangential: true, arm: LeverArm::ContactPoint, driven: true };
    let walls = vec![wall(Shape::Cone(Cone::new(Vec3::zeros(), slope))), wall(Shape::Cylinder(Cylinder { axis: [0.0, 0.0], radius }))];
    let top = position.iter().map(|x| x.z).fold(0.0, f64::max) + 0.01;
    let domain = Domain { lo: Vec3::new(-0.05, -0.05, -0.01), hi: Vec3::new(0.05, 0.05, top), periodic: [false; 3] };
    let n = position.len();
    settle(steel_system(position, vec![Vec3::zeros(); n], domain, walls, Vec3::new(0.0, 0.0, -9.81), threads, true), 0.4)
}

fn bench_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("dense_box_step");
    group.sample_size(10);
    for cells in [9usize, 17] {
        for threads in [1usize, 2] {
            let mut system = dense_box(cells, threads, true);
            // Steady state: let the lattice melt into a dense fluid first.
            system.run(500).unwrap();
            bench_steps(&mut group, &mut system, threads);
        }
    }
    group.finish();
}

/// One benchmark of `STEPS` steps of `system`, named by its grain and thread counts, its
/// throughput in particle-steps.
fn bench_steps(group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, system: &mut System, threads: usize) {
    let n = system.len() as u64;
    group.throughput(Throughput::Elements(n * STEPS));
    group.bench_with_input(BenchmarkId::new(format!("n{n}"), format!("{threads}threads")), &threads, |b, _| {
        b.iter(|| system.run(STEPS).unwrap())
    });
}

/// The cost of the edge correction: the 2916-grain box on one thread, with and without.
fn bench_edge_correction(c: &mut Criterion) {
    let mut group = c.benchmark_group("edge_correction");
    group.sample_size(10);
    for edge in [true, false] {
        let mut system = dense_box(9, 1, edge);
        system.run(500).unwrap();
        group.throughput(Throughput::Elements(system.len() as u64 * STEPS));
        group.bench_function(if edge { "on" } else { "off" }, |b| b.iter(|| system.run(STEPS).unwrap()));
    }
    group.finish();
}

/// The settled bed at 2600 and 20000 grains (the second core's goal is set on the latter).
fn bench_settled_bed(c: &mut Criterion) {
    let mut group = c.benchmark_group("settled_bed");
    group.sample_size(10);
    for (cells, n) in [(13usize, 2600usize), (26, 20_000)] {
        for threads in [1usize, 2] {
            let mut system = settled_bed(cells, n, threads);
            eprintln!("settled_bed n{n}: {:.2} contacts per grain", 2.0 * system.contact_count() as f64 / n as f64);
            bench_steps(&mut group, &mut system, threads);
        }
    }
    group.finish();
}

/// The thesis' scene: the settled cylinder vibrated at 200 Hz, Gamma = 39.8.
fn bench_vibrated_cylinder(c: &mut Criterion) {
    let mut group = c.benchmark_group("vibrated_cylinder");
    group.sample_size(10);
    let frequency = 200.0;
    let amplitude = 39.8 * 9.81 / (2.0 * PI * frequency).powi(2);
    for threads in [1usize, 2] {
        let mut system = settled_cylinder(threads);
        let drive = dem_core::Drive::Sine { amplitude, frequency, phase: 0.0, direction: Vec3::z() };
        system.set_drive(drive, &[true, true]).unwrap();
        system.run(2000).unwrap();
        let n = system.len() as u64;
        eprintln!("vibrated_cylinder: {:.2} contacts per grain", 2.0 * system.contact_count() as f64 / n as f64);
        group.throughput(Throughput::Elements(n * STEPS * 4));
        group.bench_function(format!("{threads}threads"), |b| b.iter(|| system.run(4 * STEPS).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, bench_step, bench_edge_correction, bench_settled_bed, bench_vibrated_cylinder);
criterion_main!(benches);
