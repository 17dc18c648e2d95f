//! Tests of the tensor-product spline surfaces (`maglev::spline`): interpolation of the
//! knots, exactness on tensor products of cubics, partials against finite differences,
//! continuity across cells, clamping, and agreement with the surface built on the fly from
//! 1-D splines, on random grids drawn by a small deterministic generator.

use _maglev::spline::{not_a_knot, value_slope, Bicubic, Cell2, Cell3, Tricubic};

/// SplitMix64: a tiny deterministic generator for property tests.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform integer in [lo, hi].
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }

    /// `n` strictly increasing knots: uniform or with spacings varying up to 20×, starting
    /// anywhere in [−5, 5], spans from 1e-3 to 100.
    fn knots(&mut self, n: usize) -> Vec<f64> {
        let start = self.uniform(-5.0, 5.0);
        let scale = 10f64.powf(self.uniform(-3.0, 2.0)) / n as f64;
        let uniform = self.next_u64() % 3 == 0;
        let mut k = vec![start];
        for _ in 1..n {
            let h = if uniform {
                scale
            } else {
                scale * self.uniform(0.05, 1.0)
            };
            k.push(k[k.len() - 1] + h);
        }
        k
    }

    /// Knots of a random count in [lo, hi].
    fn grid(&mut self, lo: usize, hi: usize) -> Vec<f64> {
        let n = self.int(lo, hi);
        self.knots(n)
    }

    fn values(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-1.0, 1.0)).collect()
    }
}

/// A point inside the knots (ends included with some probability).
fn inside(rng: &mut Rng, k: &[f64]) -> f64 {
    match rng.int(0, 9) {
        0 => k[0],
        1 => k[k.len() - 1],
        2 => k[rng.int(0, k.len() - 1)],
        _ => rng.uniform(k[0], k[k.len() - 1]),
    }
}

/// `Σ c[a][b] x^a y^b` and its partials.
fn poly2(c: &[[f64; 4]; 4], x: f64, y: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (a, row) in c.iter().enumerate() {
        for (b, &cab) in row.iter().enumerate() {
            let (xa, ya) = (x.powi(a as i32), y.powi(b as i32));
            out[0] += cab * xa * ya;
            if a > 0 {
                out[1] += cab * a as f64 * x.powi(a as i32 - 1) * ya;
            }
            if b > 0 {
                out[2] += cab * b as f64 * xa * y.powi(b as i32 - 1);
            }
        }
    }
    out
}

/// Power `p`, and its derivative, of `x`.
fn pw(x: f64, p: usize) -> (f64, f64) {
    (
        x.powi(p as i32),
        if p == 0 {
            0.0
        } else {
            p as f64 * x.powi(p as i32 - 1)
        },
    )
}

/// `Σ c[a][b][d] x^a y^b z^d` and its partials.
fn poly3(c: &[[[f64; 4]; 4]; 4], x: f64, y: f64, z: f64) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (a, plane) in c.iter().enumerate() {
        for (b, row) in plane.iter().enumerate() {
            for (d, &cabd) in row.iter().enumerate() {
                let ((xa, dxa), (yb, dyb), (zd, dzd)) = (pw(x, a), pw(y, b), pw(z, d));
                out[0] += cabd * xa * yb * zd;
                out[1] += cabd * dxa * yb * zd;
                out[2] += cabd * xa * dyb * zd;
                out[3] += cabd * xa * yb * dzd;
            }
        }
    }
    out
}

/// Value and slope at `s` of the 1-D not-a-knot spline through `(x, y)`, built on the fly.
fn spline_1d(x: &[f64], y: &[f64], s: f64) -> (f64, f64) {
    let c = not_a_knot(x, y);
    let i = (x.partition_point(|&k| k <= s).max(1) - 1).min(c.len() - 1);
    value_slope(&c[i], s - x[i])
}

