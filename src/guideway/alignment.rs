//! Horizontal alignment of a guideway along the track coordinate `s`: tangents, clothoids
//! and circular arcs with their cant, evaluated allocation-free inside the time loop.
//!
//! # Geometry
//! The alignment is a plane curve in the world x–y plane (z up), parametrised by its arc
//! length `s` [m], `0 ≤ s ≤ length`. Each [`Section`] has a length and a curvature
//! `κ = dψ/ds` [1/m] that is constant (tangent `κ = 0`, arc `κ = 1/R`) or linear in `s`
//! (clothoid); `κ > 0` turns left (towards +y of the track frame). The heading `ψ` [rad]
//! is measured from the world x axis towards the world y axis and is *not* wrapped: it
//! accumulates along the track, so it is continuous even after a full turn.
//!
//! Sections are joined with continuous position and heading (the start of a section is the
//! end of the previous one). Continuity of curvature (and of cant) between sections is
//! *not* required: a tangent followed directly by an arc is accepted, with a step in `κ`.
//! A well-designed curve puts a clothoid between them.
//!
//! # Cant
//! The cant (superelevation) `φ` [rad] is carried by the sections: constant on a tangent
//! and on an arc, linear in `s` along a clothoid (from `cant_start` to `cant_end`). So the
//! cant is a piecewise-linear function of `s`, and it can only ramp along a transition;
//! it need not be continuous across joints either (a step is accepted, not checked).
//!
//! **Sign:** `φ` is the right-handed rotation of the track cross-section about the track
//! x axis (the tangent): positive `φ` turns the track's y axis towards z, i.e. raises its
//! **left** side, like a positive roll angle of a vehicle body in the x-forward, y-left,
//! z-up frame (and like ASAM OpenDRIVE's superelevation, "positive when the road falls to
//! the right"). A curve to the **left** (`κ > 0`) is therefore banked with **negative**
//! cant, a curve to the right with positive cant; [`balancing_cant`] gives the sign.
//! The cant pivots about the alignment (the track centre line).
//!
//! # Evaluation
//! Tangents and arcs are evaluated in closed form. A clothoid's position is the integral
//! `∫₀ᵘ (cos ψ(v), sin ψ(v)) dv` with `ψ` quadratic in `v`, computed by an 8-point
//! Gauss–Legendre rule on equal panels of length `h` with `max|κ|·h ≤`
//! [`MAX_TURN_PER_PANEL`] (a bound on the heading change over a panel). A transition curve
//! of railway size (`max|κ|·L` below 0.5 rad; the seed's 60 m to R = 800 m has 0.075) is
//! one panel, i.e. 8 `sin_cos` evaluations, and its position is exact to rounding: the
//! tests find 7e-15 m along and 1e-16 m across for that clothoid against the Fresnel
//! series, and below 1e-12 m for a 75 m spiral turning 4.7 rad (15 panels). The cost grows
//! with the heading change of the section, not with its length. Locating the section of
//! `s` is a binary search over the section starts (O(log n_sections)); nothing is
//! allocated after construction.
//!
//! Outside `[0, length]` (or for a NaN `s`) [`Alignment::evaluate`] and
//! [`Alignment::track_frame`] return `None`, so that the caller can report the event
//! ("left the guideway") instead of extrapolating. At a joint `s` belongs to the *later*
//! section, so one-sided quantities (curvature rate, cant rate, and curvature or cant
//! where they step) are the values just after the joint; at `s = length` they are those of
//! the last section.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{MaglevError, Result};

/// Largest `max|κ|·h` [rad] (bound on the heading change) over one Gauss–Legendre panel
/// of length `h` of a clothoid.
///
/// With 8 nodes, one panel of a clothoid from κ = 0 with `max|κ|·h` = 1 (2, 4) is
/// integrated to 2e-16 (2e-14, 2e-11) relative to `h` (measured against the Fresnel
/// series); 0.5 keeps the quadrature at rounding with a margin.
pub const MAX_TURN_PER_PANEL: f64 = 0.5;

/// Largest `max(|κ_start|, |κ_end|)·length` [rad] of a clothoid section (about 16 turns,
/// far beyond any track), so that one evaluation needs at most 200 quadrature panels.
pub const MAX_CLOTHOID_TURN: f64 = 100.0;

/// Nodes of the 8-point Gauss–Legendre rule on [−1, 1] (positive half; symmetric).
const GL_NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];

/// Weights of the 8-point Gauss–Legendre rule, matching [`GL_NODES`].
const GL_WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// One section of a horizontal alignment.
///
/// In a model spec it is written e.g. `{"type": "tangent", "length": 370.0}`,
/// `{"type": "clothoid", "length": 60.0, "curvature_start": 0.0, "curvature_end": 0.00125,
/// "cant_start": 0.0, "cant_end": -0.0698}` or
/// `{"type": "arc", "length": 100.0, "curvature": 0.00125, "cant": -0.0698}`;
/// omitted cants default to 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum Section {
    /// A straight line (curvature 0) with constant cant.
    Tangent {
        /// Length along the track [m], finite and > 0.
        length: f64,
        /// Cant [rad], constant along the section (default 0; sign in the module docs).
        #[serde(default)]
        cant: f64,
    },
    /// A clothoid (Euler spiral): curvature and cant linear in `s` along the section.
    Clothoid {
        /// Length along the track [m], finite and > 0.
        length: f64,
        /// Curvature at the start [1/m], signed (positive turns left).
        curvature_start: f64,
        /// Curvature at the end [1/m], signed (positive turns left).
        curvature_end: f64,
        /// Cant at the start [rad] (default 0).
        #[serde(default)]
        cant_start: f64,
        /// Cant at the end [rad] (default 0).
        #[serde(default)]
        cant_end: f64,
    },
    /// A circular arc of constant curvature `1/R` and constant cant.
    Arc {
        /// Length along the track [m], finite and > 0.
        length: f64,
        /// Curvature `1/R` [1/m], signed (positive turns left); 0 is a straight line.
        curvature: f64,
        /// Cant [rad], constant along the section (default 0).
        #[serde(default)]
        cant: f64,
    },
}

