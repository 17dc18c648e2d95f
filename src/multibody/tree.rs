//! The kinematic tree: bodies in joint coordinates, forward kinematics and the
//! articulated-body algorithm (Featherstone), O(n) in the number of bodies.

use std::sync::Arc;

use nalgebra::{Cholesky, Matrix3, Matrix6, Vector3, Vector6};

use super::joint::Joint;
use super::spatial::{cross_force, cross_motion, linear, spatial, Transform};
use crate::guideway::track::TrackMotion;
use crate::guideway::{Alignment, CrossSection};

/// A rigid body with the joint connecting it to its parent.
#[derive(Debug, Clone)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// Mass [kg].
    pub mass: f64,
    /// Centre of mass in body coordinates [m].
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass in body axes [kg·m²].
    pub inertia_com: Matrix3<f64>,
    /// Spatial inertia about the body origin, body coordinates.
    pub inertia: Matrix6<f64>,
    /// Parent body index (always smaller than this body's index); `None` for the ground.
    pub parent: Option<usize>,
    /// The joint to the parent.
    pub joint: Joint,
    /// Transform from the parent body frame to the joint frame.
    pub tree: Transform,
    /// Offset of this joint's coordinates in `q`.
    pub q_offset: usize,
    /// Offset of this joint's velocities in `v`.
    pub v_offset: usize,
    /// `true` if no body has this one as parent.
    pub is_leaf: bool,
    /// `true` if `tree` is the identity (joint frame = parent frame).
    pub tree_is_identity: bool,
    /// For a leaf body, the constant inverse of the joint-space inertia `(Sᵀ I S)⁻¹`.
    pub leaf_d_inverse: Matrix6<f64>,
    /// For a 1-DOF leaf, the constant `U = I S`.
    pub leaf_u: Vector6<f64>,
    /// For a 1-DOF leaf, the constant articulated inertia it passes to its parent,
    /// `I − U D⁻¹ Uᵀ`.
    pub leaf_articulated: Matrix6<f64>,
    /// `true` if `tree`'s rotation is the identity (only a translation).
    pub tree_rotation_is_identity: bool,
    /// `true` if the body never rotates relative to its parent (prismatic or fixed joint,
    /// `tree` without rotation): its transforms skip the rotation products.
    pub pure_translation: bool,
    /// `true` for a free joint whose parent is a track frame: its velocity coordinates are
    /// the body's *absolute* spatial velocity in body axes (not the velocity relative to
    /// the frame), so the motion stays continuous where the frame's rotation rate steps
    /// (section joints); its positions stay relative to the frame.
    pub absolute_velocity: bool,
}

impl Body {
    /// Spatial momentum `I v` [N·m·s; N·s] of a body-axes spatial velocity, using the
    /// structure of a rigid-body inertia (cheaper than the 6×6 product).
    #[inline]
    pub fn momentum(&self, velocity: &Vector6<f64>) -> Vector6<f64> {
        let w = super::spatial::angular(velocity);
        let v = linear(velocity);
        let c = self.com;
        let lin = self.mass * (v - c.cross(&w));
        spatial(&(self.inertia_com * w + c.cross(&lin)), &lin)
    }
}

/// Per-body kinematic and dynamic scratch, sized once per workspace.
#[derive(Debug, Clone, Default)]
pub struct BodyScratch {
    /// Parent → body transform.
    pub x_up: Transform,
    /// World → body transform (`trans` is the body origin in world coordinates).
    pub x_world: Transform,
    /// Spatial velocity in body coordinates.
    pub velocity: Vector6<f64>,
    /// Velocity-product acceleration `v × S q̇`; for a track frame, its prescribed spatial
    /// acceleration.
    pub bias: Vector6<f64>,
    /// The cross-section of the track frame this body descends from (itself, for a track
    /// frame), `None` without one: where rail lookups on its points start.
    pub track: Option<CrossSection>,
    /// Spatial acceleration in body coordinates (after [`Tree::forward_dynamics_inplace`]).
    pub acceleration: Vector6<f64>,
    /// External force on the body at its origin in body coordinates (input to the dynamics).
    pub external_force: Vector6<f64>,
    articulated_inertia: Matrix6<f64>,
    articulated_bias: Vector6<f64>,
    u_column: Vector6<f64>,
    d_inverse: Matrix6<f64>,
    free_cholesky: Option<Cholesky<f64, nalgebra::Const<6>>>,
    u_vector: Vector6<f64>,
}