/// The tricubic surface built on the fly: 1-D splines along z, then y, then x.
fn naive3(x: &[f64], y: &[f64], z: &[f64], v: &[f64], p: [f64; 3]) -> [f64; 4] {
    let (nx, ny, nz) = (x.len(), y.len(), z.len());
    let mut g = vec![[0.0; 2]; nx * ny]; // value, ∂z along z at p.z
    for ij in 0..nx * ny {
        let (a, b) = spline_1d(z, &v[ij * nz..(ij + 1) * nz], p[2]);
        g[ij] = [a, b];
    }
    let mut hx = vec![[0.0; 3]; nx]; // value, ∂y, ∂z
    for i in 0..nx {
        let line: Vec<f64> = (0..ny).map(|j| g[i * ny + j][0]).collect();
        let dz: Vec<f64> = (0..ny).map(|j| g[i * ny + j][1]).collect();
        let (a, b) = spline_1d(y, &line, p[1]);
        hx[i] = [a, b, spline_1d(y, &dz, p[1]).0];
    }
    let col = |k: usize| -> Vec<f64> { hx.iter().map(|h| h[k]).collect() };
    let (value, d_dx) = spline_1d(x, &col(0), p[0]);
    [
        value,
        d_dx,
        spline_1d(x, &col(1), p[0]).0,
        spline_1d(x, &col(2), p[0]).0,
    ]
}

/// Central difference of `f` at `p` with step `h`, divided by the step actually taken
/// (`p ± h` rounded).
fn cd(f: impl Fn(f64) -> f64, p: f64, h: f64) -> f64 {
    let (a, b) = (p + h, p - h);
    (f(a) - f(b)) / (a - b)
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b} (|Δ| {} > {tol})",
        (a - b).abs()
    );
}

#[test]
fn surfaces_pass_through_their_knots() {
    // Values in [−1, 1]; exact at interior knots (t = 0: the cell's constant term), a few
    // ulps of the cell's coefficients at the last knot of an axis (t = h).
    let mut rng = Rng(1);
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        let (x, y, z) = (rng.grid(2, 8), rng.grid(2, 8), rng.grid(2, 8));
        let v2 = rng.values(x.len() * y.len());
        let s2 = Bicubic::new(&x, &y, &v2).unwrap();
        for (i, &xi) in x.iter().enumerate() {
            for (j, &yj) in y.iter().enumerate() {
                let s = s2.evaluate(xi, yj);
                worst = worst.max((s.value - v2[i * y.len() + j]).abs());
                assert_eq!(s.clamped, [false; 2]);
            }
        }
        let v3 = rng.values(x.len() * y.len() * z.len());
        let s3 = Tricubic::new(&x, &y, &z, &v3).unwrap();
        for (i, &xi) in x.iter().enumerate() {
            for (j, &yj) in y.iter().enumerate() {
                for (k, &zk) in z.iter().enumerate() {
                    let s = s3.evaluate(xi, yj, zk);
                    worst = worst.max((s.value - v3[(i * y.len() + j) * z.len() + k]).abs());
                    assert_eq!(s.clamped, [false; 3]);
                }
            }
        }
    }
    println!("knots reproduced to {worst:.1e}");
    assert!(worst < 1e-12, "{worst}");
}

