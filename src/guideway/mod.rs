//! The guideway: rail frames that gaps are measured against (the geometry is in
//! [`crate::magnet::GapFrame`]), their irregularity profiles along the track coordinate,
//! and the alignment of tangents, clothoids and arcs.
//!
//! A rail is either straight — a frame fixed in the world or on a body, whose face may
//! carry a vertical profile `z(s)` (irregularity and deflection, along the gap normal) over
//! the track coordinate `s = x_rail · (r − origin)` — or it follows the guideway's
//! [`alignment`] (tangents, clothoids, arcs with cant) at a lateral offset and height, with
//! vertical and lateral profiles over the alignment's `s` ([`track`]).

pub mod alignment;
pub mod profile;
pub mod spans;
pub mod track;

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

pub use alignment::Alignment;
pub use profile::Profile;
pub use spans::Spans;
pub use track::{CrossSection, TrackPlacement, TrackRail};

/// A rail face: a frame fixed in the world or on a body (a rail that moves: a span, a
/// guideway beam on supports), whose origin lies on the face and whose z axis is the gap
/// normal `n`, pointing from the magnet's pole face towards the rail.
#[derive(Debug, Clone)]
pub struct Rail {
    /// Unique name.
    pub name: String,
    /// Body carrying the rail (`None`: the ground). Magnet and stop forces react on it.
    pub body: Option<usize>,
    /// Rail frame origin in the carrying body's (or world) coordinates [m].
    pub origin: Vector3<f64>,
    /// Rail → body (or world) rotation.
    pub rotation: Matrix3<f64>,
    /// Gap normal `n` in body (or world) coordinates (third column of `rotation`).
    pub normal: Vector3<f64>,
    /// Track direction in body (or world) coordinates (first column of `rotation`): `s` grows
    /// along it.
    pub axis: Vector3<f64>,
    /// Displacement of the rail face along `n` over `s` [m] (towards the magnet is
    /// negative: a positive `z` raises a rail that hangs above the magnet, opening the gap).
    pub vertical: Option<Profile>,
    /// For a rail that follows the alignment: its placement (then `origin`, `rotation`,
    /// `normal`, `axis` are unused and `body` is `None`).
    pub track: Option<TrackRail>,
    /// Lateral displacement of a track rail along the canted left axis over `s` [m].
    pub lateral: Option<Profile>,
    /// The flexible spans a track rail lies on (`None`: a rigid guideway).
    pub spans: Option<Arc<Spans>>,
}

impl Rail {
    /// A rail from its frame.
    pub fn new(name: String, origin: Vector3<f64>, rotation: Matrix3<f64>) -> Self {
        Self {
            name,
            body: None,
            origin,
            normal: rotation.column(2).into_owned(),
            axis: rotation.column(0).into_owned(),
            rotation,
            vertical: None,
            track: None,
            lateral: None,
            spans: None,
        }
    }

    /// A rail that follows `alignment` at `placement`.
    pub fn on_track(name: String, placement: TrackPlacement, alignment: Arc<Alignment>) -> Self {
        let mut rail = Self::new(name, Vector3::zeros(), Matrix3::identity());
        rail.track = Some(TrackRail {
            placement,
            alignment,
        });
        rail
    }

    /// The same (track) rail with a lateral profile.
    pub fn with_lateral_profile(mut self, profile: Profile) -> Self {
        self.lateral = Some(profile);
        self
    }

    /// The same rail carried by body `body`.
    pub fn on_body(mut self, body: usize) -> Self {
        self.body = Some(body);
        self
    }

    /// The same rail with a vertical profile.
    pub fn with_vertical_profile(mut self, profile: Profile) -> Self {
        self.vertical = Some(profile);
        self
    }

    /// Profile displacement [m] and slope at track coordinate `s` [m], clamped to the
    /// profile's range (the event monitor ends a run that leaves it); `(0, 0)` without one.
    #[inline]
    pub fn profile_at(&self, s: f64) -> (f64, f64) {
        match &self.vertical {
            None => (0.0, 0.0),
            Some(p) => p
                .value_slope(s.clamp(p.s_min(), p.s_max()))
                .unwrap_or((0.0, 0.0)),
        }
    }

    /// Profile displacement [m] at track coordinate `s` [m], clamped like
    /// [`Rail::profile_at`]; 0 without a profile.
    #[inline]
    pub fn profile_value(&self, s: f64) -> f64 {
        match &self.vertical {
            None => 0.0,
            Some(p) => p.value(s.clamp(p.s_min(), p.s_max())).unwrap_or(0.0),
        }
    }

    /// Whether track coordinate `s` [m] lies on the rail's profile (always, without one).
    #[inline]
    pub fn contains(&self, s: f64) -> bool {
        self.vertical.as_ref().is_none_or(|p| p.contains(s))
    }
}