impl BodyScratch {
    /// Body → world rotation matrix.
    #[inline]
    pub fn rotation(&self) -> Matrix3<f64> {
        self.x_world.rot.transpose()
    }

    /// Body origin in world coordinates [m].
    #[inline]
    pub fn origin(&self) -> Vector3<f64> {
        self.x_world.trans
    }

    /// World position of a point given in body coordinates [m].
    #[inline]
    pub fn point_position(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.x_world.trans + self.x_world.rot.tr_mul(local)
    }

    /// World velocity of a point given in body coordinates [m/s].
    #[inline]
    pub fn point_velocity(&self, local: &Vector3<f64>) -> Vector3<f64> {
        let w = super::spatial::angular(&self.velocity);
        let v = linear(&self.velocity);
        self.x_world.rot.tr_mul(&(v + w.cross(local)))
    }

    /// Adds a world force [N] acting at a world point [m] and a world moment [N·m].
    #[inline]
    pub fn add_world_wrench_at(
        &mut self,
        point: &Vector3<f64>,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
    ) {
        let local = self.x_world.rot * (point - self.x_world.trans);
        let f = self.x_world.rot * force;
        self.external_force += spatial(&(local.cross(&f) + self.x_world.rot * moment), &f);
    }

    /// Adds a force [N] through the body origin and a moment [N·m], both in body axes.
    #[inline]
    pub fn add_body_force(&mut self, force: &Vector3<f64>, moment: &Vector3<f64>) {
        self.external_force += spatial(moment, force);
    }

    /// Classical acceleration of the body origin in world coordinates [m/s²].
    pub fn origin_acceleration_world(&self) -> Vector3<f64> {
        let w = super::spatial::angular(&self.velocity);
        let a = linear(&self.acceleration) + w.cross(&linear(&self.velocity));
        self.x_world.rot.tr_mul(&a)
    }
}

/// A tree of rigid bodies in topological order (every parent before its children).
#[derive(Debug, Clone)]
pub struct Tree {
    /// The bodies.
    pub bodies: Vec<Body>,
    /// Gravity in the world frame [m/s²].
    pub gravity: Vector3<f64>,
    /// Number of position coordinates.
    pub nq: usize,
    /// Number of velocity coordinates.
    pub nv: usize,
    /// The guideway's alignment that track frames follow (`None`: no track frames).
    pub guideway: Option<Arc<Alignment>>,
}

impl Tree {
    /// Builds the tree, assigning coordinate offsets and leaf data. `bodies` must be in
    /// topological order with parents before children.
    pub fn new(mut bodies: Vec<Body>, gravity: Vector3<f64>) -> Self {
        let (mut nq, mut nv) = (0, 0);
        let n = bodies.len();
        let mut has_child = vec![false; n];
        let parents: Vec<Joint> = bodies.iter().map(|b| b.joint).collect();
        for b in &bodies {
            if let Some(p) = b.parent {
                has_child[p] = true;
            }
        }
        for (k, b) in bodies.iter_mut().enumerate() {
            b.q_offset = nq;
            b.v_offset = nv;
            nq += b.joint.nq();
            nv += b.joint.nv();
            b.is_leaf = !has_child[k];
            b.absolute_velocity = matches!(b.joint, Joint::Free)
                && b.parent
                    .is_some_and(|p| matches!(parents[p], Joint::Track(_)));
            b.tree_is_identity = b.tree == Transform::identity();
            b.tree_rotation_is_identity = b.tree.rot == Matrix3::identity();
            b.pure_translation = b.tree_rotation_is_identity
                && matches!(b.joint, Joint::Prismatic { .. } | Joint::Fixed);
            if let Joint::Prismatic { .. } | Joint::Revolute { .. } = b.joint {
                let axis = b.joint.motion(&[1.0]);
                b.leaf_u = b.inertia * axis;
                b.leaf_articulated =
                    b.inertia - b.leaf_u * b.leaf_u.transpose() / axis.dot(&b.leaf_u);
            }
            b.leaf_d_inverse = joint_space_inverse(&b.joint, &b.inertia);
        }
        Self {
            bodies,
            gravity,
            nq,
            nv,
            guideway: None,
        }
    }

