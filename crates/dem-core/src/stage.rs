//! Changing a running system between the stages of its preparation (pour, settle, lid,
//! drive on), so that a scene's preparation is one system's history: the grains, their
//! contact histories and the bodies carry over; only what changes is rebuilt. After each
//! change the forces are those of the current state, evaluated as at the start of a run
//! (no shear increment), so that the next step starts consistently; the contact histories
//! are left as the last step made them.

use crate::body::Lid;
use crate::boundary::Domain;
use crate::contact::ContactHistory;
use crate::error::{DemError, Result};
use crate::neighbor::CellGrid;
use crate::observe::trackers_impl::EnergyTracker;
use crate::observe::{Trackers, Tracking};
use crate::state::Vec3;
use crate::system::{check_domain, stability_bound, System};
use crate::wall::{Drive, Shape, Wall, WallGaps};

impl System {
    /// Switch the container's drive: `drive` moves the walls flagged in `driven` (one flag
    /// per wall; the lid's plane moves by itself and cannot be driven).
    pub fn set_drive(&mut self, drive: Drive, driven: &[bool]) -> Result<()> {
        if driven.len() != self.walls.len() {
            return Err(DemError::InvalidParameter {
                name: "driven".into(),
                value: driven.len() as f64,
                expected: format!("one flag per wall ({})", self.walls.len()),
            });
        }
        if let Some(lid) = &self.lid {
            if driven[lid.wall] {
                return Err(DemError::InvalidParameter {
                    name: "driven".into(),
                    value: lid.wall as f64,
                    expected: "no flag on the lid's plane, which moves by itself".into(),
                });
            }
        }
        for (wall, &d) in self.walls.iter_mut().zip(driven) {
            wall.driven = d;
        }
        self.drive = drive;
        self.drive_now = self.drive.at(self.time());
        self.refresh();
        Ok(())
    }

    /// Add a wall of the container (before any lid, whose plane stays the last wall).
    pub fn add_wall(&mut self, wall: Wall) -> Result<()> {
        if self.lid.is_some() {
            return Err(DemError::InvalidParameter {
                name: "walls".into(),
                value: self.walls.len() as f64,
                expected: "the container's walls added before the lid".into(),
            });
        }
        wall.params.validate(&format!("wall[{}]", self.walls.len()))?;
        let bound = self.bound_with(&wall)?;
        self.push_wall(wall, false);
        self.stable_dt = bound;
        self.refresh();
        Ok(())
    }

    /// Set the torque applied to body `k` (N m; 0 for a free vane).
    pub fn set_applied_torque(&mut self, k: usize, torque: f64) -> Result<()> {
        if !torque.is_finite() {
            return Err(DemError::InvalidParameter { name: format!("body[{k}].torque"), value: torque, expected: "finite".into() });
        }
        let Some(c) = self.clumps.get_mut(k) else {
            return Err(DemError::InvalidParameter { name: "body".into(), value: k as f64, expected: format!("one of the {} bodies", self.clumps.len()) });
        };
        c.applied_torque = torque;
        self.refresh();
        Ok(())
    }

    /// The stability bound with `wall` added, refusing it if the time step exceeds it.
    fn bound_with(&self, wall: &Wall) -> Result<f64> {
        let walls = [self.walls.as_slice(), std::slice::from_ref(wall)].concat();
        let (bound, stiffest) = stability_bound(&self.parts, &self.table, &walls, self.implicit_normal());
        if self.dt > bound {
            return Err(DemError::TimeStepTooLarge { dt: self.dt, bound, contact: stiffest });
        }
        Ok(bound)
    }

    fn push_wall(&mut self, wall: Wall, recorded: bool) {
        let n = self.parts.len();
        self.wall_history.push(wall.shape.new_histories(n));
        self.walls.push(wall);
        self.wall_gaps.push(WallGaps::default());
        self.wall_record.push(Vec::new());
        self.wall_dissipation.push(Vec::new());
        self.recorded.push(recorded);
    }

    /// Put a lid on the grains: `wall` is its plane (horizontal, normal down, not driven),
    /// `mass` in kg; it becomes the system's last wall.
    pub fn add_lid(&mut self, wall: Wall, mass: f64) -> Result<()> {
        if self.lid.is_some() {
            return Err(DemError::InvalidParameter { name: "lid".into(), value: 1.0, expected: "no lid yet".into() });
        }
        if !(mass.is_finite() && mass > 0.0) {
            return Err(DemError::InvalidParameter { name: "lid.mass".into(), value: mass, expected: "> 0".into() });
        }
        wall.params.validate("lid")?;
        let height = match &wall.shape {
            Shape::Plane(p) if p.normal.z < -0.999_999 && !wall.driven => p.point.z,
            _ => {
                return Err(DemError::InvalidParameter {
                    name: "lid.wall".into(),
                    value: 0.0,
                    expected: "an undriven horizontal plane whose normal points down".into(),
                })
            }
        };
        let bound = self.bound_with(&wall)?;
        self.push_wall(wall, true);
        self.lid = Some(Lid { wall: self.walls.len() - 1, rest: height, z: height, vz: 0.0, mass, force: 0.0 });
        self.stable_dt = bound;
        self.refresh();
        Ok(())
    }

