//! A grain at the apex of the thesis' funnel settles: released on the axis, just off it,
//! and off it in a direction that is not a coordinate axis (where round-off makes the
//! meridian plane turn as the grain closes in), it comes to rest to round-off. With one
//! contact at the closest point the lateral force flipped as the centre crossed the axis
//! and a grain released 0.15 mm off it kept a 3e-4 m/s jitter for ever.

mod common;

use common::{grains, DT, R, STEEL_STEEL, STEEL_WALL};
use dem_core::{Cone, Domain, LeverArm, Shape, System, Vec3, Wall};

/// The funnel of the thesis' container (diameter 90 mm, height 47 mm, 245 ml): slope
/// atan(h_c / 45 mm).
fn slope() -> f64 {
    let (radius, height, volume) = (0.045f64, 0.047, 245e-6);
    let h_c = 1.5 * (height - volume / (std::f64::consts::PI * radius * radius));
    h_c.atan2(radius)
}

/// One grain released touching the near generator, `offset` from the axis.
fn grain_in_funnel(offset: [f64; 2]) -> System {
    let a = slope();
    let rho = offset[0].hypot(offset[1]);
    let centre = Vec3::new(offset[0], offset[1], (R + rho * a.sin()) / a.cos());
    let domain = Domain { lo: Vec3::new(-0.05, -0.05, -0.01), hi: Vec3::new(0.05, 0.05, 0.06), periodic: [false; 3] };
    let mut cfg = grains(vec![centre], vec![Vec3::zeros()], vec![Vec3::zeros()], vec![R], domain, STEEL_STEEL);
    cfg.walls = vec![Wall {
        shape: Shape::Cone(Cone::new(Vec3::zeros(), a)),
        params: STEEL_WALL,
        tangential: true,
        arm: LeverArm::ContactPoint,
        driven: false,
    }];
    cfg.gravity = Vec3::new(0.0, 0.0, -9.81);
    System::new(cfg).unwrap()
}

/// Released in a meridian plane of a coordinate axis the grain stays in it and settles to
/// round-off within 2 s.
#[test]
fn a_grain_at_the_apex_comes_to_rest() {
    for offset in [[0.0, 0.0], [1.5e-4, 0.0], [0.0, -2e-6]] {
        let mut s = grain_in_funnel(offset);
        s.run((2.0 / DT) as u64).unwrap();
        let p = s.particles();
        let (v, w, x) = (p.velocity[0].norm(), p.omega[0].norm(), p.position[0]);
        s.run((0.05 / DT) as u64).unwrap();
        let moved = (s.particles().position[0] - x).norm();
        println!("offset {offset:?}: |v| {v:.1e} m/s, |w| {w:.1e} rad/s after 2 s, moved {moved:.1e} m in 50 ms, rho {:.1e} m",
                 x.x.hypot(x.y));
        assert!(v < 1e-11 && w < 1e-8 && moved < 1e-12, "offset {offset:?}: not at rest");
    }
}

/// Released off the coordinate meridian planes, round-off turns the grain's meridian plane
/// as it closes in on the axis, and the pair of meridian contacts alone left it orbiting the
/// axis (a rolling mode neither contact damps, since both follow the grain round), an orbit
/// that the whirling shear springs fed until it reached 5e-3 m/s after 100 s. The side
/// generators see that orbit as an approach velocity and damp it: the grain settles to
/// round-off, and its kinetic energy never grows back.
#[test]
fn a_grain_released_off_the_coordinate_planes_comes_to_rest() {
    for offset in [[-0.9e-4, 1.2e-4], [1e-4, 1e-4], [3e-6, -1e-6]] {
        let mut s = grain_in_funnel(offset);
        let mut speeds = Vec::new();
        for _ in 0..6 {
            s.run((5.0 / DT) as u64).unwrap();
            speeds.push(s.particles().velocity[0].norm());
        }
        let w = s.particles().omega[0].norm();
        let shown: Vec<String> = speeds.iter().map(|v| format!("{v:.1e}")).collect();
        println!("offset {offset:?}: |v| every 5 s {shown:?} m/s, |w| {w:.1e} rad/s after 30 s");
        assert!(speeds[5] < 1e-11 && w < 1e-8, "offset {offset:?}: not at rest after 30 s");
        assert!(speeds.windows(3).all(|s| s[2] < s[0]), "offset {offset:?}: the motion grew back: {shown:?}");
    }
}
