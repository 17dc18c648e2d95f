//! The flat state vector's layout and the per-run scratch [`Workspace`].
//!
//! State `y = [q | v | x]`: joint coordinates, joint velocities, then the force elements'
//! own states (one coil current per magnet). Names for every entry are in
//! [`StateLayout::names`].

use nalgebra::Vector3;

use crate::model::Model;
use crate::multibody::{BodyScratch, Contact, ElementOutput, MarkerState};

/// Offsets and names of the state vector.
#[derive(Debug, Clone, Default)]
pub struct StateLayout {
    /// Number of joint coordinates.
    pub nq: usize,
    /// Number of joint velocities.
    pub nv: usize,
    /// Number of force-element states.
    pub nx: usize,
    /// Name of every entry, e.g. `car.z`, `car.qw`, `car.vz`, `front_left.current`.
    pub names: Vec<String>,
}

impl StateLayout {
    /// Total state length.
    pub fn n_state(&self) -> usize {
        self.nq + self.nv + self.nx
    }

    /// Offset of the joint velocities.
    pub fn v_offset(&self) -> usize {
        self.nq
    }

    /// Offset of the element states.
    pub fn x_offset(&self) -> usize {
        self.nq + self.nv
    }
}

/// What a magnet evaluation left behind (for output and events).
#[derive(Debug, Clone, Copy, Default)]
pub struct MagnetScratch {
    /// Sensor gap [m] (at the pole-face centre unless the magnet's sensor is elsewhere).
    pub gap: f64,
    /// Sensor gap rate [m/s].
    pub gap_rate: f64,
    /// Current command [A].
    pub current_ref: f64,
    /// Total attraction force [N].
    pub force: f64,
    /// Smallest segment gap [m].
    pub min_segment_gap: f64,
    /// Whether every segment lies over the rail (profiles and alignment).
    pub on_rail: bool,
    /// Face normal at the sensor point, sensor-body coordinates.
    pub sensor_normal: Vector3<f64>,
    /// Whether the sensor point lies over the rail.
    pub sensor_on_rail: bool,
}

/// What a stop evaluation left behind.
#[derive(Debug, Clone, Copy, Default)]
pub struct StopScratch {
    /// Gap at the stop point [m].
    pub gap: f64,
    /// Force on the body along the gap normal [N].
    pub force: f64,
    /// Contact side.
    pub contact: Contact,
    /// Whether the stop point lies over the rail (profiles and alignment).
    pub on_rail: bool,
}

/// Scratch buffers of one run, sized at construction: nothing is allocated per step.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Per-body kinematics and dynamics.
    pub bodies: Vec<BodyScratch>,
    /// Per-magnet results of the last evaluation.
    pub magnets: Vec<MagnetScratch>,
    /// Per-stop results of the last evaluation.
    pub stops: Vec<StopScratch>,
    /// Per-element results of the last evaluation.
    pub elements: Vec<ElementOutput>,
    /// Every marker's world pose and velocity at the last evaluation.
    pub markers: Vec<MarkerState>,
    /// Joint forces, one per velocity coordinate [N or N·m].
    pub joint_force: Vec<f64>,
    /// Joint accelerations of the last evaluation.
    pub qdd: Vec<f64>,
    /// Time [s] that decides discrete modes (controller on/off) for the current step.
    pub mode_time: f64,
}

impl Workspace {
    /// Scratch for `model`.
    pub fn new(model: &Model) -> Self {
        let bodies = model.tree.scratch();
        let markers = model.markers.iter().map(|m| m.state(&bodies)).collect();
        Self {
            bodies,
            markers,
            magnets: vec![MagnetScratch::default(); model.magnets.len()],
            stops: vec![StopScratch::default(); model.stops.len()],
            elements: vec![ElementOutput::default(); model.elements.len()],

            joint_force: vec![0.0; model.tree.nv],
            qdd: vec![0.0; model.tree.nv],
            mode_time: 0.0,
        }
    }
}
