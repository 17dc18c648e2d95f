//! Force-table law data: lift, guidance and flux linkage of a magnet sampled on a grid of
//! coil current, gap and (optionally) lateral offset, interpolated by C2 spline surfaces
//! ([`crate::spline`]) and evaluated with all first partials, allocation-free.
//!
//! # Quantities and signs
//! - `current` [A]: the coil current (any sign; an EM-PM hybrid's table spans negative
//!   currents that weaken the permanent-magnet flux).
//! - `gap` [m]: the air gap between pole face and rail, ≥ 0.
//! - `lateral` [m]: the lateral offset of the magnet relative to the rail, along +y (to
//!   the left of the direction of travel).
//! - `lift` [N]: the attractive force on the magnet towards the rail (positive: lifts).
//! - `guidance` [N]: the lateral force on the magnet along +y. A centring table is
//!   restoring: negative for a positive lateral offset. Odd in the offset.
//! - `flux_linkage` [Wb]: the coil's flux linkage.
//!
//! # Grid
//! Values are flat in C order of shape `(n_current, n_gap)` or `(n_current, n_gap,
//! n_lateral)`. Each axis needs at least 2 strictly increasing finite knots (with 2 or 3
//! knots the surface is linear or quadratic along that axis, see [`crate::spline`]).
//! Without a lateral axis the surfaces are bicubic in (current, gap), lift and flux do not
//! depend on the lateral offset and there is no guidance; with one they are tricubic.
//!
//! A lateral grid that starts at exactly 0 holds non-negative offsets only and is extended
//! by symmetry to the negative ones, `y → −y`: lift and flux linkage even, guidance odd
//! (so its samples at offset 0 must be 0, to 1e-6 of the largest |guidance|; they are then
//! set to exactly 0). Any other lateral grid is used as given.
//!
//! # Out of range
//! A coordinate outside the table is clamped to the nearest edge and its axis is flagged
//! in [`TableSample::out_of_range`]; the table is never extrapolated. Values and the
//! partials along the other axes are taken at the edge, the partials along a clamped axis
//! are 0. A NaN coordinate is flagged and makes every output NaN.
//!
//! # Scale
//! [`ForceTable::scale`] (default 1) multiplies every output of [`ForceTable::evaluate`]
//! and the lift [`ForceTable::equilibrium_current`] solves for (a table measured on one
//! magnet used for two in series, say). A magnet split into N pole-face segments keeps the
//! whole magnet's table and multiplies each segment's sample by 1/N itself.

use serde::{Deserialize, Serialize};

use super::law::{clamped_bits, LawDynamics};
use crate::error::{MaglevError, Result};
use crate::spline::{Axis, Bicubic, SurfaceSample2, SurfaceSample3, Tricubic};

/// Largest |guidance| at lateral offset 0, relative to the largest |guidance| of the
/// table, that a mirrored table accepts (and sets to 0).
pub const GUIDANCE_ZERO_TOLERANCE: f64 = 1e-6;

/// A force table as written in a model spec (JSON). Value arrays are flat in C order of
/// shape `(n_current, n_gap)`, or `(n_current, n_gap, n_lateral)` with `lateral`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// Current knots [A]; strictly increasing, at least 2. Required.
    pub current: Vec<f64>,
    /// Gap knots [m]; strictly increasing, ≥ 0, at least 2. Required.
    pub gap: Vec<f64>,
    /// Lateral-offset knots [m]; strictly increasing, at least 2; starting at exactly 0:
    /// non-negative offsets, mirrored. Default none (no lateral dependence).
    #[serde(default)]
    pub lateral: Option<Vec<f64>>,
    /// Lift [N] at every grid point. Required.
    pub lift: Vec<f64>,
    /// Guidance [N] at every grid point (needs `lateral`). Default none.
    #[serde(default)]
    pub guidance: Option<Vec<f64>>,
    /// Flux linkage [Wb] at every grid point. Default none.
    #[serde(default)]
    pub flux_linkage: Option<Vec<f64>>,
    /// Where the table comes from (free text). Default empty.
    #[serde(default)]
    pub provenance: String,
}

