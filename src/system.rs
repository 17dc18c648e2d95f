//! The assembled equations of motion `ẏ = f(t, y)`: kinematics, force elements (magnets,
//! stops, gravity), the articulated-body algorithm and the element ODEs.

use nalgebra::Vector3;

use crate::control::Measurement;
use crate::guideway::spans::SpanPoint;
use crate::guideway::{Rail, Spans};
use crate::integrate::OdeSystem;
use crate::magnet::gap::{PointGap, SegmentGap};
use crate::magnet::law::{SegmentLaw, SegmentLawAt};
use crate::magnet::{CommandKind, ForceLaw, GapFrame, Magnet};
use crate::model::Model;
use crate::multibody::{BodyScratch, Contact};
use crate::state::{MagnetScratch, StopScratch, Workspace};

/// What a magnet's pole-face segments add up to.
struct SegmentTotals {
    lift: f64,
    guidance: f64,
    force: Vector3<f64>,
    moment: Vector3<f64>,
    min_gap: f64,
    on_rail: bool,
    inductance: f64,
    back_emf: f64,
    clamped: u8,
}

/// Flexible spans under a rail, how a magnet force loads them, and the modal-force buffer.
struct SpanLoad<'a> {
    spans: &'a Spans,
    /// Downward share of a unit lift and of a unit guidance force (the face's `n_up` and
    /// `−n_left`: the spans bend vertically only).
    weights: (f64, f64),
    forces: &'a mut [f64],
}

impl<'a> SpanLoad<'a> {
    /// The load path of `rail`'s spans into `forces`, `None` on a rigid guideway.
    #[inline]
    fn of(rail: &'a Rail, forces: &'a mut [f64]) -> Option<Self> {
        let spans = rail.spans.as_deref()?;
        let p = rail.track.as_ref()?.placement;
        Some(Self {
            spans,
            weights: (p.normal_up, -p.normal_left),
            forces,
        })
    }

    /// Loads the spans at `point` with the reaction of a `lift` and a `guidance` force [N]
    /// on the magnet (or a stop's force as `lift`).
    #[inline]
    fn add_inplace(&mut self, point: &SpanPoint, lift: f64, guidance: f64) {
        let down = lift * self.weights.0 + guidance * self.weights.1;
        self.spans.load_inplace(point, down, self.forces);
    }
}

/// Forces (body coordinates, at the body origin), flux-linkage partials and gaps of a
/// magnet's segments at the coil current `current` [A], looked up on `frame` from the
/// magnet's body; the middle segment of an odd split reuses the sensor's lookup. Each
/// segment on flexible spans loads them with its reaction.
#[inline]
fn segments<L: SegmentLaw + ?Sized>(
    law: &L,
    m: &Magnet,
    current: f64,
    (frame, body, sensor): (&GapFrame, &BodyScratch, &PointGap),
    mut span_load: Option<SpanLoad>,
) -> SegmentTotals {
    let own_sensor = m.sensor_body == m.body;
    let share = m.segment_share;
    let mut law = law.at_current(current);
    let mut t = SegmentTotals {
        lift: 0.0,
        guidance: 0.0,
        force: Vector3::zeros(),
        moment: Vector3::zeros(),
        min_gap: f64::INFINITY,
        on_rail: true,
        inductance: 0.0,
        back_emf: 0.0,
        clamped: 0,
    };
    for p in &m.segment_points {
        let at_sensor = own_sensor && *p == m.sensor_point;
        let segment_force = if m.full_segments {
            let g = if at_sensor {
                *sensor
            } else {
                frame.point(p, body)
            };
            let s = law.dynamics(g.gap, g.lateral);
            t.lift += share * s.lift;
            t.guidance += share * s.guidance;
            t.inductance += share * s.flux_d_current;
            t.back_emf += share * (s.flux_d_gap * g.rate + s.flux_d_lateral * g.lateral_rate);
            t.clamped |= s.clamped;
            t.min_gap = t.min_gap.min(g.gap);
            t.on_rail &= g.on_rail;
            if let (Some(load), Some(point)) = (span_load.as_mut(), g.span.as_ref()) {
                load.add_inplace(point, share * s.lift, share * s.guidance);
            }
            (g.normal * s.lift + g.lateral_axis * s.guidance) * share
        } else {
            let g = if at_sensor {
                SegmentGap::from(sensor)
            } else {
                frame.segment(p, body)
            };
            let (lift, segment_clamped) = law.lift(g.gap);
            let f = lift * share;
            t.lift += f;
            t.clamped |= segment_clamped;
            t.min_gap = t.min_gap.min(g.gap);
            t.on_rail &= g.on_rail;
            if let (Some(load), Some(point)) = (span_load.as_mut(), g.span.as_ref()) {
                load.add_inplace(point, f, 0.0);
            }
            g.normal * f
        };
        t.force += segment_force;
        t.moment += p.cross(&segment_force);
    }
    t
}

