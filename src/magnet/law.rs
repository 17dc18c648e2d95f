//! Magnet force laws behind one interface: EM-PM analytic (seed 001 Eq 1), linearised
//! (seed 001 Eq 5 / seed 000 Eq 1, with the transcriptions' sign corrected) and a measured
//! or generated force table on spline surfaces. Every law gives lift, guidance and flux
//! linkage with their partial derivatives in one [`LawSample`].

use std::f64::consts::PI;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::table::{CurrentSlice, ForceTable, TableSpec};

/// Lift, guidance and flux linkage of a magnet (or of one pole-face segment) at one
/// `(current, gap, lateral)` point, with their first partial derivatives.
///
/// Sign conventions (docs/model.md, "Force laws"): lift is the attraction along the gap
/// normal (positive towards the rail); guidance is the force on the magnet along its lateral axis (+ left),
/// restoring, so negative for a positive lateral offset; `k_c = −∂F/∂c > 0`,
/// `k_i = ∂F/∂i > 0`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LawSample {
    /// Lift (attraction) force [N].
    pub lift: f64,
    /// ∂lift/∂current [N/A].
    pub lift_d_current: f64,
    /// ∂lift/∂gap [N/m] (negative: `−k_c`).
    pub lift_d_gap: f64,
    /// ∂lift/∂lateral [N/m].
    pub lift_d_lateral: f64,
    /// Guidance force [N] along the magnet's lateral axis.
    pub guidance: f64,
    /// ∂guidance/∂current [N/A].
    pub guidance_d_current: f64,
    /// ∂guidance/∂gap [N/m].
    pub guidance_d_gap: f64,
    /// ∂guidance/∂lateral [N/m] (negative: restoring).
    pub guidance_d_lateral: f64,
    /// Flux linkage of the coil [Wb] (0 if the law has none).
    pub flux: f64,
    /// Incremental inductance ∂ψ/∂current [H].
    pub flux_d_current: f64,
    /// ∂ψ/∂gap [Wb/m] (the back-EMF per unit gap rate, with sign).
    pub flux_d_gap: f64,
    /// ∂ψ/∂lateral [Wb/m].
    pub flux_d_lateral: f64,
    /// Bit mask of the table axes clamped at their edge: 1 current, 2 gap, 4 lateral.
    pub clamped: u8,
}

/// What the time loop needs of a law at one segment: the forces and the flux linkage's
/// partials (incremental inductance and back-EMF coefficients), without the forces'
/// partials that only linearisation uses.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LawDynamics {
    /// Lift (attraction) force [N].
    pub lift: f64,
    /// Guidance force [N].
    pub guidance: f64,
    /// Incremental inductance ∂ψ/∂current [H].
    pub flux_d_current: f64,
    /// ∂ψ/∂gap [Wb/m].
    pub flux_d_gap: f64,
    /// ∂ψ/∂lateral [Wb/m].
    pub flux_d_lateral: f64,
    /// Table axes clamped (bits of [`LawSample::clamped`]).
    pub clamped: u8,
}

/// What the time loop asks of a law: for one magnet, the law at its coil current, then
/// per pole-face segment its lift or its dynamics. Implemented by [`ForceLaw`] and by
/// [`ForceTable`] (whose view at a current shares the current-axis work between the
/// segments), so that the segment loop is compiled once per law kind.
pub trait SegmentLaw {
    /// The law at a fixed current.
    type AtCurrent<'a>: SegmentLawAt
    where
        Self: 'a;
    /// The law at coil current `current` [A].
    fn at_current(&self, current: f64) -> Self::AtCurrent<'_>;
}

/// A law at a fixed current (see [`SegmentLaw`]).
pub trait SegmentLawAt {
    /// Lift [N] at `gap` [m] without lateral offset, and the clamped table axes (bits of
    /// [`LawSample::clamped`]).
    fn lift(&mut self, gap: f64) -> (f64, u8);
    /// Forces and flux-linkage partials at `gap` [m] and `lateral` [m].
    fn dynamics(&mut self, gap: f64, lateral: f64) -> LawDynamics;
}