impl Section {
    /// Length of the section [m].
    pub fn length(&self) -> f64 {
        match *self {
            Section::Tangent { length, .. }
            | Section::Clothoid { length, .. }
            | Section::Arc { length, .. } => length,
        }
    }

    /// `(curvature at start [1/m], curvature at end [1/m], cant at start [rad], cant at
    /// end [rad])`.
    pub fn end_values(&self) -> (f64, f64, f64, f64) {
        match *self {
            Section::Tangent { cant, .. } => (0.0, 0.0, cant, cant),
            Section::Clothoid {
                curvature_start,
                curvature_end,
                cant_start,
                cant_end,
                ..
            } => (curvature_start, curvature_end, cant_start, cant_end),
            Section::Arc {
                curvature, cant, ..
            } => (curvature, curvature, cant, cant),
        }
    }

    fn validate(&self, index: usize) -> Result<()> {
        let name = |field: &str| format!("sections[{index}].{field}");
        let length = self.length();
        if !(length.is_finite() && length >= MIN_SECTION_LENGTH) {
            return Err(MaglevError::parameter(
                name("length"),
                length,
                format!("finite and >= {MIN_SECTION_LENGTH:e} m"),
            ));
        }
        let check_curvature = |field: &str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(MaglevError::parameter(name(field), value, "finite (1/m)"))
            }
        };
        let check_cant = |field: &str, value: f64| {
            if value.is_finite() && value.abs() < std::f64::consts::FRAC_PI_2 {
                Ok(())
            } else {
                Err(MaglevError::parameter(
                    name(field),
                    value,
                    "finite and within (−π/2, π/2) rad",
                ))
            }
        };
        match *self {
            Section::Tangent { cant, .. } => check_cant("cant", cant),
            Section::Clothoid {
                curvature_start,
                curvature_end,
                cant_start,
                cant_end,
                ..
            } => {
                check_curvature("curvature_start", curvature_start)?;
                check_curvature("curvature_end", curvature_end)?;
                // Bounds the quadrature's cost (2·MAX_CLOTHOID_TURN panels at most).
                let turn = length * curvature_start.abs().max(curvature_end.abs());
                if turn > MAX_CLOTHOID_TURN {
                    return Err(MaglevError::parameter(
                        name("curvature_end"),
                        curvature_end,
                        format!(
                            "such that max(|curvature_start|, |curvature_end|) · length \
                             ≤ {MAX_CLOTHOID_TURN} rad (it is {turn})"
                        ),
                    ));
                }
                check_cant("cant_start", cant_start)?;
                check_cant("cant_end", cant_end)
            }
            Section::Arc {
                curvature, cant, ..
            } => {
                check_curvature("curvature", curvature)?;
                check_cant("cant", cant)
            }
        }
    }
}

/// The alignment at one track coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignmentPoint {
    /// Position `(x, y)` of the track centre line in the world plane [m].
    pub position: Vector2<f64>,
    /// Heading `ψ` [rad]: angle of the tangent from world x towards world y, not wrapped.
    pub heading: f64,
    /// Curvature `κ = dψ/ds` [1/m]; positive turns left.
    pub curvature: f64,
    /// Curvature rate `dκ/ds` [1/m²] (non-zero on clothoids only).
    pub curvature_rate: f64,
    /// Cant `φ` [rad]; positive raises the left side of the track.
    pub cant: f64,
    /// Cant rate `dφ/ds` [rad/m] (non-zero on clothoids with a cant ramp only).
    pub cant_rate: f64,
}

/// A section with its precomputed start state.
#[derive(Debug, Clone, Copy)]
struct Segment {
    /// Track coordinate of the start [m].
    s_start: f64,
    /// Start position [m].
    x0: f64,
    y0: f64,
    /// Start heading [rad] and its (cos, sin).
    psi0: f64,
    cos0: f64,
    sin0: f64,
    /// Curvature at the start [1/m] and its rate [1/m²].
    kappa0: f64,
    kappa_rate: f64,
    /// Cant at the start [rad] and its rate [rad/m].
    cant0: f64,
    cant_rate: f64,
}

impl Segment {
    fn new(section: &Section, s_start: f64, x0: f64, y0: f64, psi0: f64) -> Self {
        let length = section.length();
        let (k0, k1, c0, c1) = section.end_values();
        let (sin0, cos0) = psi0.sin_cos();
        Self {
            s_start,
            x0,
            y0,
            psi0,
            cos0,
            sin0,
            kappa0: k0,
            kappa_rate: if k1 == k0 { 0.0 } else { (k1 - k0) / length },
            cant0: c0,
            cant_rate: if c1 == c0 { 0.0 } else { (c1 - c0) / length },
        }
    }

    /// The point at distance `u` [m] from the section start.
    #[inline]
    fn evaluate(&self, u: f64) -> AlignmentPoint {
        let (k0, dk) = (self.kappa0, self.kappa_rate);
        let heading = self.psi0 + u * (k0 + 0.5 * dk * u);
        // Displacement in the frame of the start tangent.
        let (along, across) = if dk == 0.0 {
            arc_chord(k0, u)
        } else {
            clothoid_chord(k0, dk, u)
        };
        let position = Vector2::new(
            self.x0 + self.cos0 * along - self.sin0 * across,
            self.y0 + self.sin0 * along + self.cos0 * across,
        );
        AlignmentPoint {
            position,
            heading,
            curvature: k0 + dk * u,
            curvature_rate: dk,
            cant: self.cant0 + self.cant_rate * u,
            cant_rate: self.cant_rate,
        }
    }
}

