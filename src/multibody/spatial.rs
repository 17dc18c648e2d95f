//! Spatial (6D) vector algebra in Featherstone's convention.
//!
//! Motion vectors are `[ω; v]` (angular first), force vectors `[n; f]`, both expressed
//! in some frame at that frame's origin. A [`Transform`] `X_AB` maps motion vectors
//! from frame A to frame B coordinates.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Skew-symmetric cross-product matrix `r×` such that `r× u = r × u`.
#[inline]
pub fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// Angular part of a spatial vector.
#[inline]
pub fn angular(s: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(s[0], s[1], s[2])
}

/// Linear part of a spatial vector.
#[inline]
pub fn linear(s: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(s[3], s[4], s[5])
}

/// Spatial vector from its angular and linear parts.
#[inline]
pub fn spatial(ang: &Vector3<f64>, lin: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(ang.x, ang.y, ang.z, lin.x, lin.y, lin.z)
}

/// Motion cross product `v × m`.
#[inline]
pub fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (angular(v), linear(v));
    let (mw, ml) = (angular(m), linear(m));
    spatial(&w.cross(&mw), &(w.cross(&ml) + vl.cross(&mw)))
}

/// Force cross product `v ×* f`.
#[inline]
pub fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vl) = (angular(v), linear(v));
    let (n, fl) = (angular(f), linear(f));
    spatial(&(w.cross(&n) + vl.cross(&fl)), &w.cross(&fl))
}

/// Plücker transform from frame A to frame B: `rot` maps A coordinates to B
/// coordinates (`E`), `trans` is the position of B's origin in A coordinates (`r`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Rotation `E` taking A coordinates to B coordinates.
    pub rot: Matrix3<f64>,
    /// Position of B's origin, in A coordinates [m].
    pub trans: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }

    /// Transform to a frame whose origin is at `position` and whose axes are the columns
    /// of `orientation` (both in A coordinates): `E = orientationᵀ`, `r = position`.
    pub fn from_pose(orientation: &Matrix3<f64>, position: &Vector3<f64>) -> Self {
        Self {
            rot: orientation.transpose(),
            trans: *position,
        }
    }

    /// Maps a motion vector from A to B coordinates.
    #[inline]
    pub fn apply_motion(&self, m: &Vector6<f64>) -> Vector6<f64> {
        let w = angular(m);
        let v = linear(m);
        spatial(&(self.rot * w), &(self.rot * (v - self.trans.cross(&w))))
    }

    /// Maps a force vector from B back to A coordinates (`Xᵀ f`).
    #[inline]
    pub fn apply_force_transpose(&self, f: &Vector6<f64>) -> Vector6<f64> {
        let fa = self.rot.transpose() * linear(f);
        let na = self.rot.transpose() * angular(f) + self.trans.cross(&fa);
        spatial(&na, &fa)
    }

    /// Composition `self ∘ first`: first A→B, then `self` B→C, giving A→C.
    #[inline]
    pub fn compose(&self, first: &Transform) -> Transform {
        Transform {
            rot: self.rot * first.rot,
            trans: first.trans + first.rot.transpose() * self.trans,
        }
    }

    /// The 6×6 motion transform matrix.
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let e = self.rot;
        let erx = -e * skew(&self.trans);
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&erx);
        x
    }

    /// A symmetric (articulated) inertia `I_B` carried back to A coordinates, `Xᵀ I_B X`,
    /// by 3×3 blocks: with `I_B = [A B; Bᵀ C]` rotated into A's axes (`A' = Eᵀ A E`, …) and
    /// shifted by `r`: `[A' − B' r× − (B' r×)ᵀ − r× C' r×, B' + r× C'; ·, C']`.
    #[inline]
    pub fn inertia_to_parent(&self, inertia: &Matrix6<f64>) -> Matrix6<f64> {
        let e = self.rot;
        let a = inertia.fixed_view::<3, 3>(0, 0);
        let b = inertia.fixed_view::<3, 3>(0, 3);
        let c = inertia.fixed_view::<3, 3>(3, 3);
        shifted_inertia(
            &e.tr_mul(&(a * e)),
            &e.tr_mul(&(b * e)),
            &e.tr_mul(&(c * e)),
            &self.trans,
        )
    }

    /// [`Transform::inertia_to_parent`] for a transform without rotation (`E = 1`).
    #[inline]
    pub fn inertia_to_parent_translated(&self, inertia: &Matrix6<f64>) -> Matrix6<f64> {
        shifted_inertia(
            &inertia.fixed_view::<3, 3>(0, 0).into_owned(),
            &inertia.fixed_view::<3, 3>(0, 3).into_owned(),
            &inertia.fixed_view::<3, 3>(3, 3).into_owned(),
            &self.trans,
        )
    }
}