/// A [`ForceLaw`] at a fixed current.
#[derive(Debug, Clone, Copy)]
pub struct LawAtCurrent<'a> {
    law: &'a ForceLaw,
    current: f64,
}

impl SegmentLawAt for LawAtCurrent<'_> {
    #[inline]
    fn lift(&mut self, gap: f64) -> (f64, u8) {
        self.law.lift(self.current, gap)
    }

    #[inline]
    fn dynamics(&mut self, gap: f64, lateral: f64) -> LawDynamics {
        self.law.dynamics(self.current, gap, lateral)
    }
}

impl SegmentLaw for ForceLaw {
    type AtCurrent<'a> = LawAtCurrent<'a>;

    #[inline]
    fn at_current(&self, current: f64) -> LawAtCurrent<'_> {
        LawAtCurrent { law: self, current }
    }
}

impl SegmentLawAt for CurrentSlice<'_> {
    #[inline]
    fn lift(&mut self, gap: f64) -> (f64, u8) {
        CurrentSlice::lift(self, gap)
    }

    #[inline]
    fn dynamics(&mut self, gap: f64, lateral: f64) -> LawDynamics {
        CurrentSlice::dynamics(self, gap, lateral)
    }
}

impl SegmentLaw for ForceTable {
    type AtCurrent<'a> = CurrentSlice<'a>;

    #[inline]
    fn at_current(&self, current: f64) -> CurrentSlice<'_> {
        ForceTable::at_current(self, current)
    }
}

/// Table axis bits of [`LawSample::clamped`].
pub const CLAMPED_CURRENT: u8 = 1;
/// Gap axis bit.
pub const CLAMPED_GAP: u8 = 2;
/// Lateral axis bit.
pub const CLAMPED_LATERAL: u8 = 4;

/// The serialisable form of a force law, as the Python builder writes it:
/// `{"type": "empm", "k": …, "i_pm": …, "c_pm": …, "pole_width": …}`,
/// `{"type": "linear", "f0": …, "k_c": …, "k_i": …, "c0": …, "i0": …, "inductance": …,
/// "lateral_stiffness": …}` or `{"type": "table", "current": […], "gap": […], …}`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum ForceLawSpec {
    /// See [`ForceLaw::EmPm`].
    #[serde(rename = "empm")]
    EmPm {
        /// Force constant [N·m²/A²].
        k: f64,
        /// Permanent-magnet bias current [A].
        i_pm: f64,
        /// Permanent-magnet bias gap [m].
        c_pm: f64,
        /// Pole width [m] of the lateral (guidance) correction; default none (no guidance).
        #[serde(default)]
        pole_width: Option<f64>,
        /// Leakage inductance [H], gap-independent; default 0.
        #[serde(default)]
        leakage_inductance: f64,
    },
    /// See [`ForceLaw::Linear`].
    Linear {
        /// Force at the operating point [N].
        f0: f64,
        /// Gap stiffness [N/m].
        k_c: f64,
        /// Current gain [N/A].
        k_i: f64,
        /// Operating-point gap [m].
        c0: f64,
        /// Operating-point current [A].
        i0: f64,
        /// Inductance `L0` [H] at the operating point; default 0 (no flux: current coils only).
        #[serde(default)]
        inductance: f64,
        /// Lateral (guidance) stiffness [N/m]; default 0.
        #[serde(default)]
        lateral_stiffness: f64,
        /// Pole width `w` [m] of seed 000's U-core guidance (corrected Eqs 3–4), instead
        /// of `lateral_stiffness`; default none.
        #[serde(default)]
        pole_width: Option<f64>,
    },
    /// A force table on spline surfaces.
    Table(TableSpec),
    /// A force table of the model's `tables`, by name (many magnets, one copy in the spec).
    #[serde(rename = "table_ref")]
    TableRef {
        /// Key of the table in the spec's `tables`.
        name: String,
    },
}