#[test]
fn tensor_products_of_cubics_are_reproduced() {
    // Coordinates are mapped into [−1, 1]² so the polynomial is O(1) on every grid; the
    // error is measured relative to the sum of |coefficients|.
    let mut rng = Rng(2);
    let mut worst: [f64; 4] = [0.0; 4];
    for _ in 0..200 {
        let (x, y, z) = (rng.grid(4, 10), rng.grid(4, 10), rng.grid(4, 10));
        let unit = |k: &[f64]| {
            let (a, b) = (k[0], k[k.len() - 1]);
            (0.5 * (a + b), 2.0 / (b - a))
        };
        let (ux, uy, uz) = (unit(&x), unit(&y), unit(&z));
        let c2: [[f64; 4]; 4] =
            std::array::from_fn(|_| std::array::from_fn(|_| rng.uniform(-1.0, 1.0)));
        let f2 = |p: f64, q: f64| {
            let r = poly2(&c2, (p - ux.0) * ux.1, (q - uy.0) * uy.1);
            [r[0], r[1] * ux.1, r[2] * uy.1]
        };
        let v2: Vec<f64> = x
            .iter()
            .flat_map(|&p| y.iter().map(move |&q| (p, q)))
            .map(|(p, q)| f2(p, q)[0])
            .collect();
        let s2 = Bicubic::new(&x, &y, &v2).unwrap();
        let c3: [[[f64; 4]; 4]; 4] = std::array::from_fn(|_| {
            std::array::from_fn(|_| std::array::from_fn(|_| rng.uniform(-1.0, 1.0)))
        });
        let f3 = |p: f64, q: f64, r: f64| {
            let o = poly3(&c3, (p - ux.0) * ux.1, (q - uy.0) * uy.1, (r - uz.0) * uz.1);
            [o[0], o[1] * ux.1, o[2] * uy.1, o[3] * uz.1]
        };
        let mut v3 = Vec::new();
        for &p in &x {
            for &q in &y {
                for &r in &z {
                    v3.push(f3(p, q, r)[0]);
                }
            }
        }
        let s3 = Tricubic::new(&x, &y, &z, &v3).unwrap();
        for _ in 0..50 {
            let (p, q, r) = (
                inside(&mut rng, &x),
                inside(&mut rng, &y),
                inside(&mut rng, &z),
            );
            let e2 = f2(p, q);
            let s = s2.evaluate(p, q);
            // Partials relative to the axis scale (d/dx of an O(1) function is O(1/span)).
            let got2 = [s.value, s.d_dx / ux.1, s.d_dy / uy.1];
            let want2 = [e2[0], e2[1] / ux.1, e2[2] / uy.1];
            for k in 0..3 {
                worst[0] = worst[0].max((got2[k] - want2[k]).abs() / 16.0);
            }
            let e3 = f3(p, q, r);
            let s = s3.evaluate(p, q, r);
            let got3 = [s.value, s.d_dx / ux.1, s.d_dy / uy.1, s.d_dz / uz.1];
            let want3 = [e3[0], e3[1] / ux.1, e3[2] / uy.1, e3[3] / uz.1];
            worst[1] = worst[1].max((got3[0] - want3[0]).abs() / 64.0);
            for k in 1..4 {
                worst[2] = worst[2].max((got3[k] - want3[k]).abs() / 64.0);
            }
        }
    }
    println!("cubic reproduction, relative error: bicubic {:.1e}, tricubic value {:.1e}, partials {:.1e}", worst[0], worst[1], worst[2]);
    assert!(
        worst[0] < 1e-12 && worst[1] < 1e-12 && worst[2] < 1e-11,
        "{worst:?}"
    );
}

#[test]
fn short_axes_reproduce_polynomials_of_their_degree() {
    // 2 knots along x (linear), 3 along y (quadratic), 5 along z (cubic).
    let (x, y, z) = ([0.0, 2.0], [-1.0, 0.5, 1.0], [0.0, 0.3, 0.5, 0.9, 1.0]);
    let f =
        |p: f64, q: f64, r: f64| (1.0 + 2.0 * p) * (0.5 - q + 3.0 * q * q) * (1.0 - r + r * r * r);
    let mut v = Vec::new();
    for &p in &x {
        for &q in &y {
            for &r in &z {
                v.push(f(p, q, r));
            }
        }
    }
    let s = Tricubic::new(&x, &y, &z, &v).unwrap();
    let v2: Vec<f64> = x
        .iter()
        .flat_map(|&p| y.iter().map(move |&q| f(p, q, 0.0)))
        .collect();
    let b = Bicubic::new(&x, &y, &v2).unwrap();
    for (p, q, r) in [(0.3, -0.2, 0.7), (1.9, 0.9, 0.05), (0.0, 0.5, 1.0)] {
        close(s.evaluate(p, q, r).value, f(p, q, r), 1e-13, "tricubic");
        let h = 1e-6;
        close(
            s.evaluate(p, q, r).d_dy,
            (f(p, q + h, r) - f(p, q - h, r)) / (2.0 * h),
            1e-8,
            "∂y",
        );
        close(b.evaluate(p, q).value, f(p, q, 0.0), 1e-13, "bicubic");
        close(
            b.evaluate(p, q).d_dx,
            2.0 * (0.5 - q + 3.0 * q * q),
            1e-13,
            "∂x",
        );
    }
}

