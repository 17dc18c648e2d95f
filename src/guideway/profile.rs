//! A scalar rail profile along the track coordinate `s` (vertical or lateral: irregularity
//! plus any deterministic deflection), sampled on a grid and interpolated by a C2 cubic
//! spline, evaluated allocation-free inside the time loop.
//!
//! # Interpolation
//! The spline is the **not-a-knot** cubic interpolant of the samples: it passes through
//! every sample, has continuous value, slope and curvature everywhere (so the gap rate
//! `slope · v` has no step at grid points), and its third derivative is also continuous
//! at the second and the second-to-last knot. Unlike the natural spline it does not force
//! zero curvature at the ends, so it reproduces any cubic exactly and keeps its O(h⁴)
//! accuracy up to the ends of the grid. At least 4 samples are required.
//!
//! The second derivatives are solved at construction (a tridiagonal system, shared with the
//! surfaces: [`crate::spline::not_a_knot`]) and stored as
//! the four polynomial coefficients of each interval; an evaluation is one interval lookup
//! plus a cubic. The lookup is O(1) for a uniform grid ([`Profile::new`]); a non-uniform
//! grid ([`Profile::from_points`]) is kept as given (not resampled, so the spline still
//! passes through the given points) and looked up by binary search, O(log n).
//!
//! # Range
//! Outside `[s_min, s_max]` (or for a NaN `s`) every evaluation returns `None`: a profile
//! is never extrapolated, so the caller notices when a magnet runs off the sampled track
//! and can raise an event; [`Profile::contains`] tells beforehand.

use crate::error::{MaglevError, Result};
use crate::spline::not_a_knot;

/// Where the knots are.
#[derive(Debug, Clone)]
enum Grid {
    /// `s_i = s0 + i·spacing`.
    Uniform {
        s0: f64,
        spacing: f64,
        inv_spacing: f64,
    },
    /// Strictly increasing knots.
    Knots(Vec<f64>),
}

/// A profile `z(s)` [m or any unit] sampled on a grid of the track coordinate `s` [m] and
/// interpolated by a not-a-knot cubic spline (see the module docs).
#[derive(Debug, Clone)]
pub struct Profile {
    grid: Grid,
    /// `[a, b, c, d]` of each interval: `z = a + b t + c t² + d t³`, `t = s − s_i`.
    coefficients: Vec<[f64; 4]>,
    s_min: f64,
    s_max: f64,
}

