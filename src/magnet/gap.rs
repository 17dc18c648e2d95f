//! Gap geometry (seed 001 Eqs 8–11): a rail seen from a body, so that the gap, gap rate
//! and face normal of any body point are cheap.
//!
//! For a straight rail with normal `n` and origin `o` and a body with rotation `R`
//! (body → world) and origin `x`, the gap of the body point `p` is
//! `c(p) = n · (o − x − R p) = d − n_b · p` with `n_b = Rᵀ n` and `d = n · (o − x)`, and its
//! rate is `ċ(p) = −n_b · (v + ω × p)` with the body-axes velocity `[ω; v]` (relative to
//! the rail's body when the rail moves). A rail that follows the alignment is looked up
//! point by point in the track's cross-section ([`crate::guideway::track`]), starting from
//! the body's track frame.

use nalgebra::Vector3;

use crate::guideway::spans::SpanPoint;
use crate::guideway::track::TrackRail;
use crate::guideway::{CrossSection, Rail};
use crate::multibody::spatial::{angular, linear};
use crate::multibody::BodyScratch;

/// One point's gap [m], gap rate [m/s] and face normal (body coordinates), and whether
/// the point lies over its rail.
#[derive(Debug, Clone, Copy)]
pub struct PointGap {
    /// Gap [m].
    pub gap: f64,
    /// Gap rate [m/s].
    pub rate: f64,
    /// Unit face normal in body coordinates, from the point towards the face.
    pub normal: Vector3<f64>,
    /// Whether the point lies over the rail (alignment and profiles).
    pub on_rail: bool,
    /// Lateral offset [m] from the rail's centre line along its lateral axis (the rail
    /// frame's y axis: left for a lift rail running along +x).
    pub lateral: f64,
    /// Lateral offset rate [m/s].
    pub lateral_rate: f64,
    /// Unit lateral axis in body coordinates.
    pub lateral_axis: Vector3<f64>,
    /// On flexible spans: the span under the point and its deflection there.
    pub span: Option<SpanPoint>,
}

/// What a segment needs of its gap: [`PointGap`] without the rates and lateral offset.
#[derive(Debug, Clone, Copy)]
pub struct SegmentGap {
    /// Gap [m].
    pub gap: f64,
    /// Unit face normal in body coordinates.
    pub normal: Vector3<f64>,
    /// Whether the point lies over the rail.
    pub on_rail: bool,
    /// On flexible spans: the span under the point and its deflection there.
    pub span: Option<SpanPoint>,
}

impl From<&PointGap> for SegmentGap {
    #[inline]
    fn from(p: &PointGap) -> Self {
        Self {
            gap: p.gap,
            normal: p.normal,
            on_rail: p.on_rail,
            span: p.span,
        }
    }
}

/// A straight rail in a body's coordinates.
#[derive(Debug, Clone, Copy)]
struct FlatFrame {
    normal: Vector3<f64>,
    offset: f64,
    lateral_axis: Vector3<f64>,
    lateral_offset: f64,
    along: Vector3<f64>,
    s_origin: f64,
    rail_velocity: Vector3<f64>,
    rail_angular_velocity: Vector3<f64>,
}

/// A track rail, where a body's lookups on it start, the body, and the state (whose
/// modal coordinates give the deflection of flexible spans).
#[derive(Debug, Clone, Copy)]
struct TrackFrame<'a> {
    track: &'a TrackRail,
    start: CrossSection,
    body: &'a BodyScratch,
    state: &'a [f64],
    /// A point on the spans nearby (the sensor's, for its segments).
    near: Option<SpanPoint>,
}

/// Lives on the stack for one evaluation: the size difference costs nothing (boxing would
/// allocate in the time loop).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
enum Kind<'a> {
    Flat(FlatFrame),
    Track(TrackFrame<'a>),
}

/// A rail seen from a body at one instant.
#[derive(Debug, Clone, Copy)]
pub struct GapFrame<'a> {
    kind: Kind<'a>,
    rail: &'a Rail,
}

