//! Checkpoints: the full dynamical state, in the system's internal order, so that a
//! restored system continues bitwise as if never stopped.

use crate::contact::ContactHistory;
use crate::error::{DemError, Result};
use crate::neighbor::PairList;
use crate::observe::trackers_impl::EnergyTracker;
use crate::observe::{Trackers, Tracking};
use crate::state::Vec3;
use crate::system::System;
use crate::wall::Drive;

/// The state of a [`System`] at the end of a step: particles (internal order, with their
/// tags), the forces of that step (velocity Verlet starts the next step with them), the
/// neighbour list with its contact histories, wall histories, and the clock.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub tag: Vec<u32>,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    pub image: Vec<[i32; 3]>,
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
    /// Normal damping forces of that step per grain (the default rules' next prediction).
    pub damping: Vec<Vec3>,
    pub reference: Vec<Vec3>,
    pub pairs: Vec<[u32; 2]>,
    /// Contact histories of the pairs and of each wall with each particle.
    pub history: Vec<ContactHistory>,
    pub wall_history: Vec<Vec<ContactHistory>>,
    /// Phasors of a noise drive (empty otherwise).
    pub drive_phasor: Vec<[f64; 2]>,
    /// (theta, omega, torque) of each clump.
    pub clumps: Vec<[f64; 3]>,
    /// (z, vz, force) of the lid.
    pub lid: Option<[f64; 3]>,
    pub trackers: Trackers,
    pub step: u64,
    pub builds: u64,
}

impl System {
    pub fn snapshot(&self) -> Snapshot {
        let p = &self.parts;
        Snapshot {
            tag: p.tag.clone(),
            position: p.position.clone(),
            velocity: p.velocity.clone(),
            omega: p.omega.clone(),
            image: p.image.clone(),
            force: p.force.clone(),
            torque: p.torque.clone(),
            damping: p.damping.clone(),
            reference: self.reference.clone(),
            pairs: self.list.pairs.clone(),
            history: self.list.history.clone(),
            wall_history: self.wall_history.clone(),
            drive_phasor: match &self.drive {
                Drive::Noise(n) => n.phasor.clone(),
                _ => Vec::new(),
            },
            clumps: self.clumps.iter().map(|c| [c.theta, c.omega, c.torque]).collect(),
            lid: self.lid.map(|l| [l.z, l.vz, l.force]),
            trackers: self.trackers.clone(),
            step: self.step,
            builds: self.builds,
        }
    }

    /// Load a snapshot taken from a system built from the same configuration.
    pub fn restore(&mut self, s: &Snapshot) -> Result<()> {
        if (s.trackers.collective.is_some(), s.trackers.energy.is_some())
            != (self.trackers.collective.is_some(), self.trackers.energy.is_some())
        {
            return Err(DemError::BadCheckpoint("the tracked observables differ from the system's".into()));
        }
        self.load_state(s)?;
        self.trackers = s.trackers.clone();
        self.step = s.step;
        self.builds = s.builds;
        self.drive_now = self.drive.at(self.time());
        Ok(())
    }

    /// Start this system from the state of a snapshot of a system with the same walls and
    /// bodies (its time step and contact rules may differ): the particles with the forces of
    /// their last step, the contact histories, bodies and drive phases of the snapshot, at
    /// `time`, counted from step 0; this system's trackers start afresh (their first powers
    /// from a force evaluation of that state, whose forces are then put back). This is a
    /// new run from a checkpoint, a branch: `granrust accuracy` reruns a window of a run
    /// this way at other time steps. At the snapshot's own step and rules it continues the
    /// run up to the round-off of the clock (`time + k dt` instead of `(k0 + k) dt`).
    pub fn start_from(&mut self, s: &Snapshot, time: f64) -> Result<()> {
        let tracking = Tracking {
            collective_axis: self.trackers.collective.map(|c| c.axis),
            energy: self.trackers.energy.is_some(),
            walls: Vec::new(),
        };
        self.load_state(s)?;
        self.step = 0;
        self.start_time = time;
        self.drive_now = self.drive.at(self.time());
        self.trackers = Trackers::default();
        if tracking.energy {
            self.trackers.energy = Some(EnergyTracker::default());
        }
        self.compute_forces(0.0, None);
        self.load_state(s)?;
        self.start_tracking(&tracking);
        Ok(())
    }