/// `sin(x)/x`, accurate near 0.
#[inline]
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)
    } else {
        x.sin() / x
    }
}

/// Displacement `(along, across)` [m] of a circular arc (or a line for `κ = 0`) of
/// curvature `kappa` after length `u`, in the frame of its start tangent: the chord
/// `u·sinc(κu/2)` at the angle `κu/2` (no cancellation for small `κ`).
#[inline]
fn arc_chord(kappa: f64, u: f64) -> (f64, f64) {
    let half = 0.5 * kappa * u;
    let chord = u * sinc(half);
    let (s, c) = half.sin_cos();
    (chord * c, chord * s)
}

/// Displacement `(along, across)` [m] of a clothoid with start curvature `k0` [1/m] and
/// curvature rate `dk` [1/m²] after length `u`, in the frame of its start tangent:
/// `∫₀ᵘ (cos θ, sin θ) dv`, `θ = k0 v + dk v²/2`, by 8-point Gauss–Legendre on panels
/// that each turn by at most [`MAX_TURN_PER_PANEL`].
#[inline]
fn clothoid_chord(k0: f64, dk: f64, u: f64) -> (f64, f64) {
    if u <= 0.0 {
        return (0.0, 0.0);
    }
    // |dθ/dv| = |κ(v)| is largest at an end of [0, u] (κ is linear), so this bounds the
    // heading change on every panel of length u/n.
    let turn = u * k0.abs().max((k0 + dk * u).abs());
    let panels = (turn / MAX_TURN_PER_PANEL).ceil().max(1.0);
    let n = panels as usize;
    let h = u / panels;
    let half = 0.5 * h;
    let (mut sx, mut sy) = (0.0, 0.0);
    for j in 0..n {
        let mid = (j as f64 + 0.5) * h;
        for (&x, &w) in GL_NODES.iter().zip(GL_WEIGHTS.iter()) {
            for v in [mid - half * x, mid + half * x] {
                let (s, c) = (v * (k0 + 0.5 * dk * v)).sin_cos();
                sx += w * c;
                sy += w * s;
            }
        }
    }
    (sx * half, sy * half)
}

/// A horizontal alignment: a chain of [`Section`]s from a start point and heading,
/// with every section's start state precomputed.
#[derive(Debug, Clone)]
pub struct Alignment {
    sections: Vec<Section>,
    segments: Vec<Segment>,
    /// Track coordinate of each section start [m] (first is 0), for the binary search.
    starts: Vec<f64>,
    /// Centre-line samples `(s, x, y)` [m] at most [`STATION_SPACING`] apart, for
    /// [`Alignment::nearest_station`].
    stations: Vec<(f64, f64, f64)>,
    /// Station indices grouped by the [`STATION_CELL`]-sized square of the plane they lie
    /// in, cell after cell.
    cell_stations: Vec<u32>,
    /// Each occupied cell's range in `cell_stations`.
    cells: HashMap<(i64, i64), (u32, u32), BuildHasherDefault<CellHasher>>,
    length: f64,
}

/// A multiplicative hash of a cell's two integer coordinates (the standard SipHash costs
/// more than the lookup it serves; the keys are not adversarial).
#[derive(Debug, Clone, Copy, Default)]
pub struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, value: u64) {
        self.0 = (self.0.rotate_left(5) ^ value).wrapping_mul(0x517c_c1b7_2722_0a95);
    }

    fn write_i64(&mut self, value: i64) {
        self.write_u64(value as u64);
    }
}

/// Side of the squares the stations are bucketed in [m]: a nearest station closer than
/// this to a point lies in the 3 × 3 squares around it.
pub const STATION_CELL: f64 = 4.0;

/// The cell of a horizontal position.
#[inline]
fn station_cell(x: f64, y: f64) -> (i64, i64) {
    // Saturating casts: a far-off (or non-finite) point lands in an edge cell, and the
    // lookup falls back to the scan.
    (
        (x / STATION_CELL).floor() as i64,
        (y / STATION_CELL).floor() as i64,
    )
}

/// Shortest section [m]: below it a curvature or cant rate over the section has no
/// meaning (and overflows).
pub const MIN_SECTION_LENGTH: f64 = 1e-6;

/// Largest spacing [m] of the centre-line samples that seed a projection of a point that
/// has no track frame to start from.
pub const STATION_SPACING: f64 = 1.0;

