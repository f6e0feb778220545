//! The system: state, parameters, neighbour structures and the step loop.

use std::time::Instant;

use rayon::prelude::*;
use rayon::ThreadPool;

use crate::boundary::Domain;
use crate::contact::{
    pair_forces, ContactHistory, MindlinHistory, MindlinProjected, NoFriction, PairBuffers, StepRule, ThesisDamping, TsujiDamping,
};
use crate::error::{require_positive, DemError, Result};
use crate::integrate::{self, Fault};
use crate::neighbor::{CellGrid, PairList};
use crate::species::{stable_time_step, PairTable};
use crate::state::{Particles, Vec3, NO_BODY};
use crate::body::{Clump, ClumpSpec, Lid};
use crate::observe::{Trackers, Tracking};
use crate::observe::trackers_impl::{CollectiveTracker, EnergyTracker};
use crate::wall::{permute_histories, wall_forces, Drive, Shape, Wall, WallGaps, WallRecord};

/// When the Verlet list is rebuilt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RebuildPolicy {
    /// When some particle moved more than half the skin since the last build.
    #[default]
    Auto,
    /// Every step (a reference for tests of the history bookkeeping).
    EveryStep,
}

/// How closely the contact law follows LAMMPS' legacy `gran/hertz/history`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Convention {
    /// granrust: tangential force of sphere pairs at `R - delta/2` (thesis sec. 2.2.1),
    /// shear history turned into the tangent plane keeping its length.
    #[default]
    Granrust,
    /// LAMMPS' legacy pair style: tangential force at `R` (which does not conserve angular
    /// momentum), history projected after its increment. For side-by-side comparisons.
    LammpsLegacy,
}

/// Wall-clock seconds spent per stage of the step (a profile that costs a few clock reads
/// per step).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    pub integrate: f64,
    pub neighbour: f64,
    pub pairs: f64,
    pub walls: f64,
}

/// Everything needed to build a [`System`]. Per-particle arrays are in tag order.
#[derive(Debug, Clone)]
pub struct SystemConfig {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub species: Vec<u16>,
    pub table: PairTable,
    pub walls: Vec<Wall>,
    /// Motion of the driven walls (the container).
    pub drive: Drive,
    /// Rigid clumps (the vane); their members are particles of the arrays above.
    pub clumps: Vec<ClumpSpec>,
    /// A lid: (index of its plane wall, mass in kg).
    pub lid: Option<(usize, f64)>,
    pub gravity: Vec3,
    pub domain: Domain,
    pub dt: f64,
    /// Verlet skin in m; default a fifth of the largest radius.
    pub skin: Option<f64>,
    /// Worker threads; 0 means all cores.
    pub threads: usize,
    /// Largest initial overlap accepted, as a fraction of the smaller radius.
    pub max_initial_overlap: f64,
    pub rebuild: RebuildPolicy,
    pub convention: Convention,
    /// Correct the impulse of contacts that begin or end within a step (the trapezoid
    /// error of the sqrt-onset of the Hertz force, see `contact::edge`); off reproduces
    /// LAMMPS' plain velocity Verlet.
    pub edge_correction: bool,
    /// Per-step accumulations to keep (collective angle, energy balance, wall forces).
    pub tracking: Tracking,
    /// Time at step 0.
    pub start_time: f64,
}

/// Default limit of initial overlaps: 2 % of the smaller radius.
pub const DEFAULT_MAX_INITIAL_OVERLAP: f64 = 0.02;

impl SystemConfig {
    /// Free, non-spinning spheres of one species under `table`, with every other choice at its
    /// default: no walls, drive, bodies, lid or gravity, the default skin, rebuild rule, initial
    /// overlap limit and conventions, one thread, time 0. Callers change the rest with struct
    /// update syntax (`SystemConfig { walls, ..SystemConfig::grains(..) }`).
    pub fn grains(position: Vec<Vec3>, velocity: Vec<Vec3>, radius: Vec<f64>, mass: Vec<f64>, table: PairTable,
                  domain: Domain, dt: f64) -> Self {
        let n = position.len();
        Self {
            position,
            velocity,
            omega: vec![Vec3::zeros(); n],
            radius,
            mass,
            species: vec![0; n],
            table,
            walls: vec![],
            drive: Drive::Static,
            clumps: vec![],
            lid: None,
            gravity: Vec3::zeros(),
            domain,
            dt,
            skin: None,
            threads: 1,
            max_initial_overlap: DEFAULT_MAX_INITIAL_OVERLAP,
            rebuild: RebuildPolicy::Auto,
            convention: Convention::Granrust,
            edge_correction: true,
            tracking: Tracking::default(),
            start_time: 0.0,
        }
    }
}

