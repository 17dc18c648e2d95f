//! Event detection between accepted steps: stop contacts change, collisions, instability.
//!
//! The monitor reads a workspace in which the model was just evaluated at the new state
//! (the first stage of the next RK4 step, the last stage of a DOPRI5 step, or an output
//! sample), so detecting events costs no extra evaluation.

use super::diagnostics::{Diagnostics, DiagnosticsMonitor, Element};
use super::record::RunStatus;
use crate::model::Model;
use crate::multibody::{Contact, ElementKind, Joint};
use crate::state::Workspace;

/// Most events a run keeps; later non-terminal ones are only counted
/// ([`Diagnostics::events_dropped`]), so a chattering contact cannot exhaust memory.
pub const MAX_EVENTS: usize = 10_000;

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// A landing stop touched down (gap grew past its landing gap).
    Touchdown,
    /// A landing stop lifted off.
    Liftoff,
    /// A magnet reached the rail: a stop's gap fell below its stuck gap.
    RailContact,
    /// A magnet left the rail (stuck contact released).
    RailRelease,
    /// An end stop (force element) came into contact.
    EndStopContact,
    /// An end stop released.
    EndStopRelease,
    /// A magnet or stop point left its rail's profile or the alignment, or a track frame
    /// left the alignment (ran off the guideway); the run stops.
    EndOfGuideway,
    /// A pole-face segment reached zero gap; the run stops.
    Collision,
    /// The state became non-finite or the step size collapsed; the run stops.
    Unstable,
    /// The step limit was reached; the run stops.
    StepLimit,
    /// The caller interrupted the run (e.g. Ctrl-C); the run stops.
    Interrupted,
    /// A magnet's force-table lookup left the table on some axis and was clamped to its
    /// edge (the element names the magnet and the axis, e.g. `front_left.gap`).
    TableRange,
}

impl EventKind {
    /// Stable lower-case name (used by the Python layer).
    pub fn as_str(&self) -> &'static str {
        match self {
            EventKind::Touchdown => "touchdown",
            EventKind::Liftoff => "liftoff",
            EventKind::RailContact => "rail_contact",
            EventKind::RailRelease => "rail_release",
            EventKind::EndStopContact => "end_stop_contact",
            EventKind::EndStopRelease => "end_stop_release",
            EventKind::EndOfGuideway => "end_of_guideway",
            EventKind::Collision => "collision",
            EventKind::Unstable => "unstable",
            EventKind::StepLimit => "step_limit",
            EventKind::Interrupted => "interrupted",
            EventKind::TableRange => "table_range",
        }
    }

    /// Whether the run stops at this event.
    pub fn is_terminal(&self) -> bool {
        matches!(
            self,
            EventKind::Collision
                | EventKind::Unstable
                | EventKind::StepLimit
                | EventKind::Interrupted
                | EventKind::EndOfGuideway
        )
    }
}

/// An event with its time and the element it concerns.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time [s] (linearly interpolated within the step for contact changes).
    pub time: f64,
    /// What happened.
    pub kind: EventKind,
    /// Name of the stop, element or magnet, or `integrator`.
    pub element: String,
}

/// A contact tracked between steps: its last coordinate and side.
#[derive(Debug, Clone, Copy)]
struct Tracked {
    coordinate: f64,
    contact: Contact,
}

/// The events of a run, at most [`MAX_EVENTS`] of them (terminal ones always).
struct EventLog {
    events: Vec<Event>,
    dropped: u64,
}

impl EventLog {
    fn push(&mut self, time: f64, kind: EventKind, element: &str) {
        if self.events.len() < MAX_EVENTS || kind.is_terminal() {
            self.events.push(Event {
                time,
                kind,
                element: element.to_string(),
            });
        } else {
            self.dropped += 1;
        }
    }
}