/// Attraction force law of a magnet (the whole magnet; a segment takes a share of it).
#[derive(Debug, Clone)]
pub enum ForceLaw {
    /// `F = k (i + i_pm)² / (c + c_pm)²`, valid for `c + c_pm > 0`, from the co-energy
    /// `W′ = k (i + i_pm)² / b · g(b, y) / w` with `b = c + c_pm`; with a pole width `w`
    /// the lateral correction of `docs/magnetics.md`: lift `F0 [1 − (2y/(πw)) atan(y/b)]`,
    /// guidance `−F0 (2b/(πw)) atan(y/b)`. Flux linkage `ψ = ∂W′/∂i + L_σ i`.
    EmPm {
        /// Force constant [N·m²/A²].
        k: f64,
        /// Permanent-magnet bias current [A].
        i_pm: f64,
        /// Permanent-magnet bias gap [m].
        c_pm: f64,
        /// Pole width [m]; `None`: no lateral dependence.
        pole_width: Option<f64>,
        /// Leakage inductance [H].
        leakage_inductance: f64,
    },
    /// `F = f0 − k_c (c − c0) + k_i (i − i0)`, guidance `−k_y y`, flux linkage
    /// `ψ = L0 (i − i0) − k_i (c − c0)` (reciprocity: `∂ψ/∂c = −∂F/∂i`). With a pole
    /// width `w`, seed 000's U-core lateral forms (Eqs 3–4, corrected) on that lift:
    /// lift `F [1 − (2y/(πw)) atan(y/c)]`, guidance `−F (2c/(πw)) atan(y/c)` (odd in `y`,
    /// 0 at `y = 0`, stiffness `2F/(πw)` there); the flux linkage stays linear (no lateral
    /// term, as in the seed's Eq 2).
    ///
    /// Seed 001 prints Eq 5 (and seed 000 Eq 1) as `k_c Δc − k_i Δi + F0`, which would make
    /// the force grow with the gap; with their own definitions of `k_c` and `k_i` (both
    /// positive) the first-order Taylor expansion is the form used here.
    Linear {
        /// Force at the operating point [N].
        f0: f64,
        /// Gap stiffness [N/m].
        k_c: f64,
        /// Current gain [N/A].
        k_i: f64,
        /// Operating-point gap [m].
        c0: f64,
        /// Operating-point current [A].
        i0: f64,
        /// Inductance `L0` [H].
        inductance: f64,
        /// Lateral stiffness `k_y` [N/m].
        lateral_stiffness: f64,
        /// Pole width `w` [m] of the U-core guidance; `None`: guidance `−k_y y`.
        pole_width: Option<f64>,
    },
    /// A force table, shared between segments, magnets and runs.
    Table(Arc<ForceTable>),
}