impl Model {
    /// Writes `ẏ = f(t, y)` into `y_rate`, leaving every evaluated quantity (gaps, forces,
    /// accelerations) in `ws`. Discrete modes (controller on/off) follow `ws.mode_time`.
    pub fn derivative_into(&self, t: f64, y: &[f64], y_rate: &mut [f64], ws: &mut Workspace) {
        let nq = self.layout.nq;
        let nv = self.layout.nv;
        let (q, rest) = y.split_at(nq);
        let v = &rest[..nv];
        self.tree
            .kinematics_inplace((t, ws.mode_time), q, v, &mut ws.bodies);

        let modes = (ws.mode_time, ws.continuous_sampling);
        let Workspace {
            bodies,
            magnets,
            stops,
            elements,
            markers,
            span_forces,
            ..
        } = ws;
        span_forces.fill(0.0);
        for (m, out) in self.magnets.iter().zip(magnets.iter_mut()) {
            *out = self.magnet_into(m, (t, modes), (y, y_rate), bodies, span_forces);
        }
        for (s, out) in self.stops.iter().zip(stops.iter_mut()) {
            let rail = &self.rails[s.rail];
            // A stop at a magnet's own sensor point reads what that sensor read.
            let (gap, normal, on_rail, rate, span) = match s.sensor_of {
                Some(k) => {
                    let m = &magnets[k];
                    (
                        m.gap,
                        m.sensor_normal,
                        m.sensor_on_rail,
                        m.gap_rate,
                        m.sensor_span,
                    )
                }
                None => {
                    let p = GapFrame::new(rail, (&bodies[s.body], bodies), y)
                        .point(&s.point, &bodies[s.body]);
                    (p.gap, p.normal, p.on_rail, p.rate, p.span)
                }
            };
            let contact = s.contact(gap);
            let force = if contact == Contact::None {
                0.0
            } else {
                let f = s.normal_force(gap, rate);
                if let (Some(mut load), Some(point)) = (SpanLoad::of(rail, span_forces), span) {
                    load.add_inplace(&point, f, 0.0);
                }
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

        for spans in &self.spans {
            spans.rates_into(y, &ws.span_forces, y_rate);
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

    /// One magnet's chain — sensor, controller, coil, force law over the segments — at time
    /// `t` [s] (modes at `mode_time`): applies its forces to the bodies (and the reaction
    /// to a moving rail), writes its parts' state rates into `y_rate`, and returns what it
    /// evaluated.
    #[inline]
    fn magnet_into(
        &self,
        m: &Magnet,
        (t, (mode_time, continuous)): (f64, (f64, bool)),
        (y, y_rate): (&[f64], &mut [f64]),
        bodies: &mut [BodyScratch],
        span_forces: &mut [f64],
    ) -> MagnetScratch {
        let rail = &self.rails[m.rail];
        let frame_of = if m.lateral_law {
            GapFrame::with_lateral
        } else {
            GapFrame::new
        };
        let mut frame = frame_of(rail, (&bodies[m.body], bodies), y);
        let own_sensor = m.sensor_body == m.body;
        let sensor = if own_sensor {
            // The segments start their rail lookups from the sensor's.
            frame.point_and_restart(&m.sensor_point, &bodies[m.body])
        } else {
            let sensor = &bodies[m.sensor_body];
            frame_of(rail, (sensor, bodies), y).point(&m.sensor_point, sensor)
        };
        let current = y[m.coil_offset];
        let (command, kind) = match &m.controller {
            Some(c) => {
                let measured = Measurement {
                    gap: sensor.gap,
                    gap_rate: sensor.rate,
                    current,
                };
                let own = &y[m.controller_offset..];
                let limit = m.coil.command_limit();
                (
                    c.command((mode_time, t, continuous), &measured, limit, own),
                    c.command_kind(),
                )
            }
            None => (0.0, CommandKind::Current),
        };
        // One dispatch on the law per magnet, not per segment: a loop per law kind.
        let body = &bodies[m.body];
        let span_load = SpanLoad::of(rail, span_forces);
        let totals = match &m.law {
            ForceLaw::Table(table) => {
                segments(&**table, m, current, (&frame, body, &sensor), span_load)
            }
            law => segments(law, m, current, (&frame, body, &sensor), span_load),
        };
        let SegmentTotals {
            lift: lift_total,
            guidance: guidance_total,
            force,
            moment,
            min_gap,
            on_rail,
            inductance,
            back_emf,
            clamped,
        } = totals;
        let coil = m
            .coil
            .evaluate(command, kind, current, back_emf, inductance);
        y_rate[m.coil_offset] = coil.current_rate;
        if let Some(c) = &m.controller {
            // Held outputs change only at sample instants.
            let n = c.n_states();
            y_rate[m.controller_offset..m.controller_offset + n].fill(0.0);
        }
        let body = &mut bodies[m.body];
        body.add_body_force(&force, &moment);
        if let (Some(k), true) = (rail.body, force != Vector3::zeros()) {
            // The reaction: the opposite wrench, at the magnet body's origin.
            let origin = body.x_world.trans;
            let to_world = body.x_world.rot.transpose();
            bodies[k].add_world_wrench_at(&origin, &(-(to_world * force)), &(-(to_world * moment)));
        }
        MagnetScratch {
            gap: sensor.gap,
            gap_rate: sensor.rate,
            current_ref: command,
            current,
            voltage: coil.voltage,
            force: lift_total,
            guidance_force: guidance_total,
            lateral: sensor.lateral,
            table_clamped: clamped,
            min_segment_gap: min_gap,
            on_rail,
            sensor_normal: sensor.normal,
            sensor_on_rail: sensor.on_rail,
            sensor_span: sensor.span,
            rail_deflection: sensor.span.map_or(0.0, |p| p.deflection),
        }
    }

    /// At a sample instant `t` [s]: every sampled controller reads its sensor at state `y`
    /// and updates its held outputs in `y` (kinematics are evaluated into `ws`).
    pub fn sample_inplace(&self, t: f64, y: &mut [f64], ws: &mut Workspace) {
        let mut kinematics_done = false;
        for (index, m) in self.magnets.iter().enumerate() {
            let Some(c) = &m.controller else { continue };
            let Some(sampling) = &c.sampling else {
                continue;
            };
            let Some(k) = sampling.sample_number(t) else {
                continue;
            };
            if !kinematics_done {
                self.kinematics_inplace(t, y, ws);
                kinematics_done = true;
            }
            let rail = &self.rails[m.rail];
            let sensor = &ws.bodies[m.sensor_body];
            let g = GapFrame::new(rail, (sensor, &ws.bodies), y).point(&m.sensor_point, sensor);
            let measured = Measurement {
                gap: g.gap,
                gap_rate: g.rate,
                current: y[m.coil_offset],
            };
            let n = c.n_states();
            let own = &mut y[m.controller_offset..m.controller_offset + n];
            c.sample_inplace(t, k, index as u64, &measured, m.coil.command_limit(), own);
        }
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

    /// Normalises the quaternions of `y` in place and sets entries smaller than
    /// [`NEGLIGIBLE_STATE`] to exactly 0 (a coil current or a velocity decaying towards 0
    /// would otherwise pass through subnormal numbers, whose arithmetic is ~100× slower).
    pub fn project_inplace(&self, y: &mut [f64]) {
        for b in &self.tree.bodies {
            let qo = b.q_offset;
            b.joint.normalize_q_inplace(&mut y[qo..qo + b.joint.nq()]);
        }
        for v in y.iter_mut() {
            if v.abs() < NEGLIGIBLE_STATE {
                *v = 0.0;
            }
        }
    }
}

/// State entries below this magnitude [SI units] are zero after every step: far below any
/// physical resolution, and their squares and cubes stay clear of the subnormal range.
pub const NEGLIGIBLE_STATE: f64 = 1e-100;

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