/// A DEM system of spheres, walls and periodic boundaries.
pub struct System {
    pub(crate) parts: Particles,
    pub(crate) domain: Domain,
    pub(crate) table: PairTable,
    pub(crate) walls: Vec<Wall>,
    pub(crate) drive: Drive,
    /// Displacement and velocity of the drive at the current time.
    pub(crate) drive_now: (Vec3, Vec3),
    /// Contact history of each wall with each particle, `wall_history[w][slot]`.
    pub(crate) wall_history: Vec<Vec<ContactHistory>>,
    /// Grain gaps to each wall at the last neighbour build, so that its pass skips the grains
    /// out of its reach.
    pub(crate) wall_gaps: Vec<WallGaps>,
    /// Walls whose force on each grain is written every step (lid, wall_force, energy).
    pub(crate) recorded: Vec<bool>,
    /// Per wall and slot: normal and tangential force on the grain, dissipated energy.
    pub(crate) wall_record: Vec<Vec<[Vec3; 2]>>,
    pub(crate) wall_dissipation: Vec<Vec<f64>>,
    pub(crate) clumps: Vec<Clump>,
    pub(crate) lid: Option<Lid>,
    /// Internal slot of each tag.
    pub(crate) slot: Vec<u32>,
    /// Per-step accumulations, present only when tracked.
    pub(crate) trackers: Trackers,
    pub(crate) gravity: Vec3,
    pub(crate) dt: f64,
    pub(crate) step: u64,
    pub(crate) start_time: f64,
    pub(crate) skin: f64,
    pub(crate) grid: CellGrid,
    pub(crate) list: PairList,
    /// Positions at the last neighbour build.
    pub(crate) reference: Vec<Vec3>,
    buffers: PairBuffers,
    friction: bool,
    /// Whether some pair has LAMMPS' Tsuji damping term (otherwise the pass is the thesis' law's).
    tsuji: bool,
    pub(crate) convention: Convention,
    edge_correction: bool,
    rebuild: RebuildPolicy,
    pub(crate) builds: u64,
    pub(crate) stable_dt: f64,
    times: StageTimes,
    pool: std::sync::Arc<ThreadPool>,
}