impl ForceLaw {
    /// Lift, guidance and flux linkage with their partials at `current` [A], `gap` [m] and
    /// lateral offset `lateral` [m].
    #[inline]
    pub fn evaluate(&self, current: f64, gap: f64, lateral: f64) -> LawSample {
        match self {
            ForceLaw::EmPm {
                k,
                i_pm,
                c_pm,
                pole_width,
                leakage_inductance,
            } => {
                let a = current + i_pm;
                let b = gap + c_pm;
                let f0 = k * a * a / (b * b);
                let mut s = LawSample {
                    lift: f0,
                    lift_d_current: 2.0 * k * a / (b * b),
                    lift_d_gap: -2.0 * f0 / b,
                    flux: 2.0 * k * a / b + leakage_inductance * current,
                    flux_d_current: 2.0 * k / b + leakage_inductance,
                    flux_d_gap: -2.0 * k * a / (b * b),
                    ..Default::default()
                };
                if let Some(w) = *pole_width {
                    lateral_correction(&mut s, (*k, a, b, w, lateral));
                }
                s
            }
            ForceLaw::Linear {
                f0,
                k_c,
                k_i,
                c0,
                i0,
                inductance,
                lateral_stiffness,
                pole_width,
            } => {
                let mut s = LawSample {
                    lift: f0 - k_c * (gap - c0) + k_i * (current - i0),
                    lift_d_current: *k_i,
                    lift_d_gap: -k_c,
                    guidance: -lateral_stiffness * lateral,
                    guidance_d_lateral: -lateral_stiffness,
                    flux: inductance * (current - i0) - k_i * (gap - c0),
                    flux_d_current: *inductance,
                    flux_d_gap: -k_i,
                    ..Default::default()
                };
                if let Some(w) = *pole_width {
                    u_core_guidance(&mut s, w, gap, lateral);
                }
                s
            }
            ForceLaw::Table(table) => {
                let s = table.evaluate(current, gap, lateral);
                let [c_current, c_gap, c_lateral] = s.out_of_range;
                LawSample {
                    lift: s.lift,
                    lift_d_current: s.d_lift_d_current,
                    lift_d_gap: s.d_lift_d_gap,
                    lift_d_lateral: s.d_lift_d_lateral,
                    guidance: s.guidance,
                    guidance_d_current: s.d_guidance_d_current,
                    guidance_d_gap: s.d_guidance_d_gap,
                    guidance_d_lateral: s.d_guidance_d_lateral,
                    flux: s.flux_linkage,
                    flux_d_current: s.d_flux_linkage_d_current,
                    flux_d_gap: s.d_flux_linkage_d_gap,
                    flux_d_lateral: s.d_flux_linkage_d_lateral,
                    clamped: clamped_bits(c_current, c_gap, c_lateral),
                }
            }
        }
    }

    /// The forces and flux-linkage partials at `current` [A], `gap` [m] and `lateral` [m]
    /// (see [`LawDynamics`]); equal to the corresponding fields of [`ForceLaw::evaluate`].
    #[inline]
    pub fn dynamics(&self, current: f64, gap: f64, lateral: f64) -> LawDynamics {
        match self {
            ForceLaw::Table(table) => table.dynamics(current, gap, lateral),
            _ => {
                let s = self.evaluate(current, gap, lateral);
                LawDynamics {
                    lift: s.lift,
                    guidance: s.guidance,
                    flux_d_current: s.flux_d_current,
                    flux_d_gap: s.flux_d_gap,
                    flux_d_lateral: s.flux_d_lateral,
                    clamped: s.clamped,
                }
            }
        }
    }

    /// Lift force [N] at current `current` [A] and gap `gap` [m], no lateral offset, and
    /// the table axes clamped (the bits of [`LawSample::clamped`]): the time loop's path
    /// for magnets that need neither guidance nor flux linkage.
    #[inline]
    pub fn lift(&self, current: f64, gap: f64) -> (f64, u8) {
        match self {
            ForceLaw::EmPm { k, i_pm, c_pm, .. } => {
                let a = current + i_pm;
                let b = gap + c_pm;
                (k * a * a / (b * b), 0)
            }
            ForceLaw::Linear {
                f0,
                k_c,
                k_i,
                c0,
                i0,
                ..
            } => (f0 - k_c * (gap - c0) + k_i * (current - i0), 0),
            ForceLaw::Table(table) => {
                let (lift, [c_current, c_gap, c_lateral]) = table.lift(current, gap, 0.0);
                (lift, clamped_bits(c_current, c_gap, c_lateral))
            }
        }
    }

    /// Force [N] at current `current` [A] and gap `gap` [m], no lateral offset.
    #[inline]
    pub fn force(&self, current: f64, gap: f64) -> f64 {
        self.lift(current, gap).0
    }

