//! The 1-D not-a-knot cubic spline solver: knots and samples in, the power-basis
//! coefficients of every interval out. One implementation for the rail profiles
//! ([`crate::guideway::Profile`]) and, applied axis by axis, for the tensor-product
//! surfaces ([`super::Bicubic`], [`super::Tricubic`]).

/// Coefficients `[a, b, c, d]` of the not-a-knot cubic spline through `(x_i, y_i)` on
/// every interval `i`: `y = a + b t + c t² + d t³`, `t = x − x_i`. `x` strictly increasing
/// and finite, `y` of the same length `n ≥ 2` (the caller checks both).
///
/// For `n ≥ 4` the spline is C2 with a continuous third derivative at the second and the
/// second-to-last knot, so it reproduces any cubic. With fewer knots there is no cubic
/// spline of that kind and the interpolant falls back to the one polynomial through all
/// the samples: `n = 3` the parabola, `n = 2` the straight line (both reproduce the
/// polynomials of their degree, and are what the not-a-knot conditions degenerate to).
///
/// The map `y → coefficients` is linear for fixed `x`, which is what lets the surfaces
/// apply it axis after axis to coefficient arrays.
///
/// # Panics
/// If `n < 2` or `y.len() != x.len()` (a caller's bug: every caller validates first).
pub fn not_a_knot(x: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    let n = x.len();
    assert!(
        n >= 2 && y.len() == n,
        "not_a_knot needs n >= 2 and |y| = |x|"
    );
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    match n {
        2 => vec![[y[0], delta[0], 0.0, 0.0]],
        3 => {
            // The parabola y0 + δ0 t + c t (t − h0), c = (δ1 − δ0)/(x2 − x0), expanded
            // about x0 and about x1.
            let c = (delta[1] - delta[0]) / (h[0] + h[1]);
            vec![
                [y[0], delta[0] - c * h[0], c, 0.0],
                [y[1], delta[0] + c * h[0], c, 0.0],
            ]
        }
        _ => cubic(&h, &delta, y),
    }
}

/// The not-a-knot cubic for `n ≥ 4` from the interval widths `h` and the divided
/// differences `delta`.
///
/// Unknowns are the second derivatives `M_i`. The interior equations are
/// `h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6(δ_i − δ_{i−1})`; the
/// not-a-knot conditions (continuous third derivative at knots 1 and n−2) eliminate `M_0`
/// and `M_{n−1}`, leaving a diagonally dominant tridiagonal system in `M_1 … M_{n−2}`.
fn cubic(h: &[f64], delta: &[f64], y: &[f64]) -> Vec<[f64; 4]> {
    let n = y.len();
    let m = n - 2; // unknowns M_1 … M_{n−2}, row k ↔ knot k + 1
    let mut sub = vec![0.0; m];
    let mut diag = vec![0.0; m];
    let mut sup = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    for k in 0..m {
        let i = k + 1;
        sub[k] = h[i - 1];
        diag[k] = 2.0 * (h[i - 1] + h[i]);
        sup[k] = h[i];
        rhs[k] = 6.0 * (delta[i] - delta[i - 1]);
    }
    // M_0 = ((h0 + h1) M_1 − h0 M_2) / h1.
    let (h0, h1) = (h[0], h[1]);
    diag[0] += h0 * (h0 + h1) / h1;
    sup[0] -= h0 * h0 / h1;
    sub[0] = 0.0;
    // M_{n−1} = ((ha + hb) M_{n−2} − hb M_{n−3}) / ha, ha = h_{n−3}, hb = h_{n−2}.
    let (ha, hb) = (h[n - 3], h[n - 2]);
    diag[m - 1] += hb * (ha + hb) / ha;
    sub[m - 1] -= hb * hb / ha;
    sup[m - 1] = 0.0;
    // Thomas algorithm (no pivoting needed: strictly diagonally dominant).
    for k in 1..m {
        let w = sub[k] / diag[k - 1];
        diag[k] -= w * sup[k - 1];
        rhs[k] -= w * rhs[k - 1];
    }
    let mut second = vec![0.0; n];
    second[m] = rhs[m - 1] / diag[m - 1];
    for k in (0..m - 1).rev() {
        second[k + 1] = (rhs[k] - sup[k] * second[k + 2]) / diag[k];
    }
    second[0] = ((h0 + h1) * second[1] - h0 * second[2]) / h1;
    second[n - 1] = ((ha + hb) * second[n - 2] - hb * second[n - 3]) / ha;
    (0..n - 1)
        .map(|i| {
            let (hi, m0, m1) = (h[i], second[i], second[i + 1]);
            [
                y[i],
                delta[i] - hi * (2.0 * m0 + m1) / 6.0,
                0.5 * m0,
                (m1 - m0) / (6.0 * hi),
            ]
        })
        .collect()
}