impl System {
    /// Validate the configuration, build the neighbour list, check initial overlaps and
    /// the time step, and compute the initial forces.
    pub fn new(cfg: SystemConfig) -> Result<Self> {
        let parts = validate_particles(&cfg)?;
        validate_domain(&cfg, &parts)?;
        for (w, wall) in cfg.walls.iter().enumerate() {
            wall.params.validate(&format!("wall[{w}]"))?;
        }
        require_positive("dt", cfg.dt)?;
        let r_max = parts.radius.iter().cloned().fold(0.0, f64::max);
        let skin = cfg.skin.unwrap_or(0.2 * r_max);
        require_positive("skin", skin)?;
        let range = 2.0 * r_max + skin;
        for a in 0..3 {
            let len = cfg.domain.hi[a] - cfg.domain.lo[a];
            if cfg.domain.periodic[a] && len < 2.0 * range {
                return Err(DemError::DomainTooSmall { axis: a, length: len, range });
            }
        }
        let (stable_dt, stiffest) = stability_bound(&parts, &cfg.table, &cfg.walls, cfg.convention == Convention::Granrust);
        if cfg.dt > stable_dt {
            return Err(DemError::TimeStepTooLarge { dt: cfg.dt, bound: stable_dt, contact: stiffest });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(cfg.threads)
            .build()
            .map_err(|e| DemError::InvalidParameter { name: "threads".into(), value: cfg.threads as f64, expected: e.to_string() })?;
        let mut parts = parts;
        let n = parts.len();
        let clumps = build_clumps(&cfg, &mut parts)?;
        parts.update_inverses();
        let lid = build_lid(&cfg)?;
        let mut recorded = vec![false; cfg.walls.len()];
        if let Some(l) = &lid {
            recorded[l.wall] = true;
        }
        for &w in &cfg.tracking.walls {
            if w >= cfg.walls.len() {
                return Err(DemError::InvalidParameter {
                    name: "wall_force.wall".into(),
                    value: w as f64,
                    expected: format!("the index of one of the {} walls", cfg.walls.len()),
                });
            }
            recorded[w] = true;
        }
        let friction = cfg.table.any_friction();
        let tsuji = cfg.table.any_tsuji();
        let mut system = Self {
            grid: CellGrid::new(&cfg.domain, range, n),
            wall_history: cfg.walls.iter().map(|w| w.shape.new_histories(n)).collect(),
            wall_gaps: vec![WallGaps::default(); cfg.walls.len()],
            wall_record: vec![Vec::new(); cfg.walls.len()],
            wall_dissipation: vec![Vec::new(); cfg.walls.len()],
            recorded,
            clumps,
            lid,
            slot: (0..n as u32).collect(),
            trackers: Trackers::default(),
            parts,
            domain: cfg.domain,
            table: cfg.table,
            walls: cfg.walls,
            drive_now: cfg.drive.at(cfg.start_time),
            drive: cfg.drive,
            gravity: cfg.gravity,
            dt: cfg.dt,
            step: 0,
            start_time: cfg.start_time,
            skin,
            list: PairList::default(),
            reference: Vec::new(),
            buffers: PairBuffers::default(),
            friction,
            tsuji,
            convention: cfg.convention,
            edge_correction: cfg.edge_correction,
            rebuild: cfg.rebuild,
            builds: 0,
            stable_dt,
            times: StageTimes::default(),
            pool: std::sync::Arc::new(pool),
        };
        for k in 0..system.clumps.len() {
            system.clumps[k].place(&mut system.parts, &system.slot);
        }
        system.rebuild_neighbours(0.0);
        system.check_initial_overlaps(cfg.max_initial_overlap)?;
        if cfg.tracking.energy {
            system.trackers.energy = Some(EnergyTracker::default());
        }
        system.compute_forces(0.0, None);
        system.update_bodies(None);
        system.start_tracking(&cfg.tracking);
        Ok(system)
    }

    pub(crate) fn start_tracking(&mut self, tracking: &Tracking) {
        if let Some(axis) = tracking.collective_axis {
            self.trackers.collective = Some(CollectiveTracker { axis, theta_c: 0.0, last_omega_c: self.omega_c(axis) });
        }
        if tracking.energy {
            self.trackers.energy = Some(EnergyTracker {
                initial: self.mechanical_energy(),
                last_drive_power: self.drive_power(),
                last_torque_power: self.torque_power(),
                last_dissipation_power: self.dissipation_power(),
                ..EnergyTracker::default()
            });
        }
    }

    /// Accumulate the tracked integrals over the step just taken (trapezoidal rule). Velocity
    /// Verlet applies the force of step k over the half kicks on either side of t_k, so its
    /// work up to t_k is half its power times dt on top of the work before: the trapezoid
    /// of the end-of-step powers, exact at every step to the order of the scheme.
    fn track(&mut self) {
        let dt = self.dt;
        if let Some(c) = self.trackers.collective {
            let w = self.omega_c(c.axis);
            self.trackers.collective =
                Some(CollectiveTracker { theta_c: c.theta_c + 0.5 * (c.last_omega_c + w) * dt, last_omega_c: w, ..c });
        }
        if let Some(e) = self.trackers.energy {
            let (drive, torque, dissipation) = (self.drive_power(), self.torque_power(), self.dissipation_power());
            self.trackers.energy = Some(EnergyTracker {
                drive_work: e.drive_work + 0.5 * (e.last_drive_power + drive) * dt,
                torque_work: e.torque_work + 0.5 * (e.last_torque_power + torque) * dt,
                dissipated: e.dissipated + 0.5 * (e.last_dissipation_power + dissipation) * dt,
                last_drive_power: drive,
                last_torque_power: torque,
                last_dissipation_power: dissipation,
                ..e
            });
        }
    }

    pub(crate) fn pair_dissipation(&self) -> f64 {
        self.buffers.dissipation()
    }

    /// Angle and angular velocity of clump `k` (the vane).
    pub fn clump_state(&self, k: usize) -> Option<(f64, f64)> {
        self.clumps.get(k).map(|c| (c.theta, c.omega))
    }

    pub fn clumps(&self) -> &[Clump] {
        &self.clumps
    }

    /// Height and vertical velocity of the lid's plane.
    pub fn lid_state(&self) -> Option<(f64, f64)> {
        self.lid.map(|l| (l.z, l.vz))
    }

    pub fn len(&self) -> usize {
        self.parts.len()
    }

    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The stability bound the time step was checked against.
    pub fn stable_dt(&self) -> f64 {
        self.stable_dt
    }

    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time, `start_time + step * dt` (no accumulated round-off).
    pub fn time(&self) -> f64 {
        self.start_time + self.step as f64 * self.dt
    }

    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Number of neighbour-list builds so far.
    pub fn neighbour_builds(&self) -> u64 {
        self.builds
    }

    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    pub fn particles(&self) -> &Particles {
        &self.parts
    }

    /// Advance `n` steps. On a fault (NaN, a grain leaving the domain) the system is left
    /// in the state of the last good step, which is recovered by replaying from the start
    /// of this call (the dynamics are deterministic), and the error says which step and
    /// which particle (by tag) failed.
    pub fn run(&mut self, n: u64) -> Result<()> {
        // One hand-over to the worker pool per call: entering the pool for every pass
        // costs two context switches each time.
        let pool = std::sync::Arc::clone(&self.pool);
        pool.install(|| self.run_steps(n))
    }

    fn run_steps(&mut self, n: u64) -> Result<()> {
        let backup = self.snapshot();
        let start = self.step;
        if let Err(err) = self.steps(n) {
            let good_steps = self.step - start - 1;
            self.restore(&backup)?;
            self.steps(good_steps)?;
            return Err(err);
        }
        Ok(())
    }

    /// `n` steps. Between two of them, the second half kick of the one and the first half
    /// kick and drift of the next take one sweep over the grains (the same arithmetic as
    /// two), unless a tracker reads the velocities in between. The last step kicks in full,
    /// so that the state between calls is that of whole steps.
    fn steps(&mut self, n: u64) -> Result<()> {
        let merge = self.trackers == Trackers::default();
        for s in 0..n {
            self.advance(merge && s > 0, merge && s + 1 < n)?;
        }
        Ok(())
    }

    /// Wall-clock seconds spent in each stage of the step so far.
    /// Whether the normal damping acts on the end-of-step velocity (granrust's rules).
    pub(crate) fn implicit_normal(&self) -> bool {
        self.convention == Convention::Granrust
    }

    pub fn stage_times(&self) -> StageTimes {
        self.times
    }

    /// One velocity-Verlet step; with `finish_kick` it first applies the last step's second
    /// half kick, which that step left undone with `defer_kick` (see [`Self::steps`]).
    fn advance(&mut self, finish_kick: bool, defer_kick: bool) -> Result<()> {
        let dt = self.dt;
        let clock = Instant::now();
        for c in &mut self.clumps {
            c.kick_drift(&mut self.parts, &self.slot, dt);
        }
        if let Some(lid) = &mut self.lid {
            lid.kick_drift(dt);
        }
        if self.trackers.energy.is_some() {
            integrate::predict_end(&mut self.parts, &self.gravity, dt);
        }
        let predict_free = self.convention == Convention::Granrust;
        let report = integrate::kick_drift(&mut self.parts, &self.reference, &self.domain, &self.gravity, dt, predict_free, finish_kick);
        let drifted = Instant::now();
        self.times.integrate += (drifted - clock).as_secs_f64();
        if let Some(i) = report.bad_force {
            // The last step's forces: its error, counted as that step's.
            return Err(DemError::Diverged { step: self.step, particle: self.parts.tag[i] as usize, quantity: "force" });
        }
        self.step += 1;
        self.drive.advance();
        self.drive_now = self.drive.at(self.time());
        if let Some((i, fault)) = report.bad {
            let particle = self.parts.tag[i] as usize;
            return Err(match fault {
                Fault::NonFinite => DemError::Diverged { step: self.step, particle, quantity: "position" },
                Fault::Escaped { axis } => {
                    DemError::Escaped { step: self.step, particle, axis, value: self.parts.position[i][axis] }
                }
            });
        }
        // Two grains close or part by at most twice the fastest drift of this step.
        let travel = 2.0 * report.max_speed2.sqrt() * dt;
        let half_skin = 0.5 * self.skin;
        if self.rebuild == RebuildPolicy::EveryStep || report.max_displacement2 > half_skin * half_skin {
            self.rebuild_neighbours(travel);
        }
        let rebuilt = Instant::now();
        self.times.neighbour += (rebuilt - drifted).as_secs_f64();
        let reach = self.edge_correction.then_some(travel);
        self.compute_forces(dt, reach);
        let forced = Instant::now();
        let kicked = if defer_kick { None } else { integrate::kick(&mut self.parts, &self.gravity, dt) };
        self.update_bodies(Some(dt));
        self.track();
        self.times.integrate += forced.elapsed().as_secs_f64();
        if let Some(i) = kicked {
            return Err(DemError::Diverged { step: self.step, particle: self.parts.tag[i] as usize, quantity: "force" });
        }
        Ok(())
    }

    /// Torques and forces on the bodies from the new forces; with `dt`, their second half kick.
    pub(crate) fn update_bodies(&mut self, dt: Option<f64>) {
        let h = dt.unwrap_or(0.0);
        for c in &mut self.clumps {
            c.kick(&mut self.parts, &self.slot, h);
        }
        if let Some(lid) = &mut self.lid {
            let from_grains: f64 = self.wall_record[lid.wall].iter().map(|f| f[0].z + f[1].z).sum();
            lid.kick(-from_grains + lid.mass * self.gravity.z, h);
        }
    }

    /// Displacement from rest and velocity of wall `w` now.
    pub(crate) fn wall_motion(&self, w: usize) -> (Vec3, Vec3) {
        wall_motion(&self.walls[w], w, &self.drive_now, &self.lid)
    }

    /// Forces and torques at the current positions and time; `shear_dt` is the time over
    /// which tangential histories are incremented (0 at set-up), `edge_reach` that of
    /// [`StepRule`].
    pub(crate) fn compute_forces(&mut self, shear_dt: f64, edge_reach: Option<f64>) {
        let energy = self.trackers.energy.is_some();
        if shear_dt == 0.0 {
            self.parts.set_up_end_velocities(energy);
        }
        let n = self.parts.len();
        let Self {
            parts, domain, table, walls, wall_history, wall_gaps, list, buffers, pool, friction, tsuji, times, convention, drive_now,
            lid, recorded, wall_record, wall_dissipation, skin, ..
        } = self;
        // Damping on the end-of-step velocity (granrust) or the half-step one (LAMMPS); at
        // set-up the velocities are already those of the current time.
        let granrust = *convention == Convention::Granrust;
        let implicit = if granrust { 0.5 * shear_dt } else { 0.0 };
        let arm = if granrust { 0.5 } else { 0.0 };
        let rule = StepRule { dt: shear_dt, implicit_dt: implicit, split_damping: granrust, legacy_walls: !granrust, edge_reach };
        pool.install(|| {
            let start = Instant::now();
            macro_rules! pairs {
                ($t:ty, $d:ty) => {
                    if energy {
                        pair_forces::<$t, $d, true>(parts, domain, table, list, buffers, arm, &rule)
                    } else {
                        pair_forces::<$t, $d, false>(parts, domain, table, list, buffers, arm, &rule)
                    }
                };
                ($t:ty) => {
                    if *tsuji {
                        pairs!($t, TsujiDamping)
                    } else {
                        pairs!($t, ThesisDamping)
                    }
                };
            }
            match (*friction, *convention) {
                (false, _) => pairs!(NoFriction),
                (true, Convention::Granrust) => pairs!(MindlinHistory),
                (true, Convention::LammpsLegacy) => pairs!(MindlinProjected),
            }
            let paired = Instant::now();
            times.pairs += (paired - start).as_secs_f64();
            for (w, wall) in walls.iter().enumerate() {
                let motion = wall_motion(wall, w, drive_now, lid);
                let record = if recorded[w] || energy {
                    wall_record[w].resize(n, [Vec3::zeros(); 2]);
                    wall_dissipation[w].resize(n, 0.0);
                    Some(WallRecord { force: &mut wall_record[w], dissipation: &mut wall_dissipation[w], energy })
                } else {
                    None
                };
                wall_forces(wall, motion, parts, &mut wall_history[w], record, &rule, (&mut wall_gaps[w], *skin));
            }
            times.walls += paired.elapsed().as_secs_f64();
        });
    }

    /// Wrap periodic positions, sort particles by cell, rebuild the pair list and carry
    /// the contact histories over by tag: those of the pairs touching or parted by at most
    /// `travel` (the farthest two grains can have parted since the last force evaluation).
    pub(crate) fn rebuild_neighbours(&mut self, travel: f64) {
        let memory = self.list.remember(&self.parts);
        let (domain, grid) = (&self.domain, &self.grid);
        let cells: Vec<usize> = self
            .parts
            .position
            .par_iter_mut()
            .zip(self.parts.image.par_iter_mut())
            .map(|(x, img)| {
                domain.wrap(x, img);
                grid.cell_of(x)
            })
            .collect();
        let (order, cell_start) = counting_sort(&cells, self.grid.n_cells());
        if order.iter().enumerate().any(|(k, &o)| k != o) {
            self.parts.permute(&order);
            for history in &mut self.wall_history {
                permute_histories(history, &order);
            }
        }
        let Self { parts, domain, grid, skin, pool, .. } = self;
        let mut list = pool.install(|| PairList::build(parts, domain, grid, &cell_start, *skin));
        for gaps in &mut self.wall_gaps {
            gaps.invalidate();
        }
        list.restore(parts, &memory, travel);
        self.list = list;
        self.reference = self.parts.position.clone();
        self.slot = self.parts.slot_of_tag().into_iter().map(|i| i as u32).collect();
        self.builds += 1;
    }

    fn check_initial_overlaps(&self, limit: f64) -> Result<()> {
        let p = &self.parts;
        for pair in &self.list.pairs {
            let (i, j) = (pair[0] as usize, pair[1] as usize);
            let d = self.domain.minimum_image(p.position[i] - p.position[j]).norm();
            let delta = p.radius[i] + p.radius[j] - d;
            let fraction = delta / p.radius[i].min(p.radius[j]);
            if fraction > limit {
                return Err(DemError::Overlap {
                    first: format!("particle {}", p.tag[i]),
                    second: format!("particle {}", p.tag[j]),
                    delta,
                    fraction,
                    limit,
                });
            }
        }
        for (w, wall) in self.walls.iter().enumerate() {
            let offset = self.wall_motion(w).0;
            for i in 0..p.len() {
                if let Some((_, delta)) = surface_contact(&wall.shape, &(p.position[i] - offset), p.radius[i]) {
                    let fraction = delta / p.radius[i];
                    if fraction > limit {
                        return Err(DemError::Overlap {
                            first: format!("particle {}", p.tag[i]),
                            second: format!("wall {w}"),
                            delta,
                            fraction,
                            limit,
                        });
                    }
                }
            }
        }
        Ok(())
    }


    /// Displacement and velocity of the drive now.
    pub fn drive_state(&self) -> (Vec3, Vec3) {
        self.drive_now
    }

    /// Replace the velocities and spins (tag order), e.g. to launch a grain.
    pub fn set_velocities(&mut self, velocity: &[Vec3], omega: &[Vec3]) -> Result<()> {
        let n = self.len();
        for (name, v) in [("velocity", velocity), ("omega", omega)] {
            if v.len() != n {
                return Err(DemError::LengthMismatch { name: name.into(), got: v.len(), expected: n });
            }
            check_finite_vectors(name, v)?;
        }
        for i in 0..n {
            let t = self.parts.tag[i] as usize;
            self.parts.velocity[i] = velocity[t];
            self.parts.omega[i] = omega[t];
        }
        Ok(())
    }
}

/// Displacement and velocity of a wall: the lid's own, the drive's, or none.
fn wall_motion(wall: &Wall, w: usize, drive: &(Vec3, Vec3), lid: &Option<Lid>) -> (Vec3, Vec3) {
    match lid {
        Some(l) if l.wall == w => (Vec3::new(0.0, 0.0, l.z - l.rest), Vec3::new(0.0, 0.0, l.vz)),
        _ if wall.driven => *drive,
        _ => (Vec3::zeros(), Vec3::zeros()),
    }
}

fn build_clumps(cfg: &SystemConfig, parts: &mut Particles) -> Result<Vec<Clump>> {
    let n = parts.len();
    let mut clumps = Vec::with_capacity(cfg.clumps.len());
    for (b, spec) in cfg.clumps.iter().enumerate() {
        if spec.members.is_empty() {
            return Err(DemError::InvalidParameter { name: format!("body[{b}].members"), value: 0.0, expected: "at least one member".into() });
        }
        for &t in &spec.members {
            if t as usize >= n || parts.body[t as usize] != NO_BODY {
                return Err(DemError::InvalidParameter {
                    name: format!("body[{b}].members"),
                    value: t as f64,
                    expected: "indices of particles that belong to no other body".into(),
                });
            }
            parts.body[t as usize] = b as u32;
        }
        let clump = Clump::new(spec, &cfg.position, &cfg.mass, &cfg.radius);
        // Contacts see the body's mass, as LAMMPS does for rigid bodies.
        for &t in &spec.members {
            parts.mass[t as usize] = clump.mass;
        }
        clumps.push(clump);
    }
    Ok(clumps)
}

fn build_lid(cfg: &SystemConfig) -> Result<Option<Lid>> {
    let Some((w, mass)) = cfg.lid else { return Ok(None) };
    require_positive("lid.mass", mass)?;
    match cfg.walls.get(w).map(|wall| &wall.shape) {
        Some(Shape::Plane(p)) if p.normal.z < -0.999_999 && !cfg.walls[w].driven => {
            Ok(Some(Lid { wall: w, rest: p.point.z, z: p.point.z, vz: 0.0, mass, force: 0.0 }))
        }
        _ => Err(DemError::InvalidParameter {
            name: "lid.wall".into(),
            value: w as f64,
            expected: "the index of an undriven horizontal plane wall whose normal points down".into(),
        }),
    }
}

/// Contact of a sphere with a wall shape in the wall's rest frame.
pub(crate) fn surface_contact(shape: &Shape, centre: &Vec3, radius: f64) -> Option<(Vec3, f64)> {
    shape.contact(centre, radius)
}

/// Stable counting sort of slots by cell: `order[k]` is the old slot now at `k`, and
/// `start` the compressed rows of cells.
fn counting_sort(cells: &[usize], n_cells: usize) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0u32; n_cells + 1];
    for &c in cells {
        start[c + 1] += 1;
    }
    for c in 0..n_cells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut order = vec![0usize; cells.len()];
    for (i, &c) in cells.iter().enumerate() {
        order[fill[c] as usize] = i;
        fill[c] += 1;
    }
    (order, start)
}

