//! The serialisable model description (`ModelSpec`) that the Python builder writes.
//!
//! Everything is SI: m, kg, s, A, N, rad. Quaternions are `[w, x, y, z]`. A spec is
//! plain data; [`crate::Model::from_spec`] validates it and builds the immutable model.

use serde::{Deserialize, Serialize};

use crate::guideway::alignment::Section;
use crate::magnet::law::ForceLawSpec;

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.80665]
}

fn identity_quaternion() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

fn default_axis_x() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

fn default_segments() -> usize {
    1
}

/// A whole model: bodies in a tree, rails, magnets and stops.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Gravity vector in the world frame [m/s²]; default `[0, 0, −9.80665]`.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Rigid bodies; each names its parent (or the ground) through its joint.
    pub bodies: Vec<BodySpec>,
    /// Rail frames that magnets and stops measure their gap against.
    #[serde(default)]
    pub rails: Vec<RailSpec>,
    /// Levitation magnets (force elements with a coil current state).
    #[serde(default)]
    pub magnets: Vec<MagnetSpec>,
    /// Unilateral gap stops (landing skids and the stuck limit).
    #[serde(default)]
    pub stops: Vec<StopSpec>,
    /// Markers: named frames on bodies or on the ground that force elements connect.
    #[serde(default)]
    pub markers: Vec<MarkerSpec>,
    /// Force elements between two markers (action on `marker_i`, reaction on `marker_j`).
    #[serde(default)]
    pub elements: Vec<ElementSpec>,
    /// Force tables shared by name (a magnet's law `{"type": "table_ref", "name": …}`
    /// refers to one), so that a table used by many magnets is written once; default none.
    #[serde(default)]
    pub tables: std::collections::BTreeMap<String, crate::magnet::table::TableSpec>,
    /// The guideway's horizontal alignment, which track frames and track rails follow;
    /// default none.
    #[serde(default)]
    pub guideway: Option<GuidewaySpec>,
}

/// A guideway alignment: sections chained from a start point and heading (see
/// [`crate::guideway::alignment`] for the geometry and the cant sign).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidewaySpec {
    /// World `(x, y)` of `s = 0` [m]; default `[0, 0]`.
    #[serde(default)]
    pub start_position: [f64; 2],
    /// Heading at `s = 0` [rad], from world x towards world y; default 0.
    #[serde(default)]
    pub start_heading: f64,
    /// Tangents, clothoids and arcs, at least one.
    pub sections: Vec<Section>,
    /// Rows of flexible spans that track rails may lie on; default none (rigid).
    #[serde(default)]
    pub spans: Vec<SpansSpec>,
}

/// A row of equal simply supported spans along the alignment (Euler–Bernoulli beams as
/// modal coordinates, see [`crate::guideway::spans`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpansSpec {
    /// Unique name (prefix of the modal state names).
    pub name: String,
    /// Track coordinate of the first support [m], on the alignment.
    pub first_support: f64,
    /// Span length [m], > 0.
    pub length: f64,
    /// Number of spans, in [1, 10 000]; the row must end on the alignment.
    pub count: usize,
    /// Bending stiffness EI [N·m²], > 0.
    pub bending_stiffness: f64,
    /// Mass per length [kg/m], > 0.
    pub mass_per_length: f64,
    /// Modal damping ratio ζ [-], in [0, 1); default 0.
    #[serde(default)]
    pub damping_ratio: f64,
    /// Modes per span, in [1, 8]; default 3.
    #[serde(default = "three")]
    pub modes: usize,
}

fn three() -> usize {
    3
}

fn zero6() -> [f64; 6] {
    [0.0; 6]
}

/// A named frame fixed on a body (or on the ground).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSpec {
    /// Unique name.
    pub name: String,
    /// Body carrying the marker; `None` for the ground (world frame).
    #[serde(default)]
    pub body: Option<String>,
    /// Origin in body (or world) coordinates [m]; default zero.
    #[serde(default)]
    pub position: [f64; 3],
    /// Orientation relative to the body (or world), quaternion `[w, x, y, z]`; default identity.
    #[serde(default = "identity_quaternion")]
    pub orientation: [f64; 4],
}

