//! Run diagnostics: counters updated in place after every accepted step (controller time
//! at its limit, stop penetration, lift-off, contact changes) and the divergence bounds
//! past which a state has no physical meaning and the run is stopped as unstable.
//!
//! Every buffer is sized at construction; an update touches only preallocated numbers.

use crate::magnet::{Coil, Magnet};
use crate::model::Model;
use crate::multibody::spatial::{angular, linear};
use crate::multibody::Contact;
use crate::state::{MagnetScratch, Workspace};

/// A magnet's sensor gap beyond this magnitude [m] is out of any rail's reach.
pub const GAP_BOUND: f64 = 1.0;
/// A coil current beyond this multiple of what its driver can deliver is divergence.
pub const CURRENT_BOUND_FACTOR: f64 = 10.0;
/// A body speed beyond this [m/s] has no meaning for a levitated vehicle.
pub const SPEED_BOUND: f64 = 1.0e3;
/// A body angular speed beyond this [rad/s] has no meaning either.
pub const ANGULAR_SPEED_BOUND: f64 = 1.0e4;

/// What the core measured during a run. Per-magnet vectors follow the model's magnets,
/// per-stop vectors its stops.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Diagnostics {
    /// Time each magnet's controller was on [s] (0 without a controller).
    pub control_on_time: Vec<f64>,
    /// Time each magnet's command sat at its limit while on [s]: a current command at
    /// `±current_limit`, or a voltage coil at its supply voltage or current limit.
    pub saturated_time: Vec<f64>,
    /// Longest uninterrupted stretch of [`Diagnostics::saturated_time`] [s].
    pub longest_saturation: Vec<f64>,
    /// Time while on that every stop of the magnet (the stops reading its sensor, else
    /// those on its body) rested on its landing skid [s].
    pub landed_time: Vec<f64>,
    /// Whether a magnet's controller was on, it has stops, and they never left the
    /// landing skids: the magnet never lifted off.
    pub never_lifted: Vec<bool>,
    /// Deepest penetration of each stop past its landing gap or its stuck gap [m].
    pub max_penetration: Vec<f64>,
    /// Free travel of each stop between its stuck and landing gaps [m] (`+∞` if one side
    /// is missing).
    pub stop_travel: Vec<f64>,
    /// Contact changes of each stop (touchdowns, lift-offs, rail contacts, releases).
    pub contact_changes: Vec<u64>,
    /// Events not kept because the run already had [`super::events::MAX_EVENTS`].
    pub events_dropped: u64,
    /// Largest modulus of the model's stable linear modes at the start [1/s] (`NaN`: not
    /// estimated, e.g. with DOPRI5).
    pub fastest_rate: f64,
    /// Time of the mode (within the controllers' schedule) the rate was found at [s].
    pub fastest_rate_time: f64,
    /// Largest RK4 step stable for every linear mode at the start [s] (`NaN`: not
    /// estimated).
    pub stable_step: f64,
    /// When a stop first came into contact after the start [s] (`NaN`: none did).
    pub contact_time: f64,
    /// The stop (or end stop) that did.
    pub contact_element: String,
    /// Largest RK4 step stable for every linear mode of the state at that first contact
    /// [s] (`NaN`: no contact, or not estimated).
    pub contact_stable_step: f64,
    /// Largest modulus of the stable linear modes at that first contact [1/s].
    pub contact_rate: f64,
}

/// Tracks the diagnostics between steps.
pub(crate) struct DiagnosticsMonitor {
    out: Diagnostics,
    /// Stops belonging to each magnet, flattened: `magnet_stops[starts[m]..starts[m + 1]]`.
    magnet_stops: Vec<usize>,
    starts: Vec<usize>,
    /// Start of each magnet's current saturation stretch [s] (`NaN`: not saturated).
    stretch_start: Vec<f64>,
    /// Largest current each coil can carry [A].
    current_bound: Vec<f64>,
    /// The state at the first contact after the start (preallocated).
    contact_state: Vec<f64>,
    contact_stop: Option<Element>,
}