/// One evaluation of a [`ForceTable`]: values and partials, multiplied by the table's
/// [`ForceTable::scale`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TableSample {
    /// Lift [N].
    pub lift: f64,
    /// ∂lift/∂current [N/A].
    pub d_lift_d_current: f64,
    /// ∂lift/∂gap [N/m].
    pub d_lift_d_gap: f64,
    /// ∂lift/∂lateral [N/m]; 0 without a lateral axis.
    pub d_lift_d_lateral: f64,
    /// Guidance [N] (force along +lateral; restoring: negative for positive offsets); 0
    /// without guidance.
    pub guidance: f64,
    /// ∂guidance/∂current [N/A]; 0 without guidance.
    pub d_guidance_d_current: f64,
    /// ∂guidance/∂gap [N/m]; 0 without guidance.
    pub d_guidance_d_gap: f64,
    /// ∂guidance/∂lateral [N/m]; 0 without guidance.
    pub d_guidance_d_lateral: f64,
    /// Flux linkage [Wb]; 0 without flux linkage.
    pub flux_linkage: f64,
    /// ∂flux linkage/∂current [Wb/A = H]; 0 without flux linkage.
    pub d_flux_linkage_d_current: f64,
    /// ∂flux linkage/∂gap [Wb/m]; 0 without flux linkage.
    pub d_flux_linkage_d_gap: f64,
    /// ∂flux linkage/∂lateral [Wb/m]; 0 without flux linkage or lateral axis.
    pub d_flux_linkage_d_lateral: f64,
    /// Whether current, gap, lateral were outside the table (or NaN) and clamped; lateral
    /// is never flagged without a lateral axis (the offset is then ignored).
    pub out_of_range: [bool; 3],
}

impl TableSample {
    /// Whether any coordinate was out of range.
    #[inline]
    pub fn any_out_of_range(&self) -> bool {
        self.out_of_range.iter().any(|&c| c)
    }

    #[inline(always)]
    fn from_plane(k: f64, lift: &SurfaceSample2, flux: Option<SurfaceSample2>) -> Self {
        let flux = flux.unwrap_or(ZERO2);
        Self {
            lift: k * lift.value,
            d_lift_d_current: k * lift.d_dx,
            d_lift_d_gap: k * lift.d_dy,
            flux_linkage: k * flux.value,
            d_flux_linkage_d_current: k * flux.d_dx,
            d_flux_linkage_d_gap: k * flux.d_dy,
            out_of_range: [lift.clamped[0], lift.clamped[1], false],
            ..Self::default()
        }
    }

    #[inline(always)]
    fn from_space(
        k: f64,
        lift: &SurfaceSample3,
        guidance: Option<SurfaceSample3>,
        flux: Option<SurfaceSample3>,
    ) -> Self {
        let (g, f) = (guidance.unwrap_or(ZERO3), flux.unwrap_or(ZERO3));
        Self {
            lift: k * lift.value,
            d_lift_d_current: k * lift.d_dx,
            d_lift_d_gap: k * lift.d_dy,
            d_lift_d_lateral: k * lift.d_dz,
            guidance: k * g.value,
            d_guidance_d_current: k * g.d_dx,
            d_guidance_d_gap: k * g.d_dy,
            d_guidance_d_lateral: k * g.d_dz,
            flux_linkage: k * f.value,
            d_flux_linkage_d_current: k * f.d_dx,
            d_flux_linkage_d_gap: k * f.d_dy,
            d_flux_linkage_d_lateral: k * f.d_dz,
            out_of_range: lift.clamped,
        }
    }
}

const ZERO2: SurfaceSample2 = SurfaceSample2 {
    value: 0.0,
    d_dx: 0.0,
    d_dy: 0.0,
    clamped: [false; 2],
};

const ZERO3: SurfaceSample3 = SurfaceSample3 {
    value: 0.0,
    d_dx: 0.0,
    d_dy: 0.0,
    d_dz: 0.0,
    clamped: [false; 3],
};

/// The surfaces of a table, all on one grid (one cell lookup serves them all).
// Built once and shared behind an `Arc`: the variants' sizes do not matter, and boxing the
// larger would add an indirection to every evaluation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
enum Surfaces {
    /// No lateral axis: bicubic in (current, gap).
    Plane {
        lift: Bicubic,
        flux: Option<Bicubic>,
    },
    /// Tricubic in (current, gap, lateral).
    Space {
        lift: Tricubic,
        guidance: Option<Tricubic>,
        flux: Option<Tricubic>,
    },
}

