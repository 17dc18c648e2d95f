//! Flexible guideway spans: a row of simply supported Euler–Bernoulli beams along the
//! track coordinate, each carried in the state by its modal coordinates and loaded by the
//! magnet and stop forces on the rails it carries.
//!
//! # Model
//! Span `j` covers `s ∈ [s_j, s_j + L]`, `s_j = first_support + j L`. With `x = s − s_j`, its
//! downward deflection is `w(x, t) = Σ_n φ_n(x) q_n(t)`, `φ_n = sin(nπx/L)`, and each mode
//! obeys
//!
//! `M (q̈_n + 2ζ ω_n q̇_n + ω_n² q_n) = Σ_k F_k φ_n(x_k)`,
//!
//! with the modal mass `M = μL/2` (μ the mass per length), `ω_n = (nπ/L)² √(EI/μ)` and
//! `F_k` the downward force of load `k` (a magnet segment's attraction pulls the rail down).
//! A rail face on the spans moves down by `w`: against a face above the magnet the gap
//! shrinks by `w` and its rate by `ẇ = ∂w/∂t + w' ṡ`.

use crate::state::{StateDecl, StateKind};

/// Most modes per span (the mode shapes of a point are kept on the stack).
pub const MAX_SPAN_MODES: usize = 8;

/// Most spans in one row (each adds `2 × modes` states integrated every step).
pub const MAX_SPANS: usize = 10_000;

/// A row of equal simply supported spans and where their modal states sit.
#[derive(Debug, Clone, PartialEq)]
pub struct Spans {
    /// Unique name (prefix of the state names).
    pub name: String,
    /// Track coordinate of the first support [m].
    pub first_support: f64,
    /// Span length `L` [m], > 0.
    pub length: f64,
    /// Number of spans, ≥ 1.
    pub count: usize,
    /// Modes per span, in `[1, MAX_SPAN_MODES]`.
    pub modes: usize,
    /// Modal mass `M = μL/2` [kg].
    pub modal_mass: f64,
    /// Natural angular frequencies `ω_n` [rad/s], `modes` of them.
    pub omega: [f64; MAX_SPAN_MODES],
    /// Modal damping ratio ζ [-].
    pub damping_ratio: f64,
    /// Offset of span 0's first modal displacement in the state vector.
    pub state_offset: usize,
    /// Offset of span 0's first modal force in the workspace's span-force buffer.
    pub force_offset: usize,
}

/// Where a point lies on the spans and how far they deflect there: enough to rebuild the
/// mode shapes (by the Chebyshev recurrence from `sin θ`, `cos θ`, `θ = πx/L`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanPoint {
    /// Index of the span.
    pub span: usize,
    /// Track coordinate of the point [m].
    pub s: f64,
    /// `(sin θ, cos θ)` of `θ = πx/L` [-].
    pub angle: (f64, f64),
    /// Downward deflection `w` [m].
    pub deflection: f64,
}

/// The spans' response at one point: the point, and the slope `∂w/∂s` [-] and rate
/// `∂w/∂t` [m/s] (at fixed `s`) of the deflection there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanResponse {
    /// The point and its deflection.
    pub point: SpanPoint,
    /// Slope `∂w/∂s` [-].
    pub slope: f64,
    /// Rate `∂w/∂t` [m/s].
    pub rate: f64,
}

/// Largest angle [rad] between two points of a span (π Δs / L) over which the second's
/// mode shapes are found from the first's by angle addition (a series for the difference).
const MAX_NEAR_ANGLE: f64 = 0.25;

impl Spans {
    /// Spans of bending stiffness `bending_stiffness` (EI) [N·m²] and `mass_per_length`
    /// (μ) [kg/m]; the caller has checked every value. The offsets are set when the states
    /// are allocated.
    pub fn new(
        name: String,
        (first_support, length, count): (f64, f64, usize),
        (bending_stiffness, mass_per_length, damping_ratio): (f64, f64, f64),
        modes: usize,
    ) -> Self {
        let mut omega = [0.0; MAX_SPAN_MODES];
        let wave = (bending_stiffness / mass_per_length).sqrt();
        for (n, w) in omega.iter_mut().enumerate().take(modes) {
            let k = (n + 1) as f64 * std::f64::consts::PI / length;
            *w = k * k * wave;
        }
        Self {
            name,
            first_support,
            length,
            count,
            modes,
            modal_mass: 0.5 * mass_per_length * length,
            omega,
            damping_ratio,
            state_offset: 0,
            force_offset: 0,
        }
    }