/// A force element between marker `i` and marker `j`: the force and moment it computes act
/// on `i`'s body at `i`'s origin, and equal and opposite on `j`'s body at the same point.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ElementSpec {
    /// Point-to-point spring-damper. Tension `T = preload + k (L − free_length) + d L̇`
    /// along the line between the markers' origins (pulls them together when positive).
    Spring {
        /// Unique name.
        name: String,
        /// First marker.
        marker_i: String,
        /// Second marker.
        marker_j: String,
        /// Stiffness `k` [N/m], ≥ 0.
        stiffness: f64,
        /// Damping `d` [N·s/m], ≥ 0; default 0.
        #[serde(default)]
        damping: f64,
        /// Free length [m], ≥ 0.
        free_length: f64,
        /// Tension at the free length [N]; default 0.
        #[serde(default)]
        preload: f64,
    },
    /// Linear 6-DOF bushing in marker `j`'s axes: with the displacement of `i` relative to
    /// `j`, `u = [d; θ]` (translation [m], rotation vector [rad]), the wrench on `i` is
    /// `preload − K (u − offset) − C u̇` (force [N] then moment [N·m], `j` axes).
    Bushing {
        /// Unique name.
        name: String,
        /// First marker.
        marker_i: String,
        /// Second marker (its axes are the bushing's).
        marker_j: String,
        /// Diagonal stiffness `[kx, ky, kz, krx, kry, krz]` [N/m, N·m/rad], each ≥ 0.
        stiffness: [f64; 6],
        /// Diagonal damping [N·s/m, N·m·s/rad], each ≥ 0; default 0.
        #[serde(default = "zero6")]
        damping: [f64; 6],
        /// Unloaded displacement `[dx, dy, dz, θx, θy, θz]` [m, rad]; default 0.
        #[serde(default = "zero6")]
        offset: [f64; 6],
        /// Constant wrench on `i` [N, N·m], `j` axes; default 0.
        #[serde(default = "zero6")]
        preload: [f64; 6],
    },
    /// Air spring: vertical (marker `j` z) stiffness and damping about a free height, lateral
    /// (x, y) shear stiffness and damping, and a vertical preload (the static load it carries
    /// at its free height). A bushing with no rotational stiffness.
    AirSpring {
        /// Unique name.
        name: String,
        /// Upper marker (on the body it carries).
        marker_i: String,
        /// Lower marker (its z axis is the spring axis).
        marker_j: String,
        /// Vertical stiffness [N/m], ≥ 0.
        vertical_stiffness: f64,
        /// Vertical damping [N·s/m], ≥ 0; default 0.
        #[serde(default)]
        vertical_damping: f64,
        /// Lateral stiffness [N/m], ≥ 0; default 0.
        #[serde(default)]
        lateral_stiffness: f64,
        /// Lateral damping [N·s/m], ≥ 0; default 0.
        #[serde(default)]
        lateral_damping: f64,
        /// Height of `i` above `j` at which the spring carries exactly `preload` [m]; default 0.
        #[serde(default)]
        free_height: f64,
        /// Vertical force pushing `i` up at the free height [N]; default 0.
        #[serde(default)]
        preload: f64,
    },
    /// Torsion spring about marker `j`'s z axis: with the relative rotation angle `φ` of `i`
    /// about that axis, the moment on `i` is `preload − k (φ − free_angle) − d φ̇` (anti-roll bar).
    /// `φ` is wrapped to (−π, π]: the element is meant for twists below ±π.
    Torsion {
        /// Unique name.
        name: String,
        /// First marker.
        marker_i: String,
        /// Second marker (its z axis is the torsion axis).
        marker_j: String,
        /// Stiffness [N·m/rad], ≥ 0.
        stiffness: f64,
        /// Damping [N·m·s/rad], ≥ 0; default 0.
        #[serde(default)]
        damping: f64,
        /// Unloaded angle [rad]; default 0.
        #[serde(default)]
        free_angle: f64,
        /// Moment at the free angle [N·m]; default 0.
        #[serde(default)]
        preload: f64,
    },
    /// Unilateral end stop along marker `j`'s z axis: with `s = z_j · (r_i − r_j)`, beyond
    /// `upper` it pushes `i` back with `max(0, k (s − upper) + d ṡ)`, below `lower` with
    /// `max(0, k (lower − s) − d ṡ)`; free in between. It never pulls.
    Stop {
        /// Unique name.
        name: String,
        /// First marker.
        marker_i: String,
        /// Second marker (its z axis is the stop axis).
        marker_j: String,
        /// Lower limit of `s` [m]; default none.
        #[serde(default)]
        lower: Option<f64>,
        /// Upper limit of `s` [m]; default none.
        #[serde(default)]
        upper: Option<f64>,
        /// Contact stiffness [N/m], > 0.
        stiffness: f64,
        /// Contact damping [N·s/m], ≥ 0; default 0.
        #[serde(default)]
        damping: f64,
    },
    /// A constant force and moment in world axes on marker `i`'s body at its origin (with no
    /// reaction: it comes from outside the model, e.g. a disturbance `f_d`).
    Force {
        /// Unique name.
        name: String,
        /// Marker the force acts at.
        marker_i: String,
        /// Force in world axes [N]; default zero.
        #[serde(default)]
        force: [f64; 3],
        /// Moment in world axes [N·m]; default zero.
        #[serde(default)]
        moment: [f64; 3],
    },
}

