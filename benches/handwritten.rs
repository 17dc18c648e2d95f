//! A hand-written, special-case loop of the rigid conveyor lift-off (no engine: one body,
//! Newton–Euler in world/body axes, four magnets with three segments, stops, PD, driver),
//! used by the benchmark as the speed limit the general engine is compared with.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The parameters the hand-written loop needs, read from the saved model spec.
pub struct Conveyor {
    pub mass: f64,
    pub inertia: Matrix3<f64>,
    pub inertia_inv: Matrix3<f64>,
    pub corners: [Vector3<f64>; 4],
    pub segment_offsets: [f64; 3],
    pub k: f64,
    pub i_pm: f64,
    pub c_pm: f64,
    pub k_p: f64,
    pub k_d: f64,
    pub i_bias: f64,
    pub cutoff: f64,
    pub limit: f64,
    pub on: f64,
    pub off: f64,
    pub ref_times: Vec<f64>,
    pub ref_values: Vec<f64>,
    pub c_land: f64,
    pub c_stuck: f64,
    pub k_stop: f64,
    pub d_stop: f64,
    pub z0: f64,
    pub g: f64,
}

impl Conveyor {
    pub fn from_spec(spec: &serde_json::Value) -> Self {
        let f = |v: &serde_json::Value| v.as_f64().unwrap();
        let body = &spec["bodies"][0];
        let inertia = Matrix3::from_fn(|r, c| f(&body["inertia"][r][c]));
        let m0 = &spec["magnets"][0];
        let ctrl = &m0["controller"];
        let s0 = &spec["stops"][0];
        let corners = [0, 1, 2, 3].map(|k| {
            let p = &spec["magnets"][k]["position"];
            Vector3::new(f(&p[0]), f(&p[1]), f(&p[2]))
        });
        let len = f(&m0["length"]);
        let list = |v: &serde_json::Value| v.as_array().unwrap().iter().map(f).collect();
        Self {
            mass: f(&body["mass"]),
            inertia,
            inertia_inv: inertia.try_inverse().unwrap(),
            corners,
            segment_offsets: [-len / 3.0, 0.0, len / 3.0],
            k: f(&m0["law"]["k"]),
            i_pm: f(&m0["law"]["i_pm"]),
            c_pm: f(&m0["law"]["c_pm"]),
            k_p: f(&ctrl["k_p"]),
            k_d: f(&ctrl["k_d"]),
            i_bias: f(&ctrl["i_bias"]),
            cutoff: f(&m0["coil"]["cutoff"]),
            limit: f(&m0["coil"]["current_limit"]),
            on: f(&ctrl["on_time"]),
            off: f(&ctrl["off_time"]),
            ref_times: list(&ctrl["reference"]["times"]),
            ref_values: list(&ctrl["reference"]["values"]),
            c_land: f(&s0["landing_gap"]),
            c_stuck: f(&s0["stuck_gap"]),
            k_stop: f(&s0["stiffness"]),
            d_stop: f(&s0["damping"]),
            z0: f(&body["joint"]["q0"][2]),
            g: -f(&spec["gravity"][2]),
        }
    }

    fn reference(&self, t: f64) -> f64 {
        let (ts, vs) = (&self.ref_times, &self.ref_values);
        if t <= ts[0] {
            return vs[0];
        }
        for k in 1..ts.len() {
            if t < ts[k] {
                return vs[k - 1] + (t - ts[k - 1]) / (ts[k] - ts[k - 1]) * (vs[k] - vs[k - 1]);
            }
        }
        vs[vs.len() - 1]
    }