/// A gap stop or an end-stop element, by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Element {
    GapStop(usize),
    EndStop(usize),
}

/// Whether a magnet's command is at its limit.
#[inline]
fn saturated(m: &Magnet, out: &MagnetScratch) -> bool {
    let at = |value: f64, limit: f64| value.abs() >= limit * (1.0 - 1e-12);
    match &m.coil {
        Coil::Current(d) => at(out.current_ref, d.current_limit),
        Coil::Voltage(v) => at(out.voltage, v.supply_voltage) || at(out.current, v.current_limit),
    }
}

impl DiagnosticsMonitor {
    pub(crate) fn new(model: &Model) -> Self {
        let nm = model.magnets.len();
        let mut magnet_stops = Vec::new();
        let mut starts = vec![0];
        for (k, m) in model.magnets.iter().enumerate() {
            let own: Vec<usize> = (0..model.stops.len())
                .filter(|&s| model.stops[s].sensor_of == Some(k))
                .collect();
            if own.is_empty() {
                magnet_stops
                    .extend((0..model.stops.len()).filter(|&s| model.stops[s].body == m.body));
            } else {
                magnet_stops.extend(own);
            }
            starts.push(magnet_stops.len());
        }
        let current_bound = model
            .magnets
            .iter()
            .map(|m| {
                CURRENT_BOUND_FACTOR
                    * match &m.coil {
                        Coil::Current(d) => d.current_limit,
                        Coil::Voltage(v) if v.current_limit.is_finite() => v.current_limit,
                        Coil::Voltage(v) => v.supply_voltage / v.resistance,
                    }
            })
            .collect();
        let out = Diagnostics {
            control_on_time: vec![0.0; nm],
            saturated_time: vec![0.0; nm],
            longest_saturation: vec![0.0; nm],
            landed_time: vec![0.0; nm],
            never_lifted: vec![false; nm],
            max_penetration: vec![0.0; model.stops.len()],
            stop_travel: model
                .stops
                .iter()
                .map(|s| s.landing_gap - s.stuck_gap)
                .collect(),
            contact_changes: vec![0; model.stops.len()],
            events_dropped: 0,
            fastest_rate: f64::NAN,
            fastest_rate_time: f64::NAN,
            stable_step: f64::NAN,
            contact_time: f64::NAN,
            contact_element: String::new(),
            contact_stable_step: f64::NAN,
            contact_rate: f64::NAN,
        };
        Self {
            out,
            magnet_stops,
            starts,
            stretch_start: vec![f64::NAN; nm],
            current_bound,
            contact_state: vec![0.0; model.n_state()],
            contact_stop: None,
        }
    }

    /// Keeps the state `y` at `t` [s] if it is the run's first contact after the start.
    pub(crate) fn note_contact(&mut self, t: f64, y: &[f64], element: Element) {
        if self.contact_stop.is_none() {
            self.contact_state.copy_from_slice(y);
            self.out.contact_time = t;
            self.contact_stop = Some(element);
        }
    }

    /// The state at the first contact, its time and the element, if one happened.
    pub(crate) fn first_contact(&self) -> Option<(&[f64], f64, Element)> {
        self.contact_stop
            .map(|e| (self.contact_state.as_slice(), self.out.contact_time, e))
    }

    pub(crate) fn set_contact_bound(&mut self, name: &str, bound: Option<&super::StepBound>) {
        self.out.contact_element = name.to_string();
        if let Some(b) = bound {
            self.out.contact_stable_step = b.dt_max;
            self.out.contact_rate = b.fastest.norm();
        }
    }

    pub(crate) fn count_contact_change(&mut self, stop: usize) {
        self.out.contact_changes[stop] += 1;
    }

    pub(crate) fn set_step_bound(&mut self, bound: &super::StepBound) {
        self.out.fastest_rate = bound.fastest.norm();
        self.out.fastest_rate_time = bound.time;
        self.out.stable_step = bound.dt_max;
    }

