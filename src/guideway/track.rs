//! Rails that follow the alignment and the track-following frame: the track's
//! cross-section at any `s`, the projection of a world point onto it, and the gap of a
//! point against a rail face placed in that cross-section.
//!
//! # Cross-section
//! At track coordinate `s` the track frame (see [`super::alignment`]) has origin `c(s)` on
//! the centre line and axes `t` (along, horizontal), `y_t` (left, canted), `z_t` (up, canted);
//! `n_h = (−sin ψ, cos ψ, 0)` is the horizontal left normal, so `y_t = cos φ n_h + sin φ ẑ`
//! and `z_t = −sin φ n_h + cos φ ẑ`. The cross-section is the plane through `c(s)` normal to
//! `t`: a world point `r` belongs to the cross-section at `s_r` where
//! `f(s) = (r − c(s))·t(s) = 0`. Its local coordinates are `ρ_y = (r − c)·y_t`,
//! `ρ_z = (r − c)·z_t` [m].
//!
//! # Rail face
//! A rail at lateral offset `d` [m, + left], height `h` [m, + up] and face roll `θ` [rad]
//! carries a vertical profile `Z(s)` (along `z_t`) and a lateral profile `Y(s)` (along `y_t`)
//! [m]; its face passes through `P(s) = c + (d + Y) y_t + (h + Z) z_t` with normal
//! `n = n_y y_t + n_z z_t`, `(n_y, n_z) = (−sin θ, cos θ)` (θ = 0: normal up, the rail above
//! the magnet). The gap of `r` is `g = n·(P(s_r) − r) = n_y (d + Y − ρ_y) + n_z (h + Z − ρ_z)`.
//!
//! # Gap rate
//! Differentiating along the motion `ṙ` of the point (the rail is fixed in the world):
//! `ṡ_r = t·ṙ / (1 − κ (r − c)·n_h)`, and with `y_t' = φ' z_t − κ cos φ t`,
//! `z_t' = −φ' y_t + κ sin φ t` (`φ' = dφ/ds`) and `(r − c)·t = 0`,
//! `ρ̇_y = ṙ·y_t + ṡ_r φ' ρ_z`, `ρ̇_z = ṙ·z_t − ṡ_r φ' ρ_y`, so
//! `ġ = n_y (Y' ṡ_r − ρ̇_y) + n_z (Z' ṡ_r − ρ̇_z)`. A cant ramp therefore raises a rail at
//! lateral `d` with slope `φ' d` along the track, as the magnets feel it.
//!
//! # Projection
//! `s_r` is found by Newton's method on `f` with the step of the osculating circle,
//! `Δs = atan2(κ f, 1 − κ (r − c)·n_h) / κ` (`Δs = f` for `κ = 0`), exact in one step on
//! tangents and arcs (on a clothoid with `κ` taken halfway to the first-order target), from
//! a start cross-section (the body's track frame, or a nearby point's). It ends after a step
//! within a tangent or arc, after a step below [`FINAL_STEP`], or when
//! `|Δs| ≤` [`PROJECTION_TOLERANCE`]; each new cross-section is advanced from the previous
//! one by series ([`CrossSection::advance`]).

use std::sync::Arc;

use nalgebra::Vector3;

use super::alignment::{Alignment, AlignmentPoint};
use super::profile::Profile;
use super::spans::SpanResponse;

/// Largest Newton step [m] after which a projection is accepted (the cross-section's
/// error is then below 1e-13 m in the gap for any rail slope below 1e-2).
pub const PROJECTION_TOLERANCE: f64 = 1e-11;

/// How far past its ends [m] a section's formulas are used for a point at a joint
/// (rounding of the breakpoint time).
pub const JOINT_TOLERANCE: f64 = 1e-9;

/// A Newton step [m] below which the iteration ends after taking it: the next would be
/// of order `κ'·ρ·step²` or `κ²·step²`, below 1e-14 m.
pub const FINAL_STEP: f64 = 1e-6;