    /// Force [N], gap stiffness `k_c = −∂F/∂c` [N/m] and current gain `k_i = ∂F/∂i` [N/A].
    pub fn force_and_gains(&self, current: f64, gap: f64) -> (f64, f64, f64) {
        let s = self.evaluate(current, gap, 0.0);
        (s.lift, -s.lift_d_gap, s.lift_d_current)
    }

    /// The smallest gap [m] the law is defined at (exclusive): `−c_pm`, the table's first
    /// gap knot is not a limit (the table clamps), or −∞.
    pub fn singular_gap(&self) -> f64 {
        match self {
            ForceLaw::EmPm { c_pm, .. } => -c_pm,
            _ => f64::NEG_INFINITY,
        }
    }

    /// Whether the law depends on the lateral offset (guidance).
    pub fn has_lateral(&self) -> bool {
        match self {
            ForceLaw::EmPm { pole_width, .. } => pole_width.is_some(),
            ForceLaw::Linear {
                lateral_stiffness,
                pole_width,
                ..
            } => *lateral_stiffness != 0.0 || pole_width.is_some(),
            ForceLaw::Table(t) => t.has_lateral(),
        }
    }

    /// Whether the law gives a flux linkage (a voltage-driven coil needs one).
    pub fn has_flux(&self) -> bool {
        match self {
            ForceLaw::EmPm { .. } => true,
            ForceLaw::Linear { inductance, .. } => *inductance > 0.0,
            ForceLaw::Table(t) => t.has_flux_linkage(),
        }
    }

    /// Current [A] that produces `force` [N] at `gap` [m] and no lateral offset (the larger
    /// root for EM-PM, within the grid for a table), or `None` if no current does.
    pub fn equilibrium_current(&self, force: f64, gap: f64) -> Option<f64> {
        match self {
            ForceLaw::EmPm { k, i_pm, c_pm, .. } => {
                let b = gap + c_pm;
                (force >= 0.0 && b > 0.0 && *k > 0.0).then(|| (force / k).sqrt() * b - i_pm)
            }
            ForceLaw::Linear {
                f0,
                k_c,
                k_i,
                c0,
                i0,
                ..
            } => (*k_i != 0.0).then(|| i0 + (force - f0 + k_c * (gap - c0)) / k_i),
            ForceLaw::Table(t) => t.equilibrium_current(force, gap, 0.0),
        }
    }
}

/// The bit mask of [`LawSample::clamped`] from the table's per-axis flags.
#[inline]
pub(crate) fn clamped_bits(current: bool, gap: bool, lateral: bool) -> u8 {
    (u8::from(current) * CLAMPED_CURRENT)
        | (u8::from(gap) * CLAMPED_GAP)
        | (u8::from(lateral) * CLAMPED_LATERAL)
}

/// Seed 000's U-core lateral forms (Eqs 3–4 in their consistent form) on the lift `F` of
/// `s` (with its gap and current partials) at gap `c` [m] and lateral offset `y` [m], pole
/// width `w` [m]: lift `F u`, `u = 1 − (2y/(πw)) atan(y/c)`, guidance `−F v`,
/// `v = (2c/(πw)) atan(y/c)`.
#[inline]
fn u_core_guidance(s: &mut LawSample, w: f64, c: f64, y: f64) {
    let (f, f_i, f_c) = (s.lift, s.lift_d_current, s.lift_d_gap);
    let r = y / c;
    let at = r.atan();
    let k = 2.0 / (PI * w);
    let q = 1.0 / (1.0 + r * r);
    let u = 1.0 - k * y * at;
    let u_y = -k * (at + r * q);
    let u_c = k * r * r * q;
    let v = k * c * at;
    let v_y = k * q;
    let v_c = k * (at - r * q);
    s.lift = f * u;
    s.lift_d_current = f_i * u;
    s.lift_d_gap = f_c * u + f * u_c;
    s.lift_d_lateral = f * u_y;
    s.guidance = -f * v;
    s.guidance_d_current = -f_i * v;
    s.guidance_d_gap = -(f_c * v + f * v_c);
    s.guidance_d_lateral = -f * v_y;
}