    /// The dynamical state of a snapshot: particles, contact histories, drive phases, bodies.
    fn load_state(&mut self, s: &Snapshot) -> Result<()> {
        let n = self.len();
        let bad = |what: String| Err(DemError::BadCheckpoint(what));
        for (name, len) in [
            ("tag", s.tag.len()),
            ("position", s.position.len()),
            ("velocity", s.velocity.len()),
            ("omega", s.omega.len()),
            ("image", s.image.len()),
            ("force", s.force.len()),
            ("torque", s.torque.len()),
            ("damping", s.damping.len()),
            ("reference", s.reference.len()),
        ] {
            if len != n {
                return bad(format!("{name} has {len} entries for {n} particles"));
            }
        }
        if s.history.len() != s.pairs.len() {
            return bad(format!("{} contact histories for {} pairs", s.history.len(), s.pairs.len()));
        }
        if s.wall_history.len() != self.walls.len() {
            return bad(format!("wall histories for {} walls, system has {}", s.wall_history.len(), self.walls.len()));
        }
        let mut wall_history = Vec::with_capacity(self.walls.len());
        for (w, (wall, saved)) in self.walls.iter().zip(&s.wall_history).enumerate() {
            match wall.shape.histories_from(saved, n) {
                Some(h) => wall_history.push(h),
                None => return bad(format!("wall {w} has {} contact histories for {n} particles", saved.len())),
            }
        }
        if let Some(p) = s.pairs.iter().find(|p| p[0] >= p[1] || p[1] as usize >= n) {
            return bad(format!("pair {p:?} is not an ordered pair of particle slots"));
        }
        // Constants follow their tags into the snapshot's order.
        let slot = self.parts.slot_of_tag();
        let mut seen = vec![false; n];
        let mut order = Vec::with_capacity(n);
        for &t in &s.tag {
            if t as usize >= n || seen[t as usize] {
                return bad(format!("tags are not a permutation of 0..{n}"));
            }
            seen[t as usize] = true;
            order.push(slot[t as usize]);
        }
        self.parts.permute(&order);
        let p = &mut self.parts;
        p.position.clone_from(&s.position);
        p.velocity.clone_from(&s.velocity);
        p.omega.clone_from(&s.omega);
        p.image.clone_from(&s.image);
        p.force.clone_from(&s.force);
        p.torque.clone_from(&s.torque);
        p.damping.clone_from(&s.damping);
        self.reference.clone_from(&s.reference);
        self.list = PairList::from_parts(s.pairs.clone(), s.history.clone(), &s.reference, &self.domain);
        self.wall_history = wall_history;
        for gaps in &mut self.wall_gaps {
            gaps.invalidate();
        }
        if let Drive::Noise(n) = &mut self.drive {
            if s.drive_phasor.len() != n.phasor.len() {
                return bad(format!("{} drive phasors, the noise drive has {}", s.drive_phasor.len(), n.phasor.len()));
            }
            n.phasor.clone_from(&s.drive_phasor);
        }
        if s.clumps.len() != self.clumps.len() || s.lid.is_some() != self.lid.is_some() {
            return bad(format!("{} bodies and lid {:?} for a system with {} and {:?}", s.clumps.len(), s.lid.is_some(), self.clumps.len(), self.lid.is_some()));
        }
        for (c, st) in self.clumps.iter_mut().zip(&s.clumps) {
            (c.theta, c.omega, c.torque) = (st[0], st[1], st[2]);
        }
        if let (Some(l), Some(st)) = (&mut self.lid, s.lid) {
            (l.z, l.vz, l.force) = (st[0], st[1], st[2]);
        }
        self.slot = self.parts.slot_of_tag().into_iter().map(|i| i as u32).collect();
        Ok(())
    }
}