/// Most Newton iterations of one projection (two suffice on railway curves from a start
/// within a few metres; more means the point is far from the alignment).
pub const MAX_PROJECTION_ITERATIONS: usize = 12;

/// Largest heading or cant change [rad] over which a cross-section is advanced from the
/// previous one by short series instead of a fresh evaluation (the series below are then
/// exact to rounding).
pub const MAX_SERIES_TURN: f64 = 0.25;

/// `(sin x, cos x)` by their Taylor series, exact to rounding for `|x| ≤`
/// [`MAX_SERIES_TURN`] (next terms below 3e-18).
#[inline]
pub(crate) fn small_sin_cos(x: f64) -> (f64, f64) {
    if x == 0.0 {
        return (0.0, 1.0);
    }
    let x2 = x * x;
    // Below 0.05 rad four (five) terms are exact to rounding: the next is below 5e-18.
    let (sin_terms, cos_terms) = if x.abs() <= 0.05 {
        (&SIN_SERIES[..4], &COS_SERIES[..5])
    } else {
        (&SIN_SERIES[..], &COS_SERIES[..])
    };
    let horner = |terms: &[f64]| terms.iter().rev().fold(0.0, |acc, &c| c + x2 * acc);
    (x * horner(sin_terms), horner(cos_terms))
}

/// Coefficients `(−1)^k / (2k + 1)!` of `sin(x)/x` in powers of `x²`.
const SIN_SERIES: [f64; 6] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
];

/// Coefficients `(−1)^k / (2k)!` of `cos(x)` in powers of `x²`.
const COS_SERIES: [f64; 7] = [
    1.0,
    -1.0 / 2.0,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
];

/// Coefficients `(−1)^k / (2k + 1)` of `atan(x)/x` in powers of `x²`.
const ATAN_SERIES: [f64; 8] = [
    1.0,
    -1.0 / 3.0,
    1.0 / 5.0,
    -1.0 / 7.0,
    1.0 / 9.0,
    -1.0 / 11.0,
    1.0 / 13.0,
    -1.0 / 15.0,
];

/// Nodes and weights of the 4-point Gauss–Legendre rule on [0, 1].
const GL4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// The track's cross-section at one track coordinate.
#[derive(Debug, Clone, Copy)]
pub struct CrossSection {
    /// Track coordinate [m], clamped to the alignment.
    pub s: f64,
    /// Whether the unclamped coordinate lies on the alignment.
    pub on_alignment: bool,
    /// Centre-line point `c(s)` [m, world].
    pub origin: Vector3<f64>,
    /// Tangent `t` (world, horizontal).
    pub along: Vector3<f64>,
    /// Curvature `κ` [1/m].
    pub curvature: f64,
    /// Curvature rate `κ' = dκ/ds` [1/m²].
    pub curvature_rate: f64,
    /// `(sin φ, cos φ)` of the cant `φ`.
    pub cant_sin_cos: (f64, f64),
    /// Cant rate `φ' = dφ/ds` [rad/m].
    pub cant_rate: f64,
    /// Track coordinates `[start, end]` [m] of the section holding `s`.
    section: (f64, f64),
}

impl CrossSection {
    /// Horizontal left normal `n_h = ẑ × t` (world).
    #[inline]
    pub fn level_left(&self) -> Vector3<f64> {
        Vector3::new(-self.along.y, self.along.x, 0.0)
    }

    /// Canted left axis `y_t = cos φ n_h + sin φ ẑ` (world).
    #[inline]
    pub fn left(&self) -> Vector3<f64> {
        let (sin_cant, cos_cant) = self.cant_sin_cos;
        Vector3::new(-self.along.y * cos_cant, self.along.x * cos_cant, sin_cant)
    }