impl<'a> GapFrame<'a> {
    /// The rail's gap frame for a body's current pose; `bodies` gives the rail body's,
    /// `state` the model's state (the deflection of flexible spans under a track rail).
    /// Lateral offsets of its points read 0 on a straight rail (see [`GapFrame::with_lateral`]).
    #[inline]
    pub fn new(
        rail: &'a Rail,
        (body, bodies): (&'a BodyScratch, &[BodyScratch]),
        state: &'a [f64],
    ) -> Self {
        Self::build(rail, body, bodies, state, false)
    }

    /// [`GapFrame::new`] whose points also carry their lateral offsets and rates (a law
    /// with guidance, or a coil whose back-EMF needs the lateral rate).
    #[inline]
    pub fn with_lateral(
        rail: &'a Rail,
        (body, bodies): (&'a BodyScratch, &[BodyScratch]),
        state: &'a [f64],
    ) -> Self {
        Self::build(rail, body, bodies, state, true)
    }

    #[inline]
    fn build(
        rail: &'a Rail,
        body: &'a BodyScratch,
        bodies: &[BodyScratch],
        state: &'a [f64],
        lateral: bool,
    ) -> Self {
        if let Some(track) = &rail.track {
            let start = body.track.unwrap_or_else(|| {
                CrossSection::at(
                    &track.alignment,
                    track.alignment.nearest_station(&body.x_world.trans),
                )
            });
            return Self {
                kind: Kind::Track(TrackFrame {
                    track,
                    start,
                    body,
                    state,
                    near: None,
                }),
                rail,
            };
        }
        let rot = body.x_world.rot;
        let (origin, normal, axis, rail_velocity, rail_angular_velocity) = match rail.body {
            None => (
                rail.origin,
                rail.normal,
                rail.axis,
                Vector3::zeros(),
                Vector3::zeros(),
            ),
            Some(k) => {
                let carrier = &bodies[k];
                let to_world = carrier.rotation();
                let w = to_world * angular(&carrier.velocity);
                let v = carrier.point_velocity(&Vector3::zeros())
                    + w.cross(&(body.x_world.trans - carrier.x_world.trans));
                (
                    carrier.x_world.trans + to_world * rail.origin,
                    to_world * rail.normal,
                    to_world * rail.axis,
                    rot * v,
                    rot * w,
                )
            }
        };
        let to_body = origin - body.x_world.trans;
        let (lateral_axis, lateral_offset) = if lateral {
            let axis_world = normal.cross(&axis);
            (rot * axis_world, -axis_world.dot(&to_body))
        } else {
            (Vector3::zeros(), 0.0)
        };
        Self {
            kind: Kind::Flat(FlatFrame {
                normal: rot * normal,
                offset: normal.dot(&to_body),
                lateral_axis,
                lateral_offset,
                along: rot * axis,
                s_origin: -axis.dot(&to_body),
                rail_velocity,
                rail_angular_velocity,
            }),
            rail,
        }
    }

    /// Gap, rate, normal and rail cover of a body point [m, body coordinates] on a track
    /// rail: the point is projected onto its cross-section (off the guideway if the
    /// projection fails).
    #[inline]
    fn track_point(&self, frame: &TrackFrame, point: &Vector3<f64>) -> PointGap {
        Self::track_point_section_of(self.rail, frame, point).0
    }

    /// [`GapFrame::track_point`] and the point's cross-section.
    #[inline]
    fn track_point_section_of(
        rail: &Rail,
        frame: &TrackFrame,
        point: &Vector3<f64>,
    ) -> (PointGap, CrossSection) {
        let track = frame.track;
        let body = frame.body;
        let to_body = &body.x_world.rot;
        let r = body.x_world.trans + to_body.tr_mul(point);
        let local_velocity = linear(&body.velocity) + angular(&body.velocity).cross(point);
        let r_rate = to_body.tr_mul(&local_velocity);
        let (section, settled) = match frame.start.project(&track.alignment, &r) {
            Some(section) => (section, true),
            None => (frame.start, false),
        };
        let span = rail.spans.as_ref().and_then(|spans| match &frame.near {
            Some(near) => spans.at_near(frame.state, section.s, near),
            None => spans.at(frame.state, section.s),
        });
        let g = track.gap(
            &section,
            (&r, &r_rate),
            (rail.vertical.as_ref(), rail.lateral.as_ref()),
            span.as_ref(),
        );
        (
            PointGap {
                gap: g.gap,
                rate: g.rate,
                normal: to_body * g.normal,
                on_rail: g.on_rail && settled,
                lateral: g.lateral,
                lateral_rate: g.lateral_rate,
                lateral_axis: to_body * g.lateral_axis,
                span: span.map(|r| r.point),
            },
            section,
        )
    }

    /// [`GapFrame::point`], and for a track rail the frame restarted from the point's
    /// cross-section, so that nearby points (a magnet's segments around its sensor) start
    /// their projections close by.
    #[inline]
    pub fn point_and_restart(&mut self, point: &Vector3<f64>, body: &BodyScratch) -> PointGap {
        match &mut self.kind {
            Kind::Track(frame) => {
                let (gap, section) = Self::track_point_section_of(self.rail, frame, point);
                frame.start = section;
                frame.near = gap.span;
                gap
            }
            Kind::Flat(_) => self.point(point, body),
        }
    }

    /// Gap [m], gap rate [m/s], face normal and rail cover of a body point [m, body
    /// coordinates]; `body` is the body the frame was made for.
    #[inline]
    pub fn point(&self, point: &Vector3<f64>, body: &BodyScratch) -> PointGap {
        match &self.kind {
            Kind::Track(frame) => self.track_point(frame, point),
            Kind::Flat(frame) => {
                let w = angular(&body.velocity) - frame.rail_angular_velocity;
                let velocity = linear(&body.velocity) - frame.rail_velocity + w.cross(point);
                let mut gap = frame.offset - frame.normal.dot(point);
                let mut rate = -frame.normal.dot(&velocity);
                let s = frame.s_origin + frame.along.dot(point);
                if self.rail.vertical.is_some() {
                    let (z, slope) = self.rail.profile_at(s);
                    gap += z;
                    rate += slope * frame.along.dot(&velocity);
                }
                PointGap {
                    gap,
                    rate,
                    normal: frame.normal,
                    on_rail: self.rail.contains(s),
                    lateral: frame.lateral_offset + frame.lateral_axis.dot(point),
                    lateral_rate: frame.lateral_axis.dot(&velocity),
                    lateral_axis: frame.lateral_axis,
                    span: None,
                }
            }
        }
    }

    /// Gap [m] of a body point [m, body coordinates].
    #[inline]
    pub fn gap(&self, point: &Vector3<f64>) -> f64 {
        match &self.kind {
            Kind::Track(frame) => self.track_point(frame, point).gap,
            Kind::Flat(frame) => {
                let flat = frame.offset - frame.normal.dot(point);
                if self.rail.vertical.is_none() {
                    return flat;
                }
                flat + self
                    .rail
                    .profile_value(frame.s_origin + frame.along.dot(point))
            }
        }
    }

    /// Gap [m], face normal (body coordinates), rail cover and span point of a body point
    /// [m, body coordinates], without the rate on a straight rail.
    #[inline]
    pub fn segment(&self, point: &Vector3<f64>, body: &BodyScratch) -> SegmentGap {
        match &self.kind {
            Kind::Track(_) => SegmentGap::from(&self.point(point, body)),
            Kind::Flat(frame) => {
                let flat = frame.offset - frame.normal.dot(point);
                if self.rail.vertical.is_none() {
                    return SegmentGap {
                        gap: flat,
                        normal: frame.normal,
                        on_rail: true,
                        span: None,
                    };
                }
                let s = frame.s_origin + frame.along.dot(point);
                SegmentGap {
                    gap: flat + self.rail.profile_value(s),
                    normal: frame.normal,
                    on_rail: self.rail.contains(s),
                    span: None,
                }
            }
        }
    }
}