/// `(y, y')` of one interval's cubic `[a, b, c, d]` at local coordinate `t`.
#[inline(always)]
pub fn value_slope(&[a, b, c, d]: &[f64; 4], t: f64) -> (f64, f64) {
    (
        a + t * (b + t * (c + t * d)),
        b + t * (2.0 * c + t * 3.0 * d),
    )
}

/// Applies [`not_a_knot`] along the middle axis of a dense C-order array of shape
/// `(outer, x.len(), inner)`, giving the array of shape `(outer, x.len() − 1, 4, inner)`:
/// the power coefficients of every interval of every line along that axis.
pub(super) fn along_axis(x: &[f64], data: &[f64], outer: usize, inner: usize) -> Vec<f64> {
    let n = x.len();
    debug_assert_eq!(data.len(), outer * n * inner);
    let mut out = vec![0.0; outer * (n - 1) * 4 * inner];
    let mut line = vec![0.0; n];
    for o in 0..outer {
        for q in 0..inner {
            for (i, v) in line.iter_mut().enumerate() {
                *v = data[(o * n + i) * inner + q];
            }
            for (i, coefficients) in not_a_knot(x, &line).iter().enumerate() {
                for (p, &c) in coefficients.iter().enumerate() {
                    out[((o * (n - 1) + i) * 4 + p) * inner + q] = c;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(c: &[[f64; 4]], x: &[f64], s: f64) -> (f64, f64) {
        let i = (x.partition_point(|&k| k <= s).max(1) - 1).min(c.len() - 1);
        value_slope(&c[i], s - x[i])
    }

    #[test]
    fn short_grids_fall_back_to_the_polynomial_through_the_samples() {
        let line = |s: f64| 2.0 - 3.0 * s;
        let x = [0.5, 2.0];
        let c = not_a_knot(&x, &[line(0.5), line(2.0)]);
        for s in [0.5, 1.0, 1.7, 2.0] {
            let (v, d) = eval(&c, &x, s);
            assert!((v - line(s)).abs() < 1e-14 && (d + 3.0).abs() < 1e-14);
        }
        let parabola = |s: f64| 1.0 + 0.5 * s - 2.0 * s * s;
        let x = [-1.0, 0.2, 3.0];
        let c = not_a_knot(&x, &x.map(parabola));
        for s in [-1.0, -0.3, 0.2, 1.1, 3.0] {
            let (v, d) = eval(&c, &x, s);
            assert!((v - parabola(s)).abs() < 1e-13, "{s}");
            assert!((d - (0.5 - 4.0 * s)).abs() < 1e-13, "{s}");
        }
    }

    #[test]
    fn four_or_more_knots_reproduce_a_cubic() {
        let f = |s: f64| 0.3 - s + 0.7 * s * s - 0.2 * s * s * s;
        for x in [
            vec![0.0, 1.0, 2.5, 3.0],
            vec![-2.0, -1.9, 0.0, 0.4, 3.0, 3.1, 7.0],
        ] {
            let y: Vec<f64> = x.iter().map(|&s| f(s)).collect();
            let c = not_a_knot(&x, &y);
            for k in 0..=100 {
                let s = x[0] + (x[x.len() - 1] - x[0]) * k as f64 / 100.0;
                let (v, d) = eval(&c, &x, s);
                assert!((v - f(s)).abs() < 1e-12, "{s}");
                assert!((d - (-1.0 + 1.4 * s - 0.6 * s * s)).abs() < 1e-11, "{s}");
            }
        }
    }
}