/// The lateral correction of the EM-PM/EMS law from the overlap permeance
/// `P ∝ [w − (2/π)(y atan(y/b) − (b/2) ln(1 + y²/b²))] / b` (seed 000, *Consideration of
/// the Non-linearity of Electromagnet for Dynamic Simulation*, docs/references.md; with the
/// gap `b = c + c_pm`): all of lift, guidance and flux linkage from one co-energy
/// `W′ = k a² g / (b w)`, `a = i + i_pm`.
#[inline]
fn lateral_correction(s: &mut LawSample, (k, a, b, w, y): (f64, f64, f64, f64, f64)) {
    let r = y / b;
    let at = r.atan();
    let ln = (r * r).ln_1p();
    // g(b, y) = w − (2/π)(y atan(y/b) − (b/2) ln(1 + y²/b²)) and its partials.
    let g = w - (2.0 / PI) * (y * at - 0.5 * b * ln);
    let g_b = ln / PI;
    let g_y = -(2.0 / PI) * at;
    // ∂²g: g_bb = −(2/π) y²/(b (b² + y²)), g_by = (2/π) y/(b² + y²), g_yy = −(2/π) b/(b² + y²).
    let d2 = b * b + y * y;
    let g_bb = -(2.0 / PI) * y * y / (b * d2);
    let g_by = (2.0 / PI) * y / d2;
    let g_yy = -(2.0 / PI) * b / d2;
    let kw = k / w;
    // W′ = kw a² g / b;  lift = −∂W′/∂b;  guidance = ∂W′/∂y;  ψ = ∂W′/∂a.
    let h = g / b; // W′ / (kw a²)
    let h_b = g_b / b - g / (b * b);
    let h_y = g_y / b;
    let h_bb = g_bb / b - 2.0 * g_b / (b * b) + 2.0 * g / (b * b * b);
    let h_by = g_by / b - g_y / (b * b);
    let h_yy = g_yy / b;
    let a2 = a * a;
    s.lift = -kw * a2 * h_b;
    s.lift_d_current = -2.0 * kw * a * h_b;
    s.lift_d_gap = -kw * a2 * h_bb;
    s.lift_d_lateral = -kw * a2 * h_by;
    s.guidance = kw * a2 * h_y;
    s.guidance_d_current = 2.0 * kw * a * h_y;
    s.guidance_d_gap = kw * a2 * h_by;
    s.guidance_d_lateral = kw * a2 * h_yy;
    // The leakage term L_σ i of the flux linkage has no lateral or gap dependence.
    let leakage_flux = s.flux - 2.0 * k * a / b;
    let leakage_inductance = s.flux_d_current - 2.0 * k / b;
    s.flux = 2.0 * kw * a * h + leakage_flux;
    s.flux_d_current = 2.0 * kw * h + leakage_inductance;
    s.flux_d_gap = 2.0 * kw * a * h_b;
    s.flux_d_lateral = 2.0 * kw * a * h_y;
}

#[cfg(test)]
mod tests {
    use super::*;

    fn empm(pole_width: Option<f64>) -> ForceLaw {
        ForceLaw::EmPm {
            k: 2.4639e-4,
            i_pm: 9.1,
            c_pm: 2.4e-3,
            pole_width,
            leakage_inductance: 0.01,
        }
    }

    /// Central differences of every field of the sample along one input.
    fn fd(law: &ForceLaw, x: [f64; 3], axis: usize, h: f64) -> LawSample {
        let (mut p, mut m) = (x, x);
        p[axis] += h;
        m[axis] -= h;
        let (a, b) = (
            law.evaluate(p[0], p[1], p[2]),
            law.evaluate(m[0], m[1], m[2]),
        );
        let d = |u: f64, v: f64| (u - v) / (2.0 * h);
        LawSample {
            lift: d(a.lift, b.lift),
            guidance: d(a.guidance, b.guidance),
            flux: d(a.flux, b.flux),
            ..Default::default()
        }
    }