    /// The same tree whose track frames follow `alignment`.
    pub fn with_guideway(mut self, alignment: Arc<Alignment>) -> Self {
        self.guideway = Some(alignment);
        self
    }

    /// Pose (world → frame), spatial velocity and spatial acceleration (frame coordinates)
    /// of a track frame at time `t` [s], and its cross-section.
    ///
    /// With `s(t)`, `ṡ`, `s̈` from `motion` and the alignment's heading `ψ`, curvature `κ`,
    /// curvature rate `κ'`, cant `φ` and cant rate `φ'` at `s` (clamped to the alignment;
    /// `φ'' = 0` within a section): the frame rotates at `ω = ṡ (κ ẑ + φ' t)`, i.e.
    /// `ṡ (φ', κ sin φ, κ cos φ)` in its own axes, and its origin moves at `ṡ t`. Its
    /// spatial acceleration is `[ω̇; a_O − ω × v_O]` with
    /// `ω̇ = s̈ (φ', κ sin φ, κ cos φ) + ṡ² (0, κ' sin φ + κ φ' cos φ, κ' cos φ − κ φ' sin φ)`
    /// and `a_O − ω × v_O = (s̈, 0, 0)` (the centripetal `ṡ² κ n_h` is exactly `ω × v_O`).
    /// At a section joint the side is that of `mode_time` [s] (the middle of the step).
    pub fn track_frame_motion(
        alignment: &Alignment,
        motion: &TrackMotion,
        t: f64,
        mode_time: f64,
    ) -> (Transform, Vector6<f64>, Vector6<f64>, CrossSection) {
        let (s, s_rate) = motion.station(t);
        let section = CrossSection::at_beside(alignment, s, motion.station(mode_time).0);
        let (sin_cant, cos_cant) = section.cant_sin_cos;
        let (kappa, kappa_rate, cant_rate) =
            (section.curvature, section.curvature_rate, section.cant_rate);
        let turn = Vector3::new(cant_rate, kappa * sin_cant, kappa * cos_cant);
        let turn_rate = Vector3::new(
            0.0,
            kappa_rate * sin_cant + kappa * cant_rate * cos_cant,
            kappa_rate * cos_cant - kappa * cant_rate * sin_cant,
        );
        let s_accel = motion.acceleration;
        let rot = Matrix3::from_rows(&[
            section.along.transpose(),
            section.left().transpose(),
            section.up().transpose(),
        ]);
        (
            Transform {
                rot,
                trans: section.origin,
            },
            spatial(&(turn * s_rate), &Vector3::new(s_rate, 0.0, 0.0)),
            spatial(
                &(turn * s_accel + turn_rate * (s_rate * s_rate)),
                &Vector3::new(s_accel, 0.0, 0.0),
            ),
            section,
        )
    }

    /// Fresh per-body scratch for this tree.
    pub fn scratch(&self) -> Vec<BodyScratch> {
        vec![BodyScratch::default(); self.bodies.len()]
    }