impl Profile {
    /// A profile on the uniform grid `s_i = s0 + i·spacing` [m], `i = 0 … n−1`, with the
    /// samples `values` (`n ≥ 4`, all finite). O(1) lookup.
    pub fn new(s0: f64, spacing: f64, values: Vec<f64>) -> Result<Self> {
        if !s0.is_finite() {
            return Err(MaglevError::parameter("s0", s0, "finite (m)"));
        }
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(MaglevError::parameter(
                "spacing",
                spacing,
                "finite and > 0 m",
            ));
        }
        check_values("values", &values)?;
        let n = values.len();
        let s_max = s0 + (n - 1) as f64 * spacing;
        if !s_max.is_finite() {
            return Err(MaglevError::parameter(
                "spacing",
                spacing,
                "small enough for a finite grid end (m)",
            ));
        }
        let knots: Vec<f64> = (0..n).map(|i| s0 + i as f64 * spacing).collect();
        Ok(Self {
            coefficients: not_a_knot(&knots, &values),
            grid: Grid::Uniform {
                s0,
                spacing,
                inv_spacing: 1.0 / spacing,
            },
            s_min: s0,
            s_max,
        })
    }

    /// A profile through the points `(s[i], z[i])`: `s` [m] strictly increasing and
    /// finite, `z` finite, the same length `n ≥ 4`. The grid is kept as given (O(log n)
    /// lookup by binary search).
    pub fn from_points(s: &[f64], z: &[f64]) -> Result<Self> {
        if s.len() != z.len() {
            return Err(MaglevError::parameter(
                "z",
                format!("{} values", z.len()),
                format!("as many values as s ({})", s.len()),
            ));
        }
        check_values("z", z)?;
        for (i, &si) in s.iter().enumerate() {
            if !si.is_finite() {
                return Err(MaglevError::parameter(format!("s[{i}]"), si, "finite (m)"));
            }
            if i > 0 && si <= s[i - 1] {
                return Err(MaglevError::parameter(
                    format!("s[{i}]"),
                    si,
                    format!("> s[{}] = {} m (strictly increasing)", i - 1, s[i - 1]),
                ));
            }
        }
        Ok(Self {
            coefficients: not_a_knot(s, z),
            grid: Grid::Knots(s.to_vec()),
            s_min: s[0],
            s_max: s[s.len() - 1],
        })
    }

    /// First grid point [m].
    pub fn s_min(&self) -> f64 {
        self.s_min
    }

    /// Last grid point [m].
    pub fn s_max(&self) -> f64 {
        self.s_max
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.coefficients.len() + 1
    }

    /// Always false (a profile has at least 4 samples); for API completeness.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether `s` [m] lies in `[s_min, s_max]` (false for NaN).
    #[inline]
    pub fn contains(&self, s: f64) -> bool {
        (self.s_min..=self.s_max).contains(&s)
    }

    /// Interval index and local coordinate `t = s − s_i` [m], or `None` outside the range.
    #[inline]
    fn locate(&self, s: f64) -> Option<(usize, f64)> {
        if !self.contains(s) {
            return None;
        }
        let last = self.coefficients.len() - 1;
        Some(match &self.grid {
            Grid::Uniform {
                s0,
                spacing,
                inv_spacing,
            } => {
                // (s − s0)/spacing ≥ 0 here; the cast saturates, `min` keeps s_max in the
                // last interval.
                let i = (((s - s0) * inv_spacing) as usize).min(last);
                (i, s - (s0 + i as f64 * spacing))
            }
            Grid::Knots(knots) => {
                let i = (knots.partition_point(|&k| k <= s) - 1).min(last);
                (i, s - knots[i])
            }
        })
    }

    /// Value `z(s)`, or `None` outside `[s_min, s_max]`.
    #[inline]
    pub fn value(&self, s: f64) -> Option<f64> {
        let (i, t) = self.locate(s)?;
        let [a, b, c, d] = self.coefficients[i];
        Some(a + t * (b + t * (c + t * d)))
    }

    /// Slope `dz/ds` [unit of z per m], or `None` outside `[s_min, s_max]`.
    #[inline]
    pub fn slope(&self, s: f64) -> Option<f64> {
        let (i, t) = self.locate(s)?;
        let [_, b, c, d] = self.coefficients[i];
        Some(b + t * (2.0 * c + t * 3.0 * d))
    }

    /// `(z, dz/ds)` at `s`, or `None` outside `[s_min, s_max]`.
    #[inline]
    pub fn value_slope(&self, s: f64) -> Option<(f64, f64)> {
        let (i, t) = self.locate(s)?;
        let [a, b, c, d] = self.coefficients[i];
        Some((
            a + t * (b + t * (c + t * d)),
            b + t * (2.0 * c + t * 3.0 * d),
        ))
    }

    /// `(z, dz/ds, d²z/ds²)` at `s`, or `None` outside `[s_min, s_max]`.
    #[inline]
    pub fn value_slope_curvature(&self, s: f64) -> Option<(f64, f64, f64)> {
        let (i, t) = self.locate(s)?;
        Some(piece(&self.coefficients[i], t))
    }
}

/// `(z, z', z'')` of one interval's cubic at local coordinate `t`.
#[inline]
fn piece(&[a, b, c, d]: &[f64; 4], t: f64) -> (f64, f64, f64) {
    (
        a + t * (b + t * (c + t * d)),
        b + t * (2.0 * c + t * 3.0 * d),
        2.0 * c + t * 6.0 * d,
    )
}

