//! Output sampling: every channel of a run at the output instants, in flat row-major
//! buffers allocated once before the loop.

use nalgebra::{Rotation3, UnitQuaternion};

use super::diagnostics::Diagnostics;
use super::events::{Event, EventKind};
use crate::model::Model;
use crate::multibody::spatial::angular;
use crate::state::Workspace;

/// How a run ended: completed, or stopped early by a terminal event.
#[derive(Debug, Clone, PartialEq)]
pub struct RunStatus {
    /// The terminal event that stopped the run (`None`: it reached `t_end`).
    pub stopped_by: Option<EventKind>,
    /// When the run ended [s].
    pub time: f64,
    /// The element concerned (magnet, stop, body, `integrator`, `caller`), or empty.
    pub element: String,
    /// What happened, in a sentence (empty when completed).
    pub message: String,
}

impl Default for RunStatus {
    fn default() -> Self {
        Self {
            stopped_by: None,
            time: 0.0,
            element: String::new(),
            message: String::new(),
        }
    }
}

impl RunStatus {
    /// Whether the run reached `t_end`.
    pub fn completed(&self) -> bool {
        self.stopped_by.is_none()
    }

    /// `completed`, or the name of the terminal event.
    pub fn kind(&self) -> &'static str {
        self.stopped_by.map_or("completed", |k| k.as_str())
    }
}

/// Everything a run produced. Arrays are flat row-major: `(n_samples, width)`.
#[derive(Debug, Clone, Default)]
pub struct SimOutput {
    /// Sample times [s], `(n,)`.
    pub t: Vec<f64>,
    /// State vectors, `(n, n_state)`.
    pub state: Vec<f64>,
    /// Sensor gap of each magnet [m], `(n, n_magnets)`.
    pub gap: Vec<f64>,
    /// Sensor gap rate [m/s], `(n, n_magnets)`.
    pub gap_rate: Vec<f64>,
    /// Coil current [A], `(n, n_magnets)`.
    pub current: Vec<f64>,
    /// Controller command [A, or V for a voltage command], `(n, n_magnets)`.
    pub current_ref: Vec<f64>,
    /// Voltage applied to each coil [V] (0 for ideal current drivers), `(n, n_magnets)`.
    pub voltage: Vec<f64>,
    /// Total magnet attraction force [N], `(n, n_magnets)`.
    pub force: Vec<f64>,
    /// Total magnet guidance force along its lateral axis [N], `(n, n_magnets)`.
    pub guidance_force: Vec<f64>,
    /// Sensor lateral offset from the rail's centre line [m], `(n, n_magnets)`.
    pub lateral: Vec<f64>,
    /// Downward deflection of the rail under each sensor [m] (0 on a rigid guideway),
    /// `(n, n_magnets)`.
    pub rail_deflection: Vec<f64>,
    /// Stop force along the gap normal [N], `(n, n_stops)`.
    pub stop_force: Vec<f64>,
    /// Force element world force on marker `i` [N], `(n, n_elements, 3)`.
    pub element_force: Vec<f64>,
    /// Force element world moment on marker `i` [N·m], `(n, n_elements, 3)`.
    pub element_moment: Vec<f64>,
    /// Body origin position, world [m], `(n, n_bodies, 3)`.
    pub body_position: Vec<f64>,
    /// Body orientation `[w, x, y, z]` body → world, `(n, n_bodies, 4)`.
    pub body_quaternion: Vec<f64>,
    /// Body origin velocity, world [m/s], `(n, n_bodies, 3)`.
    pub body_velocity: Vec<f64>,
    /// Body angular velocity, world [rad/s], `(n, n_bodies, 3)`.
    pub body_angular_velocity: Vec<f64>,
    /// Body origin acceleration, world [m/s²], `(n, n_bodies, 3)`.
    pub body_acceleration: Vec<f64>,
    /// Body angular acceleration, world [rad/s²], `(n, n_bodies, 3)`.
    pub body_angular_acceleration: Vec<f64>,
    /// Events in time order (at most [`super::MAX_EVENTS`] non-terminal ones).
    pub events: Vec<Event>,
    /// How the run ended.
    pub status: RunStatus,
    /// What the core measured during the run.
    pub diagnostics: Diagnostics,
    /// Accepted steps.
    pub n_steps: u64,
    /// Rejected steps (adaptive methods).
    pub n_rejected: u64,
}

impl SimOutput {
    /// Number of samples.
    pub fn n_samples(&self) -> usize {
        self.t.len()
    }
}

pub(crate) struct Recorder {
    out: SimOutput,
    y_rate: Vec<f64>,
    capacity: usize,
    pub(crate) n_steps: u64,
    pub(crate) n_rejected: u64,
}