    /// Canted up axis `z_t = −sin φ n_h + cos φ ẑ` (world).
    #[inline]
    pub fn up(&self) -> Vector3<f64> {
        let (sin_cant, cos_cant) = self.cant_sin_cos;
        Vector3::new(self.along.y * sin_cant, -self.along.x * sin_cant, cos_cant)
    }

    /// The cross-section of an evaluated alignment point at `s` [m] in the section spanning
    /// `section` [m].
    #[inline]
    fn of_point(point: &AlignmentPoint, s: f64, on_alignment: bool, section: (f64, f64)) -> Self {
        let (sin_heading, cos_heading) = point.heading.sin_cos();
        let (sin_cant, cos_cant) = point.cant.sin_cos();
        Self {
            s,
            on_alignment,
            origin: Vector3::new(point.position.x, point.position.y, 0.0),
            along: Vector3::new(cos_heading, sin_heading, 0.0),
            curvature: point.curvature,
            curvature_rate: point.curvature_rate,
            cant_sin_cos: (sin_cant, cos_cant),
            cant_rate: point.cant_rate,
            section,
        }
    }

    /// The cross-section at `s` [m]; outside the alignment (or NaN) it is the one at the
    /// nearest end with `on_alignment = false` (the event monitor ends the run; nothing is
    /// extrapolated).
    #[inline]
    pub fn at(alignment: &Alignment, s: f64) -> Self {
        let on_alignment = alignment.contains(s);
        let clamped = if on_alignment {
            s
        } else if s > alignment.length() {
            alignment.length()
        } else {
            0.0
        };
        // A clamped coordinate lies on the alignment (the last section, failing that).
        let index = alignment
            .section_index(clamped)
            .unwrap_or(alignment.sections().len() - 1);
        let point = alignment.evaluate_in(index, clamped);
        Self::of_point(
            &point,
            clamped,
            on_alignment,
            alignment.section_bounds(index),
        )
    }

    /// The cross-section at `s` [m] as [`CrossSection::at`], but where `s` lies on (or
    /// within [`JOINT_TOLERANCE`] of) the section holding `hint` [m], by that section's
    /// formulas: at a section joint the side is that of `hint`. An integrator passes the
    /// position at the middle of its step, so that a step ending on a joint sees the
    /// one-sided limit of the section it crossed (the joints are breakpoints).
    #[inline]
    pub fn at_beside(alignment: &Alignment, s: f64, hint: f64) -> Self {
        let on_alignment = alignment.contains(s);
        let clamped = s.clamp(0.0, alignment.length());
        let Some(index) = alignment.section_index(hint.clamp(0.0, alignment.length())) else {
            return Self::at(alignment, s);
        };
        let bounds = alignment.section_bounds(index);
        if !(clamped >= bounds.0 - JOINT_TOLERANCE && clamped <= bounds.1 + JOINT_TOLERANCE) {
            return Self::at(alignment, s);
        }
        let point = alignment.evaluate_in(index, clamped);
        Self::of_point(&point, clamped, on_alignment, bounds)
    }