impl Alignment {
    /// Builds an alignment from its sections, its start position `(x, y)` [m] in the world
    /// plane and its start heading [rad] (from world x towards world y).
    ///
    /// Rejects an empty list, non-finite or non-positive lengths, non-finite curvatures,
    /// clothoids with `max|κ|·length >` [`MAX_CLOTHOID_TURN`], cants that are not finite or
    /// not within (−π/2, π/2), and a non-finite start.
    /// Curvature and cant need not be continuous across joints (see the module docs).
    pub fn new(
        sections: Vec<Section>,
        start_position: (f64, f64),
        start_heading: f64,
    ) -> Result<Self> {
        if sections.is_empty() {
            return Err(MaglevError::parameter(
                "sections",
                "[]",
                "at least one section",
            ));
        }
        for (name, value) in [
            ("start_position.x", start_position.0),
            ("start_position.y", start_position.1),
            ("start_heading", start_heading),
        ] {
            if !value.is_finite() {
                return Err(MaglevError::parameter(name, value, "finite"));
            }
        }
        let mut segments = Vec::with_capacity(sections.len());
        let mut starts = Vec::with_capacity(sections.len());
        let (mut s, mut x, mut y, mut psi) =
            (0.0, start_position.0, start_position.1, start_heading);
        for (index, section) in sections.iter().enumerate() {
            section.validate(index)?;
            let segment = Segment::new(section, s, x, y, psi);
            let end = segment.evaluate(section.length());
            segments.push(segment);
            starts.push(s);
            s += section.length();
            x = end.position.x;
            y = end.position.y;
            psi = end.heading;
        }
        if !s.is_finite() {
            return Err(MaglevError::parameter(
                "sections",
                s,
                "a finite total length (m)",
            ));
        }
        let mut stations = Vec::new();
        for (segment, section) in segments.iter().zip(&sections) {
            let n = (section.length() / STATION_SPACING).ceil().max(1.0) as usize;
            for k in 0..n {
                let u = section.length() * k as f64 / n as f64;
                let p = segment.evaluate(u);
                stations.push((segment.s_start + u, p.position.x, p.position.y));
            }
        }
        let end = segments[segments.len() - 1].evaluate(sections[sections.len() - 1].length());
        stations.push((s, end.position.x, end.position.y));
        let mut by_cell: Vec<((i64, i64), u32)> = stations
            .iter()
            .enumerate()
            .map(|(k, &(_, x, y))| (station_cell(x, y), k as u32))
            .collect();
        by_cell.sort_unstable();
        let mut cells = HashMap::default();
        let mut start = 0;
        for k in 1..=by_cell.len() {
            if k == by_cell.len() || by_cell[k].0 != by_cell[start].0 {
                cells.insert(by_cell[start].0, (start as u32, k as u32));
                start = k;
            }
        }
        Ok(Self {
            sections,
            segments,
            starts,
            stations,
            cell_stations: by_cell.into_iter().map(|(_, k)| k).collect(),
            cells,
            length: s,
        })
    }

    /// The centre-line sample nearest (horizontally) to world point `r` [m]: its track
    /// coordinate [m] — the start of a projection for a point without a track frame
    /// (bodies under a track frame start from its cross-section instead, at no cost).
    /// Samples lie at most [`STATION_SPACING`] apart. The lookup reads the samples in the
    /// [`STATION_CELL`] square holding `r` (and, unless the best is nearer than that square's
    /// edges, the 8 around it) from a hash of the occupied squares, so it costs the same on
    /// any length of guideway; a point farther than a square from the centre line falls back
    /// to a scan of every sample. Ties go to the first sample, as in the scan.
    pub fn nearest_station(&self, r: &Vector3<f64>) -> f64 {
        let (cx, cy) = station_cell(r.x, r.y);
        let mut best = (f64::INFINITY, u32::MAX);
        let visit = |cell: (i64, i64), best: &mut (f64, u32)| {
            if let Some(&(a, b)) = self.cells.get(&cell) {
                for &k in &self.cell_stations[a as usize..b as usize] {
                    let (_, sx, sy) = self.stations[k as usize];
                    let (ex, ey) = (r.x - sx, r.y - sy);
                    let d = ex * ex + ey * ey;
                    if d < best.0 || (d == best.0 && k < best.1) {
                        *best = (d, k);
                    }
                }
            }
        };
        // Its own cell first: a station nearer than the cell's edges is the nearest of all.
        visit((cx, cy), &mut best);
        let (fx, fy) = (
            r.x / STATION_CELL - cx as f64,
            r.y / STATION_CELL - cy as f64,
        );
        let edge = STATION_CELL * fx.min(1.0 - fx).min(fy).min(1.0 - fy);
        if edge > 0.0 && best.0 < edge * edge {
            return self.stations[best.1 as usize].0;
        }
        for (dx, dy) in [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            visit((cx.saturating_add(dx), cy.saturating_add(dy)), &mut best);
        }
        if best.0 < STATION_CELL * STATION_CELL {
            return self.stations[best.1 as usize].0;
        }
        self.nearest_station_by_scan(r)
    }

    /// [`Alignment::nearest_station`] by a scan of every sample.
    pub fn nearest_station_by_scan(&self, r: &Vector3<f64>) -> f64 {
        let mut best = (f64::INFINITY, 0.0);
        for &(s, x, y) in &self.stations {
            let d = (r.x - x).powi(2) + (r.y - y).powi(2);
            if d < best.0 {
                best = (d, s);
            }
        }
        best.1
    }

    /// Total length [m]; the track coordinate runs over `[0, length]`.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The sections, as given.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// The largest `|κ|` [1/m] anywhere on the alignment (0 on tangents only).
    pub fn max_curvature(&self) -> f64 {
        self.sections
            .iter()
            .map(|s| match *s {
                Section::Tangent { .. } => 0.0,
                Section::Clothoid {
                    curvature_start,
                    curvature_end,
                    ..
                } => curvature_start.abs().max(curvature_end.abs()),
                Section::Arc { curvature, .. } => curvature.abs(),
            })
            .fold(0.0, f64::max)
    }

    /// Track coordinate [m] of the start of each section (the first is 0).
    pub fn section_starts(&self) -> &[f64] {
        &self.starts
    }

    /// Whether `s` [m] lies on the alignment, `0 ≤ s ≤ length` (false for NaN).
    #[inline]
    pub fn contains(&self, s: f64) -> bool {
        (0.0..=self.length).contains(&s)
    }

