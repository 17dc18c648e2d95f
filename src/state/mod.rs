//! The flat state vector's layout and the per-run scratch [`Workspace`].
//!
//! State `y = [q | v | x]`: joint coordinates, joint velocities, then the parts' own
//! states (coil currents, a sampled controller's held outputs, …), each declared by its
//! part as a [`StateDecl`] and given its place at build time. Names and kinds of every
//! entry are in [`StateLayout::names`] and [`StateLayout::kinds`].

use nalgebra::Vector3;

use crate::guideway::spans::SpanPoint;
use crate::model::Model;
use crate::multibody::{BodyScratch, Contact, ElementOutput, MarkerState};

/// What a state entry measures (its unit), for tolerances and for the Python views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateKind {
    /// A position [m].
    Length,
    /// An angle or a quaternion component [rad or 1].
    Angle,
    /// A linear velocity [m/s].
    Velocity,
    /// An angular velocity [rad/s].
    AngularVelocity,
    /// A coil current [A].
    Current,
    /// A flux linkage [Wb].
    FluxLinkage,
    /// A modal coordinate [m].
    Modal,
    /// A discrete (held) value updated only at sample instants; its rate is zero.
    Held,
    /// Any other continuous state of a part.
    Other,
}

impl StateKind {
    /// Stable lower-case name (used by the Python layer).
    pub fn as_str(&self) -> &'static str {
        match self {
            StateKind::Length => "length",
            StateKind::Angle => "angle",
            StateKind::Velocity => "velocity",
            StateKind::AngularVelocity => "angular_velocity",
            StateKind::Current => "current",
            StateKind::FluxLinkage => "flux_linkage",
            StateKind::Modal => "modal",
            StateKind::Held => "held",
            StateKind::Other => "other",
        }
    }
}

/// One state a part declares at build time: its name, kind and initial value.
#[derive(Debug, Clone, PartialEq)]
pub struct StateDecl {
    /// Full name, e.g. `front_left.current`.
    pub name: String,
    /// What it measures.
    pub kind: StateKind,
    /// Initial value [its unit].
    pub initial: f64,
}

impl StateDecl {
    /// A declaration.
    pub fn new(name: String, kind: StateKind, initial: f64) -> Self {
        Self {
            name,
            kind,
            initial,
        }
    }
}

/// Collects the parts' state declarations into the element block `x` of the state and
/// hands each part the offset of its first state.
#[derive(Debug, Clone, Default)]
pub struct StateAllocator {
    offset: usize,
    /// Declarations in state order.
    pub decls: Vec<StateDecl>,
}

impl StateAllocator {
    /// An allocator whose first state sits at `offset` (after `q` and `v`).
    pub fn new(offset: usize) -> Self {
        Self {
            offset,
            decls: Vec::new(),
        }
    }

    /// Appends a part's states; returns the offset of its first one in `y`.
    pub fn allocate(&mut self, decls: Vec<StateDecl>) -> usize {
        let at = self.offset + self.decls.len();
        self.decls.extend(decls);
        at
    }
}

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
    /// Kind of every entry.
    pub kinds: Vec<StateKind>,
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
    /// Controller command acting now [A for a current command, V for a voltage one].
    pub current_ref: f64,
    /// Coil current [A].
    pub current: f64,
    /// Voltage applied to the coil [V] (0 with an ideal current driver).
    pub voltage: f64,
    /// Total attraction (lift) force [N].
    pub force: f64,
    /// Total guidance force along the magnet's lateral axis [N].
    pub guidance_force: f64,
    /// Sensor lateral offset from the rail's centre line [m].
    pub lateral: f64,
    /// Table axes clamped at any segment (bits: 1 current, 2 gap, 4 lateral).
    pub table_clamped: u8,
    /// Smallest segment gap [m].
    pub min_segment_gap: f64,
    /// Whether every segment lies over the rail (profiles and alignment).
    pub on_rail: bool,
    /// Face normal at the sensor point, sensor-body coordinates.
    pub sensor_normal: Vector3<f64>,
    /// Whether the sensor point lies over the rail.
    pub sensor_on_rail: bool,
    /// On flexible spans: the span under the sensor point and its deflection there.
    pub sensor_span: Option<SpanPoint>,
    /// Downward deflection of the rail under the sensor point [m] (0 on a rigid guideway).
    pub rail_deflection: f64,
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
    /// Modal forces on the flexible spans [N], per spans row, span and mode.
    pub span_forces: Vec<f64>,
    /// Joint forces, one per velocity coordinate [N or N·m].
    pub joint_force: Vec<f64>,
    /// Joint accelerations of the last evaluation.
    pub qdd: Vec<f64>,
    /// Time [s] that decides discrete modes (controller on/off) for the current step.
    pub mode_time: f64,
    /// Whether sampled controllers act as continuous ones (their live command, not the
    /// held one): the limit of a vanishing sample period, for linearisation; default false.
    pub continuous_sampling: bool,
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

            span_forces: vec![0.0; model.spans.iter().map(|s| s.n_forces()).sum()],
            joint_force: vec![0.0; model.tree.nv],
            qdd: vec![0.0; model.tree.nv],
            mode_time: 0.0,
            continuous_sampling: false,
        }
    }
}