    fn close(a: f64, b: f64, scale: f64, what: &str) {
        assert!((a - b).abs() <= 1e-6 * scale, "{what}: {a} vs {b}");
    }

    #[test]
    fn partials_match_central_differences() {
        for law in [empm(None), empm(Some(0.02))] {
            for &x in &[[0.0, 3e-3, 0.0], [-3.0, 1.5e-3, 2e-3], [4.0, 5e-3, -4e-3]] {
                let s = law.evaluate(x[0], x[1], x[2]);
                let scale = s.lift.abs() / x[1];
                let di = fd(&law, x, 0, 1e-5);
                let dc = fd(&law, x, 1, 1e-9);
                let dy = fd(&law, x, 2, 1e-9);
                close(s.lift_d_current, di.lift, s.lift.abs(), "dF/di");
                close(s.lift_d_gap, dc.lift, scale, "dF/dc");
                close(s.lift_d_lateral, dy.lift, scale, "dF/dy");
                close(s.guidance_d_current, di.guidance, s.lift.abs(), "dFy/di");
                close(s.guidance_d_gap, dc.guidance, scale, "dFy/dc");
                close(s.guidance_d_lateral, dy.guidance, scale, "dFy/dy");
                let flux_scale = s.flux.abs().max(1e-3);
                close(s.flux_d_current, di.flux, flux_scale, "dpsi/di");
                close(s.flux_d_gap, dc.flux, flux_scale / x[1], "dpsi/dc");
                close(s.flux_d_lateral, dy.flux, flux_scale / x[1], "dpsi/dy");
            }
        }
    }

    #[test]
    fn one_co_energy_gives_reciprocity() {
        let law = empm(Some(0.02));
        for &(i, c, y) in &[(1.0, 3e-3, 2e-3), (-2.0, 4e-3, -5e-3), (6.0, 2e-3, 1e-2)] {
            let s = law.evaluate(i, c, y);
            // ∂F_y/∂c = −∂F_z/∂y and ∂ψ/∂c = −∂F_z/∂i, ∂ψ/∂y = ∂F_y/∂i.
            close(s.guidance_d_gap, -s.lift_d_lateral, s.lift / c, "dFy/dc");
            close(
                s.flux_d_gap,
                -s.lift_d_current,
                s.lift_d_current.abs(),
                "dpsi/dc",
            );
            close(
                s.flux_d_lateral,
                s.guidance_d_current,
                s.lift_d_current.abs(),
                "dpsi/dy",
            );
        }
    }

    #[test]
    fn guidance_is_odd_and_restoring_lift_even_and_falling() {
        let law = empm(Some(0.02));
        let centre = law.evaluate(2.0, 3e-3, 0.0);
        assert_eq!(centre.guidance, 0.0);
        let plain = empm(None).evaluate(2.0, 3e-3, 0.0);
        close(centre.lift, plain.lift, plain.lift, "lift at y = 0");
        let mut last = centre.lift;
        for y in [1e-3, 3e-3, 6e-3, 1.2e-2] {
            let (p, m) = (law.evaluate(2.0, 3e-3, y), law.evaluate(2.0, 3e-3, -y));
            assert!(p.guidance < 0.0, "restoring at y = {y}");
            close(p.guidance, -m.guidance, p.lift, "odd");
            close(p.lift, m.lift, p.lift, "even");
            assert!(p.lift < last, "lift falls with |y|");
            last = p.lift;
        }
        // Small-offset guidance stiffness 2 F0 / (π w).
        let k_y = -centre.guidance_d_lateral;
        close(k_y, 2.0 * centre.lift / (PI * 0.02), k_y, "k_y");
    }