/// `[A − B r× − (B r×)ᵀ − r× C r×, B + r× C; ·, C]`: a symmetric spatial inertia whose
/// origin moves by `−r` (the blocks in the new axes).
#[inline]
fn shifted_inertia(
    a: &Matrix3<f64>,
    b: &Matrix3<f64>,
    c: &Matrix3<f64>,
    r: &Vector3<f64>,
) -> Matrix6<f64> {
    let rx = skew(r);
    let b_rx = b * rx;
    let b_new = b + rx * c;
    let a_new = a - b_rx - b_rx.transpose() - rx * (c * rx);
    let mut out = Matrix6::zeros();
    for i in 0..3 {
        for j in 0..3 {
            out[(i, j)] = a_new[(i, j)];
            out[(i, j + 3)] = b_new[(i, j)];
            out[(j + 3, i)] = b_new[(i, j)];
            out[(i + 3, j + 3)] = c[(i, j)];
        }
    }
    out
}

/// Spatial inertia about a body frame's origin of a rigid body of mass `mass` [kg] with
/// centre of mass `com` [m] and inertia tensor `inertia_com` [kg·m²] about the centre of
/// mass, all in body coordinates.
pub fn rigid_inertia(mass: f64, com: &Vector3<f64>, inertia_com: &Matrix3<f64>) -> Matrix6<f64> {
    let cx = skew(com);
    let mut i = Matrix6::zeros();
    let rot = inertia_com + mass * cx * cx.transpose();
    i.fixed_view_mut::<3, 3>(0, 0).copy_from(&rot);
    i.fixed_view_mut::<3, 3>(0, 3).copy_from(&(mass * cx));
    i.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(mass * cx.transpose()));
    i.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(mass * Matrix3::identity()));
    i
}

/// The rotation vector `θ·axis` [rad] of a rotation matrix, `θ` in `[0, π]`: the angle
/// from `atan2(|v|, (tr R − 1)/2)` with `v = vee(R − Rᵀ)/2 = sin θ · axis`, so rounding
/// that puts the trace past 3 (an `acos` of more than 1) gives a finite small vector.
/// Near `θ = π` the axis is taken from the symmetric part.
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let sin = v.norm();
    let cos = 0.5 * (r.trace() - 1.0);
    let angle = sin.atan2(cos);
    if sin > 1e-6 || cos > 0.0 {
        // θ/sin θ → 1 + θ²/6 as θ → 0.
        let scale = if sin > 1e-12 {
            angle / sin
        } else {
            1.0 + angle * angle / 6.0
        };
        return v * scale;
    }
    // θ ≈ π: the symmetric part (R + Rᵀ)/2 = cos θ I + (1 − cos θ) a aᵀ gives a aᵀ; its
    // largest diagonal entry picks the best-conditioned column.
    let outer = (0.5 * (r + r.transpose()) - Matrix3::identity() * cos) / (1.0 - cos);
    let k = (0..3)
        .max_by(|&i, &j| outer[(i, i)].total_cmp(&outer[(j, j)]))
        .unwrap_or(0);
    let mut axis = outer.column(k).into_owned();
    let norm = axis.norm();
    if norm > 0.0 {
        axis /= norm;
    }
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

#[cfg(test)]
mod tests {

    #[test]
    fn rotation_vectors_round_trip_from_zero_to_pi() {
        use nalgebra::Rotation3;
        for (k, angle) in [
            0.0,
            1e-14,
            1e-9,
            1e-5,
            0.3,
            1.0,
            2.5,
            3.1,
            std::f64::consts::PI - 6.5e-7,
        ]
        .iter()
        .enumerate()
        {
            let axis = Vector3::new(0.3 + k as f64, -0.7, 0.2 * k as f64 - 0.5).normalize();
            let r = Rotation3::from_scaled_axis(axis * *angle);
            let back = rotation_vector(r.matrix());
            assert!(
                (back - axis * *angle).norm() <= 1e-12 * angle.max(1.0),
                "{angle}: {back}"
            );
        }
        // π itself: either sign of the axis is the same rotation.
        let axis = Vector3::new(1.0, 2.0, -2.0) / 3.0;
        let back =
            rotation_vector(Rotation3::from_scaled_axis(axis * std::f64::consts::PI).matrix());
        assert!((back.norm() - std::f64::consts::PI).abs() < 1e-9);
        assert!(back.normalize().dot(&axis).abs() > 1.0 - 1e-9);
    }