    /// The velocity of body `k`'s joint relative to its parent, body axes: its velocity
    /// coordinates `v`, or for an absolute-velocity body `v − X v_parent` (after
    /// [`Tree::kinematics_inplace`]).
    #[inline]
    pub fn relative_joint_velocity(
        &self,
        k: usize,
        v: &[f64],
        scratch: &[BodyScratch],
    ) -> Vector6<f64> {
        let body = &self.bodies[k];
        let own = Vector6::from_column_slice(v);
        match (body.absolute_velocity, body.parent) {
            (true, Some(p)) => own - scratch[k].x_up.apply_motion(&scratch[p].velocity),
            _ => own,
        }
    }

    /// Converts the velocity coordinates `v` of absolute-velocity bodies from velocities
    /// relative to their track frame (as a spec gives them) to absolute ones, at time `t`
    /// [s] and coordinates `q`.
    pub fn absolute_velocities_inplace(&self, t: f64, q: &[f64], v: &mut [f64]) {
        for body in &self.bodies {
            let (Some(p), true) = (body.parent, body.absolute_velocity) else {
                continue;
            };
            let (Joint::Track(motion), Some(alignment)) = (&self.bodies[p].joint, &self.guideway)
            else {
                continue;
            };
            let (_, frame_velocity, _, _) = Self::track_frame_motion(alignment, motion, t, t);
            let qj = &q[body.q_offset..body.q_offset + 7];
            let joint_transform = body.joint.transform(qj);
            let x_up = if body.tree_is_identity {
                joint_transform
            } else {
                joint_transform.compose(&body.tree)
            };
            let vj = &mut v[body.v_offset..body.v_offset + 6];
            let absolute = Vector6::from_column_slice(vj) + x_up.apply_motion(&frame_velocity);
            vj.copy_from_slice(absolute.as_slice());
        }
    }

    /// Forward kinematics at time `t` [s] (track frames move with it; `mode_time` [s]
    /// picks the side of a section joint): poses, velocities and bias accelerations of all
    /// bodies, and the gravity force on each body written into its `external_force` (the
    /// starting point for force elements to add to).
    pub fn kinematics_inplace(
        &self,
        (t, mode_time): (f64, f64),
        q: &[f64],
        v: &[f64],
        scratch: &mut [BodyScratch],
    ) {
        for (k, body) in self.bodies.iter().enumerate() {
            if let (Joint::Track(motion), Some(alignment)) = (&body.joint, &self.guideway) {
                let (x_world, velocity, acceleration, section) =
                    Self::track_frame_motion(alignment, motion, t, mode_time);
                let s = &mut scratch[k];
                s.x_up = x_world;
                s.x_world = x_world;
                s.velocity = velocity;
                s.bias = acceleration;
                s.track = Some(section);
                s.external_force = Vector6::zeros();
                continue;
            }
            let qj = &q[body.q_offset..body.q_offset + body.joint.nq()];
            let vj = &v[body.v_offset..body.v_offset + body.joint.nv()];
            let joint_transform = body.joint.transform(qj);
            let x_up = if body.tree_is_identity {
                joint_transform
            } else if body.tree_rotation_is_identity {
                Transform {
                    rot: joint_transform.rot,
                    trans: body.tree.trans + joint_transform.trans,
                }
            } else {
                joint_transform.compose(&body.tree)
            };
            let joint_velocity = body.joint.motion(vj);
            let (x_world, velocity, bias, track) = match body.parent {
                Some(p) => {
                    let parent = &scratch[p];
                    let track = parent.track;
                    let (x_world, carried) = if body.pure_translation {
                        let w = super::spatial::angular(&parent.velocity);
                        let v = linear(&parent.velocity);
                        (
                            Transform {
                                rot: parent.x_world.rot,
                                trans: parent.x_world.trans
                                    + parent.x_world.rot.tr_mul(&x_up.trans),
                            },
                            spatial(&w, &(v - x_up.trans.cross(&w))),
                        )
                    } else {
                        (
                            x_up.compose(&parent.x_world),
                            x_up.apply_motion(&parent.velocity),
                        )
                    };
                    if body.absolute_velocity {
                        // The coordinates are the absolute velocity; the joint's own is
                        // what the frame does not carry.
                        let relative = joint_velocity - carried;
                        (
                            x_world,
                            joint_velocity,
                            cross_motion(&joint_velocity, &relative),
                            track,
                        )
                    } else {
                        let vel = carried + joint_velocity;
                        (x_world, vel, cross_motion(&vel, &joint_velocity), track)
                    }
                }
                None => (x_up, joint_velocity, Vector6::zeros(), None),
            };
            let s = &mut scratch[k];
            s.x_up = x_up;
            s.x_world = x_world;
            s.velocity = velocity;
            s.bias = bias;
            s.track = track;
            let weight = x_world.rot * (self.gravity * body.mass);
            s.external_force = spatial(&body.com.cross(&weight), &weight);
        }
    }