/// A rigid body and the joint that connects it to its parent.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name.
    pub name: String,
    /// Mass [kg], finite and > 0 (a track frame: 0, the default).
    #[serde(default)]
    pub mass: f64,
    /// Centre of mass in body coordinates [m]; default at the body frame origin.
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass in body axes [kg·m²], symmetric positive
    /// definite (a track frame: zero, the default).
    #[serde(default)]
    pub inertia: [[f64; 3]; 3],
    /// The joint to the parent body (or ground).
    pub joint: JointSpec,
}

/// Joint types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    /// 6 DOF: position (3) and unit quaternion (4); velocity `[ω; v]` in body axes (6).
    Free,
    /// 0 DOF: the body is welded to its parent.
    Fixed,
    /// 1 DOF: translation along `axis` of the joint frame [m].
    Prismatic,
    /// 1 DOF: rotation about `axis` of the joint frame [rad].
    Revolute,
    /// 0 DOF, prescribed: the track frame of the guideway at `s(t) = s0 + speed·t +
    /// acceleration·t²/2` (x along the tangent, y left, z up, canted). A root (parent: the
    /// ground) with zero mass and inertia; needs a `guideway`.
    Track,
}

/// A joint: its type, the joint frame in the parent and its initial coordinates.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Joint type.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Parent body name; `None` for the ground (world frame).
    #[serde(default)]
    pub parent: Option<String>,
    /// Joint frame origin in parent coordinates [m]; default zero.
    #[serde(default)]
    pub position: [f64; 3],
    /// Joint frame orientation relative to the parent, quaternion `[w, x, y, z]`; default identity.
    #[serde(default = "identity_quaternion")]
    pub orientation: [f64; 4],
    /// Joint axis in joint-frame coordinates (prismatic, revolute); normalised on build.
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// Initial coordinates: free `[x, y, z, qw, qx, qy, qz]` (m, quaternion of body relative
    /// to the joint frame), prismatic `[s]` (m), revolute `[θ]` (rad); default rest pose.
    #[serde(default)]
    pub q0: Option<Vec<f64>>,
    /// Initial velocities: free `[ωx, ωy, ωz, vx, vy, vz]` in body axes (rad/s, m/s),
    /// prismatic/revolute `[ṡ]`/`[θ̇]`; default zero.
    #[serde(default)]
    pub v0: Option<Vec<f64>>,
    /// Track joint: track coordinate at `t = 0` [m], on the alignment; default 0.
    #[serde(default)]
    pub s0: Option<f64>,
    /// Track joint: speed along the track [m/s], finite; default 0.
    #[serde(default)]
    pub speed: Option<f64>,
    /// Track joint: constant acceleration along the track [m/s²], finite; default 0.
    #[serde(default)]
    pub acceleration: Option<f64>,
}