    /// State: x (3), q (4), world velocity (3), body angular velocity (3), currents (4).
    fn rate(&self, t: f64, on: bool, y: &[f64; 17], dy: &mut [f64; 17]) {
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(y[3], y[4], y[5], y[6]));
        let rot = q.to_rotation_matrix();
        let (x, v) = (
            Vector3::new(y[0], y[1], y[2]),
            Vector3::new(y[7], y[8], y[9]),
        );
        let w = Vector3::new(y[10], y[11], y[12]);
        let w_world = rot * w;
        let mut force = Vector3::new(0.0, 0.0, -self.mass * self.g);
        let mut torque = Vector3::zeros();
        let c_ref = self.reference(t);
        for (j, corner) in self.corners.iter().enumerate() {
            let i = y[13 + j];
            let r = rot * corner;
            let gap = -(x.z + r.z);
            let gap_rate = -(v.z + w_world.cross(&r).z);
            let i_ref = if on {
                (self.i_bias + self.k_p * (gap - c_ref) + self.k_d * gap_rate)
                    .clamp(-self.limit, self.limit)
            } else {
                0.0
            };
            dy[13 + j] = self.cutoff * (i_ref - i);
            for dx in self.segment_offsets {
                let rs = rot * (corner + Vector3::new(dx, 0.0, 0.0));
                let c = -(x.z + rs.z);
                let f = self.k / 3.0 * (i + self.i_pm).powi(2) / (c + self.c_pm).powi(2);
                force.z += f;
                torque += rs.cross(&Vector3::new(0.0, 0.0, f));
            }
            let stop = if gap > self.c_land {
                (self.k_stop * (gap - self.c_land) + self.d_stop * gap_rate).max(0.0)
            } else if gap < self.c_stuck {
                -(self.k_stop * (self.c_stuck - gap) - self.d_stop * gap_rate).max(0.0)
            } else {
                0.0
            };
            force.z += stop;
            torque += r.cross(&Vector3::new(0.0, 0.0, stop));
        }
        let tau = rot.transpose() * torque;
        let w_dot = self.inertia_inv * (tau - w.cross(&(self.inertia * w)));
        let (qw, qx, qy, qz) = (y[3], y[4], y[5], y[6]);
        dy[0..3].copy_from_slice(v.as_slice());
        dy[3] = 0.5 * (-qx * w.x - qy * w.y - qz * w.z);
        dy[4] = 0.5 * (qw * w.x + qy * w.z - qz * w.y);
        dy[5] = 0.5 * (qw * w.y + qz * w.x - qx * w.z);
        dy[6] = 0.5 * (qw * w.z + qx * w.y - qy * w.x);
        dy[7..10].copy_from_slice((force / self.mass).as_slice());
        dy[10..13].copy_from_slice(w_dot.as_slice());
    }

    /// Runs 0..t_end with RK4 at `dt` (a divisor of every breakpoint); returns the final
    /// corner gaps [m] and the number of steps.
    pub fn run(&self, dt: f64, t_end: f64) -> ([f64; 4], u64) {
        let mut y = [0.0; 17];
        y[2] = self.z0;
        y[3] = 1.0;
        let (mut k1, mut k2, mut k3, mut k4, mut st) =
            ([0.0; 17], [0.0; 17], [0.0; 17], [0.0; 17], [0.0; 17]);
        let n = (t_end / dt).round() as u64;
        for s in 0..n {
            let t = s as f64 * dt;
            let mid = t + 0.5 * dt;
            let on = mid >= self.on && mid < self.off;
            self.rate(t, on, &y, &mut k1);
            for i in 0..17 {
                st[i] = y[i] + 0.5 * dt * k1[i];
            }
            self.rate(mid, on, &st, &mut k2);
            for i in 0..17 {
                st[i] = y[i] + 0.5 * dt * k2[i];
            }
            self.rate(mid, on, &st, &mut k3);
            for i in 0..17 {
                st[i] = y[i] + dt * k3[i];
            }
            self.rate(t + dt, on, &st, &mut k4);
            for i in 0..17 {
                y[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
            }
            let norm = (y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6]).sqrt();
            for c in &mut y[3..7] {
                *c /= norm;
            }
        }
        let rot =
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(y[3], y[4], y[5], y[6]));
        let gaps = self.corners.map(|c| -(y[2] + (rot * c).z));
        (gaps, n)
    }
}