fn check_values(name: &str, values: &[f64]) -> Result<()> {
    if values.len() < 4 {
        return Err(MaglevError::parameter(
            name,
            format!("{} samples", values.len()),
            "at least 4 samples",
        ));
    }
    if let Some((i, &v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MaglevError::parameter(format!("{name}[{i}]"), v, "finite"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [−1, 1) (64-bit LCG).
    fn noise(n: usize, mut state: u64) -> Vec<f64> {
        (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    /// A rough profile (±5 mm) on a uniform grid and the same points on a jittered grid.
    fn profiles() -> (Profile, Profile, Vec<f64>, Vec<f64>) {
        let z: Vec<f64> = noise(200, 7).iter().map(|v| 5e-3 * v).collect();
        let uniform = Profile::new(-3.0, 0.25, z.clone()).unwrap();
        let s: Vec<f64> = noise(200, 11)
            .iter()
            .enumerate()
            .map(|(i, j)| 0.5 * i as f64 + 0.2 * j)
            .collect();
        let scattered = Profile::from_points(&s, &z).unwrap();
        (uniform, scattered, s, z)
    }

    fn knots(p: &Profile) -> Vec<f64> {
        match &p.grid {
            Grid::Uniform { s0, spacing, .. } => {
                (0..p.len()).map(|i| s0 + i as f64 * spacing).collect()
            }
            Grid::Knots(k) => k.clone(),
        }
    }

    #[test]
    fn reproduces_its_knots() {
        let (uniform, scattered, _, z) = profiles();
        for p in [&uniform, &scattered] {
            for (s, &zi) in knots(p).iter().zip(&z) {
                assert!((p.value(*s).unwrap() - zi).abs() < 1e-15, "s = {s}");
            }
        }
    }

    #[test]
    fn is_c2_at_the_knots() {
        let (uniform, scattered, _, _) = profiles();
        for p in [&uniform, &scattered] {
            let k = knots(p);
            for i in 1..p.len() - 1 {
                let left = piece(&p.coefficients[i - 1], k[i] - k[i - 1]);
                let right = piece(&p.coefficients[i], 0.0);
                // Slopes are O(0.1), curvatures O(10) for this rough profile.
                assert!((left.0 - right.0).abs() < 1e-15, "value at knot {i}");
                assert!((left.1 - right.1).abs() < 1e-12, "slope at knot {i}");
                assert!((left.2 - right.2).abs() < 1e-9, "curvature at knot {i}");
            }
            // Not-a-knot: the third derivative does not jump at knots 1 and n − 2.
            let c = &p.coefficients;
            let n = p.len();
            assert!((c[0][3] - c[1][3]).abs() < 1e-9 * c[0][3].abs().max(1.0));
            assert!((c[n - 3][3] - c[n - 2][3]).abs() < 1e-9 * c[n - 2][3].abs().max(1.0));
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let (uniform, scattered, _, _) = profiles();
        let h = 1e-6;
        for p in [&uniform, &scattered] {
            for &u in &[0.013, 0.3, 0.5, 0.77, 0.999] {
                let s = p.s_min() + h + u * (p.s_max() - p.s_min() - 2.0 * h);
                let (z, dz, ddz) = p.value_slope_curvature(s).unwrap();
                assert_eq!(z, p.value(s).unwrap());
                assert_eq!(dz, p.slope(s).unwrap());
                let dz_fd = (p.value(s + h).unwrap() - p.value(s - h).unwrap()) / (2.0 * h);
                let ddz_fd = (p.slope(s + h).unwrap() - p.slope(s - h).unwrap()) / (2.0 * h);
                assert!((dz - dz_fd).abs() < 1e-8, "s = {s}: {dz} vs {dz_fd}");
                assert!((ddz - ddz_fd).abs() < 1e-6, "s = {s}: {ddz} vs {ddz_fd}");
            }
        }
    }

    #[test]
    fn reproduces_a_cubic_exactly() {
        let f = |s: f64| 0.3 - 0.02 * s + 1.5e-3 * s * s - 4e-5 * s * s * s;
        let df = |s: f64| -0.02 + 3e-3 * s - 12e-5 * s * s;
        let s: Vec<f64> = (0..9)
            .map(|i| 2.0 * i as f64 + 0.3 * (i % 3) as f64)
            .collect();
        let z: Vec<f64> = s.iter().map(|&x| f(x)).collect();
        let scattered = Profile::from_points(&s, &z).unwrap();
        let uniform = Profile::new(0.0, 2.0, (0..4).map(|i| f(2.0 * i as f64)).collect());
        let uniform = uniform.unwrap();
        for (p, hi) in [(&scattered, 16.6), (&uniform, 6.0)] {
            for k in 0..=50 {
                let x = hi * k as f64 / 50.0;
                assert!((p.value(x).unwrap() - f(x)).abs() < 1e-14, "x = {x}");
                assert!((p.slope(x).unwrap() - df(x)).abs() < 1e-14, "x = {x}");
            }
        }
    }

    #[test]
    fn sine_within_the_spline_error_bound() {
        // 20 points per wavelength; the error bound of an interpolating cubic spline is
        // (5/384) h⁴ max|f⁗| for the value and h³ max|f⁗| / 24 for the slope (Hall &
        // Meyer 1976, complete spline). More than a wavelength from the ends the
        // not-a-knot spline is at 0.2 of both bounds; at the ends its end conditions cost
        // more (measured 1.43 × the value bound), still O(h⁴).
        let (amplitude, wavelength) = (5e-3, 12.0);
        let k = 2.0 * std::f64::consts::PI / wavelength;
        let h = wavelength / 20.0;
        let n = 20 * 5 + 1;
        let f = |s: f64| amplitude * (k * s + 0.4).sin();
        let p = Profile::new(0.0, h, (0..n).map(|i| f(i as f64 * h)).collect()).unwrap();
        let bound = 5.0 / 384.0 * h.powi(4) * amplitude * k.powi(4);
        let slope_bound = h.powi(3) * amplitude * k.powi(4) / 24.0; // Hall & Meyer
        let (mut interior, mut ends, mut slope_interior): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for j in 0..=20 * (n - 1) {
            let s = j as f64 * h / 20.0;
            let e = (p.value(s).unwrap() - f(s)).abs();
            let de = (p.slope(s).unwrap() - amplitude * k * (k * s + 0.4).cos()).abs();
            if s > wavelength && s < p.s_max() - wavelength {
                interior = interior.max(e);
                slope_interior = slope_interior.max(de);
            } else {
                ends = ends.max(e);
            }
        }
        assert!(
            interior <= bound,
            "interior error {interior} > bound {bound}"
        );
        assert!(
            slope_interior <= slope_bound,
            "{slope_interior} > {slope_bound}"
        );
        assert!(ends <= 2.0 * bound, "end error {ends} > 2 × bound {bound}");
    }

    #[test]
    fn outside_the_grid_is_none() {
        let (uniform, scattered, s, _) = profiles();
        assert!(uniform.contains(-3.0) && uniform.contains(-3.0 + 199.0 * 0.25));
        assert_eq!(uniform.s_max(), 46.75);
        assert!(uniform.value(46.75).is_some());
        assert!(uniform.value(46.75 + 1e-12).is_none());
        assert!(uniform.slope(-3.000_001).is_none());
        assert!(uniform.value(f64::NAN).is_none());
        assert!(!uniform.contains(f64::INFINITY));
        assert!(scattered.value_slope_curvature(s[199]).is_some());
        assert!(scattered.value_slope_curvature(s[0] - 1e-9).is_none());
        assert_eq!((scattered.s_min(), scattered.s_max()), (s[0], s[199]));
    }

    #[test]
    fn invalid_grids_are_rejected() {
        assert!(Profile::new(0.0, 0.1, vec![0.0; 3]).is_err());
        assert!(Profile::new(0.0, 0.0, vec![0.0; 4]).is_err());
        assert!(Profile::new(0.0, -1.0, vec![0.0; 4]).is_err());
        assert!(Profile::new(f64::NAN, 1.0, vec![0.0; 4]).is_err());
        let err = Profile::new(0.0, 1.0, vec![0.0, 1.0, f64::INFINITY, 0.0]).unwrap_err();
        assert!(err.to_string().contains("values[2]"), "{err}");
        assert!(Profile::from_points(&[0.0, 1.0, 2.0], &[0.0; 3]).is_err());
        assert!(Profile::from_points(&[0.0, 1.0, 2.0, 3.0], &[0.0; 5]).is_err());
        let err = Profile::from_points(&[0.0, 1.0, 1.0, 3.0], &[0.0; 4]).unwrap_err();
        assert!(err.to_string().contains("s[2]"), "{err}");
        assert!(Profile::from_points(&[0.0, 1.0, 2.0, f64::NAN], &[0.0; 4]).is_err());
    }
}