    /// Number of states: a displacement and a rate per mode and span.
    pub fn n_states(&self) -> usize {
        2 * self.modes * self.count
    }

    /// Number of modal forces (one per mode and span).
    pub fn n_forces(&self) -> usize {
        self.modes * self.count
    }

    /// The state declarations, span by span: `name.j.q1 … qN`, then `name.j.q1_rate …`
    /// (modal displacements [m] and their rates [m/s]), all starting at rest.
    pub fn states(&self) -> Vec<StateDecl> {
        let mut decls = Vec::with_capacity(self.n_states());
        for j in 0..self.count {
            for n in 1..=self.modes {
                decls.push(StateDecl::new(
                    format!("{}.{j}.q{n}", self.name),
                    StateKind::Modal,
                    0.0,
                ));
            }
            for n in 1..=self.modes {
                decls.push(StateDecl::new(
                    format!("{}.{j}.q{n}_rate", self.name),
                    StateKind::Velocity,
                    0.0,
                ));
            }
        }
        decls
    }

    /// The span over `s` [m] and the position in it [m]; `None` off the row (a rigid
    /// support there). A point on an inner support belongs to the span after it.
    #[inline]
    pub fn locate(&self, s: f64) -> Option<(usize, f64)> {
        let along = s - self.first_support;
        if !(along >= 0.0 && along <= self.length * self.count as f64) {
            return None;
        }
        let j = ((along / self.length) as usize).min(self.count - 1);
        Some((j, along - j as f64 * self.length))
    }

    /// Deflection, slope and rate at `s` [m] from the state `y`; `None` off the row.
    #[inline]
    pub fn at(&self, y: &[f64], s: f64) -> Option<SpanResponse> {
        let (span, x) = self.locate(s)?;
        let theta = std::f64::consts::PI * x / self.length;
        Some(self.response(y, span, s, theta.sin_cos()))
    }

    /// [`Spans::at`] for a point near `near` (a magnet's segment near its sensor): in the
    /// same span and within [`MAX_NEAR_ANGLE`], the angle comes from `near`'s by addition,
    /// without a trigonometric call.
    #[inline]
    pub fn at_near(&self, y: &[f64], s: f64, near: &SpanPoint) -> Option<SpanResponse> {
        let (span, _) = self.locate(s)?;
        let delta = std::f64::consts::PI * (s - near.s) / self.length;
        if span != near.span || delta.abs() > MAX_NEAR_ANGLE {
            return self.at(y, s);
        }
        let (sin_delta, cos_delta) = crate::guideway::track::small_sin_cos(delta);
        let (sin_near, cos_near) = near.angle;
        let angle = (
            sin_near * cos_delta + cos_near * sin_delta,
            cos_near * cos_delta - sin_near * sin_delta,
        );
        Some(self.response(y, span, s, angle))
    }

    #[inline]
    fn response(&self, y: &[f64], span: usize, s: f64, (sin1, cos1): (f64, f64)) -> SpanResponse {
        let base = self.state_offset + 2 * self.modes * span;
        let q = &y[base..base + self.modes];
        let q_rate = &y[base + self.modes..base + 2 * self.modes];
        let wavenumber = std::f64::consts::PI / self.length;
        let (mut deflection, mut slope, mut rate) = (0.0, 0.0, 0.0);
        // sin(nθ), cos(nθ) by the Chebyshev recurrences.
        let (mut sin_prev, mut cos_prev) = (0.0, 1.0);
        let (mut sin_n, mut cos_n) = (sin1, cos1);
        for n in 0..self.modes {
            deflection += sin_n * q[n];
            rate += sin_n * q_rate[n];
            slope += (n + 1) as f64 * wavenumber * cos_n * q[n];
            let sin_next = 2.0 * cos1 * sin_n - sin_prev;
            let cos_next = 2.0 * cos1 * cos_n - cos_prev;
            (sin_prev, cos_prev, sin_n, cos_n) = (sin_n, cos_n, sin_next, cos_next);
        }
        SpanResponse {
            point: SpanPoint {
                span,
                s,
                angle: (sin1, cos1),
                deflection,
            },
            slope,
            rate,
        }
    }

    /// Mode shapes `φ_n = sin(nθ)` at a point (the first `modes`; the rest 0).
    #[inline]
    pub fn shapes(&self, point: &SpanPoint) -> [f64; MAX_SPAN_MODES] {
        let (sin1, cos1) = point.angle;
        let mut shapes = [0.0; MAX_SPAN_MODES];
        let (mut sin_prev, mut sin_n) = (0.0, sin1);
        for phi in shapes.iter_mut().take(self.modes) {
            *phi = sin_n;
            (sin_prev, sin_n) = (sin_n, 2.0 * cos1 * sin_n - sin_prev);
        }
        shapes
    }