    #[test]
    fn a_rounded_identity_with_its_trace_past_three_gives_a_small_finite_vector() {
        // The bushing case: nalgebra's acos-based angle is NaN here.
        let mut r = Matrix3::<f64>::identity() * (1.0 + 4.5e-16);
        r[(1, 0)] = 4.5e-9;
        r[(0, 1)] = -4.5e-9;
        let theirs = nalgebra::Rotation3::from_matrix_unchecked(r).scaled_axis();
        assert!(theirs.iter().any(|v| v.is_nan()));
        let v = rotation_vector(&r);
        assert!((v - Vector3::new(0.0, 0.0, 4.5e-9)).norm() < 1e-20, "{v}");
    }

    use super::*;
    use nalgebra::{Rotation3, Vector6};

    fn sample() -> Transform {
        let r = Rotation3::from_euler_angles(0.3, -0.2, 0.9);
        Transform::from_pose(r.matrix(), &Vector3::new(0.4, -1.1, 0.25))
    }

    #[test]
    fn closed_forms_match_matrices() {
        let x = sample();
        let m = Vector6::new(0.1, -0.7, 0.3, 1.2, 0.5, -0.4);
        let f = Vector6::new(-0.3, 0.2, 0.9, 0.4, -1.5, 0.6);
        let xm = x.motion_matrix();
        assert!((x.apply_motion(&m) - xm * m).norm() < 1e-14);
        // Force transform of B→A is Xᵀ, and power is invariant: (X m)·f_B = m·(Xᵀ f_B).
        assert!((x.apply_force_transpose(&f) - xm.transpose() * f).norm() < 1e-14);
        assert!((x.apply_motion(&m).dot(&f) - m.dot(&x.apply_force_transpose(&f))).abs() < 1e-14);
    }

    #[test]
    fn composition_is_matrix_product() {
        let a = sample();
        let b = Transform::from_pose(
            Rotation3::from_euler_angles(-0.5, 0.1, 0.2).matrix(),
            &Vector3::new(-0.2, 0.3, 0.7),
        );
        let c = b.compose(&a);
        assert!((c.motion_matrix() - b.motion_matrix() * a.motion_matrix()).norm() < 1e-13);
    }

    #[test]
    fn block_inertia_transform_matches_matrix_products() {
        let x = sample();
        let i = rigid_inertia(
            2.0,
            &Vector3::new(0.1, -0.3, 0.2),
            &Matrix3::new(0.4, 0.02, 0.01, 0.02, 0.5, -0.03, 0.01, -0.03, 0.6),
        );
        let m = x.motion_matrix();
        assert!((x.inertia_to_parent(&i) - m.transpose() * i * m).norm() < 1e-13);
        let shift = Transform {
            rot: Matrix3::identity(),
            trans: Vector3::new(0.3, 0.1, -0.2),
        };
        let ms = shift.motion_matrix();
        assert!((shift.inertia_to_parent(&i) - ms.transpose() * i * ms).norm() < 1e-13);
        assert!((shift.inertia_to_parent_translated(&i) - ms.transpose() * i * ms).norm() < 1e-13);
    }

    #[test]
    fn rigid_inertia_kinetic_energy() {
        // ½ vᵀ I v equals ½ m |v_com|² + ½ ωᵀ I_c ω for a body with offset centre of mass.
        let mass = 3.0;
        let com = Vector3::new(0.2, -0.1, 0.4);
        let ic = Matrix3::new(0.5, 0.01, 0.0, 0.01, 0.7, 0.02, 0.0, 0.02, 0.9);
        let i = rigid_inertia(mass, &com, &ic);
        let w = Vector3::new(0.3, -0.2, 0.5);
        let v0 = Vector3::new(1.0, 0.4, -0.3);
        let vc = v0 + w.cross(&com);
        let t_ref = 0.5 * mass * vc.norm_squared() + 0.5 * w.dot(&(ic * w));
        let s = spatial(&w, &v0);
        assert!((0.5 * s.dot(&(i * s)) - t_ref).abs() < 1e-14);
    }
}
