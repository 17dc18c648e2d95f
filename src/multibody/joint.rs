//! Joints: the coordinates each joint adds and the motion they allow.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3, Vector6};

use super::spatial::Transform;
use crate::guideway::track::TrackMotion;

/// A joint between a body and its parent, in the joint frame fixed on the parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Joint {
    /// 6 DOF. Coordinates `[x, y, z, qw, qx, qy, qz]`: body origin in the joint frame [m] and
    /// the unit quaternion body → joint frame. Velocities `[ω; v]`: angular velocity [rad/s]
    /// and origin velocity [m/s] relative to the parent, both in body axes.
    Free,
    /// 0 DOF: the body frame coincides with the joint frame.
    Fixed,
    /// 1 DOF: translation `s` [m] along the unit `axis`.
    Prismatic {
        /// Unit axis in joint-frame (= body) coordinates.
        axis: Vector3<f64>,
    },
    /// 1 DOF: rotation `θ` [rad] about the unit `axis` through the joint-frame origin.
    Revolute {
        /// Unit axis in joint-frame (= body) coordinates.
        axis: Vector3<f64>,
    },
    /// 0 DOF, prescribed: the body is the track frame of the guideway at `s(t)` (a root
    /// only; its pose, velocity and acceleration come from the alignment, see
    /// [`super::Tree::kinematics_inplace`]).
    Track(TrackMotion),
}

impl Joint {
    /// Number of position coordinates.
    pub fn nq(&self) -> usize {
        match self {
            Joint::Free => 7,
            Joint::Fixed | Joint::Track(_) => 0,
            Joint::Prismatic { .. } | Joint::Revolute { .. } => 1,
        }
    }

    /// Number of velocity coordinates (degrees of freedom).
    pub fn nv(&self) -> usize {
        match self {
            Joint::Free => 6,
            Joint::Fixed | Joint::Track(_) => 0,
            Joint::Prismatic { .. } | Joint::Revolute { .. } => 1,
        }
    }

    /// Rest coordinates (identity pose).
    pub fn rest_q(&self) -> Vec<f64> {
        match self {
            Joint::Free => vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            Joint::Fixed | Joint::Track(_) => vec![],
            _ => vec![0.0],
        }
    }

    /// Plücker transform from the joint frame to the body frame, `X_J(q)`.
    #[inline]
    pub fn transform(&self, q: &[f64]) -> Transform {
        match self {
            Joint::Free => {
                let rot = quaternion_matrix(&q[3..7]);
                Transform {
                    rot: rot.transpose(),
                    trans: Vector3::new(q[0], q[1], q[2]),
                }
            }
            Joint::Fixed | Joint::Track(_) => Transform::identity(),
            Joint::Prismatic { axis } => Transform {
                rot: Matrix3::identity(),
                trans: axis * q[0],
            },
            Joint::Revolute { axis } => {
                let rot = UnitQuaternion::from_scaled_axis(axis * q[0]).to_rotation_matrix();
                Transform {
                    rot: rot.matrix().transpose(),
                    trans: Vector3::zeros(),
                }
            }
        }
    }

    /// Relative spatial velocity `S q̇` in body coordinates from the joint velocities `v`.
    #[inline]
    pub fn motion(&self, v: &[f64]) -> Vector6<f64> {
        match self {
            Joint::Free => Vector6::new(v[0], v[1], v[2], v[3], v[4], v[5]),
            Joint::Fixed | Joint::Track(_) => Vector6::zeros(),
            Joint::Prismatic { axis } => {
                Vector6::new(0.0, 0.0, 0.0, axis.x * v[0], axis.y * v[0], axis.z * v[0])
            }
            Joint::Revolute { axis } => {
                Vector6::new(axis.x * v[0], axis.y * v[0], axis.z * v[0], 0.0, 0.0, 0.0)
            }
        }
    }

    /// Writes the time derivative of the coordinates `q̇` from `q` and `v` into `q_rate`.
    #[inline]
    pub fn q_rate_into(&self, q: &[f64], v: &[f64], q_rate: &mut [f64]) {
        match self {
            Joint::Free => {
                let rot = quaternion_matrix(&q[3..7]);
                let lin = rot * Vector3::new(v[3], v[4], v[5]);
                q_rate[0] = lin.x;
                q_rate[1] = lin.y;
                q_rate[2] = lin.z;
                // q̇ = ½ q ⊗ (0, ω), ω in body axes.
                let (w, x, y, z) = (q[3], q[4], q[5], q[6]);
                let (p, r, s) = (v[0], v[1], v[2]);
                q_rate[3] = 0.5 * (-x * p - y * r - z * s);
                q_rate[4] = 0.5 * (w * p + y * s - z * r);
                q_rate[5] = 0.5 * (w * r + z * p - x * s);
                q_rate[6] = 0.5 * (w * s + x * r - y * p);
            }
            Joint::Fixed | Joint::Track(_) => {}
            Joint::Prismatic { .. } | Joint::Revolute { .. } => q_rate[0] = v[0],
        }
    }

    /// Projects the coordinates back onto their manifold (unit quaternion).
    #[inline]
    pub fn normalize_q_inplace(&self, q: &mut [f64]) {
        if let Joint::Free = self {
            let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
            if n > 0.0 && n.is_finite() {
                for c in &mut q[3..7] {
                    *c /= n;
                }
            }
        }
    }
}

/// Rotation matrix of a quaternion `[w, x, y, z]`, normalised on the fly so that RK
/// stages slightly off the unit sphere still give a rotation.
#[inline]
pub fn quaternion_matrix(q: &[f64]) -> Matrix3<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let n2 = w * w + x * x + y * y + z * z;
    let s = 2.0 / n2;
    let (xx, yy, zz) = (x * x * s, y * y * s, z * z * s);
    let (xy, xz, yz) = (x * y * s, x * z * s, y * z * s);
    let (wx, wy, wz) = (w * x * s, w * y * s, w * z * s);
    Matrix3::new(
        1.0 - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - xx - yy,
    )
}

/// Unit quaternion from `[w, x, y, z]` (normalised).
pub fn unit_quaternion(q: &[f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_matrix_matches_nalgebra() {
        let q = UnitQuaternion::from_euler_angles(0.2, -0.4, 1.1);
        let c = q.coords; // [x, y, z, w]
        let m = quaternion_matrix(&[c[3], c[0], c[1], c[2]]);
        assert!((m - q.to_rotation_matrix().matrix()).norm() < 1e-14);
    }

    #[test]
    fn quaternion_rate_is_finite_difference_of_rotation() {
        // R(q + h q̇) ≈ R(q) + h R(q) ω×, the body-axes angular velocity convention.
        let q = UnitQuaternion::from_euler_angles(0.3, 0.1, -0.7);
        let c = q.coords;
        let qv = [0.0, 0.0, 0.0, c[3], c[0], c[1], c[2]];
        let v = [0.4, -0.3, 0.8, 0.0, 0.0, 0.0];
        let mut rate = [0.0; 7];
        Joint::Free.q_rate_into(&qv, &v, &mut rate);
        let h = 1e-7;
        let qp: Vec<f64> = (3..7).map(|k| qv[k] + h * rate[k]).collect();
        let qm: Vec<f64> = (3..7).map(|k| qv[k] - h * rate[k]).collect();
        let dr = (quaternion_matrix(&qp) - quaternion_matrix(&qm)) / (2.0 * h);
        let r = quaternion_matrix(&qv[3..7]);
        let expected = r * super::super::spatial::skew(&Vector3::new(v[0], v[1], v[2]));
        assert!((dr - expected).norm() < 1e-7);
    }
}
