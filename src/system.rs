//! The assembled equations of motion `ẏ = f(t, y)`: kinematics, force elements (magnets,
//! stops, gravity), the articulated-body algorithm and the element ODEs.

use nalgebra::Vector3;

use crate::integrate::OdeSystem;
use crate::magnet::GapFrame;
use crate::model::Model;
use crate::multibody::Contact;
use crate::state::{MagnetScratch, StopScratch, Workspace};

impl Model {
    /// Writes `ẏ = f(t, y)` into `y_rate`, leaving every evaluated quantity (gaps, forces,
    /// accelerations) in `ws`. Discrete modes (controller on/off) follow `ws.mode_time`.
    pub fn derivative_into(&self, t: f64, y: &[f64], y_rate: &mut [f64], ws: &mut Workspace) {
        let nq = self.layout.nq;
        let nv = self.layout.nv;
        let (q, rest) = y.split_at(nq);
        let (v, x) = rest.split_at(nv);
        let x_offset = nq + nv;
        self.tree
            .kinematics_inplace((t, ws.mode_time), q, v, &mut ws.bodies);

        let mode_time = ws.mode_time;
        let Workspace {
            bodies,
            magnets,
            stops,
            elements,
            markers,
            ..
        } = ws;
        for (m, out) in self.magnets.iter().zip(magnets.iter_mut()) {
            let rail = &self.rails[m.rail];
            let mut frame = GapFrame::new(rail, &bodies[m.body], bodies);
            let own_sensor = m.sensor_body == m.body;
            let sensor = if own_sensor {
                // The segments start their rail lookups from the sensor's.
                frame.point_and_restart(&m.sensor_point, &bodies[m.body])
            } else {
                let sensor = &bodies[m.sensor_body];
                GapFrame::new(rail, sensor, bodies).point(&m.sensor_point, sensor)
            };
            let current = x[m.current_index - x_offset];
            let current_ref = match &m.controller {
                Some(c) => c.command(
                    mode_time,
                    t,
                    sensor.gap,
                    sensor.rate,
                    m.driver.current_limit,
                ),
                None => 0.0,
            };
            y_rate[m.current_index] = m.driver.current_rate(current_ref, current);
            let mut total = 0.0;
            let mut force = Vector3::zeros();
            let mut moment = Vector3::zeros();
            let mut min_gap = f64::INFINITY;
            let mut on_rail = true;
            for p in &m.segment_points {
                // The middle segment of an odd split sits at the sensor: no second lookup.
                let segment = if own_sensor && *p == m.sensor_point {
                    (sensor.gap, sensor.normal, sensor.on_rail)
                } else {
                    frame.segment(p, &bodies[m.body])
                };
                let (c, normal, covered) = segment;
                let f = m.segment_law.force(current, c);
                let segment_force = normal * f;
                total += f;
                force += segment_force;
                moment += p.cross(&segment_force);
                min_gap = min_gap.min(c);
                on_rail &= covered;
            }
            let body = &mut bodies[m.body];
            body.add_body_force(&force, &moment);
            if let (Some(k), true) = (rail.body, total != 0.0) {
                // The reaction: the opposite wrench, at the magnet body's origin.
                let origin = body.x_world.trans;
                let to_world = body.x_world.rot.transpose();
                bodies[k].add_world_wrench_at(
                    &origin,
                    &(-(to_world * force)),
                    &(-(to_world * moment)),
                );
            }
            *out = MagnetScratch {
                gap: sensor.gap,
                gap_rate: sensor.rate,
                current_ref,
                force: total,
                min_segment_gap: min_gap,
                on_rail,
                sensor_normal: sensor.normal,
                sensor_on_rail: sensor.on_rail,
            };
        }
        for (s, out) in self.stops.iter().zip(stops.iter_mut()) {
            let rail = &self.rails[s.rail];
            // A stop at a magnet's own sensor point reads what that sensor read.
            let (gap, normal, on_rail, rate) = match s.sensor_of {
                Some(k) => {
                    let m = &magnets[k];
                    (m.gap, m.sensor_normal, m.sensor_on_rail, m.gap_rate)
                }
                None => {
                    let p = GapFrame::new(rail, &bodies[s.body], bodies)
                        .point(&s.point, &bodies[s.body]);
                    (p.gap, p.normal, p.on_rail, p.rate)
                }
            };
            let contact = s.contact(gap);
            let force = if contact == Contact::None {
                0.0
            } else {
                let f = s.normal_force(gap, rate);
                let body = &mut bodies[s.body];
                body.add_body_force(&(normal * f), &s.point.cross(&(normal * f)));
                if let Some(k) = rail.body {
                    let point = body.point_position(&s.point);
                    let force = -f * body.x_world.rot.tr_mul(&normal);
                    bodies[k].add_world_wrench_at(&point, &force, &Vector3::zeros());
                }
                f
            };
            *out = StopScratch {
                gap,
                force,
                contact,
                on_rail,
            };
        }
        for (m, state) in self.markers.iter().zip(markers.iter_mut()) {
            *state = m.state(bodies);
        }
        for (e, out) in self.elements.iter().zip(elements.iter_mut()) {
            *out = e.apply(&self.markers, markers, bodies);
        }

        self.tree
            .forward_dynamics_inplace(&mut ws.bodies, &ws.joint_force, &mut ws.qdd);
        for (k, b) in self.tree.bodies.iter().enumerate() {
            let (qo, vo) = (b.q_offset, b.v_offset);
            let (nqj, nvj) = (b.joint.nq(), b.joint.nv());
            if b.absolute_velocity {
                let relative = self
                    .tree
                    .relative_joint_velocity(k, &v[vo..vo + nvj], &ws.bodies);
                b.joint.q_rate_into(
                    &q[qo..qo + nqj],
                    relative.as_slice(),
                    &mut y_rate[qo..qo + nqj],
                );
            } else {
                b.joint.q_rate_into(
                    &q[qo..qo + nqj],
                    &v[vo..vo + nvj],
                    &mut y_rate[qo..qo + nqj],
                );
            }
        }
        y_rate[nq..nq + nv].copy_from_slice(&ws.qdd);
    }

    /// Forward kinematics of the bodies at time `t` [s] and state `y` into `ws` (poses and
    /// velocities; `ws.mode_time` picks the side of a section joint).
    pub fn kinematics_inplace(&self, t: f64, y: &[f64], ws: &mut Workspace) {
        let (q, rest) = y.split_at(self.layout.nq);
        self.tree.kinematics_inplace(
            (t, ws.mode_time),
            q,
            &rest[..self.layout.nv],
            &mut ws.bodies,
        );
    }

    /// Normalises the quaternions of `y` in place.
    pub fn project_inplace(&self, y: &mut [f64]) {
        for b in &self.tree.bodies {
            let qo = b.q_offset;
            b.joint.normalize_q_inplace(&mut y[qo..qo + b.joint.nq()]);
        }
    }
}

impl OdeSystem for Model {
    type Workspace = Workspace;

    fn dimension(&self) -> usize {
        self.n_state()
    }

    #[inline]
    fn derivative_into(&self, t: f64, y: &[f64], y_rate: &mut [f64], ws: &mut Workspace) {
        Model::derivative_into(self, t, y, y_rate, ws);
    }

    #[inline]
    fn begin_step(&self, t0: f64, t1: f64, ws: &mut Workspace) {
        ws.mode_time = 0.5 * (t0 + t1);
    }

    #[inline]
    fn project_inplace(&self, y: &mut [f64]) {
        Model::project_inplace(self, y);
    }
}