fn check_finite_vectors(name: &str, v: &[Vec3]) -> Result<()> {
    for (i, x) in v.iter().enumerate() {
        if let Some(&c) = x.iter().find(|c| !c.is_finite()) {
            return Err(DemError::NonFiniteInput { name: name.into(), index: i, value: c });
        }
    }
    Ok(())
}

fn validate_particles(cfg: &SystemConfig) -> Result<Particles> {
    let n = cfg.position.len();
    for (name, len) in [
        ("velocity", cfg.velocity.len()),
        ("omega", cfg.omega.len()),
        ("radius", cfg.radius.len()),
        ("mass", cfg.mass.len()),
        ("species", cfg.species.len()),
    ] {
        if len != n {
            return Err(DemError::LengthMismatch { name: name.into(), got: len, expected: n });
        }
    }
    check_finite_vectors("position", &cfg.position)?;
    check_finite_vectors("velocity", &cfg.velocity)?;
    check_finite_vectors("omega", &cfg.omega)?;
    for i in 0..n {
        require_positive(format!("radius[{i}]"), cfg.radius[i])?;
        require_positive(format!("mass[{i}]"), cfg.mass[i])?;
        if cfg.species[i] as usize >= cfg.table.n_species() {
            return Err(DemError::InvalidParameter {
                name: format!("species[{i}]"),
                value: cfg.species[i] as f64,
                expected: format!("an index below the number of species ({})", cfg.table.n_species()),
            });
        }
    }
    for a in 0..3 {
        if !(cfg.gravity[a].is_finite()) {
            return Err(DemError::NonFiniteInput { name: "gravity".into(), index: a, value: cfg.gravity[a] });
        }
    }
    Ok(Particles {
        tag: (0..n as u32).collect(),
        position: cfg.position.clone(),
        velocity: cfg.velocity.clone(),
        omega: cfg.omega.clone(),
        velocity_end: Vec::new(),
        omega_end: Vec::new(),
        velocity_free: cfg.velocity.clone(),
        damping: vec![Vec3::zeros(); n],
        image: vec![[0; 3]; n],
        radius: cfg.radius.clone(),
        mass: cfg.mass.clone(),
        species: cfg.species.clone(),
        body: vec![NO_BODY; n],
        inv_mass: Vec::new(),
        inv_inertia: Vec::new(),
        force: vec![Vec3::zeros(); n],
        torque: vec![Vec3::zeros(); n],
    })
}