    /// Articulated-body algorithm: joint accelerations `qdd` [m/s², rad/s²] from the
    /// kinematics and `external_force` in `scratch` and the joint forces `joint_force`
    /// (N or N·m, one per velocity coordinate). Also fills each body's `acceleration`.
    pub fn forward_dynamics_inplace(
        &self,
        scratch: &mut [BodyScratch],
        joint_force: &[f64],
        qdd: &mut [f64],
    ) {
        // A leaf's articulated inertia is its own rigid inertia: it is read from the body
        // instead of being copied.
        for (body, s) in self.bodies.iter().zip(scratch.iter_mut()) {
            if !body.is_leaf {
                s.articulated_inertia = body.inertia;
            }
            s.articulated_bias =
                cross_force(&s.velocity, &body.momentum(&s.velocity)) - s.external_force;
        }
        for k in (0..self.bodies.len()).rev() {
            let body = &self.bodies[k];
            let s = &mut scratch[k];
            let tau = &joint_force[body.v_offset..body.v_offset + body.joint.nv()];
            let ia = if body.is_leaf {
                &body.inertia
            } else {
                &s.articulated_inertia
            };
            let pa = s.articulated_bias;
            match body.joint {
                Joint::Free => {
                    // U = I^A and D = I^A: only D⁻¹ of an inner body needs computing.
                    if !body.is_leaf {
                        s.free_cholesky = Cholesky::new(*ia);
                    }
                    s.u_vector = Vector6::from_column_slice(tau) - pa;
                }
                Joint::Fixed | Joint::Track(_) => {}
                Joint::Prismatic { .. } | Joint::Revolute { .. } => {
                    let axis = body.joint.motion(&[1.0]);
                    let u = if body.is_leaf { body.leaf_u } else { ia * axis };
                    s.u_column = u;
                    if !body.is_leaf {
                        s.d_inverse[(0, 0)] = 1.0 / axis.dot(&u);
                    }
                    s.u_vector[0] = tau[0] - axis.dot(&pa);
                }
            }
            let Some(p) = body.parent else { continue };
            let translated = body.pure_translation;
            let up_inertia = |x: &Transform, i: &Matrix6<f64>| {
                if translated {
                    x.inertia_to_parent_translated(i)
                } else {
                    x.inertia_to_parent(i)
                }
            };
            let (to_parent_inertia, pa_child) = match body.joint {
                Joint::Free | Joint::Track(_) => continue,
                Joint::Fixed => (up_inertia(&s.x_up, ia), pa + ia * s.bias),
                Joint::Prismatic { .. } | Joint::Revolute { .. } => {
                    let u = s.u_column;
                    let push = u * (s.u_vector[0] / u.dot(&body.joint.motion(&[1.0])));
                    if body.is_leaf {
                        let ia_a = &body.leaf_articulated;
                        (up_inertia(&s.x_up, ia_a), pa + ia_a * s.bias + push)
                    } else {
                        let ia_a = ia - u * u.transpose() * s.d_inverse[(0, 0)];
                        (up_inertia(&s.x_up, &ia_a), pa + ia_a * s.bias + push)
                    }
                }
            };
            let to_parent_bias = s.x_up.apply_force_transpose(&pa_child);
            let ps = &mut scratch[p];
            ps.articulated_inertia += to_parent_inertia;
            ps.articulated_bias += to_parent_bias;
        }
        for k in 0..self.bodies.len() {
            let body = &self.bodies[k];
            let base = body.parent.map(|p| {
                let a_parent = scratch[p].acceleration;
                scratch[k].x_up.apply_motion(&a_parent) + scratch[k].bias
            });
            let s = &mut scratch[k];
            let out = &mut qdd[body.v_offset..body.v_offset + body.joint.nv()];
            let (ia, d_inverse) = if body.is_leaf {
                (&body.inertia, &body.leaf_d_inverse)
            } else {
                (&s.articulated_inertia, &s.d_inverse)
            };
            s.acceleration = match body.joint {
                Joint::Free => {
                    let rhs = match base {
                        Some(base) => s.u_vector - ia * base,
                        None => s.u_vector,
                    };
                    let acc = if body.is_leaf {
                        body.leaf_d_inverse * rhs
                    } else {
                        match &s.free_cholesky {
                            Some(c) => c.solve(&rhs),
                            None => Vector6::from_element(f64::NAN),
                        }
                    };
                    let total = base.unwrap_or_default() + acc;
                    // Absolute velocity coordinates change at the body's own acceleration.
                    out.copy_from_slice(if body.absolute_velocity {
                        total.as_slice()
                    } else {
                        acc.as_slice()
                    });
                    total
                }
                Joint::Fixed => base.unwrap_or_default(),
                Joint::Track(_) => s.bias,
                Joint::Prismatic { .. } | Joint::Revolute { .. } => {
                    let base = base.unwrap_or_default();
                    let u = s.u_column;
                    let acc = d_inverse[(0, 0)] * (s.u_vector[0] - u.dot(&base));
                    out[0] = acc;
                    base + body.joint.motion(&[acc])
                }
            };
        }
    }