    /// Index of the section holding `s` [m] (the later one at a joint), or `None`
    /// outside `[0, length]`.
    #[inline]
    pub fn section_index(&self, s: f64) -> Option<usize> {
        if !self.contains(s) {
            return None;
        }
        // Number of starts ≤ s is ≥ 1 because starts[0] = 0 ≤ s.
        Some(self.starts.partition_point(|&start| start <= s) - 1)
    }

    /// The alignment at `s` [m] by the formulas of section `index` (the caller keeps `s`
    /// on or within rounding of that section: nothing is checked).
    #[inline]
    pub fn evaluate_in(&self, index: usize, s: f64) -> AlignmentPoint {
        let segment = &self.segments[index];
        segment.evaluate(s - segment.s_start)
    }

    /// Track coordinates `[start, end]` [m] of section `index`.
    #[inline]
    pub fn section_bounds(&self, index: usize) -> (f64, f64) {
        let start = self.starts[index];
        (start, start + self.sections[index].length())
    }

    /// The alignment at track coordinate `s` [m], or `None` outside `[0, length]`
    /// (no extrapolation: the caller reports leaving the guideway).
    #[inline]
    pub fn evaluate(&self, s: f64) -> Option<AlignmentPoint> {
        let index = self.section_index(s)?;
        let segment = &self.segments[index];
        Some(segment.evaluate(s - segment.s_start))
    }

    /// The track frame at `s` [m]: its origin on the centre line `(x, y, 0)` [m] and its
    /// rotation (track → world) with columns x along the tangent, y to the left, z up,
    /// turned about x by the cant `φ` (positive raises the left side). The vertical and
    /// lateral profiles are not included (they are [`crate::guideway::profile`]'s job).
    /// `None` outside `[0, length]`.
    ///
    /// A rail at lateral offset `d` [m] (left positive) and height `h` [m] above the
    /// canted track plane is at `origin + rotation · (0, d, h)`.
    #[inline]
    pub fn track_frame(&self, s: f64) -> Option<(Vector3<f64>, Matrix3<f64>)> {
        let point = self.evaluate(s)?;
        Some(track_frame_of(&point))
    }
}

/// The frame of one rail at track coordinate `s` [m]: the track frame moved by the rail's
/// `lateral` offset [m, + left] and `height` [m, + up] in the (canted) track axes, with the
/// track frame's orientation: `origin = r(s) + R(s) (0, lateral, height)`. `None` outside
/// the alignment.
pub fn rail_frame(
    alignment: &Alignment,
    s: f64,
    lateral: f64,
    height: f64,
) -> Option<(Vector3<f64>, Matrix3<f64>)> {
    let (origin, rotation) = alignment.track_frame(s)?;
    Some((
        origin + rotation * Vector3::new(0.0, lateral, height),
        rotation,
    ))
}

/// The track frame (see [`Alignment::track_frame`]) of an evaluated point.
#[inline]
pub fn track_frame_of(point: &AlignmentPoint) -> (Vector3<f64>, Matrix3<f64>) {
    let (sp, cp) = point.heading.sin_cos();
    let (sf, cf) = point.cant.sin_cos();
    let origin = Vector3::new(point.position.x, point.position.y, 0.0);
    // R = Rz(ψ) · Rx(φ).
    #[rustfmt::skip]
    let rotation = Matrix3::new(
        cp, -sp * cf,  sp * sf,
        sp,  cp * cf, -cp * sf,
        0.0,      sf,       cf,
    );
    (origin, rotation)
}