    /// Take the lid off (its plane, the last wall, goes with it).
    pub fn remove_lid(&mut self) -> Result<()> {
        let Some(lid) = self.lid.take() else {
            return Err(DemError::InvalidParameter { name: "lid".into(), value: 0.0, expected: "a lid to remove".into() });
        };
        debug_assert_eq!(lid.wall, self.walls.len() - 1);
        self.walls.pop();
        self.wall_history.pop();
        self.wall_gaps.pop();
        self.wall_record.pop();
        self.wall_dissipation.pop();
        self.recorded.pop();
        self.stable_dt = stability_bound(&self.parts, &self.table, &self.walls, self.implicit_normal()).0;
        self.refresh();
        Ok(())
    }

    /// Start the accumulating observables of `tracking` from now (those running before
    /// are dropped): Theta_c about the axis, the energy balance, the walls' force records.
    pub fn set_tracking(&mut self, tracking: &Tracking) -> Result<()> {
        if let Some(&w) = tracking.walls.iter().find(|&&w| w >= self.walls.len()) {
            return Err(DemError::InvalidParameter {
                name: "wall_force.wall".into(),
                value: w as f64,
                expected: format!("the index of one of the {} walls", self.walls.len()),
            });
        }
        for (w, flag) in self.recorded.iter_mut().enumerate() {
            *flag = tracking.walls.contains(&w) || self.lid.as_ref().is_some_and(|l| l.wall == w);
        }
        self.trackers = Trackers::default();
        if tracking.energy {
            self.trackers.energy = Some(EnergyTracker::default());
        }
        // the energy terms of the pair and wall passes are compiled in only when tracked
        self.refresh();
        self.start_tracking(tracking);
        Ok(())
    }

    /// A new domain (a taller one once the grains are poured and the drive will throw them
    /// up): every grain must be inside it.
    pub fn set_domain(&mut self, domain: Domain) -> Result<()> {
        for a in 0..3 {
            if domain.periodic[a] != self.domain.periodic[a]
                || (domain.periodic[a] && (domain.lo[a] != self.domain.lo[a] || domain.hi[a] != self.domain.hi[a]))
            {
                return Err(DemError::InvalidParameter {
                    name: format!("domain axis {a}"),
                    value: domain.hi[a] - domain.lo[a],
                    expected: "the same periodic axes and periods".into(),
                });
            }
        }
        check_domain(&domain, &self.parts)?;
        let range = 2.0 * self.parts.radius.iter().cloned().fold(0.0, f64::max) + self.skin;
        self.grid = CellGrid::new(&domain, range, self.parts.len());
        self.domain = domain;
        self.refresh();
        Ok(())
    }

    /// Count the time from `time` at step 0 (the run starts after the preparation), and the
    /// bodies' angles from their present orientation; the driven walls stand where the
    /// drive has them then, and the forces follow.
    pub fn restart_clock(&mut self, time: f64) {
        for c in &mut self.clumps {
            c.rebase_angle();
        }
        self.step = 0;
        self.start_time = time;
        self.drive_now = self.drive.at(self.time());
        self.refresh();
    }

    /// Move the grains, the bodies and the lid by `shift` (to where the drive puts the
    /// container when it starts).
    pub fn translate(&mut self, shift: Vec3) -> Result<()> {
        for x in self.parts.position.iter_mut().chain(self.reference.iter_mut()) {
            *x += shift;
        }
        for c in &mut self.clumps {
            c.centre += shift;
        }
        if let Some(lid) = &mut self.lid {
            lid.z += shift.z;
        }
        check_domain(&self.domain, &self.parts)?;
        self.refresh();
        Ok(())
    }

    /// The neighbour list, the forces and the bodies' loads of the current state.
    fn refresh(&mut self) {
        for gaps in &mut self.wall_gaps {
            gaps.invalidate();
        }
        // the passes add onto the zeros the kick leaves
        let p = &mut self.parts;
        for x in p.force.iter_mut().chain(p.torque.iter_mut()).chain(p.damping.iter_mut()) {
            *x = Vec3::zeros();
        }
        self.rebuild_neighbours(0.0);
        // The evaluation gives the forces and normal histories of the state, as a system
        // built from it has them; the shear of every lasting contact stays as the last step
        // left it (an evaluation at set-up would cap sliding shears at a normal force with
        // another rule's damping).
        let (pairs, walls) = (self.list.history.clone(), self.wall_history.clone());
        self.compute_forces(0.0, None);
        keep_shears(&mut self.list.history, &pairs);
        for (now, before) in self.wall_history.iter_mut().zip(&walls) {
            keep_shears(now, before);
        }
        self.update_bodies(None);
    }
}

/// The shears of `before` on the contacts of `now` that touch.
fn keep_shears(now: &mut [ContactHistory], before: &[ContactHistory]) {
    for (h, b) in now.iter_mut().zip(before) {
        if h.touched() {
            h.shear = b.shear;
        }
    }
}