#[test]
fn partials_match_central_differences() {
    let mut rng = Rng(3);
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        let (x, y, z) = (rng.grid(2, 9), rng.grid(2, 9), rng.grid(2, 9));
        let v3 = rng.values(x.len() * y.len() * z.len());
        let s3 = Tricubic::new(&x, &y, &z, &v3).unwrap();
        let v2 = rng.values(x.len() * y.len());
        let s2 = Bicubic::new(&x, &y, &v2).unwrap();
        let span = |k: &[f64]| k[k.len() - 1] - k[0];
        let (hx, hy, hz) = (1e-6 * span(&x), 1e-6 * span(&y), 1e-6 * span(&z));
        for _ in 0..20 {
            // Away from the ends by the step so the differences stay inside.
            let pick = |rng: &mut Rng, k: &[f64], h: f64| rng.uniform(k[0] + h, k[k.len() - 1] - h);
            let (p, q, r) = (
                pick(&mut rng, &x, hx),
                pick(&mut rng, &y, hy),
                pick(&mut rng, &z, hz),
            );
            let s = s3.evaluate(p, q, r);
            let fd = [
                cd(|u| s3.evaluate(u, q, r).value, p, hx),
                cd(|u| s3.evaluate(p, u, r).value, q, hy),
                cd(|u| s3.evaluate(p, q, u).value, r, hz),
            ];
            let spans = [span(&x), span(&y), span(&z)];
            for (k, d) in [s.d_dx, s.d_dy, s.d_dz].into_iter().enumerate() {
                // Relative to the slope's size per span (the values are O(1), the grids'
                // spacing ratios reach 20, so slopes per span reach O(10²)).
                let e = (d - fd[k]).abs() * spans[k] / (1.0 + d.abs() * spans[k]);
                worst = worst.max(e);
                assert!(e < 1e-7, "tricubic ∂{k}: {d} vs {} ({e})", fd[k]);
            }
            let s = s2.evaluate(p, q);
            let fd = [
                cd(|u| s2.evaluate(u, q).value, p, hx),
                cd(|u| s2.evaluate(p, u).value, q, hy),
            ];
            for (k, d) in [s.d_dx, s.d_dy].into_iter().enumerate() {
                let e = (d - fd[k]).abs() * spans[k] / (1.0 + d.abs() * spans[k]);
                worst = worst.max(e);
                assert!(e < 1e-7, "bicubic ∂{k}: {d} vs {} ({e})", fd[k]);
            }
        }
    }
    println!("partials vs central differences: worst |Δ|·span / (1 + |∂|·span) = {worst:.1e}");
}