/// The cant [rad] at which a vehicle at `speed` [m/s] on a curve of `curvature` [1/m]
/// feels no lateral acceleration in the track plane, under `gravity` [m/s², e.g. 9.80665]:
/// `φ = −atan(κ v² / g)` (negative for a left curve, with this module's sign).
pub fn balancing_cant(curvature: f64, speed: f64, gravity: f64) -> f64 {
    -(curvature * speed * speed / gravity).atan()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rail_frames_on_a_canted_arc_lie_on_their_circles() {
        // An arc of radius R turning left from the origin heading +x, canted by φ: the left
        // rail (lateral d, height h) sits at horizontal distance R − (d cos φ − h sin φ)
        // from the centre (0, R), at height d sin φ + h cos φ, with the track's orientation.
        let (radius, cant, d, h) = (300.0, -0.05, 0.4, 0.02);
        let arc = Alignment::new(
            vec![Section::Arc {
                length: 200.0,
                curvature: 1.0 / radius,
                cant,
            }],
            (0.0, 0.0),
            0.0,
        )
        .unwrap();
        for s in [0.0, 37.5, 120.0, 200.0] {
            let (origin, rotation) = rail_frame(&arc, s, d, h).unwrap();
            let horizontal = ((origin.x).powi(2) + (origin.y - radius).powi(2)).sqrt();
            let expected = radius - (d * cant.cos() - h * cant.sin());
            assert!(
                (horizontal - expected).abs() < 1e-9,
                "s = {s}: {horizontal} vs {expected}"
            );
            let z = d * cant.sin() + h * cant.cos();
            assert!((origin.z - z).abs() < 1e-12);
            let (_, track) = arc.track_frame(s).unwrap();
            assert!((rotation - track).norm() < 1e-15);
        }
        assert!(rail_frame(&arc, 200.1, d, h).is_none());
    }

    const R: f64 = 800.0;
    const CANT: f64 = -4.0 * std::f64::consts::PI / 180.0;

    /// The curve of seed 000, turning left with its cant of 4° (negative here).
    fn seed_curve() -> Alignment {
        let k = 1.0 / R;
        Alignment::new(
            vec![
                Section::Tangent {
                    length: 370.0,
                    cant: 0.0,
                },
                Section::Clothoid {
                    length: 60.0,
                    curvature_start: 0.0,
                    curvature_end: k,
                    cant_start: 0.0,
                    cant_end: CANT,
                },
                Section::Arc {
                    length: 100.0,
                    curvature: k,
                    cant: CANT,
                },
                Section::Clothoid {
                    length: 60.0,
                    curvature_start: k,
                    curvature_end: 0.0,
                    cant_start: CANT,
                    cant_end: 0.0,
                },
                Section::Tangent {
                    length: 100.0,
                    cant: 0.0,
                },
            ],
            (0.0, 0.0),
            0.0,
        )
        .unwrap()
    }

    /// Standard clothoid `ψ = v²/a` (`a = 2RL`, curvature `v/(RL)`) from its inflection
    /// point, by its power series (Fresnel integrals); independent of the quadrature.
    fn clothoid_series(a: f64, v: f64) -> (f64, f64) {
        let t = v * v / a; // heading at v
        let (mut x, mut y) = (0.0, 0.0);
        // x = v Σ (−1)ⁿ t^{2n} / ((4n+1)(2n)!), y = v Σ (−1)ⁿ t^{2n+1} / ((4n+3)(2n+1)!)
        let mut term = 1.0; // tᵏ / k!
        for k in 0..60 {
            let kf = k as f64;
            if k > 0 {
                term *= t / kf;
            }
            let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
            if k % 2 == 0 {
                x += sign * term / (2.0 * kf + 1.0);
            } else {
                y += sign * term / (2.0 * kf + 1.0);
            }
        }
        (v * x, v * y)
    }

    #[test]
    fn clothoid_end_values_match_closed_forms() {
        let l = 60.0;
        let a = Alignment::new(
            vec![Section::Clothoid {
                length: l,
                curvature_start: 0.0,
                curvature_end: 1.0 / R,
                cant_start: 0.0,
                cant_end: 0.0,
            }],
            (0.0, 0.0),
            0.0,
        )
        .unwrap();
        let end = a.evaluate(l).unwrap();
        // End heading (deflection) L/(2R), exactly up to rounding.
        assert!(
            (end.heading - l / (2.0 * R)).abs() < 1e-16,
            "{}",
            end.heading
        );
        assert!((end.curvature - 1.0 / R).abs() < 1e-18);
        // End offset: leading term L²/(6R), next term L⁴/(336R³).
        let y = end.position.y;
        assert!((y - l * l / (6.0 * R)).abs() < 1.01 * l.powi(4) / (336.0 * R.powi(3)));
        // Against the full series (independent of the quadrature).
        let (xs, ys) = clothoid_series(2.0 * R * l, l);
        assert!(
            (end.position.x - xs).abs() < 1e-13,
            "{}",
            end.position.x - xs
        );
        assert!((y - ys).abs() < 1e-15, "{}", y - ys);
        // Shift of the circle, p = y − R(1 − cos ψ), vs L²/(24R) − L⁴/(2688R³); the next
        // term of the series is L⁶/(506880 R⁵).
        let shift = y - R * (1.0 - end.heading.cos());
        let series2 = l * l / (24.0 * R) - l.powi(4) / (2688.0 * R.powi(3));
        let next = l.powi(6) / (506_880.0 * R.powi(5));
        assert!((shift - series2).abs() < 1.01 * next, "{}", shift - series2);
        assert!(
            (shift - series2 - next).abs() < 1e-12,
            "{}",
            shift - series2 - next
        );
    }

    #[test]
    fn clothoid_from_nonzero_curvature_is_a_piece_of_the_standard_clothoid() {
        // Curvature 1/40 → 1/10 over 75 m: heading change 4.6875 rad, many panels.
        let (k0, k1, l) = (1.0 / 40.0, 1.0 / 10.0, 75.0);
        let psi0 = 0.3;
        let al = Alignment::new(
            vec![Section::Clothoid {
                length: l,
                curvature_start: k0,
                curvature_end: k1,
                cant_start: 0.0,
                cant_end: 0.0,
            }],
            (5.0, -2.0),
            psi0,
        )
        .unwrap();
        // Standard clothoid κ = v·dk, ψ = v² dk/2 = v²/a with a = 2/dk; the section is
        // v ∈ [v0, v0 + l] with v0 = k0/dk.
        let dk = (k1 - k0) / l;
        let a = 2.0 / dk;
        let v0 = k0 / dk;
        let (xa, ya) = clothoid_series(a, v0);
        let rot = psi0 - v0 * v0 / a;
        for &u in &[0.0, 1.0, 17.3, 40.0, 74.9, l] {
            let (xb, yb) = clothoid_series(a, v0 + u);
            let (dx, dy) = (xb - xa, yb - ya);
            let ex = 5.0 + rot.cos() * dx - rot.sin() * dy;
            let ey = -2.0 + rot.sin() * dx + rot.cos() * dy;
            let p = al.evaluate(u).unwrap();
            let err = ((p.position.x - ex).powi(2) + (p.position.y - ey).powi(2)).sqrt();
            assert!(err < 1e-12, "u = {u}: error {err}");
            let heading = psi0 + k0 * u + 0.5 * dk * u * u;
            assert!((p.heading - heading).abs() < 1e-14);
        }
    }

    #[test]
    fn degenerate_clothoid_equals_arc() {
        let make = |section| Alignment::new(vec![section], (1.0, 2.0), -0.7).unwrap();
        let clothoid = make(Section::Clothoid {
            length: 50.0,
            curvature_start: -0.01,
            curvature_end: -0.01 + 1e-15,
            cant_start: 0.0,
            cant_end: 0.0,
        });
        let arc = make(Section::Arc {
            length: 50.0,
            curvature: -0.01,
            cant: 0.0,
        });
        let (p, q) = (
            clothoid.evaluate(50.0).unwrap(),
            arc.evaluate(50.0).unwrap(),
        );
        assert!((p.position - q.position).norm() < 1e-12);
    }

    #[test]
    fn arc_lies_on_its_circle() {
        for &(kappa, psi0) in &[(1.0 / R, 0.0), (-1.0 / 35.0, 2.0), (1.0 / 5.0, -1.0)] {
            let length = 40.0;
            let al = Alignment::new(
                vec![Section::Arc {
                    length,
                    curvature: kappa,
                    cant: 0.0,
                }],
                (3.0, 4.0),
                psi0,
            )
            .unwrap();
            let r = 1.0 / kappa;
            // Centre at distance R to the left of the start.
            let (cx, cy) = (3.0 - r * f64::sin(psi0), 4.0 + r * f64::cos(psi0));
            for &u in &[0.0, 0.1, 13.0, 39.0, length] {
                let p = al.evaluate(u).unwrap();
                let psi = psi0 + kappa * u;
                let (ex, ey) = (cx + r * psi.sin(), cy - r * psi.cos());
                let err = ((p.position.x - ex).powi(2) + (p.position.y - ey).powi(2)).sqrt();
                assert!(
                    err < 1e-12 * r.abs().max(1.0),
                    "κ = {kappa}, u = {u}: {err}"
                );
                assert!((p.heading - psi).abs() < 1e-15);
            }
        }
        // A full circle closes.
        let full = Alignment::new(
            vec![Section::Arc {
                length: 2.0 * std::f64::consts::PI * 50.0,
                curvature: 0.02,
                cant: 0.0,
            }],
            (0.0, 0.0),
            0.0,
        )
        .unwrap();
        assert!(full.evaluate(full.length()).unwrap().position.norm() < 1e-12);
    }

    #[test]
    fn tangent_is_a_straight_line() {
        let al = Alignment::new(
            vec![Section::Tangent {
                length: 10.0,
                cant: 0.02,
            }],
            (1.0, 1.0),
            std::f64::consts::FRAC_PI_4,
        )
        .unwrap();
        let p = al.evaluate(10.0).unwrap();
        let d = 10.0 / 2f64.sqrt();
        assert!((p.position - Vector2::new(1.0 + d, 1.0 + d)).norm() < 1e-14);
        assert_eq!((p.curvature, p.cant, p.cant_rate), (0.0, 0.02, 0.0));
    }

    #[test]
    fn seed_curve_is_continuous_across_joints() {
        let al = seed_curve();
        assert_eq!(al.length(), 690.0);
        assert_eq!(al.section_starts(), &[0.0, 370.0, 430.0, 530.0, 590.0]);
        let eps = 1e-9;
        for &s in &al.section_starts()[1..] {
            let (before, after) = (al.evaluate(s - eps).unwrap(), al.evaluate(s).unwrap());
            assert!((after.position - before.position).norm() < 2.0 * eps);
            assert!((after.heading - before.heading).abs() < 1e-15 + eps / R);
            // κ and φ change at most by their largest rate times eps just before the joint.
            let dk = eps / (R * 60.0) + 1e-18;
            assert!((after.curvature - before.curvature).abs() < dk, "κ at {s}");
            assert!((after.cant - before.cant).abs() < eps * CANT.abs() / 60.0 + 1e-17);
        }
        // Exactly at the joints: the end of each section against the start of the next.
        for (i, pair) in al.segments.windows(2).enumerate() {
            let end = pair[0].evaluate(al.sections[i].length());
            let start = pair[1].evaluate(0.0);
            assert!(
                (end.curvature - start.curvature).abs() < 1e-18,
                "κ at joint {i}"
            );
            assert!((end.cant - start.cant).abs() < 1e-17, "φ at joint {i}");
            assert_eq!((end.heading, end.position), (start.heading, start.position));
        }
        // Values inside the sections.
        let arc = al.evaluate(480.0).unwrap();
        assert!((arc.curvature - 1.0 / R).abs() < 1e-18);
        assert_eq!(
            (arc.cant, arc.curvature_rate, arc.cant_rate),
            (CANT, 0.0, 0.0)
        );
        let ramp = al.evaluate(400.0).unwrap();
        assert!((ramp.curvature - 0.5 / R).abs() < 1e-18);
        assert!((ramp.cant - 0.5 * CANT).abs() < 1e-16);
        assert!((ramp.curvature_rate - 1.0 / (R * 60.0)).abs() < 1e-18);
        assert!((ramp.cant_rate - CANT / 60.0).abs() < 1e-18);
        // Total deflection: two transitions L/(2R) each plus the arc.
        let end = al.evaluate(al.length()).unwrap();
        assert!((end.heading - (60.0 / R + 100.0 / R)).abs() < 1e-15);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let al = seed_curve();
        let h = 1e-2;
        let mut samples: Vec<f64> = al.section_starts()[1..].to_vec();
        samples.extend([100.0, 385.0, 429.0, 470.0, 560.0, 600.0]);
        for &s in &samples {
            let (m, p, c) = (
                al.evaluate(s - h).unwrap(),
                al.evaluate(s + h).unwrap(),
                al.evaluate(s).unwrap(),
            );
            // Position is C1: dP/ds = (cos ψ, sin ψ).
            let dp = (p.position - m.position) / (2.0 * h);
            let t = Vector2::new(c.heading.cos(), c.heading.sin());
            assert!((dp - t).norm() < 1e-9, "s = {s}: {}", (dp - t).norm());
            // Inside a section (ψ quadratic there, so the central difference is exact):
            // dψ/ds = κ, dκ/ds and dφ/ds. Across a joint κ' steps, and continuity of ψ,
            // κ and φ is checked in `seed_curve_is_continuous_across_joints`.
            if al.section_index(s - h) == al.section_index(s + h) {
                let dpsi = (p.heading - m.heading) / (2.0 * h);
                assert!((dpsi - c.curvature).abs() < 1e-12, "s = {s}");
                let dk = (p.curvature - m.curvature) / (2.0 * h);
                let dphi = (p.cant - m.cant) / (2.0 * h);
                assert!((dk - c.curvature_rate).abs() < 1e-12, "s = {s}");
                assert!((dphi - c.cant_rate).abs() < 1e-12, "s = {s}");
            }
        }
    }

    #[test]
    fn track_frame_orientation_and_cant_sign() {
        let al = seed_curve();
        let (origin, rot) = al.track_frame(480.0).unwrap();
        let p = al.evaluate(480.0).unwrap();
        assert_eq!(origin, Vector3::new(p.position.x, p.position.y, 0.0));
        assert!((rot.transpose() * rot - Matrix3::identity()).norm() < 1e-15);
        assert!((rot.determinant() - 1.0).abs() < 1e-15);
        let x = rot.column(0);
        assert!((x - Vector3::new(p.heading.cos(), p.heading.sin(), 0.0)).norm() < 1e-15);
        // Cant −4° on a left curve: the left side (track +y) is lower, the track normal
        // leans towards the centre of the curve (to the left).
        assert!(rot[(2, 1)] < 0.0);
        assert!((rot[(2, 2)] - CANT.cos()).abs() < 1e-15);
        let left_of_track = Vector3::new(-p.heading.sin(), p.heading.cos(), 0.0);
        assert!(rot.column(2).dot(&left_of_track) > 0.0);
        // Positive cant raises the left side: a rail at d = +0.8 m is above the origin.
        let (o, r) = track_frame_of(&AlignmentPoint { cant: 0.05, ..p });
        let rail = o + r * Vector3::new(0.0, 0.8, 0.0);
        assert!((rail.z - 0.8 * 0.05f64.sin()).abs() < 1e-15);
        // Balancing cant for 80 km/h on R = 800 m is about −3.6°, close to the seed's 4°,
        // and leaves no lateral acceleration in the track plane.
        let v = 80.0 / 3.6;
        let phi = balancing_cant(1.0 / R, v, 9.80665);
        assert!(
            (phi.to_degrees() + 3.6).abs() < 0.05,
            "{}",
            phi.to_degrees()
        );
        let (_, r) = track_frame_of(&AlignmentPoint { cant: phi, ..p });
        let centripetal = left_of_track * (v * v / R);
        let specific_force = centripetal + Vector3::new(0.0, 0.0, 9.80665);
        assert!(r.column(1).dot(&specific_force).abs() < 1e-12);
    }

    #[test]
    fn outside_the_track_is_none() {
        let al = seed_curve();
        assert!(al.evaluate(-1e-12).is_none());
        assert!(al.evaluate(690.0 + 1e-9).is_none());
        assert!(al.evaluate(f64::NAN).is_none());
        assert!(al.track_frame(700.0).is_none());
        assert!(al.evaluate(0.0).is_some() && al.evaluate(690.0).is_some());
        assert_eq!(al.section_index(690.0), Some(4));
        assert_eq!(al.section_index(370.0), Some(1));
    }

    #[test]
    fn invalid_sections_are_rejected() {
        let bad = |sections: Vec<Section>| Alignment::new(sections, (0.0, 0.0), 0.0).is_err();
        assert!(bad(vec![]));
        assert!(bad(vec![Section::Tangent {
            length: 0.0,
            cant: 0.0
        }]));
        assert!(bad(vec![Section::Arc {
            length: f64::INFINITY,
            curvature: 0.1,
            cant: 0.0
        }]));
        assert!(bad(vec![Section::Arc {
            length: 1.0,
            curvature: f64::NAN,
            cant: 0.0
        }]));
        assert!(bad(vec![Section::Tangent {
            length: 1.0,
            cant: 2.0
        }]));
        assert!(bad(vec![Section::Clothoid {
            length: 1000.0,
            curvature_start: 0.0,
            curvature_end: 0.2,
            cant_start: 0.0,
            cant_end: 0.0
        }]));
        let err = Alignment::new(
            vec![
                Section::Tangent {
                    length: 1.0,
                    cant: 0.0,
                },
                Section::Clothoid {
                    length: -3.0,
                    curvature_start: 0.0,
                    curvature_end: 0.01,
                    cant_start: 0.0,
                    cant_end: 0.0,
                },
            ],
            (0.0, 0.0),
            0.0,
        )
        .unwrap_err();
        assert!(err.to_string().contains("sections[1].length"), "{err}");
        assert!(Alignment::new(
            vec![Section::Tangent {
                length: 1.0,
                cant: 0.0
            }],
            (f64::NAN, 0.0),
            0.0
        )
        .is_err());
    }

    #[test]
    fn sections_read_from_json() {
        let s: Vec<Section> = serde_json::from_str(
            r#"[{"type": "tangent", "length": 370.0},
                {"type": "clothoid", "length": 60.0, "curvature_start": 0.0,
                 "curvature_end": 0.00125, "cant_end": -0.07},
                {"type": "arc", "length": 100.0, "curvature": 0.00125, "cant": -0.07}]"#,
        )
        .unwrap();
        assert_eq!(
            s[1],
            Section::Clothoid {
                length: 60.0,
                curvature_start: 0.0,
                curvature_end: 0.00125,
                cant_start: 0.0,
                cant_end: -0.07
            }
        );
        assert!(serde_json::from_str::<Section>(r#"{"type": "arc", "length": 1}"#).is_err());
    }
}