/// Tracks contact states between steps, the run's diagnostics, and why it stopped.
pub(crate) struct EventMonitor {
    gap_stops: Vec<Tracked>,
    /// Indices of the end-stop elements and their tracked state.
    end_stops: Vec<(usize, Tracked)>,
    /// Each magnet's table axes clamped at the last check.
    table_clamped: Vec<u8>,
    log: EventLog,
    pub(crate) diagnostics: DiagnosticsMonitor,
    /// The first terminal event, as the run's status (`None`: not stopped).
    stopped: Option<RunStatus>,
}

impl EventMonitor {
    /// Starts from a workspace evaluated at the initial state.
    pub(crate) fn new(model: &Model, ws: &Workspace) -> Self {
        let gap_stops = ws
            .stops
            .iter()
            .map(|s| Tracked {
                coordinate: s.gap,
                contact: s.contact,
            })
            .collect();
        let end_stops = model
            .elements
            .iter()
            .enumerate()
            .filter(|(_, e)| matches!(e.kind, ElementKind::Stop { .. }))
            .map(|(k, _)| {
                let out = &ws.elements[k];
                (
                    k,
                    Tracked {
                        coordinate: out.travel,
                        contact: out.contact,
                    },
                )
            })
            .collect();
        let mut monitor = Self {
            gap_stops,
            end_stops,
            table_clamped: vec![0; ws.magnets.len()],
            log: EventLog {
                events: Vec::with_capacity(64),
                dropped: 0,
            },
            diagnostics: DiagnosticsMonitor::new(model),
            stopped: None,
        };
        monitor.check_table_range(model, 0.0, ws);
        monitor
    }

    /// Reports each table axis a magnet's lookup newly left (clamped at the edge).
    fn check_table_range(&mut self, model: &Model, t: f64, ws: &Workspace) {
        for ((m, out), last) in model
            .magnets
            .iter()
            .zip(&ws.magnets)
            .zip(self.table_clamped.iter_mut())
        {
            let fresh = out.table_clamped & !*last;
            if fresh != 0 {
                for (bit, axis) in [(1u8, "current"), (2, "gap"), (4, "lateral")] {
                    if fresh & bit != 0 {
                        self.log
                            .push(t, EventKind::TableRange, &format!("{}.{axis}", m.name));
                    }
                }
            }
            *last = out.table_clamped;
        }
    }

    /// Records a terminal event and why the run stops there.
    pub(crate) fn stop(&mut self, time: f64, kind: EventKind, element: &str, message: String) {
        self.log.push(time, kind, element);
        if self.stopped.is_none() {
            self.stopped = Some(RunStatus {
                stopped_by: Some(kind),
                time,
                element: element.to_string(),
                message,
            });
        }
    }

    /// When the run's state diverged [s], if that stopped it (that state is not a result).
    pub(crate) fn diverged_at(&self) -> Option<f64> {
        self.stopped
            .as_ref()
            .filter(|s| s.stopped_by == Some(EventKind::Unstable))
            .map(|s| s.time)
    }

    /// Reports a contact change over `[t0, t1]` of one tracked stop; returns whether the
    /// contact changed.
    fn transition(
        log: &mut EventLog,
        (before, after): (Tracked, Tracked),
        (t0, t1): (f64, f64),
        (upper, lower): (f64, f64),
        (enter_upper, enter_lower, leave): (EventKind, EventKind, [EventKind; 2]),
        name: &str,
    ) -> bool {
        if before.contact == after.contact {
            return false;
        }
        let at = |threshold: f64| {
            let span = after.coordinate - before.coordinate;
            let w = if span != 0.0 {
                ((threshold - before.coordinate) / span).clamp(0.0, 1.0)
            } else {
                1.0
            };
            t0 + w * (t1 - t0)
        };
        match before.contact {
            Contact::Landing => log.push(at(upper), leave[0], name),
            Contact::Rail => log.push(at(lower), leave[1], name),
            Contact::None => {}
        }
        match after.contact {
            Contact::Landing => log.push(at(upper), enter_upper, name),
            Contact::Rail => log.push(at(lower), enter_lower, name),
            Contact::None => {}
        }
        true
    }