    /// The cross-section at `target` [m]: advanced from this one by series when `target`
    /// lies in the same section and the heading and cant turn by at most
    /// [`MAX_SERIES_TURN`] on the way (no trigonometric call), else evaluated afresh.
    #[inline]
    pub fn advance(&self, alignment: &Alignment, target: f64) -> Self {
        let u = target - self.s;
        let (kappa, kappa_rate) = (self.curvature, self.curvature_rate);
        if u.abs() <= FINAL_STEP && target >= self.section.0 && target <= self.section.1 {
            return self.advance_tiny(u);
        }
        let turn = u.abs() * (kappa.abs() + 0.5 * kappa_rate.abs() * u.abs());
        let twist = self.cant_rate * u;
        let inside = target >= self.section.0 && target <= self.section.1;
        if !(inside && turn <= MAX_SERIES_TURN && twist.abs() <= MAX_SERIES_TURN) {
            return Self::at(alignment, target);
        }
        // Displacement in the frame of the current tangent: ∫₀ᵘ (cos θ, sin θ) dv with
        // θ(v) = κ v + κ' v²/2 (|θ| ≤ turn): the chord of the arc in closed form, or 4-point
        // Gauss–Legendre on the clothoid (error below 1e-15 m for turn ≤ 0.25).
        let heading_change = u * (kappa + 0.5 * kappa_rate * u);
        let (along, across) = if kappa_rate == 0.0 {
            let half = 0.5 * heading_change;
            let (sin_half, cos_half) = small_sin_cos(half);
            let chord = if half == 0.0 { u } else { u * sin_half / half };
            (chord * cos_half, chord * sin_half)
        } else {
            let (mut a, mut c) = (0.0, 0.0);
            for (node, weight) in GL4 {
                let v = node * u;
                let (sin_theta, cos_theta) = small_sin_cos(v * (kappa + 0.5 * kappa_rate * v));
                a += weight * cos_theta;
                c += weight * sin_theta;
            }
            (a * u, c * u)
        };
        let (sin_turn, cos_turn) = small_sin_cos(heading_change);
        let level_left = self.level_left();
        let along_dir = self.along * cos_turn + level_left * sin_turn;
        let (sin_twist, cos_twist) = small_sin_cos(twist);
        let (sin_cant, cos_cant) = self.cant_sin_cos;
        let (sin_cant, cos_cant) = (
            sin_cant * cos_twist + cos_cant * sin_twist,
            cos_cant * cos_twist - sin_cant * sin_twist,
        );
        Self {
            s: target,
            on_alignment: true,
            origin: self.origin + self.along * along + level_left * across,
            along: along_dir,
            curvature: kappa + kappa_rate * u,
            curvature_rate: kappa_rate,
            cant_sin_cos: (sin_cant, cos_cant),
            cant_rate: self.cant_rate,
            section: self.section,
        }
    }

    /// [`CrossSection::advance`] by `|u| ≤` [`FINAL_STEP`] [m] within the section, to first
    /// order in the turn `θ = u (κ + κ' u/2)` (|θ| < 1e-6: the neglected terms are below
    /// `u θ²`, 1e-18 m).
    #[inline]
    fn advance_tiny(&self, u: f64) -> Self {
        let (kappa, kappa_rate) = (self.curvature, self.curvature_rate);
        let turn = u * (kappa + 0.5 * kappa_rate * u);
        let across = u * u * (0.5 * kappa + kappa_rate * u / 6.0);
        let level_left = self.level_left();
        let cos_turn = 1.0 - 0.5 * turn * turn;
        let twist = self.cant_rate * u;
        let (sin_cant, cos_cant) = self.cant_sin_cos;
        let cos_twist = 1.0 - 0.5 * twist * twist;
        Self {
            s: self.s + u,
            on_alignment: true,
            origin: self.origin + self.along * u + level_left * across,
            along: self.along * cos_turn + level_left * turn,
            curvature: kappa + kappa_rate * u,
            curvature_rate: kappa_rate,
            cant_sin_cos: (
                sin_cant * cos_twist + cos_cant * twist,
                cos_cant * cos_twist - sin_cant * twist,
            ),
            cant_rate: self.cant_rate,
            section: self.section,
        }
    }