/// A [`ForceTable`] at a fixed current (see [`ForceTable::at_current`]); a table with a
/// lateral axis falls back to full evaluations.
#[derive(Debug, Clone)]
pub struct CurrentSlice<'a> {
    table: &'a ForceTable,
    current: f64,
    located: Option<crate::spline::Located>,
    cached_cell: usize,
    lift: [f64; 4],
    flux: [f64; 4],
    flux_d_current: [f64; 4],
}

impl CurrentSlice<'_> {
    /// The gap cell of `gap` [m] and its offset, with the contracted cubics cached.
    #[inline]
    fn cell(&mut self, gap: f64) -> (f64, u8) {
        let Surfaces::Plane { lift, flux } = &self.table.surfaces else {
            unreachable!("a current slice of a plane table")
        };
        let x = self.located.as_ref().expect("located with the plane");
        let y = lift.y().locate(gap);
        if y.cell != self.cached_cell {
            self.cached_cell = y.cell;
            self.lift = lift.contract_x(x, y.cell).0;
            if let Some(f) = flux {
                (self.flux, self.flux_d_current) = f.contract_x(x, y.cell);
            }
        }
        (y.t, clamped_bits(x.clamped, y.clamped, false))
    }

    /// Lift [N] at `gap` [m] and the clamped axes (bits).
    #[inline]
    pub fn lift(&mut self, gap: f64) -> (f64, u8) {
        if self.located.is_none() {
            let (lift, [a, b, c]) = self.table.lift(self.current, gap, 0.0);
            return (lift, clamped_bits(a, b, c));
        }
        let (t, clamped) = self.cell(gap);
        (self.table.scale * cubic(&self.lift, t), clamped)
    }

    /// What the time loop needs at `gap` [m] and `lateral` [m] (see [`LawDynamics`]).
    #[inline]
    pub fn dynamics(&mut self, gap: f64, lateral: f64) -> LawDynamics {
        if self.located.is_none() {
            return self.table.dynamics(self.current, gap, lateral);
        }
        let (t, clamped) = self.cell(gap);
        let k = self.table.scale;
        let f = &self.flux;
        let flux_d_gap = f[1] + t * (2.0 * f[2] + t * 3.0 * f[3]);
        LawDynamics {
            lift: k * cubic(&self.lift, t),
            guidance: 0.0,
            flux_d_current: k * cubic(&self.flux_d_current, t),
            flux_d_gap: k * unclamped(clamped & 2 != 0, flux_d_gap),
            flux_d_lateral: 0.0,
            clamped,
        }
    }
}