    /// Checks the state `y` reached at `t1` after a step from `t0`; `ws` must hold the
    /// model's evaluation at `(t1, y)`. Returns `true` if the run must stop.
    pub(crate) fn check(
        &mut self,
        model: &Model,
        t0: f64,
        t1: f64,
        y: &[f64],
        ws: &Workspace,
    ) -> bool {
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            let name = model.layout.names.get(k).map_or("?", String::as_str);
            self.stop(
                t1,
                EventKind::Unstable,
                "integrator",
                format!("the state became non-finite ({name} = {})", y[k]),
            );
            return true;
        }
        if let Some((element, message)) = self.diagnostics.divergence(model, ws) {
            self.stop(t1, EventKind::Unstable, &element, message);
            return true;
        }
        for (s, ((stop, tracked), now)) in model
            .stops
            .iter()
            .zip(self.gap_stops.iter_mut())
            .zip(&ws.stops)
            .enumerate()
        {
            let after = Tracked {
                coordinate: now.gap,
                contact: now.contact,
            };
            let changed = Self::transition(
                &mut self.log,
                (*tracked, after),
                (t0, t1),
                (stop.landing_gap, stop.stuck_gap),
                (
                    EventKind::Touchdown,
                    EventKind::RailContact,
                    [EventKind::Liftoff, EventKind::RailRelease],
                ),
                &stop.name,
            );
            if changed {
                self.diagnostics.count_contact_change(s);
                if after.contact != Contact::None {
                    self.diagnostics.note_contact(t1, y, Element::GapStop(s));
                }
            }
            *tracked = after;
        }
        for (k, tracked) in self.end_stops.iter_mut() {
            let element = &model.elements[*k];
            let ElementKind::Stop { lower, upper, .. } = element.kind else {
                continue;
            };
            let now = &ws.elements[*k];
            let after = Tracked {
                coordinate: now.travel,
                contact: now.contact,
            };
            let changed = Self::transition(
                &mut self.log,
                (*tracked, after),
                (t0, t1),
                (upper, lower),
                (
                    EventKind::EndStopContact,
                    EventKind::EndStopContact,
                    [EventKind::EndStopRelease, EventKind::EndStopRelease],
                ),
                &element.name,
            );
            if changed && after.contact != Contact::None {
                self.diagnostics.note_contact(t1, y, Element::EndStop(*k));
            }
            *tracked = after;
        }
        self.check_table_range(model, t1, ws);
        self.diagnostics.update(model, t0, t1, ws);
        let off_guideway = "left its rail's profile or the alignment (ran off the guideway)";
        for (m, out) in model.magnets.iter().zip(&ws.magnets) {
            if !out.on_rail {
                self.stop(t1, EventKind::EndOfGuideway, &m.name, off_guideway.into());
                return true;
            }
        }
        for (stop, out) in model.stops.iter().zip(&ws.stops) {
            if !out.on_rail {
                self.stop(
                    t1,
                    EventKind::EndOfGuideway,
                    &stop.name,
                    off_guideway.into(),
                );
                return true;
            }
        }
        for (body, scratch) in model.tree.bodies.iter().zip(&ws.bodies) {
            if let (Joint::Track(_), Some(section)) = (&body.joint, &scratch.track) {
                if !section.on_alignment {
                    self.stop(
                        t1,
                        EventKind::EndOfGuideway,
                        &body.name,
                        off_guideway.into(),
                    );
                    return true;
                }
            }
        }
        for (m, out) in model.magnets.iter().zip(&ws.magnets) {
            if out.min_segment_gap <= 0.0 {
                self.stop(
                    t1,
                    EventKind::Collision,
                    &m.name,
                    format!(
                        "a pole-face segment reached the rail (gap {:.3e} m)",
                        out.min_segment_gap
                    ),
                );
                return true;
            }
        }
        false
    }

    /// The events in time order, the diagnostics, and the status if the run stopped.
    pub(crate) fn finish(self) -> (Vec<Event>, Diagnostics, Option<RunStatus>) {
        let EventLog { events, dropped } = self.log;
        (events, self.diagnostics.finish(dropped), self.stopped)
    }
}