    /// Accounts the step `[t0, t1]` by the state reached at `t1` (`ws` evaluated there).
    pub(crate) fn update(&mut self, model: &Model, t0: f64, t1: f64, ws: &Workspace) {
        let h = t1 - t0;
        for (s, (stop, out)) in model.stops.iter().zip(&ws.stops).enumerate() {
            let depth = match out.contact {
                Contact::Landing => out.gap - stop.landing_gap,
                Contact::Rail => stop.stuck_gap - out.gap,
                Contact::None => 0.0,
            };
            let deepest = &mut self.out.max_penetration[s];
            *deepest = deepest.max(depth);
        }
        for (k, (m, out)) in model.magnets.iter().zip(&ws.magnets).enumerate() {
            let Some(c) = &m.controller else { continue };
            if !c.is_on(ws.mode_time) {
                self.stretch_start[k] = f64::NAN;
                continue;
            }
            self.out.control_on_time[k] += h;
            if saturated(m, out) {
                self.out.saturated_time[k] += h;
                if self.stretch_start[k].is_nan() {
                    self.stretch_start[k] = t0;
                }
                let stretch = t1 - self.stretch_start[k];
                let longest = &mut self.out.longest_saturation[k];
                *longest = longest.max(stretch);
            } else {
                self.stretch_start[k] = f64::NAN;
            }
            let stops = &self.magnet_stops[self.starts[k]..self.starts[k + 1]];
            if !stops.is_empty()
                && stops
                    .iter()
                    .all(|&s| ws.stops[s].contact == Contact::Landing)
            {
                self.out.landed_time[k] += h;
            }
        }
    }

    /// The first state entry past a divergence bound at the state `ws` was evaluated at:
    /// the element and what is wrong, or `None`.
    pub(crate) fn divergence(&self, model: &Model, ws: &Workspace) -> Option<(String, String)> {
        for ((m, out), bound) in model
            .magnets
            .iter()
            .zip(&ws.magnets)
            .zip(&self.current_bound)
        {
            if out.gap.abs() > GAP_BOUND {
                return Some((
                    m.name.clone(),
                    format!(
                        "sensor gap {:.3e} m is beyond any rail's reach (|gap| <= {GAP_BOUND} m)",
                        out.gap
                    ),
                ));
            }
            if out.current.abs() > *bound {
                return Some((
                    m.name.clone(),
                    format!(
                        "coil current {:.3e} A is far past what its driver delivers \
                         (|current| <= {bound:.3e} A)",
                        out.current
                    ),
                ));
            }
        }
        for (stop, out) in model.stops.iter().zip(&ws.stops) {
            if out.gap.abs() > GAP_BOUND {
                return Some((
                    stop.name.clone(),
                    format!(
                        "stop gap {:.3e} m is beyond any rail's reach (|gap| <= {GAP_BOUND} m)",
                        out.gap
                    ),
                ));
            }
        }
        for (body, b) in model.tree.bodies.iter().zip(&ws.bodies) {
            // Norms of body-axis velocities are the world ones; squares spare the roots.
            let (v, w) = (linear(&b.velocity), angular(&b.velocity));
            if v.norm_squared() > SPEED_BOUND * SPEED_BOUND
                || w.norm_squared() > ANGULAR_SPEED_BOUND * ANGULAR_SPEED_BOUND
            {
                return Some((
                    body.name.clone(),
                    format!(
                        "speed {:.3e} m/s, angular speed {:.3e} rad/s: beyond any meaning \
                         (<= {SPEED_BOUND} m/s, <= {ANGULAR_SPEED_BOUND} rad/s)",
                        v.norm(),
                        w.norm()
                    ),
                ));
            }
        }
        None
    }

    pub(crate) fn finish(mut self, events_dropped: u64) -> Diagnostics {
        self.out.events_dropped = events_dropped;
        for k in 0..self.out.control_on_time.len() {
            let has_stops = self.starts[k + 1] > self.starts[k];
            let on = self.out.control_on_time[k];
            self.out.never_lifted[k] = has_stops && on > 0.0 && self.out.landed_time[k] >= on;
        }
        self.out
    }
}