/// Flux linkage must rise with the current at every gap (and lateral offset): a positive
/// incremental inductance, which a voltage coil divides by. Checked on the samples; the
/// error names the first pair of samples that does not rise.
fn check_inductance(path: &str, spec: &TableSpec, flux: &[f64]) -> Result<()> {
    let n_current = spec.current.len();
    let inner = flux.len() / n_current; // the values are checked (finite, complete) first
    for i in 1..n_current {
        for j in 0..inner {
            let (below, here) = (flux[(i - 1) * inner + j], flux[i * inner + j]);
            if here <= below || here.is_nan() {
                return Err(MaglevError::parameter(
                    format!("{path}.flux_linkage[{}]", i * inner + j),
                    here,
                    format!(
                        "> the sample at the previous current knot, {below} Wb (flux linkage \
                         must rise with current: a negative or zero incremental inductance)"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `d`, or 0 along a clamped axis.
#[inline(always)]
fn unclamped(clamped: bool, d: f64) -> f64 {
    if clamped {
        0.0
    } else {
        d
    }
}

#[inline(always)]
fn cubic(c: &[f64; 4], t: f64) -> f64 {
    c[0] + t * (c[1] + t * (c[2] + t * c[3]))
}

/// A validated force table (see the [module docs](self)); immutable but for
/// [`ForceTable::scale`], shared between segments, magnets and runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceTable {
    surfaces: Surfaces,
    provenance: String,
    mirrored: bool,
    /// Factor [-] on every output of [`ForceTable::evaluate`]; default 1.
    pub scale: f64,
}

impl ForceTable {
    /// Validates `spec` and builds its surfaces. Errors name the offending item under
    /// `path`, e.g. `{path}.gap[3]` (a knot, with its value and the allowed range) or
    /// `{path}.lift[17]` (a value, with its grid point).
    pub fn from_spec(path: &str, spec: &TableSpec) -> Result<Self> {
        let current = Axis::new(&format!("{path}.current"), "A", &spec.current)?;
        let gap = Axis::new(&format!("{path}.gap"), "m", &spec.gap)?;
        if spec.gap[0] < 0.0 {
            return Err(MaglevError::parameter(
                format!("{path}.gap[0]"),
                spec.gap[0],
                "finite and >= 0 m",
            ));
        }
        let lateral = spec
            .lateral
            .as_deref()
            .map(|l| Axis::new(&format!("{path}.lateral"), "m", l))
            .transpose()?;

        if spec.guidance.is_some() && lateral.is_none() {
            return Err(MaglevError::model(
                format!("{path}.guidance"),
                format!("a guidance table needs lateral knots (`{path}.lateral`)"),
            ));
        }
        let grid = Grid {
            path,
            current: &spec.current,
            gap: &spec.gap,
            lateral: spec.lateral.as_deref(),
        };
        grid.check("lift", "N", &spec.lift)?;
        if let Some(g) = &spec.guidance {
            grid.check("guidance", "N", g)?;
        }
        if let Some(f) = &spec.flux_linkage {
            grid.check("flux_linkage", "Wb", f)?;
        }
        let name = |what: &str| format!("{path}.{what}");
        let (surfaces, mirrored) = match lateral {
            None => {
                let plane = |what: &str, unit: &str, v: &[f64]| {
                    Bicubic::from_axes(current.clone(), gap.clone(), &name(what), unit, v)
                };
                let surfaces = Surfaces::Plane {
                    lift: plane("lift", "N", &spec.lift)?,
                    flux: spec
                        .flux_linkage
                        .as_deref()
                        .map(|f| plane("flux_linkage", "Wb", f))
                        .transpose()?,
                };
                (surfaces, false)
            }
            Some(lateral) => {
                let mirrored = lateral.knots()[0] == 0.0;
                let (axis, lift, guidance, flux) = if mirrored {
                    let guidance = spec
                        .guidance
                        .as_deref()
                        .map(|g| grid.odd_at_zero(g))
                        .transpose()?;
                    let knots = lateral.knots();
                    let extended: Vec<f64> = knots[1..]
                        .iter()
                        .rev()
                        .map(|&y| -y)
                        .chain(knots.iter().copied())
                        .collect();
                    (
                        Axis::new(&name("lateral"), "m", &extended)?,
                        grid.mirror(&spec.lift, 1.0),
                        guidance.map(|g| grid.mirror(&g, -1.0)),
                        spec.flux_linkage.as_deref().map(|f| grid.mirror(f, 1.0)),
                    )
                } else {
                    (
                        lateral,
                        spec.lift.clone(),
                        spec.guidance.clone(),
                        spec.flux_linkage.clone(),
                    )
                };
                let space = |what: &str, unit: &str, v: &[f64]| {
                    Tricubic::from_axes(
                        current.clone(),
                        gap.clone(),
                        axis.clone(),
                        &name(what),
                        unit,
                        v,
                    )
                };
                let surfaces = Surfaces::Space {
                    lift: space("lift", "N", &lift)?,
                    guidance: guidance
                        .as_deref()
                        .map(|g| space("guidance", "N", g))
                        .transpose()?,
                    flux: flux
                        .as_deref()
                        .map(|f| space("flux_linkage", "Wb", f))
                        .transpose()?,
                };
                (surfaces, mirrored)
            }
        };
        if let Some(flux) = &spec.flux_linkage {
            check_inductance(path, spec, flux)?;
        }
        Ok(Self {
            surfaces,
            provenance: spec.provenance.clone(),
            mirrored,
            scale: 1.0,
        })
    }

    /// Lift, guidance, flux linkage and all their partials at `current` [A], `gap` [m]
    /// and lateral offset `lateral` [m] (ignored without a lateral axis), times
    /// [`ForceTable::scale`]; out-of-range coordinates are clamped and flagged.
    #[inline]
    pub fn evaluate(&self, current: f64, gap: f64, lateral: f64) -> TableSample {
        match &self.surfaces {
            Surfaces::Plane { lift, flux } => {
                let cell = lift.locate(current, gap);
                TableSample::from_plane(
                    self.scale,
                    &lift.evaluate_cell(&cell),
                    flux.as_ref().map(|f| f.evaluate_cell(&cell)),
                )
            }
            Surfaces::Space {
                lift,
                guidance,
                flux,
            } => {
                let cell = lift.locate(current, gap, lateral);
                TableSample::from_space(
                    self.scale,
                    &lift.evaluate_cell(&cell),
                    guidance.as_ref().map(|g| g.evaluate_cell(&cell)),
                    flux.as_ref().map(|f| f.evaluate_cell(&cell)),
                )
            }
        }
    }

    /// The lift [N] alone at `current` [A], `gap` [m] and `lateral` [m] (times
    /// [`ForceTable::scale`]) and the clamped axes: one surface, no partials (the time
    /// loop's path for a current-driven magnet without guidance).
    #[inline]
    pub fn lift(&self, current: f64, gap: f64, lateral: f64) -> (f64, [bool; 3]) {
        match &self.surfaces {
            Surfaces::Plane { lift, .. } => {
                let cell = lift.locate(current, gap);
                let [a, b] = cell.clamped;
                (self.scale * lift.value_cell(&cell), [a, b, false])
            }
            Surfaces::Space { lift, .. } => {
                let cell = lift.locate(current, gap, lateral);
                (self.scale * lift.value_cell(&cell), cell.clamped)
            }
        }
    }

    /// What the time loop needs (see [`LawDynamics`]): lift and guidance values and the
    /// flux linkage's partials, times [`ForceTable::scale`]. Beyond the table's currents
    /// the incremental inductance is the edge's (a voltage coil divides by it; 0 would make
    /// the current rate infinite), while the gap and lateral partials are 0 along a clamped
    /// axis, as the clamped values are constant there.
    #[inline]
    pub fn dynamics(&self, current: f64, gap: f64, lateral: f64) -> LawDynamics {
        let k = self.scale;
        match &self.surfaces {
            Surfaces::Plane { lift, flux } => {
                let cell = lift.locate(current, gap);
                let f = flux
                    .as_ref()
                    .map_or(ZERO2, |f| f.evaluate_cell_edge_slopes(&cell));
                let [a, b] = cell.clamped;
                LawDynamics {
                    lift: k * lift.value_cell(&cell),
                    guidance: 0.0,
                    flux_d_current: k * f.d_dx,
                    flux_d_gap: k * unclamped(b, f.d_dy),
                    flux_d_lateral: 0.0,
                    clamped: clamped_bits(a, b, false),
                }
            }
            Surfaces::Space {
                lift,
                guidance,
                flux,
            } => {
                let cell = lift.locate(current, gap, lateral);
                let f = flux
                    .as_ref()
                    .map_or(ZERO3, |f| f.evaluate_cell_edge_slopes(&cell));
                let [a, b, c] = cell.clamped;
                LawDynamics {
                    lift: k * lift.value_cell(&cell),
                    guidance: guidance.as_ref().map_or(0.0, |g| k * g.value_cell(&cell)),
                    flux_d_current: k * f.d_dx,
                    flux_d_gap: k * unclamped(b, f.d_dy),
                    flux_d_lateral: k * unclamped(c, f.d_dz),
                    clamped: clamped_bits(a, b, c),
                }
            }
        }
    }

    /// The table at a fixed coil current [A]: the time loop's per-magnet view, whose
    /// segments (sharing the current, usually a gap cell) then cost a cubic per surface.
    #[inline]
    pub fn at_current(&self, current: f64) -> CurrentSlice<'_> {
        let located = match &self.surfaces {
            Surfaces::Plane { lift, .. } => Some(lift.x().locate(current)),
            Surfaces::Space { .. } => None,
        };
        CurrentSlice {
            table: self,
            current,
            located,
            cached_cell: usize::MAX,
            lift: [0.0; 4],
            flux: [0.0; 4],
            flux_d_current: [0.0; 4],
        }
    }

    /// Whether the table depends on the lateral offset.
    pub fn has_lateral(&self) -> bool {
        matches!(self.surfaces, Surfaces::Space { .. })
    }

    /// Whether the table has guidance.
    pub fn has_guidance(&self) -> bool {
        matches!(
            self.surfaces,
            Surfaces::Space {
                guidance: Some(_),
                ..
            }
        )
    }

    /// Whether the table has flux linkage.
    pub fn has_flux_linkage(&self) -> bool {
        match &self.surfaces {
            Surfaces::Plane { flux, .. } => flux.is_some(),
            Surfaces::Space { flux, .. } => flux.is_some(),
        }
    }

    /// Whether the lateral grid was given for non-negative offsets and mirrored.
    pub fn is_mirrored(&self) -> bool {
        self.mirrored
    }

    /// Where the table comes from.
    pub fn provenance(&self) -> &str {
        &self.provenance
    }

    fn current_axis(&self) -> &Axis {
        match &self.surfaces {
            Surfaces::Plane { lift, .. } => lift.x(),
            Surfaces::Space { lift, .. } => lift.x(),
        }
    }

    /// `(first, last)` current knot [A].
    pub fn current_range(&self) -> (f64, f64) {
        self.current_axis().range()
    }

    /// `(first, last)` gap knot [m].
    pub fn gap_range(&self) -> (f64, f64) {
        match &self.surfaces {
            Surfaces::Plane { lift, .. } => lift.y().range(),
            Surfaces::Space { lift, .. } => lift.y().range(),
        }
    }

    /// `(first, last)` lateral knot [m] after mirroring, or `None` without a lateral axis.
    pub fn lateral_range(&self) -> Option<(f64, f64)> {
        match &self.surfaces {
            Surfaces::Plane { .. } => None,
            Surfaces::Space { lift, .. } => Some(lift.z().range()),
        }
    }

    /// The current [A] within the table's current range at which the (scaled) lift
    /// equals `force` [N] at `gap` [m] and `lateral` [m]. Of several such currents, the
    /// one of smallest magnitude on a branch where lift grows with current (the
    /// controllable one: an EM-PM hybrid's lift also equals `force` below `−i_pm`, where
    /// more current lifts less); failing that, the one of smallest magnitude. `None` if
    /// the lift never equals `force` in the range, or `force` is not finite, or `gap` or
    /// `lateral` is outside the table (or NaN).
    ///
    /// Exact up to rounding: along the current axis the lift is one cubic per cell,
    /// rebuilt from its values and slopes at the cell's knots and split at its turning
    /// points into monotone pieces, each solved by bisection-safeguarded Newton.
    pub fn equilibrium_current(&self, force: f64, gap: f64, lateral: f64) -> Option<f64> {
        let (g0, g1) = self.gap_range();
        let lateral_inside = self
            .lateral_range()
            .is_none_or(|(l0, l1)| (l0..=l1).contains(&lateral));
        if !force.is_finite() || !(g0..=g1).contains(&gap) || !lateral_inside {
            return None;
        }
        let residual = |i: f64| {
            let s = self.evaluate(i, gap, lateral);
            (s.lift - force, s.d_lift_d_current)
        };
        let knots = self.current_axis().knots();
        // (rising, current) of the best root so far.
        let mut best: Option<(bool, f64)> = None;
        let mut offer = |rising: bool, i: f64| {
            let better = match best {
                None => true,
                Some((r, b)) => (rising && !r) || (rising == r && i.abs() < b.abs()),
            };
            if better {
                best = Some((rising, i));
            }
        };
        let mut end = residual(knots[0]);
        for w in knots.windows(2) {
            let (a, h) = (w[0], w[1] - w[0]);
            let (start, next) = (end, residual(w[1]));
            end = next;
            let cubic = Cubic::hermite(start, next, h);
            let tol = 2.0 * f64::EPSILON * a.abs().max(w[1].abs()).max(h);
            let mut pieces = [0.0, h, h, h];
            let mut n = 1;
            for t in cubic.turning_points() {
                if t > 0.0 && t < h {
                    pieces[n] = t;
                    n += 1;
                }
            }
            pieces[..=n].sort_by(f64::total_cmp);
            for p in pieces[..=n].windows(2) {
                let (u, v) = (p[0], p[1]);
                let (fu, fv) = (cubic.value(u), cubic.value(v));
                let rising = fv > fu || (fv == fu && cubic.slope(0.5 * (u + v)) > 0.0);
                if fu == 0.0 {
                    offer(rising, a + u);
                }
                if fv == 0.0 {
                    offer(rising, a + v);
                }
                if (fu < 0.0) != (fv < 0.0) && fu != 0.0 && fv != 0.0 {
                    offer(rising, a + cubic.root(u, v, tol));
                }
            }
        }
        best.map(|(_, i)| i)
    }
}

/// The grid of a spec, for checking and mirroring its value arrays.
struct Grid<'a> {
    path: &'a str,
    current: &'a [f64],
    gap: &'a [f64],
    lateral: Option<&'a [f64]>,
}

impl Grid<'_> {
    fn n_lateral(&self) -> usize {
        self.lateral.map_or(1, <[f64]>::len)
    }

    /// Where flat index `k` sits, in words.
    fn point(&self, k: usize) -> String {
        let nl = self.n_lateral();
        let (i, j, l) = (k / (self.gap.len() * nl), (k / nl) % self.gap.len(), k % nl);
        let mut s = format!(
            "current[{i}] = {} A, gap[{j}] = {} m",
            self.current[i], self.gap[j]
        );
        if let Some(lat) = self.lateral {
            s += &format!(", lateral[{l}] = {} m", lat[l]);
        }
        s
    }

    /// Length and finiteness of `{path}.{what}` [`unit`].
    fn check(&self, what: &str, unit: &str, values: &[f64]) -> Result<()> {
        let (nc, ng, nl) = (self.current.len(), self.gap.len(), self.n_lateral());
        let expected = nc * ng * nl;
        if values.len() != expected {
            let shape = match self.lateral {
                Some(_) => format!("n_current × n_gap × n_lateral = {nc} × {ng} × {nl}"),
                None => format!("n_current × n_gap = {nc} × {ng}"),
            };
            return Err(MaglevError::parameter(
                format!("{}.{what}", self.path),
                format!("{} values", values.len()),
                format!("{shape} = {expected} values (C order)"),
            ));
        }
        if let Some((k, &v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(MaglevError::parameter(
                format!("{}.{what}[{k}]", self.path),
                v,
                format!("finite ({unit}; at {})", self.point(k)),
            ));
        }
        Ok(())
    }

    /// Guidance with its samples at lateral offset 0 (index 0 of every line) checked to
    /// be 0 to [`GUIDANCE_ZERO_TOLERANCE`] and set to exactly 0.
    fn odd_at_zero(&self, guidance: &[f64]) -> Result<Vec<f64>> {
        let nl = self.n_lateral();
        let largest = guidance.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut out = guidance.to_vec();
        for k in (0..out.len()).step_by(nl) {
            if out[k].abs() > GUIDANCE_ZERO_TOLERANCE * largest {
                return Err(MaglevError::parameter(
                    format!("{}.guidance[{k}]", self.path),
                    out[k],
                    format!(
                        "0 at lateral offset 0 (odd in the offset: the table is mirrored to \
                         negative offsets), to {GUIDANCE_ZERO_TOLERANCE:e} × max |guidance| = \
                         {} N (at {})",
                        GUIDANCE_ZERO_TOLERANCE * largest,
                        self.point(k)
                    ),
                ));
            }
            out[k] = 0.0;
        }
        Ok(out)
    }

    /// `values` on the lateral grid mirrored to negative offsets: `v(−y) = parity · v(y)`.
    fn mirror(&self, values: &[f64], parity: f64) -> Vec<f64> {
        let nl = self.n_lateral();
        let mut out = Vec::with_capacity(values.len() / nl * (2 * nl - 1));
        for line in values.chunks_exact(nl) {
            out.extend(line[1..].iter().rev().map(|&v| parity * v));
            out.extend_from_slice(line);
        }
        out
    }
}

/// One cell's cubic `p(t) = c0 + c1 t + c2 t² + c3 t³`, `t ∈ [0, h]`.
struct Cubic([f64; 4]);

impl Cubic {
    /// The cubic with values and slopes `(p, p')` at `t = 0` and `t = h`.
    fn hermite((p0, d0): (f64, f64), (p1, d1): (f64, f64), h: f64) -> Self {
        let delta = (p1 - p0) / h;
        Self([
            p0,
            d0,
            (3.0 * delta - 2.0 * d0 - d1) / h,
            (d0 + d1 - 2.0 * delta) / (h * h),
        ])
    }

    fn value(&self, t: f64) -> f64 {
        let [c0, c1, c2, c3] = self.0;
        c0 + t * (c1 + t * (c2 + t * c3))
    }

    fn slope(&self, t: f64) -> f64 {
        let [_, c1, c2, c3] = self.0;
        c1 + t * (2.0 * c2 + t * 3.0 * c3)
    }

    /// Real zeros of the slope (NaN where there are none).
    fn turning_points(&self) -> [f64; 2] {
        let [_, c1, c2, c3] = self.0;
        let (a, b, c) = (3.0 * c3, 2.0 * c2, c1);
        let scale = a.abs().max(b.abs()).max(c.abs());
        if scale == 0.0 {
            return [f64::NAN; 2];
        }
        if a.abs() <= 1e-14 * scale {
            return [if b != 0.0 { -c / b } else { f64::NAN }, f64::NAN];
        }
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return [f64::NAN; 2];
        }
        // The stable pair of roots of a t² + b t + c.
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        if q == 0.0 {
            return [0.0, f64::NAN];
        }
        [q / a, c / q]
    }

    /// The zero in `(u, v)`, where `p` changes sign and is monotone, to `tol`.
    fn root(&self, mut u: f64, mut v: f64, tol: f64) -> f64 {
        let rising = self.value(u) < 0.0;
        let mut t = 0.5 * (u + v);
        for _ in 0..200 {
            let f = self.value(t);
            if f == 0.0 {
                return t;
            }
            if (f < 0.0) == rising {
                u = t;
            } else {
                v = t;
            }
            let newton = t - f / self.slope(t);
            let next = if newton > u && newton < v {
                newton
            } else {
                0.5 * (u + v)
            };
            if (next - t).abs() <= tol || v - u <= tol {
                return next;
            }
            t = next;
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane table of the EM-PM law with flux linkage, and a deterministic point stream.
    fn table() -> ForceTable {
        let (k, i_pm, c_pm) = (2.4639e-4, 9.1, 2.4e-3);
        let current: Vec<f64> = (0..21).map(|i| -10.0 + i as f64).collect();
        let gap: Vec<f64> = (0..16).map(|j| 0.5e-3 + 0.5e-3 * j as f64).collect();
        let (mut lift, mut flux) = (Vec::new(), Vec::new());
        for &i in &current {
            for &c in &gap {
                let (a, b) = (i + i_pm, c + c_pm);
                lift.push(k * a * a / (b * b));
                flux.push(2.0 * k * a / b);
            }
        }
        let spec = TableSpec {
            current,
            gap,
            lateral: None,
            lift,
            guidance: None,
            flux_linkage: Some(flux),
            provenance: String::new(),
        };
        ForceTable::from_spec("table", &spec).unwrap()
    }

    #[test]
    fn a_current_slice_equals_full_evaluations() {
        let table = table();
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut unit = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            // Currents and gaps inside and outside the grid (clamped both ways).
            let current = -12.0 + 24.0 * unit();
            let mut slice = table.at_current(current);
            for _ in 0..4 {
                let gap = 0.2e-3 + 8.5e-3 * unit();
                let full = table.dynamics(current, gap, 0.0);
                let sliced = slice.dynamics(gap, 0.0);
                let scale = |a: f64| 1e-12 * a.abs().max(1e-9);
                assert_eq!(full.clamped, sliced.clamped, "i = {current}, c = {gap}");
                assert!((full.lift - sliced.lift).abs() <= scale(full.lift).max(1e-9));
                for (a, b) in [
                    (full.flux_d_current, sliced.flux_d_current),
                    (full.flux_d_gap, sliced.flux_d_gap),
                ] {
                    assert!((a - b).abs() <= 1e-10 * a.abs().max(1e-6), "{a} vs {b}");
                }
                let (lift, clamped) = slice.lift(gap);
                assert_eq!(clamped, full.clamped);
                assert!((lift - full.lift).abs() <= scale(full.lift).max(1e-9));
            }
        }
    }
}
