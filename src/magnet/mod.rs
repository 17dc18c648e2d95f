//! Levitation magnets as a chain of parts: gap sensor → controller → coil → force law,
//! each declaring its own states, inputs and parameters; the pole face is split into
//! segments that each carry a share of the force law at their own gap.

pub mod coil;
pub mod gap;
pub mod law;
pub mod table;

use nalgebra::Vector3;

pub use coil::{Coil, CommandKind, CurrentDriver, VoltageCoil};
pub use gap::GapFrame;
pub use law::{ForceLaw, LawSample};

use crate::control::Controller;
use crate::multibody::BodyScratch;

/// A magnet on a body acting against a rail; its pole face is split into equal segments
/// along its length, each carrying `1/N` of the force law at the segment centre.
#[derive(Debug, Clone)]
pub struct Magnet {
    /// Unique name.
    pub name: String,
    /// Index of the carrying body.
    pub body: usize,
    /// Index of the rail.
    pub rail: usize,
    /// Pole-face centre in body coordinates [m].
    pub centre: Vector3<f64>,
    /// Body carrying the gap sensor (usually `body`).
    pub sensor_body: usize,
    /// Gap sensor point in `sensor_body` coordinates [m] (usually `centre`).
    pub sensor_point: Vector3<f64>,
    /// Segment centres in body coordinates [m].
    pub segment_points: Vec<Vector3<f64>>,
    /// Force law of the whole magnet.
    pub law: ForceLaw,
    /// Share of the law each segment carries (`1/N`).
    pub segment_share: f64,
    /// The coil and its driver.
    pub coil: Coil,
    /// Gap controller (`None`: command zero).
    pub controller: Option<Controller>,
    /// Offset of the coil's states (the current) in the state vector.
    pub coil_offset: usize,
    /// Offset of the controller's own states (held outputs) in the state vector.
    pub controller_offset: usize,
    /// Whether the segments need their gap and lateral rates (back-EMF) and lateral
    /// offsets (guidance), beyond gap and normal.
    pub full_segments: bool,
    /// Whether the law depends on the lateral offset (the rail lookups then carry it).
    pub lateral_law: bool,
}

impl Magnet {
    /// Smallest segment gap [m] for the body's current pose and the state `y`.
    pub fn min_segment_gap(
        &self,
        rail: &crate::guideway::Rail,
        bodies: &[BodyScratch],
        y: &[f64],
    ) -> f64 {
        let frame = GapFrame::new(rail, (&bodies[self.body], bodies), y);
        self.segment_points
            .iter()
            .map(|p| frame.gap(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// Segment centres of a pole face of `length` [m] along unit `axis` about `centre`.
    pub fn segment_centres(
        centre: &Vector3<f64>,
        axis: &Vector3<f64>,
        length: f64,
        n_segments: usize,
    ) -> Vec<Vector3<f64>> {
        let n = n_segments as f64;
        (0..n_segments)
            .map(|k| centre + axis * (length * (-0.5 + (k as f64 + 0.5) / n)))
            .collect()
    }
}