impl Recorder {
    pub(crate) fn new(model: &Model, n: usize) -> Self {
        let (nm, ns, nb) = (
            model.magnets.len(),
            model.stops.len(),
            model.tree.bodies.len(),
        );
        let ne = model.elements.len();
        let out = SimOutput {
            t: Vec::with_capacity(n),
            state: Vec::with_capacity(n * model.n_state()),
            gap: Vec::with_capacity(n * nm),
            gap_rate: Vec::with_capacity(n * nm),
            current: Vec::with_capacity(n * nm),
            current_ref: Vec::with_capacity(n * nm),
            voltage: Vec::with_capacity(n * nm),
            force: Vec::with_capacity(n * nm),
            guidance_force: Vec::with_capacity(n * nm),
            lateral: Vec::with_capacity(n * nm),
            rail_deflection: Vec::with_capacity(n * nm),
            stop_force: Vec::with_capacity(n * ns),
            element_force: Vec::with_capacity(n * ne * 3),
            element_moment: Vec::with_capacity(n * ne * 3),
            body_position: Vec::with_capacity(n * nb * 3),
            body_quaternion: Vec::with_capacity(n * nb * 4),
            body_velocity: Vec::with_capacity(n * nb * 3),
            body_angular_velocity: Vec::with_capacity(n * nb * 3),
            body_acceleration: Vec::with_capacity(n * nb * 3),
            body_angular_acceleration: Vec::with_capacity(n * nb * 3),
            ..Default::default()
        };
        Self {
            out,
            y_rate: vec![0.0; model.n_state()],
            capacity: n,
            n_steps: 0,
            n_rejected: 0,
        }
    }

    pub(crate) fn capacity(&self) -> usize {
        self.capacity
    }

    pub(crate) fn last_time(&self) -> f64 {
        self.out.t.last().copied().unwrap_or(f64::NEG_INFINITY)
    }

    /// Evaluates the model at `(t, y)` (with the workspace's current mode) and appends a sample.
    pub(crate) fn record(&mut self, model: &Model, t: f64, y: &[f64], ws: &mut Workspace) {
        model.derivative_into(t, y, &mut self.y_rate, ws);
        let o = &mut self.out;
        o.t.push(t);
        o.state.extend_from_slice(y);
        for s in &ws.magnets {
            o.gap.push(s.gap);
            o.gap_rate.push(s.gap_rate);
            o.current.push(s.current);
            o.current_ref.push(s.current_ref);
            o.voltage.push(s.voltage);
            o.force.push(s.force);
            o.guidance_force.push(s.guidance_force);
            o.lateral.push(s.lateral);
            o.rail_deflection.push(s.rail_deflection);
        }
        o.stop_force.extend(ws.stops.iter().map(|s| s.force));
        for e in &ws.elements {
            o.element_force.extend_from_slice(e.force.as_slice());
            o.element_moment.extend_from_slice(e.moment.as_slice());
        }
        for b in &ws.bodies {
            let rot = b.rotation();
            o.body_position.extend_from_slice(b.origin().as_slice());
            let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rot));
            let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
            o.body_quaternion
                .extend([q.w * sign, q.i * sign, q.j * sign, q.k * sign]);
            let origin = nalgebra::Vector3::zeros();
            o.body_velocity
                .extend_from_slice(b.point_velocity(&origin).as_slice());
            o.body_angular_velocity
                .extend_from_slice((rot * angular(&b.velocity)).as_slice());
            o.body_acceleration
                .extend_from_slice(b.origin_acceleration_world().as_slice());
            o.body_angular_acceleration
                .extend_from_slice((rot * angular(&b.acceleration)).as_slice());
        }
    }

    /// Drops the samples at or after `t` [s] (a diverged state is not a result).
    pub(crate) fn discard_from(&mut self, t: f64) {
        let n = self.out.t.len();
        let keep = self.out.t.iter().take_while(|&&s| s < t).count();
        if keep == n {
            return;
        }
        let o = &mut self.out;
        for buffer in [
            &mut o.state,
            &mut o.gap,
            &mut o.gap_rate,
            &mut o.current,
            &mut o.current_ref,
            &mut o.voltage,
            &mut o.force,
            &mut o.guidance_force,
            &mut o.lateral,
            &mut o.rail_deflection,
            &mut o.stop_force,
            &mut o.element_force,
            &mut o.element_moment,
            &mut o.body_position,
            &mut o.body_quaternion,
            &mut o.body_velocity,
            &mut o.body_angular_velocity,
            &mut o.body_acceleration,
            &mut o.body_angular_acceleration,
        ] {
            let width = buffer.len() / n;
            buffer.truncate(keep * width);
        }
        o.t.truncate(keep);
    }

    /// Records `(t, y)` unless the last sample is already at (or after) `t`.
    pub(crate) fn record_if_new(&mut self, model: &Model, t: f64, y: &[f64], ws: &mut Workspace) {
        if self.last_time() < t {
            self.record(model, t, y, ws);
        }
    }

    pub(crate) fn finish(
        mut self,
        (events, diagnostics, stopped): (Vec<Event>, Diagnostics, Option<RunStatus>),
        t_end: f64,
    ) -> SimOutput {
        self.out.status = stopped.unwrap_or(RunStatus {
            time: t_end,
            ..RunStatus::default()
        });
        self.out.events = events;
        self.out.diagnostics = diagnostics;
        self.out.n_steps = self.n_steps;
        self.out.n_rejected = self.n_rejected;
        self.out
    }
}