/// A rail: a frame fixed in the world whose z axis is the gap normal (pointing from the
/// magnet pole face towards the rail face) and whose origin lies on the rail face.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RailSpec {
    /// Unique name.
    pub name: String,
    /// Body carrying the rail (a moving rail: forces react on it); `None` for the ground.
    #[serde(default)]
    pub body: Option<String>,
    /// Rail frame origin in the carrying body's (or world) coordinates [m].
    #[serde(default)]
    pub origin: [f64; 3],
    /// Rail frame orientation, quaternion `[w, x, y, z]` rail → world; default identity.
    /// The frame's x axis is the track direction (`s` grows along it).
    #[serde(default = "identity_quaternion")]
    pub orientation: [f64; 4],
    /// Displacement of the rail face along the gap normal over the track coordinate `s`
    /// (irregularity plus any deflection); for a track rail, along the canted up axis over
    /// the alignment's `s`. Default none (a flat face).
    #[serde(default)]
    pub vertical_profile: Option<ProfileSpec>,
    /// A track rail's displacement along the canted left axis over the alignment's `s`
    /// [m]; default none.
    #[serde(default)]
    pub lateral_profile: Option<ProfileSpec>,
    /// Makes this a rail that follows the guideway's alignment, placed in its
    /// cross-section (then `origin`, `orientation` and `body` keep their defaults).
    #[serde(default)]
    pub track: Option<TrackRailSpec>,
}

/// Where a track rail's face sits in the track's cross-section.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackRailSpec {
    /// Lateral offset of the face from the centre line [m], + left; default 0.
    #[serde(default)]
    pub lateral: f64,
    /// Height of the face above the canted track plane [m]; default 0.
    #[serde(default)]
    pub height: f64,
    /// Roll of the face normal about the tangent [rad]: 0 (default) points it up (a rail
    /// above the magnet), ±π/2 makes a lateral (guidance) face.
    #[serde(default)]
    pub roll: f64,
    /// The row of flexible spans (`guideway.spans`) the rail lies on; default none (rigid).
    #[serde(default)]
    pub spans: Option<String>,
}

/// A profile sampled on a uniform grid of the track coordinate, interpolated by a C2 cubic
/// spline (see [`crate::guideway::Profile`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileSpec {
    /// Track coordinate of the first sample [m].
    pub s0: f64,
    /// Sample spacing [m], > 0.
    pub spacing: f64,
    /// Samples [m], at least 4, finite.
    pub values: Vec<f64>,
}

/// A piecewise-linear gap reference through knots, held constant outside them.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Knot times [s], strictly increasing, at least one.
    pub times: Vec<f64>,
    /// Gap at each knot [m].
    pub values: Vec<f64>,
}

/// Digital timing of a controller: samples at `t = k·period`, zero-order hold.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingSpec {
    /// Sample period [s], > 0.
    pub period: f64,
    /// Whether the output computed at a sample applies one sample later (a one-sample
    /// computational delay); default false.
    #[serde(default)]
    pub delay: bool,
    /// Gap sensor white-noise standard deviation [m], ≥ 0; default 0.
    #[serde(default)]
    pub noise_std: f64,
    /// Gap quantisation step [m], ≥ 0 (0: none); default 0.
    #[serde(default)]
    pub quantum: f64,
    /// Noise seed; default 0.
    #[serde(default)]
    pub seed: u64,
}

/// Gap controller of one magnet.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// PD on the sensor gap, a current command:
    /// `i_ref = clip(i_bias + k_p (c − c_ref(t)) + k_d ċ, ±limit)` while on, `0` while off.
    Pd {
        /// Proportional gain [A/m].
        k_p: f64,
        /// Derivative gain on the measured gap rate [A·s/m].
        k_d: f64,
        /// Feed-forward (equilibrium) current [A].
        i_bias: f64,
        /// Time the controller switches on [s]; default 0.
        #[serde(default)]
        on_time: f64,
        /// Time the controller switches off [s]; default never.
        #[serde(default)]
        off_time: Option<f64>,
        /// Gap reference.
        reference: ReferenceSpec,
        /// Digital timing; default none (continuous).
        #[serde(default)]
        sampling: Option<SamplingSpec>,
    },
    /// State feedback, a voltage command:
    /// `u = u_bias − k_gap (c − c_ref(t)) − k_gap_rate ċ − k_current (i − i_bias)` while
    /// on, `0` while off.
    StateFeedback {
        /// Gain on the gap error [V/m].
        k_gap: f64,
        /// Gain on the gap rate [V·s/m].
        k_gap_rate: f64,
        /// Gain on the current error [V/A].
        k_current: f64,
        /// Bias voltage [V].
        u_bias: f64,
        /// Bias current [A].
        i_bias: f64,
        /// Time the controller switches on [s]; default 0.
        #[serde(default)]
        on_time: f64,
        /// Time the controller switches off [s]; default never.
        #[serde(default)]
        off_time: Option<f64>,
        /// Gap reference.
        reference: ReferenceSpec,
        /// Digital timing; default none (continuous).
        #[serde(default)]
        sampling: Option<SamplingSpec>,
    },
}