    #[test]
    fn seed_anchor_points() {
        let law = empm(None);
        // Four magnets at 0 A and 3 mm carry 285.4 kgf (seed 001 Table I).
        let kgf = 4.0 * law.force(0.0, 3e-3) / 9.80665;
        assert!((kgf - 285.4).abs() < 0.1, "{kgf}");
        let corner = 280.0 * 9.80665 / 4.0;
        assert!(law.force(4.0, 5e-3) > corner, "+4 A at 5 mm lifts a corner");
        assert!(law.force(-4.0, 1e-3) < corner, "−4 A at 1 mm releases it");
    }

    #[test]
    fn equilibrium_current_inverts_the_law() {
        let law = empm(None);
        let i0 = law.equilibrium_current(686.7, 3e-3).unwrap();
        assert!((law.force(i0, 3e-3) - 686.7).abs() < 1e-9);
        let lin = ForceLaw::Linear {
            f0: 700.0,
            k_c: 2.5e5,
            k_i: 150.0,
            c0: 3e-3,
            i0: 0.0,
            inductance: 0.0,
            lateral_stiffness: 0.0,
            pole_width: None,
        };
        let i1 = lin.equilibrium_current(650.0, 3.2e-3).unwrap();
        assert!((lin.force(i1, 3.2e-3) - 650.0).abs() < 1e-9);
    }

    #[test]
    fn linear_law_with_u_core_guidance_has_consistent_partials() {
        let (f0, w) = (15_936.0, 0.028);
        let law = ForceLaw::Linear {
            f0,
            k_c: 3.15e6,
            k_i: 1270.0,
            c0: 0.01,
            i0: 24.9,
            inductance: 0.616,
            lateral_stiffness: 0.0,
            pole_width: Some(w),
        };
        // Guidance vanishes at y = 0 with stiffness 2F/(πw) there, and is odd in y.
        let at_zero = law.evaluate(24.9, 0.01, 0.0);
        assert_eq!(at_zero.guidance, 0.0);
        assert!((at_zero.lift - f0).abs() < 1e-9);
        let k_y = 2.0 * f0 / (PI * w);
        assert!((at_zero.guidance_d_lateral + k_y).abs() < 1e-9 * k_y);
        let (i, c, y) = (27.0, 0.0093, 2.7e-3);
        let s = law.evaluate(i, c, y);
        let mirrored = law.evaluate(i, c, -y);
        assert!((s.guidance + mirrored.guidance).abs() < 1e-9 * s.guidance.abs());
        assert!((s.lift - mirrored.lift).abs() < 1e-9 * s.lift);
        // Every partial against a central difference.
        let fd = |f: &dyn Fn(f64) -> f64, x: f64, h: f64| (f(x + h) - f(x - h)) / (2.0 * h);
        let lift = |i: f64, c: f64, y: f64| law.evaluate(i, c, y).lift;
        let guidance = |i: f64, c: f64, y: f64| law.evaluate(i, c, y).guidance;
        let checks = [
            (s.lift_d_current, fd(&|x| lift(x, c, y), i, 1e-4)),
            (s.lift_d_gap, fd(&|x| lift(i, x, y), c, 1e-8)),
            (s.lift_d_lateral, fd(&|x| lift(i, c, x), y, 1e-8)),
            (s.guidance_d_current, fd(&|x| guidance(x, c, y), i, 1e-4)),
            (s.guidance_d_gap, fd(&|x| guidance(i, x, y), c, 1e-8)),
            (s.guidance_d_lateral, fd(&|x| guidance(i, c, x), y, 1e-8)),
        ];
        for (k, (analytic, numeric)) in checks.iter().enumerate() {
            assert!(
                (analytic - numeric).abs() <= 1e-6 * numeric.abs().max(1.0),
                "partial {k}: {analytic} vs {numeric}"
            );
        }
    }
}