    /// The Newton step [m] towards the cross-section of world point `r` [m]:
    /// `atan2(κ f, 1 − κ d) / κ` (by its series for a small angle).
    #[inline]
    fn step_towards(&self, r: &Vector3<f64>) -> f64 {
        let offset = r - self.origin;
        let f = offset.dot(&self.along);
        // On a clothoid, the circle of the curvature halfway to the first-order target
        // (its heading there is the clothoid's): the step then lands within ~1e-7 m.
        let curvature = self.curvature + 0.5 * self.curvature_rate * f;
        if curvature == 0.0 {
            return f;
        }
        let denominator = 1.0 - curvature * offset.dot(&self.level_left());
        let chord_step = f / denominator;
        let x = curvature * chord_step;
        if x.abs() <= 0.1 && denominator > 0.0 {
            // atan(x)/x = Σ (−x²)^k / (2k + 1), to k = 7 (next term below 1e-17), or to
            // k = 4 for |x| ≤ 0.02 (next below 1e-18).
            let x2 = x * x;
            let terms = if x.abs() <= 0.02 {
                &ATAN_SERIES[..5]
            } else {
                &ATAN_SERIES[..]
            };
            let series = terms
                .iter()
                .rev()
                .fold(0.0, |acc, &coefficient| coefficient + x2 * acc);
            chord_step * series
        } else {
            (curvature * f).atan2(denominator) / curvature
        }
    }

    /// The cross-section holding world point `r` [m], by Newton from `self`; `None` if the
    /// iteration does not settle (a point far from the alignment). Its `on_alignment` is
    /// false if the point lies beyond an end.
    #[inline]
    pub fn project(&self, alignment: &Alignment, r: &Vector3<f64>) -> Option<Self> {
        let mut section = *self;
        for _ in 0..MAX_PROJECTION_ITERATIONS {
            let step = section.step_towards(r);
            if step.abs() <= PROJECTION_TOLERANCE {
                return Some(section);
            }
            let target = section.s + step;
            if !target.is_finite() {
                return None;
            }
            if !alignment.contains(target) {
                let end = Self::at(alignment, target);
                if end.s == section.s {
                    // Pinned at an end: the point lies beyond it.
                    return Some(end);
                }
                section = end;
                continue;
            }
            let inside = target >= section.section.0 && target <= section.section.1;
            let exact = section.curvature_rate == 0.0 && inside;
            let last = inside && step.abs() <= FINAL_STEP;
            section = section.advance(alignment, target);
            if exact || last {
                // The circle step is exact within a tangent or an arc (the cross-section
                // plane does not depend on the cant); after a step below FINAL_STEP
                // Newton's next one would be below 1e-14 m: no checking step needed.
                return Some(section);
            }
        }
        None
    }
}

/// The prescribed motion of a track-following frame along the alignment:
/// `s(t) = s0 + speed·t + acceleration·t²/2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackMotion {
    /// Track coordinate at `t = 0` [m].
    pub s0: f64,
    /// Speed along the track at `t = 0` [m/s]; default 0.
    pub speed: f64,
    /// Constant acceleration along the track [m/s²]; default 0.
    pub acceleration: f64,
}

impl TrackMotion {
    /// `(s [m], ṡ [m/s])` at time `t` [s].
    #[inline]
    pub fn station(&self, t: f64) -> (f64, f64) {
        (
            self.s0 + t * (self.speed + 0.5 * self.acceleration * t),
            self.speed + self.acceleration * t,
        )
    }
}

/// Where a rail sits in the track's cross-section, and its face normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPlacement {
    /// Lateral offset `d` of the face point from the centre line [m], + left; default 0.
    pub lateral: f64,
    /// Height `h` of the face point above the canted track plane [m]; default 0.
    pub height: f64,
    /// Roll `θ` of the face normal about the track tangent [rad]; default 0 (normal up).
    pub roll: f64,
    /// `n_y = −sin θ`.
    pub normal_left: f64,
    /// `n_z = cos θ`.
    pub normal_up: f64,
}

impl TrackPlacement {
    /// A placement from offset `lateral` [m], `height` [m] and face `roll` [rad].
    pub fn new(lateral: f64, height: f64, roll: f64) -> Self {
        let (sin_roll, cos_roll) = roll.sin_cos();
        Self {
            lateral,
            height,
            roll,
            normal_left: -sin_roll,
            normal_up: cos_roll,
        }
    }
}