    /// Adds a downward force `force` [N] at `point` to the modal forces `forces` (the
    /// workspace's whole span-force buffer).
    #[inline]
    pub fn load_inplace(&self, point: &SpanPoint, force: f64, forces: &mut [f64]) {
        let base = self.force_offset + self.modes * point.span;
        let shapes = self.shapes(point);
        for (f, phi) in forces[base..base + self.modes].iter_mut().zip(&shapes) {
            *f += force * phi;
        }
    }

    /// Writes the modal state rates into `y_rate` from the state `y` and the modal forces
    /// `forces` (the whole buffer).
    pub fn rates_into(&self, y: &[f64], forces: &[f64], y_rate: &mut [f64]) {
        let n = self.modes;
        let inverse_mass = 1.0 / self.modal_mass;
        for j in 0..self.count {
            let base = self.state_offset + 2 * n * j;
            let load = &forces[self.force_offset + n * j..self.force_offset + n * (j + 1)];
            for k in 0..n {
                let (q, q_rate) = (y[base + k], y[base + n + k]);
                let w = self.omega[k];
                y_rate[base + k] = q_rate;
                y_rate[base + n + k] =
                    load[k] * inverse_mass - 2.0 * self.damping_ratio * w * q_rate - w * w * q;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spans(modes: usize) -> Spans {
        let mut s = Spans::new("g".into(), (10.0, 25.0, 3), (3.5e10, 1.0e4, 0.02), modes);
        s.state_offset = 2;
        s
    }

    #[test]
    fn frequencies_follow_the_closed_form() {
        let s = spans(3);
        let f1 = s.omega[0] / (2.0 * std::f64::consts::PI);
        // (π/2L²)·√(EI/μ) for L = 25 m, EI = 3.5e10 N·m², μ = 1e4 kg/m.
        let expected = std::f64::consts::PI / (2.0 * 625.0) * (3.5e6_f64).sqrt();
        assert!((f1 - expected).abs() < 1e-12 * expected);
        assert!((s.omega[1] / s.omega[0] - 4.0).abs() < 1e-12);
        assert!((s.omega[2] / s.omega[0] - 9.0).abs() < 1e-12);
    }

    #[test]
    fn points_find_their_span_and_shapes_match_sines() {
        let s = spans(4);
        assert_eq!(s.locate(9.9), None);
        assert_eq!(s.locate(85.1), None);
        assert_eq!(s.locate(35.0), Some((1, 0.0)));
        assert_eq!(s.locate(85.0).map(|(j, _)| j), Some(2));
        let mut y = vec![0.0; 2 + s.n_states()];
        let base = 2 + 8;
        for k in 0..4 {
            y[base + k] = 1e-3 * (k + 1) as f64;
            y[base + 4 + k] = 1e-2 * (k + 2) as f64;
        }
        let response = s.at(&y, 35.0 + 7.3).unwrap();
        let (p, shapes) = (response, s.shapes(&response.point));
        let near = s.at(&y, 35.0 + 7.0).unwrap();
        assert_eq!(
            s.at_near(&y, 35.0 + 7.3, &near.point).map(|r| r.point.span),
            Some(1)
        );
        let from_near = s.at_near(&y, 35.0 + 7.3, &near.point).unwrap();
        assert!((from_near.point.deflection - p.point.deflection).abs() < 1e-18);
        assert!((from_near.slope - p.slope).abs() < 1e-17);
        let theta = std::f64::consts::PI * 7.3 / 25.0;
        let (mut w, mut dw, mut rate) = (0.0, 0.0, 0.0);
        for k in 0..4 {
            let n = (k + 1) as f64;
            assert!((shapes[k] - (n * theta).sin()).abs() < 1e-14);
            w += (n * theta).sin() * y[base + k];
            rate += (n * theta).sin() * y[base + 4 + k];
            dw += n * std::f64::consts::PI / 25.0 * (n * theta).cos() * y[base + k];
        }
        assert!((p.point.deflection - w).abs() < 1e-16);
        assert!((p.rate - rate).abs() < 1e-15);
        assert!((p.slope - dw).abs() < 1e-16);
        // The slope is the derivative of the deflection.
        let h = 1e-5;
        let w_at = |x: f64| s.at(&y, x).unwrap().point.deflection;
        let fd = (w_at(42.3 + h) - w_at(42.3 - h)) / (2.0 * h);
        assert!((fd - p.slope).abs() < 1e-9);
    }
}