fn validate_domain(cfg: &SystemConfig, parts: &Particles) -> Result<()> {
    check_domain(&cfg.domain, parts)
}

/// A domain with finite bounds, hi > lo on every axis, that holds every particle.
pub(crate) fn check_domain(d: &Domain, parts: &Particles) -> Result<()> {
    for a in 0..3 {
        let (lo, hi) = (d.lo[a], d.hi[a]);
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(DemError::InvalidParameter {
                name: format!("domain axis {a}"),
                value: hi - lo,
                expected: "finite bounds with hi > lo".into(),
            });
        }
    }
    for (i, x) in parts.position.iter().enumerate() {
        if let Some(axis) = d.escaped_axis(x) {
            return Err(DemError::OutsideDomain { particle: parts.tag[i] as usize, axis, value: x[axis], lo: d.lo[axis], hi: d.hi[axis] });
        }
    }
    Ok(())
}

/// The smallest stable time step over all species pairs and walls, with a description
/// of the stiffest contact (`implicit_normal`: the normal damping acts on the end-of-step
/// velocity). Species are represented by their smallest grain.
pub(crate) fn stability_bound(parts: &Particles, table: &PairTable, walls: &[Wall], implicit_normal: bool) -> (f64, String) {
    let ns = table.n_species();
    let mut smallest = vec![(f64::INFINITY, f64::INFINITY); ns];
    for i in 0..parts.len() {
        let s = &mut smallest[parts.species[i] as usize];
        s.0 = s.0.min(parts.radius[i]);
        s.1 = s.1.min(parts.mass[i]);
    }
    let mut best = (f64::INFINITY, String::from("none"));
    for a in 0..ns {
        let (ra, ma) = smallest[a];
        if !ra.is_finite() {
            continue;
        }
        for b in a..ns {
            let (rb, mb) = smallest[b];
            if !rb.is_finite() {
                continue;
            }
            let bound = stable_time_step(table.get(a, b), ra * rb / (ra + rb), ma * mb / (ma + mb), ra.min(rb), implicit_normal);
            if bound < best.0 {
                best = (bound, format!("species {a} with species {b}"));
            }
        }
        for (w, wall) in walls.iter().enumerate() {
            let bound = stable_time_step(&wall.params, ra, ma, ra, implicit_normal);
            if bound < best.0 {
                best = (bound, format!("species {a} with wall {w}"));
            }
        }
    }
    best
}