/// A rail that follows the alignment: its placement and the alignment it follows.
#[derive(Debug, Clone)]
pub struct TrackRail {
    /// Where the face sits in the cross-section.
    pub placement: TrackPlacement,
    /// The guideway's alignment (shared with the model and the track frames).
    pub alignment: Arc<Alignment>,
}

/// The gap of one point against a track rail.
#[derive(Debug, Clone, Copy)]
pub struct TrackGap {
    /// Gap [m].
    pub gap: f64,
    /// Gap rate [m/s].
    pub rate: f64,
    /// Face normal (world), pointing from the point towards the face.
    pub normal: Vector3<f64>,
    /// Whether the point lies over the alignment and the rail's profiles.
    pub on_rail: bool,
    /// Lateral offset [m] of the point from the face's centre line, along the face's
    /// lateral axis (the normal turned by −90° about the tangent: left for a lift face).
    pub lateral: f64,
    /// Its rate [m/s].
    pub lateral_rate: f64,
    /// The face's lateral axis (world).
    pub lateral_axis: Vector3<f64>,
}

/// Profile value and slope at `s` [m] (clamped to its range), `(0, 0)` without one.
#[inline]
fn profile_at(profile: Option<&Profile>, s: f64) -> (f64, f64) {
    match profile {
        None => (0.0, 0.0),
        Some(p) => p
            .value_slope(s.clamp(p.s_min(), p.s_max()))
            .unwrap_or((0.0, 0.0)),
    }
}

impl TrackRail {
    /// Gap of world point `r` [m] moving at `r_rate` [m/s] in cross-section `section`
    /// (the point's own, from [`CrossSection::project`]), with the rail's vertical and
    /// lateral profiles and, on flexible spans, their downward deflection `span` there
    /// (the face moves down by `w`: `Z − w`, rate `Z' ṡ − (w' ṡ + ∂w/∂t)`).
    #[inline]
    pub fn gap(
        &self,
        section: &CrossSection,
        (r, r_rate): (&Vector3<f64>, &Vector3<f64>),
        (vertical, lateral): (Option<&Profile>, Option<&Profile>),
        span: Option<&SpanResponse>,
    ) -> TrackGap {
        let p = &self.placement;
        let offset = r - section.origin;
        let (left, up) = (section.left(), section.up());
        let (rho_left, rho_up) = (offset.dot(&left), offset.dot(&up));
        let (mut z, z_slope) = profile_at(vertical, section.s);
        let (y, y_slope) = profile_at(lateral, section.s);
        let s_rate = section.along.dot(r_rate)
            / (1.0 - section.curvature * offset.dot(&section.level_left()));
        let mut z_rate = z_slope * s_rate;
        if let Some(w) = span {
            z -= w.point.deflection;
            z_rate -= w.slope * s_rate + w.rate;
        }
        let gap =
            p.normal_left * (p.lateral + y - rho_left) + p.normal_up * (p.height + z - rho_up);
        let twist = s_rate * section.cant_rate;
        let rho_left_rate = left.dot(r_rate) + twist * rho_up;
        let rho_up_rate = up.dot(r_rate) - twist * rho_left;
        let rate = p.normal_left * (y_slope * s_rate - rho_left_rate)
            + p.normal_up * (z_rate - rho_up_rate);
        let lateral_offset =
            p.normal_up * (rho_left - p.lateral - y) - p.normal_left * (rho_up - p.height - z);
        let lateral_rate = p.normal_up * (rho_left_rate - y_slope * s_rate)
            - p.normal_left * (rho_up_rate - z_rate);
        let on_profiles = vertical.is_none_or(|q| q.contains(section.s))
            && lateral.is_none_or(|q| q.contains(section.s));
        TrackGap {
            gap,
            rate,
            normal: left * p.normal_left + up * p.normal_up,
            on_rail: section.on_alignment && on_profiles,
            lateral: lateral_offset,
            lateral_rate,
            lateral_axis: left * p.normal_up - up * p.normal_left,
        }
    }
}