/// Coil current driver: a first-order lag with command saturation.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriverSpec {
    /// Cut-off angular frequency `ω_c` [rad/s], > 0.
    pub cutoff: f64,
    /// Command limit `±i_max` [A], > 0.
    pub current_limit: f64,
}

/// The coil of a magnet and what drives it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum CoilSpec {
    /// An ideal current driver (a first-order lag).
    Current {
        /// Cut-off angular frequency `ω_c` [rad/s], > 0.
        cutoff: f64,
        /// Command limit `±i_max` [A], > 0.
        current_limit: f64,
    },
    /// A voltage-driven coil behind a chopper; its inductance and back-EMF come from the
    /// force law's flux linkage.
    Voltage {
        /// Resistance [Ω], > 0.
        resistance: f64,
        /// Supply voltage [V], > 0.
        supply_voltage: f64,
        /// Current limit [A], > 0; default none.
        #[serde(default)]
        current_limit: Option<f64>,
        /// Inner current-loop gain [V/A], > 0, for a current-commanding controller; default
        /// none.
        #[serde(default)]
        current_loop_gain: Option<f64>,
    },
}

/// A levitation magnet mounted on a body, acting against a rail.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    /// Unique name.
    pub name: String,
    /// Body carrying the magnet.
    pub body: String,
    /// Rail the magnet acts against.
    pub rail: String,
    /// Pole-face centre in body coordinates [m]; also the gap sensor point unless
    /// `sensor` says otherwise.
    pub position: [f64; 3],
    /// Where the controller's gap sensor sits; default at the pole-face centre.
    #[serde(default)]
    pub sensor: Option<SensorSpec>,
    /// Direction of the pole length in body coordinates; default `[1, 0, 0]`.
    #[serde(default = "default_axis_x")]
    pub axis: [f64; 3],
    /// Pole-face length [m], ≥ 0.
    pub length: f64,
    /// Number of equal segments of the pole face, ≥ 1; default 1.
    #[serde(default = "default_segments")]
    pub n_segments: usize,
    /// Force law of the whole magnet (each segment carries 1/N of it).
    pub law: ForceLawSpec,
    /// Current driver (the older form of `coil: {"type": "current", …}`); give one of
    /// `driver` and `coil`.
    #[serde(default)]
    pub driver: Option<DriverSpec>,
    /// The coil and its driver; give one of `driver` and `coil`.
    #[serde(default)]
    pub coil: Option<CoilSpec>,
    /// Gap controller; `None` leaves the command at zero.
    #[serde(default)]
    pub controller: Option<ControllerSpec>,
    /// Initial coil current [A]; default 0.
    #[serde(default)]
    pub initial_current: f64,
}

/// A gap sensor: a point on some body whose gap to the magnet's rail the controller reads.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Body carrying the sensor.
    pub body: String,
    /// Sensor point in that body's coordinates [m].
    pub position: [f64; 3],
}

/// A unilateral stop along a rail's gap normal, at a point on a body.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopSpec {
    /// Unique name.
    pub name: String,
    /// Body carrying the stop point.
    pub body: String,
    /// Rail the gap is measured against.
    pub rail: String,
    /// Stop point in body coordinates [m].
    pub position: [f64; 3],
    /// Gap at which the landing skid touches down [m]; pushes towards the rail beyond it.
    #[serde(default)]
    pub landing_gap: Option<f64>,
    /// Gap at which the magnet touches the rail [m]; pushes away from the rail below it.
    #[serde(default)]
    pub stuck_gap: Option<f64>,
    /// Contact stiffness [N/m], > 0.
    pub stiffness: f64,
    /// Contact damping [N·s/m], ≥ 0.
    pub damping: f64,
}