#[test]
fn value_and_slopes_are_continuous_across_cells() {
    // The polynomials of neighbouring cells, evaluated on their common face, agree in the
    // value and in every first partial; the second partial across the face (difference
    // quotients of the slopes from either side) agrees to O(δ): C2.
    let mut rng = Rng(4);
    for _ in 0..50 {
        let (x, y, z) = (rng.grid(4, 8), rng.grid(4, 8), rng.grid(4, 8));
        let (nx, ny, nz) = (x.len(), y.len(), z.len());
        let v = rng.values(nx * ny * nz);
        let s = Tricubic::new(&x, &y, &z, &v).unwrap();
        let v2 = rng.values(nx * ny);
        let b = Bicubic::new(&x, &y, &v2).unwrap();
        for _ in 0..20 {
            let (i, j, k) = (rng.int(1, nx - 2), rng.int(0, ny - 2), rng.int(0, nz - 2));
            let (ty, tz) = (
                rng.uniform(0.0, y[j + 1] - y[j]),
                rng.uniform(0.0, z[k + 1] - z[k]),
            );
            let left = |t: f64| Cell3 {
                index: ((i - 1) * (ny - 1) + j) * (nz - 1) + k,
                t: [t, ty, tz],
                clamped: [false; 3],
            };
            let right = |t: f64| Cell3 {
                index: (i * (ny - 1) + j) * (nz - 1) + k,
                t: [t, ty, tz],
                clamped: [false; 3],
            };
            let h = x[i] - x[i - 1];
            let (l, r) = (s.evaluate_cell(&left(h)), s.evaluate_cell(&right(0.0)));
            let scale = 1.0 + l.value.abs() + l.d_dx.abs() * h;
            close(l.value, r.value, 1e-12 * scale, "value across x");
            close(l.d_dx * h, r.d_dx * h, 1e-11 * scale, "∂x across x");
            close(l.d_dy, r.d_dy, 1e-11 * (1.0 + l.d_dy.abs()), "∂y across x");
            close(l.d_dz, r.d_dz, 1e-11 * (1.0 + l.d_dz.abs()), "∂z across x");
            let delta = 1e-5 * h.min(x[i + 1] - x[i]);
            let curv_l = (l.d_dx - s.evaluate_cell(&left(h - delta)).d_dx) / delta;
            let curv_r = (s.evaluate_cell(&right(delta)).d_dx - r.d_dx) / delta;
            close(
                curv_l * h * h,
                curv_r * h * h,
                1e-3 * scale.max(curv_l.abs() * h * h),
                "∂²x across x",
            );
            // The same across a y face of the bicubic.
            let jj = rng.int(1, ny - 2);
            let tx = rng.uniform(0.0, x[i] - x[i - 1]);
            let hy = y[jj] - y[jj - 1];
            let bl = b.evaluate_cell(&Cell2 {
                index: (i - 1) * (ny - 1) + jj - 1,
                t: [tx, hy],
                clamped: [false; 2],
            });
            let br = b.evaluate_cell(&Cell2 {
                index: (i - 1) * (ny - 1) + jj,
                t: [tx, 0.0],
                clamped: [false; 2],
            });
            close(
                bl.value,
                br.value,
                1e-12 * (1.0 + bl.value.abs() + bl.d_dy.abs() * hy),
                "bicubic value across y",
            );
            close(
                bl.d_dx,
                br.d_dx,
                1e-11 * (1.0 + bl.d_dx.abs()),
                "bicubic ∂x across y",
            );
            close(
                bl.d_dy * hy,
                br.d_dy * hy,
                1e-11 * (1.0 + bl.d_dy.abs() * hy + bl.value.abs()),
                "bicubic ∂y across y",
            );
        }
    }
}

