//! Force elements between two markers: spring-damper, 6-DOF bushing (and the air spring
//! built on it), torsion spring, unilateral end stop, and a constant external force.
//!
//! Every element computes a world force `F` and moment `M` on marker `i`'s body, applied
//! at `i`'s origin; the reaction `−F`, `−M` acts on marker `j`'s body at the same world
//! point, so action and reaction balance in force and in moment.

use nalgebra::{Vector3, Vector6};

use super::markers::{Marker, MarkerState};
use super::spatial::rotation_vector;
use super::stop::Contact;
use super::tree::BodyScratch;

/// What an element does.
#[derive(Debug, Clone, PartialEq)]
pub enum ElementKind {
    /// Tension `T = preload + k (L − free_length) + d L̇` along the markers' line.
    Spring {
        /// [N/m]
        stiffness: f64,
        /// [N·s/m]
        damping: f64,
        /// [m]
        free_length: f64,
        /// [N]
        preload: f64,
    },
    /// Wrench on `i` in `j` axes: `preload − K (u − offset) − C u̇`, `u = [d; θ]`.
    Bushing {
        /// Diagonal `[kx, ky, kz, krx, kry, krz]` [N/m, N·m/rad].
        stiffness: Vector6<f64>,
        /// Diagonal damping [N·s/m, N·m·s/rad].
        damping: Vector6<f64>,
        /// Unloaded displacement [m, rad].
        offset: Vector6<f64>,
        /// Constant wrench [N, N·m].
        preload: Vector6<f64>,
        /// `false` when the rotational stiffness and damping are zero (air spring): the
        /// rotation vector is then not computed.
        rotational: bool,
    },
    /// Moment on `i` about `j`'s z: `preload − k (φ − free_angle) − d φ̇`.
    Torsion {
        /// [N·m/rad]
        stiffness: f64,
        /// [N·m·s/rad]
        damping: f64,
        /// [rad]
        free_angle: f64,
        /// [N·m]
        preload: f64,
    },
    /// One-sided contact along `j`'s z when `s` leaves `[lower, upper]`.
    Stop {
        /// [m] (`−∞`: none)
        lower: f64,
        /// [m] (`+∞`: none)
        upper: f64,
        /// [N/m]
        stiffness: f64,
        /// [N·s/m]
        damping: f64,
    },
    /// Constant world force [N] and moment [N·m] on `i`, no reaction.
    Force {
        /// [N]
        force: Vector3<f64>,
        /// [N·m]
        moment: Vector3<f64>,
    },
}

/// A force element.
#[derive(Debug, Clone)]
pub struct ForceElement {
    /// Unique name.
    pub name: String,
    /// Marker `i` (action).
    pub marker_i: usize,
    /// Marker `j` (reaction); equal to `marker_i` for [`ElementKind::Force`].
    pub marker_j: usize,
    /// Behaviour.
    pub kind: ElementKind,
}

/// What an element evaluation produced.
#[derive(Debug, Clone, Copy, Default)]
pub struct ElementOutput {
    /// World force on `i` [N].
    pub force: Vector3<f64>,
    /// World moment on `i` [N·m] (besides the force's own moment about its point).
    pub moment: Vector3<f64>,
    /// Stop side in contact ([`Contact::Landing`] for the upper limit, [`Contact::Rail`]
    /// for the lower), or [`Contact::None`].
    pub contact: Contact,
    /// A stop's travel `s` [m] (0 for other elements).
    pub travel: f64,
}

impl ForceElement {
    /// The travel `s = z_j · (r_i − r_j)` [m] of a stop's markers.
    #[inline]
    pub fn stop_travel(a: &MarkerState, b: &MarkerState) -> f64 {
        b.rotation.column(2).dot(&(a.position - b.position))
    }

    /// Force and moment on marker `i` for the two markers' states.
    pub fn evaluate(&self, a: &MarkerState, b: &MarkerState) -> ElementOutput {
        let mut out = ElementOutput::default();
        match &self.kind {
            ElementKind::Spring {
                stiffness,
                damping,
                free_length,
                preload,
            } => {
                let delta = a.position - b.position;
                let length = delta.norm();
                if length > 0.0 {
                    let u = delta / length;
                    let rate = u.dot(&(a.velocity - b.velocity));
                    let tension = preload + stiffness * (length - free_length) + damping * rate;
                    out.force = -tension * u;
                }
            }
            ElementKind::Bushing {
                stiffness,
                damping,
                offset,
                preload,
                rotational,
            } => {
                let rj = b.rotation;
                let d = rj.tr_mul(&(a.position - b.position));
                let w_j = rj.tr_mul(&b.angular_velocity);
                let d_rate = rj.tr_mul(&(a.velocity - b.velocity)) - w_j.cross(&d);
                let (theta, theta_rate) = if *rotational {
                    (
                        rotation_vector(&rj.tr_mul(&a.rotation)),
                        rj.tr_mul(&(a.angular_velocity - b.angular_velocity)),
                    )
                } else {
                    (Vector3::zeros(), Vector3::zeros())
                };
                let u = Vector6::new(d.x, d.y, d.z, theta.x, theta.y, theta.z);
                let u_rate = Vector6::new(
                    d_rate.x,
                    d_rate.y,
                    d_rate.z,
                    theta_rate.x,
                    theta_rate.y,
                    theta_rate.z,
                );
                let w = preload
                    - stiffness.component_mul(&(u - offset))
                    - damping.component_mul(&u_rate);
                out.force = rj * Vector3::new(w[0], w[1], w[2]);
                out.moment = rj * Vector3::new(w[3], w[4], w[5]);
            }
            ElementKind::Torsion {
                stiffness,
                damping,
                free_angle,
                preload,
            } => {
                let axis = b.rotation.column(2).into_owned();
                let x_i = b.rotation.tr_mul(&a.rotation.column(0).into_owned());
                let angle = x_i.y.atan2(x_i.x);
                let rate = axis.dot(&(a.angular_velocity - b.angular_velocity));
                out.moment = (preload - stiffness * (angle - free_angle) - damping * rate) * axis;
            }
            ElementKind::Stop {
                lower,
                upper,
                stiffness,
                damping,
            } => {
                let axis = b.rotation.column(2).into_owned();
                let s = Self::stop_travel(a, b);
                out.travel = s;
                let rate = axis.dot(&(a.velocity - b.velocity));
                if s > *upper {
                    out.contact = Contact::Landing;
                    out.force = -(stiffness * (s - upper) + damping * rate).max(0.0) * axis;
                } else if s < *lower {
                    out.contact = Contact::Rail;
                    out.force = (stiffness * (lower - s) - damping * rate).max(0.0) * axis;
                }
            }
            ElementKind::Force { force, moment } => {
                out.force = *force;
                out.moment = *moment;
            }
        }
        out
    }

    /// Evaluates the element from the markers' current `states` and adds its action and
    /// reaction to the bodies.
    #[inline]
    pub fn apply(
        &self,
        markers: &[Marker],
        states: &[MarkerState],
        bodies: &mut [BodyScratch],
    ) -> ElementOutput {
        let (a, b) = (&states[self.marker_i], &states[self.marker_j]);
        let out = self.evaluate(a, b);
        if let Some(k) = markers[self.marker_i].body {
            bodies[k].add_world_wrench_at(&a.position, &out.force, &out.moment);
        }
        if !matches!(self.kind, ElementKind::Force { .. }) {
            if let Some(k) = markers[self.marker_j].body {
                bodies[k].add_world_wrench_at(&a.position, &-out.force, &-out.moment);
            }
        }
        out
    }
}