    /// Kinetic energy [J] from the velocities in `scratch`.
    pub fn kinetic_energy(&self, scratch: &[BodyScratch]) -> f64 {
        self.bodies
            .iter()
            .zip(scratch)
            .map(|(b, s)| 0.5 * s.velocity.dot(&b.momentum(&s.velocity)))
            .sum()
    }

    /// Gravitational potential energy [J] relative to the world origin.
    pub fn potential_energy(&self, scratch: &[BodyScratch]) -> f64 {
        self.bodies
            .iter()
            .zip(scratch)
            .map(|(b, s)| -b.mass * self.gravity.dot(&s.point_position(&b.com)))
            .sum()
    }

    /// Total spatial momentum `[angular about the world origin; linear]` in world coordinates.
    pub fn momentum_world(&self, scratch: &[BodyScratch]) -> Vector6<f64> {
        self.bodies
            .iter()
            .zip(scratch)
            .map(|(b, s)| s.x_world.apply_force_transpose(&b.momentum(&s.velocity)))
            .sum()
    }
}

/// `(Sᵀ I S)⁻¹` of a joint for a body inertia (upper-left `nv × nv` block is meaningful).
fn joint_space_inverse(joint: &Joint, inertia: &Matrix6<f64>) -> Matrix6<f64> {
    match joint {
        Joint::Free => spd_inverse(inertia),
        Joint::Fixed | Joint::Track(_) => Matrix6::zeros(),
        Joint::Prismatic { .. } | Joint::Revolute { .. } => {
            let s = joint.motion(&[1.0]);
            let mut m = Matrix6::zeros();
            m[(0, 0)] = 1.0 / s.dot(&(inertia * s));
            m
        }
    }
}

/// Inverse of a symmetric positive-definite 6×6 matrix by Cholesky (no allocation).
fn spd_inverse(m: &Matrix6<f64>) -> Matrix6<f64> {
    match Cholesky::new(*m) {
        Some(c) => c.inverse(),
        None => Matrix6::from_element(f64::NAN),
    }
}