#[test]
fn clamping_holds_the_edge_and_flags_the_axis() {
    let (x, y, z) = (
        [0.0, 1.0, 2.5, 3.0, 4.0],
        [10.0, 11.0, 12.0, 13.0],
        [-1.0, 0.0, 1.0, 2.0, 3.5],
    );
    let mut rng = Rng(5);
    let v = rng.values(5 * 4 * 5);
    let s = Tricubic::new(&x, &y, &z, &v).unwrap();
    let v2 = rng.values(5 * 4);
    let b = Bicubic::new(&x, &y, &v2).unwrap();
    let edge = s.evaluate(4.0, 10.0, 0.3);
    let out = s.evaluate(9.0, -1e300, 0.3);
    assert_eq!(out.clamped, [true, true, false]);
    assert_eq!(
        (out.value, out.d_dx, out.d_dy, out.d_dz),
        (edge.value, 0.0, 0.0, edge.d_dz)
    );
    assert_ne!(edge.d_dx, 0.0);
    let out = s.evaluate(2.0, 12.5, f64::NEG_INFINITY);
    let edge = s.evaluate(2.0, 12.5, -1.0);
    assert_eq!(out.clamped, [false, false, true]);
    assert_eq!(
        (out.value, out.d_dx, out.d_dy, out.d_dz),
        (edge.value, edge.d_dx, edge.d_dy, 0.0)
    );
    // On the end knot itself: inside, with the end cell's one-sided slope.
    assert_eq!(s.evaluate(0.0, 13.0, 3.5).clamped, [false; 3]);
    // NaN: flagged and propagated.
    let nan = s.evaluate(1.0, f64::NAN, 0.0);
    assert_eq!(nan.clamped, [false, true, false]);
    assert!(nan.value.is_nan() && nan.d_dx.is_nan() && nan.d_dy.is_nan() && nan.d_dz.is_nan());
    let out = b.evaluate(-0.5, 13.5);
    let edge = b.evaluate(0.0, 13.0);
    assert_eq!(out.clamped, [true, true]);
    assert_eq!((out.value, out.d_dx, out.d_dy), (edge.value, 0.0, 0.0));
    let out = b.evaluate(3.2, 9.0);
    let edge = b.evaluate(3.2, 10.0);
    assert_eq!(
        (out.value, out.d_dx, out.d_dy, out.clamped),
        (edge.value, edge.d_dx, 0.0, [false, true])
    );
    let nan = b.evaluate(f64::NAN, 11.0);
    assert!(
        nan.clamped == [true, false]
            && nan.value.is_nan()
            && nan.d_dx.is_nan()
            && nan.d_dy.is_nan()
    );
}

#[test]
fn agrees_with_the_surface_built_on_the_fly() {
    // Independent of the cell layout: nested 1-D splines through the grid values.
    let mut rng = Rng(6);
    for _ in 0..60 {
        let (x, y, z) = (rng.grid(2, 9), rng.grid(2, 9), rng.grid(2, 9));
        let v = rng.values(x.len() * y.len() * z.len());
        let s = Tricubic::new(&x, &y, &z, &v).unwrap();
        let span = |k: &[f64]| k[k.len() - 1] - k[0];
        for _ in 0..20 {
            let p = [
                inside(&mut rng, &x),
                inside(&mut rng, &y),
                inside(&mut rng, &z),
            ];
            let want = naive3(&x, &y, &z, &v, p);
            let got = s.evaluate(p[0], p[1], p[2]);
            let tol = 1e-9;
            close(got.value, want[0], tol, "value");
            close(got.d_dx * span(&x), want[1] * span(&x), tol * 100.0, "∂x");
            close(got.d_dy * span(&y), want[2] * span(&y), tol * 100.0, "∂y");
            close(got.d_dz * span(&z), want[3] * span(&z), tol * 100.0, "∂z");
        }
    }
}

#[test]
fn invalid_grids_and_values_are_named() {
    let e = Bicubic::new(&[0.0, 1.0], &[0.0, 2.0, 1.0], &[0.0; 6])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("y[2]"), "{e}");
    let e = Tricubic::new(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 1.0], &[0.0; 7])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("values") && e.contains("2 × 2 × 2 = 8"),
        "{e}"
    );
    let mut v = [0.0; 8];
    v[5] = f64::NAN;
    let e = Tricubic::new(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 1.0], &v)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("values[5]"), "{e}");
    let e = Tricubic::new(&[0.0], &[0.0, 1.0], &[0.0, 1.0], &[0.0; 2])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("x") && e.contains("at least 2"), "{e}");
}
